//! Command-line interface: clap commands, exit codes, terminal summaries.
//!
//! Exit codes: 0 success; 2 bad input (problem file, arguments, a configuration the physics
//! rejects such as a detent force above the peak thrust); 1 a numerical failure (integration
//! error) or an output that could not be written.

mod linearize;
mod montecarlo;
mod progress;
mod simulate;
mod solve;
mod sweep;
mod text;
mod trade;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand};

use crate::numerics::ErrorKind;
use crate::report::ReportError;
use crate::study::{Study, StudyError};

#[derive(Parser, Debug)]
#[command(
    name = "launchopt",
    version,
    about = "Launchers as passive controllers: simulate and optimise launcher/rocket systems"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fly one launcher/rocket system from ignition to the end condition.
    Simulate {
        /// Problem file (TOML).
        problem: PathBuf,
        /// Write the trajectory (summary + samples) as JSON.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the samples as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Lock every launcher degree of freedom.
        #[arg(long)]
        rigid: bool,
        /// Remove the rocket's imperfections.
        #[arg(long)]
        nominal: bool,
        /// Set a problem key to a TOML value, e.g. --set launcher.frequency_hz=36 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Sweep one numeric problem key; deviations and their ratio to the rigid launcher.
    Sweep {
        /// Problem file (TOML).
        problem: PathBuf,
        /// Dotted problem key to sweep, e.g. launcher.frequency_hz, rail.guidance_length_m,
        /// salvo.interval_s (any numeric key of the problem file).
        #[arg(long)]
        param: String,
        /// First value of the grid.
        #[arg(long, allow_negative_numbers = true)]
        from: f64,
        /// Last value of the grid (inclusive, when on the grid).
        #[arg(long, allow_negative_numbers = true)]
        to: f64,
        /// Grid spacing (> 0; at most 100,001 points).
        #[arg(long)]
        step: f64,
        /// One round: psi_w, gamma, angular, lateral, y or z; at an impact or range end also
        /// range, deflection, miss and their _angle forms (default: the problem's [analysis]
        /// measure). A salvo: exit_attitude, exit_rate, exit_theta, exit_psi or impact (default
        /// exit_attitude).
        #[arg(long)]
        measure: Option<String>,
        /// One round: none, shortcut (two flights) or sampled RMS over a uniform imperfection
        /// direction (default: the problem's [analysis] robust).
        #[arg(long)]
        robust: Option<String>,
        /// Write the sweep as JSON to this file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the sweep as CSV (one row per value) to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Set a problem key to a TOML value before sweeping, e.g. --set launcher.damping_ratio=0.2
        /// (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Two-variable trade study: the design objective (as `solve` scores it) on a grid of two
    /// problem keys; trade.csv, a heat map of the ratio to the rigid reference with the
    /// favourable region outlined, and Pareto fronts of dispersion against launcher stiffness
    /// and maximum launcher deflection.
    ///
    /// Example: launchopt trade P.toml --x launcher.frequency_hz --from 1 --to 15 --step 0.25
    /// --y launcher.inertia_kgm2 --from 20 --to 300 --step 20 --out trade/
    Trade {
        /// Problem file (TOML).
        problem: PathBuf,
        /// Dotted problem key of the x axis (its grid: the first --from/--to/--step).
        #[arg(long)]
        x: String,
        /// Dotted problem key of the y axis (its grid: the second --from/--to/--step).
        #[arg(long)]
        y: String,
        /// First value of the grid: give it twice, for --x then for --y.
        #[arg(long, allow_negative_numbers = true, action = clap::ArgAction::Append)]
        from: Vec<f64>,
        /// Last value of the grid (inclusive): twice, for --x then for --y.
        #[arg(long, allow_negative_numbers = true, action = clap::ArgAction::Append)]
        to: Vec<f64>,
        /// Grid spacing: twice, for --x then for --y.
        #[arg(long, action = clap::ArgAction::Append)]
        step: Vec<f64>,
        /// The dispersion measure (default: the problem's design.objective, else the
        /// direction-robust combined angular deviation of one rocket or the tube-exit attitude
        /// of a salvo); any name `solve` takes.
        #[arg(long)]
        measure: Option<String>,
        /// none, shortcut or sampled RMS over the imperfection direction (one rocket; default
        /// the problem's design.robust, else shortcut).
        #[arg(long)]
        robust: Option<String>,
        /// Write trade.csv, trade.json, trade.md, heatmap.svg and the Pareto fronts (CSV, SVG)
        /// into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Set a problem key to a TOML value (repeatable), e.g. --set launcher.frequency_hz=5.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Optimise the launcher over the problem's [design] section: global sample, every distinct
    /// local optimum, constrained refinement, ideal launch conditions.
    Solve {
        /// Problem file (TOML) with a [design] section.
        problem: PathBuf,
        /// Write solve.json, solve.md and SVG figures into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override design.seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Set a problem key to a TOML value (repeatable), e.g. --set launcher.frequency_hz=5.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Monte Carlo dispersion at the end condition: every sample's rockets drawn from the
    /// problem's [dispersion] tolerances, flown from the problem's launcher and from its rigid
    /// reference with the same draws; impact statistics with bootstrap intervals.
    Montecarlo {
        /// Problem file (TOML) with a [dispersion] section.
        problem: PathBuf,
        /// Number of samples (default dispersion.samples); with --target-ci, the most.
        #[arg(long)]
        n: Option<u64>,
        /// Write samples.csv, montecarlo.json, montecarlo.md and SVG figures into this
        /// directory; with --shard, the shard file to write.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Keep adding batches of samples until the paired 95 % interval of the CEP ratio
        /// (compliant / rigid) has a relative half-width below REL, or --n is reached.
        #[arg(long, value_name = "REL")]
        target_ci: Option<f64>,
        /// Samples per batch with --target-ci.
        #[arg(long, default_value_t = 250)]
        batch: u64,
        /// Fly only shard k of N (samples ⌊kn/N⌋ … ⌊(k+1)n/N⌋ − 1) and write a shard file for
        /// `launchopt merge`, e.g. --shard $SLURM_ARRAY_TASK_ID/8.
        #[arg(long, value_name = "k/N")]
        shard: Option<String>,
        /// Bootstrap replicates of every interval.
        #[arg(long, default_value_t = 1000)]
        bootstrap: u64,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Set a problem key to a TOML value (repeatable), e.g. --set launcher.frequency_hz=5.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Compare with a variant of the problem (repeatable: one variant, every override):
        /// each sample is flown on the problem and on the variant with the same draws, in
        /// place of the rigid reference, and every ratio is base (the problem) / variant, e.g.
        /// --versus rocket.tvc.enabled=false or --versus launcher.frequency_hz=8.
        #[arg(long = "versus", value_name = "KEY=VALUE")]
        versus: Vec<String>,
    },
    /// Merge Monte Carlo shard files into the output set a one-process run would write.
    Merge {
        /// Output directory.
        dir: PathBuf,
        /// The shard files (every k of N exactly once).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// The linearised free-flight map (final deviations vs launch conditions at EOG) and the
    /// split of the compliant launcher's deviation into rocket-only and launcher parts.
    Linearize {
        /// Problem file (TOML).
        problem: PathBuf,
        /// Write the map and the split as JSON to this file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Set a problem key to a TOML value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// An error with its exit code.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    pub fn input(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }
    pub fn runtime(message: impl Into<String>) -> Self {
        Failure {
            code: 1,
            message: message.into(),
        }
    }
}

impl Failure {
    /// The exit code of an error's kind: 2 for bad input, 1 for a numerical failure or an
    /// output that could not be written.
    fn of(kind: ErrorKind, message: String) -> Failure {
        match kind {
            ErrorKind::Input => Failure::input(message),
            ErrorKind::Numerical | ErrorKind::Output => Failure::runtime(message),
        }
    }
}

impl From<StudyError> for Failure {
    fn from(e: StudyError) -> Self {
        if matches!(
            e,
            StudyError::Optimize(crate::optimize::OptimizeError::Interrupted)
        ) {
            return Failure {
                code: 130,
                message: "interrupted before any design could be evaluated: nothing to report"
                    .into(),
            };
        }
        Failure::of(e.kind(), e.to_string())
    }
}

impl From<crate::sim::SimError> for Failure {
    fn from(e: crate::sim::SimError) -> Self {
        StudyError::Sim(e).into()
    }
}

impl From<crate::analysis::AnalysisError> for Failure {
    fn from(e: crate::analysis::AnalysisError) -> Self {
        StudyError::Analysis(e).into()
    }
}

impl From<crate::problem::ProblemError> for Failure {
    fn from(e: crate::problem::ProblemError) -> Self {
        Failure::input(e.to_string())
    }
}

impl From<ReportError> for Failure {
    fn from(e: ReportError) -> Self {
        Failure::of(e.kind(), e.to_string())
    }
}

/// A path as the file system will resolve it: canonical when it exists, else its canonical
/// parent joined with its name (relative paths against the working directory).
pub(crate) fn resolved(p: &std::path::Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match (parent.canonicalize(), p.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => p.to_path_buf(),
    }
}

/// No output may overwrite the problem file (or a file it bases on), and no two outputs may
/// share a path: checked before any work, as an input error. `files` are single-file outputs
/// (flag, path); `dirs` are output-set directories, which must not be an input file either.
pub fn check_output_paths(
    problem: &std::path::Path,
    files: &[(&str, Option<&std::path::Path>)],
    dirs: &[(&str, Option<&std::path::Path>)],
) -> Result<(), Failure> {
    let mut inputs = vec![resolved(problem)];
    if let Ok(doc) = crate::problem::ProblemDoc::load(problem) {
        inputs.extend(doc.inputs().iter().map(|p| resolved(p)));
    }
    let mut seen: Vec<(&str, PathBuf)> = Vec::new();
    for (flag, path) in files.iter().chain(dirs) {
        let Some(path) = path else { continue };
        let r = resolved(path);
        if let Some(i) = inputs.iter().find(|i| **i == r) {
            return Err(Failure::input(format!(
                "{flag} {}: is an input of this run ({}); choose another path",
                path.display(),
                i.display()
            )));
        }
        if let Some((other, _)) = seen.iter().find(|(_, s)| *s == r) {
            return Err(Failure::input(format!(
                "{flag} {}: {other} writes to the same path; give each output its own",
                path.display()
            )));
        }
        seen.push((flag, r));
    }
    Ok(())
}

/// Write the requested outputs as one set: all are staged before any is renamed, so an
/// unwritable --csv does not leave a fresh --out behind (and vice versa).
pub fn write_outputs(
    outputs: &[(Option<&std::path::Path>, Option<String>)],
) -> Result<(), Failure> {
    let files: Vec<(PathBuf, Vec<u8>)> = outputs
        .iter()
        .filter_map(|(path, text)| match (path, text) {
            (Some(p), Some(t)) => Some((p.to_path_buf(), t.clone().into_bytes())),
            _ => None,
        })
        .collect();
    crate::report::atomic::write_set(&files)?;
    for (path, _) in &files {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Parse `KEY=VALUE` overrides; VALUE is any TOML value (a number, `true`, `"text"`, an
/// array), and a bare word that is not TOML is taken as a string (`--set
/// environment.gravity=inverse_square`).
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, toml::Value)>, Failure> {
    sets.iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| Failure::input(format!("--set '{s}': expected KEY=VALUE")))?;
            let (k, v) = (k.trim(), v.trim());
            if k.split('.').any(str::is_empty) {
                return Err(Failure::input(format!(
                    "--set '{s}': '{k}' is not a dotted key"
                )));
            }
            if v.is_empty() {
                return Err(Failure::input(format!("--set '{s}': expected KEY=VALUE")));
            }
            let value = match format!("v = {v}").parse::<toml::Table>() {
                Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(v.to_string())),
                // A number that TOML cannot hold is an error, not a word.
                Err(_) if v.parse::<f64>().is_ok_and(|x| !x.is_finite()) => {
                    return Err(Failure::input(format!(
                        "--set '{s}': {v} is not a finite number (allowed: magnitudes below 1.8e308)"
                    )));
                }
                Err(_) if v.parse::<f64>().is_ok() || v.parse::<i128>().is_ok() => {
                    return Err(Failure::input(format!(
                        "--set '{s}': {v} is not a number TOML can hold (integers within ±9.2e18, floats finite)"
                    )));
                }
                Err(_) => toml::Value::String(v.to_string()),
            };
            Ok((k.to_string(), value))
        })
        .collect()
}

/// Load a problem with `--set` overrides through every layer.
/// The problem's warnings (doubtful-but-legal input) are printed on stderr.
pub fn load(problem: &std::path::Path, sets: &[String]) -> Result<Study, Failure> {
    let study = Study::load(problem, &parse_sets(sets)?)?;
    warn(&study);
    Ok(study)
}

/// The run's own warnings so far (not the problem file's): carried into its JSON outputs. One
/// process runs one command; the command may run on a worker of its own thread pool.
static RUN_WARNINGS: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Print a warning about the run (an argument capped, a result to read with care) on stderr,
/// and keep it for the run's JSON outputs.
pub fn warn_run(message: String) {
    use std::io::Write as _;
    let _ = writeln!(
        std::io::stderr(),
        "warning: {}",
        text::terminal_safe(&message)
    );
    if let Ok(mut w) = RUN_WARNINGS.lock() {
        w.push(message);
    }
}

/// Warn (stderr and the run's JSON) when `sim`'s launcher sags more than
/// [`crate::sim::SAG_WARNING_RAD`] under the rockets' weight at ignition; `what` names the
/// design ("the problem", "the optimum").
pub fn warn_sag(sim: &crate::sim::Simulator, what: &str) {
    if let Ok(sag) = sim.static_sag_rad() {
        if sag > crate::sim::SAG_WARNING_RAD {
            warn_run(format!(
                "{what}'s launcher sags {:.0} mrad ({:.1}°) under the rockets' weight at ignition, more than {:.0} mrad: the rocket starts visibly off its laid elevation and the launcher's linear, small-angle model is stretched — a stiffer launcher (launcher.frequency_hz, launcher.inertia_kgm2) or a laying correction is needed",
                1e3 * sag,
                sag.to_degrees(),
                1e3 * crate::sim::SAG_WARNING_RAD
            ));
        }
    }
}

/// The warnings a run's JSON outputs carry (`"warnings": [...]`): the problem's doubtful-but-legal
/// input, then the run's own warnings so far — the same lines stderr shows.
pub fn warnings_of(study: &Study) -> Vec<String> {
    let mut v = study.problem.warnings.clone();
    v.extend(run_warnings());
    v
}

/// The run's own warnings so far.
pub fn run_warnings() -> Vec<String> {
    RUN_WARNINGS.lock().map(|w| w.clone()).unwrap_or_default()
}

/// Print a study's load warnings on stderr.
pub fn warn(study: &Study) {
    for w in &study.problem.warnings {
        eprintln!("warning: {}", text::terminal_safe(w));
    }
}

/// The Ctrl-C (and SIGTERM) flag of a long run: the first signal asks the run to stop at the next design or
/// sample (it then reports what it has and exits 130); a second one exits at once with 130.
/// Only one handler can be installed in a process; a later call gets a flag that stays false.
pub fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if s.swap(true, Ordering::SeqCst) {
            crate::report::atomic::remove_staged();
            eprintln!("interrupted twice: stopping now (nothing more is written)");
            std::process::exit(130);
        }
        eprintln!("interrupted: stopping at the next design or sample (Ctrl-C again to quit now)");
    });
    stop
}

/// Run `f` on a rayon pool of `threads` workers (or the global pool).
fn with_threads(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<(), Failure> + Send,
) -> Result<(), Failure> {
    match threads {
        None => f(),
        Some(0) => Err(Failure::input("--threads 0: need at least 1 thread")),
        Some(n) => {
            // More workers than cores × 4 only adds start-up time: capped, with a warning.
            let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
            let cap = 4 * cores;
            let n = if n > cap {
                warn_run(format!(
                    "--threads {n} is more than 4 × the {cores} core(s): using {cap}"
                ));
                cap
            } else {
                n
            };
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Failure::runtime(format!("cannot start {n} threads: {e}")))?
                .install(f)
        }
    }
}

/// The command line as typed (arguments quoted when they need it), with the program named
/// `launchopt`.
fn command_line() -> String {
    let quote = |a: String| {
        if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$`\\".contains(c)) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a
        }
    };
    std::iter::once("launchopt".to_string())
        .chain(
            std::env::args_os()
                .skip(1)
                .map(|a| quote(a.to_string_lossy().into_owned())),
        )
        .collect::<Vec<_>>()
        .join(" ")
}

/// The message of a panic raised by `print!`/`eprint!` when the terminal stream cannot be
/// written (a full disk behind `> file`, a closed descriptor), if this panic is one.
fn print_failure(payload: &(dyn std::any::Any + Send)) -> Option<String> {
    let text = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())?;
    (text.starts_with("failed printing to stdout") || text.starts_with("failed printing to stderr"))
        .then(|| text.to_string())
}

/// Run the command line. A terminal stream that cannot be written ends the run with one line
/// on stderr (when stderr still works) and exit 1 — never a panic; results asked for with
/// `--out` are written before anything is printed, so they are not lost.
pub fn run() -> ExitCode {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if print_failure(info.payload()).is_none() {
            default_hook(info);
        }
    }));
    match std::panic::catch_unwind(run_command) {
        Ok(code) => code,
        Err(payload) => match print_failure(payload.as_ref()) {
            Some(message) => {
                use std::io::Write as _;
                let _ = writeln!(
                    std::io::stderr(),
                    "error: {}",
                    text::terminal_safe(&message)
                );
                ExitCode::from(1)
            }
            None => std::panic::resume_unwind(payload),
        },
    }
}

fn run_command() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sweep {
            problem,
            param,
            from,
            to,
            step,
            measure,
            robust,
            out,
            csv,
            threads,
            set,
        } => with_threads(threads, || {
            sweep::run(sweep::Args {
                problem: &problem,
                param: &param,
                from,
                to,
                step,
                measure: measure.as_deref(),
                robust: robust.as_deref(),
                json: out.as_deref(),
                csv: csv.as_deref(),
                sets: &set,
            })
        }),
        Command::Solve {
            problem,
            out,
            seed,
            threads,
            set,
        } => with_threads(threads, || solve::run(&problem, out.as_deref(), seed, &set)),
        Command::Trade {
            problem,
            x,
            y,
            from,
            to,
            step,
            measure,
            robust,
            out,
            threads,
            set,
        } => with_threads(threads, || {
            trade::run(trade::Args {
                problem: &problem,
                x: &x,
                y: &y,
                from: &from,
                to: &to,
                step: &step,
                measure: measure.as_deref(),
                robust: robust.as_deref(),
                out: out.as_deref(),
                sets: &set,
                command: command_line(),
            })
        }),
        Command::Linearize { problem, out, set } => linearize::run(&problem, out.as_deref(), &set),
        Command::Montecarlo {
            problem,
            n,
            out,
            target_ci,
            batch,
            shard,
            bootstrap,
            threads,
            set,
            versus,
        } => with_threads(threads, || {
            montecarlo::run(montecarlo::Args {
                versus: &versus,
                problem: &problem,
                n,
                out: out.as_deref(),
                target_ci,
                batch,
                shard: shard.as_deref(),
                bootstrap,
                sets: &set,
            })
        }),
        Command::Merge { dir, shards } => montecarlo::merge_run(&dir, &shards),
        Command::Simulate {
            problem,
            out,
            csv,
            rigid,
            nominal,
            set,
        } => simulate::run(
            &problem,
            out.as_deref(),
            csv.as_deref(),
            rigid,
            nominal,
            &set,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "error: {}",
                text::terminal_safe(&f.message)
            );
            ExitCode::from(f.code)
        }
    }
}

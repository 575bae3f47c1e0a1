//! `launchopt montecarlo` (and `launchopt merge`): the dispersion of a lot of rockets at the end
//! condition, from the problem's launcher and its rigid reference, with shards for a cluster.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use super::progress::Progress;

use super::{load, run_warnings, stop_flag, Failure};
use crate::analysis::montecarlo::shard::{block, merge, ShardFile};
use crate::analysis::montecarlo::{
    cep_ratio, Bootstrap, Interval, MonteCarlo, MonteCarloResult, ReferenceInputs, SampleRecord,
    Sides,
};
use crate::model::dispersion::Estimator;
use crate::problem::tables::dispersion::MAX_SAMPLES;
use crate::report::montecarlo::{files, write_dir};

pub struct Args<'a> {
    pub problem: &'a Path,
    pub n: Option<u64>,
    pub out: Option<&'a Path>,
    pub target_ci: Option<f64>,
    pub batch: u64,
    pub shard: Option<&'a str>,
    pub bootstrap: u64,
    pub sets: &'a [String],
    /// `--versus` overrides: the variant flown in place of the rigid reference.
    pub versus: &'a [String],
}

/// `k/N` with 0 ≤ k < N.
fn parse_shard(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || {
        Failure::input(format!(
            "--shard {s}: expected k/N with 0 ≤ k < N (e.g. --shard 3/8; Slurm: --shard $SLURM_ARRAY_TASK_ID/N)"
        ))
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n || n > 100_000 {
        return Err(bad());
    }
    Ok((k, n))
}

fn progress_bar(n: usize) -> Progress {
    Progress::new(
        "montecarlo",
        "samples",
        Some(n as u64),
        "{bar:40} {pos}/{len} samples  {elapsed_precise} (eta {eta})  {msg}",
    )
}

fn interval_text(i: &Option<Interval>, b: &str) -> String {
    match i {
        Some(i) => format!("{:.3} [{:.3}, {:.3}]", i.value, i.low, i.high),
        None => format!("— ({b} value zero)"),
    }
}

pub(super) fn print_summary(r: &MonteCarloResult) {
    let id = &r.identity;
    println!(
        "{}: {} samples ({} flown, {} failed), {} round(s) each, end {}; seed {}",
        id.problem,
        r.samples_done,
        r.samples_flown,
        r.failures.len(),
        id.rounds_per_sample,
        id.end,
        id.seed
    );
    match id.nominal.reference_range_m {
        Some(v) => println!(
            "  nominal range {:.1} m (the variant's {v:.1} m)",
            id.nominal.range_m
        ),
        None => println!("  nominal range {:.1} m", id.nominal.range_m),
    }
    if id.rigid_is_compliant {
        println!(
            "  the problem's launcher is already rigid: {}",
            crate::report::montecarlo::ALREADY_RIGID
        );
    }
    println!(
        "  {}",
        crate::report::montecarlo::estimator_text(r).replace(". ", ".\n  ")
    );
    let sides = id.sides();
    let (c, g) = (id.nominal.compliant_m, id.nominal.rigid_m);
    match &id.versus {
        None => println!(
            "  launcher mean jump (perfect rockets, compliant − rigid nominal point): range {:+.2} m, deflection {:+.2} m (boresight / firing-table correction; the CEP about the aim includes it)",
            c[0] - g[0],
            c[1] - g[1]
        ),
        Some(v) => println!(
            "  versus {}: every sample flown on the problem and on this variant with the same draws (in place of the rigid reference); nominal point, base − variant: range {:+.2} m, deflection {:+.2} m; each side's CEP about the aim is about its own rigid nominal point",
            v.overrides.join(", "),
            c[0] - g[0],
            c[1] - g[1]
        ),
    }
    let width = sides
        .a_long
        .chars()
        .count()
        .max(sides.b_long.chars().count());
    let ranges = id.nominal.ranges();
    for ((name, p), range) in [(&sides.a_long, &r.compliant), (&sides.b_long, &r.rigid)]
        .into_iter()
        .zip(ranges)
    {
        let name = format!("{name:<width$}");
        let s = &p.stats;
        println!(
            "  {name}: CEP {:.2} m [{:.2}, {:.2}] ({:.3} {})   CEP about the aim {:.2} m [{:.2}, {:.2}]   σ range {:.2} m   σ deflection {:.2} m   MPI bias (range, deflection) {:+.2}, {:+.2} m",
            s.cep_m,
            p.intervals.cep.low,
            p.intervals.cep.high,
            id.angle_unit.per_rad() * s.cep_m / range.max(f64::MIN_POSITIVE),
            id.angle_unit.label(),
            s.cep_aim_m,
            p.intervals.cep_aim.low,
            p.intervals.cep_aim.high,
            s.sigma_range_m,
            s.sigma_deflection_m,
            s.bias_m[0],
            s.bias_m[1]
        );
    }
    let t = |i: &Option<Interval>| interval_text(i, sides.b);
    println!(
        "  {} / {}: CEP {} (paired; unpaired {})   CEP about the aim {}   σ range {}   σ deflection {}",
        sides.a,
        sides.b,
        t(&r.ratio.cep),
        t(&r.ratio.cep_unpaired),
        t(&r.ratio.cep_aim),
        t(&r.ratio.sigma_range),
        t(&r.ratio.sigma_deflection)
    );
    if let Some(b) = &r.budget {
        print_budget(b, &sides);
    }
    for f in r.failures.iter().take(5) {
        println!("  failed sample {} ({}): {}", f.index, f.launcher, f.reason);
    }
    if r.failures.len() > 5 {
        println!(
            "  … {} more failures (see montecarlo.json)",
            r.failures.len() - 5
        );
    }
}

/// The error budget as a terminal table.
fn print_budget(b: &crate::analysis::montecarlo::Budget, sides: &Sides) {
    let (a, c) = (sides.a, sides.b);
    println!("  error budget (share of σ²; ratio: the source's σ {a} / {c}):");
    println!(
        "    {:<46} {:>24} {:>24} {:>6} {:>24} {:>24} {:>6}",
        "source",
        format!("range, {a}"),
        format!("range, {c}"),
        "ratio",
        format!("deflection, {a}"),
        format!("deflection, {c}"),
        "ratio"
    );
    for r in crate::report::montecarlo::budget_rows(b) {
        println!(
            "    {:<46} {:>24} {:>24} {:>6} {:>24} {:>24} {:>6}",
            r[0], r[1], r[2], r[3], r[4], r[5], r[6]
        );
    }
    if !b.no_effect.is_empty() {
        println!(
            "    no effect on either launcher (zero Jacobian column): {}",
            b.no_effect.join(", ")
        );
    }
}

/// The run's linear map into its identity: the error budget's (a failed Jacobian flight leaves
/// the plain estimator without a budget, with a warning) and the control variate's surrogate
/// (for which it is an error naming the flight).
pub(super) fn identity_with_linear(
    mc: &MonteCarlo,
    identity: &mut crate::analysis::montecarlo::RunIdentity,
) -> Result<(), Failure> {
    if mc.input_space().is_empty() {
        return Ok(());
    }
    let cv = mc.spec().estimator == Estimator::ControlVariate;
    // The plain estimator's budget is a by-product: formed when its 2p + 1 flights a launcher
    // cost no more than the run's own samples.
    let p = mc.input_space().len();
    if !cv && 2 * p + 1 > identity.samples {
        warn(identity, format!(
            "no error budget: its linear map needs {} flights a launcher ({p} drawn inputs), more than the run's {} samples (give more samples, or dispersion.estimator = \"control_variate\", which needs the map)",
            2 * p + 1,
            identity.samples
        ));
        return Ok(());
    }
    let refs = cv.then(|| ReferenceInputs::new(mc.spec(), &mc.input_space()));
    match mc.linear_model(refs.as_ref()) {
        Ok(l) => identity.linear = Some(l),
        Err(e) if cv => return Err(e.into()),
        Err(e) => warn(
            identity,
            format!("no error budget: the linear map could not be formed ({e})"),
        ),
    }
    Ok(())
}

/// A warning on the terminal and in the run's outputs.
fn warn(identity: &mut crate::analysis::montecarlo::RunIdentity, w: String) {
    eprintln!("warning: {}", super::text::terminal_safe(&w));
    identity.warnings.push(w);
}

/// The exit status of a finished run: interrupted 130, too many failures or nothing flown 1.
fn status(r: &MonteCarloResult) -> Result<(), Failure> {
    if r.interrupted {
        return Err(Failure {
            code: 130,
            message: format!(
                "interrupted after {} of {} samples (the result covers those)",
                r.samples_done, r.identity.samples
            ),
        });
    }
    if r.rounds_flown == 0 {
        return Err(Failure::runtime(
            "no sample could be flown on both launchers (see the failures)",
        ));
    }
    if r.too_many_failures {
        return Err(Failure::runtime(format!(
            "{} of {} samples failed, more than dispersion.max_failure_fraction = {}",
            r.failures.len(),
            r.samples_done,
            r.identity.max_failure_fraction
        )));
    }
    Ok(())
}

fn write_result(
    out: Option<&Path>,
    result: &MonteCarloResult,
    records: &[SampleRecord],
) -> Result<(), Failure> {
    if let Some(dir) = out {
        let set = files(
            result,
            &result.identity.dispersion,
            records,
            &result.identity.description,
        )?;
        for p in write_dir(dir, set)? {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Fly samples 0 … n − 1, or with `--target-ci` fixed batches from sample 0 until the paired
/// CEP ratio's relative half-width is below the target (which samples are flown is a function
/// of the target alone, so the result is as deterministic as a fixed `--n`).
fn fly_samples(
    mc: &MonteCarlo,
    a: &Args<'_>,
    n: usize,
    stop: &std::sync::atomic::AtomicBool,
    bar: &Progress,
    bootstrap: &Bootstrap,
) -> Result<Vec<SampleRecord>, Failure> {
    let tick = || bar.inc();
    let mut records: Vec<SampleRecord> = Vec::new();
    match a.target_ci {
        None => records = mc.run(0..n, stop, &tick),
        Some(_) if mc.spec().estimator != Estimator::Plain || !mc.spec().sampling.is_random() => {
            return Err(Failure::input(
                "--target-ci stops on the plain estimator's bootstrap interval over random draws; with dispersion.estimator = \"control_variate\" or dispersion.sampling = \"sobol\" give --n (reports/estimators.md: how many samples reach a given precision)",
            ));
        }
        Some(rel) => {
            if !(rel.is_finite() && rel > 0.0 && rel < 1.0) {
                return Err(Failure::input(format!(
                    "--target-ci {rel}: outside the allowed range (0, 1) (the relative half-width of the CEP ratio's interval)"
                )));
            }
            if a.batch == 0 {
                return Err(Failure::input(
                    "--batch 0: need at least 1 sample per batch",
                ));
            }
            // Batches of fixed size from sample 0: which samples are flown is a function of
            // the target alone, so the result is as deterministic as a fixed --n.
            let batch = a.batch as usize;
            while records.len() < n && !stop.load(Ordering::Relaxed) {
                let lo = records.len();
                let hi = (lo + batch).min(n);
                let got = mc.run(lo..hi, stop, &tick);
                let complete = got.len() == hi - lo;
                records.extend(got);
                if !complete {
                    break;
                }
                if let Some(i) = cep_ratio(&records, &mc.nominal(), bootstrap) {
                    let hw = i.relative_half_width();
                    bar.bar().set_message(format!(
                        "CEP ratio {:.3} ± {:.1} %",
                        i.value,
                        100.0 * hw
                    ));
                    if hw < rel {
                        break;
                    }
                }
            }
        }
    }
    Ok(records)
}

/// The run of the problem as loaded: against its rigid reference, or with `--versus` against
/// the variant (the problem's `--set` overrides, then the `--versus` ones).
fn montecarlo_of(study: &crate::study::Study, a: &Args<'_>) -> Result<MonteCarlo, Failure> {
    if a.versus.is_empty() {
        Ok(MonteCarlo::new(&study.doc)?)
    } else {
        // The variant: the problem as run (its --set overrides), then the --versus ones.
        let all: Vec<String> = a.sets.iter().chain(a.versus).cloned().collect();
        let variant = load(a.problem, &all).map_err(|e| {
            // The key at fault was given as --versus, not --set.
            let message = a.versus.iter().fold(e.message, |m, v| {
                let key = v.split('=').next().unwrap_or(v);
                m.replace(&format!("--set {key}="), &format!("--versus {key}="))
            });
            Failure {
                message: format!(
                    "the variant (--versus {}): {message}",
                    a.versus.join(" --versus ")
                ),
                ..e
            }
        })?;
        Ok(MonteCarlo::versus(
            &study.doc,
            &variant.doc,
            a.versus.to_vec(),
        )?)
    }
}

pub fn run(a: Args<'_>) -> Result<(), Failure> {
    // The output (a shard file or a directory) must not be an input of the run.
    super::check_output_paths(a.problem, &[], &[("--out", a.out)])?;
    let study = load(a.problem, a.sets)?;
    let mc = montecarlo_of(&study, &a)?;
    let n = a.n.unwrap_or(mc.spec().samples as u64);
    if n == 0 || n > MAX_SAMPLES {
        return Err(Failure::input(format!(
            "--n {n}: outside the allowed range [1, {MAX_SAMPLES}]"
        )));
    }
    let n = n as usize;
    if !(1..=100_000).contains(&a.bootstrap) {
        return Err(Failure::input(format!(
            "--bootstrap {}: outside the allowed range [1, 100000]",
            a.bootstrap
        )));
    }
    // The count is checked where it came from: --n, or the problem's dispersion.samples.
    let from = if a.n.is_some() {
        "--n"
    } else {
        "dispersion.samples"
    };
    mc.spec().check_samples(n, from).map_err(Failure::input)?;
    let bootstrap = Bootstrap {
        replicates: a.bootstrap as usize,
        seed: mc.spec().seed,
        ..Bootstrap::default()
    };
    let mut identity = mc.identity(n, bootstrap);
    if let Some(w) = mc.spec().sampling_warning(n) {
        eprintln!("warning: {}", super::text::terminal_safe(&w));
        identity.warnings.push(w);
    }
    // The linear map (2p flights a launcher): the error budget's, and with the control
    // variate the surrogate with its reference sample.
    identity_with_linear(&mc, &mut identity)?;
    let bootstrap = identity.bootstrap;
    let stop = stop_flag();

    if let Some(s) = a.shard {
        let (k, shards) = parse_shard(s)?;
        if a.target_ci.is_some() {
            return Err(Failure::input(
                "--target-ci cannot be split into shards (how many samples it needs is known only as it runs); give --n",
            ));
        }
        let path = a
            .out
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from(format!("montecarlo-shard-{k}-of-{shards}.json")));
        // Fail before flying, not after: the shard file's directory must exist.
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            if !parent.is_dir() {
                return Err(Failure::input(format!(
                    "--out {}: the directory {} does not exist (create it first: mkdir -p {})",
                    path.display(),
                    parent.display(),
                    parent.display()
                )));
            }
        }
        let range = block(n, k, shards);
        let bar = progress_bar(range.len());
        let records = mc.run(range, &stop, &|| bar.inc());
        bar.finish_and_clear();
        let shard = ShardFile::new(identity, k, shards, records);
        let mut warnings = shard.identity.warnings.clone();
        warnings.extend(run_warnings());
        let json = crate::report::json_compact_with_warnings(&shard, &warnings)
            .map_err(|e| Failure::runtime(format!("cannot serialise the shard: {e}")))?;
        crate::report::atomic::write(&path, &json)
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))?;
        println!(
            "shard {k} of {shards}: samples {}..{} ({} flown) → {}",
            shard.first,
            shard.end,
            shard.records.len(),
            path.display()
        );
        if shard.interrupted {
            return Err(Failure {
                code: 130,
                message: format!(
                    "interrupted after {} of the shard's {} samples: the shard file is marked incomplete and cannot be merged",
                    shard.records.len(),
                    shard.end - shard.first
                ),
            });
        }
        return Ok(());
    }

    let bar = progress_bar(n);
    let records = fly_samples(&mc, &a, n, &stop, &bar, &bootstrap)?;
    bar.finish_and_clear();
    let interrupted = records.len() < n && stop.load(Ordering::Relaxed);
    let mut result = MonteCarloResult::of(identity, &records, interrupted);
    let reached = a.target_ci.map(|rel| {
        (
            rel,
            result
                .ratio
                .cep
                .as_ref()
                .filter(|i| i.relative_half_width() < rel)
                .map(|i| i.relative_half_width()),
        )
    });
    let missed = match reached {
        Some((rel, None)) if !interrupted => Some(format!(
            "--target-ci {rel} not reached within --n {n} samples"
        )),
        _ => None,
    };
    // The run's own warnings join the problem's in montecarlo.json.
    result.identity.warnings.extend(run_warnings());
    result.identity.warnings.extend(missed.iter().cloned());
    // A failed run (too many samples failed, none flown) writes nothing; an interrupted one
    // writes what it has.
    let st = status(&result);
    if st.is_ok() || result.interrupted {
        write_result(a.out, &result, &records)?;
    }
    print_summary(&result);
    if let Some((rel, Some(w))) = reached {
        println!(
            "  target reached: CEP ratio half-width {:.2} % < {:.2} % after {} samples",
            100.0 * w,
            100.0 * rel,
            result.samples_done
        );
    }
    if let Some(m) = missed {
        eprintln!("warning: {}", super::text::terminal_safe(&m));
    }
    st
}

/// The first number of a JSON value that no flight produces (non-finite, or |x| ≥ 1e12).
fn first_implausible(v: &serde_json::Value) -> Option<f64> {
    match v {
        serde_json::Value::Number(n) => n.as_f64().filter(|x| !x.is_finite() || x.abs() >= 1e12),
        serde_json::Value::Array(a) => a.iter().find_map(first_implausible),
        serde_json::Value::Object(o) => o.values().find_map(first_implausible),
        _ => None,
    }
}

/// `launchopt merge DIR SHARD…`.
pub fn merge_run(dir: &Path, shards: &[PathBuf]) -> Result<(), Failure> {
    let out = super::resolved(dir);
    if let Some(s) = shards.iter().find(|s| super::resolved(s) == out) {
        return Err(Failure::input(format!(
            "{}: is a shard file of this merge; give the output directory another path",
            s.display()
        )));
    }
    let mut files_in = Vec::with_capacity(shards.len());
    for p in shards {
        let bytes = std::fs::read(p).map_err(|e| {
            Failure::input(format!("{}: cannot read the shard file: {e}", p.display()))
        })?;
        let shard: ShardFile = serde_json::from_slice(&bytes).map_err(|e| {
            Failure::input(format!(
                "{}: not a launchopt Monte Carlo shard file ({e})",
                p.display()
            ))
        })?;
        // The estimator's settings and the linear map must be ones this program writes.
        let id = &shard.identity;
        if let crate::model::dispersion::Sampling::Sobol { scrambles } = id.dispersion.sampling {
            let (lo, hi) = crate::problem::tables::dispersion::SCRAMBLES_RANGE;
            if !(lo as usize..=hi as usize).contains(&scrambles) {
                return Err(Failure::input(format!(
                    "{}: dispersion.scrambles = {scrambles} is outside the allowed range [{lo}, {hi}]: the shard file is damaged",
                    p.display()
                )));
            }
        }
        if let Some(l) = id
            .linear
            .as_ref()
            .filter(|l| !l.is_consistent(id.rounds_per_sample))
        {
            return Err(Failure::input(format!(
                "{}: its linear map's shapes disagree ({} inputs, {} rounds per sample): the shard file is damaged",
                p.display(),
                l.inputs.len(),
                id.rounds_per_sample
            )));
        }
        // A shard written by this program holds finite values of physical size; one edited or
        // damaged is refused, not merged into statistics that overflow.
        for (i, r) in shard.records.iter().enumerate() {
            let v = serde_json::to_value(r).unwrap_or(serde_json::Value::Null);
            if let Some(x) = first_implausible(&v) {
                return Err(Failure::input(format!(
                    "{}: record {i} holds {x:e}, not a value a flight produces (|x| < 1e12): the shard file is damaged",
                    p.display()
                )));
            }
        }
        files_in.push((p.display().to_string(), shard));
    }
    let (identity, records) = merge(files_in).map_err(|e| Failure::input(e.to_string()))?;
    let result = MonteCarloResult::of(identity, &records, false);
    let st = status(&result);
    if st.is_ok() {
        write_result(Some(dir), &result, &records)?;
    }
    for w in &result.identity.warnings {
        eprintln!("warning: {}", super::text::terminal_safe(w));
    }
    print_summary(&result);
    st
}

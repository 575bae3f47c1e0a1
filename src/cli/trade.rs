//! `launchopt trade`: the design objective on a grid of two problem keys, with the heat map of
//! the ratio to the rigid reference and the Pareto fronts (docs/design.md §1.7).

use std::path::Path;

use super::progress::Progress;

use super::{load, stop_flag, warnings_of, Failure};
use crate::analysis::direction::Robust;
use crate::analysis::measure::{Dispersion, UnknownName};
use crate::analysis::sweep::grid;
use crate::problem::AngleUnit;
use crate::report::montecarlo::write_dir;
use crate::report::trade::files;
use crate::study::buildsheet::sig;
use crate::study::trade::{objective, trade, Trade, TradeAxis, TradeSettings};

pub struct Args<'a> {
    pub problem: &'a Path,
    pub x: &'a str,
    pub y: &'a str,
    pub from: &'a [f64],
    pub to: &'a [f64],
    pub step: &'a [f64],
    pub measure: Option<&'a str>,
    pub robust: Option<&'a str>,
    pub out: Option<&'a Path>,
    pub sets: &'a [String],
    /// The command line, for the report's "regenerate with".
    pub command: String,
}

fn axis(key: &str, which: &str, k: usize, a: &Args<'_>) -> Result<TradeAxis, Failure> {
    let need = |name: &str, v: &[f64]| {
        if v.len() != 2 {
            Err(Failure::input(format!(
                "--{name}: given {} time(s); give it twice, first for --x, then for --y (e.g. --x K --from 1 --to 9 --step 1 --y L --from 10 --to 50 --step 10)",
                v.len()
            )))
        } else {
            Ok(())
        }
    };
    need("from", a.from)?;
    need("to", a.to)?;
    need("step", a.step)?;
    let values = grid(a.from[k], a.to[k], a.step[k])
        .map_err(|e| Failure::input(format!("{which} {key}: {e}")))?;
    Ok(TradeAxis {
        key: key.to_string(),
        values,
    })
}

pub fn run(a: Args<'_>) -> Result<(), Failure> {
    super::check_output_paths(a.problem, &[], &[("--out", a.out)])?;
    let study = load(a.problem, a.sets)?;
    let x = axis(a.x, "--x", 0, &a)?;
    let y = axis(a.y, "--y", 1, &a)?;
    let settings = TradeSettings {
        objective: a
            .measure
            .map(|m| {
                m.parse::<Dispersion>()
                    .map_err(|e: UnknownName| Failure::input(format!("--measure {}", e.0)))
            })
            .transpose()?,
        robust: a
            .robust
            .map(|r| {
                r.parse::<Robust>()
                    .map_err(|e: UnknownName| Failure::input(format!("--robust {}", e.0)))
            })
            .transpose()?,
    };
    if let Some(dir) = a.out.filter(|d| d.exists() && !d.is_dir()) {
        return Err(Failure::input(format!(
            "--out {}: is a file; the trade writes a directory of outputs",
            dir.display()
        )));
    }
    let stop = stop_flag();
    let obj = objective(&study, &x, &y, &settings).map_err(|e| axis_field(e, &x, &y))?;
    let au = study.problem.report.angle_unit;
    let n = x.values.len() * y.values.len();
    let bar = Progress::new(
        "trade",
        "designs",
        Some(n as u64),
        "{bar:40} {pos}/{len} designs  {elapsed_precise} (eta {eta})",
    );
    let t = trade(&obj, x, y, &stop, &|| bar.inc());
    bar.finish_and_clear();
    let cautions = cautions(&t);
    // A grid with no design flown is a failure, and writes nothing.
    // The grid is the user's: a grid of which no design can fly is an input error.
    if !t.interrupted && t.points.iter().all(|p| p.failure.is_some()) {
        return Err(Failure::input(format!(
            "--x {} / --y {}: no design of the grid could be evaluated (first: {})",
            t.x.key,
            t.y.key,
            t.points
                .first()
                .and_then(|p| p.failure.clone())
                .unwrap_or_default()
        )));
    }
    if let Some(dir) = a.out {
        let mut warnings = warnings_of(&study);
        warnings.extend(cautions.iter().cloned());
        let set = files(&t, &a.command, au, &warnings)?;
        for p in write_dir(dir, set)? {
            println!("wrote {}", p.display());
        }
    }
    print_summary(study.name(), &t, au);
    for c in cautions {
        eprintln!("warning: {}", super::text::terminal_safe(&c));
    }
    // A stop after the last design leaves a complete trade (marked so in trade.json).
    if t.interrupted {
        let done = t
            .points
            .iter()
            .filter(|p| p.failure.as_deref() != Some("interrupted"))
            .count();
        return Err(Failure {
            code: 130,
            message: format!(
                "interrupted after {done} of {n} designs (the designs not flown are marked \"interrupted\"; \"interrupted\": true in trade.json)"
            ),
        });
    }
    Ok(())
}

/// An objective error that names the design variable behind an axis says `--x` / `--y`.
fn axis_field(e: crate::study::StudyError, x: &TradeAxis, y: &TradeAxis) -> Failure {
    let f = Failure::from(e);
    let message = f
        .message
        .replace("design.variable[0].min", &format!("--x {} (from)", x.key))
        .replace("design.variable[0].max", &format!("--x {} (to)", x.key))
        .replace("design.variable[0].key", &format!("--x {}", x.key))
        .replace("design.variable[1].min", &format!("--y {} (from)", y.key))
        .replace("design.variable[1].max", &format!("--y {} (to)", y.key))
        .replace("design.variable[1].key", &format!("--y {}", y.key));
    Failure { message, ..f }
}

fn print_summary(name: &str, t: &Trade, au: AngleUnit) {
    let (scale, shown) = au.show(t.objective.unit());
    println!(
        "{name}: trade of {} ({} values) × {} ({} values), {} design(s)",
        t.x.key,
        t.x.values.len(),
        t.y.key,
        t.y.values.len(),
        t.points.len()
    );
    println!(
        "  objective {} (robust: {}), rigid reference {} {shown}",
        t.objective.name(),
        t.robust.name(),
        sig(t.reference.measure * scale, 4)
    );
    let (failed, favourable) = (t.failed(), t.favourable());
    println!(
        "  favourable (ratio < 1): {favourable} of {} designs; failed: {failed}",
        t.points.len()
    );
    if t.soft() > 0 {
        println!(
            "  soft: {} designs sag more than {:.0} mrad under the rockets' weight at ignition (marked soft* on the Pareto fronts of trade.md; static_sag_rad in trade.csv)",
            t.soft(),
            1e3 * crate::sim::SAG_WARNING_RAD
        );
    }
    if let Some(b) = t.best {
        let p = &t.points[b];
        println!(
            "  best: {} = {}, {} = {}: {} {shown}, ratio {}{}",
            t.x.key,
            sig(p.x, 4),
            t.y.key,
            sig(p.y, 4),
            p.measure.map_or("—".into(), |m| sig(m * scale, 4)),
            p.ratio.map_or("—".into(), |r| sig(r, 3)),
            if p.feasible {
                ""
            } else {
                " (no design meets the constraints)"
            }
        );
        if let Some(d) = &p.deviation {
            println!(
                "        Δψ_w {} {l}, Δγ {} {l} at the file's imperfection direction",
                sig(d.d_psi_w_rad * au.per_rad(), 4),
                sig(d.d_gamma_rad * au.per_rad(), 4),
                l = au.label()
            );
        }
    }
    println!(
        "  Pareto fronts: {} designs against stiffness, {} against launcher deflection",
        t.pareto_stiffness.len(),
        t.pareto_deflection.len()
    );
}

/// The trade's own warnings (printed after its summary, and carried into trade.json).
fn cautions(t: &Trade) -> Vec<String> {
    let mut v = Vec::new();
    if let Some((ex, ey)) = t.best_on_edge().filter(|e| e.0 || e.1) {
        let keys: Vec<&str> = [(ex, t.x.key.as_str()), (ey, t.y.key.as_str())]
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, k)| *k)
            .collect();
        v.push(format!(
            "the best design lies on the grid's edge in {}: a better one may lie beyond it",
            keys.join(" and ")
        ));
    }
    let failed = t
        .points
        .iter()
        .filter(|p| p.failure.as_deref().is_some_and(|f| f != "interrupted"))
        .count();
    if let Some(f) = t
        .points
        .iter()
        .filter_map(|p| p.failure.as_ref())
        .find(|f| *f != "interrupted")
    {
        v.push(format!(
            "{failed} design(s) could not be evaluated (first: {f})"
        ));
    }
    v
}

//! `launchopt sweep`: one numeric key over a grid; deviations (one round) or the pattern's
//! dispersion (a salvo) against the rigid launcher.

use std::path::Path;

use super::progress::Progress;

use super::{load, warnings_of, write_outputs, Failure};
use crate::analysis::direction::Robust;
use crate::analysis::measure::{Dispersion, UnknownName};
use crate::analysis::sweep::{
    grid, sweep_until, DeviationSweep, FailedPoint, PatternSweep, Sweep, SweepSettings,
};
use crate::problem::AngleUnit;
use crate::report::sweep as out;
use crate::sim::SAG_WARNING_RAD;

pub struct Args<'a> {
    pub problem: &'a Path,
    pub param: &'a str,
    pub from: f64,
    pub to: f64,
    pub step: f64,
    pub measure: Option<&'a str>,
    pub robust: Option<&'a str>,
    pub json: Option<&'a Path>,
    pub csv: Option<&'a Path>,
    pub sets: &'a [String],
}

pub fn run(a: Args<'_>) -> Result<(), Failure> {
    super::check_output_paths(a.problem, &[("--out", a.json), ("--csv", a.csv)], &[])?;
    let study = load(a.problem, a.sets)?;
    let scenario = &study.problem.scenario;
    let several = scenario.rounds.total() > 1;
    let measure = match a.measure {
        Some(m) => m
            .parse::<Dispersion>()
            .map_err(|e: UnknownName| Failure::input(format!("--measure {}", e.0)))?,
        None if several => Dispersion::default_for(scenario),
        None => Dispersion::Deviation(study.analysis.measure),
    };
    let robust = match a.robust {
        None if several => Robust::None,
        None => study.analysis.robust,
        Some(_) if several => {
            return Err(Failure::input(
                "--robust applies to one rocket's deviation; a salvo's rounds draw their own imperfections",
            ))
        }
        Some(r) => r
            .parse()
            .map_err(|e: UnknownName| Failure::input(format!("--robust {}", e.0)))?,
    };
    let values = grid(a.from, a.to, a.step)?;
    // Check the key once up front so a typo fails before any flight, and that it changes
    // the scenario at all (a salvo key on a one-round problem does not).
    let at = |x: f64| {
        study
            .doc
            .with(a.param, x)
            .and_then(|d| d.validate())
            .map_err(|e| {
                let msg = if e.errors().len() == 1 && e.field_name() == a.param {
                    e.message()
                        .strip_prefix(&format!("{}: ", study.doc.source()))
                        .unwrap_or(e.message())
                        .to_string()
                } else {
                    e.to_string()
                };
                Failure::input(format!("--param {}: {msg}", a.param))
            })
    };
    let first = at(values[0])?;
    if let Some(&last) = values.last().filter(|_| values.len() > 1) {
        if at(last)?.scenario == first.scenario {
            return Err(Failure::input(format!(
                "--param {}: values {} to {last} give the same scenario (the key has no effect in this problem)",
                a.param, values[0]
            )));
        }
    }
    let bar = Progress::new(
        "sweep",
        "points",
        Some(values.len() as u64),
        "{bar:40} {pos}/{len} points  {elapsed_precise} (eta {eta})",
    );
    let tick = || bar.inc();
    let settings = SweepSettings {
        measure,
        robust,
        directions: study.analysis.directions,
    };
    let stop = super::stop_flag();
    let result = sweep_until(&study.doc, a.param, &values, settings, &tick, &stop)?;
    bar.finish_and_clear();
    let interrupted = match &result {
        Sweep::Deviation(d) => d.interrupted,
        Sweep::Pattern(p) => p.interrupted,
    };
    let json_text = a
        .json
        .map(|_| out::to_json(&result, &warnings_of(&study)))
        .transpose()?;
    let csv_text = a.csv.map(|_| out::to_csv(&result)).transpose()?;
    // Results first, then the terminal: a terminal that cannot be written loses nothing.
    write_outputs(&[(a.json, json_text), (a.csv, csv_text)])?;
    let au = study.problem.report.angle_unit;
    match &result {
        Sweep::Deviation(d) => print_deviations(study.name(), d, &result, au),
        Sweep::Pattern(p) => print_pattern(p, au),
    }
    if interrupted {
        return Err(Failure {
            code: 130,
            message: format!(
                "interrupted: the sweep covers the {} points finished (marked \"interrupted\": true in the JSON)",
                match &result {
                    Sweep::Deviation(d) => d.points.len(),
                    Sweep::Pattern(p) => p.points.len(),
                }
            ),
        });
    }
    Ok(())
}

fn print_deviations(name: &str, s: &DeviationSweep, sweep: &Sweep, au: AngleUnit) {
    let (k, l) = (au.per_rad(), au.label());
    println!(
        "{name}{}: sweep of {} ({} points), measure {} (robust: {})",
        if s.interrupted { " (INTERRUPTED)" } else { "" },
        s.param,
        s.points.len(),
        s.measure.name(),
        s.robust.name()
    );
    let r = &s.rigid;
    println!(
        "  rigid launcher: d_psi_w {:+.4} {l}  d_gamma {:+.4} {l}  d_y {:+.3} m  d_z {:+.3} m",
        k * r.d_psi_w_rad,
        k * r.d_gamma_rad,
        r.d_y_m,
        r.d_z_m
    );
    let ground = s.points.iter().any(|p| p.d_range_m.is_some());
    let (extra_head, extra_rigid) = if ground {
        (
            format!(" {:>11} {:>11}", "d_range m", "d_defl m"),
            format!(
                "  d_range {:+.3} m  d_deflection {:+.3} m",
                r.d_range_m, r.d_deflection_m
            ),
        )
    } else {
        (String::new(), String::new())
    };
    if ground {
        println!("  rigid launcher on the ground plane:{extra_rigid}");
    }
    println!(
        "  {:>12} {:>13} {:>13} {:>10} {:>10}{extra_head} {:>8}",
        "value",
        format!("d_psi_w {l}"),
        format!("d_gamma {l}"),
        "d_y m",
        "d_z m",
        "ratio"
    );
    for p in &s.points {
        let extra = match (p.d_range_m, p.d_deflection_m) {
            (Some(a), Some(b)) => format!(" {a:>+11.3} {b:>+11.3}"),
            _ => String::new(),
        };
        println!(
            "  {:>12.5} {:>+13.4} {:>+13.4} {:>+10.3} {:>+10.3}{extra} {:>8}{}",
            p.value,
            k * p.d_psi_w_rad,
            k * p.d_gamma_rad,
            p.d_y_m,
            p.d_z_m,
            ratio_text(p.ratio),
            sag_mark(p.static_sag_rad)
        );
    }
    print_failed_and_soft(
        &s.failed,
        s.points.iter().map(|p| (p.value, p.static_sag_rad)),
    );
    print_bands(sweep);
    if s.measure == crate::analysis::measure::Measure::PsiW && s.robust == Robust::None {
        println!("  (psi_w for the file's imperfection direction is Cochran's single-plane Fig. 16 reading; --measure angular --robust shortcut is the direction-robust combined measure solve optimises by default)");
    }
}

/// The mark of a point whose launcher sags more than [`SAG_WARNING_RAD`] under the rockets'
/// weight.
fn sag_mark(sag_rad: f64) -> &'static str {
    if sag_rad > SAG_WARNING_RAD {
        "  soft*"
    } else {
        ""
    }
}

/// The points that could not be flown, and the note on the soft ones (marked "soft*").
fn print_failed_and_soft(failed: &[FailedPoint], sags: impl Iterator<Item = (f64, f64)>) {
    for f in failed {
        println!("  {:>12.5} failed: {}", f.value, f.reason);
    }
    let soft: Vec<(f64, f64)> = sags.filter(|(_, s)| *s > SAG_WARNING_RAD).collect();
    if let Some((_, worst)) = soft.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)) {
        println!(
            "  soft*: {} point(s) sag more than {:.0} mrad under the rockets' weight at ignition (up to {:.0} mrad, {:.1}°): the rocket starts visibly off its laid elevation and the launcher's linear, small-angle model is stretched; a stiffer launcher (frequency, inertia) or a laying correction is needed",
            soft.len(),
            1e3 * SAG_WARNING_RAD,
            1e3 * worst,
            worst.to_degrees()
        );
    }
}

/// A ratio as printed: "—" where it does not exist (the rigid measure is zero), as the JSON
/// omits it.
fn ratio_text(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.3}")
    } else {
        "—".to_string()
    }
}

fn print_bands(sweep: &Sweep) {
    let bands = out::favourable_bands(sweep);
    if bands.is_empty() {
        println!("  no favourable values (ratio < 1) on this grid");
    }
    for b in bands {
        println!(
            "  favourable band {} … {}: best ratio {:.3} at {}",
            b.from, b.to, b.best_ratio, b.best_value
        );
    }
}

fn print_pattern(s: &PatternSweep, au: AngleUnit) {
    let (k, l) = (au.per_rad(), au.label());
    let mrad = |x: f64| k * x;
    println!(
        "{}: sweep of {} (tube-exit spreads, {l} and {l}/s; ratio of {} to the rigid launcher)",
        s.problem,
        s.param,
        s.measure.name()
    );
    println!(
        "  {:>12} {:>9} {:>9} {:>10} {:>10} {:>8}",
        s.param.rsplit('.').next().unwrap_or(&s.param),
        "θ",
        "ψ",
        "θ̇",
        "ψ̇",
        "ratio"
    );
    for p in &s.points {
        let m = &p.stats.measured;
        println!(
            "  {:>12.4} {:>9.3} {:>9.3} {:>10.2} {:>10.2} {:>8}{}",
            p.value,
            mrad(m.theta.spread),
            mrad(m.psi.spread),
            mrad(m.theta_rate.spread),
            mrad(m.psi_rate.spread),
            ratio_text(p.ratio),
            sag_mark(p.static_sag_rad)
        );
    }
    print_failed_and_soft(
        &s.failed,
        s.points.iter().map(|p| (p.value, p.static_sag_rad)),
    );
    let m = &s.rigid.measured;
    println!(
        "  {:>12} {:>9.3} {:>9.3} {:>10.2} {:>10.2}",
        "rigid",
        mrad(m.theta.spread),
        mrad(m.psi.spread),
        mrad(m.theta_rate.spread),
        mrad(m.psi_rate.spread)
    );
}

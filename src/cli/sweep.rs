//! `launchopt sweep`: one numeric key over a grid, deviations vs the rigid launcher.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use super::{parse_sets, write_outputs, Failure};
use crate::analysis::deviation::Measure;
use crate::analysis::sweep::{grid, sweep, AnalysisError};
use crate::problem::{ProblemDoc, Robust};
use crate::report::sweep as out;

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

fn analysis_failure(e: AnalysisError) -> Failure {
    match e {
        AnalysisError::Point {
            source: crate::sim::trajectory::SimError::Integration { .. },
            ..
        } => Failure::runtime(e.to_string()),
        AnalysisError::Sim(crate::sim::trajectory::SimError::Integration { .. }) => {
            Failure::runtime(e.to_string())
        }
        _ => Failure::input(e.to_string()),
    }
}

pub fn run(a: Args<'_>) -> Result<(), Failure> {
    let mut doc = ProblemDoc::load(a.problem).map_err(|e| Failure::input(e.to_string()))?;
    for (k, v) in parse_sets(a.sets)? {
        doc.set(&k, v).map_err(|e| Failure::input(e.to_string()))?;
    }
    if doc.is_salvo() {
        if a.measure.is_some() || a.robust.is_some() {
            return Err(Failure::input(
                "--measure and --robust apply to single-rocket problems; a salvo sweep reports the tube-exit spreads",
            ));
        }
        return super::salvo::sweep(&doc, a.param, (a.from, a.to, a.step), a.json, a.csv);
    }
    let p = doc.validate().map_err(|e| Failure::input(e.to_string()))?;
    let measure = match a.measure {
        Some(m) => Measure::parse(m).ok_or_else(|| {
            Failure::input(format!(
                "--measure '{m}' is not a measure (allowed: psi_w, gamma, angular, lateral, y, z)"
            ))
        })?,
        None => p.analysis.measure,
    };
    let robust = match a.robust {
        None => p.analysis.robust,
        Some("none") => Robust::None,
        Some("shortcut") => Robust::Shortcut,
        Some("sampled") => Robust::Sampled,
        Some(other) => {
            return Err(Failure::input(format!(
                "--robust '{other}' is not allowed (allowed: none, shortcut, sampled)"
            )))
        }
    };
    let values = grid(a.from, a.to, a.step).map_err(|e| Failure::input(e.to_string()))?;
    // Check the key once up front so a typo fails before any flight.
    doc.with(a.param, values[0])
        .and_then(|d| d.validate())
        .map_err(|e| Failure::input(format!("--param {}: {e}", a.param)))?;
    let bar = ProgressBar::new(values.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points  {elapsed_precise} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let tick = || bar.inc(1);
    let result = sweep(
        &doc,
        a.param,
        &values,
        measure,
        robust,
        p.analysis.directions,
        &tick,
    )
    .map_err(analysis_failure)?;
    bar.finish_and_clear();
    let json_text = match a.json {
        Some(_) => Some(out::to_json(&result).map_err(Failure::runtime)?),
        None => None,
    };
    let csv_text = match a.csv {
        Some(_) => Some(out::to_csv(&result).map_err(Failure::runtime)?),
        None => None,
    };
    print_table(&p.name, &result);
    write_outputs(&[(a.json, json_text), (a.csv, csv_text)])
}

fn print_table(name: &str, s: &crate::analysis::sweep::Sweep) {
    println!(
        "{name}: sweep of {} ({} points), measure {} (robust: {})",
        s.param,
        s.points.len(),
        s.measure.name(),
        s.robust
    );
    let r = &s.rigid;
    println!(
        "  rigid launcher: d_psi_w {:+.4e} rad  d_gamma {:+.4e} rad  d_y {:+.3} m  d_z {:+.3} m",
        r.d_psi_w_rad, r.d_gamma_rad, r.d_y_m, r.d_z_m
    );
    println!(
        "  {:>12} {:>13} {:>13} {:>10} {:>10} {:>8}",
        "value", "d_psi_w rad", "d_gamma rad", "d_y m", "d_z m", "ratio"
    );
    for p in &s.points {
        println!(
            "  {:>12.5} {:>+13.4e} {:>+13.4e} {:>+10.3} {:>+10.3} {:>8.3}",
            p.value, p.d_psi_w_rad, p.d_gamma_rad, p.d_y_m, p.d_z_m, p.ratio
        );
    }
    let bands = out::favourable_bands(s);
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

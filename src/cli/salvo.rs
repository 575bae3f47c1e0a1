//! `launchopt simulate` and `launchopt sweep` on salvo problems (a `[salvo]` table): fire the
//! ripples, print the report's tube-exit statistics in mrad and mrad/s, write JSON/CSV.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use super::{write_outputs, Failure};
use crate::analysis::salvo::{fire, SalvoReport, SalvoStats};
use crate::analysis::sweep::grid;
use crate::problem::ProblemDoc;
use crate::sim::salvo::SalvoSimulator;

fn simulator(
    doc: &ProblemDoc,
    rigid: bool,
    nominal: bool,
) -> Result<(String, SalvoSimulator), Failure> {
    let p = doc
        .validate_salvo()
        .map_err(|e| Failure::input(e.to_string()))?;
    let mut salvo = p.salvo;
    if rigid {
        salvo = salvo.rigid();
    }
    if nominal {
        salvo = salvo.nominal();
    }
    let sim = SalvoSimulator::new(salvo).map_err(Failure::from)?;
    Ok((p.name, sim))
}

fn mrad(x: f64) -> f64 {
    x * 1e3
}

fn print_stats(s: &SalvoStats) {
    let m = &s.measured;
    println!(
        "  tube exit, {} rockets   spread (max−min) spread/6    std dev   | spread: reproducible  random",
        s.rockets
    );
    let (d, r) = (&s.deterministic, &s.random);
    for (label, sp, dp, rp, unit) in [
        ("pitch θ", &m.theta, &d.theta, &r.theta, "mrad"),
        ("yaw ψ", &m.psi, &d.psi, &r.psi, "mrad"),
        (
            "pitch rate θ̇",
            &m.theta_rate,
            &d.theta_rate,
            &r.theta_rate,
            "mrad/s",
        ),
        (
            "yaw rate ψ̇",
            &m.psi_rate,
            &d.psi_rate,
            &r.psi_rate,
            "mrad/s",
        ),
    ] {
        println!(
            "    {label:<16} {:>12.3} {:>10.3} {:>10.3}   | {:>19.3} {:>8.3}  {unit}",
            mrad(sp.spread),
            mrad(sp.one_sigma_estimate),
            mrad(sp.std_dev),
            mrad(dp.spread),
            mrad(rp.spread)
        );
    }
    println!("    (reproducible: the same ripple with perfect rockets; random: measured minus it, rocket by rocket)");
    if let Some(i) = &s.impact {
        println!(
            "  impact: range σ {:.2} m (spread {:.2}), deflection σ {:.2} m (spread {:.2})",
            i.range.std_dev, i.range.spread, i.deflection.std_dev, i.deflection.spread
        );
    }
}

fn csv_of(r: &SalvoReport) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "ripple",
        "firing",
        "tube",
        "ignition_s",
        "exit_after_ignition_s",
        "exit_speed_mps",
        "theta_rad",
        "psi_rad",
        "theta_rate_radps",
        "psi_rate_radps",
        "bias_theta_rad",
        "pod_frequency_after_hz",
        "impact_x_m",
        "impact_y_m",
    ])
    .map_err(|e| e.to_string())?;
    for f in &r.rockets {
        let (ix, iy) = f.impact_m.map_or((String::new(), String::new()), |p| {
            (p[0].to_string(), p[1].to_string())
        });
        w.write_record([
            f.ripple.to_string(),
            f.firing.to_string(),
            f.tube.to_string(),
            f.ignition_s.to_string(),
            f.exit_after_ignition_s.to_string(),
            f.exit_speed_mps.to_string(),
            f.measured.theta_rad.to_string(),
            f.measured.psi_rad.to_string(),
            f.measured.theta_rate_radps.to_string(),
            f.measured.psi_rate_radps.to_string(),
            f.relaxation_bias_rad[0].to_string(),
            f.pod_frequency_after_hz.to_string(),
            ix,
            iy,
        ])
        .map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}

pub fn simulate(
    doc: &ProblemDoc,
    json: Option<&Path>,
    csv: Option<&Path>,
    rigid: bool,
    nominal: bool,
) -> Result<(), Failure> {
    let (name, sim) = simulator(doc, rigid, nominal)?;
    let report = fire(&name, &sim).map_err(Failure::from)?;
    let json_text = match json {
        Some(_) => Some(
            serde_json::to_string_pretty(&report).map_err(|e| Failure::runtime(e.to_string()))?,
        ),
        None => None,
    };
    let csv_text = match csv {
        Some(_) => Some(csv_of(&report).map_err(Failure::runtime)?),
        None => None,
    };
    println!("{name}");
    println!(
        "  {} rockets x {} ripple(s), firing interval {} s",
        sim.salvo().order.len(),
        report.ripples,
        report.firing_interval_s
    );
    println!(
        "  pod frequency {:.3} Hz loaded -> {:.3} Hz after the ripple; launcher modes {:?} -> {:?} Hz",
        report.pod_frequency_loaded_hz,
        report.pod_frequency_after_hz,
        report.modes_loaded_hz.iter().map(|f| (f * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        report.modes_after_hz.iter().map(|f| (f * 1000.0).round() / 1000.0).collect::<Vec<_>>()
    );
    print_stats(&report.stats);
    write_outputs(&[(json, json_text), (csv, csv_text)])
}

#[derive(Serialize)]
struct SweepPoint {
    value: f64,
    stats: SalvoStats,
    modes_loaded_hz: Vec<f64>,
}

#[derive(Serialize)]
struct SalvoSweep<'a> {
    problem: &'a str,
    param: &'a str,
    points: Vec<SweepPoint>,
    /// The rigid launcher's statistics (the report's "rocket only" reference).
    rigid: SalvoStats,
}

pub fn sweep(
    doc: &ProblemDoc,
    param: &str,
    (from, to, step): (f64, f64, f64),
    json: Option<&Path>,
    csv: Option<&Path>,
) -> Result<(), Failure> {
    let values = grid(from, to, step).map_err(|e| Failure::input(e.to_string()))?;
    doc.with(param, values[0])
        .and_then(|d| d.validate_salvo())
        .map_err(|e| Failure::input(format!("--param {param}: {e}")))?;
    let bar = ProgressBar::new(values.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points  {elapsed_precise} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let points: Vec<SweepPoint> = values
        .par_iter()
        .map(|&v| {
            let d = doc
                .with(param, v)
                .map_err(|e| Failure::input(format!("{param} = {v}: {e}")))?;
            let (name, sim) = simulator(&d, false, false).map_err(|f| Failure {
                message: format!("{param} = {v}: {}", f.message),
                ..f
            })?;
            let r = fire(&name, &sim).map_err(|e| {
                let f = Failure::from(e);
                Failure {
                    message: format!("{param} = {v}: {}", f.message),
                    ..f
                }
            })?;
            bar.inc(1);
            Ok(SweepPoint {
                value: v,
                stats: r.stats,
                modes_loaded_hz: r.modes_loaded_hz,
            })
        })
        .collect::<Result<_, Failure>>()?;
    bar.finish_and_clear();
    let (name, rigid_sim) = simulator(doc, true, false)?;
    let rigid = fire(&name, &rigid_sim).map_err(Failure::from)?.stats;
    println!("{name}: sweep of {param} (tube-exit spreads, mrad and mrad/s)");
    println!(
        "  {:>12} {:>9} {:>9} {:>10} {:>10}",
        param.rsplit('.').next().unwrap_or(param),
        "θ",
        "ψ",
        "θ̇",
        "ψ̇"
    );
    for p in &points {
        let m = &p.stats.measured;
        println!(
            "  {:>12.4} {:>9.3} {:>9.3} {:>10.2} {:>10.2}",
            p.value,
            mrad(m.theta.spread),
            mrad(m.psi.spread),
            mrad(m.theta_rate.spread),
            mrad(m.psi_rate.spread)
        );
    }
    let m = &rigid.measured;
    println!(
        "  {:>12} {:>9.3} {:>9.3} {:>10.2} {:>10.2}",
        "rigid",
        mrad(m.theta.spread),
        mrad(m.psi.spread),
        mrad(m.theta_rate.spread),
        mrad(m.psi_rate.spread)
    );
    let out = SalvoSweep {
        problem: &name,
        param,
        points,
        rigid,
    };
    let json_text = match json {
        Some(_) => {
            Some(serde_json::to_string_pretty(&out).map_err(|e| Failure::runtime(e.to_string()))?)
        }
        None => None,
    };
    let csv_text = match csv {
        Some(_) => {
            let mut s = format!("{param},theta_spread_rad,psi_spread_rad,theta_rate_spread_radps,psi_rate_spread_radps\n");
            for p in &out.points {
                let m = &p.stats.measured;
                s.push_str(&format!(
                    "{},{},{},{},{}\n",
                    p.value, m.theta.spread, m.psi.spread, m.theta_rate.spread, m.psi_rate.spread
                ));
            }
            Some(s)
        }
        None => None,
    };
    write_outputs(&[(json, json_text), (csv, csv_text)])
}

//! `launchopt simulate`: fly one scenario — one round's trajectory, or every round of a salvo —
//! print a summary, optionally write JSON/CSV.

use std::path::Path;

use super::{load, warnings_of, write_outputs, Failure};
use crate::analysis::pattern::{fire, FiringReport, PatternStats};
use crate::model::rail::RailTwist;
use crate::problem::AngleUnit;
use crate::report::firing::{self as out, FiringView};
use crate::sim::{SimError, Simulator, Trajectory};
use crate::study::buildsheet::sig;

pub fn run(
    problem: &Path,
    json: Option<&Path>,
    csv: Option<&Path>,
    rigid: bool,
    nominal: bool,
    sets: &[String],
) -> Result<(), Failure> {
    super::check_output_paths(problem, &[("--out", json), ("--csv", csv)], &[])?;
    let study = load(problem, sets)?;
    let mut scenario = study.problem.scenario.clone();
    if rigid {
        scenario = scenario.rigid();
    }
    if nominal {
        scenario = scenario.nominal();
    }
    // With `spin_at_eog_hz` the rail twist is found by flying the rocket up the rail; say which
    // key that was when it fails (a detent that never releases already names its own key).
    let spin_hz = match scenario.rail.twist {
        RailTwist::SpinAtEog { spin_hz } => Some(spin_hz),
        _ => None,
    };
    let sim = Simulator::new(scenario).map_err(|e| match (spin_hz, &e) {
        (Some(f), SimError::Stalled { .. }) => Failure::input(format!(
            "rail.spin_at_eog_hz: cannot find a rail twist that gives {f} Hz at end of guidance: {e}"
        )),
        _ => Failure::from(e),
    })?;
    super::warn_sag(&sim, "the problem");
    let name = study.name();
    let view = if sim.scenario().rounds.total() == 1 {
        let record = json.is_some() || csv.is_some();
        FiringView::Single(Box::new(sim.run(record)?))
    } else {
        FiringView::Pattern(Box::new(fire(name, &sim)?))
    };
    // Serialise everything before writing anything, then write the set atomically.
    let json_text = json
        .map(|_| out::to_json(&view, &warnings_of(&study)))
        .transpose()?;
    let csv_text = csv.map(|_| out::to_csv(&view)).transpose()?;
    // Results first, then the terminal: a terminal that cannot be written loses nothing.
    write_outputs(&[(json, json_text), (csv, csv_text)])?;
    let au = study.problem.report.angle_unit;
    match &view {
        FiringView::Single(tr) => {
            let planar = sim.scenario().model == crate::model::flight_model::FlightModel::Planar;
            let title = format!(
                "{name}{}",
                variant_label(rigid, nominal, planar, sim.tvc_law().is_some())
            );
            print_summary(&title, tr, au)
        }
        FiringView::Pattern(r) => print_pattern(name, &sim, r, au),
    }
    Ok(())
}

/// "-0.000" printed as "0.000".
fn no_negative_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

fn print_pattern(name: &str, sim: &Simulator, report: &FiringReport, au: AngleUnit) {
    println!("{name}");
    println!(
        "  {} rockets x {} ripple(s), firing interval {} s",
        sim.scenario().rounds_per_ripple(),
        report.ripples,
        report.firing_interval_s
    );
    let round3 = |v: &[f64]| {
        v.iter()
            .map(|f| (f * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    };
    if let (Some(a), Some(b)) = (
        report.launcher_loaded.get("pod_frequency_loaded_hz"),
        report.launcher_after.get("pod_frequency_after_hz"),
    ) {
        println!("  pod frequency {a:.3} Hz loaded -> {b:.3} Hz after the ripple");
    }
    println!(
        "  launcher modes {:?} -> {:?} Hz",
        round3(&report.modes_loaded_hz),
        round3(&report.modes_after_hz)
    );
    print_stats(&report.stats, au);
}

pub(super) fn print_stats(s: &PatternStats, au: AngleUnit) {
    let (k, l) = (au.per_rad(), au.label());
    let ls = format!("{l}/s");
    let m = &s.measured;
    println!(
        "  tube exit, {} rockets   spread (max−min) spread/6    std dev   | spread: reproducible  random",
        s.rockets
    );
    let (d, r) = (&s.deterministic, &s.random);
    for (label, sp, dp, rp, unit) in [
        ("pitch θ", &m.theta, &d.theta, &r.theta, l),
        ("yaw ψ", &m.psi, &d.psi, &r.psi, l),
        (
            "pitch rate θ̇",
            &m.theta_rate,
            &d.theta_rate,
            &r.theta_rate,
            ls.as_str(),
        ),
        (
            "yaw rate ψ̇",
            &m.psi_rate,
            &d.psi_rate,
            &r.psi_rate,
            ls.as_str(),
        ),
    ] {
        println!(
            "    {label:<16} {:>12.3} {:>10.3} {:>10.3}   | {:>19.3} {:>8.3}  {unit}",
            k * sp.spread,
            k * sp.one_sigma_estimate,
            k * sp.std_dev,
            k * dp.spread,
            k * rp.spread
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

/// " (rigid launcher, nominal rocket, …)" for a run that is not the problem as written.
fn variant_label(rigid: bool, nominal: bool, planar: bool, tvc: bool) -> String {
    let mut variant = Vec::new();
    if rigid {
        variant.push("rigid launcher");
    }
    if nominal {
        variant.push("nominal rocket");
    }
    if planar {
        variant.push("planar 3-DOF free flight");
    }
    if tvc {
        variant.push("thrust-vector control in the loop");
    }
    if variant.is_empty() {
        String::new()
    } else {
        format!(" ({})", variant.join(", "))
    }
}

/// One flight's summary; every angle and angular rate in `au`.
fn print_summary(title: &str, tr: &Trajectory, au: AngleUnit) {
    let s = &tr.summary;
    let (k, l) = (au.per_rad(), au.label());
    let ang = |x: f64| no_negative_zero(sig(k * x, 6));
    println!("{title}");
    println!("  detent release        t = {:.6} s", s.detent_release_s);
    if let Some(t) = s.tipoff_start_s {
        println!("  tip-off start         t = {t:.6} s");
    }
    let e = &s.eog;
    println!(
        "  end of guidance       t = {:.6} s   travel {:.4} m",
        e.t_s, e.travel_m
    );
    println!(
        "    speed {:.3} m/s   spin {:.4} Hz   roll (rel. launcher) {} {l}",
        e.speed_mps,
        e.spin_hz,
        ang(e.roll_rad)
    );
    for (joint, a) in &e.launcher_rad {
        let r = e.launcher_rate_radps.get(joint).copied().unwrap_or(0.0);
        println!("    {joint:<16} {:>12} {l}   {:>12} {l}/s", ang(*a), ang(r));
    }
    println!(
        "    body rates          p {} {l}/s ({:.4} Hz)   q {} {l}/s   r {} {l}/s",
        ang(e.body_rate_radps[0]),
        e.body_rate_radps[0] / std::f64::consts::TAU,
        ang(e.body_rate_radps[1]),
        ang(e.body_rate_radps[2])
    );
    let b = &s.burnout;
    if s.burnout_state_at == "burnout" {
        println!(
            "  burnout               t = {:.4} s   speed {:.2} m/s   x {:.2} m",
            b.t_s, b.speed_mps, b.x_m
        );
    } else {
        // The flight ended, or burnout fell inside a phase that is not sampled: say when the
        // motor burns out and which state stands for it.
        let at = s.burnout_state_at.replace('_', " ");
        println!(
            "  burnout               t = {:.4} s (motor); state shown at the {at}, t = {:.4} s   speed {:.2} m/s",
            s.burnout_time_s, b.t_s, b.speed_mps
        );
    }
    let n = &s.end;
    println!(
        "  end                   t = {:.4} s   speed {:.2} m/s",
        n.t_s, n.speed_mps
    );
    println!("    x {:.3} m   y {:.4} m   z {:.4} m", n.x_m, n.y_m, n.z_m);
    println!(
        "    heading ψ_w {} {l}   flight-path angle γ {} {l}",
        ang(n.psi_w_rad),
        ang(n.gamma_rad)
    );
    if let Some(i) = &s.impact {
        println!(
            "  impact                t = {:.4} s   speed {:.2} m/s   angle {} {l} below the horizontal",
            i.t_s,
            i.speed_mps,
            ang(i.angle_rad)
        );
    }
    println!(
        "  range along the azimuth {:.2} m   distance from the launch point {:.2} m (horizontal)",
        s.range_along_azimuth_m, s.distance_from_launch_m
    );
    if let Some(t) = s.parachute_open_s {
        println!("  parachute open        t = {t:.4} s");
    }
    if let Some(g) = s.ground_range_m {
        println!("  ground range          {g:.2} m (great circle on the spherical earth)");
    }
    let f = &s.flight;
    match &f.apogee {
        Some(a) if a.altitude_m >= f.max_altitude_m => println!(
            "  apogee                t = {:.4} s   altitude {} m",
            a.t_s,
            no_negative_zero(format!("{:.3}", a.altitude_m))
        ),
        Some(a) => println!(
            "  highest point         t = {:.4} s   altitude {} m (the start of free flight; its highest top after it, {} m at t = {:.4} s, is lower)",
            f.max_altitude_t_s,
            no_negative_zero(format!("{:.3}", f.max_altitude_m)),
            no_negative_zero(format!("{:.3}", a.altitude_m)),
            a.t_s
        ),
        None => println!(
            "  no apogee in free flight; highest point {:.2} m at t = {:.4} s",
            f.max_altitude_m, f.max_altitude_t_s
        ),
    }
    println!(
        "  free flight maxima    speed {:.2} m/s (t = {:.3} s)   Mach {:.3} (t = {:.3} s)   q {:.4} kPa (t = {:.3} s)",
        f.max_speed_mps,
        f.max_speed_t_s,
        f.max_mach,
        f.max_mach_t_s,
        f.max_dynamic_pressure_pa * 1e-3,
        f.max_dynamic_pressure_t_s
    );
    println!("  ({} steps, {} rhs evaluations)", s.steps, s.rhs_evals);
}

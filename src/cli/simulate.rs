//! `launchopt simulate`: one trajectory, a terminal summary, optional JSON/CSV output.

use std::path::Path;

use super::{parse_sets, write_outputs, Failure};
use crate::model::system::RailTwist;
use crate::problem::ProblemDoc;
use crate::report::trajectory as out;
use crate::sim::trajectory::{SimError, Simulator, Trajectory};

pub fn run(
    problem: &Path,
    json: Option<&Path>,
    csv: Option<&Path>,
    rigid: bool,
    nominal: bool,
    sets: &[String],
) -> Result<(), Failure> {
    let mut doc = ProblemDoc::load(problem).map_err(|e| Failure::input(e.to_string()))?;
    for (k, v) in parse_sets(sets)? {
        doc.set(&k, v).map_err(|e| Failure::input(e.to_string()))?;
    }
    if doc.is_salvo() {
        return super::salvo::simulate(&doc, json, csv, rigid, nominal);
    }
    let p = doc.validate().map_err(|e| Failure::input(e.to_string()))?;
    // With `spin_at_eog_hz` the rail twist is found by flying the rocket up the rail; say which
    // key that was when it fails (a detent that never releases already names its own key).
    let spin_hz = match p.system.rail.twist {
        RailTwist::SpinAtEog { spin_hz } => Some(spin_hz),
        _ => None,
    };
    let sim = Simulator::new(p.system).map_err(|e| match (spin_hz, &e) {
        (Some(f), SimError::Stalled { .. } | SimError::Rail(_)) => Failure::input(format!(
            "launcher.spin_at_eog_hz: cannot find a rail twist that gives {f} Hz at end of guidance: {e}"
        )),
        _ => Failure::from(e),
    })?;
    let sim = match (rigid, nominal) {
        (true, true) => sim.with_system(sim.system().rigid().nominal()),
        (true, false) => sim.rigid(),
        (false, true) => sim.nominal(),
        (false, false) => sim,
    };
    let record = json.is_some() || csv.is_some();
    let tr = sim.run(record)?;
    // Serialise everything before writing anything, then write each file atomically.
    let json_text = match json {
        Some(_) => Some(out::to_json(&tr).map_err(Failure::runtime)?),
        None => None,
    };
    let csv_text = match csv {
        Some(_) => Some(out::to_csv(&tr).map_err(Failure::runtime)?),
        None => None,
    };
    print_summary(&p.name, &tr, rigid, nominal);
    write_outputs(&[(json, json_text), (csv, csv_text)])
}

fn print_summary(name: &str, tr: &Trajectory, rigid: bool, nominal: bool) {
    let s = &tr.summary;
    let mut variant = Vec::new();
    if rigid {
        variant.push("rigid launcher");
    }
    if nominal {
        variant.push("nominal rocket");
    }
    let v = if variant.is_empty() {
        String::new()
    } else {
        format!(" ({})", variant.join(", "))
    };
    println!("{name}{v}");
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
        "    speed {:.3} m/s   spin {:.4} Hz   roll (rel. launcher) {:.5} rad",
        e.speed_mps, e.spin_hz, e.roll_rad
    );
    for (k, a) in &e.launcher_rad {
        let r = e.launcher_rate_radps.get(k).copied().unwrap_or(0.0);
        println!(
            "    {k:<16} {:>12.6} mrad   {:>12.4} mrad/s",
            a * 1e3,
            r * 1e3
        );
    }
    println!(
        "    body rates p q r    {:.4} {:.6} {:.6} rad/s",
        e.body_rate_radps[0], e.body_rate_radps[1], e.body_rate_radps[2]
    );
    let b = &s.burnout;
    println!(
        "  burnout               t = {:.4} s   speed {:.2} m/s   x {:.2} m",
        b.t_s, b.speed_mps, b.x_m
    );
    let n = &s.end;
    println!(
        "  end                   t = {:.4} s   speed {:.2} m/s",
        n.t_s, n.speed_mps
    );
    println!("    x {:.3} m   y {:.4} m   z {:.4} m", n.x_m, n.y_m, n.z_m);
    println!(
        "    psi_w {:.6e} rad   gamma {:.6e} rad",
        n.psi_w_rad, n.gamma_rad
    );
    println!(
        "  range {:.2} m   ({} steps, {} rhs evaluations)",
        s.range_m, s.steps, s.rhs_evals
    );
}

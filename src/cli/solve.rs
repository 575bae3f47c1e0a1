//! `launchopt solve`: optimise the launcher over the problem's `[design]` section.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::{parse_sets, Failure};
use crate::optimize::ideal::ideal_launch;
use crate::optimize::objective::Objective;
use crate::optimize::solve::{solve, SolveObserver, SolveResult};
use crate::problem::ProblemDoc;
use crate::report::solve::{write_all, Slice};

struct Progress {
    bar: ProgressBar,
}

impl SolveObserver for Progress {
    fn evaluated(&self, count: usize, best: f64) {
        self.bar.set_position(count as u64);
        self.bar.set_message(format!("best ratio {best:.4}"));
    }
    fn stage(&self, name: &str) {
        self.bar.set_prefix(name.to_string());
    }
}

pub fn run(
    problem: &Path,
    out: Option<&Path>,
    seed: Option<u64>,
    sets: &[String],
) -> Result<(), Failure> {
    let mut doc = ProblemDoc::load(problem).map_err(|e| Failure::input(e.to_string()))?;
    for (k, v) in parse_sets(sets)? {
        doc.set(&k, v).map_err(|e| Failure::input(e.to_string()))?;
    }
    if let Some(s) = seed {
        let v = i64::try_from(s)
            .map_err(|_| Failure::input(format!("--seed {s}: at most {}", i64::MAX)))?;
        doc.set_value("design.seed", toml::Value::Integer(v))
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    let name = if doc.is_salvo() {
        doc.validate_salvo().map(|p| p.name)
    } else {
        doc.validate().map(|p| p.name)
    }
    .map_err(|e| Failure::input(e.to_string()))?;
    let objective = Objective::new(doc).map_err(|e| Failure::input(e.to_string()))?;

    // Ctrl-C stops the search cleanly; the best design so far is reported and written.
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler cannot be installed in the same process (tests run solve once).
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>28} {spinner} {pos} evaluations  {msg}  {elapsed_precise}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let progress = Progress { bar };
    let result = solve(&objective, &progress, &stop).map_err(Failure::runtime)?;
    progress.bar.finish_and_clear();

    print_summary(&name, &objective, &result);
    let ideal = if result.interrupted || objective.is_salvo() {
        None
    } else {
        let best_sim = objective
            .simulator_at(&result.best.x)
            .map_err(Failure::runtime)?;
        match ideal_launch(&best_sim) {
            Ok(il) => Some(il),
            Err(e) => {
                eprintln!("warning: ideal launch conditions not computed: {e}");
                None
            }
        }
    };
    if let Some(il) = &ideal {
        println!("\n  ideal launch conditions (smallest EOG change nulling Δψ_w = {:+.3e}, Δγ = {:+.3e} rad):", il.rigid_deviation[0], il.rigid_deviation[1]);
        print!("  {:>18}", "");
        for s in &il.solutions {
            print!(" {:>16}", s.allowed);
        }
        println!(" {:>16}", "delivered");
        for i in 0..6 {
            print!("  {:>18}", il.inputs[i]);
            for s in &il.solutions {
                match s.delta {
                    Some(d) => print!(" {:>+16.4e}", d[i]),
                    None => print!(" {:>16}", "infeasible"),
                }
            }
            println!(" {:>+16.4e}", il.delivered[i]);
        }
    }
    if let Some(dir) = out {
        // The objective along each variable through the optimum (±20% of its range, 9 points).
        let slices = if result.interrupted {
            Vec::new()
        } else {
            slices(&objective, &result)
        };
        let files = write_all(dir, &name, &objective, &result, ideal.as_ref(), &slices)
            .map_err(Failure::runtime)?;
        println!(
            "\nwrote {} files to {}: {}",
            files.len(),
            dir.display(),
            files.join(", ")
        );
    }
    if result.interrupted {
        println!("interrupted: the best design found so far is reported");
    }
    Ok(())
}

fn slices(obj: &Objective, r: &SolveResult) -> Vec<Slice> {
    obj.variables()
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let span = 0.2 * (v.max - v.min);
            let xs: Vec<f64> = (0..9)
                .map(|k| (r.best.x[i] - span + span * k as f64 / 4.0).clamp(v.min, v.max))
                .collect();
            let points = xs
                .par_iter()
                .filter_map(|&xi| {
                    let mut x = r.best.x.clone();
                    x[i] = xi;
                    obj.evaluate(&x).ok().map(|e| (e.x[i], e.ratio))
                })
                .collect();
            Slice {
                key: v.key.clone(),
                points,
            }
        })
        .collect()
}

fn print_summary(name: &str, obj: &Objective, r: &SolveResult) {
    let spec = obj.spec();
    println!(
        "{name}: minimise the {} ratio to the rigid launcher ({} evaluations)",
        spec.objective.name(),
        r.evaluations
    );
    println!("  optimum:");
    for (v, x) in spec.variables.iter().zip(&r.best.x) {
        println!("    {:<40} {x:>12.6}   [{}, {}]", v.key, v.min, v.max);
    }
    println!(
        "    ratio {:.4}   (measure {:.4e}, rigid {:.4e})",
        r.best.ratio, r.best.measure, r.best.rigid_measure
    );
    if let Some(o) = &r.best.salvo {
        println!("  tube exit at the optimum     spread     σ    (rigid launcher spread)");
        for (label, m, g, unit) in [
            ("pitch θ", &o.measured.theta, &o.rigid.theta, "mrad"),
            ("yaw ψ", &o.measured.psi, &o.rigid.psi, "mrad"),
            (
                "pitch rate θ̇",
                &o.measured.theta_rate,
                &o.rigid.theta_rate,
                "mrad/s",
            ),
            (
                "yaw rate ψ̇",
                &o.measured.psi_rate,
                &o.rigid.psi_rate,
                "mrad/s",
            ),
        ] {
            println!(
                "    {label:<16} {:>10.3} {:>8.3}   ({:.3})  {unit}",
                1e3 * m.spread,
                1e3 * m.std_dev,
                1e3 * g.spread
            );
        }
        println!(
            "    launcher modes {:.3?} Hz loaded -> {:.3?} Hz after the ripple",
            o.modes_loaded_hz, o.modes_after_hz
        );
    }
    println!("  distinct local optima:");
    println!("    {:>3} {:>10} {:>12}  design", "#", "ratio", "violation");
    for (i, o) in r.optima.iter().enumerate() {
        let x: Vec<String> = o.x.iter().map(|v| format!("{v:.4}")).collect();
        println!(
            "    {:>3} {:>10.4} {:>12.3e}  [{}]",
            i + 1,
            o.ratio,
            o.max_violation,
            x.join(", ")
        );
    }
    if !r.constraint_names.is_empty() {
        println!("  constraints at the optimum (g ≤ 0; 0 = active):");
        for (n, g) in r.constraint_names.iter().zip(&r.best.constraints) {
            let state = if *g > 1e-6 {
                "VIOLATED"
            } else if *g > -1e-2 {
                "active"
            } else {
                ""
            };
            println!("    {n:<32} {g:+.4} {state}");
        }
        println!("    SQP polish used: {}", r.sqp_used);
    }
    if !r.sensitivities.is_empty() {
        println!("  sensitivities at the optimum (ratio change for ±2% of each range, up / down):");
        for s in &r.sensitivities {
            println!(
                "    {:<40} {:+.4} / {:+.4}",
                s.key, s.ratio_change_up, s.ratio_change_down
            );
        }
    }
}

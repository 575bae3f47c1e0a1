//! `launchopt linearize`: the launch-condition map and the rocket-only / launcher split.

use std::path::Path;

use super::{load, warnings_of, Failure};
use crate::analysis::linear::{explain, launch_map, INPUTS, OUTPUTS};
use crate::report::atomic;
use crate::sim::Simulator;

pub fn run(problem: &Path, json: Option<&Path>, sets: &[String]) -> Result<(), Failure> {
    super::check_output_paths(problem, &[("--out", json)], &[])?;
    let study = load(problem, sets)?;
    let rounds = study.problem.scenario.rounds.total();
    let sim = Simulator::new(study.problem.scenario.clone())?;
    let map = launch_map(&sim)?;
    let ex = explain(&sim, &map)?;
    // Results first, then the terminal: a terminal that cannot be written loses nothing.
    if let Some(path) = json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            map: &'a crate::analysis::linear::LaunchMap,
            explanation: &'a crate::analysis::linear::Explanation,
        }
        let text = crate::report::json_with_warnings(
            &Out {
                map: &map,
                explanation: &ex,
            },
            &warnings_of(&study),
        )?;
        atomic::write(path, text.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))?;
    }
    println!(
        "{}: final deviations per unit change of the launch conditions at EOG",
        study.name()
    );
    if rounds > 1 {
        println!("  (the first round fired, the other tubes loaded; {rounds} rounds in all)");
    }
    print!("  {:>14}", "");
    for i in INPUTS {
        print!(" {i:>17}");
    }
    println!();
    for (i, row) in map.jacobian.iter().enumerate() {
        print!("  {:>14}", OUTPUTS[i]);
        for v in row {
            print!(" {v:>+17.5e}");
        }
        println!();
    }
    println!("\n  launch conditions of this launcher relative to the rigid one:");
    for (j, v) in ex.eog_change.iter().enumerate() {
        println!("    {:>17} {v:+.5e}", INPUTS[j]);
    }
    println!(
        "\n  {:>14} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13}",
        "", "rocket only", "launcher", "(aim)", "(rate)", "predicted", "simulated"
    );
    for (i, name) in OUTPUTS.iter().enumerate() {
        println!(
            "  {:>14} {:>+13.5e} {:>+13.5e} {:>+13.5e} {:>+13.5e} {:>+13.5e} {:>+13.5e}",
            name,
            ex.rigid[i],
            ex.launcher[i],
            ex.launcher_aim[i],
            ex.launcher_rate[i],
            ex.predicted[i],
            ex.simulated[i]
        );
    }
    let all_zero = |v: &[f64]| v.iter().all(|x| *x == 0.0);
    if all_zero(&ex.rigid) && all_zero(&ex.simulated) && all_zero(&ex.eog_change) {
        println!(
            "  (every deviation is zero: this rocket flies exactly as its nominal twin, so there is nothing for the launcher to move — give the rocket an imperfection in [imperfections] to see the split; the map above does not depend on it)"
        );
    }
    if let Some(path) = json {
        println!("wrote {}", path.display());
    }
    Ok(())
}

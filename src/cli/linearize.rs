//! `launchopt linearize`: the launch-condition map and the rocket-only / launcher split.

use std::path::Path;

use super::{parse_sets, Failure};
use crate::analysis::linear::{explain, launch_map, INPUTS, OUTPUTS};
use crate::problem::ProblemDoc;
use crate::report::atomic;
use crate::sim::trajectory::Simulator;

pub fn run(problem: &Path, json: Option<&Path>, sets: &[String]) -> Result<(), Failure> {
    let mut doc = ProblemDoc::load(problem).map_err(|e| Failure::input(e.to_string()))?;
    if doc.is_salvo() {
        return Err(Failure::input(format!(
            "{}: a salvo problem (it has a [salvo] table); linearize maps one rocket's launch conditions to its deviation — use simulate, sweep or solve on salvo problems",
            problem.display()
        )));
    }
    for (k, v) in parse_sets(sets)? {
        doc.set(&k, v).map_err(|e| Failure::input(e.to_string()))?;
    }
    let p = doc.validate().map_err(|e| Failure::input(e.to_string()))?;
    let sim = Simulator::new(p.system)?;
    let map = launch_map(&sim)?;
    let ex = explain(&sim, &map)?;
    println!(
        "{}: final deviations per unit change of the launch conditions at EOG",
        p.name
    );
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
    if let Some(path) = json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            map: &'a crate::analysis::linear::LaunchMap,
            explanation: &'a crate::analysis::linear::Explanation,
        }
        let text = serde_json::to_string_pretty(&Out {
            map: &map,
            explanation: &ex,
        })
        .map_err(|e| Failure::runtime(e.to_string()))?;
        atomic::write(path, text.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

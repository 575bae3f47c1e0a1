//! Two-variable trade studies (`launchopt trade`): the grid agrees with the 1-D sweeps through
//! its best point, its Pareto fronts are non-dominated and complete, the output set is written
//! whole and holds no NaN, bad arguments are exit 2, and the bundled study regenerates.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use assert_cmd::Command;
use launchopt::analysis::direction::Robust;
use launchopt::analysis::measure::{Dispersion, Measure};
use launchopt::analysis::sweep::{grid, sweep, SweepSettings};
use launchopt::study::trade::{objective, trade, Trade, TradeAxis, TradeSettings};
use launchopt::study::Study;

const PROBLEM: &str = "problems/cochran1980_nontipoff.toml";
const FREQ: &str = "launcher.frequency_hz";
const INERTIA: &str = "launcher.inertia_kgm2";

fn path(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn axis(key: &str, from: f64, to: f64, step: f64) -> TradeAxis {
    TradeAxis {
        key: key.into(),
        values: grid(from, to, step).expect("valid grid"),
    }
}

/// Frequency 3–12 Hz × inertia 40–200 kg·m² on the unloaded-basis Cochran problem, angular
/// measure robust by the shortcut (the defaults of `solve`).
fn small_trade() -> (Study, Trade) {
    let study = Study::load(&path(PROBLEM), &[]).expect("bundled problem loads");
    let (x, y) = (axis(FREQ, 3.0, 12.0, 1.0), axis(INERTIA, 40.0, 200.0, 40.0));
    let obj = objective(&study, &x, &y, &TradeSettings::default()).expect("trade objective");
    let t = trade(&obj, x, y, &AtomicBool::new(false), &|| {});
    (study, t)
}

#[test]
fn the_grid_best_is_the_best_of_the_one_dimensional_sweeps_through_it() {
    let (study, t) = small_trade();
    assert_eq!(t.objective, Dispersion::Deviation(Measure::Angular));
    assert_eq!(t.robust, Robust::Shortcut);
    let b = t.best.expect("a best design");
    let (bi, bj) = (b % t.nx(), b / t.nx());
    let best = &t.points[b];
    assert!(best.ratio.expect("evaluated") < 1.0, "{best:?}");
    let settings = SweepSettings::deviation(Measure::Angular, Robust::Shortcut, 36);
    // Along x at the best y, and along y at the best x: each sweep's measure at every grid value
    // is the trade's (same flights), and its least value is at the trade's best point.
    for (key, values, fixed_key, fixed, along_x) in [
        (FREQ, &t.x.values, INERTIA, best.y, true),
        (INERTIA, &t.y.values, FREQ, best.x, false),
    ] {
        let doc = study.doc.with(fixed_key, fixed).expect("settable");
        let s = sweep(&doc, key, values, settings, &|| {})
            .expect("sweep runs")
            .deviation()
            .expect("one round");
        let mut least = (f64::INFINITY, 0);
        for (k, p) in s.points.iter().enumerate() {
            let rms = p.rms.expect("robust sweep has an RMS");
            let cell = if along_x { t.at(k, bj) } else { t.at(bi, k) };
            let m = cell.measure.expect("evaluated");
            assert!(
                (rms - m).abs() <= 1e-12 * m.abs(),
                "{key} = {}: sweep {rms:e} vs trade {m:e}",
                p.value
            );
            if rms < least.0 {
                least = (rms, k);
            }
        }
        let at = if along_x { bi } else { bj };
        assert_eq!(
            least.1, at,
            "{key}: the sweep's best is not the grid's best"
        );
    }
}

#[test]
fn the_pareto_fronts_are_non_dominated_and_complete() {
    let (_, t) = small_trade();
    let dominates =
        |q: [f64; 2], p: [f64; 2]| q[0] <= p[0] && q[1] <= p[1] && (q[0] < p[0] || q[1] < p[1]);
    for (front, second) in [
        (
            &t.pareto_stiffness,
            &(|p: &launchopt::study::trade::TradePoint| p.stiffness_nm_per_rad)
                as &dyn Fn(&launchopt::study::trade::TradePoint) -> Option<f64>,
        ),
        (&t.pareto_deflection, &|p| {
            p.derived.map(|d| d.max_launcher_deflection_rad)
        }),
    ] {
        assert!(front.len() >= 3, "a front of {} designs", front.len());
        let pts: Vec<(usize, [f64; 2])> = t
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.feasible)
            .filter_map(|(i, p)| Some((i, [p.measure?, second(p)?])))
            .collect();
        for &(i, p) in &pts {
            let dominated = pts.iter().any(|&(_, q)| dominates(q, p));
            assert_eq!(
                front.contains(&i),
                !dominated,
                "design {i} {p:?}: on the front {} but dominated {dominated}",
                front.contains(&i)
            );
        }
        // Ordered by the second quantity, so the measure falls along the front.
        for w in front.windows(2) {
            let (a, b) = (&t.points[w[0]], &t.points[w[1]]);
            assert!(second(a) <= second(b));
            assert!(a.measure >= b.measure);
        }
    }
}

fn launchopt(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("launchopt")
        .expect("binary is built")
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().expect("exited"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const GRID: [&str; 16] = [
    "--x", FREQ, "--from", "3", "--to", "9", "--step", "2", "--y", INERTIA, "--from", "40", "--to",
    "120", "--step", "40",
];

#[test]
fn the_command_writes_the_whole_set_without_nan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("t");
    let problem = path(PROBLEM);
    let mut args = vec!["trade", problem.to_str().expect("utf-8 path")];
    args.extend(GRID);
    args.extend(["--out", out.to_str().expect("utf-8")]);
    let (code, stdout, stderr) = launchopt(&args);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("best: launcher.frequency_hz"), "{stdout}");
    for f in [
        "trade.csv",
        "trade.json",
        "trade.md",
        "heatmap.svg",
        "pareto_stiffness.csv",
        "pareto_stiffness.svg",
        "pareto_deflection.csv",
        "pareto_deflection.svg",
    ] {
        let text = std::fs::read_to_string(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        let words = text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
        for w in words {
            assert!(
                !["NaN", "nan", "inf", "Infinity", "null"].contains(&w),
                "{f} holds {w}"
            );
        }
        if f.ends_with(".md") {
            for svg in [
                "heatmap.svg",
                "pareto_stiffness.svg",
                "pareto_deflection.svg",
            ] {
                assert!(
                    text.contains(&format!("({svg})")),
                    "trade.md does not link {svg}"
                );
            }
        }
    }
    let csv = std::fs::read_to_string(out.join("trade.csv")).expect("csv");
    let mut lines = csv.lines();
    let header = lines.next().expect("header");
    for col in [
        FREQ,
        INERTIA,
        "angular_rad",
        "ratio",
        "psi_w_at_file_direction",
        "stiffness_nm_per_rad",
        "max_launcher_deflection_rad",
        "lowest_mode_loaded_hz",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "no column {col}: {header}"
        );
    }
    assert_eq!(lines.count(), 4 * 3);
    // No temporary files are left beside the outputs.
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with(".tmp")), "{names:?}");
}

#[test]
fn bad_arguments_are_input_errors_and_write_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("t");
    let problem = path(PROBLEM);
    let p = problem.to_str().expect("utf-8");
    let o = out.to_str().expect("utf-8");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "trade", p, "--x", FREQ, "--from", "3", "--to", "9", "--step", "2", "--y", INERTIA,
                "--out", o,
            ],
            "--from",
        ),
        (
            vec![
                "trade", p, "--x", FREQ, "--from", "3", "--to", "9", "--step", "2", "--y", FREQ,
                "--from", "3", "--to", "9", "--step", "2", "--out", o,
            ],
            "two different keys",
        ),
        (
            vec![
                "trade",
                p,
                "--x",
                "launcher.no_such_key",
                "--from",
                "3",
                "--to",
                "9",
                "--step",
                "2",
                "--y",
                INERTIA,
                "--from",
                "40",
                "--to",
                "80",
                "--step",
                "40",
                "--out",
                o,
            ],
            "no_such_key",
        ),
        (
            [
                vec!["trade", p],
                GRID.to_vec(),
                vec!["--measure", "cep", "--out", o],
            ]
            .concat(),
            "cep",
        ),
        (
            [vec!["trade", p], GRID.to_vec(), vec!["--out", p]].concat(),
            "input of this run",
        ),
    ];
    for (args, needle) in cases {
        let (code, stdout, stderr) = launchopt(&args);
        assert_eq!(code, 2, "{args:?}\n{stdout}\n{stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// The bundled study (reports/cochran1980_trade/) is what its command writes today.
#[test]
fn pinned_the_bundled_trade_study_regenerates() {
    let dir = tempfile::tempdir().expect("temp dir");
    let committed = path("reports/cochran1980_trade/trade.md");
    let md = std::fs::read_to_string(&committed).expect("bundled trade report");
    let command = md
        .lines()
        .skip_while(|l| !l.starts_with("```"))
        .nth(1)
        .expect("the report names its command")
        .to_string();
    let mut args: Vec<String> = command
        .split_whitespace()
        .skip(1)
        .map(String::from)
        .collect();
    let k = args.iter().position(|a| a == "--out").expect("--out");
    args[k + 1] = dir.path().to_str().expect("utf-8").to_string();
    let out = Command::cargo_bin("launchopt")
        .expect("binary")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["trade.csv", "pareto_stiffness.csv", "pareto_deflection.csv"] {
        let new = std::fs::read_to_string(dir.path().join(f)).expect("regenerated");
        let old = std::fs::read_to_string(path(&format!("reports/cochran1980_trade/{f}")))
            .expect("committed");
        assert!(
            new == old,
            "{f} differs from the committed study: regenerate it with `{command}`"
        );
    }
}

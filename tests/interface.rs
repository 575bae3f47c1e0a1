//! Interface details: `--set` with any TOML value, single-number coefficient tables, an
//! optional roll inertia while roll is locked, load warnings for doubtful-but-legal input, and
//! every flag of every command described in its `--help`.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use launchopt::problem::ProblemDoc;
use launchopt::sim::Simulator;

const PROBLEM: &str = "problems/cochran1980_nontipoff.toml";

fn path(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn launchopt(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("launchopt")
        .expect("binary")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().expect("exited"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn end_x(doc: &ProblemDoc) -> f64 {
    let p = doc.validate().expect("valid");
    Simulator::new(p.scenario)
        .and_then(|s| s.run(false))
        .expect("flies")
        .summary
        .end
        .x_m
}

/// A coefficient given as one number flies exactly as a table holding that number at every
/// Mach breakpoint; the Mach breakpoints are then not needed.
#[test]
fn a_single_number_coefficient_is_a_constant_table() {
    let mut table = ProblemDoc::load(&path(PROBLEM)).unwrap();
    let mut single = table.clone();
    for (key, v) in [
        ("normal_force_slope_per_rad", 4.2),
        ("pitch_damping_cmq", -1500.0),
        ("cp_from_nose_m", 1.5),
        ("axial_force_coeff", 0.33),
    ] {
        let mach = if key == "axial_force_coeff" {
            "axial_mach"
        } else {
            "mach"
        };
        let n = match table.get_value(&format!("rocket.aero.{mach}")) {
            Some(toml::Value::Array(a)) => a.len(),
            other => panic!("{mach}: {other:?}"),
        };
        let k = format!("rocket.aero.{key}");
        table
            .set_toml(&k, toml::Value::Array(vec![toml::Value::Float(v); n]))
            .unwrap();
        single.set_toml(&k, toml::Value::Float(v)).unwrap();
    }
    assert_eq!(end_x(&table), end_x(&single));
    // One number beside tables: it shares their Mach grid.
    let mut mixed = ProblemDoc::load(&path(PROBLEM)).unwrap();
    let mut mixed_table = mixed.clone();
    mixed
        .set_toml("rocket.aero.cp_from_nose_m", toml::Value::Float(1.5))
        .unwrap();
    let n = match mixed_table.get_value("rocket.aero.mach") {
        Some(toml::Value::Array(a)) => a.len(),
        _ => unreachable!(),
    };
    mixed_table
        .set_toml(
            "rocket.aero.cp_from_nose_m",
            toml::Value::Array(vec![toml::Value::Float(1.5); n]),
        )
        .unwrap();
    assert_eq!(end_x(&mixed), end_x(&mixed_table));
    // Without the Mach breakpoints: the same flight; a table without them names the key.
    let mut bare = single.clone();
    bare.remove("rocket.aero.mach");
    bare.remove("rocket.aero.axial_mach");
    assert_eq!(end_x(&bare), end_x(&single));
    let mut broken = bare.clone();
    broken
        .set_toml(
            "rocket.aero.cp_from_nose_m",
            toml::Value::Array(vec![toml::Value::Float(1.5); 2]),
        )
        .unwrap();
    let e = broken.validate().unwrap_err();
    assert_eq!(e.field_name(), "rocket.aero.mach", "{e}");
}

/// The pivot launcher's roll is locked, so its roll inertia may be left out.
#[test]
fn the_roll_inertia_is_optional_while_roll_is_locked() {
    let mut d = ProblemDoc::load(&path(PROBLEM)).unwrap();
    d.remove("launcher.inertia_roll_kgm2");
    let x = end_x(&d);
    let with = end_x(&ProblemDoc::load(&path(PROBLEM)).unwrap());
    // I_roll = 0.542 of I = 54.2 kg·m² enters through sin²θ of mrad launcher angles.
    assert!((x - with).abs() < 1e-6 * with, "{x} vs {with}");
}

/// `--set` takes any TOML value: booleans, strings (quoted or bare), arrays.
#[test]
fn set_takes_any_toml_value() {
    let (code, base, _) = launchopt(&["simulate", PROBLEM]);
    assert_eq!(code, 0);
    for set in [
        "rocket.jet_damping=false",
        "environment.gravity=\"inverse_square\"",
        "environment.gravity=inverse_square",
        "environment.wind_mps=[2.0, 0.0, 0.0]",
    ] {
        let (code, out, err) = launchopt(&["simulate", PROBLEM, "--set", set]);
        assert_eq!(code, 0, "{set}: {err}");
        assert_ne!(out, base, "{set} changed nothing");
    }
    let (code, _, err) = launchopt(&["simulate", PROBLEM, "--set", "rocket.jet_damping=maybe"]);
    assert_eq!(code, 2);
    assert!(err.contains("rocket.jet_damping"), "{err}");
}

/// Doubtful-but-legal input runs, with one warning per finding naming its field; the bundled
/// problems have none.
#[test]
fn doubtful_input_is_warned_about_by_field() {
    let cp = "rocket.aero.cp_from_nose_m=[0.5, 1.722, 1.628, 1.457, 1.408, 1.384, 1.378, 1.378, 1.423, 1.469, 1.512, 1.533, 1.548, 1.533, 1.487, 0.9]";
    for (set, field) in [
        ("integrator.atol=0.01", "integrator.atol"),
        ("integrator.rtol=0.01", "integrator.rtol"),
        (cp, "rocket.aero.cp_from_nose_m"),
    ] {
        let (code, _, err) = launchopt(&["simulate", PROBLEM, "--set", set]);
        assert_eq!(code, 0, "{set}: {err}");
        assert!(err.contains(&format!("warning: {field}")), "{set}: {err}");
    }
    let (code, _, err) = launchopt(&[
        "simulate",
        PROBLEM,
        "--set",
        "launch.elevation_deg=60",
        "--set",
        "rail.detent_force_n=10",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: rail.detent_force_n") && err.contains("aft stop"),
        "{err}"
    );
    for entry in std::fs::read_dir(path("problems")).unwrap() {
        let p = entry.unwrap().path();
        let (code, _, err) = launchopt(&["linearize", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{}: {err}", p.display());
        assert!(!err.contains("warning"), "{}: {err}", p.display());
    }
}

/// Every flag and argument of every command has a description in `--help`.
#[test]
fn every_flag_is_described_in_help() {
    for cmd in [
        "simulate",
        "sweep",
        "trade",
        "solve",
        "montecarlo",
        "merge",
        "linearize",
    ] {
        let (code, out, _) = launchopt(&[cmd, "-h"]);
        assert_eq!(code, 0);
        let body: Vec<&str> = out
            .lines()
            .skip_while(|l| !l.starts_with("Arguments:") && !l.starts_with("Options:"))
            .filter(|l| l.starts_with("  "))
            .collect();
        assert!(!body.is_empty(), "{cmd}: {out}");
        for l in body {
            // "  --flag <V>  Description" or "  <ARG>  Description": text after the name.
            let t = l.trim();
            let described = t
                .split_once("  ")
                .is_some_and(|(_, d)| !d.trim().is_empty());
            assert!(described, "{cmd}: '{t}' has no description");
        }
    }
}

/// `report.angle_unit` changes only how angles are shown: the main job's measure in mil is its
/// value in mrad × 6400/(2π·1000); every SVG of the output set is linked from solve.md.
#[test]
fn angles_show_in_the_chosen_unit_and_every_figure_is_linked() {
    let dir = tempfile::tempdir().unwrap();
    let main = "problems/cochran1980_solve_frequency.toml";
    let value = |out: &str, unit: &str| -> f64 {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with("angular "))
            .unwrap_or_else(|| panic!("no measure line: {out}"));
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[2], unit, "{line}");
        words[1].parse().unwrap()
    };
    let o = dir.path().join("mrad");
    let (code, out, err) = launchopt(&["solve", main, "--out", o.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let mrad = value(&out, "mrad");
    let (code, out, err) = launchopt(&["solve", main, "--set", "report.angle_unit=mil"]);
    assert_eq!(code, 0, "{err}");
    let mil = value(&out, "mil");
    let k = 6400.0 / (2.0 * std::f64::consts::PI * 1000.0);
    assert!(
        (mil / mrad - k).abs() < 1e-3 * k,
        "{mil} mil vs {mrad} mrad"
    );
    let md = std::fs::read_to_string(o.join("solve.md")).unwrap();
    for e in std::fs::read_dir(&o).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".svg") {
            assert!(
                md.contains(&format!("({name})")),
                "solve.md does not link {name}"
            );
        }
    }
    let (code, _, err) = launchopt(&["simulate", PROBLEM, "--set", "report.angle_unit=furlong"]);
    assert_eq!(code, 2);
    assert!(err.contains("report.angle_unit"), "{err}");
}

/// Issue 22 item 8: with `report.angle_unit = "mil"` every terminal prints its angles in mils
/// (simulate, sweep, solve with its ideal-launch table and launcher jump) — no "mrad", no
/// "rad" column — and no ordinary magnitude in e-notation.
#[test]
fn every_terminal_speaks_the_chosen_angle_unit() {
    let mil = "report.angle_unit=\"mil\"";
    let runs: [&[&str]; 3] = [
        &["simulate", PROBLEM, "--set", mil],
        &[
            "sweep",
            PROBLEM,
            "--param",
            "launcher.frequency_hz",
            "--from",
            "4",
            "--to",
            "6",
            "--step",
            "1",
            "--set",
            mil,
        ],
        &[
            "solve",
            "problems/cochran1980_solve_frequency.toml",
            "--set",
            mil,
        ],
    ];
    for args in runs {
        let (code, out, err) = launchopt(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(out.contains(" mil"), "{args:?}: {out}");
        assert!(!out.contains("mrad"), "{args:?}: {out}");
        assert!(
            !out.contains(" rad ") && !out.contains(" rad/s") && !out.contains(" rad)"),
            "{args:?}: {out}"
        );
        // e-notation: a digit, 'e', an optional sign, a digit (stiffnesses of 1e7 N·m/rad
        // and more are scientific by design; none of these runs has one).
        let b = out.as_bytes();
        let sci = (1..b.len().saturating_sub(2)).find(|&i| {
            b[i] == b'e'
                && b[i - 1].is_ascii_digit()
                && (b[i + 1].is_ascii_digit()
                    || (matches!(b[i + 1], b'-' | b'+')
                        && b.get(i + 2).is_some_and(u8::is_ascii_digit)))
        });
        assert!(
            sci.is_none(),
            "{args:?}: e-notation at {:?}",
            sci.map(|i| &out[i.saturating_sub(30)..(i + 10).min(out.len())])
        );
    }
    let (_, out, _) = launchopt(runs[2]);
    assert!(out.contains("pitch rate, mil/s"), "{out}");
}

//! `launchopt sweep` through the real binary: the JSON/CSV shape, determinism across thread
//! counts, per-point rigid baselines, the robust measure, and bad arguments (exit 2, a message
//! naming the problem, nothing written).
//!
//! Every sweep here has at most 10 points (~20 ms each in release mode).

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use assert_cmd::Command;
use serde_json::Value;

const PROBLEM: &str = "problems/cochran1980_nontipoff.toml";
const FREQ: &str = "launcher.frequency_hz";

fn problem() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(PROBLEM)
}

/// Run `launchopt sweep PROBLEM args…` and return (exit code, stdout, stderr).
fn sweep(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("launchopt")
        .expect("binary is built")
        .arg("sweep")
        .arg(problem())
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().expect("exited, not killed by a signal"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Run a sweep that must succeed, writing JSON (and optionally CSV) into `dir`; return the JSON.
fn sweep_ok(dir: &Path, tag: &str, args: &[&str], csv: bool) -> Value {
    let json = dir.join(format!("{tag}.json"));
    let csv_path = dir.join(format!("{tag}.csv"));
    let mut full: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    full.push("--out".into());
    full.push(json.display().to_string());
    if csv {
        full.push("--csv".into());
        full.push(csv_path.display().to_string());
    }
    let refs: Vec<&str> = full.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = sweep(&refs);
    assert_eq!(
        code, 0,
        "sweep {args:?} failed\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    let text = std::fs::read_to_string(&json).expect("JSON written");
    serde_json::from_str(&text).expect("valid JSON")
}

fn num(v: &Value, key: &str, ctx: &str) -> f64 {
    match v.get(key) {
        Some(Value::Number(n)) => n.as_f64().expect("finite number"),
        other => panic!("{ctx}: key {key:?} should be a number, is {other:?}"),
    }
}

const DEV_KEYS: [&str; 4] = ["d_psi_w_rad", "d_gamma_rad", "d_y_m", "d_z_m"];

fn deviation(v: &Value, ctx: &str) -> [f64; 4] {
    assert!(v.is_object(), "{ctx}: should be an object, is {v}");
    DEV_KEYS.map(|k| num(v, k, ctx))
}

fn points(doc: &Value) -> &Vec<Value> {
    doc.get("points")
        .and_then(Value::as_array)
        .expect("`points` is an array")
}

fn assert_rel(a: f64, b: f64, tol: f64, what: &str) {
    eprintln!("{what}");
    assert_relative_eq!(a, b, max_relative = tol);
}

#[test]
fn frequency_sweep_json_and_csv_have_the_documented_shape() {
    let dir = tempfile::tempdir().unwrap();
    let doc = sweep_ok(
        dir.path(),
        "freq",
        &["--param", FREQ, "--from", "5", "--to", "50", "--step", "5"],
        true,
    );
    assert_eq!(doc["param"], Value::String(FREQ.into()));
    assert!(doc["measure"].is_string(), "measure: {}", doc["measure"]);
    assert_eq!(
        doc["measure"], "psi_w",
        "the bundled problem's default measure"
    );
    let rigid = deviation(&doc["rigid"], "top-level rigid");
    assert!(rigid[0].abs() > 0.0, "the rigid baseline deviates");

    let pts = points(&doc);
    assert_eq!(pts.len(), 10);
    for (k, p) in pts.iter().enumerate() {
        let ctx = format!("point {k}");
        let value = num(p, "value", &ctx);
        assert_eq!(value, 5.0 * (k + 1) as f64, "{ctx}: grid value");
        let d = deviation(p, &ctx);
        let ratio = num(p, "ratio", &ctx);
        assert_rel(
            ratio,
            d[0].abs() / rigid[0].abs(),
            1e-12,
            &format!("{ctx}: ratio"),
        );
        // The frequency does not touch the rocket: every point's rigid baseline is the top one.
        assert_eq!(
            deviation(&p["rigid"], &ctx),
            rigid,
            "{ctx}: per-point rigid"
        );
    }

    let csv = std::fs::read_to_string(dir.path().join("freq.csv")).expect("CSV written");
    let lines: Vec<&str> = csv.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 11, "header + 10 rows:\n{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], FREQ);
    for k in ["d_psi_w_rad", "d_gamma_rad", "d_y_m", "d_z_m", "ratio"] {
        assert!(header.contains(&k), "CSV header lacks {k}: {}", lines[0]);
    }
    for (k, row) in lines[1..].iter().enumerate() {
        let cells: Vec<f64> = row
            .split(',')
            .map(|c| {
                c.parse()
                    .unwrap_or_else(|_| panic!("row {k}: {c:?} not a number"))
            })
            .collect();
        assert_eq!(cells.len(), header.len(), "row {k}: {row}");
        assert_eq!(cells[0], 5.0 * (k + 1) as f64, "row {k}: value");
        let ratio_col = header.iter().position(|h| *h == "ratio").unwrap();
        // serde_json's default float parser may be one ulp off the written (shortest
        // round-trip) text; Rust's `str::parse` used for the CSV is exact.
        assert_rel(
            cells[ratio_col],
            num(&pts[k], "ratio", "json"),
            1e-15,
            &format!("row {k}: CSV ratio vs JSON"),
        );
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--param", FREQ, "--from", "5", "--to", "50", "--step", "5"];
    let mut texts = Vec::new();
    for threads in ["1", "2"] {
        let mut a = args.to_vec();
        a.extend(["--threads", threads]);
        sweep_ok(dir.path(), &format!("t{threads}"), &a, true);
        texts.push((
            std::fs::read(dir.path().join(format!("t{threads}.json"))).unwrap(),
            std::fs::read(dir.path().join(format!("t{threads}.csv"))).unwrap(),
        ));
    }
    assert!(
        texts[0].0 == texts[1].0,
        "JSON differs between 1 and 2 threads"
    );
    assert!(
        texts[0].1 == texts[1].1,
        "CSV differs between 1 and 2 threads"
    );
}

#[test]
fn a_key_that_changes_the_rocket_gets_a_rigid_baseline_per_point() {
    let dir = tempfile::tempdir().unwrap();
    let key = "imperfections.thrust_misalignment_y_rad";
    let doc = sweep_ok(
        dir.path(),
        "alpha",
        &[
            "--param", key, "--from", "0.005", "--to", "0.01", "--step", "0.005",
        ],
        false,
    );
    assert_eq!(doc["param"], Value::String(key.into()));
    let top = deviation(&doc["rigid"], "top-level rigid");
    let pts = points(&doc);
    assert_eq!(pts.len(), 2);
    assert_eq!(num(&pts[0], "value", "p0"), 0.005);
    assert_eq!(num(&pts[1], "value", "p1"), 0.01);
    let r0 = deviation(&pts[0]["rigid"], "point 0 rigid");
    let r1 = deviation(&pts[1]["rigid"], "point 1 rigid");
    assert_ne!(r0, r1, "the rigid baseline follows the misalignment");
    // The file's own value is 0.01: that point's baseline is the unswept one.
    assert_eq!(r1, top);
    // Half the misalignment, roughly half the rigid deviation (linear to first order).
    assert_rel(
        r0[0],
        0.5 * r1[0],
        0.05,
        "rigid d_psi_w at half the misalignment",
    );
    for (k, (p, r)) in pts.iter().zip([r0, r1]).enumerate() {
        let ctx = format!("point {k}");
        let d = deviation(p, &ctx);
        assert_rel(
            num(p, "ratio", &ctx),
            d[0].abs() / r[0].abs(),
            1e-12,
            &format!("{ctx}: ratio against its own rigid baseline"),
        );
    }
}

#[test]
fn robust_shortcut_reports_rms_and_their_ratio() {
    let dir = tempfile::tempdir().unwrap();
    let doc = sweep_ok(
        dir.path(),
        "robust",
        &[
            "--param", FREQ, "--from", "10", "--to", "40", "--step", "10", "--robust", "shortcut",
        ],
        true,
    );
    assert_eq!(doc["robust"], "shortcut");
    let pts = points(&doc);
    assert_eq!(pts.len(), 4);
    for (k, p) in pts.iter().enumerate() {
        let ctx = format!("point {k}");
        let rms = num(p, "rms", &ctx);
        let rigid_rms = num(p, "rigid_rms", &ctx);
        assert!(
            rms > 0.0 && rigid_rms > 0.0,
            "{ctx}: rms {rms}, rigid {rigid_rms}"
        );
        assert_rel(
            num(p, "ratio", &ctx),
            rms / rigid_rms,
            1e-12,
            &format!("{ctx}: ratio"),
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("robust.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(",rms,rigid_rms,static_sag_rad"),
        "CSV header: {header}"
    );
    // Without --robust the points carry no rms (the bundled problem's default is "none").
    let plain = sweep_ok(
        dir.path(),
        "plain",
        &["--param", FREQ, "--from", "10", "--to", "10", "--step", "1"],
        false,
    );
    let p = &points(&plain)[0];
    assert!(
        p.get("rms").is_none() && p.get("rigid_rms").is_none(),
        "{p}"
    );
}

/// A sweep that must fail with exit code 2, a message containing every `needles` string, no
/// panic, and neither --out nor --csv written.
fn rejects(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let csv = dir.path().join("out.csv");
    let mut full: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    full.extend([
        "--out".into(),
        json.display().to_string(),
        "--csv".into(),
        csv.display().to_string(),
    ]);
    let refs: Vec<&str> = full.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = sweep(&refs);
    assert_eq!(
        code, 2,
        "{args:?}: exit code\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
    for n in needles {
        assert!(
            stderr.contains(n),
            "{args:?}: message should mention {n:?}:\n{stderr}"
        );
    }
    assert!(!json.exists(), "{args:?}: --out written on failure");
    assert!(!csv.exists(), "{args:?}: --csv written on failure");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "{args:?}: left files behind"
    );
}

const GRID: [&str; 6] = ["--from", "5", "--to", "50", "--step", "5"];

fn with_grid<'a>(head: &[&'a str], tail: &[&'a str]) -> Vec<&'a str> {
    let mut v = head.to_vec();
    v.extend(GRID);
    v.extend(tail);
    v
}

#[test]
fn unknown_key_is_rejected() {
    rejects(
        &with_grid(&["--param", "launcher.frequncy_hz"], &[]),
        &["launcher.frequncy_hz", "unknown field"],
    );
    rejects(
        &with_grid(&["--param", "nosuchtable.frequency_hz"], &[]),
        &["nosuchtable"],
    );
}

#[test]
fn string_key_is_rejected() {
    rejects(
        &with_grid(&["--param", "launcher.kind"], &[]),
        &["launcher.kind", "not a number"],
    );
}

#[test]
fn bad_grids_are_rejected() {
    let grids: [&[&str]; 4] = [
        &["--from", "5", "--to", "50", "--step", "0"],
        &["--from", "10", "--to", "5", "--step", "5"],
        &["--from", "5", "--to", "50", "--step=-1"],
        &["--from", "nan", "--to", "50", "--step", "5"],
    ];
    for grid in grids {
        let mut a = vec!["--param", FREQ];
        a.extend(grid);
        rejects(&a, &["--from", "--step"]);
    }
    // Too many points.
    rejects(
        &[
            "--param", FREQ, "--from", "5", "--to", "50", "--step", "1e-9",
        ],
        &["points"],
    );
}

#[test]
fn bad_measure_robust_and_threads_are_rejected() {
    rejects(
        &with_grid(&["--param", FREQ], &["--measure", "foo"]),
        &["--measure", "foo"],
    );
    rejects(
        &with_grid(&["--param", FREQ], &["--robust", "foo"]),
        &["--robust", "foo"],
    );
    rejects(
        &with_grid(&["--param", FREQ], &["--threads", "0"]),
        &["--threads"],
    );
}

#[test]
fn a_value_that_fails_validation_names_the_key() {
    // The first grid value already fails (checked before any flight).
    rejects(
        &["--param", FREQ, "--from", "-5", "--to", "5", "--step", "5"],
        &[FREQ, "-5"],
    );
    // The first value is fine, the last is out of range: every point is validated up front.
    rejects(
        &[
            "--param", FREQ, "--from", "9990", "--to", "10010", "--step", "10",
        ],
        &[FREQ, "10010"],
    );
    // Valid for the schema, but the physics rejects it part-way through the grid: the sweep
    // goes on, and lists the point as failed with the key at fault (issue 22 item 4).
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("d.json");
    let (code, out, err) = sweep(&[
        "--param",
        "rail.detent_force_n",
        "--from",
        "8170",
        "--to",
        "208170",
        "--step",
        "100000",
        "--out",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), 2, "{v}");
    let failed = v["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1, "{v}");
    assert_eq!(failed[0]["value"], 208170.0);
    assert!(
        failed[0]["reason"]
            .as_str()
            .unwrap()
            .contains("rail.detent_force_n"),
        "{v}"
    );
}

#[test]
fn an_unwritable_output_leaves_no_other_output_behind() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let csv = dir.path().join("no_such_dir").join("out.csv");
    let (code, _, stderr) = sweep(&[
        "--param",
        FREQ,
        "--from",
        "5",
        "--to",
        "10",
        "--step",
        "5",
        "--out",
        &json.display().to_string(),
        "--csv",
        &csv.display().to_string(),
    ]);
    assert_eq!(code, 1, "a write failure is a runtime failure:\n{stderr}");
    assert!(
        stderr.contains("out.csv"),
        "message names the file:\n{stderr}"
    );
    assert!(!json.exists(), "--out written although --csv failed");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "temp files left behind"
    );
}

/// A measure with nothing to compare on the rigid launcher is an input error naming the
/// measure, not a NaN column: no imperfection at all, or a single-plane measure of an error in
/// the other plane.
#[test]
fn a_zero_rigid_measure_is_an_input_error() {
    let out = Command::cargo_bin("launchopt")
        .unwrap()
        .args([
            "sweep",
            "problems/cochran1980_nontipoff_loaded.toml",
            "--param",
            "launcher.frequency_hz",
            "--from",
            "5",
            "--to",
            "6",
            "--step",
            "1",
            "--measure",
            "psi_w",
            "--set",
            "imperfections.thrust_misalignment_y_rad=0",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--measure") && err.contains("psi_w"), "{err}");
    assert!(err.contains("no imperfection"), "{err}");
}

/// SIGTERM (as Ctrl-C) during a long sweep: it stops within a second, writes the points
/// finished marked `"interrupted": true`, and exits 130.
#[cfg(unix)]
#[test]
fn sigterm_stops_a_sweep_within_a_second_with_the_points_done() {
    use std::time::Duration;
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("launchopt"))
        .arg("sweep")
        .arg(problem())
        .args([
            "--param", FREQ, "--from", "1", "--to", "50", "--step", "0.005",
        ])
        .args(["--threads", "2", "--out"])
        .arg(&json)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Ready: the first plain progress line (stderr is a pipe) comes when a point is done.
    let stderr = crate::common::Stderr::of(&mut child);
    stderr.wait_for("sweep: ");
    let (status, took) = crate::common::signal_and_wait(&mut child, libc::SIGTERM);
    assert!(took < Duration::from_secs(1), "{took:?}");
    assert_eq!(status.code(), Some(130));
    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["interrupted"], Value::Bool(true));
    let n = v["points"].as_array().unwrap().len();
    assert!(n > 0 && n < 9801, "{n} points");
}

/// Issue 22 item 4: a sweep goes on past a point it cannot fly (the launcher too soft to carry
/// the rocket's weight), listing it as failed with why, and marks a point whose launcher sags
/// more than 50 mrad under the weight; the JSON and CSV carry the sag of every point.
#[test]
fn a_sweep_marks_failed_and_soft_points_and_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let (json, csv) = (dir.path().join("s.json"), dir.path().join("s.csv"));
    let (code, out, err) = sweep(&[
        "--param",
        FREQ,
        "--from",
        "0.1",
        "--to",
        "5.3",
        "--step",
        "1.2",
        "--set",
        "launcher.inertia_kgm2=40",
        "--out",
        json.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let failed = v["failed"].as_array().unwrap();
    assert!(!failed.is_empty(), "{v}");
    assert_eq!(failed[0]["value"], 0.1);
    assert!(
        failed[0]["reason"].as_str().unwrap().contains("too soft"),
        "{v}"
    );
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len() + failed.len(), 5, "{v}");
    let sags: Vec<f64> = points
        .iter()
        .map(|p| p["static_sag_rad"].as_f64().unwrap())
        .collect();
    // Softer is saggier: the sag falls as the frequency rises; the 1.3 Hz point is soft.
    assert!(sags.windows(2).all(|w| w[1] < w[0]), "{sags:?}");
    assert!(sags[0] > 0.05, "{sags:?}");
    assert!(out.contains("soft*") && out.contains("failed: "), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.lines().next().unwrap().ends_with("static_sag_rad"),
        "{text}"
    );
}

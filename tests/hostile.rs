//! Hostile input and faults: a terminal that cannot be written, outputs aimed at inputs,
//! silent-wrong inputs now rejected or warned about, untrusted text, and a scan of every
//! output of every bundled problem for NaN, inf and null.

use std::path::{Path, PathBuf};

use assert_cmd::Command;

const PROBLEM: &str = "problems/cochran1980_nontipoff.toml";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("launchopt")
        .expect("binary")
        .current_dir(root())
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A full disk behind stdout: one line on stderr and exit 1, never a panic (101); the results
/// asked for with --out are written first.
#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_is_an_error_not_a_panic_and_loses_no_result() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("t.json");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full exists on Linux");
    let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("launchopt"))
        .current_dir(root())
        .args(["simulate", PROBLEM, "--out"])
        .arg(&json)
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(json.exists(), "the result was lost");
}

/// Outputs aimed at the input, or two outputs at one path: exit 2 before any work, the input
/// untouched.
#[test]
fn an_output_on_an_input_or_on_another_output_is_refused() {
    let before = std::fs::read(root().join(PROBLEM)).unwrap();
    for args in [
        vec!["simulate", PROBLEM, "--out", PROBLEM],
        vec!["simulate", PROBLEM, "--csv", PROBLEM],
        vec![
            "sweep",
            PROBLEM,
            "--param",
            "launcher.frequency_hz",
            "--from",
            "3",
            "--to",
            "4",
            "--step",
            "1",
            "--out",
            "/tmp/launchopt-same.json",
            "--csv",
            "/tmp/launchopt-same.json",
        ],
        vec![
            "solve",
            "problems/cochran1980_solve_frequency.toml",
            "--out",
            "problems/cochran1980_solve_frequency.toml",
        ],
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("--out") || err.contains("--csv"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read(root().join(PROBLEM)).unwrap(), before);
    // A problem whose base is the output target: the base is an input too.
    let dir = tempfile::tempdir().unwrap();
    let base = root().join(PROBLEM);
    let top = dir.path().join("top.toml");
    std::fs::write(&top, format!("base = {:?}\n", base.display().to_string())).unwrap();
    let (code, _, err) = run(&[
        "simulate",
        top.to_str().unwrap(),
        "--out",
        base.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(std::fs::read(&base).unwrap(), before);
}

/// Inputs that used to fly to a silently wrong answer: each is an input error naming its key.
#[test]
fn silent_wrong_inputs_are_rejected_naming_the_key() {
    for (sets, key) in [
        (vec!["launch.elevation_deg=-10"], "launch.elevation_deg"),
        (
            vec!["environment.pivot_height_m=-10"],
            "environment.pivot_height_m",
        ),
        (
            vec!["end.condition=impact", "launch.elevation_deg=0"],
            "launch.elevation_deg",
        ),
        (
            vec![
                "rail.tipoff_length_m=0.3",
                "rail.tipoff_pivot_from_nose_m=0.5",
            ],
            "rail.tipoff_pivot_from_nose_m",
        ),
        (
            vec!["rocket.aero.axial_force_coeff=-0.3"],
            "rocket.aero.axial_force_coeff",
        ),
        (
            vec!["environment.temperature_k=1e-308"],
            "environment.temperature_k",
        ),
        (vec!["integrator.h_max_s=1e-300"], "integrator.h_max_s"),
        (
            vec!["rocket.mass_ignition_kg=1e308"],
            "rocket.mass_ignition_kg",
        ),
    ] {
        let mut args = vec!["simulate", PROBLEM];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{sets:?}: {err}");
        assert!(err.contains(key), "{sets:?}: {err}");
        // Numbers in short form, never hundreds of digits.
        assert!(err.len() < 400, "{sets:?}: {err}");
    }
}

/// Values no rocket or launcher has, which used to break the flight down numerically (exit 1,
/// "non-finite state", "step size collapsed"): each is an input error whose message starts
/// with its key, found at load or by the launcher's equilibrium.
#[test]
fn impossible_values_are_input_errors_naming_the_key() {
    for (set, key) in [
        ("rocket.mass_burnout_kg=1e-300", "rocket.mass_burnout_kg"),
        (
            "rocket.inertia_transverse_ignition_kgm2=1e300",
            "rocket.inertia_transverse_ignition_kgm2",
        ),
        (
            "rocket.inertia_axial_burnout_kgm2=1e-300",
            "rocket.inertia_axial_burnout_kgm2",
        ),
        (
            "rocket.aero.reference_area_m2=1e15",
            "rocket.aero.reference_area_m2",
        ),
        (
            "rocket.aero.reference_length_m=1e15",
            "rocket.aero.reference_length_m",
        ),
        (
            "rocket.aero.roll_damping_clp=1e15",
            "rocket.aero.roll_damping_clp",
        ),
        (
            "rocket.aero.pitch_damping_cmq=1e4",
            "rocket.aero.pitch_damping_cmq[0]",
        ),
        (
            "rocket.aero.axial_force_coeff=1e4",
            "rocket.aero.axial_force_coeff[0]",
        ),
        ("rocket.thrust.scale=1e12", "rocket.thrust.force_n"),
        ("launcher.inertia_kgm2=1e300", "launcher.inertia_kgm2"),
        ("launcher.frequency_hz=1e-300", "launcher.frequency_hz"),
        ("launcher.inertia_kgm2=1e-5", "launcher.frequency_hz"),
        ("integrator.atol=1e-300", "integrator.atol"),
        ("rail.detent_force_n=1e15", "rail.detent_force_n"),
        ("end.time_s=1e-300", "end.time_s"),
    ] {
        let (code, _, err) = run(&["simulate", PROBLEM, "--set", set]);
        assert_eq!(code, 2, "{set}: {err}");
        assert!(err.starts_with(&format!("error: {key}")), "{set}: {err}");
        assert!(err.len() < 600, "{set}: {err}");
    }
}

/// A constraint nothing can violate, and a limit that would make g infinite.
#[test]
fn impossible_constraints_are_input_errors() {
    for (set, key) in [
        (
            "design.constraints.max_tipoff_angle_rad=0.01",
            "max_tipoff_angle_rad",
        ),
        (
            "design.constraints.max_launcher_deflection_rad=1e-308",
            "max_launcher_deflection_rad",
        ),
    ] {
        let (code, _, err) = run(&[
            "solve",
            "problems/cochran1980_solve_frequency.toml",
            "--set",
            set,
        ]);
        assert_eq!(code, 2, "{set}: {err}");
        assert!(err.contains(key), "{set}: {err}");
    }
}

/// Limits are input errors naming the key and the limit, found at once (not minutes later).
#[test]
fn limits_are_errors_found_at_once() {
    let t = std::time::Instant::now();
    let sweep = |step: &'static str| {
        vec![
            "sweep",
            PROBLEM,
            "--param",
            "launcher.frequency_hz",
            "--from",
            "1",
            "--to",
            "50",
            "--step",
            step,
        ]
    };
    for (args, needle) in [
        (sweep("1e-300"), "at most 100,001"),
        (sweep("0.0001"), "at most 100,001"),
        (
            vec![
                "simulate",
                "problems/mrl1977_6in.toml",
                "--set",
                "salvo.ripples=10000",
            ],
            "salvo.ripples",
        ),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    let n = 100_001;
    let times: Vec<String> = (0..n).map(|i| format!("{}", i as f64 * 1e-5)).collect();
    let force: Vec<&str> = (0..n).map(|_| "1000.0").collect();
    std::fs::write(
        &big,
        format!(
            "base = {:?}\n[rocket.thrust]\ntime_s = [{}]\nforce_n = [{}]\n",
            root().join(PROBLEM).display().to_string(),
            times.join(","),
            force.join(",")
        ),
    )
    .unwrap();
    let (code, _, err) = run(&["simulate", big.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("rocket.thrust.time_s") && err.contains("at most 100000"),
        "{err}"
    );
    assert!(t.elapsed() < std::time::Duration::from_secs(30));
}

/// Keys the chosen model ignores are warned about; control characters in names are escaped;
/// an absurd thread count is capped with a warning.
#[test]
fn ignored_keys_untrusted_text_and_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let sw = dir.path().join("sw.json");
    let (code, _, err) = run(&[
        "simulate",
        PROBLEM,
        "--set",
        "environment.atmosphere=us1976",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: environment.density_kgm3"), "{err}");
    let (code, out, _) = run(&["simulate", PROBLEM, "--set", "name=\"a\\u001b[31mb\""]);
    assert_eq!(code, 0);
    assert!(!out.contains('\u{1b}'), "raw escape printed: {out:?}");
    assert!(out.contains("\\u{1b}"), "{out}");
    let (code, _, err) = run(&[
        "sweep",
        PROBLEM,
        "--param",
        "launcher.frequency_hz",
        "--from",
        "3",
        "--to",
        "4",
        "--step",
        "1",
        "--threads",
        "100000",
        "--out",
        sw.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: --threads 100000"), "{err}");
    // A run-time caution is in the JSON as on stderr.
    let w = json_warnings(&sw);
    assert_eq!(w, stderr_warnings(&err));
    assert!(w.iter().any(|l| l.starts_with("--threads 100000")), "{w:?}");
}

/// The `"warnings"` array of a JSON output (which every JSON output carries).
fn json_warnings(path: &Path) -> Vec<String> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let w = v
        .get("warnings")
        .and_then(|w| w.as_array())
        .unwrap_or_else(|| panic!("{}: no \"warnings\" array", path.display()));
    w.iter()
        .map(|s| s.as_str().expect("a warning is a string").to_string())
        .collect()
}

/// The `warning: ` lines of a run's stderr.
fn stderr_warnings(err: &str) -> Vec<String> {
    err.lines()
        .filter_map(|l| l.strip_prefix("warning: "))
        .map(str::to_string)
        .collect()
}

/// The warnings a run prints are the warnings its JSON carries: doubtful input (a loose
/// tolerance, a key the atmosphere ignores); run-time cautions in
/// `ignored_keys_untrusted_text_and_thread_counts`.
#[test]
fn warnings_are_in_the_json_as_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let j = dir.path().join("s.json");
    let (code, _, err) = run(&[
        "simulate",
        PROBLEM,
        "--set",
        "integrator.atol=1e-2",
        "--set",
        "environment.atmosphere=us1976",
        "--out",
        j.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let w = json_warnings(&j);
    assert_eq!(w, stderr_warnings(&err));
    assert!(w.iter().any(|l| l.starts_with("integrator.atol")), "{w:?}");
    assert!(
        w.iter().any(|l| l.starts_with("environment.density_kgm3")),
        "{w:?}"
    );
}

/// Every JSON and CSV a successful run writes — simulate and linearize on every bundled
/// problem, sweeps at a few edge settings — holds no NaN, inf or null.
#[test]
fn no_nan_inf_or_null_in_any_successful_output() {
    let dir = tempfile::tempdir().unwrap();
    let bad = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .find(|w| ["NaN", "nan", "inf", "Infinity", "null"].contains(w))
            .map(|w| format!("{}: {w}", path.display()))
    };
    let mut problems: Vec<PathBuf> = std::fs::read_dir(root().join("problems"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    problems.sort();
    let mut outputs = Vec::new();
    for (k, p) in problems.iter().enumerate() {
        let p = p.to_str().unwrap();
        let j = dir.path().join(format!("sim{k}.json"));
        let c = dir.path().join(format!("sim{k}.csv"));
        let (code, _, err) = run(&[
            "simulate",
            p,
            "--out",
            j.to_str().unwrap(),
            "--csv",
            c.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{p}: {err}");
        assert_eq!(json_warnings(&j), stderr_warnings(&err), "{p}");
        let l = dir.path().join(format!("lin{k}.json"));
        let (code, _, err) = run(&["linearize", p, "--out", l.to_str().unwrap()]);
        assert_eq!(code, 0, "{p}: {err}");
        assert_eq!(json_warnings(&l), stderr_warnings(&err), "{p}");
        outputs.extend([j, c, l]);
    }
    for (k, extra) in [
        vec![],
        vec!["--set", "launcher.damping_ratio=0"],
        vec!["--set", "rail.spin_at_eog_hz=0"],
        vec!["--measure", "angular", "--robust", "sampled"],
    ]
    .into_iter()
    .enumerate()
    {
        let j = dir.path().join(format!("sweep{k}.json"));
        let c = dir.path().join(format!("sweep{k}.csv"));
        let mut args = vec![
            "sweep",
            PROBLEM,
            "--param",
            "launcher.frequency_hz",
            "--from",
            "2",
            "--to",
            "12",
            "--step",
            "5",
            "--out",
            j.to_str().unwrap(),
            "--csv",
            c.to_str().unwrap(),
        ];
        args.extend(extra);
        let (code, _, err) = run(&args);
        if code == 0 {
            assert_eq!(json_warnings(&j), stderr_warnings(&err), "{args:?}");
            outputs.extend([j, c]);
        } else {
            // A measure that cannot be formed is an input error, and nothing is written.
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(!j.exists() && !c.exists());
        }
    }
    let found: Vec<String> = outputs.iter().filter_map(|p| bad(p)).collect();
    assert!(found.is_empty(), "{found:?}");
}

/// Outputs aimed at special paths: a device is written in place (never replaced by a file), a
/// symbolic link is followed (the link stays a link), a shard file may not overwrite its
/// problem, and a merge may not write over a shard.
#[cfg(unix)]
#[test]
fn special_output_paths_are_written_through_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) = run(&["simulate", PROBLEM, "--out", "/dev/null"]);
    assert_eq!(code, 0, "{err}");
    let m = std::fs::metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device(), "/dev/null was replaced");
    let real = dir.path().join("real.csv");
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let (code, _, err) = run(&["simulate", PROBLEM, "--csv", link.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&real).unwrap().starts_with("t_s,"));
    // A shard written onto its own problem file is refused, and the file is untouched.
    for e in std::fs::read_dir(root().join("problems")).unwrap() {
        let e = e.unwrap().path();
        std::fs::copy(&e, dir.path().join(e.file_name().unwrap())).unwrap();
    }
    let p = dir.path().join("cochran1980_montecarlo.toml");
    let before = std::fs::read(&p).unwrap();
    let ps = p.to_str().unwrap();
    let (code, _, err) = run(&["montecarlo", ps, "--n", "4", "--shard", "0/2", "--out", ps]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is an input of this run"), "{err}");
    assert_eq!(std::fs::read(&p).unwrap(), before);
    let shard = dir.path().join("s0.json");
    let (code, _, err) = run(&[
        "montecarlo",
        ps,
        "--n",
        "4",
        "--shard",
        "0/1",
        "--out",
        shard.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let s = shard.to_str().unwrap();
    let (code, _, err) = run(&["merge", s, s]);
    assert_eq!(code, 2, "{err}");
    assert!(shard.is_file());
}

/// Inputs that never end or are too large are refused at once: a device as the problem file,
/// a pod of more tubes than any launcher has; a run that fails writes nothing.
#[test]
fn endless_inputs_are_refused_and_failed_runs_write_nothing() {
    let t = std::time::Instant::now();
    let (code, _, err) = run(&["simulate", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("16777216 bytes"), "{err}");
    let cols = format!(
        "tubes.column_offsets_m=[{}]",
        (0..2000)
            .map(|i| format!("{}.0", i))
            .collect::<Vec<_>>()
            .join(",")
    );
    let (code, _, err) = run(&["simulate", "problems/mrl1977_6in.toml", "--set", &cols]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("tubes.column_offsets_m") && err.contains("at most 1000"),
        "{err}"
    );
    assert!(t.elapsed().as_secs_f64() < 10.0, "{:?}", t.elapsed());
    // A trade whose every design fails (a spin no rail twist gives) exits 2 and writes nothing.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let (code, _, err) = run(&[
        "trade",
        PROBLEM,
        "--x",
        "rail.spin_at_eog_hz",
        "--from",
        "900",
        "--to",
        "950",
        "--step",
        "50",
        "--y",
        "launcher.damping_ratio",
        "--from",
        "0.1",
        "--to",
        "0.2",
        "--step",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_ne!(code, 0, "{err}");
    assert!(!out.exists(), "a failed trade wrote {}", out.display());
}

/// A value of the wrong type for a key that takes one of several names lists the names.
#[test]
fn a_wrong_type_for_a_named_choice_lists_the_names() {
    for (set, names) in [
        (
            "environment.gravity=3",
            "\"flat\", \"inverse_square\", \"flat_inverse_square\", \"none\"",
        ),
        ("launcher.frequency_basis=true", "\"unloaded\", \"loaded\""),
    ] {
        let (code, _, err) = run(&["simulate", PROBLEM, "--set", set]);
        assert_eq!(code, 2, "{set}: {err}");
        assert!(
            err.starts_with(&format!("error: {}", set.split('=').next().unwrap())),
            "{err}"
        );
        assert!(err.contains(&format!("allowed: {names}")), "{set}: {err}");
    }
}

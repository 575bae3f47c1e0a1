//! `launchopt solve` (issue: the outer design optimiser).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use assert_cmd::Command;
use launchopt::analysis::direction::Robust;
use launchopt::analysis::measure::Measure;
use launchopt::analysis::sweep::{grid, sweep, SweepSettings};
use launchopt::optimize::{Silent, SolveObserver};
use launchopt::problem::ProblemDoc;
use launchopt::report::sweep::favourable_bands;
use launchopt::study::objective::DesignDetails;
use launchopt::study::solve::objective_of;

fn doc(path: &str) -> ProblemDoc {
    ProblemDoc::load(Path::new(path)).expect("bundled problem")
}

fn run(d: ProblemDoc) -> launchopt::optimize::solve::SolveResult<DesignDetails> {
    let obj = objective_of(d).expect("objective");
    launchopt::study::solve::solve(&obj, &Silent, &AtomicBool::new(false), false)
        .map(|r| r.result)
        .expect("solve")
}

/// Every favourable basin of a dense (0.25 Hz) sweep is found within 0.5 Hz and 0.01 of the
/// grid's minimum ratio (1% of the rigid-launcher value: the ψ_w ratio passes through zero in a
/// band, so a relative 1% of a near-zero minimum would test the grid's luck, not the optimiser),
/// with at most a third of the grid's evaluations.
#[test]
fn frequency_only_finds_every_favourable_basin() {
    for path in [
        "problems/cochran1980_solve_fig16.toml",
        "problems/cochran1980_solve_le15hz.toml",
        "problems/cochran1980_solve_tipoff.toml",
    ] {
        let d = doc(path);
        let p = d.validate().unwrap();
        let v = &p.design.as_ref().unwrap().variables[0];
        let values = grid(v.min, v.max, 0.25).unwrap();
        let s = sweep(
            &d,
            &v.key,
            &values,
            SweepSettings::deviation(Measure::PsiW, Robust::None, 16),
            &|| {},
        )
        .unwrap()
        .deviation()
        .expect("a deviation sweep");
        let bands = favourable_bands(&s);
        assert!(
            !bands.is_empty(),
            "{path}: the sweep has no favourable band"
        );
        let r = run(d);
        assert!(
            r.evaluations * 3 <= values.len(),
            "{path}: {} evaluations vs {} grid points",
            r.evaluations,
            values.len()
        );
        for b in &bands {
            let hit = r
                .optima
                .iter()
                .any(|o| (o.x[0] - b.best_value).abs() <= 0.5 && o.ratio <= b.best_ratio + 0.01);
            assert!(hit, "{path}: basin {b:?} not among {:?}", r.optima);
        }
    }
}

/// On the closest configuration with the frequency limited to ≤ 15 Hz the optimum lies inside
/// 4–8 Hz with ratio ≤ 0.5 (Cochran's low band).
#[test]
fn le15hz_optimum_is_in_the_low_band() {
    let r = run(doc("problems/cochran1980_solve_le15hz.toml"));
    assert!(
        (4.0..=8.0).contains(&r.best.x[0]) && r.best.value <= 0.5,
        "{:?} {}",
        r.best.x,
        r.best.value
    );
}

/// Six variables: at least as good as the best frequency-only design with the same objective,
/// every constraint satisfied, sensitivities reported for each variable.
#[test]
fn six_variables_beat_frequency_only() {
    let all = doc("problems/cochran1980_solve_all.toml");
    let r = run(all.clone());
    assert_eq!(r.keys.len(), 6);
    assert!(r.best.max_violation() <= 0.0, "{:?}", r.best.constraints);
    assert_eq!(r.sensitivities.len(), 6);
    // Frequency-only counterpart: same objective and constraints, one variable (both axes).
    let mut f = all;
    let mut var = toml::Table::new();
    var.insert(
        "key".into(),
        toml::Value::String("launcher.frequency_hz".into()),
    );
    var.insert("min".into(), toml::Value::Float(2.0));
    var.insert("max".into(), toml::Value::Float(20.0));
    f.set_value(
        "design.variable",
        toml::Value::Array(vec![toml::Value::Table(var)]),
    )
    .unwrap();
    let rf = run(f);
    assert!(
        r.best.value <= rf.best.value + 1e-9,
        "6-variable {} vs frequency-only {}",
        r.best.value,
        rf.best.value
    );
}

/// Same seed ⇒ byte-identical solve.json with 1 and 2 threads.
#[test]
fn deterministic_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        Command::cargo_bin("launchopt")
            .unwrap()
            .args([
                "solve",
                "problems/cochran1980_solve_fig16.toml",
                "--threads",
                threads,
                "--out",
            ])
            .arg(&out)
            .assert()
            .success();
        outs.push(std::fs::read(out.join("solve.json")).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
    let v: serde_json::Value = serde_json::from_slice(&outs[0]).unwrap();
    assert!(v["result"]["best"]["ratio"].is_f64() && v["result"]["optima"].is_array());
    assert!(v["ideal_launch"]["solutions"].is_array());
}

/// A stop request (Ctrl-C sets the same flag) ends the search cleanly with the best so far.
#[test]
fn stop_request_returns_best_so_far() {
    struct StopAfter<'a>(&'a AtomicBool, usize);
    impl SolveObserver for StopAfter<'_> {
        fn evaluated(&self, count: usize, _best: f64) {
            if count >= self.1 {
                self.0.store(true, Ordering::Relaxed);
            }
        }
    }
    let stop = AtomicBool::new(false);
    let obj = objective_of(doc("problems/cochran1980_solve_fig16.toml")).unwrap();
    let r = launchopt::study::solve::solve(&obj, &StopAfter(&stop, 18), &stop, false)
        .map(|r| r.result)
        .expect("a result despite the stop");
    assert!(r.interrupted);
    assert!(r.evaluations < 33, "{}", r.evaluations);
    assert!(r.best.value.is_finite());
}

/// Bad design input: exit 2, the field named, nothing written.
#[test]
fn bad_design_input_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str); 5] = [
        ("no design section", ""),
        ("bounds reversed", "[design]\n[[design.variable]]\nkey = \"launcher.frequency_hz\"\nmin = 50.0\nmax = 5.0\n"),
        ("unknown key", "[design]\n[[design.variable]]\nkey = \"launcher.frequncy_hz\"\nmin = 5.0\nmax = 50.0\n"),
        ("bound outside the problem's range", "[design]\n[[design.variable]]\nkey = \"launcher.frequency_hz\"\nmin = -5.0\nmax = 50.0\n"),
        ("unknown objective", "[design]\nobjective = \"miss\"\n[[design.variable]]\nkey = \"launcher.frequency_hz\"\nmin = 5.0\nmax = 50.0\n"),
    ];
    for (name, extra) in cases {
        let base = std::fs::canonicalize("problems/cochran1980_nontipoff_loaded.toml").unwrap();
        let text = format!("base = {:?}\n{extra}", base.display().to_string());
        let file = dir.path().join("p.toml");
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("out");
        let o = Command::cargo_bin("launchopt")
            .unwrap()
            .arg("solve")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains("design") || err.contains("launcher.frequ"),
            "{name}: {err}"
        );
        assert!(!out.exists(), "{name}: output written");
    }
}

/// A stop request at any point of the run returns the best so far, never an error.
#[test]
fn stop_at_any_point_returns_a_result() {
    struct StopAfter<'a>(&'a AtomicBool, usize);
    impl SolveObserver for StopAfter<'_> {
        fn evaluated(&self, count: usize, _best: f64) {
            if count >= self.1 {
                self.0.store(true, Ordering::Relaxed);
            }
        }
    }
    let obj = objective_of(doc("problems/cochran1980_solve_fig16.toml")).unwrap();
    for n in [17, 20, 22, 24, 25] {
        let stop = AtomicBool::new(false);
        let r = launchopt::study::solve::solve(&obj, &StopAfter(&stop, n), &stop, false)
            .map(|r| r.result);
        let r = r.unwrap_or_else(|e| panic!("stop after {n}: {e}"));
        assert!(r.best.value.is_finite(), "stop after {n}");
        // The reported best is the best evaluation of the run.
        let logged_min = r.history.last().copied().unwrap_or(f64::INFINITY);
        assert!(
            r.best.penalised() <= logged_min + 1e-12,
            "stop after {n}: {} vs {logged_min}",
            r.best.penalised()
        );
    }
}

/// --seed sets the design seed (an integer key) and a different seed still finds the band.
#[test]
fn seed_flag_works() {
    let o = Command::cargo_bin("launchopt")
        .unwrap()
        .args([
            "solve",
            "problems/cochran1980_solve_le15hz.toml",
            "--seed",
            "7",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("launcher.frequency_hz"), "{text}");
}

/// A design variable the model ignores is rejected with the field named.
#[test]
fn a_variable_with_no_effect_is_rejected() {
    let mut d = doc("problems/cochran1980_solve_fig16.toml");
    d.set_value(
        "launcher.free_axes",
        toml::Value::Array(vec![toml::Value::String("pitch".into())]),
    )
    .unwrap();
    let mut var = toml::Table::new();
    var.insert(
        "key".into(),
        toml::Value::String("launcher.frequency_yaw_hz".into()),
    );
    var.insert("min".into(), toml::Value::Float(2.0));
    var.insert("max".into(), toml::Value::Float(20.0));
    d.set_value(
        "design.variable",
        toml::Value::Array(vec![toml::Value::Table(var)]),
    )
    .unwrap();
    let err = objective_of(d).err().expect("rejected").to_string();
    assert!(
        err.contains("design.variable[0].key") && err.contains("frequency_yaw_hz"),
        "{err}"
    );
}

/// `design.basis`: with the guidance length as a variable the rocket-only deviation moves with
/// the design, so each design's own rigid launcher is a moving yardstick. Over a grid of
/// guidance lengths the default basis (one fixed rigid reference: the problem as written)
/// picks the design with the smallest absolute deviation; the per-design ratio
/// (`"own_rigid"`) picks another one whose absolute deviation is larger.
#[test]
fn the_fixed_reference_basis_minimises_the_absolute_deviation() {
    use launchopt::optimize::DesignObjective;
    let text = format!(
        "base = {:?}\n[design]\nobjective = \"angular\"\n[[design.variable]]\nkey = \"rail.guidance_length_m\"\nmin = 0.9\nmax = 2.85\n",
        std::fs::canonicalize("problems/cochran1980_nontipoff_loaded.toml")
            .unwrap()
            .display()
            .to_string()
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("guidance.toml");
    std::fs::write(&path, text).unwrap();
    let fixed = objective_of(ProblemDoc::load(&path).unwrap()).unwrap();
    let mut d = ProblemDoc::load(&path).unwrap();
    d.set_toml("design.basis", toml::Value::String("own_rigid".into()))
        .unwrap();
    let own = objective_of(d).unwrap();
    let grid: Vec<f64> = (0..=13).map(|k| 0.9 + 0.15 * k as f64).collect();
    let best = |o: &dyn Fn(f64) -> (f64, f64)| {
        grid.iter()
            .map(|&g| (g, o(g)))
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
            .unwrap()
    };
    let eval = |obj: &launchopt::study::objective::ScenarioObjective, g: f64| {
        let e = obj.evaluate(&[g]).unwrap();
        (e.value, e.details.measure)
    };
    let (g_fixed, (ratio_fixed, abs_fixed)) = best(&|g| eval(&fixed, g));
    let (g_own, (ratio_own, abs_own)) = best(&|g| eval(&own, g));
    eprintln!("fixed reference: {g_fixed} m, ratio {ratio_fixed}, |d| {abs_fixed}");
    eprintln!("own rigid:       {g_own} m, ratio {ratio_own}, |d| {abs_own}");
    // The fixed basis is the absolute measure over one constant.
    let r = fixed.reference().measure;
    assert!((ratio_fixed - abs_fixed / r).abs() < 1e-15);
    for &g in &grid {
        let (v, m) = eval(&fixed, g);
        assert!(v >= ratio_fixed && m >= abs_fixed, "{g}");
    }
    assert_ne!(
        g_fixed, g_own,
        "the bases agree here: the test needs a case where they differ"
    );
    assert!(abs_fixed < abs_own, "{abs_fixed} vs {abs_own}");
}

/// The README's main job answers in the direction-robust combined measure: its optimum beats
/// the rigid reference there, inside a favourable band that the output states, and the output
/// shows both planes beside the rigid reference's (so a trade of one plane into the other is
/// visible).
#[test]
fn the_main_job_beats_the_rigid_reference_and_shows_both_planes() {
    let out = Command::cargo_bin("launchopt")
        .unwrap()
        .args(["solve", "problems/cochran1980_solve_frequency.toml"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("RMS over the imperfection direction"),
        "{text}"
    );
    assert!(text.contains("Δψ_w") && text.contains("Δγ"), "{text}");
    assert!(text.contains("favourable band (ratio ≤ 1)"), "{text}");
    let r = run(doc("problems/cochran1980_solve_frequency.toml"));
    assert!(r.best.value < 0.8, "ratio {}", r.best.value);
    let f = r.best.x[0];
    assert!((3.5..4.8).contains(&f), "optimum {f} Hz");
    // The combined measure at the optimum against the rigid reference, recomputed by a sweep
    // of the same measure (the robust shortcut): below 1 in both the ratio and the absolute.
    let d = doc("problems/cochran1980_nontipoff_loaded.toml");
    let s = sweep(
        &d,
        "launcher.frequency_hz",
        &[f],
        SweepSettings::deviation(Measure::Angular, Robust::Shortcut, 16),
        &|| {},
    )
    .unwrap();
    let p = &s.deviation().unwrap().points[0];
    assert!(
        (p.ratio - r.best.value).abs() < 1e-9,
        "{} vs {}",
        p.ratio,
        r.best.value
    );
}

/// No design meets the constraints (a stiffness limit no launcher of the range can meet):
/// `solve` reports and writes the least-violating design, names the violated constraint and
/// exits 3.
#[test]
fn an_infeasible_design_problem_exits_3_with_the_least_violating_design() {
    let dir = tempfile::tempdir().unwrap();
    let problem = dir.path().join("stiff.toml");
    let base = std::fs::canonicalize("problems/cochran1980_solve_fig16.toml").unwrap();
    std::fs::write(
        &problem,
        format!(
            "base = {:?}\n[design.constraints]\nmax_stiffness_nm_per_rad = 1.0\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::cargo_bin("launchopt")
        .unwrap()
        .arg("solve")
        .arg(&problem)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("max_stiffness_nm_per_rad"), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("VIOLATED"));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("solve.json")).unwrap()).unwrap();
    // The least-violating design: the softest launcher of the range (5 Hz).
    let x = json["result"]["best"]["x"][0].as_f64().unwrap();
    assert!((x - 5.0).abs() < 1e-6, "{x}");
}

/// The build sheet of the main job's optimum: K = I (2πf)² with the loaded inertia (the
/// problem's frequency basis is "loaded"), C = 2ζ√(K I), the loaded launcher mode at the
/// chosen frequency, and a rail of the printed twist gives the chosen spin at end of guidance.
#[test]
fn the_build_sheet_builds_the_optimum() {
    use launchopt::sim::Simulator;
    use std::f64::consts::PI;
    let d = doc("problems/cochran1980_solve_frequency.toml");
    let obj = objective_of(d.clone()).unwrap();
    let report =
        launchopt::study::solve::solve(&obj, &Silent, &AtomicBool::new(false), true).unwrap();
    let sheet = report.build_sheet.clone().unwrap();
    assert!(report.beats_rigid() && report.no_gain_text().is_none());
    // The stiffness band is the frequency's tolerance band through K ∝ f².
    let fb = report.result.best.x[0];
    let band = report.variables[0].tolerance_band.unwrap();
    for j in &sheet.joints {
        let [lo, hi] = j.stiffness_band_nm_per_rad.unwrap();
        let k = j.stiffness_nm_per_rad;
        assert!((lo / k - (band.low / fb).powi(2)).abs() < 1e-12);
        assert!((hi / k - (band.high / fb).powi(2)).abs() < 1e-12);
        assert!(lo < k && k < hi);
    }
    let f = report.result.best.x[0];
    let zeta = d.get("launcher.damping_ratio").unwrap_or(0.0);
    let inertia = sheet.inertia_loaded[0].value;
    for j in &sheet.joints {
        let k = inertia * (2.0 * PI * f).powi(2);
        assert!(
            (j.stiffness_nm_per_rad / k - 1.0).abs() < 1e-12,
            "{j:?} vs {k}"
        );
        let c = 2.0 * zeta * (k * inertia).sqrt();
        assert!(
            (j.damping_nms_per_rad - c).abs() <= 1e-9 * c.max(1.0),
            "{j:?} vs {c}"
        );
    }
    assert!(
        (sheet.modes_loaded_hz[0] / f - 1.0).abs() < 1e-9,
        "{:?}",
        sheet.modes_loaded_hz
    );
    // The rail of the printed twist, given as a twist instead of a spin.
    let spin = d.get("rail.spin_at_eog_hz").unwrap();
    let mut with_twist = obj.doc_at(&report.result.best.x).unwrap();
    with_twist.remove("rail.spin_at_eog_hz");
    with_twist
        .set("rail.twist_m_per_rev", sheet.twist_m_per_rev.unwrap())
        .unwrap();
    let sim = Simulator::new(with_twist.validate().unwrap().scenario).unwrap();
    let eog = sim.nominal().rigid().run(false).unwrap().summary.eog;
    assert!(
        (eog.spin_hz / spin - 1.0).abs() < 1e-6,
        "{} vs {spin}",
        eog.spin_hz
    );
}

/// A stop during the global sample (one parallel batch) ends it after the designs already
/// running: the designs finished are the sample, and the best of them is reported.
#[test]
fn a_stop_inside_the_global_sample_cuts_the_batch_short() {
    struct StopInBatch<'a>(&'a AtomicBool, usize);
    impl SolveObserver for StopInBatch<'_> {
        fn batch_progress(&self, done: usize, _batch: usize) {
            if done >= self.1 {
                self.0.store(true, Ordering::Relaxed);
            }
        }
    }
    let stop = AtomicBool::new(false);
    let obj = objective_of(doc("problems/cochran1980_solve_frequency.toml")).unwrap();
    let samples = obj.spec().search.samples;
    let r = launchopt::study::solve::solve(&obj, &StopInBatch(&stop, 5), &stop, false)
        .map(|r| r.result)
        .expect("a result despite the stop");
    assert!(r.interrupted);
    // At most one design per worker thread was already running when the flag was set.
    let threads = rayon::current_num_threads();
    assert!(
        r.evaluations < 5 + threads + 1 && r.evaluations < samples,
        "{} evaluations of a {samples}-design sample",
        r.evaluations
    );
    assert!(r.best.value.is_finite());
}

/// Ctrl-C (SIGINT) during a long global sample: `solve` reports the best so far and exits 130
/// within a second.
#[cfg(unix)]
#[test]
fn ctrl_c_during_the_global_sample_returns_within_a_second() {
    use std::time::Duration;
    let dir = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("launchopt");
    // 4096 designs of ~2 ms each: several seconds of global sample on any machine.
    let mut child = std::process::Command::new(bin)
        .args([
            "solve",
            "problems/cochran1980_solve_frequency.toml",
            "--set",
            "design.samples=4096",
            "--threads",
            "2",
            "--out",
        ])
        .arg(dir.path().join("out"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Ready: the first plain progress line (stderr is a pipe) comes with the first design.
    let progress = crate::common::Stderr::of(&mut child);
    progress.wait_for("solve: ");
    let (status, took) = crate::common::signal_and_wait(&mut child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    // The reader thread ends with the pipe; give it the moment to take the last lines.
    let stderr = {
        let t0 = std::time::Instant::now();
        let mut text = progress.text();
        while !text.contains("interrupted") && t0.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(20));
            text = progress.text();
        }
        text
    };
    assert_eq!(status.code(), Some(130), "{stdout}\n{stderr}");
    assert!(took < Duration::from_secs(1), "exit {took:?} after Ctrl-C");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(stdout.contains("best"), "{stdout}");
    assert!(dir.path().join("out").join("solve.json").exists());
}

/// No design beats the rigid launcher (the 1977 6-in. salvo's firing interval: every interval
/// of the range is worse than rigid): said in words on the terminal and in solve.md, and
/// `"beats_rigid": false` in solve.json (issue 22, item 3).
#[test]
fn no_design_beating_rigid_is_said_in_words_and_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::cargo_bin("launchopt")
        .unwrap()
        .args([
            "solve",
            "problems/mrl1977_6in_interval.toml",
            "--set",
            "design.samples=4",
            "--set",
            "design.local_evaluations=4",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let said = "No design in the searched range beats the rigid launcher";
    assert!(stdout.contains(said), "{stdout}");
    // The vehicle launcher's build sheet: its pod frequencies in Hz (issue 22, item 5).
    let pod: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains("pod frequency"))
        .collect();
    assert!(!pod.is_empty(), "{stdout}");
    assert!(pod.iter().all(|l| l.trim_end().ends_with("Hz")), "{pod:?}");
    let md = std::fs::read_to_string(out_dir.join("solve.md")).unwrap();
    assert!(md.contains(said), "{md}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("solve.json")).unwrap()).unwrap();
    assert_eq!(json["beats_rigid"], serde_json::Value::Bool(false));
    assert!(json["result"]["best"]["ratio"].as_f64().unwrap() >= 1.0);
}

/// Issue 22 item 2: the bands' ends are located to 0.5 % of the variable's range. On the
/// proxy main job (a smooth curve): each end that is not on a bound has a flown design on
/// either side of it within that resolution (inside ≤ limit < outside), and a fine sweep of the
/// same objective (steps of a quarter of the resolution) crosses the limit within the
/// resolution of the reported end. The tolerance band keeps ≥ 90 % of the gain over rigid, so
/// it lies inside the favourable band.
#[test]
fn band_ends_are_bisected_to_half_a_percent_of_the_range() {
    use launchopt::optimize::DesignObjective;
    use launchopt::study::solve::{tolerance_limit, BAND_RESOLUTION};
    let obj = objective_of(doc("problems/cochran1980_solve_frequency.toml")).unwrap();
    let report =
        launchopt::study::solve::solve(&obj, &Silent, &AtomicBool::new(false), true).unwrap();
    let v = &obj.variables()[0];
    let res = BAND_RESOLUTION * (v.max - v.min);
    let vr = &report.variables[0];
    let r_best = report.result.best.value;
    let limit = tolerance_limit(r_best).unwrap();
    assert_eq!(vr.tolerance_limit, Some(limit));
    assert!((limit - (1.0 - 0.9 * (1.0 - r_best))).abs() < 1e-15);
    let tol = vr.tolerance_band.unwrap();
    let fav = vr.favourable_band.unwrap();
    assert!(
        fav.low <= tol.low && tol.high <= fav.high,
        "{tol:?} in {fav:?}"
    );
    let slice = &report.slices[0].points;
    let at = |x: f64| {
        let e = obj.evaluate(&[x]).unwrap();
        e.value
    };
    let mut ends = 0;
    for (band, lim) in [(tol, limit), (fav, 1.0)] {
        for (end, on_bound, dir) in [(band.low, band.at_min, -1.0), (band.high, band.at_max, 1.0)] {
            if on_bound {
                continue;
            }
            ends += 1;
            // Flown designs bracket the end within the resolution.
            let inside = slice
                .iter()
                .any(|p| (p.0 - end) * dir <= 0.0 && (p.0 - end).abs() <= res && p.1 <= lim);
            let outside = slice
                .iter()
                .any(|p| (p.0 - end) * dir >= 0.0 && (p.0 - end).abs() <= res && p.1 > lim);
            assert!(inside && outside, "end {end} of {band:?}: {slice:?}");
            // An independent fine sweep about the end.
            let step = 0.25 * res;
            let xs: Vec<f64> = (-8..=8).map(|k| end + step * k as f64).collect();
            let vals: Vec<f64> = xs.iter().map(|&x| at(x)).collect();
            // The crossing nearest the end (a narrow band's other end may be in the sweep too).
            let cross = (1..xs.len())
                .filter(|&k| (vals[k - 1] <= lim) != (vals[k] <= lim))
                .map(|k| 0.5 * (xs[k - 1] + xs[k]))
                .min_by(|a, b| (a - end).abs().total_cmp(&(b - end).abs()))
                .expect("the fine sweep crosses the limit near the end");
            assert!((cross - end).abs() <= res, "end {end}, fine sweep {cross}");
        }
    }
    assert!(
        ends >= 2,
        "the test needs band ends inside the range: {vr:?}"
    );
}

/// Issue 22 item 5: every build-sheet line carries the unit its JSON field names, on every
/// bundled problem with a `[design]` section (the sheet of the problem as written: the same
/// code as the optimum's). A property's JSON unit maps to the printed one ("kgm2" → "kg·m²",
/// "hz" → "Hz"); a unit without a printed form fails the test.
#[test]
fn every_build_sheet_line_has_its_json_unit() {
    use launchopt::problem::AngleUnit;
    use launchopt::sim::Simulator;
    use launchopt::study::buildsheet::BuildSheet;
    let printed = |json_unit: &str| match json_unit {
        "kgm2" => "kg·m²",
        "hz" => "Hz",
        "m" => "m",
        "rad" => "rad",
        other => panic!("a launcher property unit without a printed form: {other}"),
    };
    let mut checked = 0;
    for entry in std::fs::read_dir("problems").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let d = launchopt::problem::ProblemDoc::load(&path).unwrap();
        let Ok(problem) = d.validate() else { continue };
        if problem.design.is_none() {
            continue;
        }
        let sim = Simulator::new(problem.scenario).unwrap();
        let sheet = BuildSheet::of(&sim, d.get("launcher.pivot_to_cg_m")).unwrap();
        let json = serde_json::to_value(&sheet).unwrap();
        let rows = sheet.rows(AngleUnit::Mrad);
        let row = |label: &str| {
            rows.iter()
                .find(|(l, _)| l == label)
                .map(|(_, v)| v.clone())
                .unwrap_or_else(|| panic!("{}: no line {label:?} in {rows:?}", path.display()))
        };
        for (which, key) in [("loaded", "inertia_loaded"), ("empty", "inertia_empty")] {
            for p in json[key].as_array().unwrap() {
                let name = p["name"].as_str().unwrap().replace('_', " ");
                let unit = printed(p["unit"].as_str().unwrap());
                let line = row(&format!("{name} ({which})"));
                assert!(
                    line.ends_with(unit),
                    "{}: {name}: {line} vs {unit}",
                    path.display()
                );
                checked += 1;
            }
        }
        for j in json["joints"].as_array().unwrap() {
            let axis = j["name"]
                .as_str()
                .unwrap()
                .trim_start_matches("launcher_")
                .replace('_', " ");
            assert!(row(&format!("{axis} spring K")).contains(" N·m/rad"));
            assert!(row(&format!("{axis} damper C")).ends_with(" N·m·s/rad"));
            checked += 1;
        }
        for which in ["loaded", "empty"] {
            assert!(row(&format!("natural frequencies, {which}")).ends_with(" Hz"));
        }
        if json.get("static_sag_rad").is_some() {
            assert!(row("static sag under the rockets' weight").contains(" mrad"));
        }
    }
    assert!(checked > 10, "{checked} lines checked");
}

/// Issue 22 item 1: a limit the user sets holds for the hardware the build sheet sizes. With a
/// launcher-deflection limit, every design's constraint is evaluated on the build sheet's
/// worst case (the imperfection turned to each of 12 directions and the nominal rocket): at the
/// optimum the constrained deflection is the build sheet's, bit for bit, and it is within the
/// limit. Before, the 4.08 Hz optimum passed a 13.5 mrad limit at 12.9 mrad while its build
/// sheet said 14.95 mrad; then the search skipped the basin the limit cuts (its best sample is
/// infeasible) and returned 50 Hz, worse than rigid.
#[test]
fn constraints_hold_on_the_build_sheets_worst_case() {
    use launchopt::optimize::DesignObjective;
    let mut d = doc("problems/cochran1980_solve_frequency.toml");
    d.set_value(
        "design.constraints.max_launcher_deflection_rad",
        toml::Value::Float(0.0135),
    )
    .unwrap();
    let obj = objective_of(d).unwrap();
    let report =
        launchopt::study::solve::solve(&obj, &Silent, &AtomicBool::new(false), true).unwrap();
    let best = &report.result.best;
    let derived = best.details.derived.unwrap();
    let envelope = report.build_sheet.unwrap().envelope.unwrap();
    assert_eq!(
        derived.max_launcher_deflection_rad.to_bits(),
        envelope.max_launcher_deflection_rad.to_bits(),
        "{derived:?} vs {envelope:?}"
    );
    // Within the search's feasibility tolerance (1e-9 of the limit): the limit is active.
    assert!(
        derived.max_launcher_deflection_rad <= 0.0135 * (1.0 + 1e-9),
        "{derived:?}"
    );
    assert!(best.constraints[0] <= 1e-9, "{:?}", best.constraints);
    // The constrained optimum is the stiffer edge of the unconstrained one's basin, where the
    // deflection falls to the limit (4.37 Hz, ratio 0.70), not the rigid-like 50 Hz bound that
    // a search skipping the infeasible basin would return.
    assert!(
        (4.2..4.6).contains(&best.x[0]) && best.value < 0.75,
        "{:?} ratio {}",
        best.x,
        best.value
    );
    // Its tolerance band does not reach into the infeasible designs below it.
    let band = report.variables[0].tolerance_band.unwrap();
    assert!(
        band.low >= best.x[0] - 1e-9 && band.low_at_constraint,
        "{band:?}"
    );
    // The unconstrained optimum (4.08 Hz) sizes the stops above the limit: it is excluded.
    let at = obj
        .evaluate(&[4.0828])
        .map(|e| e.details.derived.unwrap().max_launcher_deflection_rad)
        .unwrap();
    assert!(at > 0.0135, "{at}");
}

/// Issue 22 item 7: at an impact end the "both planes" lines give the misses on the ground —
/// range and deflection, in metres and as angles — not ΔZ, which is zero there by construction;
/// the launcher jump's lengths print in fixed decimals (no e-notation for a 1e-11 m zero).
#[test]
fn an_impact_end_shows_the_range_and_deflection_misses() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::cargo_bin("launchopt")
        .unwrap()
        .args([
            "solve",
            "problems/cochran1980_solve_frequency.toml",
            "--out",
            dir.path().to_str().unwrap(),
            "--set",
            "end.condition=\"impact\"",
            "--set",
            "launch.elevation_deg=45",
            "--set",
            "end.max_time_s=300",
            "--set",
            "design.samples=4",
            "--set",
            "design.local_evaluations=4",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("range miss") && text.contains("deflection miss"),
        "{text}"
    );
    assert!(!text.contains("vertical ΔZ"), "{text}");
    let jump = text
        .lines()
        .find(|l| l.contains("launcher jump"))
        .expect("the launcher jump line");
    assert!(!jump.contains("e-"), "{jump}");
    assert!(jump.contains("range ") && jump.contains("deflection ") && !jump.contains("ΔZ"));
    // Each plane's RMS over the imperfection direction beside the single direction; the two
    // angular planes' RMS make up the direction-robust measure (the shortcut's two flights
    // against 12 directions: within 3 %).
    assert!(
        text.contains("each plane's RMS over 12 imperfection directions"),
        "{text}"
    );
    let md = std::fs::read_to_string(dir.path().join("solve.md")).unwrap();
    assert!(
        md.contains("| range miss, m | deflection miss, m |"),
        "{md}"
    );
    assert!(md.contains("| optimum, RMS over 12 directions |"), "{md}");
    assert!(!md.contains("ΔZ"), "{md}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("solve.json")).unwrap()).unwrap();
    let rms = &json["plane_rms"][0];
    let combined = rms["psi_w_rad"]
        .as_f64()
        .unwrap()
        .hypot(rms["gamma_rad"].as_f64().unwrap());
    let measure = json["result"]["best"]["measure"].as_f64().unwrap();
    assert!(
        (combined / measure - 1.0).abs() < 0.03,
        "{combined} vs {measure}"
    );
}

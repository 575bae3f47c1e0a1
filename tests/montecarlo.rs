//! Monte Carlo dispersion (`launchopt montecarlo`, `launchopt merge`): the linear check against
//! finite-difference sensitivities, statistics against closed forms within their bootstrap
//! intervals, zero dispersion, tolerance convergence, common random numbers, failures as data,
//! bitwise determinism over threads and shards, and bad `[dispersion]` input.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use assert_cmd::Command;
use launchopt::analysis::montecarlo::stats::{mean_cov, PatternStats};
use launchopt::analysis::montecarlo::{end_points, Bootstrap, MonteCarlo, Outcome, SampleDraw};
use launchopt::model::dispersion::{LaunchVariation, RoundVariation};
use launchopt::numerics::distribution::Distribution;
use launchopt::numerics::random::stream;
use launchopt::problem::ProblemDoc;

const MC: &str = "problems/cochran1980_montecarlo.toml";

fn launchopt() -> Command {
    Command::cargo_bin("launchopt").unwrap()
}

fn doc() -> ProblemDoc {
    ProblemDoc::load(Path::new(MC)).unwrap()
}

fn never() -> AtomicBool {
    AtomicBool::new(false)
}

/// Every `[dispersion]` entry of the bundled problem scaled by `k` (σ and bounds).
fn scaled(k: f64) -> ProblemDoc {
    let mut d = doc();
    for item in [
        "thrust_misalignment_rad",
        "thrust_offset_m",
        "dynamic_imbalance_rad",
        "cg_offset_m",
        "impulse_scale",
        "burn_time_scale",
        "drag_scale",
        "elevation_error_rad",
        "azimuth_error_rad",
        "launcher_frequency_scale",
        "launcher_damping_scale",
        "wind.x_mps",
        "wind.y_mps",
    ] {
        for field in ["sigma", "low", "high"] {
            let key = format!("dispersion.{item}.{field}");
            if let Some(v) = d.get(&key) {
                d.set(&key, v * k).unwrap();
            }
        }
    }
    d
}

fn sigma(d: &ProblemDoc, item: &str) -> f64 {
    d.get(&format!("dispersion.{item}.sigma")).unwrap()
}

/// Small dispersions: σ in range and deflection equals the linearised prediction
/// (central-difference sensitivity of the impact point to each dispersed input, combined in
/// quadrature) within 3 % at N = 4000. The magnitudes with a uniform direction enter as their
/// two components, each N(0, σ²) for a Rayleigh(σ) magnitude; the truncated normals at ±4σ
/// have σ within 0.05 % of the untruncated one.
///
/// The sampling error of a σ from 4000 samples is 1/√8000 = 1.1 %, so 3 % is 2.7 standard
/// errors. Measured (2026-12-15), deflection σ against the prediction of 20.70 m: seed 7
/// −0.6 %, seed 8 −0.1 %, seed 9 −1.0 %, and the bundled seed 1980 +3.0 % (a 2.7σ draw); range
/// σ within 1.6 % for all four. The test uses seed 7 so that it tests the linearisation, not the
/// luck of one seed.
#[test]
fn small_dispersions_match_the_linearised_prediction() {
    let mut d = scaled(0.1);
    d.set_value("dispersion.seed", toml::Value::Integer(7))
        .unwrap();
    // A generic key as well: the ignition mass, ±0.1 kg (1σ), truncated at ±0.4 kg.
    let mut key = toml::Table::new();
    key.insert("key".into(), "rocket.mass_ignition_kg".into());
    key.insert("distribution".into(), "truncated_normal".into());
    key.insert("sigma".into(), 0.1.into());
    key.insert("low".into(), (-0.4).into());
    key.insert("high".into(), 0.4.into());
    d.set_value(
        "dispersion.key",
        toml::Value::Array(vec![toml::Value::Table(key)]),
    )
    .unwrap();
    let mc = MonteCarlo::new(&d).unwrap();
    let m0 = d.get("rocket.mass_ignition_kg").unwrap();
    let zero = SampleDraw {
        launch: LaunchVariation::default(),
        rounds: vec![RoundVariation::default()],
        keys: vec![m0],
    };
    let point = |draw: SampleDraw| match mc.fly_draw(0, draw).outcome {
        Outcome::Flown { rounds } => rounds[0].compliant_m,
        Outcome::Failed { reason, .. } => panic!("{reason}"),
    };
    type Edit = Box<dyn Fn(&mut SampleDraw, f64)>;
    let round =
        |f: fn(&mut RoundVariation, f64)| -> Edit { Box::new(move |s, h| f(&mut s.rounds[0], h)) };
    let launch =
        |f: fn(&mut LaunchVariation, f64)| -> Edit { Box::new(move |s, h| f(&mut s.launch, h)) };
    let wind = sigma(&d, "wind.x_mps");
    let inputs: Vec<(&str, f64, Edit)> = vec![
        (
            "misalignment y",
            sigma(&d, "thrust_misalignment_rad"),
            round(|r, h| r.misalignment_rad = h),
        ),
        (
            "misalignment z",
            sigma(&d, "thrust_misalignment_rad"),
            round(|r, h| {
                r.misalignment_rad = h;
                r.misalignment_dir_rad = FRAC_PI_2;
            }),
        ),
        (
            "offset y",
            sigma(&d, "thrust_offset_m"),
            round(|r, h| r.thrust_offset_m = h),
        ),
        (
            "offset z",
            sigma(&d, "thrust_offset_m"),
            round(|r, h| {
                r.thrust_offset_m = h;
                r.thrust_offset_dir_rad = FRAC_PI_2;
            }),
        ),
        (
            "imbalance y",
            sigma(&d, "dynamic_imbalance_rad"),
            round(|r, h| r.imbalance_rad = h),
        ),
        (
            "imbalance z",
            sigma(&d, "dynamic_imbalance_rad"),
            round(|r, h| {
                r.imbalance_rad = h;
                r.imbalance_dir_rad = FRAC_PI_2;
            }),
        ),
        (
            "cg y",
            sigma(&d, "cg_offset_m"),
            round(|r, h| r.cg_offset_m = h),
        ),
        (
            "cg z",
            sigma(&d, "cg_offset_m"),
            round(|r, h| {
                r.cg_offset_m = h;
                r.cg_offset_dir_rad = FRAC_PI_2;
            }),
        ),
        (
            "impulse",
            sigma(&d, "impulse_scale"),
            round(|r, h| r.impulse_scale = 1.0 + h),
        ),
        (
            "burn time",
            sigma(&d, "burn_time_scale"),
            round(|r, h| r.burn_time_scale = 1.0 + h),
        ),
        (
            "drag",
            sigma(&d, "drag_scale"),
            round(|r, h| r.drag_scale = 1.0 + h),
        ),
        (
            "elevation",
            sigma(&d, "elevation_error_rad"),
            launch(|l, h| l.elevation_error_rad = h),
        ),
        (
            "azimuth",
            sigma(&d, "azimuth_error_rad"),
            launch(|l, h| l.azimuth_error_rad = h),
        ),
        (
            "frequency",
            sigma(&d, "launcher_frequency_scale"),
            launch(|l, h| l.frequency_scale = 1.0 + h),
        ),
        (
            "damping",
            sigma(&d, "launcher_damping_scale"),
            launch(|l, h| l.damping_scale = 1.0 + h),
        ),
        ("wind x", wind, launch(|l, h| l.wind_mps[0] = h)),
        ("wind y", wind, launch(|l, h| l.wind_mps[1] = h)),
        ("mass", 0.1, Box::new(move |s, h| s.keys[0] = m0 + h)),
    ];
    let mut var = [0.0f64; 2];
    for (name, s, edit) in &inputs {
        let mut plus = zero.clone();
        edit(&mut plus, *s);
        let mut minus = zero.clone();
        edit(&mut minus, -*s);
        let (p, m) = (point(plus), point(minus));
        for axis in 0..2 {
            // (p − m)/2 is the sensitivity times σ.
            let ds = 0.5 * (p[axis] - m[axis]);
            var[axis] += ds * ds;
        }
        eprintln!(
            "{name}: Δrange {:+.3} m, Δdeflection {:+.3} m per σ",
            0.5 * (p[0] - m[0]),
            0.5 * (p[1] - m[1])
        );
    }
    let records = mc.run(0..4000, &never(), &|| {});
    let (c, _) = end_points(&records);
    assert_eq!(c.len(), 4000);
    let (_, cov) = mean_cov(&c);
    let predicted = [var[0].sqrt(), var[1].sqrt()];
    let measured = [cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt()];
    eprintln!("σ range: predicted {:.3} m, measured {:.3} m; σ deflection: predicted {:.3} m, measured {:.3} m", predicted[0], measured[0], predicted[1], measured[1]);
    for axis in 0..2 {
        approx::assert_relative_eq!(measured[axis], predicted[axis], max_relative = 0.03);
    }
}

/// No dispersion: every sample flies the nominal rocket, bit for bit.
#[test]
fn zero_dispersion_flies_the_nominal_rocket() {
    let d = scaled(0.0);
    let mc = MonteCarlo::new(&d).unwrap();
    let nominal = mc.nominal();
    for rec in mc.run(0..6, &never(), &|| {}) {
        match rec.outcome {
            Outcome::Flown { rounds } => {
                assert_eq!(
                    rounds[0].compliant_m, nominal.compliant_m,
                    "sample {}",
                    rec.index
                );
                assert_eq!(rounds[0].rigid_m, nominal.rigid_m, "sample {}", rec.index);
            }
            Outcome::Failed { reason, .. } => panic!("{reason}"),
        }
    }
}

/// The bundled tolerance: nominal and drawn rockets land within 0.1 m of rtol = atol = 1e-11
/// flights (DOP853, the free flight and the contact phases; the pattern's σ is hundreds of
/// metres). 24 samples from both launchers: with the contact phases at the free flight's
/// 1e-6 / 3e-6, as before they had their own tolerances, the worst of 48 moved by 0.125 m.
#[test]
fn the_bundled_tolerance_converges_to_a_tenth_of_a_metre() {
    let d = doc();
    let mut tight = d.clone();
    tight
        .set_value("integrator.method", toml::Value::String("dop853".into()))
        .unwrap();
    tight.set("integrator.rtol", 1e-11).unwrap();
    tight.set("integrator.atol", 1e-11).unwrap();
    let (a, b) = (
        MonteCarlo::new(&d).unwrap(),
        MonteCarlo::new(&tight).unwrap(),
    );
    let miss = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    assert!(miss(a.nominal().compliant_m, b.nominal().compliant_m) < 0.1);
    let n = 24;
    let ra = a.run(0..n, &never(), &|| {});
    let rb = b.run(0..n, &never(), &|| {});
    let (ca, ga) = end_points(&ra);
    let (cb, gb) = end_points(&rb);
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let (m1, m2) = (miss(ca[i], cb[i]), miss(ga[i], gb[i]));
        worst = worst.max(m1).max(m2);
        assert!(m1 < 0.1 && m2 < 0.1, "sample {i}: {m1} m, {m2} m");
    }
    eprintln!("largest impact difference of {n} samples, both launchers: {worst:.4} m");
}

/// A circular normal of σ = 10 m (about an arbitrary aim): CEP = 1.1774 σ and the probable
/// errors 0.6745 σ fall inside their bootstrap intervals; a known covariance gives its ellipse.
#[test]
fn statistics_match_closed_forms_within_their_intervals() {
    let n = Distribution::Normal { sigma: 10.0 };
    let mut rng = stream(5, 0);
    let pts: Vec<[f64; 2]> = (0..4000)
        .map(|_| [2000.0 + n.sample(&mut rng), 30.0 + n.sample(&mut rng)])
        .collect();
    let b = Bootstrap::default();
    // The intervals a run reports (the plain estimator on random draws: estimate::Paired).
    let plain = |pts: &[[f64; 2]], aim: [f64; 2]| {
        launchopt::analysis::montecarlo::estimate::Paired {
            compliant: pts,
            rigid: pts,
            aims: [aim; 2],
            surrogate: None,
            scrambles: None,
            cluster: 1,
        }
        .intervals(&b)
    };
    let iv = plain(&pts, [2000.0, 30.0]);
    let inside = |i: &launchopt::analysis::montecarlo::Interval, x: f64| i.low <= x && x <= i.high;
    assert!(inside(&iv.a[0], 11.774), "CEP {:?}", iv.a[0]);
    assert!(inside(&iv.a[2], 10.0) && inside(&iv.a[3], 10.0));
    // PE = 0.6745 σ: inside the σ interval scaled by the same factor.
    let s = PatternStats::of(&pts, [2000.0, 30.0], [2000.0, 30.0]);
    assert!(iv.a[2].low * 0.6745 <= 6.745 && 6.745 <= iv.a[2].high * 0.6745);
    approx::assert_relative_eq!(s.pe_range_m, 0.6745 * s.sigma_range_m, max_relative = 1e-4);
    // A known covariance: axes 30 m and 10 m, major axis 20° from the range axis.
    let a = 20f64.to_radians();
    let (sa, ca) = a.sin_cos();
    let unit = Distribution::Normal { sigma: 1.0 };
    let pts: Vec<[f64; 2]> = (0..4000)
        .map(|_| {
            let (u, v) = (30.0 * unit.sample(&mut rng), 10.0 * unit.sample(&mut rng));
            [ca * u - sa * v, sa * u + ca * v]
        })
        .collect();
    let s = PatternStats::of(&pts, [0.0, 0.0], [0.0, 0.0]);
    let iv = plain(&pts, [0.0, 0.0]);
    assert!(
        inside(&iv.a[4], std::f64::consts::PI * 300.0),
        "area {:?}",
        iv.a[4]
    );
    // Semi-axes: standard error of a standard deviation ≈ σ/√(2n) ≈ 1.1 %; allow 4 of them.
    approx::assert_relative_eq!(s.ellipse.semi_major_m, 30.0, max_relative = 0.045);
    approx::assert_relative_eq!(s.ellipse.semi_minor_m, 10.0, max_relative = 0.045);
    approx::assert_abs_diff_eq!(s.ellipse.orientation_rad, a, epsilon = 0.02);
}

/// Common random numbers: the paired interval of the compliant/rigid CEP ratio is narrower
/// than the unpaired one.
#[test]
fn paired_ratio_intervals_are_narrower_than_unpaired_ones() {
    let mc = MonteCarlo::new(&doc()).unwrap();
    let records = mc.run(0..300, &never(), &|| {});
    let r = launchopt::analysis::montecarlo::MonteCarloResult::of(
        mc.identity(300, Bootstrap::default()),
        &records,
        false,
    );
    let (p, u) = (r.ratio.cep.unwrap(), r.ratio.cep_unpaired.unwrap());
    eprintln!("paired {p:?}, unpaired {u:?}");
    assert!(p.high - p.low < 0.8 * (u.high - u.low));
    assert_eq!(p.value, u.value);
}

/// Byte-identical outputs for 1 and 2 threads, and for one process against 4 shards flown as
/// separate processes and merged; shards of another run, a missing or a repeated shard are
/// rejected.
#[test]
fn threads_and_shards_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let run = |args: &[&str]| {
        launchopt()
            .args(["montecarlo", MC, "--n", "24", "--bootstrap", "200"])
            .args(args)
            .assert()
            .success();
    };
    let (one, shards) = crate::common::threads_and_shards_agree(t, 4, &run);
    assert!(one.iter().any(|(n, _)| n == "samples.csv") && one.len() == 7);
    // A shard of another run (another seed: another problem hash).
    let other = t.join("other.json");
    run(&[
        "--shard",
        "1/4",
        "--set",
        "dispersion.seed=7",
        "--out",
        other.to_str().unwrap(),
    ]);
    let bad = |list: Vec<&str>, expect: &str| {
        let out = launchopt()
            .args(["merge", t.join("bad").to_str().unwrap()])
            .args(list)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{err}");
        assert!(!t.join("bad").exists());
    };
    bad(
        vec![&shards[0], other.to_str().unwrap(), &shards[2], &shards[3]],
        "problem hash",
    );
    bad(
        vec![&shards[0], &shards[1], &shards[2]],
        "shards missing: 3 of 4",
    );
    bad(
        vec![&shards[0], &shards[1], &shards[1], &shards[2], &shards[3]],
        "appears twice",
    );
}

/// A sample that cannot fly is counted and listed with the reason, and the run exits non-zero
/// when more than `max_failure_fraction` fail — writing nothing (a failed run leaves no
/// output); the terminal lists every failed sample.
#[test]
fn failed_samples_are_listed_and_fail_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p.toml");
    std::fs::write(
        &p,
        format!(
            "base = {:?}\n[[dispersion.key]]\nkey = \"rail.detent_force_n\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 150000.0\n",
            std::fs::canonicalize(MC).unwrap()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = launchopt()
        .args([
            "montecarlo",
            p.to_str().unwrap(),
            "--n",
            "10",
            "--bootstrap",
            "50",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("max_failure_fraction"), "{err}");
    assert!(!out.exists(), "a failed run wrote {}", out.display());
    let stdout = String::from_utf8_lossy(&o.stdout);
    let listed: Vec<&str> = stdout
        .lines()
        .filter(|l| l.trim_start().starts_with("failed sample"))
        .collect();
    assert!(!listed.is_empty(), "{stdout}");
    assert!(
        listed.iter().all(|l| l.contains("rail.detent_force_n")),
        "{stdout}"
    );
    let (flown, failed) = stdout
        .split_once(" flown, ")
        .and_then(|(a, b)| {
            let flown = a.rsplit('(').next()?.trim().parse::<usize>().ok()?;
            let failed = b.split(' ').next()?.parse::<usize>().ok()?;
            Some((flown, failed))
        })
        .expect("the sample counts");
    assert_eq!(flown + failed, 10);
    assert_eq!(failed, listed.len());
}

/// `--target-ci` stops at a batch boundary when the CEP ratio's interval is narrow enough, and
/// is as deterministic as a fixed sample count.
#[test]
fn target_ci_stops_early_and_deterministically() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |dir: &str| {
        launchopt()
            .args([
                "montecarlo",
                MC,
                "--n",
                "400",
                "--batch",
                "40",
                "--target-ci",
                "0.1",
                "--bootstrap",
                "200",
                "--out",
            ])
            .arg(tmp.path().join(dir))
            .assert()
            .success();
        std::fs::read(tmp.path().join(dir).join("montecarlo.json")).unwrap()
    };
    let a = run("a");
    assert_eq!(a, run("b"));
    let json: serde_json::Value = serde_json::from_slice(&a).unwrap();
    let done = json["samples_done"].as_u64().unwrap();
    assert!(done < 400 && done.is_multiple_of(40), "{done}");
    let cep = &json["ratio"]["cep"];
    let hw = 0.5 * (cep["high"].as_f64().unwrap() - cep["low"].as_f64().unwrap());
    assert!(hw / cep["value"].as_f64().unwrap() < 0.1);
}

/// Bad `[dispersion]` input exits 2 naming the field and writes nothing.
#[test]
fn bad_dispersion_input_names_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 7] = [
        (
            "dispersion.thrust_misalignment_rad.sigma=-0.001",
            "",
            "dispersion.thrust_misalignment_rad.sigma",
        ),
        (
            "dispersion.impulse_scale.low=0.05",
            "",
            "dispersion.impulse_scale.low",
        ),
        (
            "dispersion.impulse_scale={distribution=\"normal\",sigma=0.01}",
            "",
            "truncated_normal",
        ),
        (
            "dispersion.thrust_misalignment_rad={distribution=\"normal\",sigma=0.001}",
            "",
            "negative magnitude",
        ),
        (
            "",
            "key = \"rocket.no_such_key\"\ndistribution = \"normal\"\nsigma = 1.0",
            "dispersion.key[0]",
        ),
        (
            "",
            "key = \"launcher.kind\"\ndistribution = \"normal\"\nsigma = 1.0",
            "not a number",
        ),
        (
            "",
            "key = \"rocket.mass_ignition_kg\"\ndistribution = \"normal\"\nsigma = 1.0",
            "truncated_normal",
        ),
    ];
    for (i, (set, key, expect)) in cases.iter().enumerate() {
        let p = tmp.path().join(format!("p{i}.toml"));
        let mut text = format!("base = {:?}\n", std::fs::canonicalize(MC).unwrap());
        if !key.is_empty() {
            text.push_str(&format!("[[dispersion.key]]\n{key}\n"));
        }
        std::fs::write(&p, text).unwrap();
        let out = tmp.path().join(format!("out{i}"));
        let mut cmd = launchopt();
        cmd.args(["montecarlo", p.to_str().unwrap(), "--n", "4", "--out"])
            .arg(&out);
        if !set.is_empty() {
            cmd.args(["--set", set]);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {i}: {err}");
        assert!(err.contains(expect), "case {i}: {err}");
        assert!(!out.exists(), "case {i}: output written");
    }
}

/// A Monte Carlo objective (`design.objective = "cep"`, …): every design flies the fixed sample
/// set, so the objective is a pure function of the design — the same value twice, and exactly
/// the statistic ratio an independent `MonteCarlo` run of that design gives, on both bases:
/// the fixed rigid reference (flown once), and each design's own rigid launcher, where the
/// second design takes its rigid side from the cache the first filled (same rigid scenario) —
/// the equality checks that cache as well.
#[test]
fn a_montecarlo_objective_is_the_fixed_sample_sets_ratio() {
    use launchopt::analysis::montecarlo::Statistic;
    use launchopt::optimize::DesignObjective;
    let mut d = ProblemDoc::load(Path::new("problems/cochran1980_solve_montecarlo.toml")).unwrap();
    d.set("design.montecarlo.n", 40.0).unwrap();
    for (name, stat, basis) in [
        ("cep", Statistic::Cep, "rigid_reference"),
        (
            "sigma_deflection",
            Statistic::SigmaDeflection,
            "rigid_reference",
        ),
        ("cep", Statistic::Cep, "own_rigid"),
        ("sigma_deflection", Statistic::SigmaDeflection, "own_rigid"),
    ] {
        let mut d = d.clone();
        d.set_toml("design.objective", toml::Value::String(name.into()))
            .unwrap();
        d.set_toml("design.basis", toml::Value::String(basis.into()))
            .unwrap();
        let obj = launchopt::study::solve::objective_of(d.clone()).unwrap();
        for f in [5.0, 20.0] {
            let a = obj.evaluate(&[f]).unwrap();
            let b = obj.evaluate(&[f]).unwrap();
            assert_eq!(a.value.to_bits(), b.value.to_bits());
            let mut doc_f = d.clone();
            doc_f.set("launcher.frequency_hz", f).unwrap();
            let mc = MonteCarlo::new(&doc_f).unwrap();
            let records = mc.run(0..40, &never(), &|| {});
            let (c, r) = end_points(&records);
            let nominal = mc.nominal();
            let want = stat.of(&c, nominal.compliant_m) / stat.of(&r, nominal.rigid_m);
            assert_eq!(a.value.to_bits(), want.to_bits(), "{name} at {f} Hz");
            let stats = a.details.montecarlo.unwrap();
            assert_eq!((stats.samples, stats.samples_failed), (40, 0));
        }
    }
}

/// `launchopt solve` on a Monte Carlo objective reports the optimum's statistics with
/// intervals beside the rigid reference's and writes the optimum's Monte Carlo output set.
#[test]
fn solve_on_montecarlo_reports_the_optimum_and_the_rigid_reference() {
    let dir = tempfile::tempdir().unwrap();
    let out = launchopt()
        .args([
            "solve",
            "problems/cochran1980_solve_montecarlo.toml",
            "--set",
            "design.montecarlo.n=60",
            "--set",
            "design.samples=6",
            "--set",
            "design.local_evaluations=8",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("rigid reference"), "{text}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("solve.json")).unwrap()).unwrap();
    let m = &json["montecarlo"];
    assert_eq!(m["samples_done"], 60);
    let best = json["result"]["best"]["ratio"].as_f64().unwrap();
    let ratio = m["ratio"]["cep"]["value"].as_f64().unwrap();
    assert_eq!(best.to_bits(), ratio.to_bits(), "{best} vs {ratio}");
    for side in ["compliant", "rigid"] {
        let cep = &m[side]["intervals"]["cep"];
        assert!(cep["low"].as_f64().unwrap() <= cep["value"].as_f64().unwrap());
        assert!(cep["value"].as_f64().unwrap() <= cep["high"].as_f64().unwrap());
    }
    for f in ["samples.csv", "montecarlo.json", "scatter.svg"] {
        assert!(dir.path().join("montecarlo").join(f).exists(), "{f}");
    }
    let md = std::fs::read_to_string(dir.path().join("solve.md")).unwrap();
    assert!(md.contains("Monte Carlo at the optimum"), "{md}");
}

/// The bands of a Monte Carlo optimum (issue 22 item 2), on the main job's problem with a
/// shorter search: the tolerance band, on the gain kept over rigid, inside the favourable
/// band; every end inside the range with its 95 % interval, which holds the end; the terminal
/// states the limit.
#[test]
fn a_montecarlo_optimum_has_its_bands_with_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let out = launchopt()
        .args([
            "solve",
            "problems/cochran1980_design.toml",
            "--set",
            "design.samples=4",
            "--set",
            "design.local_evaluations=6",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("solve.json")).unwrap()).unwrap();
    let best = json["result"]["best"]["ratio"].as_f64().unwrap();
    assert!(
        best < 1.0,
        "the test needs an optimum that beats rigid: {best}"
    );
    let v = &json["variables"][0];
    let limit = v["tolerance_limit"].as_f64().unwrap();
    assert!((limit - (1.0 - 0.9 * (1.0 - best))).abs() < 1e-12, "{v}");
    let (t, f) = (&v["tolerance_band"], &v["favourable_band"]);
    let num = |b: &serde_json::Value, k: &str| b[k].as_f64().unwrap();
    assert!(
        num(f, "low") <= num(t, "low") && num(t, "high") <= num(f, "high"),
        "{v}"
    );
    let intervals = &v["band_intervals"];
    for (k, band) in [t, f].iter().enumerate() {
        for (e, end, bound) in [(0, "low", "at_min"), (1, "high", "at_max")] {
            let iv = &intervals[k][e];
            if band[bound].as_bool().unwrap() {
                continue;
            }
            let (lo, hi) = (iv[0].as_f64().unwrap(), iv[1].as_f64().unwrap());
            assert!(lo <= num(band, end) && num(band, end) <= hi, "{v}");
        }
    }
    let mut ends = 0;
    for b in [t, f] {
        ends += usize::from(!b["at_min"].as_bool().unwrap())
            + usize::from(!b["at_max"].as_bool().unwrap());
    }
    assert!(ends >= 2, "{v}");
    assert!(
        text.contains("tolerance band (≥ 90 % of the gain over rigid kept"),
        "{text}"
    );
}

/// A Monte Carlo objective needs `[dispersion]`; `design.montecarlo.n` needs a Monte Carlo
/// objective; tolerances are not design variables.
#[test]
fn bad_montecarlo_objectives_name_the_field() {
    for (problem, sets, field) in [
        (
            "problems/cochran1980_solve_fig16.toml",
            vec!["design.objective=\"cep\""],
            "design.objective",
        ),
        (
            "problems/cochran1980_solve_montecarlo.toml",
            vec!["design.objective=\"angular\""],
            "design.montecarlo.n",
        ),
        (
            "problems/cochran1980_solve_montecarlo.toml",
            vec!["design.montecarlo.n=5"],
            "design.montecarlo.n",
        ),
        (
            "problems/cochran1980_solve_montecarlo.toml",
            vec!["design.robust=\"sampled\""],
            "design.robust",
        ),
    ] {
        let err = refused_solve(problem, &sets);
        assert!(err.contains(field), "{sets:?}: {err}");
    }
}

/// `solve problem --set …` that must exit 2: its stderr.
fn refused_solve(problem: &str, sets: &[&str]) -> String {
    let mut cmd = launchopt();
    cmd.args(["solve", problem]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{sets:?}: {err}");
    err
}

/// Issue 22 item 1, with a Monte Carlo objective: a single-flight limit holds at a stated
/// percentile of the drawn lot (99th by default) — the launcher deflection of the unconstrained
/// optimum (5.3 Hz, about 3.3 mrad) over a 2.5 mrad limit moves the optimum stiffer, to where the
/// lot's 99th percentile is within the limit; the constrained value is the build sheet's
/// deflection line bit for bit (the same rounds), and both say which percentile they are.
#[test]
fn a_montecarlo_limit_holds_at_its_percentile_of_the_lot() {
    use launchopt::optimize::DesignObjective;
    let mut d = ProblemDoc::load(Path::new("problems/cochran1980_solve_montecarlo.toml")).unwrap();
    for (k, v) in [
        (
            "design.constraints.max_launcher_deflection_rad",
            toml::Value::Float(0.0025),
        ),
        ("design.montecarlo.n", toml::Value::Integer(60)),
        ("design.samples", toml::Value::Integer(12)),
    ] {
        d.set_value(k, v).unwrap();
    }
    let obj = launchopt::study::solve::objective_of(d).unwrap();
    let report = launchopt::study::solve::solve(
        &obj,
        &launchopt::optimize::Silent,
        &AtomicBool::new(false),
        false,
    )
    .unwrap();
    let best = &report.result.best;
    let derived = best.details.derived.unwrap();
    assert_eq!(derived.percentile, Some(99.0));
    assert!(
        derived.max_launcher_deflection_rad <= 0.0025 * (1.0 + 1e-9),
        "{derived:?}"
    );
    assert!(best.constraints[0] <= 1e-9 && best.value < 1.0, "{best:?}");
    let sheet = report.build_sheet.unwrap();
    let envelope = sheet.envelope.unwrap();
    assert_eq!(
        envelope.max_launcher_deflection_rad.to_bits(),
        derived.max_launcher_deflection_rad.to_bits(),
        "{envelope:?} vs {derived:?}"
    );
    let lot = envelope.lot.unwrap();
    assert_eq!((lot.percentile, lot.rounds), (99.0, 60));
    assert!(lot.largest_launcher_deflection_rad >= envelope.max_launcher_deflection_rad);
    let rows = sheet.rows(launchopt::problem::AngleUnit::Mrad);
    let line = &rows
        .iter()
        .find(|r| r.0 == "max launcher deflection")
        .unwrap()
        .1;
    assert!(
        line.contains("99th percentile of the 60 drawn rounds"),
        "{line}"
    );
    // The unconstrained optimum's lot is over the limit: it is excluded.
    let e = obj.evaluate(&[5.27]).unwrap();
    assert!(e.constraints[0] > 0.0, "{:?}", e.details.derived);
    // A lower percentile is a looser limit on the same rounds.
    let mut d = ProblemDoc::load(Path::new("problems/cochran1980_solve_montecarlo.toml")).unwrap();
    d.set_value(
        "design.constraints.max_launcher_deflection_rad",
        toml::Value::Float(0.0025),
    )
    .unwrap();
    d.set_value("design.constraints.percentile", toml::Value::Float(60.0))
        .unwrap();
    d.set_value("design.montecarlo.n", toml::Value::Integer(60))
        .unwrap();
    let at60 = launchopt::study::solve::objective_of(d)
        .unwrap()
        .evaluate(&[5.27])
        .unwrap()
        .details
        .derived
        .unwrap();
    assert_eq!(at60.percentile, Some(60.0));
    assert!(
        at60.max_launcher_deflection_rad < e.details.derived.unwrap().max_launcher_deflection_rad,
        "{at60:?}"
    );
}

/// A percentile outside [50, 100], on an objective that is not a Monte Carlo one, or with no
/// single-flight limit to hold at it, is refused naming the field.
#[test]
fn bad_constraint_percentiles_name_the_field() {
    for (problem, sets, expect) in [
        (
            "problems/cochran1980_solve_montecarlo.toml",
            vec![
                "design.constraints.max_launcher_deflection_rad=0.01",
                "design.constraints.percentile=101",
            ],
            "outside the allowed range [50, 100]",
        ),
        (
            "problems/cochran1980_solve_montecarlo.toml",
            vec!["design.constraints.percentile=90"],
            "no single-flight limit",
        ),
        (
            "problems/cochran1980_solve_frequency.toml",
            vec![
                "design.constraints.max_launcher_deflection_rad=0.01",
                "design.constraints.percentile=90",
            ],
            "applies to a Monte Carlo objective",
        ),
    ] {
        let err = refused_solve(problem, &sets);
        assert!(
            err.contains("design.constraints.percentile"),
            "{sets:?}: {err}"
        );
        assert!(err.contains(expect), "{sets:?}: {err}");
    }
}

/// Progress when stderr is not a terminal (a pipe here, a log under a scheduler): plain lines
/// "montecarlo: done/total samples, elapsed s[, about … s left]", the first when a sample is
/// done.
#[test]
fn progress_is_plain_lines_when_stderr_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let out = launchopt()
        .args(["montecarlo", MC, "--n", "20", "--bootstrap", "10", "--out"])
        .arg(dir.path().join("mc"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stderr
        .lines()
        .find(|l| l.starts_with("montecarlo: "))
        .unwrap_or_else(|| panic!("no progress line: {stderr}"));
    let (count, rest) = line["montecarlo: ".len()..]
        .split_once(" samples, ")
        .unwrap_or_else(|| panic!("{line}"));
    let (done, total) = count.split_once('/').unwrap();
    assert!(done.parse::<u64>().unwrap() >= 1, "{line}");
    assert_eq!(total, "20", "{line}");
    assert!(
        rest.split_once(" s").unwrap().0.parse::<f64>().is_ok(),
        "{line}"
    );
}

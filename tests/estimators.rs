//! The variance-reduced Monte Carlo estimators (docs/design.md §1.6.2): the 95 % intervals of
//! plain sampling, the control variate, randomised QMC and both combined cover the truth
//! 92–98 % of the time on an analytic map with a known mild non-linearity and non-normal
//! inputs, over 400 fixed seeds each.
//!
//! The map (both launchers, metres): range and deflection linear in an elevation error
//! (normal), a drag deviation (uniform), an impulse deviation (truncated normal, asymmetric
//! bounds: skewed) and the two components of a thrust misalignment (Rayleigh magnitude with a
//! uniform roll), plus quadratic terms in the misalignment's magnitude and the impulse and a
//! bilinear elevation × drag term, which together put about 2 % of σ² range and 1 % of σ²
//! deflection outside the linear map (from the terms' variances: 7.4 against 330 m², 1.2
//! against 106 m², compliant side). The truth is a plain sample of 2²¹ points of the same
//! map (its own relative error ≈ 0.05 %, against interval half-widths of 1–6 %).
//!
//! With 400 seeds the coverage of a true 95 % interval has a standard deviation of 1.1 %, so
//! 92–98 % is ±2.75 of them; the seeds are fixed, so the test is deterministic.

use launchopt::analysis::montecarlo::bootstrap::PairIntervals;
use launchopt::analysis::montecarlo::draw::sample_draw;
use launchopt::analysis::montecarlo::estimate::{Paired, Surrogate};
use launchopt::analysis::montecarlo::inputs::InputSpace;
use launchopt::analysis::montecarlo::linear::{side_map, ReferenceInputs, ReferenceStats, SideMap};
use launchopt::analysis::montecarlo::{Bootstrap, Statistic};
use launchopt::model::dispersion::{DispersionSpec, Sampling};
use launchopt::model::imperfection::Imperfection;
use launchopt::numerics::distribution::Distribution;
use rayon::prelude::*;

fn spec(seed: u64, sampling: Sampling) -> DispersionSpec {
    DispersionSpec {
        seed,
        elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
        drag_scale: Some(Distribution::Uniform {
            low: -0.03,
            high: 0.03,
        }),
        impulse_scale: Some(Distribution::TruncatedNormal {
            sigma: 0.01,
            low: -0.02,
            high: 0.03,
        }),
        thrust_misalignment_rad: Some(Distribution::Rayleigh { sigma: 5e-4 }),
        roll_at_ignition_uniform: true,
        sampling,
        ..DispersionSpec::empty()
    }
}

/// Input order of [`InputSpace`]: elevation, misalignment α_y, α_z, impulse, drag.
fn map(u: &[f64], rigid: bool) -> [f64; 2] {
    let (e, ay, az, k, d) = (
        u[0] / 1e-3,
        u[1] / 5e-4,
        u[2] / 5e-4,
        u[3] / 0.01,
        u[4] / 0.0173,
    );
    let g = if rigid { 1.6 } else { 1.0 };
    let a2 = ay * ay + az * az;
    [
        5000.0
            + 10.0 * e
            + 8.0 * d
            + 12.0 * k
            + 6.0 * g * ay
            + 1.2 * k * k
            + 1.5 * e * d
            + 0.8 * g * a2,
        3.0 * e + 9.0 * g * az - 4.0 * g * ay + 0.5 * g * a2 + 0.4 * e * d,
    ]
}

struct Truth {
    cep: [f64; 2],
    sigma_deflection: [f64; 2],
}

fn truth(space: &InputSpace) -> Truth {
    let s = spec(987_654, Sampling::Random);
    let n = 1usize << 21;
    let (c, r): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..n as u64)
        .into_par_iter()
        .map(|i| {
            let u = space.values(&sample_draw(&s, i, 1));
            (map(&u, false), map(&u, true))
        })
        .unzip();
    Truth {
        cep: [
            Statistic::Cep.of(&c, [0.0; 2]),
            Statistic::Cep.of(&r, [0.0; 2]),
        ],
        sigma_deflection: [
            Statistic::SigmaDeflection.of(&c, [0.0; 2]),
            Statistic::SigmaDeflection.of(&r, [0.0; 2]),
        ],
    }
}

/// An analytic map `f(u, rigid)` with its linear maps and their reference statistics: what a
/// run builds from its Jacobian flights, here from the map itself.
struct Harness<F: Fn(&[f64], bool) -> [f64; 2] + Sync> {
    f: F,
    space: InputSpace,
    mc: SideMap,
    mr: SideMap,
    rc: ReferenceStats,
    rr: ReferenceStats,
    aim: [f64; 2],
}

impl<F: Fn(&[f64], bool) -> [f64; 2] + Sync> Harness<F> {
    fn new(spec: &DispersionSpec, f: F) -> Self {
        let space = InputSpace::new(spec, &Imperfection::default(), 1);
        let fc = |u: &[f64]| -> Result<Vec<[f64; 2]>, String> { Ok(vec![f(u, false)]) };
        let fr = |u: &[f64]| -> Result<Vec<[f64; 2]>, String> { Ok(vec![f(u, true)]) };
        let mc = side_map(&space, false, &fc).unwrap();
        let mr = side_map(&space, true, &fr).unwrap();
        let refs = ReferenceInputs::new(spec, &space);
        let aim = [5000.0, 0.0];
        let (rc, rr) = (
            mc.reference(&space, Some(&refs), aim),
            mr.reference(&space, Some(&refs), aim),
        );
        Harness {
            f,
            space,
            mc,
            mr,
            rc,
            rr,
            aim,
        }
    }

    /// The intervals of samples 0 … n − 1 of `s`, with or without the control variate (over
    /// its Sobol' scrambles when `s` samples them).
    fn intervals(&self, s: &DispersionSpec, n: usize, cv: bool, b: &Bootstrap) -> PairIntervals {
        let mean = self.space.means();
        let us: Vec<Vec<f64>> = (0..n as u64)
            .map(|i| self.space.values(&sample_draw(s, i, 1)))
            .collect();
        let c: Vec<[f64; 2]> = us.iter().map(|u| (self.f)(u, false)).collect();
        let r: Vec<[f64; 2]> = us.iter().map(|u| (self.f)(u, true)).collect();
        let ch: Vec<[f64; 2]> = us.iter().map(|u| self.mc.predict(u, &mean)[0]).collect();
        let rh: Vec<[f64; 2]> = us.iter().map(|u| self.mr.predict(u, &mean)[0]).collect();
        let scrambles = match s.sampling {
            Sampling::Sobol { scrambles } => {
                Some(((0..n).map(|i| i % scrambles).collect(), scrambles))
            }
            Sampling::Random => None,
        };
        Paired {
            compliant: &c,
            rigid: &r,
            aims: [self.aim; 2],
            surrogate: cv.then_some(Surrogate {
                compliant: &ch,
                rigid: &rh,
                compliant_reference: &self.rc,
                rigid_reference: &self.rr,
            }),
            scrambles,
            cluster: 1,
        }
        .intervals(b)
    }
}

#[test]
fn every_estimators_intervals_cover_the_truth() {
    let h = Harness::new(&spec(1, Sampling::Random), map);
    assert_eq!(h.space.len(), 5, "{:?}", h.space.inputs);
    let t = truth(&h.space);
    let n = 256;
    let scrambles = 8;
    let b = Bootstrap {
        replicates: 400,
        ..Bootstrap::default()
    };
    let mut bad = Vec::new();
    for (name, cv, sobol) in [
        ("plain", false, false),
        ("control variate", true, false),
        ("sobol", false, true),
        ("control variate + sobol", true, true),
    ] {
        let seeds = 400u64;
        let hits: Vec<[(f64, f64, f64); 4]> = (0..seeds)
            .into_par_iter()
            .map(|k| {
                let sampling = if sobol {
                    Sampling::Sobol { scrambles }
                } else {
                    Sampling::Random
                };
                let s = spec(10_000 + k, sampling);
                let p = h.intervals(&s, n, cv, &Bootstrap { seed: k, ..b });
                let v = |i: &launchopt::analysis::montecarlo::Interval| (i.value, i.low, i.high);
                let none = (f64::NAN, f64::NAN, f64::NAN);
                [
                    v(&p.a[0]),
                    v(&p.a[3]),
                    p.ratio[0].as_ref().map_or(none, v),
                    p.ratio[3].as_ref().map_or(none, v),
                ]
            })
            .collect();
        let truths = [
            t.cep[0],
            t.sigma_deflection[0],
            t.cep[0] / t.cep[1],
            t.sigma_deflection[0] / t.sigma_deflection[1],
        ];
        for (j, what) in ["CEP", "σ deflection", "CEP ratio", "σ deflection ratio"]
            .iter()
            .enumerate()
        {
            let x = truths[j];
            let cover =
                hits.iter().filter(|h| h[j].1 <= x && x <= h[j].2).count() as f64 / seeds as f64;
            let m = hits.iter().map(|h| h[j].0).sum::<f64>() / seeds as f64;
            let sd = (hits.iter().map(|h| (h[j].0 - m).powi(2)).sum::<f64>() / (seeds - 1) as f64)
                .sqrt();
            let hw = hits.iter().map(|h| 0.5 * (h[j].2 - h[j].1)).sum::<f64>() / seeds as f64;
            eprintln!(
                "{name}: {what}: truth {x:.5}, mean estimate {m:.5} (bias {:+.2} sd), sd {sd:.3e}, mean half-width {hw:.3e} (= {:.2} sd), coverage {:.1} %",
                (m - x) / sd,
                hw / sd,
                100.0 * cover
            );
            if !(0.92..=0.98).contains(&cover) {
                bad.push(format!(
                    "{name}: the 95 % interval of the {what} covers the truth {:.1} % of the time (allowed 92–98 %)",
                    100.0 * cover
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Where randomised QMC pays most: two inputs (an elevation error, normal; a drag deviation,
/// uniform) through a nearly linear map (a mild bilinear term), n = 128 in 8 scrambles of 16 —
/// the scrambles' estimates are then far more precise than plain ones, and a small-sample bias
/// of a scramble's σ (m/(m − 1) over-corrects a QMC mean) would dominate their spread. Plain
/// RQMC and control variate + RQMC cover the truth 92–98 % of 400 seeds.
#[test]
fn rqmc_intervals_hold_where_the_scrambles_are_precise() {
    let spec2 = |seed: u64, sampling: Sampling| DispersionSpec {
        seed,
        elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
        drag_scale: Some(Distribution::Uniform {
            low: -0.03,
            high: 0.03,
        }),
        sampling,
        ..DispersionSpec::empty()
    };
    let f = |u: &[f64], rigid: bool| -> [f64; 2] {
        let (e, d) = (u[0] / 1e-3, u[1] / 0.0173);
        let g = if rigid { 1.5 } else { 1.0 };
        [
            5000.0 + 10.0 * e + 8.0 * d + 0.6 * e * d,
            3.0 * g * e - 2.0 * d + 0.3 * e * d,
        ]
    };
    let space = InputSpace::new(&spec2(1, Sampling::Random), &Imperfection::default(), 1);
    assert_eq!(space.len(), 2);
    let s = spec2(55_555, Sampling::Random);
    let n_truth = 1u64 << 21;
    let (c, r): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..n_truth)
        .into_par_iter()
        .map(|i| {
            let u = space.values(&sample_draw(&s, i, 1));
            (f(&u, false), f(&u, true))
        })
        .unzip();
    let truth = [
        Statistic::Cep.of(&c, [0.0; 2]),
        Statistic::SigmaDeflection.of(&c, [0.0; 2]),
        Statistic::SigmaRange.of(&c, [0.0; 2]),
        Statistic::Cep.of(&c, [0.0; 2]) / Statistic::Cep.of(&r, [0.0; 2]),
        Statistic::SigmaDeflection.of(&c, [0.0; 2]) / Statistic::SigmaDeflection.of(&r, [0.0; 2]),
    ];
    let h = Harness::new(&spec2(1, Sampling::Random), f);
    let (n, scrambles, seeds) = (128usize, 8usize, 400u64);
    let mut bad = Vec::new();
    for cv in [false, true] {
        let hits: Vec<[bool; 5]> = (0..seeds)
            .into_par_iter()
            .map(|k| {
                let s = spec2(70_000 + k, Sampling::Sobol { scrambles });
                let p = h.intervals(&s, n, cv, &Bootstrap::default());
                let inside = |i: Option<&launchopt::analysis::montecarlo::Interval>, x: f64| {
                    i.is_some_and(|i| i.low <= x && x <= i.high)
                };
                [
                    inside(Some(&p.a[0]), truth[0]),
                    inside(Some(&p.a[3]), truth[1]),
                    inside(Some(&p.a[2]), truth[2]),
                    inside(p.ratio[0].as_ref(), truth[3]),
                    inside(p.ratio[3].as_ref(), truth[4]),
                ]
            })
            .collect();
        for (j, what) in [
            "CEP",
            "σ deflection",
            "σ range",
            "CEP ratio",
            "σ deflection ratio",
        ]
        .iter()
        .enumerate()
        {
            let cover = hits.iter().filter(|h| h[j]).count() as f64 / seeds as f64;
            let name = if cv {
                "control variate + sobol"
            } else {
                "sobol"
            };
            eprintln!(
                "2-input map, {name}: {what} coverage {:.1} %",
                100.0 * cover
            );
            if !(0.92..=0.98).contains(&cover) {
                bad.push(format!("{name}: {what} covers {:.1} %", 100.0 * cover));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

const MC: &str = "problems/cochran1980_montecarlo.toml";

fn launchopt() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("launchopt").unwrap()
}

/// Control variate on Sobol' draws: the same bytes for 1 and 2 threads and for 3 shards
/// merged (each shard carries the same linear map); the budget, the estimator and the flown
/// patterns' own statistics are in montecarlo.json and montecarlo.md.
#[test]
fn control_variate_with_sobol_is_deterministic_across_threads_and_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let sets = [
        "--set",
        "dispersion.estimator=\"control_variate\"",
        "--set",
        "dispersion.sampling=\"sobol\"",
        "--set",
        "dispersion.scrambles=4",
    ];
    let run = |args: &[&str]| {
        launchopt()
            .args(["montecarlo", MC, "--n", "64", "--bootstrap", "100"])
            .args(sets)
            .args(args)
            .assert()
            .success();
    };
    crate::common::threads_and_shards_agree(t, 3, &run);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(t.join("one/montecarlo.json")).unwrap()).unwrap();
    assert_eq!(json["dispersion"]["estimator"], "control_variate");
    assert!(json["budget"]["rows"].as_array().unwrap().len() >= 13);
    assert!(json["flown"]["compliant"]["cep_m"].as_f64().unwrap() > 0.0);
    assert_eq!(json["linear"]["reference_points"], 1 << 20);
    let md = std::fs::read_to_string(t.join("one/montecarlo.md")).unwrap();
    assert!(
        md.contains("## Error budget") && md.contains("non-linear remainder"),
        "{md}"
    );
    assert!(
        md.contains("control variate") && md.contains("Student-t"),
        "{md}"
    );
    let text =
        String::from_utf8_lossy(&std::fs::read(t.join("one/montecarlo.json")).unwrap()).to_string();
    assert!(
        !text.contains("NaN") && !text.contains("null"),
        "no NaN or null in the output"
    );
}

/// The plain estimator on random draws writes its budget too, and its statistics are the
/// flown pattern's (the estimator changes nothing of them).
#[test]
fn the_plain_run_has_a_budget_and_its_own_statistics() {
    let out = launchopt()
        .args(["montecarlo", MC, "--n", "40", "--bootstrap", "50"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("error budget") && s.contains("dynamic_imbalance_rad"),
        "{s}"
    );
    assert!(s.contains("Estimator plain"), "{s}");
}

/// Bad estimator input: an unknown estimator or sampling, scrambles without Sobol', too few
/// samples for the estimator (the minimum named) — each exit 2 naming the key, nothing
/// written; a Jacobian flight that fails names the input and the side of the mean.
#[test]
fn bad_estimator_input_names_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("o");
    let cases: [(&[&str], &str); 6] = [
        (
            &["--set", "dispersion.estimator=\"fancy\""],
            "dispersion.estimator",
        ),
        (
            &["--set", "dispersion.sampling=\"halton\""],
            "dispersion.sampling",
        ),
        (&["--set", "dispersion.scrambles=8"], "dispersion.scrambles"),
        (
            &[
                "--set",
                "dispersion.sampling=\"sobol\"",
                "--set",
                "dispersion.scrambles=2",
            ],
            "dispersion.scrambles",
        ),
        (
            &[
                "--set",
                "dispersion.estimator=\"control_variate\"",
                "--n",
                "10",
            ],
            "at least 16",
        ),
        (
            &["--set", "dispersion.sampling=\"sobol\"", "--n", "100"],
            "at least 128",
        ),
    ];
    for (args, expect) in cases {
        let out = launchopt()
            .args(["montecarlo", MC, "--out", out_dir.to_str().unwrap()])
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!out_dir.exists(), "{args:?} wrote output");
    }
    // A drawn detent force whose +σ flight never releases: named, on the control variate.
    let p = tmp.path().join("detent.toml");
    std::fs::write(
        &p,
        format!(
            "base = {:?}\n[dispersion]\nestimator = \"control_variate\"\n[[dispersion.key]]\nkey = \"rail.detent_force_n\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 150000.0\n",
            std::fs::canonicalize(MC).unwrap()
        ),
    )
    .unwrap();
    let out = launchopt()
        .args(["montecarlo", p.to_str().unwrap(), "--n", "20"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("Jacobian flight with rail.detent_force_n") && err.contains("mean +"),
        "{err}"
    );
}

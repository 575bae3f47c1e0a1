//! Regenerates `reports/estimators.md`: the four Monte Carlo estimators (plain, control
//! variate, randomised QMC, both) on the bundled `problems/cochran1980_montecarlo.toml` —
//! the coverage of their 95 % intervals over 200 independent seeds against a long reference
//! run, and their efficiency at equal flights.
//!
//! `cargo run --release --example estimator_study` (about 5 minutes on 2 cores: ~360,000
//! flights).
//!
//! The linear map and the reference sample of ŷ do not depend on the seed (the Jacobian is
//! flown at the mean inputs; the reference is an integral of ŷ's distribution), so they are
//! computed once and shared by every seed; each seed flies its own n samples on both
//! launchers. Plain and control variate share the random seeds' flights, RQMC and RQMC + CV
//! the Sobol' seeds' flights (the estimators differ only in what they compute from them).

use std::fmt::Write as _;
use std::path::Path;

use launchopt::analysis::montecarlo::estimate::{Paired, Surrogate};
use launchopt::analysis::montecarlo::linear::ReferenceInputs;
use launchopt::analysis::montecarlo::{Bootstrap, Interval, MonteCarlo, Outcome};
use launchopt::problem::ProblemDoc;
use rayon::prelude::*;

const PROBLEM: &str = "problems/cochran1980_montecarlo.toml";
const SEEDS: u64 = 200;
const N: usize = 256;
const SCRAMBLES: usize = 8;
const N_PLAIN_LONG: usize = 4000;
const SEEDS_PLAIN_LONG: u64 = 10;
const N_PLAIN_CHECK: usize = 32_768;
const N_CROSS: usize = 16_384;

/// The statistics followed: name, (compliant side, index) or ratio index.
const STATS: [(&str, Which); 6] = [
    ("CEP ratio", Which::Ratio(0)),
    (
        "CEP about the aim, ratio (the main job's objective)",
        Which::Ratio(1),
    ),
    ("σ deflection ratio", Which::Ratio(3)),
    ("σ range ratio", Which::Ratio(2)),
    ("CEP, compliant (m)", Which::Compliant(0)),
    ("σ deflection, compliant (m)", Which::Compliant(3)),
];

/// (estimate, low, high) of each followed statistic.
type Row = Vec<(f64, f64, f64)>;

#[derive(Clone, Copy)]
enum Which {
    Ratio(usize),
    Compliant(usize),
}

fn doc(seed: u64, sobol: Option<usize>) -> ProblemDoc {
    let mut d = ProblemDoc::load(Path::new(PROBLEM)).expect("bundled problem");
    d.set_value("dispersion.seed", toml::Value::Integer(seed as i64))
        .expect("seed");
    if let Some(k) = sobol {
        d.set_value("dispersion.sampling", toml::Value::String("sobol".into()))
            .expect("sampling");
        d.set_value("dispersion.scrambles", toml::Value::Integer(k as i64))
            .expect("scrambles");
    }
    d
}

struct Shared {
    refs_c: launchopt::analysis::montecarlo::linear::ReferenceStats,
    refs_r: launchopt::analysis::montecarlo::linear::ReferenceStats,
    cmap: launchopt::analysis::montecarlo::linear::SideMap,
    rmap: launchopt::analysis::montecarlo::linear::SideMap,
    space: launchopt::analysis::montecarlo::inputs::InputSpace,
    aim: [f64; 2],
}

/// The intervals of one seed: (plain, control variate), on `n` samples.
fn run(seed: u64, sobol: Option<usize>, n: usize, sh: &Shared, with_cv: bool) -> [Row; 2] {
    let mc = MonteCarlo::new(&doc(seed, sobol)).expect("problem");
    let mut c = Vec::new();
    let mut r = Vec::new();
    let mut ch = Vec::new();
    let mut rh = Vec::new();
    let mut of = Vec::new();
    let mean = sh.space.means();
    for i in 0..n {
        let rec = mc.fly(i);
        if let Outcome::Flown { rounds } = &rec.outcome {
            let u = sh.space.values(&rec.draw);
            c.push(rounds[0].compliant_m);
            r.push(rounds[0].rigid_m);
            ch.push(sh.cmap.predict(&u, &mean)[0]);
            rh.push(sh.rmap.predict(&u, &mean)[0]);
            of.push(i % sobol.unwrap_or(1));
        }
    }
    let b = Bootstrap {
        seed,
        ..Bootstrap::default()
    };
    let pick = |p: launchopt::analysis::montecarlo::bootstrap::PairIntervals| -> Row {
        STATS
            .iter()
            .map(|(_, w)| {
                let i: Option<Interval> = match *w {
                    Which::Ratio(k) => p.ratio[k],
                    Which::Compliant(k) => Some(p.a[k]),
                };
                i.map_or((f64::NAN, f64::NAN, f64::NAN), |i| (i.value, i.low, i.high))
            })
            .collect()
    };
    let paired = |cv: bool| Paired {
        compliant: &c,
        rigid: &r,
        aims: [sh.aim; 2],
        surrogate: cv.then_some(Surrogate {
            compliant: &ch,
            rigid: &rh,
            compliant_reference: &sh.refs_c,
            rigid_reference: &sh.refs_r,
        }),
        scrambles: sobol.map(|k| (of.clone(), k)),
        cluster: 1,
    };
    let plain = pick(paired(false).intervals(&b));
    let cv = if with_cv {
        pick(paired(true).intervals(&b))
    } else {
        Vec::new()
    };
    [plain, cv]
}

fn main() {
    let t0 = std::time::Instant::now();
    let mc = MonteCarlo::new(&doc(1980, None)).expect("problem");
    let space = mc.input_space();
    let cmap = mc.side_map(&space, false).expect("compliant map");
    let rmap = mc.side_map(&space, true).expect("rigid map");
    let refs = ReferenceInputs::new(mc.spec(), &space);
    let aim = mc.nominal().rigid_m;
    let sh = Shared {
        refs_c: cmap.reference(&space, Some(&refs), aim),
        refs_r: rmap.reference(&space, Some(&refs), aim),
        cmap,
        rmap,
        space,
        aim,
    };
    eprintln!("maps and reference: {:.1} s", t0.elapsed().as_secs_f64());
    // The truth: control variate + RQMC on a long run of its own seed (precise enough to judge
    // intervals of n = 256); beside it, a long plain run of another seed, independent of the
    // control variate's surrogate and reference sample, and the mean of the 200 plain seeds,
    // which a bias common to the control-variate pipeline would set apart.
    let truth: Row = run(778, Some(32), N_CROSS, &sh, true)[1].clone();
    let plain_check: Row = run(777, None, N_PLAIN_CHECK, &sh, false)[0].clone();
    eprintln!("reference run: {:.1} s", t0.elapsed().as_secs_f64());
    let random: Vec<[Row; 2]> = (0..SEEDS)
        .into_par_iter()
        .map(|k| run(10_000 + k, None, N, &sh, true))
        .collect();
    eprintln!("random seeds: {:.1} s", t0.elapsed().as_secs_f64());
    let sobol: Vec<[Row; 2]> = (0..SEEDS)
        .into_par_iter()
        .map(|k| run(20_000 + k, Some(SCRAMBLES), N, &sh, true))
        .collect();
    eprintln!("sobol seeds: {:.1} s", t0.elapsed().as_secs_f64());
    let long: Vec<[Row; 2]> = (0..SEEDS_PLAIN_LONG)
        .into_par_iter()
        .map(|k| run(30_000 + k, None, N_PLAIN_LONG, &sh, false))
        .collect();
    eprintln!(
        "plain n = {N_PLAIN_LONG}: {:.1} s",
        t0.elapsed().as_secs_f64()
    );

    let estimators: [(&str, Vec<&Row>); 4] = [
        ("plain", random.iter().map(|x| &x[0]).collect()),
        ("control variate", random.iter().map(|x| &x[1]).collect()),
        (
            "RQMC (Sobol', 8 scrambles)",
            sobol.iter().map(|x| &x[0]).collect(),
        ),
        (
            "control variate + RQMC",
            sobol.iter().map(|x| &x[1]).collect(),
        ),
    ];
    let mut md = String::new();
    let _ = writeln!(md, "# Monte Carlo estimators on the bundled problem\n");
    let _ = writeln!(md, "Generated by `cargo run --release --example estimator_study` from `{PROBLEM}` (the Cochran 1980 rocket, QE 45°, to impact; 17 drawn inputs). Each estimator is run on {SEEDS} independent seeds of n = {N} samples (each sample flown on the compliant launcher and its rigid reference); plain and control variate share the random seeds' flights, RQMC and RQMC + control variate the Sobol' seeds' ({SCRAMBLES} scrambles of 32 points). The linear map ({} + {} flights) and the reference sample of ŷ ({} points) are computed once. The truth is control variate + RQMC on n = {N_CROSS} samples (32 scrambles) of its own seed, with its 95 % half-width; beside it, as a check that the control-variate pipeline carries no bias of its own, a plain run of n = {N_PLAIN_CHECK} samples of another seed and the mean of the 200 plain seeds (51,200 samples, independent of the surrogate and the reference sample), each with its 95 % half-width. Plain sampling at n = {N_PLAIN_LONG}: {SEEDS_PLAIN_LONG} seeds.\n", sh.cmap.flights, sh.rmap.flights, refs.points);
    for (j, (name, _)) in STATS.iter().enumerate() {
        let (tv, tl, th) = truth[j];
        let (xv, xl, xh) = plain_check[j];
        let plain_all: Vec<f64> = estimators[0].1.iter().map(|v| v[j].0).collect();
        let pm = plain_all.iter().sum::<f64>() / plain_all.len() as f64;
        let psd = (plain_all.iter().map(|x| (x - pm).powi(2)).sum::<f64>()
            / (plain_all.len() - 1) as f64)
            .sqrt();
        let _ = writeln!(
            md,
            "## {name}\n\nTruth {tv:.5} (± {:.5}; control variate + RQMC, n = {N_CROSS}). Independent checks: plain, n = {N_PLAIN_CHECK}: {xv:.5} (± {:.5}); mean of the 200 plain seeds: {pm:.5} (± {:.5}).\n",
            0.5 * (th - tl),
            0.5 * (xh - xl),
            1.96 * psd / (plain_all.len() as f64).sqrt()
        );
        let _ = writeln!(md, "| estimator, n = {N} | mean estimate | sd over seeds | mean 95 % half-width | coverage of the truth | efficiency (plain variance / its variance, same n) |\n|---|---|---|---|---|---|");
        let sd_of = |xs: &[f64]| {
            let m = xs.iter().sum::<f64>() / xs.len() as f64;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
            (m, v.sqrt())
        };
        let plain_sd = sd_of(&estimators[0].1.iter().map(|v| v[j].0).collect::<Vec<_>>()).1;
        for (ename, runs) in &estimators {
            let est: Vec<f64> = runs.iter().map(|v| v[j].0).collect();
            let (m, sd) = sd_of(&est);
            let hw = runs.iter().map(|v| 0.5 * (v[j].2 - v[j].1)).sum::<f64>() / runs.len() as f64;
            let cover = runs.iter().filter(|v| v[j].1 <= tv && tv <= v[j].2).count() as f64
                / runs.len() as f64;
            let _ = writeln!(
                md,
                "| {ename} | {m:.5} | {sd:.5} | {hw:.5} | {:.1} % | {:.1} |",
                100.0 * cover,
                (plain_sd / sd).powi(2)
            );
        }
        let hw_long = long
            .iter()
            .map(|v| 0.5 * (v[0][j].2 - v[0][j].1))
            .sum::<f64>()
            / long.len() as f64;
        let cv_rqmc_hw = estimators[3]
            .1
            .iter()
            .map(|v| 0.5 * (v[j].2 - v[j].1))
            .sum::<f64>()
            / SEEDS as f64;
        let _ = writeln!(
            md,
            "\nPlain sampling at n = {N_PLAIN_LONG}: mean 95 % half-width {hw_long:.5}; control variate + RQMC at n = {N}: {cv_rqmc_hw:.5} ({}).\n",
            if cv_rqmc_hw <= hw_long {
                format!(
                    "no wider, from {:.1}× fewer samples — {:.1}× fewer flights with the {} Jacobian flights counted",
                    N_PLAIN_LONG as f64 / N as f64,
                    (2 * N_PLAIN_LONG) as f64 / (2 * N + sh.cmap.flights + sh.rmap.flights) as f64,
                    sh.cmap.flights + sh.rmap.flights
                )
            } else {
                "wider".to_string()
            }
        );
    }
    let _ = writeln!(md, "Total wall time {:.0} s.", t0.elapsed().as_secs_f64());
    std::fs::write("reports/estimators.md", md).expect("write reports/estimators.md");
    println!("wrote reports/estimators.md");
}

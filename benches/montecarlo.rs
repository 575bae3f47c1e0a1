//! Monte Carlo at impact through the library: 10,000 samples of the bundled
//! `problems/cochran1980_montecarlo.toml`, each flown from the compliant launcher and its rigid
//! reference (20,000 flights to impact), then every statistic with its bootstrap interval —
//! on one thread and on two (issue 11: under 10 s wall on 2 cores, thread speed-up ≥ 1.8×).
//!
//! `cargo bench --bench montecarlo` (a few minutes: criterion's minimum of 10 runs per group).
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{criterion_group, criterion_main, Criterion};
use launchopt::analysis::montecarlo::{Bootstrap, MonteCarlo, MonteCarloResult, ReferenceInputs};
use launchopt::problem::ProblemDoc;

const SAMPLES: usize = 10_000;

fn run(mc: &MonteCarlo) -> MonteCarloResult {
    let stop = AtomicBool::new(false);
    let records = mc.run(0..SAMPLES, &stop, &|| {});
    let b = Bootstrap {
        seed: mc.spec().seed,
        ..Bootstrap::default()
    };
    MonteCarloResult::of(mc.identity(SAMPLES, b), &records, false)
}

fn montecarlo(c: &mut Criterion) {
    let doc = ProblemDoc::load(Path::new("problems/cochran1980_montecarlo.toml"))
        .expect("bundled problem");
    let mc = MonteCarlo::new(&doc).expect("bundled problem flies");
    let mut group = c.benchmark_group("montecarlo");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        group.bench_function(
            format!("cochran1980_10000_samples_{threads}_threads"),
            |b| b.iter(|| pool.install(|| run(&mc))),
        );
    }
    group.finish();
}

/// The four estimators at equal flights: n = 256 samples (512 flights) each, from the flights
/// to the intervals; the control variate adds its 2p Jacobian flights and its 2²⁰-point
/// reference sample (both once per problem: computed inside the timed run, as a one-off
/// `montecarlo` command does). Their precision at these flights is in reports/estimators.md.
fn estimators(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimators_256_samples");
    group.sample_size(10);
    for (name, estimator, sampling) in [
        ("plain", "plain", "random"),
        ("control_variate", "control_variate", "random"),
        ("rqmc", "plain", "sobol"),
        ("control_variate_rqmc", "control_variate", "sobol"),
    ] {
        let mut doc = ProblemDoc::load(Path::new("problems/cochran1980_montecarlo.toml"))
            .expect("bundled problem");
        doc.set_value(
            "dispersion.estimator",
            toml::Value::String(estimator.into()),
        )
        .expect("estimator");
        doc.set_value("dispersion.sampling", toml::Value::String(sampling.into()))
            .expect("sampling");
        let mc = MonteCarlo::new(&doc).expect("bundled problem flies");
        group.bench_function(name, |b| {
            b.iter(|| {
                let stop = AtomicBool::new(false);
                let records = mc.run(0..256, &stop, &|| {});
                let bs = Bootstrap {
                    seed: mc.spec().seed,
                    ..Bootstrap::default()
                };
                let mut id = mc.identity(256, bs);
                let cv = estimator == "control_variate";
                let refs = cv.then(|| ReferenceInputs::new(mc.spec(), &mc.input_space()));
                id.linear = Some(mc.linear_model(refs.as_ref()).expect("linear map"));
                MonteCarloResult::of(id, &records, false)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, montecarlo, estimators);
criterion_main!(benches);

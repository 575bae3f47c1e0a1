//! Monte Carlo at impact through the library: 10,000 samples of the bundled
//! `problems/cochran1980_montecarlo.toml`, each flown from the compliant launcher and its rigid
//! reference (20,000 flights to impact), then every statistic with its bootstrap interval —
//! on one thread and on two (issue 11: under 10 s wall on 2 cores, thread speed-up ≥ 1.8×).
//!
//! `cargo bench --bench montecarlo` (a few minutes: criterion's minimum of 10 runs per group).
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{criterion_group, criterion_main, Criterion};
use launchopt::analysis::montecarlo::{Bootstrap, MonteCarlo, MonteCarloResult};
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

criterion_group!(benches, montecarlo);
criterion_main!(benches);

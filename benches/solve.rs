//! The Cochran solves (issue target: the six-variable one < 60 s wall on 2 cores): the search
//! alone (global sample, basins, refinement, polish, sensitivities — what `solve` measured
//! before the ideal launch conditions moved into the library pipeline), and the whole library
//! pipeline (`study::solve::solve`: the search, then the ideal launch conditions).
use std::path::Path;
use std::sync::atomic::AtomicBool;

use criterion::{criterion_group, criterion_main, Criterion};
use launchopt::optimize::solve::solve as search;
use launchopt::optimize::Silent;
use launchopt::problem::ProblemDoc;
use launchopt::study::design::constraint_names;
use launchopt::study::solve::{objective_of, solve};

fn solves(c: &mut Criterion) {
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    for (name, path) in [
        (
            "cochran1980_solve_all_6_variables",
            "problems/cochran1980_solve_all.toml",
        ),
        (
            "cochran1980_solve_frequency_only",
            "problems/cochran1980_solve_fig16.toml",
        ),
    ] {
        let doc = ProblemDoc::load(Path::new(path)).expect("bundled problem");
        g.bench_function(name, |b| {
            b.iter(|| {
                let obj = objective_of(doc.clone()).expect("objective");
                let spec = obj.spec();
                search(
                    &obj,
                    &spec.search,
                    constraint_names(&spec.constraints),
                    &Silent,
                    &AtomicBool::new(false),
                )
                .expect("solve")
            })
        });
    }
    let freq = ProblemDoc::load(Path::new("problems/cochran1980_solve_fig16.toml"))
        .expect("bundled problem");
    g.bench_function("cochran1980_solve_frequency_with_ideal_launch", |b| {
        b.iter(|| {
            let obj = objective_of(freq.clone()).expect("objective");
            solve(&obj, &Silent, &AtomicBool::new(false), false).expect("solve")
        })
    });
    g.finish();
}

criterion_group!(benches, solves);
criterion_main!(benches);

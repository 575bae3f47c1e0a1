//! A full Aerobee 150A flight at 88° to the ground with the parachute (about 790 s), in 6-DOF
//! and in the planar 3-DOF mode (issue targets: under 20 ms and under 5 ms on one core).
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use launchopt::problem::ProblemDoc;
use launchopt::sim::Simulator;

fn sim(model: Option<&str>) -> Simulator {
    let mut d = ProblemDoc::load(Path::new("problems/aerobee150a_88deg.toml")).expect("bundled");
    if let Some(m) = model {
        d.set_value("model", toml::Value::String(m.into()))
            .expect("model key");
    }
    let p = d.validate().expect("valid");
    Simulator::new(p.scenario).expect("rail resolves")
}

fn aerobee(c: &mut Criterion) {
    let six = sim(None);
    c.bench_function("aerobee150a_88deg_to_ground_6dof", |b| {
        b.iter(|| six.run(false).expect("flies"))
    });
    let three = sim(Some("3dof"));
    c.bench_function("aerobee150a_88deg_to_ground_3dof", |b| {
        b.iter(|| three.run(false).expect("flies"))
    });
}

criterion_group!(benches, aerobee);
criterion_main!(benches);

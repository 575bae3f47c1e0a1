//! Profiling aid: fly the bundled Cochran trajectory N times (default 2000).
use std::path::Path;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let p = launchopt::problem::Problem::load(Path::new("problems/cochran1980_nontipoff.toml"))
        .expect("bundled problem loads");
    let sim = launchopt::sim::Simulator::new(p.scenario).expect("rail resolves");
    let t0 = std::time::Instant::now();
    let mut x = 0.0;
    for _ in 0..n {
        x += sim.run(false).expect("flies").summary.range_along_azimuth_m;
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!("{:.1} us per trajectory (checksum {x:.3})", dt * 1e6);
}

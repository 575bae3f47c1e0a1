//! The library API directly (not the command line): load a bundled problem, fly it, compare
//! the compliant launcher with the rigid one, sweep the launcher frequency, and fire a salvo
//! from the vehicle launcher.
//!
//! `cargo run --release --example quickstart`

use std::path::Path;

use launchopt::{deviation, fire, grid, sweep, Measure, Robust, Simulator, Study, SweepSettings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // One rocket on Cochran's pivot launcher.
    let study = Study::load(Path::new("problems/cochran1980_nontipoff.toml"), &[])?;
    let sim = Simulator::new(study.problem.scenario.clone())?;
    let flight = sim.run(false)?;
    let s = &flight.summary;
    println!("{}", study.name());
    println!(
        "  end of guidance at {:.4} s, {:.2} m/s, {:.3} Hz spin; range {:.1} m at {:.2} s",
        s.eog.t_s, s.eog.speed_mps, s.eog.spin_hz, s.range_along_azimuth_m, s.end.t_s
    );
    let compliant = deviation(&sim)?;
    let rigid = deviation(&sim.rigid())?;
    println!(
        "  Δψ_w {:+.3e} rad (rigid launcher {:+.3e}), Δγ {:+.3e} rad (rigid {:+.3e})",
        compliant.d_psi_w_rad, rigid.d_psi_w_rad, compliant.d_gamma_rad, rigid.d_gamma_rad
    );

    // The frequency response (Cochran 1980 §4.1), 5–50 Hz in 5 Hz steps.
    let values = grid(5.0, 50.0, 5.0)?;
    let settings = SweepSettings::deviation(Measure::Angular, Robust::Shortcut, 16);
    let response = sweep(
        &study.doc,
        "launcher.frequency_hz",
        &values,
        settings,
        &|| {},
    )?
    .deviation()
    .ok_or("a one-round problem gives a deviation sweep")?;
    println!("  frequency (Hz) → angular RMS ratio to the rigid launcher:");
    for p in &response.points {
        println!("    {:>5.1} → {:.3}", p.value, p.ratio);
    }

    // A salvo: 42 rounds from the vehicle launcher, four ripples.
    let salvo = Study::load(Path::new("problems/mrl1977_6in.toml"), &[])?;
    let report = fire(
        salvo.name(),
        &Simulator::new(salvo.problem.scenario.clone())?,
    )?;
    let m = &report.stats.measured;
    println!("{}", salvo.name());
    println!(
        "  {} rounds: tube-exit σ_θ {:.2} mrad, σ_ψ {:.2} mrad; modes {:.2?} Hz loaded",
        report.stats.rockets,
        1e3 * m.theta.std_dev,
        1e3 * m.psi.std_dev,
        report.modes_loaded_hz
    );
    Ok(())
}

//! The Aerobee 150A of Radulescu 2016 (seed 002) against NASA's trajectory points (the
//! appendix code's `actual_*` vectors, `tests/data/aerobee150a_nasa.toml`). The full comparison,
//! with what does not agree, is `reports/aerobee150a.md`.

use launchopt::problem::ProblemDoc;
use launchopt::sim::{Simulator, Summary};

fn fly(path: &str, edits: &[(&str, f64)]) -> Summary {
    let mut d = ProblemDoc::load(std::path::Path::new(path)).unwrap();
    for (k, v) in edits {
        d.set(k, *v).unwrap();
    }
    let p = d.validate().unwrap();
    Simulator::new(p.scenario)
        .unwrap()
        .nominal()
        .run(false)
        .unwrap()
        .summary
}

fn nasa(table: &str, x: &str, y: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string("tests/data/aerobee150a_nasa.toml").unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let col = |k: &str| -> Vec<f64> {
        doc[table][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
            .collect()
    };
    col(x).into_iter().zip(col(y)).collect()
}

/// At 88° the apogee and its time within 3 % of NASA's (the tolerance: NASA's points
/// are digitised from a figure, NASA flew a point mass in the 1959 ARDC atmosphere, and the
/// seed's thrust curves are themselves digitised). NASA: 212.04 km at 243.69 s.
#[test]
fn the_88_degree_apogee_and_its_time_are_nasas_within_3_percent() {
    let s = fly(
        "problems/aerobee150a_88deg.toml",
        &[("rocket.parachute.delay_s", 1e4)],
    );
    let (t, h) = nasa("altitude_time_88deg", "time_s", "altitude_m")
        .into_iter()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let a = s.flight.apogee.expect("an apogee");
    assert!(
        ((a.altitude_m - h) / h).abs() < 0.03,
        "apogee {} m against NASA's {h} m",
        a.altitude_m
    );
    assert!(
        ((a.t_s - t) / t).abs() < 0.03,
        "apogee at {} s against NASA's {t} s",
        a.t_s
    );
}

/// With the recovery parachute (C_D S = 2.645 m², opened at apogee) the rocket lands at the
/// sea-level terminal speed √(2 m g / (ρ₀ C_D S)) = 37.31 m/s for its 230 kg, within 1 % (it
/// comes down from thinner air, so it is still a little faster than terminal).
#[test]
fn the_parachute_lands_the_rocket_at_its_terminal_speed() {
    let s = fly("problems/aerobee150a_88deg.toml", &[]);
    let open = s.parachute_open_s.expect("the parachute opens");
    let apogee = s.flight.apogee.expect("an apogee").t_s;
    assert!((open - apogee).abs() < 1e-6);
    let v_terminal = (2.0 * 230.0 * 9.80665 / (1.225 * 2.645f64)).sqrt();
    let v = s.impact.expect("an impact").speed_mps;
    assert!(
        v > v_terminal && (v - v_terminal) / v_terminal < 0.01,
        "lands at {v} m/s against the terminal {v_terminal} m/s"
    );
}

/// The 85° Monte Carlo: its tolerance set gives Table 1's burnout dispersion (±2° flight-path
/// angle, ±1 % speed, read as 3σ: within 25 % on 60 samples, whose σ estimates carry about
/// ±9 % of sampling error each), and the same draws with the thrust-vector controller land in
/// a pattern at least three times tighter (measured 0.15 of the CEP on 400 samples).
#[test]
fn the_85_degree_dispersion_matches_table_1_and_the_controller_tightens_it() {
    use launchopt::analysis::montecarlo::MonteCarlo;
    let side = |path: &str| {
        let doc = ProblemDoc::load(std::path::Path::new(path)).unwrap();
        let mc = MonteCarlo::new(&doc).unwrap();
        (0..60)
            .map(|i| {
                let s = mc
                    .simulator(&mc.draw(i))
                    .unwrap()
                    .run(false)
                    .unwrap()
                    .summary;
                (
                    s.burnout.gamma_rad.to_degrees(),
                    s.burnout.speed_mps,
                    s.ground_range_m.unwrap(),
                    s.end.y_m,
                )
            })
            .collect::<Vec<_>>()
    };
    let sigma = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt()
    };
    let free = side("problems/aerobee150a_85deg_montecarlo.toml");
    let held = side("problems/aerobee150a_85deg_montecarlo_tvc.toml");
    let col = |s: &[(f64, f64, f64, f64)], k: usize| -> Vec<f64> {
        s.iter().map(|p| [p.0, p.1, p.2, p.3][k]).collect()
    };
    let gamma3 = 3.0 * sigma(&col(&free, 0));
    let speed = col(&free, 1);
    let speed3 = 300.0 * sigma(&speed) / (speed.iter().sum::<f64>() / speed.len() as f64);
    assert!((gamma3 - 2.0).abs() < 0.5, "3σ flight-path angle {gamma3}°");
    assert!((speed3 - 1.0).abs() < 0.25, "3σ speed {speed3} %");
    let spread = |s: &[(f64, f64, f64, f64)]| sigma(&col(s, 2)).hypot(sigma(&col(s, 3)));
    assert!(
        spread(&held) < spread(&free) / 3.0,
        "impact spread {} m with the controller, {} m without",
        spread(&held),
        spread(&free)
    );
}

//! Time histories of deviations (Cochran 1980 Figs. 10–15 and 20–27) on the bundled
//! non-tip-off problem.

use std::path::Path;

use approx::assert_relative_eq;

use launchopt::analysis::deviation::Deviation;
use launchopt::analysis::history::{deviation_history, launcher_deviation, launcher_history};
use launchopt::problem::Problem;
use launchopt::sim::{Phase, Simulator};

const PROBLEM: &str = "problems/cochran1980_nontipoff.toml";

fn simulator() -> Simulator {
    let p = Problem::load(Path::new(PROBLEM)).expect("bundled problem is valid");
    Simulator::new(p.scenario).expect("simulator")
}

fn close(a: f64, b: f64, what: &str) {
    eprintln!("{what}: history vs summary");
    assert_relative_eq!(a, b, max_relative = 1e-6);
}

#[test]
fn deviation_history_ends_at_the_end_state_deviation() {
    let sim = simulator();
    let per = sim.run(true).expect("perturbed run");
    let nom = sim.nominal().run(true).expect("nominal run");
    assert_eq!(per.summary.end.t_s, nom.summary.end.t_s);

    let h = deviation_history(&per, &nom);
    assert!(h.len() > 10, "{} points", h.len());
    for v in [&h.t_s, &h.d_psi_w_rad, &h.d_gamma_rad, &h.d_y_m, &h.d_z_m] {
        assert_eq!(v.len(), h.len());
        assert!(
            v.iter().all(|x| x.is_finite()),
            "non-finite value in history"
        );
    }
    assert!(
        h.t_s.windows(2).all(|w| w[0] < w[1]),
        "times strictly increasing"
    );
    // The history starts in free flight (at the perturbed EOG or later) and ends at t = 2.9 s.
    assert!(h.t_s[0] >= per.summary.eog.t_s);
    assert_eq!(*h.t_s.last().unwrap(), per.summary.end.t_s);

    let d = Deviation::between(&per.summary.end, &nom.summary.end, 0.0);
    let k = h.len() - 1;
    close(h.d_psi_w_rad[k], d.d_psi_w_rad, "d_psi_w");
    close(h.d_gamma_rad[k], d.d_gamma_rad, "d_gamma");
    close(h.d_y_m[k], d.d_y_m, "d_y");
    close(h.d_z_m[k], d.d_z_m, "d_z");
    // The misalignment is in pitch-plane-normal direction: the deviation is not trivially zero.
    assert!(d.d_psi_w_rad.abs() > 1e-4, "{d:?}");
}

#[test]
fn nominal_against_itself_is_zero() {
    let sim = simulator();
    let nom = sim.nominal().run(true).expect("nominal run");
    let h = deviation_history(&nom, &nom);
    let n_free = nom
        .samples
        .iter()
        .filter(|s| s.phase == Phase::FreeFlight)
        .count();
    assert!(h.len() > 10 && h.len() <= n_free);
    for v in [&h.d_psi_w_rad, &h.d_gamma_rad, &h.d_y_m, &h.d_z_m] {
        assert!(v.iter().all(|&x| x == 0.0), "nominal − nominal not zero");
    }
    for key in ["launcher_pitch_rad", "launcher_yaw_rad"] {
        let d = launcher_deviation(&nom, &nom, key);
        assert!(!d.is_empty());
        assert!(d.iter().all(|&(_, x)| x == 0.0), "{key}");
    }
}

#[test]
fn rigid_launcher_deviation_is_zero() {
    let sim = simulator();
    let rigid = sim.rigid();
    let per = rigid.run(true).expect("rigid perturbed run");
    let nom = rigid.nominal().run(true).expect("rigid nominal run");
    for key in [
        "launcher_pitch_rad",
        "launcher_yaw_rad",
        "launcher_pitch_rate_radps",
        "launcher_yaw_rate_radps",
    ] {
        let d = launcher_deviation(&per, &nom, key);
        assert!(!d.is_empty(), "{key}: no samples");
        assert!(d.iter().all(|&(_, x)| x == 0.0), "{key}: {d:?}");
        let d_self = launcher_deviation(&per, &per, key);
        assert!(d_self.iter().all(|&(_, x)| x == 0.0), "{key}");
    }
    // The flight path still deviates on the rigid launcher (thrust misalignment).
    let h = deviation_history(&per, &nom);
    assert!(h.d_psi_w_rad.last().unwrap().abs() > 1e-4);
}

#[test]
fn launcher_history_covers_detent_and_guidance() {
    let sim = simulator();
    let tr = sim.run(true).expect("run");
    let key = "launcher_pitch_rad";
    let h = launcher_history(&tr, key);
    assert!(h.windows(2).all(|w| w[0].0 < w[1].0), "strictly increasing");
    let release = tr.summary.detent_release_s;
    let eog = tr.summary.eog.t_s;
    assert_eq!(h.first().unwrap().0, 0.0);
    assert_eq!(h.last().unwrap().0, eog);
    assert!(
        h.iter().any(|&(t, _)| t > 0.0 && t < release),
        "detent samples"
    );
    assert!(
        h.iter().any(|&(t, _)| t > release && t < eog),
        "guidance samples"
    );
    assert!(h.iter().all(|&(t, v)| t <= eog && v.is_finite()));
    // Every contact sample with the key is represented (one per instant).
    let mut times: Vec<f64> = tr
        .samples
        .iter()
        .filter(|s| s.phase != Phase::FreeFlight && s.launcher.contains_key(key))
        .map(|s| s.t_s)
        .collect();
    times.dedup();
    assert_eq!(times.len(), h.len());
    // The value at EOG is the summary's.
    assert_eq!(
        h.last().unwrap().1,
        tr.summary.eog.launcher_rad["launcher_pitch"]
    );
    // The compliant launcher moves under the misaligned thrust.
    assert!(h.iter().any(|&(_, v)| v != 0.0));
    let d = launcher_deviation(&tr, &sim.nominal().run(true).expect("nominal"), key);
    assert!(!d.is_empty() && d.iter().all(|&(_, x)| x.is_finite()));
}

#[test]
fn unknown_key_gives_empty_history() {
    let sim = simulator();
    let tr = sim.run(true).expect("run");
    assert!(launcher_history(&tr, "no_such_joint_rad").is_empty());
    assert!(launcher_deviation(&tr, &tr, "no_such_joint_rad").is_empty());
}

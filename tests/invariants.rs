//! Invariants of the simulator: energy, rigid launcher, zero imperfection, convergence with the
//! tolerance, event location.

use crate::common;
use approx::assert_abs_diff_eq;

use launchopt::model::gravity::Gravity;
use launchopt::model::imperfection::Imperfection;
use launchopt::model::launcher::LauncherModel;
use launchopt::numerics::{integrate, Method, Tolerances};
use launchopt::sim::chain::{ChainDynamics, ChainState, MAX_JOINTS};
use launchopt::sim::free_flight::{self, FreeFlight};
use launchopt::sim::Simulator;
use nalgebra::{Matrix3, Vector3};

fn tight() -> Tolerances {
    Tolerances {
        rtol: 1e-12,
        atol: 1e-14,
        ..Tolerances::default()
    }
}

/// Launcher (two free axes, no damping) + rocket sliding and spinning on the helical rail and
/// rotating about the aft support (all five joints free), no thrust, uniform gravity: the
/// total energy (kinetic + springs + gravity) is conserved. This exercises every Coriolis,
/// gyroscopic and screw-coupling term of the chain equations.
#[test]
fn chain_conserves_energy_without_damping_or_thrust() {
    let mut sys = common::load(common::TIPOFF).scenario;
    let LauncherModel::Pivot(ref mut l) = sys.launcher else {
        panic!("pivot launcher expected")
    };
    l.pitch.damping_ratio = 0.0;
    l.yaw.damping_ratio = 0.0;
    l.pitch.frequency_hz = 12.0;
    l.yaw.frequency_hz = 7.0;
    // Constant mass properties (no burn) and a dynamically unbalanced rocket.
    let r = &mut sys.rocket;
    r.mass_kg = common::constant(r.mass_kg.ignition);
    r.inertia_axial_kgm2 = common::constant(r.inertia_axial_kgm2.ignition);
    r.inertia_transverse_kgm2 = common::constant(r.inertia_transverse_kgm2.ignition);
    r.imperfection = Imperfection {
        mu2: 0.003,
        mu3: -0.002,
        ..Default::default()
    };
    sys.launch.elevation_rad = 0.3;
    sys.launch.azimuth_rad = 0.2;
    let g = 9.80665;
    sys.env.gravity = Gravity::Flat { g };
    let sim = Simulator::new(sys.clone()).expect("sim");
    let chain = sim.first_chain();
    assert_eq!(chain.n_joints(), 5);
    let mut free = [false; MAX_JOINTS];
    free[..5].fill(true);
    let dyn_ = ChainDynamics {
        chain: &chain,
        free,
        rocket: &sys.rocket,
        env: &sys.env,
        thrust_on: false,
        with_rocket: true,
        loads: &[],
    };
    let mut y = ChainState::zeros();
    let q0 = [0.01, -0.02, 0.3, 0.004, -0.003];
    let u0 = [0.5, -0.8, 25.0, 0.7, -0.4];
    for j in 0..5 {
        y[j] = q0[j];
        y[MAX_JOINTS + j] = u0[j];
    }
    let gv = Vector3::new(0.0, 0.0, g);
    let e0 = chain.energy(&y, &sys.rocket, 0.0, &gv);
    let mut worst: f64 = 0.0;
    let mut obs = |t: f64, y: &ChainState| {
        let e = chain.energy(y, &sys.rocket, t, &gv);
        worst = worst.max((e - e0).abs() / e0.abs());
    };
    integrate(
        &dyn_,
        Method::DormandPrince,
        &tight(),
        0.0,
        y,
        0.2,
        &[],
        &mut obs,
    )
    .expect("integrates");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

/// The same chain with a damper dissipates: energy must fall (guards against a test that passes
/// because the energy function ignores the motion).
#[test]
fn chain_damping_dissipates_energy() {
    let mut sys = common::load(common::NONTIPOFF).scenario;
    let r = &mut sys.rocket;
    r.mass_kg = common::constant(r.mass_kg.ignition);
    r.inertia_axial_kgm2 = common::constant(r.inertia_axial_kgm2.ignition);
    r.inertia_transverse_kgm2 = common::constant(r.inertia_transverse_kgm2.ignition);
    sys.env.gravity = Gravity::None;
    let sim = Simulator::new(sys.clone()).expect("sim");
    let chain = sim.first_chain();
    let mut free = [false; MAX_JOINTS];
    free[..3].fill(true);
    let dyn_ = ChainDynamics {
        chain: &chain,
        free,
        rocket: &sys.rocket,
        env: &sys.env,
        thrust_on: false,
        with_rocket: true,
        loads: &[],
    };
    let mut y = ChainState::zeros();
    y[0] = 0.01;
    y[MAX_JOINTS + 1] = 0.5;
    y[MAX_JOINTS + 2] = 10.0;
    let gv = Vector3::zeros();
    let e0 = chain.energy(&y, &sys.rocket, 0.0, &gv);
    let out = integrate(
        &dyn_,
        Method::DormandPrince,
        &tight(),
        0.0,
        y,
        0.1,
        &[],
        &mut |_, _| {},
    )
    .expect("integrates");
    let e1 = chain.energy(&out.y, &sys.rocket, 0.1, &gv);
    assert!(e1 < 0.999 * e0, "damped energy {e1} vs {e0}");
}

/// Free flight with no thrust and no aerodynamics in uniform gravity conserves
/// ½ m v² + ½ ωᵀJω − m g·r, also for a dynamically unbalanced (non-diagonal J) rocket.
#[test]
fn free_flight_conserves_energy() {
    let rocket = common::vacuum_rocket(
        50.0,
        0.4,
        20.0,
        0.0_f64.max(1.0),
        1e-3,
        1.0,
        Imperfection {
            mu2: 0.01,
            mu3: 0.02,
            ..Default::default()
        },
    );
    let mut env = common::vacuum();
    env.gravity = Gravity::Flat { g: 9.80665 };
    let y0 = free_flight::pack(
        &Vector3::new(0.0, 0.0, -100.0),
        &Vector3::new(300.0, 10.0, -50.0),
        &Matrix3::identity(),
        &Vector3::new(80.0, 0.3, -0.2),
    );
    let energy = |t: f64, y: &free_flight::FlightState| {
        let v = free_flight::view(y);
        let ms = rocket.mass_state(t);
        0.5 * ms.mass * v.v.norm_squared() + 0.5 * v.omega_body.dot(&(ms.inertia * v.omega_body))
            - ms.mass * 9.80665 * v.r.z
    };
    // Start after the 1 ms burn: thrust zero, mass constant.
    let t0 = 0.01;
    let e0 = energy(t0, &y0);
    let worst = worst_along_free_flight(&rocket, &env, t0, y0, 3.0, &|t, y| {
        (energy(t, y) - e0).abs() / e0.abs()
    });
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

/// Largest value of `err(t, y)` along a tight-tolerance free flight from (t0, y0) to t_end.
fn worst_along_free_flight(
    rocket: &launchopt::model::rocket::Rocket,
    env: &launchopt::model::environment::Environment,
    t0: f64,
    y0: free_flight::FlightState,
    t_end: f64,
    err: &dyn Fn(f64, &free_flight::FlightState) -> f64,
) -> f64 {
    let ff = FreeFlight::new(rocket, env);
    let mut worst: f64 = 0.0;
    integrate(
        &ff,
        Method::DormandPrince,
        &tight(),
        t0,
        y0,
        t_end,
        &[],
        &mut |t, y| {
            worst = worst.max(err(t, y));
        },
    )
    .expect("integrates");
    worst
}

/// Rigid launcher ⇒ the launcher angles and rates are identically zero in every phase.
#[test]
fn rigid_launcher_never_moves() {
    for path in [common::NONTIPOFF, common::TIPOFF] {
        let sim = Simulator::new(common::load(path).scenario)
            .expect("sim")
            .rigid();
        let tr = sim.run(true).expect("flies");
        let mut n = 0;
        for s in &tr.samples {
            for (k, v) in &s.launcher {
                if k.starts_with("launcher_") {
                    assert_eq!(*v, 0.0, "{path}: {k} = {v} at t = {}", s.t_s);
                    n += 1;
                }
            }
        }
        assert!(n > 20, "no launcher samples were checked");
        for v in tr
            .summary
            .eog
            .launcher_rad
            .values()
            .chain(tr.summary.eog.launcher_rate_radps.values())
        {
            assert_eq!(*v, 0.0);
        }
    }
}

/// A compliant launcher does move (so the rigid test above is not vacuous).
#[test]
fn compliant_launcher_moves() {
    let sim = Simulator::new(common::load(common::NONTIPOFF).scenario).expect("sim");
    let tr = sim.run(false).expect("flies");
    let moved: f64 = tr
        .summary
        .eog
        .launcher_rate_radps
        .values()
        .map(|v| v.abs())
        .sum();
    assert!(moved > 1e-3, "launcher rates at EOG {moved}");
}

/// Zero imperfection ⇒ the perturbed trajectory is the nominal one, bit for bit, and the
/// deviation is exactly zero.
#[test]
fn zero_imperfection_is_nominal_bit_for_bit() {
    let base = Simulator::new(common::load(common::NONTIPOFF).scenario).expect("sim");
    let mut perfect = base.scenario().clone();
    perfect.rocket.imperfection = Imperfection::default();
    let a = base.with_scenario(perfect).run(true).expect("flies");
    let b = base.nominal().run(true).expect("flies");
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    // And the imperfect rocket really is different.
    let c = base.run(false).expect("flies");
    assert!((c.summary.end.y_m - b.summary.end.y_m).abs() > 1.0);
}

/// Halving the integrator tolerance changes the state at 2.9 s by < 1e-6 relative.
#[test]
fn converges_when_tolerance_is_halved() {
    let sys = common::load(common::NONTIPOFF).scenario;
    let base = Simulator::new(sys.clone()).expect("sim");
    let mut half = sys.clone();
    half.integrator.tolerances.rtol *= 0.5;
    half.integrator.tolerances.atol *= 0.5;
    half.integrator.contact.rtol *= 0.5;
    half.integrator.contact.atol *= 0.5;
    let a = base.run(false).expect("flies").summary.end;
    let b = base
        .with_scenario(half)
        .run(false)
        .expect("flies")
        .summary
        .end;
    let r = |e: &launchopt::sim::PointSummary| Vector3::new(e.x_m, e.y_m, e.z_m);
    let v = |e: &launchopt::sim::PointSummary| Vector3::new(e.vx_mps, e.vy_mps, e.vz_mps);
    let dr = (r(&a) - r(&b)).norm() / r(&a).norm();
    let dv = (v(&a) - v(&b)).norm() / v(&a).norm();
    assert!(
        dr < 1e-6 && dv < 1e-6,
        "position change {dr:e}, velocity change {dv:e}"
    );
    // The flight-path angles (the deviation measures) converge too.
    assert_abs_diff_eq!(
        a.psi_w_rad,
        b.psi_w_rad,
        epsilon = 1e-6 * a.psi_w_rad.abs().max(1e-3)
    );
}

/// Phase changes are located as events: EOG time agrees with a tight-tolerance run to 1e-9 s,
/// the detent releases at the analytic crossing of the thrust table, and burnout is at the
/// table's last nonzero segment end.
#[test]
fn events_are_located_to_a_nanosecond() {
    let sys = common::load(common::NONTIPOFF).scenario;
    let base = Simulator::new(sys.clone()).expect("sim");
    let mut fine = sys.clone();
    fine.integrator.tolerances = tight();
    fine.integrator.contact = tight();
    let a = base.run(false).expect("flies").summary;
    let b = base.with_scenario(fine).run(false).expect("flies").summary;
    // EOG times.
    assert_abs_diff_eq!(a.eog.t_s, b.eog.t_s, epsilon = 1e-9);
    assert_eq!(a.eog.travel_m, sys.rail.guidance_length_m);
    // Detent: thrust crosses 8170 N between (0.0647 s, 6674 N) and (0.0794 s, 67664 N).
    let t_rel = 0.0647 + (8170.0 - 6674.0) / (67664.0 - 6674.0) * (0.0794 - 0.0647);
    assert_abs_diff_eq!(a.detent_release_s, t_rel, epsilon = 1e-15);
    assert_eq!(a.burnout.t_s, 1.1);
    // Tip-off problem: the end of tip-off is at the full travel.
    let t = Simulator::new(common::load(common::TIPOFF).scenario)
        .expect("sim")
        .run(false)
        .expect("flies")
        .summary;
    let ts = t.tipoff_start_s.expect("tip-off phase");
    assert!(ts < t.eog.t_s);
    let sys_t = common::load(common::TIPOFF).scenario;
    assert_abs_diff_eq!(t.eog.travel_m, sys_t.rail.total_travel_m(), epsilon = 1e-12);
}

/// A non-finite state is an error naming the phase and the time, not a number in a report.
#[test]
fn non_finite_state_is_an_error_with_phase_and_time() {
    let mut sys = common::load(common::NONTIPOFF).scenario;
    sys.env.atmosphere = launchopt::model::atmosphere::Atmosphere::Constant {
        density_kgm3: 1e308,
        temperature_k: 288.15,
    };
    let err = Simulator::new(sys).expect("sim").run(false).unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("free flight phase:"), "{msg}");
    assert!(msg.contains("t = "), "{msg}");
}

/// Torque-free free flight (no thrust, aerodynamics or gravity) of an unbalanced spinning rocket
/// conserves the angular momentum R·J·ω in earth axes — the sharper check of the gyroscopic
/// terms, which do no work and so never show in the energy.
#[test]
fn free_flight_conserves_angular_momentum() {
    let rocket = common::vacuum_rocket(
        50.0,
        0.4,
        20.0,
        1.0,
        1e-3,
        1.0,
        Imperfection {
            mu2: 0.05,
            mu3: -0.08,
            ..Default::default()
        },
    );
    let env = common::vacuum();
    let rot0 = launchopt::numerics::frames::launch_frame(0.4, 0.3);
    let y0 = free_flight::pack(
        &Vector3::zeros(),
        &Vector3::new(300.0, 0.0, 0.0),
        &rot0,
        &Vector3::new(88.0, 0.5, -0.3),
    );
    let h = |t: f64, y: &free_flight::FlightState| {
        let v = free_flight::view(y);
        v.rot * (rocket.mass_state(t).inertia * v.omega_body)
    };
    let t0 = 0.01;
    let h0 = h(t0, &y0);
    let worst = worst_along_free_flight(&rocket, &env, t0, y0, 1.5, &|t, y| {
        (h(t, y) - h0).norm() / h0.norm()
    });
    assert!(worst < 1e-9, "relative angular-momentum drift {worst:e}");
}

/// End conditions are events: a downrange distance and ground impact are hit exactly.
#[test]
fn range_and_impact_end_conditions_are_located() {
    use launchopt::model::scenario::EndCondition;
    let mut sys = common::load(common::NONTIPOFF).scenario;
    sys.end = EndCondition::Range { x_m: 1000.0 };
    let s = Simulator::new(sys.clone())
        .unwrap()
        .run(false)
        .unwrap()
        .summary;
    assert_abs_diff_eq!(s.end.x_m, 1000.0, epsilon = 1e-6);
    sys.end = EndCondition::Impact;
    sys.launch.elevation_rad = 10f64.to_radians();
    let s = Simulator::new(sys).unwrap().run(false).unwrap().summary;
    eprintln!("impact end state {:?}", s.end);
    assert_abs_diff_eq!(s.end.z_m, 0.0, epsilon = 1e-6);
    assert!(s.end.vz_mps > 0.0, "{:?}", s.end);
    assert!(s.end.t_s > 5.0);
}

/// A crosswind blowing towards +y: the statically stable rocket weathercocks into the wind and,
/// thrusting, drifts upwind (−y) relative to the calm-air flight.
#[test]
fn crosswind_makes_a_stable_rocket_drift_upwind() {
    let mut sys = common::load(common::NONTIPOFF).scenario.nominal();
    let calm = Simulator::new(sys.clone())
        .unwrap()
        .rigid()
        .run(false)
        .unwrap()
        .summary
        .end;
    sys.env.wind_mps = Vector3::new(0.0, 10.0, 0.0);
    let windy = Simulator::new(sys)
        .unwrap()
        .rigid()
        .run(false)
        .unwrap()
        .summary
        .end;
    assert!(
        windy.y_m < calm.y_m - 1.0,
        "calm {} windy {}",
        calm.y_m,
        windy.y_m
    );
}

/// Inverse-square gravity: g falls with altitude as (R/(R+h))², equals the flat value at the
/// ground, and changes a 2.9 s flight by far less than the flat/round difference at altitude.
#[test]
fn inverse_square_gravity() {
    use launchopt::model::gravity::{EARTH_RADIUS_M, G0};
    let mut env = common::vacuum();
    env.gravity = Gravity::InverseSquare { g_surface: G0 };
    let g0 = env.gravity_at(&Vector3::zeros());
    assert!((g0 - Vector3::new(0.0, 0.0, G0)).norm() < 1e-12);
    let h = 10_000.0;
    let gh = env.gravity_at(&Vector3::new(0.0, 0.0, -h)).norm();
    let expect = G0 * (EARTH_RADIUS_M / (EARTH_RADIUS_M + h)).powi(2);
    assert_abs_diff_eq!(gh, expect, epsilon = 1e-9);
    let mut sys = common::load(common::NONTIPOFF).scenario;
    let flat = Simulator::new(sys.clone())
        .unwrap()
        .run(false)
        .unwrap()
        .summary
        .end;
    sys.env.gravity = Gravity::InverseSquare { g_surface: G0 };
    let round = Simulator::new(sys).unwrap().run(false).unwrap().summary.end;
    assert_abs_diff_eq!(round.z_m, flat.z_m, epsilon = 0.05);
    assert_ne!(round.z_m, flat.z_m);
}

/// A RASP .eng thrust file gives the same flight as the same table in the problem file.
#[test]
fn eng_file_matches_the_table() {
    let text = std::fs::read_to_string(common::NONTIPOFF).unwrap();
    let start = text.find("time_s  =").unwrap();
    let end = text[start..].find("\n[rocket.aero]").unwrap() + start;
    let with_eng = format!(
        "{}eng_file = \"../tests/data/cochran1980.eng\"\n{}",
        &text[..start],
        &text[end..]
    );
    let doc = launchopt::problem::ProblemDoc::parse(
        &with_eng,
        std::path::Path::new("problems"),
        "eng test",
    )
    .unwrap();
    let a = Simulator::new(doc.validate().unwrap().scenario)
        .unwrap()
        .run(false)
        .unwrap()
        .summary;
    let b = Simulator::new(common::load(common::NONTIPOFF).scenario)
        .unwrap()
        .run(false)
        .unwrap()
        .summary;
    assert_eq!(a.end, b.end);
}

/// Cross-check of the adaptive integrator with fixed-step RK4 on the full coupled trajectory
/// (contact phases, events, free flight): the two agree at 2.9 s.
#[test]
fn rk4_cross_check_of_the_full_trajectory() {
    use launchopt::numerics::Method;
    let sys = common::load(common::NONTIPOFF).scenario;
    let base = Simulator::new(sys.clone()).unwrap();
    let mut rk = sys.clone();
    rk.integrator.method = Method::Rk4 { step: 2.5e-4 };
    let a = base.run(false).unwrap().summary;
    let b = base.with_scenario(rk).run(false).unwrap().summary;
    // EOG times.
    assert_abs_diff_eq!(a.eog.t_s, b.eog.t_s, epsilon = 1e-9);
    let dr = ((a.end.x_m - b.end.x_m).powi(2)
        + (a.end.y_m - b.end.y_m).powi(2)
        + (a.end.z_m - b.end.z_m).powi(2))
    .sqrt();
    assert!(dr < 1e-3, "end positions differ by {dr} m");
    assert_abs_diff_eq!(a.end.psi_w_rad, b.end.psi_w_rad, epsilon = 1e-6);
}

/// A rocket whose detent lets go before its thrust exceeds its weight along the rail rests on
/// the aft stop: no backward travel, and it starts to move when T(t) = m(t) g sin(QE) — on the
/// first ramp of the Cochran thrust table (0 → 6674 N over 0.05–0.0647 s), at
/// t = 0.05 + 0.0147 m g sin 60° / 6674 with a rigid launcher at 60° and a 1 N detent.
#[test]
fn a_rocket_heavier_than_its_early_thrust_rests_on_the_aft_stop() {
    let mut d = launchopt::problem::ProblemDoc::load(std::path::Path::new(
        "problems/cochran1980_nontipoff.toml",
    ))
    .unwrap();
    d.set("launch.elevation_deg", 60.0).unwrap();
    d.set("rail.detent_force_n", 1.0).unwrap();
    let p = d.validate().unwrap();
    let m0 = p.scenario.rocket.mass_kg.ignition;
    let sim = launchopt::sim::Simulator::new(p.scenario.rigid()).unwrap();
    let tr = sim.run(true).unwrap();
    let weight = m0 * 9.80665 * 60f64.to_radians().sin();
    let expected = 0.05 + 0.0147 * weight / 6674.0;
    // The mass burnt before then (≈ 2 N·s of a 1e5 N·s impulse) moves it by ~1e-8 s.
    approx::assert_abs_diff_eq!(tr.summary.detent_release_s, expected, epsilon = 1e-7);
    let mut last = 0.0;
    for s in tr.samples.iter().filter(|s| s.travel_m.is_some()) {
        let x = s.travel_m.unwrap();
        assert!(x >= 0.0, "backward travel {x} m at t = {}", s.t_s);
        assert!(x >= last, "the rocket slid back at t = {}", s.t_s);
        last = x;
    }
    // A thrust that never beats the weight is an input error naming the elevation.
    let mut heavy = d.clone();
    heavy.set("rocket.mass_ignition_kg", 20000.0).unwrap();
    heavy.set("rocket.mass_burnout_kg", 19000.0).unwrap();
    heavy
        .set("rocket.inertia_transverse_ignition_kgm2", 9.0e4)
        .unwrap();
    heavy
        .set("rocket.inertia_transverse_burnout_kgm2", 8.0e4)
        .unwrap();
    let p = heavy.validate().unwrap();
    let e = launchopt::sim::Simulator::new(p.scenario.rigid())
        .and_then(|s| s.run(false))
        .map(|_| ())
        .unwrap_err();
    assert!(e.to_string().contains("launch.elevation_deg"), "{e}");
    assert_eq!(e.kind(), launchopt::numerics::ErrorKind::Input);
}

/// Issue 22 item 4: the static sag under the rockets' weight. No bundled problem's launcher sags
/// anywhere near the 50 mrad warning (the largest, 7.7 mrad, is the 1977 vehicle launcher
/// carrying its pod); a 1 Hz, 40 kg·m² launcher
/// sags ~0.7 rad, and `simulate` says so on stderr and in its JSON's warnings.
#[test]
fn static_sag_is_small_on_every_bundled_problem_and_warned_when_large() {
    use launchopt::sim::{Simulator, SAG_WARNING_RAD};
    let mut largest = (0.0f64, String::new());
    for entry in std::fs::read_dir("problems").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let doc = launchopt::problem::ProblemDoc::load(&path).unwrap();
        let Ok(problem) = doc.validate() else {
            continue;
        };
        let Ok(sim) = Simulator::new(problem.scenario) else {
            continue;
        };
        let sag = sim.static_sag_rad().unwrap();
        if sag > largest.0 {
            largest = (sag, path.display().to_string());
        }
    }
    eprintln!("largest bundled sag {largest:?}");
    assert!(largest.0 < 0.2 * SAG_WARNING_RAD, "{largest:?}");
    let dir = tempfile::tempdir().unwrap();
    let out = assert_cmd::Command::cargo_bin("launchopt")
        .unwrap()
        .args([
            "simulate",
            "problems/cochran1980_nontipoff.toml",
            "--set",
            "launcher.frequency_hz=1",
            "--set",
            "launcher.inertia_kgm2=40",
            "--out",
        ])
        .arg(dir.path().join("s.json"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sags 708 mrad"), "{err}");
    let json = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    assert!(json.contains("sags 708 mrad"), "{json}");
}

/// Issue 22 item 11: `linearize` on a rocket with no imperfection (its deviations are all zero)
/// says why in words instead of printing bare zeros.
#[test]
fn linearize_without_an_imperfection_says_so() {
    let out = assert_cmd::Command::cargo_bin("launchopt")
        .unwrap()
        .args(["linearize", "problems/cochran1980_montecarlo.toml"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("every deviation is zero"), "{text}");
    let out = assert_cmd::Command::cargo_bin("launchopt")
        .unwrap()
        .args(["linearize", "problems/cochran1980_nontipoff.toml"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("every deviation is zero"), "{text}");
}

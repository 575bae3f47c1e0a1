//! Closed-form checks of the simulator (docs/design.md §4).

use crate::common;
use approx::{assert_abs_diff_eq, assert_relative_eq};

use std::f64::consts::PI;

use launchopt::model::gravity::Gravity;
use launchopt::model::imperfection::Imperfection;
use launchopt::model::launcher::LauncherModel;
use launchopt::model::rail::RailTwist;
use launchopt::model::thrust::ThrustCurve;
use launchopt::numerics::{integrate, Method, Tolerances};
use launchopt::sim::free_flight::{self, FlightState, FreeFlight};
use launchopt::sim::Simulator;
use nalgebra::{Matrix3, Vector3};

fn tight() -> Tolerances {
    Tolerances {
        rtol: 1e-11,
        atol: 1e-13,
        ..Tolerances::default()
    }
}

/// Fly a spinning vacuum rocket from rest attitude, recording (t, state).
fn spin_up_flight(
    rocket: &launchopt::model::rocket::Rocket,
    p: f64,
    t_end: f64,
) -> Vec<(f64, FlightState)> {
    let env = common::vacuum();
    let ff = FreeFlight::new(rocket, &env);
    let y0 = free_flight::pack(
        &Vector3::zeros(),
        &Vector3::new(1.0, 0.0, 0.0),
        &Matrix3::identity(),
        &Vector3::new(p, 0.0, 0.0),
    );
    let mut out = Vec::new();
    integrate(
        &ff,
        Method::DormandPrince,
        &tight(),
        0.0,
        y0,
        t_end,
        &[],
        &mut |t, y| out.push((t, *y)),
    )
    .expect("vacuum flight integrates");
    out
}

/// Cochran 1980 App. D, eqs. D-3 and D-6: with constant spin p and a constant body-fixed torque
/// M = (0, M_y, M_z), the body rates obey q̇ = M_y/I_T + ν r, ṙ = M_z/I_T − ν q with
/// ν = (I_T − I_x) p / I_T, so q + i r = (m / iν)(1 − e^{−iνt}), m = (M_y + i M_z)/I_T.
/// Data: Cochran 1980 Table 1 rocket (I_x 0.2712, I_T 94.313, F_T 46,720 N), 40 rad/s spin,
/// α_y = 0.001 applied 1.947 m aft of C.
/// Cochran 1980 Table 1 rocket data (I_x, I_T, F_T, thrust point aft of C, α_y) and the rocket.
const TABLE1: (f64, f64, f64, f64, f64) = (0.2712, 94.313, 46_720.0, 1.947, 0.001);

fn table1_rocket() -> launchopt::model::rocket::Rocket {
    let (ix, it, f, arm, alpha) = TABLE1;
    common::vacuum_rocket(
        113.5,
        ix,
        it,
        f,
        10.0,
        arm,
        Imperfection {
            alpha_y: alpha,
            ..Default::default()
        },
    )
}

#[test]
fn body_rates_match_euler_closed_form_d6() {
    let (ix, it, f, arm, alpha) = TABLE1;
    let rocket = table1_rocket();
    let p = 40.0;
    let nu = (it - ix) * p / it;
    // Moment of a unit-direction thrust F (1, 0, −α)/√(1+α²) at (−ℓ, 0, 0): (0, −ℓαF/√(1+α²), 0).
    let my = -arm * alpha * f / (1.0 + alpha * alpha).sqrt();
    let m = (my / it, 0.0);
    let amp = (m.0.hypot(m.1)) / nu;
    let traj = spin_up_flight(&rocket, p, 1.0);
    let mut worst: f64 = 0.0;
    for (t, y) in &traj {
        let w = free_flight::view(y).omega_body;
        // (m / iν)(1 − e^{−iνt}) with m real: = (m/ν)(−i)(1 − cos νt + i sin νt)
        let (c, s) = ((nu * t).cos(), (nu * t).sin());
        let q = m.0 / nu * s;
        let r = -m.0 / nu * (1.0 - c);
        worst = worst.max(((w.y - q).hypot(w.z - r)) / amp);
        // The spin must stay constant with no roll torque.
        assert_abs_diff_eq!(w.x, p, epsilon = 1e-12);
    }
    assert!(
        worst < 1e-7,
        "body rates deviate from eq. D-6 by {worst:e} of the amplitude"
    );
}

/// Cochran 1980 App. D, eq. D-9: the non-rolling transverse rate settles about the "secular"
/// rate α ℓ_c F_T / (n I_T) within the first revolutions. §2.4 quotes ≈ 0.024 rad/s for the
/// Table 1 rocket with α_y = 0.001 (the rate that nulls ψ_w). Checked within 2% (issue 2) on the
/// mean over whole revolutions, where the closed form's neglected precession λt is ≤ 1.4%.
#[test]
fn secular_rate_d9_and_cochran_section_2_4() {
    let (ix, it, f, arm, alpha) = TABLE1;
    let rocket = table1_rocket();
    let p = 40.0;
    let n = (it - ix) * p / it;
    let secular = alpha * arm * f / (n * it);
    // Closed form vs §2.4.
    assert_abs_diff_eq!(secular, 0.024, epsilon = 0.001);
    let revs = 4.0;
    let t_end = revs * 2.0 * PI / p;
    let traj = spin_up_flight(&rocket, p, t_end);
    // Trapezoidal mean of the non-rolling rates (state components 12, 13).
    let (mut sy, mut sz) = (0.0, 0.0);
    for w in traj.windows(2) {
        let dt = w[1].0 - w[0].0;
        sy += 0.5 * dt * (w[0].1[12] + w[1].1[12]);
        sz += 0.5 * dt * (w[0].1[13] + w[1].1[13]);
    }
    let (my, mz) = (sy / t_end, sz / t_end);
    let mag = my.hypot(mz);
    // Mean non-rolling rate vs the secular rate.
    assert_relative_eq!(mag, secular, max_relative = 0.02);
    // Direction: α_y > 0 gives a negative yaw rate, ψ̇_s = −α_y ℓ_c F_T/(n I_T) (eq. D-9b).
    assert!(
        mz < 0.0 && mz.abs() > 10.0 * my.abs(),
        "direction ({my}, {mz})"
    );
}

/// Christensen & Richardson 1977 §IV (reconstructed in docs/design.md §4) and the "Rocket Only" rows
/// of Tables C-12…C-15 (8.5-in rocket, α = 3.43 mil, T = 34,000 lb, d = 7 ft, I_T = 180 slug·ft²,
/// I_x = 1.0 slug·ft², 0.039 s in the tube): total angular dispersion 2Φ and rate dispersion 2Φ̇.
#[test]
fn in_tube_free_flight_matches_christensen_richardson() {
    let slugft2 = 1.355_82;
    let lb = 4.448_22;
    let ft = 0.3048;
    let (t_force, d, it, ix) = (34_000.0 * lb, 7.0 * ft, 180.0 * slugft2, 1.0 * slugft2);
    let alpha = 3.43e-3;
    let t_tube = 0.039;
    // (spin rps, published 2Φ mil, 2Φ̇ mil/s): Tables C-12 (0), C-13 (3), C-14 (6), C-15 (9).
    let published = [
        (0.0, 6.88, 354.2),
        (3.0, 6.8, 346.3),
        (6.0, 6.48, 323.4),
        (9.0, 6.00, 287.0),
    ];
    for (rps, phi_pub, rate_pub) in published {
        let p = 2.0 * PI * rps;
        let rocket = common::vacuum_rocket(
            450.0 / 32.174 * 14.5939,
            ix,
            it,
            t_force,
            1.0,
            d,
            Imperfection {
                alpha_y: alpha,
                ..Default::default()
            },
        );
        let traj = spin_up_flight(&rocket, p, t_tube);
        let (_, y) = traj.last().expect("samples");
        let v = free_flight::view(y);
        let axis = v.rot * Vector3::x();
        let phi2 = 2.0 * axis.x.clamp(-1.0, 1.0).acos() * 1e3;
        let rate2 = 2.0 * v.omega_body.y.hypot(v.omega_body.z) * 1e3;
        // Closed form of §IV.
        let k = alpha * t_force * d / it;
        let (cf_phi2, cf_rate2) = if rps == 0.0 {
            (k * t_tube * t_tube * 1e3, 2.0 * k * t_tube * 1e3)
        } else {
            let pt = p * t_tube;
            (
                2.0 * k / (p * p)
                    * ((pt.sin() - pt).powi(2) + (pt.cos() - 1.0).powi(2)).sqrt()
                    * 1e3,
                2.0 * k / p * (2.0 * (1.0 - pt.cos())).sqrt() * 1e3,
            )
        };
        eprintln!("{rps} rps: 2Φ, 2Φ̇ vs closed form, then vs table");
        // The closed form takes n ≈ p (I_x ≪ I_T: 0.6% here), so 1% is the honest tolerance.
        assert_relative_eq!(phi2, cf_phi2, max_relative = 0.01);
        assert_relative_eq!(rate2, cf_rate2, max_relative = 0.01);
        // Published table values are printed to 2–4 digits: 1.5% covers their rounding.
        assert_relative_eq!(phi2, phi_pub, max_relative = 0.015);
        assert_relative_eq!(rate2, rate_pub, max_relative = 0.015);
    }
}

/// Cochran 1980 App. E, eq. E-8: during detent the one-axis launcher obeys the linear
/// constant-coefficient equation J ψ̈ + K ψ = A t for a linear thrust ramp (rocket held at
/// x_c, J = I_L + I_T + m x_c², eq. B-4; no damping), so ψ = (A/K)(t − sin(ωt)/ω), ω² = K/J.
/// Checked on the full simulator (detent phase of the Cochran system, one free axis).
#[test]
fn detent_phase_launcher_matches_e8() {
    for axis in ["yaw", "pitch"] {
        let mut sys = common::load(common::NONTIPOFF).scenario;
        let (f1, t1) = (80_000.0, 0.1);
        sys.rocket.thrust =
            ThrustCurve::new("t", vec![0.0, t1, 0.3], vec![0.0, f1, f1]).expect("valid");
        sys.rocket.mass_kg = common::constant(sys.rocket.mass_kg.ignition);
        sys.rocket.inertia_axial_kgm2 = common::constant(sys.rocket.inertia_axial_kgm2.ignition);
        sys.rocket.inertia_transverse_kgm2 =
            common::constant(sys.rocket.inertia_transverse_kgm2.ignition);
        let alpha = 0.01;
        sys.rocket.imperfection = if axis == "yaw" {
            Imperfection {
                alpha_z: alpha,
                ..Default::default()
            }
        } else {
            Imperfection {
                alpha_y: alpha,
                ..Default::default()
            }
        };
        sys.env.gravity = Gravity::None;
        sys.rail.twist = RailTwist::Straight;
        sys.rail.roll_at_eog_rad = 0.0;
        sys.rail.detent_force_n = 0.6 * f1; // release at 0.06 s
        let LauncherModel::Pivot(ref mut l) = sys.launcher else {
            panic!("pivot launcher expected")
        };
        l.pitch.free = axis == "pitch";
        l.yaw.free = axis == "yaw";
        l.pitch.damping_ratio = 0.0;
        l.yaw.damping_ratio = 0.0;
        l.pitch.frequency_hz = 20.0;
        l.yaw.frequency_hz = 20.0;
        let i_l = if axis == "yaw" {
            l.yaw.inertia_kgm2
        } else {
            l.pitch.inertia_kgm2
        };
        sys.integrator.tolerances = tight();
        sys.integrator.contact = tight();
        let (m, it) = (
            sys.rocket.mass_kg.ignition,
            sys.rocket.inertia_transverse_kgm2.ignition,
        );
        // The rocket's CG on the launch axis at ignition: nose at the rail start, CG behind it.
        let x_c = sys.rounds.tubes[0].rail_start_m.x - sys.rocket.cg_from_nose_m.ignition;
        let x_t = x_c - (sys.rocket.thrust_point_from_nose_m - sys.rocket.cg_from_nose_m.ignition);
        let j = i_l + it + m * x_c * x_c;
        let k = i_l * (2.0 * PI * 20.0_f64).powi(2);
        let norm = (1.0 + alpha * alpha).sqrt();
        // Moment about O of F(1, α_z, −α_y)/|d| applied at (x_T, 0, 0): z: x_T F α_z/|d|;
        // y: −x_T·(−α_y F/|d|) = x_T α_y F/|d|.
        let a = x_t * alpha * f1 / (t1 * norm);
        let omega = (k / j).sqrt();
        let tr = Simulator::new(sys).expect("sim").run(true).expect("flies");
        let key = format!("launcher_{axis}_rad");
        let rate_key = format!("launcher_{axis}_rate_radps");
        let t_rel = tr.summary.detent_release_s;
        assert_abs_diff_eq!(t_rel, 0.06, epsilon = 1e-15);
        let peak = (a / k * (t_rel + 1.0 / omega)).abs();
        let mut n = 0;
        for s in tr.samples.iter().filter(|s| s.t_s <= t_rel) {
            let psi = a / k * (s.t_s - (omega * s.t_s).sin() / omega);
            let rate = a / k * (1.0 - (omega * s.t_s).cos());
            let got = s.launcher[&key];
            let got_rate = s.launcher[&rate_key];
            eprintln!("{axis} t={}: angle, then rate", s.t_s);
            assert_abs_diff_eq!(got, psi, epsilon = 1e-6 * peak);
            assert_abs_diff_eq!(got_rate, rate, epsilon = 1e-6 * (a / k).abs() * 2.0);
            n += 1;
        }
        assert!(n > 5, "too few detent samples ({n})");
    }
}

/// The ground-plane miss measures (`range`, `deflection`, `miss` and their angles) against the
/// vacuum ballistic closed form: after burnout, in (near) vacuum under flat gravity, the centre
/// of mass follows z(t) = z₀ + ż₀ t + ½ g t² (z down) to the ground z = pivot height, so the
/// impact point of the perturbed and of the nominal rocket follows from their burnout states;
/// their difference, resolved along and across a 30° azimuth, is what the measures report.
#[test]
fn ground_miss_measures_match_the_vacuum_ballistic_closed_form() {
    use launchopt::analysis::deviation::deviation;
    use launchopt::analysis::measure::Measure;
    use launchopt::problem::ProblemDoc;
    let mut d = ProblemDoc::load(std::path::Path::new(
        "problems/cochran1980_nontipoff_loaded.toml",
    ))
    .unwrap();
    d.set("environment.density_kgm3", 1e-12).unwrap();
    d.set("launch.elevation_deg", 20.0).unwrap();
    d.set("launch.azimuth_deg", 30.0).unwrap();
    d.set_toml("end.condition", toml::Value::String("impact".into()))
        .unwrap();
    d.set("end.max_time_s", 300.0).unwrap();
    d.set("integrator.rtol", 1e-11).unwrap();
    d.set("integrator.atol", 1e-11).unwrap();
    let p = d.validate().unwrap();
    let ground = p.scenario.env.pivot_height_m;
    let g = 9.80665;
    let sim = Simulator::new(p.scenario).unwrap();
    let impact = |s: &launchopt::sim::Summary| {
        assert_eq!(s.burnout_state_at, "burnout");
        let b = &s.burnout;
        let t = (-b.vz_mps + (b.vz_mps * b.vz_mps - 2.0 * g * (b.z_m - ground)).sqrt()) / g;
        [b.x_m + b.vx_mps * t, b.y_m + b.vy_mps * t]
    };
    let per = impact(&sim.run(false).unwrap().summary);
    let nom = impact(&sim.nominal().run(false).unwrap().summary);
    let (s, c) = 30f64.to_radians().sin_cos();
    let (dx, dy) = (per[0] - nom[0], per[1] - nom[1]);
    let (dr, dd) = (c * dx + s * dy, -s * dx + c * dy);
    let range = c * nom[0] + s * nom[1];
    let dev = deviation(&sim).unwrap();
    eprintln!("closed form Δrange {dr:.4} m, Δdeflection {dd:.4} m at {range:.1} m");
    assert!(dr.abs() > 1.0 && dd.abs() > 1.0, "a miss to measure");
    for (m, want, tol) in [
        (Measure::Range, dr.abs(), 1e-3),
        (Measure::Deflection, dd.abs(), 1e-3),
        (Measure::Miss, dr.hypot(dd), 1e-3),
        (Measure::RangeAngle, dr.abs() / range, 1e-3 / range),
        (Measure::DeflectionAngle, dd.abs() / range, 1e-3 / range),
        (Measure::MissAngle, dr.hypot(dd) / range, 1e-3 / range),
    ] {
        assert_abs_diff_eq!(m.value(&dev), want, epsilon = tol);
    }
}

/// The simulate summary's apogee, impact and free-flight maxima against the vacuum ballistic
/// closed form from the burnout state: t_top = t_bo + ḣ_bo/g, h_top = h_bo + ḣ_bo²/(2g); the
/// impact speed √(V_bo² + 2 g h_bo) at angle atan(√(ḣ_bo² + 2 g h_bo) / V_h); the largest speed
/// and Mach at impact in vacuum after burnout (gravity speeds the fall beyond the burnout
/// speed), the largest dynamic pressure ≈ 0 (ρ = 1e-12).
#[test]
fn simulate_summary_apogee_and_impact_match_the_vacuum_ballistic_closed_form() {
    use launchopt::problem::ProblemDoc;
    let mut d = ProblemDoc::load(std::path::Path::new(
        "problems/cochran1980_nontipoff_loaded.toml",
    ))
    .unwrap();
    d.set("environment.density_kgm3", 1e-12).unwrap();
    d.set("launch.elevation_deg", 45.0).unwrap();
    d.set_toml("end.condition", toml::Value::String("impact".into()))
        .unwrap();
    d.set("end.max_time_s", 300.0).unwrap();
    d.set("integrator.rtol", 1e-10).unwrap();
    d.set("integrator.atol", 1e-10).unwrap();
    let p = d.validate().unwrap();
    let ground = p.scenario.env.pivot_height_m;
    let g = 9.80665;
    let sim = Simulator::new(p.scenario).unwrap();
    let s = sim.run(false).unwrap().summary;
    assert_eq!(s.burnout_state_at, "burnout");
    let b = &s.burnout;
    let (h_bo, climb) = (ground - b.z_m, -b.vz_mps);
    let apogee = s.flight.apogee.expect("an apogee");
    assert_abs_diff_eq!(apogee.t_s, b.t_s + climb / g, epsilon = 1e-6);
    assert_abs_diff_eq!(
        apogee.altitude_m,
        h_bo + climb * climb / (2.0 * g),
        epsilon = 1e-4
    );
    assert_eq!(s.flight.max_altitude_m, apogee.altitude_m);
    let impact = s.impact.expect("an impact end");
    let v_h = b.vx_mps.hypot(b.vy_mps);
    let v_down = (climb * climb + 2.0 * g * h_bo).sqrt();
    assert_abs_diff_eq!(impact.speed_mps, v_h.hypot(v_down), epsilon = 1e-4);
    assert_abs_diff_eq!(impact.angle_rad, v_down.atan2(v_h), epsilon = 1e-7);
    assert_abs_diff_eq!(impact.t_s, b.t_s + (climb + v_down) / g, epsilon = 1e-6);
    assert_abs_diff_eq!(s.flight.max_speed_mps, impact.speed_mps, epsilon = 1e-9);
    assert_abs_diff_eq!(s.flight.max_speed_t_s, impact.t_s, epsilon = 1e-9);
    assert!(s.flight.max_dynamic_pressure_pa < 1e-5);
    // Range along the azimuth (0° here) equals x; the distance from the launch point adds y.
    assert_eq!(s.range_along_azimuth_m, s.end.x_m);
    assert_abs_diff_eq!(
        s.distance_from_launch_m,
        s.end.x_m.hypot(s.end.y_m),
        epsilon = 1e-9
    );
}

/// A ballistic arc on the spherical, non-rotating earth against the Kepler ellipse
/// (`environment.ground = "sphere"`, inverse-square gravity μ = g R²; e.g. Bate, Mueller &
/// White 1971 §1.6–1.7): from the burnout state r, v (earth-centred), the orbit's
/// h = r × v, ε = V²/2 − μ/r, a = −μ/2ε, e = v × h/μ − r̂ give the apogee radius a(1 + e) and
/// the true anomaly at the sphere r = R on the way down, cos ν = (h²/μR − 1)/e; the ground
/// range is R times the central angle from the launch point to burnout plus ν_impact − ν_bo.
/// Vacuum (ρ = 1e-12 kg/m³); a 45° shot of the Cochran rocket and one with six times its
/// thrust (1400 km up, 4700 km of range), apogee and range to 1e-6 relative (measured: 1e-9).
#[test]
fn a_ballistic_arc_on_the_spherical_earth_is_a_kepler_ellipse() {
    use launchopt::model::gravity::{EARTH_RADIUS_M, G0};
    use launchopt::problem::ProblemDoc;
    for scale in [1.0, 6.0] {
        let mut d = ProblemDoc::load(std::path::Path::new(
            "problems/cochran1980_nontipoff_loaded.toml",
        ))
        .unwrap();
        d.set("environment.density_kgm3", 1e-12).unwrap();
        for (k, v) in [
            ("environment.gravity", "inverse_square"),
            ("environment.ground", "sphere"),
            ("end.condition", "impact"),
        ] {
            d.set_toml(k, toml::Value::String(v.into())).unwrap();
        }
        d.set("launch.elevation_deg", 45.0).unwrap();
        d.set("rocket.thrust.scale", scale).unwrap();
        d.set("end.max_time_s", 3000.0).unwrap();
        d.set("integrator.rtol", 1e-11).unwrap();
        d.set("integrator.atol", 1e-11).unwrap();
        let p = d.validate().unwrap();
        let centre = p.scenario.env.earth_centre();
        let sim = Simulator::new(p.scenario).unwrap().nominal();
        let s = sim.run(false).unwrap().summary;
        assert_eq!(s.burnout_state_at, "burnout");
        let b = &s.burnout;
        let mu = G0 * EARTH_RADIUS_M * EARTH_RADIUS_M;
        let r = Vector3::new(b.x_m, b.y_m, b.z_m) - centre;
        let v = Vector3::new(b.vx_mps, b.vy_mps, b.vz_mps);
        let h = r.cross(&v);
        let energy = v.norm_squared() / 2.0 - mu / r.norm();
        let a = -mu / (2.0 * energy);
        let e_vec = v.cross(&h) / mu - r / r.norm();
        let e = e_vec.norm();
        let apogee = a * (1.0 + e) - EARTH_RADIUS_M;
        let nu_bo = {
            let c = (e_vec.dot(&r) / (e * r.norm())).clamp(-1.0, 1.0).acos();
            if r.dot(&v) >= 0.0 {
                c
            } else {
                2.0 * PI - c
            }
        };
        let p_semi = h.norm_squared() / mu;
        let nu_impact = 2.0 * PI
            - ((p_semi / EARTH_RADIUS_M - 1.0) / e)
                .clamp(-1.0, 1.0)
                .acos();
        let launch_foot = -centre;
        let to_burnout = launch_foot.cross(&r).norm().atan2(launch_foot.dot(&r));
        let range = EARTH_RADIUS_M * (to_burnout + nu_impact - nu_bo);
        let got_apogee = s.flight.apogee.expect("an apogee").altitude_m;
        let got_range = s.ground_range_m.expect("a ground range on the sphere");
        eprintln!(
            "thrust ×{scale}: apogee {got_apogee:.3} m (Kepler {apogee:.3}), ground range {got_range:.3} m (Kepler {range:.3}); along the azimuth on the tangent plane {:.3} m",
            s.range_along_azimuth_m
        );
        assert_relative_eq!(got_apogee, apogee, max_relative = 1e-6);
        assert_relative_eq!(got_range, range, max_relative = 1e-6);
        // The impact angle below the local horizontal: cos γ = h / (R V), V² = 2(ε + μ/R).
        let v_impact = (2.0 * (energy + mu / EARTH_RADIUS_M)).sqrt();
        let gamma = (h.norm() / (EARTH_RADIUS_M * v_impact))
            .clamp(-1.0, 1.0)
            .acos();
        let got_angle = s.impact.expect("an impact end").angle_rad;
        assert_abs_diff_eq!(got_angle, gamma, epsilon = 1e-6);
        // The sphere matters: the flat-earth reading of the same flight differs.
        assert!((s.range_along_azimuth_m - got_range).abs() > 1e-5 * got_range);
    }
}

/// A vertical shot on the rotating earth (`environment.earth_rotation`, flat apparent gravity):
/// after burnout in vacuum the relative motion ẍ = g − 2 Ω × ẋ is linear with constant
/// coefficients, so the state after a time τ is exp(M τ) applied to the burnout state (M the
/// 7 × 7 matrix of (r, v, 1); nalgebra's Padé exponential) — the simulator must agree to 1e-6
/// relative in position. Against the classical first-order deflection of a vertical shot,
/// δy = −Ω cos φ (w τ² − g τ³/3) (east positive; −(4/3) Ω cos φ w³/g² when it lands at its
/// launch height, a westward drift; e.g. Goldstein, *Classical Mechanics* §4.10), the neglected
/// terms are of relative order Ω τ: tolerance 2 Ω τ.
#[test]
fn a_vertical_shot_on_the_rotating_earth_drifts_west_as_the_closed_form_says() {
    use launchopt::model::environment::EARTH_ROTATION_RADPS;
    use launchopt::model::gravity::G0;
    use launchopt::problem::ProblemDoc;
    use nalgebra::{DMatrix, DVector};
    let lat = 40f64.to_radians();
    let mut d = ProblemDoc::load(std::path::Path::new(
        "problems/cochran1980_nontipoff_loaded.toml",
    ))
    .unwrap();
    d.set("environment.density_kgm3", 1e-12).unwrap();
    d.set_toml("environment.earth_rotation", toml::Value::Boolean(true))
        .unwrap();
    d.set("environment.latitude_deg", 40.0).unwrap();
    d.set_toml("end.condition", toml::Value::String("impact".into()))
        .unwrap();
    d.set("launch.elevation_deg", 90.0).unwrap();
    d.set("end.max_time_s", 3000.0).unwrap();
    d.set("integrator.rtol", 1e-11).unwrap();
    d.set("integrator.atol", 1e-11).unwrap();
    let p = d.validate().unwrap();
    let w = p
        .scenario
        .env
        .earth_rotation_radps
        .expect("a rotating earth");
    let sim = Simulator::new(p.scenario).unwrap().nominal();
    let s = sim.run(false).unwrap().summary;
    assert_eq!(s.burnout_state_at, "burnout");
    let (b, e) = (&s.burnout, &s.end);
    let tau = e.t_s - b.t_s;
    // Exact: d/dt (r, v, 1) = M (r, v, 1), M = [0 I 0; 0 −2[Ω]× g; 0 0 0].
    let mut m = DMatrix::<f64>::zeros(7, 7);
    let cross = |a: Vector3<f64>| {
        DMatrix::from_row_slice(3, 3, &[0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0])
    };
    for i in 0..3 {
        m[(i, 3 + i)] = 1.0;
    }
    m.view_mut((3, 3), (3, 3)).copy_from(&(cross(w) * -2.0));
    m[(5, 6)] = G0;
    let x0 = DVector::from_row_slice(&[b.x_m, b.y_m, b.z_m, b.vx_mps, b.vy_mps, b.vz_mps, 1.0]);
    let x = (m * tau).exp() * x0;
    let got = Vector3::new(e.x_m, e.y_m, e.z_m);
    let want = Vector3::new(x[0], x[1], x[2]);
    let travel = (got - Vector3::new(b.x_m, b.y_m, b.z_m)).norm();
    eprintln!("rotating earth, vertical shot at 40°: τ = {tau:.2} s, end {got:?}, exact {want:?}");
    assert!(
        (got - want).norm() < 1e-6 * travel,
        "{got:?} against {want:?}"
    );
    // The classical first-order westward drift from burnout (w up, east = +y).
    let up = -b.vz_mps;
    let drift = -EARTH_ROTATION_RADPS * lat.cos() * (up * tau * tau - G0 * tau.powi(3) / 3.0);
    let got_drift = e.y_m - b.y_m - b.vy_mps * tau;
    eprintln!("drift east {got_drift:.3} m, first-order closed form {drift:.3} m");
    assert!(got_drift < -100.0, "a westward drift of hundreds of metres");
    assert_relative_eq!(
        got_drift,
        drift,
        max_relative = 2.0 * EARTH_ROTATION_RADPS * tau
    );
}

/// Altitude-compensated thrust (`rocket.thrust.nozzle_exit_area_m2`): the pressure term
/// (p_ref − p_a) A_e of the thrust equation. With no gravity, no air to speak of (ρ = 1e-12,
/// so p_a ≈ 1e-7 Pa), straight rails and a rigid launcher, the nominal rocket's speed is ∫ F/m dt along its
/// axis, so a table measured at p_ref = 1e5 Pa with A_e = 0.01 m² adds ΔF = 1000 N while the
/// motor burns and the burnout speed grows by ΔF ∫ dt/m(t) from release to burnout (the mass
/// flow follows the table, not the ambient pressure). Agreement 1e-6 relative.
#[test]
fn the_pressure_thrust_adds_its_impulse_by_the_rocket_equation() {
    use launchopt::problem::ProblemDoc;
    let fly = |area: Option<f64>| {
        let mut d =
            ProblemDoc::load(std::path::Path::new("problems/cochran1980_nontipoff.toml")).unwrap();
        d.set("environment.density_kgm3", 1e-12).unwrap();
        d.set_toml("environment.gravity", toml::Value::String("none".into()))
            .unwrap();
        d.set("integrator.rtol", 1e-12).unwrap();
        d.set("integrator.atol", 1e-12).unwrap();
        // Straight rails: a helical rail would spend part of the thrust on spin (and its
        // twist, found for 14 Hz from the rocket's own exit speed, would differ between runs).
        d.set("rail.spin_at_eog_hz", 0.0).unwrap();
        if let Some(a) = area {
            d.set("rocket.thrust.nozzle_exit_area_m2", a).unwrap();
            d.set("rocket.thrust.reference_pressure_pa", 1e5).unwrap();
        }
        let p = d.validate().unwrap();
        let rocket = p.scenario.rocket.clone();
        let sim = Simulator::new(p.scenario.rigid()).unwrap().nominal();
        (sim.run(false).unwrap().summary, rocket)
    };
    let (plain, rocket) = fly(None);
    let (with, _) = fly(Some(0.01));
    assert_eq!(plain.burnout_state_at, "burnout");
    let (t0, t1) = (plain.detent_release_s, plain.burnout.t_s);
    // ∫ dt/m by Simpson's rule on 200 000 intervals (m(t) is smooth between thrust breakpoints;
    // the breakpoints' kinks cost far less than 1e-9 at this resolution).
    let n = 200_000;
    let h = (t1 - t0) / n as f64;
    let inv_m = |t: f64| 1.0 / rocket.mass_state(t).mass;
    let mut integral = inv_m(t0) + inv_m(t1);
    for k in 1..n {
        integral += if k % 2 == 1 { 4.0 } else { 2.0 } * inv_m(t0 + k as f64 * h);
    }
    integral *= h / 3.0;
    let dv = with.burnout.speed_mps - plain.burnout.speed_mps;
    let pa = 1e-12 * 287.052_87 * 288.15;
    let want = (1e5 - pa) * 0.01 * integral;
    eprintln!("pressure thrust: Δv at burnout {dv:.6} m/s, ΔF ∫dt/m = {want:.6} m/s");
    assert_relative_eq!(dv, want, max_relative = 1e-6);
}

/// A recovery parachute (`[rocket.parachute]`) opened at apogee of a vertical shot: the fall
/// from rest at height h under drag ½ρV²(C_D S) in a constant atmosphere has the closed form
/// t = (v_t/g) arcosh(e^{g h / v_t²}), impact speed v_t tanh(g t / v_t), with the terminal
/// speed v_t = √(2 m g / ρ C_D S) — the descent the Aerobee's 105.8 m² canopy makes
/// (Radulescu 2016 §3). Agreement 1e-6 relative.
#[test]
fn a_parachute_descent_from_apogee_matches_the_closed_form() {
    use launchopt::problem::ProblemDoc;
    let mut d =
        ProblemDoc::load(std::path::Path::new("problems/cochran1980_nontipoff.toml")).unwrap();
    d.set("launch.elevation_deg", 90.0).unwrap();
    d.set_toml("end.condition", toml::Value::String("impact".into()))
        .unwrap();
    d.set("end.max_time_s", 3000.0).unwrap();
    d.set("integrator.rtol", 1e-11).unwrap();
    d.set("integrator.atol", 1e-11).unwrap();
    d.set("rocket.parachute.drag_area_m2", 20.0).unwrap();
    let p = d.validate().unwrap();
    let m = p.scenario.rocket.mass_kg.burnout;
    let sim = Simulator::new(p.scenario.rigid()).unwrap().nominal();
    let s = sim.run(false).unwrap().summary;
    let apogee = s.flight.apogee.expect("an apogee");
    let open = s.parachute_open_s.expect("the parachute opened");
    assert!(
        (open - apogee.t_s).abs() < 1e-3,
        "{open} against {}",
        apogee.t_s
    );
    let (g, rho) = (9.80665, 1.225);
    let vt = (2.0 * m * g / (rho * 20.0)).sqrt();
    let h = apogee.altitude_m;
    // arcosh(eˣ) = x + ln(1 + √(1 − e^{−2x})), without forming eˣ (x ≈ 2800 here).
    let x = g * h / (vt * vt);
    let t_fall = vt / g * (x + (1.0 + (1.0 - (-2.0 * x).exp()).sqrt()).ln());
    let impact = s.impact.expect("an impact");
    eprintln!(
        "parachute from {h:.2} m: fall {:.4} s (closed form {t_fall:.4}), impact {:.4} m/s ({:.4})",
        impact.t_s - open,
        impact.speed_mps,
        vt * (g * t_fall / vt).tanh()
    );
    assert_relative_eq!(impact.t_s - open, t_fall, max_relative = 1e-6);
    assert_relative_eq!(
        impact.speed_mps,
        vt * (g * t_fall / vt).tanh(),
        max_relative = 1e-6
    );
}

/// The rotating frame's apparent accelerations against their closed forms: at rest on the
/// equator the centrifugal term lifts by Ω²R = 0.0339 m/s² (up is −z) and only with the
/// inverse-square gravity (a flat g already holds it); at 40° N a body moving north at
/// 100 m/s is pushed east by 2 Ω sin φ · 100 (the Coriolis term of a north-east-down frame).
#[test]
fn rotating_frame_accelerations_have_the_textbook_signs() {
    use launchopt::model::environment::{earth_rotation_ned, EARTH_ROTATION_RADPS};
    use launchopt::model::gravity::{EARTH_RADIUS_M, G0};
    let mut env = common::vacuum();
    env.gravity = Gravity::InverseSquare { g_surface: G0 };
    env.earth_rotation_radps = Some(earth_rotation_ned(0.0));
    let a = env
        .frame_acceleration(&Vector3::zeros(), &Vector3::zeros())
        .unwrap();
    let lift = EARTH_ROTATION_RADPS * EARTH_ROTATION_RADPS * EARTH_RADIUS_M;
    assert_abs_diff_eq!(a, Vector3::new(0.0, 0.0, -lift), epsilon = 1e-12);
    assert!((lift - 0.0339).abs() < 1e-4);
    env.gravity = Gravity::Flat { g: G0 };
    let a = env
        .frame_acceleration(&Vector3::zeros(), &Vector3::zeros())
        .unwrap();
    assert_eq!(a, Vector3::zeros());
    let lat = 40f64.to_radians();
    env.earth_rotation_radps = Some(earth_rotation_ned(lat));
    let a = env
        .frame_acceleration(&Vector3::zeros(), &Vector3::new(100.0, 0.0, 0.0))
        .unwrap();
    assert_abs_diff_eq!(
        a,
        Vector3::new(0.0, 2.0 * EARTH_ROTATION_RADPS * lat.sin() * 100.0, 0.0),
        epsilon = 1e-12
    );
}

/// On a rotating earth the attitude is relative to the turning frame E: a torque-free rocket
/// with no inertial rotation keeps its inertial attitude, so seen from E its axis turns at −Ω.
/// At the north pole Ω points up and the earth turns anticlockwise seen from above, so the
/// axis turns clockwise — from north towards east, as a Foucault pendulum's plane does: 600 s
/// there take an axis set horizontal along x (north) to azimuth +Ω τ = +0.04375 rad (a flipped
/// sign in the attitude kinematics would give −).
#[test]
fn the_attitude_turns_against_the_earth_when_the_rocket_does_not_turn() {
    use launchopt::model::environment::{earth_rotation_ned, EARTH_ROTATION_RADPS};
    // A coasting rocket (its 1 ms motor long burnt out at t = 1 s).
    let rocket = common::vacuum_rocket(10.0, 0.1, 5.0, 1.0, 1e-3, 0.0, Imperfection::default());
    let mut env = common::vacuum();
    env.earth_rotation_radps = Some(earth_rotation_ned(90f64.to_radians()));
    let ff = FreeFlight::new(&rocket, &env);
    let y0 = free_flight::pack(
        &Vector3::zeros(),
        &Vector3::zeros(),
        &Matrix3::identity(),
        &Vector3::zeros(),
    );
    let tau = 600.0;
    let out = integrate(
        &ff,
        Method::DormandPrince,
        &tight(),
        1.0,
        y0,
        1.0 + tau,
        &[],
        &mut |_, _| {},
    )
    .unwrap();
    let axis = free_flight::view(&out.y).rot * Vector3::x();
    let azimuth = axis.y.atan2(axis.x);
    assert_abs_diff_eq!(azimuth, EARTH_ROTATION_RADPS * tau, epsilon = 1e-9);
    assert_abs_diff_eq!(axis.z, 0.0, epsilon = 1e-12);
}

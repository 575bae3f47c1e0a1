//! Thrust-vector pitch control of the Aerobee 150A (Radulescu 2016 §9): the linearised pitch
//! plant at the maximum-dynamic-pressure design point and its frozen LQR, against the values
//! the seed prints (its MATLAB `damp(A)` and `[k,S,E] = lqr(A,B,Q,R)` output).
//!
//! Tolerance: 1 % of each printed value, or half a unit of its last printed digit when that is
//! larger (S₁₃ = 0.0031 is printed to 4 decimals: ±0.00005 is 1.6 %). The design point's inputs
//! are themselves printed to 2–6 significant figures (ε = 3.01 m, θ = 86.35°); the seed's own
//! augmented matrix shows b₃ = 35.1715 where ε = 3.01 m gives 35.12 (0.14 %), within it.

use launchopt::model::pitch_control::PitchPoint;

/// Radulescu 2016 §9, "Max Dynamic Pressure Design Point": q̄ 81 764 N/m² at 22 s, 8446 m,
/// 573 m/s, Mach 1.87. Gravity at 8446 m from the appendix code's inverse-square law
/// (Earth_Radius = 6378137 m, Gravity = 9.80665 m/s²).
fn max_q_point() -> PitchPoint {
    let r_e = 6_378_137.0;
    let h = 8446.0;
    PitchPoint {
        z_alpha_n_per_rad: -3195.31,
        m_alpha_nm_per_rad: 10028.87,
        m_q_nms_per_rad: -42.92,
        mass_kg: 520.38,
        speed_mps: 573.0,
        gravity_mps2: 9.80665 * (r_e / (r_e + h)) * (r_e / (r_e + h)),
        theta_rad: 86.35f64.to_radians(),
        thrust_n: 21584.51,
        gimbal_arm_m: 3.01,
        inertia_pitch_kgm2: 1849.74,
    }
}

/// |x − printed| within 1 % or half a unit of the printed value's last digit.
fn close(x: f64, printed: f64, decimals: i32, what: &str) {
    let tol = (0.01 * printed.abs()).max(0.5 * 10f64.powi(-decimals));
    assert!(
        (x - printed).abs() <= tol,
        "{what}: {x} against the seed's {printed} (tolerance {tol})"
    );
}

#[test]
fn the_max_q_plant_has_the_seeds_matrices_and_open_loop_poles() {
    let p = max_q_point();
    let (a, b) = (p.a(), p.b());
    // The seed's augmented plant Abar prints A and B to 4 decimals.
    for (i, j, v) in [
        (0, 0, -0.0107),
        (0, 1, -0.0170),
        (0, 2, 1.0),
        (1, 2, 1.0),
        (2, 0, 5.4218),
        (2, 2, -0.0232),
    ] {
        close(a[(i, j)], v, 4, &format!("A[{i}][{j}]"));
    }
    close(b[0], 0.0724, 4, "b1");
    close(b[2], 35.1715, 4, "b3");
    // damp(A): −2.35, +2.30, +0.017 rad/s (all real).
    let poles = p.open_loop_poles();
    for (pole, want) in poles.iter().zip([-2.35, 0.017, 2.30]) {
        assert!(pole.im.abs() < 1e-9, "{pole}");
        close(pole.re, want, 2, "open-loop pole");
    }
}

#[test]
fn the_frozen_lqr_reproduces_the_seeds_gain_riccati_solution_and_poles() {
    let l = max_q_point().lqr([0.01, 0.1, 0.1], 1.0).unwrap();
    for (j, want) in [0.1644, 0.3551, 0.3592].into_iter().enumerate() {
        close(l.k[(0, j)], want, 4, &format!("K[{j}]"));
    }
    let s = [
        [0.7692, -0.7654, 0.0031],
        [-0.7654, 0.8932, 0.0117],
        [0.0031, 0.0117, 0.0102],
    ];
    for (i, row) in s.iter().enumerate() {
        for (j, want) in row.iter().enumerate() {
            close(l.s[(i, j)], *want, 4, &format!("S[{i}][{j}]"));
        }
    }
    // E = −11.5458, −1.1141, −0.0208 (all real).
    for (pole, want) in l.poles.iter().zip([-11.5458, -1.1141, -0.0208]) {
        assert!(pole.im.abs() < 1e-9, "{pole}");
        close(pole.re, want, 4, "closed-loop pole");
    }
}

/// LQR robustness (Safonov & Athans 1977): with an ideal servo the state-feedback loop of an
/// LQR design keeps a phase margin of at least 60°, an infinite upward gain margin and a
/// downward one to ½ (−6 dB). At the seed's design point with τ = 10⁻⁴ s, and with the seed's
/// own servo pole (τ = 1/21.75 s), whose lag takes some margin away.
#[test]
fn the_lqr_loop_has_the_classical_margins_and_its_step_settles_at_the_dc_gain() {
    let p = max_q_point();
    let l = p.lqr([0.01, 0.1, 0.1], 1.0).unwrap();
    let k = [l.k[(0, 0)], l.k[(0, 1)], l.k[(0, 2)]];
    let (pm, wc) = p.phase_margin(&k, 1e-4).expect("a crossover");
    assert!(pm >= 60.0 - 1e-6, "phase margin {pm}° at {wc} rad/s");
    let (lower, upper) = p.gain_margins(&k, 1e-4);
    assert!(upper.is_none(), "upper gain margin {upper:?}");
    assert!(lower.is_some_and(|g| g <= 0.5 + 1e-9), "lower {lower:?}");
    let (pm_servo, _) = p.phase_margin(&k, 1.0 / 21.75).expect("a crossover");
    assert!(
        pm_servo < pm && pm_servo > 30.0,
        "{pm_servo}° with the servo"
    );
    // After 1000 s (21 time constants of the slow −0.0208 1/s pole) the step of the pitch
    // reference has settled at the loop's DC gain θ_ss = −e_θᵀ M⁻¹ b_r,
    // here computed from the closed loop's own matrices: ẋ = M x + b_r = 0.
    let resp = p.step_response(&k, 1.0 / 21.75, 0.01, 1000.0);
    let last = resp.last().unwrap().1;
    let a = p.a();
    let b = p.b();
    let mut m = nalgebra::DMatrix::zeros(4, 4);
    m.view_mut((0, 0), (3, 3)).copy_from(&a);
    m.view_mut((0, 3), (3, 1)).copy_from(&b);
    for j in 0..3 {
        m[(3, j)] = -k[j] * 21.75;
    }
    m[(3, 3)] = -21.75;
    let mut br = nalgebra::DMatrix::zeros(4, 1);
    br[(3, 0)] = k[1] * 21.75;
    let xss = -(m.lu().solve(&br).unwrap());
    assert!(
        (last - xss[(1, 0)]).abs() < 1e-6 * xss[(1, 0)].abs().max(1e-3),
        "step ends at {last}, DC gain {}",
        xss[(1, 0)]
    );
}

mod in_the_loop {
    //! The thrust-vector controller in the loop (`[rocket.tvc]`, `sim::tvc`).
    use launchopt::problem::ProblemDoc;
    use launchopt::sim::{Simulator, Summary};

    fn sim(path: &str, edits: &[(&str, f64)]) -> Simulator {
        let mut d = ProblemDoc::load(std::path::Path::new(path)).unwrap();
        for (k, v) in edits {
            d.set(k, *v).unwrap();
        }
        Simulator::new(d.validate().unwrap().scenario).unwrap()
    }

    fn fly(path: &str, edits: &[(&str, f64)]) -> Summary {
        sim(path, edits).run(false).unwrap().summary
    }

    fn impact(s: &Summary) -> (f64, f64) {
        (s.end.x_m, s.end.y_m)
    }

    /// Without imperfections the regulator has next to nothing to do: it trims the nominal
    /// flight's small angle of attack (under 0.02° in the window), which moves the 59.3 km
    /// impact by 7.0 m and the apogee by 0.2 m. Bound: 20 m and 1 m.
    #[test]
    fn the_nominal_flight_needs_no_control() {
        let plain = fly("problems/aerobee150a_88deg.toml", &[]);
        let tvc = fly("problems/aerobee150a_tvc.toml", &[]);
        let (a, b) = (impact(&plain), impact(&tvc));
        assert!((a.0 - b.0).hypot(a.1 - b.1) < 20.0, "{a:?} against {b:?}");
        let (ha, hb) = (
            plain.flight.apogee.unwrap().altitude_m,
            tvc.flight.apogee.unwrap().altitude_m,
        );
        assert!((ha - hb).abs() < 1.0, "apogee {ha} against {hb}");
    }

    /// A 1 mrad thrust misalignment in both planes throws the uncontrolled rocket 230 km off
    /// its nominal impact point; the regulator (on from 5 s) holds it within 17 km. Bound: the
    /// controlled miss at least 10× smaller. Both the 6-DOF and the 3-DOF flights steer
    /// (the planar one in pitch only).
    #[test]
    fn the_regulator_holds_a_misaligned_rocket_near_its_nominal_path() {
        let nominal = impact(&fly("problems/aerobee150a_88deg.toml", &[]));
        let bent = [
            ("imperfections.thrust_misalignment_y_rad", 0.001),
            ("imperfections.thrust_misalignment_z_rad", 0.001),
        ];
        let miss = |p: (f64, f64)| (p.0 - nominal.0).hypot(p.1 - nominal.1);
        let free = miss(impact(&fly("problems/aerobee150a_88deg.toml", &bent)));
        let held = miss(impact(&fly("problems/aerobee150a_tvc.toml", &bent)));
        assert!(
            free > 10.0 * held,
            "miss {free} m free, {held} m controlled"
        );
        let mut d =
            ProblemDoc::load(std::path::Path::new("problems/aerobee150a_tvc.toml")).unwrap();
        d.set_value("model", toml::Value::String("3dof".into()))
            .unwrap();
        d.set("imperfections.thrust_misalignment_y_rad", 0.001)
            .unwrap();
        let planar = Simulator::new(d.validate().unwrap().scenario)
            .unwrap()
            .run(false)
            .unwrap()
            .summary;
        let free_planar = miss(impact(&fly("problems/aerobee150a_88deg.toml", &bent[..1])));
        assert!(free_planar > 10.0 * miss(impact(&planar)));
    }

    /// Every design point of the scheduled law (one a second from 5 s to 50 s) closes a stable
    /// loop with its servo (the LQR alone is stable by construction) and keeps a phase margin
    /// above 30° with the servo's lag; the frozen law has one design point, at the nominal
    /// flight's largest dynamic pressure in the window.
    #[test]
    fn every_scheduled_design_is_stable_and_the_frozen_one_is_at_max_q() {
        let s = sim("problems/aerobee150a_tvc.toml", &[]);
        let law = s.tvc_law().expect("a law");
        assert_eq!(law.design.len(), 46);
        let tau = law.tvc.servo_time_constant_s;
        for d in &law.design {
            let poles = d.plant.servo_loop_poles(&d.gain, tau);
            assert!(
                poles.iter().all(|p| p.re < 0.0),
                "t = {}: poles with the servo {poles:?}",
                d.t_s
            );
            let (pm, _) = d.plant.phase_margin(&d.gain, tau).expect("a crossover");
            assert!(pm > 30.0, "t = {}: phase margin {pm}°", d.t_s);
        }
        let mut doc =
            ProblemDoc::load(std::path::Path::new("problems/aerobee150a_tvc.toml")).unwrap();
        doc.set_value("rocket.tvc.schedule", toml::Value::String("frozen".into()))
            .unwrap();
        let frozen = Simulator::new(doc.validate().unwrap().scenario).unwrap();
        let f = frozen.tvc_law().unwrap();
        assert_eq!(f.design.len(), 1);
        // The nominal flight's largest q̄ (77.7 kPa at 24.5 s) is inside the window; the
        // design time is the nearest reference sample (at most 0.05 s apart).
        let t = f.design[0].t_s;
        let max_q_t = fly("problems/aerobee150a_88deg.toml", &[])
            .flight
            .max_dynamic_pressure_t_s;
        assert!(
            (t - max_q_t).abs() < 0.06,
            "frozen design at {t} s, max q at {max_q_t} s"
        );
    }

    /// An end time inside the burn still flies the controller to it; a schedule whose last
    /// step lands on the window's end by rounding has one design there; a feedback window on
    /// the tower is refused, naming the key.
    #[test]
    fn the_controller_flies_to_an_early_end_and_odd_schedules() {
        let bent = [
            ("imperfections.thrust_misalignment_y_rad", 0.003),
            ("end.time_s", 40.0),
        ];
        let load = |p: &str| ProblemDoc::load(std::path::Path::new(p)).unwrap();
        let mut free = load("problems/aerobee150a_88deg.toml");
        let mut held = load("problems/aerobee150a_tvc.toml");
        for d in [&mut free, &mut held] {
            d.set_value("end.condition", toml::Value::String("time".into()))
                .unwrap();
            for (k, v) in bent {
                d.set(k, v).unwrap();
            }
        }
        let run = |d: &ProblemDoc| {
            Simulator::new(d.validate().unwrap().scenario)
                .unwrap()
                .run(false)
                .unwrap()
                .summary
        };
        let (f, h) = (run(&free), run(&held));
        assert_eq!(h.end.t_s, 40.0);
        assert!(
            (f.end.x_m - h.end.x_m).abs() > 100.0,
            "{} against {}",
            f.end.x_m,
            h.end.x_m
        );
        let s = sim(
            "problems/aerobee150a_tvc.toml",
            &[
                ("rocket.tvc.off_s", 33.2),
                ("rocket.tvc.schedule_step_s", 0.3),
            ],
        );
        let times: Vec<f64> = s.tvc_law().unwrap().design.iter().map(|d| d.t_s).collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]) && *times.last().unwrap() == 33.2);
        let mut d = load("problems/aerobee150a_tvc.toml");
        d.set("rocket.tvc.on_s", 0.0).unwrap();
        d.set("rocket.tvc.off_s", 1.0).unwrap();
        let err = Simulator::new(d.validate().unwrap().scenario)
            .expect_err("a window on the tower")
            .to_string();
        assert!(err.starts_with("rocket.tvc.off_s"), "{err}");
    }

    /// Bad controller input exits 2 naming the field.
    #[test]
    fn bad_controller_input_names_the_field() {
        for (key, v, field) in [
            ("rocket.tvc.max_angle_deg", 0.0, "rocket.tvc.max_angle_deg"),
            ("rocket.tvc.max_angle_deg", -1.0, "rocket.tvc.max_angle_deg"),
            (
                "rocket.tvc.max_rate_deg_s",
                0.0,
                "rocket.tvc.max_rate_deg_s",
            ),
            ("rocket.tvc.off_s", 4.0, "rocket.tvc.off_s"),
            (
                "rocket.tvc.gimbal_from_nose_m",
                3.0,
                "rocket.tvc.gimbal_from_nose_m",
            ),
            (
                "rocket.tvc.servo_time_constant_s",
                0.0,
                "rocket.tvc.servo_time_constant_s",
            ),
            ("rocket.tvc.r_weight", 0.0, "rocket.tvc.r_weight"),
        ] {
            let mut d =
                ProblemDoc::load(std::path::Path::new("problems/aerobee150a_tvc.toml")).unwrap();
            d.set(key, v).unwrap();
            let err = d.validate().expect_err(key).to_string();
            assert!(err.contains(field), "{key} = {v}: {err}");
        }
    }
}

/// The nose accelerometer's inversion for α has the right sign and size: on the nominal 88°
/// flight at 18 s (a design time, where the sensor sees α well), a 1 mrad angle of attack
/// added to the state moves the pitch command by −K_α α̂ with α̂ = α c_α²/(c_α² + f²) of the
/// regularised inverse (within 5 %: the perturbed flight's drag and Mach move a little), and
/// leaves the yaw command alone. A flipped sign of the estimate fails here.
#[test]
fn the_accelerometer_reads_the_angle_of_attack_with_its_sign() {
    use launchopt::numerics::frames::{rot_x, rot_y, rot_z};
    use launchopt::problem::ProblemDoc;
    use launchopt::sim::free_flight::{pack, FreeFlight};
    use launchopt::sim::Simulator;
    use nalgebra::Vector3;
    let d = ProblemDoc::load(std::path::Path::new("problems/aerobee150a_tvc.toml")).unwrap();
    let scenario = d.validate().unwrap().scenario;
    let sim = Simulator::new(scenario.clone()).unwrap();
    let law = sim.tvc_law().unwrap();
    let t = 18.0;
    let design = law
        .design
        .iter()
        .find(|p| p.t_s == t)
        .expect("a design at 18 s");
    let tr = sim.nominal().run(true).unwrap();
    let s = tr
        .samples
        .iter()
        .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()))
        .unwrap();
    let rot = (rot_z(s.psi_rad) * rot_y(s.theta_rad) * rot_x(s.phi_rad)).into_inner();
    let r = Vector3::new(s.x_m, s.y_m, s.z_m);
    let v = Vector3::new(s.vx_mps, s.vy_mps, s.vz_mps);
    let w = Vector3::new(s.p_radps, s.q_radps, s.r_radps);
    let ff = FreeFlight::new(&scenario.rocket, &scenario.env);
    let x_g = law.tvc.gimbal_from_nose_m;
    let command = |v: &Vector3<f64>| {
        let y = pack(&r, v, &rot, &w);
        let (_, sensed) = ff.gimballed(s.t_s, &y, (0.0, 0.0, x_g));
        law.command(
            s.t_s,
            &y,
            &sensed.specific_force,
            &sensed.angular_accel,
            sensed.cg_from_nose_m,
            (0.0, 0.0),
        )
    };
    let base = command(&v);
    // α = atan(w/u): 1 mrad more of body-z air speed.
    let u = (rot.transpose() * v).x;
    let tilted = command(&(v + rot.column(2) * (u * 1e-3)));
    let [c, _, _, f] = design.sensor;
    let want = -design.gain[0] * 1e-3 * c * c / (c * c + f * f);
    let got = tilted.0 - base.0;
    assert!(
        (got - want).abs() < 0.05 * want.abs(),
        "pitch command moved {got} rad, expected {want}"
    );
    assert!(
        (tilted.1 - base.1).abs() < 0.01 * want.abs(),
        "yaw moved {}",
        tilted.1 - base.1
    );
}

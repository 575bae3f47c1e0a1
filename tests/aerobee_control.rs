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

//! Thrust-vector pitch control: the linearised pitch plant of a rocket at one flight time and
//! its frozen linear-quadratic regulator (Radulescu 2016 §4–5 and §9; the appendix code's
//! "%pitch dynamics" block builds the same A and B).
//!
//! State x = (α, θ, q): angle of attack, pitch angle (from the local horizontal) and pitch rate;
//! input u = δ, the nozzle gimbal angle. With the stability derivatives Z_α (normal force per
//! radian of α, negative for a restoring lift), M_α, M_q, the mass m, airspeed U, gravity g,
//! thrust T, the gimbal arm ε (CG to gimbal) and the pitch inertia J:
//!
//! ```text
//! α̇ = (Z_α / m U) α − (g sin θ / U) θ + q + (T / m U) δ
//! θ̇ = q
//! q̇ = (M_α / J) α + (M_q / J) q + (T ε / J) δ
//! ```
//!
//! (Radulescu 2016 §4, the short-period equations with the gravity term of a climbing rocket;
//! appendix code a11 … a33, b1 … b3). The regulator u = −K x minimises
//! ∫ (xᵀ Q x + R u²) dt at the design point and is then frozen (§9, "Frozen LQR method").

use nalgebra::{Complex, DMatrix};

use crate::numerics::riccati::{eigenvalues, lqr, Lqr};
use crate::numerics::NumericsError;

/// The pitch plant's coefficients at one flight time (SI units, angles in radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchPoint {
    /// Z_α, N/rad (negative: the normal force opposes α).
    pub z_alpha_n_per_rad: f64,
    /// M_α, N·m/rad (positive: statically unstable, as the Aerobee at max q).
    pub m_alpha_nm_per_rad: f64,
    /// M_q, N·m·s/rad (negative: damping).
    pub m_q_nms_per_rad: f64,
    pub mass_kg: f64,
    pub speed_mps: f64,
    /// Local gravity, m/s².
    pub gravity_mps2: f64,
    /// Pitch angle from the local horizontal.
    pub theta_rad: f64,
    pub thrust_n: f64,
    /// ε: the distance from the centre of mass aft to the gimbal, m.
    pub gimbal_arm_m: f64,
    /// J_yy about the centre of mass, kg·m².
    pub inertia_pitch_kgm2: f64,
}

impl PitchPoint {
    /// The state matrix A (Radulescu 2016 §4; appendix code a11 … a33).
    pub fn a(&self) -> DMatrix<f64> {
        let (m, u, j) = (self.mass_kg, self.speed_mps, self.inertia_pitch_kgm2);
        DMatrix::from_row_slice(
            3,
            3,
            &[
                self.z_alpha_n_per_rad / (m * u),
                -self.gravity_mps2 * self.theta_rad.sin() / u,
                1.0,
                0.0,
                0.0,
                1.0,
                self.m_alpha_nm_per_rad / j,
                0.0,
                self.m_q_nms_per_rad / j,
            ],
        )
    }

    /// The input matrix B for the gimbal angle (Radulescu 2016 §4; appendix code b1 … b3).
    pub fn b(&self) -> DMatrix<f64> {
        let (m, u, j) = (self.mass_kg, self.speed_mps, self.inertia_pitch_kgm2);
        DMatrix::from_column_slice(
            3,
            1,
            &[
                self.thrust_n / (m * u),
                0.0,
                self.thrust_n * self.gimbal_arm_m / j,
            ],
        )
    }

    /// The open-loop poles (eigenvalues of A), sorted by real part.
    pub fn open_loop_poles(&self) -> Vec<Complex<f64>> {
        eigenvalues(&self.a())
    }

    /// The frozen LQR of this point for state weights `q_diag` (on α, θ, q) and input weight
    /// `r` (Radulescu 2016 §9: Q = diag(0.01, 0.1, 0.1), R = 1).
    pub fn lqr(&self, q_diag: [f64; 3], r: f64) -> Result<Lqr, NumericsError> {
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&q_diag));
        lqr(&self.a(), &self.b(), &q, &DMatrix::from_element(1, 1, r))
    }

    /// The regulated loop with the gimbal servo: state (α, θ, q, δ), the servo
    /// δ̇ = (δ_c − δ)/τ and the command δ_c = −k K (α, θ, q) + k K_θ r for a pitch reference r
    /// (the seed's augmented plant `Abar`, `Bbar`, with its servo pole 1/τ). `k` scales the
    /// gain (1 is the design).
    fn servo_loop(
        &self,
        gain: &[f64; 3],
        servo_tau_s: f64,
        k: f64,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let (a, b) = (self.a(), self.b());
        let mut m = DMatrix::zeros(4, 4);
        m.view_mut((0, 0), (3, 3)).copy_from(&a);
        m.view_mut((0, 3), (3, 1)).copy_from(&b);
        for j in 0..3 {
            m[(3, j)] = -k * gain[j] / servo_tau_s;
        }
        m[(3, 3)] = -1.0 / servo_tau_s;
        let mut input = DMatrix::zeros(4, 1);
        input[(3, 0)] = k * gain[1] / servo_tau_s;
        (m, input)
    }

    /// The closed-loop poles of the regulated loop with the servo (state α, θ, q, δ).
    pub fn servo_loop_poles(&self, gain: &[f64; 3], servo_tau_s: f64) -> Vec<Complex<f64>> {
        eigenvalues(&self.servo_loop(gain, servo_tau_s, 1.0).0)
    }

    /// The gain margins of the regulated loop with the servo: the factors k below and above
    /// 1 by which the gain may be scaled before a closed-loop pole crosses into the right
    /// half-plane (`None`: stable to 10⁻⁶ or to 10⁶), found by bisection on the eigenvalues; an
    /// open-loop unstable plant (the seed's, +2.30 1/s) has a lower margin as well as an upper.
    pub fn gain_margins(&self, gain: &[f64; 3], servo_tau_s: f64) -> (Option<f64>, Option<f64>) {
        let stable = |k: f64| {
            eigenvalues(&self.servo_loop(gain, servo_tau_s, k).0)
                .iter()
                .all(|p| p.re < 0.0)
        };
        if !stable(1.0) {
            return (None, None);
        }
        let edge = |mut inside: f64, mut outside: f64| {
            for _ in 0..60 {
                let mid = (inside * outside).sqrt();
                if stable(mid) {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            inside
        };
        let lower = (!stable(1e-6)).then(|| edge(1.0, 1e-6));
        let upper = (!stable(1e6)).then(|| edge(1.0, 1e6));
        (lower, upper)
    }

    /// The phase margin of the loop broken at the gimbal command, L(jω) = K (jωI − A)⁻¹ B /
    /// (1 + jωτ): 180° + ∠L at the lowest frequency where |L| = 1 (`None`: no crossover in
    /// 10⁻³ … 10³ rad/s); and that frequency.
    pub fn phase_margin(&self, gain: &[f64; 3], servo_tau_s: f64) -> Option<(f64, f64)> {
        let (a, b) = (self.a(), self.b());
        let l = |w: f64| -> Option<Complex<f64>> {
            let mut m: DMatrix<Complex<f64>> = a.map(|v| Complex::new(-v, 0.0));
            for i in 0..3 {
                m[(i, i)] += Complex::new(0.0, w);
            }
            let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0)))?;
            let kx = (0..3)
                .map(|i| x[(i, 0)] * gain[i])
                .fold(Complex::new(0.0, 0.0), |acc, v| acc + v);
            Some(kx / Complex::new(1.0, w * servo_tau_s))
        };
        let n = 6000;
        let mut prev: Option<(f64, Complex<f64>)> = None;
        for i in 0..=n {
            let w = 10f64.powf(-3.0 + 6.0 * i as f64 / n as f64);
            let v = l(w)?;
            if let Some((w0, v0)) = prev {
                if (v0.norm() - 1.0) * (v.norm() - 1.0) <= 0.0 {
                    let f = (1.0 - v0.norm()) / (v.norm() - v0.norm());
                    let wc = w0 + f * (w - w0);
                    let at = l(wc)?;
                    return Some((180.0 + at.arg().to_degrees(), wc));
                }
            }
            prev = Some((w, v));
        }
        None
    }

    /// The response of the regulated loop with the servo to a unit step of the pitch
    /// reference, from rest: θ(t) at `dt_s` steps to `t_end_s` (classical fourth-order
    /// Runge–Kutta on the linear system, exact to O(dt⁴)).
    pub fn step_response(
        &self,
        gain: &[f64; 3],
        servo_tau_s: f64,
        dt_s: f64,
        t_end_s: f64,
    ) -> Vec<(f64, f64)> {
        let (m, input) = self.servo_loop(gain, servo_tau_s, 1.0);
        let f = |x: &DMatrix<f64>| &m * x + &input;
        let mut x = DMatrix::zeros(4, 1);
        let mut out = vec![(0.0, 0.0)];
        let steps = (t_end_s / dt_s).round() as usize;
        for i in 1..=steps {
            let k1 = f(&x);
            let k2 = f(&(&x + &k1 * (0.5 * dt_s)));
            let k3 = f(&(&x + &k2 * (0.5 * dt_s)));
            let k4 = f(&(&x + &k3 * dt_s));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt_s / 6.0);
            out.push((i as f64 * dt_s, x[(1, 0)]));
        }
        out
    }
}

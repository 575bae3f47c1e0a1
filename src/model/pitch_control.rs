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
}

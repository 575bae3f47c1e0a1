//! Gravity, wind and atmosphere seen by the rocket, earth frame E of DESIGN.md §3
//! (origin at the launcher pivot O, x downrange, y right, z down).

use nalgebra::Vector3;

use super::atmosphere::{Air, Atmosphere};

/// Standard gravity, m/s².
pub const G0: f64 = 9.806_65;
/// Mean earth radius for the inverse-square model, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gravity {
    /// Uniform g along +z (Cochran 1980 App. C: "A 'flat' earth gravitational model").
    Flat { g: f64 },
    /// Inverse-square attraction towards the earth centre below the launch site.
    InverseSquare { g_surface: f64 },
    /// No gravity (closed-form checks).
    None,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub atmosphere: Atmosphere,
    /// Steady wind: velocity of the air in E, m/s.
    pub wind_mps: Vector3<f64>,
    pub gravity: Gravity,
    /// Height of the pivot O above the ground, m (ground plane is z = pivot height).
    pub pivot_height_m: f64,
}

impl Environment {
    /// Gravitational acceleration at earth-frame position `r`.
    #[inline]
    pub fn gravity_at(&self, r: &Vector3<f64>) -> Vector3<f64> {
        match self.gravity {
            Gravity::Flat { g } => Vector3::new(0.0, 0.0, g),
            Gravity::None => Vector3::zeros(),
            Gravity::InverseSquare { g_surface } => {
                let centre = Vector3::new(0.0, 0.0, self.pivot_height_m + EARTH_RADIUS_M);
                let d = r - centre;
                let n = d.norm();
                -g_surface * EARTH_RADIUS_M * EARTH_RADIUS_M / (n * n * n) * d
            }
        }
    }

    /// Altitude above the ground of earth-frame position `r`.
    #[inline]
    pub fn altitude(&self, r: &Vector3<f64>) -> f64 {
        self.pivot_height_m - r.z
    }

    #[inline]
    pub fn air_at(&self, r: &Vector3<f64>) -> Air {
        self.atmosphere.at(self.altitude(r))
    }
}

//! Gravity models, earth frame E (docs/design.md §3: origin at the launcher pivot O, x
//! downrange, y right, z down).

use nalgebra::Vector3;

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
    /// Flat earth with the magnitude falling with height: g (R/(R + h))² along +z, h the
    /// height above the ground plane (the inverse-square law's magnitude without its turn
    /// towards the centre).
    Vertical { g_surface: f64 },
    /// No gravity (closed-form checks).
    None,
}

impl Gravity {
    /// Gravitational acceleration at earth-frame position `r`, for a ground plane
    /// `pivot_height_m` below the pivot.
    #[inline]
    pub fn at(&self, r: &Vector3<f64>, pivot_height_m: f64) -> Vector3<f64> {
        match *self {
            Gravity::Flat { g } => Vector3::new(0.0, 0.0, g),
            Gravity::None => Vector3::zeros(),
            Gravity::Vertical { g_surface } => {
                let k = EARTH_RADIUS_M / (EARTH_RADIUS_M + (pivot_height_m - r.z).max(-1e5));
                Vector3::new(0.0, 0.0, g_surface * k * k)
            }
            Gravity::InverseSquare { g_surface } => {
                let centre = Vector3::new(0.0, 0.0, pivot_height_m + EARTH_RADIUS_M);
                let d = r - centre;
                let n = d.norm();
                -g_surface * EARTH_RADIUS_M * EARTH_RADIUS_M / (n * n * n) * d
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// g (R/(R + h))² along +z: a quarter of g at h = R, g at the ground, and no turn.
    #[test]
    fn vertical_gravity_falls_with_height_only() {
        let g = Gravity::Vertical { g_surface: G0 };
        assert_eq!(
            g.at(&Vector3::new(5e5, 0.0, 0.0), 0.0),
            Vector3::new(0.0, 0.0, G0)
        );
        let up = g.at(&Vector3::new(1e6, 2e5, -EARTH_RADIUS_M), 0.0);
        assert!((up.z - G0 / 4.0).abs() < 1e-12 && up.x == 0.0 && up.y == 0.0);
    }
}

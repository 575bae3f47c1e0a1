//! Gravity, wind and atmosphere seen by the rocket, earth frame E of docs/design.md §3
//! (origin at the launcher pivot O, x downrange, y right, z down).

use nalgebra::Vector3;

use super::atmosphere::{Air, Atmosphere};
use super::gravity::{Gravity, EARTH_RADIUS_M};

/// The shape of the ground the flight ends on and altitudes are measured from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ground {
    /// The plane z = pivot height (flat earth; Cochran 1980 App. C).
    #[default]
    Plane,
    /// The sphere of radius [`EARTH_RADIUS_M`] whose top is the plane's foot of the pivot, its
    /// centre that of the inverse-square gravity (a spherical, non-rotating earth, as NASA flew
    /// the Aerobee 150A trajectories of Radulescu 2016 §3).
    Sphere,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub atmosphere: Atmosphere,
    /// Steady wind: velocity of the air in E, m/s.
    pub wind_mps: Vector3<f64>,
    pub gravity: Gravity,
    /// Height of the pivot O above the ground, m (ground plane is z = pivot height).
    pub pivot_height_m: f64,
    pub ground: Ground,
    /// The earth's angular velocity in E when the earth turns (`None`: an inertial frame).
    /// With earth rotation E is the launch site's north-east-down frame (x north, y east,
    /// z down), Ω_E = Ω (cos φ, 0, −sin φ) at latitude φ, and the launch azimuth is measured
    /// from north (Duncan's launcher frame, which "rotates with the earth").
    pub earth_rotation_radps: Option<Vector3<f64>>,
}

/// The earth's sidereal rotation rate, rad/s (IERS: 7.292115e-5).
pub const EARTH_ROTATION_RADPS: f64 = 7.292_115e-5;

/// The earth's angular velocity in the north-east-down frame at latitude `latitude_rad`.
pub fn earth_rotation_ned(latitude_rad: f64) -> Vector3<f64> {
    let (s, c) = latitude_rad.sin_cos();
    Vector3::new(EARTH_ROTATION_RADPS * c, 0.0, -EARTH_ROTATION_RADPS * s)
}

impl Environment {
    /// Gravitational acceleration at earth-frame position `r`.
    #[inline]
    pub fn gravity_at(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.gravity.at(r, self.pivot_height_m)
    }

    /// Altitude above the ground of earth-frame position `r`: above the plane, or above the
    /// sphere (|r − c| − R_E, c the earth centre below the launch site).
    #[inline]
    pub fn altitude(&self, r: &Vector3<f64>) -> f64 {
        match self.ground {
            Ground::Plane => self.pivot_height_m - r.z,
            Ground::Sphere => (r - self.earth_centre()).norm() - EARTH_RADIUS_M,
        }
    }

    /// The earth centre in E: R_E below the ground under the pivot.
    #[inline]
    pub fn earth_centre(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.pivot_height_m + EARTH_RADIUS_M)
    }

    /// On a spherical ground: the great-circle distance from the launch point's foot to the
    /// foot of `r` (R_E times the angle between them at the centre); `None` on a plane.
    pub fn ground_range(&self, r: &Vector3<f64>) -> Option<f64> {
        match self.ground {
            Ground::Plane => None,
            Ground::Sphere => {
                let c = self.earth_centre();
                let (a, b) = (-c, r - c);
                // atan2(|a × b|, a · b): accurate at small and large angles alike.
                Some(EARTH_RADIUS_M * a.cross(&b).norm().atan2(a.dot(&b)))
            }
        }
    }

    /// The apparent acceleration of the rotating frame E at `r` moving with velocity `v`:
    /// Coriolis −2 Ω × v, and the centrifugal −Ω × (Ω × (r − c)) about the earth centre c when
    /// gravity is the inverse-square attraction (a flat gravity g is the local apparent
    /// gravity, which already holds it). The relative-motion equation of a frame turning at a
    /// constant rate (e.g. Goldstein, *Classical Mechanics*, 3rd ed., §4.10).
    pub fn frame_acceleration(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Option<Vector3<f64>> {
        let w = self.earth_rotation_radps?;
        let coriolis = -2.0 * w.cross(v);
        Some(match self.gravity {
            Gravity::InverseSquare { .. } => {
                coriolis - w.cross(&w.cross(&(r - self.earth_centre())))
            }
            _ => coriolis,
        })
    }

    /// The rate of change of [`Environment::altitude`] at `r` moving with velocity `v`.
    #[inline]
    pub fn climb_rate(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        match self.ground {
            Ground::Plane => -v.z,
            Ground::Sphere => v.dot(&(r - self.earth_centre()).normalize()),
        }
    }

    /// The angle of velocity `v` below the local horizontal at `r` (positive descending).
    pub fn descent_angle(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let up = match self.ground {
            Ground::Plane => -Vector3::z(),
            Ground::Sphere => (r - self.earth_centre()).normalize(),
        };
        (-v.dot(&up) / v.norm()).clamp(-1.0, 1.0).asin()
    }

    #[inline]
    pub fn air_at(&self, r: &Vector3<f64>) -> Air {
        self.atmosphere.at(self.altitude(r))
    }

    /// The air at `r` and the ambient conditions a thrust may depend on there (the altitude
    /// above sea level: the site's plus the height above it).
    #[inline]
    pub fn air_and_ambient_at(&self, r: &Vector3<f64>) -> (Air, crate::model::stage::Ambient) {
        let h = self.altitude(r);
        let air = self.atmosphere.at(h);
        let ambient = crate::model::stage::Ambient {
            pressure_pa: air.pressure_pa(),
            altitude_m: h + self.atmosphere.site_altitude_m(),
        };
        (air, ambient)
    }
}

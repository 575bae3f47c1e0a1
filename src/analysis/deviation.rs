//! Trajectory deviations: perturbed minus nominal at the end condition (Cochran 1980 App. A,
//! eqs. ), for the compliant launcher and for the rigid-launcher baseline.

use serde::Serialize;

use super::measure::Measure;
use crate::sim::{PointSummary, SimError, Simulator};

/// Perturbed − nominal at the end condition.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Deviation {
    /// ΔX_E, ΔY_E, ΔZ_E of the centre of mass (eqs. A-13a–c), m.
    pub d_x_m: f64,
    pub d_y_m: f64,
    pub d_z_m: f64,
    /// Δψ_w and Δγ of the flight-path angles (eqs. ), rad.
    pub d_psi_w_rad: f64,
    pub d_gamma_rad: f64,
    /// The horizontal miss resolved along the launch azimuth (range) and across it
    /// (deflection, positive to the right), m; and the nominal point's distance along the
    /// azimuth, m (the angular forms divide by it). Not serialised: the earth-frame components
    /// above carry the same information.
    #[serde(skip)]
    pub d_range_m: f64,
    #[serde(skip)]
    pub d_deflection_m: f64,
    #[serde(skip)]
    pub nominal_range_m: f64,
}

/// Wrap an angle difference into (−π, π].
fn wrap_pi(a: f64) -> f64 {
    let w =
        (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        w
    }
}

impl Deviation {
    /// Perturbed − nominal; range and deflection along and across `azimuth_rad` (from x_E
    /// towards y_E, docs/design.md §3.1).
    pub fn between(
        perturbed: &PointSummary,
        nominal: &PointSummary,
        azimuth_rad: f64,
    ) -> Deviation {
        let (dx, dy) = (perturbed.x_m - nominal.x_m, perturbed.y_m - nominal.y_m);
        let (s, c) = azimuth_rad.sin_cos();
        Deviation {
            d_x_m: dx,
            d_y_m: dy,
            d_z_m: perturbed.z_m - nominal.z_m,
            d_psi_w_rad: wrap_pi(perturbed.psi_w_rad - nominal.psi_w_rad),
            d_gamma_rad: perturbed.gamma_rad - nominal.gamma_rad,
            d_range_m: c * dx + s * dy,
            d_deflection_m: -s * dx + c * dy,
            nominal_range_m: c * nominal.x_m + s * nominal.y_m,
        }
    }

    /// Combined angular deviation √(Δγ² + Δψ_w²), rad.
    pub fn angular_rad(&self) -> f64 {
        self.d_gamma_rad.hypot(self.d_psi_w_rad)
    }

    /// Lateral miss √(ΔY² + ΔZ²) in the plane across the range, m.
    pub fn lateral_m(&self) -> f64 {
        self.d_y_m.hypot(self.d_z_m)
    }
}

/// Deviations of one design with its compliant launcher and with the launcher locked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DesignDeviation {
    pub compliant: Deviation,
    pub rigid: Deviation,
}

impl DesignDeviation {
    /// Measure with the compliant launcher over the same measure with the rigid one.
    pub fn ratio(&self, m: Measure) -> f64 {
        m.value(&self.compliant) / m.value(&self.rigid)
    }
}

/// Deviation of `sim`'s (imperfect) rocket from its nominal twin on the same launcher.
pub fn deviation(sim: &Simulator) -> Result<Deviation, SimError> {
    let perturbed = sim.run(false)?.summary.end;
    let nominal = sim.nominal().run(false)?.summary.end;
    Ok(Deviation::between(
        &perturbed,
        &nominal,
        sim.scenario().launch.azimuth_rad,
    ))
}

/// Compliant and rigid-launcher deviations of one design (four flights).
pub fn design_deviation(sim: &Simulator) -> Result<DesignDeviation, SimError> {
    Ok(DesignDeviation {
        compliant: deviation(sim)?,
        rigid: deviation(&sim.rigid())?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::analysis::measure::Measure;

    #[test]
    fn wraps_and_norms() {
        assert!((wrap_pi(2.0 * std::f64::consts::PI + 0.1) - 0.1).abs() < 1e-12);
        assert!((wrap_pi(-0.1) + 0.1).abs() < 1e-15);
        let d = Deviation {
            d_x_m: 1.0,
            d_y_m: 3.0,
            d_z_m: 4.0,
            d_psi_w_rad: 0.3,
            d_gamma_rad: -0.4,
            ..Deviation::default()
        };
        assert!((d.lateral_m() - 5.0).abs() < 1e-15);
        assert!((d.angular_rad() - 0.5).abs() < 1e-15);
        assert_eq!(Measure::PsiW.value(&d), 0.3);
        assert_eq!(Measure::Gamma.value(&d), 0.4);
        for m in Measure::ALL {
            assert_eq!(Measure::parse(m.name()), Some(m));
        }
    }
}

//! Tabulated aerodynamic coefficients vs Mach number (Cochran 1980 Table 3; Duncan eqs. 30–32).

use super::table::Table1;

#[derive(Clone, Debug, PartialEq)]
pub struct Aero {
    pub reference_area_m2: f64,
    pub reference_length_m: f64,
    /// Axial-force coefficient C_A (positive = drag along −x).
    pub axial: Table1,
    /// Normal-force slope C_Nα, per rad.
    pub normal_slope: Table1,
    /// Pitch/yaw damping C_mq = C_nr (per unit q d / 2V; negative is damping).
    pub pitch_damping: Table1,
    /// Centre of pressure, m aft of the nose.
    pub cp_from_nose: Table1,
    /// Roll damping C_lp (per unit p d / 2V).
    pub roll_damping: Table1,
}

/// Coefficients at one Mach number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    pub axial: f64,
    pub normal_slope: f64,
    pub pitch_damping: f64,
    pub cp_from_nose: f64,
    pub roll_damping: f64,
}

impl Aero {
    #[inline]
    pub fn coefficients(&self, mach: f64) -> Coefficients {
        Coefficients {
            axial: self.axial.eval(mach),
            normal_slope: self.normal_slope.eval(mach),
            pitch_damping: self.pitch_damping.eval(mach),
            cp_from_nose: self.cp_from_nose.eval(mach),
            roll_damping: self.roll_damping.eval(mach),
        }
    }

    /// An aerodynamically inert rocket (for closed-form checks in vacuum).
    pub fn none() -> Aero {
        let zero = Table1::new("aero", vec![0.0], vec![0.0]).expect("constant table is valid");
        Aero {
            reference_area_m2: 0.0,
            reference_length_m: 0.0,
            axial: zero.clone(),
            normal_slope: zero.clone(),
            pitch_damping: zero.clone(),
            cp_from_nose: zero.clone(),
            roll_damping: zero,
        }
    }
}

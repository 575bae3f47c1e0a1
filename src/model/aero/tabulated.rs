//! The tabulated stability-derivative model: Mach-tabulated coefficients (Cochran 1980 Table 3)
//! in the force and moment equations of Duncan eqs. 30–32 (Cochran 1980 eqs. ).

use nalgebra::Vector3;

use super::{AeroModel, MassGeometry};
use crate::model::atmosphere::Air;
use crate::model::wrench::Wrench;
use crate::model::ModelError;
use crate::numerics::table::Table1;

#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    pub reference_area_m2: f64,
    pub reference_length_m: f64,
    // Tables are private so the shared-grid invariant of `new` holds.
    /// Axial-force coefficient C_A (positive = drag along −x).
    axial: Table1,
    /// Normal-force slope C_Nα, per rad.
    normal_slope: Table1,
    /// Pitch/yaw damping C_mq = C_nr (per unit q d / 2V; negative is damping).
    pitch_damping: Table1,
    /// Centre of pressure, m aft of the nose.
    cp_from_nose: Table1,
    /// Roll damping C_lp (per unit p d / 2V).
    roll_damping: Table1,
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

impl Tabulated {
    /// Build from tables; the normal-force, damping and centre-of-pressure tables must share
    /// one Mach grid (the problem schema has a single `mach` key for them), so that one lookup
    /// serves all three.
    pub fn new(
        reference_area_m2: f64,
        reference_length_m: f64,
        axial: Table1,
        normal_slope: Table1,
        pitch_damping: Table1,
        cp_from_nose: Table1,
        roll_damping: Table1,
    ) -> Result<Tabulated, ModelError> {
        if !normal_slope.same_grid(&pitch_damping) || !normal_slope.same_grid(&cp_from_nose) {
            return Err(ModelError::Aero(
                "normal-force, pitch-damping and centre-of-pressure tables must share one Mach grid"
                    .into(),
            ));
        }
        Ok(Tabulated {
            reference_area_m2,
            reference_length_m,
            axial,
            normal_slope,
            pitch_damping,
            cp_from_nose,
            roll_damping,
        })
    }

    #[inline]
    pub fn coefficients(&self, mach: f64) -> Coefficients {
        let loc = self.normal_slope.locate(mach);
        Coefficients {
            axial: self.axial.eval(mach),
            normal_slope: self.normal_slope.at(loc),
            pitch_damping: self.pitch_damping.at(loc),
            cp_from_nose: self.cp_from_nose.at(loc),
            roll_damping: self.roll_damping.eval(mach),
        }
    }

    /// An aerodynamically inert rocket (for closed-form checks in vacuum).
    pub fn none() -> Tabulated {
        let zero = Table1::constant(0.0);
        Tabulated {
            reference_area_m2: 0.0,
            reference_length_m: 0.0,
            axial: zero.clone(),
            normal_slope: zero.clone(),
            pitch_damping: zero.clone(),
            cp_from_nose: zero.clone(),
            roll_damping: zero,
        }
    }

    pub fn cp_table(&self) -> &Table1 {
        &self.cp_from_nose
    }

    /// C_A vs Mach.
    pub fn axial_table(&self) -> &Table1 {
        &self.axial
    }

    /// C_Nα vs Mach, per rad.
    pub fn normal_table(&self) -> &Table1 {
        &self.normal_slope
    }

    /// C_mq vs Mach (per q·d/2V).
    pub fn cmq_table(&self) -> &Table1 {
        &self.pitch_damping
    }
}

impl AeroModel for Tabulated {
    /// Duncan eqs. 30–32; Cochran 1980 eqs..
    #[inline]
    fn wrench(
        &self,
        v_air: &Vector3<f64>,
        omega: &Vector3<f64>,
        air: &Air,
        geometry: &MassGeometry,
    ) -> (Wrench, f64) {
        let v = v_air.norm();
        if v < 1e-9 {
            return (Wrench::default(), 0.0);
        }
        let mach = v / air.speed_of_sound_mps;
        let c = self.coefficients(mach);
        let qs = 0.5 * air.density_kgm3 * v * v * self.reference_area_m2;
        let d = self.reference_length_m;
        let inv_v = 1.0 / v;
        // α* = tan⁻¹(w/u), β = sin⁻¹(v/V) (Cochran 1980 App. A).
        let sin_beta = (v_air.y * inv_v).clamp(-1.0, 1.0);
        // sin α* = w / √(u² + w²) for α* = tan⁻¹(w/u).
        let uw = (v_air.x * v_air.x + v_air.z * v_air.z).sqrt();
        let sin_alpha = if uw > 0.0 { v_air.z / uw } else { 0.0 };
        let fx = -qs * c.axial;
        let fy = -qs * c.normal_slope * sin_beta;
        let fz = -qs * c.normal_slope * sin_alpha;
        // Normal force acts at the centre of pressure ℓ_cp aft of C: moment (0, ℓ_cp F_z, −ℓ_cp F_y).
        let lcp = c.cp_from_nose - geometry.cg_from_nose_m;
        let k = qs * d * d * (0.5 * inv_v);
        let mut moment = Vector3::new(
            k * c.roll_damping * omega.x,
            lcp * fz + k * c.pitch_damping * omega.y,
            -lcp * fy + k * c.pitch_damping * omega.z,
        );
        // The aerodynamic forces act on the geometric axis: a lateral mass offset adds the arm
        // (0, −r₁y, −r₁z) × F (Christensen & Richardson 1977 Fig. 12).
        let (oy, oz) = geometry.cg_lateral_m;
        if oy != 0.0 || oz != 0.0 {
            moment += Vector3::new(0.0, -oy, -oz).cross(&Vector3::new(fx, fy, fz));
        }
        (
            Wrench {
                force: Vector3::new(fx, fy, fz),
                moment,
            },
            mach,
        )
    }

    /// C_A scaled by `drag_scale`, C_Nα by `normal_force_scale`; the centre of pressure and
    /// the damping derivatives unchanged.
    fn with_tolerances(&self, drag_scale: f64, normal_force_scale: f64) -> Self {
        Tabulated {
            axial: self.axial.scaled(drag_scale),
            normal_slope: self.normal_slope.scaled(normal_force_scale),
            ..self.clone()
        }
    }
}

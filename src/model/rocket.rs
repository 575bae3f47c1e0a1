//! The rocket: variable mass properties, misaligned thrust, dynamic imbalance and tabulated
//! aerodynamics, all in the body frame of docs/design.md §3 (x forward on the symmetry axis, y right,
//! z down; axial positions are measured aft from the nose, in metres).

use nalgebra::{Matrix3, Vector3};

use super::aero::{AeroModel, Aerodynamics, MassGeometry};
use super::atmosphere::Air;
use super::imperfection::Imperfection;
use super::thrust::ThrustCurve;
use super::wrench::Wrench;

/// A value at ignition and at burnout; linear in the burnt fraction in between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Burn {
    pub ignition: f64,
    pub burnout: f64,
}

impl Burn {
    #[inline]
    pub fn at(&self, f: f64) -> f64 {
        self.ignition + (self.burnout - self.ignition) * f
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rocket {
    pub mass_kg: Burn,
    pub inertia_axial_kgm2: Burn,
    pub inertia_transverse_kgm2: Burn,
    pub cg_from_nose_m: Burn,
    /// Point on the axis through which the (possibly misaligned) thrust acts.
    pub thrust_point_from_nose_m: f64,
    /// Nozzle exit position, for jet damping.
    pub nozzle_exit_from_nose_m: f64,
    pub length_m: f64,
    pub thrust: ThrustCurve,
    pub aero: Aerodynamics,
    pub imperfection: Imperfection,
    pub jet_damping: bool,
    /// The thrust follows the ambient pressure (`None`: the table's thrust everywhere).
    pub pressure_thrust: Option<PressureThrust>,
    /// A recovery parachute opened after apogee (`None`: the rocket falls as it flies).
    pub parachute: Option<Parachute>,
}

/// A recovery parachute: opened `delay_s` after apogee, it carries the rocket down with drag
/// ½ ρ V² (C_D S) against the air-relative velocity (Radulescu 2016 §3: the Aerobee's
/// 105.8 m² "characteristic area drag"). Under the canopy the rocket is a point mass: its own
/// aerodynamics and attitude are no longer modelled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parachute {
    pub drag_area_m2: f64,
    pub delay_s: f64,
}

/// A nozzle's pressure thrust: F = F_table + (p_ref − p_a) A_e while the motor burns, the
/// table measured at ambient pressure p_ref (101 325 Pa for a sea-level static test, 0 for a
/// vacuum table) — the pressure term of the rocket thrust equation F = ṁ v_e + (p_e − p_a) A_e
/// (Sutton & Biblarz, *Rocket Propulsion Elements*, eq. 2-14; Radulescu 2016 §2 gives the
/// altitude-dependent thrust of the Aerobee sustainer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressureThrust {
    pub exit_area_m2: f64,
    pub reference_pressure_pa: f64,
}

/// Mass properties at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassState {
    /// Thrust magnitude at this instant, N.
    pub thrust: f64,
    pub mass: f64,
    /// Mass flow leaving through the nozzle, kg/s (≥ 0).
    pub mass_flow_out: f64,
    /// Rate of change of the transverse moment of inertia, kg·m²/s (≤ 0 while burning).
    pub inertia_transverse_rate: f64,
    pub cg_from_nose: f64,
    /// Inertia tensor about the centre of mass, body axes.
    pub inertia: Matrix3<f64>,
}

impl Rocket {
    /// Products of inertia from the imbalance angles. Cochran 1980 App. C: "Although the
    /// moments of inertia of the rocket are time varying, the products of inertia are assumed
    /// to be constant", so they are taken from the ignition values. For a body with
    /// I_y = I_z = I_T and principal axis a: J = I_T·1 + (I_x − I_T)·a aᵀ.
    fn products_of_inertia(&self) -> Matrix3<f64> {
        let im = &self.imperfection;
        if im.mu2 == 0.0 && im.mu3 == 0.0 {
            return Matrix3::zeros();
        }
        let a = Vector3::new(
            im.mu3.cos() * im.mu2.cos(),
            im.mu3.sin() * im.mu2.cos(),
            -im.mu2.sin(),
        );
        let j = (self.inertia_axial_kgm2.ignition - self.inertia_transverse_kgm2.ignition)
            * (a * a.transpose());
        let mut off = j;
        for i in 0..3 {
            off[(i, i)] = 0.0;
        }
        off
    }

    /// Mass properties at time t (mass and moments linear in the burnt fraction; see `thrust`).
    #[inline]
    pub fn mass_state(&self, t: f64) -> MassState {
        let (thrust, f) = self.thrust.force_and_fraction(t);
        let ix = self.inertia_axial_kgm2.at(f);
        let it = self.inertia_transverse_kgm2.at(f);
        let mut inertia = Matrix3::from_diagonal(&Vector3::new(ix, it, it));
        if self.imperfection.mu2 != 0.0 || self.imperfection.mu3 != 0.0 {
            inertia += self.products_of_inertia();
        }
        MassState {
            thrust,
            mass: self.mass_kg.at(f),
            mass_flow_out: (self.mass_kg.ignition - self.mass_kg.burnout) * thrust
                / self.thrust.total_impulse(),
            inertia_transverse_rate: (self.inertia_transverse_kgm2.burnout
                - self.inertia_transverse_kgm2.ignition)
                * thrust
                / self.thrust.total_impulse(),
            cg_from_nose: self.cg_from_nose_m.at(f),
            inertia,
        }
    }

    /// Thrust force and its moment about the centre of mass, body axes.
    ///
    /// Direction (1, α_z, −α_y) normalised (Cochran 1980 eq. A-6); applied at the thrust point
    /// ℓ_c aft of C, offset (0, δ_y, δ_z) from the axis; moment r × F, which for δ = 0 is
    /// −ℓ_c F_T (0, α_y, α_z) (Cochran 1980 eqs. A-8, D-2; Duncan eqs. 21–23).
    #[inline]
    pub fn thrust_wrench(&self, ms: &MassState) -> Wrench {
        self.thrust_wrench_at(ms, None)
    }

    /// The thrust at ambient pressure `ambient_pa` ([`PressureThrust`]): the table's thrust
    /// when the rocket has none, or when no pressure is given.
    pub fn thrust_at(&self, table_thrust_n: f64, ambient_pa: Option<f64>) -> f64 {
        match (self.pressure_thrust, ambient_pa) {
            (Some(p), Some(pa)) if table_thrust_n > 0.0 => {
                (table_thrust_n + (p.reference_pressure_pa - pa) * p.exit_area_m2).max(0.0)
            }
            _ => table_thrust_n,
        }
    }

    /// [`Rocket::thrust_wrench`] at ambient pressure `ambient_pa` (see [`Rocket::thrust_at`]).
    pub fn thrust_wrench_at(&self, ms: &MassState, ambient_pa: Option<f64>) -> Wrench {
        let f = self.thrust_at(ms.thrust, ambient_pa);
        if f == 0.0 {
            return Wrench::default();
        }
        let im = &self.imperfection;
        let dir = Vector3::new(1.0, im.alpha_z, -im.alpha_y).normalize();
        let force = dir * f;
        let lc = self.thrust_point_from_nose_m - ms.cg_from_nose;
        // The thrust point relative to C: axial arm ℓ_c, lateral thrust-line offset minus the
        // lateral mass offset (Christensen & Richardson 1977 Fig. 12: arm r₁ + r₂).
        let r = Vector3::new(
            -lc,
            im.offset_y - im.cg_offset_y,
            im.offset_z - im.cg_offset_z,
        );
        Wrench {
            force,
            moment: r.cross(&force),
        }
    }

    /// Jet damping moment about C, only when enabled. A control-volume balance of the burning
    /// rocket gives J ω̇ + ω × Jω = M − J̇ ω − ṁ r_e × (ω × r_e); the free-flight equations drop
    /// the J̇ ω term (mass leaving takes its own angular momentum, which is exact for roll), so
    /// the transverse remainder is −(ṁ ℓ_e² + İ_T)(0, q, r) = −ṁ (ℓ_e² − ℓ_p²)(0, q, r) with
    /// ℓ_p² = −İ_T/ṁ: Duncan eqs. 19–20 (and eq. 14's İ terms) combined.
    #[inline]
    pub fn jet_damping_moment(&self, ms: &MassState, omega_body: &Vector3<f64>) -> Vector3<f64> {
        if !self.jet_damping || ms.mass_flow_out == 0.0 {
            return Vector3::zeros();
        }
        let le = self.nozzle_exit_from_nose_m - ms.cg_from_nose;
        let c = ms.mass_flow_out * le * le + ms.inertia_transverse_rate;
        -c * Vector3::new(0.0, omega_body.y, omega_body.z)
    }

    /// Aerodynamic force and moment about C, body axes, for air-relative velocity `v_air`
    /// (body axes) and body rates `omega`, from the rocket's aerodynamic model; and the Mach
    /// number.
    #[inline]
    pub fn aero_wrench(
        &self,
        v_air: &Vector3<f64>,
        omega: &Vector3<f64>,
        air: &Air,
        ms: &MassState,
    ) -> (Wrench, f64) {
        let geometry = MassGeometry {
            cg_from_nose_m: ms.cg_from_nose,
            cg_lateral_m: self.imperfection.cg_lateral(),
        };
        self.aero.wrench(v_air, omega, air, &geometry)
    }

    pub fn without_imperfections(&self) -> Rocket {
        Rocket {
            imperfection: Imperfection::default(),
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::aero::Aerodynamics;
    use nalgebra::Vector3;

    fn rocket(jet: bool) -> Rocket {
        Rocket {
            pressure_thrust: None,
            parachute: None,
            mass_kg: Burn {
                ignition: 100.0,
                burnout: 60.0,
            },
            inertia_axial_kgm2: Burn {
                ignition: 0.4,
                burnout: 0.3,
            },
            inertia_transverse_kgm2: Burn {
                ignition: 90.0,
                burnout: 40.0,
            },
            cg_from_nose_m: Burn {
                ignition: 1.0,
                burnout: 1.0,
            },
            thrust_point_from_nose_m: 3.0,
            nozzle_exit_from_nose_m: 3.0,
            length_m: 3.5,
            thrust: ThrustCurve::new("t", vec![0.0, 1.0], vec![1000.0, 1000.0]).unwrap(),
            aero: Aerodynamics::none(),
            imperfection: Imperfection::default(),
            jet_damping: jet,
        }
    }

    /// Jet damping −(ṁ ℓ_e² + İ_T)(0, q, r): ṁ = 40 kg/s, ℓ_e = 2 m, İ_T = −50 kg·m²/s → 110.
    #[test]
    fn jet_damping_is_the_control_volume_remainder() {
        let r = rocket(true);
        let ms = r.mass_state(0.5);
        assert!((ms.mass_flow_out - 40.0).abs() < 1e-12);
        assert!((ms.inertia_transverse_rate + 50.0).abs() < 1e-12);
        let m = r.jet_damping_moment(&ms, &Vector3::new(80.0, 0.1, -0.2));
        assert_eq!(
            m.x, 0.0,
            "no roll jet damping: mass leaves with its own spin"
        );
        assert!((m.y + 110.0 * 0.1).abs() < 1e-12 && (m.z - 110.0 * 0.2).abs() < 1e-12);
        assert_eq!(
            rocket(false).jet_damping_moment(&ms, &Vector3::new(0.0, 1.0, 1.0)),
            Vector3::zeros()
        );
        let after = r.mass_state(1.5);
        assert_eq!(
            r.jet_damping_moment(&after, &Vector3::new(0.0, 1.0, 1.0)),
            Vector3::zeros()
        );
    }
}

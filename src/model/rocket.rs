//! The rocket: variable mass properties, misaligned thrust, dynamic imbalance and tabulated
//! aerodynamics, all in the body frame of docs/design.md §3 (x forward on the symmetry axis, y right,
//! z down; axial positions are measured aft from the nose, in metres).

use nalgebra::{Matrix3, Vector3};

use super::aero::{AeroModel, Aerodynamics, MassGeometry};
use super::atmosphere::Air;
use super::imperfection::Imperfection;
use super::stage::{Ambient, Staging};
use super::thrust::ThrustCurve;
use super::wrench::Wrench;
use crate::numerics::table::Table1;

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
    /// Several motors ([`Staging`]); `thrust` is then their summed table thrust, and the mass
    /// follows the stages. `None`: one motor, `thrust`.
    pub staging: Option<Box<Staging>>,
    /// The vehicle's centre of mass and moments of inertia tabulated against time (Radulescu
    /// 2016 appendix code: `cg_station_m`, `jyyzz_kgm2`, `jxx_kgm2`), in place of the law
    /// linear in the mass burnt.
    pub mass_history: Option<Box<MassHistory>>,
    /// A thrust-vector controller (`None`: a fixed nozzle).
    pub tvc: Option<Box<super::tvc::Tvc>>,
}

/// Tabulated mass properties against time from the first ignition (held beyond the ends).
#[derive(Clone, Debug, PartialEq)]
pub struct MassHistory {
    pub cg_from_nose_m: Table1,
    pub inertia_transverse_kgm2: Table1,
    pub inertia_axial_kgm2: Table1,
}

impl MassHistory {
    /// The same history on a time base stretched by `k` (a burn stretched by `k`).
    pub fn stretched(&self, k: f64) -> Result<MassHistory, super::ModelError> {
        let s = |t: &Table1| {
            Table1::new(
                "rocket.mass_history",
                t.xs().iter().map(|x| x * k).collect(),
                t.ys().to_vec(),
            )
        };
        Ok(MassHistory {
            cg_from_nose_m: s(&self.cg_from_nose_m)?,
            inertia_transverse_kgm2: s(&self.inertia_transverse_kgm2)?,
            inertia_axial_kgm2: s(&self.inertia_axial_kgm2)?,
        })
    }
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
    /// Time from the first ignition, s.
    pub time_s: f64,
    /// Table thrust magnitude at this instant (sea-level, before any ambient correction), N.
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
        if self.staging.is_some() || self.mass_history.is_some() {
            return self.mass_state_general(t);
        }
        let (thrust, f) = self.thrust.force_and_fraction(t);
        let ix = self.inertia_axial_kgm2.at(f);
        let it = self.inertia_transverse_kgm2.at(f);
        let mut inertia = Matrix3::from_diagonal(&Vector3::new(ix, it, it));
        if self.imperfection.mu2 != 0.0 || self.imperfection.mu3 != 0.0 {
            inertia += self.products_of_inertia();
        }
        MassState {
            time_s: t,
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

    /// Mass properties of a staged rocket, or of one with tabulated mass properties. The mass
    /// is m₀ minus the stages' burnt propellant and dropped stages ([`Staging`]); without a
    /// [`MassHistory`] the centre of mass and the moments are linear in the fraction of the
    /// total mass loss m₀ − m_b that has left (a dropped stage moves them at once).
    fn mass_state_general(&self, t: f64) -> MassState {
        let (m0, mb) = (self.mass_kg.ignition, self.mass_kg.burnout);
        let (thrust, lost, flow) = match &self.staging {
            Some(s) => {
                let st = s.state(t);
                (st.table_thrust_n, st.mass_lost_kg, st.mass_flow_kgps)
            }
            None => {
                let (f, frac) = self.thrust.force_and_fraction(t);
                (
                    f,
                    (m0 - mb) * frac,
                    (m0 - mb) * f / self.thrust.total_impulse(),
                )
            }
        };
        let g = if m0 > mb {
            (lost / (m0 - mb)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (ix, it, cg, it_rate) = match &self.mass_history {
            Some(h) => (
                h.inertia_axial_kgm2.eval(t),
                h.inertia_transverse_kgm2.eval(t),
                h.cg_from_nose_m.eval(t),
                h.inertia_transverse_kgm2.slope(t),
            ),
            None => (
                self.inertia_axial_kgm2.at(g),
                self.inertia_transverse_kgm2.at(g),
                self.cg_from_nose_m.at(g),
                if m0 > mb {
                    (self.inertia_transverse_kgm2.burnout - self.inertia_transverse_kgm2.ignition)
                        * flow
                        / (m0 - mb)
                } else {
                    0.0
                },
            ),
        };
        let mut inertia = Matrix3::from_diagonal(&Vector3::new(ix, it, it));
        if self.imperfection.mu2 != 0.0 || self.imperfection.mu3 != 0.0 {
            inertia += self.products_of_inertia();
        }
        MassState {
            time_s: t,
            thrust,
            mass: (m0 - lost).max(mb),
            mass_flow_out: flow,
            inertia_transverse_rate: it_rate,
            cg_from_nose: cg,
            inertia,
        }
    }

    /// The table thrust at time t (sea level; every attached stage of a staged rocket).
    #[inline]
    pub fn table_thrust(&self, t: f64) -> f64 {
        match &self.staging {
            Some(s) => s.state(t).table_thrust_n,
            None => self.thrust.force(t),
        }
    }

    /// Whether the thrust depends on the ambient pressure or altitude.
    pub fn needs_ambient(&self) -> bool {
        self.pressure_thrust.is_some() || self.staging.as_ref().is_some_and(|s| s.needs_ambient())
    }

    /// The time after which the mass properties no longer change.
    pub fn properties_end_s(&self) -> f64 {
        let t = self.thrust.breakpoints().last().copied().unwrap_or(0.0);
        match &self.mass_history {
            Some(h) => [
                &h.cg_from_nose_m,
                &h.inertia_transverse_kgm2,
                &h.inertia_axial_kgm2,
            ]
            .iter()
            .filter_map(|tb| tb.xs().last().copied())
            .fold(t, f64::max),
            None => t,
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

    /// The delivered thrust at ambient conditions `ambient` ([`PressureThrust`], a staged
    /// rocket's altitude factors): the table's thrust when the rocket has no ambient
    /// dependence, or when no conditions are given.
    pub fn thrust_at(&self, ms: &MassState, ambient: Option<Ambient>) -> f64 {
        if let Some(s) = &self.staging {
            return s.thrust(ms.time_s, ambient);
        }
        match (self.pressure_thrust, ambient) {
            (Some(p), Some(a)) if ms.thrust > 0.0 => {
                (ms.thrust + (p.reference_pressure_pa - a.pressure_pa) * p.exit_area_m2).max(0.0)
            }
            _ => ms.thrust,
        }
    }

    /// [`Rocket::thrust_wrench`] at ambient conditions `ambient` (see [`Rocket::thrust_at`]):
    /// the fixed nozzle, acting at the thrust point.
    #[inline]
    pub fn thrust_wrench_at(&self, ms: &MassState, ambient: Option<Ambient>) -> Wrench {
        self.thrust_wrench_gimballed(ms, ambient, 0.0, 0.0, self.thrust_point_from_nose_m)
    }

    /// The thrust wrench with the nozzle gimballed by δ_p (pitch) and δ_y (yaw) about the
    /// gimbal point `gimbal_from_nose_m`, where the thrust then acts (Radulescu 2016 §4: the
    /// control moment T ε δ, ε the gimbal's arm aft of C). The gimbal turns the thrust line
    /// from (1, α_z, −α_y) to (1, α_z − δ_y, −α_y + δ_p), so δ_p > 0 pitches the nose up
    /// (+M_y = ε T δ_p) and δ_y > 0 yaws it right (+M_z = ε T δ_y), to first order.
    #[inline(always)]
    pub fn thrust_wrench_gimballed(
        &self,
        ms: &MassState,
        ambient: Option<Ambient>,
        delta_p: f64,
        delta_y: f64,
        gimbal_from_nose_m: f64,
    ) -> Wrench {
        let f = self.thrust_at(ms, ambient);
        if f == 0.0 {
            return Wrench::default();
        }
        let im = &self.imperfection;
        // −(α_y − δ_p) is −α_y exactly, signed zero included, for a centred gimbal.
        let dir = Vector3::new(1.0, im.alpha_z - delta_y, -(im.alpha_y - delta_p)).normalize();
        let force = dir * f;
        let lc = gimbal_from_nose_m - ms.cg_from_nose;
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
        self.aero_at(ms.time_s).wrench(v_air, omega, air, &geometry)
    }

    /// The aerodynamics of the configuration flying at time t (a staged rocket's lowest
    /// attached stage with its own, else the rocket's).
    #[inline]
    pub fn aero_at(&self, t: f64) -> &Aerodynamics {
        match &self.staging {
            Some(s) => s.aero_at(t).unwrap_or(&self.aero),
            None => &self.aero,
        }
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
            staging: None,
            mass_history: None,
            tvc: None,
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

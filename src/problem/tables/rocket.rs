//! `[rocket]` (with `[rocket.thrust]` and `[rocket.aero]`) and `[imperfections]`: the rocket's
//! mass properties, thrust, aerodynamics and imperfections.

use std::path::Path;

use serde::Deserialize;

use crate::model::aero::{Aerodynamics, Tabulated};
use crate::model::imperfection::Imperfection;
use crate::model::rocket::{Burn, MassHistory, Parachute, PressureThrust, Rocket};
use crate::model::stage::{Stage, Staging};
use crate::model::thrust::{parse_eng, ThrustCurve};
use crate::model::tvc::{GainSchedule, Tvc};
use crate::model::ModelError;
use crate::numerics::table::Table1;
use crate::problem::check::{
    check, check_rel, closed, num, open_positive, positive, table, Range, MAX_BREAKPOINTS,
};
use crate::problem::error::{Errors, ProblemError, R};

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawRocket {
    pub mass_ignition_kg: f64,
    pub mass_burnout_kg: f64,
    pub inertia_axial_ignition_kgm2: f64,
    pub inertia_axial_burnout_kgm2: f64,
    pub inertia_transverse_ignition_kgm2: f64,
    pub inertia_transverse_burnout_kgm2: f64,
    pub cg_ignition_from_nose_m: f64,
    pub cg_burnout_from_nose_m: f64,
    pub thrust_point_from_nose_m: f64,
    #[serde(default)]
    pub nozzle_exit_from_nose_m: Option<f64>,
    pub length_m: f64,
    #[serde(default)]
    pub jet_damping: bool,
    /// The motor of a one-motor rocket (a staged rocket gives `[[rocket.stages]]` instead).
    #[serde(default)]
    pub thrust: Option<RawThrust>,
    pub aero: RawAero,
    /// `[rocket.parachute]`: a recovery parachute opened after apogee.
    #[serde(default)]
    pub parachute: Option<RawParachute>,
    /// `[[rocket.stages]]`: the motors of a staged rocket, listed from the bottom.
    #[serde(default)]
    pub stages: Vec<RawStage>,
    /// `[rocket.mass_history]`: the centre of mass and moments of inertia against time.
    #[serde(default)]
    pub mass_history: Option<RawMassHistory>,
    /// `[rocket.tvc]`: a thrust-vector controller.
    #[serde(default)]
    pub tvc: Option<RawTvc>,
}

/// `rocket.tvc.schedule`.
#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RawSchedule {
    Frozen,
    #[default]
    Scheduled,
}

/// `[rocket.tvc]`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawTvc {
    /// `false` flies the same rocket without the controller (the nozzle fixed), so that one
    /// key switches it off: `--set rocket.tvc.enabled=false`, `--versus rocket.tvc.enabled=false`.
    #[serde(default = "yes")]
    pub enabled: bool,
    pub gimbal_from_nose_m: f64,
    pub accelerometer_from_nose_m: f64,
    pub servo_time_constant_s: f64,
    pub max_angle_deg: f64,
    pub max_rate_deg_s: f64,
    pub on_s: f64,
    pub off_s: f64,
    #[serde(default = "seed_q")]
    pub q_weights: [f64; 3],
    #[serde(default = "one")]
    pub r_weight: f64,
    #[serde(default)]
    pub schedule: RawSchedule,
    #[serde(default = "one")]
    pub schedule_step_s: f64,
}

fn yes() -> bool {
    true
}

/// Radulescu 2016 §9: Q = diag(0.01, 0.1, 0.1).
fn seed_q() -> [f64; 3] {
    [0.01, 0.1, 0.1]
}

/// `[[rocket.stages]]`: one stage.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawStage {
    #[serde(default)]
    pub name: Option<String>,
    /// Ignition time from the first ignition, s.
    #[serde(default)]
    pub ignition_s: f64,
    /// Time the stage leaves the vehicle (never, when absent).
    #[serde(default)]
    pub drop_s: Option<f64>,
    pub propellant_kg: f64,
    /// Structure that leaves with the stage at its drop.
    #[serde(default)]
    pub inert_kg: f64,
    pub thrust: RawThrust,
    /// The vehicle's aerodynamics while this stage is attached.
    #[serde(default)]
    pub aero: Option<RawAero>,
}

/// `[rocket.mass_history]`: tables against time from the first ignition.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawMassHistory {
    pub time_s: Vec<f64>,
    pub cg_from_nose_m: Vec<f64>,
    pub inertia_transverse_kgm2: Vec<f64>,
    pub inertia_axial_kgm2: Vec<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawThrust {
    #[serde(default)]
    pub time_s: Option<Vec<f64>>,
    #[serde(default)]
    pub force_n: Option<Vec<f64>>,
    /// RASP `.eng` file, relative to the problem file.
    #[serde(default)]
    pub eng_file: Option<String>,
    /// Multiplies the thrust values.
    #[serde(default = "one")]
    pub scale: f64,
    /// Multiplies the time base.
    #[serde(default = "one")]
    pub time_scale: f64,
    /// Nozzle exit area: the thrust then follows the ambient pressure (`PressureThrust`).
    #[serde(default)]
    pub nozzle_exit_area_m2: Option<f64>,
    /// The ambient pressure the table was measured at (sea-level static test by default; 0
    /// for a vacuum thrust table).
    #[serde(default)]
    pub reference_pressure_pa: Option<f64>,
    /// Altitudes of the thrust altitude-factor table, m.
    #[serde(default)]
    pub altitude_m: Option<Vec<f64>>,
    /// The factor multiplying the table thrust at each altitude.
    #[serde(default)]
    pub altitude_factor: Option<Vec<f64>>,
}

/// `[rocket.parachute]`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawParachute {
    /// C_D S, m².
    pub drag_area_m2: f64,
    /// Opening delay after apogee, s.
    #[serde(default)]
    pub delay_s: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawAero {
    pub reference_area_m2: f64,
    pub reference_length_m: f64,
    /// Mach breakpoints of the normal-force, damping and centre-of-pressure tables (needed
    /// when one of them is a table).
    #[serde(default)]
    pub mach: Option<Vec<f64>>,
    pub normal_force_slope_per_rad: RawCoefficient,
    pub pitch_damping_cmq: RawCoefficient,
    pub cp_from_nose_m: RawCoefficient,
    /// Mach breakpoints of the axial-force table (needed when it is a table).
    #[serde(default)]
    pub axial_mach: Option<Vec<f64>>,
    pub axial_force_coeff: RawCoefficient,
    #[serde(default)]
    pub roll_damping_clp: f64,
}

/// A coefficient vs Mach: a table over the Mach breakpoints, or one number for every Mach
/// number.
#[derive(Debug, Clone)]
pub enum RawCoefficient {
    Constant(f64),
    Table(Vec<f64>),
}

impl<'de> Deserialize<'de> for RawCoefficient {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = RawCoefficient;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number (the same at every Mach number) or an array of numbers (one per Mach breakpoint)")
            }
            fn visit_f64<E>(self, v: f64) -> Result<RawCoefficient, E> {
                Ok(RawCoefficient::Constant(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<RawCoefficient, E> {
                Ok(RawCoefficient::Constant(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<RawCoefficient, E> {
                Ok(RawCoefficient::Constant(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<RawCoefficient, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(RawCoefficient::Table(v))
            }
        }
        d.deserialize_any(Visit)
    }
}

#[derive(Deserialize, Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct RawImperfections {
    #[serde(default)]
    pub thrust_misalignment_y_rad: f64,
    #[serde(default)]
    pub thrust_misalignment_z_rad: f64,
    #[serde(default)]
    pub thrust_offset_y_m: f64,
    #[serde(default)]
    pub thrust_offset_z_m: f64,
    #[serde(default)]
    pub imbalance_mu2_rad: f64,
    #[serde(default)]
    pub imbalance_mu3_rad: f64,
    /// Lateral offset of the centre of mass from the geometric axis (Christensen & Richardson
    /// 1977 r₁), body y and z, m.
    #[serde(default)]
    pub mass_offset_y_m: f64,
    #[serde(default)]
    pub mass_offset_z_m: f64,
}

fn one() -> f64 {
    1.0
}

/// `[imperfections]`: the rocket's own imperfection (every round flies it; a salvo's rounds
/// add their draws).
pub(crate) fn imperfection(im: &RawImperfections) -> R<Imperfection> {
    let small = closed(-0.2, 0.2);
    Ok(Imperfection {
        alpha_y: check(
            "imperfections.thrust_misalignment_y_rad",
            im.thrust_misalignment_y_rad,
            small,
        )?,
        alpha_z: check(
            "imperfections.thrust_misalignment_z_rad",
            im.thrust_misalignment_z_rad,
            small,
        )?,
        offset_y: check(
            "imperfections.thrust_offset_y_m",
            im.thrust_offset_y_m,
            closed(-1.0, 1.0),
        )?,
        offset_z: check(
            "imperfections.thrust_offset_z_m",
            im.thrust_offset_z_m,
            closed(-1.0, 1.0),
        )?,
        mu2: check(
            "imperfections.imbalance_mu2_rad",
            im.imbalance_mu2_rad,
            small,
        )?,
        mu3: check(
            "imperfections.imbalance_mu3_rad",
            im.imbalance_mu3_rad,
            small,
        )?,
        cg_offset_y: check(
            "imperfections.mass_offset_y_m",
            im.mass_offset_y_m,
            closed(-1.0, 1.0),
        )?,
        cg_offset_z: check(
            "imperfections.mass_offset_z_m",
            im.mass_offset_z_m,
            closed(-1.0, 1.0),
        )?,
    })
}

/// Standard gravity, m/s² (for the thrust limit only; the flight uses the environment's).
const STANDARD_GRAVITY: f64 = 9.80665;

/// The rocket with its imperfection.
pub(crate) fn build(r: RawRocket, imperfection: Imperfection, base_dir: &Path) -> R<Rocket> {
    // The body, the thrust and the aerodynamics are checked on their own, and their errors
    // reported together.
    let mut errs = Errors::default();
    let body = errs.take((|| -> R<_> {
        // Up to 1e7 kg (a Saturn V is 3e6 kg): beyond, the state overflows long before any flight.
        let m0 = check(
            "rocket.mass_ignition_kg",
            r.mass_ignition_kg,
            open_positive(1e7),
        )?;
        let mb = check_rel(
            "rocket.mass_burnout_kg",
            r.mass_burnout_kg,
            closed(1e-4 * m0, m0),
            "from 1e-4 to 1 × rocket.mass_ignition_kg: a propellant fraction of at most 99.99 %",
        )?;
        let ix0 = check(
            "rocket.inertia_axial_ignition_kgm2",
            r.inertia_axial_ignition_kgm2,
            positive(),
        )?;
        let ixb = check(
            "rocket.inertia_axial_burnout_kgm2",
            r.inertia_axial_burnout_kgm2,
            positive(),
        )?;
        let it0 = check(
            "rocket.inertia_transverse_ignition_kgm2",
            r.inertia_transverse_ignition_kgm2,
            positive(),
        )?;
        let itb = check(
            "rocket.inertia_transverse_burnout_kgm2",
            r.inertia_transverse_burnout_kgm2,
            positive(),
        )?;
        // Principal moments of a rigid body obey I_x ≤ I_y + I_z = 2 I_T.
        check_rel(
            "rocket.inertia_axial_ignition_kgm2",
            ix0,
            closed(0.0, 2.0 * it0),
            "a rigid body's axial inertia is at most 2 × rocket.inertia_transverse_ignition_kgm2",
        )?;
        check_rel(
            "rocket.inertia_axial_burnout_kgm2",
            ixb,
            closed(0.0, 2.0 * itb),
            "a rigid body's axial inertia is at most 2 × rocket.inertia_transverse_burnout_kgm2",
        )?;
        let length = check("rocket.length_m", r.length_m, open_positive(1e4))?;
        // Radii of gyration within the body: a transverse one from L/1000 to L (the whole mass
        // at the ends is L/2), an axial one of at least L/10⁴ (a rod of diameter L/5000);
        // outside, the state overflows or the roll motion is too stiff to integrate.
        for (key, i, m, lo, hi) in [
            ("rocket.inertia_transverse_ignition_kgm2", it0, m0, 1e-6, 1.0),
            ("rocket.inertia_transverse_burnout_kgm2", itb, mb, 1e-6, 1.0),
            ("rocket.inertia_axial_ignition_kgm2", ix0, m0, 1e-8, f64::INFINITY),
            ("rocket.inertia_axial_burnout_kgm2", ixb, mb, 1e-8, f64::INFINITY),
        ] {
            let ml2 = m * length * length;
            let hi_note = if hi.is_finite() {
                format!(" to {} ", num(hi))
            } else {
                " ".to_string()
            };
            check_rel(
                key,
                i,
                closed(lo * ml2, hi * ml2),
                &format!(
                    "from {}{hi_note}× mass × rocket.length_m² = {} kg·m²: a radius of gyration within the body",
                    num(lo),
                    num(ml2)
                ),
            )?;
        }
        let cg0 = check_rel(
            "rocket.cg_ignition_from_nose_m",
            r.cg_ignition_from_nose_m,
            closed(0.0, length),
            "the CG must lie within rocket.length_m of the nose",
        )?;
        let cgb = check_rel(
            "rocket.cg_burnout_from_nose_m",
            r.cg_burnout_from_nose_m,
            closed(0.0, length),
            "the CG must lie within rocket.length_m of the nose",
        )?;
        let cg_aft = cg0.max(cgb);
        let tp = check_rel(
            "rocket.thrust_point_from_nose_m",
            r.thrust_point_from_nose_m,
            Range {
                lo: cg_aft,
                hi: 2.0 * length,
                open_lo: true,
                open_hi: false,
            },
            "the thrust point must be aft of the CG",
        )?;
        let nozzle = match r.nozzle_exit_from_nose_m {
            Some(v) => check(
                "rocket.nozzle_exit_from_nose_m",
                v,
                closed(0.0, 2.0 * length),
            )?,
            None => tp,
        };
        Ok((m0, mb, ix0, ixb, it0, itb, length, cg0, cgb, tp, nozzle))
    })());
    let parachute = errs.take(
        r.parachute
            .as_ref()
            .map(|c| -> R<Parachute> {
                Ok(Parachute {
                    drag_area_m2: check(
                        "rocket.parachute.drag_area_m2",
                        c.drag_area_m2,
                        open_positive(1e4),
                    )?,
                    delay_s: check("rocket.parachute.delay_s", c.delay_s, closed(0.0, 1e4))?,
                })
            })
            .transpose(),
    );
    let length_ok = check("rocket.length_m", r.length_m, positive());
    // One motor ([rocket.thrust]) or stages ([[rocket.stages]]).
    let motor = match (r.thrust, r.stages.is_empty()) {
        (Some(_), false) => Err(ProblemError::field(
            "rocket.thrust",
            "give either [rocket.thrust] (one motor) or [[rocket.stages]], not both",
        )),
        (None, true) => Err(ProblemError::field(
            "rocket.thrust",
            "missing: give [rocket.thrust] (one motor) or [[rocket.stages]]",
        )),
        (Some(th), true) => one_motor(th, base_dir).map(|one| Motor::One(Box::new(one))),
        (None, false) => {
            let mut stage_errs = Errors::default();
            let built: Vec<Option<Stage>> = r
                .stages
                .into_iter()
                .enumerate()
                .map(|(i, st)| {
                    stage_errs.take(stage(i, st, base_dir, length_ok.as_ref().ok().copied()))
                })
                .collect();
            let all: Option<Vec<Stage>> = built.into_iter().collect();
            stage_errs
                .finish(all)
                .and_then(|v| stack_order(&v).map(|_| v))
                .map(Motor::Staged)
        }
    };
    let motor = errs.take(motor);
    let history = errs.take(
        r.mass_history
            .map(|h| mass_history(h, r.length_m))
            .transpose(),
    );
    // A controller switched off is checked as written, then left out of the rocket.
    let tvc = errs.take(match r.tvc {
        Some(t) => {
            let on = t.enabled;
            tvc(t, r.length_m).map(|t| on.then_some(t))
        }
        None => Ok(None),
    });
    let aero = errs.take(length_ok.and_then(|l| aero(r.aero, l, "rocket.aero")));
    let all = (|| Some((body?, motor?, aero?, parachute?, history?, tvc?)))();
    let (
        (m0, mb, ix0, ixb, it0, itb, length, cg0, cgb, tp, nozzle),
        motor,
        aero,
        parachute,
        history,
        tvc,
    ) = errs.finish(all)?;
    let staged = matches!(motor, Motor::Staged(_));
    let (thrust, pressure_thrust, staging) = match motor {
        Motor::One(one) => match *one {
            (curve, pressure, None) => (curve, pressure, None),
            // A one-motor rocket with an altitude factor flies as one stage that never drops.
            (curve, pressure, Some(factor)) => {
                let stages = Staging {
                    stages: vec![Stage {
                        name: "motor".into(),
                        ignition_s: 0.0,
                        drop_s: None,
                        propellant_kg: m0 - mb,
                        inert_kg: 0.0,
                        thrust: curve.clone(),
                        pressure,
                        altitude_factor: Some(factor),
                        aero: None,
                    }],
                };
                (curve, None, Some(stages))
            }
        },
        Motor::Staged(stages) => {
            let staging = Staging { stages };
            // The stages' losses must bring the ignition mass to the burnout mass.
            let loss = staging.total_mass_loss();
            let expected = m0 - loss;
            if (expected - mb).abs() > 1e-6 * m0 {
                return Err(ProblemError::field(
                    "rocket.mass_burnout_kg",
                    format!(
                        "is {} kg, but rocket.mass_ignition_kg {} kg less the stages' propellant and dropped inert mass ({} kg) is {} kg (they must agree to 1e-6 of the ignition mass; a stage's propellant and inert mass cannot exceed what the vehicle carries)",
                        num(mb),
                        num(m0),
                        num(loss),
                        num(expected)
                    ),
                ));
            }
            let curve = staging
                .combined_curve()
                .map_err(|m| ProblemError::field("rocket.stages", m.to_string()))?;
            (curve, None, Some(staging))
        }
    };
    if let Some(h) = &history {
        let aft = h
            .cg_from_nose_m
            .ys()
            .iter()
            .copied()
            .fold(f64::MIN, f64::max);
        if tp <= aft {
            return Err(ProblemError::field(
                "rocket.thrust_point_from_nose_m",
                format!(
                    "is {} m, not aft of rocket.mass_history.cg_from_nose_m (up to {} m from the nose): the thrust point must be aft of the CG",
                    num(tp),
                    num(aft)
                ),
            ));
        }
    }
    if let Some(t) = &tvc {
        let aft = match &history {
            Some(h) => h
                .cg_from_nose_m
                .ys()
                .iter()
                .copied()
                .fold(f64::MIN, f64::max),
            None => cg0.max(cgb),
        };
        if t.gimbal_from_nose_m <= aft {
            return Err(ProblemError::field(
                "rocket.tvc.gimbal_from_nose_m",
                format!(
                    "is {} m, not aft of the CG (up to {} m from the nose): the gimbal's thrust must act aft of the CG to steer",
                    num(t.gimbal_from_nose_m),
                    num(aft)
                ),
            ));
        }
    }
    // At most 10⁴ g on the ignition mass (a gun-launched round sees some 10⁴ g; a rocket
    // motor 10² g): beyond, the flight cannot be integrated.
    let max_thrust = 1e4 * STANDARD_GRAVITY * m0;
    if thrust.peak() > max_thrust {
        return Err(ProblemError::field(
            if staged {
                "rocket.stages"
            } else {
                "rocket.thrust.force_n"
            },
            format!(
                "the peak thrust {} N (after the thrust scale) is more than 10⁴ g on rocket.mass_ignition_kg = {} kg (allowed: at most {} N)",
                num(thrust.peak()),
                num(m0),
                num(max_thrust.round())
            ),
        ));
    }

    Ok(Rocket {
        mass_kg: Burn {
            ignition: m0,
            burnout: mb,
        },
        inertia_axial_kgm2: Burn {
            ignition: ix0,
            burnout: ixb,
        },
        inertia_transverse_kgm2: Burn {
            ignition: it0,
            burnout: itb,
        },
        cg_from_nose_m: Burn {
            ignition: cg0,
            burnout: cgb,
        },
        thrust_point_from_nose_m: tp,
        nozzle_exit_from_nose_m: nozzle,
        length_m: length,
        thrust,
        pressure_thrust,
        parachute,
        staging: staging.map(Box::new),
        mass_history: history.map(Box::new),
        tvc: tvc.map(Box::new),
        aero: Aerodynamics::Tabulated(aero),
        imperfection,
        jet_damping: r.jet_damping,
    })
}

/// The motor: one (boxed: its tables outweigh the stages' vector), or stages.
enum Motor {
    One(Box<(ThrustCurve, Option<PressureThrust>, Option<Table1>)>),
    Staged(Vec<Stage>),
}

/// `[rocket.thrust]` of a one-motor rocket: its curve, pressure thrust and altitude factor.
fn one_motor(
    th: RawThrust,
    base_dir: &Path,
) -> R<(ThrustCurve, Option<PressureThrust>, Option<Table1>)> {
    let mut errs = Errors::default();
    let pressure = errs.take(pressure_thrust(&th, "rocket.thrust"));
    let factor = errs.take(altitude_factor(&th, "rocket.thrust"));
    let curve = errs.take(thrust(th, base_dir, "rocket.thrust"));
    let all = (|| Some((curve?, pressure?, factor?)))();
    errs.finish(all)
}

/// `…thrust.altitude_m` and `altitude_factor`: the thrust factor against altitude.
fn altitude_factor(th: &RawThrust, p: &str) -> R<Option<Table1>> {
    match (&th.altitude_m, &th.altitude_factor) {
        (None, None) => Ok(None),
        (Some(_), None) => Err(ProblemError::field(
            &format!("{p}.altitude_factor"),
            format!("missing ({p}.altitude_m is given)"),
        )),
        (None, Some(_)) => Err(ProblemError::field(
            &format!("{p}.altitude_m"),
            format!("missing ({p}.altitude_factor is given)"),
        )),
        (Some(h), Some(k)) => {
            for (i, v) in h.iter().enumerate() {
                check(&format!("{p}.altitude_m[{i}]"), *v, closed(-1e4, 1e7))?;
            }
            for (i, v) in k.iter().enumerate() {
                check(&format!("{p}.altitude_factor[{i}]"), *v, closed(0.0, 10.0))?;
            }
            table(
                &format!("{p}.altitude_m"),
                h.clone(),
                &format!("{p}.altitude_factor"),
                k.clone(),
            )
            .map(Some)
        }
    }
}

/// At most this many stages.
const MAX_STAGES: usize = 100;

/// `[[rocket.stages]]` entry `i`.
fn stage(i: usize, st: RawStage, base_dir: &Path, length: Option<f64>) -> R<Stage> {
    let p = format!("rocket.stages[{i}]");
    if i >= MAX_STAGES {
        return Err(ProblemError::field(
            "rocket.stages",
            format!("more than {MAX_STAGES} stages"),
        ));
    }
    let mut errs = Errors::default();
    let ignition = errs.take(check(
        &format!("{p}.ignition_s"),
        st.ignition_s,
        closed(0.0, 1e4),
    ));
    let propellant = errs.take(check(
        &format!("{p}.propellant_kg"),
        st.propellant_kg,
        open_positive(1e7),
    ));
    let inert = errs.take(check(
        &format!("{p}.inert_kg"),
        st.inert_kg,
        closed(0.0, 1e7),
    ));
    let th = format!("{p}.thrust");
    let pressure = errs.take(pressure_thrust(&st.thrust, &th));
    let factor = errs.take(altitude_factor(&st.thrust, &th));
    let curve = errs.take(thrust(st.thrust, base_dir, &th));
    let aero = match (st.aero, length) {
        (Some(a), Some(l)) => errs
            .take(aero(a, l, &format!("{p}.aero")))
            .map(|t| Some(Aerodynamics::Tabulated(t))),
        (None, _) => Some(None),
        (Some(_), None) => None,
    };
    let drop = errs.take(
        st.drop_s
            .map(|d| check(&format!("{p}.drop_s"), d, closed(0.0, 1e5)))
            .transpose(),
    );
    let all = (|| {
        Some((
            ignition?,
            propellant?,
            inert?,
            pressure?,
            factor?,
            curve?,
            aero?,
            drop?,
        ))
    })();
    let (ignition, propellant, inert, pressure, factor, curve, aero, drop) = errs.finish(all)?;
    // A stage leaves after it has burnt out (a burning motor is not jettisoned).
    let burnout = ignition + curve.burnout_time();
    if let Some(d) = drop {
        if d < burnout {
            return Err(ProblemError::field(
                &format!("{p}.drop_s"),
                format!(
                    "{} s is before the stage burns out at {} s ({p}.ignition_s {} s plus its thrust table's {} s): a stage is dropped at or after its burnout",
                    num(d),
                    num(burnout),
                    num(ignition),
                    num(curve.burnout_time())
                ),
            ));
        }
    }
    Ok(Stage {
        name: st.name.unwrap_or_else(|| format!("stage {i}")),
        ignition_s: ignition,
        drop_s: drop,
        propellant_kg: propellant,
        inert_kg: inert,
        thrust: curve,
        pressure,
        altitude_factor: factor,
        aero,
    })
}

/// Stages are listed from the bottom: one leaves only after every stage below it.
fn stack_order(stages: &[Stage]) -> R<()> {
    for (k, s) in stages.iter().enumerate() {
        let Some(d) = s.drop_s else { continue };
        for (j, below) in stages[..k].iter().enumerate() {
            match below.drop_s {
                None => {
                    return Err(ProblemError::field(
                        &format!("rocket.stages[{k}].drop_s"),
                        format!(
                            "{} s, but rocket.stages[{j}] below it is never dropped (stages are listed from the bottom; a stage leaves only after those below it)",
                            num(d)
                        ),
                    ))
                }
                Some(dj) if dj > d => {
                    return Err(ProblemError::field(
                        &format!("rocket.stages[{k}].drop_s"),
                        format!(
                            "{} s is before rocket.stages[{j}].drop_s = {} s below it: the drops overlap (stages are listed from the bottom; a stage leaves only after those below it)",
                            num(d),
                            num(dj)
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

/// `[rocket.tvc]`.
fn tvc(t: RawTvc, length: f64) -> R<Tvc> {
    let p = "rocket.tvc";
    let mut errs = Errors::default();
    let l = length.max(0.0);
    let gimbal = errs.take(check(
        &format!("{p}.gimbal_from_nose_m"),
        t.gimbal_from_nose_m,
        closed(0.0, 2.0 * l),
    ));
    let acc = errs.take(check_rel(
        &format!("{p}.accelerometer_from_nose_m"),
        t.accelerometer_from_nose_m,
        closed(0.0, l),
        "the accelerometer must lie within rocket.length_m of the nose",
    ));
    let tau = errs.take(check(
        &format!("{p}.servo_time_constant_s"),
        t.servo_time_constant_s,
        closed(1e-4, 10.0),
    ));
    let angle = errs.take(check(
        &format!("{p}.max_angle_deg"),
        t.max_angle_deg,
        Range {
            lo: 0.0,
            hi: 30.0,
            open_lo: true,
            open_hi: false,
        },
    ));
    let rate = errs.take(check(
        &format!("{p}.max_rate_deg_s"),
        t.max_rate_deg_s,
        open_positive(1e4),
    ));
    let on = errs.take(check(&format!("{p}.on_s"), t.on_s, closed(0.0, 1e4)));
    let off = errs.take(check(&format!("{p}.off_s"), t.off_s, closed(0.0, 1e4)));
    let mut q = [0.0; 3];
    for (i, v) in t.q_weights.iter().enumerate() {
        if let Some(v) = errs.take(check(&format!("{p}.q_weights[{i}]"), *v, closed(0.0, 1e6))) {
            q[i] = v;
        }
    }
    let r = errs.take(check(
        &format!("{p}.r_weight"),
        t.r_weight,
        Range {
            lo: 1e-6,
            hi: 1e6,
            open_lo: false,
            open_hi: false,
        },
    ));
    let step = errs.take(check(
        &format!("{p}.schedule_step_s"),
        t.schedule_step_s,
        closed(0.01, 100.0),
    ));
    let all = (|| Some((gimbal?, acc?, tau?, angle?, rate?, on?, off?, r?, step?)))();
    let (gimbal, acc, tau, angle, rate, on, off, r, step) = errs.finish(all)?;
    if off <= on {
        return Err(ProblemError::field(
            &format!("{p}.off_s"),
            format!(
                "is {} s, not after {p}.on_s = {} s (the feedback window)",
                num(off),
                num(on)
            ),
        ));
    }
    if q.iter().all(|v| *v == 0.0) {
        return Err(ProblemError::field(
            &format!("{p}.q_weights"),
            "are all zero: the regulator would weigh no error (give a positive weight to α, θ or q)",
        ));
    }
    Ok(Tvc {
        gimbal_from_nose_m: gimbal,
        accelerometer_from_nose_m: acc,
        servo_time_constant_s: tau,
        max_angle_rad: angle.to_radians(),
        max_rate_radps: rate.to_radians(),
        on_s: on,
        off_s: off,
        q_weights: q,
        r_weight: r,
        schedule: match t.schedule {
            RawSchedule::Frozen => GainSchedule::Frozen,
            RawSchedule::Scheduled => GainSchedule::Scheduled,
        },
        schedule_step_s: step,
    })
}

/// `[rocket.mass_history]`.
fn mass_history(h: RawMassHistory, length: f64) -> R<MassHistory> {
    let p = "rocket.mass_history";
    let mut errs = Errors::default();
    for (i, v) in h.time_s.iter().enumerate() {
        errs.take(check(&format!("{p}.time_s[{i}]"), *v, closed(0.0, 1e5)));
    }
    for (i, v) in h.cg_from_nose_m.iter().enumerate() {
        errs.take(check_rel(
            &format!("{p}.cg_from_nose_m[{i}]"),
            *v,
            closed(0.0, length.max(0.0)),
            "the CG must lie within rocket.length_m of the nose",
        ));
    }
    for (i, v) in h.inertia_transverse_kgm2.iter().enumerate() {
        errs.take(check(
            &format!("{p}.inertia_transverse_kgm2[{i}]"),
            *v,
            open_positive(1e12),
        ));
    }
    for (i, v) in h.inertia_axial_kgm2.iter().enumerate() {
        errs.take(check(
            &format!("{p}.inertia_axial_kgm2[{i}]"),
            *v,
            open_positive(1e12),
        ));
    }
    let cg = errs.take(table(
        &format!("{p}.time_s"),
        h.time_s.clone(),
        &format!("{p}.cg_from_nose_m"),
        h.cg_from_nose_m,
    ));
    let it = errs.take(table(
        &format!("{p}.time_s"),
        h.time_s.clone(),
        &format!("{p}.inertia_transverse_kgm2"),
        h.inertia_transverse_kgm2,
    ));
    let ix = errs.take(table(
        &format!("{p}.time_s"),
        h.time_s,
        &format!("{p}.inertia_axial_kgm2"),
        h.inertia_axial_kgm2,
    ));
    let all = (|| Some((cg?, it?, ix?)))();
    let (cg, it, ix) = errs.finish(all)?;
    // Principal moments of a rigid body obey I_x ≤ I_y + I_z = 2 I_T.
    for (i, (x, t)) in ix.ys().iter().zip(it.ys()).enumerate() {
        check_rel(
            &format!("{p}.inertia_axial_kgm2[{i}]"),
            *x,
            closed(0.0, 2.0 * t),
            "a rigid body's axial inertia is at most 2 × the transverse one",
        )?;
    }
    Ok(MassHistory {
        cg_from_nose_m: cg,
        inertia_transverse_kgm2: it,
        inertia_axial_kgm2: ix,
    })
}

/// `rocket.thrust.nozzle_exit_area_m2` and `reference_pressure_pa`: the pressure thrust.
fn pressure_thrust(th: &RawThrust, p: &str) -> R<Option<PressureThrust>> {
    match (th.nozzle_exit_area_m2, th.reference_pressure_pa) {
        (None, None) => Ok(None),
        (None, Some(_)) => Err(ProblemError::field(
            &format!("{p}.reference_pressure_pa"),
            format!(
                "needs {p}.nozzle_exit_area_m2 (the pressure thrust is (p_ref − p_a) × exit area)"
            ),
        )),
        (Some(a), pref) => Ok(Some(PressureThrust {
            exit_area_m2: check(&format!("{p}.nozzle_exit_area_m2"), a, open_positive(100.0))?,
            reference_pressure_pa: check(
                &format!("{p}.reference_pressure_pa"),
                pref.unwrap_or(101_325.0),
                closed(0.0, 2e5),
            )?,
        })),
    }
}

/// `[rocket.thrust]`: a table or a RASP `.eng` file, scaled in force and time.
fn thrust(th: RawThrust, base_dir: &Path, p: &str) -> R<ThrustCurve> {
    let scale = check(&format!("{p}.scale"), th.scale, positive())?;
    let time_scale = check(&format!("{p}.time_scale"), th.time_scale, positive())?;
    let (t, f) = match (th.time_s, th.force_n, th.eng_file) {
        (Some(t), Some(f), None) => (t, f),
        (None, None, Some(file)) => {
            let path = base_dir.join(&file);
            let field = &format!("{p}.eng_file");
            let text = crate::problem::read_limited(&path).map_err(|e| {
                ProblemError::field(field, format!("cannot read '{}': {e}", path.display()))
            })?;
            let (t, f) = parse_eng(&text, &path.display().to_string())
                .map_err(|m| ProblemError::field(field, m.to_string()))?;
            if t.len() > MAX_BREAKPOINTS {
                return Err(ProblemError::field(
                    field,
                    format!(
                        "'{}' has {} thrust points (at most {MAX_BREAKPOINTS})",
                        path.display(),
                        t.len()
                    ),
                ));
            }
            (t, f)
        }
        (None, None, None) => {
            return Err(ProblemError::field(
                p,
                "give either time_s and force_n, or eng_file",
            ))
        }
        (Some(_), None, _) => {
            return Err(ProblemError::field(
                &format!("{p}.force_n"),
                "missing (time_s is given)",
            ))
        }
        (None, Some(_), _) => {
            return Err(ProblemError::field(
                &format!("{p}.time_s"),
                "missing (force_n is given)",
            ))
        }
        (Some(_), Some(_), Some(_)) => {
            return Err(ProblemError::field(
                &format!("{p}.eng_file"),
                "give either time_s and force_n, or eng_file, not both",
            ))
        }
    };
    let tbl = table(&format!("{p}.time_s"), t, &format!("{p}.force_n"), f)?;
    let t: Vec<f64> = tbl.xs().iter().map(|v| v * time_scale).collect();
    let f: Vec<f64> = tbl.ys().iter().map(|v| v * scale).collect();
    if let Some((i, v)) = f.iter().enumerate().find(|(_, v)| **v < 0.0) {
        return Err(ProblemError::field(
            &format!("{p}.force_n"),
            format!("entry {i} is {v} N (thrust must be ≥ 0)"),
        ));
    }
    if t[0] < 0.0 {
        return Err(ProblemError::field(
            &format!("{p}.time_s"),
            format!("first time {} s is negative (must be ≥ 0)", t[0]),
        ));
    }
    ThrustCurve::new(p, t, f).map_err(|m| {
        let msg = match m {
            ModelError::Thrust { message, .. } => message,
            other => other.to_string(),
        };
        ProblemError::field(&format!("{p}.force_n"), msg)
    })
}

/// `[rocket.aero]`: the tabulated stability-derivative model (Cochran 1980 Table 3); the
/// centre of pressure within two body lengths of the nose.
fn aero(a: RawAero, length: f64, p: &str) -> R<Tabulated> {
    let aero = Tabulated::new(
        // A reference area and length of the body: at most its length squared, and its length.
        check_rel(
            &format!("{p}.reference_area_m2"),
            a.reference_area_m2,
            open_positive(length * length),
            "at most rocket.length_m²",
        )?,
        check_rel(
            &format!("{p}.reference_length_m"),
            a.reference_length_m,
            open_positive(length),
            "at most rocket.length_m",
        )?,
        mach_table(
            &format!("{p}.axial_mach"),
            a.axial_mach,
            &format!("{p}.axial_force_coeff"),
            a.axial_force_coeff,
        )?,
        mach_table(
            &format!("{p}.mach"),
            a.mach.clone(),
            &format!("{p}.normal_force_slope_per_rad"),
            a.normal_force_slope_per_rad,
        )?,
        mach_table(
            &format!("{p}.mach"),
            a.mach.clone(),
            &format!("{p}.pitch_damping_cmq"),
            a.pitch_damping_cmq,
        )?,
        mach_table(
            &format!("{p}.mach"),
            a.mach,
            &format!("{p}.cp_from_nose_m"),
            a.cp_from_nose_m,
        )?,
        Table1::new(
            &format!("{p}.roll_damping_clp"),
            vec![0.0],
            vec![check(
                &format!("{p}.roll_damping_clp"),
                a.roll_damping_clp,
                closed(-1e4, 1e2),
            )?],
        )
        .map_err(|m| ProblemError::field(&format!("{p}.roll_damping_clp"), m.to_string()))?,
    )
    .map_err(|m| ProblemError::field(&format!("{p}.mach"), m.to_string()))?;
    if aero.axial_table().ys().iter().all(|&c| c < 0.0) {
        return Err(ProblemError::field(
            &format!("{p}.axial_force_coeff"),
            "every entry is negative: C_A is positive for drag (a negative axial coefficient pushes the rocket forward)",
        ));
    }
    // Magnitudes no rocket has (a flat plate's C_A is about 1.2, a slender body's C_Nα 2 to
    // 30 per rad, C_mq down to some −10⁴): beyond them the flight cannot be integrated.
    for (key, tab, lo, hi) in [
        (
            &format!("{p}.axial_force_coeff"),
            aero.axial_table(),
            -10.0,
            100.0,
        ),
        (
            &format!("{p}.normal_force_slope_per_rad"),
            aero.normal_table(),
            -100.0,
            1000.0,
        ),
        (
            &format!("{p}.pitch_damping_cmq"),
            aero.cmq_table(),
            -1e6,
            1e3,
        ),
    ] {
        for (i, v) in tab.ys().iter().enumerate() {
            check(&format!("{key}[{i}]"), *v, closed(lo, hi))?;
        }
    }
    for (i, v) in aero.cp_table().ys().iter().enumerate() {
        check(
            &format!("{p}.cp_from_nose_m[{i}]"),
            *v,
            closed(0.0, 2.0 * length),
        )?;
    }
    Ok(aero)
}

fn mach_table(fx: &str, x: Option<Vec<f64>>, fy: &str, y: RawCoefficient) -> R<Table1> {
    let (x, y) = match (x, y) {
        // One number: the same value at every Mach breakpoint (so it shares the grid of the
        // tables beside it), or a table of one entry when there are no breakpoints.
        (Some(x), RawCoefficient::Constant(v)) => {
            let n = x.len();
            (x, vec![v; n])
        }
        (None, RawCoefficient::Constant(v)) => (vec![0.0], vec![v]),
        (Some(x), RawCoefficient::Table(y)) => (x, y),
        (None, RawCoefficient::Table(_)) => {
            return Err(ProblemError::field(
                fx,
                format!("missing: {fy} is a table, and needs its Mach breakpoints (or give {fy} as one number)"),
            ))
        }
    };
    if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| **v < 0.0) {
        return Err(ProblemError::field(
            fx,
            format!("entry {i} is {v} (Mach numbers must be ≥ 0)"),
        ));
    }
    table(fx, x, fy, y)
}

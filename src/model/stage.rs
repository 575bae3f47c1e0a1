//! Stages of a multi-stage rocket: motors with their own ignition times, propellant and inert
//! masses, altitude-dependent thrust and drop times (Radulescu 2016 §6: the Aerobee 150A's solid
//! booster burns from 0 s and falls away at burnout, its liquid sustainer burns from 0.3 s to
//! 51.5 s; "a multi-stage rocket can be built by concatenating stage segments").
//!
//! Stages are listed from the bottom of the stack: a stage can leave only after every stage
//! listed before it. Each stage's propellant burns in proportion to its own delivered impulse
//! (constant effective exhaust velocity, as for one motor: Cochran 1980 App. C); at its drop
//! time the stage takes its inert mass and any propellant left with it. The dropped stage
//! leaves with the vehicle's velocity, so the drop is no impulse on what flies on: the velocity
//! is continuous and the momentum m v of the whole is conserved.

use super::aero::Aerodynamics;
use super::rocket::PressureThrust;
use super::thrust::ThrustCurve;
use super::ModelError;
use crate::numerics::table::Table1;

/// One stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    pub name: String,
    /// Ignition time, s from the first ignition.
    pub ignition_s: f64,
    /// Time the stage leaves the vehicle (`None`: it flies to the end).
    pub drop_s: Option<f64>,
    pub propellant_kg: f64,
    /// Structure that leaves with the stage at its drop (flies on when there is no drop).
    pub inert_kg: f64,
    /// Thrust table, time from the stage's own ignition.
    pub thrust: ThrustCurve,
    /// The thrust follows ambient pressure: F = F_table + (p_ref − p_a) A_e.
    pub pressure: Option<PressureThrust>,
    /// The thrust multiplied by a factor tabulated against altitude (Radulescu 2016 appendix
    /// code, `thrust_alt_factor` vs `thrust_alt_m`: the sustainer's thrust ratio, Fig. 15).
    pub altitude_factor: Option<Table1>,
    /// The vehicle's aerodynamics while this stage is attached (`None`: the rocket's own, or
    /// those of a stage below it).
    pub aero: Option<Aerodynamics>,
}

/// Ambient conditions a thrust may depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ambient {
    pub pressure_pa: f64,
    /// Altitude above sea level, m.
    pub altitude_m: f64,
}

impl Stage {
    #[inline]
    pub fn attached(&self, t: f64) -> bool {
        self.drop_s.is_none_or(|d| t < d)
    }

    /// The table thrust at time t (zero once dropped) and the burnt fraction of its propellant.
    #[inline]
    fn table_force_and_fraction(&self, t: f64) -> (f64, f64) {
        let (f, frac) = self.thrust.force_and_fraction(t - self.ignition_s);
        if self.attached(t) {
            (f, frac)
        } else {
            (0.0, frac)
        }
    }

    /// The delivered thrust for the table thrust `f` at ambient conditions `ambient`.
    #[inline]
    fn delivered(&self, f: f64, ambient: Option<Ambient>) -> f64 {
        let Some(a) = ambient else { return f };
        if f <= 0.0 {
            return f;
        }
        let mut out = f;
        if let Some(k) = &self.altitude_factor {
            out *= k.eval(a.altitude_m);
        }
        if let Some(p) = self.pressure {
            out += (p.reference_pressure_pa - a.pressure_pa) * p.exit_area_m2;
        }
        out.max(0.0)
    }

    /// The stage's table thrust, mass flow and mass lost by time t.
    fn burn(&self, t: f64) -> StageBurn {
        let (f, frac) = self.table_force_and_fraction(t);
        let lost = if self.attached(t) {
            self.propellant_kg * frac
        } else {
            self.propellant_kg + self.inert_kg
        };
        StageBurn {
            table_thrust_n: f,
            mass_flow_kgps: self.propellant_kg * f / self.thrust.total_impulse(),
            mass_lost_kg: lost,
        }
    }

    /// The same stage with its impulse scaled by `impulse` and its burn stretched by `time`
    /// (Monte Carlo tolerances); a drop after burnout moves with the stretched burnout.
    fn scaled(&self, impulse: f64, time: f64) -> Result<Stage, ModelError> {
        Ok(Stage {
            thrust: self.thrust.scaled(impulse, time)?,
            drop_s: self
                .drop_s
                .map(|d| self.ignition_s + (d - self.ignition_s) * time.max(1.0)),
            ..self.clone()
        })
    }
}

struct StageBurn {
    table_thrust_n: f64,
    mass_flow_kgps: f64,
    mass_lost_kg: f64,
}

/// The staged rocket's motors.
#[derive(Clone, Debug, PartialEq)]
pub struct Staging {
    pub stages: Vec<Stage>,
}

/// The stages' sum at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StagingState {
    pub table_thrust_n: f64,
    pub mass_flow_kgps: f64,
    pub mass_lost_kg: f64,
}

impl Staging {
    /// Table thrust, mass flow out and mass lost (burnt propellant plus dropped stages) at t.
    #[inline]
    pub fn state(&self, t: f64) -> StagingState {
        let mut s = StagingState {
            table_thrust_n: 0.0,
            mass_flow_kgps: 0.0,
            mass_lost_kg: 0.0,
        };
        for st in &self.stages {
            let b = st.burn(t);
            s.table_thrust_n += b.table_thrust_n;
            s.mass_flow_kgps += b.mass_flow_kgps;
            s.mass_lost_kg += b.mass_lost_kg;
        }
        s
    }

    /// The delivered thrust at time t: each attached stage's table thrust at its altitude
    /// factor and pressure thrust.
    #[inline]
    pub fn thrust(&self, t: f64, ambient: Option<Ambient>) -> f64 {
        self.stages
            .iter()
            .map(|st| st.delivered(st.table_force_and_fraction(t).0, ambient))
            .sum()
    }

    /// Whether the thrust depends on the ambient conditions.
    pub fn needs_ambient(&self) -> bool {
        self.stages
            .iter()
            .any(|s| s.pressure.is_some() || s.altitude_factor.is_some())
    }

    /// The aerodynamics at time t: those of the lowest attached stage that has its own.
    #[inline]
    pub fn aero_at(&self, t: f64) -> Option<&Aerodynamics> {
        self.stages
            .iter()
            .find(|s| s.aero.is_some() && s.attached(t))
            .and_then(|s| s.aero.as_ref())
    }

    /// Mass that leaves the vehicle by the end: every stage's propellant, and the inert mass
    /// of the stages that are dropped.
    pub fn total_mass_loss(&self) -> f64 {
        self.stages
            .iter()
            .map(|s| s.propellant_kg + if s.drop_s.is_some() { s.inert_kg } else { 0.0 })
            .sum()
    }

    /// The sum of the stages' table thrusts as one curve on the union of their breakpoints
    /// and drop times (exact between them: each stage is piecewise linear), for the integrator's
    /// restart times, the burnout time and the peak thrust.
    pub fn combined_curve(&self) -> Result<ThrustCurve, ModelError> {
        let mut knots: Vec<f64> = Vec::new();
        // A stage's thrust steps at its ignition (from zero to its first value) and after its
        // table's end (to zero): knots just before the one and just after the other keep the
        // summed curve's linear interpolation to those steps.
        let eps = |t: f64| 1e-9 * t.abs().max(1.0);
        for s in &self.stages {
            let b = s.thrust.breakpoints();
            knots.extend(b.iter().map(|x| x + s.ignition_s));
            if s.ignition_s > 0.0 {
                knots.push(s.ignition_s - eps(s.ignition_s));
            }
            if let Some(last) = b.last() {
                let end = s.ignition_s + last;
                knots.push(end + eps(end));
            }
            if let Some(d) = s.drop_s {
                knots.push(d);
            }
        }
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let force: Vec<f64> = knots
            .iter()
            .map(|&t| self.state(t).table_thrust_n)
            .collect();
        ThrustCurve::new("rocket.stages", knots, force)
    }

    /// Every stage's impulse scaled by `impulse` and burn stretched by `time`.
    pub fn scaled(&self, impulse: f64, time: f64) -> Result<Staging, ModelError> {
        Ok(Staging {
            stages: self
                .stages
                .iter()
                .map(|s| s.scaled(impulse, time))
                .collect::<Result<_, _>>()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stage(ign: f64, drop: Option<f64>) -> Stage {
        Stage {
            name: "s".into(),
            ignition_s: ign,
            drop_s: drop,
            propellant_kg: 10.0,
            inert_kg: 5.0,
            thrust: ThrustCurve::new("t", vec![0.0, 2.0], vec![1000.0, 1000.0]).unwrap(),
            pressure: None,
            altitude_factor: None,
            aero: None,
        }
    }

    /// Propellant burns with the stage's impulse; a drop takes its inert mass and what is left.
    #[test]
    fn mass_follows_each_stage_and_the_drops() {
        let s = Staging {
            stages: vec![stage(0.0, Some(3.0)), stage(1.0, None)],
        };
        let at = |t| s.state(t);
        assert_eq!(at(0.5).mass_lost_kg, 2.5);
        assert_eq!(at(0.5).table_thrust_n, 1000.0);
        assert_eq!(at(1.5).table_thrust_n, 2000.0);
        assert!((at(1.5).mass_flow_kgps - 10.0).abs() < 1e-12);
        assert!((at(2.5).mass_lost_kg - (10.0 + 7.5)).abs() < 1e-12);
        assert!((at(3.0).mass_lost_kg - (15.0 + 10.0)).abs() < 1e-12);
        assert_eq!(s.total_mass_loss(), 25.0);
        let c = s.combined_curve().unwrap();
        // The steps at the second stage's ignition and after each table's end are kept.
        assert!(c.breakpoints().contains(&1.0) && c.breakpoints().contains(&3.0));
        assert_eq!(c.peak(), 2000.0);
        assert!(c.force(1.0 - 1e-8) < 1000.1 && c.force(1.0) == 2000.0);
        assert_eq!(c.force(3.0 + 1e-8), 0.0);
    }

    /// The altitude factor multiplies the table thrust; the pressure term adds (p_ref − p_a) A_e.
    #[test]
    fn delivered_thrust_follows_the_ambient() {
        let mut s = stage(0.0, None);
        s.altitude_factor = Some(Table1::new("k", vec![0.0, 1000.0], vec![1.0, 1.2]).unwrap());
        let a = Ambient {
            pressure_pa: 50_000.0,
            altitude_m: 500.0,
        };
        assert!((s.delivered(1000.0, Some(a)) - 1100.0).abs() < 1e-9);
        s.altitude_factor = None;
        s.pressure = Some(PressureThrust {
            exit_area_m2: 0.01,
            reference_pressure_pa: 101_325.0,
        });
        assert!((s.delivered(1000.0, Some(a)) - (1000.0 + 513.25)).abs() < 1e-9);
        assert_eq!(s.delivered(0.0, Some(a)), 0.0);
        assert_eq!(s.delivered(1000.0, None), 1000.0);
    }
}

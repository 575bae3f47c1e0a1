//! The one scenario type: a launcher carrying one or more rounds of one rocket type, aimed,
//! in an environment, flown to an end condition. A single rocket on Cochran's pivot launcher is
//! a scenario of one round; a salvo from Christensen & Richardson's vehicle launcher is one of
//! many. Plain validated data in SI units; `sim` flies it.

use super::dispersion::{LaunchVariation, RoundVariation};
use super::environment::Environment;
use super::imperfection::RoundDraw;
use super::launch::Launch;
use super::launcher::{LauncherModel, PartBody};
use super::rail::Rail;
use super::rocket::Rocket;
use super::rounds::{Draws, Rounds};
use super::ModelError;
use crate::numerics::IntegratorSettings;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndCondition {
    /// Stop at this time after the round's ignition, s.
    Time { t_s: f64 },
    /// Stop when the centre of mass is this far downrange (along the azimuth), m.
    Range { x_m: f64 },
    /// Stop when the centre of mass reaches the ground.
    Impact,
    /// Stop when the rocket's aft end leaves the tube (the last contact for an open rail).
    TubeExit,
}

impl EndCondition {
    /// The end point lies on the ground plane (an impact, or a range): its misses are along
    /// and across the launch azimuth, the vertical one zero by construction.
    pub fn on_the_ground(self) -> bool {
        matches!(self, EndCondition::Impact | EndCondition::Range { .. })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The rocket every round flies, with its own imperfection (each round adds its draw).
    pub rocket: Rocket,
    /// The launcher, with every tube loaded.
    pub launcher: LauncherModel,
    pub rounds: Rounds,
    pub env: Environment,
    pub launch: Launch,
    pub rail: Rail,
    /// Start with the launcher in static equilibrium under the rockets' weight (otherwise at
    /// its unloaded position).
    pub start_in_equilibrium: bool,
    pub end: EndCondition,
    /// Give up (error) if a round has not reached the end condition by this time after its
    /// ignition, s.
    pub max_time_s: f64,
    pub integrator: IntegratorSettings,
    /// The free-flight equations: 6-DOF, or planar 3-DOF.
    pub model: super::flight_model::FlightModel,
}

impl Scenario {
    /// The rigid-launcher baseline: every launcher degree of freedom locked.
    pub fn rigid(&self) -> Scenario {
        Scenario {
            launcher: self.launcher.locked(),
            ..self.clone()
        }
    }

    /// Perfect rockets from the same launcher: no imperfection; rounds that draw
    /// imperfections draw zeros (so each round still reports its, zero, draw).
    pub fn nominal(&self) -> Scenario {
        let mut s = self.clone();
        s.rocket = s.rocket.without_imperfections();
        s.rounds.rockets.clear();
        s.rounds.draws = match s.rounds.draws {
            Draws::None => Draws::None,
            _ => Draws::Explicit(vec![RoundDraw::default(); s.rounds.order.len()]),
        };
        s
    }

    /// One Monte Carlo sample of this scenario: the launch drawn as `launch` (aim errors, the
    /// launcher's frequency and damping tolerances, a steady wind added to the problem's) and
    /// each round in firing order as `rounds` ([`Rocket::varied`]). Extra round variations
    /// beyond the firing order are ignored; missing ones leave the round nominal.
    pub fn varied(
        &self,
        launch: &LaunchVariation,
        rounds: &[RoundVariation],
    ) -> Result<Scenario, ModelError> {
        let mut s = self.clone();
        if !launch.is_identity() {
            s.launch.elevation_rad += launch.elevation_error_rad;
            s.launch.azimuth_rad += launch.azimuth_error_rad;
            s.launcher = s
                .launcher
                .aimed(launch.elevation_error_rad)
                .with_tolerances(launch.frequency_scale, launch.damping_scale);
            s.env.wind_mps += launch.wind();
        }
        if rounds.iter().any(|v| !v.is_identity()) {
            s.rounds.rockets = rounds
                .iter()
                .take(s.rounds.order.len())
                .map(|v| s.rocket.varied(v))
                .collect::<Result<_, _>>()?;
        }
        Ok(s)
    }

    /// The rockets at rest in the tubes marked `loaded`, as rigid parts of the launcher.
    pub fn carried(&self, loaded: &[bool]) -> Vec<PartBody> {
        self.rounds
            .tubes
            .iter()
            .zip(loaded)
            .filter(|(_, &on)| on)
            .map(|(t, _)| t.carried_rocket(&self.rocket))
            .collect()
    }

    /// Rounds fired per ripple.
    pub fn rounds_per_ripple(&self) -> usize {
        self.rounds.order.len()
    }
}

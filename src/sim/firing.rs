//! The firing driver (docs/design.md §1; Christensen & Richardson 1977, §III): the rounds of a
//! scenario fired one after another from its launcher, the launcher's state carried from each
//! round to the next. A single rocket is the one round of a one-round scenario.
//!
//! For each round, in firing order: the launcher moves alone (`sim::chain` without a rocket)
//! under its springs, gravity and the exhaust impingement of the rounds already gone, up to the
//! ignition; then the round's contact phases (`sim::contact`: detent, guidance, tip-off) with
//! the rocket as the last body of the chain; then its free flight (`sim::flight`), inside the
//! tube to the muzzle and on to the end condition; the launcher — now without that round's mass
//! and inertia — goes on alone. Launcher and rocket do not interact after the last contact ("no
//! interference occurs between the rocket and the launcher after release", §IV).

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde::Serialize;

use super::chain::ChainState;
use super::flight::{FlightPlan, Muzzle};
use super::record::{Attitude, EogState, Recorder, Trajectory};
use super::ripple::RippleRun;
use super::simulator::Simulator;
use super::SimError;
use crate::model::imperfection::RoundDraw;
use crate::model::launcher::Property;
use crate::model::rocket::Rocket;

/// One fired round.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Round {
    pub ripple: usize,
    /// Position in the firing order (0-based).
    pub firing: usize,
    pub tube: usize,
    pub ignition_s: f64,
    /// Times after ignition.
    pub eog_after_ignition_s: f64,
    pub exit_after_ignition_s: f64,
    pub exit_speed_mps: f64,
    pub exit_spin_hz: f64,
    /// The round's own draw, when the rounds draw imperfections (added to the rocket's).
    #[serde(rename = "imperfection", skip_serializing_if = "Option::is_none")]
    pub draw: Option<RoundDraw>,
    /// At the last contact and at tube exit, relative to the aim axis.
    pub at_eog: Attitude,
    pub at_exit: Attitude,
    /// Static relaxation of the tube axis under the weight removed so far (pitch, yaw), rad.
    pub relaxation_bias_rad: [f64; 2],
    /// Tube-exit attitude with the relaxation bias removed when the scenario strips it.
    pub measured: Attitude,
    /// The launcher after this round has left (`<name>_after_<unit>`, e.g. the pod frequency
    /// of a vehicle launcher).
    #[serde(flatten)]
    pub launcher_after: BTreeMap<String, f64>,
    /// Impact point (earth x, y), m, when the rounds fly to impact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact_m: Option<[f64; 2]>,
    /// The round's trajectory (times after its ignition).
    #[serde(skip)]
    pub trajectory: Trajectory,
    /// The launch conditions at the last contact.
    #[serde(skip)]
    pub eog: EogState,
}

/// Launcher joint angles at one instant of the ripple, rad (launcher joints in chain order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LauncherSample {
    pub t_s: f64,
    pub angles_rad: Vec<f64>,
}

/// One ripple: every round of the firing order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Ripple {
    pub rounds: Vec<Round>,
    /// Launcher history at the integrator's accepted steps (when recorded).
    pub launcher: Vec<LauncherSample>,
    pub steps: usize,
}

/// Every ripple of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Firing {
    pub ripples: Vec<Ripple>,
}

impl Firing {
    /// Every round of every ripple, ripple by ripple.
    pub fn rounds(&self) -> impl Iterator<Item = &Round> {
        self.ripples.iter().flat_map(|r| r.rounds.iter())
    }
}

/// `<name>_<when>_<unit>` keys of launcher properties.
pub fn property_map(props: &[Property], when: &str) -> BTreeMap<String, f64> {
    props
        .iter()
        .map(|p| (format!("{}_{when}_{}", p.name, p.unit), p.value))
        .collect()
}

impl Simulator {
    /// Fire every ripple (in parallel; each ripple has its own seeded stream, so the result
    /// does not depend on the thread count).
    pub fn fire(&self, record: bool) -> Result<Firing, SimError> {
        use rayon::prelude::*;
        let ripples = (0..self.scenario.rounds.ripples)
            .into_par_iter()
            .map(|r| self.ripple(r, record))
            .collect::<Result<_, _>>()?;
        Ok(Firing { ripples })
    }

    /// The trajectory of the first round of the first ripple (the flight of a one-round
    /// scenario). `record` keeps every accepted step as a sample.
    pub fn run(&self, record: bool) -> Result<Trajectory, SimError> {
        let mut ripple = self.ripple_rounds(0, record, 1)?;
        Ok(ripple.rounds.swap_remove(0).trajectory)
    }

    /// The launch conditions of the first round (the state at its last contact).
    pub fn eog_state(&self) -> Result<EogState, SimError> {
        Ok(self.ripple_rounds(0, false, 1)?.rounds[0].eog)
    }

    /// The first round's free flight alone, from given launch conditions: the end point. The
    /// linearised free-flight map (launch conditions → final deviations) is built from it.
    pub fn fly_from_eog(&self, eog: &EogState) -> Result<super::record::PointSummary, SimError> {
        let s = &self.scenario;
        let rocket = self.round_rocket(
            0,
            s.rounds.draws.draw(1, 0).as_ref().and_then(|d| d.first()),
        );
        let travel0 = s.rail.total_travel_m();
        let mut loaded = vec![true; s.rounds.tubes.len()];
        loaded[s.rounds.order[0]] = false;
        let axis = self
            .launcher_chain(&loaded)
            .kinematics(&ChainState::zeros())
            .frame_rot(self.n_launcher())
            .column(0)
            .into();
        let plan = FlightPlan {
            rocket: &rocket,
            env: &s.env,
            integrator: &s.integrator,
            model: s.model,
            tvc: self.tvc.as_deref(),
            azimuth_rad: s.launch.azimuth_rad,
            end: s.end,
            max_time_s: s.max_time_s,
            muzzle: s
                .rounds
                .tube_exit_travel_m
                .filter(|&x| x > travel0)
                .map(|exit| Muzzle {
                    travel_at_eog_m: travel0,
                    exit_travel_m: exit,
                    axis,
                }),
        };
        Ok(plan.fly(eog, &mut Recorder::new(false))?.end)
    }

    /// The rocket of the round at position `firing` of the order (its own rocket when the
    /// rounds differ, a Monte Carlo sample), with its imperfection draw.
    pub(crate) fn round_rocket(&self, firing: usize, draw: Option<&RoundDraw>) -> Cow<'_, Rocket> {
        let own = self
            .scenario
            .rounds
            .rockets
            .get(firing)
            .unwrap_or(&self.scenario.rocket);
        match draw {
            None => Cow::Borrowed(own),
            Some(d) => {
                let mut r = own.clone();
                r.imperfection = r.imperfection.plus(&d.to_imperfection());
                Cow::Owned(r)
            }
        }
    }

    /// Fire one ripple.
    pub fn ripple(&self, ripple: usize, record: bool) -> Result<Ripple, SimError> {
        self.ripple_rounds(ripple, record, usize::MAX)
    }

    /// Fire the first `limit` rounds of ripple `ripple`.
    fn ripple_rounds(&self, ripple: usize, record: bool, limit: usize) -> Result<Ripple, SimError> {
        RippleRun::start(self, ripple, record)?.fire(limit)
    }
}

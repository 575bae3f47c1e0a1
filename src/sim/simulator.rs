//! A scenario ready to fly: its rail resolved once, its exhaust impingement tabulated once, and
//! the chains its rounds fly on.

use std::sync::Arc;

use nalgebra::Vector3;

use super::chain::{Chain, ChainDynamics, ChainState, MAX_JOINTS};
use super::contact::ContactRun;
use super::impingement::Exhaust;
use super::rail::ResolvedRail;
use super::tvc::TvcLaw;
use super::{Phase, SimError};
use crate::model::launcher::{JointKind, Property};
use crate::model::rocket::Rocket;
use crate::model::scenario::Scenario;
use crate::numerics::{IntegratorSettings, Method, Tolerances};

/// A static sag under the rockets' weight above this (50 mrad, 2.9°) draws a warning: the
/// launcher then points the rocket visibly off its laid elevation before it moves (the laying
/// would have to correct it), and the joints' linear springs and the small-angle reading of the
/// launcher's motion (Cochran 1980 App. B's linearised launcher) are stretched. Real launchers
/// of this class sag a few mrad (the bundled problems: at most 7.7 mrad, the 1977 vehicle
/// launcher; `tests/invariants.rs`).
pub const SAG_WARNING_RAD: f64 = 0.05;

/// A scenario ready to fly.
#[derive(Clone, Debug)]
pub struct Simulator {
    pub(crate) scenario: Scenario,
    pub(crate) rail: ResolvedRail,
    pub(crate) exhaust: Option<Exhaust>,
    /// The thrust-vector control law, from the nominal flight (`None`: no controller).
    pub(crate) tvc: Option<Arc<TvcLaw>>,
}

impl Simulator {
    /// Resolve the rail (see [`ResolvedRail::resolve`]: for a spin rate at end of guidance the
    /// twist is solved from the nominal rocket on the rigid launcher, flown from the first tube
    /// fired with the other tubes loaded, at tight tolerances independent of the scenario's
    /// integrator settings) and tabulate the exhaust impingement.
    pub fn new(scenario: Scenario) -> Result<Simulator, SimError> {
        let mut reference = scenario.nominal().rigid();
        reference.integrator = IntegratorSettings::uniform(
            Method::DormandPrince,
            Tolerances {
                rtol: 1e-12,
                atol: 1e-12,
                ..Tolerances::default()
            },
        );
        let mut probe = Simulator {
            scenario: reference,
            rail: ResolvedRail::with_lead(&scenario.rail, 0.0),
            exhaust: None,
            tvc: None,
        };
        let rail = ResolvedRail::resolve(&scenario.rail, &mut |trial| {
            probe.rail = trial;
            probe.speed_at_last_contact()
        })?;
        let exhaust = match &scenario.rounds.impingement {
            Some(model) => {
                let g_along = scenario.env.gravity_at(&Vector3::zeros()).z
                    * scenario.launch.elevation_rad.sin();
                Some(Exhaust::new(
                    &scenario.rocket,
                    model,
                    scenario.rail.detent_force_n,
                    g_along,
                )?)
            }
            None => None,
        };
        let mut sim = Simulator {
            scenario,
            rail,
            exhaust,
            tvc: None,
        };
        if let Some(tvc) = sim.scenario.rocket.tvc.clone() {
            // The reference: the nominal flight with the gimbal centred (`sim::tvc`), to the
            // end of the feedback window, sampled at least every 0.05 s (the reference is
            // interpolated linearly between the samples).
            let mut scenario = sim.scenario.nominal();
            scenario.end = crate::model::scenario::EndCondition::Time {
                t_s: tvc.off_s + 1.0,
            };
            scenario.integrator.tolerances.h_max = scenario.integrator.tolerances.h_max.min(0.05);
            let window = |eog_s: f64| {
                SimError::Input {
                key: "rocket.tvc.off_s",
                message: format!(
                    "{} s is not after the end of guidance at {eog_s:.4} s: the feedback window must reach free flight",
                    tvc.off_s
                ),
            }
            };
            let reference = match sim.with_scenario(scenario).run(true) {
                Err(SimError::EndBeforeEog { eog_s, .. }) => return Err(window(eog_s)),
                r => r?,
            };
            if tvc.off_s <= reference.summary.eog.t_s {
                return Err(window(reference.summary.eog.t_s));
            }
            sim.tvc = Some(Arc::new(TvcLaw::from_nominal(
                &sim.scenario.rocket,
                &tvc,
                &sim.scenario.env,
                &reference.samples,
            )?));
        }
        Ok(sim)
    }

    /// The thrust-vector control law (a rocket with `[rocket.tvc]`).
    pub fn tvc_law(&self) -> Option<&TvcLaw> {
        self.tvc.as_deref()
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The resolved rail.
    pub fn rail(&self) -> &ResolvedRail {
        &self.rail
    }

    /// The same simulator (same rail hardware, same impingement table) flying a variant of
    /// the scenario: the rigid and nominal runs of one design, a turned imperfection, other
    /// integrator settings. The variant must keep the nominal rocket, the rail and the
    /// environment (use [`Simulator::variant`] when it may not).
    pub fn with_scenario(&self, scenario: Scenario) -> Simulator {
        Simulator {
            scenario,
            rail: self.rail,
            exhaust: self.exhaust.clone(),
            tvc: self.tvc.clone(),
        }
    }

    /// A simulator for `scenario`, reusing this one's rail and impingement table when the
    /// scenario has the same nominal rocket on the same rigid launcher (a launcher frequency,
    /// damping or imperfection changed), resolving them anew otherwise.
    pub fn variant(&self, scenario: Scenario) -> Result<Simulator, SimError> {
        if scenario.nominal().rigid() == self.scenario.nominal().rigid() {
            Ok(self.with_scenario(scenario))
        } else {
            Simulator::new(scenario)
        }
    }

    /// Every launcher degree of freedom locked.
    pub fn rigid(&self) -> Simulator {
        self.with_scenario(self.scenario.rigid())
    }

    /// Perfect rockets.
    pub fn nominal(&self) -> Simulator {
        self.with_scenario(self.scenario.nominal())
    }

    /// Number of launcher joints.
    pub(crate) fn n_launcher(&self) -> usize {
        self.scenario.launcher.joint_count()
    }

    /// The launcher alone, carrying the rockets of the tubes still `loaded`.
    pub(crate) fn launcher_chain(&self, loaded: &[bool]) -> Chain {
        let s = &self.scenario;
        Chain::launcher_only(
            s.launcher.chain(&s.carried(loaded)),
            s.launcher.ground(&s.launch),
        )
    }

    /// The chain of the round in `tube` on its rail, the tubes still `loaded` (that one not
    /// among them) carried by the launcher: launcher joints, rail screw, tip-off joints.
    pub(crate) fn rocket_chain(&self, loaded: &[bool], tube: usize) -> Chain {
        let s = &self.scenario;
        Chain::with_rail(
            s.launcher.chain(&s.carried(loaded)),
            s.launcher.ground(&s.launch),
            s.rounds.tubes[tube].rail_start_m,
            self.rail.lead_rad_per_m,
            self.rail.roll_at_start_rad,
            s.rail.tipoff_pivot_from_nose_m,
        )
    }

    /// The chain of the first round fired, every other tube loaded (the single round of a
    /// one-round scenario).
    pub fn first_chain(&self) -> Chain {
        let (loaded, tube) = self.first_round();
        self.rocket_chain(&loaded, tube)
    }

    fn first_round(&self) -> (Vec<bool>, usize) {
        let s = &self.scenario;
        let tube = s.rounds.order[0];
        let mut loaded = vec![true; s.rounds.tubes.len()];
        loaded[tube] = false;
        (loaded, tube)
    }

    pub(crate) fn contact_run<'a>(
        &'a self,
        chain: &'a Chain,
        rocket: &'a Rocket,
        loads: &'a [super::chain::BodyLoad<'a>],
    ) -> ContactRun<'a> {
        let s = &self.scenario;
        ContactRun {
            chain,
            rocket,
            env: &s.env,
            settings: &s.integrator,
            loads,
            detent_force_n: s.rail.detent_force_n,
            guidance_length_m: s.rail.guidance_length_m,
            tipoff_length_m: s.rail.tipoff_length_m,
        }
    }

    /// The free launcher joints (a launcher moving alone between rounds).
    fn launcher_free(&self) -> [bool; MAX_JOINTS] {
        let c = self.scenario.launcher.chain(&[]);
        let mut f = [false; MAX_JOINTS];
        for (fi, j) in f.iter_mut().zip(&c.joints) {
            *fi = j.free;
        }
        f
    }

    /// The launcher moving alone (thrust off, no rocket on a rail), under `loads`.
    pub(crate) fn launcher_dynamics<'a>(
        &'a self,
        chain: &'a Chain,
        loads: &'a [super::chain::BodyLoad<'a>],
    ) -> ChainDynamics<'a> {
        ChainDynamics {
            chain,
            free: self.launcher_free(),
            rocket: &self.scenario.rocket,
            env: &self.scenario.env,
            thrust_on: false,
            with_rocket: false,
            loads,
        }
    }

    /// Static equilibrium of the launcher alone carrying `loaded` (thrust off, no loads).
    pub(crate) fn rest_state(&self, loaded: &[bool]) -> Result<ChainState, SimError> {
        let chain = self.launcher_chain(loaded);
        self.launcher_dynamics(&chain, &[])
            .static_equilibrium(ChainState::zeros())
    }

    /// The state at ignition of the first round: the launcher in static equilibrium under the
    /// rockets' weight with the first round on its rail (thrust off), when the scenario starts
    /// in equilibrium; at its unloaded position otherwise.
    pub(crate) fn initial_state(
        &self,
        chain: &Chain,
        rocket: &Rocket,
    ) -> Result<ChainState, SimError> {
        let y = ChainState::zeros();
        if !self.scenario.start_in_equilibrium {
            return Ok(y);
        }
        self.contact_run(chain, rocket, &[])
            .dynamics(Phase::Detent, false)
            .static_equilibrium(y)
    }

    /// The launcher's static sag under the rockets' weight at ignition, rad: the largest
    /// rotation of a free revolute launcher joint in the static equilibrium with the first round
    /// on its rail (thrust off), whether or not the scenario starts from it. The linear springs
    /// and the laid aim are read as small-angle quantities; [`SAG_WARNING_RAD`] is where that
    /// reading becomes doubtful.
    pub fn static_sag_rad(&self) -> Result<f64, SimError> {
        let chain = self.first_chain();
        let y = self
            .contact_run(&chain, &self.scenario.rocket, &[])
            .dynamics(Phase::Detent, false)
            .static_equilibrium(ChainState::zeros())?;
        Ok(chain.joints[..chain.screw]
            .iter()
            .enumerate()
            .filter(|(_, j)| j.free && j.kind == JointKind::Revolute)
            .map(|(i, _)| y[i].abs())
            .fold(0.0, f64::max))
    }

    /// Speed of the first round's rocket at its last contact, from its initial state.
    fn speed_at_last_contact(&self) -> Result<f64, SimError> {
        let chain = self.first_chain();
        let rocket = &self.scenario.rocket;
        let y0 = self.initial_state(&chain, rocket)?;
        let end = self
            .contact_run(&chain, rocket, &[])
            .fly(y0, &mut |_, _, _| {})?;
        let kin = chain.kinematics(&end.y);
        let ms = rocket.mass_state(end.t);
        Ok(chain
            .rocket_pose(&kin, rocket, ms.cg_from_nose)
            .velocity
            .norm())
    }

    /// Quantities of the launcher carrying the tubes still `loaded` (for the reports).
    pub fn launcher_properties(&self, loaded: &[bool]) -> Vec<Property> {
        let s = &self.scenario;
        s.launcher.properties(&s.carried(loaded))
    }
}

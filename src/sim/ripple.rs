//! One ripple in progress (docs/design.md §1.5; Christensen & Richardson 1977, §III): the
//! launcher state carried from round to round, the rounds already gone (whose exhaust still
//! loads the launcher), the aim, and the history. [`RippleRun::fire`] fires the rounds of the
//! firing order one after another.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::chain::{BodyLoad, Chain, ChainState, MAX_JOINTS};
use super::contact::ContactEnd;
use super::firing::{property_map, LauncherSample, Ripple, Round};
use super::flight::{FlightEnd, FlightPlan, Muzzle};
use super::free_flight;
use super::impingement::exhaust_loads;
use super::record::{
    eog_summary, Attitude, EogState, EogSummary, ImpactSummary, RailSummary, Recorder, Summary,
    Trajectory,
};
use super::simulator::Simulator;
use super::strip::detrend;
use super::SimError;
use crate::model::environment::Ground;
use crate::model::imperfection::RoundDraw;
use crate::model::rocket::Rocket;
use crate::model::rounds::BiasStrip;
use crate::model::scenario::EndCondition;
use crate::numerics::segmented;

pub(crate) struct RippleRun<'a> {
    sim: &'a Simulator,
    ripple: usize,
    record: bool,
    draws: Option<Vec<RoundDraw>>,
    /// Tubes still holding their round.
    loaded: Vec<bool>,
    /// One round only: its start state was solved with it on its rail.
    one_round: bool,
    /// The intended tube axis (rail frame at rest, every round a nominal rigid part).
    aim: Matrix3<f64>,
    /// The launcher (and, before the first round, the rail) state at time `t`.
    y: ChainState,
    t: f64,
    /// (tube, ignition time) of the rounds gone.
    departed: Vec<(usize, f64)>,
    history: Vec<LauncherSample>,
    steps: usize,
    rounds: Vec<Round>,
    /// The exhaust-impingement force of a departed round, by time since its ignition.
    exhaust_force: Box<dyn Fn(f64) -> f64 + Sync + 'a>,
}

/// A round's contact phases, as the free flight needs them.
struct Contact {
    chain: Chain,
    end: ContactEnd,
    eog: EogState,
    eog_summary: EogSummary,
    at_eog: Attitude,
    rec: Recorder,
}

impl<'a> RippleRun<'a> {
    /// The aim and the state at the first ignition: the launcher at rest under the nominal
    /// rounds (each round's drawn imperfection acts from its own ignition; a lateral mass
    /// offset's share of the static sag is left out) when the scenario starts in equilibrium,
    /// unloaded otherwise. One round: the equilibrium is solved with the round on its rail, in
    /// its contact chain, and is the aim as well (the launcher-only equilibrium would cost as
    /// much as the contact phases of a short flight). Several rounds: the launcher-only
    /// equilibrium with every tube loaded; each round starts from the launcher's state with its
    /// rail coordinates zero.
    pub(crate) fn start(sim: &'a Simulator, ripple: usize, record: bool) -> Result<Self, SimError> {
        let s = &sim.scenario;
        let r = &s.rounds;
        let loaded = vec![true; r.tubes.len()];
        let one_round = r.order.len() == 1;
        let mut run = RippleRun {
            sim,
            ripple,
            record,
            draws: r.draws.draw(r.order.len(), ripple),
            loaded,
            one_round,
            aim: Matrix3::identity(),
            y: ChainState::zeros(),
            t: 0.0,
            departed: Vec::new(),
            history: Vec::new(),
            steps: 0,
            rounds: Vec::with_capacity(r.order.len()),
            exhaust_force: {
                let exhaust = sim.exhaust.as_ref();
                Box::new(move |tau: f64| exhaust.map_or(0.0, |e| e.force(tau)))
            },
        };
        let all = run.loaded.clone();
        if one_round {
            let first = r.order[0];
            let mut l = all.clone();
            l[first] = false;
            let chain = sim.rocket_chain(&l, first);
            run.y = sim.initial_state(&chain, &s.rocket)?;
            run.aim = if s.start_in_equilibrium {
                run.rail_frame(&all, &run.y)
            } else {
                run.rail_frame(&all, &sim.rest_state(&all)?)
            };
        } else {
            let rest = sim.rest_state(&all)?;
            run.aim = run.rail_frame(&all, &rest);
            if s.start_in_equilibrium {
                run.y = rest;
            }
        }
        Ok(run)
    }

    fn n_launcher(&self) -> usize {
        self.sim.n_launcher()
    }

    /// The rail frame of the launcher carrying `loaded` in state `y`.
    fn rail_frame(&self, loaded: &[bool], y: &ChainState) -> Matrix3<f64> {
        self.sim
            .launcher_chain(loaded)
            .kinematics(y)
            .frame_rot(self.n_launcher())
    }

    fn launcher_sample(&self, t: f64, y: &ChainState) -> LauncherSample {
        LauncherSample {
            t_s: t,
            angles_rad: (0..self.n_launcher()).map(|j| y[j]).collect(),
        }
    }

    /// Loads of the departed rounds whose exhaust still reaches the launcher at `t_now`, in a
    /// time base shifted by `t_base`.
    fn loads_at(&self, t_now: f64, t_base: f64) -> Vec<BodyLoad<'_>> {
        let Some(e) = self.sim.exhaust.as_ref() else {
            return Vec::new();
        };
        let r = &self.sim.scenario.rounds;
        let centroid = r.impingement.as_ref().map_or(0.0, |i| i.centroid_axial_m);
        let mut v = Vec::new();
        for &(tube, tj) in self.departed.iter().filter(|(_, tj)| t_now - tj <= e.end()) {
            let b = r.tubes[tube].breech_m;
            v.extend(exhaust_loads(
                self.n_launcher(),
                e.model().load,
                Vector3::new(centroid, b.y, b.z),
                tj - t_base,
                &*self.exhaust_force,
            ));
        }
        v
    }

    /// The launcher alone from the previous last contact up to the ignition at `t_ign`.
    fn launcher_until(&mut self, t_ign: f64) -> Result<(), SimError> {
        let sim = self.sim;
        let s = &sim.scenario;
        if t_ign > self.t {
            let chain = sim.launcher_chain(&self.loaded);
            let loads = self.loads_at(self.t, 0.0);
            let mut knots: Vec<f64> = match sim.exhaust.as_ref() {
                Some(e) => loads
                    .iter()
                    .flat_map(|l| e.knots().iter().map(move |k| l.t_start + k))
                    .filter(|&k| k > self.t && k < t_ign)
                    .collect(),
                None => Vec::new(),
            };
            knots.sort_by(f64::total_cmp);
            knots.dedup();
            let dynamics = sim.launcher_dynamics(&chain, &loads);
            let record = self.record;
            let mut samples = Vec::new();
            let out = segmented(
                &dynamics,
                &s.integrator,
                self.t,
                self.y,
                t_ign,
                &knots,
                &[],
                &mut |tt, yy| {
                    if record {
                        samples.push((tt, *yy));
                    }
                },
            )
            .map_err(|e| SimError::Integration {
                phase: "launcher between rounds",
                source: e,
            })?;
            for (tt, yy) in samples {
                let ls = self.launcher_sample(tt, &yy);
                self.history.push(ls);
            }
            self.steps += out.steps;
            self.y = out.y;
        }
        if t_ign < self.t {
            // The previous round is still on its rail (or the launcher's state would have to
            // run backwards in time): firings may not overlap the contact phase.
            let interval = s.rounds.interval_s;
            return Err(SimError::Input {
                key: "salvo.firing_interval_s",
                message: format!(
                    "value {interval} s is shorter than the previous rocket's time on the rail ({:.4} s after its ignition; allowed: at least that)",
                    self.t - (t_ign - interval)
                ),
            });
        }
        self.t = t_ign;
        Ok(())
    }

    /// The relaxation bias of the next tube: its rest attitude with the rounds fired so far
    /// gone, against the aim (always reported; subtracted when the scenario strips it). Before
    /// the first round nothing has left: zero to rounding. A single round needs none.
    fn relaxation_bias(&self) -> Result<[f64; 2], SimError> {
        if self.one_round {
            return Ok([0.0, 0.0]);
        }
        let rot = self.rail_frame(&self.loaded, &self.sim.rest_state(&self.loaded)?);
        let a = Attitude::relative_to(&self.aim, &rot, &Vector3::zeros());
        Ok([a.theta_rad, a.psi_rad])
    }

    /// The round's contact phases, from the launcher's state with its rail coordinates zero
    /// (or, for a single round, the equilibrium solved with it on its rail).
    fn contact(&mut self, rocket: &Rocket, tube: usize, t_ign: f64) -> Result<Contact, SimError> {
        let sim = self.sim;
        let n_launcher = self.n_launcher();
        let chain = sim.rocket_chain(&self.loaded, tube);
        let loads = self.loads_at(self.t, t_ign);
        let mut y0 = ChainState::zeros();
        for j in 0..n_launcher {
            y0[j] = self.y[j];
            y0[MAX_JOINTS + j] = self.y[MAX_JOINTS + j];
        }
        if self.one_round {
            y0 = self.y;
        }
        let record = self.record;
        let mut rec = Recorder::new(record);
        let mut samples = Vec::new();
        let end = sim
            .contact_run(&chain, rocket, &loads)
            .fly(y0, &mut |phase, tt, yy| {
                rec.contact(rocket, &sim.scenario().env, &chain, phase, tt, yy);
                if record {
                    samples.push((t_ign + tt, *yy));
                }
            })?;
        for (tt, yy) in samples {
            let ls = self.launcher_sample(tt, &yy);
            self.history.push(ls);
        }
        let kin = chain.kinematics(&end.y);
        let ms = rocket.mass_state(end.t);
        let pose = chain.rocket_pose(&kin, rocket, ms.cg_from_nose);
        let at_eog = Attitude::relative_to(&self.aim, &pose.rot, &pose.omega);
        let eog = EogState {
            t: end.t,
            cm: pose.cm,
            velocity: pose.velocity,
            rot: pose.rot,
            omega: pose.omega,
        };
        let eog_summary = eog_summary(&chain, &sim.rail, end.t, &end.y, &pose);
        Ok(Contact {
            chain,
            end,
            eog,
            eog_summary,
            at_eog,
            rec,
        })
    }

    /// Free flight from the last contact: inside the tube to the muzzle, then on to the end
    /// condition.
    fn free_flight(&self, rocket: &Rocket, c: &mut Contact) -> Result<FlightEnd, SimError> {
        let s = &self.sim.scenario;
        let travel0 = s.rail.guidance_length_m + s.rail.tipoff_length_m;
        let kin = c.chain.kinematics(&c.end.y);
        let muzzle = s
            .rounds
            .tube_exit_travel_m
            .filter(|&x| x > travel0)
            .map(|exit| Muzzle {
                travel_at_eog_m: travel0,
                exit_travel_m: exit,
                axis: kin.frame_rot(self.n_launcher()).column(0).into(),
            });
        let plan = FlightPlan {
            rocket,
            env: &s.env,
            integrator: &s.integrator,
            model: s.model,
            tvc: self.sim.tvc.as_deref(),
            azimuth_rad: s.launch.azimuth_rad,
            end: s.end,
            max_time_s: s.max_time_s,
            muzzle,
        };
        plan.fly(&c.eog, &mut c.rec)
    }

    /// Fire the round at position `firing` of the order, from tube `tube`.
    fn fire_round(&mut self, firing: usize, tube: usize) -> Result<(), SimError> {
        let sim = self.sim;
        let s = &sim.scenario;
        let r = &s.rounds;
        let t_ign = firing as f64 * r.interval_s;
        self.launcher_until(t_ign)?;
        let bias = self.relaxation_bias()?;

        // The round on its rail.
        self.loaded[tube] = false;
        let draw = self.draws.as_ref().and_then(|d| d.get(firing)).copied();
        let rocket = sim.round_rocket(firing, draw.as_ref());
        let rocket: &Rocket = &rocket;
        let mut c = self.contact(rocket, tube, t_ign)?;
        let flight = self.free_flight(rocket, &mut c)?;

        // A time end inside the tube: the last contact stands for the exit.
        let eog = c.eog;
        let (exit_t, exit_state) = flight.exit.unwrap_or_else(|| {
            let wb = eog.rot.transpose() * eog.omega;
            (
                eog.t,
                free_flight::pack(&eog.cm, &eog.velocity, &eog.rot, &wb),
            )
        });
        let v = free_flight::view(&exit_state);
        let at_exit = Attitude::relative_to(&self.aim, &v.rot, &(v.rot * v.omega_body));
        let measured = if r.strip_relaxation_bias == BiasStrip::Static {
            Attitude {
                theta_rad: at_exit.theta_rad - bias[0],
                psi_rad: at_exit.psi_rad - bias[1],
                ..at_exit
            }
        } else {
            at_exit
        };
        let (saz, caz) = s.launch.azimuth_rad.sin_cos();
        let end = &c.end;
        let f_end = &flight.end;
        let end_r = Vector3::new(f_end.x_m, f_end.y_m, f_end.z_m);
        let end_v = Vector3::new(f_end.vx_mps, f_end.vy_mps, f_end.vz_mps);
        let summary = Summary {
            detent_release_s: end.t_release,
            tipoff_start_s: end.tipoff_start,
            eog: c.eog_summary,
            burnout_time_s: rocket.thrust.burnout_time(),
            burnout: flight.burnout,
            burnout_state_at: flight.burnout_state_at,
            range_along_azimuth_m: caz * flight.end.x_m + saz * flight.end.y_m,
            distance_from_launch_m: flight.end.x_m.hypot(flight.end.y_m),
            ground_range_m: s.env.ground_range(&end_r),
            parachute_open_s: flight.parachute_open_s,
            impact: (s.end == EndCondition::Impact).then_some(ImpactSummary {
                t_s: flight.end.t_s,
                speed_mps: flight.end.speed_mps,
                // Below the local horizontal (on a sphere, that of the impact point).
                angle_rad: match s.env.ground {
                    Ground::Plane => -flight.end.gamma_rad,
                    Ground::Sphere => s.env.descent_angle(&end_r, &end_v),
                },
            }),
            flight: c.rec.flight,
            end: flight.end,
            rail: RailSummary {
                lead_rad_per_m: sim.rail.lead_rad_per_m,
                roll_at_start_rad: sim.rail.roll_at_start_rad,
                twist_m_per_rev: sim.rail.twist_m_per_rev(),
            },
            steps: end.steps + flight.steps,
            rhs_evals: end.evals + flight.evals,
            contact: c.rec.extremes,
        };
        self.steps += summary.steps;
        let impact_m =
            (s.end == EndCondition::Impact).then_some([summary.end.x_m, summary.end.y_m]);
        self.rounds.push(Round {
            ripple: self.ripple,
            firing,
            tube,
            ignition_s: t_ign,
            eog_after_ignition_s: end.t,
            exit_after_ignition_s: exit_t,
            exit_speed_mps: v.v.norm(),
            exit_spin_hz: v.omega_body.x / (2.0 * PI),
            draw,
            at_eog: c.at_eog,
            at_exit,
            relaxation_bias_rad: bias,
            measured,
            launcher_after: property_map(&sim.launcher_properties(&self.loaded), "after"),
            impact_m,
            trajectory: Trajectory {
                summary,
                samples: c.rec.samples,
            },
            eog,
        });

        // The launcher goes on alone from the last contact.
        self.departed.push((tube, t_ign));
        let mut yl = ChainState::zeros();
        for j in 0..self.n_launcher() {
            yl[j] = end.y[j];
            yl[MAX_JOINTS + j] = end.y[MAX_JOINTS + j];
        }
        self.y = yl;
        self.t = t_ign + end.t;
        Ok(())
    }

    /// Fire the first `limit` rounds of the firing order.
    pub(crate) fn fire(mut self, limit: usize) -> Result<Ripple, SimError> {
        let order = self.sim.scenario.rounds.order.clone();
        for (firing, &tube) in order.iter().enumerate().take(limit) {
            self.fire_round(firing, tube)?;
        }
        if self.sim.scenario.rounds.strip_relaxation_bias == BiasStrip::Linear {
            detrend(&mut self.rounds);
        }
        Ok(Ripple {
            rounds: self.rounds,
            launcher: self.history,
            steps: self.steps,
        })
    }
}

//! The free flight of one round after its last contact (docs/design.md §1): inside the tube to
//! the muzzle when the launcher has tubes, then on to the end condition. Burnout is a stop of
//! its own (the thrust knots restart the integrator there anyway; stopping keeps the burnout
//! state exactly).

use nalgebra::Vector3;

use super::free_flight::{self, FlightState, FreeFlight, N_FLIGHT};
use super::record::{point_summary, EogState, PointSummary, Recorder};
use super::tvc::{
    flight_part, with_gimbal, ControlledFlight, ControlledState, TvcLaw, N_CONTROLLED,
};
use super::SimError;
use crate::model::environment::{Environment, Ground};
use crate::model::flight_model::FlightModel;
use crate::model::rocket::Rocket;
use crate::model::scenario::EndCondition;
use crate::numerics::{segmented, Direction, Event, IntegratorSettings};

/// The muzzle of the round's tube: the flight inside the tube ends when the aft end has
/// travelled `exit_travel_m` along `axis` (the tube axis at the last contact, earth frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Muzzle {
    /// Rail travel at the last contact, m.
    pub travel_at_eog_m: f64,
    pub exit_travel_m: f64,
    pub axis: Vector3<f64>,
}

/// What the round's free flight needs besides its launch conditions.
pub(crate) struct FlightPlan<'a> {
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    pub integrator: &'a IntegratorSettings,
    pub azimuth_rad: f64,
    pub end: EndCondition,
    pub max_time_s: f64,
    pub muzzle: Option<Muzzle>,
    pub model: FlightModel,
    /// The thrust-vector control law, in the loop over its feedback window.
    pub tvc: Option<&'a TvcLaw>,
}

/// Where the free flight ended.
pub(crate) struct FlightEnd {
    /// Time and state at tube exit (the last contact for an open rail); `None` when a time end
    /// came first inside the tube.
    pub exit: Option<(f64, FlightState)>,
    pub burnout: PointSummary,
    pub burnout_state_at: &'static str,
    pub end: PointSummary,
    /// When the parachute opened (after apogee and its delay), if it did before the end.
    pub parachute_open_s: Option<f64>,
    pub steps: usize,
    pub evals: usize,
}

/// An event function of the flight, read on the controlled state.
type ControlledEventFn<'a> = Box<dyn Fn(f64, &ControlledState) -> f64 + 'a>;

fn fail(phase: &'static str) -> impl Fn(crate::numerics::NumericsError) -> SimError {
    move |source| SimError::Integration { phase, source }
}

impl FlightPlan<'_> {
    pub(crate) fn fly(&self, eog: &EogState, rec: &mut Recorder) -> Result<FlightEnd, SimError> {
        let ff = FreeFlight::new(self.rocket, self.env).with_model(self.model);
        // The contact phases give the rate relative to E; free flight carries the inertial one
        // (ω + Ω_E on a rotating earth, `free_flight` module docs).
        let omega = match self.env.earth_rotation_radps {
            Some(w) => eog.omega + w,
            None => eog.omega,
        };
        let omega_body = eog.rot.transpose() * omega;
        let y0 = free_flight::pack(&eog.cm, &eog.velocity, &eog.rot, &omega_body);
        let knots = self.rocket.thrust.breakpoints();
        let settings = self.integrator;
        let t_bo = self.rocket.thrust.burnout_time();
        let mut steps = 0;
        let mut evals = 0;
        let end_time = match self.end {
            EndCondition::Time { t_s } => {
                if t_s < eog.t {
                    return Err(SimError::EndBeforeEog {
                        end_s: t_s,
                        eog_s: eog.t,
                    });
                }
                t_s
            }
            _ => self.max_time_s,
        };
        let (rocket, env) = (self.rocket, self.env);
        let mut observer = |t: f64, y: &FlightState| rec.flight(rocket, env, t, y);
        let mut y = y0;
        let mut t = eog.t;

        // Inside the tube, to the muzzle.
        let mut exit = Some((t, y));
        if let Some(m) = self.muzzle {
            let cm_eog = eog.cm;
            let g_exit = move |_t: f64, yf: &FlightState| {
                m.travel_at_eog_m + (yf.fixed_rows::<3>(0) - cm_eog).dot(&m.axis) - m.exit_travel_m
            };
            let ev = [Event {
                g: &g_exit,
                direction: Direction::Rising,
                terminal: true,
            }];
            let t_stop = (t + 10.0).min(end_time);
            let out = segmented(&ff, settings, t, y, t_stop, knots, &ev, &mut observer)
                .map_err(fail("in-tube free flight"))?;
            steps += out.steps;
            evals += out.rhs_evals;
            t = out.t;
            y = out.y;
            if out.event.is_some() {
                exit = Some((t, y));
            } else if matches!(self.end, EndCondition::Time { .. }) && t >= end_time {
                exit = None;
            } else {
                return Err(SimError::Stalled {
                    key: "tubes.exit_travel_m",
                    phase: "in-tube free flight",
                    target_m: m.exit_travel_m,
                    t_s: out.t,
                    why: "it stops inside the tube after leaving its rail (a shorter tube, or more thrust: rocket.thrust)",
                });
            }
        }
        let ended_in_tube = exit.is_none() || self.end == EndCondition::TubeExit;

        // On to the end condition.
        let x_target = match self.end {
            EndCondition::Range { x_m } => x_m,
            _ => f64::INFINITY,
        };
        let (saz, caz) = self.azimuth_rad.sin_cos();
        let env = self.env;
        // Downrange distance: along the launch azimuth.
        let g_range = move |_t: f64, y: &FlightState| caz * y[0] + saz * y[1] - x_target;
        // Impact: the altitude above the ground (plane or sphere) falls through zero.
        // Over the plane, z − pivot height directly (the event is evaluated at every step).
        let plane = matches!(env.ground, Ground::Plane);
        let ground = env.pivot_height_m;
        let g_impact = move |_t: f64, y: &FlightState| {
            if plane {
                y[2] - ground
            } else {
                -env.altitude(&Vector3::new(y[0], y[1], y[2]))
            }
        };
        let events_range = [Event {
            g: &g_range,
            direction: Direction::Rising,
            terminal: true,
        }];
        let events_impact = [Event {
            g: &g_impact,
            direction: Direction::Rising,
            terminal: true,
        }];
        let events: &[Event<'_, N_FLIGHT>] = match self.end {
            EndCondition::Time { .. } | EndCondition::TubeExit => &[],
            EndCondition::Range { .. } => &events_range,
            EndCondition::Impact => &events_impact,
        };
        let t_flight = t;
        let mut burnout_state = None;
        let mut ended = ended_in_tube;
        if !ended && t_bo > t && (t_bo < end_time || self.tvc.is_some()) {
            // The burn, with the controller in the loop over its feedback window (the gimbal
            // centred outside it), to burnout or to an earlier end time.
            let t_stop = t_bo.min(end_time);
            let mut legs: Vec<(f64, bool)> = Vec::new();
            match self.tvc {
                Some(law) if law.tvc.off_s > t && law.tvc.on_s < t_stop => {
                    let (on, off) = (law.tvc.on_s.max(t), law.tvc.off_s.min(t_stop));
                    if on > t {
                        legs.push((on, false));
                    }
                    legs.push((off, true));
                    if off < t_stop {
                        legs.push((t_stop, false));
                    }
                }
                _ => legs.push((t_stop, false)),
            }
            for (t_to, controlled) in legs {
                let event = match (controlled, self.tvc) {
                    (true, Some(law)) => {
                        let cf = ControlledFlight {
                            flight: &ff,
                            law,
                            rocket: self.rocket,
                            planar: self.model == FlightModel::Planar,
                        };
                        let gs: Vec<ControlledEventFn<'_>> = events
                            .iter()
                            .map(|e| {
                                let g = e.g;
                                Box::new(move |t: f64, y: &ControlledState| g(t, &flight_part(y)))
                                    as ControlledEventFn<'_>
                            })
                            .collect();
                        let ev: Vec<Event<'_, N_CONTROLLED>> = events
                            .iter()
                            .zip(&gs)
                            .map(|(e, g)| Event {
                                g: &**g,
                                direction: e.direction,
                                terminal: e.terminal,
                            })
                            .collect();
                        let mut obs = |t: f64, y: &ControlledState| observer(t, &flight_part(y));
                        let out = segmented(
                            &cf,
                            settings,
                            t,
                            with_gimbal(&y, (0.0, 0.0)),
                            t_to,
                            knots,
                            &ev,
                            &mut obs,
                        )
                        .map_err(fail("free flight under thrust-vector control"))?;
                        steps += out.steps;
                        evals += out.rhs_evals;
                        y = flight_part(&out.y);
                        t = out.t;
                        out.event
                    }
                    _ => {
                        let out =
                            segmented(&ff, settings, t, y, t_to, knots, events, &mut observer)
                                .map_err(fail("free flight"))?;
                        steps += out.steps;
                        evals += out.rhs_evals;
                        y = out.y;
                        t = out.t;
                        out.event
                    }
                };
                if event.is_some() {
                    ended = true;
                    break;
                }
            }
            if !ended {
                if t_stop < t_bo {
                    // The end time came first.
                    if !matches!(self.end, EndCondition::Time { .. }) {
                        return Err(SimError::EndNotReached(self.max_time_s));
                    }
                    ended = true;
                } else {
                    burnout_state = Some((t, y));
                }
            }
        }
        // A recovery parachute: coast to apogee (the climb rate falls through zero) and on for
        // its delay, then descend under the canopy.
        let mut parachute_open_s = None;
        if let (false, Some(chute)) = (ended, self.rocket.parachute) {
            let g_apogee = move |_t: f64, y: &FlightState| {
                env.climb_rate(
                    &Vector3::new(y[0], y[1], y[2]),
                    &Vector3::new(y[3], y[4], y[5]),
                )
            };
            let mut to_apogee: Vec<Event<'_, N_FLIGHT>> = events
                .iter()
                .map(|e| Event {
                    g: e.g,
                    direction: e.direction,
                    terminal: true,
                })
                .collect();
            to_apogee.push(Event {
                g: &g_apogee,
                direction: Direction::Falling,
                terminal: true,
            });
            let out = segmented(
                &ff,
                settings,
                t,
                y,
                end_time,
                knots,
                &to_apogee,
                &mut observer,
            )
            .map_err(fail("free flight"))?;
            steps += out.steps;
            evals += out.rhs_evals;
            y = out.y;
            t = out.t;
            match out.event {
                Some(i) if i == to_apogee.len() - 1 => {
                    let open = (t + chute.delay_s).min(end_time);
                    if open > t {
                        let out =
                            segmented(&ff, settings, t, y, open, knots, events, &mut observer)
                                .map_err(fail("free flight"))?;
                        steps += out.steps;
                        evals += out.rhs_evals;
                        y = out.y;
                        t = out.t;
                        ended = out.event.is_some();
                    }
                    if !ended && t < end_time {
                        parachute_open_s = Some(t);
                    }
                }
                Some(_) => ended = true,
                None => {}
            }
        }
        if !ended {
            let canopy = FreeFlight::new(self.rocket, self.env)
                .with_model(self.model)
                .under_parachute(
                    parachute_open_s.and(self.rocket.parachute.map(|c| c.drag_area_m2)),
                );
            let phase = if parachute_open_s.is_some() {
                "parachute descent"
            } else {
                "free flight"
            };
            let out = segmented(
                &canopy,
                settings,
                t,
                y,
                end_time,
                knots,
                events,
                &mut observer,
            )
            .map_err(fail(phase))?;
            steps += out.steps;
            evals += out.rhs_evals;
            y = out.y;
            t = out.t;
            if out.event.is_none() && !matches!(self.end, EndCondition::Time { .. }) {
                return Err(SimError::EndNotReached(self.max_time_s));
            }
        }
        let end = point_summary(rocket, t, &y);
        let (burnout, burnout_state_at) = match burnout_state {
            Some((tb, yb)) => (point_summary(rocket, tb, &yb), "burnout"),
            None if t_bo <= eog.t => (point_summary(rocket, eog.t, &y0), "end_of_guidance"),
            None if t_bo <= t_flight && t_flight < t => match exit {
                Some((te, ye)) => (point_summary(rocket, te, &ye), "tube_exit"),
                None => (end.clone(), "end"),
            },
            None => (end.clone(), "end"),
        };
        Ok(FlightEnd {
            exit,
            burnout,
            burnout_state_at,
            end,
            parachute_open_s,
            steps,
            evals,
        })
    }
}

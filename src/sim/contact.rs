//! The contact phases of one round on its launcher — detent → guidance → tip-off — as one
//! sequence of `sim::chain` integrations with the phase changes located as events (docs/design.md
//! §1). The firing driver runs them for every round; rounds differ only in the chain (the tube,
//! the rockets still carried) and the loads on the launcher (the exhaust of departed rounds).

use super::chain::{BodyLoad, Chain, ChainDynamics, ChainState, MAX_JOINTS};
use super::{Phase, SimError};
use crate::model::environment::Environment;
use crate::model::launcher::JointKind;
use crate::model::rocket::Rocket;
use crate::model::thrust::ThrustCurve;
use crate::numerics::{segmented, Direction, Event, IntegratorSettings};

/// The first time the thrust reaches the detent force (exact on the piecewise-linear table).
pub fn release_time(thrust: &ThrustCurve, detent_force_n: f64) -> Result<f64, SimError> {
    let ts = thrust.breakpoints();
    let mut prev_t = ts[0];
    let mut prev_f = thrust.force(prev_t);
    if prev_f >= detent_force_n {
        return Ok(prev_t);
    }
    for &t in &ts[1..] {
        let f = thrust.force(t);
        if f >= detent_force_n {
            let w = (detent_force_n - prev_f) / (f - prev_f);
            return Ok(prev_t + w * (t - prev_t));
        }
        prev_t = t;
        prev_f = f;
    }
    Err(SimError::NeverReleased {
        peak_n: thrust.peak(),
        detent_n: detent_force_n,
    })
}

/// The first time at or after `t0` the thrust exceeds the rocket's weight along the rail,
/// m(t)·g_back (an aft stop holds the rocket until then: it cannot slide back down the rail).
/// The axial balance on the rail, T(t) − m(t) g·(−x̂_rail) ≥ 0 (the rail carries the lateral
/// load; docs/design.md §1.1 — the same condition as the reconstructed MRL detent of §5.2,
/// which holds the rocket until the thrust exceeds its weight along the tube). The thrust table is piecewise linear and the
/// mass nearly constant over a knot interval, so the crossing is bracketed by the knots and
/// refined by bisection to 1e-12 s.
fn clear_of_weight(rocket: &Rocket, g_back: f64, t0: f64) -> Result<f64, SimError> {
    let net = |t: f64| rocket.table_thrust(t) - rocket.mass_state(t).mass * g_back;
    if net(t0) >= 0.0 {
        return Ok(t0);
    }
    let knots: Vec<f64> = rocket
        .thrust
        .breakpoints()
        .iter()
        .copied()
        .filter(|&k| k > t0)
        .collect();
    let mut a = t0;
    for b in knots {
        if net(b) >= 0.0 {
            let (mut lo, mut hi) = (a, b);
            while hi - lo > 1e-12 * hi.max(1.0) {
                let mid = 0.5 * (lo + hi);
                if net(mid) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(hi);
        }
        a = b;
    }
    Err(SimError::HeldByWeight {
        peak_n: rocket.thrust.peak(),
        weight_n: rocket.mass_state(0.0).mass * g_back,
    })
}

/// One rocket's contact phases on a built chain (launcher joints, then the rail screw at
/// `chain.screw` and the two tip-off joints after it). Time is the rocket's: 0 at ignition.
pub struct ContactRun<'a> {
    pub chain: &'a Chain,
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    pub settings: &'a IntegratorSettings,
    /// Applied loads on launcher bodies (other rockets' exhaust), in the rocket's time.
    pub loads: &'a [BodyLoad<'a>],
    pub detent_force_n: f64,
    pub guidance_length_m: f64,
    pub tipoff_length_m: f64,
}

/// Where the contact phases ended.
pub struct ContactEnd {
    pub t_release: f64,
    pub tipoff_start: Option<f64>,
    /// Last contact (end of guidance or of tip-off), s.
    pub t: f64,
    pub y: ChainState,
    pub steps: usize,
    pub evals: usize,
}

impl ContactRun<'_> {
    /// Free joints in a phase: the launcher's free joints, plus the rail screw while sliding,
    /// plus the two tip-off rotations during tip-off.
    pub fn free_mask(&self, phase: Phase) -> [bool; MAX_JOINTS] {
        let screw = self.chain.screw;
        let mut free = [false; MAX_JOINTS];
        for (f, joint) in free.iter_mut().zip(&self.chain.joints).take(screw) {
            *f = joint.free;
        }
        match phase {
            Phase::Detent | Phase::FreeFlight => {}
            Phase::Guidance => free[screw] = true,
            Phase::TipOff => {
                free[screw] = true;
                free[screw + 1] = true;
                free[screw + 2] = true;
            }
        }
        free
    }

    /// Gravity's pull back along the rail at the start state, per unit mass (m/s²; ≤ 0 when
    /// the rail points down or level).
    fn weight_along_rail(&self, y0: &ChainState) -> f64 {
        let kin = self.chain.kinematics(y0);
        let pose =
            self.chain
                .rocket_pose(&kin, self.rocket, self.rocket.mass_state(0.0).cg_from_nose);
        -self
            .env
            .gravity_at(&pose.cm)
            .dot(&pose.rot.column(0).into_owned())
    }

    pub fn dynamics(&self, phase: Phase, thrust_on: bool) -> ChainDynamics<'_> {
        ChainDynamics {
            chain: self.chain,
            free: self.free_mask(phase),
            rocket: self.rocket,
            env: self.env,
            thrust_on,
            with_rocket: true,
            loads: self.loads,
        }
    }

    /// Fly detent, guidance and tip-off from `y0` at ignition. The observer sees every accepted
    /// step with its phase.
    pub fn fly(
        &self,
        y0: ChainState,
        observer: &mut dyn FnMut(Phase, f64, &ChainState),
    ) -> Result<ContactEnd, SimError> {
        let contact = self.settings.for_contact();
        let settings = &contact;
        let knots = self.rocket.thrust.breakpoints();
        // The rocket moves when the detent has released and the thrust exceeds its weight along
        // the rail: until then it rests on the aft stop (no backward travel).
        let t_detent = release_time(&self.rocket.thrust, self.detent_force_n)?;
        let t_release = clear_of_weight(self.rocket, self.weight_along_rail(&y0), t_detent)?;
        let mut y = y0;
        let mut steps = 0;
        let mut evals = 0;

        // Detent: rocket held, launcher already responding to the misalignment torque.
        let det = self.dynamics(Phase::Detent, true);
        let mut t = 0.0;
        if t_release > 0.0 {
            let out = segmented(
                &det,
                settings,
                0.0,
                y,
                t_release,
                knots,
                &[],
                &mut |t, y| observer(Phase::Detent, t, y),
            )
            .map_err(|e| SimError::Integration {
                phase: "detent",
                source: e,
            })?;
            y = out.y;
            t = out.t;
            steps += out.steps;
            evals += out.rhs_evals;
        } else {
            observer(Phase::Detent, 0.0, &y);
        }

        // Guidance, then tip-off: slide (and turn, on helical rails) to the phase's travel.
        let screw = self.chain.screw;
        let mut tipoff_start = None;
        let mut stages = vec![(Phase::Guidance, self.guidance_length_m)];
        if self.tipoff_length_m > 0.0 {
            stages.push((Phase::TipOff, self.guidance_length_m + self.tipoff_length_m));
        }
        for (phase, travel) in stages {
            if phase == Phase::TipOff {
                tipoff_start = Some(t);
            }
            let g_end = move |_t: f64, y: &ChainState| y[screw] - travel;
            let ev = [Event {
                g: &g_end,
                direction: Direction::Rising,
                terminal: true,
            }];
            let dynamics = self.dynamics(phase, true);
            let out = segmented(
                &dynamics,
                settings,
                t,
                y,
                t + 60.0,
                knots,
                &ev,
                &mut |t, y| observer(phase, t, y),
            )
            .map_err(|e| SimError::Integration {
                phase: phase.name(),
                source: e,
            })?;
            steps += out.steps;
            evals += out.rhs_evals;
            if out.event.is_none() {
                // A helical rail adds I_x k² to the mass the thrust drives along it (the
                // screw joint's energy balance): when that dominates, the twist is at fault.
                let lead = match self.chain.joints[screw].kind {
                    JointKind::Screw { lead_rad_per_m } => lead_rad_per_m,
                    _ => 0.0,
                };
                let spin_mass = self.rocket.inertia_axial_kgm2.ignition * lead * lead;
                let (key, why) = if spin_mass > self.rocket.mass_kg.ignition {
                    ("rail.twist_m_per_rev", "spinning the rocket up on the helical rail takes more of its thrust than moving it along (a longer twist, or more thrust)")
                } else if self.rocket.staging.is_some() {
                    ("rocket.stages", "its stages' thrust is spent before it clears the rail against its mass and weight (more thrust or impulse, a lighter rocket, or a lower launch.elevation_deg)")
                } else {
                    ("rocket.thrust.force_n", "its thrust is spent before it clears the rail against its mass and weight (more thrust or impulse, a lighter rocket, or a lower launch.elevation_deg)")
                };
                return Err(SimError::Stalled {
                    key,
                    phase: phase.name(),
                    target_m: travel,
                    t_s: out.t,
                    why,
                });
            }
            y = out.y;
            t = out.t;
            y[screw] = travel;
        }
        Ok(ContactEnd {
            t_release,
            tipoff_start,
            t,
            y,
            steps,
            evals,
        })
    }
}

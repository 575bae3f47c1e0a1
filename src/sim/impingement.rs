//! Exhaust impingement of departed rounds on the launcher (Christensen & Richardson 1977,
//! Figs. 9 and 11): the force F_E as a function of the departed rocket's travel, turned into a
//! function of the time since its ignition, and the loads it puts on the rail frame.

use nalgebra::Vector3;

use super::chain::BodyLoad;
use super::contact::release_time;
use super::SimError;
use crate::model::rocket::Rocket;
use crate::model::rounds::{Impingement, ImpingementLoad};

/// Axial travel of a departed rocket against time after ignition, for the impingement force:
/// s̈ = T/m − g sin QE from the detent release (drag is negligible over the tens of metres
/// the exhaust reaches the launcher). Tabulated by RK4 and read by cubic Hermite
/// interpolation, so that the force is smooth between the profile's knots.
#[derive(Clone, Debug)]
pub(crate) struct AxialTravel {
    dt: f64,
    t0: f64,
    s: Vec<f64>,
    v: Vec<f64>,
}

impl AxialTravel {
    fn new(rocket: &Rocket, t_release: f64, g_along: f64, s_max: f64) -> Result<Self, SimError> {
        let dt = 2e-4;
        let acc = |t: f64| {
            let ms = rocket.mass_state(t);
            ms.thrust / ms.mass - g_along
        };
        let (mut s, mut v, mut t) = (0.0f64, 0.0f64, t_release);
        let (mut ss, mut vs) = (vec![s], vec![v]);
        while s < s_max {
            // RK4 on (s, v) with a(t) only.
            let a1 = acc(t);
            let a2 = acc(t + 0.5 * dt);
            let a4 = acc(t + dt);
            s += dt * (v + dt * (a1 + 2.0 * a2) / 6.0);
            v += dt * (a1 + 4.0 * a2 + a4) / 6.0;
            t += dt;
            ss.push(s);
            vs.push(v);
            if v <= 0.0 && t > t_release + 1.0 || ss.len() > 200_000 {
                return Err(SimError::Stalled {
                    key: "salvo.impingement.travel_m",
                    phase: "exhaust impingement travel",
                    target_m: s_max,
                    t_s: t,
                    why: "the departed rocket stops before its exhaust has passed the launcher (a shorter impingement table, or more thrust: rocket.thrust)",
                });
            }
        }
        Ok(AxialTravel {
            dt,
            t0: t_release,
            s: ss,
            v: vs,
        })
    }

    fn at(&self, t: f64) -> f64 {
        if t <= self.t0 {
            return 0.0;
        }
        let x = (t - self.t0) / self.dt;
        let n = self.s.len() - 1;
        if x >= n as f64 {
            return self.s[n] + self.v[n] * (t - self.t0 - n as f64 * self.dt);
        }
        let i = x.floor() as usize;
        let u = x - i as f64;
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u),
            u * (1.0 - u) * (1.0 - u),
            u * u * (3.0 - 2.0 * u),
            u * u * (u - 1.0),
        );
        h00 * self.s[i]
            + h10 * self.dt * self.v[i]
            + h01 * self.s[i + 1]
            + h11 * self.dt * self.v[i + 1]
    }

    /// First time the travel reaches `s` (bisection; travel is monotone after release).
    fn time_of(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (self.t0, self.t0 + self.dt * (self.s.len() - 1) as f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.at(mid) < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

/// The impingement of one scenario, tabulated against time after a round's ignition.
#[derive(Clone, Debug)]
pub struct Exhaust {
    model: Impingement,
    travel: AxialTravel,
    /// Times after ignition at which the force has a kink (profile knots).
    knots: Vec<f64>,
    /// Time after ignition after which the impingement is over.
    end: f64,
}

impl Exhaust {
    /// The departed rocket's travel from the detent release, with the weight component
    /// `g_along` (m/s²) along the tube.
    pub fn new(
        rocket: &Rocket,
        model: &Impingement,
        detent_force_n: f64,
        g_along: f64,
    ) -> Result<Exhaust, SimError> {
        let t_release = release_time(&rocket.thrust, detent_force_n)?;
        let xs = model.force_vs_travel.xs();
        let s_max = xs[xs.len() - 1];
        let travel = AxialTravel::new(rocket, t_release, g_along, s_max * 1.01)?;
        let knots = xs.iter().map(|&s| travel.time_of(s)).collect();
        let end = travel.time_of(s_max);
        Ok(Exhaust {
            model: model.clone(),
            travel,
            knots,
            end,
        })
    }

    /// Exhaust-impingement force of a rocket `tau` s after its ignition, N (zero outside the
    /// tabulated travel).
    pub fn force(&self, tau: f64) -> f64 {
        if tau > self.end {
            return 0.0;
        }
        let s = self.travel.at(tau);
        let xs = self.model.force_vs_travel.xs();
        if s < xs[0] || s > xs[xs.len() - 1] {
            0.0
        } else {
            self.model.force_vs_travel.eval(s)
        }
    }

    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    pub fn end(&self) -> f64 {
        self.end
    }

    pub fn model(&self) -> &Impingement {
        &self.model
    }
}

/// The loads of one departed rocket's exhaust on the rail frame (chain frame `frame`, origin at the
/// trunnion): F_E along −x at the centroid `p` (Christensen & Richardson 1977, Figs. 9 and 11),
/// and for `PodCouple` the opposite force on the pod's x axis through the trunnion, which
/// leaves the moment of F_E about the trunnion (eq. A-1's M_E) and no net force.
pub(crate) fn exhaust_loads<'a>(
    frame: usize,
    load: ImpingementLoad,
    p: Vector3<f64>,
    t_start: f64,
    magnitude: &'a (dyn Fn(f64) -> f64 + Sync),
) -> Vec<BodyLoad<'a>> {
    let at = |point: Vector3<f64>, sign: f64| BodyLoad {
        frame,
        point,
        direction: -sign * Vector3::x(),
        t_start,
        magnitude,
    };
    match load {
        ImpingementLoad::Force => vec![at(p, 1.0)],
        ImpingementLoad::PodCouple => vec![at(p, 1.0), at(Vector3::new(p.x, 0.0, 0.0), -1.0)],
    }
}

//! Rail resolution, once per scenario: the helical rail's lead and its roll at zero travel from
//! the problem's twist, or — for a spin rate at end of guidance — solved by flying the nominal
//! rocket on the rigid launcher (the rail is hardware: every variant of the scenario, rigid,
//! nominal or perturbed, then flies the same rail).

use std::f64::consts::PI;

use serde::Serialize;

use super::SimError;
use crate::model::rail::{Rail, RailTwist};

/// The rail geometry as the chain uses it: roll φ = offset + lead · s (Cochran 1980 App. C).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ResolvedRail {
    /// Helical-rail lead k, rad of roll per m of travel.
    pub lead_rad_per_m: f64,
    /// Roll at zero travel φ₀, rad.
    pub roll_at_start_rad: f64,
}

impl ResolvedRail {
    /// The rail of lead `lead` that leaves the rocket at the rail's roll angle at the last
    /// contact.
    pub fn with_lead(rail: &Rail, lead: f64) -> ResolvedRail {
        ResolvedRail {
            lead_rad_per_m: lead,
            roll_at_start_rad: rail.roll_at_eog_rad - lead * rail.total_travel_m(),
        }
    }

    /// Twist length per revolution, m (none for a straight rail).
    pub fn twist_m_per_rev(&self) -> Option<f64> {
        (self.lead_rad_per_m != 0.0)
            .then(|| 2.0 * PI / self.lead_rad_per_m)
            .filter(|t| t.is_finite())
    }

    /// Resolve `rail`; `speed_at_last_contact` flies the reference rocket (nominal, rigid
    /// launcher, tight tolerances) on a trial rail and returns its speed at the last contact.
    pub fn resolve(
        rail: &Rail,
        speed_at_last_contact: &mut dyn FnMut(ResolvedRail) -> Result<f64, SimError>,
    ) -> Result<ResolvedRail, SimError> {
        Ok(match rail.twist {
            RailTwist::Straight => ResolvedRail {
                lead_rad_per_m: 0.0,
                roll_at_start_rad: rail.roll_at_eog_rad,
            },
            RailTwist::Lead { twist_m_per_rev } => {
                ResolvedRail::with_lead(rail, 2.0 * PI / twist_m_per_rev)
            }
            RailTwist::SpinAtEog { spin_hz } => {
                let lead = lead_for_spin(spin_hz, &mut |lead| {
                    speed_at_last_contact(ResolvedRail::with_lead(rail, lead))
                })?;
                ResolvedRail::with_lead(rail, lead)
            }
        })
    }
}

/// The helical-rail lead k (rad/m) that gives a spin of `spin_hz` at the last contact, from a
/// function flying the reference rocket for a trial lead and returning its speed there.
/// Fixed point on k = 2π f / V(k): the speed depends weakly on k through the roll inertia
/// coupled to travel (effective mass m + k² I_x), so it converges in a few iterations.
pub fn lead_for_spin(
    spin_hz: f64,
    speed_at_last_contact: &mut dyn FnMut(f64) -> Result<f64, SimError>,
) -> Result<f64, SimError> {
    let mut lead = 0.0;
    for _ in 0..50 {
        let v = speed_at_last_contact(lead)?;
        let new_lead = 2.0 * std::f64::consts::PI * spin_hz / v;
        // 1e-10 relative: well above the noise of event location at rtol 1e-12, far below any
        // spin accuracy that matters (1e-9 Hz at 14 Hz).
        let done = (new_lead - lead).abs() <= 1e-10 * new_lead.abs().max(1e-300);
        lead = new_lead;
        if done {
            return Ok(lead);
        }
    }
    Err(SimError::Rail(format!(
        "rail.spin_at_eog_hz: no rail twist found for {spin_hz} Hz at end of guidance: the tighter twist that spin needs slows the rocket so much (its spin-up takes the thrust) that k = 2πf/V(k) does not converge in 50 steps (a lower spin, a longer rail or more thrust)"
    )))
}

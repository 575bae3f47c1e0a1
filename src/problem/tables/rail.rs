//! `[rail]`: the guide every round slides along — guidance length, tip-off, helical twist, roll
//! at end of guidance, detent. One table for every launcher kind (the rails of a multiple
//! launcher are all alike).

use serde::Deserialize;

use crate::model::rail::{Rail, RailTwist};
use crate::model::rocket::Rocket;
use crate::problem::check::{check, closed, non_negative, num, Range};
use crate::problem::error::{ProblemError, R};

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawRail {
    pub detent_force_n: f64,
    pub guidance_length_m: f64,
    /// Spin rate at end of guidance, Hz: the twist is solved on the rigid launcher.
    #[serde(default)]
    pub spin_at_eog_hz: Option<f64>,
    #[serde(default)]
    pub twist_m_per_rev: Option<f64>,
    #[serde(default)]
    pub roll_at_eog_rad: f64,
    #[serde(default)]
    pub tipoff_length_m: f64,
    #[serde(default)]
    pub tipoff_pivot_from_nose_m: Option<f64>,
}

pub(crate) fn build(r: &RawRail, rocket: &Rocket) -> R<Rail> {
    let guidance = check(
        "rail.guidance_length_m",
        r.guidance_length_m,
        Range {
            lo: 0.0,
            hi: 1000.0,
            open_lo: true,
            open_hi: false,
        },
    )?;
    let tipoff = check(
        "rail.tipoff_length_m",
        r.tipoff_length_m,
        closed(0.0, 100.0),
    )?;
    // A phase shorter than a micrometre of travel cannot be located by its end event (the
    // travel changes by less than the integrator resolves): 0 (none) or at least 1e-6 m.
    if tipoff > 0.0 && tipoff < 1e-6 {
        return Err(ProblemError::field(
            "rail.tipoff_length_m",
            format!(
                "value {} is shorter than 1e-6 m (allowed: 0 for no tip-off, or [1e-6, 100])",
                num(tipoff)
            ),
        ));
    }
    let tip_pivot = match (tipoff > 0.0, r.tipoff_pivot_from_nose_m) {
        (true, None) => {
            return Err(ProblemError::field(
                "rail.tipoff_pivot_from_nose_m",
                "missing: needed when rail.tipoff_length_m > 0 (position of the aft support on the rocket)",
            ))
        }
        (true, Some(v)) => {
            let v = check("rail.tipoff_pivot_from_nose_m", v, closed(0.0, rocket.length_m))?;
            // The rocket tips about its aft support once the forward one has left: a support
            // ahead of the centre of mass would tip it the wrong way.
            let cg = rocket.cg_from_nose_m.ignition;
            if v <= cg {
                return Err(ProblemError::field(
                    "rail.tipoff_pivot_from_nose_m",
                    format!(
                        "value {v} m is not aft of the centre of mass ({cg} m from the nose at ignition): the aft support must lie behind it (allowed: ({cg}, {}])",
                        rocket.length_m
                    ),
                ));
            }
            v
        }
        (false, Some(v)) => check("rail.tipoff_pivot_from_nose_m", v, closed(0.0, rocket.length_m))?,
        (false, None) => 0.0,
    };
    let twist = match (r.spin_at_eog_hz, r.twist_m_per_rev) {
        (Some(_), Some(_)) => {
            return Err(ProblemError::field(
                "rail.twist_m_per_rev",
                "give either rail.spin_at_eog_hz or rail.twist_m_per_rev, not both",
            ))
        }
        (Some(f), None) => {
            let f = check("rail.spin_at_eog_hz", f, closed(0.0, 1000.0))?;
            if f > 0.0 && f < 1e-6 {
                return Err(ProblemError::field(
                    "rail.spin_at_eog_hz",
                    format!(
                        "value {} is below 1e-6 Hz (allowed: 0 for straight rails, or [1e-6, 1000])",
                        num(f)
                    ),
                ));
            }
            if f == 0.0 {
                RailTwist::Straight
            } else {
                RailTwist::SpinAtEog { spin_hz: f }
            }
        }
        (None, Some(t)) => {
            let t = check("rail.twist_m_per_rev", t, closed(-1e6, 1e6))?;
            if t == 0.0 {
                return Err(ProblemError::field(
                    "rail.twist_m_per_rev",
                    "value 0 is not allowed (a straight rail has no twist key)",
                ));
            }
            RailTwist::Lead { twist_m_per_rev: t }
        }
        (None, None) => RailTwist::Straight,
    };
    Ok(Rail {
        guidance_length_m: guidance,
        tipoff_length_m: tipoff,
        tipoff_pivot_from_nose_m: tip_pivot,
        twist,
        roll_at_eog_rad: check(
            "rail.roll_at_eog_rad",
            r.roll_at_eog_rad,
            closed(-100.0, 100.0),
        )?,
        detent_force_n: check("rail.detent_force_n", r.detent_force_n, non_negative())?,
    })
}

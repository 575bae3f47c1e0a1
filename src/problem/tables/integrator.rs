//! `[integrator]`: the method and its tolerances.

use serde::Deserialize;

use crate::numerics::{IntegratorSettings, Method, Tolerances};
use crate::problem::check::{check, closed, Range};
use crate::problem::error::{ProblemError, R};

/// `integrator.method`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum MethodKind {
    /// Adaptive Dormand–Prince 5(4).
    #[default]
    Dopri5,
    /// Adaptive Dormand–Prince 8(5,3) (Hairer's DOP853).
    Dop853,
    /// Fixed-step RK4 (`rk4_step_s`).
    Rk4,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawIntegrator {
    #[serde(default)]
    pub method: MethodKind,
    #[serde(default = "rtol")]
    pub rtol: f64,
    #[serde(default = "atol")]
    pub atol: f64,
    /// The contact phases' tolerances (default: the free flight's, at most 1e-7).
    #[serde(default)]
    pub contact_rtol: Option<f64>,
    #[serde(default)]
    pub contact_atol: Option<f64>,
    #[serde(default)]
    pub rk4_step_s: Option<f64>,
    #[serde(default)]
    pub h_max_s: Option<f64>,
    #[serde(default = "max_steps")]
    pub max_steps: u64,
}

impl Default for RawIntegrator {
    fn default() -> Self {
        RawIntegrator {
            method: MethodKind::Dopri5,
            rtol: rtol(),
            atol: atol(),
            contact_rtol: None,
            contact_atol: None,
            rk4_step_s: None,
            h_max_s: None,
            max_steps: max_steps(),
        }
    }
}

fn rtol() -> f64 {
    1e-8
}
fn atol() -> f64 {
    1e-9
}
fn max_steps() -> u64 {
    1_000_000
}

/// The contact phases' default tolerance ceiling. The state at end of guidance is carried to
/// impact with the range as its lever: on `problems/cochran1980_montecarlo.toml` (48 drawn
/// samples, both launchers, free flight at rtol = atol = 1e-11) the contact phases at 1e-6 /
/// 3e-6 move the impact point by up to ~0.1 m, at 1e-7 by 0.0094 m, at 1e-8 by 0.0017 m, for
/// 20, ~24 and 27 contact steps against the free flight's ~800; with the free flight at its
/// 1e-6 / 3e-6, samples 0–199 move by at most 0.0512 m at 1e-7 and 0.0509 m at 1e-8
/// (reports/performance.md). Each contact step costs several free-flight steps (the launcher's
/// mass matrix): 1e-8 made the whole Monte Carlo ~7 % slower than 1e-6 for no gain at impact.
const CONTACT_TOLERANCE_MAX: f64 = 1e-7;

/// The validity range of a relative tolerance.
const RTOL_RANGE: Range = Range {
    lo: 1e-14,
    hi: 1e-2,
    open_lo: false,
    open_hi: false,
};

pub(crate) fn build(ig: RawIntegrator) -> R<IntegratorSettings> {
    let tolerances = Tolerances {
        rtol: check("integrator.rtol", ig.rtol, RTOL_RANGE)?,
        atol: check(
            "integrator.atol",
            ig.atol,
            // Below 1e-20 the error test asks for digits no double holds near the state's scale
            // (the step collapses).
            closed(1e-20, 1.0),
        )?,
        h_max: match ig.h_max_s {
            // Steps below 1e-9 s would take billions of steps (and meet h_min = 1e-14).
            Some(h) => check("integrator.h_max_s", h, closed(1e-9, 1e6))?,
            None => f64::INFINITY,
        },
        max_steps: if ig.max_steps == 0 {
            return Err(ProblemError::field(
                "integrator.max_steps",
                "value 0 is outside the allowed range [1, ∞)",
            ));
        } else {
            ig.max_steps as usize
        },
        ..Tolerances::default()
    };
    let rk4_step = |h: f64| {
        check(
            "integrator.rk4_step_s",
            h,
            Range {
                lo: 0.0,
                hi: 1.0,
                open_lo: true,
                open_hi: false,
            },
        )
    };
    let method = match ig.method {
        MethodKind::Dopri5 | MethodKind::Dop853 => {
            // Ignored by the adaptive methods, but it must still be a sensible number.
            if let Some(h) = ig.rk4_step_s {
                rk4_step(h)?;
            }
            if ig.method == MethodKind::Dop853 {
                Method::Dop853
            } else {
                Method::DormandPrince
            }
        }
        MethodKind::Rk4 => {
            let h = ig.rk4_step_s.ok_or_else(|| {
                ProblemError::field(
                    "integrator.rk4_step_s",
                    "missing (integrator.method = \"rk4\")",
                )
            })?;
            Method::Rk4 { step: rk4_step(h)? }
        }
    };
    let contact = Tolerances {
        rtol: match ig.contact_rtol {
            Some(r) => check("integrator.contact_rtol", r, RTOL_RANGE)?,
            None => tolerances.rtol.min(CONTACT_TOLERANCE_MAX),
        },
        atol: match ig.contact_atol {
            Some(a) => check("integrator.contact_atol", a, closed(1e-20, 1.0))?,
            None => tolerances.atol.min(CONTACT_TOLERANCE_MAX),
        },
        ..tolerances
    };
    Ok(IntegratorSettings {
        method,
        tolerances,
        contact,
    })
}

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

pub(crate) fn build(ig: RawIntegrator) -> R<IntegratorSettings> {
    let tolerances = Tolerances {
        rtol: check(
            "integrator.rtol",
            ig.rtol,
            Range {
                lo: 1e-14,
                hi: 1e-2,
                open_lo: false,
                open_hi: false,
            },
        )?,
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
        MethodKind::Dopri5 => {
            // Ignored by dopri5, but it must still be a sensible number.
            if let Some(h) = ig.rk4_step_s {
                rk4_step(h)?;
            }
            Method::DormandPrince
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
    Ok(IntegratorSettings { method, tolerances })
}

//! ODE integration for the trajectory simulator: the right-hand-side trait, the driver, the
//! outcome and the errors.
//!
//! * [`Method::DormandPrince`]: adaptive Dormand–Prince 5(4) (Hairer's DOPRI5: FSAL, 7 stages, local
//!   extrapolation, PI step-size control with β = 0.04, safety 0.9, step ratio limited to [0.2, 5],
//!   Hairer's automatic starting step) with the standard 4th-order continuous extension
//!   (Hairer/Shampine dense output, built from the 7 stages of the step) used to locate events.
//! * [`Method::Dop853`]: adaptive Dormand–Prince 8(5,3) (Hairer's DOP853: 12 stages, FSAL, the
//!   5th/3rd-order combined error estimate, DOP853's step control) with its 7th-order continuous
//!   extension (three more stages, only in a step where an event crosses).
//! * [`Method::Rk4`]: classic fixed-step Runge–Kutta 4 (for cross-checks), with cubic Hermite
//!   interpolation between steps for event location.
//!
//! Everything is stack-allocated (`SVector<f64, N>`); the only heap allocation is one small vector
//! of event-function values per [`integrate`] call (none if there are no events).
//!
//! # Event rule
//! An event fires in a step `[ta, tb]` iff `g(ta)` is *strictly* nonzero and
//! * [`Direction::Rising`]: `g(ta) < 0` and `g(tb) >= 0`,
//! * [`Direction::Falling`]: `g(ta) > 0` and `g(tb) <= 0`,
//! * [`Direction::Either`]: either of the above.
//!
//! Consequences:
//! * an event whose `g` is exactly zero at `t0` (a phase started exactly on a previous event) does
//!   not fire at `t0`, nor when `g` moves away from zero; it fires only at a later genuine crossing
//!   from a nonzero value;
//! * a zero exactly at a step end counts as reaching the event (it is reported at that step end);
//! * additionally, a crossing in the first step that is located within the root tolerance of `t0`
//!   (i.e. `g(t0)` is only round-off away from zero) is ignored as well;
//! * the reported event time is the end of the final root bracket that lies on the *far* side of
//!   the crossing, so `g(t_event, y_event)` is zero or already has the post-crossing sign. Starting
//!   a new phase from the returned `(t, y)` with the same event function therefore never re-fires
//!   immediately.
//!
//! Roots are found with Brent's method on the interpolant to `|Δt| ≤ 1e-12 s + 4ε|t|`.
//! Non-terminal events are accepted but ignored (they are never located or reported).
//! NaN values of `g` never trigger an event.

use nalgebra::SVector;

use super::dop853::dop853;
use super::dopri5::dopri5;
use super::events::{find_event, Event, Interpolant};
use super::rk4::rk4;
use super::settings::{Method, Tolerances};
use super::NumericsError as IntegrationError;

/// Why a right-hand side could not be evaluated (the system's own error, passed through).
pub type RhsError = Box<dyn std::error::Error + Send + Sync>;

/// Right-hand side of y' = f(t, y). Errors (e.g. a singular mass matrix) are passed through.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> Result<SVector<f64, N>, RhsError>;
}

impl<const N: usize, F> OdeSystem<N> for F
where
    F: Fn(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, RhsError>,
{
    #[inline(always)]
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> Result<SVector<f64, N>, RhsError> {
        self(t, y)
    }
}

/// Result of a successful integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    /// Index into the events slice of the terminal event that stopped integration, None if t_end was reached.
    pub event: Option<usize>,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (always 0 for RK4).
    pub rejected: usize,
    /// Number of right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Step size the controller would take next (the unclipped proposal when the last step was
    /// shortened to land on t_end): a warm start for a continuation of the same system.
    pub h_next: f64,
}

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Every component finite: no component's exponent bits all ones (±∞ or NaN), tested as the
/// largest exponent field on integers, which vectorises without a branch per component (the
/// test runs on every stage's argument and derivative: a float comparison per component was
/// ~5 % of a flight).
#[inline(always)]
pub(crate) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let mut largest = 0u64;
    for x in v.iter() {
        largest = largest.max(x.to_bits() & EXPONENT);
    }
    largest != EXPONENT
}

/// Evaluate the rhs with finiteness checks on input and output.
#[inline(always)]
pub(crate) fn eval_rhs<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    evals: &mut usize,
) -> Result<SVector<f64, N>, IntegrationError> {
    if !all_finite(y) {
        return Err(IntegrationError::NonFinite { t });
    }
    *evals += 1;
    let f = sys
        .rhs(t, y)
        .map_err(|source| IntegrationError::Rhs { t, source })?;
    if !all_finite(&f) {
        return Err(IntegrationError::NonFinite { t });
    }
    Ok(f)
}

/// RMS of v_i / sk_i with sk_i = atol + rtol * max(|a_i|, |b_i|).
#[inline(always)]
pub(crate) fn scaled_rms<const N: usize>(
    v: &SVector<f64, N>,
    a: &SVector<f64, N>,
    b: &SVector<f64, N>,
    tol: &Tolerances,
) -> f64 {
    if N == 0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..N {
        let sk = tol.atol + tol.rtol * a[i].abs().max(b[i].abs());
        let r = v[i] / sk;
        sum += r * r;
    }
    (sum / N as f64).sqrt()
}

/// The next step of an adaptive stepper from `t` with the controller's `h`: (step, its end,
/// whether it is the last). A step reaching within 1 % of `t_end`, or past it, is set to land on
/// it exactly. Errors when `attempted` reaches `max_steps` or the step falls below `h_min` or
/// the resolution of t.
#[inline]
pub(crate) fn next_step(
    t: f64,
    h: f64,
    t_end: f64,
    attempted: usize,
    tol: &Tolerances,
) -> Result<(f64, f64, bool), IntegrationError> {
    if attempted >= tol.max_steps {
        return Err(IntegrationError::TooManySteps {
            t,
            max: tol.max_steps,
        });
    }
    let hh = h.min(tol.h_max);
    if t + 1.01 * hh >= t_end {
        return Ok((t_end - t, t_end, true));
    }
    if hh < tol.h_min || t + hh <= t {
        return Err(IntegrationError::StepCollapse { t, h: hh });
    }
    Ok((hh, t + hh, false))
}

/// Where an integration stops: the time, the state and the terminal event (None: t_end).
pub(crate) type Stop<const N: usize> = (f64, SVector<f64, N>, Option<usize>);

impl<const N: usize> Outcome<N> {
    /// The outcome of an adaptive stepper at `stop`, with its counts (accepted, rejected,
    /// evaluations) and the controller's proposal `h_new` (after an event) or, at t_end, the
    /// unclipped one, the larger of `h_new` and the step `h` it had before clipping.
    pub(crate) fn at_stop(
        (t, y, event): Stop<N>,
        (steps, rejected, rhs_evals): (usize, usize, usize),
        h_new: f64,
        h: f64,
    ) -> Outcome<N> {
        Outcome {
            t,
            y,
            event,
            steps,
            rejected,
            rhs_evals,
            h_next: if event.is_some() { h_new } else { h_new.max(h) },
        }
    }
}

/// Where an accepted step `[t, t_new]` ends the integration: at the earliest terminal event
/// inside it (located on the continuous extension `make_interp` builds), or at `t_new` when it
/// is the last step. The observer sees the stopping point, or `t_new` when the integration goes
/// on (`None`). Shared by the adaptive steppers.
#[allow(clippy::too_many_arguments)]
pub(crate) fn end_of_step<const N: usize, I: Interpolant<N>>(
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    (t, t_new): (f64, f64),
    y_new: &SVector<f64, N>,
    first_step: bool,
    last: bool,
    make_interp: impl FnOnce() -> Result<I, IntegrationError>,
    observer: &mut dyn FnMut(f64, &SVector<f64, N>),
) -> Result<Option<Stop<N>>, IntegrationError> {
    if !events.is_empty() {
        if let Some((idx, te, ye)) =
            find_event(events, g_prev, t, t_new, y_new, first_step, make_interp)?
        {
            observer(te, &ye);
            return Ok(Some((te, ye, Some(idx))));
        }
    }
    observer(t_new, y_new);
    Ok(last.then_some((t_new, *y_new, None)))
}

fn validate(method: Method, tol: &Tolerances, t0: f64, t_end: f64) -> Result<(), IntegrationError> {
    let err = |s: String| Err(IntegrationError::Settings(s));
    if !t0.is_finite() || !t_end.is_finite() {
        return err(format!("t0 = {t0} and t_end = {t_end} must be finite"));
    }
    if t_end <= t0 {
        return err(format!("t_end = {t_end} must be greater than t0 = {t0}"));
    }
    // Written so that NaN fails every check.
    if !(tol.rtol.is_finite() && tol.rtol >= 10.0 * f64::EPSILON) {
        return err(format!(
            "rtol = {} must be finite and at least {:e}",
            tol.rtol,
            10.0 * f64::EPSILON
        ));
    }
    if !(tol.atol.is_finite() && tol.atol > 0.0) {
        return err(format!("atol = {} must be finite and positive", tol.atol));
    }
    if !(tol.h_initial.is_finite() && tol.h_initial >= 0.0) {
        return err(format!(
            "h_initial = {} must be finite and non-negative (0 = automatic)",
            tol.h_initial
        ));
    }
    if tol.h_max.is_nan() || tol.h_max <= 0.0 {
        return err(format!("h_max = {} must be positive", tol.h_max));
    }
    if !(tol.h_min.is_finite() && tol.h_min >= 0.0 && tol.h_min <= tol.h_max) {
        return err(format!(
            "h_min = {} must be finite, non-negative and not above h_max = {}",
            tol.h_min, tol.h_max
        ));
    }
    if tol.max_steps == 0 {
        return err("max_steps must be at least 1".to_string());
    }
    if let Method::Rk4 { step } = method {
        if !(step.is_finite() && step > 0.0) {
            return err(format!("RK4 step = {step} must be finite and positive"));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Public driver
// ---------------------------------------------------------------------------------------------

/// Integrate from (t0, y0) towards t_end (t_end > t0; error Settings otherwise).
///
/// After every accepted step, `observer(t, &y)` is called: with `t0` first, then each accepted
/// step end, and finally the event point if a terminal event stops the integration (the step end
/// beyond the event is not reported). Times seen by the observer are strictly increasing and the
/// last one equals `Outcome::t`.
///
/// Events follow the rule in the module documentation; the earliest terminal event in a step wins
/// (ties: lowest index), and integration returns at the event time with `y` from the dense output
/// (DOPRI5 continuous extension; cubic Hermite for RK4). Non-terminal events are ignored.
///
/// Errors: NaN/inf in a state or rhs value → `NonFinite` (at the stage time); controller step
/// below `h_min` (or below the resolution of `t`) → `StepCollapse`; more than `max_steps`
/// attempted steps → `TooManySteps`; rhs `Err(msg)` → `Rhs`; bad settings → `Settings`.
#[allow(clippy::too_many_arguments)]
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    method: Method,
    tol: &Tolerances,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(f64, &SVector<f64, N>),
) -> Result<Outcome<N>, IntegrationError> {
    validate(method, tol, t0, t_end)?;
    if !all_finite(&y0) {
        return Err(IntegrationError::NonFinite { t: t0 });
    }
    let mut g_prev: Vec<f64> = events.iter().map(|e| (e.g)(t0, &y0)).collect();
    observer(t0, &y0);
    match method {
        Method::DormandPrince => dopri5(sys, tol, t0, y0, t_end, events, &mut g_prev, observer),
        Method::Dop853 => dop853(sys, tol, t0, y0, t_end, events, &mut g_prev, observer),
        Method::Rk4 { step } => rk4(sys, step, tol, t0, y0, t_end, events, &mut g_prev, observer),
    }
}

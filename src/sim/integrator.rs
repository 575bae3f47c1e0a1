//! ODE integrators for the trajectory simulator.
//!
//! * [`Method::DormandPrince`]: adaptive Dormand–Prince 5(4) (Hairer's DOPRI5: FSAL, 7 stages, local
//!   extrapolation, PI step-size control with β = 0.04, safety 0.9, step ratio limited to [0.2, 5],
//!   Hairer's automatic starting step) with the standard 4th-order continuous extension
//!   (Hairer/Shampine dense output, built from the 7 stages of the step) used to locate events.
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

/// Right-hand side of y' = f(t, y). Errors (e.g. a table lookup out of range) are passed through.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> Result<SVector<f64, N>, String>;
}

impl<const N: usize, F> OdeSystem<N> for F
where
    F: Fn(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, String>,
{
    #[inline(always)]
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> Result<SVector<f64, N>, String> {
        self(t, y)
    }
}

/// Integration method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) controlled by [`Tolerances`].
    DormandPrince,
    /// Fixed-step classic RK4. The last step is shortened to land exactly on `t_end`
    /// (a remainder below 1e-9 steps is absorbed into the previous step).
    Rk4 { step: f64 },
}

/// Error-control settings (used by [`Method::DormandPrince`]; always validated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, must be ≥ 10·ε (≈ 2.2e-15) and finite.
    pub rtol: f64,
    /// Absolute tolerance, must be > 0 and finite.
    pub atol: f64,
    /// Initial step; 0 => automatic (Hairer's starting-step algorithm). Clamped to `[h_min, h_max]`.
    pub h_initial: f64,
    /// Maximum step (may be `f64::INFINITY`).
    pub h_max: f64,
    /// Minimum step; a controller-proposed step below it gives [`IntegrationError::StepCollapse`].
    /// (The final step clipped to land on `t_end` may be shorter.)
    pub h_min: f64,
    /// Maximum number of attempted steps (accepted + rejected).
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-9,
            atol: 1e-12,
            h_initial: 0.0,
            h_max: f64::INFINITY,
            h_min: 1e-14,
            max_steps: 1_000_000,
        }
    }
}

impl Tolerances {
    /// Default settings with the given relative and absolute tolerances.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Tolerances {
            rtol,
            atol,
            ..Tolerances::default()
        }
    }
}

/// Crossing direction of an event function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// g goes from negative to zero/positive.
    Rising,
    /// g goes from positive to zero/negative.
    Falling,
    /// Either of the above.
    Either,
}

/// A scalar event function g(t, y); the event is the time where g crosses zero in the given direction.
/// Only terminal events are acted upon; non-terminal events are ignored (see module docs).
#[derive(Clone, Copy)]
pub struct Event<'a, const N: usize> {
    pub g: &'a dyn Fn(f64, &SVector<f64, N>) -> f64,
    pub direction: Direction,
    pub terminal: bool,
}

impl<'a, const N: usize> Event<'a, N> {
    /// A terminal event.
    pub fn terminal(g: &'a dyn Fn(f64, &SVector<f64, N>) -> f64, direction: Direction) -> Self {
        Event {
            g,
            direction,
            terminal: true,
        }
    }
}

impl<const N: usize> std::fmt::Debug for Event<'_, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish_non_exhaustive()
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

#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum IntegrationError {
    #[error("non-finite state at t = {t} s")]
    NonFinite { t: f64 },
    #[error("step size collapsed to {h:e} s at t = {t} s")]
    StepCollapse { t: f64, h: f64 },
    #[error("more than {max} steps before t = {t} s")]
    TooManySteps { t: f64, max: usize },
    #[error("right-hand side failed at t = {t} s: {msg}")]
    Rhs { t: f64, msg: String },
    #[error("invalid integrator setting: {0}")]
    Settings(String),
}

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4) coefficients (Hairer, Nørsett & Wanner; DOPRI5).
// ---------------------------------------------------------------------------------------------
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;

// Error estimate coefficients: b(5th order) - b(4th order embedded).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Dense output coefficients (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size controller.
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Largest step shrink per step (h_new >= h / FAC_SHRINK).
const FAC_SHRINK: f64 = 5.0;
/// Largest step growth per step (h_new <= h / FAC_GROW).
const FAC_GROW: f64 = 0.2;

/// Absolute part of the event-time tolerance.
const EVENT_T_TOL: f64 = 1e-12;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

#[inline(always)]
fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Evaluate the rhs with finiteness checks on input and output.
#[inline(always)]
fn eval_rhs<const N: usize, S: OdeSystem<N>>(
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
        .map_err(|msg| IntegrationError::Rhs { t, msg })?;
    if !all_finite(&f) {
        return Err(IntegrationError::NonFinite { t });
    }
    Ok(f)
}

/// RMS of v_i / sk_i with sk_i = atol + rtol * max(|a_i|, |b_i|).
#[inline(always)]
fn scaled_rms<const N: usize>(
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

/// Hairer's starting-step heuristic (HNW I, II.4), with RMS norms. Costs one rhs evaluation.
fn initial_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    span: f64,
    tol: &Tolerances,
    evals: &mut usize,
) -> Result<f64, IntegrationError> {
    let d0 = scaled_rms(y0, y0, y0, tol);
    let d1 = scaled_rms(f0, y0, y0, tol);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(tol.h_max).min(span);
    let y1 = y0 + f0 * h0;
    let f1 = eval_rhs(sys, t0 + h0, &y1, evals)?;
    let d2 = scaled_rms(&(f1 - f0), y0, y0, tol) / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dmax).powf(0.2)
    };
    Ok((100.0 * h0).min(h1).min(tol.h_max).min(span))
}

// ---------------------------------------------------------------------------------------------
// Interpolants and event location
// ---------------------------------------------------------------------------------------------

trait Interpolant<const N: usize> {
    fn eval(&self, t: f64) -> SVector<f64, N>;
}

/// DOPRI5 continuous extension (order 4) over one step.
struct DpDense<const N: usize> {
    t: f64,
    h: f64,
    r1: SVector<f64, N>,
    r2: SVector<f64, N>,
    r3: SVector<f64, N>,
    r4: SVector<f64, N>,
    r5: SVector<f64, N>,
}

impl<const N: usize> DpDense<N> {
    /// `k` = the 7 stages (k[6] = f(t+h, y_new), FSAL).
    fn new(
        t: f64,
        h: f64,
        y: &SVector<f64, N>,
        y_new: &SVector<f64, N>,
        k: [&SVector<f64, N>; 7],
    ) -> Self {
        let ydiff = y_new - y;
        let bspl = k[0] * h - ydiff;
        let r4 = ydiff - k[6] * h - bspl;
        let r5 = (k[0] * D1 + k[2] * D3 + k[3] * D4 + k[4] * D5 + k[5] * D6 + k[6] * D7) * h;
        DpDense {
            t,
            h,
            r1: *y,
            r2: ydiff,
            r3: bspl,
            r4,
            r5,
        }
    }
}

impl<const N: usize> Interpolant<N> for DpDense<N> {
    #[inline]
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let th = (t - self.t) / self.h;
        let th1 = 1.0 - th;
        self.r1 + (self.r2 + (self.r3 + (self.r4 + self.r5 * th1) * th) * th1) * th
    }
}

/// Cubic Hermite interpolant from end-point values and derivatives.
struct Hermite<const N: usize> {
    t: f64,
    h: f64,
    y0: SVector<f64, N>,
    y1: SVector<f64, N>,
    f0: SVector<f64, N>,
    f1: SVector<f64, N>,
}

impl<const N: usize> Interpolant<N> for Hermite<N> {
    #[inline]
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t) / self.h;
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        self.y0 * h00 + self.f0 * (h10 * self.h) + self.y1 * h01 + self.f1 * (h11 * self.h)
    }
}

#[inline]
fn crosses(direction: Direction, ga: f64, gb: f64) -> bool {
    let rising = ga < 0.0 && gb >= 0.0;
    let falling = ga > 0.0 && gb <= 0.0;
    match direction {
        Direction::Rising => rising,
        Direction::Falling => falling,
        Direction::Either => rising || falling,
    }
}

#[inline]
fn time_tol(t: f64) -> f64 {
    EVENT_T_TOL + 4.0 * f64::EPSILON * t.abs()
}

/// Brent's method (zeroin) for a root of `f` in `[a, b]`, `fa`/`fb` of strictly opposite signs.
/// Returns the end of the final bracket lying on `b`'s side of the root (where f has the sign of
/// `fb`, or is zero). Bracket width at exit ≤ 1e-12 + 4ε|t|.
fn brent<F: FnMut(f64) -> f64>(mut f: F, a0: f64, b0: f64, fa0: f64, fb0: f64) -> f64 {
    let after_positive = fb0 > 0.0;
    let (mut a, mut b, mut fa, mut fb) = (a0, b0, fa0, fb0);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..300 {
        if (fb > 0.0) == (fc > 0.0) && fb != 0.0 {
            // b and c on the same side: reset c to a.
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * EVENT_T_TOL;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p >= 3.0 * xm * q - (tol1 * q).abs() || p >= (0.5 * e * q).abs() {
                d = xm;
                e = d;
            } else {
                e = d;
                d = p / q;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if fb.is_nan() {
            // Cannot continue bracketing; fall back to the known far end.
            return b0;
        }
    }
    if fb == 0.0 || (fb > 0.0) == after_positive {
        b
    } else {
        c
    }
}

/// Check all events over the accepted step `[ta, tb]` and return the earliest terminal event
/// `(index, t, y)`. `g_prev` holds g at `ta` on entry and g at `tb` on exit. The interpolant is
/// only built when some event crosses.
#[allow(clippy::too_many_arguments)]
fn find_event<const N: usize, I: Interpolant<N>>(
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    ta: f64,
    tb: f64,
    y_b: &SVector<f64, N>,
    first_step: bool,
    make_interp: impl FnOnce() -> I,
) -> Option<(usize, f64, SVector<f64, N>)> {
    let mut make = Some(make_interp);
    let mut interp: Option<I> = None;
    let mut best: Option<(usize, f64)> = None;
    for (i, ev) in events.iter().enumerate() {
        if !ev.terminal {
            continue;
        }
        let ga = g_prev[i];
        let gb = (ev.g)(tb, y_b);
        g_prev[i] = gb;
        if !crosses(ev.direction, ga, gb) {
            continue;
        }
        let tr = if gb == 0.0 {
            tb
        } else {
            if interp.is_none() {
                interp = make.take().map(|m| m());
            }
            match interp.as_ref() {
                Some(p) => brent(|t| (ev.g)(t, &p.eval(t)), ta, tb, ga, gb),
                None => tb,
            }
        };
        if first_step && tr - ta <= time_tol(ta) {
            // g(t0) was only round-off away from zero: the phase starts on this event.
            continue;
        }
        if best.is_none_or(|(_, tbest)| tr < tbest) {
            best = Some((i, tr));
        }
    }
    let (i, tr) = best?;
    let y = if tr >= tb {
        *y_b
    } else {
        match interp.as_ref() {
            Some(p) => p.eval(tr),
            None => *y_b,
        }
    };
    Some((i, tr, y))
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
        Method::Rk4 { step } => rk4(sys, step, tol, t0, y0, t_end, events, &mut g_prev, observer),
    }
}

#[allow(clippy::too_many_arguments)]
fn dopri5<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    tol: &Tolerances,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    observer: &mut dyn FnMut(f64, &SVector<f64, N>),
) -> Result<Outcome<N>, IntegrationError> {
    let mut evals = 0usize;
    let mut t = t0;
    let mut y = y0;
    let mut k1 = eval_rhs(sys, t, &y, &mut evals)?;
    let mut h = if tol.h_initial > 0.0 {
        tol.h_initial
    } else {
        initial_step(sys, t0, &y0, &k1, t_end - t0, tol, &mut evals)?
    };
    h = h.max(tol.h_min).min(tol.h_max);

    let mut facold: f64 = 1e-4;
    let mut reject_prev = false;
    let mut steps = 0usize;
    let mut rejected = 0usize;
    let mut first_step = true;

    loop {
        if steps + rejected >= tol.max_steps {
            return Err(IntegrationError::TooManySteps {
                t,
                max: tol.max_steps,
            });
        }
        let mut hh = h.min(tol.h_max);
        let last = t + 1.01 * hh >= t_end;
        let t_new = if last {
            hh = t_end - t;
            t_end
        } else {
            if hh < tol.h_min || t + hh <= t {
                return Err(IntegrationError::StepCollapse { t, h: hh });
            }
            t + hh
        };

        let k2 = eval_rhs(sys, t + C2 * hh, &(y + k1 * (A21 * hh)), &mut evals)?;
        let k3 = eval_rhs(
            sys,
            t + C3 * hh,
            &(y + (k1 * A31 + k2 * A32) * hh),
            &mut evals,
        )?;
        let k4 = eval_rhs(
            sys,
            t + C4 * hh,
            &(y + (k1 * A41 + k2 * A42 + k3 * A43) * hh),
            &mut evals,
        )?;
        let k5 = eval_rhs(
            sys,
            t + C5 * hh,
            &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * hh),
            &mut evals,
        )?;
        let k6 = eval_rhs(
            sys,
            t_new,
            &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * hh),
            &mut evals,
        )?;
        let y_new = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * hh;
        let k7 = eval_rhs(sys, t_new, &y_new, &mut evals)?;

        let err_vec = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * hh;
        let err = scaled_rms(&err_vec, &y, &y_new, tol);

        if err <= 1.0 {
            // Accepted.
            steps += 1;
            let fac11 = err.powf(EXPO1);
            let fac = (fac11 / facold.powf(BETA) / SAFETY).clamp(FAC_GROW, FAC_SHRINK);
            let mut h_new = hh / fac;
            if reject_prev {
                h_new = h_new.min(hh);
            }
            facold = err.max(1e-4);
            reject_prev = false;

            if !events.is_empty() {
                let hit = find_event(events, g_prev, t, t_new, &y_new, first_step, || {
                    DpDense::new(t, hh, &y, &y_new, [&k1, &k2, &k3, &k4, &k5, &k6, &k7])
                });
                if let Some((idx, te, ye)) = hit {
                    observer(te, &ye);
                    return Ok(Outcome {
                        t: te,
                        y: ye,
                        event: Some(idx),
                        steps,
                        rejected,
                        rhs_evals: evals,
                        h_next: h_new,
                    });
                }
            }
            observer(t_new, &y_new);
            if last {
                return Ok(Outcome {
                    t: t_new,
                    y: y_new,
                    event: None,
                    steps,
                    rejected,
                    rhs_evals: evals,
                    h_next: h_new.max(h),
                });
            }
            first_step = false;
            t = t_new;
            y = y_new;
            k1 = k7;
            h = h_new;
        } else {
            // Rejected (NaN error also lands here and shrinks maximally).
            rejected += 1;
            reject_prev = true;
            let shrink = if err.is_finite() {
                (err.powf(EXPO1) / SAFETY).min(FAC_SHRINK)
            } else {
                FAC_SHRINK
            };
            h = hh / shrink;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn rk4<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    step: f64,
    tol: &Tolerances,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    observer: &mut dyn FnMut(f64, &SVector<f64, N>),
) -> Result<Outcome<N>, IntegrationError> {
    // Number of steps; a remainder below 1e-9 of a step is absorbed into the last full step.
    let ratio = (t_end - t0) / step;
    let n_steps = ((ratio - 1e-9).ceil() as usize).max(1);

    let mut evals = 0usize;
    let mut t = t0;
    let mut y = y0;
    let mut k1 = eval_rhs(sys, t, &y, &mut evals)?;
    for i in 0..n_steps {
        if i >= tol.max_steps {
            return Err(IntegrationError::TooManySteps {
                t,
                max: tol.max_steps,
            });
        }
        let last = i + 1 == n_steps;
        let t_new = if last {
            t_end
        } else {
            t0 + (i + 1) as f64 * step
        };
        let hh = t_new - t;
        if hh <= 0.0 {
            return Err(IntegrationError::StepCollapse { t, h: step });
        }
        let half = 0.5 * hh;
        let tm = t + half;
        let k2 = eval_rhs(sys, tm, &(y + k1 * half), &mut evals)?;
        let k3 = eval_rhs(sys, tm, &(y + k2 * half), &mut evals)?;
        let k4 = eval_rhs(sys, t_new, &(y + k3 * hh), &mut evals)?;
        let y_new = y + (k1 + (k2 + k3) * 2.0 + k4) * (hh / 6.0);
        let f_new = eval_rhs(sys, t_new, &y_new, &mut evals)?;

        if !events.is_empty() {
            let hit = find_event(events, g_prev, t, t_new, &y_new, i == 0, || Hermite {
                t,
                h: hh,
                y0: y,
                y1: y_new,
                f0: k1,
                f1: f_new,
            });
            if let Some((idx, te, ye)) = hit {
                observer(te, &ye);
                return Ok(Outcome {
                    t: te,
                    y: ye,
                    event: Some(idx),
                    steps: i + 1,
                    rejected: 0,
                    rhs_evals: evals,
                    h_next: step,
                });
            }
        }
        observer(t_new, &y_new);
        t = t_new;
        y = y_new;
        k1 = f_new;
    }
    Ok(Outcome {
        t,
        y,
        event: None,
        steps: n_steps,
        rejected: 0,
        rhs_evals: evals,
        h_next: step,
    })
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};
    use std::f64::consts::{FRAC_PI_2, LN_2, PI};

    type V2 = Vector2<f64>;
    type V1 = Vector1<f64>;

    fn osc(_t: f64, y: &V2) -> Result<V2, String> {
        Ok(V2::new(y[1], -y[0]))
    }

    fn decay(_t: f64, y: &V1) -> Result<V1, String> {
        Ok(V1::new(-y[0]))
    }

    fn run<const N: usize, S: OdeSystem<N>>(
        sys: &S,
        method: Method,
        tol: &Tolerances,
        t0: f64,
        y0: SVector<f64, N>,
        t_end: f64,
        events: &[Event<'_, N>],
    ) -> Result<Outcome<N>, IntegrationError> {
        integrate(sys, method, tol, t0, y0, t_end, events, &mut |_, _| {})
    }

    /// Max deviation from (cos t, -sin t) at every observed point, plus the outcome.
    fn osc_run(method: Method, tol: &Tolerances, t_end: f64) -> (f64, f64, Outcome<2>) {
        let mut max_err: f64 = 0.0;
        let mut max_energy: f64 = 0.0;
        let out = integrate(
            &osc,
            method,
            tol,
            0.0,
            V2::new(1.0, 0.0),
            t_end,
            &[],
            &mut |t, y| {
                max_err = max_err
                    .max((y[0] - t.cos()).abs())
                    .max((y[1] + t.sin()).abs());
                max_energy = max_energy.max((y.norm_squared() - 1.0).abs());
            },
        )
        .unwrap();
        (max_err, max_energy, out)
    }

    #[test]
    fn harmonic_oscillator_dp_and_rk4() {
        let t_end = 20.0 * PI;
        let tol = Tolerances::new(1e-10, 1e-12);
        let (err, energy, out) = osc_run(Method::DormandPrince, &tol, t_end);
        assert_eq!(out.t, t_end);
        assert_eq!(out.event, None);
        assert!(err < 1e-8, "DP error {err:e}");
        assert!(energy < 1e-8, "DP energy drift {energy:e}");
        assert!(out.steps > 100 && out.steps < 5000, "steps {}", out.steps);
        // FSAL: 6 evaluations per attempted step + first f + initial-step probe.
        assert_eq!(out.rhs_evals, 6 * (out.steps + out.rejected) + 2);

        let (err4, energy4, out4) = osc_run(Method::Rk4 { step: 1e-3 }, &tol, t_end);
        assert_eq!(out4.t, t_end);
        assert!(err4 < 1e-9, "RK4 error {err4:e}");
        assert!(energy4 < 1e-9, "RK4 energy drift {energy4:e}");
        assert_eq!(out4.steps, (t_end / 1e-3).ceil() as usize);
        assert_eq!(out4.rhs_evals, 4 * out4.steps + 1);

        // A coarse RK4 must be visibly worse (guards against a vacuous comparison).
        let (err_coarse, _, _) = osc_run(Method::Rk4 { step: 0.1 }, &tol, t_end);
        assert!(err_coarse > 1e-5, "coarse RK4 error {err_coarse:e}");
    }

    #[test]
    fn rk4_fixed_steps_land_on_t_end_without_sliver() {
        let mut times = Vec::new();
        let out = integrate(
            &osc,
            Method::Rk4 { step: 1e-3 },
            &Tolerances::default(),
            0.0,
            V2::new(1.0, 0.0),
            10.0,
            &[],
            &mut |t, _| times.push(t),
        )
        .unwrap();
        assert_eq!(out.steps, 10_000);
        assert_eq!(*times.last().unwrap(), 10.0);
        let min_dt = times
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        assert!(min_dt > 0.999e-3, "min dt {min_dt:e}");
        // Non-multiple span: last step shortened.
        let out = run(
            &osc,
            Method::Rk4 { step: 0.3 },
            &Tolerances::default(),
            0.0,
            V2::new(1.0, 0.0),
            1.0,
            &[],
        )
        .unwrap();
        assert_eq!(out.steps, 4);
        assert_eq!(out.t, 1.0);
    }

    #[test]
    fn convergence_with_tolerance_and_step() {
        let t_end = 20.0 * PI;
        let mut errs = Vec::new();
        let mut steps = Vec::new();
        for k in 5..=11 {
            let rtol = 10f64.powi(-k);
            let tol = Tolerances::new(rtol, rtol * 1e-3);
            let (err, _, out) = osc_run(Method::DormandPrince, &tol, t_end);
            errs.push(err);
            steps.push(out.steps);
        }
        for w in errs.windows(2) {
            assert!(
                w[1] < w[0] / 3.0,
                "tenfold tighter rtol must cut error >3x: {errs:?}"
            );
        }
        for w in steps.windows(2) {
            assert!(
                w[1] > w[0],
                "tighter tolerance must take more steps: {steps:?}"
            );
        }
        assert!(errs[0] / errs[errs.len() - 1] > 1e4, "{errs:?}");

        // RK4: halving the step cuts the global error by ~2^4.
        let tol = Tolerances::default();
        let (e1, _, _) = osc_run(Method::Rk4 { step: 0.02 }, &tol, t_end);
        let (e2, _, _) = osc_run(Method::Rk4 { step: 0.01 }, &tol, t_end);
        let ratio = e1 / e2;
        assert!(ratio > 13.0 && ratio < 19.0, "RK4 halving ratio {ratio}");
    }

    #[test]
    fn exponential_decay_terminal_event_at_ln2() {
        let g = |_t: f64, y: &V1| y[0] - 0.5;
        let tol = Tolerances::new(1e-10, 1e-14);
        let ev = [Event::terminal(&g, Direction::Falling)];
        let out = run(
            &decay,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(1.0),
            5.0,
            &ev,
        )
        .unwrap();
        assert_eq!(out.event, Some(0));
        assert!(
            (out.t - LN_2).abs() < 1e-10,
            "t = {} vs ln2, diff {:e}",
            out.t,
            out.t - LN_2
        );
        assert!((out.y[0] - 0.5).abs() < 1e-10);
        // Returned point is on the far side of the crossing (or exactly on it).
        assert!(g(out.t, &out.y) <= 0.0);

        // Same with RK4 + Hermite interpolation.
        let out = run(
            &decay,
            Method::Rk4 { step: 1e-3 },
            &tol,
            0.0,
            V1::new(1.0),
            5.0,
            &ev,
        )
        .unwrap();
        assert_eq!(out.event, Some(0));
        assert!((out.t - LN_2).abs() < 1e-10, "RK4 diff {:e}", out.t - LN_2);

        // Wrong direction never fires.
        let ev = [Event::terminal(&g, Direction::Rising)];
        let out = run(
            &decay,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(1.0),
            5.0,
            &ev,
        )
        .unwrap();
        assert_eq!(out.event, None);
        assert_eq!(out.t, 5.0);
        assert!((out.y[0] - (-5.0f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn oscillator_event_directions() {
        let g = |_t: f64, y: &V2| y[0];
        let tol = Tolerances::new(1e-10, 1e-12);
        let y0 = V2::new(1.0, 0.0);
        let t_of = |dir: Direction| {
            let ev = [Event::terminal(&g, dir)];
            let out = run(&osc, Method::DormandPrince, &tol, 0.0, y0, 20.0, &ev).unwrap();
            assert_eq!(out.event, Some(0));
            out.t
        };
        let tf = t_of(Direction::Falling);
        let tr = t_of(Direction::Rising);
        let te = t_of(Direction::Either);
        assert!(
            (tf - FRAC_PI_2).abs() < 1e-10,
            "falling diff {:e}",
            tf - FRAC_PI_2
        );
        assert!(
            (tr - 3.0 * FRAC_PI_2).abs() < 1e-10,
            "rising diff {:e}",
            tr - 3.0 * FRAC_PI_2
        );
        assert_eq!(te, tf);

        // Earliest terminal event wins, regardless of order; non-terminal events are ignored.
        let g_shift = |_t: f64, y: &V2| y[0] + 0.5; // falls through zero at 2π/3
        let ev = [
            Event {
                g: &g_shift,
                direction: Direction::Falling,
                terminal: false,
            },
            Event::terminal(&g, Direction::Rising),
            Event::terminal(&g, Direction::Falling),
        ];
        let out = run(&osc, Method::DormandPrince, &tol, 0.0, y0, 20.0, &ev).unwrap();
        assert_eq!(out.event, Some(2));
        assert!((out.t - FRAC_PI_2).abs() < 1e-10);

        // Two crossings inside the same step: the earlier one wins even if listed later.
        let fixed = Tolerances {
            rtol: 1e-3,
            atol: 1e-3,
            h_initial: 0.5,
            h_max: 0.5,
            ..tol
        };
        let g13 = |t: f64, _y: &V2| t - 1.3;
        let g12 = |t: f64, _y: &V2| t - 1.2;
        let ev = [
            Event::terminal(&g13, Direction::Rising),
            Event::terminal(&g12, Direction::Rising),
        ];
        let out = run(&osc, Method::DormandPrince, &fixed, 0.0, y0, 20.0, &ev).unwrap();
        assert_eq!(out.event, Some(1));
        assert_eq!(out.steps, 3);
        assert!((out.t - 1.2).abs() < 1e-12);
        // A zero exactly at a step end counts and is reported at that step end.
        let g10 = |t: f64, _y: &V2| t - 1.0;
        let ev = [Event::terminal(&g10, Direction::Rising)];
        let mut last_obs = (0.0, V2::zeros());
        let out = integrate(
            &osc,
            Method::DormandPrince,
            &fixed,
            0.0,
            y0,
            20.0,
            &ev,
            &mut |t, y| last_obs = (t, *y),
        )
        .unwrap();
        assert_eq!((out.event, out.t, out.steps), (Some(0), 1.0, 2));
        assert_eq!(last_obs, (out.t, out.y));

        // g = (t-1)^2 touches zero exactly at a step end from above: that reaches a Falling event,
        // but leaving zero upwards in the next step is not a Rising crossing.
        let touch = |t: f64, _y: &V2| (t - 1.0) * (t - 1.0);
        let ev = [Event::terminal(&touch, Direction::Rising)];
        let out = run(&osc, Method::DormandPrince, &fixed, 0.0, y0, 3.0, &ev).unwrap();
        assert_eq!((out.event, out.t), (None, 3.0));
        let ev = [Event::terminal(&touch, Direction::Falling)];
        let out = run(&osc, Method::DormandPrince, &fixed, 0.0, y0, 3.0, &ev).unwrap();
        assert_eq!((out.event, out.t), (Some(0), 1.0));

        // RK4 with Hermite interpolation.
        let ev = [Event::terminal(&g, Direction::Rising)];
        let out = run(&osc, Method::Rk4 { step: 1e-3 }, &tol, 0.0, y0, 20.0, &ev).unwrap();
        assert!(
            (out.t - 3.0 * FRAC_PI_2).abs() < 1e-10,
            "rk4 diff {:e}",
            out.t - 3.0 * FRAC_PI_2
        );
    }

    #[test]
    fn event_at_start_does_not_fire() {
        let g = |_t: f64, y: &V2| y[0];
        let tol = Tolerances::new(1e-10, 1e-12);
        // g exactly zero at t0; x(t) = -sin(t - t0).
        let t0 = FRAC_PI_2;
        let y0 = V2::new(0.0, -1.0);
        for (dir, expect) in [
            (Direction::Falling, t0 + 2.0 * PI),
            (Direction::Rising, t0 + PI),
            (Direction::Either, t0 + PI),
        ] {
            let ev = [Event::terminal(&g, dir)];
            let out = run(&osc, Method::DormandPrince, &tol, t0, y0, 20.0, &ev).unwrap();
            assert_eq!(out.event, Some(0), "{dir:?}");
            assert!(
                (out.t - expect).abs() < 1e-9,
                "{dir:?}: {} vs {expect}",
                out.t
            );
        }

        // g exactly zero at t0 and moving in the event direction: still not an event; the next
        // genuine crossing in that direction is found.
        for (y0, dir) in [
            (V2::new(0.0, 1.0), Direction::Rising),
            (V2::new(0.0, -1.0), Direction::Falling),
        ] {
            for method in [Method::DormandPrince, Method::Rk4 { step: 1e-3 }] {
                let ev = [Event::terminal(&g, dir)];
                let out = run(&osc, method, &tol, 0.0, y0, 20.0, &ev).unwrap();
                assert!(
                    (out.t - 2.0 * PI).abs() < 1e-9,
                    "{dir:?} {method:?}: fired at {}",
                    out.t
                );
                let ev = [Event::terminal(&g, Direction::Either)];
                let out = run(&osc, method, &tol, 0.0, y0, 20.0, &ev).unwrap();
                assert!(
                    (out.t - PI).abs() < 1e-9,
                    "Either {method:?}: fired at {}",
                    out.t
                );
            }
        }

        // Chaining phases: restart exactly from the returned event point.
        let ev = [Event::terminal(&g, Direction::Falling)];
        let a = run(
            &osc,
            Method::DormandPrince,
            &tol,
            0.0,
            V2::new(1.0, 0.0),
            20.0,
            &ev,
        )
        .unwrap();
        let b = run(&osc, Method::DormandPrince, &tol, a.t, a.y, 20.0, &ev).unwrap();
        assert_eq!(b.event, Some(0));
        assert!((b.t - 5.0 * FRAC_PI_2).abs() < 1e-9, "chained t {}", b.t);
        let ev = [Event::terminal(&g, Direction::Either)];
        let c = run(&osc, Method::DormandPrince, &tol, a.t, a.y, 20.0, &ev).unwrap();
        assert!(
            (c.t - 3.0 * FRAC_PI_2).abs() < 1e-9,
            "chained either t {}",
            c.t
        );

        // g only round-off away from zero at t0 (wrong side): treated as starting on the event.
        let ev = [Event::terminal(&g, Direction::Rising)];
        let d = run(
            &osc,
            Method::DormandPrince,
            &tol,
            0.0,
            V2::new(-1e-17, 1.0),
            20.0,
            &ev,
        )
        .unwrap();
        assert!((d.t - 2.0 * PI).abs() < 1e-9, "near-zero start t {}", d.t);
        // ...but a genuine crossing shortly after t0 is found.
        let e = run(
            &osc,
            Method::DormandPrince,
            &tol,
            0.0,
            V2::new(-1e-3, 1.0),
            20.0,
            &ev,
        )
        .unwrap();
        assert!(
            (e.t - (1e-3f64).atan()).abs() < 1e-10,
            "early crossing t {}",
            e.t
        );
    }

    #[test]
    fn dense_output_accuracy_and_order() {
        // (a) DP dense output is exact for quadratures with polynomial solutions up to degree 4,
        // in a single large step; the step end is exact up to degree 5.
        let tol = Tolerances {
            rtol: 1.0,
            atol: 1.0,
            h_initial: 2.0,
            h_max: 2.0,
            ..Tolerances::default()
        };
        let gt = |t: f64, _y: &V1| t - 0.7;
        let ev = [Event::terminal(&gt, Direction::Rising)];
        let quart = |t: f64, _y: &V1| -> Result<V1, String> { Ok(V1::new(4.0 * t.powi(3))) };
        let out = run(
            &quart,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(0.0),
            2.0,
            &ev,
        )
        .unwrap();
        assert_eq!(out.steps, 1);
        assert!((out.t - 0.7).abs() < 1e-14);
        assert!(
            (out.y[0] - out.t.powi(4)).abs() < 1e-14,
            "quartic dense err {:e}",
            out.y[0] - out.t.powi(4)
        );
        let quint = |t: f64, _y: &V1| -> Result<V1, String> { Ok(V1::new(5.0 * t.powi(4))) };
        let end = run(
            &quint,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(0.0),
            2.0,
            &[],
        )
        .unwrap();
        assert_eq!(end.steps, 1);
        assert!(
            (end.y[0] - 32.0).abs() < 1e-12,
            "quintic step end {}",
            end.y[0]
        );
        let mid = run(
            &quint,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(0.0),
            2.0,
            &ev,
        )
        .unwrap();
        let dense_err = (mid.y[0] - mid.t.powi(5)).abs();
        assert!(
            dense_err > 1e-6,
            "dense output unexpectedly of order 5 ({dense_err:e})"
        );

        // (b) Oscillator on fixed large steps (h_max = h, loose tolerances); an event at a time in
        // the middle of a step (θ = 1/2 for all h) measures the interpolated state's error.
        let t_star = 1.35;
        let gs = |t: f64, _y: &V2| t - t_star;
        let ev = [Event::terminal(&gs, Direction::Rising)];
        let mut errs = Vec::new();
        for h in [0.9, 0.3, 0.1] {
            let tol = Tolerances {
                rtol: 1.0,
                atol: 1.0,
                h_initial: h,
                h_max: h,
                ..Tolerances::default()
            };
            let out = run(
                &osc,
                Method::DormandPrince,
                &tol,
                0.0,
                V2::new(1.0, 0.0),
                10.0,
                &ev,
            )
            .unwrap();
            assert_eq!(out.rejected, 0);
            assert_eq!(out.steps, (t_star / h).ceil() as usize);
            assert!((out.t - t_star).abs() < 1e-12);
            let e = (out.y[0] - t_star.cos())
                .abs()
                .max((out.y[1] + t_star.sin()).abs());
            errs.push(e);
        }
        let order = (errs[1] / errs[2]).ln() / 3f64.ln();
        assert!(
            order > 4.0 && order < 6.5,
            "observed order {order}, errs {errs:?}"
        );
        assert!(errs[2] < 1e-6, "{errs:?}");
    }

    #[test]
    fn error_cases() {
        let tol = Tolerances::default();
        let nan_after_1 = |t: f64, y: &V1| -> Result<V1, String> {
            Ok(if t > 1.0 {
                V1::new(f64::NAN)
            } else {
                V1::new(-y[0])
            })
        };
        match run(
            &nan_after_1,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(1.0),
            3.0,
            &[],
        ) {
            Err(IntegrationError::NonFinite { t }) => assert!(t > 1.0 && t < 1.5, "t = {t}"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
        match run(
            &nan_after_1,
            Method::Rk4 { step: 0.01 },
            &tol,
            0.0,
            V1::new(1.0),
            3.0,
            &[],
        ) {
            Err(IntegrationError::NonFinite { t }) => {
                assert!(t > 1.0 && t <= 1.01 + 1e-12, "t = {t}")
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
        let err_after = |t: f64, y: &V1| -> Result<V1, String> {
            if t > 0.5 {
                Err("table out of range".to_string())
            } else {
                Ok(V1::new(-y[0]))
            }
        };
        match run(
            &err_after,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(1.0),
            3.0,
            &[],
        ) {
            Err(IntegrationError::Rhs { t, msg }) => {
                assert!(t > 0.5 && t < 1.0, "t = {t}");
                assert_eq!(msg, "table out of range");
            }
            other => panic!("expected Rhs, got {other:?}"),
        }
        let blowup = |_t: f64, y: &V1| -> Result<V1, String> { Ok(V1::new(y[0] * y[0])) };
        let res = run(
            &blowup,
            Method::DormandPrince,
            &tol,
            0.0,
            V1::new(1.0),
            2.0,
            &[],
        );
        assert!(
            matches!(
                res,
                Err(IntegrationError::StepCollapse { .. }
                    | IntegrationError::NonFinite { .. }
                    | IntegrationError::TooManySteps { .. })
            ),
            "blow-up gave {res:?}"
        );
        if let Err(IntegrationError::StepCollapse { t, .. } | IntegrationError::NonFinite { t }) =
            res
        {
            assert!((t - 1.0).abs() < 1e-3, "blow-up detected at {t}");
        }
        let res = run(
            &blowup,
            Method::Rk4 { step: 1e-3 },
            &tol,
            0.0,
            V1::new(1.0),
            2.0,
            &[],
        );
        assert!(
            matches!(res, Err(IntegrationError::NonFinite { .. })),
            "{res:?}"
        );

        // Step limit.
        let few = Tolerances {
            max_steps: 10,
            ..tol
        };
        match run(
            &osc,
            Method::DormandPrince,
            &few,
            0.0,
            V2::new(1.0, 0.0),
            100.0,
            &[],
        ) {
            Err(IntegrationError::TooManySteps { t, max }) => {
                assert_eq!(max, 10);
                assert!(t > 0.0 && t < 100.0);
            }
            other => panic!("expected TooManySteps, got {other:?}"),
        }
        match run(
            &osc,
            Method::Rk4 { step: 0.1 },
            &few,
            0.0,
            V2::new(1.0, 0.0),
            100.0,
            &[],
        ) {
            Err(IntegrationError::TooManySteps { t, max: 10 }) => assert!((t - 1.0).abs() < 1e-12),
            other => panic!("expected TooManySteps, got {other:?}"),
        }
        // Non-finite initial state.
        let res = run(
            &osc,
            Method::DormandPrince,
            &tol,
            0.5,
            V2::new(f64::NAN, 0.0),
            1.0,
            &[],
        );
        assert_eq!(res.unwrap_err(), IntegrationError::NonFinite { t: 0.5 });
        // Error messages render.
        let msg = IntegrationError::StepCollapse { t: 1.0, h: 1e-15 }.to_string();
        assert!(msg.contains("1e-15"), "{msg}");
    }

    #[test]
    fn invalid_settings() {
        let y0 = V2::new(1.0, 0.0);
        let ok = Tolerances::default();
        let dp = Method::DormandPrince;
        let is_settings = |r: Result<Outcome<2>, IntegrationError>| {
            matches!(r, Err(IntegrationError::Settings(_)))
        };
        assert!(is_settings(run(&osc, dp, &ok, 1.0, y0, 1.0, &[])));
        assert!(is_settings(run(&osc, dp, &ok, 1.0, y0, 0.5, &[])));
        assert!(is_settings(run(&osc, dp, &ok, 0.0, y0, f64::NAN, &[])));
        assert!(is_settings(run(&osc, dp, &ok, 0.0, y0, f64::INFINITY, &[])));
        let bad = [
            Tolerances { rtol: 0.0, ..ok },
            Tolerances { rtol: -1e-6, ..ok },
            Tolerances {
                rtol: f64::NAN,
                ..ok
            },
            Tolerances { rtol: 1e-17, ..ok },
            Tolerances { atol: 0.0, ..ok },
            Tolerances { atol: -1e-9, ..ok },
            Tolerances {
                atol: f64::INFINITY,
                ..ok
            },
            Tolerances {
                h_initial: -1.0,
                ..ok
            },
            Tolerances { h_max: 0.0, ..ok },
            Tolerances { h_max: -1.0, ..ok },
            Tolerances { h_min: -1.0, ..ok },
            Tolerances {
                h_min: 1.0,
                h_max: 0.5,
                ..ok
            },
            Tolerances { max_steps: 0, ..ok },
        ];
        for t in bad {
            assert!(
                is_settings(run(&osc, dp, &t, 0.0, y0, 1.0, &[])),
                "{t:?} accepted"
            );
        }
        for step in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(
                is_settings(run(&osc, Method::Rk4 { step }, &ok, 0.0, y0, 1.0, &[])),
                "step {step}"
            );
        }
        // Sanity: the baseline settings are accepted.
        assert!(run(&osc, dp, &ok, 0.0, y0, 1.0, &[]).is_ok());
        assert!(run(&osc, Method::Rk4 { step: 0.1 }, &ok, 0.0, y0, 1.0, &[]).is_ok());
    }

    #[test]
    fn observer_sequence() {
        let g = |_t: f64, y: &V2| y[0];
        let ev = [Event::terminal(&g, Direction::Rising)];
        for method in [Method::DormandPrince, Method::Rk4 { step: 0.01 }] {
            for events in [&[][..], &ev[..]] {
                let mut seen: Vec<(f64, V2)> = Vec::new();
                let t0 = 0.25;
                let out = integrate(
                    &osc,
                    method,
                    &Tolerances {
                        h_max: 0.5,
                        ..Tolerances::default()
                    },
                    t0,
                    V2::new(1.0, 0.0),
                    10.0,
                    events,
                    &mut |t, y| seen.push((t, *y)),
                )
                .unwrap();
                assert_eq!(seen[0], (t0, V2::new(1.0, 0.0)));
                assert!(
                    seen.windows(2).all(|w| w[1].0 > w[0].0),
                    "{method:?}: times not increasing"
                );
                assert!(
                    seen.windows(2).all(|w| w[1].0 - w[0].0 <= 0.5 + 1e-12),
                    "h_max violated"
                );
                let (tl, yl) = *seen.last().unwrap();
                assert_eq!(tl, out.t);
                assert_eq!(yl, out.y);
                assert_eq!(seen.len(), out.steps + 1, "{method:?}");
                if events.is_empty() {
                    assert_eq!(out.t, 10.0);
                } else {
                    assert_eq!(out.event, Some(0));
                    assert!((out.t - (t0 + 3.0 * FRAC_PI_2)).abs() < 1e-8);
                }
            }
        }
    }

    #[test]
    fn closure_and_struct_systems() {
        struct Spring {
            k: f64,
        }
        impl OdeSystem<2> for Spring {
            fn rhs(&self, _t: f64, y: &V2) -> Result<V2, String> {
                Ok(V2::new(y[1], -self.k * y[0]))
            }
        }
        let k = 4.0;
        let closure = move |_t: f64, y: &V2| -> Result<V2, String> { Ok(V2::new(y[1], -k * y[0])) };
        let tol = Tolerances::new(1e-10, 1e-12);
        let a = run(
            &Spring { k },
            Method::DormandPrince,
            &tol,
            0.0,
            V2::new(1.0, 0.0),
            3.0,
            &[],
        )
        .unwrap();
        let b = run(
            &closure,
            Method::DormandPrince,
            &tol,
            0.0,
            V2::new(1.0, 0.0),
            3.0,
            &[],
        )
        .unwrap();
        assert_eq!(a, b);
        assert!((a.y[0] - 6.0f64.cos()).abs() < 1e-8);
    }
}

//! Event functions and their location inside an accepted step (see the event rule in the
//! [`super`] module documentation): Brent's method (zeroin; Brent 1973, ch. 4) on the step's
//! continuous extension.

use nalgebra::SVector;

use super::NumericsError;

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

/// Absolute part of the event-time tolerance.
const EVENT_T_TOL: f64 = 1e-12;

/// A continuous extension of one accepted step, used to locate events inside it.
pub(crate) trait Interpolant<const N: usize> {
    fn eval(&self, t: f64) -> SVector<f64, N>;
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
/// only built when some event crosses (building it may evaluate the right-hand side, DOP853's
/// three extra stages, and fail).
#[allow(clippy::too_many_arguments)]
pub(crate) fn find_event<const N: usize, I: Interpolant<N>>(
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    ta: f64,
    tb: f64,
    y_b: &SVector<f64, N>,
    first_step: bool,
    make_interp: impl FnOnce() -> Result<I, NumericsError>,
) -> Result<Option<(usize, f64, SVector<f64, N>)>, NumericsError> {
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
                interp = make.take().map(|m| m()).transpose()?;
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
    let Some((i, tr)) = best else {
        return Ok(None);
    };
    let y = if tr >= tb {
        *y_b
    } else {
        match interp.as_ref() {
            Some(p) => p.eval(tr),
            None => *y_b,
        }
    };
    Ok(Some((i, tr, y)))
}

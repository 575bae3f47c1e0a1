//! Adaptive Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.4–II.6: DOPRI5 with FSAL, local extrapolation, PI step-size control
//! with β = 0.04, safety 0.9, step ratio limited to [0.2, 5], the automatic starting step) and its
//! 4th-order continuous extension (Hairer's CONTD5) for event location.

use nalgebra::SVector;

use super::events::{Event, Interpolant};
use super::ode::{end_of_step, eval_rhs, next_step, scaled_rms, OdeSystem, Outcome};
use super::settings::Tolerances;
use super::NumericsError as IntegrationError;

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

/// Hairer's starting-step heuristic (HNW I, II.4), with RMS norms, for a method of `order`
/// (5 here, 8 for DOP853). Costs one rhs evaluation.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    span: f64,
    tol: &Tolerances,
    order: i32,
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
        (0.01 / dmax).powf(1.0 / f64::from(order))
    };
    Ok((100.0 * h0).min(h1).min(tol.h_max).min(span))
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

#[allow(clippy::too_many_arguments)]
pub(crate) fn dopri5<const N: usize, S: OdeSystem<N>>(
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
        initial_step(sys, t0, &y0, &k1, t_end - t0, tol, 5, &mut evals)?
    };
    h = h.max(tol.h_min).min(tol.h_max);

    let mut facold: f64 = 1e-4;
    let mut reject_prev = false;
    let mut steps = 0usize;
    let mut rejected = 0usize;
    let mut first_step = true;

    loop {
        let (hh, t_new, last) = next_step(t, h, t_end, steps + rejected, tol)?;

        // Stage arguments component by component, in nalgebra's operation order (the same
        // bits as `y + (k1 * a1 + k2 * a2 + …) * h`, without the temporaries).
        let k2 = eval_rhs(sys, t + C2 * hh, &(y + k1 * (A21 * hh)), &mut evals)?;
        let k3 = eval_rhs(
            sys,
            t + C3 * hh,
            &SVector::from_fn(|i, _| y[i] + (k1[i] * A31 + k2[i] * A32) * hh),
            &mut evals,
        )?;
        let k4 = eval_rhs(
            sys,
            t + C4 * hh,
            &SVector::from_fn(|i, _| y[i] + (k1[i] * A41 + k2[i] * A42 + k3[i] * A43) * hh),
            &mut evals,
        )?;
        let k5 = eval_rhs(
            sys,
            t + C5 * hh,
            &SVector::from_fn(|i, _| {
                y[i] + (k1[i] * A51 + k2[i] * A52 + k3[i] * A53 + k4[i] * A54) * hh
            }),
            &mut evals,
        )?;
        let k6 = eval_rhs(
            sys,
            t_new,
            &SVector::from_fn(|i, _| {
                y[i] + (k1[i] * A61 + k2[i] * A62 + k3[i] * A63 + k4[i] * A64 + k5[i] * A65) * hh
            }),
            &mut evals,
        )?;
        let y_new = SVector::from_fn(|i, _| {
            y[i] + (k1[i] * A71 + k3[i] * A73 + k4[i] * A74 + k5[i] * A75 + k6[i] * A76) * hh
        });
        let k7 = eval_rhs(sys, t_new, &y_new, &mut evals)?;

        let err_vec = SVector::from_fn(|i, _| {
            (k1[i] * E1 + k3[i] * E3 + k4[i] * E4 + k5[i] * E5 + k6[i] * E6 + k7[i] * E7) * hh
        });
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

            let stop = end_of_step(
                events,
                g_prev,
                (t, t_new),
                &y_new,
                first_step,
                last,
                || {
                    Ok(DpDense::new(
                        t,
                        hh,
                        &y,
                        &y_new,
                        [&k1, &k2, &k3, &k4, &k5, &k6, &k7],
                    ))
                },
                observer,
            )?;
            if let Some(stop) = stop {
                return Ok(Outcome::at_stop(stop, (steps, rejected, evals), h_new, h));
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

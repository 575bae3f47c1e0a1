//! Classic fixed-step Runge–Kutta 4 (for cross-checks), with cubic Hermite interpolation between
//! steps for event location. The last step is shortened to land exactly on `t_end` (a remainder
//! below 1e-9 steps is absorbed into the previous step).

use nalgebra::SVector;

use super::events::{find_event, Event, Interpolant};
use super::ode::{eval_rhs, OdeSystem, Outcome};
use super::settings::Tolerances;
use super::NumericsError as IntegrationError;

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

#[allow(clippy::too_many_arguments)]
pub(crate) fn rk4<const N: usize, S: OdeSystem<N>>(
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
            let hit = find_event(events, g_prev, t, t_new, &y_new, i == 0, || {
                Ok(Hermite {
                    t,
                    h: hh,
                    y0: y,
                    y1: y_new,
                    f0: k1,
                    f1: f_new,
                })
            })?;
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

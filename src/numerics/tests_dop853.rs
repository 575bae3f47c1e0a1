//! Unit tests of DOP853: closed-form solutions, the method's and the continuous extension's
//! orders, event location and the evaluation count.

#[cfg(test)]
mod cases {
    use super::super::events::{Direction, Event};
    use super::super::ode::{integrate, Outcome, RhsError};
    use super::super::settings::{Method, Tolerances};
    use nalgebra::{Vector1, Vector2};
    use std::f64::consts::{LN_2, PI};

    type V2 = Vector2<f64>;
    type V1 = Vector1<f64>;

    fn osc(_t: f64, y: &V2) -> Result<V2, RhsError> {
        Ok(V2::new(y[1], -y[0]))
    }

    /// Largest deviation from (cos t, −sin t) at the observed points, and the outcome.
    fn osc_run(method: Method, tol: &Tolerances, t_end: f64) -> (f64, Outcome<2>) {
        let mut worst: f64 = 0.0;
        let out = integrate(
            &osc,
            method,
            tol,
            0.0,
            V2::new(1.0, 0.0),
            t_end,
            &[],
            &mut |t, y| {
                worst = worst
                    .max((y[0] - t.cos()).abs())
                    .max((y[1] + t.sin()).abs());
            },
        )
        .unwrap();
        (worst, out)
    }

    #[test]
    fn oscillator_to_tolerance_with_fewer_steps_than_dopri5() {
        let t_end = 20.0 * PI;
        let tol = Tolerances::new(1e-10, 1e-12);
        let (err, out) = osc_run(Method::Dop853, &tol, t_end);
        assert_eq!(out.t, t_end);
        assert!(err < 1e-8, "DOP853 error {err:e}");
        // FSAL: 12 evaluations per attempted step, the first f and the initial-step probe.
        assert_eq!(out.rhs_evals, 12 * (out.steps + out.rejected) + 2);
        let (_, dp) = osc_run(Method::DormandPrince, &tol, t_end);
        assert!(
            3 * out.steps < dp.steps,
            "DOP853 {} steps against DOPRI5's {}",
            out.steps,
            dp.steps
        );
        // Tighter tolerance, smaller error, more steps.
        let mut last = (f64::INFINITY, 0usize);
        for k in 5..=11 {
            let r = 10f64.powi(-k);
            let (e, o) = osc_run(Method::Dop853, &Tolerances::new(r, r * 1e-3), t_end);
            assert!(
                e < last.0 && o.steps > last.1,
                "rtol 1e-{k}: {e:e}, {} steps",
                o.steps
            );
            last = (e, o.steps);
        }
    }

    /// Fixed steps (every step accepted): the global error falls as h⁸, the continuous
    /// extension's mid-step error as h⁷ or better.
    #[test]
    fn orders_of_the_method_and_its_continuous_extension() {
        let t_star = 1.35;
        let gs = |t: f64, _y: &V2| t - t_star;
        let ev = [Event::terminal(&gs, Direction::Rising)];
        let (mut ends, mut mids) = (Vec::new(), Vec::new());
        for h in [0.6, 0.3, 0.15] {
            let tol = Tolerances {
                rtol: 1.0,
                atol: 1.0,
                h_initial: h,
                h_max: h,
                ..Tolerances::default()
            };
            let end = integrate(
                &osc,
                Method::Dop853,
                &tol,
                0.0,
                V2::new(1.0, 0.0),
                6.0,
                &[],
                &mut |_, _| {},
            )
            .unwrap();
            assert_eq!(end.rejected, 0);
            ends.push(
                (end.y[0] - 6f64.cos())
                    .abs()
                    .max((end.y[1] + 6f64.sin()).abs()),
            );
            let mid = integrate(
                &osc,
                Method::Dop853,
                &tol,
                0.0,
                V2::new(1.0, 0.0),
                6.0,
                &ev,
                &mut |_, _| {},
            )
            .unwrap();
            assert!((mid.t - t_star).abs() < 1e-12);
            mids.push(
                (mid.y[0] - t_star.cos())
                    .abs()
                    .max((mid.y[1] + t_star.sin()).abs()),
            );
        }
        let order = |e: &[f64]| (e[1] / e[2]).ln() / 2f64.ln();
        assert!(
            order(&ends) > 7.5 && order(&ends) < 9.5,
            "method order {}, {ends:?}",
            order(&ends)
        );
        assert!(
            order(&mids) > 6.5,
            "continuous extension order {}, {mids:?}",
            order(&mids)
        );
        // A polynomial solution of degree 7 is exact in one step and inside it.
        let sept = |t: f64, _y: &V1| -> Result<V1, RhsError> { Ok(V1::new(7.0 * t.powi(6))) };
        let gt = |t: f64, _y: &V1| t - 0.7;
        let tol = Tolerances {
            rtol: 1.0,
            atol: 1.0,
            h_initial: 2.0,
            h_max: 2.0,
            ..Tolerances::default()
        };
        let ev = [Event::terminal(&gt, Direction::Rising)];
        let out = integrate(
            &sept,
            Method::Dop853,
            &tol,
            0.0,
            V1::new(0.0),
            2.0,
            &ev,
            &mut |_, _| {},
        )
        .unwrap();
        assert_eq!(out.steps, 1);
        // Exact but for round-off: the extension's terms h·Σ dⱼkⱼ reach ~1e5 here (d up to
        // ~500, k = 7t⁶ up to 448, h = 2), their sum 0.08.
        assert!(
            (out.y[0] - out.t.powi(7)).abs() < 1e-11,
            "{:e}",
            out.y[0] - out.t.powi(7)
        );
    }

    #[test]
    fn decay_event_at_ln2() {
        let decay = |_t: f64, y: &V1| -> Result<V1, RhsError> { Ok(V1::new(-y[0])) };
        let g = |_t: f64, y: &V1| y[0] - 0.5;
        let ev = [Event::terminal(&g, Direction::Falling)];
        let tol = Tolerances::new(1e-9, 1e-12);
        let out = integrate(
            &decay,
            Method::Dop853,
            &tol,
            0.0,
            V1::new(1.0),
            5.0,
            &ev,
            &mut |_, _| {},
        )
        .unwrap();
        assert_eq!(out.event, Some(0));
        assert!((out.t - LN_2).abs() < 1e-9, "t = {}", out.t);
        assert!((out.y[0] - 0.5).abs() < 1e-12);
    }
}

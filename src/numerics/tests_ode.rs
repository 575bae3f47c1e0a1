//! Unit tests of the integrators: closed-form solutions, event location, error paths.
//!
//! A test-only module (declared under `#[cfg(test)]` in `numerics/mod.rs`); its cases sit in
//! an inner `#[cfg(test)]` module as in every other file, so nothing here reads as library code.

#[cfg(test)]
mod cases {

    use super::super::events::{Direction, Event};
    use super::super::ode::{integrate, OdeSystem, Outcome, RhsError};
    use super::super::settings::{Method, Tolerances};
    use super::super::NumericsError as IntegrationError;
    use nalgebra::SVector;
    use nalgebra::{Vector1, Vector2};
    use std::f64::consts::{FRAC_PI_2, LN_2, PI};

    type V2 = Vector2<f64>;
    type V1 = Vector1<f64>;

    fn osc(_t: f64, y: &V2) -> Result<V2, RhsError> {
        Ok(V2::new(y[1], -y[0]))
    }

    fn decay(_t: f64, y: &V1) -> Result<V1, RhsError> {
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
        let quart = |t: f64, _y: &V1| -> Result<V1, RhsError> { Ok(V1::new(4.0 * t.powi(3))) };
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
        let quint = |t: f64, _y: &V1| -> Result<V1, RhsError> { Ok(V1::new(5.0 * t.powi(4))) };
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
        let nan_after_1 = |t: f64, y: &V1| -> Result<V1, RhsError> {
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
        let err_after = |t: f64, y: &V1| -> Result<V1, RhsError> {
            if t > 0.5 {
                Err("table out of range".into())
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
            Err(IntegrationError::Rhs { t, source }) => {
                assert!(t > 0.5 && t < 1.0, "t = {t}");
                assert_eq!(source.to_string(), "table out of range");
            }
            other => panic!("expected Rhs, got {other:?}"),
        }
        let blowup = |_t: f64, y: &V1| -> Result<V1, RhsError> { Ok(V1::new(y[0] * y[0])) };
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
        assert!(matches!(res.unwrap_err(), IntegrationError::NonFinite { t } if t == 0.5));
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
            fn rhs(&self, _t: f64, y: &V2) -> Result<V2, RhsError> {
                Ok(V2::new(y[1], -self.k * y[0]))
            }
        }
        let k = 4.0;
        let closure =
            move |_t: f64, y: &V2| -> Result<V2, RhsError> { Ok(V2::new(y[1], -k * y[0])) };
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

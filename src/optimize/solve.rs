//! The whole search: global sample → basins → local refinement → distinct optima → constrained
//! polish → sensitivities; the reported design is the best evaluation of the run.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::basins::{best_first, identify};
use super::evaluator::Evaluator;
use super::global::global_sample;
use super::polish::polish;
use super::refine::{distinct, refine, LocalOptimum};
use super::sensitivity::{sensitivities, Sensitivity};
use super::variable::{dist, x_to_unit};
use super::{DesignObjective, Evaluated, OptimizeError, SearchSettings, SolveObserver};

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveResult<D> {
    pub keys: Vec<String>,
    pub best: Evaluated<D>,
    /// Every distinct local optimum, best first.
    pub optima: Vec<LocalOptimum>,
    /// Evaluations of the global stage, in sample order.
    pub samples: Vec<Evaluated<D>>,
    /// Best penalised objective after each evaluation, in evaluation order.
    pub history: Vec<f64>,
    pub evaluations: usize,
    pub sqp_used: bool,
    pub sensitivities: Vec<Sensitivity>,
    pub constraint_names: Vec<&'static str>,
    /// True when the run was stopped early (Ctrl-C): the result is the best found so far.
    pub interrupted: bool,
}

/// Run the whole search. `constraint_names` label the objective's constraints in the result.
pub fn solve<O: DesignObjective>(
    objective: &O,
    settings: &SearchSettings,
    constraint_names: Vec<&'static str>,
    observer: &dyn SolveObserver,
    stop: &AtomicBool,
) -> Result<SolveResult<O::Details>, OptimizeError> {
    let vars = objective.variables();
    let ev = Evaluator::new(objective, observer, stop);

    observer.stage("global sample");
    let samples = match global_sample(&ev, settings) {
        Ok(s) => s,
        // Stopped during the global sample: the designs it finished are the sample (the
        // stages after it see the stop and return at once), unless none could be evaluated.
        Err(OptimizeError::Interrupted) => {
            let done = ev.log()?;
            if done.iter().all(|e| e.failure.is_some()) {
                return Err(OptimizeError::Interrupted);
            }
            done
        }
        Err(e) => return Err(e),
    };

    observer.stage("basins");
    let (seeds, mut interrupted) = identify(&ev, &samples, settings.max_basins)?;

    observer.stage("local refinement");
    let (optima, stopped) = refine(&ev, &samples, &seeds, settings)?;
    interrupted |= stopped;
    let order = best_first(&samples);
    let mut optima = distinct(vars, optima, &samples[order[0]]);

    let mut best = ev.settle(&optima[0].x);
    let mut sqp_used = false;
    if !interrupted {
        let (b, used, stopped) = polish(&ev, best)?;
        best = b;
        sqp_used = used;
        interrupted |= stopped;
    }

    let sens = if interrupted {
        Vec::new()
    } else {
        sensitivities(&ev, &best)?
    };

    let log = ev.log()?;
    // The reported design is the best evaluation of the whole run: after an interrupt that may
    // be a half-finished refinement, and a sensitivity probe can land lower than the refined
    // optimum (the refinement stopped on its budget or tolerance).
    let feasible_first = |a: &Evaluated<O::Details>, b: &Evaluated<O::Details>| {
        (a.max_violation() > 1e-9)
            .cmp(&(b.max_violation() > 1e-9))
            .then(a.penalised().total_cmp(&b.penalised()))
    };
    let mut improved_after_refinement = false;
    if let Some(e) = log.iter().min_by(|a, b| feasible_first(a, b)) {
        if feasible_first(e, &best) == std::cmp::Ordering::Less {
            best = e.clone();
            improved_after_refinement = true;
        }
    }
    // Keep the optima list consistent with the reported best.
    if let Some(first) = optima.first_mut() {
        if dist(&x_to_unit(vars, &first.x), &x_to_unit(vars, &best.x)) <= 0.02
            || improved_after_refinement
        {
            first.x = best.x.clone();
            first.ratio = best.value;
            first.penalised = best.penalised();
            first.max_violation = best.max_violation();
        }
    }
    let mut history = Vec::with_capacity(log.len());
    let mut b = f64::INFINITY;
    for e in &log {
        b = b.min(e.penalised());
        history.push(b);
    }
    Ok(SolveResult {
        keys: vars.iter().map(|v| v.key.clone()).collect(),
        best,
        optima,
        samples,
        history,
        evaluations: log.len(),
        sqp_used,
        sensitivities: sens,
        constraint_names,
        interrupted: interrupted || ev.stopped(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::testing::{
        branin, constrained_quadratic, nearest_branin_minimiser, settings, three_minima,
        three_minima_f, BRANIN_MIN, THREE_MINIMA,
    };
    use crate::optimize::Silent;

    /// Tolerances, as derived in the stage tests: Brent's 2·(x_tol + √ε) = 2.00003e-3 of the
    /// unit box (refine.rs), Nelder–Mead's 1e-5 in f and 1e-3 of the unit box in x on Branin
    /// (refine.rs), the SQP's 1e-6 in x and g (polish.rs).
    const BRENT_UNIT_TOL: f64 = 2.0 * (1e-3 + 1.5e-8);
    const NM_F_TOL: f64 = 1e-5;
    const NM_UNIT_TOL: f64 = 1e-3;
    const SQP_X_TOL: f64 = 1e-6;
    const SQP_G_TOL: f64 = 1e-6;

    fn check_bookkeeping<D>(r: &SolveResult<D>, samples: usize) {
        assert!(!r.interrupted);
        assert_eq!(r.samples.len(), samples);
        assert_eq!(r.history.len(), r.evaluations);
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(r.sensitivities.len(), r.keys.len());
        assert_eq!(
            r.optima[0].x, r.best.x,
            "the first optimum is the reported best"
        );
    }

    #[test]
    fn three_minima_best_is_the_global_one_and_all_are_reported() {
        let obj = three_minima();
        let stop = AtomicBool::new(false);
        let r = solve(&obj, &settings(3, 32, 40), vec![], &Silent, &stop).expect("solve");
        check_bookkeeping(&r, 32);
        assert_eq!(r.keys, vec!["x".to_string()]);
        assert!(!r.sqp_used, "no constraints, no SQP");
        let tol = BRENT_UNIT_TOL * 6.5;
        assert!(
            (r.best.x[0] - THREE_MINIMA[0].0).abs() <= tol,
            "best {:?}",
            r.best.x
        );
        assert_eq!(r.best.value, three_minima_f(r.best.x[0]));
        assert!(r.best.value >= THREE_MINIMA[0].1);
        assert_eq!(r.optima.len(), 3, "{:?}", r.optima);
        for (o, (x_star, _)) in r.optima.iter().zip(THREE_MINIMA) {
            assert!((o.x[0] - x_star).abs() <= tol, "{:?} for {x_star}", o.x);
        }
    }

    #[test]
    fn branin_finds_a_global_minimiser() {
        let obj = branin();
        let stop = AtomicBool::new(false);
        for refine_all_basins in [false, true] {
            let st = SearchSettings {
                refine_all_basins,
                ..settings(4, 64, 200)
            };
            let r = solve(&obj, &st, vec![], &Silent, &stop).expect("solve");
            check_bookkeeping(&r, 64);
            assert!(!r.sqp_used);
            assert!(
                r.best.value >= BRANIN_MIN && r.best.value - BRANIN_MIN <= NM_F_TOL,
                "f = {} at {:?}",
                r.best.value,
                r.best.x
            );
            let (_, d) = nearest_branin_minimiser(&r.best.x);
            assert!(d <= NM_UNIT_TOL, "{:?} is {d} from a minimiser", r.best.x);
            if refine_all_basins {
                // Every refined basin is a global minimum, and they are distinct.
                assert!(r.optima.len() >= 2, "{:?}", r.optima);
                let mut which: Vec<usize> = r
                    .optima
                    .iter()
                    .map(|o| {
                        assert!(o.ratio - BRANIN_MIN <= NM_F_TOL, "{o:?}");
                        nearest_branin_minimiser(&o.x).0
                    })
                    .collect();
                which.sort_unstable();
                which.dedup();
                assert_eq!(which.len(), r.optima.len());
            }
        }
    }

    #[test]
    fn constrained_optimum_is_polished_by_the_sqp() {
        let obj = constrained_quadratic();
        let stop = AtomicBool::new(false);
        let r = solve(&obj, &settings(5, 64, 200), vec!["sum"], &Silent, &stop).expect("solve");
        check_bookkeeping(&r, 64);
        assert!(r.sqp_used);
        assert_eq!(r.constraint_names, vec!["sum"]);
        let b = &r.best;
        assert!(
            (b.x[0] - 1.5).abs() <= SQP_X_TOL && (b.x[1] - 0.5).abs() <= SQP_X_TOL,
            "best {:?}",
            b.x
        );
        assert!(
            b.constraints[0].abs() <= SQP_G_TOL,
            "g = {:?}",
            b.constraints
        );
        assert!(b.max_violation() <= SQP_G_TOL);
        assert!((b.value - 0.5).abs() <= 2.0 * SQP_X_TOL + 2.0 * SQP_X_TOL.powi(2));
        assert_eq!(r.optima[0].ratio, b.value);
    }

    #[test]
    fn deterministic_across_runs_and_thread_counts() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            pool.install(|| {
                let stop = AtomicBool::new(false);
                let q = solve(
                    &constrained_quadratic(),
                    &settings(9, 64, 200),
                    vec!["sum"],
                    &Silent,
                    &stop,
                )
                .expect("solve");
                let b =
                    solve(&branin(), &settings(9, 64, 200), vec![], &Silent, &stop).expect("solve");
                (q, b)
            })
        };
        let (q1, b1) = run(1);
        let (q2, b2) = run(1);
        assert!(q1.sqp_used);
        assert_eq!(q1, q2, "same run twice");
        assert_eq!(b1, b2, "same run twice");
        let (q4, b4) = run(4);
        assert_eq!(q1, q4, "1 vs 4 threads");
        assert_eq!(b1, b4, "1 vs 4 threads");
        // Another seed: another sample.
        let stop = AtomicBool::new(false);
        let other =
            solve(&branin(), &settings(10, 64, 200), vec![], &Silent, &stop).expect("solve");
        assert_ne!(other.samples, b1.samples);
    }

    #[test]
    fn stopped_before_the_sample_is_an_interruption_with_nothing_to_report() {
        let stop = AtomicBool::new(true);
        let e = solve(&branin(), &settings(1, 16, 50), vec![], &Silent, &stop);
        assert!(matches!(e, Err(OptimizeError::Interrupted)), "{e:?}");
    }
}

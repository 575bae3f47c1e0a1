//! Local refinement of each basin in the unit box: Brent's method between the seed's
//! neighbouring samples in one variable (they bracket the basin), Nelder–Mead from the seed in
//! several (grids make the objective piecewise constant, which Nelder–Mead tolerates), both on
//! argmin; then the distinct optima.

use serde::Serialize;

use super::evaluator::Evaluator;
use super::local::{brent_1d, nelder_mead, LocalResult};
use super::variable::{dist, unit_to_x, x_to_unit, Variable};
use super::{DesignObjective, Evaluated, OptimizeError, SearchSettings};

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalOptimum {
    pub x: Vec<f64>,
    pub ratio: f64,
    pub penalised: f64,
    pub max_violation: f64,
    /// Where the refinement started (the basin's best sample).
    pub start: Vec<f64>,
    /// Evaluations spent refining it (0: reported from the global sample, not refined).
    pub evaluations: usize,
}

impl LocalOptimum {
    fn unrefined<D>(e: &Evaluated<D>) -> LocalOptimum {
        LocalOptimum {
            x: e.x.clone(),
            ratio: e.value,
            penalised: e.penalised(),
            max_violation: e.max_violation(),
            start: e.x.clone(),
            evaluations: 0,
        }
    }
}

/// Refine the basins seeded by `seeds` (indices into `samples`, best first). Basins worse than
/// the reference value 1 (a launcher that does not help, constraints aside) are reported as
/// sampled, not refined, unless `settings.refine_all_basins`: the evaluations go to the basins a
/// designer can use; the best basin is always refined, and so is a one-variable basin whose
/// bracketing neighbour is infeasible but better than 1 (a limit cuts the gain off there: the
/// constrained optimum lies on the boundary between them). Returns the optima and whether a stop
/// request cut the refinement short.
pub fn refine<O: DesignObjective>(
    ev: &Evaluator<'_, O>,
    samples: &[Evaluated<O::Details>],
    seeds: &[usize],
    settings: &SearchSettings,
) -> Result<(Vec<LocalOptimum>, bool), OptimizeError> {
    let vars = ev.objective.variables();
    let n = vars.len();
    let mut optima = Vec::new();
    for (k, &s) in seeds.iter().enumerate() {
        if ev.stopped() {
            return Ok((optima, true));
        }
        let borders_a_gain = n == 1 && infeasible_gain_beside(vars, samples, s);
        if k > 0 && samples[s].value >= 1.0 && !settings.refine_all_basins && !borders_a_gain {
            optima.push(LocalOptimum::unrefined(&samples[s]));
            continue;
        }
        let start_u = x_to_unit(vars, &samples[s].x);
        let before = ev.count();
        let local = if n == 1 {
            refine_1d(ev, samples, start_u[0], settings.local_evaluations)
        } else {
            refine_nd(ev, &start_u, settings)
        };
        let r = match local {
            Ok(r) => r,
            Err(OptimizeError::Interrupted) => return Ok((optima, true)),
            Err(e) if ev.stopped() => {
                let _ = e;
                return Ok((optima, true));
            }
            Err(e) => return Err(e),
        };
        let e = ev.settle(&unit_to_x(vars, &r.x));
        let e = if e.penalised() <= samples[s].penalised() {
            e
        } else {
            samples[s].clone()
        };
        optima.push(LocalOptimum {
            x: e.x.clone(),
            ratio: e.value,
            penalised: e.penalised(),
            max_violation: e.max_violation(),
            start: samples[s].x.clone(),
            evaluations: ev.count() - before,
        });
    }
    Ok((optima, false))
}

/// Whether a neighbour of sample `s` along the one variable is infeasible with a value below 1.
fn infeasible_gain_beside<D>(vars: &[Variable], samples: &[Evaluated<D>], s: usize) -> bool {
    let u0 = x_to_unit(vars, &samples[s].x)[0];
    let mut left: Option<(f64, usize)> = None;
    let mut right = left;
    for (i, e) in samples.iter().enumerate() {
        let u = x_to_unit(vars, &e.x)[0];
        if u < u0 && left.is_none_or(|(l, _)| u > l) {
            left = Some((u, i));
        } else if u > u0 && right.is_none_or(|(r, _)| u < r) {
            right = Some((u, i));
        }
    }
    [left, right]
        .into_iter()
        .flatten()
        .any(|(_, i)| samples[i].value < 1.0 && samples[i].max_violation() > 1e-9)
}

/// Brent between the seed's neighbouring samples. Brent never evaluates the bracket's ends; a
/// basin against a bound of the design range has its minimum there, so the bound is evaluated
/// too and the better kept.
fn refine_1d<O: DesignObjective>(
    ev: &Evaluator<'_, O>,
    samples: &[Evaluated<O::Details>],
    u0: f64,
    budget: usize,
) -> Result<LocalResult, OptimizeError> {
    let vars = ev.objective.variables();
    let mut lo = 0.0_f64;
    let mut hi = 1.0_f64;
    for e in samples {
        let u = x_to_unit(vars, &e.x)[0];
        if u < u0 {
            lo = lo.max(u);
        } else if u > u0 {
            hi = hi.min(u);
        }
    }
    let g = |u: f64| ev.one(&unit_to_x(vars, &[u])).map(|e| e.penalised());
    let mut r = brent_1d(&g, lo, hi, 1e-3, budget.saturating_sub(1).max(2))?;
    for end in [(lo == 0.0).then_some(0.0), (hi == 1.0).then_some(1.0)]
        .into_iter()
        .flatten()
    {
        if (end - u0).abs() > 0.0 {
            let fe = ev.settle(&unit_to_x(vars, &[end])).penalised();
            r.evaluations += 1;
            if fe < r.f {
                r.f = fe;
                r.x = vec![end];
            }
        }
    }
    Ok(r)
}

/// Nelder–Mead from the seed. It can stop on a simplex whose vertices have equal values either
/// side of the minimum; a restart from its best point with a smaller simplex, on what is left of
/// the budget, repairs that.
fn refine_nd<O: DesignObjective>(
    ev: &Evaluator<'_, O>,
    start_u: &[f64],
    settings: &SearchSettings,
) -> Result<LocalResult, OptimizeError> {
    let vars = ev.objective.variables();
    let n = vars.len();
    let f = |u: &[f64]| ev.one(&unit_to_x(vars, u)).map(|e| e.penalised());
    let step: Vec<f64> = vec![0.5 / (settings.samples as f64).powf(1.0 / n as f64); n];
    let lower = vec![0.0; n];
    let upper = vec![1.0; n];
    let r = nelder_mead(
        &f,
        start_u,
        &lower,
        &upper,
        &step,
        settings.local_evaluations,
        1e-6,
    )?;
    let left = settings.local_evaluations.saturating_sub(r.evaluations);
    if left <= n + 1 {
        return Ok(r);
    }
    let small: Vec<f64> = step.iter().map(|h| 0.25 * h).collect();
    let r2 = nelder_mead(&f, &r.x, &lower, &upper, &small, left, 1e-6)?;
    Ok(if r2.f < r.f {
        LocalResult {
            evaluations: r.evaluations + r2.evaluations,
            ..r2
        }
    } else {
        r
    })
}

/// The distinct optima, best first (two refinements may land in the same minimum: 2% of the
/// unit box apart at least); the best sample when there are none.
pub fn distinct<D>(
    vars: &[Variable],
    mut optima: Vec<LocalOptimum>,
    best_sample: &Evaluated<D>,
) -> Vec<LocalOptimum> {
    optima.sort_by(|a, b| a.penalised.total_cmp(&b.penalised));
    let mut out: Vec<LocalOptimum> = Vec::new();
    for o in optima {
        let uo = x_to_unit(vars, &o.x);
        if out.iter().all(|d| dist(&x_to_unit(vars, &d.x), &uo) > 0.02) {
            out.push(o);
        }
    }
    if out.is_empty() {
        out.push(LocalOptimum::unrefined(best_sample));
    }
    out
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use super::*;
    use crate::optimize::basins::{best_first, identify};
    use crate::optimize::global::global_sample;
    use crate::optimize::testing::{
        branin, nearest_branin_minimiser, settings, three_minima, three_minima_f, var, Analytic,
        BRANIN_MIN, THREE_MINIMA,
    };
    use crate::optimize::Silent;

    /// Brent's accuracy in the unit box: it stops once the best point x is within 2·tol of both
    /// ends of its bracket, tol = √ε·|u| + x_tol with x_tol = 1e-3 and |u| ≤ 1, and the bracket
    /// (the seed's neighbouring samples) still holds the minimiser, f being unimodal in it; so
    /// |u − u*| ≤ 2·(1e-3 + 1.5e-8).
    const BRENT_UNIT_TOL: f64 = 2.0 * (1e-3 + 1.5e-8);

    #[test]
    fn brent_converges_to_each_of_three_minimisers() {
        let obj = three_minima();
        let width = 6.5;
        let stop = AtomicBool::new(false);
        for seed in 0..4 {
            let ev = Evaluator::new(&obj, &Silent, &stop);
            let st = settings(seed, 32, 40);
            let samples = global_sample(&ev, &st).expect("sample");
            let (seeds, _) = identify(&ev, &samples, 8).expect("identify");
            assert_eq!(seeds.len(), 3);
            let (optima, interrupted) = refine(&ev, &samples, &seeds, &st).expect("refine");
            assert!(!interrupted);
            assert_eq!(optima.len(), 3);
            // Seeds come best first, i.e. in the order of the depths of THREE_MINIMA.
            for (o, (x_star, f_star)) in optima.iter().zip(THREE_MINIMA) {
                // Stopped on its tolerance, not on the budget (Brent gets 39 evaluations).
                assert!(o.evaluations > 0 && o.evaluations < 39, "{o:?}");
                assert!(
                    (o.x[0] - x_star).abs() <= BRENT_UNIT_TOL * width,
                    "seed {seed}: {:?} for the minimiser {x_star} (started at {:?})",
                    o.x,
                    o.start
                );
                assert_eq!(o.ratio, three_minima_f(o.x[0]));
                assert!(o.ratio >= f_star, "below the minimum: {o:?}");
                assert_eq!(o.penalised, o.ratio);
                assert_eq!(o.max_violation, 0.0);
            }
        }
    }

    #[test]
    fn basins_worse_than_one_are_reported_unless_all_are_refined() {
        // three_minima + 4: the minima are −5.99, 1.98 and 3.45, so only the deepest basin is
        // below the reference value 1.
        let obj = Analytic {
            vars: vec![var("x", -3.0, 3.5)],
            m: 0,
            f: |x: &[f64]| (three_minima_f(x[0]) + 4.0, vec![]),
        };
        let stop = AtomicBool::new(false);
        let ev = Evaluator::new(&obj, &Silent, &stop);
        let st = settings(2, 32, 40);
        let samples = global_sample(&ev, &st).expect("sample");
        let (seeds, _) = identify(&ev, &samples, 8).expect("identify");
        assert_eq!(seeds.len(), 3);
        let (some, _) = refine(&ev, &samples, &seeds, &st).expect("refine");
        assert!(some[0].evaluations > 0);
        assert!((some[0].x[0] - THREE_MINIMA[0].0).abs() <= BRENT_UNIT_TOL * 6.5);
        for (o, &s) in some.iter().zip(&seeds).skip(1) {
            assert_eq!(o.evaluations, 0);
            assert_eq!(o.x, samples[s].x);
            assert_eq!(o.ratio, samples[s].value);
        }
        let all = SearchSettings {
            refine_all_basins: true,
            ..st
        };
        let (every, _) = refine(&ev, &samples, &seeds, &all).expect("refine");
        for (o, (x_star, _)) in every.iter().zip(THREE_MINIMA) {
            assert!((o.x[0] - x_star).abs() <= BRENT_UNIT_TOL * 6.5, "{o:?}");
        }
    }

    /// Nelder–Mead's tolerances on Branin. It stops when the standard deviation of the simplex's
    /// three values is below f_tol = 1e-6 (then restarts once from its best point with a
    /// quarter of the step): the best vertex is then within a few f_tol of the minimum, and
    /// 1e-5 leaves a factor 10 (Nelder–Mead has no convergence proof to derive a bound from).
    /// In the unit box Branin's Hessians at the three minimisers have smallest eigenvalues 194,
    /// 390 and 381 (15² times those in x, y), so f − f* ≤ 1e-5 puts a minimiser within
    /// √(2·1e-5/194) = 3.2e-4 to second order; 1e-3 of the box leaves room for the cubic terms.
    const NM_F_TOL: f64 = 1e-5;
    const NM_UNIT_TOL: f64 = 1e-3;

    #[test]
    fn nelder_mead_reaches_every_branin_minimum() {
        let obj = branin();
        let stop = AtomicBool::new(false);
        for seed in 0..4 {
            let ev = Evaluator::new(&obj, &Silent, &stop);
            // Every Branin value is above 1: refine every basin.
            let st = SearchSettings {
                refine_all_basins: true,
                ..settings(seed, 64, 200)
            };
            let samples = global_sample(&ev, &st).expect("sample");
            let (seeds, _) = identify(&ev, &samples, 8).expect("identify");
            let (optima, interrupted) = refine(&ev, &samples, &seeds, &st).expect("refine");
            assert!(!interrupted);
            assert_eq!(optima.len(), seeds.len());
            for o in &optima {
                assert!(o.evaluations > 0 && o.evaluations <= 200, "{o:?}");
                assert!(
                    o.ratio - BRANIN_MIN <= NM_F_TOL && o.ratio >= BRANIN_MIN,
                    "seed {seed}: f = {} at {:?}, f* = {BRANIN_MIN}",
                    o.ratio,
                    o.x
                );
                let (_, d) = nearest_branin_minimiser(&o.x);
                assert!(
                    d <= NM_UNIT_TOL,
                    "seed {seed}: {:?} is {d} from a minimiser",
                    o.x
                );
            }
            // The refined optima of distinct basins are distinct minimisers.
            let kept = distinct(&obj.vars, optima.clone(), &samples[seeds[0]]);
            let mut which: Vec<usize> = kept
                .iter()
                .map(|o| nearest_branin_minimiser(&o.x).0)
                .collect();
            assert!(which.len() >= 2);
            which.sort_unstable();
            which.dedup();
            assert_eq!(
                which.len(),
                kept.len(),
                "one optimum per minimiser: {kept:?}"
            );
        }
    }

    #[test]
    fn distinct_merges_a_minimum_found_twice() {
        // The second basin refined from its seed and from another sample near the same
        // minimiser, and the first basin once: three optima, two of them the same minimum.
        let obj = branin();
        let stop = AtomicBool::new(false);
        let ev = Evaluator::new(&obj, &Silent, &stop);
        let st = SearchSettings {
            refine_all_basins: true,
            ..settings(0, 64, 200)
        };
        let samples = global_sample(&ev, &st).expect("sample");
        let (seeds, _) = identify(&ev, &samples, 8).expect("identify");
        assert!(seeds.len() >= 2);
        let (target, _) = nearest_branin_minimiser(&samples[seeds[1]].x);
        let other = best_first(&samples)
            .into_iter()
            .find(|&i| {
                let (k, d) = nearest_branin_minimiser(&samples[i].x);
                i != seeds[1] && k == target && d < 0.15
            })
            .expect("a second sample near the same minimiser");
        let (optima, _) = refine(&ev, &samples, &[seeds[0], seeds[1], other], &st).expect("refine");
        assert_eq!(optima.len(), 3);
        assert_ne!(optima[1].start, optima[2].start);
        for o in &optima {
            assert!(o.ratio - BRANIN_MIN <= NM_F_TOL, "{o:?}");
        }
        // Both refinements of the second basin end within NM_UNIT_TOL of the same minimiser,
        // far inside the 2% that distinct merges; the first basin's is 0.42 or more away.
        let kept = distinct(&obj.vars, optima.clone(), &samples[seeds[0]]);
        assert_eq!(kept.len(), 2, "{kept:?}");
        assert!(kept[0].penalised <= kept[1].penalised);
        let mut which: Vec<usize> = kept
            .iter()
            .map(|o| nearest_branin_minimiser(&o.x).0)
            .collect();
        which.sort_unstable();
        let mut want = vec![nearest_branin_minimiser(&samples[seeds[0]].x).0, target];
        want.sort_unstable();
        assert_eq!(which, want);
        // Nothing refined: the best sample stands in.
        let none = distinct(&obj.vars, Vec::new(), &samples[seeds[0]]);
        assert_eq!(none.len(), 1);
        assert_eq!(none[0].x, samples[seeds[0]].x);
        assert_eq!(none[0].evaluations, 0);
    }
}

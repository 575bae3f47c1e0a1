//! Basin identification in the global sample: with one variable, the local minima of the sample
//! along the axis (no extra evaluations; one beside a better infeasible neighbour ranked by that
//! neighbour's value, since the constrained optimum lies between them); with several, the hill–valley test (Ursem 1999): walk
//! the better half of the samples best first, and let a sample start a new basin when the
//! objective at the midpoint to every basin found so far is higher than at both ends.

use super::evaluator::Evaluator;
use super::variable::{dist, unit_to_x, x_to_unit};
use super::{DesignObjective, Evaluated, OptimizeError};

/// Sample indices ordered best first (penalised objective, ties by index).
pub fn best_first<D>(samples: &[Evaluated<D>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..samples.len()).collect();
    order.sort_by(|&a, &b| {
        samples[a]
            .penalised()
            .total_cmp(&samples[b].penalised())
            .then(a.cmp(&b))
    });
    order
}

/// The seeds of at most `max_basins` distinct basins (indices into `samples`, best first), and
/// whether a stop request cut the search short.
pub fn identify<O: DesignObjective>(
    ev: &Evaluator<'_, O>,
    samples: &[Evaluated<O::Details>],
    max_basins: usize,
) -> Result<(Vec<usize>, bool), OptimizeError> {
    let vars = ev.objective.variables();
    let n = vars.len();
    let order = best_first(samples);
    let mut seeds: Vec<usize> = Vec::new();
    let mut interrupted = false;
    if n == 1 {
        let mut by_x: Vec<usize> = (0..samples.len()).collect();
        by_x.sort_by(|&a, &b| samples[a].x[0].total_cmp(&samples[b].x[0]));
        let f = |k: usize| samples[by_x[k]].penalised();
        // A minimum beside an infeasible neighbour that is better ranks by that neighbour's
        // value: a limit cuts the basin off there, and the constrained optimum lies between
        // them, on the limit (without constraints every key is the penalised value).
        let key = |k: usize| {
            let own = f(k);
            [k.checked_sub(1), (k + 1 < by_x.len()).then_some(k + 1)]
                .into_iter()
                .flatten()
                .map(|j| &samples[by_x[j]])
                .filter(|e| e.max_violation() > 1e-9)
                .map(|e| e.value)
                .fold(own, f64::min)
        };
        let mut minima: Vec<(f64, usize)> = (0..by_x.len())
            .filter(|&k| (k == 0 || f(k) < f(k - 1)) && (k + 1 == by_x.len() || f(k) <= f(k + 1)))
            .map(|k| (key(k), by_x[k]))
            .collect();
        minima.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        seeds = minima.into_iter().take(max_basins).map(|m| m.1).collect();
        return Ok((seeds, false));
    }
    for &i in order.iter().take(samples.len().div_ceil(2)) {
        if seeds.len() >= max_basins || ev.stopped() {
            break;
        }
        let ui = x_to_unit(vars, &samples[i].x);
        let mut separate = true;
        for &s in &seeds {
            let us = x_to_unit(vars, &samples[s].x);
            if dist(&ui, &us) < 1e-9 {
                separate = false;
                break;
            }
            let mid: Vec<f64> = ui.iter().zip(&us).map(|(a, b)| 0.5 * (a + b)).collect();
            let m = match ev.one(&unit_to_x(vars, &mid)) {
                Ok(m) => m,
                Err(OptimizeError::Interrupted) => {
                    interrupted = true;
                    break;
                }
                Err(e) => return Err(e),
            };
            if m.penalised() <= samples[i].penalised().max(samples[s].penalised()) {
                separate = false;
                break;
            }
        }
        if interrupted {
            break;
        }
        if separate {
            seeds.push(i);
        }
    }
    Ok((seeds, interrupted))
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use super::*;
    use crate::optimize::global::global_sample;
    use crate::optimize::testing::{
        branin, nearest_branin_minimiser, settings, three_minima, three_minima_df, var, Analytic,
        THREE_MINIMA, THREE_MINIMA_RIDGES,
    };
    use crate::optimize::Silent;

    /// The basin of [`three_minima`] (index into `THREE_MINIMA`) that contains x: the local
    /// maxima at −½ and 3/2 separate them.
    fn basin_of(x: f64) -> usize {
        if x < THREE_MINIMA_RIDGES[0] {
            0
        } else if x > THREE_MINIMA_RIDGES[1] {
            1
        } else {
            2
        }
    }

    #[test]
    fn three_minima_in_one_variable() {
        // The fixture: f' vanishes at the stated minimisers and ridges.
        for x in THREE_MINIMA.map(|m| m.0).iter().chain(&THREE_MINIMA_RIDGES) {
            assert_eq!(three_minima_df(*x), 0.0);
        }
        let obj = three_minima();
        let stop = AtomicBool::new(false);
        // 32 stratified points, one per h = 6.5/32 ≈ 0.2 of x: several in every basin (each is
        // 2 or more wide), so the sample has one local minimum per basin and no other.
        let h = 6.5 / 32.0;
        for seed in 0..8 {
            let ev = Evaluator::new(&obj, &Silent, &stop);
            let samples = global_sample(&ev, &settings(seed, 32, 0)).expect("sample");
            let (seeds, interrupted) = identify(&ev, &samples, 8).expect("identify");
            assert!(!interrupted);
            assert_eq!(ev.count(), 32, "in one variable no extra evaluations");
            let at: Vec<f64> = seeds.iter().map(|&s| samples[s].x[0]).collect();
            // Best first: the sample in the minimiser's own cell is within h of it, so the
            // basin's best sample is at most ½f''h² above f*: −9.99 + ½·59·0.042 ≈ −8.7 at −2,
            // −2.02 + ½·27·0.042 ≈ −1.45 at 5/2, while the seed at ½ is no lower than
            // f(½) = −0.55 — the order of the depths.
            assert_eq!(
                at.iter().map(|&x| basin_of(x)).collect::<Vec<_>>(),
                vec![0, 1, 2],
                "seed {seed}: seeds at {at:?}"
            );
            // The basin's best sample is that one or one in the next cell.
            for (x, m) in at.iter().zip(THREE_MINIMA) {
                assert!(
                    (x - m.0).abs() <= 2.0 * h,
                    "seed {seed}: seed {x} for {}",
                    m.0
                );
            }
            // At most `max_basins`, the deepest kept.
            let (two, _) = identify(&ev, &samples, 2).expect("identify");
            assert_eq!(two, seeds[..2].to_vec());
        }
    }

    #[test]
    fn branin_hill_valley_separates_the_minima() {
        // Branin's three minima are 0.42 to 1.06 of the unit box apart and f > 20 at the
        // midpoint of any two (f* ≈ 0.4), so the hill–valley test separates seeds near
        // different minima. Several sample seeds, so that the test does not rest on one lucky
        // sample (with 64 points all three basins are found for each of them).
        let obj = branin();
        let stop = AtomicBool::new(false);
        for seed in 0..8 {
            let ev = Evaluator::new(&obj, &Silent, &stop);
            let samples = global_sample(&ev, &settings(seed, 64, 0)).expect("sample");
            let (seeds, interrupted) = identify(&ev, &samples, 8).expect("identify");
            assert!(!interrupted);
            let rank = best_first(&samples);
            assert_eq!(seeds[0], rank[0], "the best sample seeds the first basin");
            for &s in &seeds {
                let r = rank.iter().position(|&i| i == s).unwrap_or(usize::MAX);
                assert!(r < 32, "seed {s} of rank {r} is not in the better half");
            }
            let mut hit: Vec<usize> = seeds
                .iter()
                .map(|&s| nearest_branin_minimiser(&samples[s].x).0)
                .collect();
            hit.sort_unstable();
            hit.dedup();
            assert!(
                hit.len() >= 2,
                "seed {seed}: basins {:?}",
                seeds.iter().map(|&s| &samples[s].x).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn convex_function_has_one_basin() {
        // On a convex function the midpoint is never above both ends: one basin, whatever the
        // sample.
        let obj = Analytic {
            vars: vec![var("a", -1.0, 2.0), var("b", -3.0, 1.0), var("c", 0.0, 1.0)],
            m: 0,
            f: |x: &[f64]| {
                (
                    (x[0] - 0.5).powi(2) + 3.0 * (x[1] + 1.0).powi(2) + (x[0] - x[2]).powi(2),
                    vec![],
                )
            },
        };
        let stop = AtomicBool::new(false);
        let ev = Evaluator::new(&obj, &Silent, &stop);
        let samples = global_sample(&ev, &settings(5, 64, 0)).expect("sample");
        let (seeds, _) = identify(&ev, &samples, 8).expect("identify");
        assert_eq!(seeds, vec![best_first(&samples)[0]]);
    }
}

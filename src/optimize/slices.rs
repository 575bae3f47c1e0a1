//! The objective along each variable through a design, over the variable's whole range: a
//! uniform grid of `across` points from min to max, and 9 points within ±5 % of the range about
//! the design, evaluated in parallel (outside the search's log: a report, not a search step).
//! From a slice: the **band** about the design where the objective stays under a limit — the
//! designs keeping most of the optimum's gain over rigid (the manufacturing tolerance band), or
//! below the rigid reference (the favourable band) — bracketed by the slice's points and its
//! ends then located by bisection ([`refine_band`]). A design that violates a constraint is
//! outside every band: a band is what the designer may build.

/// A constraint value above this (relative to its limit) makes a design infeasible.
const FEASIBLE: f64 = 1e-9;

use rayon::prelude::*;
use serde::Serialize;

use super::{DesignObjective, Evaluated};

/// The objective along one variable through the design, in increasing order of the variable.
#[derive(Clone, Debug, Serialize)]
pub struct Slice {
    pub key: String,
    pub points: Vec<(f64, f64)>,
    /// The points' designs that violate a constraint (their x values), outside every band.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub infeasible: Vec<f64>,
}

/// An interval of one variable about the design where the objective stays below a limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    pub low: f64,
    pub high: f64,
    /// The band reaches the variable's bound (it may extend beyond the range searched).
    pub at_min: bool,
    pub at_max: bool,
    /// The band's low / high end is where a design constraint starts to be violated (the
    /// objective is still under the limit beyond it).
    #[serde(skip_serializing_if = "std::ops::Not::not", default)]
    pub low_at_constraint: bool,
    #[serde(skip_serializing_if = "std::ops::Not::not", default)]
    pub high_at_constraint: bool,
}

impl Slice {
    /// The contiguous interval about `x` where the objective is ≤ `limit`, its ends placed by
    /// linear interpolation between the slice points on either side of each crossing; `None`
    /// when the objective at the design's nearest slice point is above the limit.
    pub fn band(&self, x: f64, limit: f64) -> Option<Band> {
        let p = &self.points;
        let (lo, hi) = self.band_indices(x, limit)?;
        let cross = |a: (f64, f64), b: (f64, f64)| {
            // a inside (≤ limit), b outside: above the limit, or infeasible (the limit's
            // crossing then unknown: the last point inside).
            if b.1 == a.1 || self.is_infeasible(b.0) {
                a.0
            } else {
                a.0 + (limit - a.1) / (b.1 - a.1) * (b.0 - a.0)
            }
        };
        Some(Band {
            low: if lo == 0 {
                p[0].0
            } else {
                cross(p[lo], p[lo - 1])
            },
            high: if hi + 1 == p.len() {
                p[hi].0
            } else {
                cross(p[hi], p[hi + 1])
            },
            at_min: lo == 0,
            at_max: hi + 1 == p.len(),
            low_at_constraint: lo > 0 && self.is_infeasible(p[lo - 1].0),
            high_at_constraint: hi + 1 < p.len() && self.is_infeasible(p[hi + 1].0),
        })
    }

    /// The first and last slice points of the contiguous run about `x` where the objective is
    /// ≤ `limit` (`None` when the point nearest `x` is above it).
    fn band_indices(&self, x: f64, limit: f64) -> Option<(usize, usize)> {
        let p = &self.points;
        let i0 = (0..p.len()).min_by(|&a, &b| (p[a].0 - x).abs().total_cmp(&(p[b].0 - x).abs()))?;
        let inside = |k: usize| p[k].1 <= limit && !self.is_infeasible(p[k].0);
        if !inside(i0) {
            return None;
        }
        let mut lo = i0;
        while lo > 0 && inside(lo - 1) {
            lo -= 1;
        }
        let mut hi = i0;
        while hi + 1 < p.len() && inside(hi + 1) {
            hi += 1;
        }
        Some((lo, hi))
    }

    /// Whether the slice's design at `x` violates a constraint.
    pub fn is_infeasible(&self, x: f64) -> bool {
        self.infeasible.contains(&x)
    }
}

/// A band whose ends were located by bisection ([`refine_band`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RefinedBand {
    pub band: Band,
    /// The objective's slope d(objective)/dx across each located end (low, high), from the
    /// last bracket; `None` at a bound of the range, or where the outside point failed.
    pub slopes: [Option<f64>; 2],
    /// The designs evaluated by the bisection (x, objective, infeasible), to add to the slice.
    pub points: Vec<(f64, f64, bool)>,
}

/// The band of `slice` about the design `x` (variable `i`) where the objective is ≤ `limit`,
/// each end that is not on a bound located by bisection between the slice points that bracket
/// it until the bracket is no wider than `tol` (or adjacent grid values), then placed by linear
/// interpolation inside that last bracket. A design that cannot be evaluated, or violates a
/// constraint, counts as outside the band. The two ends are bisected in parallel. Returns the
/// designs flown with their feasibility.
pub fn refine_band<O: DesignObjective>(
    objective: &O,
    x: &[f64],
    i: usize,
    slice: &Slice,
    limit: f64,
    tol: f64,
) -> Option<RefinedBand> {
    let (lo, hi) = slice.band_indices(x[i], limit)?;
    let p = &slice.points;
    let end = |inside: usize, outside: Option<usize>| -> End {
        match outside {
            None => (p[inside].0, None, Vec::new(), false),
            Some(o) => bisect_end(
                objective,
                x,
                i,
                p[inside],
                p[o],
                slice.is_infeasible(p[o].0),
                limit,
                tol,
            ),
        }
    };
    let ((low, s_low, mut pts, low_c), (high, s_high, pts_high, high_c)) = rayon::join(
        || end(lo, lo.checked_sub(1)),
        || end(hi, (hi + 1 < p.len()).then_some(hi + 1)),
    );
    pts.extend(pts_high);
    Some(RefinedBand {
        band: Band {
            low,
            high,
            at_min: lo == 0,
            at_max: hi + 1 == p.len(),
            low_at_constraint: low_c,
            high_at_constraint: high_c,
        },
        slopes: [s_low, s_high],
        points: pts,
    })
}

/// A located band end: where, the objective's slope across it, the designs flown (x,
/// objective, infeasible) and whether a violated constraint (not the limit) bounds it.
type End = (f64, Option<f64>, Vec<(f64, f64, bool)>, bool);

/// One band end between `inside` (objective ≤ `limit`) and `outside`: the bracket shrunk until
/// it is no wider than `tol`, then the crossing interpolated in it; with the slope there and the
/// points flown. Each new design is the ITP method's (Oliveira & Takahashi 2020, *An
/// enhancement of the bisection method average performance preserving minmax optimality*, ACM
/// TOMS 47: interpolate, truncate, project; κ₁ = 0.2, κ₂ = 2, n₀ = 1): never more evaluations
/// than bisection plus one, far fewer on a smooth curve. Every evaluation keeps the bracket
/// (inside ≤ limit < outside); a design that cannot be evaluated is outside.
#[allow(clippy::too_many_arguments)]
fn bisect_end<O: DesignObjective>(
    objective: &O,
    x: &[f64],
    i: usize,
    inside: (f64, f64),
    outside: (f64, f64),
    outside_infeasible: bool,
    limit: f64,
    tol: f64,
) -> End {
    let v = &objective.variables()[i];
    let (x0, span) = (inside.0, outside.0 - inside.0);
    // In u = (x − x0)/span the bracket is [ua, ub] ⊂ [0, 1] with g = objective − limit
    // ≤ 0 at ua and > 0 at ub.
    let (mut ua, mut ga, mut ub, mut gb) = (0.0f64, inside.1 - limit, 1.0f64, outside.1 - limit);
    let mut b_infeasible = outside_infeasible;
    if outside_infeasible {
        gb = f64::INFINITY;
    }
    let eps = 0.5 * tol / span.abs();
    let n_max = ((1.0 / (2.0 * eps)).log2().ceil().max(0.0) as i32) + 1;
    let mut flown = Vec::new();
    let mut j = 0;
    while ub - ua > 2.0 * eps {
        let w = ub - ua;
        let half = 0.5 * (ua + ub);
        let r = (eps * 2f64.powi(n_max - j) - 0.5 * w).max(0.0);
        let delta = 0.2 * w * w;
        let u_itp = if gb.is_finite() && gb > ga {
            let falsi = (gb * ua - ga * ub) / (gb - ga);
            let sigma = (half - falsi).signum();
            let xt = if delta <= (half - falsi).abs() {
                falsi + sigma * delta
            } else {
                half
            };
            if (xt - half).abs() <= r {
                xt
            } else {
                half - sigma * r
            }
        } else {
            half
        };
        j += 1;
        let m = v.snap(x0 + span * u_itp);
        let um = (m - x0) / span;
        if !(ua < um && um < ub) {
            break;
        }
        let mut pt = x.to_vec();
        pt[i] = m;
        match objective
            .evaluate(&pt)
            .ok()
            .map(|e| (e.value, e.max_violation() > FEASIBLE))
            .filter(|(f, _)| f.is_finite())
        {
            Some((f, infeasible)) => {
                flown.push((m, f, infeasible));
                if infeasible {
                    // Outside, at an unknown distance from the limit: plain bisection.
                    (ub, gb, b_infeasible) = (um, f64::INFINITY, true);
                } else if f <= limit {
                    (ua, ga) = (um, f - limit);
                } else {
                    (ub, gb, b_infeasible) = (um, f - limit, false);
                }
            }
            None => (ub, gb, b_infeasible) = (um, f64::INFINITY, false),
        }
    }
    let (xa, xb) = (x0 + span * ua, x0 + span * ub);
    if !gb.is_finite() || gb == ga {
        return (xa, None, flown, b_infeasible);
    }
    let at = xa + (-ga) / (gb - ga) * (xb - xa);
    (at, Some((gb - ga) / (xb - xa)), flown, false)
}

/// Slices through `x` of every variable: `across` points over the whole range and, with
/// `near`, 9 about `x` (±5 % of the range: the curve's shape at the optimum; the bands' ends
/// are bisected apart, [`refine_band`]). The designs of `known` that lie on a slice (every
/// other variable at `x`'s value: all of them for one variable) join it, and a grid point
/// within half the grid's spacing of one is not flown again (the range's bounds always
/// are).
pub fn slices<O: DesignObjective>(
    objective: &O,
    x: &[f64],
    across: usize,
    near: bool,
    known: &[Evaluated<O::Details>],
) -> Vec<Slice> {
    objective
        .variables()
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let range = v.max - v.min;
            let n = across.max(2) - 1;
            let on_line: Vec<(f64, f64, bool)> = known
                .iter()
                .filter(|e| e.value.is_finite() && e.x.len() == x.len())
                .filter(|e| (0..x.len()).all(|j| j == i || e.x[j] == x[j]))
                .map(|e| (e.x[i], e.value, e.max_violation() > FEASIBLE))
                .collect();
            let spacing = range / n as f64;
            // The bounds always: a band reaches one only if the slice does.
            let mut xs: Vec<f64> = (0..=n)
                .filter(|&k| {
                    let g = v.min + range * k as f64 / n as f64;
                    k == 0 || k == n || on_line.iter().all(|p| (p.0 - g).abs() > 0.5 * spacing)
                })
                .map(|k| v.min + range * k as f64 / n as f64)
                .chain(
                    (0..if near { 9 } else { 0 })
                        .map(|k| x[i] + range * (-0.05 + 0.0125 * k as f64)),
                )
                .chain(std::iter::once(x[i]))
                .map(|xi| v.snap(xi.clamp(v.min, v.max)))
                .collect();
            xs.sort_by(f64::total_cmp);
            xs.dedup();
            xs.retain(|g| on_line.iter().all(|p| p.0 != *g));
            let mut points: Vec<(f64, f64, bool)> = xs
                .par_iter()
                .filter_map(|&xi| {
                    let mut p = x.to_vec();
                    p[i] = xi;
                    objective
                        .evaluate(&p)
                        .ok()
                        .map(|e| (e.x[i], e.value, e.max_violation() > FEASIBLE))
                })
                .collect();
            points.extend(on_line);
            let mut s = Slice {
                key: v.key.clone(),
                points: Vec::new(),
                infeasible: Vec::new(),
            };
            s.add(points);
            s
        })
        .collect()
}

impl Slice {
    /// Add designs (x, objective, infeasible) to the slice, kept in order of x, one per x.
    pub fn add(&mut self, more: impl IntoIterator<Item = (f64, f64, bool)>) {
        for (x, f, bad) in more {
            self.points.push((x, f));
            if bad {
                self.infeasible.push(x);
            }
        }
        self.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.points.dedup_by(|a, b| a.0 == b.0);
        self.infeasible.sort_by(f64::total_cmp);
        self.infeasible.dedup();
    }
}

#[cfg(test)]
mod tests_infeasible {
    use super::*;
    use crate::optimize::testing::{var, Analytic};

    /// f = (x − 5)² with the limit x ≥ 4.3 (g = (4.3 − x)/4.3): the band f ≤ 4 of [3, 7] is
    /// cut at the limit, located by bisection to the tolerance, and no infeasible design is
    /// inside it.
    #[test]
    fn a_band_stops_where_a_constraint_is_violated() {
        let obj = Analytic {
            vars: vec![var("x", 0.0, 10.0)],
            m: 1,
            f: |p: &[f64]| ((p[0] - 5.0) * (p[0] - 5.0), vec![(4.3 - p[0]) / 4.3]),
        };
        let s = &slices(&obj, &[5.0], 11, false, &[])[0];
        assert!(s.is_infeasible(4.0) && !s.is_infeasible(5.0), "{s:?}");
        let b = s.band(5.0, 4.0).unwrap();
        assert_eq!(
            (b.low, b.high),
            (5.0, 7.0),
            "unrefined: the last feasible point"
        );
        let r = refine_band(&obj, &[5.0], 0, s, 4.0, 0.05).unwrap();
        assert!(r.band.low >= 4.3 && r.band.low < 4.35, "{:?}", r.band);
        assert!((r.band.high - 7.0).abs() < 0.05, "{:?}", r.band);
        assert!(r.slopes[0].is_none());
        assert!(r.band.low_at_constraint && !r.band.high_at_constraint);
        assert!(b.low_at_constraint && !b.high_at_constraint);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::testing::{var, Analytic};

    #[test]
    fn the_whole_range_and_the_neighbourhood_with_exact_values() {
        // Range 10, 11 points across (every unit) and ±0.5 in steps of 0.125 about 5;
        // f = x² + 3y.
        let obj = Analytic {
            vars: vec![var("x", 0.0, 10.0), var("y", -2.0, 2.0)],
            m: 0,
            f: |p: &[f64]| (p[0] * p[0] + 3.0 * p[1], vec![]),
        };
        let s = slices(&obj, &[5.0, 0.0], 11, true, &[]);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].key, "x");
        let xs: Vec<f64> = s[0].points.iter().map(|p| p.0).collect();
        let mut want: Vec<f64> = (0..=10).map(f64::from).collect();
        want.extend((0..9).map(|k| 4.5 + 0.125 * k as f64));
        want.sort_by(f64::total_cmp);
        want.dedup();
        assert_eq!(xs, want);
        assert!(s[0].points.iter().all(|&(x, f)| f == x * x));
        assert!(s[1].points.iter().all(|&(y, f)| f == 25.0 + 3.0 * y));
    }

    #[test]
    fn bands_interpolate_their_crossings_and_flag_the_bounds() {
        // f = (x − 5)²: f ≤ 4 on [3, 7]; the slice's points are exact at the integers.
        let obj = Analytic {
            vars: vec![var("x", 0.0, 10.0)],
            m: 0,
            f: |p: &[f64]| ((p[0] - 5.0) * (p[0] - 5.0), vec![]),
        };
        let s = &slices(&obj, &[5.0], 11, true, &[])[0];
        let b = s.band(5.0, 4.0).unwrap();
        assert_eq!(
            (b.low, b.high, b.at_min, b.at_max),
            (3.0, 7.0, false, false)
        );
        // Between points: f ≤ 2.5 crosses between 3 (f = 4) and 4 (f = 1) at 3.5 by
        // interpolation (the true crossing is 5 − √2.5 = 3.42).
        let b = s.band(5.0, 2.5).unwrap();
        assert!(
            (b.low - 3.5).abs() < 1e-12 && (b.high - 6.5).abs() < 1e-12,
            "{b:?}"
        );
        // Everything below the limit: the band is the whole range, at both bounds.
        let b = s.band(5.0, 100.0).unwrap();
        assert_eq!((b.low, b.high, b.at_min, b.at_max), (0.0, 10.0, true, true));
        // The design itself above the limit: no band.
        assert!(s.band(0.0, 4.0).is_none());
    }
}

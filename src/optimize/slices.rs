//! The objective along each variable through a design, over the variable's whole range: a
//! uniform grid of `across` points from min to max, and 9 points within ±5 % of the range about
//! the design (to resolve the bands near it), evaluated in parallel (outside the search's log: a
//! report, not a search step). From a slice: the **band** about the design where the objective
//! stays under a limit — within 10 % of the optimum (the manufacturing tolerance band), or below
//! the rigid reference (the favourable band).

use rayon::prelude::*;
use serde::Serialize;

use super::DesignObjective;

/// The objective along one variable through the design, in increasing order of the variable.
#[derive(Clone, Debug, Serialize)]
pub struct Slice {
    pub key: String,
    pub points: Vec<(f64, f64)>,
}

/// An interval of one variable about the design where the objective stays below a limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    pub low: f64,
    pub high: f64,
    /// The band reaches the variable's bound (it may extend beyond the range searched).
    pub at_min: bool,
    pub at_max: bool,
}

impl Slice {
    /// The contiguous interval about `x` where the objective is ≤ `limit`, its ends placed by
    /// linear interpolation between the slice points on either side of each crossing; `None`
    /// when the objective at the design's nearest slice point is above the limit.
    pub fn band(&self, x: f64, limit: f64) -> Option<Band> {
        let p = &self.points;
        if p.is_empty() {
            return None;
        }
        let i0 = (0..p.len()).min_by(|&a, &b| (p[a].0 - x).abs().total_cmp(&(p[b].0 - x).abs()))?;
        if p[i0].1 > limit {
            return None;
        }
        let cross = |a: (f64, f64), b: (f64, f64)| {
            // a inside (≤ limit), b outside.
            if b.1 == a.1 {
                a.0
            } else {
                a.0 + (limit - a.1) / (b.1 - a.1) * (b.0 - a.0)
            }
        };
        let mut lo = i0;
        while lo > 0 && p[lo - 1].1 <= limit {
            lo -= 1;
        }
        let mut hi = i0;
        while hi + 1 < p.len() && p[hi + 1].1 <= limit {
            hi += 1;
        }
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
        })
    }
}

/// Slices through `x` of every variable: `across` points over the whole range and 9 about `x`.
pub fn slices<O: DesignObjective>(objective: &O, x: &[f64], across: usize) -> Vec<Slice> {
    objective
        .variables()
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let range = v.max - v.min;
            let n = across.max(2) - 1;
            let mut xs: Vec<f64> = (0..=n)
                .map(|k| v.min + range * k as f64 / n as f64)
                .chain((0..9).map(|k| x[i] + range * (-0.05 + 0.0125 * k as f64)))
                .map(|xi| v.snap(xi.clamp(v.min, v.max)))
                .collect();
            xs.sort_by(f64::total_cmp);
            xs.dedup();
            let points = xs
                .par_iter()
                .filter_map(|&xi| {
                    let mut p = x.to_vec();
                    p[i] = xi;
                    objective.evaluate(&p).ok().map(|e| (e.x[i], e.value))
                })
                .collect();
            Slice {
                key: v.key.clone(),
                points,
            }
        })
        .collect()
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
        let s = slices(&obj, &[5.0, 0.0], 11);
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
        let s = &slices(&obj, &[5.0], 11)[0];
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

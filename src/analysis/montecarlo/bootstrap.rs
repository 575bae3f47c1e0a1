//! Seeded bootstrap confidence intervals (Efron & Tibshirani 1993, *An Introduction to the
//! Bootstrap*, ch. 13: the percentile interval).
//!
//! Replicate b resamples the n samples with replacement, its indices drawn from
//! `random::stream(seed ^ BOOTSTRAP_SALT, b)`: the interval is a pure function of the data and
//! the seed, whatever the thread count. For a ratio compliant / rigid the replicate uses the
//! *same* indices for both launchers (the pairs of common random numbers), so the rocket-to-
//! rocket variation common to both cancels in the ratio; [`Bootstrap::ratio_unpaired`] resamples each side
//! on its own, for comparison.

use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::stats::{quantile, Statistic};
use crate::numerics::random;

/// Separates the bootstrap streams from the samples' streams.
pub(super) const BOOTSTRAP_SALT: u64 = 0xB007_57A9_0000_0001;
/// The second side of an unpaired ratio.
pub(super) const UNPAIRED_SALT: u64 = 0xB007_57A9_0000_0002;

/// A point estimate with its percentile interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    pub value: f64,
    pub low: f64,
    pub high: f64,
    /// Confidence level of [low, high].
    pub level: f64,
}

impl Interval {
    /// Half the width over the value (∞ for a zero value with a nonzero width).
    pub fn relative_half_width(&self) -> f64 {
        let hw = 0.5 * (self.high - self.low);
        if hw == 0.0 {
            0.0
        } else if self.value == 0.0 {
            f64::INFINITY
        } else {
            hw / self.value.abs()
        }
    }
}

/// Bootstrap settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    pub replicates: usize,
    pub level: f64,
    pub seed: u64,
    /// Points per sample: the rounds of one sample (a salvo's ripple) share its launch-level
    /// draws (aim errors, wind, launcher tolerances), so a replicate resamples whole samples —
    /// the cluster bootstrap (Davison & Hinkley 1997, §3.8; docs/design.md [24]) — and the points of a pattern are
    /// `cluster` consecutive rounds per sample. 1 for one round per sample.
    #[serde(default = "one")]
    pub cluster: usize,
}

fn one() -> usize {
    1
}

impl Default for Bootstrap {
    fn default() -> Self {
        Bootstrap {
            replicates: 1000,
            level: 0.95,
            seed: 1,
            cluster: 1,
        }
    }
}

/// The indices of one replicate of `n` points in samples of `cluster` consecutive points: the
/// samples drawn with replacement, each contributing all its points (with `cluster` = 1, n
/// points drawn with replacement).
pub(super) fn resample(n: usize, cluster: usize, rng: &mut random::Stream, out: &mut Vec<usize>) {
    out.clear();
    let c = cluster.max(1);
    if c == 1 || !n.is_multiple_of(c) {
        out.extend((0..n).map(|_| rng.random_range(0..n)));
        return;
    }
    let samples = n / c;
    for _ in 0..samples {
        let s = rng.random_range(0..samples);
        out.extend(s * c..(s + 1) * c);
    }
}

pub(super) fn gather(points: &[[f64; 2]], idx: &[usize], out: &mut Vec<[f64; 2]>) {
    out.clear();
    out.extend(idx.iter().map(|&i| points[i]));
}

impl Bootstrap {
    /// A degenerate interval (too few samples to resample).
    pub(super) fn point(&self, value: f64) -> Interval {
        Interval {
            value,
            low: value,
            high: value,
            level: self.level,
        }
    }

    pub(super) fn interval(&self, value: f64, mut reps: Vec<f64>) -> Interval {
        reps.retain(|x| x.is_finite());
        let a = 0.5 * (1.0 - self.level);
        let low = quantile(&mut reps, a);
        let high = quantile(&mut reps, 1.0 - a);
        Interval {
            value,
            low,
            high,
            level: self.level,
        }
    }

    /// The percentile interval of `reps` moved so that their median falls on `value`: for a
    /// smoothed bootstrap, whose replicates scatter about the smoothed statistic rather than
    /// about the estimate (the spread is the estimate's, the centre is not).
    pub(super) fn interval_centred(&self, value: f64, mut reps: Vec<f64>) -> Interval {
        reps.retain(|x| x.is_finite());
        let a = 0.5 * (1.0 - self.level);
        let mid = quantile(&mut reps, 0.5);
        let low = quantile(&mut reps, a);
        let high = quantile(&mut reps, 1.0 - a);
        Interval {
            value,
            low: value + (low - mid),
            high: value + (high - mid),
            level: self.level,
        }
    }

    /// The plain (unsmoothed) percentile interval of `stat` of one pattern. A run's intervals
    /// come from [`super::estimate::Paired`], which smooths the CEP-type statistics.
    pub fn single(&self, stat: Statistic, points: &[[f64; 2]], nominal: [f64; 2]) -> Interval {
        let n = points.len();
        let value = stat.of(points, nominal);
        if n < 2 {
            return self.point(value);
        }
        let reps: Vec<f64> = (0..self.replicates)
            .into_par_iter()
            .map(|b| {
                let mut rng = random::stream(self.seed ^ BOOTSTRAP_SALT, b as u64);
                let mut idx = Vec::with_capacity(n);
                let mut pts = Vec::with_capacity(n);
                resample(n, self.cluster, &mut rng, &mut idx);
                gather(points, &idx, &mut pts);
                stat.of(&pts, nominal)
            })
            .collect();
        self.interval(value, reps)
    }

    /// The plain (unsmoothed) percentile interval of stat(a)/stat(b) for paired samples (a[i]
    /// and b[i] share draws; a run's come from [`super::estimate::Paired`]); `None`
    /// when stat(b) is zero (no ratio exists).
    pub fn ratio_paired(
        &self,
        stat: Statistic,
        a: &[[f64; 2]],
        a_nominal: [f64; 2],
        b: &[[f64; 2]],
        b_nominal: [f64; 2],
    ) -> Option<Interval> {
        let n = a.len().min(b.len());
        let den = stat.of(b, b_nominal);
        if den == 0.0 || n == 0 {
            return None;
        }
        let value = stat.of(a, a_nominal) / den;
        if n < 2 {
            return Some(self.point(value));
        }
        let reps: Vec<f64> = (0..self.replicates)
            .into_par_iter()
            .map(|k| {
                let mut rng = random::stream(self.seed ^ BOOTSTRAP_SALT, k as u64);
                let mut idx = Vec::with_capacity(n);
                let mut pa = Vec::with_capacity(n);
                let mut pb = Vec::with_capacity(n);
                resample(n, self.cluster, &mut rng, &mut idx);
                gather(a, &idx, &mut pa);
                gather(b, &idx, &mut pb);
                stat.of(&pa, a_nominal) / stat.of(&pb, b_nominal)
            })
            .collect();
        Some(self.interval(value, reps))
    }

    /// The same ratio with each side resampled on its own (as if the two launchers had flown
    /// different rockets).
    pub fn ratio_unpaired(
        &self,
        stat: Statistic,
        a: &[[f64; 2]],
        a_nominal: [f64; 2],
        b: &[[f64; 2]],
        b_nominal: [f64; 2],
    ) -> Option<Interval> {
        let (na, nb) = (a.len(), b.len());
        let den = stat.of(b, b_nominal);
        if den == 0.0 || na == 0 || nb == 0 {
            return None;
        }
        let value = stat.of(a, a_nominal) / den;
        if na < 2 || nb < 2 {
            return Some(self.point(value));
        }
        let reps: Vec<f64> = (0..self.replicates)
            .into_par_iter()
            .map(|k| {
                let mut ra = random::stream(self.seed ^ BOOTSTRAP_SALT, k as u64);
                let mut rb = random::stream(self.seed ^ UNPAIRED_SALT, k as u64);
                let mut idx = Vec::with_capacity(na.max(nb));
                let mut pa = Vec::with_capacity(na);
                let mut pb = Vec::with_capacity(nb);
                resample(na, self.cluster, &mut ra, &mut idx);
                gather(a, &idx, &mut pa);
                resample(nb, self.cluster, &mut rb, &mut idx);
                gather(b, &idx, &mut pb);
                stat.of(&pa, a_nominal) / stat.of(&pb, b_nominal)
            })
            .collect();
        Some(self.interval(value, reps))
    }
}

/// One replicate of a pair: the statistics of each side and the unpaired rigid CEP.
type Replicate = ([f64; 5], [f64; 5], f64);

/// Intervals of every statistic of a compliant/rigid pair of patterns from one set of
/// replicates (each replicate resamples the pairs once).
#[derive(Clone, Debug, PartialEq)]
pub struct PairIntervals {
    /// In [`Statistic::ALL`] order.
    pub a: [Interval; 5],
    pub b: [Interval; 5],
    /// stat(a)/stat(b), paired; `None` where stat(b) is zero.
    pub ratio: [Option<Interval>; 5],
    /// The CEP ratio with each side resampled on its own.
    pub cep_ratio_unpaired: Option<Interval>,
}

impl Bootstrap {
    /// Every plain (unsmoothed) percentile interval of a paired compliant (`a`) / rigid (`b`)
    /// pattern — a run's come from [`super::estimate::Paired`], which uses the same replicate
    /// streams and smooths the CEP-type statistics: replicate k draws its
    /// indices from `stream(seed ^ BOOTSTRAP_SALT, k)` — the same streams as
    /// [`Bootstrap::single`] and [`Bootstrap::ratio_paired`], so the intervals are the same —
    /// and an independent set for the rigid side of the unpaired ratio.
    pub fn pair(
        &self,
        a: &[[f64; 2]],
        a_nominal: [f64; 2],
        b: &[[f64; 2]],
        b_nominal: [f64; 2],
    ) -> PairIntervals {
        let n = a.len().min(b.len());
        let va = Statistic::all(a, a_nominal);
        let vb = Statistic::all(b, b_nominal);
        let ratio_of = |x: &[f64; 5], y: &[f64; 5], i: usize| (y[i] != 0.0).then(|| x[i] / y[i]);
        if n < 2 {
            return PairIntervals {
                a: va.map(|v| self.point(v)),
                b: vb.map(|v| self.point(v)),
                ratio: [0, 1, 2, 3, 4].map(|i| ratio_of(&va, &vb, i).map(|r| self.point(r))),
                cep_ratio_unpaired: ratio_of(&va, &vb, 0).map(|r| self.point(r)),
            };
        }
        // Per replicate: the 5 statistics of each side, and the unpaired rigid CEP.
        let reps: Vec<Replicate> = (0..self.replicates)
            .into_par_iter()
            .map(|k| {
                let mut rng = random::stream(self.seed ^ BOOTSTRAP_SALT, k as u64);
                let mut idx = Vec::with_capacity(n);
                let mut pa = Vec::with_capacity(n);
                let mut pb = Vec::with_capacity(n);
                resample(n, self.cluster, &mut rng, &mut idx);
                gather(a, &idx, &mut pa);
                gather(b, &idx, &mut pb);
                let sa = Statistic::all(&pa, a_nominal);
                let sb = Statistic::all(&pb, b_nominal);
                let mut rb = random::stream(self.seed ^ UNPAIRED_SALT, k as u64);
                resample(n, self.cluster, &mut rb, &mut idx);
                gather(b, &idx, &mut pb);
                (sa, sb, Statistic::Cep.of(&pb, b_nominal))
            })
            .collect();
        let col = |f: &dyn Fn(&Replicate) -> f64| -> Vec<f64> { reps.iter().map(f).collect() };
        let a_iv = [0, 1, 2, 3, 4].map(|i| self.interval(va[i], col(&|r| r.0[i])));
        let b_iv = [0, 1, 2, 3, 4].map(|i| self.interval(vb[i], col(&|r| r.1[i])));
        let ratio = [0, 1, 2, 3, 4]
            .map(|i| ratio_of(&va, &vb, i).map(|v| self.interval(v, col(&|r| r.0[i] / r.1[i]))));
        let cep_ratio_unpaired =
            ratio_of(&va, &vb, 0).map(|v| self.interval(v, col(&|r| r.0[0] / r.2)));
        PairIntervals {
            a: a_iv,
            b: b_iv,
            ratio,
            cep_ratio_unpaired,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cluster_replicate_takes_whole_samples() {
        let mut rng = random::stream(3, 0);
        let mut idx = Vec::new();
        resample(12, 3, &mut rng, &mut idx);
        assert_eq!(idx.len(), 12);
        for block in idx.chunks(3) {
            assert_eq!(block[0] % 3, 0, "{idx:?}");
            assert_eq!(
                (block[1], block[2]),
                (block[0] + 1, block[0] + 2),
                "{idx:?}"
            );
        }
        // One point per sample: the ordinary bootstrap, the same draws as before clusters.
        let (mut a, mut b) = (random::stream(3, 0), random::stream(3, 0));
        resample(7, 1, &mut a, &mut idx);
        let plain: Vec<usize> = (0..7).map(|_| b.random_range(0..7)).collect();
        assert_eq!(idx, plain);
    }
    use crate::numerics::distribution::Distribution;
    use crate::numerics::random::stream;

    #[test]
    fn intervals_cover_the_closed_form_and_do_not_depend_on_threads() {
        // Circular normal σ = 1: CEP = 1.1774.
        let d = Distribution::Normal { sigma: 1.0 };
        let mut rng = stream(9, 0);
        let pts: Vec<[f64; 2]> = (0..4000)
            .map(|_| [d.sample(&mut rng), d.sample(&mut rng)])
            .collect();
        let b = Bootstrap::default();
        let i = b.single(Statistic::Cep, &pts, [0.0, 0.0]);
        assert!(i.low < 1.1774 && 1.1774 < i.high, "{i:?}");
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map(|p| p.install(|| b.single(Statistic::Cep, &pts, [0.0, 0.0])));
        if let Ok(one) = one {
            assert_eq!(one, i);
        }
    }
}

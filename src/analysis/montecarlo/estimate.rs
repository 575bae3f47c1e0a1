//! The variance-reduced estimators of a run's statistics and their intervals (docs/design.md
//! §1.6.2).
//!
//! **Control variate.** Every statistic of the flown pattern is corrected by the linear
//! surrogate's error on the same draws: θ̂ = θ(y) − β (θ(ŷ) − θ_ref(ŷ)), with θ_ref the exact
//! (or reference-sample) value of the statistic of ŷ ([`super::linear`]). β = 1, not fitted:
//! ŷ is the first-order Taylor expansion of the same map, so the regression slope of θ(y) on
//! θ(ŷ) is 1 to first order, and a fitted β would add its own estimation noise and a bias
//! O(1/n) at the few hundred samples the estimator exists for. The estimator is consistent
//! whatever the surrogate's quality; a poor surrogate only makes it less efficient — the
//! intervals say so.
//!
//! **Intervals.** With random sampling, the paired (cluster) bootstrap of [`super::bootstrap`]
//! with the same replicate streams, each replicate resampling the pairs (y, ŷ) of both
//! launchers together and recomputing θ̂. With Sobol' sampling the points are not
//! independent, so the bootstrap does not apply: the scrambles are independent replicates
//! (Owen 1997; L'Ecuyer & Lemieux 2002, randomised QMC), θ̂_r computed on each scramble's
//! points, and the interval is the pooled θ̂ ± t_{R−1, (1+level)/2} · sd(θ̂_r)/√R.

use rayon::prelude::*;
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::bootstrap::{
    gather, resample, Bootstrap, Interval, PairIntervals, BOOTSTRAP_SALT, UNPAIRED_SALT,
};
use super::linear::ReferenceStats;
use super::stats::{PatternStats, Statistic};
use crate::numerics::random;

/// The surrogate's side of a paired pattern: ŷ on the same draws and its reference statistics.
pub struct Surrogate<'a> {
    pub compliant: &'a [[f64; 2]],
    pub rigid: &'a [[f64; 2]],
    pub compliant_reference: &'a ReferenceStats,
    pub rigid_reference: &'a ReferenceStats,
}

/// The reference values in [`Statistic::ALL`] order.
fn reference_all(r: &ReferenceStats) -> [f64; 5] {
    [
        r.cep_m,
        r.cep_aim_m,
        r.sigma_range_m,
        r.sigma_deflection_m,
        r.ellipse.area_m2,
    ]
}

/// σ range, σ deflection and the ellipse area in [`Statistic::ALL`] order (the CEPs zero).
fn moments(p: &[[f64; 2]]) -> [f64; 5] {
    let (_, cov) = super::stats::mean_cov(p);
    [
        0.0,
        0.0,
        cov[(0, 0)].sqrt(),
        cov[(1, 1)].sqrt(),
        super::stats::ellipse(&cov).area_m2,
    ]
}

/// The paired pattern a run's statistics are estimated from.
pub struct Paired<'a> {
    pub compliant: &'a [[f64; 2]],
    pub rigid: &'a [[f64; 2]],
    /// The aims of the two sides (the CEPs about the aim): the same point, the rigid
    /// nominal, unless the second side is a `--versus` variant with its own.
    pub aims: [[f64; 2]; 2],
    pub surrogate: Option<Surrogate<'a>>,
    /// The scramble of each flown sample and the number of scrambles (Sobol' sampling).
    pub scrambles: Option<(Vec<usize>, usize)>,
    /// Points per sample (a salvo's rounds).
    pub cluster: usize,
}

/// Both launchers' statistics, in [`Statistic::ALL`] order.
type Both = ([f64; 5], [f64; 5]);

impl Paired<'_> {
    /// The estimates on the points `idx` (every point when `None`); with `smooth`, the
    /// CEP-type statistics of a bootstrap replicate on the smoothed points (see
    /// [`Smoothing`]).
    fn values(&self, idx: Option<&[usize]>, smooth: Option<(&Smoothing, u64)>) -> Both {
        let pick = |pts: &[[f64; 2]]| -> Vec<[f64; 2]> {
            match idx {
                None => pts.to_vec(),
                Some(i) => {
                    let mut v = Vec::with_capacity(i.len());
                    gather(pts, i, &mut v);
                    v
                }
            }
        };
        let (yc, yr) = (pick(self.compliant), pick(self.rigid));
        // A smoothed replicate takes its CEPs from the jittered points below: here the
        // moments only.
        let smoothed = smooth.is_some() && idx.is_some();
        let stats = |p: &[[f64; 2]], aim: [f64; 2]| {
            if smoothed {
                moments(p)
            } else {
                Statistic::all(p, aim)
            }
        };
        let [aim_a, aim_b] = self.aims;
        let mut c = stats(&yc, aim_a);
        let mut r = stats(&yr, aim_b);
        let hats = self
            .surrogate
            .as_ref()
            .map(|s| (pick(s.compliant), pick(s.rigid)));
        let (mut ch, mut rh) = match &hats {
            Some((hc, hr)) => (stats(hc, aim_a), stats(hr, aim_b)),
            None => ([0.0; 5], [0.0; 5]),
        };
        if let (Some((sm, k)), Some(i)) = (smooth, idx) {
            let (bc, br) = sm.jittered(i, k);
            let ceps = |pts: &[[f64; 2]], aim: [f64; 2]| {
                let (m, _) = super::stats::mean_cov(pts);
                [
                    super::stats::median_radius(pts, m, 0.5),
                    super::stats::median_radius(pts, aim, 0.5),
                ]
            };
            let set = |out: &mut [f64; 5], v: [f64; 2]| {
                out[0] = v[0];
                out[1] = v[1];
            };
            match &hats {
                None => {
                    set(&mut c, ceps(&bc, aim_a));
                    set(&mut r, ceps(&br, aim_b));
                }
                Some((hc, hr)) => {
                    // The smoothed surrogate carries each sample's own residual y − ŷ.
                    let plus = |b: &[[f64; 2]], y: &[[f64; 2]], h: &[[f64; 2]]| -> Vec<[f64; 2]> {
                        b.iter()
                            .zip(y.iter().zip(h))
                            .map(|(b, (y, h))| [b[0] + y[0] - h[0], b[1] + y[1] - h[1]])
                            .collect()
                    };
                    set(&mut c, ceps(&plus(&bc, &yc, hc), aim_a));
                    set(&mut r, ceps(&plus(&br, &yr, hr), aim_b));
                    set(&mut ch, ceps(&bc, aim_a));
                    set(&mut rh, ceps(&br, aim_b));
                }
            }
        }
        match &self.surrogate {
            None => (c, r),
            Some(s) => {
                let (cr, rr) = (
                    reference_all(s.compliant_reference),
                    reference_all(s.rigid_reference),
                );
                (
                    [0, 1, 2, 3, 4].map(|i| c[i] - ch[i] + cr[i]),
                    [0, 1, 2, 3, 4].map(|i| r[i] - rh[i] + rr[i]),
                )
            }
        }
    }

    /// The point estimates of both launchers, in [`Statistic::ALL`] order, and of their
    /// ratios: see [`rqmc_point`] for Sobol' sampling; otherwise the (corrected) statistics of
    /// the whole pattern.
    pub fn estimate(&self) -> ([f64; 5], [f64; 5]) {
        let all = self.values(None, None);
        let Some((of, count)) = &self.scrambles else {
            return all;
        };
        let reps: Vec<Both> = self
            .groups(of, *count)
            .iter()
            .map(|g| self.values(Some(g), None))
            .collect();
        let (v, _) = rqmc_point(all, &reps);
        v
    }

    /// The points of each scramble (scrambles with fewer than two points left out).
    fn groups(&self, of: &[usize], count: usize) -> Vec<Vec<usize>> {
        let cluster = self.cluster.max(1);
        (0..count)
            .map(|g| {
                of.iter()
                    .enumerate()
                    .filter(|(_, &s)| s == g)
                    .flat_map(|(i, _)| i * cluster..(i + 1) * cluster)
                    .collect()
            })
            .filter(|g: &Vec<usize>| g.len() >= 2)
            .collect()
    }

    /// Every interval of the pair.
    pub fn intervals(&self, b: &Bootstrap) -> PairIntervals {
        let (vc, vr) = self.values(None, None);
        let ratio_of = |x: &[f64; 5], y: &[f64; 5], i: usize| (y[i] != 0.0).then(|| x[i] / y[i]);
        let n = self.compliant.len().min(self.rigid.len());
        if n < 2 {
            return PairIntervals {
                a: vc.map(|v| b.point(v)),
                b: vr.map(|v| b.point(v)),
                ratio: [0, 1, 2, 3, 4].map(|i| ratio_of(&vc, &vr, i).map(|r| b.point(r))),
                cep_ratio_unpaired: ratio_of(&vc, &vr, 0).map(|r| b.point(r)),
            };
        }
        match &self.scrambles {
            Some((of, count)) => self.rqmc(b, of, *count, (vc, vr)),
            None => self.bootstrap(b, n, (vc, vr)),
        }
    }

    fn bootstrap(&self, b: &Bootstrap, n: usize, (vc, vr): Both) -> PairIntervals {
        let cluster = self.cluster.max(1);
        let smoothing = Smoothing::new(self, b.seed);
        let reps: Vec<(Both, f64)> = (0..b.replicates)
            .into_par_iter()
            .map(|k| {
                let mut rng = random::stream(b.seed ^ BOOTSTRAP_SALT, k as u64);
                let mut idx = Vec::with_capacity(n);
                resample(n, cluster, &mut rng, &mut idx);
                let both = self.values(Some(&idx), Some((&smoothing, 2 * k as u64)));
                let mut rb = random::stream(b.seed ^ UNPAIRED_SALT, k as u64);
                resample(n, cluster, &mut rb, &mut idx);
                let unpaired_rigid_cep = self
                    .values(Some(&idx), Some((&smoothing, 2 * k as u64 + 1)))
                    .1[0];
                (both, unpaired_rigid_cep)
            })
            .collect();
        let col = |f: &dyn Fn(&(Both, f64)) -> f64| -> Vec<f64> { reps.iter().map(f).collect() };
        let ratio_of = |x: &[f64; 5], y: &[f64; 5], i: usize| (y[i] != 0.0).then(|| x[i] / y[i]);
        // The smoothed CEP-type statistics (0, 1) are recentred on the estimate; the σ's and
        // the ellipse keep the plain percentile interval.
        let iv = |i: usize, v: f64, reps: Vec<f64>| {
            if i < 2 {
                b.interval_centred(v, reps)
            } else {
                b.interval(v, reps)
            }
        };
        PairIntervals {
            a: [0, 1, 2, 3, 4].map(|i| iv(i, vc[i], col(&|r| r.0 .0[i]))),
            b: [0, 1, 2, 3, 4].map(|i| iv(i, vr[i], col(&|r| r.0 .1[i]))),
            ratio: [0, 1, 2, 3, 4]
                .map(|i| ratio_of(&vc, &vr, i).map(|v| iv(i, v, col(&|r| r.0 .0[i] / r.0 .1[i])))),
            cep_ratio_unpaired: ratio_of(&vc, &vr, 0).map(|v| iv(0, v, col(&|r| r.0 .0[0] / r.1))),
        }
    }

    fn rqmc(&self, b: &Bootstrap, of: &[usize], count: usize, all: Both) -> PairIntervals {
        let groups = self.groups(of, count);
        let reps: Vec<Both> = groups
            .par_iter()
            .map(|g| self.values(Some(g), None))
            .collect();
        let ((vc, vr), ratios) = rqmc_point(all, &reps);
        let around = |value: f64, xs: Vec<f64>| -> Interval {
            let xs: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
            let k = xs.len();
            let t = StudentsT::new(0.0, 1.0, k.saturating_sub(1).max(1) as f64)
                .map(|d| d.inverse_cdf(0.5 * (1.0 + b.level)))
                .unwrap_or(f64::NAN);
            if k < 2 || !t.is_finite() || !value.is_finite() {
                return b.point(value);
            }
            let m = xs.iter().sum::<f64>() / k as f64;
            let sd = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1) as f64).sqrt();
            let hw = t * sd / (k as f64).sqrt();
            Interval {
                value,
                low: value - hw,
                high: value + hw,
                level: b.level,
            }
        };
        let a = [0, 1, 2, 3, 4].map(|i| around(vc[i], reps.iter().map(|x| x.0[i]).collect()));
        let bb = [0, 1, 2, 3, 4].map(|i| around(vr[i], reps.iter().map(|x| x.1[i]).collect()));
        let ratio = [0, 1, 2, 3, 4]
            .map(|i| ratios[i].map(|v| around(v, reps.iter().map(|x| x.0[i] / x.1[i]).collect())));
        // Unpaired: the two sides' relative half-widths added in quadrature (as if their
        // errors were independent).
        let cep_ratio_unpaired = ratios[0].and_then(|v| {
            let rel = |i: &Interval| 0.5 * (i.high - i.low) / i.value.abs().max(f64::MIN_POSITIVE);
            let hw = v * rel(&a[0]).hypot(rel(&bb[0]));
            hw.is_finite().then_some(Interval {
                value: v,
                low: v - hw,
                high: v + hw,
                level: b.level,
            })
        });
        PairIntervals {
            a,
            b: bb,
            ratio,
            cep_ratio_unpaired,
        }
    }
}

/// The RQMC point estimates from the whole pattern's statistics `all` and the scrambles'
/// `reps`: the σ's and the ellipse area — smooth functions of the moments — from the whole
/// pattern (the mean of R scrambles' σ would carry R times a scramble's small-sample bias:
/// within a scramble the QMC mean is far better than σ²/m, so the m − 1 denominator
/// over-corrects by m/(m − 1)); the CEPs — medians, whose whole-pattern estimate the
/// scrambles' spread understates (measured 12 % on `tests/estimators.rs`'s map) — as the mean
/// of the scrambles', for which the t interval over independent replicates is exact but for
/// an O(1/m) bias (hence at least [`crate::model::dispersion::MIN_POINTS_PER_SCRAMBLE`]
/// points a scramble). Ratios likewise. Non-finite replicates are left out.
fn rqmc_point(all: Both, reps: &[Both]) -> (Both, [Option<f64>; 5]) {
    let mean_of = |f: &dyn Fn(&Both) -> f64| -> Option<f64> {
        let xs: Vec<f64> = reps.iter().map(f).filter(|x| x.is_finite()).collect();
        (xs.len() >= 2).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
    };
    let pick = |i: usize, whole: f64, f: &dyn Fn(&Both) -> f64| -> f64 {
        if i < 2 {
            mean_of(f).unwrap_or(whole)
        } else {
            whole
        }
    };
    let vc = [0, 1, 2, 3, 4].map(|i| pick(i, all.0[i], &|x| x.0[i]));
    let vr = [0, 1, 2, 3, 4].map(|i| pick(i, all.1[i], &|x| x.1[i]));
    let ratios = [0, 1, 2, 3, 4].map(|i| {
        if all.1[i] == 0.0 || !all.1[i].is_finite() {
            return None;
        }
        let whole = all.0[i] / all.1[i];
        let v = pick(i, whole, &|x| x.0[i] / x.1[i]);
        v.is_finite().then_some(v)
    });
    ((vc, vr), ratios)
}

/// `s` with the estimator's values of the five interval statistics (and the probable errors
/// that follow the σ's): the statistics a report prints are the ones its intervals are of.
pub fn with_estimates(mut s: PatternStats, v: [f64; 5]) -> PatternStats {
    let v = v.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
    s.cep_m = v[0];
    s.cep_aim_m = v[1];
    s.sigma_range_m = v[2];
    s.sigma_deflection_m = v[3];
    // The ellipse keeps its axes' ratio and orientation and takes the estimated area.
    let area = s.ellipse.area_m2;
    if area > 0.0 {
        let k = (v[4] / area).sqrt();
        s.ellipse.semi_major_m *= k;
        s.ellipse.semi_minor_m *= k;
    }
    s.ellipse.area_m2 = v[4];
    s.pe_range_m = super::stats::PE_PER_SIGMA * v[2];
    s.pe_deflection_m = super::stats::PE_PER_SIGMA * v[3];
    s
}

/// The smoothed bootstrap of the CEP-type statistics (Silverman & Young 1987; Hall, DiCiccio &
/// Romano 1989, *On smoothing and the bootstrap*, Ann. Stat. 17): the plain bootstrap of a
/// median only ever lands on one of the n sample points, and for two highly correlated
/// medians (the compliant and rigid CEP of the same rockets, or y's and ŷ's) that roughness,
/// O(n^-3/4) for each, is independent between them and dominates the small variance of their
/// ratio or difference: the intervals were measured 20–30 % too wide (99.8 % coverage for a
/// nominal 95 %). Each resampled point is therefore jittered, x* = m + (x − m + hε)/√(1 + h²),
/// ε ~ N(0, Σ) jointly over (compliant, rigid) with the pairs' own 4 × 4 covariance Σ, h =
/// n^(−1/5) (the order Hall et al. show optimal for quantiles), the shrinkage keeping the
/// pattern's covariance; with the control variate the surrogate is jittered and each sample
/// keeps its own residual y − ŷ. The σ's and the ellipse are smooth statistics and are
/// computed on the unjittered replicate. The jitter's streams are their own, so the resampled
/// indices are the plain bootstrap's.
pub struct Smoothing {
    h: f64,
    shrink: f64,
    /// The base pattern (y, or ŷ with the control variate), each side.
    base: (Vec<[f64; 2]>, Vec<[f64; 2]>),
    mean: [f64; 4],
    /// Σ^½ (lower factor) of the pairs (compliant, rigid).
    root: nalgebra::Matrix4<f64>,
    seed: u64,
}

/// Separates the jitter streams from the resampling ones.
const SMOOTH_SALT: u64 = 0x5300_7400_0000_0001;

impl Smoothing {
    fn new(p: &Paired, seed: u64) -> Smoothing {
        let (c, r) = match &p.surrogate {
            Some(s) => (s.compliant.to_vec(), s.rigid.to_vec()),
            None => (p.compliant.to_vec(), p.rigid.to_vec()),
        };
        let n = c.len().min(r.len()).max(1);
        let mut mean = [0.0; 4];
        for (a, b) in c.iter().zip(&r) {
            for (m, x) in mean.iter_mut().zip([a[0], a[1], b[0], b[1]]) {
                *m += x / n as f64;
            }
        }
        let mut cov = nalgebra::Matrix4::<f64>::zeros();
        for (a, b) in c.iter().zip(&r) {
            let d = nalgebra::Vector4::new(
                a[0] - mean[0],
                a[1] - mean[1],
                b[0] - mean[2],
                b[1] - mean[3],
            );
            cov += d * d.transpose() / (n.max(2) - 1) as f64;
        }
        // Σ^½ by the symmetric eigen-decomposition (Σ may be singular: an already rigid
        // launcher's two sides are one).
        let e = nalgebra::SymmetricEigen::new(cov);
        let sq = e.eigenvalues.map(|l| l.max(0.0).sqrt());
        let root = e.eigenvectors * nalgebra::Matrix4::from_diagonal(&sq);
        let h = (n as f64).powf(-0.2);
        Smoothing {
            h,
            shrink: 1.0 / (1.0 + h * h).sqrt(),
            base: (c, r),
            mean,
            root,
            seed,
        }
    }

    /// The jittered base points of replicate `k` at the resampled positions `idx`.
    fn jittered(&self, idx: &[usize], k: u64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        use rand_distr::Distribution as _;
        let mut rng = random::stream(self.seed ^ SMOOTH_SALT, k);
        let mut c = Vec::with_capacity(idx.len());
        let mut r = Vec::with_capacity(idx.len());
        for &i in idx {
            let z = nalgebra::Vector4::from_fn(|_, _| rand_distr::StandardNormal.sample(&mut rng));
            let e = self.root * z * self.h;
            let (a, b) = (self.base.0[i], self.base.1[i]);
            let m = &self.mean;
            c.push([
                m[0] + (a[0] - m[0] + e[0]) * self.shrink,
                m[1] + (a[1] - m[1] + e[1]) * self.shrink,
            ]);
            r.push([
                m[2] + (b[0] - m[2] + e[2]) * self.shrink,
                m[3] + (b[1] - m[3] + e[3]) * self.shrink,
            ]);
        }
        (c, r)
    }
}

/// `s` (the flown pattern's statistics) corrected by the surrogate: θ(y) − θ(ŷ) + θ_ref for
/// the MPI, the σ's, the CEPs and R90 (the probable errors follow the σ's); the correlation and
/// the ellipse from the corrected covariance S(y) − S(ŷ) + Σ_ref (an orientation is an axial
/// angle and cannot be corrected by a difference). `hat` is ŷ's pattern on the same draws.
pub fn corrected(s: &PatternStats, hat: &PatternStats, r: &ReferenceStats) -> PatternStats {
    let cv = |y: f64, h: f64, re: f64| y - h + re;
    let mpi = [
        cv(s.mpi_m[0], hat.mpi_m[0], r.mpi_m[0]),
        cv(s.mpi_m[1], hat.mpi_m[1], r.mpi_m[1]),
    ];
    let sr = cv(s.sigma_range_m, hat.sigma_range_m, r.sigma_range_m).max(0.0);
    let sd = cv(
        s.sigma_deflection_m,
        hat.sigma_deflection_m,
        r.sigma_deflection_m,
    )
    .max(0.0);
    let cov = |a: f64, b: f64, rho: f64| {
        let c = rho * a * b;
        nalgebra::Matrix2::new(a * a, c, c, b * b)
    };
    let c = cov(s.sigma_range_m, s.sigma_deflection_m, s.correlation)
        - cov(hat.sigma_range_m, hat.sigma_deflection_m, hat.correlation)
        + cov(r.sigma_range_m, r.sigma_deflection_m, r.correlation);
    let correlation = if c[(0, 0)] > 0.0 && c[(1, 1)] > 0.0 {
        (c[(0, 1)] / (c[(0, 0)] * c[(1, 1)]).sqrt()).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    PatternStats {
        n: s.n,
        nominal_m: s.nominal_m,
        mpi_m: mpi,
        bias_m: [mpi[0] - s.nominal_m[0], mpi[1] - s.nominal_m[1]],
        sigma_range_m: sr,
        sigma_deflection_m: sd,
        correlation,
        pe_range_m: super::stats::PE_PER_SIGMA * sr,
        pe_deflection_m: super::stats::PE_PER_SIGMA * sd,
        cep_m: cv(s.cep_m, hat.cep_m, r.cep_m).max(0.0),
        cep_aim_m: cv(s.cep_aim_m, hat.cep_aim_m, r.cep_aim_m).max(0.0),
        r90_m: cv(s.r90_m, hat.r90_m, r.r90_m).max(0.0),
        ellipse: super::stats::ellipse(&c),
    }
}

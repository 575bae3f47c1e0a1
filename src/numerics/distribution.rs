//! Scalar probability distributions for Monte Carlo draws, sampled with `rand_distr` from a
//! counter-based [`Stream`](super::random::Stream).
//!
//! Every distribution here is of a *deviation*: a normal has mean zero, a magnitude
//! (Rayleigh, half-normal) is non-negative. Where a value is drawn about a nominal, the caller
//! adds it. The support ([`Distribution::support`]) is what validation checks against a key's
//! allowed range, so that a draw can never leave it.
//!
//! ```
//! use launchopt::numerics::distribution::Distribution;
//! use launchopt::numerics::random::stream;
//! let d = Distribution::Rayleigh { sigma: 2.0 };
//! let mut rng = stream(1, 0);
//! let x = d.sample(&mut rng);
//! assert!(x >= 0.0);
//! assert_eq!(d.support(), (0.0, f64::INFINITY));
//! ```

use rand_distr::Distribution as _;
use rand_distr::{StandardNormal, Weibull};

use super::random::{uniform, Stream};

/// A scalar distribution.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "distribution", rename_all = "snake_case")]
pub enum Distribution {
    /// Normal, mean 0, standard deviation σ.
    Normal { sigma: f64 },
    /// Uniform on [low, high).
    Uniform { low: f64, high: f64 },
    /// Normal with mean 0 and standard deviation σ, conditioned on [low, high] (rejection
    /// sampling: the interval must hold at least [`TRUNCATED_MIN_MASS`] of the normal's mass).
    TruncatedNormal { sigma: f64, low: f64, high: f64 },
    /// Rayleigh with parameter σ: the magnitude of a two-component vector whose components are
    /// independent N(0, σ²). It is Weibull with scale σ√2 and shape 2.
    Rayleigh { sigma: f64 },
    /// Half-normal: |N(0, σ²)|.
    HalfNormal { sigma: f64 },
}

/// The least probability mass a truncated normal's interval may hold (rejection sampling
/// needs on average 1/mass tries).
pub const TRUNCATED_MIN_MASS: f64 = 1e-3;

/// Why a distribution's parameters are not acceptable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidDistribution(pub String);

impl Distribution {
    /// Check the parameters: σ finite and ≥ 0, bounds finite and ordered.
    pub fn validate(&self) -> Result<(), InvalidDistribution> {
        let sigma_ok = |s: f64| {
            if s.is_finite() && s >= 0.0 {
                Ok(())
            } else {
                Err(InvalidDistribution(format!(
                    "sigma {s} (allowed: finite, ≥ 0)"
                )))
            }
        };
        let bounds_ok = |low: f64, high: f64| {
            if !(low.is_finite() && high.is_finite()) {
                Err(InvalidDistribution(format!(
                    "bounds [{low}, {high}] (allowed: finite)"
                )))
            } else if low > high {
                Err(InvalidDistribution(format!(
                    "bounds reversed: low {low} > high {high} (allowed: low ≤ high)"
                )))
            } else {
                Ok(())
            }
        };
        match *self {
            Distribution::Normal { sigma }
            | Distribution::Rayleigh { sigma }
            | Distribution::HalfNormal { sigma } => sigma_ok(sigma),
            Distribution::Uniform { low, high } => bounds_ok(low, high),
            Distribution::TruncatedNormal { sigma, low, high } => {
                sigma_ok(sigma)?;
                bounds_ok(low, high)?;
                let mass = if sigma == 0.0 {
                    if low <= 0.0 && 0.0 <= high {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    normal_cdf(high / sigma) - normal_cdf(low / sigma)
                };
                if mass < TRUNCATED_MIN_MASS {
                    return Err(InvalidDistribution(format!(
                        "bounds [{low}, {high}] hold {mass:.3e} of the normal's probability (σ = {sigma}; allowed: at least {TRUNCATED_MIN_MASS})"
                    )));
                }
                Ok(())
            }
        }
    }

    /// The smallest interval holding every possible draw.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Distribution::Normal { sigma: 0.0 } => (0.0, 0.0),
            Distribution::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Distribution::Uniform { low, high } => (low, high),
            Distribution::TruncatedNormal { low, high, .. } => (low, high),
            Distribution::Rayleigh { sigma } | Distribution::HalfNormal { sigma } => {
                (0.0, if sigma == 0.0 { 0.0 } else { f64::INFINITY })
            }
        }
    }

    /// True when every draw is zero.
    pub fn is_degenerate_at_zero(&self) -> bool {
        self.support() == (0.0, 0.0)
    }

    /// The standard deviation of a draw (for reports and linear checks).
    pub fn std_dev(&self) -> f64 {
        match *self {
            Distribution::Normal { sigma } => sigma,
            Distribution::Uniform { low, high } => (high - low) / 12f64.sqrt(),
            Distribution::TruncatedNormal { .. } => self.variance().sqrt(),
            // Rayleigh: σ √((4 − π)/2).
            Distribution::Rayleigh { sigma } => sigma * ((4.0 - std::f64::consts::PI) / 2.0).sqrt(),
            // Half-normal: σ √(1 − 2/π).
            Distribution::HalfNormal { sigma } => sigma * (1.0 - 2.0 / std::f64::consts::PI).sqrt(),
        }
    }

    /// One draw. The parameters must have passed [`Distribution::validate`]; a degenerate
    /// distribution (σ = 0, or low = high) draws its single value without consuming the stream
    /// differently from a non-degenerate one only where `rand_distr` would reject it.
    pub fn sample(&self, rng: &mut Stream) -> f64 {
        match *self {
            Distribution::Normal { sigma } => {
                let z: f64 = StandardNormal.sample(rng);
                sigma * z
            }
            Distribution::Uniform { low, high } => low + (high - low) * uniform(rng),
            Distribution::TruncatedNormal { sigma, low, high } => {
                if sigma == 0.0 {
                    return 0.0;
                }
                // Rejection from the normal: validate() guarantees an acceptance rate
                // ≥ TRUNCATED_MIN_MASS; the cap only guards against a broken invariant.
                for _ in 0..1_000_000 {
                    let z: f64 = StandardNormal.sample(rng);
                    let x = sigma * z;
                    if (low..=high).contains(&x) {
                        return x;
                    }
                }
                0.5 * (low + high)
            }
            Distribution::Rayleigh { sigma } => {
                if sigma == 0.0 {
                    return 0.0;
                }
                match Weibull::new(sigma * std::f64::consts::SQRT_2, 2.0) {
                    Ok(w) => w.sample(rng),
                    Err(_) => 0.0,
                }
            }
            Distribution::HalfNormal { sigma } => {
                let z: f64 = StandardNormal.sample(rng);
                sigma * z.abs()
            }
        }
    }
}

/// Φ(x), the standard normal CDF: ½ erfc(−x/√2), with `statrs`'s erfc (Boost's rational
/// approximations, near double precision).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * statrs::function::erf::erfc(-x / std::f64::consts::SQRT_2)
}

/// φ(x), the standard normal density.
pub fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Φ⁻¹(p) for 0 < p < 1: −√2 erfc⁻¹(2p) (`statrs`'s erfc_inv, near double precision).
pub fn normal_quantile(p: f64) -> f64 {
    -std::f64::consts::SQRT_2 * statrs::function::erf::erfc_inv(2.0 * p)
}

/// (Φ(a), Φ(b)) of a truncated normal's bounds over σ, memoised per thread: a quasi-Monte
/// Carlo draw otherwise spends two erfc on them besides its Φ⁻¹, and the same few
/// distributions are drawn millions of times (the control variate's reference sample). A
/// pure function's cache: the values are `normal_cdf`'s, bit for bit.
fn bounds_cdf(a: f64, b: f64) -> (f64, f64) {
    use std::cell::RefCell;
    const SLOTS: usize = 8;
    type Memo = ([(u64, u64, f64, f64); SLOTS], usize);
    thread_local! {
        static MEMO: RefCell<Memo> = const { RefCell::new(([(u64::MAX, u64::MAX, 0.0, 0.0); SLOTS], 0)) };
    }
    let key = (a.to_bits(), b.to_bits());
    MEMO.with(|m| {
        let mut m = m.borrow_mut();
        if let Some(&(_, _, pa, pb)) = m.0.iter().find(|e| (e.0, e.1) == key) {
            return (pa, pb);
        }
        let (pa, pb) = (normal_cdf(a), normal_cdf(b));
        let next = m.1;
        m.0[next] = (key.0, key.1, pa, pb);
        m.1 = (next + 1) % SLOTS;
        (pa, pb)
    })
}

impl Distribution {
    /// The inverse CDF at u ∈ (0, 1): the draw a uniform u maps to (quasi-Monte Carlo
    /// sampling). Normal σΦ⁻¹(u); uniform low + u(high − low); truncated normal
    /// σΦ⁻¹(Φ(a) + u(Φ(b) − Φ(a))) with a, b the bounds over σ; Rayleigh σ√(−2 ln(1 − u));
    /// half-normal σΦ⁻¹((1 + u)/2). The parameters must have passed [`Distribution::validate`].
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
        match *self {
            Distribution::Normal { sigma } => sigma * normal_quantile(u),
            Distribution::Uniform { low, high } => low + (high - low) * u,
            Distribution::TruncatedNormal { sigma, low, high } => {
                if sigma == 0.0 {
                    return 0.0;
                }
                let (pa, pb) = bounds_cdf(low / sigma, high / sigma);
                (sigma * normal_quantile(pa + u * (pb - pa))).clamp(low, high)
            }
            Distribution::Rayleigh { sigma } => sigma * (-2.0 * (-u).ln_1p()).sqrt(),
            Distribution::HalfNormal { sigma } => sigma * normal_quantile(0.5 + 0.5 * u),
        }
    }

    /// The exact mean of a draw.
    pub fn mean(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Distribution::Normal { .. } => 0.0,
            Distribution::Uniform { low, high } => 0.5 * (low + high),
            Distribution::TruncatedNormal { sigma, low, high } => {
                if sigma == 0.0 {
                    return 0.0;
                }
                let (a, b) = (low / sigma, high / sigma);
                let z = normal_cdf(b) - normal_cdf(a);
                sigma * (normal_pdf(a) - normal_pdf(b)) / z
            }
            Distribution::Rayleigh { sigma } => sigma * (PI / 2.0).sqrt(),
            Distribution::HalfNormal { sigma } => sigma * (2.0 / PI).sqrt(),
        }
    }

    /// The exact variance of a draw (the truncated normal's from Johnson, Kotz & Balakrishnan
    /// 1994, *Continuous Univariate Distributions* vol. 1, §10.1: σ²[1 + (aφ(a) − bφ(b))/Z −
    /// ((φ(a) − φ(b))/Z)²], Z = Φ(b) − Φ(a)).
    pub fn variance(&self) -> f64 {
        match *self {
            Distribution::TruncatedNormal { sigma, low, high } => {
                if sigma == 0.0 {
                    return 0.0;
                }
                let (a, b) = (low / sigma, high / sigma);
                let z = normal_cdf(b) - normal_cdf(a);
                let m = (normal_pdf(a) - normal_pdf(b)) / z;
                sigma * sigma * (1.0 + (a * normal_pdf(a) - b * normal_pdf(b)) / z - m * m)
            }
            _ => self.std_dev().powi(2),
        }
    }

    /// E[x²] = variance + mean².
    pub fn second_moment(&self) -> f64 {
        self.variance() + self.mean().powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::random::stream;

    fn moments(d: Distribution, n: usize) -> (f64, f64, f64, f64) {
        let mut rng = stream(42, 7);
        let v: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (mean, var.sqrt(), lo, hi)
    }

    #[test]
    fn draws_have_the_stated_moments_and_support() {
        let n = 200_000;
        // Standard errors at n = 2e5: mean σ/447, std σ/632; 5 standard errors allowed.
        let (m, s, _, _) = moments(Distribution::Normal { sigma: 2.0 }, n);
        assert!(m.abs() < 5.0 * 2.0 / 447.0, "{m}");
        assert!((s - 2.0).abs() < 5.0 * 2.0 / 632.0, "{s}");
        let (m, s, lo, hi) = moments(
            Distribution::Uniform {
                low: 1.0,
                high: 3.0,
            },
            n,
        );
        assert!((m - 2.0).abs() < 0.01 && (s - 2.0 / 12f64.sqrt()).abs() < 0.01);
        assert!(lo >= 1.0 && hi < 3.0);
        // Rayleigh(σ): mean σ√(π/2).
        let d = Distribution::Rayleigh { sigma: 1.5 };
        let (m, s, lo, _) = moments(d, n);
        assert!(
            (m - 1.5 * (std::f64::consts::PI / 2.0).sqrt()).abs() < 0.01,
            "{m}"
        );
        assert!((s - d.std_dev()).abs() < 0.01 && lo >= 0.0);
        // Half-normal(σ): mean σ√(2/π).
        let d = Distribution::HalfNormal { sigma: 1.0 };
        let (m, s, lo, _) = moments(d, n);
        assert!((m - (2.0 / std::f64::consts::PI).sqrt()).abs() < 0.01 && lo >= 0.0);
        assert!((s - d.std_dev()).abs() < 0.01);
        let (_, _, lo, hi) = moments(
            Distribution::TruncatedNormal {
                sigma: 1.0,
                low: -0.5,
                high: 2.0,
            },
            n,
        );
        assert!(lo >= -0.5 && hi <= 2.0);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(Distribution::Normal { sigma: -1.0 }.validate().is_err());
        assert!(Distribution::Normal { sigma: f64::NAN }.validate().is_err());
        assert!(Distribution::Uniform {
            low: 2.0,
            high: 1.0
        }
        .validate()
        .is_err());
        assert!(Distribution::TruncatedNormal {
            sigma: 1.0,
            low: 10.0,
            high: 11.0
        }
        .validate()
        .is_err());
        assert!(Distribution::Rayleigh { sigma: 0.0 }.validate().is_ok());
    }

    /// The inverse CDFs invert the CDFs and reproduce the exact moments (midpoint rule on
    /// 200,000 cells: errors well below 1e-4 relative).
    #[test]
    fn quantiles_reproduce_the_exact_moments() {
        let ds = [
            Distribution::Normal { sigma: 2.0 },
            Distribution::Uniform {
                low: -1.0,
                high: 3.0,
            },
            Distribution::TruncatedNormal {
                sigma: 1.0,
                low: -0.5,
                high: 2.0,
            },
            Distribution::Rayleigh { sigma: 1.5 },
            Distribution::HalfNormal { sigma: 0.7 },
        ];
        let n = 200_000;
        for d in ds {
            let v: Vec<f64> = (0..n)
                .map(|k| d.quantile((k as f64 + 0.5) / n as f64))
                .collect();
            let mean = v.iter().sum::<f64>() / n as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
            let s = d.variance().sqrt();
            assert!(
                (mean - d.mean()).abs() < 1e-4 * s,
                "{d:?}: {mean} vs {}",
                d.mean()
            );
            assert!(
                (var / d.variance() - 1.0).abs() < 2e-3,
                "{d:?}: {var} vs {}",
                d.variance()
            );
        }
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!((normal_quantile(normal_cdf(-3.2)) + 3.2).abs() < 1e-10);
    }

    #[test]
    fn normal_cdf_matches_known_values() {
        // Φ(0) = 0.5, Φ(1.959964) = 0.975, Φ(−1) = 0.158655.
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_cdf(1.959_964) - 0.975).abs() < 1e-6);
        assert!((normal_cdf(-1.0) - 0.158_655_25).abs() < 1e-6);
    }
}

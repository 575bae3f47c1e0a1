//! Statistics of an impact (or end-point) pattern in range and deflection: the mean point of
//! impact (MPI), its bias from the nominal point, σ in range and deflection and their
//! correlation, the probable errors, the circular error probable about the MPI and about the
//! aim point, the 90 % circle and the covariance ellipses.
//!
//! Definitions (the usual ones of ballistics; docs/design.md §1.6):
//! - probable error PE = Φ⁻¹(0.75) σ = 0.6745 σ: half of the rounds fall within ±PE of the
//!   mean in that axis;
//! - CEP: the median radial miss (about the MPI, or about the aim point: the nominal impact);
//!   for a circular normal of σ per axis the radial miss is Rayleigh, so CEP = σ√(2 ln 2) =
//!   1.1774 σ and the 90 % radius σ√(2 ln 10) = 2.1460 σ;
//! - the kσ ellipse: semi-axes k√λᵢ of the sample covariance's eigenvalues λᵢ (nalgebra's
//!   symmetric eigen-decomposition), area π k² √(λ₁λ₂).

use nalgebra::{Matrix2, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// 0.6745: the probable error in units of σ (the normal quantile Φ⁻¹(0.75)).
pub const PE_PER_SIGMA: f64 = 0.674_489_750_196_081_7;

/// Radians per NATO mil (6400 mils per circle).
pub const RAD_PER_MIL: f64 = 2.0 * std::f64::consts::PI / 6400.0;

/// The ellipse of a covariance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ellipse {
    /// Semi-axes of the 1σ ellipse, m.
    pub semi_major_m: f64,
    pub semi_minor_m: f64,
    /// Angle of the major axis from the range axis towards deflection, rad, in (−π/2, π/2].
    pub orientation_rad: f64,
    /// Area of the 1σ ellipse, m² (the kσ ellipse has k² times it).
    pub area_m2: f64,
}

/// Statistics of one pattern of points (range, deflection), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatternStats {
    pub n: usize,
    /// The nominal (aim) point.
    pub nominal_m: [f64; 2],
    /// Mean point of impact.
    pub mpi_m: [f64; 2],
    /// MPI minus the nominal point.
    pub bias_m: [f64; 2],
    pub sigma_range_m: f64,
    pub sigma_deflection_m: f64,
    pub correlation: f64,
    pub pe_range_m: f64,
    pub pe_deflection_m: f64,
    /// Median radial miss about the MPI.
    pub cep_m: f64,
    /// Median radial miss about the aim point (the rigid reference's nominal point).
    pub cep_aim_m: f64,
    /// Radius about the MPI holding 90 % of the points.
    pub r90_m: f64,
    pub ellipse: Ellipse,
}

/// The q-quantile (0 ≤ q ≤ 1) of `v` by the nearest-rank-interpolated definition
/// (R type 7: h = (n−1)q, linear between the neighbouring order statistics). Reorders `v`.
pub fn quantile(v: &mut [f64], q: f64) -> f64 {
    let n = v.len();
    if n == 0 {
        return 0.0;
    }
    let h = (n - 1) as f64 * q;
    let lo = h.floor() as usize;
    let (_, a, rest) = v.select_nth_unstable_by(lo, f64::total_cmp);
    let a = *a;
    if lo + 1 >= n || h == lo as f64 {
        return a;
    }
    let b = rest.iter().copied().fold(f64::INFINITY, f64::min);
    a + (h - lo as f64) * (b - a)
}

/// Mean and sample covariance (n − 1) of points.
pub fn mean_cov(points: &[[f64; 2]]) -> ([f64; 2], Matrix2<f64>) {
    let n = points.len();
    if n == 0 {
        return ([0.0; 2], Matrix2::zeros());
    }
    let mut m = [0.0; 2];
    for p in points {
        m[0] += p[0];
        m[1] += p[1];
    }
    m[0] /= n as f64;
    m[1] /= n as f64;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - m[0], p[1] - m[1]);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let d = (n.max(2) - 1) as f64;
    (m, Matrix2::new(sxx / d, sxy / d, sxy / d, syy / d))
}

/// The 1σ ellipse of a covariance.
pub fn ellipse(cov: &Matrix2<f64>) -> Ellipse {
    let e = SymmetricEigen::new(*cov);
    let (i_max, i_min) = if e.eigenvalues[0] >= e.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let l_max = e.eigenvalues[i_max].max(0.0);
    let l_min = e.eigenvalues[i_min].max(0.0);
    let v = e.eigenvectors.column(i_max);
    let mut angle = v[1].atan2(v[0]);
    if angle > std::f64::consts::FRAC_PI_2 {
        angle -= std::f64::consts::PI;
    } else if angle <= -std::f64::consts::FRAC_PI_2 {
        angle += std::f64::consts::PI;
    }
    if l_max == l_min {
        angle = 0.0;
    }
    Ellipse {
        semi_major_m: l_max.sqrt(),
        semi_minor_m: l_min.sqrt(),
        orientation_rad: angle,
        area_m2: std::f64::consts::PI * (l_max * l_min).sqrt(),
    }
}

/// The q-quantile of the radial distances of `points` from `centre` (q = 0.5: the median).
/// The order statistics are found among the squared distances (√ is monotonic, so they are the
/// same points) and only the two that the quantile interpolates are square-rooted.
pub fn median_radius(points: &[[f64; 2]], centre: [f64; 2], q: f64) -> f64 {
    radius_quantiles(points, centre, &[q])[0]
}

/// [`median_radius`] at every quantile of `qs`, from one set of squared distances (computed in
/// parallel for a large sample: the same values; each selection finds the same order
/// statistic whatever order the previous one left).
pub fn radius_quantiles(points: &[[f64; 2]], centre: [f64; 2], qs: &[f64]) -> Vec<f64> {
    use rayon::prelude::*;
    let mut r2: Vec<f64> = points
        .par_iter()
        .with_min_len(1 << 14)
        .map(|p| {
            let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
            dx * dx + dy * dy
        })
        .collect();
    let n = r2.len();
    qs.iter()
        .map(|&q| {
            if n == 0 {
                return 0.0;
            }
            let h = (n - 1) as f64 * q;
            let lo = h.floor() as usize;
            let (_, a, rest) = r2.select_nth_unstable_by(lo, f64::total_cmp);
            let a = a.sqrt();
            if lo + 1 >= n || h == lo as f64 {
                return a;
            }
            let b = rest.iter().copied().fold(f64::INFINITY, f64::min).sqrt();
            a + (h - lo as f64) * (b - a)
        })
        .collect()
}

impl PatternStats {
    /// The statistics of `points`: the bias about `nominal` (this launcher's perfect-rocket
    /// point), the CEP about the aim `aim` (the rigid reference's nominal point — the
    /// firing-table point both launchers are laid on — so a launcher's mean jump counts).
    pub fn of(points: &[[f64; 2]], nominal: [f64; 2], aim: [f64; 2]) -> PatternStats {
        let (mpi, cov) = mean_cov(points);
        let sr = cov[(0, 0)].sqrt();
        let sd = cov[(1, 1)].sqrt();
        let correlation = if sr > 0.0 && sd > 0.0 {
            (cov[(0, 1)] / (sr * sd)).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        PatternStats {
            n: points.len(),
            nominal_m: nominal,
            mpi_m: mpi,
            bias_m: [mpi[0] - nominal[0], mpi[1] - nominal[1]],
            sigma_range_m: sr,
            sigma_deflection_m: sd,
            correlation,
            pe_range_m: PE_PER_SIGMA * sr,
            pe_deflection_m: PE_PER_SIGMA * sd,
            cep_m: median_radius(points, mpi, 0.5),
            cep_aim_m: median_radius(points, aim, 0.5),
            r90_m: median_radius(points, mpi, 0.9),
            ellipse: ellipse(&cov),
        }
    }
}

/// The statistics a bootstrap interval and an objective are formed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// CEP about the MPI.
    Cep,
    /// CEP about the aim point.
    CepAim,
    SigmaRange,
    SigmaDeflection,
    /// Area of the 1σ ellipse.
    EllipseArea,
}

impl Statistic {
    pub const ALL: [Statistic; 5] = [
        Statistic::Cep,
        Statistic::CepAim,
        Statistic::SigmaRange,
        Statistic::SigmaDeflection,
        Statistic::EllipseArea,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Statistic::Cep => "cep",
            Statistic::CepAim => "cep_aim",
            Statistic::SigmaRange => "sigma_range",
            Statistic::SigmaDeflection => "sigma_deflection",
            Statistic::EllipseArea => "ellipse_area",
        }
    }

    pub fn from_name(s: &str) -> Option<Statistic> {
        Statistic::ALL.into_iter().find(|x| x.name() == s)
    }

    /// The unit of the statistic in metres-based form.
    pub fn unit(self) -> &'static str {
        match self {
            Statistic::EllipseArea => "m2",
            _ => "m",
        }
    }

    /// The statistic of `points` about `nominal`, computed alone (cheaper than
    /// [`PatternStats::of`] inside a bootstrap).
    pub fn of(self, points: &[[f64; 2]], nominal: [f64; 2]) -> f64 {
        match self {
            Statistic::Cep => {
                let (m, _) = mean_cov(points);
                median_radius(points, m, 0.5)
            }
            Statistic::CepAim => median_radius(points, nominal, 0.5),
            Statistic::SigmaRange => mean_cov(points).1[(0, 0)].sqrt(),
            Statistic::SigmaDeflection => mean_cov(points).1[(1, 1)].sqrt(),
            Statistic::EllipseArea => ellipse(&mean_cov(points).1).area_m2,
        }
    }

    /// Every statistic of `points` about `nominal`, in [`Statistic::ALL`] order, with one
    /// mean and covariance (what a bootstrap replicate needs).
    pub fn all(points: &[[f64; 2]], nominal: [f64; 2]) -> [f64; 5] {
        let (m, cov) = mean_cov(points);
        [
            median_radius(points, m, 0.5),
            median_radius(points, nominal, 0.5),
            cov[(0, 0)].sqrt(),
            cov[(1, 1)].sqrt(),
            ellipse(&cov).area_m2,
        ]
    }

    pub fn value(self, s: &PatternStats) -> f64 {
        match self {
            Statistic::Cep => s.cep_m,
            Statistic::CepAim => s.cep_aim_m,
            Statistic::SigmaRange => s.sigma_range_m,
            Statistic::SigmaDeflection => s.sigma_deflection_m,
            Statistic::EllipseArea => s.ellipse.area_m2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::distribution::Distribution;
    use crate::numerics::random::stream;
    use approx::assert_relative_eq;

    #[test]
    fn quantiles_of_small_sets() {
        let mut v = vec![3.0, 1.0, 2.0, 4.0];
        assert_relative_eq!(quantile(&mut v, 0.5), 2.5);
        let mut v = vec![5.0, 1.0, 3.0];
        assert_relative_eq!(quantile(&mut v, 0.5), 3.0);
        assert_relative_eq!(quantile(&mut v, 1.0), 5.0);
        assert_relative_eq!(quantile(&mut v, 0.0), 1.0);
    }

    #[test]
    fn ellipse_of_a_rotated_covariance() {
        // Axes 3 and 1 turned by 30°: Σ = R diag(9, 1) Rᵀ.
        let a = 30f64.to_radians();
        let (s, c) = a.sin_cos();
        let r = Matrix2::new(c, -s, s, c);
        let cov = r * Matrix2::new(9.0, 0.0, 0.0, 1.0) * r.transpose();
        let e = ellipse(&cov);
        assert_relative_eq!(e.semi_major_m, 3.0, epsilon = 1e-12);
        assert_relative_eq!(e.semi_minor_m, 1.0, epsilon = 1e-12);
        assert_relative_eq!(e.orientation_rad, a, epsilon = 1e-12);
        assert_relative_eq!(e.area_m2, 3.0 * std::f64::consts::PI, epsilon = 1e-12);
    }

    #[test]
    fn circular_normal_cep_and_probable_errors() {
        // A circular normal of σ = 10 m: CEP = σ √(2 ln 2) = 1.1774 σ; PE = 0.6745 σ;
        // R90 = σ √(2 ln 10) = 2.1460 σ. n = 20,000: relative standard errors ≈ 0.6–1 %.
        let d = Distribution::Normal { sigma: 10.0 };
        let mut rng = stream(3, 0);
        let pts: Vec<[f64; 2]> = (0..20_000)
            .map(|_| [100.0 + d.sample(&mut rng), -5.0 + d.sample(&mut rng)])
            .collect();
        let s = PatternStats::of(&pts, [100.0, -5.0], [100.0, -5.0]);
        assert_relative_eq!(s.cep_m, 11.774, max_relative = 0.02);
        assert_relative_eq!(s.r90_m, 21.460, max_relative = 0.02);
        assert_relative_eq!(s.pe_range_m, 6.745, max_relative = 0.02);
        assert_relative_eq!(s.pe_deflection_m, 6.745, max_relative = 0.02);
        assert!(s.bias_m[0].abs() < 0.3 && s.bias_m[1].abs() < 0.3);
        assert!(s.correlation.abs() < 0.03);
    }
}

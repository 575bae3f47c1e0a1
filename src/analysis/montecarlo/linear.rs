//! The linear map of the end point over the drawn inputs, per launcher (docs/design.md
//! §1.6.1): the surrogate ŷ = y₀ + J (u − ū) that carries the part of the pattern that is
//! linear in the inputs, and its exact statistics.
//!
//! **Jacobian.** Column k is the central difference (y(ū + h_k e_k) − y(ū − h_k e_k)) / 2h_k
//! with the step h_k equal to the input's own standard deviation √Σ_kk: a secant over the
//! range the draws actually span (a statistical linearisation, exact for a quadratic term,
//! whose even part cancels), far above the integrator's noise (at the bundled tolerance the
//! impact point moves < 0.1 m against an effect of tens of metres per σ). The flights share
//! every other input at its mean (common draws). An input with Σ_kk = 0 has a zero column and
//! costs no flight; so do the launcher's frequency and damping tolerances on the rigid
//! reference, which locks the joints they tune. 2p flights per launcher for p inputs.
//!
//! **Statistics of ŷ.** Its mean is y₀ exactly (E\[u\] = ū). Its covariance is exact: per round
//! j, J_j Σ J_jᵀ, pooled over the rounds of a salvo with the spread of the rounds' y₀ — so σ
//! range, σ deflection, the correlation and the ellipse are closed forms. The CEP (about the
//! MPI and about the aim) and R90 have none for a non-normal ŷ: they come from a reference
//! sample of ŷ on [`REFERENCE_POINTS`] input vectors from 16 independent Owen-scrambled Sobol'
//! scrambles of their own seed (a randomised QMC integral of ŷ's distribution, whose error
//! for these smooth statistics is far below the flown sample's), stored once per problem and
//! shared by every design that has the same inputs.

use nalgebra::Matrix2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::draw::sample_draw;
use super::inputs::{InputKind, InputSpace};
use super::stats::{ellipse, median_radius, radius_quantiles, Ellipse};
use crate::model::dispersion::{DispersionSpec, Sampling};

/// Reference points of ŷ for the statistics without a closed form (2²⁰ ≈ 1.05 × 10⁶), fewer
/// when p × points would pass [`REFERENCE_FLOATS`].
pub const REFERENCE_POINTS: usize = 1 << 20;
/// Most stored reference inputs (f32): 2²⁶, 256 MB.
pub const REFERENCE_FLOATS: usize = 1 << 26;
/// Separates the reference sample's seed from the run's.
const REFERENCE_SALT: u64 = 0x4EF5_A3B1_E000_0001;

/// One launcher's linear map: per round j, y₀_j and the columns ∂y_j/∂u_k.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SideMap {
    /// End point (range, deflection) at the mean inputs, per round, m.
    pub y0_m: Vec<[f64; 2]>,
    /// Per input k, per round j: ∂(range, deflection)/∂u_k, m per unit of u_k.
    pub columns: Vec<Vec<[f64; 2]>>,
    /// Flights the map took.
    pub flights: usize,
}

/// The statistics of ŷ a control variate is corrected towards.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceStats {
    pub mpi_m: [f64; 2],
    pub sigma_range_m: f64,
    pub sigma_deflection_m: f64,
    pub correlation: f64,
    pub ellipse: Ellipse,
    /// From the reference sample.
    pub cep_m: f64,
    pub cep_aim_m: f64,
    pub r90_m: f64,
}

/// Points per parallel chunk of the reference sample.
const REFERENCE_CHUNK: usize = 1024;

/// The reference inputs u − ū, one column of `points` f32 per input (column-major, so that
/// ŷ over the sample is p vectorised multiply-adds).
pub struct ReferenceInputs {
    pub p: usize,
    pub points: usize,
    columns: Vec<Vec<f32>>,
    /// The input space it samples (a design that changes the inputs needs its own).
    space: InputSpace,
}

impl ReferenceInputs {
    /// The reference sample of `space` under `spec`'s seed.
    pub fn new(spec: &DispersionSpec, space: &InputSpace) -> ReferenceInputs {
        let p = space.len().max(1);
        let mut points = REFERENCE_POINTS;
        while points * p > REFERENCE_FLOATS && points > 1 << 16 {
            points /= 2;
        }
        let s = DispersionSpec {
            seed: spec.seed ^ REFERENCE_SALT,
            sampling: Sampling::Sobol { scrambles: 16 },
            ..spec.clone()
        };
        let mean = space.means();
        let q = space.len();
        // Chunks of points in parallel, each written column by column; a column is then its
        // chunks' in order (the same values whatever the thread count).
        let chunks: Vec<Vec<Vec<f32>>> = (0..points.div_ceil(REFERENCE_CHUNK))
            .into_par_iter()
            .map(|c| {
                let lo = c * REFERENCE_CHUNK;
                let hi = (lo + REFERENCE_CHUNK).min(points);
                let mut cols = vec![Vec::with_capacity(hi - lo); q];
                for i in lo..hi {
                    let u = space.values(&sample_draw(&s, i as u64, space.rounds));
                    for ((col, x), m) in cols.iter_mut().zip(&u).zip(&mean) {
                        col.push((x - m) as f32);
                    }
                }
                cols
            })
            .collect();
        let columns = (0..q)
            .map(|k| {
                let mut col = Vec::with_capacity(points);
                for chunk in &chunks {
                    col.extend_from_slice(&chunk[k]);
                }
                col
            })
            .collect();
        ReferenceInputs {
            p: q,
            points,
            columns,
            space: space.clone(),
        }
    }
}

impl ReferenceInputs {
    /// True when this reference samples `space`.
    pub fn fits(&self, space: &InputSpace) -> bool {
        self.space == *space
    }
}

impl SideMap {
    /// ŷ of inputs `u` (means `mean`), per round.
    pub fn predict(&self, u: &[f64], mean: &[f64]) -> Vec<[f64; 2]> {
        let mut y = self.y0_m.clone();
        for ((col, &x), &m) in self.columns.iter().zip(u).zip(mean) {
            let d = x - m;
            if d == 0.0 {
                continue;
            }
            for (yj, cj) in y.iter_mut().zip(col) {
                yj[0] += cj[0] * d;
                yj[1] += cj[1] * d;
            }
        }
        y
    }

    /// Round j's covariance J_j Σ J_jᵀ restricted to the inputs `keep` (all when `None`).
    pub fn round_cov(&self, space: &InputSpace, j: usize, keep: Option<&[usize]>) -> Matrix2<f64> {
        let all: Vec<usize> = (0..space.len()).collect();
        let idx = keep.unwrap_or(&all);
        let mut c = Matrix2::zeros();
        for &a in idx {
            for &b in idx {
                let s = space.cov(a, b);
                if s == 0.0 {
                    continue;
                }
                let (ja, jb) = (self.columns[a][j], self.columns[b][j]);
                for r in 0..2 {
                    for q in 0..2 {
                        c[(r, q)] += ja[r] * s * jb[q];
                    }
                }
            }
        }
        c
    }

    /// The pooled mean and covariance of ŷ over the rounds of a sample.
    pub fn pooled(&self, space: &InputSpace) -> ([f64; 2], Matrix2<f64>) {
        let n = self.y0_m.len().max(1) as f64;
        let mut mu = [0.0; 2];
        for y in &self.y0_m {
            mu[0] += y[0] / n;
            mu[1] += y[1] / n;
        }
        let mut c = Matrix2::zeros();
        for (j, y) in self.y0_m.iter().enumerate() {
            let d = [y[0] - mu[0], y[1] - mu[1]];
            c += self.round_cov(space, j, None) / n;
            for r in 0..2 {
                for q in 0..2 {
                    c[(r, q)] += d[r] * d[q] / n;
                }
            }
        }
        (mu, c)
    }

    /// The statistics of ŷ: closed forms from the covariance, the CEPs and R90 from `refs`.
    pub fn reference(
        &self,
        space: &InputSpace,
        refs: Option<&ReferenceInputs>,
        aim: [f64; 2],
    ) -> ReferenceStats {
        let (mu, cov) = self.pooled(space);
        let (sr, sd) = (cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt());
        let mut out = ReferenceStats {
            mpi_m: mu,
            sigma_range_m: sr,
            sigma_deflection_m: sd,
            correlation: if sr > 0.0 && sd > 0.0 {
                (cov[(0, 1)] / (sr * sd)).clamp(-1.0, 1.0)
            } else {
                0.0
            },
            ellipse: ellipse(&cov),
            cep_m: 0.0,
            cep_aim_m: 0.0,
            r90_m: 0.0,
        };
        if let Some(refs) = refs {
            let pts = self.reference_points(refs);
            let (m, _) = super::stats::mean_cov(&pts);
            let (about_mpi, about_aim) = rayon::join(
                || radius_quantiles(&pts, m, &[0.5, 0.9]),
                || median_radius(&pts, aim, 0.5),
            );
            (out.cep_m, out.r90_m) = (about_mpi[0], about_mpi[1]);
            out.cep_aim_m = about_aim;
        }
        out
    }

    /// ŷ on every reference input, every round (sample-major: the rounds of a point together).
    fn reference_points(&self, refs: &ReferenceInputs) -> Vec<[f64; 2]> {
        let rounds = self.y0_m.len();
        let m = refs.points;
        let mut out = vec![[0.0f64; 2]; m * rounds];
        if rounds == 0 {
            return out;
        }
        // Chunks of points in parallel; within a point the columns in order (the same sums
        // whatever the thread count).
        out.par_chunks_mut(REFERENCE_CHUNK * rounds)
            .enumerate()
            .for_each(|(c, chunk)| {
                let lo = c * REFERENCE_CHUNK;
                let len = chunk.len() / rounds;
                for j in 0..rounds {
                    let (mut a, mut b) = (vec![0f32; len], vec![0f32; len]);
                    for (col, u) in self.columns.iter().zip(&refs.columns) {
                        let (ca, cb) = (col[j][0] as f32, col[j][1] as f32);
                        if ca == 0.0 && cb == 0.0 {
                            continue;
                        }
                        let u = &u[lo..lo + len];
                        for ((x, y), &v) in a.iter_mut().zip(b.iter_mut()).zip(u) {
                            *x += ca * v;
                            *y += cb * v;
                        }
                    }
                    let y0 = self.y0_m[j];
                    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                        chunk[i * rounds + j] = [y0[0] + *x as f64, y0[1] + *y as f64];
                    }
                }
            });
        out
    }
}

/// Whether input `kind` can move the rigid reference (its launcher's joints are locked).
pub fn moves_rigid(kind: InputKind) -> bool {
    !matches!(
        kind,
        InputKind::LauncherFrequency | InputKind::LauncherDamping
    )
}

/// Flies inputs u to the end points of a sample's rounds (or says why it could not).
pub type Fly<'a> = dyn Fn(&[f64]) -> Result<Vec<[f64; 2]>, String> + Sync + 'a;

/// One Jacobian column per round and the flights it took.
type Column = Result<(Vec<[f64; 2]>, usize), JacobianFailure>;

/// A failed Jacobian flight: which input, which side of the mean, why.
#[derive(Clone, Debug, PartialEq)]
pub struct JacobianFailure(pub String);

/// The map of one launcher, `fly(u)` flying inputs u to their end points per round.
pub fn side_map(
    space: &InputSpace,
    rigid: bool,
    fly: &Fly<'_>,
) -> Result<SideMap, JacobianFailure> {
    let mean = space.means();
    let side = if rigid { "rigid" } else { "compliant" };
    let y0 = fly(&mean).map_err(|e| {
        JacobianFailure(format!(
            "the {side} launcher's flight at the mean inputs failed: {e}"
        ))
    })?;
    let cols: Vec<Column> = space
        .inputs
        .par_iter()
        .enumerate()
        .map(|(k, input)| {
            let h = input.std;
            if h == 0.0 || (rigid && !moves_rigid(input.kind)) {
                return Ok((vec![[0.0; 2]; y0.len()], 0));
            }
            let at = |sign: f64| {
                let mut u = mean.clone();
                u[k] += sign * h;
                fly(&u).map_err(|e| {
                    JacobianFailure(format!(
                        "the {side} launcher's Jacobian flight with {} = mean {} σ failed: {e}",
                        input.name,
                        if sign > 0.0 { "+" } else { "−" }
                    ))
                })
            };
            let (p, m) = (at(1.0)?, at(-1.0)?);
            let col: Vec<[f64; 2]> = p
                .iter()
                .zip(&m)
                .map(|(a, b)| [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h)])
                .collect();
            if p.len() != y0.len() || m.len() != y0.len() || col.iter().flatten().any(|x| !x.is_finite()) {
                return Err(JacobianFailure(format!(
                    "the {side} launcher's derivative with respect to {} is not finite (flights at mean ± σ = ± {h:e})",
                    input.name
                )));
            }
            Ok((col, 2))
        })
        .collect();
    let mut columns = Vec::with_capacity(cols.len());
    let mut flights = 1;
    for c in cols {
        let (col, f) = c?;
        columns.push(col);
        flights += f;
    }
    Ok(SideMap {
        y0_m: y0,
        columns,
        flights,
    })
}

/// The linear model of a run: the inputs, both launchers' maps and their reference statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    pub inputs: InputSpace,
    pub compliant: SideMap,
    pub rigid: SideMap,
    pub compliant_reference: ReferenceStats,
    pub rigid_reference: ReferenceStats,
    /// Points of the reference sample (0 when only the closed forms were needed).
    pub reference_points: usize,
    /// The rigid map is the compliant one (the problem's launcher is already rigid).
    #[serde(default)]
    pub rigid_is_compliant: bool,
}

impl LinearModel {
    /// The shapes agree (p inputs, a p × p covariance, p columns of `rounds` rounds on each
    /// side): a model read from a file is checked before use.
    pub fn is_consistent(&self, rounds: usize) -> bool {
        let p = self.inputs.len();
        let side = |m: &SideMap| {
            m.y0_m.len() == rounds
                && m.columns.len() == p
                && m.columns.iter().all(|c| c.len() == rounds)
        };
        self.inputs.covariance.len() == p * p
            && self.inputs.rounds == rounds
            && side(&self.compliant)
            && side(&self.rigid)
    }

    /// The surrogate end points of a draw's inputs `u`, per round: (compliant, rigid).
    pub fn predict(&self, u: &[f64]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let mean = self.inputs.means();
        (
            self.compliant.predict(u, &mean),
            self.rigid.predict(u, &mean),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::imperfection::Imperfection;
    use crate::numerics::distribution::Distribution;

    /// A map that is exactly linear is recovered exactly, and its reference statistics are
    /// the closed forms: ŷ = (3 e + 2 a, −e), e ~ N(0, 1e-3²), a uniform ±1e-3 — σ range
    /// = √(9e-6 + 4/3 e-6), σ deflection 1e-3, and for this near-normal pattern the reference
    /// CEP about the MPI matches a direct sample of the same map within 0.5 %.
    #[test]
    fn an_exactly_linear_map_is_recovered_with_its_statistics() {
        let spec = DispersionSpec {
            elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            azimuth_error_rad: Some(Distribution::Uniform {
                low: -1e-3,
                high: 1e-3,
            }),
            ..DispersionSpec::empty()
        };
        let space = InputSpace::new(&spec, &Imperfection::default(), 1);
        let f = |u: &[f64]| -> Result<Vec<[f64; 2]>, String> {
            Ok(vec![[100.0 + 3.0 * u[0] + 2.0 * u[1], -u[0]]])
        };
        let m = side_map(&space, false, &f).unwrap();
        assert!((m.columns[0][0][0] - 3.0).abs() < 1e-9 && (m.columns[1][0][0] - 2.0).abs() < 1e-9);
        assert_eq!(m.flights, 5);
        let refs = ReferenceInputs::new(&spec, &space);
        assert_eq!(refs.points, REFERENCE_POINTS);
        let r = m.reference(&space, Some(&refs), [100.0, 0.0]);
        let sr = (9e-6f64 + 4.0 / 3.0 * 1e-6).sqrt();
        assert!((r.sigma_range_m - sr).abs() < 1e-12 * sr.max(1.0));
        assert!((r.sigma_deflection_m - 1e-3).abs() < 1e-12);
        let mut rng = crate::numerics::random::stream(4, 0);
        let pts: Vec<[f64; 2]> = (0..400_000)
            .map(|_| {
                let e = Distribution::Normal { sigma: 1e-3 }.sample(&mut rng);
                let a = Distribution::Uniform {
                    low: -1e-3,
                    high: 1e-3,
                }
                .sample(&mut rng);
                [100.0 + 3.0 * e + 2.0 * a, -e]
            })
            .collect();
        let (mu, _) = super::super::stats::mean_cov(&pts);
        let direct = median_radius(&pts, mu, 0.5);
        assert!(
            (r.cep_m / direct - 1.0).abs() < 5e-3,
            "{} vs {direct}",
            r.cep_m
        );
    }
}

//! Robustness over the direction of the rocket's imperfections.
//!
//! The rocket's imperfections are body-fixed: turning the rocket by β about its axis before it
//! is loaded turns the misalignment (α_y, α_z), the thrust-line offset and the principal-axis
//! tilt (μ₂, μ₃) together (Cochran 1980 Figs. 18–19 vary this direction). To first order the
//! deviation is linear in the imperfection, d(β) ≈ cos β d(0) + sin β d(π/2), so the mean square
//! over a uniform β is (|d(0)|² + |d(π/2)|²)/2 (docs/design.md §1): two flights instead of many.
//! Gravity and nonlinearity make this approximate; [`robust`] reports both and their discrepancy.

use rayon::prelude::*;
use serde::Serialize;

use std::str::FromStr;

use super::deviation::Deviation;
use super::measure::{Measure, UnknownName};
use crate::model::imperfection::Imperfection;
use crate::sim::{PointSummary, SimError, Simulator, Summary};

/// The flights of the imperfection turned through `n` directions: the nominal rocket first,
/// then the file's imperfection turned by β = k·2π/n, k = 0 … n − 1 (its parts together).
pub fn turned_flights(sim: &Simulator, n: usize) -> Result<Vec<Summary>, SimError> {
    let base = sim.scenario().rocket.imperfection;
    let mut out = vec![sim.nominal().run(false)?.summary];
    let turned: Vec<Result<Summary, SimError>> = (0..n)
        .into_par_iter()
        .map(|k| {
            let mut s = sim.scenario().clone();
            s.rocket.imperfection =
                rotated(&base, 2.0 * std::f64::consts::PI * k as f64 / n as f64);
            sim.with_scenario(s).run(false).map(|t| t.summary)
        })
        .collect();
    for t in turned {
        out.push(t?);
    }
    Ok(out)
}

/// Each plane's RMS deviation over the imperfection direction, from [`turned_flights`]: what
/// one plane of the direction-robust measure is made of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PlaneRms {
    pub directions: usize,
    pub psi_w_rad: f64,
    pub gamma_rad: f64,
    pub y_m: f64,
    pub z_m: f64,
    /// Along and across the launch azimuth, m.
    pub range_m: f64,
    pub deflection_m: f64,
}

impl PlaneRms {
    /// RMS over `n` directions, each deviation from the nominal rocket's end point.
    pub fn over(sim: &Simulator, n: usize) -> Result<PlaneRms, SimError> {
        let flights = turned_flights(sim, n)?;
        let az = sim.scenario().launch.azimuth_rad;
        let mut sq = [0.0f64; 6];
        for f in &flights[1..] {
            let d = Deviation::between(&f.end, &flights[0].end, az);
            for (s, v) in sq.iter_mut().zip([
                d.d_psi_w_rad,
                d.d_gamma_rad,
                d.d_y_m,
                d.d_z_m,
                d.d_range_m,
                d.d_deflection_m,
            ]) {
                *s += v * v;
            }
        }
        let rms = sq.map(|s| (s / n.max(1) as f64).sqrt());
        Ok(PlaneRms {
            directions: n,
            psi_w_rad: rms[0],
            gamma_rad: rms[1],
            y_m: rms[2],
            z_m: rms[3],
            range_m: rms[4],
            deflection_m: rms[5],
        })
    }
}

/// Robustness over the imperfection direction: the file's direction as it is (`None`), the
/// two-flight RMS over a uniform direction (`Shortcut`), or direct sampling (`Sampled`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Robust {
    #[default]
    None,
    Shortcut,
    Sampled,
}

impl Robust {
    pub fn name(&self) -> &'static str {
        match self {
            Robust::None => "none",
            Robust::Shortcut => "shortcut",
            Robust::Sampled => "sampled",
        }
    }
}

impl FromStr for Robust {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Robust, UnknownName> {
        match s {
            "none" => Ok(Robust::None),
            "shortcut" => Ok(Robust::Shortcut),
            "sampled" => Ok(Robust::Sampled),
            other => Err(UnknownName(format!(
                "'{other}' is not allowed (allowed: \"none\", \"shortcut\", \"sampled\")"
            ))),
        }
    }
}

impl serde::Serialize for Robust {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The imperfection pattern turned by β about the body x-axis. Transverse body vectors turn as
/// (y, z) → (c y − s z, s y + c z); the thrust direction's transverse part is (α_z, −α_y) and
/// the principal axis's is (μ₃, −μ₂), so both pairs turn as (α_y, α_z) → (c α_y − s α_z,
/// s α_y + c α_z). With α_z = 0 at β = 0 this is α_y = |α| cos β, α_z = |α| sin β.
pub fn rotated(im: &Imperfection, beta: f64) -> Imperfection {
    let (s, c) = beta.sin_cos();
    Imperfection {
        alpha_y: c * im.alpha_y - s * im.alpha_z,
        alpha_z: s * im.alpha_y + c * im.alpha_z,
        offset_y: c * im.offset_y - s * im.offset_z,
        offset_z: s * im.offset_y + c * im.offset_z,
        mu2: c * im.mu2 - s * im.mu3,
        mu3: s * im.mu2 + c * im.mu3,
        cg_offset_y: c * im.cg_offset_y - s * im.cg_offset_z,
        cg_offset_z: s * im.cg_offset_y + c * im.cg_offset_z,
    }
}

/// The RMS of a measure over a uniform imperfection direction, by both methods.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustMeasure {
    pub measure: Measure,
    /// √((|d(0)|² + |d(π/2)|²)/2).
    pub shortcut: f64,
    /// √(mean over N equally spaced β of |d(β)|²) — exact for any deviation that is a
    /// trigonometric polynomial of degree < N/2 in β.
    pub sampled: f64,
    pub directions: usize,
    /// shortcut / sampled − 1.
    pub discrepancy: f64,
    /// β (rad) and the deviation at each sampled direction.
    pub samples: Vec<(f64, Deviation)>,
}

fn flight_at(sim: &Simulator, beta: f64) -> Result<PointSummary, SimError> {
    let mut s = sim.scenario().clone();
    s.rocket.imperfection = rotated(&s.rocket.imperfection, beta);
    Ok(sim.with_scenario(s).run(false)?.summary.end)
}

/// Deviations at directions β_k = 2πk/N (N ≥ 4, a multiple of 4 so that β = 0 and π/2 are
/// among them and the shortcut reuses those flights). One nominal flight serves all.
pub fn robust(
    sim: &Simulator,
    measure: Measure,
    directions: usize,
) -> Result<RobustMeasure, SimError> {
    let n = directions.max(4).div_ceil(4) * 4;
    let nominal = sim.nominal().run(false)?.summary.end;
    let samples: Vec<(f64, Deviation)> = (0..n)
        .into_par_iter()
        .map(|k| {
            let beta = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            flight_at(sim, beta).map(|p| {
                (
                    beta,
                    Deviation::between(&p, &nominal, sim.scenario().launch.azimuth_rad),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let sq = |d: &Deviation| {
        let v = measure.vector(d);
        v[0] * v[0] + v[1] * v[1]
    };
    let sampled = (samples.iter().map(|(_, d)| sq(d)).sum::<f64>() / n as f64).sqrt();
    let shortcut = (0.5 * (sq(&samples[0].1) + sq(&samples[n / 4].1))).sqrt();
    Ok(RobustMeasure {
        measure,
        shortcut,
        sampled,
        directions: n,
        discrepancy: shortcut / sampled - 1.0,
        samples,
    })
}

/// The two-flight shortcut alone (the optimizer's objective): flights at β = 0 and π/2.
pub fn shortcut_rms(sim: &Simulator, measure: Measure) -> Result<f64, SimError> {
    let nominal = sim.nominal().run(false)?.summary.end;
    let d0 = Deviation::between(
        &flight_at(sim, 0.0)?,
        &nominal,
        sim.scenario().launch.azimuth_rad,
    );
    let d90 = Deviation::between(
        &flight_at(sim, std::f64::consts::FRAC_PI_2)?,
        &nominal,
        sim.scenario().launch.azimuth_rad,
    );
    let sq = |d: &Deviation| {
        let v = measure.vector(d);
        v[0] * v[0] + v[1] * v[1]
    };
    Ok((0.5 * (sq(&d0) + sq(&d90))).sqrt())
}

/// The thrust imperfections (misalignment and offset) and the dynamic imbalance of a rocket,
/// separated. They come from different manufacturing steps, so their directions are
/// independent.
pub fn split(im: &Imperfection) -> (Imperfection, Imperfection) {
    (
        Imperfection {
            mu2: 0.0,
            mu3: 0.0,
            ..*im
        },
        Imperfection {
            mu2: im.mu2,
            mu3: im.mu3,
            ..Imperfection::default()
        },
    )
}

/// True when the rocket has both a thrust imperfection and a dynamic imbalance.
pub fn has_independent_parts(im: &Imperfection) -> bool {
    let (t, m) = split(im);
    !t.is_zero() && !m.is_zero()
}

fn flight_with(sim: &Simulator, im: Imperfection) -> Result<Summary, SimError> {
    let mut s = sim.scenario().clone();
    s.rocket.imperfection = im;
    Ok(sim.with_scenario(s).run(false)?.summary)
}

/// RMS of a measure over *independent* uniform directions of the thrust imperfection and of the
/// dynamic imbalance. To first order d(β₁, β₂) = d_T(β₁) + d_M(β₂), each part a rotation of its
/// two-flight basis, and the cross terms average out, so
///   mean square = (|d_T(0)|² + |d_T(π/2)|² + |d_M(0)|² + |d_M(π/2)|²) / 2:
/// four flights (plus the nominal). Returns the RMS and the summaries of the flights flown.
pub fn independent_shortcut(
    sim: &Simulator,
    measure: Measure,
    nominal: &Summary,
) -> Result<(f64, Vec<Summary>), SimError> {
    let (t, m) = split(&sim.scenario().rocket.imperfection);
    let sq = |d: &Deviation| {
        let v = measure.vector(d);
        v[0] * v[0] + v[1] * v[1]
    };
    let mut total = 0.0;
    let mut flights = Vec::new();
    for part in [t, m] {
        for beta in [0.0, std::f64::consts::FRAC_PI_2] {
            let s = flight_with(sim, rotated(&part, beta))?;
            total += sq(&Deviation::between(
                &s.end,
                &nominal.end,
                sim.scenario().launch.azimuth_rad,
            ));
            flights.push(s);
        }
    }
    Ok(((0.5 * total).sqrt(), flights))
}

/// Direct sampling of the same RMS on an n × n grid of the two directions.
pub fn independent_sampled(
    sim: &Simulator,
    measure: Measure,
    n: usize,
    nominal: &Summary,
) -> Result<f64, SimError> {
    let (t, m) = split(&sim.scenario().rocket.imperfection);
    let n = n.max(4);
    let pairs: Vec<(f64, f64)> = (0..n * n)
        .map(|k| {
            let step = 2.0 * std::f64::consts::PI / n as f64;
            ((k / n) as f64 * step, (k % n) as f64 * step)
        })
        .collect();
    let sqs: Vec<f64> = pairs
        .par_iter()
        .map(|&(b1, b2)| {
            let a = rotated(&t, b1);
            let b = rotated(&m, b2);
            let im = Imperfection {
                mu2: b.mu2,
                mu3: b.mu3,
                ..a
            };
            flight_with(sim, im).map(|s| {
                let v = measure.vector(&Deviation::between(
                    &s.end,
                    &nominal.end,
                    sim.scenario().launch.azimuth_rad,
                ));
                v[0] * v[0] + v[1] * v[1]
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((sqs.iter().sum::<f64>() / sqs.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_turns_the_pattern_rigidly() {
        let im = Imperfection {
            alpha_y: 0.01,
            alpha_z: 0.0,
            offset_y: 0.001,
            offset_z: 0.002,
            mu2: 0.003,
            mu3: -0.001,
            cg_offset_y: 0.004,
            cg_offset_z: 0.0,
        };
        let r = rotated(&im, std::f64::consts::FRAC_PI_2);
        assert!(r.cg_offset_y.abs() < 1e-18 && (r.cg_offset_z - 0.004).abs() < 1e-18);
        assert!(r.alpha_y.abs() < 1e-18 && (r.alpha_z - 0.01).abs() < 1e-18);
        let back = rotated(&r, -std::f64::consts::FRAC_PI_2);
        assert!((back.offset_y - im.offset_y).abs() < 1e-18 && (back.mu3 - im.mu3).abs() < 1e-18);
        // Magnitudes are preserved.
        let r = rotated(&im, 0.7);
        assert!((r.alpha_y.hypot(r.alpha_z) - 0.01).abs() < 1e-15);
        assert!((r.mu2.hypot(r.mu3) - im.mu2.hypot(im.mu3)).abs() < 1e-15);
    }
}

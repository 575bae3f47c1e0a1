//! Parameter sweeps over any numeric problem key — with the launcher frequency as the key this is
//! Cochran's "nonlinear frequency response" (1980, §4.1: deviations at a fixed time after burnout
//! vs the unloaded launcher frequency). Points run in parallel (rayon); results are collected in
//! input order, so the output is identical whatever the thread count.

use rayon::prelude::*;
use serde::Serialize;

use super::deviation::{deviation, Deviation, Measure};
use super::direction::{robust as sampled_rms, shortcut_rms};
use crate::problem::{ProblemDoc, ProblemError, Robust};
use crate::sim::trajectory::{SimError, Simulator};

#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error("{0}")]
    Problem(#[from] ProblemError),
    #[error("{param} = {value}: {source}")]
    Point {
        param: String,
        value: f64,
        source: SimError,
    },
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Settings(String),
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepPoint {
    pub value: f64,
    pub d_psi_w_rad: f64,
    pub d_gamma_rad: f64,
    pub d_x_m: f64,
    pub d_y_m: f64,
    pub d_z_m: f64,
    /// The selected measure with this point's launcher over the same with the rigid launcher.
    pub ratio: f64,
    /// The rigid-launcher deviation for this point (differs from the top-level one only when the
    /// swept key changes the rocket, the rail or the environment).
    pub rigid: Deviation,
    /// With a robust measure: the RMS over the imperfection direction, compliant and rigid
    /// (the ratio is then rms / rigid_rms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_rms: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sweep {
    pub param: String,
    pub measure: Measure,
    /// "none", "shortcut" or "sampled".
    pub robust: &'static str,
    /// Rigid-launcher deviation of the unswept problem.
    pub rigid: Deviation,
    pub points: Vec<SweepPoint>,
}

/// Values from `from` to `to` inclusive in steps of `step` (counted, not accumulated, so the
/// grid is exact to rounding of from + k·step).
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, AnalysisError> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || step <= 0.0 || to < from {
        return Err(AnalysisError::Settings(format!(
            "sweep grid --from {from} --to {to} --step {step}: need finite from ≤ to and step > 0"
        )));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    if n > 1_000_000 {
        return Err(AnalysisError::Settings(format!(
            "sweep grid has {} points (at most 1,000,000)",
            n + 1
        )));
    }
    Ok((0..=n).map(|k| from + k as f64 * step).collect())
}

/// Sweep `param` over `values`. `progress` is called once per finished point (from any thread).
pub fn sweep(
    doc: &ProblemDoc,
    param: &str,
    values: &[f64],
    measure: Measure,
    robust: Robust,
    directions: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, AnalysisError> {
    let rms = |sim: &Simulator| -> Result<Option<f64>, SimError> {
        match robust {
            Robust::None => Ok(None),
            Robust::Shortcut => shortcut_rms(sim, measure).map(Some),
            Robust::Sampled => sampled_rms(sim, measure, directions).map(|r| Some(r.sampled)),
        }
    };
    let base = Simulator::new(doc.validate()?.system)?;
    let base_rigid = deviation(&base.rigid())?;
    let base_rigid_rms = rms(&base.rigid())?;
    // Validate every point before flying any: a bad value fails the sweep up front.
    let systems: Vec<_> = values
        .iter()
        .map(|&v| {
            doc.with(param, v)
                .and_then(|d| d.validate())
                .map(|p| p.system)
        })
        .collect::<Result<_, _>>()?;
    let base_rail_ref = base.system().nominal().rigid();
    let base_rigid_sys = base.system().rigid();
    let points = values
        .par_iter()
        .zip(systems.par_iter())
        .map(|(&value, sys)| {
            let fail = |source| AnalysisError::Point {
                param: param.to_string(),
                value,
                source,
            };
            // The rail is solved on the nominal rocket and rigid launcher: reuse it when the
            // swept key does not touch either (e.g. a launcher frequency).
            let sim = if sys.nominal().rigid() == base_rail_ref {
                base.with_system(sys.clone())
            } else {
                Simulator::new(sys.clone()).map_err(fail)?
            };
            let compliant = deviation(&sim).map_err(fail)?;
            let (rigid, rigid_rms) = if sys.rigid() == base_rigid_sys {
                (base_rigid, base_rigid_rms)
            } else {
                (
                    deviation(&sim.rigid()).map_err(fail)?,
                    rms(&sim.rigid()).map_err(fail)?,
                )
            };
            let point_rms = rms(&sim).map_err(fail)?;
            let ratio = match (point_rms, rigid_rms) {
                (Some(a), Some(b)) => a / b,
                _ => measure.value(&compliant) / measure.value(&rigid),
            };
            progress();
            Ok(SweepPoint {
                value,
                d_psi_w_rad: compliant.d_psi_w_rad,
                d_gamma_rad: compliant.d_gamma_rad,
                d_x_m: compliant.d_x_m,
                d_y_m: compliant.d_y_m,
                d_z_m: compliant.d_z_m,
                ratio,
                rigid,
                rms: point_rms,
                rigid_rms,
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    Ok(Sweep {
        param: param.to_string(),
        measure,
        robust: match robust {
            Robust::None => "none",
            Robust::Shortcut => "shortcut",
            Robust::Sampled => "sampled",
        },
        rigid: base_rigid,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_inclusive_and_counted() {
        let g = grid(5.0, 50.0, 0.5).unwrap();
        assert_eq!(g.len(), 91);
        assert_eq!(g[0], 5.0);
        assert_eq!(*g.last().unwrap(), 50.0);
        assert!(grid(1.0, 0.0, 0.1).is_err());
        assert!(grid(0.0, 1.0, 0.0).is_err());
        assert!(grid(0.0, f64::NAN, 0.1).is_err());
    }

    /// The reuse of the rail and of the rigid baseline above relies on `System::rigid()` not
    /// depending on the launcher's springs (a locked axis carries no spring data) and on the
    /// springs of a locked launcher never entering a flight: a freshly built simulator's
    /// rigid-launcher deviation is then bit-identical whatever the frequency or damping.
    #[test]
    fn locked_springs_do_not_change_the_rigid_launcher() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/problems/cochran1980_nontipoff.toml"
        );
        let doc = ProblemDoc::load(std::path::Path::new(path)).unwrap();
        let base = Simulator::new(doc.validate().unwrap().system).unwrap();
        let base_rigid = deviation(&base.rigid()).unwrap();
        for (key, v) in [
            ("launcher.frequency_hz", 7.0),
            ("launcher.frequency_hz", 49.5),
            ("launcher.damping_ratio", 0.35),
        ] {
            let sys = doc.with(key, v).unwrap().validate().unwrap().system;
            assert_eq!(sys.rigid(), base.system().rigid(), "{key} = {v}");
            let fresh = Simulator::new(sys).unwrap();
            assert_eq!(
                deviation(&fresh.rigid()).unwrap(),
                base_rigid,
                "{key} = {v}"
            );
        }
        // A key the rigid launcher does feel keeps its own baseline.
        let sys = doc
            .with("imperfections.thrust_misalignment_y_rad", 0.005)
            .unwrap()
            .validate()
            .unwrap()
            .system;
        assert_ne!(sys.rigid(), base.system().rigid());
        assert_eq!(
            sys.nominal().rigid(),
            base.system().nominal().rigid(),
            "the nominal rocket (and so the rail) does not depend on the misalignment"
        );
    }
}

//! Ideal launch conditions (Cochran 1980 §2.4): the smallest change of the rocket's state at EOG
//! that nulls the final flight-path deviations, from the linearised free-flight map, as a QP
//! solved by clarabel:
//!
//!   min Σ (Δs_i / σ_i)²   s.t.   J_{ψ_w,γ} Δs = −d_rigid,   |Δs_i| ≤ 100 σ_i,
//!
//! with Δs = (aim pitch, aim yaw, pitch rate, yaw rate, v_y, v_z) in the unloaded launch frame and
//! σ the typical scales below. Solved three ways — all inputs, aim change only, rate only — so the
//! user sees whether a design works by aim change (Cochran's low band) or by rate (high band).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::AnalysisError;
use crate::analysis::linear::{explain, launch_map, INPUTS};
use crate::numerics::qp::{solve as solve_qp, Qp, QpStatus};
use crate::sim::Simulator;

/// Typical magnitudes of the launch-condition inputs (1 mrad, 10 mrad/s, 0.1 m/s).
pub const SCALES: [f64; 6] = [1e-3, 1e-3, 1e-2, 1e-2, 0.1, 0.1];

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IdealSolution {
    /// Which inputs may change.
    pub allowed: &'static str,
    /// Δs; omitted when the restricted problem is infeasible within the bounds (its status
    /// says why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta: Option<[f64; 6]>,
    pub status: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IdealLaunch {
    pub inputs: [&'static str; 6],
    /// The rigid-launcher ("rocket-only") deviations to null: (Δψ_w, Δγ), rad.
    pub rigid_deviation: [f64; 2],
    pub solutions: Vec<IdealSolution>,
    /// What this design's launcher delivers at EOG relative to the rigid launcher.
    pub delivered: [f64; 6],
    /// Deviations (Δψ_w, Δγ) the linear map predicts for the delivered change, and simulated.
    pub predicted: [f64; 2],
    pub simulated: [f64; 2],
}

/// Minimum weighted-norm Δs with J Δs = b over the allowed inputs.
pub fn min_norm_change(
    j: &[[f64; 6]; 2],
    b: [f64; 2],
    allowed: &[usize],
) -> Result<(Option<[f64; 6]>, String), AnalysisError> {
    let n = allowed.len();
    let mut qp = Qp::new(n);
    // Variables are scaled inputs z_k = Δs_i / σ_i: objective ½·2‖z‖², bounds |z| ≤ 100.
    qp.p = DMatrix::identity(n, n) * 2.0;
    qp.a_eq = DMatrix::from_fn(2, n, |r, c| j[r][allowed[c]] * SCALES[allowed[c]]);
    qp.b_eq = DVector::from_vec(b.to_vec());
    qp.lower = DVector::from_element(n, -100.0);
    qp.upper = DVector::from_element(n, 100.0);
    let sol = solve_qp(&qp)?;
    match sol.status {
        QpStatus::Solved | QpStatus::AlmostSolved => {
            let mut d = [0.0; 6];
            for (c, &i) in allowed.iter().enumerate() {
                d[i] = sol.x[c] * SCALES[i];
            }
            Ok((Some(d), format!("{:?}", sol.status)))
        }
        other => Ok((None, format!("{other:?}"))),
    }
}

pub fn ideal_launch(sim: &Simulator) -> Result<IdealLaunch, AnalysisError> {
    let map = launch_map(sim)?;
    let ex = explain(sim, &map)?;
    let j = [map.jacobian[3], map.jacobian[4]];
    let b = [-ex.rigid[3], -ex.rigid[4]];
    let mut solutions = Vec::new();
    for (allowed, idx) in [
        ("all", vec![0, 1, 2, 3, 4, 5]),
        ("aim change only", vec![0, 1]),
        ("rate only", vec![2, 3]),
    ] {
        let (delta, status) = min_norm_change(&j, b, &idx)?;
        solutions.push(IdealSolution {
            allowed,
            delta,
            status,
        });
    }
    Ok(IdealLaunch {
        inputs: INPUTS,
        rigid_deviation: [ex.rigid[3], ex.rigid[4]],
        solutions,
        delivered: ex.eog_change,
        predicted: [ex.predicted[3], ex.predicted[4]],
        simulated: [ex.simulated[3], ex.simulated[4]],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With J = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]] (aim only acts) the minimum-norm
    /// change is the aim that cancels b exactly, and nothing else moves.
    #[test]
    fn nulls_with_the_minimum_weighted_change() {
        let j = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let (d, _) = min_norm_change(&j, [0.02, -0.01], &[0, 1, 2, 3, 4, 5]).unwrap();
        let d = d.unwrap();
        assert!((d[0] - 0.02).abs() < 1e-8 && (d[1] + 0.01).abs() < 1e-8);
        assert!(d[2..].iter().all(|v| v.abs() < 1e-9));
        // Two inputs acting on one output share the correction in proportion to σ²·J
        // (minimum-norm solution z = Aᵀ(AAᵀ)⁻¹b in scaled units).
        let j = [
            [1.0, 0.0, 0.5, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let (d, _) = min_norm_change(&j, [0.01, 0.0], &[0, 1, 2, 3, 4, 5]).unwrap();
        let d = d.unwrap();
        let (a0, a2) = (1.0 * SCALES[0], 0.5 * SCALES[2]);
        let z0 = a0 * 0.01 / (a0 * a0 + a2 * a2);
        let z2 = a2 * 0.01 / (a0 * a0 + a2 * a2);
        assert!((d[0] - z0 * SCALES[0]).abs() < 1e-8 && (d[2] - z2 * SCALES[2]).abs() < 1e-8);
        // Rate-only cannot act on an output only aim reaches: infeasible.
        let j = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let (d, _) = min_norm_change(&j, [0.01, 0.0], &[2, 3]).unwrap();
        assert!(d.is_none());
    }
}

//! The error budget of a run (docs/design.md §1.6.1): each dispersion source's share of σ²
//! in range and in deflection, for the compliant launcher and the rigid reference side by side.
//!
//! Source s's linear share is Σ_{a,b ∈ s} J_a Σ_ab J_bᵀ, averaged over the rounds of a sample
//! (its inputs' block of the exact covariance through the linear map); inputs of different
//! sources are independent except a round's imperfection pairs turned by one uniform roll,
//! whose cross terms are a row of their own; the rounds' nominal offsets about their mean
//! point (a salvo's tubes) are another. The non-linear remainder is what the linear rows do
//! not explain: the run's estimate of σ² minus the surrogate's exact σ² — with the control
//! variate, (σ(y) − σ(ŷ) + σ_ref)² − σ_ref², which is the residual y − ŷ's contribution.

use serde::{Deserialize, Serialize};

use super::inputs::InputSpace;
use super::linear::SideMap;

/// One row: the variance it adds in range and in deflection, m², each launcher.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BudgetRow {
    pub source: String,
    pub compliant_var_m2: [f64; 2],
    pub rigid_var_m2: [f64; 2],
}

/// The budget: rows, then the totals they are shares of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Budget {
    pub rows: Vec<BudgetRow>,
    /// The run's σ² (range, deflection), each launcher.
    pub compliant_total_m2: [f64; 2],
    pub rigid_total_m2: [f64; 2],
    /// Sources that move neither end point (a zero column of J on both launchers).
    pub no_effect: Vec<String>,
}

/// Name of the cross-term row.
pub const CROSS_ROW: &str = "imperfection pairs turned by one roll (cross terms)";
/// Name of the salvo-offset row.
pub const OFFSETS_ROW: &str = "rounds' nominal offsets about their mean point";
/// Name of the remainder row.
pub const REMAINDER_ROW: &str = "non-linear remainder";

fn rows_of(space: &InputSpace, map: &SideMap) -> (Vec<(String, [f64; 2])>, [f64; 2]) {
    let rounds = map.y0_m.len().max(1);
    let mut out = Vec::new();
    let mut sum = [0.0; 2];
    for s in space.sources() {
        let idx: Vec<usize> = (0..space.len())
            .filter(|&k| space.inputs[k].source == s)
            .collect();
        let mut v = [0.0; 2];
        for j in 0..rounds {
            let c = map.round_cov(space, j, Some(&idx));
            v[0] += c[(0, 0)] / rounds as f64;
            v[1] += c[(1, 1)] / rounds as f64;
        }
        sum[0] += v[0];
        sum[1] += v[1];
        out.push((s, v));
    }
    (out, sum)
}

impl Budget {
    /// The budget of both maps against the run's estimated σ's (range, deflection).
    pub fn of(
        space: &InputSpace,
        compliant: &SideMap,
        rigid: &SideMap,
        compliant_sigma_m: [f64; 2],
        rigid_sigma_m: [f64; 2],
    ) -> Budget {
        let (cr, csum) = rows_of(space, compliant);
        let (rr, rsum) = rows_of(space, rigid);
        let mut rows: Vec<BudgetRow> = cr
            .into_iter()
            .zip(rr)
            .map(|((s, c), (_, r))| BudgetRow {
                source: s,
                compliant_var_m2: c,
                rigid_var_m2: r,
            })
            .collect();
        let no_effect = rows
            .iter()
            .filter(|r| r.compliant_var_m2 == [0.0; 2] && r.rigid_var_m2 == [0.0; 2])
            .map(|r| r.source.clone())
            .collect();
        // What the pooled exact covariance holds beyond the per-source blocks.
        let extra = |m: &SideMap, sum: [f64; 2]| -> ([f64; 2], [f64; 2]) {
            let (_, total) = m.pooled(space);
            let rounds = m.y0_m.len().max(1) as f64;
            let mut within = [0.0; 2];
            for j in 0..m.y0_m.len() {
                let c = m.round_cov(space, j, None);
                within[0] += c[(0, 0)] / rounds;
                within[1] += c[(1, 1)] / rounds;
            }
            (
                [within[0] - sum[0], within[1] - sum[1]],
                [total[(0, 0)] - within[0], total[(1, 1)] - within[1]],
            )
        };
        let (c_cross, c_off) = extra(compliant, csum);
        let (r_cross, r_off) = extra(rigid, rsum);
        let tiny = |a: [f64; 2], b: [f64; 2], scale: f64| {
            a.iter()
                .chain(&b)
                .all(|x| x.abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE))
        };
        let scale = csum[0] + csum[1] + rsum[0] + rsum[1];
        if !tiny(c_cross, r_cross, scale) {
            rows.push(BudgetRow {
                source: CROSS_ROW.into(),
                compliant_var_m2: c_cross,
                rigid_var_m2: r_cross,
            });
        }
        if !tiny(c_off, r_off, scale) {
            rows.push(BudgetRow {
                source: OFFSETS_ROW.into(),
                compliant_var_m2: c_off,
                rigid_var_m2: r_off,
            });
        }
        let linear = |rows: &[BudgetRow], c: bool| -> [f64; 2] {
            let mut s = [0.0; 2];
            for r in rows {
                let v = if c {
                    r.compliant_var_m2
                } else {
                    r.rigid_var_m2
                };
                s[0] += v[0];
                s[1] += v[1];
            }
            s
        };
        let (cl, rl) = (linear(&rows, true), linear(&rows, false));
        let sq = |s: [f64; 2]| [s[0] * s[0], s[1] * s[1]];
        let (ct, rt) = (sq(compliant_sigma_m), sq(rigid_sigma_m));
        rows.push(BudgetRow {
            source: REMAINDER_ROW.into(),
            compliant_var_m2: [ct[0] - cl[0], ct[1] - cl[1]],
            rigid_var_m2: [rt[0] - rl[0], rt[1] - rl[1]],
        });
        Budget {
            rows,
            compliant_total_m2: ct,
            rigid_total_m2: rt,
            no_effect,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dispersion::DispersionSpec;
    use crate::model::imperfection::Imperfection;
    use crate::numerics::distribution::Distribution;

    /// Two inputs by hand: elevation error σ = 1 mrad with ∂y/∂e = (2000, 100) m/rad and drag
    /// uniform ±3 % (σ² = 0.06²/12 = 3e-4) with ∂y/∂d = (−500, 0) m. Range: 2000² × 1e-6 =
    /// 4 m² and 500² × 3e-4 = 75 m²; deflection 0.01 m² and 0. Against σ = (9, 0.2) m the
    /// remainder is 81 − 79 = 2 m² in range and 0.04 − 0.01 = 0.03 m² in deflection. The rigid
    /// map has the elevation column only, so its drag row is zero.
    #[test]
    fn a_two_input_budget_by_hand() {
        let spec = DispersionSpec {
            elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            drag_scale: Some(Distribution::Uniform {
                low: -0.03,
                high: 0.03,
            }),
            ..DispersionSpec::empty()
        };
        let space = InputSpace::new(&spec, &Imperfection::default(), 1);
        assert_eq!(space.len(), 2);
        let map = |drag: f64| SideMap {
            y0_m: vec![[10_000.0, 0.0]],
            columns: vec![vec![[2000.0, 100.0]], vec![[drag, 0.0]]],
            flights: 5,
        };
        let b = Budget::of(&space, &map(-500.0), &map(0.0), [9.0, 0.2], [2.0, 0.1]);
        let row = |s: &str| b.rows.iter().find(|r| r.source == s).unwrap();
        let e = row("elevation_error_rad");
        assert!(
            (e.compliant_var_m2[0] - 4.0).abs() < 1e-9
                && (e.compliant_var_m2[1] - 0.01).abs() < 1e-12
        );
        let d = row("drag_scale");
        assert!((d.compliant_var_m2[0] - 75.0).abs() < 1e-9 && d.compliant_var_m2[1] == 0.0);
        assert_eq!(d.rigid_var_m2, [0.0, 0.0]);
        let rem = row(REMAINDER_ROW);
        assert!((rem.compliant_var_m2[0] - 2.0).abs() < 1e-9, "{rem:?}");
        assert!((rem.compliant_var_m2[1] - 0.03).abs() < 1e-12, "{rem:?}");
        assert!((rem.rigid_var_m2[0] - 0.0).abs() < 1e-9, "{rem:?}");
        assert_eq!(b.rows.len(), 3);
        assert!(b.no_effect.is_empty());
    }

    /// A source that moves neither end point (a zero Jacobian column on both launchers) is a
    /// row of zeros and is listed as having no effect — not an error.
    #[test]
    fn a_source_with_no_effect_is_listed() {
        let spec = DispersionSpec {
            elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            azimuth_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            ..DispersionSpec::empty()
        };
        let space = InputSpace::new(&spec, &Imperfection::default(), 1);
        let map = SideMap {
            y0_m: vec![[10_000.0, 0.0]],
            columns: vec![vec![[2000.0, 0.0]], vec![[0.0, 0.0]]],
            flights: 3,
        };
        let b = Budget::of(&space, &map, &map, [2.0, 0.0], [2.0, 0.0]);
        assert_eq!(b.no_effect, vec!["azimuth_error_rad".to_string()]);
        let az = b
            .rows
            .iter()
            .find(|r| r.source == "azimuth_error_rad")
            .unwrap();
        assert_eq!(az.compliant_var_m2, [0.0, 0.0]);
    }
}

//! The `[design]` section read against its scenario: the objective measure, the direction
//! robustness, the constraints on derived quantities and the search settings.

use serde::Serialize;

use super::StudyError;
use crate::analysis::direction::Robust;
use crate::analysis::measure::Dispersion;
use crate::model::scenario::Scenario;
use crate::optimize::{SearchSettings, Variable};
use crate::problem::RawConstraints;
use crate::problem::{DesignBasis, DesignSection};

/// Constraints g(x) ≤ 0 on quantities derived from the flights of a design.
pub type Constraints = RawConstraints;

/// A limit on a quantity of each flight (not of the design alone, as the stiffness is).
pub fn has_single_flight(c: &Constraints) -> bool {
    c.max_launcher_deflection_rad.is_some()
        || c.max_launcher_rate_radps.is_some()
        || c.min_eog_speed_mps.is_some()
        || c.max_tipoff_angle_rad.is_some()
}

/// Names of the constraints that are set, in the order the objective returns them.
pub fn constraint_names(c: &Constraints) -> Vec<&'static str> {
    let mut v = Vec::new();
    if c.max_launcher_deflection_rad.is_some() {
        v.push("max_launcher_deflection_rad");
    }
    if c.max_launcher_rate_radps.is_some() {
        v.push("max_launcher_rate_radps");
    }
    if c.min_eog_speed_mps.is_some() {
        v.push("min_eog_speed_mps");
    }
    if c.max_tipoff_angle_rad.is_some() {
        v.push("max_tipoff_angle_rad");
    }
    if c.max_stiffness_nm_per_rad.is_some() {
        v.push("max_stiffness_nm_per_rad");
    }
    v
}

/// What only a Monte Carlo objective takes (the constraints' percentile) and what it does not
/// (direction robustness: its samples draw the directions).
fn check_montecarlo_settings(
    d: &DesignSection,
    objective: &Dispersion,
    montecarlo: bool,
) -> Result<(), StudyError> {
    if montecarlo {
        if let Some(v) = d.robust.as_deref() {
            return Err(StudyError::field(
                "design.robust",
                format!("'{v}' does not apply to a Monte Carlo objective: its samples draw the imperfection directions"),
            ));
        }
    } else if d.constraints.percentile.is_some() {
        return Err(StudyError::field(
            "design.constraints.percentile",
            format!(
                "applies to a Monte Carlo objective (the percentile of the drawn lot a limit holds at); '{}' bounds the worst of the build sheet's envelope flights",
                objective.name()
            ),
        ));
    }
    if d.constraints.percentile.is_some() && !has_single_flight(&d.constraints) {
        return Err(StudyError::field(
            "design.constraints.percentile",
            "no single-flight limit to hold at it (max_launcher_deflection_rad, max_launcher_rate_radps, min_eog_speed_mps, max_tipoff_angle_rad)",
        ));
    }
    Ok(())
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSpec {
    /// What the measure is divided by: one fixed rigid reference, or each design's own.
    pub basis: DesignBasis,
    pub variables: Vec<Variable>,
    pub objective: Dispersion,
    pub robust: Robust,
    pub search: SearchSettings,
    #[serde(skip)]
    pub constraints: Constraints,
    /// The fixed sample set of a Monte Carlo objective (`design.montecarlo.n`; 0 otherwise).
    pub montecarlo_samples: usize,
    /// With a Monte Carlo objective, the percentile of the drawn lot its single-flight limits
    /// hold at (`design.constraints.percentile`).
    pub constraint_percentile: Option<f64>,
}

/// `design.montecarlo.n` when the section does not give it.
pub const DEFAULT_MONTECARLO_SAMPLES: usize = 200;

impl DesignSpec {
    /// Read the design section for `scenario`. One round: a deviation measure (default
    /// "angular"), robust over the imperfection direction by the shortcut unless told otherwise.
    /// Several rounds: a pattern measure (default "exit_attitude"), no direction robustness (each
    /// ripple draws its own imperfections) and no constraints (the derived quantities they
    /// bound are single-flight ones).
    ///
    /// A Monte Carlo statistic (`cep`, `sigma_range`, …) needs the problem's `[dispersion]`
    /// (`has_dispersion`) and flies the fixed sample set `design.montecarlo.n` (default 200)
    /// for every design; it takes no direction robustness (the draws turn the imperfections),
    /// and its single-flight limits hold at a percentile of the drawn lot
    /// (`design.constraints.percentile`, default 99).
    pub fn from_section(
        d: &DesignSection,
        scenario: &Scenario,
        has_dispersion: bool,
    ) -> Result<DesignSpec, StudyError> {
        let objective = match &d.objective {
            Some(name) => name
                .parse::<Dispersion>()
                .map_err(|e| StudyError::field("design.objective", e.0))?,
            None => Dispersion::default_for(scenario),
        };
        objective
            .check(scenario, "design.objective")
            .map_err(StudyError::Analysis)?;
        let montecarlo = matches!(objective, Dispersion::MonteCarlo(_));
        if montecarlo && !has_dispersion {
            return Err(StudyError::field(
                "design.objective",
                format!(
                    "'{}' is a Monte Carlo statistic, but the problem has no [dispersion] table to draw its samples from",
                    objective.name()
                ),
            ));
        }
        if !montecarlo && d.montecarlo_samples.is_some() {
            return Err(StudyError::field(
                "design.montecarlo.n",
                format!(
                    "applies to a Monte Carlo objective (\"cep\", \"sigma_range\", …), not to '{}'",
                    objective.name()
                ),
            ));
        }
        check_montecarlo_settings(d, &objective, montecarlo)?;
        if d.constraints.max_tipoff_angle_rad.is_some() && scenario.rail.tipoff_length_m == 0.0 {
            return Err(StudyError::field(
                "design.constraints.max_tipoff_angle_rad",
                "this launcher has no tip-off (rail.tipoff_length_m = 0): the constraint would bound nothing",
            ));
        }
        let pattern = matches!(objective, Dispersion::Pattern(_));
        let robust = match (pattern || montecarlo, d.robust.as_deref()) {
            (true, Some(v)) => {
                return Err(StudyError::field(
                    "design.robust",
                    format!("'{v}' does not apply to a salvo: every ripple draws its own imperfections (set salvo.ripples for more of them)"),
                ))
            }
            (true, None) => Robust::None,
            (false, None) => Robust::Shortcut,
            (false, Some(v)) => v
                .parse()
                .map_err(|e: crate::analysis::measure::UnknownName| {
                    StudyError::field("design.robust", e.0)
                })?,
        };
        if pattern {
            if let Some(name) = constraint_names(&d.constraints).first() {
                return Err(StudyError::field(
                    &format!("design.constraints.{name}"),
                    "is a single-flight constraint and is not available for salvo problems",
                ));
            }
        }
        Ok(DesignSpec {
            basis: d.basis,
            variables: d
                .variables
                .iter()
                .map(|v| Variable {
                    key: v.key.clone(),
                    min: v.min,
                    max: v.max,
                    step: v.step,
                })
                .collect(),
            objective,
            robust,
            search: SearchSettings {
                seed: d.seed,
                samples: d.samples,
                local_evaluations: d.local_evaluations,
                max_basins: d.max_basins,
                // A salvo rarely beats the rigid launcher (ratio < 1) and its designs are
                // compared with each other, so every salvo basin is refined.
                refine_all_basins: pattern,
            },
            constraints: d.constraints,
            montecarlo_samples: if montecarlo {
                d.montecarlo_samples.unwrap_or(DEFAULT_MONTECARLO_SAMPLES)
            } else {
                0
            },
            constraint_percentile: montecarlo.then(|| {
                d.constraints
                    .percentile
                    .unwrap_or(crate::problem::DEFAULT_CONSTRAINT_PERCENTILE)
            }),
        })
    }
}

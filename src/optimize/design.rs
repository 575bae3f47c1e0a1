//! The `[design]` section: design variables (any numeric problem key, with bounds and an
//! optional grid), the objective and the constraints on derived quantities.

use serde::Serialize;

use crate::analysis::deviation::Measure;
use crate::analysis::salvo::SalvoMeasure;
use crate::problem::raw::RawDesign;
use crate::problem::{ProblemError, Robust};

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variable {
    pub key: String,
    pub min: f64,
    pub max: f64,
    pub step: Option<f64>,
}

impl Variable {
    /// Map a unit-box coordinate u ∈ [0, 1] to the variable, snapped to its grid.
    pub fn from_unit(&self, u: f64) -> f64 {
        let x = self.min + u.clamp(0.0, 1.0) * (self.max - self.min);
        self.snap(x)
    }

    pub fn to_unit(&self, x: f64) -> f64 {
        ((x - self.min) / (self.max - self.min)).clamp(0.0, 1.0)
    }

    /// Nearest grid value inside the bounds (identity without a grid).
    pub fn snap(&self, x: f64) -> f64 {
        match self.step {
            None => x.clamp(self.min, self.max),
            Some(h) => {
                let k = ((x - self.min) / h).round();
                (self.min + k * h).clamp(self.min, self.max)
            }
        }
    }
}

/// Constraints g(x) ≤ 0 on quantities derived from the trajectories of a design.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Constraints {
    pub max_launcher_deflection_rad: Option<f64>,
    pub max_launcher_rate_radps: Option<f64>,
    pub min_eog_speed_mps: Option<f64>,
    pub max_tipoff_angle_rad: Option<f64>,
    pub max_stiffness_nm_per_rad: Option<f64>,
}

impl Constraints {
    pub fn count(&self) -> usize {
        [
            self.max_launcher_deflection_rad,
            self.max_launcher_rate_radps,
            self.min_eog_speed_mps,
            self.max_tipoff_angle_rad,
            self.max_stiffness_nm_per_rad,
        ]
        .iter()
        .filter(|c| c.is_some())
        .count()
    }

    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.max_launcher_deflection_rad.is_some() {
            v.push("max_launcher_deflection_rad");
        }
        if self.max_launcher_rate_radps.is_some() {
            v.push("max_launcher_rate_radps");
        }
        if self.min_eog_speed_mps.is_some() {
            v.push("min_eog_speed_mps");
        }
        if self.max_tipoff_angle_rad.is_some() {
            v.push("max_tipoff_angle_rad");
        }
        if self.max_stiffness_nm_per_rad.is_some() {
            v.push("max_stiffness_nm_per_rad");
        }
        v
    }
}

/// What the objective measures: a deviation of one flight (Cochran 1980), or the tube-exit or
/// impact dispersion of a salvo (Christensen & Richardson 1977).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goal {
    Flight(Measure),
    Salvo(SalvoMeasure),
}

impl Goal {
    pub fn name(&self) -> &'static str {
        match self {
            Goal::Flight(m) => m.name(),
            Goal::Salvo(m) => m.name(),
        }
    }
}

impl Serialize for Goal {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSpec {
    pub variables: Vec<Variable>,
    pub objective: Goal,
    #[serde(skip)]
    pub robust: Robust,
    pub seed: u64,
    pub samples: usize,
    pub local_evaluations: usize,
    pub max_basins: usize,
    pub constraints: Constraints,
}

fn err(field: &str, msg: String) -> ProblemError {
    ProblemError::field(field, msg)
}

fn allowed<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl DesignSpec {
    /// `salvo`: the design section of a salvo problem (salvo measures, no robust setting, no
    /// constraints — the derived quantities they bound are single-flight ones).
    pub fn from_raw(r: &RawDesign, salvo: bool) -> Result<DesignSpec, ProblemError> {
        let objective = if salvo {
            let name = r.objective.as_deref().unwrap_or("exit_attitude");
            Goal::Salvo(SalvoMeasure::parse(name).ok_or_else(|| {
                err(
                    "design.objective",
                    format!(
                        "'{name}' is not a salvo measure (allowed: {})",
                        allowed(SalvoMeasure::ALL.iter().map(|m| m.name()))
                    ),
                )
            })?)
        } else {
            let name = r.objective.as_deref().unwrap_or("angular");
            Goal::Flight(Measure::parse(name).ok_or_else(|| {
                err(
                    "design.objective",
                    format!(
                        "'{name}' is not a measure (allowed: {})",
                        allowed(Measure::ALL.iter().map(|m| m.name()))
                    ),
                )
            })?)
        };
        let robust = match (salvo, r.robust.as_deref()) {
            (true, Some(v)) => {
                return Err(err(
                    "design.robust",
                    format!("'{v}' does not apply to a salvo problem: every ripple draws its own imperfections (set salvo.ripples for more of them)"),
                ))
            }
            (true, None) | (false, Some("none")) => Robust::None,
            (false, None | Some("shortcut")) => Robust::Shortcut,
            (false, Some("sampled")) => Robust::Sampled,
            (false, Some(other)) => {
                return Err(err(
                    "design.robust",
                    format!(
                        "'{other}' is not allowed (allowed: \"none\", \"shortcut\", \"sampled\")"
                    ),
                ))
            }
        };
        if r.variables.is_empty() || r.variables.len() > 10 {
            return Err(err(
                "design.variable",
                format!(
                    "{} design variables given (allowed: 1 to 10)",
                    r.variables.len()
                ),
            ));
        }
        let mut variables = Vec::new();
        for (i, v) in r.variables.iter().enumerate() {
            let f = format!("design.variable[{i}]");
            if variables.iter().any(|w: &Variable| w.key == v.key) {
                return Err(err(
                    &format!("{f}.key"),
                    format!("'{}' is listed twice", v.key),
                ));
            }
            if !(v.min.is_finite() && v.max.is_finite()) || v.min >= v.max {
                return Err(err(
                    &format!("{f}.min"),
                    format!(
                        "bounds [{}, {}] of '{}' must be finite with min < max",
                        v.min, v.max, v.key
                    ),
                ));
            }
            if let Some(h) = v.step {
                if !(h.is_finite() && h > 0.0 && h <= v.max - v.min) {
                    return Err(err(
                        &format!("{f}.step"),
                        format!(
                            "value {h} is outside the allowed range (0, {}] (at most max − min)",
                            v.max - v.min
                        ),
                    ));
                }
            }
            variables.push(Variable {
                key: v.key.clone(),
                min: v.min,
                max: v.max,
                step: v.step,
            });
        }
        let range = |field: &str, v: u64, lo: u64, hi: u64| -> Result<usize, ProblemError> {
            if (lo..=hi).contains(&v) {
                Ok(v as usize)
            } else {
                Err(err(
                    field,
                    format!("value {v} is outside the allowed range [{lo}, {hi}]"),
                ))
            }
        };
        let c = &r.constraints;
        let positive = |field: &str, v: Option<f64>| -> Result<Option<f64>, ProblemError> {
            match v {
                Some(x) if !(x.is_finite() && x > 0.0) => Err(err(
                    &format!("design.constraints.{field}"),
                    format!("value {x} is outside the allowed range (0, ∞)"),
                )),
                _ => Ok(v),
            }
        };
        let spec_constraints = Constraints {
            max_launcher_deflection_rad: positive(
                "max_launcher_deflection_rad",
                c.max_launcher_deflection_rad,
            )?,
            max_launcher_rate_radps: positive(
                "max_launcher_rate_radps",
                c.max_launcher_rate_radps,
            )?,
            min_eog_speed_mps: positive("min_eog_speed_mps", c.min_eog_speed_mps)?,
            max_tipoff_angle_rad: positive("max_tipoff_angle_rad", c.max_tipoff_angle_rad)?,
            max_stiffness_nm_per_rad: positive(
                "max_stiffness_nm_per_rad",
                c.max_stiffness_nm_per_rad,
            )?,
        };
        if salvo {
            if let Some(name) = spec_constraints.names().first() {
                return Err(err(
                    &format!("design.constraints.{name}"),
                    "is a single-flight constraint and is not available for salvo problems".into(),
                ));
            }
        }
        Ok(DesignSpec {
            variables,
            objective,
            robust,
            seed: r.seed,
            samples: range("design.samples", r.samples, 4, 4096)?,
            local_evaluations: range("design.local_evaluations", r.local_evaluations, 4, 100_000)?,
            max_basins: range("design.max_basins", r.max_basins, 1, 64)?,
            constraints: spec_constraints,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_mapping_snaps_to_the_grid() {
        let v = Variable {
            key: "k".into(),
            min: 5.0,
            max: 50.0,
            step: Some(0.5),
        };
        assert_eq!(v.from_unit(0.0), 5.0);
        assert_eq!(v.from_unit(1.0), 50.0);
        assert_eq!(v.snap(12.74), 12.5);
        assert_eq!(v.snap(12.76), 13.0);
        assert_eq!(v.snap(99.0), 50.0);
        assert!((v.to_unit(27.5) - 0.5).abs() < 1e-15);
    }
}

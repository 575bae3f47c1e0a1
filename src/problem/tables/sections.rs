//! `[analysis]` and `[design]`: how deviations are summarised, and what `launchopt solve` may
//! change and minimises. Numbers, bounds and keys are checked here; the names of measures and of
//! the direction robustness are read by the analysis layer (`analysis::measure`,
//! `analysis::direction::Robust`), which knows them.

use serde::{Deserialize, Serialize};

use crate::problem::error::{ProblemError, R};

/// `[report]`: how reports show what they report.
#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawReport {
    #[serde(default)]
    pub angle_unit: AngleUnit,
}

/// The unit reports show angles in (SI radians inside).
#[derive(Deserialize, Serialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    #[default]
    Mrad,
    /// NATO mil: 6400 per revolution.
    Mil,
    Deg,
}

impl AngleUnit {
    /// The unit per radian.
    pub fn per_rad(self) -> f64 {
        match self {
            AngleUnit::Mrad => 1e3,
            AngleUnit::Mil => 6400.0 / (2.0 * std::f64::consts::PI),
            AngleUnit::Deg => 180.0 / std::f64::consts::PI,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            AngleUnit::Mrad => "mrad",
            AngleUnit::Mil => "mil",
            AngleUnit::Deg => "deg",
        }
    }

    /// A value in an SI unit ("rad", "rad/s", anything else unchanged) as (scale, unit shown).
    pub fn show(self, unit: &str) -> (f64, String) {
        match unit {
            "rad" => (self.per_rad(), self.label().to_string()),
            "rad/s" => (self.per_rad(), format!("{}/s", self.label())),
            u => (1.0, u.to_string()),
        }
    }
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawAnalysis {
    /// A deviation measure name ("psi_w", "gamma", "angular", "lateral", "y", "z").
    #[serde(default = "psi_w")]
    pub measure: String,
    /// "none" (the file's imperfection direction), "shortcut" (two-flight RMS over a uniform
    /// direction) or "sampled" (RMS over `directions` equally spaced directions).
    #[serde(default = "none")]
    pub robust: String,
    #[serde(default = "sixteen")]
    pub directions: u64,
}

impl Default for RawAnalysis {
    fn default() -> Self {
        RawAnalysis {
            measure: psi_w(),
            robust: none(),
            directions: sixteen(),
        }
    }
}

fn psi_w() -> String {
    "psi_w".to_string()
}
fn none() -> String {
    "none".to_string()
}
fn sixteen() -> u64 {
    16
}

/// What a design's dispersion is divided by (docs/design.md §1.3).
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DesignBasis {
    /// One fixed reference: the rigid launcher of the problem as written, flown once. The
    /// objective is then the absolute measure (scaled by a constant), and the ratio says how
    /// the design compares with that one launcher.
    #[default]
    RigidReference,
    /// Each design's own rigid launcher (same guidance length, spin, pivot as the design):
    /// what the compliance alone does for that design, whatever its absolute dispersion.
    OwnRigid,
}

impl DesignBasis {
    pub fn name(self) -> &'static str {
        match self {
            DesignBasis::RigidReference => "rigid_reference",
            DesignBasis::OwnRigid => "own_rigid",
        }
    }
}

/// `[design]`: what `launchopt solve` may change and what it minimises.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// "rigid_reference" (default) or "own_rigid".
    #[serde(default)]
    pub basis: DesignBasis,
    /// A measure name; default "angular" for one round, "exit_attitude" for several.
    #[serde(default)]
    pub objective: Option<String>,
    /// "none", "shortcut" (default) or "sampled" RMS over the imperfection direction (one
    /// round; a salvo's rounds draw their own imperfections).
    #[serde(default)]
    pub robust: Option<String>,
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Size of the space-filling global sample.
    #[serde(default = "twenty_four")]
    pub samples: u64,
    /// Objective evaluations allowed per local refinement.
    #[serde(default = "forty")]
    pub local_evaluations: u64,
    /// At most this many basins are refined.
    #[serde(default = "six")]
    pub max_basins: u64,
    #[serde(rename = "variable")]
    pub variables: Vec<RawVariable>,
    #[serde(default)]
    pub constraints: RawConstraints,
    /// `[design.montecarlo]`: the fixed sample set of a Monte Carlo objective.
    #[serde(default)]
    pub montecarlo: Option<RawDesignMonteCarlo>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct RawDesignMonteCarlo {
    /// Samples 0 … n − 1 of `[dispersion]`, flown for every design.
    pub n: u64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawVariable {
    /// Dotted numeric problem key, e.g. "launcher.frequency_hz".
    pub key: String,
    pub min: f64,
    pub max: f64,
    /// Optional grid: the variable takes values min + k·step.
    #[serde(default)]
    pub step: Option<f64>,
}

#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawConstraints {
    #[serde(default)]
    pub max_launcher_deflection_rad: Option<f64>,
    #[serde(default)]
    pub max_launcher_rate_radps: Option<f64>,
    #[serde(default)]
    pub min_eog_speed_mps: Option<f64>,
    #[serde(default)]
    pub max_tipoff_angle_rad: Option<f64>,
    /// Largest torsional stiffness of any free launcher axis, N·m/rad.
    #[serde(default)]
    pub max_stiffness_nm_per_rad: Option<f64>,
    /// With a Monte Carlo objective: the percentile of the drawn lot each single-flight limit
    /// holds at (the lower tail's for `min_eog_speed_mps`), in [50, 100]; default
    /// [`DEFAULT_CONSTRAINT_PERCENTILE`].
    #[serde(default)]
    pub percentile: Option<f64>,
}

/// `design.constraints.percentile` when a Monte Carlo objective's constraints do not give it.
pub const DEFAULT_CONSTRAINT_PERCENTILE: f64 = 99.0;

fn one_u64() -> u64 {
    1
}
fn twenty_four() -> u64 {
    24
}
fn forty() -> u64 {
    40
}
fn six() -> u64 {
    6
}

/// `[analysis]`, numbers checked.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalysisSection {
    pub measure: String,
    pub robust: String,
    pub directions: usize,
}

/// One design variable: a numeric problem key with bounds and an optional grid.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignVariable {
    pub key: String,
    pub min: f64,
    pub max: f64,
    pub step: Option<f64>,
}

/// `[design]`, numbers checked.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSection {
    pub basis: DesignBasis,
    pub objective: Option<String>,
    pub robust: Option<String>,
    pub seed: u64,
    pub samples: usize,
    pub local_evaluations: usize,
    pub max_basins: usize,
    pub variables: Vec<DesignVariable>,
    pub constraints: RawConstraints,
    /// `design.montecarlo.n`, when given.
    pub montecarlo_samples: Option<usize>,
}

pub(crate) fn analysis(an: &RawAnalysis) -> R<AnalysisSection> {
    if !(4..=360).contains(&an.directions) {
        return Err(ProblemError::field(
            "analysis.directions",
            format!(
                "value {} is outside the allowed range [4, 360]",
                an.directions
            ),
        ));
    }
    Ok(AnalysisSection {
        measure: an.measure.clone(),
        robust: an.robust.clone(),
        directions: an.directions as usize,
    })
}

pub(crate) fn design(r: &RawDesign) -> R<DesignSection> {
    let err = |field: &str, msg: String| ProblemError::field(field, msg);
    if r.variables.is_empty() || r.variables.len() > 10 {
        return Err(err(
            "design.variable",
            format!(
                "{} design variables given (allowed: 1 to 10)",
                r.variables.len()
            ),
        ));
    }
    let mut variables: Vec<DesignVariable> = Vec::new();
    for (i, v) in r.variables.iter().enumerate() {
        let f = format!("design.variable[{i}]");
        if variables.iter().any(|w| w.key == v.key) {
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
        variables.push(DesignVariable {
            key: v.key.clone(),
            min: v.min,
            max: v.max,
            step: v.step,
        });
    }
    let range = |field: &str, v: u64, lo: u64, hi: u64| -> R<usize> {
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
    // A limit divides its constraint value (g = (value − limit)/limit): one of 1e-308 would
    // make g infinite. Limits are physical quantities well above 1e-9 in their SI units.
    let positive = |field: &str, v: Option<f64>| -> R<Option<f64>> {
        match v {
            Some(x) if !(x.is_finite() && (1e-9..=1e12).contains(&x)) => Err(err(
                &format!("design.constraints.{field}"),
                format!(
                    "value {} is outside the allowed range [1e-9, 1e12]",
                    crate::problem::check::num(x)
                ),
            )),
            _ => Ok(v),
        }
    };
    let constraints = RawConstraints {
        max_launcher_deflection_rad: positive(
            "max_launcher_deflection_rad",
            c.max_launcher_deflection_rad,
        )?,
        max_launcher_rate_radps: positive("max_launcher_rate_radps", c.max_launcher_rate_radps)?,
        min_eog_speed_mps: positive("min_eog_speed_mps", c.min_eog_speed_mps)?,
        max_tipoff_angle_rad: positive("max_tipoff_angle_rad", c.max_tipoff_angle_rad)?,
        max_stiffness_nm_per_rad: positive("max_stiffness_nm_per_rad", c.max_stiffness_nm_per_rad)?,
        percentile: match c.percentile {
            Some(p) if !(p.is_finite() && (50.0..=100.0).contains(&p)) => {
                return Err(err(
                    "design.constraints.percentile",
                    format!(
                        "value {} is outside the allowed range [50, 100] (the percentile of the drawn lot a limit holds at)",
                        crate::problem::check::num(p)
                    ),
                ))
            }
            p => p,
        },
    };
    Ok(DesignSection {
        basis: r.basis,
        objective: r.objective.clone(),
        robust: r.robust.clone(),
        seed: r.seed,
        samples: range("design.samples", r.samples, 4, 4096)?,
        local_evaluations: range("design.local_evaluations", r.local_evaluations, 4, 100_000)?,
        max_basins: range("design.max_basins", r.max_basins, 1, 64)?,
        variables,
        constraints,
        montecarlo_samples: r
            .montecarlo
            .map(|m| range("design.montecarlo.n", m.n, 20, 100_000))
            .transpose()?,
    })
}

//! Dispersion measures: of one round's deviation from its nominal twin (Cochran 1980 Fig. 16
//! and its variants), and of a pattern of rounds (Christensen & Richardson 1977 §VI). Which
//! family a scenario can form depends on how many rounds it fires.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::deviation::Deviation;
use super::montecarlo::Statistic;
use super::pattern::PatternStats;
use super::AnalysisError;
use crate::model::scenario::{EndCondition, Scenario};

/// The dispersion measure an objective or a sweep ratio uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// |Δψ_w| (Cochran 1980 Fig. 16).
    #[default]
    PsiW,
    /// |Δγ|.
    Gamma,
    /// √(Δγ² + Δψ_w²).
    Angular,
    /// √(ΔY² + ΔZ²).
    Lateral,
    /// |ΔY|.
    Y,
    /// |ΔZ|.
    Z,
    /// |Δrange|: the miss along the launch azimuth, m (impact or range end).
    Range,
    /// |Δdeflection|: the miss across the azimuth, m.
    Deflection,
    /// √(Δrange² + Δdeflection²): the radial miss in the ground plane, m.
    Miss,
    /// The same as angles at the nominal range (miss / range), rad.
    RangeAngle,
    DeflectionAngle,
    MissAngle,
}

impl Measure {
    pub const ALL: [Measure; 12] = [
        Measure::PsiW,
        Measure::Gamma,
        Measure::Angular,
        Measure::Lateral,
        Measure::Y,
        Measure::Z,
        Measure::Range,
        Measure::Deflection,
        Measure::Miss,
        Measure::RangeAngle,
        Measure::DeflectionAngle,
        Measure::MissAngle,
    ];

    /// A measure of the miss in the ground plane (needs an impact or a range end).
    pub fn is_ground_miss(&self) -> bool {
        matches!(
            self,
            Measure::Range
                | Measure::Deflection
                | Measure::Miss
                | Measure::RangeAngle
                | Measure::DeflectionAngle
                | Measure::MissAngle
        )
    }

    pub fn name(&self) -> &'static str {
        match self {
            Measure::PsiW => "psi_w",
            Measure::Gamma => "gamma",
            Measure::Angular => "angular",
            Measure::Lateral => "lateral",
            Measure::Y => "y",
            Measure::Z => "z",
            Measure::Range => "range",
            Measure::Deflection => "deflection",
            Measure::Miss => "miss",
            Measure::RangeAngle => "range_angle",
            Measure::DeflectionAngle => "deflection_angle",
            Measure::MissAngle => "miss_angle",
        }
    }

    pub fn parse(s: &str) -> Option<Measure> {
        Measure::ALL.iter().copied().find(|m| m.name() == s)
    }

    /// The measure as the norm of a 2-vector (so that its mean square over a uniform
    /// imperfection direction follows from two flights, docs/design.md §1).
    pub fn vector(&self, d: &Deviation) -> [f64; 2] {
        match self {
            Measure::PsiW => [d.d_psi_w_rad, 0.0],
            Measure::Gamma => [d.d_gamma_rad, 0.0],
            Measure::Angular => [d.d_gamma_rad, d.d_psi_w_rad],
            Measure::Lateral => [d.d_y_m, d.d_z_m],
            Measure::Y => [d.d_y_m, 0.0],
            Measure::Z => [d.d_z_m, 0.0],
            Measure::Range => [d.d_range_m, 0.0],
            Measure::Deflection => [d.d_deflection_m, 0.0],
            Measure::Miss => [d.d_range_m, d.d_deflection_m],
            Measure::RangeAngle | Measure::DeflectionAngle | Measure::MissAngle => {
                let r = d.nominal_range_m;
                let a = if r > 0.0 { 1.0 / r } else { f64::NAN };
                match self {
                    Measure::RangeAngle => [a * d.d_range_m, 0.0],
                    Measure::DeflectionAngle => [a * d.d_deflection_m, 0.0],
                    _ => [a * d.d_range_m, a * d.d_deflection_m],
                }
            }
        }
    }

    pub fn value(&self, d: &Deviation) -> f64 {
        let v = self.vector(d);
        v[0].hypot(v[1])
    }

    pub fn unit(&self) -> &'static str {
        match self {
            Measure::PsiW
            | Measure::Gamma
            | Measure::Angular
            | Measure::RangeAngle
            | Measure::DeflectionAngle
            | Measure::MissAngle => "rad",
            _ => "m",
        }
    }
}

/// A dispersion measure of a pattern of rounds (a salvo), taken as a ratio to the same salvo on
/// the rigid launcher — the report's "rocket only" reference (Tables C-12…C-15).
///
/// Each measure is built from sample standard deviations over every rocket of every ripple,
/// not from the report's maximum-minus-minimum spread: the spread is an extreme-value statistic
/// of a few hundred draws, noisy and discontinuous in the design variables, while σ estimates
/// the same dispersion (the report calls the spread the "3σ" total amplitude and estimates the
/// 1σ half-amplitude as spread/6, §VI) with far less sampling noise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PatternMeasure {
    /// √(σ_θ² + σ_ψ²) of the measured tube-exit attitude, rad.
    ExitAttitude,
    /// √(σ_θ̇² + σ_ψ̇²) of the measured tube-exit angular rate, rad/s.
    ExitRate,
    /// σ_θ, rad.
    ExitTheta,
    /// σ_ψ, rad.
    ExitPsi,
    /// √(σ_range² + σ_deflection²) of the impact points, m (needs `end.condition = "impact"`).
    Impact,
}

impl PatternMeasure {
    pub const ALL: [PatternMeasure; 5] = [
        PatternMeasure::ExitAttitude,
        PatternMeasure::ExitRate,
        PatternMeasure::ExitTheta,
        PatternMeasure::ExitPsi,
        PatternMeasure::Impact,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            PatternMeasure::ExitAttitude => "exit_attitude",
            PatternMeasure::ExitRate => "exit_rate",
            PatternMeasure::ExitTheta => "exit_theta",
            PatternMeasure::ExitPsi => "exit_psi",
            PatternMeasure::Impact => "impact",
        }
    }

    pub fn parse(s: &str) -> Option<PatternMeasure> {
        PatternMeasure::ALL.iter().copied().find(|m| m.name() == s)
    }

    /// The measure of a fired salvo; `None` for `Impact` when the rockets were not flown to
    /// impact.
    pub fn value(&self, s: &PatternStats) -> Option<f64> {
        let m = &s.measured;
        match self {
            PatternMeasure::ExitAttitude => Some(m.theta.std_dev.hypot(m.psi.std_dev)),
            PatternMeasure::ExitRate => Some(m.theta_rate.std_dev.hypot(m.psi_rate.std_dev)),
            PatternMeasure::ExitTheta => Some(m.theta.std_dev),
            PatternMeasure::ExitPsi => Some(m.psi.std_dev),
            PatternMeasure::Impact => s
                .impact
                .map(|i| i.range.std_dev.hypot(i.deflection.std_dev)),
        }
    }
}

/// A name that is not one of the allowed ones (the message lists them).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct UnknownName(pub String);

fn allowed(names: impl Iterator<Item = &'static str>) -> String {
    names
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl FromStr for Measure {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Measure, UnknownName> {
        Measure::parse(s).ok_or_else(|| {
            UnknownName(format!(
                "'{s}' is not a measure (allowed: {})",
                allowed(Measure::ALL.iter().map(|m| m.name()))
            ))
        })
    }
}

impl FromStr for PatternMeasure {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<PatternMeasure, UnknownName> {
        PatternMeasure::parse(s).ok_or_else(|| {
            UnknownName(format!(
                "'{s}' is not a pattern measure (allowed: {})",
                allowed(PatternMeasure::ALL.iter().map(|m| m.name()))
            ))
        })
    }
}

/// A dispersion measure of either family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dispersion {
    /// One round's deviation from its nominal twin.
    Deviation(Measure),
    /// The pattern of many rounds.
    Pattern(PatternMeasure),
    /// A Monte Carlo statistic of the end points of a fixed sample set drawn from the
    /// problem's `[dispersion]` (docs/design.md §1.6).
    MonteCarlo(Statistic),
}

impl Dispersion {
    /// The SI unit of the measure: rad, rad/s, m or m².
    pub fn unit(&self) -> &'static str {
        match self {
            Dispersion::Deviation(m) => m.unit(),
            Dispersion::Pattern(PatternMeasure::Impact) => "m",
            Dispersion::Pattern(PatternMeasure::ExitRate) => "rad/s",
            Dispersion::Pattern(_) => "rad",
            Dispersion::MonteCarlo(s) => s.unit(),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Dispersion::Deviation(m) => m.name(),
            Dispersion::Pattern(m) => m.name(),
            Dispersion::MonteCarlo(m) => m.name(),
        }
    }

    /// The default measure for a scenario: the combined angular deviation of one round, the
    /// tube-exit attitude dispersion of many.
    pub fn default_for(scenario: &Scenario) -> Dispersion {
        if scenario.rounds.total() > 1 {
            Dispersion::Pattern(PatternMeasure::ExitAttitude)
        } else {
            Dispersion::Deviation(Measure::Angular)
        }
    }

    /// Why this measure cannot be formed for `scenario`, if it cannot: a deviation measure
    /// needs exactly one round, a pattern measure at least two, an impact measure an impact end.
    pub fn check(&self, scenario: &Scenario, field: &str) -> Result<(), AnalysisError> {
        let n = scenario.rounds.total();
        let bad = |m: String| Err(AnalysisError::setting(field, m));
        match self {
            Dispersion::Deviation(m) if n != 1 => bad(format!(
                "'{}' measures one rocket's deviation from its nominal twin, but this problem fires {n} rounds (pattern measures apply: {})",
                m.name(),
                allowed(PatternMeasure::ALL.iter().map(|m| m.name()))
            )),
            Dispersion::Pattern(m) if n < 2 => bad(format!(
                "'{}' is the dispersion of a pattern of rounds, but this problem fires one (deviation measures apply: {})",
                m.name(),
                allowed(Measure::ALL.iter().map(|m| m.name()))
            )),
            Dispersion::Pattern(PatternMeasure::Impact) if scenario.end != EndCondition::Impact => {
                bad("'impact' needs the rounds flown to impact (end.condition = \"impact\")".into())
            }
            Dispersion::Deviation(m)
                if m.is_ground_miss()
                    && !matches!(scenario.end, EndCondition::Impact | EndCondition::Range { .. }) =>
            {
                bad(format!(
                    "'{}' is a miss in the ground plane: it needs end.condition = \"impact\" (or \"range\"); at this end condition use \"lateral\", \"y\", \"z\" or the angles",
                    m.name()
                ))
            }
            Dispersion::MonteCarlo(m) if scenario.end == EndCondition::TubeExit => bad(format!(
                "'{}' is a statistic of end points, but end.condition = \"tube_exit\" has none (use \"impact\", \"range\" or \"time\")",
                m.name()
            )),
            _ => Ok(()),
        }
    }
}

impl FromStr for Dispersion {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Dispersion, UnknownName> {
        if let Some(m) = Measure::parse(s) {
            return Ok(Dispersion::Deviation(m));
        }
        if let Some(m) = PatternMeasure::parse(s) {
            return Ok(Dispersion::Pattern(m));
        }
        if let Some(m) = Statistic::from_name(s) {
            return Ok(Dispersion::MonteCarlo(m));
        }
        Err(UnknownName(format!(
            "'{s}' is not a measure (allowed: {}; for a pattern of rounds: {}; Monte Carlo over [dispersion]: {})",
            allowed(Measure::ALL.iter().map(|m| m.name())),
            allowed(PatternMeasure::ALL.iter().map(|m| m.name())),
            allowed(Statistic::ALL.iter().map(|m| m.name()))
        )))
    }
}

impl fmt::Display for Dispersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Dispersion {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

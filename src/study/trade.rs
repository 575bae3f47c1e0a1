//! Two-variable trade studies: the design objective of a problem evaluated on a full grid of two
//! numeric keys (docs/design.md §1.7). Every design is scored exactly as `solve` scores it (the
//! same [`ScenarioObjective`]: measure, direction robustness, basis and constraints), so a trade's
//! best grid point and a 1-D sweep through it agree; the grid adds what a search cannot show — the
//! shape of the favourable region (ratio < 1), and the Pareto fronts of dispersion against the
//! launcher's stiffness and against its largest deflection (what the hardware costs).
//!
//! Designs run in parallel (rayon) and are collected in grid order, so the result does not depend
//! on the thread count.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::buildsheet::BuildSheet;
use super::design::{constraint_names, DesignSpec, DEFAULT_MONTECARLO_SAMPLES};
use super::objective::{Derived, Reference, ScenarioObjective};
use super::{Study, StudyError};
use crate::analysis::deviation::Deviation;
use crate::analysis::direction::Robust;
use crate::analysis::measure::{Dispersion, Measure};
use crate::optimize::pareto::non_dominated;
use crate::optimize::{DesignObjective, SearchSettings, Variable};
use crate::problem::DesignBasis;

/// One axis of the grid: a dotted problem key and its values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TradeAxis {
    pub key: String,
    pub values: Vec<f64>,
}

/// What the trade measures; `None` takes the problem's `[design]` choice, else the defaults of
/// `solve` (direction-robust combined angular deviation for one rocket, tube-exit attitude for a
/// salvo).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TradeSettings {
    pub objective: Option<Dispersion>,
    pub robust: Option<Robust>,
}

/// One design of the grid. Absent values (a design that failed, a quantity the objective does
/// not form) are `None` and omitted from every output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TradePoint {
    pub x: f64,
    pub y: f64,
    /// The objective's measure (absolute), and its ratio to the reference of the basis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measure: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    /// Every deviation measure at the file's imperfection direction (one round), by name.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub measures: Vec<(&'static str, f64)>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<Deviation>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derived: Option<Derived>,
    /// The stiffest free launcher joint, N·m/rad (0 for a rigid launcher; absent when the design
    /// could not be built).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_nm_per_rad: Option<f64>,
    /// The launcher's lowest natural frequency loaded with its rounds and empty, Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lowest_mode_loaded_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lowest_mode_empty_hz: Option<f64>,
    /// The launcher's static sag under the rockets' weight at ignition, rad (a design above
    /// [`crate::sim::SAG_WARNING_RAD`] is marked soft in the report).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_sag_rad: Option<f64>,
    /// Constraint values g ≤ 0 (relative to their limits), in `Trade::constraint_names` order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<f64>,
    pub feasible: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// A finished (or interrupted) trade study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trade {
    pub problem: String,
    pub x: TradeAxis,
    pub y: TradeAxis,
    pub objective: Dispersion,
    pub robust: Robust,
    pub basis: DesignBasis,
    /// The rigid reference (the problem as written, launcher locked), flown once.
    pub reference: Reference,
    pub constraint_names: Vec<&'static str>,
    /// Row-major, x fastest: point (i, j) is `points[j * nx + i]`.
    pub points: Vec<TradePoint>,
    /// Index of the best feasible design (least objective); the least objective overall when no
    /// design is feasible.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best: Option<usize>,
    /// Indices of the non-dominated designs (feasible, evaluated) in (measure, stiffness) and in
    /// (measure, maximum launcher deflection), each ordered by its second quantity.
    pub pareto_stiffness: Vec<usize>,
    pub pareto_deflection: Vec<usize>,
    pub interrupted: bool,
}

impl Trade {
    pub fn nx(&self) -> usize {
        self.x.values.len()
    }

    pub fn at(&self, i: usize, j: usize) -> &TradePoint {
        &self.points[j * self.nx() + i]
    }

    /// Designs that could not be evaluated.
    pub fn failed(&self) -> usize {
        self.points.iter().filter(|p| p.failure.is_some()).count()
    }

    /// Designs whose launcher sags more than [`crate::sim::SAG_WARNING_RAD`] under the rockets'
    /// weight.
    pub fn soft(&self) -> usize {
        self.points
            .iter()
            .filter(|p| {
                p.static_sag_rad
                    .is_some_and(|s| s > crate::sim::SAG_WARNING_RAD)
            })
            .count()
    }

    /// Designs better than the reference (ratio < 1).
    pub fn favourable(&self) -> usize {
        self.points
            .iter()
            .filter(|p| p.feasible && p.ratio.is_some_and(|r| r < 1.0))
            .count()
    }

    /// Whether the best design lies on the grid's border in x and in y.
    pub fn best_on_edge(&self) -> Option<(bool, bool)> {
        let b = self.best?;
        let (i, j) = (b % self.nx(), b / self.nx());
        Some((
            self.nx() > 1 && (i == 0 || i + 1 == self.nx()),
            self.y.values.len() > 1 && (j == 0 || j + 1 == self.y.values.len()),
        ))
    }
}

/// Grids larger than this are refused (a trade is a picture, not a search).
pub const MAX_DESIGNS: usize = 100_001;

/// The design objective of a trade: the problem's `[design]` choices (basis, measure,
/// robustness, constraints) with the two axes as its variables.
pub fn objective(
    study: &Study,
    x: &TradeAxis,
    y: &TradeAxis,
    settings: &TradeSettings,
) -> Result<ScenarioObjective, StudyError> {
    if x.key == y.key {
        return Err(StudyError::field(
            "--y",
            format!(
                "'{}' is also the x key: a trade needs two different keys",
                y.key
            ),
        ));
    }
    let n = x.values.len().saturating_mul(y.values.len());
    if n > MAX_DESIGNS {
        return Err(StudyError::field(
            "--step",
            format!("the grid has {n} designs (at most {MAX_DESIGNS}); use larger steps"),
        ));
    }
    let scenario = &study.problem.scenario;
    let design = study.design.as_ref();
    let objective = settings
        .objective
        .or(design.map(|d| d.objective))
        .unwrap_or_else(|| Dispersion::default_for(scenario));
    objective
        .check(scenario, "--measure")
        .map_err(StudyError::Analysis)?;
    let single = matches!(objective, Dispersion::Deviation(_));
    let robust = match (settings.robust, single) {
        (Some(r), true) => r,
        (Some(_), false) => {
            return Err(StudyError::field(
                "--robust",
                format!("applies to one rocket's deviation, not to '{}' (its rounds or samples draw their own imperfection directions)", objective.name()),
            ))
        }
        (None, true) => design
            .filter(|d| d.objective == objective)
            .map_or(Robust::Shortcut, |d| d.robust),
        (None, false) => Robust::None,
    };
    if matches!(objective, Dispersion::MonteCarlo(_)) && study.problem.dispersion.is_none() {
        return Err(StudyError::field(
            "--measure",
            format!(
                "'{}' is a Monte Carlo statistic, but the problem has no [dispersion] table",
                objective.name()
            ),
        ));
    }
    let axis = |a: &TradeAxis| Variable {
        key: a.key.clone(),
        min: a.values.first().copied().unwrap_or(0.0),
        max: a.values.last().copied().unwrap_or(0.0),
        step: None,
    };
    let spec = DesignSpec {
        basis: design.map_or(DesignBasis::RigidReference, |d| d.basis),
        variables: vec![axis(x), axis(y)],
        objective,
        robust,
        search: design.map_or(
            SearchSettings {
                seed: 1,
                samples: 1,
                local_evaluations: 1,
                max_basins: 1,
                refine_all_basins: false,
            },
            |d| d.search,
        ),
        // Single-flight constraints apply to one rocket's deviation only.
        constraints: design
            .filter(|_| single)
            .map(|d| d.constraints)
            .unwrap_or_default(),
        montecarlo_samples: match objective {
            Dispersion::MonteCarlo(_) => design
                .map(|d| d.montecarlo_samples)
                .filter(|&n| n > 0)
                .unwrap_or(DEFAULT_MONTECARLO_SAMPLES),
            _ => 0,
        },
        constraint_percentile: None,
    };
    ScenarioObjective::new(
        study.doc.clone(),
        spec,
        scenario.clone(),
        study.analysis.directions,
    )
}

/// Evaluate every design of the grid (x fastest). `tick` is called once per finished design;
/// `stop` is checked before each design starts (an interrupted trade marks the designs not
/// flown as failed "interrupted" and sets `interrupted`).
pub fn trade(
    objective: &ScenarioObjective,
    x: TradeAxis,
    y: TradeAxis,
    stop: &AtomicBool,
    tick: &(dyn Fn() + Sync),
) -> Trade {
    let grid: Vec<(f64, f64)> = y
        .values
        .iter()
        .flat_map(|&yv| x.values.iter().map(move |&xv| (xv, yv)))
        .collect();
    let spec = objective.spec();
    let single = matches!(spec.objective, Dispersion::Deviation(_));
    let names = constraint_names(&spec.constraints);
    let scenario = objective.base_scenario();
    let measures: Vec<Measure> = Measure::ALL
        .into_iter()
        .filter(|m| Dispersion::Deviation(*m).check(scenario, "").is_ok())
        .collect();
    let points: Vec<TradePoint> = grid
        .par_iter()
        .map(|&(xv, yv)| {
            let p = if stop.load(Ordering::Relaxed) {
                failed(xv, yv, "interrupted".into())
            } else {
                point(objective, xv, yv, &measures)
            };
            tick();
            p
        })
        .collect();
    let interrupted = stop.load(Ordering::Relaxed)
        && points
            .iter()
            .any(|p| p.failure.as_deref() == Some("interrupted"));
    let value = |p: &TradePoint| p.ratio.filter(|r| r.is_finite());
    let best = points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.feasible)
        .filter_map(|(i, p)| value(p).map(|v| (i, v)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .or_else(|| {
            points
                .iter()
                .enumerate()
                .filter_map(|(i, p)| value(p).map(|v| (i, v)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
        })
        .map(|(i, _)| i);
    let front = |second: &dyn Fn(&TradePoint) -> Option<f64>| {
        let candidates: Vec<(usize, [f64; 2])> = points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.feasible)
            .filter_map(|(i, p)| Some((i, [p.measure?, second(p)?])))
            .collect();
        let objectives: Vec<[f64; 2]> = candidates.iter().map(|c| c.1).collect();
        let mut idx: Vec<usize> = non_dominated(&objectives)
            .into_iter()
            .map(|k| candidates[k].0)
            .collect();
        idx.sort_by(|&a, &b| {
            let key = |i: usize| second(&points[i]).unwrap_or(f64::INFINITY);
            key(a).total_cmp(&key(b)).then(a.cmp(&b))
        });
        idx
    };
    let pareto_stiffness = front(&|p| p.stiffness_nm_per_rad);
    let pareto_deflection = if single {
        front(&|p| p.derived.map(|d| d.max_launcher_deflection_rad))
    } else {
        Vec::new()
    };
    Trade {
        problem: objective.doc().source().to_string(),
        x,
        y,
        objective: spec.objective,
        robust: spec.robust,
        basis: spec.basis,
        reference: objective.reference().clone(),
        constraint_names: names,
        points,
        best,
        pareto_stiffness,
        pareto_deflection,
        interrupted,
    }
}

fn failed(x: f64, y: f64, why: String) -> TradePoint {
    TradePoint {
        x,
        y,
        measure: None,
        ratio: None,
        measures: Vec::new(),
        deviation: None,
        derived: None,
        stiffness_nm_per_rad: None,
        lowest_mode_loaded_hz: None,
        lowest_mode_empty_hz: None,
        static_sag_rad: None,
        constraints: Vec::new(),
        feasible: false,
        failure: Some(why),
    }
}

/// A constraint value g above this (relative to its limit) is violated (as in `solve`).
const INFEASIBLE: f64 = 1e-6;

fn point(objective: &ScenarioObjective, x: f64, y: f64, measures: &[Measure]) -> TradePoint {
    let e = match objective.evaluate(&[x, y]) {
        Ok(e) => e,
        Err(f) => return failed(x, y, f.message),
    };
    let sheet = objective
        .simulator_at(&[x, y])
        .ok()
        .and_then(|sim| BuildSheet::of(&sim, None).ok());
    let lowest = |m: &[f64]| m.iter().copied().filter(|f| f.is_finite()).reduce(f64::min);
    let d = e.details;
    TradePoint {
        x,
        y,
        measure: Some(d.measure).filter(|v| v.is_finite()),
        ratio: Some(e.value).filter(|v| v.is_finite()),
        measures: d
            .deviation
            .map(|dev| {
                measures
                    .iter()
                    .map(|m| (m.name(), m.value(&dev)))
                    .filter(|(_, v)| v.is_finite())
                    .collect()
            })
            .unwrap_or_default(),
        deviation: d.deviation,
        derived: d.derived,
        stiffness_nm_per_rad: d.derived.map(|g| g.max_stiffness_nm_per_rad).or_else(|| {
            sheet.as_ref().map(|s| {
                s.joints
                    .iter()
                    .map(|j| j.stiffness_nm_per_rad)
                    .fold(0.0, f64::max)
            })
        }),
        lowest_mode_loaded_hz: sheet.as_ref().and_then(|s| lowest(&s.modes_loaded_hz)),
        lowest_mode_empty_hz: sheet.as_ref().and_then(|s| lowest(&s.modes_empty_hz)),
        static_sag_rad: sheet.as_ref().and_then(|s| s.static_sag_rad),
        feasible: e.constraints.iter().all(|&g| g <= INFEASIBLE),
        constraints: e.constraints,
        failure: None,
    }
}

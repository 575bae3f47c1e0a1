//! Parameter sweeps over any numeric problem key — with the launcher frequency as the key this is
//! Cochran's "nonlinear frequency response" (1980, §4.1: deviations at a fixed time after burnout
//! vs the launcher frequency); on a salvo, the tube-exit dispersion against, e.g., the firing
//! interval (Christensen & Richardson 1977, Tables C-1…C-11). Points run in parallel (rayon);
//! results are collected in input order, so the output is identical whatever the thread count.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::deviation::{deviation, Deviation};
use super::direction::{robust as sampled_rms, shortcut_rms, Robust};
use super::measure::{Dispersion, Measure, PatternMeasure};
use super::pattern::{fire, PatternStats};
use super::AnalysisError;
use crate::model::scenario::Scenario;
use crate::problem::ProblemDoc;
use crate::sim::{SimError, Simulator};

/// One point of a deviation sweep (one round).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeviationPoint {
    pub value: f64,
    pub d_psi_w_rad: f64,
    pub d_gamma_rad: f64,
    pub d_x_m: f64,
    pub d_y_m: f64,
    pub d_z_m: f64,
    /// The ground-plane miss along and across the launch azimuth (impact or range end), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_range_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_deflection_m: Option<f64>,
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
    /// The launcher's static sag under the rockets' weight at ignition, rad
    /// ([`Simulator::static_sag_rad`]; above [`crate::sim::SAG_WARNING_RAD`] the point is
    /// marked).
    pub static_sag_rad: f64,
}

/// A grid point that could not be flown (the sweep goes on without it).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailedPoint {
    pub value: f64,
    pub reason: String,
}

/// A sweep of one round's deviation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeviationSweep {
    pub param: String,
    pub measure: Measure,
    pub robust: Robust,
    /// Rigid-launcher deviation of the unswept problem.
    pub rigid: Deviation,
    pub points: Vec<DeviationPoint>,
    /// The grid points that could not be flown, with why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failed: Vec<FailedPoint>,
    /// Stopped by Ctrl-C: the points are those finished (present only when true).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
}

/// One point of a pattern sweep (many rounds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatternPoint {
    pub value: f64,
    pub stats: PatternStats,
    pub modes_loaded_hz: Vec<f64>,
    /// The selected measure over the same of the rigid launcher (unswept).
    pub ratio: f64,
    /// The launcher's static sag under the rockets' weight at ignition, rad.
    pub static_sag_rad: f64,
}

/// A sweep of a pattern of rounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatternSweep {
    pub problem: String,
    pub param: String,
    pub measure: PatternMeasure,
    pub points: Vec<PatternPoint>,
    /// The grid points that could not be flown, with why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failed: Vec<FailedPoint>,
    /// The rigid launcher's statistics (the report's "rocket only" reference).
    pub rigid: PatternStats,
    /// Stopped by Ctrl-C: the points are those finished (present only when true).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
}

/// A sweep of either family.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Sweep {
    Deviation(DeviationSweep),
    Pattern(Box<PatternSweep>),
}

impl Sweep {
    /// The deviation sweep, if this is one.
    pub fn deviation(self) -> Option<DeviationSweep> {
        match self {
            Sweep::Deviation(d) => Some(d),
            Sweep::Pattern(_) => None,
        }
    }

    /// The pattern sweep, if this is one.
    pub fn pattern(self) -> Option<PatternSweep> {
        match self {
            Sweep::Pattern(p) => Some(*p),
            Sweep::Deviation(_) => None,
        }
    }
}

/// Values from `from` to `to` inclusive in steps of `step` (counted, not accumulated, so the
/// grid is exact to rounding of from + k·step).
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, AnalysisError> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || step <= 0.0 || to < from {
        let field = if step.is_finite() && step > 0.0 {
            "--from/--to"
        } else {
            "--step"
        };
        return Err(AnalysisError::setting(
            field,
            format!("sweep grid --from {from} --to {to} --step {step}: need finite from ≤ to and step > 0"),
        ));
    }
    let n = ((to - from) / step + 1e-9).floor();
    // 100,001 points of a few milliseconds each is minutes of work; more is a typo.
    if n > 100_000.0 {
        return Err(AnalysisError::setting(
            "--step",
            format!(
                "the sweep grid has {} points (at most 100,001)",
                if n < 1e15 {
                    format!("{}", n + 1.0)
                } else {
                    format!("{:e}", n + 1.0)
                }
            ),
        ));
    }
    // Each value rounded to 13 significant digits: 1 + 8 × 0.25 is 3, not 2.9999999999999996.
    let tidy = |v: f64| format!("{v:.12e}").parse::<f64>().unwrap_or(v);
    Ok((0..=n as usize)
        .map(|k| tidy(from + k as f64 * step))
        .collect())
}

/// How a sweep summarises each point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSettings {
    pub measure: Dispersion,
    pub robust: Robust,
    pub directions: usize,
}

impl SweepSettings {
    /// One round's deviation measure, with direction robustness.
    pub fn deviation(measure: Measure, robust: Robust, directions: usize) -> SweepSettings {
        SweepSettings {
            measure: Dispersion::Deviation(measure),
            robust,
            directions,
        }
    }
}

/// Sweep `param` over `values`. `progress` is called once per finished point (from any thread).
pub fn sweep(
    doc: &ProblemDoc,
    param: &str,
    values: &[f64],
    settings: SweepSettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, AnalysisError> {
    sweep_until(
        doc,
        param,
        values,
        settings,
        progress,
        &AtomicBool::new(false),
    )
}

/// [`sweep`], stopping when `stop` is set: points not yet started are left out and the sweep
/// is marked `interrupted` (the points it has are complete and in grid order).
pub fn sweep_until(
    doc: &ProblemDoc,
    param: &str,
    values: &[f64],
    settings: SweepSettings,
    progress: &(dyn Fn() + Sync),
    stop: &AtomicBool,
) -> Result<Sweep, AnalysisError> {
    let problem = doc.validate()?;
    settings.measure.check(&problem.scenario, "--measure")?;
    // Validate every point before flying any: a bad value fails the sweep up front.
    // (A stop during this check leaves the points not yet checked out: it is interrupted.)
    let mut scenarios: Vec<Scenario> = Vec::with_capacity(values.len());
    for &v in values {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        scenarios.push(doc.with(param, v).and_then(|d| d.validate())?.scenario);
    }
    let values = &values[..scenarios.len()];
    let base = Simulator::new(problem.scenario)?;
    match settings.measure {
        Dispersion::Deviation(m) => Ok(Sweep::Deviation(deviation_sweep(
            &base,
            param,
            values,
            &scenarios,
            m,
            settings,
            Control { progress, stop },
        )?)),
        Dispersion::Pattern(m) => Ok(Sweep::Pattern(Box::new(pattern_sweep(
            &problem.name,
            &base,
            param,
            values,
            &scenarios,
            m,
            Control { progress, stop },
        )?))),
        Dispersion::MonteCarlo(m) => Err(AnalysisError::setting(
            "--measure",
            format!(
                "'{}' is a Monte Carlo statistic: sweeping it is not available; use it as a design.objective (launchopt solve), or run launchopt montecarlo at each value",
                m.name()
            ),
        )),
    }
}

/// A running sweep's observer and stop flag.
#[derive(Clone, Copy)]
struct Control<'a> {
    progress: &'a (dyn Fn() + Sync),
    stop: &'a AtomicBool,
}

fn point_error(param: &str, value: f64) -> impl Fn(AnalysisError) -> AnalysisError + '_ {
    move |source| AnalysisError::Point {
        param: param.to_string(),
        value,
        source: Box::new(source),
    }
}

/// The flown points, the failed ones (value and reason) and whether the sweep was stopped;
/// the first point's error when no point could be flown (a sweep with nothing to show is the
/// input's fault or the numerics', and exits so).
fn split_points<P>(
    values: &[f64],
    results: Vec<Result<Option<P>, AnalysisError>>,
    stop: &AtomicBool,
) -> Result<(Vec<P>, Vec<FailedPoint>, bool), AnalysisError> {
    let mut interrupted = stop.load(Ordering::Relaxed);
    let (mut points, mut failed, mut first_error) = (Vec::new(), Vec::new(), None);
    for (&value, r) in values.iter().zip(results) {
        match r {
            Ok(Some(p)) => points.push(p),
            Ok(None) => interrupted = true,
            Err(e) => {
                failed.push(FailedPoint {
                    value,
                    reason: match &e {
                        AnalysisError::Point { source, .. } => source.to_string(),
                        other => other.to_string(),
                    },
                });
                first_error.get_or_insert(e);
            }
        }
    }
    match first_error {
        Some(e) if points.is_empty() && !interrupted => Err(e),
        _ => Ok((points, failed, interrupted)),
    }
}

fn deviation_sweep(
    base: &Simulator,
    param: &str,
    values: &[f64],
    scenarios: &[Scenario],
    measure: Measure,
    settings: SweepSettings,
    control: Control<'_>,
) -> Result<DeviationSweep, AnalysisError> {
    let Control { progress, stop } = control;
    let rms = |sim: &Simulator| -> Result<Option<f64>, SimError> {
        match settings.robust {
            Robust::None => Ok(None),
            Robust::Shortcut => shortcut_rms(sim, measure).map(Some),
            Robust::Sampled => {
                sampled_rms(sim, measure, settings.directions).map(|r| Some(r.sampled))
            }
        }
    };
    let base_rigid = deviation(&base.rigid())?;
    let base_rigid_rms = rms(&base.rigid())?;
    let base_rigid_scenario = base.scenario().rigid();
    let zero_rigid = |v: f64, at: &str| {
        AnalysisError::setting(
            "--measure",
            format!(
                "'{}' is {v} on the rigid launcher {at}: a ratio to it does not exist ({})",
                measure.name(),
                match measure {
                    _ if base_rigid.angular_rad() == 0.0 && base_rigid.lateral_m() == 0.0 => {
                        "the rocket flies exactly as its nominal twin: it has no imperfection to compare (give [imperfections])"
                    }
                    Measure::PsiW => "the imperfection moves the rocket in the pitch plane only? try --measure gamma or angular",
                    Measure::Gamma => "the imperfection moves the rocket in the yaw plane only? try --measure psi_w or angular",
                    Measure::Y => "try --measure z or lateral",
                    Measure::Z => "try --measure y or lateral",
                    _ => "a rocket without imperfections has nothing to compare: give [imperfections]",
                }
            ),
        )
    };
    let v = base_rigid_rms.unwrap_or_else(|| measure.value(&base_rigid));
    if !(v.is_finite() && v > 0.0) {
        return Err(zero_rigid(v, "of the problem as written"));
    }
    // A miss in the ground plane exists at an impact or range end.
    let ground = matches!(
        base.scenario().end,
        crate::model::scenario::EndCondition::Impact
            | crate::model::scenario::EndCondition::Range { .. }
    );
    let points = values
        .par_iter()
        .zip(scenarios.par_iter())
        .map(|(&value, scenario)| {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let fail = point_error(param, value);
            // The rail is solved on the nominal rocket and rigid launcher: reused when the
            // swept key does not touch either (e.g. a launcher frequency).
            let sim = base.variant(scenario.clone()).map_err(|e| fail(e.into()))?;
            let static_sag_rad = sim.static_sag_rad().map_err(|e| fail(e.into()))?;
            let compliant = deviation(&sim).map_err(|e| fail(e.into()))?;
            let (rigid, rigid_rms) = if scenario.rigid() == base_rigid_scenario {
                (base_rigid, base_rigid_rms)
            } else {
                (
                    deviation(&sim.rigid()).map_err(|e| fail(e.into()))?,
                    rms(&sim.rigid()).map_err(|e| fail(e.into()))?,
                )
            };
            let point_rms = rms(&sim).map_err(|e| fail(e.into()))?;
            let ratio = match (point_rms, rigid_rms) {
                (Some(a), Some(b)) => a / b,
                _ => measure.value(&compliant) / measure.value(&rigid),
            };
            if !ratio.is_finite() {
                let v = rigid_rms.unwrap_or_else(|| measure.value(&rigid));
                return Err(fail(zero_rigid(v, &format!("at {param} = {value}"))));
            }
            progress();
            Ok(Some(DeviationPoint {
                value,
                d_psi_w_rad: compliant.d_psi_w_rad,
                d_gamma_rad: compliant.d_gamma_rad,
                d_x_m: compliant.d_x_m,
                d_y_m: compliant.d_y_m,
                d_z_m: compliant.d_z_m,
                d_range_m: ground.then_some(compliant.d_range_m),
                d_deflection_m: ground.then_some(compliant.d_deflection_m),
                ratio,
                rigid,
                rms: point_rms,
                rigid_rms,
                static_sag_rad,
            }))
        })
        .collect::<Vec<Result<Option<_>, AnalysisError>>>();
    let (points, failed, interrupted) = split_points(values, points, stop)?;
    Ok(DeviationSweep {
        param: param.to_string(),
        measure,
        robust: settings.robust,
        rigid: base_rigid,
        points,
        failed,
        interrupted,
    })
}

fn pattern_sweep(
    name: &str,
    base: &Simulator,
    param: &str,
    values: &[f64],
    scenarios: &[Scenario],
    measure: PatternMeasure,
    control: Control<'_>,
) -> Result<PatternSweep, AnalysisError> {
    let Control { progress, stop } = control;
    let rigid = fire(name, &base.rigid())?.stats;
    let rigid_value = measure.value(&rigid);
    let points = values
        .par_iter()
        .zip(scenarios.par_iter())
        .map(|(&value, scenario)| {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let fail = point_error(param, value);
            let sim = base.variant(scenario.clone()).map_err(|e| fail(e.into()))?;
            let static_sag_rad = sim.static_sag_rad().map_err(|e| fail(e.into()))?;
            let r = fire(name, &sim).map_err(|e| fail(e.into()))?;
            progress();
            let ratio = match (measure.value(&r.stats), rigid_value) {
                (Some(a), Some(b)) if b > 0.0 => a / b,
                _ => {
                    return Err(fail(AnalysisError::setting(
                        "--measure",
                        format!(
                            "'{}' cannot be formed at this point or on the rigid launcher (a round did not reach the ground within end.max_time_s, or the rigid spread is zero)",
                            measure.name()
                        ),
                    )))
                }
            };
            Ok(Some(PatternPoint {
                value,
                stats: r.stats,
                modes_loaded_hz: r.modes_loaded_hz,
                ratio,
                static_sag_rad,
            }))
        })
        .collect::<Vec<Result<Option<_>, AnalysisError>>>();
    let (points, failed, interrupted) = split_points(values, points, stop)?;
    Ok(PatternSweep {
        problem: name.to_string(),
        param: param.to_string(),
        measure,
        points,
        failed,
        rigid,
        interrupted,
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
        assert!(grid(0.0, 1.0, 1e-300).is_err());
    }
}

//! `launchopt solve` as a library function: the generic search on the problem's design
//! objective, then — for one round — the ideal launch conditions at the optimum, and the
//! objective along each variable through it.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::buildsheet::BuildSheet;
use super::design::constraint_names;
use super::objective::{DesignDetails, ScenarioObjective};
use super::{Study, StudyError};
use crate::analysis::deviation::Deviation;
use crate::analysis::direction::PlaneRms;
use crate::analysis::ideal::{ideal_launch, IdealLaunch};
use crate::analysis::measure::Dispersion;
use crate::analysis::montecarlo::{
    Bootstrap, MonteCarlo, MonteCarloResult, ReferenceInputs, SampleRecord,
};
use crate::model::dispersion::Estimator;
use crate::optimize::slices::{refine_band, slices, Band, Slice};
use crate::optimize::solve::{solve as search, SolveResult};
use crate::optimize::SolveObserver;
use crate::problem::ProblemDoc;

/// Everything `solve` found.
#[derive(Clone, Debug, Serialize)]
pub struct SolveReport {
    pub result: SolveResult<DesignDetails>,
    /// The smallest change of the launch conditions that would null the rocket-only deviation
    /// (one round only; not after an interrupt).
    pub ideal_launch: Option<IdealLaunch>,
    /// Why the ideal launch conditions are missing, when they could not be computed.
    #[serde(skip)]
    pub ideal_launch_error: Option<String>,
    /// The objective along each variable through the optimum, over its whole range (not after
    /// an interrupt, nor when not asked for).
    pub slices: Vec<Slice>,
    /// Per variable: where the optimum sits and its bands (from the slices).
    pub variables: Vec<VariableReport>,
    /// What to build (not after an interrupt).
    pub build_sheet: Option<BuildSheet>,
    /// The launcher's jump: the nominal (perfect) rocket from the optimum's launcher against the
    /// same rocket from its rigid launcher (one round; not after an interrupt). A bias the
    /// aim corrects, not dispersion — but the sights must be set for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nominal_jump: Option<Deviation>,
    /// A Monte Carlo objective: the fixed sample set flown again at the optimum with every
    /// record kept, its statistics with bootstrap intervals for the optimum and its rigid
    /// reference (not after an interrupt).
    pub montecarlo: Option<MonteCarloResult>,
    #[serde(skip)]
    pub montecarlo_records: Vec<SampleRecord>,
    /// The optimum scored again on an independent sample set (the next seed).
    pub out_of_sample: Option<MonteCarloResult>,
    /// The one-rocket proxy beside the Monte Carlo answer.
    pub proxy: Option<ProxyComparison>,
    /// A one-rocket objective: each plane's RMS deviation over the imperfection turned through
    /// [`super::buildsheet::ENVELOPE_DIRECTIONS`] directions, at the optimum and on the rigid
    /// reference (beside the single direction of the file; not after an interrupt).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plane_rms: Option<[PlaneRms; 2]>,
}

/// The tolerance band keeps at least this fraction of the optimum's gain over the rigid
/// reference: ratio ≤ 1 − GAIN_KEPT·(1 − r*) for an optimum of ratio r* < 1. On that absolute
/// scale the band cannot leave the favourable region (a band "within 10 % of the optimum's
/// value" could: from r* = 0.94 it admitted ratios up to 1.04, designs worse than rigid).
pub const GAIN_KEPT: f64 = 0.90;

/// Each band end is located to this fraction of its variable's range (bisection).
pub const BAND_RESOLUTION: f64 = 0.005;

/// The ratio limit of the tolerance band about an optimum of ratio `best` (`None` when the
/// optimum has no gain over rigid to keep).
pub fn tolerance_limit(best: f64) -> Option<f64> {
    (best.is_finite() && best < 1.0).then_some(1.0 - GAIN_KEPT * (1.0 - best))
}

/// One design variable at the optimum.
#[derive(Clone, Debug, Serialize)]
pub struct VariableReport {
    pub key: String,
    pub value: f64,
    /// The optimum lies on a bound of the range searched (a better design may lie beyond it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub on_bound: Option<&'static str>,
    /// The ratio limit of the tolerance band ([`tolerance_limit`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance_limit: Option<f64>,
    /// Where the ratio stays ≤ the tolerance limit (≥ 90 % of the optimum's gain over rigid
    /// kept), the others held at the optimum; its ends located by bisection.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance_band: Option<Band>,
    /// Where the ratio to the rigid reference stays ≤ 1 (the favourable band), likewise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub favourable_band: Option<Band>,
    /// A Monte Carlo objective: the 95 % interval of each band end that is not on a bound
    /// (tolerance band, then favourable band; each [low end, high end]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_intervals: Option<[[Option<[f64; 2]>; 2]; 2]>,
}

/// The interval of a band end where the ratio crosses its limit with slope `slope`, for a
/// ratio known to ± `half_width`: to first order the end moves by half_width / |slope| (over
/// the fixed sample set the ratio's error is mostly common to neighbouring designs, a shift of
/// the curve). Clamped to the variable's range.
fn end_interval(
    end: f64,
    slope: Option<f64>,
    half_width: f64,
    min: f64,
    max: f64,
) -> Option<[f64; 2]> {
    let s = slope.filter(|s| s.is_finite() && *s != 0.0)?.abs();
    let d = half_width / s;
    d.is_finite()
        .then(|| [(end - d).clamp(min, max), (end + d).clamp(min, max)])
}

/// Per variable: the bands along its slice, their ends bisected ([`BAND_RESOLUTION`]) with the
/// points flown added to the slice; with `half_width` (a Monte Carlo objective's ratio
/// interval at the optimum), the ends' intervals.
fn variable_reports(
    objective: &ScenarioObjective,
    best: &[f64],
    best_value: f64,
    slices: &mut [Slice],
    half_width: Option<f64>,
) -> Vec<VariableReport> {
    let limit = tolerance_limit(best_value);
    objective
        .spec()
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let x = best[i];
            let tol = 1e-9 * (v.max - v.min);
            let on_bound = if x <= v.min + tol {
                Some("min")
            } else if x >= v.max - tol {
                Some("max")
            } else {
                None
            };
            let resolution = BAND_RESOLUTION * (v.max - v.min);
            let (tolerance, favourable) = match slices.get(i) {
                None => (None, None),
                Some(s) => rayon::join(
                    || limit.and_then(|l| refine_band(objective, best, i, s, l, resolution)),
                    || refine_band(objective, best, i, s, 1.0, resolution),
                ),
            };
            if let Some(s) = slices.get_mut(i) {
                for b in tolerance.iter().chain(&favourable) {
                    s.add(b.points.iter().copied());
                }
            }
            let band_intervals = half_width
                .filter(|_| tolerance.is_some() || favourable.is_some())
                .map(|hw| {
                    [&tolerance, &favourable].map(|b| match b {
                        None => [None, None],
                        Some(r) => [
                            end_interval(r.band.low, r.slopes[0], hw, v.min, v.max),
                            end_interval(r.band.high, r.slopes[1], hw, v.min, v.max),
                        ],
                    })
                });
            VariableReport {
                key: v.key.clone(),
                value: x,
                on_bound,
                tolerance_limit: limit,
                tolerance_band: tolerance.map(|r| r.band),
                favourable_band: favourable.map(|r| r.band),
                band_intervals,
            }
        })
        .collect()
}

fn spec_objective(o: &ScenarioObjective) -> Dispersion {
    o.spec().objective
}

/// The design objective of a study.
pub fn objective(study: &Study) -> Result<ScenarioObjective, StudyError> {
    let spec = study.design.clone().ok_or_else(|| {
        StudyError::field(
            "design",
            format!(
                "{}: no [design] section (launchopt solve needs design variables)",
                study.doc.source()
            ),
        )
    })?;
    ScenarioObjective::new(
        study.doc.clone(),
        spec,
        study.problem.scenario.clone(),
        study.analysis.directions,
    )
}

/// The design objective of a problem document (its `[design]` section).
pub fn objective_of(doc: ProblemDoc) -> Result<ScenarioObjective, StudyError> {
    objective(&Study::from_doc(doc)?)
}

/// Run the search, then the ideal launch conditions and (when `with_slices`) the slices at its
/// best design.
pub fn solve(
    objective: &ScenarioObjective,
    observer: &dyn SolveObserver,
    stop: &AtomicBool,
    with_slices: bool,
) -> Result<SolveReport, StudyError> {
    let spec = objective.spec();
    let result = search(
        objective,
        &spec.search,
        constraint_names(&spec.constraints),
        observer,
        stop,
    )?;
    let (mut ideal, mut ideal_error) = (None, None);
    if !result.interrupted && matches!(spec.objective, Dispersion::Deviation(_)) {
        let sim = objective.simulator_at(&result.best.x)?;
        match ideal_launch(&sim) {
            Ok(il) => ideal = Some(il),
            Err(e) => ideal_error = Some(e.to_string()),
        }
    }
    let (mut montecarlo, mut montecarlo_records, mut out_of_sample) = (None, Vec::new(), None);
    if !result.interrupted && matches!(spec.objective, Dispersion::MonteCarlo(_)) {
        let mc = objective.montecarlo_at(&result.best.x)?;
        let refs = objective.control_refs();
        let (m, records) = optimum_montecarlo(&mc, spec.montecarlo_samples, refs.as_deref(), stop)?;
        montecarlo = Some(m);
        montecarlo_records = records;
        // Out of sample: the optimum chosen on samples 0 … n − 1 of its seed, scored again on
        // an independent set (the next seed: every sample's stream differs).
        let seed = mc.spec().seed.wrapping_add(1) % (i64::MAX as u64);
        let other = objective.montecarlo_at_seed(&result.best.x, seed)?;
        let (m, _) = optimum_montecarlo(&other, spec.montecarlo_samples, refs.as_deref(), stop)?;
        out_of_sample = Some(m);
    }
    // The proxy is a comparison: a proxy flight that fails leaves it out, not the solve.
    let proxy = match (&montecarlo, result.interrupted) {
        (Some(_), false) => proxy_comparison(objective, &result.best.x, stop).ok(),
        _ => None,
    };
    let mut slices = if result.interrupted || !with_slices {
        Vec::new()
    } else {
        slices_at(objective, &result)
    };
    let half_width = match (&montecarlo, spec.objective) {
        (Some(m), Dispersion::MonteCarlo(stat)) => m
            .ratio_interval(stat)
            .map(|i| 0.5 * (i.high - i.low))
            .filter(|h| h.is_finite()),
        _ => None,
    };
    let variables = variable_reports(
        objective,
        &result.best.x,
        result.best.value,
        &mut slices,
        half_width,
    );
    let build_sheet = if result.interrupted {
        None
    } else {
        Some(build_sheet_at(
            objective,
            &result.best.x,
            &variables,
            &montecarlo_records,
        )?)
    };
    let nominal_jump =
        if result.interrupted || !matches!(spec_objective(objective), Dispersion::Deviation(_)) {
            None
        } else {
            let sim = objective.simulator_at(&result.best.x)?;
            let compliant = sim.nominal().run(false)?.summary.end;
            let rigid = sim.rigid().nominal().run(false)?.summary.end;
            Some(Deviation::between(
                &compliant,
                &rigid,
                sim.scenario().launch.azimuth_rad,
            ))
        };
    // Each plane over the imperfection direction, beside the file's one direction.
    let plane_rms = match (result.interrupted, spec_objective(objective)) {
        (false, Dispersion::Deviation(_)) => {
            let n = super::buildsheet::ENVELOPE_DIRECTIONS;
            let sim = objective.simulator_at(&result.best.x)?;
            Some([
                PlaneRms::over(&sim, n)?,
                PlaneRms::over(&objective.reference_simulator(), n)?,
            ])
        }
        _ => None,
    };
    Ok(SolveReport {
        plane_rms,
        result,
        ideal_launch: ideal,
        ideal_launch_error: ideal_error,
        slices,
        variables,
        build_sheet,
        nominal_jump,
        montecarlo,
        montecarlo_records,
        out_of_sample,
        proxy,
    })
}

/// The build sheet of the design `x`, with each frequency variable's tolerance band as a
/// stiffness band; its launcher loads are the worst of the envelope flights, or with a Monte
/// Carlo objective the drawn lot's (`records`, the optimum's Monte Carlo) at the constraints'
/// percentile beside the largest.
fn build_sheet_at(
    objective: &ScenarioObjective,
    x: &[f64],
    variables: &[VariableReport],
    records: &[SampleRecord],
) -> Result<BuildSheet, StudyError> {
    let sim = objective.simulator_at(x)?;
    let pivot = objective.doc_at(x)?.get("launcher.pivot_to_cg_m");
    let mut sheet = BuildSheet::of(&sim, pivot)?;
    match spec_objective(objective) {
        Dispersion::Deviation(_) => {
            sheet.envelope = Some(super::buildsheet::envelope(
                &sim,
                super::buildsheet::ENVELOPE_DIRECTIONS,
            )?);
        }
        Dispersion::MonteCarlo(_) => {
            let rounds: Vec<_> = records
                .iter()
                .filter_map(|r| match &r.outcome {
                    crate::analysis::montecarlo::Outcome::Flown { rounds } => Some(rounds),
                    _ => None,
                })
                .flatten()
                .map(|o| o.eog)
                .collect();
            if !rounds.is_empty() {
                let p = objective
                    .spec()
                    .constraint_percentile
                    .unwrap_or(crate::problem::DEFAULT_CONSTRAINT_PERCENTILE);
                sheet.envelope = Some(super::buildsheet::Envelope::of_lot(&rounds, p));
            }
        }
        Dispersion::Pattern(_) => {}
    }
    // A frequency variable's tolerance band as a stiffness band: K ∝ f² at a fixed inertia
    // (K = I (2πf)², docs/design.md §3.7).
    for vr in variables {
        let axes: &[&str] = match vr.key.as_str() {
            "launcher.frequency_hz" => &["pitch", "yaw"],
            "launcher.frequency_pitch_hz" => &["pitch"],
            "launcher.frequency_yaw_hz" => &["yaw"],
            _ => &[],
        };
        if let (Some(b), true) = (&vr.tolerance_band, vr.value > 0.0) {
            for j in sheet.joints.iter_mut() {
                if axes.iter().any(|a| j.name == format!("launcher_{a}")) {
                    let k = j.stiffness_nm_per_rad;
                    j.stiffness_band_nm_per_rad = Some([
                        k * (b.low / vr.value).powi(2),
                        k * (b.high / vr.value).powi(2),
                    ]);
                }
            }
        }
    }
    Ok(sheet)
}

/// The slices through the optimum of `result` (the search's global sample joins them).
fn slices_at(objective: &ScenarioObjective, result: &SolveResult<DesignDetails>) -> Vec<Slice> {
    // A Monte Carlo design costs hundreds of flights: a coarser slice, and none of the
    // points about the optimum (the bands' ends are bisected either way).
    let mc = matches!(objective.spec().objective, Dispersion::MonteCarlo(_));
    let known: Vec<_> = result
        .samples
        .iter()
        .chain(std::iter::once(&result.best))
        .cloned()
        .collect();
    slices(
        objective,
        &result.best.x,
        if mc { 9 } else { 25 },
        !mc,
        &known,
    )
}

impl SolveReport {
    /// Whether the best design found beats the rigid launcher (ratio below 1).
    pub fn beats_rigid(&self) -> bool {
        self.result.best.value < 1.0
    }

    /// When no design beats the rigid launcher, the sentence that says so.
    pub fn no_gain_text(&self) -> Option<String> {
        (!self.beats_rigid()).then(|| {
            format!(
                "No design in the searched range beats the rigid launcher: the best ratio is {:.4} (above 1 is worse than rigid). For this objective a rigid launcher is the better choice{}.",
                self.result.best.value,
                if self.result.interrupted {
                    " so far (the search was interrupted)"
                } else {
                    ""
                }
            )
        })
    }
}

/// The one-rocket proxy (the direction-robust angular deviation of one misaligned rocket) at
/// the Monte Carlo optimum, and — for one design variable — the proxy's own optimum over the
/// same range: the two answers a designer would otherwise be given.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProxyComparison {
    /// The proxy rocket's thrust misalignment, rad (the proxy's ratio does not depend on it
    /// while the response is linear).
    pub misalignment_rad: f64,
    /// The proxy's ratio at the Monte Carlo optimum.
    pub ratio_at_optimum: f64,
    /// The proxy's own optimum along the one design variable ([`PROXY_SWEEP`] points over its
    /// range).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub proxy_optimum_x: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub proxy_optimum_ratio: Option<f64>,
}

/// Points of the proxy's own sweep along a single design variable.
pub const PROXY_SWEEP: usize = 25;

fn proxy_comparison(
    objective: &ScenarioObjective,
    x: &[f64],
    stop: &AtomicBool,
) -> Result<ProxyComparison, StudyError> {
    // One milliradian: small enough for a linear response, large against round-off.
    let alpha = 1e-3;
    let at = objective.proxy_at(x, alpha)?.0;
    if !at.is_finite() {
        return Err(StudyError::field(
            "design.objective",
            "the one-rocket proxy is not finite at the optimum",
        ));
    }
    let vars = &objective.spec().variables;
    let (mut best_x, mut best) = (None, None);
    if vars.len() == 1 && !stop.load(std::sync::atomic::Ordering::Relaxed) {
        let v = &vars[0];
        let pts: Vec<f64> = (0..PROXY_SWEEP)
            .map(|i| v.min + (v.max - v.min) * i as f64 / (PROXY_SWEEP - 1) as f64)
            .collect();
        use rayon::prelude::*;
        let vals: Vec<Option<f64>> = pts
            .par_iter()
            .map(|&p| objective.proxy_at(&[p], alpha).ok().map(|r| r.0))
            .collect();
        for (p, r) in pts.iter().zip(vals) {
            if let Some(r) = r.filter(|r| r.is_finite()) {
                if best.is_none_or(|b| r < b) {
                    best = Some(r);
                    best_x = Some(*p);
                }
            }
        }
    }
    Ok(ProxyComparison {
        misalignment_rad: alpha,
        ratio_at_optimum: at,
        proxy_optimum_x: best_x,
        proxy_optimum_ratio: best,
    })
}

/// The optimum's Monte Carlo over samples 0 … n − 1, with its linear map (the error budget;
/// the control variate's surrogate, on the objective's reference sample when it has one).
fn optimum_montecarlo(
    mc: &MonteCarlo,
    n: usize,
    control: Option<&super::objective::Control>,
    stop: &AtomicBool,
) -> Result<(MonteCarloResult, Vec<SampleRecord>), StudyError> {
    let records = mc.run(0..n, stop, &|| {});
    let bootstrap = Bootstrap {
        seed: mc.spec().seed,
        ..Bootstrap::default()
    };
    let interrupted = records.len() < n;
    let mut identity = mc.identity(n, bootstrap);
    let p = mc.input_space().len();
    let cv = mc.spec().estimator == Estimator::ControlVariate;
    if !cv && 2 * p + 1 > n {
        identity.warnings.push(format!(
            "no error budget: its linear map needs {} flights a launcher ({p} drawn inputs), more than the {n} samples of design.montecarlo.n",
            2 * p + 1
        ));
    } else if p > 0 {
        let own;
        let refs = match (mc.spec().estimator, control) {
            (Estimator::ControlVariate, Some(c)) if c.refs.fits(&mc.input_space()) => Some(&c.refs),
            (Estimator::ControlVariate, _) => {
                own = ReferenceInputs::new(mc.spec(), &mc.input_space());
                Some(&own)
            }
            _ => None,
        };
        match mc.linear_model(refs) {
            Ok(l) => identity.linear = Some(l),
            Err(e) if refs.is_some() => return Err(e.into()),
            Err(e) => identity.warnings.push(format!(
                "no error budget: the linear map could not be formed ({e})"
            )),
        }
    }
    Ok((
        MonteCarloResult::of(identity, &records, interrupted),
        records,
    ))
}

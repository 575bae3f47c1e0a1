//! The design objective of a problem (implements `optimize::DesignObjective`): the dispersion
//! measure with the compliant launcher over the same measure with the rigid launcher (Cochran
//! 1980 §4.1), optionally as an RMS over a uniform imperfection direction (docs/design.md §1),
//! plus the constraint values of a design. For several rounds the measure is the tube-exit (or
//! impact) dispersion of the fired ripples over that of the same salvo on the rigid launcher
//! (Christensen & Richardson 1977's "rocket only").
//!
//! It owns a validated problem document and knows nothing of the search.

use std::sync::{Arc, Mutex};

use serde::Serialize;

use super::design::DesignSpec;
use super::StudyError;
use crate::analysis::deviation::Deviation;
use crate::analysis::direction::{
    has_independent_parts, independent_sampled, independent_shortcut, robust, rotated, Robust,
};
use crate::analysis::measure::{Dispersion, Measure, PatternMeasure};
use crate::analysis::montecarlo::estimate::{corrected, with_estimates, Paired, Surrogate};
use crate::analysis::montecarlo::inputs::InputSpace;
use crate::analysis::montecarlo::linear::{ReferenceStats, SideMap};
use crate::analysis::montecarlo::{
    FixedPatterns, FixedStats, MonteCarlo, PatternStats, ReferenceInputs, Side, Statistic,
};
use crate::analysis::pattern::{fire, MotionStats};
use crate::model::dispersion::{Estimator, Sampling};
use crate::model::scenario::Scenario;
use crate::numerics::ErrorKind;
use crate::optimize::{DesignObjective, Evaluated, ObjectiveFailure, Variable};
use crate::problem::{DesignBasis, ProblemDoc};
use crate::sim::{SimError, Simulator, Summary};

/// Derived quantities of one design: the worst case over the flights its objective flies
/// (nominal, and the imperfect rocket at β = 0 and, when robust, β = π/2) and, when the design
/// has constraints, over the build sheet's envelope flights (the imperfection turned to each
/// of [`super::buildsheet::ENVELOPE_DIRECTIONS`] directions): the constraints hold for the
/// worst case the stops and dampers are sized for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Derived {
    pub max_launcher_deflection_rad: f64,
    pub max_launcher_rate_radps: f64,
    pub eog_speed_mps: f64,
    pub max_tipoff_angle_rad: f64,
    pub max_stiffness_nm_per_rad: f64,
    /// With a Monte Carlo objective the single-flight quantities are this percentile of the
    /// fixed sample set's rounds (the EOG speed its lower tail's, 100 − p), not a worst case.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub percentile: Option<f64>,
}

impl Derived {
    /// Per-flight loads at percentile `p` of `rounds` (the EOG speed at 100 − p); the
    /// stiffness is the design's own.
    pub fn at_percentile(
        rounds: &[crate::analysis::montecarlo::run::EogRecord],
        p: f64,
        stiffness: f64,
    ) -> Derived {
        use crate::analysis::montecarlo::stats::quantile;
        let q = |f: &dyn Fn(&crate::analysis::montecarlo::run::EogRecord) -> f64, q: f64| {
            let mut v: Vec<f64> = rounds.iter().map(f).collect();
            quantile(&mut v, q)
        };
        let hi = p / 100.0;
        Derived {
            max_launcher_deflection_rad: q(&|r| r.max_launcher_angle_rad, hi),
            max_launcher_rate_radps: q(&|r| r.max_launcher_rate_radps, hi),
            eog_speed_mps: q(&|r| r.speed_mps, 1.0 - hi),
            max_tipoff_angle_rad: q(&|r| r.max_tipoff_angle_rad, hi),
            max_stiffness_nm_per_rad: stiffness,
            percentile: Some(p),
        }
    }

    /// Each set constraint's value and limit in the angle unit `au`, in
    /// [`super::design::constraint_names`] order: ("12.9 mrad", "13.5 mrad").
    pub fn constraint_text(
        &self,
        c: &super::design::Constraints,
        au: crate::problem::AngleUnit,
    ) -> Vec<(String, String)> {
        let sig = |x: f64| super::buildsheet::sig(x, 4);
        let (a, l) = (au.per_rad(), au.label());
        let angle = |v: f64, lim: f64| {
            (
                format!("{} {l}", sig(a * v)),
                format!("{} {l}", sig(a * lim)),
            )
        };
        let mut v = Vec::new();
        if let Some(lim) = c.max_launcher_deflection_rad {
            v.push(angle(self.max_launcher_deflection_rad, lim));
        }
        if let Some(lim) = c.max_launcher_rate_radps {
            v.push((
                format!("{} {l}/s", sig(a * self.max_launcher_rate_radps)),
                format!("{} {l}/s", sig(a * lim)),
            ));
        }
        if let Some(lim) = c.min_eog_speed_mps {
            v.push((
                format!("{:.2} m/s", self.eog_speed_mps),
                format!("{lim:.2} m/s"),
            ));
        }
        if let Some(lim) = c.max_tipoff_angle_rad {
            v.push(angle(self.max_tipoff_angle_rad, lim));
        }
        if let Some(lim) = c.max_stiffness_nm_per_rad {
            v.push((
                format!("{} N·m/rad", sig(self.max_stiffness_nm_per_rad)),
                format!("{} N·m/rad", sig(lim)),
            ));
        }
        v
    }

    /// What the single-flight values are over, in words.
    pub fn basis_text(&self) -> String {
        match self.percentile {
            Some(p) if p >= 100.0 => "the largest of the fixed sample set's rounds (the EOG speed's: the smallest), as the build sheet's loads".to_string(),
            Some(p) => format!(
                "the {} percentile of the fixed sample set's rounds (the EOG speed's: the {}), as the build sheet's loads",
                super::buildsheet::ordinal(p),
                super::buildsheet::ordinal(100.0 - p)
            ),
            None => format!(
                "the worst of the objective's flights, the nominal rocket and {} imperfection directions, as the build sheet's loads",
                super::buildsheet::ENVELOPE_DIRECTIONS
            ),
        }
    }

    /// The constraint values g ≤ 0 of `c` (relative to each limit), in
    /// [`super::design::constraint_names`] order.
    pub fn constraints(&self, c: &super::design::Constraints) -> Vec<f64> {
        let mut g = Vec::new();
        let over = |value: f64, limit: f64| (value - limit) / limit;
        if let Some(l) = c.max_launcher_deflection_rad {
            g.push(over(self.max_launcher_deflection_rad, l));
        }
        if let Some(l) = c.max_launcher_rate_radps {
            g.push(over(self.max_launcher_rate_radps, l));
        }
        if let Some(l) = c.min_eog_speed_mps {
            g.push((l - self.eog_speed_mps) / l);
        }
        if let Some(l) = c.max_tipoff_angle_rad {
            g.push(over(self.max_tipoff_angle_rad, l));
        }
        if let Some(l) = c.max_stiffness_nm_per_rad {
            g.push(over(self.max_stiffness_nm_per_rad, l));
        }
        g
    }
}

/// The largest torsional stiffness of the simulator's free launcher axes, N·m/rad.
fn max_stiffness(sim: &Simulator) -> f64 {
    sim.first_chain()
        .joints
        .iter()
        .filter(|j| j.free && j.stiffness > 0.0)
        .map(|j| j.stiffness)
        .fold(0.0, f64::max)
}

/// What a salvo design delivers: tube-exit statistics (rad, rad/s) and the launcher's modes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SalvoOutcome {
    pub measured: MotionStats,
    pub deterministic: MotionStats,
    pub random: MotionStats,
    pub rigid: MotionStats,
    pub modes_loaded_hz: Vec<f64>,
    pub modes_after_hz: Vec<f64>,
}

/// What an evaluation of a design reports beyond its ratio and constraints.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DesignDetails {
    /// The measure with this launcher, and with the rigid launcher.
    pub measure: f64,
    pub rigid_measure: f64,
    /// Deviation at the file's imperfection direction (one round).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<Deviation>,
    /// Derived quantities the constraints bound (one round).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derived: Option<Derived>,
    /// The fired salvo's statistics (several rounds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub salvo: Option<SalvoOutcome>,
    /// The Monte Carlo statistics of the fixed sample set (a Monte Carlo objective).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub montecarlo: Option<FixedStats>,
}

/// One evaluated design.
pub type Evaluation = Evaluated<DesignDetails>;

/// A rigid-launcher measure and, for a salvo, its statistics.
type RigidValue = (f64, Option<MotionStats>);

/// The objective of a problem's `[design]` section.
pub struct ScenarioObjective {
    doc: ProblemDoc,
    spec: DesignSpec,
    base: Simulator,
    /// Directions for a sampled robust measure (`[analysis] directions`).
    directions: usize,
    /// Rigid-launcher results by canonical rigid scenario (the rigid baseline does not depend
    /// on the launcher's frequencies or inertias, so most designs share one). Values are pure
    /// functions of the key, so the cache cannot make results depend on thread timing.
    rigid_cache: Mutex<Vec<(Scenario, RigidValue)>>,
    /// The rigid side of the fixed Monte Carlo sample set, by rigid scenario (same reasoning).
    rigid_samples: Mutex<Vec<(Scenario, Arc<Side>)>>,
    /// The rigid launcher of the problem as written, flown once: the fixed reference of
    /// `design.basis = "rigid_reference"`.
    reference: Reference,
    /// The control variate's inputs, built once: the same draws for every design.
    control: Mutex<Option<Arc<Control>>>,
}

/// What every design of a control-variate Monte Carlo objective shares: the input space,
/// its reference sample and the inputs u of samples 0 … n − 1.
pub struct Control {
    pub space: InputSpace,
    pub refs: ReferenceInputs,
    pub inputs: Vec<Vec<f64>>,
}

/// The rigid reference's measure (and what a report shows of it).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Reference {
    /// The objective's measure on the rigid launcher of the problem as written.
    pub measure: f64,
    /// Its deviation at the file's imperfection direction (one round).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<Deviation>,
    /// Its tube-exit statistics (a salvo).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub salvo: Option<MotionStats>,
    /// Its side of the fixed Monte Carlo sample set, and its nominal point.
    #[serde(skip)]
    pub montecarlo_side: Option<Arc<Side>>,
    #[serde(skip)]
    pub montecarlo_nominal_m: [f64; 2],
    /// Its linear map and the map's reference statistics (a control-variate objective).
    #[serde(skip)]
    pub montecarlo_map: Option<Arc<(SideMap, ReferenceStats)>>,
}

fn design_error(x: &[f64], kind: ErrorKind, e: impl std::fmt::Display) -> ObjectiveFailure {
    ObjectiveFailure::new(kind, format!("design {x:?}: {e}"))
}

impl ScenarioObjective {
    /// Check the design section against the document: every variable must be a numeric key
    /// whose bounds are valid problem values and which changes the scenario between them.
    pub fn new(
        doc: ProblemDoc,
        spec: DesignSpec,
        scenario: Scenario,
        directions: usize,
    ) -> Result<ScenarioObjective, StudyError> {
        check_variables(&doc, &spec)?;
        let base = Simulator::new(scenario)?;
        let mut obj = ScenarioObjective {
            doc,
            spec,
            base,
            directions,
            rigid_cache: Mutex::new(Vec::new()),
            rigid_samples: Mutex::new(Vec::new()),
            reference: Reference::default(),
            control: Mutex::new(None),
        };
        obj.reference = obj.fly_reference()?;
        match obj.spec.objective {
            Dispersion::Pattern(m) => obj.check_pattern_bounds(&format!("salvo's {}", m.name()))?,
            Dispersion::MonteCarlo(m) => {
                obj.check_pattern_bounds(&format!("Monte Carlo {}", m.name()))?
            }
            Dispersion::Deviation(_) => {}
        }
        Ok(obj)
    }

    /// Every bound must fly (a firing interval shorter than the rail time, rounds that do not
    /// land within end.max_time_s, perfect rockets with nothing to compare, …), and each
    /// variable must move the objective: a key can change the scenario without changing what is
    /// measured.
    fn check_pattern_bounds(&self, measure: &str) -> Result<(), StudyError> {
        let centre: Vec<f64> = self
            .spec
            .variables
            .iter()
            .map(|v| v.snap(0.5 * (v.min + v.max)))
            .collect();
        for (i, v) in self.spec.variables.iter().enumerate() {
            let mut values = Vec::new();
            for (which, b) in [("min", v.min), ("max", v.max)] {
                let mut x = centre.clone();
                x[i] = b;
                let e = self.evaluate(&x).map_err(|e| {
                    let message = format!(
                        "design.variable[{i}].{which}: {} = {b} cannot be evaluated: {}",
                        v.key, e.message
                    );
                    match e.kind {
                        // A numerical failure (integration, too many failed Monte Carlo
                        // samples) is not the input's fault: exit 1, not 2.
                        ErrorKind::Numerical => {
                            StudyError::Optimize(crate::optimize::OptimizeError::Objective(
                                ObjectiveFailure::new(ErrorKind::Numerical, message),
                            ))
                        }
                        _ => StudyError::field(
                            &format!("design.variable[{i}].{which}"),
                            format!("{} = {b} cannot be evaluated: {}", v.key, e.message),
                        ),
                    }
                })?;
                values.push(e.details.measure);
            }
            if values[0] == values[1] {
                return Err(StudyError::field(
                    &format!("design.variable[{i}].key"),
                    format!(
                        "'{}' does not change the {measure} between its bounds",
                        v.key,
                    ),
                ));
            }
        }
        Ok(())
    }

    pub fn spec(&self) -> &DesignSpec {
        &self.spec
    }

    /// The scenario of the problem as written.
    pub fn base_scenario(&self) -> &Scenario {
        self.base.scenario()
    }

    /// The rigid reference's simulator: the problem as written, every launcher joint locked.
    pub fn reference_simulator(&self) -> Simulator {
        self.base.rigid()
    }

    /// The rigid reference: the rigid launcher of the problem as written.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// Fly the rigid reference once (the objective's measure on the problem as written with
    /// every launcher joint locked).
    fn fly_reference(&self) -> Result<Reference, StudyError> {
        let reference_error = |e: &dyn std::fmt::Display| {
            StudyError::field(
                "design.objective",
                format!(
                    "the rigid reference (the problem as written, launcher locked) cannot be evaluated: {e}"
                ),
            )
        };
        let r = match self.spec.objective {
            Dispersion::Deviation(m) => {
                let (v, d, _) = self
                    .measure_of(&self.base.rigid(), m)
                    .map_err(|e| reference_error(&e))?;
                Reference {
                    measure: v,
                    deviation: Some(d),
                    ..Reference::default()
                }
            }
            Dispersion::Pattern(m) => {
                let mut key = self.base.scenario().rigid();
                key.rounds.interval_s = 1.0;
                let sim = self.base.variant(key).map_err(|e| reference_error(&e))?;
                let r = fire("", &sim).map_err(|e| reference_error(&e))?;
                Reference {
                    measure: m.value(&r.stats).ok_or_else(|| {
                        reference_error(&"no impact statistics (a rocket did not reach the ground within end.max_time_s)")
                    })?,
                    salvo: Some(r.stats.measured),
                    ..Reference::default()
                }
            }
            Dispersion::MonteCarlo(stat) => {
                let mc = MonteCarlo::reusing(&self.doc, Some(&self.base))
                    .map_err(|e| reference_error(&e))?;
                mc.spec()
                    .check_samples(self.spec.montecarlo_samples, "design.montecarlo.n")
                    .map_err(|e| StudyError::field("design.montecarlo.n", e))?;
                let side = mc.side(self.spec.montecarlo_samples, true);
                let flown: Vec<[f64; 2]> = side
                    .iter()
                    .filter_map(|s| s.as_ref().ok())
                    .flatten()
                    .copied()
                    .collect();
                let aim = mc.nominal().rigid_m;
                let mut measure = stat.of(&flown, aim);
                let mut map = None;
                if mc.spec().estimator == Estimator::ControlVariate {
                    let control = self.control(&mc).map_err(|e| reference_error(&e))?;
                    let m = mc
                        .side_map(&control.space, true)
                        .map_err(|e| reference_error(&e))?;
                    let r = m.reference(&control.space, Some(&control.refs), aim);
                    let hat = surrogate_side(&control, &m, &side);
                    measure = measure - stat.of(&hat, aim) + reference_value(stat, &r);
                    map = Some(Arc::new((m, r)));
                }
                Reference {
                    measure,
                    montecarlo_side: Some(Arc::new(side)),
                    montecarlo_nominal_m: aim,
                    montecarlo_map: map,
                    ..Reference::default()
                }
            }
        };
        if !(r.measure.is_finite() && r.measure > 0.0) {
            return Err(StudyError::field(
                "design.objective",
                format!(
                    "'{}' is {} on the rigid reference (the problem as written, launcher locked): there is nothing to compare a design with{}",
                    self.spec.objective.name(),
                    r.measure,
                    suggestion(self.spec.objective)
                ),
            ));
        }
        Ok(r)
    }

    pub fn doc(&self) -> &ProblemDoc {
        &self.doc
    }

    /// The problem document with the design applied.
    pub fn doc_at(&self, x: &[f64]) -> Result<ProblemDoc, StudyError> {
        let mut d = self.doc.clone();
        for (v, &xi) in self.spec.variables.iter().zip(x) {
            d.set(&v.key, v.snap(xi))?;
        }
        Ok(d)
    }

    /// The simulator of a design (the rail twist reused when the design does not change it).
    pub fn simulator_at(&self, x: &[f64]) -> Result<Simulator, StudyError> {
        let scenario = self.doc_at(x)?.validate()?.scenario;
        Ok(self.base.variant(scenario)?)
    }

    /// The measure (RMS over the imperfection direction when robust), the deviation at the
    /// file's direction, and the summaries of every flight flown for it — the constraints take
    /// the worst case over all of them (the nominal rocket moves the launcher too).
    fn measure_of(
        &self,
        sim: &Simulator,
        m: Measure,
    ) -> Result<(f64, Deviation, Vec<Summary>), SimError> {
        let nominal = sim.nominal().run(false)?.summary;
        let perturbed = sim.run(false)?.summary;
        let d0 = Deviation::between(
            &perturbed.end,
            &nominal.end,
            sim.scenario().launch.azimuth_rad,
        );
        let sq = |d: &Deviation| {
            let v = m.vector(d);
            v[0] * v[0] + v[1] * v[1]
        };
        let mut flights = vec![nominal.clone(), perturbed];
        let imperfection = sim.scenario().rocket.imperfection;
        let turned = || {
            let mut s = sim.scenario().clone();
            s.rocket.imperfection = rotated(&imperfection, std::f64::consts::FRAC_PI_2);
            sim.with_scenario(s)
        };
        let value = match self.spec.robust {
            Robust::None => sq(&d0).sqrt(),
            // Thrust imperfection and imbalance present together: independent directions.
            Robust::Shortcut if has_independent_parts(&imperfection) => {
                let (v, more) = independent_shortcut(sim, m, &nominal)?;
                flights.extend(more);
                v
            }
            Robust::Sampled if has_independent_parts(&imperfection) => {
                flights.push(turned().run(false)?.summary);
                let n = (self.directions as f64).sqrt().ceil() as usize;
                independent_sampled(sim, m, n.max(4), &nominal)?
            }
            Robust::Shortcut | Robust::Sampled => {
                let p90 = turned().run(false)?.summary;
                let d90 =
                    Deviation::between(&p90.end, &nominal.end, sim.scenario().launch.azimuth_rad);
                flights.push(p90);
                match self.spec.robust {
                    Robust::Sampled => robust(sim, m, self.directions)?.sampled,
                    _ => (0.5 * (sq(&d0) + sq(&d90))).sqrt(),
                }
            }
        };
        Ok((value, d0, flights))
    }

    fn cached(&self, key: &Scenario) -> Option<(f64, Option<MotionStats>)> {
        self.rigid_cache
            .lock()
            .ok()
            .and_then(|c| c.iter().find(|(k, _)| k == key).map(|(_, v)| *v))
    }

    fn remember(&self, key: Scenario, v: (f64, Option<MotionStats>)) {
        if let Ok(mut c) = self.rigid_cache.lock() {
            if !c.iter().any(|(k, _)| *k == key) {
                c.push((key, v));
            }
        }
    }

    fn evaluate_deviation(&self, xs: Vec<f64>, m: Measure) -> Result<Evaluation, ObjectiveFailure> {
        let sim = self
            .simulator_at(&xs)
            .map_err(|e| design_error(&xs, e.kind(), e))?;
        let fail = |e: SimError| design_error(&xs, e.kind(), e);
        let (measure, deviation, mut flights) = self.measure_of(&sim, m).map_err(fail)?;
        // A single-flight constraint holds for the worst case the build sheet sizes the
        // hardware for: the imperfection turned to every one of its directions.
        let c = &self.spec.constraints;
        if c.max_launcher_deflection_rad.is_some()
            || c.max_launcher_rate_radps.is_some()
            || c.min_eog_speed_mps.is_some()
            || c.max_tipoff_angle_rad.is_some()
        {
            flights.extend(
                super::buildsheet::envelope_flights(&sim, super::buildsheet::ENVELOPE_DIRECTIONS)
                    .map_err(fail)?,
            );
        }
        let worst = |f: &dyn Fn(&Summary) -> f64| flights.iter().map(f).fold(0.0, f64::max);
        let rigid_measure = match self.spec.basis {
            DesignBasis::RigidReference => self.reference.measure,
            DesignBasis::OwnRigid => {
                let key = sim.scenario().rigid();
                match self.cached(&key) {
                    Some((v, _)) => v,
                    None => {
                        let v = self.measure_of(&sim.rigid(), m).map_err(fail)?.0;
                        self.remember(key, (v, None));
                        v
                    }
                }
            }
        };
        let stiffness = max_stiffness(&sim);
        let derived = Derived {
            max_launcher_deflection_rad: worst(&|s| s.contact.max_launcher_angle_rad),
            max_launcher_rate_radps: worst(&|s| s.contact.max_launcher_rate_radps),
            eog_speed_mps: flights
                .iter()
                .map(|s| s.eog.speed_mps)
                .fold(f64::INFINITY, f64::min),
            max_tipoff_angle_rad: worst(&|s| s.contact.max_tipoff_angle_rad),
            max_stiffness_nm_per_rad: stiffness,
            percentile: None,
        };
        let g = derived.constraints(&self.spec.constraints);
        let ratio = measure / rigid_measure;
        if !ratio.is_finite() {
            return Err(design_error(&xs, ErrorKind::Input, format!(
                "the objective is not finite (rigid-launcher measure {rigid_measure}: a rocket with no imperfection has nothing to correct)"
            )));
        }
        Ok(Evaluated {
            x: xs,
            value: ratio,
            constraints: g,
            details: DesignDetails {
                measure,
                rigid_measure,
                deviation: Some(deviation),
                derived: Some(derived),
                salvo: None,
                montecarlo: None,
            },
            failure: None,
            failure_kind: None,
        })
    }

    /// A salvo design: fire its ripples, and the rigid-launcher salvo (cached). The rigid salvo
    /// is keyed with its firing interval set to 1 s: on a locked launcher the interval changes
    /// nothing, so every interval design shares one rigid baseline.
    fn evaluate_pattern(
        &self,
        xs: Vec<f64>,
        measure: PatternMeasure,
    ) -> Result<Evaluation, ObjectiveFailure> {
        let sim = self
            .simulator_at(&xs)
            .map_err(|e| design_error(&xs, e.kind(), e))?;
        let fail = |e: SimError| design_error(&xs, e.kind(), e);
        let report = fire("", &sim).map_err(fail)?;
        let no_impact = || {
            design_error(
                &xs,
                ErrorKind::Input,
                "no impact statistics (a rocket did not reach the ground within end.max_time_s)",
            )
        };
        let value = measure.value(&report.stats).ok_or_else(no_impact)?;
        let mut key = sim.scenario().rigid();
        key.rounds.interval_s = 1.0;
        let reference = match (self.spec.basis, &self.reference.salvo) {
            (DesignBasis::RigidReference, Some(stats)) => Some((self.reference.measure, *stats)),
            _ => None,
        };
        let (rigid_measure, rigid_stats) = match reference.or_else(|| match self.cached(&key) {
            Some((v, Some(stats))) => Some((v, stats)),
            _ => None,
        }) {
            Some(v) => v,
            None => {
                let r = fire("", &sim.variant(key.clone()).map_err(fail)?).map_err(fail)?;
                let v = (
                    measure.value(&r.stats).ok_or_else(no_impact)?,
                    r.stats.measured,
                );
                self.remember(key, (v.0, Some(v.1)));
                v
            }
        };
        let ratio = value / rigid_measure;
        if !ratio.is_finite() {
            return Err(design_error(&xs, ErrorKind::Input, format!(
                "the objective is not finite (rigid-launcher measure {rigid_measure}: perfect rockets on a rigid launcher have no dispersion to compare with)"
            )));
        }
        Ok(Evaluated {
            x: xs,
            value: ratio,
            constraints: Vec::new(),
            details: DesignDetails {
                measure: value,
                rigid_measure,
                deviation: None,
                derived: None,
                salvo: Some(SalvoOutcome {
                    measured: report.stats.measured,
                    deterministic: report.stats.deterministic,
                    random: report.stats.random,
                    rigid: rigid_stats,
                    modes_loaded_hz: report.modes_loaded_hz,
                    modes_after_hz: report.modes_after_hz,
                }),
                montecarlo: None,
            },
            failure: None,
            failure_kind: None,
        })
    }
}

impl ScenarioObjective {
    /// The rigid side of the fixed sample set for `mc`'s design: flown once per rigid
    /// reference. Concurrent designs may both fly a missing side; the first stored wins, and
    /// both are the same numbers (a pure function of the key).
    fn rigid_side(&self, mc: &MonteCarlo, n: usize) -> Arc<Side> {
        let key = mc.rigid_key();
        let found = self.rigid_samples.lock().ok().and_then(|c| {
            c.iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| Arc::clone(v))
        });
        if let Some(v) = found {
            return v;
        }
        let side = Arc::new(mc.side(n, true));
        if let Ok(mut c) = self.rigid_samples.lock() {
            if !c.iter().any(|(k, _)| *k == key) {
                c.push((key, Arc::clone(&side)));
            }
        }
        side
    }

    /// The Monte Carlo of a design: its problem document, with the base simulator's rail.
    pub fn montecarlo_at(&self, x: &[f64]) -> Result<MonteCarlo, StudyError> {
        Ok(MonteCarlo::reusing(&self.doc_at(x)?, Some(&self.base))?)
    }

    /// The Monte Carlo of a design on another seed (the out-of-sample check).
    pub fn montecarlo_at_seed(&self, x: &[f64], seed: u64) -> Result<MonteCarlo, StudyError> {
        let mut d = self.doc_at(x)?;
        d.set_value("dispersion.seed", toml::Value::Integer(seed as i64))?;
        Ok(MonteCarlo::reusing(&d, Some(&self.base))?)
    }

    /// The one-rocket proxy at design `x` (docs/design.md §1.6.1): the direction-robust
    /// angular deviation at the end condition (two-flight shortcut, Cochran 1980 §4.1) of one
    /// rocket whose only imperfection is a thrust misalignment `alpha_rad`, over the same on
    /// the rigid launcher — what the one-rocket objectives optimise, at this problem's launch.
    /// Returns (ratio, compliant, rigid), rad.
    pub fn proxy_at(&self, x: &[f64], alpha_rad: f64) -> Result<(f64, f64, f64), StudyError> {
        let base = self.simulator_at(x)?;
        let mut s = base.scenario().clone();
        let imperfection = crate::model::imperfection::Imperfection {
            alpha_y: alpha_rad,
            ..Default::default()
        };
        s.rocket.imperfection = imperfection;
        let sim = base.with_scenario(s);
        let rms = |sim: &Simulator| -> Result<f64, SimError> {
            let az = sim.scenario().launch.azimuth_rad;
            let nominal = sim.nominal().run(false)?.summary;
            let mut turned = sim.scenario().clone();
            turned.rocket.imperfection = rotated(&imperfection, std::f64::consts::FRAC_PI_2);
            let sq = |p: &Summary| {
                let v = Measure::Angular.vector(&Deviation::between(&p.end, &nominal.end, az));
                v[0] * v[0] + v[1] * v[1]
            };
            let p0 = sim.run(false)?.summary;
            let p90 = sim.with_scenario(turned).run(false)?.summary;
            Ok((0.5 * (sq(&p0) + sq(&p90))).sqrt())
        };
        let c = rms(&sim)?;
        let r = rms(&sim.rigid())?;
        Ok((c / r, c, r))
    }

    /// The control variate's reference sample, when the objective has one.
    pub fn control_refs(&self) -> Option<Arc<Control>> {
        self.control.lock().ok().and_then(|c| c.clone())
    }

    /// A Monte Carlo design: the statistic over the fixed sample set from this launcher, over
    /// the same from its rigid reference (common random numbers: the same samples on both,
    /// and for every design).
    fn evaluate_montecarlo(
        &self,
        xs: Vec<f64>,
        stat: Statistic,
    ) -> Result<Evaluation, ObjectiveFailure> {
        let mc = self
            .montecarlo_at(&xs)
            .map_err(|e| design_error(&xs, e.kind(), e))?;
        let n = self.spec.montecarlo_samples;
        // The single-flight limits hold at a percentile of the rounds flown: their records
        // are kept when there are limits.
        let limits = super::design::has_single_flight(&self.spec.constraints)
            || self.spec.constraints.max_stiffness_nm_per_rad.is_some();
        let (compliant, loads) = if limits {
            mc.side_with_records(n, false)
        } else {
            (mc.side(n, false), Vec::new())
        };
        let (rigid, rigid_nominal) = match (self.spec.basis, &self.reference.montecarlo_side) {
            (DesignBasis::RigidReference, Some(side)) => {
                (Arc::clone(side), self.reference.montecarlo_nominal_m)
            }
            _ => (self.rigid_side(&mc, n), mc.nominal().rigid_m),
        };
        let pairs = FixedPatterns::pair(&compliant, &rigid);
        let allowed = mc.spec().max_failure_fraction * n as f64;
        if pairs.failed.len() as f64 > allowed || pairs.compliant.len() < 2 {
            let (i, side, why) = pairs.failed.first().cloned().unwrap_or_default();
            return Err(design_error(
                &xs,
                ErrorKind::Numerical,
                format!(
                    "{} of the {n} Monte Carlo samples failed, more than dispersion.max_failure_fraction = {} (first: sample {i} on the {side} launcher: {why})",
                    pairs.failed.len(),
                    mc.spec().max_failure_fraction
                ),
            ));
        }
        let mut stats = FixedStats::of(&mc, &pairs, rigid_nominal);
        if mc.spec().estimator == Estimator::ControlVariate || !mc.spec().sampling.is_random() {
            stats = self
                .estimated(&mc, &compliant, &rigid, stats, rigid_nominal)
                .map_err(|e| design_error(&xs, e.kind(), e))?;
        }
        let (measure, rigid_measure) = stats.values(stat);
        let ratio = measure / rigid_measure;
        if !ratio.is_finite() {
            return Err(design_error(&xs, ErrorKind::Input, format!(
                "the objective is not finite (rigid-launcher {} = {rigid_measure}: the drawn rockets do not scatter)",
                stat.name()
            )));
        }
        let derived = limits.then(|| {
            let rounds: Vec<_> = loads.into_iter().flatten().collect();
            let p = self
                .spec
                .constraint_percentile
                .unwrap_or(crate::problem::DEFAULT_CONSTRAINT_PERCENTILE);
            Derived::at_percentile(&rounds, p, max_stiffness(mc.simulator_base()))
        });
        Ok(Evaluated {
            x: xs,
            value: ratio,
            constraints: derived
                .map(|d| d.constraints(&self.spec.constraints))
                .unwrap_or_default(),
            details: DesignDetails {
                measure,
                rigid_measure,
                deviation: None,
                derived,
                salvo: None,
                montecarlo: Some(stats),
            },
            failure: None,
            failure_kind: None,
        })
    }
}

/// The surrogate points of a side's flown samples (the failed ones left out).
fn surrogate_side(control: &Control, map: &SideMap, side: &Side) -> Vec<[f64; 2]> {
    let mean = control.space.means();
    side.iter()
        .zip(&control.inputs)
        .filter(|(s, _)| s.is_ok())
        .flat_map(|(_, u)| map.predict(u, &mean))
        .collect()
}

/// The reference value of `stat` for ŷ.
fn reference_value(stat: Statistic, r: &ReferenceStats) -> f64 {
    match stat {
        Statistic::Cep => r.cep_m,
        Statistic::CepAim => r.cep_aim_m,
        Statistic::SigmaRange => r.sigma_range_m,
        Statistic::SigmaDeflection => r.sigma_deflection_m,
        Statistic::EllipseArea => r.ellipse.area_m2,
    }
}

impl ScenarioObjective {
    /// The shared control-variate inputs when they are this design's (a design variable may
    /// change what is drawn: then the design gets its own, built afresh).
    fn control_for(&self, mc: &MonteCarlo) -> Result<Arc<Control>, StudyError> {
        let shared = self.control(mc)?;
        let space = mc.input_space();
        if shared.refs.fits(&space) {
            return Ok(shared);
        }
        let refs = ReferenceInputs::new(mc.spec(), &space);
        let inputs = (0..self.spec.montecarlo_samples)
            .map(|i| space.values(&mc.draw(i)))
            .collect();
        Ok(Arc::new(Control {
            space,
            refs,
            inputs,
        }))
    }

    /// The control variate's shared inputs, built on first use.
    fn control(&self, mc: &MonteCarlo) -> Result<Arc<Control>, StudyError> {
        if let Some(c) = self.control.lock().ok().and_then(|c| c.clone()) {
            return Ok(c);
        }
        let space = mc.input_space();
        let refs = ReferenceInputs::new(mc.spec(), &space);
        let inputs = (0..self.spec.montecarlo_samples)
            .map(|i| space.values(&mc.draw(i)))
            .collect();
        let c = Arc::new(Control {
            space,
            refs,
            inputs,
        });
        if let Ok(mut slot) = self.control.lock() {
            if slot.is_none() {
                *slot = Some(Arc::clone(&c));
            }
        }
        Ok(c)
    }

    /// A design's fixed-set statistics by the problem's estimator: with the control variate,
    /// corrected by this design's linear map (2p flights; the rigid reference's from the
    /// reference when the basis is fixed); with Sobol' sampling, the mean of the scrambles'
    /// estimates — the same values `montecarlo` reports for this design.
    fn estimated(
        &self,
        mc: &MonteCarlo,
        compliant: &Side,
        rigid: &Side,
        stats: FixedStats,
        aim: [f64; 2],
    ) -> Result<FixedStats, StudyError> {
        let both: Vec<bool> = compliant
            .iter()
            .zip(rigid)
            .map(|(c, r)| c.is_ok() && r.is_ok())
            .collect();
        let flat = |side: &Side| -> Vec<[f64; 2]> {
            side.iter()
                .zip(&both)
                .filter(|(_, &b)| b)
                .filter_map(|(s, _)| s.as_ref().ok())
                .flatten()
                .copied()
                .collect()
        };
        let (yc, yr) = (flat(compliant), flat(rigid));
        let cluster = mc.rounds();
        let scrambles = match mc.spec().sampling {
            Sampling::Random => None,
            Sampling::Sobol { scrambles } => Some((
                (0..both.len())
                    .filter(|&i| both[i])
                    .map(|i| i % scrambles.max(1))
                    .collect::<Vec<_>>(),
                scrambles,
            )),
        };
        let mut out = stats;
        let maps = if mc.spec().estimator == Estimator::ControlVariate {
            let control = self.control_for(mc)?;
            let cmap = mc.side_map(&control.space, false)?;
            let cref = cmap.reference(&control.space, Some(&control.refs), aim);
            let rmap = match (self.spec.basis, &self.reference.montecarlo_map) {
                (DesignBasis::RigidReference, Some(m))
                    if m.0.columns.len() == control.space.len() =>
                {
                    Arc::clone(m)
                }
                _ => {
                    let m = mc.side_map(&control.space, true)?;
                    let r = m.reference(&control.space, Some(&control.refs), aim);
                    Arc::new((m, r))
                }
            };
            let mask: Side = compliant
                .iter()
                .zip(&both)
                .map(|(c, &b)| if b { c.clone() } else { Err(String::new()) })
                .collect();
            let ch = surrogate_side(&control, &cmap, &mask);
            let rh = surrogate_side(&control, &rmap.0, &mask);
            let hc = PatternStats::of(&ch, mc.nominal().compliant_m, aim);
            let hr = PatternStats::of(&rh, aim, aim);
            out.compliant = corrected(&out.compliant, &hc, &cref);
            out.rigid = corrected(&out.rigid, &hr, &rmap.1);
            Some((ch, rh, cref, rmap))
        } else {
            None
        };
        let paired = Paired {
            compliant: &yc,
            rigid: &yr,
            aims: [aim; 2],
            surrogate: maps.as_ref().map(|(ch, rh, cref, rmap)| Surrogate {
                compliant: ch,
                rigid: rh,
                compliant_reference: cref,
                rigid_reference: &rmap.1,
            }),
            scrambles,
            cluster,
        };
        let (vc, vr) = paired.estimate();
        out.compliant = with_estimates(out.compliant, vc);
        out.rigid = with_estimates(out.rigid, vr);
        Ok(out)
    }
}

impl DesignObjective for ScenarioObjective {
    type Details = DesignDetails;

    fn variables(&self) -> &[Variable] {
        &self.spec.variables
    }

    fn constraint_count(&self) -> usize {
        super::design::constraint_names(&self.spec.constraints).len()
    }

    /// Evaluate a design vector (values are snapped to the variables' grids and bounds).
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, ObjectiveFailure> {
        let xs: Vec<f64> = self
            .spec
            .variables
            .iter()
            .zip(x)
            .map(|(v, &xi)| v.snap(xi))
            .collect();
        match self.spec.objective {
            Dispersion::Deviation(m) => self.evaluate_deviation(xs, m),
            Dispersion::Pattern(m) => self.evaluate_pattern(xs, m),
            Dispersion::MonteCarlo(m) => self.evaluate_montecarlo(xs, m),
        }
    }
}

/// Every design variable must be a key whose bounds give valid problems, and which changes the
/// scenario between them: a key the scenario ignores (the frequency of a locked axis, a shared
/// key overridden by per-axis keys) would make a flat, meaningless design variable.
fn check_variables(doc: &ProblemDoc, spec: &DesignSpec) -> Result<(), StudyError> {
    for (i, v) in spec.variables.iter().enumerate() {
        // Numerical settings, random seeds and sample sizes are numbers in the file but not
        // designs: they change the answer's accuracy or its draw, not the launcher.
        let k = v.key.as_str();
        if k.starts_with("integrator.")
            || k.starts_with("design.")
            || k.ends_with(".seed")
            || k == "salvo.ripples"
            || k == "analysis.directions"
            || k.starts_with("dispersion.")
        {
            return Err(StudyError::field(
                &format!("design.variable[{i}].key"),
                format!("'{k}' is a numerical setting, seed, sample size or tolerance, not a design variable"),
            ));
        }
        let mut scenarios = Vec::new();
        for (which, x) in [("min", v.min), ("max", v.max)] {
            let q = doc
                .with(&v.key, x)
                .and_then(|d| d.validate())
                .map_err(|e| {
                    StudyError::field(
                        &format!("design.variable[{i}].{which}"),
                        format!("{} = {x} is not a valid problem: {e}", v.key),
                    )
                })?;
            scenarios.push(q.scenario);
        }
        if scenarios[0] == scenarios[1] {
            return Err(StudyError::field(
                &format!("design.variable[{i}].key"),
                format!(
                    "'{}' does not change the scenario between its bounds (a locked axis, or a shared key overridden by per-axis keys?)",
                    v.key
                ),
            ));
        }
    }
    Ok(())
}

/// The measures that may apply when `objective` has nothing to compare with.
fn suggestion(objective: Dispersion) -> String {
    match objective {
        Dispersion::Deviation(Measure::PsiW) => {
            " (the imperfection moves the rocket in the pitch plane only? try \"gamma\" or the combined \"angular\")".into()
        }
        Dispersion::Deviation(Measure::Gamma) => {
            " (the imperfection moves the rocket in the yaw plane only? try \"psi_w\" or the combined \"angular\")".into()
        }
        Dispersion::Deviation(Measure::Y) => " (try \"z\" or \"lateral\")".into(),
        Dispersion::Deviation(Measure::Z) => " (try \"y\" or \"lateral\")".into(),
        Dispersion::Deviation(_) => {
            " (a rocket with no imperfection has nothing to correct: give [imperfections])".into()
        }
        Dispersion::Pattern(_) => {
            " (perfect rockets on a rigid launcher: give [salvo.imperfections])".into()
        }
        Dispersion::MonteCarlo(_) => " (give [dispersion] tolerances that scatter the rockets)".into(),
    }
}

//! The design objective: the dispersion measure with the compliant launcher over the same
//! measure with the rigid launcher (Cochran 1980 §4.1), optionally as an RMS over a uniform
//! imperfection direction (DESIGN.md §1), plus the constraint values of a design. On a salvo
//! problem the measure is the tube-exit (or impact) dispersion of the fired ripples over that
//! of the same salvo on the rigid launcher (Christensen & Richardson 1977's "rocket only").
//!
//! It owns a validated problem document and knows nothing of the search; the search sees only
//! `evaluate(x)` on design vectors.

use std::sync::Mutex;

use serde::Serialize;

use super::design::{DesignSpec, Goal, Variable};
use crate::analysis::deviation::{Deviation, Measure};
use crate::analysis::direction::{
    has_independent_parts, independent_sampled, independent_shortcut, robust, rotated,
};
use crate::analysis::salvo::{fire, MotionStats, SalvoMeasure};
use crate::model::salvo::Salvo;
use crate::model::system::System;
use crate::problem::{ProblemDoc, Robust};
use crate::sim::salvo::SalvoSimulator;
use crate::sim::trajectory::{SimError, Simulator, Summary};

/// Derived quantities of one design: the worst case over the flights its objective flies
/// (nominal, and the imperfect rocket at β = 0 and, when robust, β = π/2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Derived {
    pub max_launcher_deflection_rad: f64,
    pub max_launcher_rate_radps: f64,
    pub eog_speed_mps: f64,
    pub max_tipoff_angle_rad: f64,
    pub max_stiffness_nm_per_rad: f64,
}

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Design-variable values (snapped to their grids).
    pub x: Vec<f64>,
    /// Measure with this launcher / measure with the rigid launcher.
    pub ratio: f64,
    pub measure: f64,
    pub rigid_measure: f64,
    /// Deviation at the file's imperfection direction (single-flight problems).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<Deviation>,
    /// Constraint values g ≤ 0, normalised by their limits (g = 0.1: 10% over the limit).
    pub constraints: Vec<f64>,
    /// Derived quantities the constraints bound (single-flight problems).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derived: Option<Derived>,
    /// The fired salvo's statistics (salvo problems).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub salvo: Option<SalvoOutcome>,
    /// Why the design could not be flown (then ratio is +∞: the search treats it as infeasible).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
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

impl Evaluation {
    /// A design that could not be evaluated (invalid combination of values, a flight that
    /// failed): infinitely bad, with the reason kept for the report.
    pub fn failed(x: Vec<f64>, n_constraints: usize, reason: String) -> Evaluation {
        Evaluation {
            x,
            ratio: f64::INFINITY,
            measure: f64::NAN,
            rigid_measure: f64::NAN,
            deviation: None,
            constraints: vec![f64::INFINITY; n_constraints],
            derived: None,
            salvo: None,
            failure: Some(reason),
        }
    }

    pub fn max_violation(&self) -> f64 {
        self.constraints.iter().copied().fold(0.0, f64::max)
    }

    /// The ratio plus a penalty of the constraint violations (global and local stages).
    pub fn penalised(&self) -> f64 {
        // An exact-penalty term (10 per unit of normalised violation) plus a quadratic one: a 1%
        // violation costs 0.11 in ratio units, enough to keep the search feasible.
        self.ratio
            + self
                .constraints
                .iter()
                .map(|g| 10.0 * g.max(0.0) + 100.0 * g.max(0.0).powi(2))
                .sum::<f64>()
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ObjectiveError {
    #[error("{0}")]
    Setup(String),
    #[error("design {x:?}: {source}")]
    Flight { x: Vec<f64>, source: SimError },
}

pub struct Objective {
    doc: ProblemDoc,
    spec: DesignSpec,
    kind: Kind,
}

enum Kind {
    Flight {
        measure: Measure,
        base: Box<Simulator>,
        /// Rigid-launcher measures by rigid system (the rigid baseline does not depend on the
        /// launcher's frequencies or inertias, so most designs share one). Values are pure
        /// functions of the key, so the cache cannot make results depend on thread timing.
        rigid_cache: Mutex<Vec<(System, f64)>>,
        /// Directions for a sampled robust measure (`[analysis] directions`).
        directions: usize,
    },
    Salvo {
        measure: SalvoMeasure,
        /// Rigid-launcher salvo results keyed by the canonical rigid salvo (see
        /// `rigid_key`); pure functions of the key, as for single flights.
        rigid_cache: Mutex<Vec<(Salvo, (f64, MotionStats))>>,
    },
}

/// Every design variable must be a key whose bounds give valid problems, and which changes the
/// model between them: a key the model ignores (the frequency of a locked axis, a shared key
/// overridden by per-axis keys) would make a flat, meaningless design variable.
fn check_variables<T: PartialEq>(
    doc: &ProblemDoc,
    spec: &DesignSpec,
    model: impl Fn(&ProblemDoc) -> Result<T, crate::problem::ProblemError>,
    what: &str,
) -> Result<(), ObjectiveError> {
    for (i, v) in spec.variables.iter().enumerate() {
        // Numerical settings, random seeds and sample sizes are numbers in the file but not
        // designs: they change the answer's accuracy or its draw, not the launcher.
        let k = v.key.as_str();
        if k.starts_with("integrator.")
            || k.starts_with("design.")
            || k.ends_with(".seed")
            || k == "salvo.ripples"
            || k == "analysis.directions"
        {
            return Err(ObjectiveError::Setup(format!(
                "design.variable[{i}].key: '{k}' is a numerical setting, seed or sample size, not a design variable"
            )));
        }
        let mut models = Vec::new();
        for (which, x) in [("min", v.min), ("max", v.max)] {
            let q = doc.with(&v.key, x).and_then(|d| model(&d)).map_err(|e| {
                ObjectiveError::Setup(format!(
                    "design.variable[{i}].{which}: {} = {x} is not a valid problem: {e}",
                    v.key
                ))
            })?;
            models.push(q);
        }
        if models[0] == models[1] {
            return Err(ObjectiveError::Setup(format!(
                "design.variable[{i}].key: '{}' does not change the {what} between its bounds (a locked axis, or a shared key overridden by per-axis keys?)",
                v.key
            )));
        }
    }
    Ok(())
}

/// The rigid salvo a design is compared with, with its firing interval set to 1 s: on a locked
/// launcher the rockets do not interact, so the interval only shifts each rocket in time and
/// the firing-interval designs share one baseline.
fn rigid_key(s: &Salvo) -> Salvo {
    Salvo {
        interval_s: 1.0,
        ..s.rigid()
    }
}

impl Objective {
    /// Check the design section against the document: every variable must be a numeric key
    /// whose bounds are valid problem values.
    pub fn new(doc: ProblemDoc) -> Result<Objective, ObjectiveError> {
        if doc.is_salvo() {
            return Objective::new_salvo(doc);
        }
        let p = doc
            .validate()
            .map_err(|e| ObjectiveError::Setup(e.to_string()))?;
        let spec = p.design.clone().ok_or_else(|| {
            ObjectiveError::Setup(format!(
                "{}: no [design] section (launchopt solve needs design variables)",
                doc.source()
            ))
        })?;
        check_variables(&doc, &spec, |d| d.validate().map(|p| p.system), "system")?;
        let base = Simulator::new(p.system).map_err(|e| ObjectiveError::Setup(e.to_string()))?;
        let measure = match spec.objective {
            Goal::Flight(m) => m,
            Goal::Salvo(m) => {
                return Err(ObjectiveError::Setup(format!(
                    "design.objective: '{}' is a salvo measure and this is not a salvo problem",
                    m.name()
                )))
            }
        };
        Ok(Objective {
            doc,
            spec,
            kind: Kind::Flight {
                measure,
                base: Box::new(base),
                rigid_cache: Mutex::new(Vec::new()),
                directions: p.analysis.directions,
            },
        })
    }

    fn new_salvo(doc: ProblemDoc) -> Result<Objective, ObjectiveError> {
        let setup = |e: crate::problem::ProblemError| ObjectiveError::Setup(e.to_string());
        let p = doc.validate_salvo().map_err(setup)?;
        let spec = p.design.clone().ok_or_else(|| {
            ObjectiveError::Setup(format!(
                "{}: no [design] section (launchopt solve needs design variables)",
                doc.source()
            ))
        })?;
        let Goal::Salvo(measure) = spec.objective else {
            return Err(ObjectiveError::Setup(
                "design.objective: a salvo problem needs a salvo measure".into(),
            ));
        };
        if measure == SalvoMeasure::Impact && !p.salvo.fly_to_impact {
            return Err(ObjectiveError::Setup(
                "design.objective: 'impact' needs the rockets flown to impact (set salvo.fly_to_impact = true)".into(),
            ));
        }
        check_variables(
            &doc,
            &spec,
            |d| d.validate_salvo().map(|p| p.salvo),
            "salvo",
        )?;
        let obj = Objective {
            doc,
            spec,
            kind: Kind::Salvo {
                measure,
                rigid_cache: Mutex::new(Vec::new()),
            },
        };
        // Every bound must fly (a firing interval shorter than the rail time, rockets that do
        // not land within salvo.max_flight_time_s, perfect rockets with nothing to compare,
        // ...), and each variable must move the objective: a salvo key can change the model
        // without changing what is measured (salvo.max_flight_time_s without fly_to_impact).
        let centre: Vec<f64> = obj
            .spec
            .variables
            .iter()
            .map(|v| v.snap(0.5 * (v.min + v.max)))
            .collect();
        for (i, v) in obj.spec.variables.iter().enumerate() {
            let mut values = Vec::new();
            for (which, b) in [("min", v.min), ("max", v.max)] {
                let mut x = centre.clone();
                x[i] = b;
                let e = obj.evaluate(&x).map_err(|e| {
                    ObjectiveError::Setup(format!(
                        "design.variable[{i}].{which}: {} = {b} cannot be evaluated: {e}",
                        v.key
                    ))
                })?;
                values.push(e.measure);
            }
            if values[0] == values[1] {
                return Err(ObjectiveError::Setup(format!(
                    "design.variable[{i}].key: '{}' does not change the salvo's {} between its bounds",
                    v.key,
                    measure.name()
                )));
            }
        }
        Ok(obj)
    }

    /// True for a salvo problem.
    pub fn is_salvo(&self) -> bool {
        matches!(self.kind, Kind::Salvo { .. })
    }

    pub fn spec(&self) -> &DesignSpec {
        &self.spec
    }

    pub fn variables(&self) -> &[Variable] {
        &self.spec.variables
    }

    pub fn doc(&self) -> &ProblemDoc {
        &self.doc
    }

    /// The problem document with the design applied.
    pub fn doc_at(&self, x: &[f64]) -> Result<ProblemDoc, String> {
        let mut d = self.doc.clone();
        for (v, &xi) in self.spec.variables.iter().zip(x) {
            d.set(&v.key, v.snap(xi)).map_err(|e| e.to_string())?;
        }
        Ok(d)
    }

    /// The simulator of a design (the rail twist reused when the design does not change it).
    pub fn simulator_at(&self, x: &[f64]) -> Result<Simulator, String> {
        let Kind::Flight { base, .. } = &self.kind else {
            return Err("a salvo problem has no single-flight simulator".into());
        };
        let sys = self
            .doc_at(x)?
            .validate()
            .map_err(|e| e.to_string())?
            .system;
        if sys.nominal().rigid() == base.system().nominal().rigid() {
            Ok(base.with_system(sys))
        } else {
            Simulator::new(sys).map_err(|e| e.to_string())
        }
    }

    /// RMS (or single-direction value) of the measure for one simulator, and the summaries of
    /// its nominal and file-direction perturbed flights.
    /// The measure (RMS over the imperfection direction when robust), the deviation at the
    /// file's direction, and the summaries of every flight flown for it — the constraints take
    /// the worst case over all of them (the nominal rocket moves the launcher too).
    /// The salvo simulator of a design (salvo problems).
    pub fn salvo_simulator_at(&self, x: &[f64]) -> Result<SalvoSimulator, String> {
        let salvo = self
            .doc_at(x)?
            .validate_salvo()
            .map_err(|e| e.to_string())?
            .salvo;
        SalvoSimulator::new(salvo).map_err(|e| e.to_string())
    }

    fn measure_of(
        &self,
        sim: &Simulator,
        m: Measure,
        directions: usize,
    ) -> Result<(f64, Deviation, Vec<Summary>), SimError> {
        let nominal = sim.nominal().run(false)?.summary;
        let perturbed = sim.run(false)?.summary;
        let d0 = Deviation::between(&perturbed.end, &nominal.end);
        let sq = |d: &Deviation| {
            let v = m.vector(d);
            v[0] * v[0] + v[1] * v[1]
        };
        let mut flights = vec![nominal.clone(), perturbed];
        let value = match self.spec.robust {
            Robust::None => sq(&d0).sqrt(),
            // Thrust imperfection and imbalance present together: independent directions.
            Robust::Shortcut if has_independent_parts(&sim.system().rocket.imperfection) => {
                let (v, more) = independent_shortcut(sim, m, &nominal)?;
                flights.extend(more);
                v
            }
            Robust::Sampled if has_independent_parts(&sim.system().rocket.imperfection) => {
                let mut sys = sim.system().clone();
                sys.rocket.imperfection =
                    rotated(&sys.rocket.imperfection, std::f64::consts::FRAC_PI_2);
                flights.push(sim.with_system(sys).run(false)?.summary);
                let n = (directions as f64).sqrt().ceil() as usize;
                independent_sampled(sim, m, n.max(4), &nominal)?
            }
            Robust::Shortcut | Robust::Sampled => {
                let mut sys = sim.system().clone();
                sys.rocket.imperfection =
                    rotated(&sys.rocket.imperfection, std::f64::consts::FRAC_PI_2);
                let p90 = sim.with_system(sys).run(false)?.summary;
                let d90 = Deviation::between(&p90.end, &nominal.end);
                flights.push(p90);
                match self.spec.robust {
                    Robust::Sampled => robust(sim, m, directions)?.sampled,
                    _ => (0.5 * (sq(&d0) + sq(&d90))).sqrt(),
                }
            }
        };
        Ok((value, d0, flights))
    }

    fn rigid_measure(
        &self,
        sim: &Simulator,
        m: Measure,
        rigid_cache: &Mutex<Vec<(System, f64)>>,
        directions: usize,
    ) -> Result<f64, SimError> {
        let key = sim.system().rigid();
        if let Ok(cache) = rigid_cache.lock() {
            if let Some((_, v)) = cache.iter().find(|(s, _)| *s == key) {
                return Ok(*v);
            }
        }
        let v = self.measure_of(&sim.rigid(), m, directions)?.0;
        if let Ok(mut cache) = rigid_cache.lock() {
            if !cache.iter().any(|(s, _)| *s == key) {
                cache.push((key, v));
            }
        }
        Ok(v)
    }

    /// Evaluate a design vector (values are snapped to the variables' grids and bounds).
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation, ObjectiveError> {
        let xs: Vec<f64> = self
            .spec
            .variables
            .iter()
            .zip(x)
            .map(|(v, &xi)| v.snap(xi))
            .collect();
        match &self.kind {
            Kind::Flight {
                measure,
                rigid_cache,
                directions,
                ..
            } => self.evaluate_flight(xs, *measure, rigid_cache, *directions),
            Kind::Salvo {
                measure,
                rigid_cache,
            } => self.evaluate_salvo(xs, *measure, rigid_cache),
        }
    }

    /// A salvo design: fire its ripples, and the rigid-launcher salvo (cached).
    fn evaluate_salvo(
        &self,
        xs: Vec<f64>,
        measure: SalvoMeasure,
        rigid_cache: &Mutex<Vec<(Salvo, (f64, MotionStats))>>,
    ) -> Result<Evaluation, ObjectiveError> {
        let sim = self
            .salvo_simulator_at(&xs)
            .map_err(ObjectiveError::Setup)?;
        let fail = |source| ObjectiveError::Flight {
            x: xs.clone(),
            source,
        };
        let report = fire("", &sim).map_err(fail)?;
        let no_impact = || {
            ObjectiveError::Setup(format!(
                "design {xs:?}: no impact statistics (a rocket did not reach the ground within salvo.max_flight_time_s)"
            ))
        };
        let value = measure.value(&report.stats).ok_or_else(no_impact)?;
        let key = rigid_key(sim.salvo());
        let cached = rigid_cache
            .lock()
            .ok()
            .and_then(|c| c.iter().find(|(k, _)| *k == key).map(|(_, v)| *v));
        let (rigid_measure, rigid_stats) = match cached {
            Some(v) => v,
            None => {
                let r = fire("", &SalvoSimulator::new(key.clone()).map_err(fail)?).map_err(fail)?;
                let v = (
                    measure.value(&r.stats).ok_or_else(no_impact)?,
                    r.stats.measured,
                );
                if let Ok(mut c) = rigid_cache.lock() {
                    if !c.iter().any(|(k, _)| *k == key) {
                        c.push((key, v));
                    }
                }
                v
            }
        };
        let ratio = value / rigid_measure;
        if !ratio.is_finite() {
            return Err(ObjectiveError::Setup(format!(
                "design {xs:?}: the objective is not finite (rigid-launcher measure {rigid_measure}: perfect rockets on a rigid launcher have no dispersion to compare with)"
            )));
        }
        Ok(Evaluation {
            x: xs,
            ratio,
            measure: value,
            rigid_measure,
            deviation: None,
            constraints: Vec::new(),
            derived: None,
            salvo: Some(SalvoOutcome {
                measured: report.stats.measured,
                deterministic: report.stats.deterministic,
                random: report.stats.random,
                rigid: rigid_stats,
                modes_loaded_hz: report.modes_loaded_hz,
                modes_after_hz: report.modes_after_hz,
            }),
            failure: None,
        })
    }

    fn evaluate_flight(
        &self,
        xs: Vec<f64>,
        m: Measure,
        rigid_cache: &Mutex<Vec<(System, f64)>>,
        directions: usize,
    ) -> Result<Evaluation, ObjectiveError> {
        let sim = self.simulator_at(&xs).map_err(ObjectiveError::Setup)?;
        let fail = |source| ObjectiveError::Flight {
            x: xs.clone(),
            source,
        };
        let (measure, deviation, flights) = self.measure_of(&sim, m, directions).map_err(fail)?;
        let worst = |f: &dyn Fn(&Summary) -> f64| flights.iter().map(f).fold(0.0, f64::max);
        let rigid_measure = self
            .rigid_measure(&sim, m, rigid_cache, directions)
            .map_err(fail)?;
        let stiffness = sim
            .chain()
            .joints
            .iter()
            .filter(|j| j.free && j.stiffness > 0.0)
            .map(|j| j.stiffness)
            .fold(0.0, f64::max);
        let derived = Derived {
            max_launcher_deflection_rad: worst(&|s| s.contact.max_launcher_angle_rad),
            max_launcher_rate_radps: worst(&|s| s.contact.max_launcher_rate_radps),
            eog_speed_mps: flights
                .iter()
                .map(|s| s.eog.speed_mps)
                .fold(f64::INFINITY, f64::min),
            max_tipoff_angle_rad: worst(&|s| s.contact.max_tipoff_angle_rad),
            max_stiffness_nm_per_rad: stiffness,
        };
        let c = &self.spec.constraints;
        let mut g = Vec::new();
        let over = |value: f64, limit: f64| (value - limit) / limit;
        if let Some(l) = c.max_launcher_deflection_rad {
            g.push(over(derived.max_launcher_deflection_rad, l));
        }
        if let Some(l) = c.max_launcher_rate_radps {
            g.push(over(derived.max_launcher_rate_radps, l));
        }
        if let Some(l) = c.min_eog_speed_mps {
            g.push((l - derived.eog_speed_mps) / l);
        }
        if let Some(l) = c.max_tipoff_angle_rad {
            g.push(over(derived.max_tipoff_angle_rad, l));
        }
        if let Some(l) = c.max_stiffness_nm_per_rad {
            g.push(over(derived.max_stiffness_nm_per_rad, l));
        }
        let ratio = measure / rigid_measure;
        if !ratio.is_finite() {
            return Err(ObjectiveError::Setup(format!(
                "design {xs:?}: the objective is not finite (rigid-launcher measure {rigid_measure}: a rocket with no imperfection has nothing to correct)"
            )));
        }
        Ok(Evaluation {
            x: xs,
            ratio,
            measure,
            rigid_measure,
            deviation: Some(deviation),
            constraints: g,
            derived: Some(derived),
            salvo: None,
            failure: None,
        })
    }
}

//! Flying the samples of a Monte Carlo run: each sample's scenario (its generic keys set in the
//! problem document and re-validated, then its structured draws applied), flown on the
//! problem's launcher and on its rigid reference with the same draws (common random numbers).
//!
//! The rail is hardware: its twist is resolved once, from the problem as written, and every
//! sample flies it (a drawn impulse changes the spin at the end of guidance, as it would on the
//! range) — unless a generic key changes the rail itself, when the sample's rail is resolved
//! anew.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::draw::{sample_draw, SampleDraw};
use super::inputs::InputSpace;
use super::linear::{side_map, LinearModel, ReferenceInputs, SideMap};
use crate::analysis::AnalysisError;
use crate::model::dispersion::DispersionSpec;
use crate::model::rounds::Draws;
use crate::model::scenario::{EndCondition, Scenario};
use crate::problem::{Problem, ProblemDoc};
use crate::sim::{Ripple, Simulator};

/// A round's state at its last contact with the launcher (the compliant launcher), relative
/// to the aim.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EogRecord {
    pub t_s: f64,
    pub theta_rad: f64,
    pub psi_rad: f64,
    pub theta_rate_radps: f64,
    pub psi_rate_radps: f64,
    pub speed_mps: f64,
    pub spin_hz: f64,
    /// The launcher's largest deflection and rate, and the largest tip-off angle, while the
    /// round was on it (what the single-flight design limits bound).
    #[serde(default)]
    pub max_launcher_angle_rad: f64,
    #[serde(default)]
    pub max_launcher_rate_radps: f64,
    #[serde(default)]
    pub max_tipoff_angle_rad: f64,
}

impl EogRecord {
    /// The record of a flown round.
    fn of(round: &crate::sim::Round) -> EogRecord {
        let eog = &round.trajectory.summary.eog;
        let contact = &round.trajectory.summary.contact;
        EogRecord {
            t_s: eog.t_s,
            theta_rad: round.at_eog.theta_rad,
            psi_rad: round.at_eog.psi_rad,
            theta_rate_radps: round.at_eog.theta_rate_radps,
            psi_rate_radps: round.at_eog.psi_rate_radps,
            speed_mps: eog.speed_mps,
            spin_hz: eog.spin_hz,
            max_launcher_angle_rad: contact.max_launcher_angle_rad,
            max_launcher_rate_radps: contact.max_launcher_rate_radps,
            max_tipoff_angle_rad: contact.max_tipoff_angle_rad,
        }
    }
}

/// One round of one sample: its end point (range, deflection) from each launcher, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundOutcome {
    pub compliant_m: [f64; 2],
    pub rigid_m: [f64; 2],
    pub eog: EogRecord,
}

/// What became of one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    Flown {
        rounds: Vec<RoundOutcome>,
    },
    /// The sample could not fly on `launcher` ("compliant" or "rigid"); `reason` says why.
    Failed {
        launcher: String,
        reason: String,
    },
}

/// One sample: its index, its draws and its outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    pub index: usize,
    pub draw: SampleDraw,
    pub outcome: Outcome,
}

/// The nominal end points: perfect rockets (no imperfection, no draws) from each launcher,
/// averaged over the rounds of a ripple; and the nominal range that turns metres into angles.
/// With a `--versus` variant the second side is the variant's own nominal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nominal {
    pub compliant_m: [f64; 2],
    pub rigid_m: [f64; 2],
    /// Distance from the launcher to the compliant nominal point, m.
    pub range_m: f64,
    /// With a variant: each side's aim, its own rigid launcher's nominal point (a variant with
    /// another motor or another elevation has its own firing table). Without, both sides are
    /// laid on the rigid nominal point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aims_m: Option<[[f64; 2]; 2]>,
    /// With a variant: its own nominal range (its angles divide by it). Without, both sides'
    /// angles are at `range_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_range_m: Option<f64>,
}

impl Nominal {
    /// The aims of the two sides: (the problem's, the reference's).
    pub fn aims(&self) -> [[f64; 2]; 2] {
        self.aims_m.unwrap_or([self.rigid_m, self.rigid_m])
    }

    /// The nominal ranges the two sides' angles are taken at.
    pub fn ranges(&self) -> [f64; 2] {
        [self.range_m, self.reference_range_m.unwrap_or(self.range_m)]
    }
}

/// A problem ready for Monte Carlo: validated, its rail resolved, its nominal flown.
pub struct MonteCarlo {
    doc: ProblemDoc,
    problem: Problem,
    spec: DispersionSpec,
    sim: Simulator,
    rounds: usize,
    /// The problem's azimuth: the range axis.
    azimuth_rad: f64,
    /// A generic key changes the rail: each sample resolves its own.
    rail_per_sample: bool,
    nominal: Nominal,
    /// The problem's launcher is already rigid: its rigid twin is the same flight, flown once.
    already_rigid: bool,
    /// The `--versus` variant flown in place of the rigid twin, and the overrides that make it.
    versus: Option<(Box<MonteCarlo>, Vec<String>)>,
}

/// The end point of a round in (range, deflection) about the launcher: range along the launch
/// azimuth (measured from x_E towards y_E), deflection across it, positive to the right (the
/// E frame's y turned by the azimuth; docs/design.md §3.1, §1.6).
fn end_point(x: f64, y: f64, azimuth: f64) -> [f64; 2] {
    let (s, c) = azimuth.sin_cos();
    [c * x + s * y, -s * x + c * y]
}

fn points(r: &Ripple, azimuth: f64) -> Vec<[f64; 2]> {
    r.rounds
        .iter()
        .map(|x| {
            let e = &x.trajectory.summary.end;
            end_point(e.x_m, e.y_m, azimuth)
        })
        .collect()
}

fn mean(p: &[[f64; 2]]) -> [f64; 2] {
    let n = p.len().max(1) as f64;
    [
        p.iter().map(|q| q[0]).sum::<f64>() / n,
        p.iter().map(|q| q[1]).sum::<f64>() / n,
    ]
}

impl MonteCarlo {
    /// Validate the problem, resolve its rail and fly the nominal rounds.
    pub fn new(doc: &ProblemDoc) -> Result<MonteCarlo, AnalysisError> {
        MonteCarlo::reusing(doc, None)
    }

    /// [`MonteCarlo::new`], reusing `base`'s rail and impingement table when the problem has
    /// the same nominal rocket on the same rigid launcher (the designs of one solve).
    pub fn reusing(
        doc: &ProblemDoc,
        base: Option<&Simulator>,
    ) -> Result<MonteCarlo, AnalysisError> {
        let problem = doc.validate()?;
        let spec = problem.dispersion.clone().ok_or_else(|| {
            AnalysisError::setting(
                "dispersion",
                "the problem has no [dispersion] table (what to draw for each sample: see the README, \"Monte Carlo dispersion\")",
            )
        })?;
        if problem.scenario.end == EndCondition::TubeExit {
            return Err(AnalysisError::setting(
                "end.condition",
                "\"tube_exit\" has no end point to scatter: Monte Carlo needs end.condition = \"impact\", \"range\" or \"time\"",
            ));
        }
        let sim = match base {
            Some(b) => b.variant(problem.scenario.clone())?,
            None => Simulator::new(problem.scenario.clone())?,
        };
        let rounds = problem.scenario.rounds_per_ripple();
        let azimuth_rad = problem.scenario.launch.azimuth_rad;
        let nominal_c = sim.nominal().ripple(0, false)?;
        let nominal_r = sim.nominal().rigid().ripple(0, false)?;
        let c = mean(&points(&nominal_c, azimuth_rad));
        let r = mean(&points(&nominal_r, azimuth_rad));
        let nominal = Nominal {
            compliant_m: c,
            rigid_m: r,
            range_m: c[0].hypot(c[1]),
            aims_m: None,
            reference_range_m: None,
        };
        let rail_per_sample = spec.keys.iter().any(|k| k.key.starts_with("rail."));
        let already_rigid = problem.scenario.launcher.is_rigid();
        Ok(MonteCarlo {
            already_rigid,
            doc: doc.clone(),
            problem,
            spec,
            sim,
            rounds,
            azimuth_rad,
            rail_per_sample,
            nominal,
            versus: None,
        })
    }

    /// A run comparing the problem of `doc` with the variant of `variant` (the same problem
    /// with the overrides `overrides`, "KEY=VALUE" as given): every sample is flown on both
    /// with the same draws (common random numbers), the variant in place of the rigid twin,
    /// so every ratio is base / variant. The variant must draw the same inputs and end the
    /// same way; its aim is its own rigid nominal point.
    pub fn versus(
        doc: &ProblemDoc,
        variant: &ProblemDoc,
        overrides: Vec<String>,
    ) -> Result<MonteCarlo, AnalysisError> {
        let mut mc = MonteCarlo::new(doc)?;
        let what = overrides.join(", ");
        let refuse = |why: String| AnalysisError::setting("--versus", format!("{what}: {why}"));
        if variant.hash() == doc.hash() {
            return Err(refuse(
                "the variant is the problem itself (every value as the problem has it): nothing to compare".into(),
            ));
        }
        let v = MonteCarlo::new(variant)?;
        if v.problem.scenario.end != mc.problem.scenario.end {
            return Err(refuse(
                "the variant ends another way (end.*): the two patterns would not be comparable"
                    .into(),
            ));
        }
        if v.rounds != mc.rounds {
            return Err(refuse(format!(
                "the variant fires {} round(s) a salvo, the problem {}: a pair needs the same rounds",
                v.rounds, mc.rounds
            )));
        }
        if v.input_space() != mc.input_space() || v.spec != mc.spec {
            return Err(refuse(
                "the variant draws other inputs ([dispersion] or the rocket's own imperfection): both sides fly one drawn lot (common random numbers); to compare two lots run montecarlo on each".into(),
            ));
        }
        mc.nominal = Nominal {
            compliant_m: mc.nominal.compliant_m,
            rigid_m: v.nominal.compliant_m,
            range_m: mc.nominal.range_m,
            aims_m: Some([mc.nominal.rigid_m, v.nominal.rigid_m]),
            reference_range_m: Some(v.nominal.range_m),
        };
        mc.versus = Some((Box::new(v), overrides));
        Ok(mc)
    }

    /// The `--versus` overrides, when the run compares the problem with a variant.
    pub fn versus_overrides(&self) -> Option<&[String]> {
        self.versus.as_ref().map(|(_, o)| o.as_slice())
    }

    pub fn spec(&self) -> &DispersionSpec {
        &self.spec
    }

    /// The problem's launcher is already rigid (its rigid reference is the same flight).
    pub fn already_rigid(&self) -> bool {
        self.already_rigid
    }

    /// The second side is the first's own flight (an already rigid launcher and no variant).
    fn rigid_is_compliant(&self) -> bool {
        self.already_rigid && self.versus.is_none()
    }

    /// The drawn inputs of this problem.
    pub fn input_space(&self) -> InputSpace {
        InputSpace::new(
            &self.spec,
            &self.problem.scenario.rocket.imperfection,
            self.rounds,
        )
    }

    /// The end points of the rounds flying inputs `u` from one launcher.
    pub fn fly_inputs(
        &self,
        space: &InputSpace,
        u: &[f64],
        rigid: bool,
    ) -> Result<Vec<[f64; 2]>, String> {
        let draw = space.draw_at(u);
        let sim = self.simulator(&draw).map_err(|e| e.to_string())?;
        let sim = if rigid { sim.rigid() } else { sim };
        let ripple = sim.ripple(0, false).map_err(|e| e.to_string())?;
        Ok(points(&ripple, self.azimuth_rad))
    }

    /// One launcher's linear map (2p flights; the rigid one is the compliant one when the
    /// launcher is already rigid).
    pub fn side_map(&self, space: &InputSpace, rigid: bool) -> Result<SideMap, AnalysisError> {
        side_map(space, rigid && !self.already_rigid, &|u| {
            self.fly_inputs(space, u, rigid)
        })
        .map_err(|e| AnalysisError::setting("dispersion", e.0))
    }

    /// The linear model of the run: both maps and, with `refs` (the control variate), the
    /// reference statistics the estimator is corrected towards.
    pub fn linear_model(
        &self,
        refs: Option<&ReferenceInputs>,
    ) -> Result<LinearModel, AnalysisError> {
        let space = self.input_space();
        if matches!(self.problem.scenario.rounds.draws, Draws::Random { .. }) {
            return Err(AnalysisError::setting(
                "dispersion.estimator",
                "the salvo's own per-round imperfection generator ([salvo.imperfections], seeded by the ripple) draws outside [dispersion]: the linear map cannot see those draws (no control variate, no error budget); give the imperfections as [dispersion] items instead",
            ));
        }
        if let Some(r) = refs.filter(|r| !r.fits(&space)) {
            return Err(AnalysisError::setting(
                "dispersion",
                format!(
                    "the reference sample holds {} inputs, this problem draws {} (a reference sample of another input space)",
                    r.p,
                    space.len()
                ),
            ));
        }
        let compliant = self.side_map(&space, false)?;
        let rigid = match &self.versus {
            Some((v, _)) => v.side_map(&space, false)?,
            None if self.already_rigid => compliant.clone(),
            None => self.side_map(&space, true)?,
        };
        let [aim, aim_b] = self.nominal.aims();
        Ok(LinearModel {
            compliant_reference: compliant.reference(&space, refs, aim),
            rigid_reference: rigid.reference(&space, refs, aim_b),
            reference_points: refs.map_or(0, |r| r.points),
            rigid_is_compliant: self.rigid_is_compliant(),
            inputs: space,
            compliant,
            rigid,
        })
    }

    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The simulator of the problem as written (no draws).
    pub fn simulator_base(&self) -> &Simulator {
        &self.sim
    }

    pub fn nominal(&self) -> Nominal {
        self.nominal
    }

    /// Rounds per sample (one ripple).
    pub fn rounds(&self) -> usize {
        self.rounds
    }

    /// The identity of a run of `samples` samples of this problem.
    /// The bootstrap resamples whole samples (`cluster` = the rounds of one sample).
    pub fn identity(&self, samples: usize, bootstrap: super::Bootstrap) -> super::RunIdentity {
        let bootstrap = super::Bootstrap {
            cluster: self.rounds,
            ..bootstrap
        };
        let end = match self.problem.scenario.end {
            EndCondition::Impact => "impact".to_string(),
            EndCondition::Range { x_m } => format!("range {x_m} m"),
            EndCondition::Time { t_s } => format!("time {t_s} s"),
            EndCondition::TubeExit => "tube_exit".to_string(),
        };
        super::RunIdentity {
            problem: self.problem.name.clone(),
            problem_hash: self.doc.hash(),
            seed: self.spec.seed,
            samples,
            rounds_per_sample: self.rounds,
            end,
            max_failure_fraction: self.spec.max_failure_fraction,
            nominal: self.nominal,
            bootstrap,
            dispersion: self.spec.clone(),
            description: self.problem.description.clone(),
            warnings: self.problem.warnings.clone(),
            linear: None,
            rigid_is_compliant: self.rigid_is_compliant(),
            angle_unit: self.problem.report.angle_unit,
            versus: self.versus.as_ref().map(|(v, o)| super::Versus {
                overrides: o.clone(),
                problem_hash: v.doc.hash(),
            }),
        }
    }

    /// The draws of sample `index`.
    pub fn draw(&self, index: usize) -> SampleDraw {
        sample_draw(&self.spec, index as u64, self.rounds)
    }

    /// The scenario of a draw.
    pub fn scenario(&self, draw: &SampleDraw) -> Result<Scenario, AnalysisError> {
        let base = if self.spec.keys.is_empty() {
            self.problem.scenario.clone()
        } else {
            let mut doc = self.doc.clone();
            for (k, v) in self.spec.keys.iter().zip(&draw.keys) {
                doc.set(&k.key, *v)?;
            }
            doc.validate()?.scenario
        };
        base.varied(&draw.launch, &draw.rounds)
            .map_err(|e| AnalysisError::setting("dispersion", e.to_string()))
    }

    /// The simulator of a draw (the problem's rail, unless the draw changes the rail).
    pub fn simulator(&self, draw: &SampleDraw) -> Result<Simulator, AnalysisError> {
        let scenario = self.scenario(draw)?;
        // A drawn rail is resolved anew, and a drawn controller (a `rocket.tvc` key) gets its
        // own law.
        if self.rail_per_sample || scenario.rocket.tvc != self.problem.scenario.rocket.tvc {
            Ok(Simulator::new(scenario)?)
        } else {
            Ok(self.sim.with_scenario(scenario))
        }
    }

    /// Fly one draw on both launchers; the ripple index seeds a salvo's own per-round
    /// generator (`[salvo.imperfections]`), so it is the sample index.
    pub fn fly_draw(&self, index: usize, draw: SampleDraw) -> SampleRecord {
        let fail = |launcher: &str, e: AnalysisError| SampleRecord {
            index,
            draw: draw.clone(),
            outcome: Outcome::Failed {
                launcher: launcher.to_string(),
                reason: e.to_string(),
            },
        };
        let first = if self.versus.is_some() {
            "base"
        } else {
            "compliant"
        };
        let sim = match self.simulator(&draw) {
            Ok(s) => s,
            Err(e) => return fail(first, e),
        };
        let compliant = match sim.ripple(index, false) {
            Ok(r) => r,
            Err(e) => return fail(first, e.into()),
        };
        // An already rigid launcher is its own rigid reference: one flight serves both. A
        // variant flies the same draw on its own problem.
        let rigid_owned;
        let rigid = if let Some((v, _)) = &self.versus {
            rigid_owned = match v.simulator(&draw) {
                Ok(s) => match s.ripple(index, false) {
                    Ok(r) => r,
                    Err(e) => return fail("variant", e.into()),
                },
                Err(e) => return fail("variant", e),
            };
            &rigid_owned
        } else if self.already_rigid {
            &compliant
        } else {
            rigid_owned = match sim.rigid().ripple(index, false) {
                Ok(r) => r,
                Err(e) => return fail("rigid", e.into()),
            };
            &rigid_owned
        };
        // Each side about its own line of fire (a variant may be laid on another azimuth).
        let azimuth_b = self
            .versus
            .as_ref()
            .map_or(self.azimuth_rad, |(v, _)| v.azimuth_rad);
        let pc = points(&compliant, self.azimuth_rad);
        let pr = points(rigid, azimuth_b);
        let rounds = compliant
            .rounds
            .iter()
            .zip(pc.iter().zip(&pr))
            .map(|(round, (c, r))| RoundOutcome {
                compliant_m: *c,
                rigid_m: *r,
                eog: EogRecord::of(round),
            })
            .collect();
        SampleRecord {
            index,
            draw,
            outcome: Outcome::Flown { rounds },
        }
    }

    /// The end points (range, deflection) of sample `index`'s rounds from one launcher only —
    /// what an objective over a fixed sample set needs (the rigid side can be cached when
    /// designs share a rigid reference).
    pub fn end_points_on(&self, index: usize, rigid: bool) -> Result<Vec<[f64; 2]>, String> {
        self.rounds_on(index, rigid).map(|(p, _)| p)
    }

    /// [`MonteCarlo::end_points_on`] with each round's record at its last contact.
    pub fn rounds_on(
        &self,
        index: usize,
        rigid: bool,
    ) -> Result<(Vec<[f64; 2]>, Vec<EogRecord>), String> {
        let draw = self.draw(index);
        let sim = self.simulator(&draw).map_err(|e| e.to_string())?;
        let sim = if rigid && !self.already_rigid {
            sim.rigid()
        } else {
            sim
        };
        let ripple = sim.ripple(index, false).map_err(|e| e.to_string())?;
        let records = ripple.rounds.iter().map(EogRecord::of).collect();
        Ok((points(&ripple, self.azimuth_rad), records))
    }

    /// [`MonteCarlo::end_points_on`] for samples 0 … n − 1, in parallel, in order.
    pub fn side(&self, n: usize, rigid: bool) -> Vec<Result<Vec<[f64; 2]>, String>> {
        (0..n)
            .into_par_iter()
            .map(|i| self.end_points_on(i, rigid))
            .collect()
    }

    /// [`MonteCarlo::side`] with every flown round's record at its last contact (the
    /// launcher's loads a design limit bounds), in sample order.
    pub fn side_with_records(&self, n: usize, rigid: bool) -> (super::Side, Vec<Vec<EogRecord>>) {
        let both: Vec<_> = (0..n)
            .into_par_iter()
            .map(|i| self.rounds_on(i, rigid))
            .collect();
        let mut side = Vec::with_capacity(n);
        let mut records = Vec::with_capacity(n);
        for r in both {
            match r {
                Ok((p, e)) => {
                    side.push(Ok(p));
                    records.push(e);
                }
                Err(e) => {
                    side.push(Err(e));
                    records.push(Vec::new());
                }
            }
        }
        (side, records)
    }

    /// The rigid reference's scenario with its rail resolved: two designs whose keys are equal
    /// fly identical rigid samples (the rigid launcher does not depend on the frequencies,
    /// damping or inertias of the joints it locks).
    pub fn rigid_key(&self) -> Scenario {
        self.sim.scenario().rigid()
    }

    /// Fly sample `index`.
    pub fn fly(&self, index: usize) -> SampleRecord {
        self.fly_draw(index, self.draw(index))
    }

    /// Fly the samples of `range` in parallel, in order. `progress` is called once per sample
    /// flown; when `stop` is raised the samples not yet started are skipped and the result is
    /// the longest run of consecutive samples from the start of `range` that were flown (a
    /// clean sample boundary).
    pub fn run(
        &self,
        range: Range<usize>,
        stop: &AtomicBool,
        progress: &(dyn Fn() + Sync),
    ) -> Vec<SampleRecord> {
        let out: Vec<Option<SampleRecord>> = range
            .into_par_iter()
            .map(|i| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let r = self.fly(i);
                progress();
                Some(r)
            })
            .collect();
        out.into_iter().map_while(|r| r).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::end_point;
    use std::f64::consts::FRAC_PI_2;

    /// Range along the azimuth, deflection to its right, in the z-down earth frame (x
    /// downrange at azimuth 0, y to the right): a sign flip of either axis fails here.
    #[test]
    fn range_and_deflection_follow_the_azimuth() {
        // Azimuth 0: range = x, deflection = y.
        assert_eq!(end_point(100.0, 5.0, 0.0), [100.0, 5.0]);
        // Azimuth 90° (firing towards +y): a point at +y is downrange; a point at +x lies to
        // the left of the line of fire, so its deflection is negative.
        let p = end_point(0.0, 100.0, FRAC_PI_2);
        assert!((p[0] - 100.0).abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
        let q = end_point(10.0, 0.0, FRAC_PI_2);
        assert!(q[0].abs() < 1e-12 && (q[1] + 10.0).abs() < 1e-12, "{q:?}");
    }
}

//! Studies: a problem document mapped to what the layers below compute — the validated
//! scenario, its analysis settings, and the `[design]` section as a design objective for the
//! generic search (`optimize`) — and the solve pipeline with its ideal launch conditions and
//! slices.

pub mod buildsheet;
pub mod design;
pub mod objective;
pub mod solve;
pub mod trade;

use std::path::Path;

use crate::analysis::settings::AnalysisSettings;
use crate::analysis::AnalysisError;
use crate::numerics::ErrorKind;
use crate::optimize::OptimizeError;
use crate::problem::{Problem, ProblemDoc, ProblemError};
use crate::sim::SimError;
use design::DesignSpec;

/// Errors of the study layer (and of the layers below, carried as their source).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{0}")]
    Problem(#[from] ProblemError),
    #[error("{0}")]
    Analysis(#[from] AnalysisError),
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Optimize(#[from] OptimizeError),
    /// A study setting that does not apply, with the dotted field at fault.
    #[error("{field}: {message}")]
    Field { field: String, message: String },
}

impl StudyError {
    pub fn field(field: &str, message: impl Into<String>) -> StudyError {
        StudyError::Field {
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// A numerical failure or the input's fault.
    pub fn kind(&self) -> ErrorKind {
        match self {
            StudyError::Sim(e) => e.kind(),
            StudyError::Analysis(e) => e.kind(),
            StudyError::Optimize(e) => e.kind(),
            StudyError::Problem(_) | StudyError::Field { .. } => ErrorKind::Input,
        }
    }
}

/// A problem file loaded and read through every layer: the validated problem, its analysis
/// settings and its design (when it has a `[design]` section).
#[derive(Clone, Debug)]
pub struct Study {
    pub doc: ProblemDoc,
    pub problem: Problem,
    pub analysis: AnalysisSettings,
    pub design: Option<DesignSpec>,
}

/// A `--set` value as the user would write it (floats in shortest form: 1e-300, not 300
/// digits).
fn short_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => format!("{x:?}"),
        other => other.to_string(),
    }
}

impl Study {
    /// Load a problem file and apply `sets` (dotted key, value) overrides.
    pub fn load(path: &Path, sets: &[(String, toml::Value)]) -> Result<Study, StudyError> {
        let mut doc = ProblemDoc::load(path)?;
        for (k, v) in sets {
            doc.set_toml(k, v.clone())?;
        }
        // An error in a key given on the command line says so (the file is not at fault).
        let doc = doc;
        let problem = doc.validate().map_err(|e| {
            e.map_each(
                &mut |e| match sets.iter().find(|(k, _)| e.field_name() == k.as_str()) {
                    Some((k, v)) => ProblemError::field(
                        e.field_name(),
                        format!(
                            "{} (given as --set {k}={})",
                            e.message()
                                .strip_prefix(&format!("{}: ", doc.source()))
                                .unwrap_or(e.message()),
                            short_value(v)
                        ),
                    ),
                    None => e,
                },
            )
        })?;
        Study::from_problem(doc, problem)
    }

    pub fn from_doc(doc: ProblemDoc) -> Result<Study, StudyError> {
        let problem = doc.validate()?;
        Study::from_problem(doc, problem)
    }

    fn from_problem(doc: ProblemDoc, problem: Problem) -> Result<Study, StudyError> {
        let analysis = AnalysisSettings::from_section(&problem.analysis)?;
        let design = problem
            .design
            .as_ref()
            .map(|d| DesignSpec::from_section(d, &problem.scenario, problem.dispersion.is_some()))
            .transpose()?;
        Ok(Study {
            doc,
            problem,
            analysis,
            design,
        })
    }

    pub fn name(&self) -> &str {
        &self.problem.name
    }
}

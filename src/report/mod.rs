//! Output writers: JSON, CSV, Markdown and SVG (plotters). Every file is written to a temporary
//! file in the target directory and renamed into place, and a set of files is staged completely
//! before any is renamed, so a failed run never leaves a half-written or mixed output.

pub mod atomic;
pub mod firing;
pub mod montecarlo;
pub mod plot;
pub mod solve;
pub mod sweep;
pub mod trade;
pub mod trajectory;

use std::path::Path;

use crate::sim::SimError;
use crate::study::StudyError;

/// Errors of the report layer.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot serialise the output: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot write CSV: {0}")]
    Csv(String),
    #[error("{0}")]
    Plot(String),
    #[error("{0}")]
    Study(#[from] StudyError),
}

impl ReportError {
    /// An output that could not be written, or the error of the study it reports.
    pub fn kind(&self) -> crate::numerics::ErrorKind {
        match self {
            ReportError::Study(e) => e.kind(),
            _ => crate::numerics::ErrorKind::Output,
        }
    }

    pub fn io(path: &Path, source: std::io::Error) -> ReportError {
        ReportError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

impl From<SimError> for ReportError {
    fn from(e: SimError) -> Self {
        ReportError::Study(StudyError::Sim(e))
    }
}

impl From<crate::problem::ProblemError> for ReportError {
    fn from(e: crate::problem::ProblemError) -> Self {
        ReportError::Study(StudyError::Problem(e))
    }
}

impl From<csv::Error> for ReportError {
    fn from(e: csv::Error) -> Self {
        ReportError::Csv(e.to_string())
    }
}

/// An output object with the run's warnings beside its own keys.
#[derive(serde::Serialize)]
struct Warned<'a, T: serde::Serialize> {
    #[serde(flatten)]
    inner: &'a T,
    /// Doubtful-but-legal input and run-time cautions, as printed on stderr (empty when none).
    warnings: &'a [String],
}

/// `value` as pretty JSON with `"warnings": [...]` (the run's warnings) among its keys.
pub fn json_with_warnings<T: serde::Serialize>(
    value: &T,
    warnings: &[String],
) -> Result<String, ReportError> {
    Ok(serde_json::to_string_pretty(&Warned {
        inner: value,
        warnings,
    })?)
}

/// `value` as compact JSON with `"warnings": [...]` among its keys (large files: shards).
pub fn json_compact_with_warnings<T: serde::Serialize>(
    value: &T,
    warnings: &[String],
) -> Result<Vec<u8>, ReportError> {
    Ok(serde_json::to_vec(&Warned {
        inner: value,
        warnings,
    })?)
}

/// A CSV writer's bytes as text.
pub(crate) fn csv_text(w: csv::Writer<Vec<u8>>) -> Result<String, ReportError> {
    let bytes = w
        .into_inner()
        .map_err(|e| ReportError::Csv(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| ReportError::Csv(e.to_string()))
}

//! The outer design search, generic over a [`DesignObjective`]: it knows nothing of rockets or
//! salvos — only design vectors, an objective value, constraint values g ≤ 0 and whatever
//! details the objective attaches to an evaluation. As in argmin, the problem (the objective),
//! the solver (the stages below) and the observer (progress, cancellation) are kept apart.
//!
//! Stages, each a function with its own test on analytic functions: `global::global_sample`
//! (seeded Sobol' points), `basins::identify` (local minima along one variable, the
//! hill–valley test in several), `refine::refine` (Brent in one variable, Nelder–Mead in
//! several, on argmin), `polish::polish` (trust-region SQP with clarabel QPs when constraints
//! are active), [`sensitivity::sensitivities`], [`slices::slices`]; and the pipeline
//! [`solve::solve`] that runs them. Evaluations of a stage run in parallel (rayon) and
//! are collected in input order, so results are bitwise identical for any thread count.

pub(crate) mod basins;
pub(crate) mod evaluator;
pub(crate) mod global;
pub(crate) mod local;
pub mod pareto;
pub(crate) mod polish;
pub(crate) mod refine;
pub mod sensitivity;
pub mod slices;
pub mod solve;
pub(crate) mod sqp;
pub mod variable;

#[cfg(test)]
mod testing;

use serde::Serialize;

use crate::numerics::NumericsError;
pub use variable::Variable;

/// The problem side of a design search.
pub trait DesignObjective: Sync {
    /// What an evaluation reports beyond the objective and the constraints.
    type Details: Clone + Send + Sync + Serialize + Default;
    fn variables(&self) -> &[Variable];
    /// Number of constraints g ≤ 0 every evaluation returns.
    fn constraint_count(&self) -> usize;
    /// Evaluate a design vector (already snapped to the variables' grids and bounds). An `Err`
    /// is a design that cannot be evaluated: the search treats it as infeasible.
    fn evaluate(&self, x: &[f64]) -> Result<Evaluated<Self::Details>, ObjectiveFailure>;
}

/// Why one design could not be evaluated: the objective's own error as a message, and whether
/// the input or the numerics is at fault (it decides the exit code when no design at all can be
/// evaluated).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ObjectiveFailure {
    pub kind: crate::numerics::ErrorKind,
    pub message: String,
}

impl ObjectiveFailure {
    pub fn new(kind: crate::numerics::ErrorKind, message: impl Into<String>) -> ObjectiveFailure {
        ObjectiveFailure {
            kind,
            message: message.into(),
        }
    }

    /// A numerical failure (the usual cause when a design cannot be flown).
    pub fn numerical(message: impl Into<String>) -> ObjectiveFailure {
        ObjectiveFailure::new(crate::numerics::ErrorKind::Numerical, message)
    }
}

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluated<D> {
    /// Design-variable values (snapped to their grids).
    pub x: Vec<f64>,
    /// The objective value.
    #[serde(rename = "ratio")]
    pub value: f64,
    /// Constraint values g ≤ 0, normalised by their limits (g = 0.1: 10% over the limit).
    pub constraints: Vec<f64>,
    #[serde(flatten)]
    pub details: D,
    /// Why the design could not be evaluated (the value is then +∞).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Whose fault the failure is.
    #[serde(skip)]
    pub failure_kind: Option<crate::numerics::ErrorKind>,
}

impl<D: Default> Evaluated<D> {
    /// A design that could not be evaluated: infinitely bad, with the reason kept.
    pub fn failed(x: Vec<f64>, n_constraints: usize, failure: ObjectiveFailure) -> Evaluated<D> {
        Evaluated {
            x,
            value: f64::INFINITY,
            constraints: vec![f64::INFINITY; n_constraints],
            details: D::default(),
            failure: Some(failure.message),
            failure_kind: Some(failure.kind),
        }
    }
}

impl<D> Evaluated<D> {
    pub fn max_violation(&self) -> f64 {
        self.constraints.iter().copied().fold(0.0, f64::max)
    }

    /// The objective plus a penalty of the constraint violations (global and local stages):
    /// an exact-penalty term (10 per unit of normalised violation) plus a quadratic one, so a
    /// 1% violation costs 0.11 in objective units, enough to keep the search feasible.
    pub fn penalised(&self) -> f64 {
        self.value
            + self
                .constraints
                .iter()
                .map(|g| 10.0 * g.max(0.0) + 100.0 * g.max(0.0).powi(2))
                .sum::<f64>()
    }
}

/// What the search reports while it runs (e.g. a progress bar); called from any thread.
pub trait SolveObserver: Sync {
    fn evaluated(&self, _count: usize, _best: f64) {}
    /// A design of a parallel batch finished (`done` of `batch`, in completion order: for a
    /// progress display only — the log and the result are in input order).
    fn batch_progress(&self, _done: usize, _batch: usize) {}
    fn stage(&self, _name: &str) {}
}

/// An observer that does nothing.
pub struct Silent;
impl SolveObserver for Silent {}

/// Errors of the search.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error("interrupted")]
    Interrupted,
    /// The objective failed in a way the search cannot step around.
    #[error("{0}")]
    Objective(ObjectiveFailure),
    #[error("no design of the global sample could be evaluated; the first failed with: {0}")]
    NothingEvaluated(ObjectiveFailure),
    #[error("{0}")]
    Settings(String),
    #[error("{0}")]
    Numerical(String),
    #[error(transparent)]
    Numerics(#[from] NumericsError),
    #[error("internal: {0}")]
    Internal(String),
}

impl OptimizeError {
    /// Settings are the input's fault; an objective failure (or a design space of which nothing
    /// could be evaluated) is whatever the objective said; the rest numerical.
    pub fn kind(&self) -> crate::numerics::ErrorKind {
        use crate::numerics::ErrorKind;
        match self {
            OptimizeError::Settings(_) => ErrorKind::Input,
            OptimizeError::NothingEvaluated(f) | OptimizeError::Objective(f) => f.kind,
            OptimizeError::Numerics(e) => e.kind(),
            _ => ErrorKind::Numerical,
        }
    }

    /// An objective failure with a message.
    pub fn objective(message: &str) -> OptimizeError {
        OptimizeError::Objective(ObjectiveFailure::numerical(message))
    }
}

/// The search's own settings (the `[design]` section's numbers).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SearchSettings {
    pub seed: u64,
    /// Size of the space-filling global sample.
    pub samples: usize,
    /// Objective evaluations allowed per local refinement.
    pub local_evaluations: usize,
    /// At most this many basins are refined.
    pub max_basins: usize,
    /// Refine every basin (not only those better than the reference value 1 of a ratio).
    pub refine_all_basins: bool,
}

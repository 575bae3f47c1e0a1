//! Numerics: the bottom layer. Nothing here knows of rockets or launchers.
//!
//! - ODE integration with event location: the right-hand-side trait and driver
//!   ([`integrate`]), the Dormand–Prince 5(4) and RK4 steppers (`dopri5`, `rk4`), event
//!   functions located by Brent's method ([`Event`]), the segmented driver that restarts at
//!   known discontinuities ([`segmented()`]) and the settings ([`IntegratorSettings`]);
//! - counter-based random streams ([`random`]), the scalar distributions drawn from them
//!   ([`distribution`]) and space-filling samples ([`sampling`]);
//! - frames and rotations ([`frames`]), sin and cos of one angle ([`sincos`]), one-dimensional
//!   tables ([`table`]);
//! - a dense front end to the clarabel QP solver ([`qp`]);
//! - the algebraic Riccati equation and the linear-quadratic regulator ([`riccati`]).

pub mod distribution;
pub(crate) mod dop853;
pub(crate) mod dopri5;
pub(crate) mod events;
pub mod frames;
pub(crate) mod ode;
pub mod qp;
pub mod random;
pub mod riccati;
pub(crate) mod rk4;
pub mod sampling;
pub(crate) mod segmented;
pub(crate) mod settings;
pub mod sincos;
pub mod table;

#[cfg(test)]
mod tests_dop853;
#[cfg(test)]
mod tests_ode;

pub use events::{Direction, Event};
pub use ode::{integrate, OdeSystem, Outcome, RhsError};
pub use segmented::segmented;
pub use settings::{IntegratorSettings, Method, Tolerances};

/// Errors of the numerics layer.
#[derive(Debug, thiserror::Error)]
pub enum NumericsError {
    #[error("non-finite state at t = {t} s")]
    NonFinite { t: f64 },
    #[error("step size collapsed to {h:e} s at t = {t} s")]
    StepCollapse { t: f64, h: f64 },
    #[error("more than {max} steps before t = {t} s")]
    TooManySteps { t: f64, max: usize },
    #[error("right-hand side failed at t = {t} s: {source}")]
    Rhs {
        t: f64,
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("invalid integrator setting: {0}")]
    Settings(String),
    /// A table that cannot be built (`name` is the caller's label, e.g. a problem key).
    #[error("{name}: {message}")]
    Table { name: String, message: String },
    /// A quadratic program with malformed data.
    #[error("QP: {0}")]
    QpInput(String),
    /// The QP solver failed to produce a solution.
    #[error("QP solver: {0}")]
    QpSolver(String),
    #[error("sampling: {0}")]
    Sampling(String),
    /// A Riccati equation without a stabilising solution, or malformed data.
    #[error("Riccati equation: {0}")]
    Riccati(String),
}

/// What an error says about its cause; it decides the command line's exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input is at fault: a bad value, a combination the physics rejects (exit code 2).
    Input,
    /// A numerical failure: an integration that broke down (exit code 1).
    Numerical,
    /// An output could not be written (exit code 1).
    Output,
}

impl NumericsError {
    /// Bad settings, malformed tables or QP data are the caller's input; the others are
    /// numerical failures.
    pub fn kind(&self) -> ErrorKind {
        match self {
            NumericsError::Settings(_)
            | NumericsError::Table { .. }
            | NumericsError::QpInput(_)
            | NumericsError::Sampling(_) => ErrorKind::Input,
            _ => ErrorKind::Numerical,
        }
    }
}

/// The integrator's error type (the numerics layer's error).
pub type IntegrationError = NumericsError;

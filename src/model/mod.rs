//! Physical models: rocket, thrust, imperfections, aerodynamics, atmosphere, gravity,
//! environment, launchers, rail, rounds and the one [`scenario::Scenario`] type. Plain
//! validated data and the equations that belong to each object; no integration.

pub mod aero;
pub mod atmosphere;
pub mod dispersion;
pub mod environment;
pub mod flight_model;
pub mod gravity;
pub mod imperfection;
pub mod launch;
pub mod launcher;
pub mod pitch_control;
pub mod rail;
pub mod rocket;
pub mod rounds;
pub mod scenario;
pub mod stage;
pub mod thrust;
pub mod tvc;
pub mod wrench;

impl ModelError {
    /// Always the input's fault.
    pub fn kind(&self) -> crate::numerics::ErrorKind {
        crate::numerics::ErrorKind::Input
    }
}

/// Errors of the model layer: objects that cannot be built from the values given.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    Numerics(#[from] crate::numerics::NumericsError),
    #[error("{0}")]
    Aero(String),
    /// A thrust curve that cannot fly (`name`: the caller's label, e.g. a problem key).
    #[error("{name}: {message}")]
    Thrust { name: String, message: String },
    /// A RASP `.eng` motor file that cannot be read.
    #[error("{name}: {message}")]
    Eng { name: String, message: String },
}

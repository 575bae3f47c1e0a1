//! Simulation: the contact phases on the launcher (a Kane chain), free flight, exhaust
//! impingement, rail resolution and the firing driver that flies the rounds of a scenario one
//! after another (docs/design.md §1). Everything here integrates; the models it flies come from
//! `model`, the integrators from `numerics`.

pub mod chain;
pub(crate) mod contact;
pub(crate) mod firing;
pub(crate) mod flight;
pub mod free_flight;
pub(crate) mod impingement;
pub(crate) mod modes;
pub(crate) mod rail;
pub(crate) mod record;
pub(crate) mod ripple;
pub(crate) mod simulator;
pub(crate) mod strip;
pub mod tvc;

use serde::Serialize;

use crate::numerics::{ErrorKind, NumericsError};

pub use firing::{property_map, Firing, LauncherSample, Ripple, Round};
pub use rail::ResolvedRail;
pub use record::{
    Attitude, ContactExtremes, EogState, EogSummary, PointSummary, RailSummary, Sample, Summary,
    Trajectory,
};
pub use simulator::{Simulator, SAG_WARNING_RAD};

/// The phases of one round (docs/design.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Detent,
    Guidance,
    TipOff,
    FreeFlight,
}

impl Phase {
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Detent => "detent",
            Phase::Guidance => "guidance",
            Phase::TipOff => "tip-off",
            Phase::FreeFlight => "free flight",
        }
    }
}

/// Errors of the simulation layer.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("{phase} phase: {source}")]
    Integration {
        phase: &'static str,
        source: NumericsError,
    },
    #[error("rail.detent_force_n: the detent never releases: peak thrust {peak_n:?} N does not exceed the detent force {detent_n:?} N (it must be below the peak thrust)")]
    NeverReleased { peak_n: f64, detent_n: f64 },
    #[error("launch.elevation_deg: the rocket never leaves its aft stop: the thrust (peak {peak_n:?} N) never exceeds its weight along the rail ({weight_n:.1} N at the launch elevation); lower the elevation or raise rocket.thrust")]
    HeldByWeight { peak_n: f64, weight_n: f64 },
    #[error("{key}: {phase} phase: the rocket did not reach {target_m:.4} m of travel by t = {t_s:.3} s: {why}")]
    Stalled {
        /// The input most likely at fault.
        key: &'static str,
        phase: &'static str,
        target_m: f64,
        t_s: f64,
        /// What holds it back, and the keys to look at.
        why: &'static str,
    },
    #[error("end.max_time_s: the end condition was not reached by {0:?} s (raise it, or choose an end the flight reaches)")]
    EndNotReached(f64),
    #[error("end.time_s: the end time {end_s:?} s comes before the end of guidance at {eog_s:.4} s (it must be later)")]
    EndBeforeEog { end_s: f64, eog_s: f64 },
    /// No rail twist gives the spin asked for (the message starts with the key).
    #[error("{0}")]
    Rail(String),
    /// The launcher's static equilibrium under the rockets' weight (the message starts with the key at fault).
    #[error("{0}")]
    Equilibrium(String),
    #[error("the system mass matrix is not positive definite")]
    MassMatrix,
    /// An input that the simulation itself shows to be impossible, with the key at fault.
    #[error("{key}: {message}")]
    Input { key: &'static str, message: String },
}

impl SimError {
    /// A numerical failure (the integration broke down, a mass matrix lost definiteness), or
    /// the input's fault (a detent that never releases, a rocket that stalls on the rail, a
    /// spin no rail twist gives, a launcher too soft to carry the rockets' weight, an end not
    /// reached by `end.max_time_s`, …).
    pub fn kind(&self) -> ErrorKind {
        match self {
            SimError::Integration { .. } | SimError::MassMatrix => ErrorKind::Numerical,
            _ => ErrorKind::Input,
        }
    }
}

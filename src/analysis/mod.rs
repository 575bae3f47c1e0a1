//! Analysis over trajectories: deviations relative to the nominal rocket and to the rigid
//! launcher (Cochran 1980 App. A, §4.1), robustness over the imperfection direction, parameter
//! sweeps (the nonlinear frequency response, §4.1) and the linearised free-flight map.
pub mod deviation;
pub mod direction;
pub mod history;
pub mod linear;
pub mod salvo;
pub mod sweep;

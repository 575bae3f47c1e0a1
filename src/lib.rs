//! # launchopt — launchers as passive controllers
//!
//! A free-flight rocket disperses mostly because of its own imperfections; a compliant launcher
//! moves under the same imperfections during the few tens of milliseconds of guidance, and that
//! motion sets the rocket's state at end of guidance. Tuned right, the launcher cancels part of
//! the error (Cochran 1980). launchopt simulates the launcher/rocket system from ignition to the
//! end of flight and optimises the launcher.
//!
//! The crate is layered (docs/design.md §2), each layer importing only from those below:
//! `numerics` → `model` → `sim` → `problem` → `analysis` → `optimize` → `study` → `report`; the
//! command-line interface sits on top. This page is the API: the façade below loads a
//! problem, flies it, analyses it, solves its design problem and writes a report. The layer
//! modules themselves are public only so that the project's own integration tests, benchmarks
//! and examples can reach the physics directly; they are hidden from the documentation and are
//! not a stable interface.
//!
//! ```
//! use std::path::Path;
//! use launchopt::{deviation, Simulator, Study};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // Load and validate a bundled problem (a `base` overlay and `--set`-style overrides work).
//! let study = Study::load(Path::new("problems/cochran1980_nontipoff.toml"), &[])?;
//! let scenario = study.problem.scenario.clone();
//! assert_eq!(scenario.rounds.total(), 1); // one rocket on Cochran's pivot launcher
//!
//! // Fly it: the rail twist is resolved once (14 Hz at end of guidance for the nominal rocket
//! // on the rigid launcher), then the round flies to the end condition.
//! let sim = Simulator::new(scenario)?;
//! let flight = sim.run(false)?;
//! assert!((flight.summary.end.t_s - 2.9).abs() < 1e-12);
//! let reference = sim.rigid().nominal().run(false)?;
//! assert!((reference.summary.eog.spin_hz - 14.0).abs() < 1e-6);
//!
//! // Analyse it: the deviation of the imperfect rocket from its nominal twin, compliant and
//! // rigid launcher (Cochran 1980 App. A).
//! let compliant = deviation(&sim)?;
//! let rigid = deviation(&sim.rigid())?;
//! assert!(compliant.d_psi_w_rad.abs() > 0.0 && rigid.d_psi_w_rad.abs() > 0.0);
//! # Ok(())
//! # }
//! ```
//!
//! Solving a `[design]` section and writing the report:
//!
//! ```
//! use std::path::Path;
//! use std::sync::atomic::AtomicBool;
//! use launchopt::{objective, solve, Silent, Study};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let study = Study::load(Path::new("problems/cochran1980_solve_le15hz.toml"), &[])?;
//! let design = objective(&study)?;
//! let report = solve(&design, &Silent, &AtomicBool::new(false), false)?;
//! let best = &report.result.best;
//! // The low favourable band of the frequency response (Cochran 1980 §4.2).
//! assert!((2.0..=8.0).contains(&best.x[0]) && best.value < 1.0);
//! let dir = std::env::temp_dir().join("launchopt-doc-solve");
//! let files = launchopt::write_solve_report(
//!     &dir,
//!     study.name(),
//!     &design,
//!     &report,
//!     study.problem.report.angle_unit,
//!     &study.problem.warnings,
//! )?;
//! assert!(files.iter().any(|f| f == "solve.md"));
//! # Ok(())
//! # }
//! ```

#[doc(hidden)]
pub mod analysis;
mod cli;
#[doc(hidden)]
pub mod model;
#[doc(hidden)]
pub mod numerics;
#[doc(hidden)]
pub mod optimize;
#[doc(hidden)]
pub mod problem;
#[doc(hidden)]
pub mod report;
#[doc(hidden)]
pub mod sim;
#[doc(hidden)]
pub mod study;

pub use analysis::deviation::{deviation, Deviation};
pub use analysis::direction::Robust;
pub use analysis::measure::{Measure, PatternMeasure};
pub use analysis::pattern::{fire, FiringReport};
pub use analysis::sweep::{grid, sweep, Sweep, SweepSettings};
pub use model::scenario::Scenario;
pub use optimize::{Silent, SolveObserver};
pub use problem::{Problem, ProblemDoc, ProblemError};
pub use report::solve::write_all as write_solve_report;
pub use sim::{Firing, SimError, Simulator, Trajectory};
pub use study::solve::{objective, solve, SolveReport};
pub use study::{Study, StudyError};

/// The `launchopt` command line (the binary's `main`): parses the arguments, runs the command,
/// prints, and returns the exit code (0 success, 2 bad input, 1 a numerical failure or an
/// output that could not be written).
pub fn run_cli() -> std::process::ExitCode {
    cli::run()
}

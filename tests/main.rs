//! The integration tests, one binary: one module per capability, shared helpers in `common`.

mod aerobee150a;
mod aerobee_control;
mod bad_input;
mod closed_forms;
mod cochran1980;
mod cochran1980_sim;
mod common;
mod estimators;
mod fuzz;
mod history;
mod hostile;
mod interface;
mod invariants;
mod layering;
mod montecarlo;
mod mrl1977;
mod planar;
mod salvo_cli;
mod scenario;
mod solve;
mod solve_salvo;
mod stages;
mod sweep_cli;
mod trade;
mod versus;

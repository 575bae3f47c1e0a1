//! Output writers. Every file is written to a temporary file in the target directory and
//! renamed into place, so a failed run never leaves a half-written output.
pub mod atomic;
pub mod plot;
pub mod solve;
pub mod sweep;
pub mod trajectory;

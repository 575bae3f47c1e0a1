//! Range checks with messages that name the field, the value and the allowed range.

use std::fmt;

use super::error::{ProblemError, R};
use crate::numerics::table::Table1;
use crate::numerics::NumericsError;

/// Allowed interval for a number; `open_*` excludes the end point.
#[derive(Clone, Copy)]
pub(crate) struct Range {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) open_lo: bool,
    pub(crate) open_hi: bool,
}

pub(crate) const fn positive() -> Range {
    Range {
        lo: 0.0,
        hi: f64::INFINITY,
        open_lo: true,
        open_hi: true,
    }
}

pub(crate) const fn non_negative() -> Range {
    Range {
        lo: 0.0,
        hi: f64::INFINITY,
        open_lo: false,
        open_hi: true,
    }
}

pub(crate) const fn closed(lo: f64, hi: f64) -> Range {
    Range {
        lo,
        hi,
        open_lo: false,
        open_hi: false,
    }
}

/// (0, hi].
pub(crate) const fn open_positive(hi: f64) -> Range {
    Range {
        lo: 0.0,
        hi,
        open_lo: true,
        open_hi: false,
    }
}

/// A number as written in messages: plain decimal for ordinary magnitudes, exponent notation
/// for very small or very large ones (so 1e-14 is not printed with fourteen zeros).
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let l = if self.open_lo { '(' } else { '[' };
        let h = if self.open_hi { ')' } else { ']' };
        let fmt_v = |v: f64| {
            if v == f64::INFINITY {
                "∞".to_string()
            } else if v == f64::NEG_INFINITY {
                "−∞".to_string()
            } else {
                num(v)
            }
        };
        write!(f, "{l}{}, {}{h}", fmt_v(self.lo), fmt_v(self.hi))
    }
}

pub(crate) fn check(field: &str, v: f64, r: Range) -> R<f64> {
    let ok = v.is_finite()
        && (if r.open_lo { v > r.lo } else { v >= r.lo })
        && (if r.open_hi { v < r.hi } else { v <= r.hi });
    if ok {
        Ok(v)
    } else {
        Err(ProblemError::field(
            field,
            format!("value {} is outside the allowed range {r}", num(v)),
        ))
    }
}

/// [`check`] against a range that depends on another field, with a note saying which.
pub(crate) fn check_rel(field: &str, v: f64, r: Range, note: &str) -> R<f64> {
    check(field, v, r).map_err(|e| e.with_note(note))
}

/// A table y(x) from two problem keys.
/// Breakpoints a table may have (a thrust curve sampled at 10 kHz for 10 s).
pub const MAX_BREAKPOINTS: usize = 100_000;

pub(crate) fn table(field_x: &str, x: Vec<f64>, field_y: &str, y: Vec<f64>) -> R<Table1> {
    if x.len() > MAX_BREAKPOINTS {
        return Err(ProblemError::field(
            field_x,
            format!("has {} entries (at most {MAX_BREAKPOINTS})", x.len()),
        ));
    }
    if x.len() != y.len() {
        return Err(ProblemError::field(
            field_y,
            format!(
                "has {} entries but {field_x} has {} (lengths must match)",
                y.len(),
                x.len()
            ),
        ));
    }
    for (i, v) in y.iter().enumerate() {
        if !v.is_finite() {
            return Err(ProblemError::field(
                field_y,
                format!("entry {i} is {v} (must be finite)"),
            ));
        }
    }
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ProblemError::field(
                field_x,
                format!("entry {i} is {v} (must be finite)"),
            ));
        }
    }
    Table1::new(field_x, x, y).map_err(|m| {
        let msg = match m {
            NumericsError::Table { message, .. } => message,
            other => other.to_string(),
        };
        ProblemError::field(field_x, msg)
    })
}

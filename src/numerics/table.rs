//! Piecewise-linear tables of one variable (aerodynamic coefficients vs Mach, thrust vs time).
//!
//! Cochran 1980 App. C: "The aerodynamic reactions are modeled using tabulated data for
//! aerodynamic coefficients and the center of pressure location"; linear interpolation between
//! breakpoints, held constant beyond the ends (the tables cover the flight envelope; holding the
//! end value is the conventional choice and is stated in the README).

use super::NumericsError;

/// A validated table y(x) with strictly increasing breakpoints.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1 {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Table1 {
    /// Build a table; `name` is used in error messages (the problem-file key).
    pub fn new(name: &str, x: Vec<f64>, y: Vec<f64>) -> Result<Self, NumericsError> {
        let err = |message: String| NumericsError::Table {
            name: name.to_string(),
            message,
        };
        if x.is_empty() {
            return Err(err("table is empty (need at least 1 point)".into()));
        }
        if x.len() != y.len() {
            return Err(err(format!(
                "{} breakpoints but {} values (lengths must match)",
                x.len(),
                y.len()
            )));
        }
        for (i, v) in x.iter().chain(y.iter()).enumerate() {
            if !v.is_finite() {
                return Err(err(format!("entry {i} is {v} (must be finite)")));
            }
        }
        for i in 1..x.len() {
            if x[i] <= x[i - 1] {
                return Err(err(format!(
                    "breakpoints must be strictly increasing, but entry {i} = {} follows {}",
                    x[i],
                    x[i - 1]
                )));
            }
        }
        Ok(Self { x, y })
    }

    /// A table with one constant value everywhere (infallible: one finite breakpoint).
    pub fn constant(v: f64) -> Self {
        Self {
            x: vec![0.0],
            y: vec![v],
        }
    }

    pub fn xs(&self) -> &[f64] {
        &self.x
    }

    pub fn ys(&self) -> &[f64] {
        &self.y
    }

    /// Interval index and weight for `x` (constant extrapolation: weight clamped to [0, 1]).
    /// Tables that share breakpoints locate once and evaluate many columns with [`Table1::at`].
    #[inline]
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let n = self.x.len();
        if n == 1 || x <= self.x[0] {
            return (0, 0.0);
        }
        if x >= self.x[n - 1] {
            return (n - 2, 1.0);
        }
        let i = self.x.partition_point(|&xi| xi <= x) - 1;
        (i, (x - self.x[i]) / (self.x[i + 1] - self.x[i]))
    }

    /// Value at a location from [`Table1::locate`] of a table with the same breakpoints.
    #[inline]
    pub fn at(&self, (i, w): (usize, f64)) -> f64 {
        if self.y.len() == 1 {
            return self.y[0];
        }
        self.y[i] + w * (self.y[i + 1] - self.y[i])
    }

    /// Same breakpoints as `other`.
    pub fn same_grid(&self, other: &Table1) -> bool {
        self.x == other.x
    }

    /// Linear interpolation, constant extrapolation.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x <= self.x[0] {
            return self.y[0];
        }
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        // Tables are short (≤ a few dozen rows): binary search is branch-light enough.
        let i = match self.x.partition_point(|&xi| xi <= x) {
            0 => 0,
            k => k - 1,
        };
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let w = (x - x0) / (x1 - x0);
        self.y[i] + w * (self.y[i + 1] - self.y[i])
    }

    /// Slope dy/dx at `x` (zero beyond the ends, where the table is held constant).
    #[inline]
    pub fn slope(&self, x: f64) -> f64 {
        let n = self.x.len();
        if n == 1 || x < self.x[0] || x >= self.x[n - 1] {
            return 0.0;
        }
        let i = self.x.partition_point(|&xi| xi <= x) - 1;
        (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i])
    }

    /// Multiply every value by `k` (e.g. a thrust scale factor).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.iter().map(|v| v * k).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let t = Table1::new("t", vec![0.0, 1.0, 3.0], vec![1.0, 3.0, -1.0]).unwrap();
        assert_eq!(t.eval(-1.0), 1.0);
        assert_eq!(t.eval(0.5), 2.0);
        assert_eq!(t.eval(2.0), 1.0);
        assert_eq!(t.eval(1.0), 3.0);
        assert_eq!(t.eval(9.0), -1.0);
    }

    #[test]
    fn rejects_bad_tables() {
        assert!(Table1::new("t", vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Table1::new("t", vec![1.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Table1::new("t", vec![0.0], vec![1.0, 2.0]).is_err());
        assert!(Table1::new("t", vec![0.0, f64::NAN], vec![1.0, 2.0]).is_err());
        assert!(Table1::new("t", vec![], vec![]).is_err());
    }
}

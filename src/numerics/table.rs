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
    /// Where to start looking for x's interval ([`Cells`]; a function of `x` alone).
    cells: Cells,
}

/// A lookup index over equal cells of the breakpoints' span, no wider than the narrowest
/// interval (at most [`Cells::MAX`] cells): `first[j]` is the interval holding cell j's
/// start, so that finding x's interval takes one multiplication and a step or two instead of
/// a binary search (the aerodynamic tables are read on every right-hand side; the binary
/// search was ~10 % of a flight, reports/performance.md). The interval found is the same as
/// the search's: the last breakpoint at or below x.
#[derive(Clone, Debug, PartialEq)]
struct Cells {
    inv_width: f64,
    first: Vec<usize>,
    /// 1 / (x[i+1] − x[i]) per interval: the interpolation weight by a multiplication.
    inv_dx: Vec<f64>,
}

impl Cells {
    const MAX: usize = 4096;

    fn new(x: &[f64]) -> Cells {
        let n = x.len();
        let inv_dx = x.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        if n < 3 {
            return Cells {
                inv_width: 0.0,
                first: vec![0],
                inv_dx,
            };
        }
        let span = x[n - 1] - x[0];
        let narrowest = x
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let count = ((span / narrowest).ceil() as usize).clamp(1, Cells::MAX);
        let width = span / count as f64;
        let first = (0..count)
            .map(|j| {
                let start = x[0] + width * j as f64;
                (x.partition_point(|&xi| xi <= start).max(1) - 1).min(n - 2)
            })
            .collect();
        Cells {
            inv_width: 1.0 / width,
            first,
            inv_dx,
        }
    }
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
        let cells = Cells::new(&x);
        Ok(Self { x, y, cells })
    }

    /// A table with one constant value everywhere (infallible: one finite breakpoint).
    pub fn constant(v: f64) -> Self {
        Self {
            x: vec![0.0],
            y: vec![v],
            cells: Cells::new(&[0.0]),
        }
    }

    pub fn xs(&self) -> &[f64] {
        &self.x
    }

    pub fn ys(&self) -> &[f64] {
        &self.y
    }

    /// The last breakpoint at or below `x`, for x[0] < x < x[n−1] (n ≥ 2): from the cell's
    /// first interval, stepped to the right one (the same index as a binary search).
    #[inline]
    fn interval(&self, x: f64) -> usize {
        let xs = &self.x;
        let cell = (((x - xs[0]) * self.cells.inv_width) as usize).min(self.cells.first.len() - 1);
        let mut i = self.cells.first[cell];
        // x < x[n−1] and x[0] < x bound both walks inside [0, n−2].
        while xs[i + 1] <= x {
            i += 1;
        }
        while xs[i] > x {
            i -= 1;
        }
        i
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
        let i = self.interval(x);
        (i, (x - self.x[i]) * self.cells.inv_dx[i])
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
        let i = self.interval(x);
        let w = (x - self.x[i]) * self.cells.inv_dx[i];
        self.y[i] + w * (self.y[i + 1] - self.y[i])
    }

    /// Slope dy/dx at `x` (zero beyond the ends, where the table is held constant).
    #[inline]
    pub fn slope(&self, x: f64) -> f64 {
        let n = self.x.len();
        if n == 1 || x < self.x[0] || x >= self.x[n - 1] {
            return 0.0;
        }
        let i = self.interval(x);
        (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i])
    }

    /// Multiply every value by `k` (e.g. a thrust scale factor).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.iter().map(|v| v * k).collect(),
            cells: self.cells.clone(),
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
    fn the_cell_index_finds_the_binary_search_interval() {
        // Uneven breakpoints (the Cochran axial table's Mach grid and a crowded one), probed
        // on and between every breakpoint and at fine steps.
        let grids = [
            vec![
                0.0, 0.80, 0.90, 0.95, 1.00, 1.10, 1.20, 1.28, 1.50, 2.00, 2.50, 3.00, 3.50, 4.00,
            ],
            vec![-3.0, -2.999, -1.0, 0.0, 1e-6, 2e-6, 5.0, 1e4],
            vec![0.0, 1.0],
        ];
        for xs in grids {
            let ys: Vec<f64> = xs.iter().map(|v| v * v - 0.3 * v).collect();
            let t = Table1::new("t", xs.clone(), ys).unwrap();
            let (lo, hi) = (xs[0], xs[xs.len() - 1]);
            let mut probes: Vec<f64> = xs.clone();
            probes.extend(xs.iter().map(|v| v.next_up()));
            probes.extend(xs.iter().map(|v| v.next_down()));
            probes.extend((0..=10_000).map(|k| lo + (hi - lo) * k as f64 / 10_000.0));
            for x in probes.into_iter().filter(|&x| x > lo && x < hi) {
                let expect = xs.partition_point(|&xi| xi <= x) - 1;
                assert_eq!(t.interval(x), expect, "x = {x:e}");
            }
        }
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

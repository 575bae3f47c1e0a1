//! Thrust history and the burnt-propellant fraction derived from it.
//!
//! Cochran 1980 App. C: "The actual modeling of the thrust is accomplished by specifying a
//! thrust profile." Mass flow is taken proportional to thrust (constant effective exhaust
//! velocity), so the burnt fraction at time t is the delivered impulse fraction
//! f(t) = ∫₀ᵗ F dt / ∫₀^t_bo F dt; mass and inertias vary linearly in f.

use super::ModelError;
use crate::numerics::table::Table1;

#[derive(Clone, Debug, PartialEq)]
pub struct ThrustCurve {
    table: Table1,
    /// Cumulative impulse at each breakpoint, N·s.
    cumulative: Vec<f64>,
    /// Thrust slope on each interval, N/s (precomputed: the lookup is on the hot path).
    slope: Vec<f64>,
    total_impulse: f64,
    burnout_time: f64,
}

impl ThrustCurve {
    /// `name` is the problem key used in error messages.
    pub fn new(name: &str, time_s: Vec<f64>, force_n: Vec<f64>) -> Result<Self, ModelError> {
        let err = |message: String| ModelError::Thrust {
            name: name.to_string(),
            message,
        };
        let table = Table1::new(name, time_s, force_n)?;
        let (t, f) = (table.xs(), table.ys());
        if t[0] < 0.0 {
            return Err(err(format!("first time is {} s (must be ≥ 0)", t[0])));
        }
        if let Some((i, v)) = f.iter().enumerate().find(|(_, v)| **v < 0.0) {
            return Err(err(format!("thrust entry {i} is {v} N (must be ≥ 0)")));
        }
        let mut cumulative = vec![0.0; t.len()];
        for i in 1..t.len() {
            cumulative[i] = cumulative[i - 1] + 0.5 * (f[i] + f[i - 1]) * (t[i] - t[i - 1]);
        }
        let total_impulse = cumulative[t.len() - 1];
        let slope = (1..t.len())
            .map(|i| (f[i] - f[i - 1]) / (t[i] - t[i - 1]))
            .collect();
        if total_impulse <= 0.0 {
            return Err(err(format!(
                "total impulse is {total_impulse} N·s (need a positive thrust somewhere)"
            )));
        }
        // Burnout: the last breakpoint at which thrust is nonzero is followed by zero thrust.
        let last_nonzero = f.iter().rposition(|v| *v > 0.0).unwrap_or(0);
        let burnout_time = if last_nonzero + 1 < t.len() {
            t[last_nonzero + 1]
        } else {
            t[t.len() - 1]
        };
        Ok(Self {
            table,
            cumulative,
            slope,
            total_impulse,
            burnout_time,
        })
    }

    /// Thrust magnitude at time t (zero before the first and after the last breakpoint).
    #[inline]
    pub fn force(&self, t: f64) -> f64 {
        let ts = self.table.xs();
        if t < ts[0] || t > ts[ts.len() - 1] {
            0.0
        } else {
            self.table.eval(t)
        }
    }

    /// Burnt fraction f(t) ∈ [0, 1] (exact integral of the piecewise-linear thrust).
    #[inline]
    pub fn burnt_fraction(&self, t: f64) -> f64 {
        let ts = self.table.xs();
        let fs = self.table.ys();
        let n = ts.len();
        if t <= ts[0] {
            return 0.0;
        }
        if t >= ts[n - 1] {
            return 1.0;
        }
        let i = ts.partition_point(|&x| x <= t) - 1;
        let dt = t - ts[i];
        let slope = (fs[i + 1] - fs[i]) / (ts[i + 1] - ts[i]);
        let partial = fs[i] * dt + 0.5 * slope * dt * dt;
        ((self.cumulative[i] + partial) / self.total_impulse).clamp(0.0, 1.0)
    }

    /// Thrust and burnt fraction together (one table search).
    #[inline]
    pub fn force_and_fraction(&self, t: f64) -> (f64, f64) {
        let ts = self.table.xs();
        let fs = self.table.ys();
        let n = ts.len();
        if t < ts[0] {
            return (0.0, 0.0);
        }
        if t >= ts[n - 1] {
            return (if t == ts[n - 1] { fs[n - 1] } else { 0.0 }, 1.0);
        }
        let i = ts.partition_point(|&x| x <= t) - 1;
        let dt = t - ts[i];
        let slope = self.slope[i];
        let partial = fs[i] * dt + 0.5 * slope * dt * dt;
        (
            fs[i] + slope * dt,
            ((self.cumulative[i] + partial) / self.total_impulse).clamp(0.0, 1.0),
        )
    }

    /// Time derivative of the burnt fraction, 1/s.
    #[inline]
    pub fn burn_rate(&self, t: f64) -> f64 {
        self.force(t) / self.total_impulse
    }

    pub fn total_impulse(&self) -> f64 {
        self.total_impulse
    }

    pub fn burnout_time(&self) -> f64 {
        self.burnout_time
    }

    /// Breakpoints: the integrator restarts there because the thrust slope is discontinuous.
    pub fn breakpoints(&self) -> &[f64] {
        self.table.xs()
    }

    /// The same motor with its total impulse scaled by `impulse` and its burn stretched by
    /// `time`: F'(t) = (impulse/time) F(t/time), so ∫F' dt = impulse · ∫F dt and the burnt
    /// fraction (hence mass flow, mass and inertia, App. C) follows the stretched curve.
    pub fn scaled(&self, impulse: f64, time: f64) -> Result<ThrustCurve, ModelError> {
        if !(impulse.is_finite() && impulse > 0.0 && time.is_finite() && time > 0.0) {
            return Err(ModelError::Thrust {
                name: "rocket.thrust".to_string(),
                message: format!(
                    "impulse scale {impulse} and burn-time scale {time} (allowed: finite, > 0)"
                ),
            });
        }
        let k = impulse / time;
        ThrustCurve::new(
            "rocket.thrust",
            self.table.xs().iter().map(|t| t * time).collect(),
            self.table.ys().iter().map(|f| f * k).collect(),
        )
    }

    pub fn peak(&self) -> f64 {
        self.table.ys().iter().cloned().fold(0.0, f64::max)
    }
}

/// Parse a RASP `.eng` motor file: `;` comments, one header line
/// (`name diameter_mm length_mm delays propellant_kg total_kg maker`), then `time thrust` pairs.
/// Returns the (time, thrust) columns with a leading (0, 0) point added when missing.
pub fn parse_eng(text: &str, name: &str) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
    // Every error names the file and its line: "motor.eng:7: ...".
    let err = |line: usize, message: String| ModelError::Eng {
        name: if line == 0 {
            name.to_string()
        } else {
            format!("{name}:{line}")
        },
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split(';').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (hline, header) = lines
        .next()
        .ok_or_else(|| err(0, "empty .eng file (need a header line and data)".into()))?;
    if header.split_whitespace().count() < 7 {
        return Err(err(
            hline,
            format!(
                "header '{header}' must have 7 fields (name diameter length delays propellant_mass total_mass maker)"
            ),
        ));
    }
    let (mut t, mut f) = (Vec::new(), Vec::new());
    for (n, l) in lines {
        let cols: Vec<&str> = l.split_whitespace().collect();
        if cols.len() != 2 {
            return Err(err(n, format!("'{l}' must be 'time thrust' (two numbers)")));
        }
        let parse = |s: &str, what: &str| match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(err(n, format!("{what} '{s}' is not a finite number"))),
        };
        let (ti, fi) = (parse(cols[0], "time")?, parse(cols[1], "thrust")?);
        if ti < 0.0 {
            return Err(err(n, format!("time {ti} s is negative (must be ≥ 0)")));
        }
        if let Some(&prev) = t.last() {
            if ti <= prev {
                return Err(err(
                    n,
                    format!("time {ti} s does not follow {prev} s (times must increase)"),
                ));
            }
        }
        if fi < 0.0 {
            return Err(err(n, format!("thrust {fi} N is negative (must be ≥ 0)")));
        }
        t.push(ti);
        f.push(fi);
    }
    if t.is_empty() {
        return Err(err(0, ".eng file has no thrust data".into()));
    }
    if t[0] > 0.0 {
        t.insert(0, 0.0);
        f.insert(0, 0.0);
    }
    Ok((t, f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_fraction_is_exact_integral() {
        let c = ThrustCurve::new("t", vec![0.0, 1.0, 2.0], vec![0.0, 2.0, 0.0]).unwrap();
        assert_eq!(c.total_impulse(), 2.0);
        assert!((c.burnt_fraction(0.5) - 0.125).abs() < 1e-15);
        assert!((c.burnt_fraction(1.0) - 0.5).abs() < 1e-15);
        assert!((c.burnt_fraction(1.5) - 0.875).abs() < 1e-15);
        assert_eq!(c.burnt_fraction(3.0), 1.0);
        assert_eq!(c.burnout_time(), 2.0);
        assert_eq!(c.force(2.5), 0.0);
    }

    #[test]
    fn combined_lookup_matches_separate() {
        let c = ThrustCurve::new("t", vec![0.0, 0.3, 1.0, 2.0], vec![0.0, 5.0, 2.0, 0.0]).unwrap();
        for k in 0..=250 {
            let t = -0.1 + 0.01 * k as f64;
            let (f, b) = c.force_and_fraction(t);
            assert!((f - c.force(t)).abs() < 1e-12, "t={t}");
            assert!((b - c.burnt_fraction(t)).abs() < 1e-12, "t={t}");
        }
    }

    #[test]
    fn eng_parse() {
        let txt = "; comment\nX 30 300 0 1.0 2.0 ACME\n0.1 10\n0.5 12 ; tail\n1.0 0\n";
        let (t, f) = parse_eng(txt, "e").unwrap();
        assert_eq!(t, vec![0.0, 0.1, 0.5, 1.0]);
        assert_eq!(f, vec![0.0, 10.0, 12.0, 0.0]);
        assert!(parse_eng("X 1 2 3 4 5 6\n0.1 a\n", "e").is_err());
        assert!(parse_eng("", "e").is_err());
        // Each error names the file and the line.
        for (text, line, what) in [
            ("; c\nX 1 2 3 4 5 6\n0.1 5\n0.1 6\n", 4, "does not follow"),
            ("X 1 2 3 4 5 6\n0.1 5\n\n0.2 -1\n", 4, "negative"),
            ("X 1 2 3 4 5 6\n0.1 inf\n", 2, "not a finite number"),
            ("X 1 2\n", 1, "7 fields"),
        ] {
            let e = parse_eng(text, "m.eng").unwrap_err().to_string();
            assert!(e.starts_with(&format!("m.eng:{line}: ")), "{e}");
            assert!(e.contains(what), "{e}");
        }
    }
}

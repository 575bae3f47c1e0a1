//! A fixed Monte Carlo sample set as a design measure (docs/design.md §1.6): samples
//! 0 … n − 1 of the problem's `[dispersion]`, the same for every design (common random numbers
//! across designs as well as between the two launchers), so the measure is a deterministic,
//! piecewise-smooth function of the design rather than a noisy one.
//!
//! Each launcher's side is flown on its own so that designs sharing a rigid reference (same
//! [`MonteCarlo::rigid_key`]) fly it once. A sample that fails on either side is left out of
//! both patterns (the pairs stay pairs) and counted.

use serde::Serialize;

use super::run::MonteCarlo;
use super::stats::{PatternStats, Statistic};

/// One launcher's end points per sample: the rounds' points, or why the sample failed.
pub type Side = Vec<Result<Vec<[f64; 2]>, String>>;

/// The paired patterns of a fixed sample set.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPatterns {
    pub compliant: Vec<[f64; 2]>,
    pub rigid: Vec<[f64; 2]>,
    /// (sample index, launcher, reason) of every sample left out.
    pub failed: Vec<(usize, &'static str, String)>,
    pub samples: usize,
}

impl FixedPatterns {
    /// Pair the two sides sample by sample.
    pub fn pair(compliant: &Side, rigid: &Side) -> FixedPatterns {
        let mut out = FixedPatterns {
            compliant: Vec::new(),
            rigid: Vec::new(),
            failed: Vec::new(),
            samples: compliant.len().min(rigid.len()),
        };
        for (i, (c, r)) in compliant.iter().zip(rigid).enumerate() {
            match (c, r) {
                (Ok(c), Ok(r)) => {
                    out.compliant.extend_from_slice(c);
                    out.rigid.extend_from_slice(r);
                }
                (Err(e), _) => out.failed.push((i, "compliant", e.clone())),
                (_, Err(e)) => out.failed.push((i, "rigid", e.clone())),
            }
        }
        out
    }
}

/// What a design delivers over the fixed sample set: both patterns' statistics about their
/// own nominal points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FixedStats {
    pub samples: usize,
    pub samples_failed: usize,
    pub compliant: PatternStats,
    pub rigid: PatternStats,
}

impl FixedStats {
    /// The statistics of `p`: each side's bias about its own nominal point, both CEPs about the
    /// aim `rigid_nominal` (the design's own rigid nominal, or the fixed reference's).
    pub fn of(mc: &MonteCarlo, p: &FixedPatterns, rigid_nominal: [f64; 2]) -> FixedStats {
        FixedStats {
            samples: p.samples,
            samples_failed: p.failed.len(),
            compliant: PatternStats::of(&p.compliant, mc.nominal().compliant_m, rigid_nominal),
            rigid: PatternStats::of(&p.rigid, rigid_nominal, rigid_nominal),
        }
    }

    /// The statistic of each launcher.
    pub fn values(&self, stat: Statistic) -> (f64, f64) {
        (stat.value(&self.compliant), stat.value(&self.rigid))
    }
}

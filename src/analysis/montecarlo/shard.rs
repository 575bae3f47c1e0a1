//! A run split over processes: shard k of N flies the contiguous block of sample indices
//! [⌊k n / N⌋, ⌊(k+1) n / N⌋) and writes its records with the run's identity; merging checks that
//! the shards belong together — same identity, every k of N exactly once, blocks disjoint and
//! covering [0, n) — and gives the records of a one-process run, in order.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::{RunIdentity, SampleRecord};

/// Format tag of a shard file.
pub const SHARD_FORMAT: &str = "launchopt-montecarlo-shard/1";

/// The samples of shard `k` of `n_shards` for a run of `samples` samples.
pub fn block(samples: usize, k: usize, n_shards: usize) -> Range<usize> {
    let lo = (samples as u128 * k as u128 / n_shards as u128) as usize;
    let hi = (samples as u128 * (k as u128 + 1) / n_shards as u128) as usize;
    lo..hi
}

/// One shard's file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    pub format: String,
    pub identity: RunIdentity,
    pub shard: usize,
    pub shards: usize,
    pub first: usize,
    pub end: usize,
    /// The shard was stopped before its last sample (Ctrl-C): it cannot be merged.
    pub interrupted: bool,
    pub records: Vec<SampleRecord>,
}

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("{file}: not a launchopt Monte Carlo shard file (format '{found}', expected '{SHARD_FORMAT}')")]
    Format { file: String, found: String },
    #[error(
        "{file}: belongs to another run ({what} differs: {found} here, {expected} in {first_file})"
    )]
    Mismatch {
        file: String,
        first_file: String,
        what: &'static str,
        found: String,
        expected: String,
    },
    #[error("{file}: shard {k} of {n} appears twice (also in {other})")]
    Duplicate {
        file: String,
        other: String,
        k: usize,
        n: usize,
    },
    #[error("shards missing: {missing} of {n} (each shard k of N is written by `launchopt montecarlo … --shard k/N`)")]
    Missing { missing: String, n: usize },
    #[error("{file}: shard {k} of {n} holds samples {first}..{end}, but that shard's block is {lo}..{hi}")]
    Block {
        file: String,
        k: usize,
        n: usize,
        first: usize,
        end: usize,
        lo: usize,
        hi: usize,
    },
    #[error("{file}: shard {k} was interrupted after {done} of its {of} samples: run it again")]
    Incomplete {
        file: String,
        k: usize,
        done: usize,
        of: usize,
    },
    #[error("no shard files given")]
    Empty,
}

impl ShardFile {
    pub fn new(identity: RunIdentity, k: usize, n: usize, records: Vec<SampleRecord>) -> ShardFile {
        let b = block(identity.samples, k, n);
        let interrupted = records.len() < b.len();
        ShardFile {
            format: SHARD_FORMAT.to_string(),
            shard: k,
            shards: n,
            first: b.start,
            end: b.end,
            interrupted,
            records,
            identity,
        }
    }
}

/// Merge shards (with the file each came from, for messages): the run's identity and every
/// record in sample order.
/// The first way shard `s` does not belong to the run of identity `id` in `n` shards: what
/// differs, its value there and in the first shard.
fn identity_mismatch(
    s: &ShardFile,
    id: &RunIdentity,
    n: usize,
) -> Option<(&'static str, String, String)> {
    if s.identity.problem_hash != id.problem_hash {
        return Some((
            "problem hash",
            s.identity.problem_hash.clone(),
            id.problem_hash.clone(),
        ));
    }
    if s.identity.seed != id.seed {
        return Some(("seed", s.identity.seed.to_string(), id.seed.to_string()));
    }
    if s.identity.samples != id.samples {
        return Some((
            "sample count",
            s.identity.samples.to_string(),
            id.samples.to_string(),
        ));
    }
    if s.shards != n {
        return Some(("shard count N", s.shards.to_string(), n.to_string()));
    }
    if s.identity.versus != id.versus {
        let text = |v: &Option<super::Versus>| {
            v.as_ref()
                .map_or("none".to_string(), |v| v.overrides.join(", "))
        };
        return Some((
            "--versus variant",
            text(&s.identity.versus),
            text(&id.versus),
        ));
    }
    if s.identity != *id {
        return Some((
            "run settings (nominal flight or bootstrap)",
            format!("{:?}", s.identity.bootstrap),
            format!("{:?}", id.bootstrap),
        ));
    }
    None
}

pub fn merge(
    shards: Vec<(String, ShardFile)>,
) -> Result<(RunIdentity, Vec<SampleRecord>), MergeError> {
    let Some((first_file, first)) = shards.first() else {
        return Err(MergeError::Empty);
    };
    let first_file = first_file.clone();
    let id = first.identity.clone();
    let n = first.shards;
    let mut slots: Vec<Option<(String, ShardFile)>> = vec![None; n];
    for (file, s) in shards {
        if s.format != SHARD_FORMAT {
            return Err(MergeError::Format {
                file,
                found: s.format,
            });
        }
        let mismatch = |what: &'static str, found: String, expected: String| MergeError::Mismatch {
            file: file.clone(),
            first_file: first_file.clone(),
            what,
            found,
            expected,
        };
        if let Some((what, found, expected)) = identity_mismatch(&s, &id, n) {
            return Err(mismatch(what, found, expected));
        }
        let b = block(id.samples, s.shard, n);
        if s.shard >= n || s.first != b.start || s.end != b.end {
            return Err(MergeError::Block {
                file,
                k: s.shard,
                n,
                first: s.first,
                end: s.end,
                lo: b.start,
                hi: b.end,
            });
        }
        let indices_ok = s.records.len() == b.len()
            && s.records.iter().zip(b.clone()).all(|(r, i)| r.index == i);
        if s.interrupted || !indices_ok {
            return Err(MergeError::Incomplete {
                file,
                k: s.shard,
                done: s.records.len(),
                of: b.len(),
            });
        }
        let k = s.shard;
        if let Some((other, _)) = &slots[k] {
            return Err(MergeError::Duplicate {
                file,
                other: other.clone(),
                k,
                n,
            });
        }
        slots[k] = Some((file, s));
    }
    let missing: Vec<String> = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing: missing.join(", "),
            n,
        });
    }
    let records = slots
        .into_iter()
        .flatten()
        .flat_map(|(_, s)| s.records)
        .collect();
    Ok((id, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_partition_the_samples() {
        for (n, shards) in [(10, 3), (7, 7), (5, 8), (1000, 4)] {
            let mut next = 0;
            for k in 0..shards {
                let b = block(n, k, shards);
                assert_eq!(b.start, next);
                next = b.end;
            }
            assert_eq!(next, n);
        }
    }
}

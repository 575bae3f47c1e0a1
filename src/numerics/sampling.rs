//! Space-filling samples of the unit cube [0, 1)^d: Sobol' points with a seeded random digital
//! shift.
//!
//! The sequence comes from the `sobol` crate: Joe & Kuo's direction numbers (2008,
//! `new-joe-kuo-6`), 64-bit integers in Gray-code order (Antonov–Saleev), the order of Joe–Kuo
//! and SciPy. Each coordinate's integer is XORed with a per-dimension word from the seeded
//! stream [`random::stream`]`(seed, 0)` and scaled to [0, 1) by its top 53 bits. A digital shift
//! keeps every net property of the sequence — the first 2^k points of each 1-D projection put
//! one point in each cell [j/2^k, (j+1)/2^k), and the first two dimensions form a (0, m, 2)-net —
//! while different seeds give different, equally well-spread designs.
//!
//! Why this crate: it reproduces, bit for bit, the sequence launchopt's own generator produced
//! before (checked for 1–32 dimensions), so no design result moved when the hand-written code was
//! removed. `sobol_burley` (Owen-scrambled, Burley 2020) was tried: its limits (2^16 points,
//! `f32`) would do, but a different sequence moves the result of a small sample — the bundled
//! 16-point frequency solve then missed its 5 Hz basin — without making the search better.
//!
//! ```
//! use launchopt::numerics::sampling::sobol;
//! let p = sobol(2, 16, 1).unwrap();
//! // The first 16 points put exactly one point in each 1/16 of either axis.
//! for d in 0..2 {
//!     let mut cells: Vec<usize> = p.iter().map(|x| (x[d] * 16.0) as usize).collect();
//!     cells.sort();
//!     assert_eq!(cells, (0..16).collect::<Vec<_>>());
//! }
//! ```

use rand_core::Rng;

use super::random;
use super::NumericsError;

/// Largest dimension [`sobol()`] supports (the crate's minimal Joe–Kuo table).
pub const SOBOL_MAX_DIMS: usize = 100;

/// `n` digitally shifted Sobol' points in `dims` dimensions for `seed`: point i, coordinate d is
/// `out[i][d]`, in Gray-code order; point 0 is the shift itself.
pub fn sobol(dims: usize, n: usize, seed: u64) -> Result<Vec<Vec<f64>>, NumericsError> {
    if dims == 0 || dims > SOBOL_MAX_DIMS {
        return Err(NumericsError::Sampling(format!(
            "Sobol' points have 1 to {SOBOL_MAX_DIMS} dimensions, {dims} requested"
        )));
    }
    let params = sobol::params::JoeKuoD6::minimal();
    let mut rng = random::stream(seed, 0);
    let shift: Vec<u64> = (0..dims).map(|_| rng.next_u64()).collect();
    Ok(sobol::Sobol::<u64>::new(dims, &params)
        .take(n)
        .map(|p| {
            p.iter()
                .zip(&shift)
                .map(|(&x, &s)| to_unit(x ^ s))
                .collect()
        })
        .collect())
}

/// Points per Owen-scrambled sequence of [`owen_sobol`] (the `sobol_burley` crate's depth).
pub const OWEN_SOBOL_POINTS: u64 = 1 << 16;

/// Coordinate `dim` of point `index` of the Owen-scrambled Sobol' sequence `seed`, in (0, 1):
/// the randomised quasi-Monte Carlo points of a dispersion run.
///
/// `sobol_burley` (Burley 2020, *Practical hash-based Owen scrambling*, JCGT 9(4)) composes
/// a hash-based nested uniform (Owen) scramble of the index, the Joe–Kuo Sobol' integer of
/// the dimension and a second Owen scramble of the result; this is its `sample()` built from
/// the crate's public `parts`, keeping all 32 bits and returning the cell midpoint
/// (k + ½)/2³² as f64, so that an inverse CDF never sees 0 or 1 (`sample()` rounds to 23 bits
/// of an f32). Each seed is an independent randomisation; the index is shuffled per seed, so
/// dimensions past the crate's 256 and points past its 2¹⁶ continue in fresh, independent
/// sequences (its documented seeding work-around). A pure function of (seed, index, dim).
pub fn owen_sobol(seed: u64, index: u64, dim: u32) -> f64 {
    owen_sobol_in(owen_block_seed(seed, index, dim), index, dim)
}

/// The 32-bit scramble seed of the block of [`owen_sobol`] that holds (index, dim): a pure
/// function of (seed, index / 2¹⁶, dim / 256), so a caller drawing many coordinates of one
/// point computes it once per block.
pub fn owen_block_seed(seed: u64, index: u64, dim: u32) -> u32 {
    let block = (index / OWEN_SOBOL_POINTS)
        .wrapping_mul(0x9E37_79B9)
        .wrapping_add((dim / sobol_burley::NUM_DIMENSIONS) as u64);
    let mut rng = random::stream(seed, block);
    (rng.next_u64() >> 32) as u32
}

/// [`owen_sobol`] with its block's seed `s` ([`owen_block_seed`]) given.
#[inline]
pub fn owen_sobol_in(s: u32, index: u64, dim: u32) -> f64 {
    owen_sobol_shuffled(s, owen_shuffle(s, index), dim)
}

/// The shuffled index of point `index` in the block of seed `s` ([`owen_block_seed`]): the same
/// for every dimension of the block, so a caller drawing many coordinates of one point computes
/// it once ([`owen_sobol_shuffled`]).
#[inline]
pub fn owen_shuffle(s: u32, index: u64) -> u32 {
    use sobol_burley::parts::{hash, owen_scramble_rev};
    let i = (index % OWEN_SOBOL_POINTS) as u32;
    owen_scramble_rev(i.reverse_bits(), hash(s ^ 0x79c6_8e4a))
}

/// Coordinate `dim` of the point whose shuffled index in the block of seed `s` is `shuffled`
/// ([`owen_shuffle`]): [`owen_sobol_in`] without the index shuffle.
#[inline]
pub fn owen_sobol_shuffled(s: u32, shuffled: u32, dim: u32) -> f64 {
    use sobol_burley::parts::{hash, owen_scramble_rev, sobol_rev};
    let d = dim % sobol_burley::NUM_DIMENSIONS;
    let x = sobol_rev(shuffled, d);
    let scramble = {
        let s = s.wrapping_mul(0x9c8f_2d3b);
        (d >> 2) ^ s ^ [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8][d as usize & 0b11]
    };
    let v = owen_scramble_rev(x, hash(scramble)).reverse_bits();
    (v as f64 + 0.5) * (1.0 / 4_294_967_296.0)
}

/// 64-bit integer fraction → f64 in [0, 1): the top 53 bits, exactly scaled.
fn to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 32-bit points are the crate's own `sample()` before its rounding to an f32, and the
    /// first 2^k points of every coordinate are stratified (one per cell of 2^-k).
    #[test]
    fn owen_sobol_is_the_crates_sequence_and_stratified() {
        let s = (random::stream(5, 0).next_u64() >> 32) as u32;
        for i in 0..64u32 {
            for d in [0u32, 1, 7, 200] {
                let ours = owen_sobol(5, i as u64, d);
                let theirs = sobol_burley::sample(i, d, s) as f64;
                assert!((ours - theirs).abs() < 2.0 / (1u64 << 23) as f64, "{i} {d}");
            }
        }
        for seed in [1u64, 2] {
            for d in [0u32, 3, 300] {
                let n = 256;
                let mut cells: Vec<usize> = (0..n)
                    .map(|i| (owen_sobol(seed, i as u64, d) * n as f64) as usize)
                    .collect();
                cells.sort();
                assert_eq!(cells, (0..n).collect::<Vec<_>>(), "seed {seed} dim {d}");
            }
        }
        assert_ne!(owen_sobol(1, 3, 0), owen_sobol(2, 3, 0));
    }

    #[test]
    fn deterministic_in_unit_cube_and_seed_dependent() {
        let a = sobol(5, 64, 3).unwrap();
        assert_eq!(a, sobol(5, 64, 3).unwrap());
        assert_ne!(a, sobol(5, 64, 4).unwrap());
        assert!(a.iter().flatten().all(|x| (0.0..1.0).contains(x)));
        assert!(sobol(SOBOL_MAX_DIMS + 1, 4, 1).is_err());
        assert!(sobol(0, 4, 1).is_err());
    }

    /// Unshifted reference values (seed whose shift is zero is not available, so undo the shift
    /// of point 0, which is the origin before shifting): Joe–Kuo / SciPy points 1..4 in 2-D are
    /// (0.5, 0.5), (0.75, 0.25), (0.25, 0.75), (0.375, 0.375).
    #[test]
    fn matches_reference_values() {
        let p = sobol(2, 5, 11).unwrap();
        let unshift = |x: f64, s: f64| {
            let xi = (x * (1u64 << 53) as f64) as u64;
            let si = (s * (1u64 << 53) as f64) as u64;
            (xi ^ si) as f64 / (1u64 << 53) as f64
        };
        let want = [(0.5, 0.5), (0.75, 0.25), (0.25, 0.75), (0.375, 0.375)];
        for (k, (a, b)) in want.iter().enumerate() {
            assert_eq!(unshift(p[k + 1][0], p[0][0]), *a, "point {}", k + 1);
            assert_eq!(unshift(p[k + 1][1], p[0][1]), *b, "point {}", k + 1);
        }
    }

    /// Every 1-D projection of the first 2^k points is stratified, and the first two dimensions
    /// form a (0, m, 2)-net: one point per elementary box 2^-a × 2^-(m−a).
    #[test]
    fn net_properties() {
        for seed in [0u64, 1, 99] {
            let m = 6;
            let n = 1usize << m;
            let p = sobol(4, n, seed).unwrap();
            for d in 0..4 {
                let mut cells: Vec<usize> = p.iter().map(|x| (x[d] * n as f64) as usize).collect();
                cells.sort();
                assert_eq!(cells, (0..n).collect::<Vec<_>>(), "seed {seed} dim {d}");
            }
            for a in 0..=m {
                let (nx, ny) = (1usize << a, 1usize << (m - a));
                let mut count = vec![0; n];
                for x in &p {
                    let i = (x[0] * nx as f64) as usize;
                    let j = (x[1] * ny as f64) as usize;
                    count[i * ny + j] += 1;
                }
                assert!(count.iter().all(|&c| c == 1), "seed {seed} shape {a}");
            }
        }
    }
}

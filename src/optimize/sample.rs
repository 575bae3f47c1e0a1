//! Seeded space-filling designs in the unit cube [0, 1)^d: Sobol' points with a random digital
//! shift, and Latin hypercubes.
//!
//! Everything here is driven by [`Rng`], a small explicitly seeded xoshiro256** generator, so a
//! design is a pure function of `(dims, n, seed)` and bitwise identical on every platform (only
//! integer arithmetic and exact power-of-two scalings are used to make the floats).

/// Deterministic pseudo-random generator: xoshiro256** (Blackman & Vigna) with its 256-bit state
/// filled from the seed by SplitMix64. No global state, no `rand` crate.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let mut next = || {
            sm = sm.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = sm;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        // SplitMix64 never yields four zero words in a row, so the state is never all-zero.
        Rng {
            s: [next(), next(), next(), next()],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits (exactly representable, never 1.0).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform integer in [0, n) (Lemire's multiply-and-reject, unbiased). `n` must be > 0.
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "Rng::below(0)");
        let threshold = n.wrapping_neg() % n; // 2^64 mod n
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }
}

/// Joe–Kuo direction numbers (file `new-joe-kuo-6.21201`) for dimensions 2..=SOBOL_MAX_DIMS:
/// `(s, a, m_1..m_s)` — degree of the primitive polynomial, its interior coefficients as bits, and
/// the initial odd direction integers. Dimension 1 is the van der Corput sequence (all m = 1).
const JOE_KUO: [(u32, u32, &[u64]); 31] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
];

/// Largest dimension [`sobol`] supports.
pub const SOBOL_MAX_DIMS: usize = JOE_KUO.len() + 1;
const _: () = assert!(SOBOL_MAX_DIMS >= 10);

/// Number of bits of the Sobol' integers (points are `x / 2^64`, rounded down to 53 bits).
const BITS: usize = 64;

/// The 64 direction integers `v_k = m_k · 2^(64−k)` of dimension `dim` (0-based).
fn direction_numbers(dim: usize) -> [u64; BITS] {
    let mut v = [0u64; BITS];
    if dim == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1u64 << (BITS - 1 - k);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[dim - 1];
    let s = s as usize;
    for k in 0..s {
        v[k] = m[k] << (BITS - 1 - k);
    }
    for k in s..BITS {
        let mut x = v[k - s] ^ (v[k - s] >> s);
        for j in 1..s {
            if (a >> (s - 1 - j)) & 1 == 1 {
                x ^= v[k - j];
            }
        }
        v[k] = x;
    }
    v
}

/// Unshifted Sobol' integers in Gray-code order (the order of Antonov–Saleev, Joe–Kuo and SciPy):
/// `out[i][d]` is point i, coordinate d, times 2^64. Point 0 is the origin.
fn sobol_integers(dims: usize, n: usize) -> Result<Vec<Vec<u64>>, String> {
    if dims > SOBOL_MAX_DIMS {
        return Err(format!(
            "Sobol' sequence supports at most {SOBOL_MAX_DIMS} dimensions, {dims} requested"
        ));
    }
    let dirs: Vec<[u64; BITS]> = (0..dims).map(direction_numbers).collect();
    let mut out = Vec::with_capacity(n);
    let mut x = vec![0u64; dims];
    for i in 0..n {
        if i > 0 {
            // Point i differs from point i−1 by the direction number of the lowest zero bit of
            // i−1 (Gray code). n ≤ usize::MAX < 2^64, so the index is always < 64.
            let c = (i - 1).trailing_ones() as usize;
            for (xd, dir) in x.iter_mut().zip(&dirs) {
                *xd ^= dir[c];
            }
        }
        out.push(x.clone());
    }
    Ok(out)
}

/// 64-bit integer fraction → f64 in [0, 1): the top 53 bits, exactly scaled.
fn to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Sobol' points (Joe–Kuo direction numbers, up to [`SOBOL_MAX_DIMS`] = 32 dimensions) with a
/// seeded random digital shift (each coordinate's 64-bit integer is XORed with a per-dimension
/// random word), so different seeds give different, equally well-spread designs.
///
/// The digital shift preserves every net property of the sequence: the first 2^k points of each
/// 1-D projection still have exactly one point in each interval [j/2^k, (j+1)/2^k), and the first
/// two dimensions still form a (0, m, 2)-net. Points are in Gray-code order; all lie in [0, 1).
///
/// Err if `dims > SOBOL_MAX_DIMS`.
pub fn sobol(dims: usize, n: usize, seed: u64) -> Result<Vec<Vec<f64>>, String> {
    let ints = sobol_integers(dims, n)?;
    let mut rng = Rng::new(seed);
    let shift: Vec<u64> = (0..dims).map(|_| rng.next_u64()).collect();
    Ok(ints
        .into_iter()
        .map(|p| {
            p.iter()
                .zip(&shift)
                .map(|(&x, &s)| to_unit(x ^ s))
                .collect()
        })
        .collect())
}

/// Latin hypercube with a seeded generator: in every dimension each of the n strata
/// [j/n, (j+1)/n) holds exactly one point, placed uniformly at random within it; the strata are
/// matched across dimensions by independent random permutations (Fisher–Yates). All points lie in
/// [0, 1).
pub fn latin_hypercube(dims: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
    /// Largest f64 below 1.
    const BELOW_ONE: f64 = 1.0 - f64::EPSILON / 2.0;
    let mut rng = Rng::new(seed);
    let mut points = vec![Vec::with_capacity(dims); n];
    let mut perm: Vec<usize> = (0..n).collect();
    for _ in 0..dims {
        for i in (1..n).rev() {
            let j = rng.below(i as u64 + 1) as usize;
            perm.swap(i, j);
        }
        for (p, &stratum) in points.iter_mut().zip(&perm) {
            let u = rng.next_f64();
            p.push(((stratum as f64 + u) / n as f64).min(BELOW_ONE));
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    fn in_unit(points: &[Vec<f64>]) -> bool {
        points.iter().flatten().all(|&x| (0.0..1.0).contains(&x))
    }

    #[test]
    fn rng_is_deterministic_and_uniformish() {
        let a: Vec<u64> = {
            let mut r = Rng::new(42);
            (0..5).map(|_| r.next_u64()).collect()
        };
        let b: Vec<u64> = {
            let mut r = Rng::new(42);
            (0..5).map(|_| r.next_u64()).collect()
        };
        assert_eq!(a, b);
        let mut r = Rng::new(7);
        let mean = (0..100_000).map(|_| r.next_f64()).sum::<f64>() / 100_000.0;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            counts[r.below(3) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_500..10_500).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn sobol_matches_reference_values() {
        // Unshifted Joe–Kuo Sobol' points in Gray-code order, cross-checked against SciPy's
        // `qmc.Sobol(d=32, scramble=False)`: point 777 times 2^10 and point 1_000_003 times 2^20.
        let p777: [u64; 32] = [
            709, 959, 167, 281, 651, 365, 195, 781, 357, 331, 763, 713, 393, 485, 583, 527, 413,
            885, 379, 771, 243, 279, 969, 493, 353, 149, 61, 799, 65, 113, 555, 921,
        ];
        let p1000003: [u64; 32] = [
            289905, 589215, 81785, 438563, 921341, 571539, 231469, 279753, 52865, 4615, 931483,
            714265, 548633, 297107, 942781, 488737, 202387, 532137, 883839, 663007, 828511, 214227,
            958473, 251187, 416477, 301385, 927021, 583475, 987879, 297305, 684181, 305559,
        ];
        let ints = sobol_integers(32, 1_000_004).unwrap();
        let got777: Vec<u64> = ints[777].iter().map(|x| x >> 54).collect();
        assert!(ints[777].iter().all(|x| x & ((1 << 54) - 1) == 0));
        assert_eq!(got777, p777);
        let got: Vec<u64> = ints[1_000_003].iter().map(|x| x >> 44).collect();
        assert_eq!(got, p1000003);
    }

    #[test]
    fn sobol_in_unit_cube_and_deterministic() {
        let a = sobol(SOBOL_MAX_DIMS, 4096, 1).unwrap();
        assert_eq!(a.len(), 4096);
        assert!(a.iter().all(|p| p.len() == SOBOL_MAX_DIMS));
        assert!(in_unit(&a));
        let b = sobol(SOBOL_MAX_DIMS, 4096, 1).unwrap();
        let bits =
            |v: &[Vec<f64>]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&a), bits(&b));
        let c = sobol(SOBOL_MAX_DIMS, 4096, 2).unwrap();
        assert_ne!(bits(&a), bits(&c));
        // Every coordinate differs between seeds (a shift of 0 in some dimension has
        // probability 2^-64).
        assert!(a[0].iter().zip(&c[0]).all(|(x, y)| x != y));
        // A prefix is the same design.
        let short = sobol(5, 100, 1).unwrap();
        for (p, q) in short.iter().zip(&a) {
            assert_eq!(&p[..], &q[..5]);
        }
    }

    #[test]
    fn sobol_dims_limit() {
        assert!(sobol(SOBOL_MAX_DIMS + 1, 4, 0).is_err());
        assert_eq!(sobol(0, 3, 0).unwrap(), vec![Vec::<f64>::new(); 3]);
        assert!(sobol(3, 0, 0).unwrap().is_empty());
    }

    #[test]
    fn sobol_1d_projections_stratified() {
        for seed in [0u64, 1, 12345] {
            let pts = sobol(SOBOL_MAX_DIMS, 1 << 10, seed).unwrap();
            for k in 0..=10u32 {
                let m = 1usize << k;
                for d in 0..SOBOL_MAX_DIMS {
                    let mut seen = vec![false; m];
                    for p in &pts[..m] {
                        let cell = (p[d] * m as f64) as usize; // exact: m is a power of two
                        assert!(!seen[cell], "seed {seed} k {k} dim {d}: cell {cell} twice");
                        seen[cell] = true;
                    }
                }
            }
        }
    }

    #[test]
    fn sobol_2d_grid_counts() {
        let pts = sobol(SOBOL_MAX_DIMS, 1024, 99).unwrap();
        let counts = |a: usize, b: usize| {
            let mut c = [[0usize; 16]; 16];
            for p in &pts {
                c[(p[a] * 16.0) as usize][(p[b] * 16.0) as usize] += 1;
            }
            c
        };
        // Dimensions 1 and 2 form a (0, 10, 2)-net: exactly 4 points per 1/16 × 1/16 cell.
        assert!(counts(0, 1).iter().flatten().all(|&c| c == 4));
        // Every pair of the first ten dimensions is still well spread.
        for a in 0..10 {
            for b in a + 1..10 {
                let c = counts(a, b);
                let (lo, hi) = c
                    .iter()
                    .flatten()
                    .fold((usize::MAX, 0), |(lo, hi), &x| (lo.min(x), hi.max(x)));
                assert!(
                    lo >= 2 && hi <= 6,
                    "dims ({a}, {b}): counts in [{lo}, {hi}]"
                );
            }
        }
    }

    #[test]
    fn lhs_one_point_per_stratum() {
        for (dims, n, seed) in [(1, 1, 0u64), (3, 7, 1), (8, 100, 2), (12, 1000, 3)] {
            let pts = latin_hypercube(dims, n, seed);
            assert_eq!(pts.len(), n);
            assert!(pts.iter().all(|p| p.len() == dims));
            assert!(in_unit(&pts));
            for d in 0..dims {
                let mut seen = vec![false; n];
                for p in &pts {
                    let s = (p[d] * n as f64).floor() as usize;
                    assert!(!seen[s], "dims {dims} n {n}: stratum {s} twice in dim {d}");
                    seen[s] = true;
                }
            }
        }
    }

    #[test]
    fn lhs_deterministic_and_seed_dependent() {
        let bits =
            |v: &[Vec<f64>]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        let a = latin_hypercube(5, 64, 10);
        assert_eq!(bits(&a), bits(&latin_hypercube(5, 64, 10)));
        assert_ne!(bits(&a), bits(&latin_hypercube(5, 64, 11)));
        assert!(latin_hypercube(4, 0, 1).is_empty());
    }
}

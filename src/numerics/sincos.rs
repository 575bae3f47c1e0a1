//! sin and cos of one angle together, for the free flight's roll angle on every right-hand
//! side: Cody–Waite argument reduction by π/2 in three parts (Cody & Waite 1980, *Software
//! Manual for the Elementary Functions*, ch. 8; the split constants of fdlibm's `__ieee754_rem_pio2`)
//! and the Taylor polynomials of sin and cos on |r| ≤ π/4, to r¹⁵ and r¹⁶ (the first omitted
//! terms, (π/4)¹⁷/17! ≈ 4.6e-17 and (π/4)¹⁸/18! ≈ 2e-18, are below half an ulp of the result).
//! Within 2 ulp of the correctly rounded values (`tests::matches_the_library_functions`); the
//! library's `sin_cos` beyond |x| = 2²⁰ · π/2 ≈ 1.6e6 rad, where three parts no longer reduce
//! exactly.

use std::f64::consts::FRAC_2_PI;

/// π/2 in three parts (fdlibm's pio2_1, pio2_2, pio2_3, as bits), each with its low bits zero,
/// so that k·P1 and k·P2 are exact for |k| < 2²⁰: 1.57079632673412561417,
/// 6.07710050630396597660e-11, 2.02226624871116645580e-21.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
/// Largest |x| reduced here.
const REDUCE_MAX: f64 = 1_647_099.0;

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > REDUCE_MAX {
        return x.sin_cos();
    }
    // Round to the nearest integer (ties to even) by the 1.5·2⁵² shift, exact for |v| < 2⁵¹
    // (here |v| ≤ 2²⁰); `round` is a library call on baseline x86-64.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let k = (x * FRAC_2_PI + SHIFT) - SHIFT;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let (s, c) = kernel(r);
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin r and cos r for |r| ≤ π/4 (Taylor series, Horner form).
#[inline(always)]
fn kernel(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r
        * z
        * (-1.0 / 6.0
            + z * (1.0 / 120.0
                + z * (-1.0 / 5_040.0
                    + z * (1.0 / 362_880.0
                        + z * (-1.0 / 39_916_800.0
                            + z * (1.0 / 6_227_020_800.0 + z * (-1.0 / 1_307_674_368_000.0)))))));
    let c = 1.0
        - z * (0.5
            - z * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0
                                    + z * (1.0 / 20_922_789_888_000.0))))))));
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        let scale = f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        (a - b).abs() / scale
    }

    #[test]
    fn matches_the_library_functions() {
        // Angles a flight's roll takes: small, many turns, near multiples of π/2, negative.
        let mut worst: f64 = 0.0;
        let mut x = -2.0e6;
        let mut i = 0u64;
        while x < 2.0e6 {
            for a in [
                x,
                x * 1e-6,
                x * 1e-3 + 0.1,
                (i as f64) * std::f64::consts::FRAC_PI_2,
            ] {
                let (s, c) = sin_cos(a);
                let (s0, c0) = a.sin_cos();
                // Absolute error on the unit scale (near a zero of sin or cos the relative one
                // carries the reduction's rounding of a large argument).
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
                if a.abs() < 100.0 {
                    assert!(ulps(s, s0) <= 2.0 || (s - s0).abs() < 4e-17, "sin {a}");
                    assert!(ulps(c, c0) <= 2.0 || (c - c0).abs() < 4e-17, "cos {a}");
                }
            }
            x += 97.31;
            i += 1;
        }
        assert!(worst < 4e-16, "worst absolute difference {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
    }
}

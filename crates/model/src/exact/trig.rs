//! `sin` and `cos` of the moderate angles a piece's evaluation needs, without a library call.
//!
//! Every closed-form evaluation takes the forcing's half angle `t/2` and, on an underdamped
//! piece, the kernel's `√|D| t`, both within a few radians since a piece lasts at most about a
//! forcing period. For `|x| ≤ 3.9` one subtraction of a multiple of `π/2` (exact by Sterbenz's
//! lemma, with `π/2`'s low part added after) leaves `|y| ≤ π/4 + ulp`, where the Taylor series to
//! `y¹⁷` (sine) and `y¹⁶` (cosine) are below half an ulp of their sums. Each value keeps its
//! relative accuracy near zero, which the half-angle increments of [`super::piece`] rely on.
//! Larger angles go to the library.

/// `π/2` rounded to f64, and the rest.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;

/// The largest angle reduced here, just under `5π/4`: below it `k = round(2x/π)` has `|k| ≤ 2`
/// and `x − kπ/2` is exact.
const NEAR: f64 = 3.9;

/// `x` rounded to the nearest integer (ties to even), for `|x| ≤ 2⁵¹`: adding and taking away
/// `1.5·2⁵²` leaves no fraction bits. The library's `round` is a call on the baseline target.
#[inline]
fn round_small(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    (x + SHIFT) - SHIFT
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN and large angles alike.
    if x.abs().partial_cmp(&NEAR) != Some(std::cmp::Ordering::Less) {
        return x.sin_cos();
    }
    // The nearest multiple of π/2; |k| ≤ 2.
    let k = round_small(x * (1.0 / PIO2_HI));
    let y = (x - k * PIO2_HI) - k * PIO2_LO;
    let (s, c) = reduced(y);
    // By the quadrant, compared as f64 (no conversion or jump table).
    if k == 0.0 {
        (s, c)
    } else if k == 1.0 {
        (c, -s)
    } else if k == -1.0 {
        (-c, s)
    } else {
        (-s, -c)
    }
}

/// `(sin t, 1 − cos t)`, each with its own relative accuracy: below `π/4` the versine is
/// `−z·(cos t − 1)/z`'s series (no cancellation), above it `1 − cos t ≥ 0.29`. This is the
/// harmonic increment's `cos(φ₀ + t) − cos φ₀ = −(1 − cos t) cos φ₀ − sin t sin φ₀` without the
/// half angle's two products.
#[inline]
pub fn sin_versine(t: f64) -> (f64, f64) {
    if t.abs() <= std::f64::consts::FRAC_PI_4 {
        let (s, cm1) = reduced_m1(t);
        return (s, -cm1);
    }
    if t.abs() < NEAR {
        let (s, c) = sin_cos(t);
        return (s, 1.0 - c);
    }
    let (s2, c2) = (0.5 * t).sin_cos();
    (2.0 * s2 * c2, 2.0 * s2 * s2)
}

/// `(sin y, cos y)` for `|y| ≤ π/4 + ulp` by their Taylor series.
#[inline]
fn reduced(y: f64) -> (f64, f64) {
    let (s, cm1) = reduced_m1(y);
    (s, 1.0 + cm1)
}

/// `(sin y, cos y − 1)` for `|y| ≤ π/4 + ulp` by their Taylor series.
#[inline]
fn reduced_m1(y: f64) -> (f64, f64) {
    let z = y * y;
    // 1/n! with alternating signs, n = 3, 5, …, 17 and n = 2, 4, …, 16.
    const S: [f64; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    const C: [f64; 8] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    let mut ps = S[7];
    let mut pc = C[7];
    for k in (0..7).rev() {
        ps = ps * z + S[k];
        pc = pc * z + C[k];
    }
    (y + y * z * ps, z * pc)
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    #[test]
    fn agrees_with_the_library_to_an_ulp() {
        let n = 200_000;
        for i in 0..=n {
            let x = -4.2 + 8.4 * i as f64 / n as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // An ulp or two of the value, or of 1 where the value passes through zero near a
            // multiple of π/2 (the library's value there is no better).
            assert!(
                (s - s0).abs() <= 2.5 * f64::EPSILON * s0.abs().max(1e-300) + 1e-300,
                "sin {x}: {s} {s0}"
            );
            assert!(
                (c - c0).abs() <= 2.5 * f64::EPSILON * c0.abs().max(1e-300) + 1e-300,
                "cos {x}: {c} {c0}"
            );
        }
    }

    #[test]
    fn the_versine_keeps_its_relative_accuracy() {
        let n = 100_000;
        for i in 1..=n {
            // Up to 2π, and from 1e-9 on a logarithmic grid below 1.
            for t in [6.3 * i as f64 / n as f64, 1e-9 * 1e9f64.powf(i as f64 / n as f64)] {
                let (s, vers) = super::sin_versine(t);
                let (s2, c2) = (0.5 * t).sin_cos();
                let (s0, v0) = (t.sin(), 2.0 * s2 * s2);
                assert!((s - s0).abs() <= 2.5 * f64::EPSILON * s0.abs() + 1e-300, "sin {t}: {s} {s0}");
                // The half-angle form itself is good to about 1.5 ulps.
                let _ = c2;
                assert!((vers - v0).abs() <= 4.0 * f64::EPSILON * v0, "1 − cos {t}: {vers} {v0}");
            }
        }
    }

    #[test]
    fn small_angles_keep_their_relative_accuracy() {
        for x in [1e-300, 1e-20, 1e-10, 1e-5, 3e-3, 0.1] {
            let (s, c) = sin_cos(x);
            assert_eq!(s, x.sin(), "{x}");
            assert!((c - x.cos()).abs() <= f64::EPSILON, "{x}");
            let (sn, _) = sin_cos(-x);
            assert_eq!(sn, -s);
        }
    }

    #[test]
    fn near_multiples_of_a_quarter_turn() {
        use std::f64::consts::{FRAC_PI_2, PI};
        for x in [FRAC_PI_2, PI, -FRAC_PI_2, -PI, 1.24 * PI] {
            for d in [0.0, 1e-12, -1e-12, 1e-6] {
                let (s, c) = sin_cos(x + d);
                let (s0, c0) = (x + d).sin_cos();
                assert!((s - s0).abs() <= 2.0 * f64::EPSILON * s0.abs().max(1e-16), "sin {x}+{d}");
                assert!((c - c0).abs() <= 2.0 * f64::EPSILON * c0.abs().max(1e-16), "cos {x}+{d}");
            }
        }
    }
}

//! `sin` and `cos` of the moderate angles a piece's evaluation needs, without a library call.
//!
//! Every closed-form evaluation takes the forcing's half angle `t/2` and, on an underdamped
//! piece, the kernel's `√|D| t`, both within a few radians since a piece lasts at most about a
//! forcing period. For `|x| ≤ 3.9` one subtraction of a multiple of `π/2` (exact by Sterbenz's
//! lemma, with `π/2`'s low part added after) leaves `|y| ≤ π/4 + ulp`, where the Taylor series to
//! `y¹⁷` (sine) and `y¹⁶` (cosine) are below half an ulp of their sums. Each value keeps its
//! relative accuracy near zero, which the half-angle increments of [`super::piece`] rely on.
//! Larger angles go to the library.
//!
//! The forcing's phase `τ₀ + Θ` at a piece's start, which grows with the time, is reduced
//! against `π/2` in three parts from the exact sum instead ([`sin_cos_phase`]), and its sine and
//! cosine are summed with the reduced angle's low part, each rounded about once: as accurate as
//! the library's `sin_cos` of `τ₀` (when `Θ = 0`), at half its cost, and without the rounding of
//! the sum `τ₀ + Θ` (`ulp(τ₀)/2`, 1.8e-12 at 3000 periods) when `Θ ≠ 0`.

/// 1/n! with alternating signs, n = 3, 5, …, 17 and n = 2, 4, …, 16.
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

/// `π/2` rounded to f64, and the rest.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;

/// The largest angle reduced here, just under `5π/4`: below it `k = round(2x/π)` has `|k| ≤ 2`
/// and `x − kπ/2` is exact.
const NEAR: f64 = 3.9;

/// `π/2` in three parts: the first two of 29 bits each (so their products with an integer
/// `|q| < 2²⁴` are exact), the third rounded; together they hold `π/2` to about `4e-35`.
const PIO2_1: f64 = 1.570_796_325_802_803;
const PIO2_2: f64 = 9.920_935_774_287_987e-10;
const PIO2_3: f64 = 2.251_741_774_156_217_6e-18;

/// The largest `|τ₀ + Θ|` reduced by [`sin_cos_phase`]: below it `q = round(2φ/π) < 2²⁴`
/// (about 2.5 million forcing periods).
const PHASE_REACH: f64 = 1.6e7;

/// `x` rounded to the nearest integer (ties to even), for `|x| ≤ 2⁵¹`: adding and taking away
/// `1.5·2⁵²` leaves no fraction bits. The library's `round` is a call on the baseline target.
#[inline]
fn round_small(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    (x + SHIFT) - SHIFT
}

/// `a + b = s + e` exactly (Knuth's two-sum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(sin φ, cos φ)` of `φ = τ + Θ`, the sum taken exactly: `τ + Θ = s + e` by a two-sum, then
/// `r = s − q·P₁` with `q = round(2s/π)` is exact (`q·P₁` fits in 53 bits, and for `q ≠ 0`,
/// `|s| > 1/2` and `|r| < 1`, so `r` lies on the grid of `ulp(s)` with fewer than 53 bits), `q·P₂`
/// is exact and its difference from `r` is taken by another two-sum. The reduced angle
/// `y = r − q·P₂ + e − q·P₃` is then rounded once, and its sine and cosine come from the
/// series. Beyond [`PHASE_REACH`] (and for NaN) the library's `sin_cos` of the rounded sum.
#[inline]
pub fn sin_cos_phase(tau: f64, theta: f64) -> (f64, f64) {
    let (s, e) = two_sum(tau, theta);
    if s.abs().partial_cmp(&PHASE_REACH) != Some(std::cmp::Ordering::Less) {
        return s.sin_cos();
    }
    let q = round_small(s * std::f64::consts::FRAC_2_PI);
    let r = s - q * PIO2_1;
    let (y, y_err) = two_sum(r, -(q * PIO2_2));
    let (y, lo) = two_sum(y, y_err + (e - q * PIO2_3));
    let (sn, cs) = reduced_with_tail(y, lo);
    // The quadrant, q mod 4 (two's complement keeps it right for q < 0).
    match (q as i64) & 3 {
        0 => (sn, cs),
        1 => (cs, -sn),
        2 => (-sn, -cs),
        _ => (-cs, sn),
    }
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

/// `(sin(y + lo), cos(y + lo))` for `|y| ≤ π/4 + ulp` and `|lo| ≤ ulp(y)`, each rounded about
/// once: `y²` is taken exactly (Dekker's split), the tail enters to first order, and the
/// cosine's leading `1 − y²/2` is compensated as in fdlibm's kernel. The forcing phase at a
/// piece's start is the one angle where this matters: it sets the phase of the whole piece.
#[inline]
fn reduced_with_tail(y: f64, lo: f64) -> (f64, f64) {
    const SPLIT: f64 = 134_217_729.0; // 2²⁷ + 1
    let z = y * y;
    let big = SPLIT * y;
    let yh = big - (big - y);
    let yl = y - yh;
    let zl = ((yh * yh - z) + 2.0 * yh * yl) + yl * yl;
    // ps = −1/6 + z/120 − …, and q4 = 1/24 − z/720 + … (the cosine's series past −z/2).
    let mut ps = S[7];
    let mut q4 = C[7];
    for k in (1..7).rev() {
        ps = ps * z + S[k];
        q4 = q4 * z + C[k];
    }
    let ps = ps * z + S[0];
    // sin: y + y³(−1/6 + …) + lo·cos y.
    let sn = y + (y * z * ps + lo * (1.0 - 0.5 * z));
    // cos: 1 − z/2 rounded, its error, then z²(1/24 − …), the low part of z and the tail.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cs = w + (((1.0 - w) - hz) + (z * z * q4 - (0.5 * zl + y * lo)));
    (sn, cs)
}

/// `(sin y, cos y − 1)` for `|y| ≤ π/4 + ulp` by their Taylor series.
#[inline]
fn reduced_m1(y: f64) -> (f64, f64) {
    let z = y * y;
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
    fn the_parts_of_a_quarter_turn() {
        use super::{PIO2_1, PIO2_2, PIO2_3};
        // 29 significant bits each: the low 24 of the 52 stored fraction bits are zero.
        assert_eq!(PIO2_1.to_bits() & ((1 << 24) - 1), 0);
        assert_eq!(PIO2_2.to_bits() & ((1 << 24) - 1), 0);
        assert_eq!(PIO2_1 + PIO2_2 + PIO2_3, std::f64::consts::FRAC_PI_2);
    }

    /// The library's `sin` and `cos` reduce their argument exactly, so `sin s + e cos s` is the
    /// sine of `τ + Θ = s + e` to about an ulp.
    #[test]
    fn the_phase_is_reduced_from_the_exact_sum() {
        let n = 40_000;
        for theta in [0.0, 0.3, -1.9, 2.0 * std::f64::consts::PI - 1e-3, 17.25] {
            for i in 0..=n {
                // Up to 1.55e7 on a logarithmic grid, with odd fractions.
                let tau = 1e-3 * (1.55e10f64).powf(i as f64 / n as f64) * (1.0 + 1e-9 * i as f64);
                for tau in [tau, -tau] {
                    let s = tau + theta;
                    let e = (tau - (s - (s - tau))) + (theta - (s - tau));
                    let (s0, c0) = (s.sin() + e * s.cos(), s.cos() - e * s.sin());
                    let (sn, cs) = super::sin_cos_phase(tau, theta);
                    assert!(
                        (sn - s0).abs() <= 3.0 * f64::EPSILON * s0.abs() + 1e-24,
                        "sin {tau}+{theta}: {sn} {s0}"
                    );
                    assert!(
                        (cs - c0).abs() <= 3.0 * f64::EPSILON * c0.abs() + 1e-24,
                        "cos {tau}+{theta}: {cs} {c0}"
                    );
                }
            }
        }
        // Beyond its reach, and NaN, as the library.
        assert_eq!(super::sin_cos_phase(1e8, 0.5), (1e8f64 + 0.5).sin_cos());
        assert!(super::sin_cos_phase(f64::NAN, 0.0).0.is_nan());
    }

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

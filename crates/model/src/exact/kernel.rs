//! The two scalar functions every linear piece is built from, for `u'' + c u' + a u = 0`
//! (`a ≥ 0`, `c ≥ 0`):
//!
//! ```text
//! h(t) = impulse response:  h'' + c h' + a h = 0,  h(0) = 0, h'(0) = 1
//! P(t) = ∫₀ᵗ h             (the step response: P'' + c P' + a P = 1, P(0) = P'(0) = 0)
//! ```
//!
//! With the roots `r₁, r₂` of `r² + c r + a`, `h = e[r₁, r₂]` and `P = e[0, r₁, r₂]` are the
//! divided differences of `r ↦ eʳᵗ`. They are entire in `(a, c)`, so one set of formulas
//! serves the underdamped, critical, overdamped and gap (`a = 0`) cases:
//!
//! - `ρt ≤ 1` (`ρ` the largest root modulus): their Taylor series, whose coefficients are the
//!   complete symmetric polynomials `H_k = −c H_{k−1} − a H_{k−2}` of the roots;
//! - otherwise closed forms: `h = e^{−ct/2} S(t)` with `S = t·sinh(√z)/√z`, `z = D t²`,
//!   `D = c²/4 − a` (series near `z = 0`, so nothing is lost as the discriminant vanishes);
//!   `P = (1 − E₁₁)/a` for complex roots (where `a t² = ρ²t² > 1`), and
//!   `P = (expm1(r₁t)/r₁ − h)/|r₂|` for real roots (`r₁` the small one, `|r₂| = ρ`).
//!
//! Everything else follows: the transition matrix of the piece is
//! `E(t) = [[1 − aP, h], [−a h, 1 − aP − c h]]`, and the response to a constant forcing is
//! `∫₀ᵗ E = [[h + cP, P], [−aP, h]]`, both without the particular solution `F₀/a` that would
//! lose every digit as `a → 0`.

/// The roots of `r² + c r + a` and how to evaluate `h` and `P` for them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    pub a: f64,
    pub c: f64,
    /// `c/2`.
    s: f64,
    /// The discriminant `c²/4 − a`.
    d: f64,
    /// `√|D|`.
    q: f64,
    /// The largest root modulus.
    rho: f64,
    /// The smaller root `r₁ = −a/(c/2 + √D)` (real roots only).
    r1: f64,
}

/// `1/k!` for `k = 0 … 23`.
const INV_FACT: [f64; 24] = {
    let mut f = [1.0; 24];
    let mut k = 1;
    while k < 24 {
        f[k] = f[k - 1] / k as f64;
        k += 1;
    }
    f
};

impl Kernel {
    pub fn new(a: f64, c: f64) -> Self {
        let s = 0.5 * c;
        let d = s * s - a;
        let q = d.abs().sqrt();
        let (rho, r1) = if d >= 0.0 {
            let big = s + q;
            (big, if big > 0.0 { -a / big } else { 0.0 })
        } else {
            (a.sqrt(), 0.0)
        };
        Kernel { a, c, s, d, q, rho, r1 }
    }

    /// The largest root modulus: the piece's fastest rate.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// `(h(t), P(t))`.
    #[inline]
    pub fn hp(&self, t: f64) -> (f64, f64) {
        if self.rho * t.abs() <= 1.0 {
            return self.series(t);
        }
        let e = exp_small(-self.s * t);
        let z = self.d * t * t;
        if self.d < 0.0 {
            let (cc, ss) = if z.abs() <= 1.0 {
                cosh_sinhc(z)
            } else {
                let (sn, cs) = super::trig::sin_cos(self.q * t);
                (cs, sn / (self.q * t))
            };
            let h = e * ss * t;
            let e11 = e * (cc + self.s * ss * t);
            (h, (1.0 - e11) / self.a)
        } else {
            let h = if z <= 1.0 {
                e * cosh_sinhc(z).1 * t
            } else {
                // (e^{r₁t} − e^{r₂t}) / (r₁ − r₂), with r₁ − r₂ = 2√D.
                (self.r1 * t).exp() * -(-2.0 * self.q * t).exp_m1() / (2.0 * self.q)
            };
            let phi1 = if self.r1 == 0.0 { t } else { (self.r1 * t).exp_m1() / self.r1 };
            (h, (phi1 - h) / self.rho)
        }
    }

    /// The Taylor series of `h` and `P`, for `ρ|t| ≤ 1`, with as many terms as `ρ|t|` needs.
    ///
    /// The `k`-th term of `h/t = Σ H_k t^k/(k+1)!` is at most `(ρ|t|)^k/k!` (`|H_k| ≤ (k+1)ρ^k`),
    /// and the sums are at least about `0.3` for `ρ|t| ≤ 1`, so the count below leaves a tail
    /// under `1e-17` of them; counting terms up front spares a test per term.
    #[inline]
    fn series(&self, t: f64) -> (f64, f64) {
        let u = self.rho * t.abs();
        let n = if u <= 0.01 {
            7
        } else if u <= 0.1 {
            11
        } else if u <= 0.25 {
            13
        } else if u <= 0.5 {
            16
        } else {
            20
        };
        if self.a == 0.0 {
            // The gap's roots are 0 and −c: h = t·φ₁(−ct), P = t²·φ₂(−ct), with
            // φ₂(u) = Σ u^k/(k+2)! and φ₁ = 1 + u φ₂, one Horner sum.
            let w = -self.c * t;
            let mut p2 = INV_FACT[n + 1];
            for k in (0..n - 1).rev() {
                p2 = p2 * w + INV_FACT[k + 2];
            }
            return (t * (1.0 + w * p2), t * t * p2);
        }
        // G_k = H_k t^k (H_k = −c H_{k−1} − a H_{k−2}); h = t Σ G_k/(k+1)!, P = t² Σ G_k/(k+2)!.
        let (ct, at2) = (self.c * t, self.a * t * t);
        let (mut g_prev, mut g) = (0.0f64, 1.0f64);
        let (mut sh, mut sp) = (0.0f64, 0.0f64);
        for k in 0..n {
            sh += g * INV_FACT[k + 1];
            sp += g * INV_FACT[k + 2];
            (g_prev, g) = (g, -ct * g - at2 * g_prev);
        }
        (t * sh, t * t * sp)
    }

    /// The transition matrix `E(t) = exp(A t)`, `A = [[0, 1], [−a, −c]]`, row-major.
    #[inline]
    pub fn transition(&self, t: f64) -> [[f64; 2]; 2] {
        let (h, p) = self.hp(t);
        let e11 = 1.0 - self.a * p;
        [[e11, h], [-self.a * h, e11 - self.c * h]]
    }
}

/// `e^x`: for `|x| ≤ 1/4` (the damping's decay over a piece, `ct/2`, on every lightly damped
/// gear) by its Taylor series to `x¹²`, whose rest is below `3e-18` of the sum, in one Horner
/// sum instead of the library's call; otherwise the library's.
#[inline]
fn exp_small(x: f64) -> f64 {
    if x.abs() > 0.25 {
        return x.exp();
    }
    let mut p = INV_FACT[12];
    for k in (0..12).rev() {
        p = p * x + INV_FACT[k];
    }
    p
}

/// `(cosh √z, sinh √z / √z)` by their series, for `|z| ≤ 1` (either sign of `z`).
fn cosh_sinhc(z: f64) -> (f64, f64) {
    let (mut c, mut s) = (1.0, 1.0);
    let mut term = 1.0; // z^n/(2n)!
    let mut n = 1.0;
    loop {
        term *= z / ((2.0 * n - 1.0) * (2.0 * n));
        let ts = term / (2.0 * n + 1.0); // z^n/(2n+1)!
        c += term;
        s += ts;
        if term.abs() <= 1e-17 {
            return (c, s);
        }
        n += 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::Kernel;

    /// `h` and `P` from their textbook forms where those are well conditioned.
    fn textbook(a: f64, c: f64, t: f64) -> (f64, f64) {
        let s = c / 2.0;
        let d = s * s - a;
        if d < 0.0 {
            let q = (-d).sqrt();
            let e = (-s * t).exp();
            let h = e * (q * t).sin() / q;
            let x = e * ((q * t).cos() + s / q * (q * t).sin());
            (h, (1.0 - x) / a)
        } else {
            let q = d.sqrt();
            let (r1, r2) = (-s + q, -s - q);
            let h = ((r1 * t).exp() - (r2 * t).exp()) / (r1 - r2);
            let p = 1.0 / a + ((r1 * t).exp() / r1 - (r2 * t).exp() / r2) / (r1 - r2);
            (h, p)
        }
    }

    #[test]
    fn series_and_closed_forms_agree_with_the_textbook() {
        for (a, c) in [(0.44, 0.107), (0.2, 0.5), (4.0, 1.0), (0.001, 0.107), (0.5, 3.0)] {
            let k = Kernel::new(a, c);
            for t in [0.3, 0.9, 1.7, 3.0, 6.0] {
                let (h, p) = k.hp(t);
                let (h0, p0) = textbook(a, c, t);
                assert!((h - h0).abs() <= 1e-13 * h0.abs().max(1.0 / k.rho()), "h a={a} c={c} t={t}");
                assert!((p - p0).abs() <= 1e-12 * p0.abs().max(1.0), "P a={a} c={c} t={t}: {p} {p0}");
            }
        }
    }

    #[test]
    fn the_short_exponential_agrees_with_the_library() {
        let n = 200_000;
        for i in 0..=n {
            let x = -0.3 + 0.6 * i as f64 / n as f64;
            let (e, e0) = (super::exp_small(x), x.exp());
            assert!((e - e0).abs() <= f64::EPSILON * e0, "exp {x}: {e} {e0}");
        }
        assert!(super::exp_small(f64::NAN).is_nan());
        assert_eq!(super::exp_small(-3.0), (-3.0f64).exp());
    }

    #[test]
    fn critical_damping_is_the_limit_of_both_sides() {
        // a = c²/4: h = t e^{−ct/2}, P = (1 − e^{−st}(1 + st))/s².
        let c: f64 = 0.4;
        let s = c / 2.0;
        for t in [0.5, 2.0, 7.0, 20.0] {
            let h0 = t * (-s * t).exp();
            let p0 = (1.0 - (-s * t).exp() * (1.0 + s * t)) / (s * s);
            for a in [s * s, s * s * (1.0 + 1e-9), s * s * (1.0 - 1e-9), s * s * (1.0 + 1e-15)] {
                let (h, p) = Kernel::new(a, c).hp(t);
                // Moving a by Δa moves h and P by about Δa·t²·(their size).
                let tol = 1e-14 + (a - s * s).abs() * t * t;
                assert!((h - h0).abs() <= 4.0 * tol * h0.max(1.0), "h t={t} a={a}: {h} vs {h0}");
                assert!((p - p0).abs() <= 4.0 * tol * p0.max(1.0), "P t={t} a={a}: {p} vs {p0}");
            }
        }
    }

    #[test]
    fn gap_pieces_have_roots_zero_and_minus_c() {
        let c = 0.107;
        for t in [1e-9, 0.5, 4.0, 40.0] {
            let (h, p) = Kernel::new(0.0, c).hp(t);
            let h0 = -(-c * t).exp_m1() / c;
            // (t − h)/c loses digits for small ct: use its series there.
            let ct = c * t;
            let p0 = if ct < 1e-3 { t * t / 2.0 * (1.0 - ct / 3.0 + ct * ct / 12.0) } else { (t - h0) / c };
            assert!((h - h0).abs() <= 1e-15 * h0, "t={t}");
            assert!((p - p0).abs() <= 1e-14 * p0, "t={t}: {p} vs {p0}");
        }
    }

    #[test]
    fn the_transition_matrix_has_liouvilles_determinant() {
        for (a, c) in [(0.44, 0.107), (0.0, 0.107), (0.0028, 0.107), (9.0, 0.2)] {
            let k = Kernel::new(a, c);
            for t in [0.01, 1.0, 3.7] {
                let e = k.transition(t);
                let det = e[0][0] * e[1][1] - e[0][1] * e[1][0];
                assert!((det / (-c * t).exp() - 1.0).abs() < 1e-14, "a={a} t={t}");
            }
        }
    }
}

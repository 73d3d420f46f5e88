//! `∫x` and `∫x²` over a stretch of one piece in closed form, from the points at its ends.
//!
//! On a piece `x'' + c x' + a x = f₀ + f₁ cos φ` (`φ = τ + Θ`), integrating the equation, and
//! the equation times `x`, `v` and `e^{iφ}`, gives identities between the integrals and the
//! end states (`[·]` the change over the stretch, `T` its length):
//!
//! ```text
//! contact (a > 0), with y = x − f₀/a (so y'' + c y' + a y = f₁ cos φ):
//!   a ∫y             = f₁[sin φ] − [v] − c[y]
//!   (a − 1 − ic) J   = f₁ ∫cos φ e^{iφ} − [v e^{iφ}] + (i − c)[y e^{iφ}],   J = ∫y e^{iφ}
//!   c ∫v²            = f₁([y cos φ] + Im J) − [v²]/2 − a[y²]/2
//!   a ∫y²            = f₁ Re J + ∫v² − [y v] − c[y²]/2
//! ```
//!
//! where `∫cos φ e^{iφ} = T/2 − (i/4)[e^{2iφ}]`. These divide by `a` and `c`, and the end
//! states' own rounding (`O(|x|)`, `O(|v|²)` in `[v²]`, on any stretch) with them. Where that
//! is too much for the stretch, an underdamped piece's integrals come from its modes instead
//! (`x = x̄ + Re(B e^{rs}) + Re(C e^{is})` from the stretch's start, `contact_modes`), which
//! divide by neither.
//!
//! The gap (`a = 0`) has identities too, but they divide by `c³`, and `c T` is small there.
//! Instead its solution from the stretch's start (`s = τ − τ_a`) is written in four functions
//! that are entire in `c` and small with `s`:
//!
//! ```text
//! x(τ_a + s) = x_a + v_a s + C P(s) + p (cos s − 1) + q (sin s − s),
//! ```
//!
//! `P` the gap's step response ([`super::Kernel`]), `C = f₀ − c(v_a − q)` the homogeneous
//! part's acceleration and `(p, q)` the harmonic part's position and velocity at `τ_a`. Then
//! `∫x` and `∫x²` are sums of the integrals of these functions and of their products: those of
//! the polynomial and harmonic ones in closed form (with `sin T` and `1 − cos T`
//! each to its relative accuracy, from `trig::sin_versine`), `∫P`, `∫sP`, `∫P²` by their series in `cT` (their closed forms for
//! `cT > 3/2`), and `∫P e^{is}` by parts, from `h(T)`, `P(T)` and `∫h e^{is}`, which divides
//! by `1 + ic` only. No term divides by `c`, and the round-off of each is a few roundings of
//! `O(T)` terms.
//!
//! Each formula costs a few dozen operations instead of a quadrature or an expansion. Each
//! result comes with a bound on its round-off and is returned only when that bound is below
//! [`ACCEPT`] of its size; otherwise (a nearly overdamped contact piece, a very short stretch)
//! the caller integrates another way.

use super::piece::{Piece, PointOnPiece};

/// A closed form is used when its round-off estimate is at most this share of `s·T` (`∫x`) or
/// `s²·T` (`∫x²`), `s = max(|x|, 1)` at the ends.
pub const ACCEPT: [f64; 2] = [3e-14, 1e-13];

/// The round-off of one sum of terms, relative to the sum of their magnitudes: an estimate
/// (a few roundings each), not a worst-case bound, and checked against quadrature in the tests
/// below and in the response meter's.
const ROUND: f64 = 2.0 * f64::EPSILON;

/// `(∫x, ∫x²)` over the stretch from `pa` to `pb` of `piece`, `len` long, each where its
/// closed form is accurate.
pub fn integrals(
    piece: &Piece,
    pa: &PointOnPiece,
    pb: &PointOnPiece,
    len: f64,
) -> (Option<f64>, Option<f64>) {
    let a = piece.kernel().a;
    let scale = pa.x.abs().max(pb.x.abs()).max(1.0);
    let ok = |(v, err): (f64, f64), size: f64| (err <= size * len).then_some(v);
    if a > 0.0 {
        let (size, size2) = (ACCEPT[0] * scale, ACCEPT[1] * scale * scale);
        let (ix, ix2) = contact(piece, pa, pb, len, size * len);
        let (ix, ix2) = (ok(ix, size), ix2.and_then(|v| ok(v, size2)));
        if ix.is_some() && ix2.is_some() {
            return (ix, ix2);
        }
        // Where the identities' rounding, divided by a and c, is too large for the stretch.
        let Some((jx, jx2)) = contact_modes(piece, pa, len) else { return (ix, ix2) };
        (ix.or(ok(jx, size)), ix2.or(ok(jx2, size2)))
    } else {
        let (ix, ix2) = gap(piece, pa, len);
        (ok(ix, ACCEPT[0] * scale), ok(ix2, ACCEPT[1] * scale * scale))
    }
}

/// `((∫x, bound), Some((∫x², bound)))` of a contact piece (`a > 0`) from the end states;
/// `∫x²` also needs `c > 0`, and is not formed when the bound of `∫x` is above `give_up` (a
/// short stretch, which [`contact_modes`] takes).
#[allow(clippy::type_complexity)]
fn contact(
    piece: &Piece,
    pa: &PointOnPiece,
    pb: &PointOnPiece,
    t: f64,
    give_up: f64,
) -> ((f64, f64), Option<(f64, f64)>) {
    let k = piece.kernel();
    let (a, c) = (k.a, k.c);
    let (f0, f1) = piece.forcing();
    let xbar = f0 / a;
    let ([ca, sa], [cb, sb]) = (pa.phase, pb.phase);
    let (ya, yb) = (pa.x - xbar, pb.x - xbar);
    let (va, vb) = (pa.v, pb.v);
    let dy = pb.x - pa.x;
    // ∫y and ∫x = x̄T + ∫y.
    let iy = (f1 * (sb - sa) - (vb - va) - c * dy) / a;
    let iy_err = ROUND * (f1.abs() * (sa.abs() + sb.abs()) + va.abs() + vb.abs() + c * dy.abs()) / a;
    let ix = xbar * t + iy;
    let ix_err = iy_err + ROUND * (xbar * t).abs();
    if c <= 0.0 || ix_err > give_up {
        return ((ix, ix_err), None);
    }
    // J = ∫y e^{iφ}.
    let (c2a, s2a, c2b, s2b) = (ca * ca - sa * sa, 2.0 * ca * sa, cb * cb - sb * sb, 2.0 * cb * sb);
    let r_re = f1 * (0.5 * t + 0.25 * (s2b - s2a))
        - (vb * cb - va * ca)
        - ((yb * sb + c * yb * cb) - (ya * sa + c * ya * ca));
    let r_im =
        -0.25 * f1 * (c2b - c2a) - (vb * sb - va * sa) + ((yb * cb - c * yb * sb) - (ya * ca - c * ya * sa));
    let r_size = f1.abs() * (0.5 * t + 1.0) + va.abs() + vb.abs() + (1.0 + c) * (ya.abs() + yb.abs());
    let (am1, den) = (a - 1.0, (a - 1.0) * (a - 1.0) + c * c);
    let jc = (r_re * am1 - r_im * c) / den;
    let js = (r_re * c + r_im * am1) / den;
    let j_err = ROUND * r_size * (am1.abs() + c) / den;
    // ∫v², then ∫y².
    let iv2 =
        (f1 * ((yb * cb - ya * ca) + js) - 0.5 * (vb * vb - va * va) - 0.5 * a * (yb * yb - ya * ya)) / c;
    let iv2_err = (ROUND
        * (f1.abs() * (ya.abs() + yb.abs() + js.abs())
            + 0.5 * (va * va + vb * vb)
            + 0.5 * a * (ya * ya + yb * yb))
        + f1.abs() * j_err)
        / c;
    let iy2 = (f1 * jc + iv2 - (yb * vb - ya * va) - 0.5 * c * (yb * yb - ya * ya)) / a;
    let iy2_err = (ROUND
        * ((f1 * jc).abs() + iv2.abs() + (ya * va).abs() + (yb * vb).abs() + 0.5 * c * (ya * ya + yb * yb))
        + f1.abs() * j_err
        + iv2_err)
        / a;
    // ∫x² = x̄²T + 2x̄∫y + ∫y².
    let ix2 = xbar * xbar * t + 2.0 * xbar * iy + iy2;
    let ix2_err =
        iy2_err + 2.0 * xbar.abs() * iy_err + ROUND * (xbar * xbar * t + (2.0 * xbar * iy).abs() + iy2.abs());
    ((ix, ix_err), Some((ix2, ix2_err)))
}

/// `((∫x, bound), (∫x², bound))` over the stretch of length `t` from `pa` of an underdamped
/// contact piece (`ω² = a − c²/4 > 0`) from its modes, or `None` for any other.
///
/// From the stretch's start, `x = x̄ + Re(B e^{rs}) + Re(C e^{is})` with `r = −c/2 + iω`, `B`
/// from the homogeneous part's position and velocity and `C = p − iq` from the harmonic one's.
/// With `Re u Re w = (Re(uw) + Re(u w̄))/2`, `∫x` and `∫x²` are sums of `E(z) = ∫₀ᵀ e^{zs} ds =
/// (e^{zT} − 1)/z` at `z = r, i, 2r, −c, 2i, r + i, r − i`, each from `expm1(−cT/2)`, `sin` and
/// `1 − cos` of `ωT` and `T` to its relative accuracy: every term is `O(T)` and nothing divides by
/// `a` or `c` (`E(−c) = T·(e^{−cT} − 1)/(−cT)`), where the end states' identities divide
/// their rounding by both. It costs one `expm1` and two short sines more than those, so it is
/// taken where they fail (the gear's soft contact, `ca ≈ 0.02`, over stretches up to a few
/// time units).
#[allow(clippy::type_complexity)]
fn contact_modes(piece: &Piece, pa: &PointOnPiece, t: f64) -> Option<((f64, f64), (f64, f64))> {
    let k = piece.kernel();
    let (a, c) = (k.a, k.c);
    let sigma = -0.5 * c;
    let omega2 = a - 0.25 * c * c;
    // Near critical damping B's 1/ω outgrows the terms' size and the bound below refuses
    // anyway; at undamped resonance r − i vanishes (and the piece has no harmonic part).
    if omega2 <= 0.0 {
        return None;
    }
    let omega = omega2.sqrt();
    if c == 0.0 && omega == 1.0 {
        return None;
    }
    let (f0, _) = piece.forcing();
    let xbar = f0 / a;
    let [w0, w1] = pa.w;
    // The harmonic part's position and velocity at the start (x_h = −x_h'' = z_v' − x''),
    // then the homogeneous part's, Z = x − x̄ − x_h and Z' = z_v.
    let (p, q) = (w1 - pa.acc, pa.v - w0);
    let z0 = pa.x - xbar - p;
    let b = (z0, -(w0 - sigma * z0) / omega);
    let cc = (p, -q);
    // e^{uT}: one expm1 for the decay of r, 2r and −c.
    let m1 = (sigma * t).exp_m1();
    let e1 = 1.0 + m1;
    let m2 = m1 * (2.0 + m1);
    let e2 = e1 * e1;
    // sin and 1 − cos of ωT, T, their doubles, sum and difference.
    let (so, vo) = super::trig::sin_versine(omega * t);
    let (s1, v1) = super::trig::sin_versine(t);
    let double = |s: f64, v: f64| (2.0 * s * (1.0 - v), 2.0 * s * s);
    let (so2, vo2) = double(so, vo);
    let (s12, v12) = double(s1, v1);
    let (co, c1) = (1.0 - vo, 1.0 - v1);
    let (sp, vp) = (so * c1 + co * s1, vo + v1 - vo * v1 + so * s1);
    let (sm, vm) = (so * c1 - co * s1, vo + v1 - vo * v1 - so * s1);
    // E(z) = (e^{zT} − 1)/z, e^{zT} − 1 = (e^{uT} − 1 − e^{uT}(1 − cos vT)) + i e^{uT} sin vT.
    let e_of = |(u, v): (f64, f64), m: f64, e: f64, sn: f64, vs: f64| {
        let (nr, ni) = (m - e * vs, e * sn);
        let d = u * u + v * v;
        ((nr * u + ni * v) / d, (ni * u - nr * v) / d)
    };
    let er = e_of((sigma, omega), m1, e1, so, vo);
    let ei = (s1, v1);
    let e2r = e_of((2.0 * sigma, 2.0 * omega), m2, e2, so2, vo2);
    let ec = if c > 0.0 { m2 / (2.0 * sigma) } else { t };
    let e2i = (0.5 * s12, 0.5 * v12);
    let erp = e_of((sigma, omega + 1.0), m1, e1, sp, vp);
    let erm = e_of((sigma, omega - 1.0), m1, e1, sm, vm);
    let mul = |(ar, ai): (f64, f64), (br, bi): (f64, f64)| (ar * br - ai * bi, ar * bi + ai * br);
    let re_mul = |(ar, ai): (f64, f64), (br, bi): (f64, f64)| ar * br - ai * bi;
    // Magnitudes for the bound only: no overflow to guard against, so no `hypot`.
    let abs = |(ar, ai): (f64, f64)| (ar * ar + ai * ai).sqrt();
    let conj = |(ar, ai): (f64, f64)| (ar, -ai);
    let (bm, cm) = (abs(b), abs(cc));
    let b2 = bm * bm;
    let c2 = cm * cm;
    // ∫(x − x̄) = Re(B E(r)) + Re(C E(i)).
    let (iz, ih) = (re_mul(b, er), re_mul(cc, ei));
    let iy = iz + ih;
    let iy_mag = bm * abs(er) + cm * abs(ei);
    // ∫Z², ∫H², ∫ZH.
    let izz = 0.5 * (re_mul(mul(b, b), e2r) + b2 * ec);
    let ihh = 0.5 * (re_mul(mul(cc, cc), e2i) + c2 * t);
    let izh = 0.5 * (re_mul(mul(b, cc), erp) + re_mul(mul(b, conj(cc)), erm));
    let iyy = izz + ihh + 2.0 * izh;
    let iyy_mag = 0.5 * (b2 * (abs(e2r) + ec) + c2 * (abs(e2i) + t)) + bm * cm * (abs(erp) + abs(erm));
    // A few roundings in each E and in each product.
    let ix = xbar * t + iy;
    let ix_err = 2.0 * ROUND * ((xbar * t).abs() + iy_mag);
    let ix2 = xbar * xbar * t + 2.0 * xbar * iy + iyy;
    let ix2_err = 2.0 * ROUND * (xbar * xbar * t + 2.0 * xbar.abs() * iy_mag + iyy_mag);
    Some(((ix, ix_err), (ix2, ix2_err)))
}

/// `((∫x, bound), (∫x², bound))` over the stretch of length `t` from `pa` of a gap piece
/// (`a = 0`, any `c ≥ 0`), from the four functions of the module's doc.
fn gap(piece: &Piece, pa: &PointOnPiece, t: f64) -> ((f64, f64), (f64, f64)) {
    let c = piece.kernel().c;
    let (xa, va) = (pa.x, pa.v);
    // w = (v − v_h, x'' + x_h): the harmonic part's velocity q and position p at τ_a.
    let (q, p) = (va - pa.w[0], pa.w[1] - pa.acc);
    let cc = pa.w[1];
    let (s, k) = super::trig::sin_versine(t); // sin T, 1 − cos T
    let cs = 1.0 - k;
    let (t2, t3) = (t * t, t * t * t);
    let [h, pt, ip, isp, ipp] = step_response_integrals(c, t);

    // ∫u, u = x − x_a.
    let iu = [va * 0.5 * t2, cc * ip, p * (s - t), q * (k - 0.5 * t2)];
    let iu_mag = va.abs() * 0.5 * t2 + cc.abs() * ip + p.abs() * (s.abs() + t) + q.abs() * (k + 0.5 * t2);
    let iu: f64 = iu.iter().sum();

    // ∫P e^{is} by parts, through M = ∫h e^{is} = (e^{iT} − 1 − i h e^{iT})/(1 + ic).
    let (n_re, n_im) = (-k + h * s, s - h * cs);
    let d = 1.0 + c * c;
    let (m_re, m_im) = ((n_re + c * n_im) / d, (n_im - c * n_re) / d);
    let kc_re = pt * s + h * cs - s + c * m_re;
    let kc_im = -pt * cs + h * s - k + c * m_im;
    let kc_mag = pt + h + s.abs() + k + c * (k + 2.0 * h + s.abs());

    // The products' integrals ∫e_i e_j of e = (s, P, cos s − 1, sin s − s).
    let g13 = t * s - k - 0.5 * t2;
    let g14 = s - t + t * k - t3 / 3.0;
    let g33 = 1.5 * t - 2.0 * s + 0.5 * s * cs;
    let g44 = 0.5 * t - 0.5 * s * cs - 2.0 * (s - t * cs) + t3 / 3.0;
    let g34 = 0.5 * s * s - t * s + 0.5 * t2;
    let (g23, g24) = (kc_re - ip, kc_im - isp);
    let terms = [
        va * va * t3 / 3.0,
        cc * cc * ipp,
        p * p * g33,
        2.0 * p * q * g34,
        q * q * g44,
        2.0 * va * cc * isp,
        2.0 * va * p * g13,
        2.0 * va * q * g14,
        2.0 * cc * p * g23,
        2.0 * cc * q * g24,
    ];
    let sa = s.abs();
    let mags = [
        va * va * t3 / 3.0,
        cc * cc * ipp,
        p * p * (1.5 * t + 2.5 * sa),
        2.0 * (p * q).abs() * (0.5 * s * s + t * sa + 0.5 * t2),
        q * q * (2.5 * t + 2.5 * sa + 2.0 * t * k + t3 / 3.0),
        2.0 * (va * cc).abs() * isp,
        2.0 * (va * p).abs() * (t * sa + k + 0.5 * t2),
        2.0 * (va * q).abs() * (sa + t + t * k + t3 / 3.0),
        2.0 * (cc * p).abs() * (kc_mag + ip),
        2.0 * (cc * q).abs() * (kc_mag + isp),
    ];
    let iu2: f64 = terms.iter().sum();
    let iu2_mag: f64 = mags.iter().sum();

    let ix = xa * t + iu;
    let ix_err = ROUND * ((xa * t).abs() + iu_mag);
    let ix2 = xa * xa * t + 2.0 * xa * iu + iu2;
    let ix2_err = ROUND * (xa * xa * t + 2.0 * xa.abs() * iu_mag + iu2_mag);
    ((ix, ix_err), (ix2, ix2_err))
}

/// Terms of the series of [`step_response_integrals`]: enough for `cT ≤ SERIES_REACH`.
const SERIES_TERMS: usize = 28;
const SERIES_REACH: f64 = 1.5;

/// How many terms reach round-off for `cT` up to each bound (the last term's share of each of
/// the five sums at most `2e-18`; the gear's gap has `cT ≤ 0.4` over a mesh cycle), the rest
/// up to [`SERIES_REACH`] taking all [`SERIES_TERMS`].
const SHORT_TERMS: [(f64, usize); 6] = [(0.01, 7), (0.03, 9), (0.1, 11), (0.2, 13), (0.3, 15), (0.5, 17)];

/// The coefficients of `h`, `P`, `∫P`, `∫sP`, `∫P²` over `[0, T]` as series in `−cT` (times
/// `T`, `T²`, `T³`, `T⁴`, `T⁵`), the `k`-th term of each in `STEP_SERIES[k]`: with
/// `P(s) = Σ_k (−c)ᵏ s^{k+2}/(k+2)!`, they are
/// `1/(k+1)!`, `1/(k+2)!`, `1/((k+2)!(k+3))`, `1/((k+2)!(k+4))` and, as
/// `Σ_{j+k=n} 1/((j+2)!(k+2)!) = (2^{n+4} − 2n − 10)/(n+4)!`,
/// `(2^{n+4} − 2n − 10)/((n+4)!(n+5))`. Term by term, so that the five sums run in one loop.
const STEP_SERIES: [[f64; 5]; SERIES_TERMS] = {
    let mut t = [[0.0; 5]; SERIES_TERMS];
    let mut k = 0;
    // 1/(k+1)!, 1/(k+2)! and 1/(k+4)!.
    let (mut f1, mut f2, mut f4) = (1.0, 0.5, 1.0 / 24.0);
    let mut pow2 = 16.0;
    while k < SERIES_TERMS {
        let kf = k as f64;
        t[k][0] = f1;
        t[k][1] = f2;
        t[k][2] = f2 / (kf + 3.0);
        t[k][3] = f2 / (kf + 4.0);
        t[k][4] = (pow2 - 2.0 * kf - 10.0) * f4 / (kf + 5.0);
        f1 = f2;
        f2 /= kf + 3.0;
        f4 /= kf + 5.0;
        pow2 *= 2.0;
        k += 1;
    }
    t
};

/// `[h(T), P(T), ∫P, ∫sP, ∫P²]` (integrals over `[0, T]`) for the gap's impulse and step
/// responses (`P'' + cP' = 1`, `P(0) = P'(0) = 0`, `h = P'`), each to its own
/// relative precision: by the series above for `cT ≤ 3/2`, by `P = (cs − 1 + e^{−cs})/c²`
/// beyond (where dividing by `(cT)ⁿ` costs a few bits at most).
fn step_response_integrals(c: f64, t: f64) -> [f64; 5] {
    let x = c * t;
    let (t2, t3) = (t * t, t * t * t);
    let pow = [t, t2, t3, t2 * t2, t2 * t3];
    if x <= SERIES_REACH {
        let n = SHORT_TERMS.iter().find(|&&(reach, _)| x <= reach).map_or(SERIES_TERMS, |&(_, n)| n);
        let mut out = STEP_SERIES[n - 1];
        for terms in STEP_SERIES[..n - 1].iter().rev() {
            for (o, &a) in out.iter_mut().zip(terms) {
                *o = *o * -x + a;
            }
        }
        for (o, tp) in out.iter_mut().zip(pow) {
            *o *= tp;
        }
        return out;
    }
    let e = (-x).exp();
    let (x2, x3) = (x * x, x * x * x);
    let h = -(-x).exp_m1() / x;
    let p = (x - 1.0 + e) / x2;
    let ip = (0.5 * x2 - x + 1.0 - e) / x3;
    let isp = (x / 3.0 - 0.5 + (1.0 - e * (1.0 + x)) / x2) / x2;
    let ipp = (((x - 1.0).powi(3) + 1.0) / 3.0 - 2.0 * x * e + 0.5 * (1.0 - e * e)) / (x2 * x3);
    let v = [h, p, ip, isp, ipp];
    std::array::from_fn(|i| v[i] * pow[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::Coefficients;

    /// `(∫x, ∫x²)` by composite Gauss–Legendre on the closed form, summed with Neumaier's
    /// compensation so that the oracle's own round-off stays below the identities'.
    fn quadrature(piece: &Piece, t0: f64, t1: f64) -> (f64, f64) {
        const G: [(f64, f64); 3] =
            [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];
        let add = |(s, comp): (f64, f64), x: f64| {
            let t = s + x;
            let comp = comp + if s.abs() >= x.abs() { (s - t) + x } else { (x - t) + s };
            (t, comp)
        };
        let n = 2000;
        let w = (t1 - t0) / n as f64;
        let (mut s1, mut s2) = ((0.0, 0.0), (0.0, 0.0));
        for i in 0..n {
            let mid = t0 + (i as f64 + 0.5) * w;
            for (u, g) in G {
                let x = piece.state(mid + 0.5 * w * u)[0];
                s1 = add(s1, 0.5 * w * g * x);
                s2 = add(s2, 0.5 * w * g * x * x);
            }
        }
        (s1.0 + s1.1, s2.0 + s2.1)
    }

    #[test]
    fn the_identities_agree_with_quadrature() {
        let c = 2.0 * 0.08 / 1.5;
        let f1 = 4.0 / 2.25;
        // Drive and back contact at both stiffnesses, a stiff piece, the gap.
        for (a, f0, x0, v0) in [
            (1.0 / 2.25, 1.0 / 2.25, 0.0, 1.3),
            (0.5 / 2.25, 1.0 / 2.25, 2.5, -0.4),
            (1.0 / 2.25, -9.0 / 2.25, -10.0, -2.0),
            (9.0, 1.0, 0.3, 0.2),
            (0.0, 1.0 / 2.25, -3.0, -1.5),
        ] {
            let piece = Piece::new(&Coefficients { a, c, f0, f1, theta: 0.0 }, 17.3, x0, v0);
            for (t0, t1) in [(0.0, 2.4), (0.7, 3.9), (0.0, 0.05)] {
                let (pa, pb) = (piece.point(t0), piece.point(t1));
                let (ix, ix2) = integrals(&piece, &pa, &pb, t1 - t0);
                let (q1, q2) = quadrature(&piece, t0, t1);
                let scale = pa.x.abs().max(pb.x.abs()).max(1.0);
                // Long stretches have their closed forms (short ones may leave them to the caller).
                let long = t1 - t0 > 1.0;
                assert!(!long || ix.is_some(), "a={a} [{t0}, {t1}]: ∫x in closed form");
                assert!(!long || a == 0.0 || ix2.is_some(), "a={a} [{t0}, {t1}]: ∫x² in closed form");
                if let Some(ix) = ix {
                    assert!(
                        (ix - q1).abs() <= 1e-13 * scale * (t1 - t0),
                        "a={a} [{t0}, {t1}]: ∫x {ix} vs {q1}"
                    );
                }
                if let Some(ix2) = ix2 {
                    assert!(
                        (ix2 - q2).abs() <= 1e-13 * scale * scale * (t1 - t0),
                        "a={a}: ∫x² {ix2} vs {q2}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_gaps_closed_form_keeps_its_digits() {
        // The gear's gap (c = 2ζ/ω), small and vanishing damping (where the identities'
        // division by c³ lost every digit), strong damping past the series' reach (cT up to
        // 6), both directions of travel, long, short and very short stretches.
        let f1 = 4.0 / 2.25;
        for c in [2.0 * 0.08 / 1.5, 1e-3, 1e-7, 0.0, 0.3, 1.0] {
            for (f0, x0, v0) in [(1.0 / 2.25, -3.0, -1.5), (1.0 / 2.25, 0.0, -0.7), (-0.3, -10.0, 2.0)] {
                let piece = Piece::new(&Coefficients { a: 0.0, c, f0, f1, theta: 0.9 }, 17.3, x0, v0);
                for (t0, t1) in [(0.0, 3.8), (0.7, 3.9), (0.0, 6.0), (1.3, 1.35), (2.0, 2.001), (0.0, 1e-5)] {
                    let (pa, pb) = (piece.point(t0), piece.point(t1));
                    let (ix, ix2) = integrals(&piece, &pa, &pb, t1 - t0);
                    let (q1, q2) = quadrature(&piece, t0, t1);
                    let scale = pa.x.abs().max(pb.x.abs()).max(1.0);
                    let (Some(ix), Some(ix2)) = (ix, ix2) else {
                        panic!("c={c} x0={x0} [{t0}, {t1}]: the gap's integrals in closed form")
                    };
                    let len = t1 - t0;
                    assert!(
                        (ix - q1).abs() <= 1e-13 * scale * len,
                        "c={c} x0={x0} [{t0}, {t1}]: ∫x {ix} vs {q1}"
                    );
                    assert!(
                        (ix2 - q2).abs() <= 1e-13 * scale * scale * len,
                        "c={c} x0={x0} [{t0}, {t1}]: ∫x² {ix2} vs {q2}, {:e}",
                        (ix2 - q2) / (scale * scale * len)
                    );
                }
            }
        }
    }

    #[test]
    fn the_contact_pieces_modes_keep_their_digits() {
        // Soft to stiff contact (a from 1e-3 to 10), undamped to strongly damped (c up to
        // 0.3), both directions of travel, stretches from 1e-5 to 6 long: the modes' form is
        // accurate wherever its bound accepts it, and takes every stretch of the gear's own
        // contact pieces (0.2 ≤ a ≤ 0.5, 0.05 ≤ c ≤ 0.3), short or long.
        let f1 = 4.0 / 2.25;
        let mut gear_stretches = 0;
        for a in [1e-3, 0.05, 0.5 / 2.25, 1.0 / 2.25, 1.0, 3.0, 10.0] {
            for c in [0.0, 1e-3, 2.0 * 0.08 / 1.5, 0.3] {
                if a == 1.0 && c == 1e-3 {
                    // Near resonance the harmonic part's amplitude f₁/c ≈ 1800 cancels in the
                    // closed form itself, the oracle's too: no digits left to compare.
                    continue;
                }
                for (f0, x0, v0) in [(1.0 / 2.25, 0.2, 1.3), (-9.0 / 2.25, -10.0, -2.0), (0.3, 2.5, -0.4)] {
                    let piece = Piece::new(&Coefficients { a, c, f0, f1, theta: 0.9 }, 17.3, x0, v0);
                    for (t0, t1) in [
                        (0.0, 6.0),
                        (0.7, 3.9),
                        (0.0, 0.6),
                        (1.3, 1.35),
                        (2.0, 2.001),
                        (0.0, 1e-5),
                        (3.1, 3.1 + 1e-5),
                    ] {
                        let (pa, pb) = (piece.point(t0), piece.point(t1));
                        let len = t1 - t0;
                        let gear = (0.2..=0.5).contains(&a) && (0.05..=0.3).contains(&c);
                        let modes = contact_modes(&piece, &pa, len);
                        let undamped_resonance = a - 0.25 * c * c == 1.0 && c == 0.0;
                        assert!(
                            modes.is_some() || a < 0.25 * c * c || undamped_resonance,
                            "a={a} c={c}: every underdamped piece has modes"
                        );
                        let Some(((ix, ix_err), (ix2, ix2_err))) = modes else { continue };
                        let (q1, q2) = quadrature(&piece, t0, t1);
                        let scale = pa.x.abs().max(pb.x.abs()).max(1.0);
                        let accepted =
                            [ix_err <= ACCEPT[0] * scale * len, ix2_err <= ACCEPT[1] * scale * scale * len];
                        let place = format!("a={a} c={c} x0={x0} [{t0}, {t1}]");
                        assert!(
                            !gear || accepted == [true, true],
                            "{place}: accepted, bounds {:e} {:e}",
                            ix_err / (scale * len),
                            ix2_err / (scale * scale * len)
                        );
                        if accepted[0] {
                            assert!((ix - q1).abs() <= 1e-13 * scale * len, "{place}: ∫x {ix} vs {q1}");
                        }
                        if accepted[1] {
                            assert!(
                                (ix2 - q2).abs() <= 1e-13 * scale * scale * len,
                                "{place}: ∫x² {ix2} vs {q2}, {:e}",
                                (ix2 - q2) / (scale * scale * len)
                            );
                        }
                        // What the caller gets on the gear's pieces: the end states' identities
                        // or the modes, always in closed form.
                        if gear {
                            let (Some(jx), Some(jx2)) = integrals(&piece, &pa, &pb, len) else {
                                panic!("{place}: in closed form")
                            };
                            assert!((jx - q1).abs() <= 1e-13 * scale * len, "{place}: ∫x {jx} vs {q1}");
                            assert!(
                                (jx2 - q2).abs() <= 1e-13 * scale * scale * len,
                                "{place}: ∫x² {jx2} vs {q2}"
                            );
                            gear_stretches += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(gear_stretches, 2 * 2 * 3 * 7);
    }

    #[test]
    fn the_step_responses_integrals_are_continuous_at_the_series_reach() {
        // Short and long series, series and closed forms, on both sides of cT = 1/2 and 3/2
        // agree to a few roundings; h and P are the kernel's; at c = 0, P = s²/2.
        let c = 0.107;
        for t in [0.3, 2.0, 4.5, 30.0] {
            let [h, p, ..] = step_response_integrals(c, t);
            let (h0, p0) = crate::exact::Kernel::new(0.0, c).hp(t);
            assert!(
                (h - h0).abs() <= 1e-15 * h0 && (p - p0).abs() <= 1e-14 * p0,
                "t={t}: {h} {p} vs {h0} {p0}"
            );
        }
        let t = 2.0;
        for reach in [0.5, SERIES_REACH] {
            let (x_lo, x_hi) = (reach * (1.0 - 1e-15), reach * (1.0 + 1e-15));
            let lo = step_response_integrals(x_lo / t, t);
            let hi = step_response_integrals(x_hi / t, t);
            for i in 0..5 {
                assert!((lo[i] - hi[i]).abs() <= 1e-13 * hi[i], "{i}: {} vs {}", lo[i], hi[i]);
            }
        }
        let [h, p, ip, isp, ipp] = step_response_integrals(0.0, t);
        assert!(h == t && p == 0.5 * t * t);
        assert!((ip - t.powi(3) / 6.0).abs() < 1e-15 && (isp - t.powi(4) / 8.0).abs() < 1e-15);
        assert!((ipp - t.powi(5) / 20.0).abs() < 1e-14);
    }
}

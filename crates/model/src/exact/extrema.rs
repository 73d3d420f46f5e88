//! The range of `x` over a stretch of one piece: its ends and every root of `v` between them,
//! certified from the points at the ends.
//!
//! On a stretch `[l, r]` of a piece, `|v''| = |x'''| ≤ M₃`, `|v'''| ≤ M₄` and `|x⁽⁵⁾| ≤ M₅`
//! from the energies at `l` ([`Piece::derivative_bounds_from`]). Two tests settle most
//! stretches without any evaluation:
//!
//! - **No root of `v`.** If `v(l)`, `v(r)` share a sign and the parabolas `|v| ± x''s − M₃s²/2`
//!   from the two ends reach each other, `v` has no root: `x` is monotone. Where they do not,
//!   roots of `v` can lie only in the window between their reaches.
//! - **`v` monotone.** If `x''` keeps its sign across that window (by the parabolas of `x''`
//!   from the ends, slope `x'''`, bound `M₄`), `v` has one root exactly when it changes sign.
//!   Halley's iteration from the nearer end, bracketed by the window, finds it, and `x` there
//!   comes from the quartic Taylor polynomial about the last point once its remainder
//!   `M₅s⁵/120` is below round-off: the extremum's time is needed only to about `ε^{1/5}`.
//!
//! Otherwise the window is halved at one evaluation and each half tested again, a few levels
//! deep; a stretch that none settles is left to the caller ([`range`] returns `None`).

use super::crossing::{halley_step, parabola_step};
use super::piece::{Piece, PointOnPiece};

/// How often a stretch may be halved before the caller takes over.
const MAX_DEPTH: u32 = 6;

/// `(min x, max x)` over the stretch from local time `ta` (point `pa`) to `tb` (`pb`) of
/// `piece`, or `None` if the tests above cannot settle it. `evals` counts the closed-form
/// evaluations made.
pub fn range(
    piece: &Piece,
    ta: f64,
    pa: &PointOnPiece,
    tb: f64,
    pb: &PointOnPiece,
    evals: &mut u64,
) -> Option<(f64, f64)> {
    let mut lohi = (pa.x.min(pb.x), pa.x.max(pb.x));
    settle(piece, (ta, pa), (tb, pb), MAX_DEPTH, &mut lohi, evals).then_some(lohi)
}

/// How far from a point with `h ≥ 0`, slope `h1` and `|h''| ≤ m` no root of `h` can lie.
fn reach(h: f64, h1: f64, m: f64) -> f64 {
    if h > 0.0 { parabola_step(h, h1, m) } else { 0.0 }
}

fn settle(
    piece: &Piece,
    (tl, l): (f64, &PointOnPiece),
    (tr, r): (f64, &PointOnPiece),
    depth: u32,
    lohi: &mut (f64, f64),
    evals: &mut u64,
) -> bool {
    let len = tr - tl;
    let [m3, m4, m5] = piece.derivative_bounds_from(l);
    // No root of v within these of the ends: only the window between them can hold one.
    let v_left = reach(l.v.abs(), l.v.signum() * l.acc, m3);
    let v_right = reach(r.v.abs(), -r.v.signum() * r.acc, m3);
    let (w_lo, w_hi) = (tl + v_left, tr - v_right);
    if l.v * r.v > 0.0 && w_lo >= w_hi {
        return true;
    }
    // x'' keeps its sign within these of the ends.
    let a_left = reach(l.acc.abs(), l.acc.signum() * piece.jerk(l), m4);
    let a_right = reach(r.acc.abs(), -r.acc.signum() * piece.jerk(r), m4);
    let monotone = l.acc * r.acc > 0.0 && a_left + a_right >= len;
    if l.v * r.v < 0.0 {
        // v changes sign, so it has a root in the window; exactly one where x'' keeps one sign
        // across the window.
        let window_monotone = w_lo < w_hi && (w_hi <= tl + a_left || w_lo >= tr - a_right || monotone);
        if window_monotone {
            let x = root_value(piece, (tl, l), (tr, r), (w_lo, w_hi), m5, evals);
            lohi.0 = lohi.0.min(x);
            lohi.1 = lohi.1.max(x);
            return true;
        }
    } else if monotone {
        // v monotone and of one sign at both ends (or zero at one): no root inside.
        return true;
    }
    if depth == 0 {
        return false;
    }
    // Halve the window where roots can lie (the whole stretch if that is empty).
    let tm = if w_lo < w_hi { 0.5 * (w_lo + w_hi) } else { 0.5 * (tl + tr) };
    if !(tm > tl && tm < tr) {
        return false;
    }
    *evals += 1;
    let m = piece.point(tm);
    lohi.0 = lohi.0.min(m.x);
    lohi.1 = lohi.1.max(m.x);
    settle(piece, (tl, l), (tm, &m), depth - 1, lohi, evals)
        && settle(piece, (tm, &m), (tr, r), depth - 1, lohi, evals)
}

/// `x` at the one root of `v` in `window ⊆ [tl, tr]`, where `v` is monotone and changes sign;
/// the rest of `[tl, tr]` holds no root.
fn root_value(
    piece: &Piece,
    (tl, l): (f64, &PointOnPiece),
    (tr, r): (f64, &PointOnPiece),
    (mut lo, mut hi): (f64, f64),
    m5: f64,
    evals: &mut u64,
) -> f64 {
    // g = σv falls from positive at tl to negative at tr.
    let sg = l.v.signum();
    let (mut t, mut p) = if (l.v / l.acc).abs() <= (r.v / r.acc).abs() { (tl, *l) } else { (tr, *r) };
    for _ in 0..60 {
        let (v, acc, jerk) = (p.v, p.acc, piece.jerk(&p));
        // The root of v + x''s + x'''s²/2 next to Newton's step (Newton's where it has none).
        let s = halley_step(v, acc, jerk);
        // The root lies within 2|s| of t once s is this small (and its step stays in the
        // window, where v is monotone); x there from the quartic Taylor polynomial, whose
        // remainder is at most M₅(2s)⁵/120 (the error of s itself enters only squared).
        let s5 = (2.0 * s).abs().powi(5);
        let inside = t + s >= lo && t + s <= hi;
        if inside && m5 * s5 / 120.0 <= 0.25 * f64::EPSILON * p.x.abs().max(1.0) {
            let snap = piece.snap(&p);
            return p.x + s * (v + s * (0.5 * acc + s * (jerk / 6.0 + s * snap / 24.0)));
        }
        if sg * v > 0.0 {
            lo = lo.max(t);
        } else if sg * v < 0.0 {
            hi = hi.min(t);
        } else {
            return p.x;
        }
        let next = t + s;
        let next = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        if !(next > lo && next < hi) {
            return p.x;
        }
        t = next;
        *evals += 1;
        p = piece.point(t);
    }
    p.x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::Coefficients;

    /// The range of `x` on `[t0, t1]` by dense sampling refined with golden sections.
    fn sampled(piece: &Piece, t0: f64, t1: f64) -> (f64, f64) {
        let x = |t: f64| piece.state(t)[0];
        let (mut lo, mut hi) = (x(t0).min(x(t1)), x(t0).max(x(t1)));
        let n = 4000;
        let at = |i: usize| t0 + (t1 - t0) * i as f64 / n as f64;
        for i in 1..n {
            let (a, m, b) = (x(at(i - 1)), x(at(i)), x(at(i + 1)));
            for sign in [1.0, -1.0] {
                if sign * m <= sign * a && sign * m <= sign * b {
                    let (mut p, mut q) = (at(i - 1), at(i + 1));
                    for _ in 0..80 {
                        let g = 0.381_966_011_250_105;
                        let (u, w) = (p + g * (q - p), q - g * (q - p));
                        if sign * x(u) < sign * x(w) { q = w } else { p = u }
                    }
                    let e = x(0.5 * (p + q));
                    lo = lo.min(e);
                    hi = hi.max(e);
                }
            }
        }
        (lo, hi)
    }

    #[test]
    fn the_range_is_that_of_dense_sampling() {
        let c = 2.0 * 0.08 / 1.5;
        let f1 = 4.0 / 2.25;
        let mut settled = 0;
        for (a, f0, x0, v0) in [
            (1.0 / 2.25, 1.0 / 2.25, 0.0, 1.3),
            (0.5 / 2.25, 1.0 / 2.25, 2.5, -0.4),
            (1.0 / 2.25, -9.0 / 2.25, -10.0, -2.0),
            (9.0, 1.0, 0.3, 0.2),
            (0.0, 1.0 / 2.25, -3.0, -1.5),
            (0.002, 1.0 / 2.25, -3.0, 0.0),
        ] {
            let piece = Piece::new(&Coefficients { a, c, f0, f1, theta: 0.4 }, 5.1, x0, v0);
            for (t0, t1) in [(0.0, 2.4), (0.7, 3.9), (0.0, 6.0), (1.0, 1.05)] {
                let (pa, pb) = (piece.point(t0), piece.point(t1));
                let mut evals = 0;
                let Some((lo, hi)) = range(&piece, t0, &pa, t1, &pb, &mut evals) else { continue };
                settled += 1;
                let (slo, shi) = sampled(&piece, t0, t1);
                let scale = slo.abs().max(shi.abs()).max(1.0);
                assert!(
                    (lo - slo).abs() <= 1e-14 * scale && (hi - shi).abs() <= 1e-14 * scale,
                    "a={a} [{t0}, {t1}]: ({lo}, {hi}) vs ({slo}, {shi})"
                );
            }
        }
        assert!(settled >= 20, "only {settled} of 24 stretches settled");
    }
}

//! The first backlash-edge crossing on a piece, found by steps that cannot pass a root.
//!
//! An edge function `H = σ(x − e)` is non-negative on the piece's side of the edge. Ahead of
//! any point of a piece, `x = x_h + z_x` with `|x_h''| ≤ R` (the harmonic amplitude) and
//! `z_x'' = u'` for the homogeneous solution `u = z_v`, whose energy `u'² + a u²` cannot grow
//! (`c ≥ 0`). So `|x''| ≤ M = R + √(u'² + a u²)`, and likewise
//! `|x'''| ≤ M₃ = R + √(u''² + a u'²)`, from the state at that point. Then:
//!
//! - **Parabola steps.** `H(δ + s) ≥ H + H's − Ms²/2`, so no root lies before the first
//!   positive root of that parabola; stepping to it can never pass a crossing, however shallow.
//! - **Certified monotone brackets.** If `H' < 0` and `H'² ≥ 4MH`, `H` falls monotonically on
//!   `[δ, δ + 2H/|H'|]` and is negative at its end: the root is polished there by safeguarded
//!   Newton.
//! - **Convex windows.** If `H'' > 0`, `H` is convex on `[δ, δ + H''/(2M₃)]`. Its minimum
//!   there is found by Newton on `H'` (monotone in the window); a negative minimum brackets the
//!   first root on its falling side, a non-negative one clears the whole window. This is what
//!   makes grazing cheap: a double crossing of depth 1e-14 is found, and a near miss is
//!   stepped over in a few evaluations instead of creeping towards the tangency.
//!
//! A touch at round-off level (`H` and `H'` both zero to rounding, `H''` not positive) is taken
//! as a crossing: the state changes by rounding either way because `g` is continuous.

use super::piece::{Piece, PointOnPiece};

/// An edge function `H = sign·(x − at)`; `index` is the gear's event number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub index: usize,
    pub sign: f64,
    pub at: f64,
}

/// What the search found on `[0, len]` of a piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// No crossing: the piece runs to its end.
    Clear,
    /// The first crossing: edge `index` at time `t` after the piece's start.
    Crossing { index: usize, t: f64 },
    /// The search did not converge (a non-finite state).
    Failed,
}

/// The most search iterations on one piece.
const MAX_ITERATIONS: usize = 10_000;

/// Bounds of `|x''|` and `|x'''|` on the rest of the piece from the point `p`.
fn bounds(piece: &Piece, p: &PointOnPiece) -> (f64, f64) {
    let k = piece.kernel();
    let r = piece.harmonic_amplitude();
    let [u, du] = p.w;
    let ddu = -k.c * du - k.a * u;
    let m2 = r + (du * du + k.a * u * u).sqrt();
    let m3 = r + (ddu * ddu + k.a * du * du).sqrt();
    // A little headroom for the rounding of the bounds themselves.
    let pad = |m: f64| m * (1.0 + 1e-12) + 1e-300;
    (pad(m2), pad(m3))
}

/// The edge function's value and first two derivatives at `p`.
#[inline]
fn edge_at(e: &Edge, p: &PointOnPiece) -> (f64, f64, f64) {
    (e.sign * (p.x - e.at), e.sign * p.v, e.sign * p.acc)
}

/// The first positive root of `h + h1 s − m s²/2` (`h ≥ 0`): how far no root can lie.
fn parabola_step(h: f64, h1: f64, m: f64) -> f64 {
    let disc = (h1 * h1 + 2.0 * m * h).sqrt();
    if h1 >= 0.0 { if m > 0.0 { (h1 + disc) / m } else { f64::INFINITY } } else { 2.0 * h / (disc - h1) }
}

struct Searcher<'a> {
    piece: &'a Piece,
    evals: &'a mut u64,
}

impl Searcher<'_> {
    fn eval(&mut self, t: f64) -> PointOnPiece {
        *self.evals += 1;
        self.piece.point(t)
    }

    /// The root of a monotonically falling `H` on `[lo, hi]` (`H(lo) ≥ 0 ≥ H(hi)`), by Newton
    /// safeguarded with bisection.
    fn polish(&mut self, e: &Edge, mut lo: f64, mut hi: f64, mut t: f64) -> f64 {
        let res = 2.0 * f64::EPSILON * (self.piece.tau0 + hi).abs().max(1.0);
        t = t.clamp(lo, hi);
        for _ in 0..100 {
            let p = self.eval(t);
            let (h, h1, _) = edge_at(e, &p);
            if h > 0.0 {
                lo = t;
            } else if h < 0.0 {
                hi = t;
            } else {
                return t;
            }
            let newton = t - h / h1;
            let next = if h1 < 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if (next - t).abs() <= res || hi - lo <= res {
                return if h > 0.0 { next.min(hi) } else { t };
            }
            t = next;
        }
        hi
    }

    /// The minimum of a convex `H` on `[lo, hi]` with `H'(lo) < 0 < H'(hi)`: Newton on `H'`,
    /// safeguarded with bisection.
    fn minimum(&mut self, e: &Edge, mut lo: f64, mut hi: f64) -> (f64, f64) {
        let res = 2.0 * f64::EPSILON * (self.piece.tau0 + hi).abs().max(1.0);
        let mut t = 0.5 * (lo + hi);
        let mut best = (t, f64::INFINITY);
        for _ in 0..100 {
            let p = self.eval(t);
            let (h, h1, h2) = edge_at(e, &p);
            if h < best.1 {
                best = (t, h);
            }
            if h < 0.0 {
                return (t, h);
            }
            if h1 < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let newton = t - h1 / h2;
            let next = if h2 > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if (next - t).abs() <= res || hi - lo <= res {
                break;
            }
            t = next;
        }
        best
    }

    /// From the point `p` at `t` (with `rem` of the piece left): either a first root of edge
    /// `e` (`Err(t_root)`), or a step `s` such that `e` has no root in `[t, t + s]`.
    fn advance(
        &mut self,
        e: &Edge,
        t: f64,
        p: &PointOnPiece,
        m2: f64,
        m3: f64,
        rem: f64,
    ) -> Result<f64, f64> {
        let (h_raw, h1, h2) = edge_at(e, p);
        if h_raw <= 0.0 && (h1 < 0.0 || (h1 == 0.0 && h2 <= 0.0 && h_raw < 0.0)) {
            return Err(t); // On the edge and going through.
        }
        let h = h_raw.max(0.0);
        if h1 < 0.0 && h1 * h1 >= 4.0 * m2 * h {
            // Certified: H falls monotonically and is negative at t + 2H/|H'|.
            let hi = t + 2.0 * h / -h1;
            if hi - t > rem {
                // The root lies past the piece's end only if H stays positive up to it.
                let pe = self.eval(t + rem);
                if edge_at(e, &pe).0 > 0.0 {
                    return Ok(rem);
                }
                return Err(self.polish(e, t, t + rem, t + h / -h1));
            }
            return Err(self.polish(e, t, hi, t + h / -h1));
        }
        let step = parabola_step(h, h1, m2);
        if h2 > 0.0 {
            let window = (h2 / (2.0 * m3)).min(rem);
            if window > step {
                if h1 >= 0.0 {
                    return Ok(window);
                }
                let pe = self.eval(t + window);
                let (he, he1, _) = edge_at(e, &pe);
                if he1 <= 0.0 {
                    return if he < 0.0 {
                        Err(self.polish(e, t, t + window, t + h / -h1))
                    } else {
                        Ok(window)
                    };
                }
                let (tm, hm) = self.minimum(e, t, t + window);
                return if hm < 0.0 { Err(self.polish(e, t, tm, t + h / -h1)) } else { Ok(window) };
            }
        }
        let res = 2.0 * f64::EPSILON * (self.piece.tau0 + t).abs().max(1.0);
        if step <= res {
            // A tangency at round-off level that does not curve away: take it.
            return Err(t);
        }
        Ok(step.min(rem))
    }
}

/// The first crossing of any of `edges` on `[0, len]` of `piece`; `evals` counts the
/// closed-form evaluations.
pub fn first_crossing(piece: &Piece, edges: &[Edge], len: f64, evals: &mut u64) -> Search {
    if edges.is_empty() {
        return Search::Clear;
    }
    let mut s = Searcher { piece, evals };
    let mut t = 0.0;
    for _ in 0..MAX_ITERATIONS {
        let p = if t == 0.0 { piece.start() } else { s.eval(t) };
        if !(p.x.is_finite() && p.v.is_finite()) {
            return Search::Failed;
        }
        let rem = len - t;
        if rem <= 0.0 {
            return Search::Clear;
        }
        let (m2, m3) = bounds(piece, &p);
        let mut safe = rem;
        let mut root: Option<(usize, f64)> = None;
        for e in edges {
            match s.advance(e, t, &p, m2, m3, rem) {
                Ok(step) => safe = safe.min(step),
                Err(tr) => {
                    if root.is_none_or(|r| tr < r.1) {
                        root = Some((e.index, tr));
                    }
                }
            }
        }
        if let Some((index, tr)) = root
            && tr <= t + safe
        {
            return Search::Crossing { index, t: tr.max(0.0) };
        }
        if safe >= rem {
            return Search::Clear;
        }
        t += safe;
    }
    Search::Failed
}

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
//! The piece's end is evaluated once, unless a root is certified from the start, and clears
//! each edge backwards from there; of an edge not settled by its parabola step, the cubic lower
//! bound is first tested at the lengths that settle the walk (the end's cover, what the other
//! edge cleared, the earliest root found), and its root iterated for only where that fails.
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

/// A step `s` after which `H` is certainly not positive, with `H'` negative all the way, from
/// the cubic bounds `H(t+s) ≤ h + h1 s + h2 s²/2 + m3 s³/6` and
/// `H'(t+s) ≤ h1 + h2 s + m3 s²/2` (`h1 < 0`); `None` if the local quadratic's root does not
/// give one.
pub fn cubic_bracket(h: f64, h1: f64, h2: f64, m3: f64) -> Option<f64> {
    let guess = halley_step(h, h1, h2);
    [1.0, 1.02, 1.1, 1.3].into_iter().map(|f| f * guess).find(|&s| {
        // H' ≤ h1 + h2 s + m3 s²/2 is convex in s: negative at both ends, negative between.
        let upper = h + s * (h1 + s * (0.5 * h2 + s * m3 / 6.0));
        let slope = h1 + s * (h2 + 0.5 * m3 * s);
        upper <= 0.0 && slope < 0.0
    })
}

/// A step `S ≤ rem` on which `H` has no root, from the cubic lower bound
/// `H(t+s) ≥ h + h1 s + h2 s²/2 − m3 s³/6 ≥ C(s) = h + h1 s − m0 s²/2 − m3 s³/6`
/// (`m0 = max(−h2, 0)`). Where the curvature is known this steps much further than the bound
/// on `|x''|` alone.
fn cubic_step(h: f64, h1: f64, h2: f64, m3: f64, rem: f64) -> f64 {
    // C is concave with C(0) = h ≥ 0: H has no root before C's one positive root. A chord under a concave function meets zero before it does, so regula falsi
    // from the left is a certified lower bound at every iterate; Newton from the right, which
    // stays right of the root, narrows the bracket.
    let m0 = (-h2).max(0.0);
    let c = |s: f64| h + s * (h1 - s * (0.5 * m0 + s * m3 / 6.0));
    let dc = |s: f64| h1 - s * (m0 + 0.5 * m3 * s);
    let mut hi = rem;
    let mut c_hi = c(hi);
    if c_hi >= 0.0 {
        return rem;
    }
    let (mut lo, mut c_lo) = (0.0, h);
    for _ in 0..6 {
        let chord = lo + c_lo * (hi - lo) / (c_lo - c_hi);
        let c_ch = c(chord);
        if c_ch >= 0.0 {
            (lo, c_lo) = (chord, c_ch);
        }
        let slope = dc(hi);
        if slope < 0.0 {
            let newton = hi - c_hi / slope;
            if newton > lo && newton < hi {
                hi = newton;
                c_hi = c(hi);
            }
        }
        if c_hi >= 0.0 {
            return hi;
        }
        // Within a thousandth of the root: a longer step is not worth another iteration.
        if hi - lo <= 1e-3 * lo {
            break;
        }
    }
    lo
}

/// The cubic lower bound `C(s) = h + h1 s − m0 s²/2 − m3 s³/6` of [`cubic_step`] (`m0 =
/// max(−h2, 0)`), concave with `C(0) = h ≥ 0`: `H` has no root where `C` is not yet negative.
#[inline]
fn cubic_lower(h: f64, h1: f64, h2: f64, m3: f64) -> impl Fn(f64) -> f64 {
    let m0 = (-h2).max(0.0);
    move |s: f64| h + s * (h1 - s * (0.5 * m0 + s * m3 / 6.0))
}

/// The root of `h + h1 s + h2 s²/2` next to Newton's step `−h/h1` (Newton's where it has
/// none): Halley's step, which the polish, the brackets and the meter's extrema all take.
#[inline]
pub fn halley_step(h: f64, h1: f64, h2: f64) -> f64 {
    let newton = -h / h1;
    let disc = 1.0 - 2.0 * h * h2 / (h1 * h1);
    if disc > 0.0 { 2.0 * newton / (1.0 + disc.sqrt()) } else { newton }
}

/// The first positive root of `h + h1 s − m s²/2` (`h ≥ 0`): how far no root can lie.
pub fn parabola_step(h: f64, h1: f64, m: f64) -> f64 {
    let disc = (h1 * h1 + 2.0 * m * h).sqrt();
    if h1 >= 0.0 { if m > 0.0 { (h1 + disc) / m } else { f64::INFINITY } } else { 2.0 * h / (disc - h1) }
}

/// What the search found, and its last evaluation: the state at the piece's end or at the
/// crossing, which the caller would otherwise evaluate again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    pub search: Search,
    /// `(t, point)` of the search's evaluation at the time it returns (the end for `Clear`, the
    /// root for `Crossing`), if it made one there.
    pub at: Option<(f64, PointOnPiece)>,
}

/// An edge function's value and slope at the piece's end, for the cover from the end.
#[derive(Debug, Clone, Copy)]
struct AtEnd {
    h: f64,
    /// How far back from the end no root can lie (the backward parabola's reach; 0 where the
    /// end is not on the piece's side).
    reach: f64,
}

/// What [`Searcher::advance`] settled for one edge from one point of the walk.
enum Advance {
    /// The edge's first root.
    Root(f64),
    /// The edge has no root within this step.
    Cleared(f64),
    /// Not settled yet: the parabola step clears the edge this far, and the cubic step or a
    /// convex window may clear it further ([`Searcher::finish`]).
    Pending(Rest),
}

/// An edge's value and derivatives at a point of the walk, with its parabola step.
#[derive(Clone, Copy)]
struct Rest {
    h: f64,
    h1: f64,
    h2: f64,
    parabola: f64,
}

/// Whether a step of `step` from a point `rem` before the end reaches the end's cover, within
/// which no root lies.
#[inline]
fn covers(end: Option<AtEnd>, rem: f64, step: f64) -> bool {
    matches!(end, Some(en) if en.h > 0.0 && step >= rem - en.reach)
}

struct Searcher<'a> {
    piece: &'a Piece,
    evals: &'a mut u64,
    /// `|x''| ≤ m2` on the whole piece (from its start, where the energy is largest).
    m2: f64,
    last: Option<(f64, PointOnPiece)>,
}

impl Searcher<'_> {
    fn eval(&mut self, t: f64) -> PointOnPiece {
        *self.evals += 1;
        let p = self.piece.point(t);
        self.last = Some((t, p));
        p
    }

    /// The resolution of the time axis near local time `t`.
    fn res(&self, t: f64) -> f64 {
        2.0 * f64::EPSILON * (self.piece.s0 + t).abs().max(1.0)
    }

    /// The root of a monotonically falling `H` on `[lo, hi]` (`H(lo) ≥ 0 ≥ H(hi)`, `H' < 0`
    /// throughout), starting from the point `p` at `t ∈ [lo, hi]`. Halley's step (the root of
    /// the local quadratic) converges cubically; a step whose error bound
    /// `M₃ s³ / (6 min|H'|)` is below the resolution of the time axis is accepted without
    /// evaluating there: the caller's evaluation at the root is the state it needs anyway.
    /// Where that bound is too coarse, the step is corrected with the jerk and then the snap
    /// at `p` (Newton on the local cubic, then quartic), and the corrected root is accepted
    /// once the model's residual there plus `M₄σ⁴/24` (then `M₅|σ|⁵/120`) — the bounds of
    /// `x''''` and `x⁽⁵⁾` from the walk's point `from`, before the bracket — is below the same
    /// bound: most roots then cost the one evaluation at the first guess.
    #[allow(clippy::too_many_arguments)]
    fn polish(
        &mut self,
        e: &Edge,
        mut lo: f64,
        mut hi: f64,
        mut t: f64,
        mut p: PointOnPiece,
        m3: f64,
        from: &PointOnPiece,
    ) -> f64 {
        // The bounds of |x''''| and |x⁽⁵⁾| from the walk's point, once needed.
        let mut high: Option<[f64; 3]> = None;
        for _ in 0..100 {
            let (h, h1, h2) = edge_at(e, &p);
            if h > 0.0 {
                lo = t;
            } else if h < 0.0 {
                hi = t;
            } else {
                return t;
            }
            let res = self.res(hi);
            if hi - lo <= res {
                return if h < 0.0 { t } else { hi };
            }
            let s = halley_step(h, h1, h2);
            let next = t + s;
            if !(h1 < 0.0 && next > lo && next < hi) {
                t = 0.5 * (lo + hi);
                p = self.eval(t);
                continue;
            }
            // |H'| ≥ |h1| − M₂|Δt| across the bracket.
            let slope = -h1 - self.m2 * (hi - lo);
            if slope > 0.0 {
                if m3 * s.abs().powi(3) / (6.0 * slope) <= 0.5 * res {
                    return next;
                }
                // Where that bound is too coarse, the cubic term from the jerk here corrects
                // Halley's step by its leading error; what is left is bounded by the fourth
                // derivative, and the corrected root is taken if that is below the same bound.
                let [_, m4, m5] = *high.get_or_insert_with(|| self.piece.derivative_bounds_from(from));
                let h3 = e.sign * self.piece.jerk(&p);
                let g1 = h1 + s * (h2 + 0.5 * h3 * s);
                if g1 < 0.0 {
                    let sc = s - (h + s * (h1 + s * (0.5 * h2 + s * h3 / 6.0))) / g1;
                    let root = t + sc;
                    // |H(t + σ)| ≤ |h + h1σ + h2σ²/2 + h3σ³/6| + M₄σ⁴/24, with the cubic's own
                    // rounding; |H'| ≥ slope turns it into a distance to the root.
                    let cubic = h + sc * (h1 + sc * (0.5 * h2 + sc * h3 / 6.0));
                    let sc2 = sc * sc;
                    let rounding = 4.0 * f64::EPSILON * (h.abs() + (h1 * sc).abs());
                    if root > lo
                        && root < hi
                        && cubic.abs() + m4 * sc2 * sc2 / 24.0 + rounding <= 0.5 * res * slope
                    {
                        return root;
                    }
                    // One derivative further: the quartic with the snap here, bounded by M₅.
                    let h4 = e.sign * self.piece.snap(&p);
                    let q = |x: f64| h + x * (h1 + x * (0.5 * h2 + x * (h3 / 6.0 + x * h4 / 24.0)));
                    let dq = h1 + sc * (h2 + sc * (0.5 * h3 + sc * h4 / 6.0));
                    if dq < 0.0 {
                        let sq = sc - q(sc) / dq;
                        let root = t + sq;
                        let sq2 = sq * sq;
                        let rounding = 4.0 * f64::EPSILON * (h.abs() + (h1 * sq).abs());
                        if root > lo
                            && root < hi
                            && q(sq).abs() + m5 * sq2 * sq2 * sq.abs() / 120.0 + rounding <= 0.5 * res * slope
                        {
                            return root;
                        }
                    }
                }
            }
            t = next;
            p = self.eval(t);
        }
        hi
    }

    /// The minimum of a convex `H` on `[lo, hi]` with `H'(lo) < 0 < H'(hi)`: Newton on `H'`,
    /// safeguarded with bisection. Returns `(t, H(t), point)` at the smallest value seen.
    fn minimum(&mut self, e: &Edge, mut lo: f64, mut hi: f64) -> (f64, f64, PointOnPiece) {
        let res = self.res(hi);
        let mut t = 0.5 * (lo + hi);
        let mut best: Option<(f64, f64, PointOnPiece)> = None;
        for _ in 0..100 {
            let p = self.eval(t);
            let (h, h1, h2) = edge_at(e, &p);
            if best.is_none_or(|b| h < b.1) {
                best = Some((t, h, p));
            }
            if h < 0.0 {
                break;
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
        best.expect("one evaluation")
    }

    /// From the point `p` at `t` (with `rem` of the piece left): a first root of edge `e`, a
    /// step `s` such that `e` has no root in `[t, t + s]`, or the parabola step with what
    /// [`Searcher::finish`] needs to go on. `end` is the edge at the piece's end, if evaluated:
    /// no root lies within the backward parabola's reach of it.
    #[allow(clippy::too_many_arguments)]
    fn advance(
        &mut self,
        e: &Edge,
        t: f64,
        p: &PointOnPiece,
        m2: f64,
        m3: f64,
        rem: f64,
        end: Option<AtEnd>,
        known_bracket: Option<Option<f64>>,
    ) -> Advance {
        let (h_raw, h1, h2) = edge_at(e, p);
        if h_raw <= 0.0 && (h1 < 0.0 || (h1 == 0.0 && h2 <= 0.0 && h_raw < 0.0)) {
            return Advance::Root(t); // On the edge and going through.
        }
        let h = h_raw.max(0.0);
        // Clear from the end backwards: H(L − r) ≥ H(L) − H'(L) r − M₂ r²/2 (M₂ of the start
        // bounds |x''| on the whole piece).
        let covered = |step: f64| covers(end, rem, step);
        if h1 < 0.0 && h1 * h1 >= 2.0 * m2 * h {
            // Certified: H falls monotonically on [t, t + |H'|/M₂] and the upper parabola
            // H + H's + M₂s²/2 reaches zero at s_up within it.
            let s_up = 2.0 * h / (-h1 + (h1 * h1 - 2.0 * m2 * h).max(0.0).sqrt());
            let s_lo = parabola_step(h, h1, m2);
            if s_up > rem {
                // The root lies past the piece's end only if H stays positive up to it.
                let h_end = match end {
                    Some(en) => en.h,
                    None => edge_at(e, &self.eval(t + rem)).0,
                };
                if h_end > 0.0 {
                    return Advance::Cleared(rem);
                }
            }
            let hi = t + s_up.min(rem);
            let t1 = t + s_lo.min(s_up.min(rem));
            let first = halley_step(h, h1, h2).clamp(s_lo, s_up.min(rem));
            let start = if first > s_lo { t + first } else { t1 };
            let q = self.eval(start);
            return Advance::Root(self.polish(e, t + s_lo.min(rem), hi, start, q, m3, p));
        }
        if h1 < 0.0
            && let Some(s_up) = known_bracket.unwrap_or_else(|| cubic_bracket(h, h1, h2, m3))
            && s_up <= rem
        {
            // Certified by the cubic bounds: H falls monotonically on [t, t + s_up] and is not
            // positive at its end, so the first root lies in [t + s_lo, t + s_up].
            let s_lo = parabola_step(h, h1, m2).min(s_up);
            let guess = halley_step(h, h1, h2).clamp(s_lo, s_up);
            let q = self.eval(t + guess);
            return Advance::Root(self.polish(e, t + s_lo, t + s_up, t + guess, q, m3, p));
        }
        // The parabola step first: where the end's cover already meets it, the cubic one
        // (which is never shorter) need not be computed.
        let parabola = parabola_step(h, h1, m2);
        if covered(parabola) {
            return Advance::Cleared(rem);
        }
        Advance::Pending(Rest { h, h1, h2, parabola })
    }

    /// The rest of [`Searcher::advance`] for an edge it left pending: the cubic step, the
    /// convex window, a round-off tangency. A step of `need` settles the walk's next decision
    /// as well as any longer one (it reaches what the other edges cleared, or an earlier root):
    /// where the parabola reaches it and no convex window lies beyond it, the cubic step would
    /// not change the walk, and the parabola's is returned.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &mut self,
        e: &Edge,
        t: f64,
        p: &PointOnPiece,
        m3: f64,
        rem: f64,
        end: Option<AtEnd>,
        rest: Rest,
        need: f64,
    ) -> Result<f64, f64> {
        let Rest { h, h1, h2, parabola } = rest;
        let window = if h2 > 0.0 { (h2 / (2.0 * m3)).min(rem) } else { 0.0 };
        if parabola >= need && window <= parabola && parabola > self.res(t) {
            return Ok(parabola.min(rem));
        }
        let covered = |step: f64| covers(end, rem, step);
        // The cubic lower bound at the two lengths that settle the walk: where it is not
        // negative there, no root lies before, and its own root need not be found.
        let lower = cubic_lower(h, h1, h2, m3);
        if let Some(en) = end
            && en.h > 0.0
            && lower(rem - en.reach) >= 0.0
        {
            return Ok(rem); // Cleared up to the end's cover.
        }
        if need < rem && window <= need && need > self.res(t) && lower(need) >= 0.0 {
            return Ok(need);
        }
        let step = parabola.max(cubic_step(h, h1, h2, m3, rem));
        if covered(step) {
            return Ok(rem);
        }
        if window > step {
            if h1 >= 0.0 {
                // Convex and rising: clear across the window.
                return Ok(if covered(window) { rem } else { window });
            }
            let pe = self.eval(t + window);
            let (he, he1, _) = edge_at(e, &pe);
            if he1 <= 0.0 {
                return if he < 0.0 {
                    Err(self.polish(e, t, t + window, t + window, pe, m3, p))
                } else {
                    Ok(window)
                };
            }
            let (tm, hm, pm) = self.minimum(e, t, t + window);
            return if hm < 0.0 { Err(self.polish(e, t, tm, tm, pm, m3, p)) } else { Ok(window) };
        }
        if step <= self.res(t) {
            // A tangency at round-off level that does not curve away: take it.
            return Err(t);
        }
        Ok(step.min(rem))
    }
}

/// The first crossing of any of `edges` on `[0, len]` of `piece`; `evals` counts the
/// closed-form evaluations.
///
/// The start alone may settle an edge: a root certified ahead (then polished), or a parabola
/// step past the end. Otherwise the piece's end is evaluated once (the caller's end state, if
/// the piece is clear) and each edge is cleared from both ends by the two parabolas under it;
/// only what neither covers is walked.
pub fn first_crossing(piece: &Piece, edges: &[Edge], len: f64, evals: &mut u64) -> Found {
    let p0 = piece.start();
    let (m2, m3) = bounds(piece, &p0);
    let mut s = Searcher { piece, evals, m2, last: None };
    if edges.is_empty() {
        return Found { search: Search::Clear, at: None };
    }
    let found =
        |search: Search, s: &Searcher<'_>, t: f64| Found { search, at: s.last.filter(|(tl, _)| *tl == t) };
    // From the start alone: does every edge clear the piece, or does one fall through it?
    let clears_from_start = edges.iter().all(|e| {
        let (h, h1, _) = edge_at(e, &p0);
        h > 0.0 && parabola_step(h, h1, m2) >= len
    });
    // A root certified ahead from the start (by the upper parabola, or where that does not
    // apply, by the upper cubic, as `advance` tries them) needs no cover from the end. The
    // upper cubic's brackets are kept: the walk's first step, from the start, needs them again.
    let mut start_brackets: [Option<Option<f64>>; 2] = [None; 2];
    let mut falls_from_start = false;
    for (e, known) in edges.iter().zip(&mut start_brackets) {
        let (h_raw, h1, h2) = edge_at(e, &p0);
        let h = h_raw.max(0.0);
        if h1 >= 0.0 || h1.is_nan() {
            continue;
        }
        falls_from_start |= if h1 * h1 >= 2.0 * m2 * h {
            2.0 * h / -h1 <= len
        } else {
            let bracket = cubic_bracket(h, h1, h2, m3);
            *known = Some(bracket);
            bracket.is_some_and(|s_up| s_up <= len)
        };
        if falls_from_start {
            break;
        }
    }
    let mut ends = [None; 2];
    let mut end_point = None;
    if !falls_from_start || clears_from_start {
        let pe = s.eval(len);
        end_point = Some((len, pe));
        if !(pe.x.is_finite() && pe.v.is_finite()) {
            return Found { search: Search::Failed, at: None };
        }
        if clears_from_start {
            return found(Search::Clear, &s, len);
        }
        for (slot, e) in ends.iter_mut().zip(edges) {
            let (h, h1, _) = edge_at(e, &pe);
            let reach = if h > 0.0 { parabola_step(h, -h1, m2) } else { 0.0 };
            *slot = Some(AtEnd { h, reach });
        }
    }
    let mut roots: [Option<f64>; 2] = [None; 2];
    let mut t = 0.0;
    let mut p = p0;
    let (mut m2_here, mut m3_here) = (m2, m3);
    for iteration in 0..MAX_ITERATIONS {
        let first_step = iteration == 0;
        if !(p.x.is_finite() && p.v.is_finite()) {
            return Found { search: Search::Failed, at: None };
        }
        let rem = len - t;
        if rem <= 0.0 {
            return Found { search: Search::Clear, at: end_point.or(s.last.filter(|l| l.0 == len)) };
        }
        let mut safe = rem;
        // The earliest root known: a walk step that reaches it settles the piece.
        let mut earliest = roots.iter().flatten().fold(f64::INFINITY, |a, &b| a.min(b));
        for (k, (e, end)) in edges.iter().zip(ends).enumerate() {
            // An edge's first root, once found, stays its first root: the walk goes on only to
            // clear the other edges up to it.
            if roots[k].is_some() {
                continue;
            }
            // The start's brackets hold for the walk's first point only.
            let known = if first_step { start_brackets[k] } else { None };
            let step = match s.advance(e, t, &p, m2_here, m3_here, rem, end, known) {
                Advance::Root(tr) => Err(tr),
                Advance::Cleared(step) => Ok(step),
                // A step at least as long as what the edges before cleared, or as the earliest
                // root, leaves the walk's next decision as it is.
                Advance::Pending(rest) => s.finish(e, t, &p, m3_here, rem, end, rest, safe.min(earliest - t)),
            };
            match step {
                Ok(step) => safe = safe.min(step),
                Err(tr) => {
                    roots[k] = Some(tr);
                    earliest = earliest.min(tr);
                }
            }
        }
        let root = edges
            .iter()
            .zip(roots)
            .filter_map(|(e, r)| r.map(|tr| (e.index, tr)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((index, tr)) = root
            && tr <= t + safe
        {
            let tr = tr.max(0.0);
            return found(Search::Crossing { index, t: tr }, &s, tr);
        }
        if safe >= rem {
            return Found { search: Search::Clear, at: end_point.or(s.last.filter(|l| l.0 == len)) };
        }
        t += safe;
        p = s.eval(t);
        (m2_here, m3_here) = bounds(piece, &p);
    }
    Found { search: Search::Failed, at: None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::Coefficients;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{Rng, SeedableRng};

    /// A uniform number in `[lo, hi)`.
    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The first sign change of edge `e` on a dense grid of `[0, len]`, narrowed by bisection
    /// on the closed form: an oracle that knows nothing of the search's bounds.
    fn grid_root(piece: &Piece, e: &Edge, len: f64) -> Option<f64> {
        const N: usize = 20_000;
        let h = |t: f64| edge_at(e, &piece.point(t)).0;
        let mut prev = 0.0;
        for i in 1..=N {
            let t = len * i as f64 / N as f64;
            if h(t) < 0.0 {
                let (mut lo, mut hi) = (prev, t);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if h(mid) < 0.0 { hi = mid } else { lo = mid }
                }
                return Some(hi);
            }
            prev = t;
        }
        None
    }

    /// Gap pieces of the paper's gear (both edges) and contact pieces (one edge) from random
    /// states between or at the edges: the search finds the grid's first crossing to within the
    /// time axis's resolution (it may not pass a root, nor report one the closed form does not
    /// have), and the state it hands back is the closed form's there.
    #[test]
    fn the_first_crossing_is_the_closed_forms_first_sign_change() {
        let mut rng = ChaCha8Rng::seed_from_u64(20);
        let (eta, c, f1) = (1.0, 2.0 * 0.08 / 1.5, 4.0 / 2.25);
        let mut crossings = 0;
        for case in 0..600 {
            let contact = case % 3 == 0;
            let a = if contact { uniform(&mut rng, 0.2, 2.0) } else { 0.0 };
            let f0 = if contact { a * uniform(&mut rng, -0.5, 0.5) } else { uniform(&mut rng, 0.0, 0.3) };
            let coef = Coefficients { a, c, f0, f1, theta: uniform(&mut rng, 0.0, 6.3) };
            let tau0 = uniform(&mut rng, 0.0, 2000.0);
            let (x0, edges) = if contact {
                (uniform(&mut rng, 0.0, 0.5), vec![Edge { index: 0, sign: 1.0, at: 0.0 }])
            } else {
                let x0 = if case % 3 == 1 { 0.0 } else { uniform(&mut rng, -eta, 0.0) };
                (x0, vec![Edge { index: 0, sign: -1.0, at: 0.0 }, Edge { index: 1, sign: 1.0, at: -eta }])
            };
            let v0 = uniform(&mut rng, -2.0, 2.0);
            let piece = Piece::new(&coef, tau0, x0, v0);
            // Only starts on the piece's side of every edge, moving into it where on an edge.
            let p0 = piece.start();
            if edges.iter().any(|e| {
                let (h, h1, _) = edge_at(e, &p0);
                h < 0.0 || (h == 0.0 && h1 <= 0.0)
            }) {
                continue;
            }
            let len = uniform(&mut rng, 0.05, 4.0);
            let mut evals = 0;
            let found = first_crossing(&piece, &edges, len, &mut evals);
            let want = edges
                .iter()
                .filter_map(|e| grid_root(&piece, e, len).map(|t| (e.index, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let res = 2.0 * f64::EPSILON * (tau0 + len) * 4.0;
            match (found.search, want) {
                (Search::Clear, None) => {}
                (Search::Crossing { index, t }, Some((wi, wt))) => {
                    crossings += 1;
                    assert_eq!(index, wi, "case {case}: the edge");
                    // The grid may straddle a dip it cannot see; the search may not.
                    assert!(t <= wt + res, "case {case}: passed the root at {wt}: {t}");
                    let e = edges.iter().find(|e| e.index == index).unwrap();
                    let (h, h1, _) = edge_at(e, &piece.point(t));
                    assert!(
                        t >= wt - res || h.abs() <= 1e-12,
                        "case {case}: a root at {t} ({h:e}, {h1:e}) before the grid's {wt}"
                    );
                    assert!((t - wt).abs() <= res, "case {case}: {t} against {wt}");
                }
                (got, want) => panic!("case {case}: {got:?} against the grid's {want:?}"),
            }
            if let Some((t, p)) = found.at {
                assert_eq!(p, piece.point(t), "case {case}: the state handed back");
            }
        }
        assert!(crossings > 150, "{crossings} crossings among the cases");
    }
}

//! The criticality of the period doublings along a doubling curve, and the degenerate period
//! doublings where it changes (SPEC §11, `degenerate-period-doubling`).
//!
//! At a period doubling the monodromy matrix `M = ∂F^p/∂y` has the multiplier `μ = −1`, with a
//! right eigenvector `q` (`M q = −q`, `|q| = 1`) and a left one `p` (`Mᵀ p = −p`, `⟨p, q⟩ = 1`).
//! On the centre manifold the p-fold strobe map is, in normal form, `η ↦ −η + c η³` with
//! (Kuznetsov, *Elements of Applied Bifurcation Theory*, §5.4, the flip of a map)
//!
//! ```text
//! c = (1/6)⟨p, C(q, q, q)⟩ − (1/2)⟨p, B(q, (M − I)⁻¹ B(q, q))⟩
//! ```
//!
//! where `B` and `C` are the second and third derivatives of `F^p` in `y`. Twice iterated the
//! normal form is `η ↦ η − 2c η³` at the doubling, and `η ↦ μ²η − 2c η³` next to it: the orbit
//! of period `2p` has `η² = (μ² − 1)/2c`. So for **`c > 0` the doubling is supercritical**: the
//! doubled orbit exists where the `p`-orbit is unstable (`|μ| > 1`) and is stable; for `c < 0`
//! it is subcritical: the doubled orbit exists where the `p`-orbit is stable, and is unstable.
//! `tests/criticality.rs` checks the sign against the doubled branch that the one-parameter
//! continuation switches to. (`c` is fixed by `q`'s length; its sign is not.)
//!
//! `B(q, w) = (∂M/∂q)·w` and `C(q, q, q) = (∂²M/∂q²)·q`, so only differences of the monodromy
//! matrix along `q` are needed (the exact tangent dynamics gives `M` to round-off): central
//! differences at `±h` and `±2h`, combined by Richardson's extrapolation (`O(h⁴)`), their
//! difference from the `±h` ones alone the error estimate. The map is smooth only while the
//! orbit's contact structure stays the same (a grazing puts a square root of its depth into
//! `M`): the differences are taken only when the trajectories through `y ± 2hq` cross each edge
//! as often as the orbit does, the step halved otherwise, and no coefficient is given next to a
//! grazing.
//!
//! Where an orbit crosses no edge it lives in one contact state, where the gear is linear: its
//! map is affine and `c` vanishes identically (the linear gear's doubling curve). A sign change
//! is taken only between coefficients that exceed [`TRUST`] times their error and
//! [`NEGLIGIBLE`], and located on the curve's arclength by the project's Illinois bracket to
//! [`LAMBDA_TOL`] in both parameters.

use super::system::{CurvePoint, Plane, dist4, dot4};
use super::walk::LAMBDA_TOL;
use super::{Codim2, Codim2Kind, Condition, Curve};
use crate::locate::illinois;

type M2 = [[f64; 2]; 2];

/// The difference step, relative to `1 + |y|∞` (the state's scale).
pub const FLIP_STEP: f64 = 1e-3;

/// The step is halved at most this many times to keep the differences off a grazing.
const HALVINGS: usize = 6;

/// Two successive extrapolations this close (relative) give the coefficient.
pub const CONVERGED: f64 = 1e-6;

/// Extrapolations at most, each at half the step of the one before.
const LEVELS: usize = 6;

/// A coefficient is trusted to have its sign when it is this many times its error estimate.
pub const TRUST: f64 = 10.0;

/// A coefficient below this (relative to `1 / (1 + |y|∞)²`, the scale of `c` for `|q| = 1`) is
/// taken as zero: the linear gear's, whose exact value is 0.
pub const NEGLIGIBLE: f64 = 1e-9;

/// The flip coefficient at a point of a doubling curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flip {
    /// `c` of the normal form `η ↦ −η + c η³`, `|q| = 1`: positive where supercritical.
    pub coefficient: f64,
    /// The estimate of its error: the difference from the extrapolation at twice the step.
    pub error: f64,
    /// The difference step taken.
    pub step: f64,
}

impl Flip {
    /// The coefficient's sign when it is trusted (`None` for a coefficient lost in its error,
    /// or the identically vanishing one of a linear gear).
    pub fn sign(&self, scale: f64) -> Option<bool> {
        let c = self.coefficient;
        let floor = NEGLIGIBLE / (scale * scale);
        (c.abs() > TRUST * self.error && c.abs() > floor).then_some(c > 0.0)
    }
}

fn apply(m: &M2, v: [f64; 2]) -> [f64; 2] {
    [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn combine(a: &M2, wa: f64, b: &M2, wb: f64) -> M2 {
    std::array::from_fn(|i| std::array::from_fn(|j| wa * a[i][j] + wb * b[i][j]))
}

/// `(M − I)⁻¹ b`. At a doubling `det(M − I) = 2 + 2 det M > 0`: always solvable.
fn solve_shifted(m: &M2, b: [f64; 2]) -> [f64; 2] {
    let (a, bb, c, d) = (m[0][0] - 1.0, m[0][1], m[1][0], m[1][1] - 1.0);
    let det = a * d - bb * c;
    [(d * b[0] - bb * b[1]) / det, (a * b[1] - c * b[0]) / det]
}

/// The real multiplier nearest −1 and its right and left eigenvectors, `|q| = 1`, `⟨p, q⟩ = 1`.
fn eigenvectors(p: &CurvePoint) -> Option<(f64, [f64; 2], [f64; 2])> {
    let m = &p.monodromy;
    let mu = p
        .multipliers
        .iter()
        .filter(|m| m.1 == 0.0)
        .map(|m| m.0)
        .min_by(|a, b| (a + 1.0).abs().total_cmp(&(b + 1.0).abs()))?;
    let larger = |a: [f64; 2], b: [f64; 2]| if a[0].hypot(a[1]) >= b[0].hypot(b[1]) { a } else { b };
    let q = larger([m[0][1], mu - m[0][0]], [mu - m[1][1], m[1][0]]);
    let n = q[0].hypot(q[1]);
    if n == 0.0 {
        return None;
    }
    let q = [q[0] / n, q[1] / n];
    let l = larger([m[1][0], mu - m[0][0]], [mu - m[1][1], m[0][1]]);
    let pq = dot(l, q);
    if pq == 0.0 || !pq.is_finite() {
        return None;
    }
    Some((mu, q, [l[0] / pq, l[1] / pq]))
}

/// The state's scale at `p`, `1 + |y|∞`.
pub fn scale(p: &CurvePoint) -> f64 {
    1.0 + p.u[0].abs().max(p.u[1].abs())
}

/// The flip coefficient at `p`, a point of a doubling curve, from differences of `M` along
/// `q` at steps `h = step · (1 + |y|∞)` (at most a tenth of the nearest extremum's distance to
/// an edge), halved while two successive extrapolations differ by more than [`CONVERGED`];
/// `None` where the multiplier −1 has no eigenvectors or the differences would cross a
/// grazing.
pub fn flip_coefficient(plane: &Plane, p: &CurvePoint, step: f64) -> Option<Flip> {
    let (_, q, left) = eigenvectors(p)?;
    let prob = plane.at(p.u[3]);
    let (y, l1, period) = (p.y(), p.u[2], p.period);
    let m0 = p.monodromy;
    let off = |s: f64| [y[0] + s * q[0], y[1] + s * q[1]];
    let m = |s: f64| prob.map(off(s), l1, period).ok().map(|r| r.1);
    // The trajectories at the farthest offsets keep the orbit's contact structure.
    let same = |h: f64| {
        [-2.0 * h, 2.0 * h]
            .iter()
            .all(|&s| prob.survey(off(s), l1, period).is_ok_and(|sv| sv.crossings == p.survey.crossings))
    };
    let near = p.survey.margins.iter().map(|m| m.abs()).fold(f64::INFINITY, f64::min);
    let mut h = (step * scale(p)).min(0.1 * near);
    let mut halvings = 0;
    while !same(h) {
        halvings += 1;
        if halvings > HALVINGS {
            return None;
        }
        h *= 0.5;
    }
    // First and second differences of M along q at steps k: ∂M/∂q and ∂²M/∂q².
    let level = |mp: &M2, mm: &M2, k: f64| {
        let d1 = combine(mp, 0.5 / k, mm, -0.5 / k);
        let sum = combine(mp, 1.0, mm, 1.0);
        let d2 = combine(&sum, 1.0 / (k * k), &m0, -2.0 / (k * k));
        (d1, d2)
    };
    let coefficient = |d1: &M2, d2: &M2| {
        let w = solve_shifted(&m0, apply(d1, q));
        dot(left, apply(d2, q)) / 6.0 - 0.5 * dot(left, apply(d1, w))
    };
    let rich = |a: &M2, b: &M2| combine(a, 4.0 / 3.0, b, -1.0 / 3.0);
    let mut wide = level(&m(2.0 * h)?, &m(-2.0 * h)?, 2.0 * h);
    let mut last: Option<f64> = None;
    let mut best = None;
    for _ in 0..LEVELS {
        let narrow = level(&m(h)?, &m(-h)?, h);
        let c = coefficient(&rich(&narrow.0, &wide.0), &rich(&narrow.1, &wide.1));
        if !c.is_finite() {
            return None;
        }
        if let Some(prev) = last {
            let error = (c - prev).abs();
            let flip = Flip { coefficient: c, error, step: h };
            if error <= CONVERGED * c.abs() {
                return Some(flip);
            }
            // Past the best level round-off takes over: keep the smallest difference.
            if best.is_none_or(|b: Flip| error < b.error) {
                best = Some(flip);
            }
        }
        last = Some(c);
        wide = narrow;
        h *= 0.5;
    }
    best
}

/// Computes the flip coefficient of every point of a doubling curve (`curve.flip`), and
/// locates the degenerate period doublings between neighbours whose trusted signs differ: each
/// is inserted into the curve as a point and recorded in `codim2` (the indices of the curve's
/// points there and its `start` moved past it). Other curves get no coefficients.
pub fn degenerate_doublings(plane: &Plane, curve: &mut Curve, codim2: &mut Vec<Codim2>, step: f64) {
    if curve.condition != Condition::PeriodDoubling {
        curve.flip = vec![None; curve.points.len()];
        return;
    }
    let flips: Vec<Option<Flip>> = curve.points.iter().map(|p| flip_coefficient(plane, p, step)).collect();
    let signs: Vec<Option<bool>> =
        curve.points.iter().zip(&flips).map(|(p, f)| f.and_then(|f| f.sign(scale(p)))).collect();
    let mut found = Vec::new();
    for i in 0..curve.points.len().saturating_sub(1) {
        let (Some(sa), Some(sb)) = (signs[i], signs[i + 1]) else { continue };
        if sa == sb {
            continue;
        }
        let (a, b) = (&curve.points[i], &curve.points[i + 1]);
        let (Some(fa), Some(fb)) = (flips[i], flips[i + 1]) else { continue };
        if let Some(located) = locate_from(plane, (a, fa), (b, fb), step) {
            found.push((i + 1, located));
        }
    }
    curve.flip = flips.iter().map(|f| f.map(|f| f.coefficient)).collect();
    let second = plane.second.path();
    // From the last, so that each insertion moves only the points recorded after it.
    for (k, (p, flip, super_first)) in found.into_iter().rev() {
        for c in codim2.iter_mut().filter(|c| c.curves[0] == curve.id && c.at >= k) {
            c.at += 1;
        }
        if curve.start >= k {
            curve.start += 1;
        }
        let (a, b) = (&curve.points[k - 1], &curve.points[k]);
        let up = b.u[3] > a.u[3];
        let (from, to) = if super_first { ("super", "sub") } else { ("sub", "super") };
        let detail = format!(
            "the doubling turns from {from}critical to {to}critical towards {} {second} \
             (flip coefficient {:+.3e} to {:+.3e} across it)",
            if up { "increasing" } else { "decreasing" },
            flips[k - 1].map_or(f64::NAN, |f| f.coefficient),
            flips[k].map_or(f64::NAN, |f| f.coefficient),
        );
        curve.points.insert(k, p.clone());
        curve.flip.insert(k, Some(flip.coefficient));
        codim2.push(Codim2 {
            kind: Codim2Kind::DegeneratePeriodDoubling,
            curves: vec![curve.id],
            at: k,
            point: p,
            detail,
        });
    }
}

/// The sign change of the flip coefficient between `a` and `b`, neighbours on a doubling
/// curve, located on the arclength from `a` along its tangent with the difference step `step`:
/// the point on `b`'s side, its coefficient, and whether the doubling is supercritical on
/// `a`'s side. `None` if the corrector or the coefficient fails inside, or the bracket stalls.
pub fn locate(plane: &Plane, a: &CurvePoint, b: &CurvePoint, step: f64) -> Option<(CurvePoint, Flip, bool)> {
    let fa = flip_coefficient(plane, a, step)?;
    let fb = flip_coefficient(plane, b, step)?;
    locate_from(plane, (a, fa), (b, fb), step)
}

/// [`locate`] from the ends' coefficients, already computed at `step`.
fn locate_from(
    plane: &Plane,
    (a, fa): (&CurvePoint, Flip),
    (b, fb): (&CurvePoint, Flip),
    step: f64,
) -> Option<(CurvePoint, Flip, bool)> {
    let chord: [f64; 4] = std::array::from_fn(|k| b.u[k] - a.u[k]);
    // The walk stepped between the two along the tangent of one of them; either orientation
    // of `a`'s tangent gives the same predictor line, taken towards `b`.
    let sign = if dot4(a.tangent, chord) >= 0.0 { 1.0 } else { -1.0 };
    let t = a.tangent.map(|c| sign * c);
    let s = dot4(t, chord);
    if s <= 0.0 || dist4(a.u, b.u) == 0.0 {
        return None;
    }
    let value = |p: &(CurvePoint, Flip)| p.1.coefficient;
    let at = |m: f64| {
        let p = plane.step(Condition::PeriodDoubling, a, t, m).ok()?;
        let f = flip_coefficient(plane, &p, step)?;
        Some((p, f))
    };
    let sa = fa.coefficient > 0.0;
    let (lo, hi) = illinois(
        (&(a.clone(), fa), &(b.clone(), fb)),
        s,
        at,
        value,
        |p| (p.1.coefficient > 0.0) == sa,
        |lo, hi| (0..2).all(|k| (hi.0.u[2 + k] - lo.0.u[2 + k]).abs() < LAMBDA_TOL),
        |_| true,
    )?;
    // The bracket may stall where the coefficient's error decides its sign.
    if (0..2).any(|k| (hi.p.0.u[2 + k] - lo.p.0.u[2 + k]).abs() >= LAMBDA_TOL) {
        return None;
    }
    let (mut p, f) = hi.p;
    // The tangent oriented as `a`'s, like its neighbours'.
    p.tangent = p.tangent.map(|c| sign * c);
    Some((p, f, sa))
}

//! Following a branch in one direction: predictor along the tangent, Newton corrector, an
//! adaptive arclength step, and the special points between two points located on the way.

use crate::locate::{Kind, locate_on, outside};
use crate::point::{Failure, Point, correct};
use crate::problem::Problem;
use gearbif_analysis::periodic::OrbitError;
use serde::Serialize;

/// How a walk is stepped.
#[derive(Debug, Clone, Copy)]
pub struct Steps {
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    pub max_points: usize,
    pub range: [f64; 2],
    /// For a branch switched to at a period doubling: half its period. Such a branch that
    /// comes back to an orbit of half its period (another doubling) ends there
    /// ([`EndReason::Rejoined`], its last point the one before), since beyond it lie the same
    /// orbits shifted by half a period.
    pub half: Option<usize>,
}

/// Why a walk ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// It left the parameter range (its last point is on the bound).
    Range,
    /// Newton's corrector failed down to the smallest step.
    NewtonFailed,
    /// The orbit escaped, or its integration failed.
    Escaped,
    /// The Floquet multipliers could not be computed.
    MultipliersFailed,
    /// It reached `max_points`.
    MaxPoints,
    /// It came back to where it started: the branch is a closed curve.
    Closed,
    /// A switched branch came back to its parent, at another period doubling.
    Rejoined,
}

impl EndReason {
    pub fn as_str(self) -> &'static str {
        match self {
            EndReason::Range => "range",
            EndReason::NewtonFailed => "newton-failed",
            EndReason::Escaped => "escaped",
            EndReason::MultipliersFailed => "multipliers-failed",
            EndReason::MaxPoints => "max-points",
            EndReason::Closed => "closed",
            EndReason::Rejoined => "rejoined",
        }
    }
}

/// A special point met on a walk, at `points[at]`.
#[derive(Debug, Clone)]
pub struct Found {
    pub at: usize,
    pub kind: Kind,
}

/// The points of one direction, the first being the start.
#[derive(Debug, Clone)]
pub struct Walk {
    pub points: Vec<Point>,
    pub found: Vec<Found>,
    pub end: EndReason,
    /// Why the orbit could not be computed, when that ended the walk.
    pub why: Option<OrbitError>,
}

/// The end of a walk whose steps failed down to the smallest, from the last failure.
pub(crate) fn failed_end(last: Failure) -> (EndReason, Option<OrbitError>) {
    match last {
        Failure::Newton => (EndReason::NewtonFailed, None),
        Failure::Orbit(e @ OrbitError::Eigen { .. }) => (EndReason::MultipliersFailed, Some(e)),
        Failure::Orbit(e) => (EndReason::Escaped, Some(e)),
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

fn cosine(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The point at arclength `s` from `from` along `t`.
pub fn step_to(prob: &Problem, from: &Point, t: [f64; 3], s: f64) -> Result<Point, Failure> {
    let u = from.u();
    let pred = [u[0] + s * t[0], u[1] + s * t[1], u[2] + s * t[2]];
    correct(prob, from.period, pred, t)
}

/// The special points that lie between two neighbouring points.
pub fn changes(a: &Point, b: &Point, range: [f64; 2]) -> Vec<Kind> {
    let mut kinds = Vec::new();
    if (a.fold_test() > 0.0) != (b.fold_test() > 0.0) {
        kinds.push(Kind::Fold);
    }
    if (a.flip_test() > 0.0) != (b.flip_test() > 0.0) {
        kinds.push(Kind::PeriodDoubling);
    }
    for edge in 0..2 {
        if a.survey.crossings[edge] != b.survey.crossings[edge] {
            kinds.push(Kind::Grazing(edge));
        }
    }
    for i in 0..2 {
        if !outside(i, a.lambda, range) && outside(i, b.lambda, range) {
            kinds.push(Kind::Range(i));
        }
    }
    kinds
}

/// The strobe point of `start`'s orbit (a cyclic shift by a multiple of the base period) that
/// `p` is back at, within `tol`.
fn closes(prob: &Problem, start: &Point, p: &Point, tol: f64) -> Option<usize> {
    let m = prob.base_period.max(1);
    (0..start.period).step_by(m).find(|&k| {
        let q = start.survey.points[k];
        dist([q[0], q[1], start.lambda], p.u()) < tol
    })
}

/// Whether a step is one the branch can be trusted to have taken: the tangent turns by less
/// than `acos 0.9`, and the chord from `a` to `b` runs along both tangents (a corrector that
/// jumped across a turning point onto the branch's other leg, or onto another branch, lands
/// beside the predictor, not ahead of it).
fn trusted(a: &Point, b: &Point, t: [f64; 3]) -> bool {
    let chord = sub(b.u(), a.u());
    let len = dist(b.u(), a.u()).max(f64::MIN_POSITIVE);
    let along = |v: [f64; 3]| cosine(chord, v) / len;
    cosine(b.tangent, t) > 0.9 && along(t) > 0.9 && along(b.tangent) > 0.9 && monotone(a, b, len)
}

/// Whether the parameter along the step can be monotone: the cubic Hermite interpolant of
/// `λ(σ)` from both ends' tangents and the chord keeps the sign of its slope when both ends'
/// slopes agree. A step across two turning points (an S too narrow in λ for the tangents to
/// turn much) leaves the slopes at both ends alike and the chord against them.
fn monotone(a: &Point, b: &Point, len: f64) -> bool {
    let (qa, qb, c) = (a.tangent[2] * len, b.tangent[2] * len, b.lambda - a.lambda);
    if qa * qb <= 0.0 {
        return true;
    }
    // q(u) = qa + k1 u + k2 u² is λ' on u ∈ [0, 1], with q(0) = qa, q(1) = qb, ∫q = c.
    let (k1, k2) = (6.0 * c - 4.0 * qa - 2.0 * qb, 3.0 * qa + 3.0 * qb - 6.0 * c);
    let vertex = if k2 != 0.0 { -k1 / (2.0 * k2) } else { -1.0 };
    let q = if (0.0..=1.0).contains(&vertex) { qa + k1 * vertex + k2 * vertex * vertex } else { qa };
    q * qa > 0.0
}

/// A special point on a range bound: a located point whose parameter is this close to the
/// bound it lies beyond is the branch's last point, not dropped with what lies outside.
pub const ON_BOUND: f64 = 1e-9;

/// What a step does to a doubled branch's split `F^h(y) − y` ([`Point::split`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Split {
    /// It stays away from zero, or comes down towards it as the last step said it would.
    Keeps,
    /// On the way back to an orbit of half the period it flips, collapses or comes within
    /// [`REJOIN_SPLIT`] of zero: the branch rejoins that orbit (its last point the current one).
    Rejoins,
    /// It collapses or flips where the branch was not heading for zero: the corrector fell onto
    /// the parent (whose split is zero), or onto the branch's mirror across its own doubling.
    Refused,
}

fn norm2(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// A doubled branch heading for zero split is at its rejoin once its split is below this share
/// of its largest: closer to the doubling, `[M − I | ∂F/∂λ]` of the doubled orbit loses rank
/// (the two branches cross there), and a point corrected at the split `δ` is off the branch by
/// about `1e-9/δ` (3.5e-6 in λ at δ = 1e-3 on the period-6 branch of the period-3 isola).
pub const REJOIN_SPLIT: f64 = 0.02;

/// How the step from the last of `points` to `next` changes the split of a doubled branch
/// (`half` its half period; `widest` the largest split so far). A doubled branch meets an orbit
/// of half its period only at a doubling, where its split passes through zero along the
/// arclength; so a step may shrink the split by more than a factor 4, flip it or take it below
/// [`REJOIN_SPLIT`] of its largest only where the split's linear extrapolation from the last
/// step heads for zero, and then only on the way back (below half its largest: a step across
/// the tight parabola next to its own doubling flips the split too, onto its mirror). The first
/// step of a walk has no last step: it starts away from its doubling ([`crate::branches`]), so
/// it may not.
fn split_step(points: &[Point], next: &Point, half: usize, widest: f64) -> Split {
    let cur = points.last().expect("a walk has its start");
    let (a, b) = (cur.split(half), next.split(half));
    let (na, nb) = (norm2(a), norm2(b));
    let heading = points.len() >= 2 && {
        let before = &points[points.len() - 2];
        let a0 = before.split(half);
        let r = dist(cur.u(), next.u()) / dist(before.u(), cur.u()).max(f64::MIN_POSITIVE);
        let pred = [a[0] + r * (a[0] - a0[0]), a[1] + r * (a[1] - a0[1])];
        pred[0] * a[0] + pred[1] * a[1] < 0.0 || norm2(pred) < 0.5 * na
    };
    let flipped = a[0] * b[0] + a[1] * b[1] < 0.0;
    let collapsed = flipped || nb < 0.25 * na;
    match (collapsed, heading) {
        (false, true) if nb < REJOIN_SPLIT * widest && na <= 0.5 * widest => Split::Rejoins,
        (false, _) => Split::Keeps,
        (true, true) if na <= 0.5 * widest => Split::Rejoins,
        (true, _) => Split::Refused,
    }
}

/// Whether `p`, located inside the step from `a` to `b`, lies between its ends: on an arc whose
/// tangent turns by less than `acos 0.9` no point is farther from either end than the other
/// end is; and on a doubled branch (`half`) its split is not collapsed below both ends'.
fn between(a: &Point, b: &Point, p: &Point, half: Option<usize>) -> bool {
    let len = dist(a.u(), b.u()) * (1.0 + 1e-9) + 1e-12;
    let inside = dist(a.u(), p.u()) <= len && dist(b.u(), p.u()) <= len;
    inside && half.is_none_or(|h| norm2(p.split(h)) >= 0.25 * norm2(a.split(h)).min(norm2(b.split(h))))
}

/// Each change of `kinds` in the step from `a` to `b` (at arclength `s` along `t`), located
/// with every iterate between the step's ends ([`between`]), in arclength order; `None` if any
/// of them cannot be: no sign change of a test function is skipped.
fn locate_all(
    prob: &Problem,
    (a, b): (&Point, &Point),
    t: [f64; 3],
    s: f64,
    kinds: &[Kind],
    steps: &Steps,
) -> Option<Vec<(f64, Kind, Point)>> {
    let at = |m: f64| step_to(prob, a, t, m).ok().filter(|p| between(a, b, p, steps.half));
    let mut located = kinds
        .iter()
        .map(|&k| locate_on(at, (a, b), s, k, steps.range).map(|(sigma, p)| (sigma, k, p)))
        .collect::<Option<Vec<_>>>()?;
    located.sort_by(|x, y| x.0.total_cmp(&y.0));
    Some(located)
}

/// Follows the branch from `start` along `direction · start.tangent`.
pub fn walk(prob: &Problem, start: Point, direction: f64, steps: &Steps) -> Walk {
    let mut t = start.tangent.map(|c| c * direction);
    let mut points = vec![start];
    let mut found = Vec::new();
    let mut s = steps.step;
    let mut travelled = 0.0;
    let mut widest = steps.half.map_or(0.0, |h| norm2(points[0].split(h)));
    let mut last_failure = Failure::Newton;
    let mut why = None;
    let end = loop {
        if points.len() >= steps.max_points {
            break EndReason::MaxPoints;
        }
        let cur = points.last().expect("a walk has its start");
        let next = match step_to(prob, cur, t, s) {
            // Refuse a step that turns the branch sharply or skips a whole crossing pattern:
            // it may have jumped to another branch, or hide two special points in one step.
            Ok(p) if trusted(cur, &p, t) && (s_ok(cur, &p) || s < 4.0 * steps.min_step) => Some(p),
            Ok(_) => None,
            Err(f) => {
                last_failure = f;
                None
            }
        };
        // A doubled branch keeps its split away from zero until it rejoins (see `split_step`).
        let split = match (&next, steps.half) {
            (Some(p), Some(h)) => split_step(&points, p, h, widest),
            _ => Split::Keeps,
        };
        if split == Split::Rejoins {
            break EndReason::Rejoined;
        }
        let (Some(next), Split::Keeps) = (next, split) else {
            s *= 0.5;
            if s < steps.min_step {
                let (end, reason) = failed_end(last_failure);
                why = reason;
                break end;
            }
            continue;
        };
        if let Some(h) = steps.half {
            widest = widest.max(norm2(next.split(h)));
        }
        let cur = points.last().expect("a walk has its start");
        let kinds = changes(cur, &next, steps.range);
        if kinds.is_empty() {
            travelled += dist(cur.u(), next.u());
            let iterations = next.newton_iterations.max(1) as f64;
            t = next.tangent;
            points.push(next);
            s = (s * (3.0 / iterations).clamp(0.5, 1.5)).clamp(steps.min_step, steps.max_step);
            let p = points.last().expect("just pushed");
            if travelled > 20.0 * s
                && let Some(k) = closes(prob, &points[0], p, s)
            {
                close(prob, &mut points, &mut found, k, steps);
                break EndReason::Closed;
            }
            continue;
        }
        // Locate every change in the step and go on from the first; where one cannot be
        // located (the corrector failed inside the step, or left it), take a smaller step.
        let Some(located) = locate_all(prob, (cur, &next), t, s, &kinds, steps) else {
            s *= 0.5;
            if s < steps.min_step {
                break EndReason::NewtonFailed;
            }
            continue;
        };
        let (sigma, kind, point) = located[0].clone();
        let Kind::Range(i) = kind else {
            travelled += sigma;
            t = point.tangent;
            points.push(point);
            found.push(Found { at: points.len() - 1, kind });
            continue;
        };
        // The range's end. Special points located on its bound (beyond it by the location's
        // own bracket) end the branch with it, the last of them its last point.
        let on_bound: Vec<_> = located[1..]
            .iter()
            .filter(|(_, k, p)| !matches!(k, Kind::Range(_)) && (p.lambda - steps.range[i]).abs() <= ON_BOUND)
            .collect();
        if on_bound.is_empty() && sigma > 0.0 {
            points.push(point);
        }
        for (_, k, p) in on_bound {
            points.push(p.clone());
            found.push(Found { at: points.len() - 1, kind: *k });
        }
        // A walk that starts on the bound and leaves the range at once ends at its start.
        found.push(Found { at: points.len() - 1, kind });
        break EndReason::Range;
    };
    Walk { points, found, end, why }
}

/// The last segment of a closed branch, from its last point back to its start (at the strobe
/// point `k` of the start's orbit): its special points are located like any other's, every
/// iterate between the segment's ends; where one cannot be, the segment is shortened to its
/// first half (a point corrected halfway, added to the branch) and tried again.
fn close(prob: &Problem, points: &mut Vec<Point>, found: &mut Vec<Found>, k: usize, steps: &Steps) {
    let first = if k == 0 { Ok(points[0].clone()) } else { crate::point::as_period(prob, &points[0], 1, k) };
    let Ok(first) = first else { return };
    let mut end = first.clone();
    for _ in 0..64 {
        let cur = points.last().expect("a walk has its start");
        let s = dist(cur.u(), end.u());
        let t = cur.tangent;
        let kinds = changes(cur, &end, steps.range);
        if kinds.is_empty() {
            if dist(end.u(), first.u()) == 0.0 {
                return;
            }
            // The first half had nothing: go on from its end to the start.
            points.push(end);
            end = first.clone();
            continue;
        }
        match locate_all(prob, (cur, &end), t, s, &kinds, steps) {
            Some(located) => {
                let (_, kind, point) = located[0].clone();
                points.push(point);
                found.push(Found { at: points.len() - 1, kind });
                end = first.clone();
            }
            None => match step_to(prob, cur, t, 0.5 * s) {
                Ok(mid) if between(cur, &end, &mid, steps.half) => end = mid,
                _ => return,
            },
        }
    }
}

/// A step keeps each edge's crossing count or changes it by one grazing (two crossings).
fn s_ok(a: &Point, b: &Point) -> bool {
    (0..2).all(|e| a.survey.crossings[e].abs_diff(b.survey.crossings[e]) <= 2)
}

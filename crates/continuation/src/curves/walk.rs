//! Following a curve of special points in one direction: predictor along the tangent of the
//! defining system, its Newton corrector, the arclength step control of the one-parameter walk
//! (`crate::walk`), and the codimension-two points met on the way, each located on the
//! arclength by Illinois (those on a grazing then solved for on the side where the orbit does
//! not cross the edge), the curve going on through a change of its contact structure.

use super::system::{CurvePoint, Fourth, Plane, dist4, dot4, edge_acceleration};
use super::{Codim2Kind, Condition};
use crate::locate::illinois;
use crate::point::Failure;
use crate::walk::failed_end;
use gearbif_analysis::periodic::OrbitError;

/// How a curve is stepped (the `[continuation]` step settings).
#[derive(Debug, Clone, Copy)]
pub struct CurveSteps {
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    pub max_points: usize,
}

/// Why one direction of a curve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum CurveEnd {
    /// It left the range of parameter `k` (0: the first, 1: the second) at its low (0) or high
    /// (1) end; its last point is on that bound.
    Range {
        parameter: usize,
        end: usize,
    },
    /// The orbit's contact structure changed (a crossing count of `edge` changed): a fold or
    /// doubling curve ends at the grazing, located there (a codimension-two point).
    Grazing {
        edge: usize,
    },
    /// A grazing curve's extremum on `edge` turned into an inflection (`x'' = 0` there): the
    /// curve ends at that `grazing-end`, located.
    GrazingEnd {
        edge: usize,
    },
    /// Newton's corrector failed down to the smallest step, or the orbit could not be
    /// computed (the reason, and why).
    Failed {
        reason: &'static str,
        why: Option<OrbitError>,
    },
    MaxPoints,
    /// A sign change of a test function (a codimension-two point of `kind`) inside the step
    /// could not be located, down to the smallest step.
    Unlocated {
        kind: Codim2Kind,
    },
    /// It came back to its first point: the curve is closed.
    Closed,
}

/// A codimension-two point met on a walk, at `points[at]`.
#[derive(Debug, Clone)]
pub struct Met {
    pub at: usize,
    pub kind: Codim2Kind,
    pub detail: String,
}

/// One direction of a curve, from its start.
#[derive(Debug, Clone)]
pub struct CurveWalk {
    pub points: Vec<CurvePoint>,
    pub met: Vec<Met>,
    pub end: CurveEnd,
}

/// The parameter ranges are this much wider for a point on the bound (round-off).
const ON_BOUND: f64 = 1e-12;

/// A located codimension-two point is within this of its neighbour in both parameters.
pub const LAMBDA_TOL: f64 = 1e-10;

fn flank(edge: usize) -> &'static str {
    if edge == 0 { "drive flank (x = 0)" } else { "back flank (x = -eta)" }
}

/// The first parameter bound `u` lies beyond: `(parameter, end, bound)`.
fn outside(ranges: &[[f64; 2]; 2], u: [f64; 4]) -> Option<(usize, usize, f64)> {
    for (k, r) in ranges.iter().enumerate() {
        let w = ON_BOUND * (1.0 + r[0].abs().max(r[1].abs()));
        if u[2 + k] < r[0] - w {
            return Some((k, 0, r[0]));
        }
        if u[2 + k] > r[1] + w {
            return Some((k, 1, r[1]));
        }
    }
    None
}

/// Whether the step from `a` to `b` (predicted along `t`) can be trusted to have stayed on the
/// curve: the tangent turns by less than `acos 0.9` and the chord runs along both tangents.
fn trusted(a: &CurvePoint, b: &CurvePoint, t: [f64; 4]) -> bool {
    let len = dist4(a.u, b.u).max(f64::MIN_POSITIVE);
    let chord: [f64; 4] = std::array::from_fn(|k| (b.u[k] - a.u[k]) / len);
    dot4(b.tangent, t) > 0.9 && dot4(chord, t) > 0.9 && dot4(chord, b.tangent) > 0.9
}

/// The edges whose crossing count differs between `a` and `b` and whose grazing is a
/// codimension-two point of a curve of `cond`: any edge for a fold or doubling curve (its
/// orbit's contact structure changed); for a grazing curve the other edge only (its own edge's
/// count is that of an orbit touching it).
fn structure_changes(cond: Condition, a: &CurvePoint, b: &CurvePoint) -> Vec<usize> {
    (0..2)
        .filter(|&e| a.survey.crossings[e] != b.survey.crossings[e])
        .filter(|&e| cond != Condition::Grazing(e))
        .collect()
}

/// The change between `a` and `b` located on the arclength: Illinois on `value`, bracketed by
/// `same_side` (true on `a`'s side), until the bracket is `width` narrow in both parameters
/// and the point on `b`'s side `arrived`. Returns both ends of the bracket (arclength, point),
/// or `None` if the corrector failed inside the step or the far end never arrived.
#[allow(clippy::too_many_arguments)]
fn bracket(
    plane: &Plane,
    cond: Condition,
    (a, b): (&CurvePoint, &CurvePoint),
    t: [f64; 4],
    s: f64,
    width: f64,
    value: impl Fn(&CurvePoint) -> f64,
    same_side: impl Fn(&CurvePoint) -> bool,
    arrived: impl Fn(&CurvePoint) -> bool,
) -> Option<((f64, CurvePoint), (f64, CurvePoint))> {
    let (lo, hi) = illinois(
        (a, b),
        s,
        |m| plane.step(cond, a, t, m).ok(),
        value,
        same_side,
        |lo, hi| (0..2).all(|k| (hi.u[2 + k] - lo.u[2 + k]).abs() < width) && arrived(hi),
        |_| true,
    )?;
    arrived(&hi.p).then_some(((lo.s, lo.p), (hi.s, hi.p)))
}

/// A located point this close to the start of its step (relative to the state's scale) is the
/// start itself.
const SAME_STATE: f64 = 1e-9;

/// Illinois brackets a point next to a grazing only this narrowly: the point itself is then
/// solved for on the side where the orbit does not cross the edge.
const BRACKET: f64 = 1e-7;

/// Whether `q` lies inside the step from `a` to `b`: ahead of `a` along `t`, and no further
/// from either end than the step is long (with room for the curve's bend).
fn inside_step(a: &CurvePoint, b: &CurvePoint, t: [f64; 4], q: &CurvePoint) -> bool {
    let len = dist4(a.u, b.u);
    let ahead = dot4(std::array::from_fn(|k| q.u[k] - a.u[k]), t);
    ahead >= -1e-9 * (1.0 + len) && dist4(q.u, a.u) <= 1.5 * len + 1e-9 && dist4(q.u, b.u) <= 1.5 * len + 1e-9
}

/// The codimension-two point where the curve of `cond` meets the grazing of `edge`, solved for
/// from `guess` on the side where the orbit does not cross the edge (where the map is
/// smooth): the fixed point, the curve's condition and the margin together (four equations in
/// four unknowns, [`Plane::solve`]).
///
/// From the side where the orbit crosses the edge the square-root term can throw Newton's
/// iteration off (a fold or doubling curve there meets the grazing tangentially, its margin
/// going like the square of the distance). Then the point is found on the grazing curve
/// instead: from the grazing point in the plane through `guess` across `t`, a short walk of
/// that curve (smooth, its orbit touching the edge) to where the fold or doubling test changes
/// sign, located as on any grazing curve.
fn solve_on_grazing(
    plane: &Plane,
    cond: Condition,
    guess: &CurvePoint,
    t: [f64; 4],
    edge: usize,
    steps: &CurveSteps,
) -> Vec<CurvePoint> {
    let graze = Condition::Grazing(edge);
    let solved = plane.solve(cond, guess.period, guess.u, Fourth::Condition(graze), t);
    if let Ok(q) = solved {
        return vec![q];
    }
    if matches!(cond, Condition::Grazing(_)) || guess.survey.margins[edge] >= 0.0 {
        return Vec::new();
    }
    let Ok(on) = plane.correct(graze, guess.period, guess.u, t, t) else { return Vec::new() };
    let reach = steps.max_step;
    let short = CurveSteps {
        step: steps.step.min(reach / 8.0).max(steps.min_step),
        min_step: steps.min_step,
        max_step: (reach / 8.0).max(steps.min_step),
        max_points: 64,
    };
    let kind = grazing_kind(cond);
    let along = walk(plane, graze, on, 1.0, &short);
    along.met.iter().filter(|m| m.kind == kind).map(|m| along.points[m.at].clone()).collect()
}

/// The point `q` of a curve of `other`, a codimension-two point where it meets `cond`, as a
/// point of the curve of `cond`: its tangent and Jacobian those of that curve (from the smooth
/// side), its condition that curve's.
fn as_point_of(
    plane: &Plane,
    cond: Condition,
    other: Condition,
    q: CurvePoint,
    t: [f64; 4],
) -> Option<CurvePoint> {
    let (tangent, jacobian) = plane.tangent_of(cond, other, &q, t).ok()?;
    let condition = match cond {
        Condition::Grazing(e) => q.survey.margins[e],
        Condition::Fold => q.fold_test(),
        Condition::PeriodDoubling => q.flip_test(),
    };
    Some(CurvePoint { tangent, jacobian, condition, ..q })
}

/// The grazing of `edge` between `a` and `b` (its crossing count changes): the bracket by
/// Illinois on the margin, then the point solved for from the bracket's end where the orbit
/// does not cross the edge. `None` if it could not be found inside the step.
fn locate_grazing(
    plane: &Plane,
    cond: Condition,
    (a, b): (&CurvePoint, &CurvePoint),
    t: [f64; 4],
    s: f64,
    edge: usize,
    steps: &CurveSteps,
) -> Option<CurvePoint> {
    let crossings = a.survey.crossings[edge];
    let mut guesses = Vec::new();
    if let Some(((_, lo), (_, hi))) = bracket(
        plane,
        cond,
        (a, b),
        t,
        s,
        BRACKET,
        |p| p.survey.margins[edge],
        |p| p.survey.crossings[edge] == crossings,
        |_| true,
    ) {
        guesses.push(if lo.survey.margins[edge] > 0.0 { lo } else { hi });
    }
    guesses.extend([a, b].into_iter().filter(|p| p.survey.margins[edge] > 0.0).cloned());
    guesses
        .iter()
        .flat_map(|g| solve_on_grazing(plane, cond, g, t, edge, steps))
        .find(|q| inside_step(a, b, t, q))
}

/// A test function of a curve point.
type TestFn = fn(&CurvePoint) -> f64;

/// A sign change of a test function inside a step that could not be located: the step is
/// refused and halved.
#[derive(Debug, Clone, Copy)]
struct Unlocated(Codim2Kind);

/// The codimension-two points inside a step of a curve of `cond` that do not end it: on a
/// grazing curve, a fold or doubling (its multiplier through ±1); on a fold curve, a cusp (the
/// curve's direction in the parameter plane reverses: its tangent there lies in the state
/// space alone). Each is located; the first along the step is returned. A fold or doubling on
/// a grazing curve is bracketed by Illinois and then solved for on the side of the edge where
/// the orbit does not cross it ([`Plane::solve`]): on the grazing curve itself the orbit lies
/// on either side of the edge by round-off, and on the crossing side the multipliers carry a
/// term in the square root of the depth. A sign change that cannot be located is
/// [`Unlocated`]: the walk refuses the step.
fn inner_event(
    plane: &Plane,
    cond: Condition,
    (a, b): (&CurvePoint, &CurvePoint),
    t: [f64; 4],
    s: f64,
) -> Result<Option<(f64, CurvePoint, Codim2Kind, String)>, Unlocated> {
    let mut found: Vec<(f64, CurvePoint, Codim2Kind, String)> = Vec::new();
    if let Condition::Grazing(e) = cond {
        let tests: [(Condition, Codim2Kind, TestFn, &str); 2] = [
            (Condition::Fold, Codim2Kind::FoldGrazing, CurvePoint::fold_test, "a fold"),
            (
                Condition::PeriodDoubling,
                Codim2Kind::PeriodDoublingGrazing,
                CurvePoint::flip_test,
                "a period doubling",
            ),
        ];
        for (other, kind, test, what) in tests {
            let sign = |p: &CurvePoint| test(p) > 0.0;
            if sign(a) == sign(b) {
                continue;
            }
            let s_a = sign(a);
            let mut guesses = Vec::new();
            if let Some(((_, lo), (_, hi))) =
                bracket(plane, cond, (a, b), t, s, BRACKET, test, |p| sign(p) == s_a, |_| true)
            {
                guesses.extend([hi, lo]);
            }
            guesses.extend([a.clone(), b.clone()]);
            let located = guesses.iter().find_map(|g| {
                let q = plane.solve(other, g.period, g.u, Fourth::Condition(cond), t).ok()?;
                let q = as_point_of(plane, cond, other, q, t)?;
                inside_step(a, b, t, &q).then_some(q)
            });
            let Some(q) = located else { return Err(Unlocated(kind)) };
            // The point the walk stands on (just located: its test function is at its zero,
            // of either sign, and changes sign again on the next step) is not met twice.
            if dist4(q.u, a.u) <= SAME_STATE * (1.0 + a.u.iter().fold(0.0, |m: f64, c| m.max(c.abs()))) {
                continue;
            }
            let m = dot4(std::array::from_fn(|k| q.u[k] - a.u[k]), t).max(0.0);
            found.push((m, q, kind, format!("{what} at the grazing of the {}", flank(e))));
        }
    }
    if cond == Condition::Fold {
        let pa = a.plane_tangent();
        let along = |p: &CurvePoint| {
            let q = p.plane_tangent();
            pa[0] * q[0] + pa[1] * q[1]
        };
        if along(b) < 0.0 {
            let Some((_, (m, p))) =
                bracket(plane, cond, (a, b), t, s, LAMBDA_TOL, along, |p| along(p) > 0.0, |_| true)
            else {
                return Err(Unlocated(Codim2Kind::Cusp));
            };
            let q = p.plane_tangent();
            found.push((
                m,
                p.clone(),
                Codim2Kind::Cusp,
                format!(
                    "the fold curve's direction in the parameter plane reverses (|dλ/ds| = {:.1e} there)",
                    q[0].hypot(q[1])
                ),
            ));
        }
    }
    Ok(found.into_iter().min_by(|x, y| x.0.total_cmp(&y.0)))
}

/// The strobe point of `start`'s orbit (a cyclic shift by a multiple of the base period) that
/// `p` is back at, within `tol`.
fn closes(plane: &Plane, start: &CurvePoint, p: &CurvePoint, tol: f64) -> bool {
    let m = plane.problem.base_period.max(1);
    (0..start.period).step_by(m).any(|k| {
        let q = start.survey.points[k];
        dist4([q[0], q[1], start.u[2], start.u[3]], p.u) < tol
    })
}

/// The codimension-two point where a curve of `cond` ends at a grazing.
fn grazing_kind(cond: Condition) -> Codim2Kind {
    match cond {
        Condition::Fold => Codim2Kind::FoldGrazing,
        Condition::PeriodDoubling => Codim2Kind::PeriodDoublingGrazing,
        Condition::Grazing(_) => Codim2Kind::DoubleGrazing,
    }
}

fn grazing_detail(cond: Condition, edge: usize) -> String {
    format!("the {} curve meets a grazing of the {}", cond.as_str(), flank(edge))
}

/// Steps this many in a row, tiny and next to a grazing that could not be solved for, end a
/// curve: it creeps towards the grazing (`grazing-not-reached`).
const MAX_CREEP: usize = 200;

/// A margin this small (relative to `1 + η`) says the orbit is next to a grazing.
const NEAR_GRAZING: f64 = 0.02;

/// The edge nearest a grazing among those whose grazing ends a curve of `cond`, if it is near.
fn near_grazing(plane: &Plane, cond: Condition, p: &CurvePoint) -> Option<usize> {
    let eta = plane.params(p.lambdas()).eta;
    (0..2)
        .filter(|&e| cond != Condition::Grazing(e))
        .filter(|&e| p.survey.margins[e].abs() < NEAR_GRAZING * (1.0 + eta))
        .min_by(|&a, &b| p.survey.margins[a].abs().total_cmp(&p.survey.margins[b].abs()))
}

/// The grazing of `edge` ahead of `cur` on the curve, solved for directly
/// ([`solve_on_grazing`]). Next to a grazing the monodromy matrix has a square-root term in
/// the distance to it, so the curve's tangent turns ever faster and the steps shrink with the
/// distance: the walk creeps towards the grazing. Taken only ahead along `t` and within
/// `max_step`.
fn grazing_ahead(
    plane: &Plane,
    cond: Condition,
    cur: &CurvePoint,
    t: [f64; 4],
    edge: usize,
    steps: &CurveSteps,
) -> Option<CurvePoint> {
    solve_on_grazing(plane, cond, cur, t, edge, steps).into_iter().find(|q| {
        let ahead = dot4(std::array::from_fn(|k| q.u[k] - cur.u[k]), t) > 0.0;
        ahead && dist4(q.u, cur.u) < steps.max_step && outside(&plane.ranges, q.u).is_none()
    })
}

/// The first step of a curve of `cond` beyond `p`, the codimension-two point where it meets the
/// grazing of `edge` (solved for on the side where the orbit does not cross the edge), reached
/// from `cur`: the curve goes on with the other contact structure. Returns the direction out of
/// `p`, the step and the point it gives.
///
/// Into the side where the orbit does not cross the edge the map is smooth and the curve leaves
/// along its tangent there ([`Plane::solve`]'s one-sided one). Into the side where it crosses,
/// a fold or doubling condition has a term in the square root of the depth, so the curve leaves
/// tangent to the grazing curve (its depth grows like the square of the distance): the step is
/// predicted along the grazing curve's tangent. A grazing curve meeting the other edge is C¹
/// there (the margin carries the square root only in its derivative) and goes on along its
/// tangent. Each direction is tried both ways; a step is taken where the orbit lands on the
/// other contact structure with a chord along the direction, halved down to `min_step`.
fn beyond(
    plane: &Plane,
    cond: Condition,
    p: &CurvePoint,
    cur: &CurvePoint,
    t: [f64; 4],
    edge: usize,
    steps: &CurveSteps,
) -> Option<([f64; 4], f64, CurvePoint)> {
    let here = p.survey.crossings[edge];
    let into_crossing = cur.survey.crossings[edge] == here;
    // The grazing curve's tangent first into the crossing side, the smooth side's own tangent
    // first out of it; then the other, and the direction the curve came in along.
    let mut directions = Vec::new();
    let grazing = plane.tangent_of(Condition::Grazing(edge), cond, p, t).ok().map(|g| g.0);
    if into_crossing && !matches!(cond, Condition::Grazing(_)) {
        directions.extend(grazing);
        directions.push(p.tangent);
    } else {
        directions.push(p.tangent);
        directions.extend(grazing);
    }
    directions.push(t);
    let mut h = steps.step.clamp(steps.min_step, steps.max_step);
    let smallest = (h / 64.0).max(steps.min_step);
    while h >= smallest {
        for d in &directions {
            let first = if dot4(*d, t) >= 0.0 { 1.0 } else { -1.0 };
            for sign in [first, -first] {
                let d = d.map(|c| sign * c);
                let Ok(q) = plane.step(cond, p, d, h) else { continue };
                let len = dist4(q.u, p.u).max(f64::MIN_POSITIVE);
                let chord: [f64; 4] = std::array::from_fn(|k| (q.u[k] - p.u[k]) / len);
                let other = 1 - edge;
                let side = (q.survey.crossings[edge] != here) == into_crossing
                    && (cond == Condition::Grazing(other)
                        || q.survey.crossings[other] == p.survey.crossings[other]);
                // The point is on the curve through `p` if the chord runs along its tangent
                // (the tangent at `p` itself, from one-sided differences, can be tens of
                // degrees off next to the edge): the curve leaves `p` along the chord.
                if side && dot4(chord, q.tangent).abs() > 0.9 {
                    let mut q = q;
                    if dot4(chord, q.tangent) < 0.0 {
                        q.tangent = q.tangent.map(|c| -c);
                    }
                    return Some((chord, h, q));
                }
            }
        }
        h *= 0.5;
    }
    None
}

/// The load at a grazing curve's extremum on `edge`, relative to its largest value: `x''` there
/// over `(|B0| + |B1|)/ω²`. Positive at a minimum, negative at a maximum; it vanishes where the
/// extremum turns into an inflection and the curve ends.
fn edge_load(plane: &Plane, p: &CurvePoint, edge: usize) -> f64 {
    let m = plane.params(p.lambdas());
    let scale = (m.b0.abs() + m.b1.abs()) / (m.omega * m.omega);
    edge_acceleration(&m, p.survey.extremum_times[edge]) / scale
}

/// A grazing end is tried where the relative load at the extremum is below this.
const NEAR_END: f64 = 0.1;

/// The end of the grazing curve of `edge` near `from` (the curve point whose extremum is
/// nearest to turning), solved for directly; taken if it lies within `reach` of `from` and
/// inside the ranges.
fn grazing_end_near(
    plane: &Plane,
    from: &CurvePoint,
    edge: usize,
    t: [f64; 4],
    reach: f64,
) -> Option<(CurvePoint, String)> {
    let tau = from.survey.extremum_times[edge];
    let end = plane.grazing_end(from.period, edge, from.u, tau, t).ok()?;
    let q = end.point;
    if dist4(q.u, from.u) > reach || outside(&plane.ranges, q.u).is_some() {
        return None;
    }
    let detail = format!(
        "the extremum the grazing curve follows turns into an inflection on the {} (x'' = 0 at tau = {:.9})",
        flank(edge),
        end.tau
    );
    Some((q, detail))
}

/// Follows the curve of `cond` from `start` along `direction · start.tangent`.
///
/// Every sign change of a test function inside a step is located or the step is refused and
/// halved (as the one-parameter walk does); one that cannot be located down to `min_step` ends
/// the curve ([`CurveEnd::Unlocated`]). A change of the contact structure is a codimension-two
/// point inside the curve, not its end: the curve goes on beyond it with the other piece
/// sequence ([`beyond`]).
pub fn walk(
    plane: &Plane,
    cond: Condition,
    start: CurvePoint,
    direction: f64,
    steps: &CurveSteps,
) -> CurveWalk {
    let mut t = start.tangent.map(|c| c * direction);
    // The start's tangent along this walk, so that the tests between it and the next point
    // (the cusp's direction in the parameter plane) compare like with like.
    let mut start = start;
    start.tangent = t;
    let mut points = vec![start];
    let mut met = Vec::new();
    let mut s = steps.step;
    let mut travelled = 0.0;
    let halve = |s: &mut f64, last: Failure| -> Option<CurveEnd> {
        *s *= 0.5;
        (*s < steps.min_step).then(|| {
            let (reason, why) = failed_end(last);
            CurveEnd::Failed { reason: reason.as_str(), why }
        })
    };
    let unlocated = |s: &mut f64, kind: Codim2Kind| -> Option<CurveEnd> {
        *s *= 0.5;
        (*s < steps.min_step).then_some(CurveEnd::Unlocated { kind })
    };
    let mut tried = f64::INFINITY;
    let mut tried_end = f64::INFINITY;
    let mut creeping = 0;
    // After a grazing passed: the edge, the index of its point, and the first step beyond it
    // (already corrected), whose change of that edge's crossings is the one just located.
    let mut leaving: Option<(usize, usize)> = None;
    let mut prepared: Option<CurvePoint> = None;
    // Passes a grazing of `edge` at the located point `q`: records it and prepares the first
    // step beyond, or says why the curve ends there.
    let pass = |points: &mut Vec<CurvePoint>,
                met: &mut Vec<Met>,
                cur: &CurvePoint,
                t: &mut [f64; 4],
                s: &mut f64,
                mut q: CurvePoint,
                edge: usize|
     -> Result<(Option<(usize, usize)>, CurvePoint), CurveEnd> {
        let out = beyond(plane, cond, &q, cur, *t, edge, steps);
        if let Some((d, _, _)) = &out {
            q.tangent = *d;
        }
        points.push(q);
        let (kind, detail) = (grazing_kind(cond), grazing_detail(cond, edge));
        met.push(Met { at: points.len() - 1, kind, detail });
        match out {
            Some((d, h, first)) => {
                *t = d;
                *s = h;
                Ok((Some((edge, points.len() - 1)), first))
            }
            None => Err(CurveEnd::Failed { reason: "not-continued-past-grazing", why: None }),
        }
    };
    let end = loop {
        if points.len() >= steps.max_points {
            break CurveEnd::MaxPoints;
        }
        let cur = points.last().expect("a walk has its start").clone();
        let leaving_edge = leaving.filter(|&(_, at)| at == points.len() - 1).map(|(e, _)| e);
        // A step that turns sharply is refused, unless it crossed a grazing: next to one the
        // monodromy matrix has a square-root term in the distance to it, the curve's tangent
        // turns ever faster, and the walk would creep towards the grazing without reaching it.
        let next = match prepared.take() {
            Some(q) => Ok(q),
            None => match plane.step(cond, &cur, t, s) {
                Ok(p) if trusted(&cur, &p, t) || !structure_changes(cond, &cur, &p).is_empty() => Ok(p),
                Ok(_) => Err(Failure::Newton),
                Err(f) => Err(f),
            },
        };
        // A refused or small step next to a grazing: try the grazing itself, again only once
        // the margin has halved since the last try.
        let small = next.is_err() || s <= 1e-3 * steps.max_step;
        let near = near_grazing(plane, cond, &cur).filter(|&e| Some(e) != leaving_edge);
        creeping = if small && near.is_some() { creeping + 1 } else { 0 };
        if creeping > MAX_CREEP {
            break CurveEnd::Failed { reason: "grazing-not-reached", why: None };
        }
        if small && let Some(edge) = near {
            let margin = cur.survey.margins[edge].abs();
            if margin <= 0.5 * tried {
                tried = margin;
                if let Some(q) = grazing_ahead(plane, cond, &cur, t, edge, steps) {
                    match pass(&mut points, &mut met, &cur, &mut t, &mut s, q, edge) {
                        Ok((l, first)) => {
                            (leaving, prepared) = (l, Some(first));
                            (tried, creeping) = (f64::INFINITY, 0);
                            continue;
                        }
                        Err(end) => break end,
                    }
                }
            }
        }
        // A refused or small step of a grazing curve whose extremum is near turning into an
        // inflection: try the curve's end, again only once the load there has halved.
        if let Condition::Grazing(edge) = cond
            && small
        {
            let load = edge_load(plane, &cur, edge).abs();
            if load < NEAR_END && load <= 0.5 * tried_end {
                tried_end = load;
                if let Some((q, detail)) = grazing_end_near(plane, &cur, edge, t, steps.max_step)
                    && dot4(std::array::from_fn(|k| q.u[k] - cur.u[k]), t) > 0.0
                {
                    points.push(q);
                    met.push(Met { at: points.len() - 1, kind: Codim2Kind::GrazingEnd, detail });
                    break CurveEnd::GrazingEnd { edge };
                }
            }
        }
        let next = match next {
            Ok(p) => p,
            Err(f) => {
                if let Some(end) = halve(&mut s, f) {
                    break end;
                }
                continue;
            }
        };
        // The load at a grazing curve's extremum changes sign across the step: the step went
        // past the curve's end (a cusp in the state, where the grazing of a minimum turns into
        // that of the maximum it merged with) onto the other branch. The end is solved for from
        // the side nearer to it.
        if let Condition::Grazing(edge) = cond {
            let (la, lb) = (edge_load(plane, &cur, edge), edge_load(plane, &next, edge));
            if la * lb < 0.0 {
                let from = if la.abs() <= lb.abs() { &cur } else { &next };
                // Near the cusp the two branches lie close in the state, and the corrector can
                // step from one to the other short of the tip: the end may be further off than
                // the step.
                let reach = steps.max_step.max(2.0 * dist4(cur.u, next.u));
                if let Some((q, detail)) = grazing_end_near(plane, from, edge, t, reach) {
                    points.push(q);
                    met.push(Met { at: points.len() - 1, kind: Codim2Kind::GrazingEnd, detail });
                    break CurveEnd::GrazingEnd { edge };
                }
            }
        }
        // A change of the contact structure: the grazing is located and passed.
        let changed: Vec<usize> =
            structure_changes(cond, &cur, &next).into_iter().filter(|&e| Some(e) != leaving_edge).collect();
        if let Some(&edge) = changed.first() {
            match locate_grazing(plane, cond, (&cur, &next), t, s, edge, steps) {
                Some(q) if outside(&plane.ranges, q.u).is_none() => {
                    match pass(&mut points, &mut met, &cur, &mut t, &mut s, q, edge) {
                        Ok((l, first)) => {
                            (leaving, prepared) = (l, Some(first));
                            (tried, creeping) = (f64::INFINITY, 0);
                            continue;
                        }
                        Err(end) => break end,
                    }
                }
                // Beyond a bound: the curve ends on the bound first (below).
                Some(_) => {}
                None => {
                    if let Some(end) = unlocated(&mut s, grazing_kind(cond)) {
                        break end;
                    }
                    continue;
                }
            }
        }
        if let Some((k, side, bound)) = outside(&plane.ranges, next.u) {
            let f = (bound - cur.u[2 + k]) / (next.u[2 + k] - cur.u[2 + k]);
            let guess = std::array::from_fn(|i| cur.u[i] + f * (next.u[i] - cur.u[i]));
            match plane.pinned(cond, cur.period, guess, 2 + k, bound, t) {
                Ok(p) => {
                    points.push(p);
                    break CurveEnd::Range { parameter: k, end: side };
                }
                Err(f) => {
                    if let Some(end) = halve(&mut s, f) {
                        break end;
                    }
                    continue;
                }
            }
        }
        match inner_event(plane, cond, (&cur, &next), t, s) {
            Ok(Some((sigma, p, kind, detail))) => {
                travelled += sigma;
                t = p.tangent;
                points.push(p);
                met.push(Met { at: points.len() - 1, kind, detail });
                // Still on the first step out of a grazing: its change of crossings is that one.
                if let Some(edge) = leaving_edge {
                    leaving = Some((edge, points.len() - 1));
                }
                continue;
            }
            Ok(None) => {}
            Err(Unlocated(kind)) => {
                if let Some(end) = unlocated(&mut s, kind) {
                    break end;
                }
                continue;
            }
        }
        travelled += dist4(cur.u, next.u);
        let iterations = next.newton_iterations.max(1) as f64;
        t = next.tangent;
        points.push(next);
        s = (s * (3.0 / iterations).clamp(0.5, 1.5)).clamp(steps.min_step, steps.max_step);
        let p = points.last().expect("just pushed");
        if travelled > 20.0 * s && closes(plane, &points[0], p, s) {
            break CurveEnd::Closed;
        }
    };
    CurveWalk { points, met, end }
}

//! Curves of special points in two parameters (SPEC §11, `[continuation.curves]`): every fold,
//! period doubling and grazing located by the one-parameter run is continued in
//! `(λ1, λ2)`, both ways, on its own defining system ([`system`]), and the codimension-two
//! points met on the curves are located ([`walk`]).
//!
//! - Where a fold or doubling curve's orbit changes its contact structure (a crossing count of
//!   an edge changes) the grazing is located, on the side where the orbit does not cross the
//!   edge, as a `fold-grazing` or `period-doubling-grazing` point inside the curve, and the
//!   curve goes on beyond it with the new piece sequence (`walk::walk`). Every sign change of a
//!   test function is located or its step refused; one that cannot be located ends the curve.
//! - A grazing curve goes on through folds and doublings (its orbit keeps touching its edge);
//!   each is solved for on the smooth side, and where the other edge is touched too
//!   (`double-grazing`) it goes on as well. It ends where the extremum it follows turns into an
//!   inflection, `x'' = 0` on the edge (`grazing-end`, solved for directly:
//!   [`system::Plane::grazing_end`]).
//! - A fold curve whose direction in the parameter plane reverses passes a `cusp` (its tangent
//!   lies in the state space alone there: `dλ1/ds = dλ2/ds = 0`).
//! - Along a doubling curve the doubling's criticality is computed at every point, the
//!   coefficient `c` of its normal form `η ↦ −η + c η³` (`c > 0`: supercritical), and where it
//!   changes sign a `degenerate-period-doubling` point is located ([`criticality`]).
//! - A curve that leaves either parameter's range, or whose corrector fails, ends there: an
//!   `end` point, with why.
//! - Curves are independent once started: their walks run in parallel (rayon), each into its
//!   own slot, so the result does not depend on the thread count.
//!
//! Because `det M = exp(−(2ζ/ω)·2πp) < 1` on every orbit, the multipliers `(1, 1)`,
//! `(−1, −1)` and `(1, −1)` (whose products are 1, 1 and −1) cannot occur: no Bogdanov–Takens,
//! no 1:2 resonance, no fold–flip. Every curve point's `det M` is checked against it
//! ([`Curves::max_det_error`]).

pub mod criticality;
pub mod system;
pub mod tables;
pub mod walk;

use crate::branches::Continuation;
use crate::error::ContinuationError;
use crate::job::ContinuationJob;
use crate::parameter::Parameter;
use rayon::prelude::*;
pub use system::{Condition, CurvePoint, Plane};
use walk::{CurveEnd, CurveSteps, CurveWalk, Met};

/// The kinds of codimension-two point (`codim2_points.parquet`'s `kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codim2Kind {
    Cusp,
    DegeneratePeriodDoubling,
    FoldGrazing,
    PeriodDoublingGrazing,
    DoubleGrazing,
    GrazingEnd,
    End,
}

impl Codim2Kind {
    pub fn as_str(self) -> &'static str {
        match self {
            Codim2Kind::Cusp => "cusp",
            Codim2Kind::DegeneratePeriodDoubling => "degenerate-period-doubling",
            Codim2Kind::FoldGrazing => "fold-grazing",
            Codim2Kind::PeriodDoublingGrazing => "period-doubling-grazing",
            Codim2Kind::DoubleGrazing => "double-grazing",
            Codim2Kind::GrazingEnd => "grazing-end",
            Codim2Kind::End => "end",
        }
    }
}

/// A curve of special points: its points in order along it.
#[derive(Debug, Clone)]
pub struct Curve {
    pub id: u32,
    pub condition: Condition,
    pub period: usize,
    pub points: Vec<CurvePoint>,
    /// The index of the point it was started from (the special point of the one-parameter run).
    pub start: usize,
    /// The special point it grew from: `(branch_id, point)` of `special_points.parquet`.
    pub from: (u32, u32),
    /// How each end came about, `[first point's, last point's]`.
    pub ends: [CurveEnd; 2],
    /// On a doubling curve, the flip coefficient at each point (`None` next to a grazing,
    /// where the map is not smooth enough); all `None` on other curves.
    pub flip: Vec<Option<f64>>,
}

/// A codimension-two point: where it is, which curves meet there.
#[derive(Debug, Clone)]
pub struct Codim2 {
    pub kind: Codim2Kind,
    pub curves: Vec<u32>,
    /// The curve point it is: its index on the first curve in `curves`, and the point.
    pub at: usize,
    pub point: CurvePoint,
    pub detail: String,
}

/// Every curve and codimension-two point of a job.
#[derive(Debug, Clone)]
pub struct Curves {
    pub plane: Plane,
    pub curves: Vec<Curve>,
    pub codim2: Vec<Codim2>,
    /// Special points of the one-parameter run that lie on a curve already continued from
    /// another one: `(branch_id, point, curve_id)`.
    pub same_curve: Vec<(u32, u32, u32)>,
}

impl Curves {
    /// The largest `|det M − exp(−(2ζ/ω)·2πp)| / exp(−(2ζ/ω)·2πp)` over every curve point.
    pub fn max_det_error(&self) -> f64 {
        self.curves
            .iter()
            .flat_map(|c| &c.points)
            .map(|p| {
                let l = self.plane.liouville(p.lambdas(), p.period);
                (p.det() - l).abs() / l
            })
            .fold(0.0, f64::max)
    }
}

/// Two codimension-two points of one kind closer than this in both parameters are one.
pub const SAME_POINT: f64 = 1e-6;

/// The condition of a special point of the one-parameter run, if its kind is continued.
fn condition_of(kind: &str, p: &crate::Point, kinds: &[String]) -> Option<Condition> {
    let cond = match kind {
        "fold" => Condition::Fold,
        "period-doubling" => Condition::PeriodDoubling,
        "grazing" => {
            // The grazing edge is the one whose nearest extremum is on it.
            let m = p.survey.margins;
            Condition::Grazing(if m[0].abs() <= m[1].abs() { 0 } else { 1 })
        }
        _ => return None,
    };
    kinds.iter().any(|k| k == cond.as_str()).then_some(cond)
}

/// Whether the curve `c` passes through `q` (a point at the start's second parameter): one of
/// its segments brackets `λ2`, and the point corrected there with `λ2` pinned is `q`.
fn passes_through(plane: &Plane, c: &Curve, q: &CurvePoint) -> bool {
    let l2 = q.u[3];
    let scale = 1.0 + q.u[0].abs().max(q.u[1].abs());
    c.points.windows(2).any(|w| {
        let (a, b) = (&w[0], &w[1]);
        if (a.u[3] - l2) * (b.u[3] - l2) > 0.0 || a.u[3] == b.u[3] {
            return false;
        }
        let f = (l2 - a.u[3]) / (b.u[3] - a.u[3]);
        let guess: [f64; 4] = std::array::from_fn(|i| a.u[i] + f * (b.u[i] - a.u[i]));
        if (guess[2] - q.u[2]).abs() > 1e-2 * (1.0 + q.u[2].abs()) {
            return false;
        }
        let Ok(p) = plane.pinned(c.condition, c.period, guess, 3, l2, a.tangent) else { return false };
        (p.u[2] - q.u[2]).abs() < SAME_POINT
            && p.survey.points.iter().any(|s| (s[0] - q.u[0]).hypot(s[1] - q.u[1]) < 1e-5 * scale)
    })
}

/// The plane a job's curves live in, or `None` without `[continuation.curves]`.
pub fn plane(job: &ContinuationJob, c: &Continuation) -> Option<Plane> {
    let k = job.continuation.curves.as_ref()?;
    Some(Plane {
        problem: c.problem.clone(),
        second: Parameter::new(&k.parameter).expect("validated when the job was read"),
        ranges: [job.continuation.range, k.range],
    })
}

/// Continues the curves of every special point of the kinds `[continuation.curves]` asks for.
pub fn continue_curves(job: &ContinuationJob, c: &Continuation) -> Result<Option<Curves>, ContinuationError> {
    let Some(plane) = plane(job, c) else { return Ok(None) };
    let k = job.continuation.curves.as_ref().expect("the plane has curves");
    let cj = &job.continuation;
    let steps = CurveSteps {
        step: cj.step,
        min_step: cj.min_step,
        max_step: cj.max_step,
        max_points: cj.max_points as usize,
    };
    let l2 = plane.second.get(&plane.problem.base);
    // Each special point's start on its curve's system, then both walks of every curve, in
    // parallel: curves are independent once started, and each result goes to its own slot,
    // so nothing depends on the thread count.
    let starts: Vec<((u32, u32), Condition, CurvePoint)> = c
        .special
        .par_iter()
        .filter_map(|sp| {
            let p = &c.branches[sp.branch as usize].points[sp.point];
            if p.fold_limit.is_some() {
                return None;
            }
            let cond = condition_of(sp.kind, p, &k.kinds)?;
            let guess = [p.y[0], p.y[1], p.lambda, l2];
            let start = plane.pinned(cond, p.period, guess, 3, l2, [0.0, 0.0, 0.0, 1.0]).ok()?;
            Some(((sp.branch, sp.point as u32), cond, start))
        })
        .collect();
    let walked: Vec<(CurveWalk, CurveWalk)> = starts
        .par_iter()
        .map(|(_, cond, start)| {
            rayon::join(
                || walk::walk(&plane, *cond, start.clone(), 1.0, &steps),
                || walk::walk(&plane, *cond, start.clone(), -1.0, &steps),
            )
        })
        .collect();
    // In the special points' order, a start that lies on a curve kept already (the same kind
    // and period) is that curve: it is listed, not kept twice.
    let mut out = Curves { plane, curves: Vec::new(), codim2: Vec::new(), same_curve: Vec::new() };
    let mut found: Vec<Vec<Codim2>> = Vec::new();
    for ((from, cond, start), (plus, minus)) in starts.into_iter().zip(walked) {
        if let Some(same) = out.curves.iter().find(|c| {
            c.condition == cond && c.period == start.period && passes_through(&out.plane, c, &start)
        }) {
            out.same_curve.push((from.0, from.1, same.id));
            continue;
        }
        let minus = (plus.end != CurveEnd::Closed).then_some(minus);
        let (curve, codim2) = record(&out.plane, out.curves.len() as u32, cond, from, minus, plus);
        out.curves.push(curve);
        found.push(codim2);
    }
    let plane = &out.plane;
    out.curves.par_iter_mut().zip(found.par_iter_mut()).for_each(|(curve, codim2)| {
        criticality::degenerate_doublings(plane, curve, codim2, criticality::FLIP_STEP);
    });
    out.codim2 = found.into_iter().flatten().collect();
    merge_codim2(&mut out.codim2);
    Ok(Some(out))
}

/// Joins the two walks of a curve into one curve `id`, with its codimension-two points and ends.
fn record(
    plane: &Plane,
    id: u32,
    cond: Condition,
    from: (u32, u32),
    minus: Option<CurveWalk>,
    plus: CurveWalk,
) -> (Curve, Vec<Codim2>) {
    let mut points: Vec<CurvePoint> = Vec::new();
    let mut met: Vec<Met> = Vec::new();
    let first_end = match minus {
        Some(m) => {
            let l = m.points.len();
            points.extend(m.points[1..].iter().rev().cloned());
            met.extend(m.met.into_iter().map(|x| Met { at: l - 1 - x.at, ..x }));
            m.end
        }
        None => CurveEnd::Closed,
    };
    let start = points.len();
    met.extend(plus.met.into_iter().map(|x| Met { at: start + x.at, ..x }));
    points.extend(plus.points);
    let last = points.len() - 1;
    let period = points[start].period;
    let mut codim2 = Vec::new();
    for m in met {
        codim2.push(Codim2 {
            kind: m.kind,
            curves: vec![id],
            at: m.at,
            point: points[m.at].clone(),
            detail: m.detail,
        });
    }
    for (end, at) in [(&first_end, 0), (&plus.end, last)] {
        if let Some(detail) = end_detail(end, plane) {
            codim2.push(Codim2 {
                kind: Codim2Kind::End,
                curves: vec![id],
                at,
                point: points[at].clone(),
                detail,
            });
        }
    }
    let curve = Curve {
        id,
        condition: cond,
        period,
        points,
        start,
        from,
        ends: [first_end, plus.end],
        flip: Vec::new(),
    };
    (curve, codim2)
}

/// Why a curve ends, for an `end` row; `None` for the ends that are codimension-two points of
/// their own kind (a grazing) and for a closed curve.
pub fn end_detail(end: &CurveEnd, plane: &Plane) -> Option<String> {
    match end {
        CurveEnd::Range { parameter, end } => {
            let path = if *parameter == 0 { plane.problem.parameter.path() } else { plane.second.path() };
            Some(format!("range: leaves {path} at its {} end", if *end == 0 { "low" } else { "high" }))
        }
        CurveEnd::Failed { reason, why: Some(e) } => Some(format!("{reason}: {e}")),
        CurveEnd::Failed { reason, why: None } => Some(reason.to_string()),
        CurveEnd::MaxPoints => Some("max-points".to_string()),
        CurveEnd::Unlocated { kind } => Some(format!(
            "not-located: a {} inside the step could not be located down to the smallest step",
            kind.as_str()
        )),
        CurveEnd::Grazing { .. } | CurveEnd::GrazingEnd { .. } | CurveEnd::Closed => None,
    }
}

/// `ends` of a curve as words, for the manifest.
pub fn end_word(end: &CurveEnd) -> String {
    match end {
        CurveEnd::Range { .. } => "range".to_string(),
        CurveEnd::Grazing { .. } => "grazing".to_string(),
        CurveEnd::GrazingEnd { .. } => "grazing-end".to_string(),
        CurveEnd::Failed { reason, .. } => reason.to_string(),
        CurveEnd::MaxPoints => "max-points".to_string(),
        CurveEnd::Unlocated { .. } => "not-located".to_string(),
        CurveEnd::Closed => "closed".to_string(),
    }
}

/// Codimension-two points found on two curves (a fold curve ending at a grazing, and the
/// grazing curve passing through that fold) are one point: one row, both curve ids.
fn merge_codim2(points: &mut Vec<Codim2>) {
    let mut merged: Vec<Codim2> = Vec::new();
    for p in points.drain(..) {
        let same = merged.iter_mut().find(|q| {
            q.kind == p.kind
                && p.kind != Codim2Kind::End
                && (q.point.u[2] - p.point.u[2]).abs() < SAME_POINT
                && (q.point.u[3] - p.point.u[3]).abs() < SAME_POINT
        });
        match same {
            Some(q) => {
                for c in p.curves {
                    if !q.curves.contains(&c) {
                        q.curves.push(c);
                    }
                }
            }
            None => merged.push(p),
        }
    }
    *points = merged;
}

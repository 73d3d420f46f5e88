//! The whole continuation: the first orbit (settled or given), its branch in both directions,
//! and the branches of doubled period switched to at period doublings.

use crate::error::ContinuationError;
use crate::job::{ContinuationJob, Start};
use crate::locate::Kind;
use crate::locate::locate_on;
use crate::point::{Failure, Point, as_period, correct, correct_split};
use crate::problem::{Problem, base_period_over};
use crate::walk::{EndReason, Found, Steps, Walk, changes, walk};
use gearbif_analysis::periodic::{OrbitError, detect_period};
use gearbif_model::{RunSpec, Sample, simulate};
use std::ops::ControlFlow;

/// A branch: its points in order along the curve.
#[derive(Debug, Clone)]
pub struct Branch {
    pub id: u32,
    pub parent: Option<u32>,
    pub period: usize,
    pub points: Vec<Point>,
    /// The index of the point the branch was started from.
    pub start: usize,
    /// How each end came about: `[first point's, last point's]`; `None` where a switched
    /// branch begins (at its parent's period doubling). A closed branch has `Closed` at both.
    pub ends: [Option<EndReason>; 2],
}

/// A special point of a branch.
#[derive(Debug, Clone)]
pub struct SpecialPoint {
    pub branch: u32,
    pub point: usize,
    /// `fold`, `period-doubling`, `grazing` or `end`.
    pub kind: &'static str,
    /// The flank that grazes, why a branch ends, or the branch a doubling switched to.
    pub detail: String,
}

/// Every branch and special point of a job.
#[derive(Debug, Clone)]
pub struct Continuation {
    pub problem: Problem,
    pub branches: Vec<Branch>,
    pub special: Vec<SpecialPoint>,
}

impl Continuation {
    /// Every special point as `(period, kind, parameter)`, sorted: what two continuations of
    /// one job must agree on whatever their step settings or method.
    pub fn special_keys(&self) -> Vec<(usize, &'static str, f64)> {
        let mut v: Vec<_> = self
            .special
            .iter()
            .map(|s| {
                let p = &self.branches[s.branch as usize].points[s.point];
                (p.period, s.kind, p.lambda)
            })
            .collect();
        v.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)).then(a.2.total_cmp(&b.2)));
        v
    }
}

/// The problem a job poses.
pub fn problem(job: &ContinuationJob) -> Result<Problem, ContinuationError> {
    let parameter = job.parameter();
    let m = base_period_over(&job.model, &parameter).ok_or_else(|| {
        ContinuationError::Job(job.error_at(
            &["model", "stiffness", "period"],
            "the meshing stiffness does not repeat after a whole number of forcing periods (up to 10000), so the strobe map has no fixed points to continue",
        ))
    })?;
    Ok(Problem {
        base: job.model.clone(),
        parameter,
        integrator: job.integrator.integrator(),
        section_phase: job.run.section_phase,
        base_period: m,
        escape: job.integrator.escape,
    })
}

/// The first point: the settled or given orbit refined at the model's parameter value.
pub fn start_point(job: &ContinuationJob, prob: &Problem) -> Result<Point, ContinuationError> {
    let lambda = prob.parameter.get(&prob.base);
    let m = prob.base_period;
    let c = &job.continuation;
    let refuse = |msg: String| ContinuationError::Job(job.error_at(&["continuation", "start"], msg));
    let (y, p) = match &c.start {
        Start::Orbit { orbit, period } => {
            let p = *period as usize;
            if !p.is_multiple_of(m) {
                return Err(refuse(format!(
                    "period {p} is not a multiple of the gear's own period, {m} forcing periods (the broken teeth come round every {m})"
                )));
            }
            (orbit[0], p)
        }
        Start::Settle { x0, v0 } => {
            let max_q = (c.max_period as usize / m).max(1);
            let record = ((4 * max_q + 2) * m) as u64;
            let spec = RunSpec {
                x0: *x0,
                v0: *v0,
                transient: job.run.transient,
                record,
                section_phase: job.run.section_phase,
                escape: job.integrator.escape,
            };
            let mut points = Vec::new();
            // Only strobe points at multiples of the base period see the same gear.
            let end = simulate::<2, _>(&prob.base, 0, &spec, &prob.integrator, &mut |s: Sample<2>| {
                if s.index.is_multiple_of(m as u64) {
                    points.push(s.y);
                }
                ControlFlow::Continue(())
            });
            if end.status.as_str() != "ok" {
                return Err(refuse(format!(
                    "the trajectory from ({x0}, {v0}) ends with status {} before it settles",
                    end.status.as_str()
                )));
            }
            let scale = points.iter().flatten().fold(1.0f64, |a, v| a.max(v.abs()));
            let q = detect_period(&points, max_q, 1e-6 * scale).ok_or_else(|| {
                refuse(format!(
                    "the trajectory from ({x0}, {v0}) does not settle on a periodic orbit of period at most {} within run.transient = {} periods; start elsewhere, raise run.transient or max_period, or give the orbit as {{ orbit = [[x, v]], period = p }}",
                    c.max_period, job.run.transient
                ))
            })?;
            (*points.last().expect("records points"), q * m)
        }
    };
    correct(prob, p, [y[0], y[1], lambda], [0.0, 0.0, 1.0]).map_err(|f| {
        let why = match f {
            Failure::Orbit(e) => format!(": {e}"),
            Failure::Newton => String::new(),
        };
        refuse(format!(
            "Newton's iteration from ({}, {}) finds no periodic orbit of period {p} at {} = {lambda}{why}",
            y[0],
            y[1],
            prob.parameter.path()
        ))
    })
}

fn steps(job: &ContinuationJob) -> Steps {
    let c = &job.continuation;
    Steps {
        step: c.step,
        min_step: c.min_step,
        max_step: c.max_step,
        max_points: c.max_points as usize,
        range: c.range,
        half: None,
    }
}

/// Runs the whole continuation of a job.
pub fn continue_job(job: &ContinuationJob) -> Result<Continuation, ContinuationError> {
    let prob = problem(job)?;
    let start = start_point(job, &prob)?;
    let steps = steps(job);
    let mut out = Continuation { problem: prob, branches: Vec::new(), special: Vec::new() };
    let walked = walk(&out.problem, start.clone(), 1.0, &steps);
    let minus = (walked.end != EndReason::Closed).then(|| walk(&out.problem, start, -1.0, &steps));
    record(&mut out, Walked { head: Vec::new(), minus, plus: walked }, None);
    // Switch at period doublings, breadth first.
    let mut next = 0;
    while next < out.special.len() {
        let sp = out.special[next].clone();
        next += 1;
        if sp.kind != "period-doubling" || !job.continuation.switch {
            continue;
        }
        let pd = out.branches[sp.branch as usize].points[sp.point].clone();
        let detail = if let Some(b) = doubled_at(&out, &pd) {
            format!("switched: branch {b}, period {}, begins or ends here", 2 * pd.period)
        } else if 2 * pd.period > job.continuation.max_period as usize {
            format!("not switched: period {} is above max_period", 2 * pd.period)
        } else if out.branches.len() >= job.continuation.max_branches as usize {
            "not switched: max_branches reached".to_string()
        } else {
            match doubled_start(&out.problem, &pd, &steps) {
                Ok((head, first)) => {
                    let id = out.branches.len() as u32;
                    // Its first step no longer than its split: the parent is that far away.
                    let d = first.split(pd.period);
                    let step = (2.0 * d[0].hypot(d[1])).clamp(steps.min_step, steps.step);
                    let child_steps = Steps { half: Some(pd.period), step, ..steps };
                    let plus = walk(&out.problem, first, 1.0, &child_steps);
                    record(&mut out, Walked { head, minus: None, plus }, Some(sp.branch));
                    format!("switched to branch {id}, period {}", 2 * pd.period)
                }
                Err(why) => format!("not switched: the doubled branch could not be started ({why})"),
            }
        };
        out.special[next - 1].detail = detail;
    }
    out.special.sort_by_key(|s| (s.branch, s.point));
    Ok(out)
}

/// A doubling and a branch end are the same point: the parameter to this, the orbit to
/// [`SAME_ORBIT`] (relative to `1 + |y|`).
pub const SAME_LAMBDA: f64 = 1e-8;
pub const SAME_ORBIT: f64 = 1e-6;

/// The branch of doubled period that begins or ends at the doubling `pd`, if one does.
fn doubled_at(out: &Continuation, pd: &Point) -> Option<u32> {
    let scale = 1.0 + pd.y[0].abs().max(pd.y[1].abs());
    let same = |q: &Point| {
        (q.lambda - pd.lambda).abs() <= SAME_LAMBDA
            && pd.survey.points.iter().all(|&a| {
                q.survey
                    .points
                    .iter()
                    .any(|&b| gearbif_analysis::periodic::distance(a, b) < SAME_ORBIT * scale)
            })
    };
    out.branches
        .iter()
        .filter(|b| b.period == 2 * pd.period)
        .find(|b| same(&b.points[0]) || same(&b.points[b.points.len() - 1]))
        .map(|b| b.id)
}

/// How many times the first split is quartered before a doubled branch is given up.
const START_TRIES: i32 = 10;

/// The start of the doubled branch at a period doubling `pd`: the doubling itself taken as an
/// orbit of period `2p` (the branch's first point), the special points located between it and
/// the next point, and that next point, on the doubled branch with split `s` along the
/// eigenvector of the multiplier −1 ([`correct_split`]). The parameter moves along the branch's
/// own parabola `λ ≈ λ_pd + κ s²` (the normal form's square root read the other way round),
/// `κ` from the last try; `s`, a quarter of the first step at first, is quartered until the
/// corrections at `s/4`, `s/2` and `s` agree with that parabola and in the sign of the fold
/// test, so no turning point lies between the doubling and the first point. `Err`
/// says why none could be found.
fn doubled_start(prob: &Problem, pd: &Point, steps: &Steps) -> Result<(Vec<Marked>, Point), String> {
    let mut head =
        as_period(prob, pd, 2, 0).map_err(|f| format!("the doubled orbit at the doubling: {}", reason(f)))?;
    let e = pd.flip_vector();
    let (y, l) = (pd.y, pd.lambda);
    let mut kappa = 0.0;
    let mut why = String::from("Newton's iteration on the doubled orbit failed");
    let at = |s: f64, kappa: f64| {
        correct_split(prob, pd, e, s, [y[0] + s * e[0], y[1] + s * e[1], l + kappa * s * s])
    };
    for k in 0..START_TRIES {
        let s = 0.25 * steps.step * 0.25f64.powi(k);
        let (nearest, near, far) = match (at(0.25 * s, kappa), at(0.5 * s, kappa), at(s, kappa)) {
            (Ok(a), Ok(b), Ok(c)) => (a, b, c),
            (Err(f), _, _) | (_, Err(f), _) | (_, _, Err(f)) => {
                why = format!("{} down to a split of {:.1e}", reason(f), s);
                continue;
            }
        };
        let (d0, d1, d2) = (nearest.lambda - l, near.lambda - l, far.lambda - l);
        kappa = d2 / (s * s);
        let parabola = |a: f64, b: f64| a * b > 0.0 && (3.0..5.4).contains(&(b / a));
        let flat = d0.abs().max(d1.abs()).max(d2.abs()) < 1e-13;
        let same_fold = [&near, &far].iter().all(|p| p.fold_test() * nearest.fold_test() > 0.0);
        let quadratic = flat || (parabola(d0, d1) && parabola(d1, d2) && same_fold);
        if !quadratic {
            why = format!(
                "the doubled orbits do not follow the normal form's parabola down to a split of {s:.1e}"
            );
            continue;
        }
        // Next to the doubling the fold test has the sign it has at the nearer correction.
        head.fold_limit = Some(nearest.fold_test().signum() * f64::MIN_POSITIVE);
        // The tangent at `far` from the normal form: the derivative in `s` of the quadratic
        // through the doubling (s = 0), `near` and `far`, parameter part included (λ − λ_pd is
        // even in s), pointing away from the doubling. The null vector of `[M − I | ∂F/∂λ]`
        // is ill-conditioned there (`M` has a multiplier near +1), and its orientation along
        // the eigenvector alone is a guess where the branch is steep in λ.
        let (u0, u1, u2) = (pd.u(), near.u(), far.u());
        let d = [0, 1, 2].map(|i| 3.0 * u2[i] - 4.0 * u1[i] + u0[i]);
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(n > 0.0 && n.is_finite()) {
            why = format!("no tangent to the doubled branch at a split of {s:.1e}");
            continue;
        }
        let mut far = far;
        far.tangent = d.map(|c| c / n);
        let mut points = vec![(head.clone(), None)];
        let range = steps.range;
        let mut cur = points[0].0.clone();
        let probe = |m: f64| at(m, kappa).ok();
        // Every change between the doubling and `far` located on the split, or a smaller split.
        let mut missed = false;
        for _ in 0..8 {
            let kinds = changes(&cur, &far, range);
            if kinds.is_empty() {
                break;
            }
            let d = cur.split(pd.period);
            let from = -0.5 * (d[0] * e[0] + d[1] * e[1]);
            let len = s - from;
            let located = kinds
                .into_iter()
                .map(|kind| {
                    locate_on(|m| probe(from + m), (&cur, &far), len, kind, range).map(|(m, p)| (m, kind, p))
                })
                .collect::<Option<Vec<_>>>();
            let Some((_, kind, p)) = located.and_then(|v| v.into_iter().min_by(|a, b| a.0.total_cmp(&b.0)))
            else {
                missed = true;
                break;
            };
            if matches!(kind, Kind::Range(_)) {
                return Err(format!("its first split of {s:.1e} already leaves the range"));
            }
            cur = p.clone();
            points.push((p, Some(kind)));
        }
        if missed || !changes(&cur, &far, range).is_empty() {
            why = format!(
                "a special point between the doubling and the doubled orbit could not be located down to a split of {s:.1e}"
            );
            continue;
        }
        return Ok((points, far));
    }
    Err(why)
}

/// A failed correction in words.
fn reason(f: Failure) -> String {
    match f {
        Failure::Newton => "Newton's iteration did not converge".to_string(),
        Failure::Orbit(e) => e.to_string(),
    }
}

/// A point, and the kind of special point it is, if it is one.
type Marked = (Point, Option<Kind>);

/// A walked branch: points before its first walk (a doubled branch's start), and its walks.
struct Walked {
    head: Vec<Marked>,
    minus: Option<Walk>,
    plus: Walk,
}

/// Records a branch and its special points; a doubled branch that rejoins ends on the doubling
/// it rejoins (see [`rejoin`]).
fn record(out: &mut Continuation, w: Walked, parent: Option<u32>) {
    let id = out.branches.len() as u32;
    let Walked { head, minus, mut plus } = w;
    let period = plus.points[0].period;
    let mut found: Vec<(usize, Kind)> = Vec::new();
    let mut points: Vec<Point> = Vec::new();
    for (p, kind) in head {
        if let Some(k) = kind {
            found.push((points.len(), k));
        }
        points.push(p);
    }
    let whys = [minus.as_ref().and_then(|w| w.why), plus.why];
    let mut ends = [None, Some(plus.end)];
    let mut start_index = points.len();
    if let Some(minus) = minus {
        let l = minus.points.len();
        let base = points.len();
        points.extend(minus.points[1..].iter().rev().cloned());
        found.extend(minus.found.iter().map(|f| (base + l - 1 - f.at, f.kind)));
        ends[0] = Some(minus.end);
        start_index = base + l - 1;
    } else if plus.end == EndReason::Closed {
        ends[0] = Some(EndReason::Closed);
    }
    let base = points.len();
    let (located, missed) = if plus.end == EndReason::Rejoined {
        rejoin(out, &mut plus, period / 2).map_or((false, Vec::new()), |m| (true, m))
    } else {
        (true, Vec::new())
    };
    found.extend(plus.found.iter().map(|f| (base + f.at, f.kind)));
    points.extend(plus.points);
    for (at, kind) in found {
        let detail = match kind {
            Kind::Grazing(0) => "drive flank (x = 0)".to_string(),
            Kind::Grazing(_) => "back flank (x = -eta)".to_string(),
            Kind::Range(i) => format!("range: leaves it at its {} end", if i == 0 { "low" } else { "high" }),
            _ => String::new(),
        };
        out.special.push(SpecialPoint { branch: id, point: at, kind: kind.as_str(), detail });
    }
    // Ends other than the range's (located above) and a closed curve's; a switched branch
    // begins at its doubling, which is a special point of its parent.
    let last = points.len() - 1;
    for (end, why, at) in [(ends[0], whys[0], 0), (ends[1], whys[1], last)] {
        if let Some(reason) = end
            && !matches!(reason, EndReason::Range | EndReason::Closed)
        {
            let detail = if located && !missed.is_empty() && at == last {
                let flanks: Vec<&str> =
                    missed.iter().map(|&e| if e == 0 { "drive" } else { "back" }).collect();
                format!(
                    "{}; the {} flank's grazing between its last point and the doubling could not be located",
                    end_detail(reason, why, parent),
                    flanks.join(" and ")
                )
            } else if located {
                end_detail(reason, why, parent)
            } else {
                format!(
                    "rejoined: meets an orbit of period {} whose doubling is on no followed branch; the branch ends at its last point before it",
                    period / 2
                )
            };
            out.special.push(SpecialPoint { branch: id, point: at, kind: "end", detail });
        }
    }
    out.branches.push(Branch { id, parent, period, points, start: start_index, ends });
}

/// A doubled branch (period `2·half`) that rejoined an orbit of period `half`: the doubling
/// there, among those located so far, whose orbit its last point is next to, is appended as its
/// end (as an orbit of period `2·half`, from the strobe point nearest the last point), after
/// the grazings located on the way to it (the edges of those that could not be located are
/// returned, for the end's detail); without one (`None`) the branch ends at its last point.
fn rejoin(out: &Continuation, w: &mut Walk, half: usize) -> Option<Vec<usize>> {
    let prob = &out.problem;
    let a = w.points.last().expect("a walk has its start").clone();
    let mid = [0.5 * (a.y[0] + a.survey.points[half][0]), 0.5 * (a.y[1] + a.survey.points[half][1])];
    let d = a.split(half);
    let near = 2.0 * d[0].abs().max(d[1].abs()) + 1e-3;
    let m = prob.base_period.max(1);
    let candidate = out
        .special
        .iter()
        .filter(|s| s.kind == "period-doubling")
        .map(|s| &out.branches[s.branch as usize].points[s.point])
        .filter(|q| q.period == half)
        .flat_map(|q| (0..half).step_by(m).map(move |k| (q, k)))
        .map(|(q, k)| {
            (
                gearbif_analysis::periodic::distance(q.survey.points[k], mid) + (q.lambda - a.lambda).abs(),
                q,
                k,
            )
        })
        .filter(|c| c.0 < near)
        .min_by(|x, y| x.0.total_cmp(&y.0));
    let (_, q, k) = candidate?;
    let (Ok(pd), Ok(mut end)) = (as_period(prob, q, 1, k), as_period(prob, q, 2, k)) else { return None };
    end.fold_limit = Some(a.fold_test().signum() * f64::MIN_POSITIVE);
    // The grazings between the last point and the doubling, on the split coordinate.
    let e = pd.flip_vector();
    let s_a = -0.5 * (e[0] * d[0] + e[1] * d[1]);
    let range = [f64::NEG_INFINITY, f64::INFINITY];
    let probe = |m: f64| {
        let s = s_a * (1.0 - m / s_a.abs());
        let l = a.lambda + (pd.lambda - a.lambda) * m / s_a.abs();
        correct_split(prob, &pd, e, s, [pd.y[0] + s * e[0], pd.y[1] + s * e[1], l]).ok()
    };
    let mut missed = Vec::new();
    let mut located = Vec::new();
    for edge in (0..2).filter(|&e| a.survey.crossings[e] != end.survey.crossings[e]) {
        match locate_on(probe, (&a, &end), s_a.abs(), Kind::Grazing(edge), range) {
            Some((m, p)) => located.push((m, edge, p)),
            None => missed.push(edge),
        }
    }
    located.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (_, edge, p) in located {
        w.points.push(p);
        w.found.push(Found { at: w.points.len() - 1, kind: Kind::Grazing(edge) });
    }
    w.points.push(end);
    Some(missed)
}

/// The `detail` of an `end` special point: the reason, and why the orbit could not be
/// computed when that is what ended the branch.
fn end_detail(reason: EndReason, why: Option<OrbitError>, parent: Option<u32>) -> String {
    match (reason, parent, why) {
        (EndReason::Rejoined, Some(b), _) => format!("rejoins branch {b} at a period doubling"),
        (_, _, Some(e)) => format!("{}: {e}", reason.as_str()),
        _ => reason.as_str().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::point::Failure;
    use crate::walk::failed_end;
    use gearbif_ode::Status;

    #[test]
    fn an_end_from_a_failed_orbit_says_why() {
        let detail = |f: Failure| {
            let (reason, why) = failed_end(f);
            end_detail(reason, why, None)
        };
        assert_eq!(detail(Failure::Newton), "newton-failed");
        let stuck = Failure::Orbit(OrbitError::Integration { status: Status::Chattering, tau: 2.5 });
        assert_eq!(detail(stuck), "escaped: the integration ended (chattering) at tau = 2.5");
        let eigen = Failure::Orbit(OrbitError::Eigen { monodromy: [[f64::NAN, 0.0], [0.0, 1.0]] });
        assert!(
            detail(eigen).starts_with("multipliers-failed: the eigen-decomposition"),
            "{}",
            detail(eigen)
        );
        assert_eq!(end_detail(EndReason::Rejoined, None, Some(3)), "rejoins branch 3 at a period doubling");
    }
}

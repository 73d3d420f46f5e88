//! The whole continuation: the first orbit (settled or given), its branch in both directions,
//! and the branches of doubled period switched to at period doublings.

use crate::error::ContinuationError;
use crate::job::{ContinuationJob, Start};
use crate::locate::Kind;
use crate::point::{Failure, Point, correct};
use crate::problem::{Problem, base_period};
use crate::walk::{EndReason, Steps, dist, walk};
use gearbif_analysis::periodic::{OrbitError, detect_period};
use gearbif_model::{RunSpec, Sample, simulate};
use gearbif_ode::Options;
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

/// The problem a job poses.
pub fn problem(job: &ContinuationJob) -> Result<Problem, ContinuationError> {
    let m = base_period(&job.model).ok_or_else(|| {
        ContinuationError::Job(job.error_at(
            &["model", "stiffness", "period"],
            "the meshing stiffness does not repeat after a whole number of forcing periods (up to 10000), so the strobe map has no fixed points to continue",
        ))
    })?;
    Ok(Problem {
        base: job.model.clone(),
        parameter: job.parameter(),
        opts: Options::with_tolerances(job.integrator.rtol, job.integrator.atol),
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
            let end = simulate::<2, _>(&prob.base, 0, &spec, &prob.opts, &mut |s: Sample<2>| {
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
    follow(&mut out, start, None, &steps, true);
    // Switch at period doublings, breadth first.
    let mut next = 0;
    while next < out.special.len() {
        let sp = out.special[next].clone();
        next += 1;
        if sp.kind != "period-doubling" || !job.continuation.switch {
            continue;
        }
        let parent = &out.branches[sp.branch as usize];
        let pd = parent.points[sp.point].clone();
        let detail = if 2 * pd.period > job.continuation.max_period as usize {
            format!("not switched: period {} is above max_period", 2 * pd.period)
        } else if out.branches.len() >= job.continuation.max_branches as usize {
            "not switched: max_branches reached".to_string()
        } else if let Some(b) = out.branches.iter().find(|b| {
            b.parent == Some(parent.id)
                && b.period == 2 * pd.period
                && b.points.iter().any(|q| dist(q.u(), pd.u()) < 2.0 * steps.max_step)
        }) {
            format!("the doubled orbit is branch {} (switched to at another doubling)", b.id)
        } else if let Some(child) = doubled_start(&out.problem, &pd, &steps) {
            let id = out.branches.len() as u32;
            let child_steps = Steps { half: Some(pd.period), ..steps };
            follow(&mut out, child, Some(sp.branch), &child_steps, false);
            format!("switched to branch {id}, period {}", 2 * pd.period)
        } else {
            "not switched: no orbit of doubled period found near it".to_string()
        };
        out.special[next - 1].detail = detail;
    }
    out.special.sort_by_key(|s| (s.branch, s.point));
    Ok(out)
}

/// The first point of the doubled branch at a period doubling: the orbit of period `2p`
/// perturbed along the eigenvector of the multiplier −1, where the doubled branch leaves
/// tangent to it.
fn doubled_start(prob: &Problem, pd: &Point, steps: &Steps) -> Option<Point> {
    let e = pd.flip_vector();
    let p = 2 * pd.period;
    let half = pd.period;
    let scale = 1.0 + pd.y[0].abs().max(pd.y[1].abs());
    (0..4).find_map(|k| {
        let s = steps.step * 3f64.powi(k);
        let t = [e[0], e[1], 0.0];
        let pred = [pd.y[0] + s * e[0], pd.y[1] + s * e[1], pd.lambda];
        let c = correct(prob, p, pred, t).ok()?;
        let split = gearbif_analysis::periodic::distance(c.survey.points[0], c.survey.points[half]);
        (split > 1e-6 * scale).then_some(c)
    })
}

/// Follows the branch through `start` (both directions for the first branch, away from the
/// doubling for a switched one) and records it and its special points.
fn follow(out: &mut Continuation, start: Point, parent: Option<u32>, steps: &Steps, both: bool) {
    let id = out.branches.len() as u32;
    let period = start.period;
    let plus = walk(&out.problem, start.clone(), 1.0, steps);
    let minus = (both && plus.end != EndReason::Closed).then(|| walk(&out.problem, start, -1.0, steps));
    let whys = [minus.as_ref().and_then(|w| w.why), plus.why];
    let (points, found, ends, start_index) = match minus {
        Some(minus) => {
            let l = minus.points.len();
            let mut points: Vec<Point> = minus.points[1..].iter().rev().cloned().collect();
            points.extend(plus.points);
            let mut found: Vec<(usize, Kind)> = minus.found.iter().map(|f| (l - 1 - f.at, f.kind)).collect();
            found.extend(plus.found.iter().map(|f| (l - 1 + f.at, f.kind)));
            (points, found, [Some(minus.end), Some(plus.end)], l - 1)
        }
        None => {
            let found = plus.found.iter().map(|f| (f.at, f.kind)).collect();
            let first = (plus.end == EndReason::Closed).then_some(EndReason::Closed);
            (plus.points, found, [first, Some(plus.end)], 0)
        }
    };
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
            let detail = end_detail(reason, why, parent);
            out.special.push(SpecialPoint { branch: id, point: at, kind: "end", detail });
        }
    }
    out.branches.push(Branch { id, parent, period, points, start: start_index, ends });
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

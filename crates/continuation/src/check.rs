//! What `gearbif check` validates of a continuation job short of continuing it: beyond what the
//! reader checks (the parameter, the range, the noise refusal, the steps), the gear's own period
//! and the first orbit (settled from `(x0, v0)` or refined from the given point), by the same
//! functions `continue` starts with, so that a job that passes `check` starts.

use crate::branches::{problem, start_point};
use crate::error::ContinuationError;
use crate::job::ContinuationJob;
use crate::point::{Point, liouville_det};

/// What a continuation job will start from.
#[derive(Debug, Clone)]
pub struct Preview {
    /// The gear repeats after this many forcing periods; orbit periods are multiples of it.
    pub base_period: usize,
    /// The first point of the first branch, at the model's parameter value.
    pub start: Point,
    /// `|det M − exp(−(2ζ/ω)·2πp)|` at the start.
    pub det_error: f64,
}

/// Checks `job` as `gearbif continue` would before it walks a branch.
pub fn check(job: &ContinuationJob) -> Result<Preview, ContinuationError> {
    let prob = problem(job)?;
    let start = start_point(job, &prob)?;
    let m = prob.params(start.lambda);
    let det_error = (start.det() - liouville_det(m.zeta, m.omega, start.period)).abs();
    Ok(Preview { base_period: prob.base_period, start, det_error })
}

//! What the continuation's test files share: reading a job's text, running it with its curves,
//! and the linear gear's doubling job.

#![allow(dead_code)] // each test file uses a part

use gearbif_continuation::{Continuation, ContinuationJob, Curves, continue_curves, continue_job};
use std::path::Path;

/// The job of `text` (named `test.toml` in errors); a test's job is valid.
pub fn job(text: &str) -> ContinuationJob {
    ContinuationJob::parse(text, Path::new("test.toml")).unwrap()
}

/// The one-parameter run of `text` and its curves.
pub fn curves_of(text: &str) -> (Continuation, Curves) {
    let j = job(text);
    let c = continue_job(&j).unwrap();
    let k = continue_curves(&j, &c).unwrap().expect("the job has curves");
    (c, k)
}

/// A large static load keeps the teeth in contact: the period-1 orbit over ω ∈ [1.4, 2.2] and
/// its doubling curve over B1 ∈ [0.5, 3].
pub const LINEAR_DOUBLING: &str = r#"
name = "linear"
[model]
b0 = 30.0
b1 = 1.0
omega = 1.5
[continuation]
parameter = "model.omega"
range = [1.4, 2.2]
start = { x0 = 40.0, v0 = 0.0 }
switch = false
[continuation.curves]
parameter = "model.b1"
range = [0.5, 3.0]
kinds = ["period-doubling"]
"#;

//! # gearbif-continuation
//!
//! Pseudo-arclength continuation of the periodic orbits of a deterministic gear (no noise;
//! broken teeth allowed) across one model parameter, `gearbif continue` (SPEC §9):
//!
//! - [`job`]: the job file's `[continuation]` section and the continued [`Parameter`], read by
//!   the reader every kind of job shares (`gearbif-job`, re-exported here);
//! - [`check()`]: what `gearbif check` validates of a continuation job without continuing it
//!   (the base period, the start orbit);
//! - [`problem`]: the p-fold strobe map `F^p(y; λ)` on the job's method (the exact one by
//!   default), its monodromy matrix from the tangent dynamics, `∂F^p/∂λ` by a central
//!   difference, and a survey of the continuous orbit (its extremes, its crossings of each
//!   backlash edge, the extremum nearest each edge);
//! - [`point`]: Newton's corrector on `F^p(y) − y = 0` with the arclength condition (or, next to
//!   a period doubling, with the split condition that no orbit of half the period meets), the
//!   multipliers, and the test functions `det(M − I)` (fold) and `det(M + I)` (period doubling);
//! - [`walk`]: one direction of a branch, with a step control that cannot jump a turning point,
//!   keeps a doubled branch's split away from zero until it rejoins, and locates every change
//!   in a step (or halves it), its closing segment tested; [`locate`]: its special points
//!   (folds, period doublings, grazings, the ends of the range), each at its condition and to
//!   1e-10 in the parameter;
//! - [`branches`]: the first orbit, its branch both ways, and the doubled branches, started at
//!   their doubling on its normal form and counted as switched by identity (a branch begins or
//!   ends at it);
//! - [`curves`]: with `[continuation.curves]`, every located fold, period doubling and grazing
//!   continued in two parameters on its own defining system, and the codimension-two points on
//!   the curves (`curves.parquet`, `codim2_points.parquet`, SPEC §11);
//! - [`output`]: `branches.parquet`, `special_points.parquet` and `manifest.json`, written into
//!   a directory claimed by [`OutDir`] (`run`'s policy: the lock, and only an empty directory
//!   or this job's own earlier output).
//!
//! What it finds does not depend on the step settings or the method
//! (`tests/step_invariance.rs`).
//!
//! ```
//! use gearbif_continuation::{ContinuationJob, continue_job};
//! use std::path::Path;
//!
//! // The ideal gear's period-1 orbit under a large static load, which keeps the teeth in
//! // contact: a linear oscillator with a rectangular stiffness, continued in B1.
//! let job = ContinuationJob::parse(r#"
//!     name = "doc"
//!     [model]
//!     b0 = 20.0
//!     omega = 1.2
//!     [continuation]
//!     parameter = "model.b1"
//!     range = [3.9, 4.1]
//!     start = { x0 = 30.0, v0 = 0.0 }
//!     step = 0.05
//!     max_step = 0.1
//! "#, Path::new("doc.toml")).unwrap();
//! let c = continue_job(&job).unwrap();
//! let branch = &c.branches[0];
//! assert_eq!(branch.period, 1);
//! assert!(branch.points.iter().all(|p| p.stable() && p.survey.x_min > 0.0));
//! // Its only special points are its two ends, on the ends of the range.
//! assert!(c.special.iter().all(|s| s.kind == "end"));
//! assert!((branch.points[0].lambda - 3.9).abs() < 1e-8);
//! ```

pub mod branches;
pub mod check;
pub mod curves;
pub mod directory;
mod error;
pub mod locate;
pub mod output;
pub mod point;
pub mod problem;
pub mod walk;

pub use gearbif_job::continuation as job;
pub use gearbif_job::parameter;

pub use branches::{Branch, Continuation, SpecialPoint, continue_job};
pub use check::{Preview, check};
pub use curves::{Codim2Kind, Condition, Curves, continue_curves};
pub use directory::OutDir;
pub use error::ContinuationError;
pub use gearbif_job::{ContinuationJob, JobError, Parameter, Start};
pub use output::{Summary, run};
pub use point::Point;
pub use problem::{Problem, Survey};

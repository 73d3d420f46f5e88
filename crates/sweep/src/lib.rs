//! # gearbif-sweep
//!
//! Turns a job file into seeded trajectories on every core and streams their results to
//! Parquet, resumably.
//!
//! - [`Job`]: a job file (SPEC §4) read with located errors and normalised, through the reader
//!   every kind of job shares (`gearbif-job`);
//! - [`TaskList`]: the tasks, a pure function of the job: the cartesian product of the model
//!   axes (file order, first slowest), the initial conditions and the realizations (fastest),
//!   each task seeded by [`seed::task_seed`]`(master, task_id)`;
//! - [`run`]: chunks of tasks on a local rayon pool, one strobe part and one task-rows file per
//!   chunk, `tasks.parquet` and `manifest.json` at the end, resume after a kill; with a
//!   [`Shard`], only that shard's chunks and its own manifest. The output directory is locked while a run, merge or plot uses it ([`DirLock`]); a resume
//!   by another build is refused unless asked for; a stop flag ends a run cleanly, every
//!   finished chunk kept;
//! - [`merge()`]: the shards of a job, checked and assembled into the tables of a single run;
//! - [`estimate()`]: the task count and a calibrated cost, for `gearbif check`.
//!
//! ```
//! use gearbif_sweep::{Job, NoProgress, RunOptions, TaskList, run};
//! use std::path::Path;
//!
//! let job = Job::parse(r#"
//!     name = "doc"
//!     seed = 1
//!     [run]
//!     transient = 5
//!     record = 3
//!     [sweep]
//!     "model.stiffness.sigma_k" = { list = [0.0, 0.1] }
//!     initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
//! "#, Path::new("doc.toml")).unwrap();
//! assert_eq!(TaskList::new(&job).len(), 4);
//!
//! let out = std::env::temp_dir().join(format!("gearbif-sweep-doc-{}", std::process::id()));
//! let opts = RunOptions {
//!     out: out.clone(),
//!     job_file: "doc.toml".into(),
//!     threads: Some(1),
//!     resume: false,
//!     shard: None,
//!     allow_engine_change: false,
//!     stop: None,
//! };
//! let summary = run(&job, &opts, &NoProgress).unwrap();
//! assert_eq!((summary.tasks, summary.strobe_rows), (4, 12));
//! assert!(out.join("tasks.parquet").is_file() && out.join("strobe/part-000000.parquet").is_file());
//! # std::fs::remove_dir_all(&out).unwrap();
//! ```

pub mod analysis;
pub mod axis;
pub mod chains;
mod error;
pub mod estimate;
pub mod hysteresis;
pub mod job;
pub mod layout;
pub mod plot_section;
mod response_row;
pub mod runner;
pub mod seed;
pub mod shard;
pub mod tasks;

pub use axis::{AxisSpec, InitialSpec};
pub use chains::{ChainLayout, Link};
pub use error::{JobError, SweepError};
pub use estimate::{Calibration, Estimate, estimate};
pub use gearbif_rundir::DirLock;
pub use job::{Axis, Direction, Follow, Job, default_out_dir};
pub use layout::{Layout, Manifest, RunState, StatusCounts};
pub use plot_section::{ColourBy, Figure, PlotSection, TimeAxis};
pub use runner::{MergeOptions, MergeSummary, NoProgress, Progress, RunOptions, RunSummary, merge, run};
pub use shard::Shard;
pub use tasks::{Task, TaskList};

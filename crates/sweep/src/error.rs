//! Errors of the sweep: a bad job file or request (the user's to fix, exit code 2) and
//! everything else (exit code 1).

use std::path::PathBuf;

pub use gearbif_job::JobError;

/// A failure of `check` or `run`.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The job file is malformed or invalid.
    #[error(transparent)]
    Job(#[from] JobError),
    /// A request that cannot be honoured as given, such as resuming a different job or
    /// writing into a directory that holds other files. The user's to fix.
    #[error("{0}")]
    Refused(String),
    /// Writing or reading the tables failed.
    #[error(transparent)]
    Store(#[from] gearbif_store::StoreError),
    /// Any other I/O failure, with the path it concerns.
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// Output that this engine wrote but cannot read back as it should.
    #[error("{0}")]
    Corrupt(String),
    /// The run was told to stop (a signal) before it was done; `done` of its `total` chunks
    /// are done and kept, and `--resume` finishes it.
    #[error("interrupted: {done} of {total} chunks are done and kept")]
    Interrupted { done: u64, total: u64 },
    /// The system would not start the worker threads.
    #[error("cannot start {threads} worker threads: {source}")]
    Threads { threads: usize, source: rayon::ThreadPoolBuildError },
}

/// A refused or failed claim on the output directory (its lock, what it holds).
impl From<gearbif_rundir::DirError> for SweepError {
    fn from(e: gearbif_rundir::DirError) -> Self {
        match e {
            gearbif_rundir::DirError::Refused(m) => SweepError::Refused(m),
            gearbif_rundir::DirError::Io { path, source } => SweepError::Io { path, source },
        }
    }
}

impl SweepError {
    /// Whether the user can fix it by changing the job file or the arguments (exit code 2).
    pub fn is_user_error(&self) -> bool {
        matches!(self, SweepError::Job(_) | SweepError::Refused(_))
    }

    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> SweepError {
        let path = path.into();
        move |source| SweepError::Io { path, source }
    }
}

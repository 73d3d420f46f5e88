//! Failures of a continuation: the user's to fix (a bad job, a start with no orbit, an output
//! directory that is not its to write: exit 2) or not (writing the tables: exit 1).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ContinuationError {
    /// The job file is malformed, or what it asks for cannot be done (named by file and key).
    #[error(transparent)]
    Job(#[from] gearbif_job::JobError),
    /// The output directory holds another job's output or a user's files, or a live gearbif
    /// holds it.
    #[error("{0}")]
    Refused(String),
    /// Writing the tables failed.
    #[error(transparent)]
    Store(#[from] gearbif_store::StoreError),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

impl ContinuationError {
    /// Whether the user can fix it by changing the job file (exit code 2).
    pub fn is_user_error(&self) -> bool {
        matches!(self, ContinuationError::Job(_) | ContinuationError::Refused(_))
    }
}

impl From<gearbif_rundir::DirError> for ContinuationError {
    fn from(e: gearbif_rundir::DirError) -> Self {
        match e {
            gearbif_rundir::DirError::Refused(m) => ContinuationError::Refused(m),
            gearbif_rundir::DirError::Io { path, source } => ContinuationError::Io { path, source },
        }
    }
}

//! Failures of a continuation: the user's to fix (a bad job, a start with no orbit: exit 2)
//! or not (writing the tables: exit 1).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ContinuationError {
    /// The job file is malformed, or what it asks for cannot be done (named by file and key).
    #[error(transparent)]
    Job(#[from] gearbif_sweep::JobError),
    /// Writing the tables failed.
    #[error(transparent)]
    Store(#[from] gearbif_store::StoreError),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

impl ContinuationError {
    /// Whether the user can fix it by changing the job file (exit code 2).
    pub fn is_user_error(&self) -> bool {
        matches!(self, ContinuationError::Job(_))
    }
}

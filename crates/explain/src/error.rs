//! Why an explain failed: the caller's to fix (exit 2) or anything else (exit 1).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ExplainError {
    /// Bad arguments or a directory that is not what it should be: not a finished sweep, a
    /// sweep with no model axis or a noisy gear, an output directory that is not explain's.
    #[error("{0}")]
    Input(String),
    /// A continuation that could not be run or written, or a table that could not be read.
    #[error("{0}")]
    Other(String),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

impl ExplainError {
    /// Whether it is the caller's to fix (exit code 2).
    pub fn is_input(&self) -> bool {
        matches!(self, ExplainError::Input(_))
    }

    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ExplainError + use<> {
        let path = path.to_path_buf();
        move |source| ExplainError::Io { path, source }
    }
}

impl From<gearbif_reconcile::ReconcileError> for ExplainError {
    fn from(e: gearbif_reconcile::ReconcileError) -> Self {
        if e.is_input() { ExplainError::Input(e.to_string()) } else { ExplainError::Other(e.to_string()) }
    }
}

impl From<gearbif_continuation::ContinuationError> for ExplainError {
    fn from(e: gearbif_continuation::ContinuationError) -> Self {
        if e.is_user_error() {
            ExplainError::Input(e.to_string())
        } else {
            ExplainError::Other(e.to_string())
        }
    }
}

impl From<gearbif_rundir::DirError> for ExplainError {
    fn from(e: gearbif_rundir::DirError) -> Self {
        match e {
            gearbif_rundir::DirError::Refused(m) => ExplainError::Input(m),
            gearbif_rundir::DirError::Io { path, source } => ExplainError::Io { path, source },
        }
    }
}

impl From<gearbif_store::StoreError> for ExplainError {
    fn from(e: gearbif_store::StoreError) -> Self {
        ExplainError::Other(e.to_string())
    }
}

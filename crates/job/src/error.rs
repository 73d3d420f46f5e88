//! The error of a job file: the user's to fix (exit code 2), located as precisely as the file
//! allows.

use std::fmt;
use std::path::PathBuf;

/// A problem with a job file: `FILE:LINE:COL: KEY: message`.
#[derive(Debug, Clone, PartialEq)]
pub struct JobError {
    /// The job file (or `<job>` for text that came from no file).
    pub file: PathBuf,
    /// The key path, such as `sweep."model.stiffness.sigma_k".linspace`, where there is one.
    pub key: Option<String>,
    /// 1-based line and column, where there is one.
    pub position: Option<(usize, usize)>,
    pub message: String,
}

impl fmt::Display for JobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if let Some(key) = &self.key {
            write!(f, ": {key}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for JobError {}

//! A refused or failed claim on a directory.

use std::path::PathBuf;

/// Why a directory cannot be used.
#[derive(Debug)]
pub enum DirError {
    /// The directory is not this command's to write (another job's output, files of the user,
    /// a live gearbif holds it): the user's to resolve, exit code 2.
    Refused(String),
    /// An I/O failure, with the path it concerns.
    Io { path: PathBuf, source: std::io::Error },
}

impl DirError {
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> DirError {
        let path = path.into();
        move |source| DirError::Io { path, source }
    }
}

impl std::fmt::Display for DirError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DirError::Refused(m) => f.write_str(m),
            DirError::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for DirError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DirError::Refused(_) => None,
            DirError::Io { source, .. } => Some(source),
        }
    }
}

//! The output directory of a continuation, claimed as `gearbif run` claims its own (SPEC §9):
//! the directory lock is held for the whole continuation, and only a missing or empty
//! directory, or an earlier output of the *same* continuation job (the same normalised job),
//! is written into. That earlier output is replaced: each table and the manifest are written
//! under a temporary name and renamed over the old one. A sweep's output, a sharded sweep's
//! shards, another continuation's output, a directory a live gearbif holds, and a user's
//! files are refused (exit 2) before anything is written, so every file there is left as it was.

use crate::error::ContinuationError;
use crate::job::ContinuationJob;
use crate::output::{Summary, run_into};
use gearbif_rundir::{DirLock, Holds};
use std::path::{Path, PathBuf};

/// A continuation's output directory, claimed: locked, and checked to be its to write.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    _lock: DirLock,
}

impl OutDir {
    /// Claims `dir` for `job` (read from `job_file`): checks what it holds, creates it if it
    /// is missing, takes its lock, and checks again under the lock.
    pub fn claim(job: &ContinuationJob, dir: &Path, job_file: &Path) -> Result<OutDir, ContinuationError> {
        refuse_unless_ours(job, dir, job_file)?;
        std::fs::create_dir_all(dir)
            .map_err(|source| ContinuationError::Io { path: dir.to_path_buf(), source })?;
        let lock = DirLock::exclusive(dir, "continue")?;
        // Another gearbif may have written between the first look and the lock.
        refuse_unless_ours(job, dir, job_file)?;
        Ok(OutDir { dir: dir.to_path_buf(), _lock: lock })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Continues `job` and writes its tables and manifest here; `job_file` is recorded.
    pub fn run(&self, job: &ContinuationJob, job_file: &Path) -> Result<Summary, ContinuationError> {
        run_into(job, &self.dir, job_file)
    }
}

/// Whether a manifest is that of `job`: its normalised job is the same.
fn same_job(manifest: &serde_json::Value, job: &ContinuationJob) -> bool {
    serde_json::to_value(job).is_ok_and(|ours| manifest["job"] == ours)
}

/// `Ok` when `dir` holds nothing or an earlier output of `job`; else the refusal, saying why.
fn refuse_unless_ours(job: &ContinuationJob, dir: &Path, job_file: &Path) -> Result<(), ContinuationError> {
    let held = Holds::of(dir)?;
    let why = match &held {
        Holds::Nothing => return Ok(()),
        Holds::Continuation(m) if same_job(m, job) => return Ok(()),
        Holds::Continuation(m) => format!(
            "holds the output of another continuation job ('{}' from {}, fingerprint {}), not of {} ('{}', fingerprint {}); `gearbif continue` replaces only the output of its own job (the same normalised job)",
            m["job"]["name"].as_str().unwrap_or("?"),
            m["job_file"].as_str().unwrap_or("?"),
            m["fingerprint"].as_str().unwrap_or("not recorded"),
            job_file.display(),
            job.name,
            job.fingerprint(),
        ),
        Holds::Sweep(_) | Holds::Shards => {
            format!("holds {}; `gearbif continue` never writes into another job's output", held.describe())
        }
        Holds::NotAManifest(_) | Holds::Other(_) => format!(
            "is not empty and holds {}; `gearbif continue` writes only into an empty directory or its own job's earlier output",
            held.describe()
        ),
    };
    Err(ContinuationError::Refused(format!(
        "refusing to write: {} {why}. Choose another --out, or remove the directory",
        dir.display()
    )))
}

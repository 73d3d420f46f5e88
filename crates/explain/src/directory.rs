//! explain's output directory, under the rules of `gearbif continue`'s: only a missing or
//! empty directory, or explain's own earlier output for the same sweep, is written into, and
//! its lock (`gearbif.lock`) is held for the whole run. The directory holds
//! - `explain.json`: the sweep it explains and, when finished, the continuations it ran;
//! - `jobs/NAME.toml`: each continuation's job file (rerun it with `gearbif continue`);
//! - `NAME-FINGERPRINT/`: each continuation's output, claimed with the continuation crate's
//!   own [`gearbif_continuation::OutDir`]. Keyed by the normalised job's fingerprint, so a rerun
//!   finds a finished continuation of the same job and reuses it, and a changed job (the sweep
//!   rerun with other settings) never meets an old one's output.

use crate::error::ExplainError;
use gearbif_continuation::{ContinuationJob, OutDir};
use gearbif_rundir::{DirLock, Holds};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The index file that marks a directory as explain's.
pub const INDEX: &str = "explain.json";

/// The `kind` in the index.
pub const KIND: &str = "explain";

/// An explain directory, claimed for one sweep and locked.
#[derive(Debug)]
pub struct ExplainDir {
    pub dir: PathBuf,
    _lock: DirLock,
}

/// What a continuation's directory held when explain came to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Done {
    /// A finished continuation of the same job: reused.
    Reused,
    /// Run now.
    Ran,
}

/// Whether `dir`'s entries are only what any run leaves.
fn empty(dir: &Path) -> Result<bool, ExplainError> {
    Ok(matches!(Holds::of(dir)?, Holds::Nothing))
}

/// The sweep an explain index was written for.
fn index_sweep(dir: &Path) -> Option<Value> {
    let text = std::fs::read_to_string(dir.join(INDEX)).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    (v["kind"] == KIND).then(|| v["sweep"].clone())
}

/// Refuses `dir` unless it is missing or empty, or explain's for `sweep` (its name and job
/// fingerprint, as the index records them).
fn refuse_unless_ours(dir: &Path, sweep: &Value) -> Result<(), ExplainError> {
    if empty(dir)? {
        return Ok(());
    }
    let why = match index_sweep(dir) {
        Some(s) if s["fingerprint"] == sweep["fingerprint"] && s["name"] == sweep["name"] => return Ok(()),
        Some(s) => format!(
            "holds explain's output for another sweep ('{}', fingerprint {}), not for '{}' (fingerprint {})",
            s["name"].as_str().unwrap_or("?"),
            s["fingerprint"].as_str().unwrap_or("?"),
            sweep["name"].as_str().unwrap_or("?"),
            sweep["fingerprint"].as_str().unwrap_or("?"),
        ),
        None => format!(
            "is not empty and holds {} with no {INDEX}; `gearbif explain` writes only into an empty directory or its own earlier output for the same sweep",
            Holds::of(dir)?.describe()
        ),
    };
    Err(ExplainError::Input(format!(
        "refusing to write: {} {why}. Choose another --out, or remove the directory",
        dir.display()
    )))
}

impl ExplainDir {
    /// Claims `dir` for the sweep `sweep` (`{"name", "fingerprint", "dir"}`): checks it, creates
    /// it, takes its lock, checks again under the lock, and writes the index.
    pub fn claim(dir: &Path, sweep: &Value) -> Result<ExplainDir, ExplainError> {
        refuse_unless_ours(dir, sweep)?;
        std::fs::create_dir_all(dir).map_err(ExplainError::io(dir))?;
        let lock = DirLock::exclusive(dir, "explain")?;
        refuse_unless_ours(dir, sweep)?;
        let d = ExplainDir { dir: dir.to_path_buf(), _lock: lock };
        if index_sweep(dir).is_none() {
            d.write_index(&serde_json::json!({ "kind": KIND, "state": "running", "sweep": sweep }))?;
        }
        let jobs = dir.join("jobs");
        std::fs::create_dir_all(&jobs).map_err(ExplainError::io(&jobs))?;
        Ok(d)
    }

    /// The continuations an earlier run of this directory could not start, by job fingerprint,
    /// with why: not tried again.
    pub fn failed(&self) -> serde_json::Map<String, Value> {
        std::fs::read_to_string(self.dir.join(INDEX))
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .and_then(|v| v["failed"].as_object().cloned())
            .unwrap_or_default()
    }

    /// Writes the index (under a temporary name, renamed).
    pub fn write_index(&self, index: &Value) -> Result<(), ExplainError> {
        let path = self.dir.join(INDEX);
        let tmp = gearbif_store::temporary_path(&path);
        let text = serde_json::to_string_pretty(index).expect("JSON serializes") + "\n";
        std::fs::write(&tmp, text).map_err(ExplainError::io(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(ExplainError::io(&path))
    }

    /// Where a job's file goes.
    pub fn job_file(&self, name: &str) -> PathBuf {
        self.dir.join("jobs").join(format!("{name}.toml"))
    }

    /// Where a job's output goes: its name and fingerprint.
    pub fn output(&self, job: &ContinuationJob) -> PathBuf {
        self.dir.join(format!("{}-{}", job.name, &job.fingerprint()[..8]))
    }

    /// Reuses the finished output of `job` (its manifest complete and of the same normalised
    /// job), or writes the job file and runs it into its directory.
    pub fn continuation(&self, job: &ContinuationJob, text: &str) -> Result<(PathBuf, Done), ExplainError> {
        let out = self.output(job);
        match Holds::of(&out)? {
            Holds::Continuation(m) => {
                let same = serde_json::to_value(job).is_ok_and(|ours| m["job"] == ours);
                if same && m["state"] == "complete" {
                    return Ok((out, Done::Reused));
                }
            }
            // Tables without a manifest: a continuation killed while writing, in explain's own
            // directory under its job's key; it is run again from the start.
            Holds::Other(_) | Holds::NotAManifest(_) => {
                std::fs::remove_dir_all(&out).map_err(ExplainError::io(&out))?
            }
            _ => {}
        }
        let file = self.job_file(&job.name);
        std::fs::write(&file, text).map_err(ExplainError::io(&file))?;
        let claimed = OutDir::claim(job, &out, &file)?;
        claimed.run(job, &file)?;
        Ok((out, Done::Ran))
    }
}

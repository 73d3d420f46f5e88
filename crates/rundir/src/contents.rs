//! What an output directory holds, read from its entries and its `manifest.json` before
//! anything is written, so that no command writes into another job's output or a user's files.

use crate::error::DirError;
use serde_json::Value;
use std::path::Path;

/// Every gearbif output directory's manifest.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The directory's lock file (see [`crate::DirLock`]).
pub const LOCK_FILE: &str = "gearbif.lock";

/// Where a sharded sweep keeps its shards' manifests and locks.
pub const SHARD_DIR: &str = "shards";

/// The `format` of a sweep's manifest, up to its version.
pub const SWEEP_FORMAT_PREFIX: &str = "gearbif-run/";

/// The `kind` of a continuation's manifest.
pub const CONTINUATION_KIND: &str = "continuation";

/// Whether a directory entry is one that any run may leave behind: a temporary file or the lock.
pub fn is_scratch(name: &str) -> bool {
    name.ends_with(".partial") || name == LOCK_FILE
}

/// What a directory holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Holds {
    /// Nothing: it is missing, empty, or holds only what any run leaves (temporary files, the
    /// lock).
    Nothing,
    /// A sweep's output (`gearbif run`, finished or not): its manifest.
    Sweep(Value),
    /// A continuation's output (`gearbif continue`): its manifest.
    Continuation(Value),
    /// The shards of a sharded sweep, not merged yet (`shards/` and no manifest).
    Shards,
    /// A `manifest.json` that no gearbif wrote: why it is not one.
    NotAManifest(String),
    /// Other files and no manifest: the first entry found, by name.
    Other(String),
}

impl Holds {
    /// Reads what `dir` holds. A path that exists and is no directory is refused.
    pub fn of(dir: &Path) -> Result<Holds, DirError> {
        if !dir.exists() {
            return Ok(Holds::Nothing);
        }
        if !dir.is_dir() {
            return Err(DirError::Refused(format!("--out {}: exists and is not a directory", dir.display())));
        }
        let manifest = dir.join(MANIFEST_FILE);
        match std::fs::read_to_string(&manifest) {
            Ok(text) => return Ok(Holds::of_manifest(&text)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                return Ok(Holds::NotAManifest(format!("not UTF-8 text: {e}")));
            }
            Err(e) => return Err(DirError::io(&manifest)(e)),
        }
        if dir.join(SHARD_DIR).is_dir() {
            return Ok(Holds::Shards);
        }
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(DirError::io(dir))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| !is_scratch(n))
            .collect();
        names.sort();
        Ok(names.into_iter().next().map_or(Holds::Nothing, Holds::Other))
    }

    fn of_manifest(text: &str) -> Holds {
        let m: Value = match serde_json::from_str(text) {
            Ok(m) => m,
            Err(e) => return Holds::NotAManifest(e.to_string()),
        };
        if m["kind"] == CONTINUATION_KIND {
            Holds::Continuation(m)
        } else if m["format"].as_str().is_some_and(|f| f.starts_with(SWEEP_FORMAT_PREFIX)) {
            Holds::Sweep(m)
        } else {
            Holds::NotAManifest("neither a sweep's nor a continuation's manifest".into())
        }
    }

    /// What it holds, in words, for a refusal: `the output of a sweep ('name' from FILE, complete)`.
    pub fn describe(&self) -> String {
        let of = |m: &Value, kind: &str| {
            let name = m["job"]["name"].as_str().unwrap_or("?");
            let file = m["job_file"].as_str().unwrap_or("?");
            let state = m["state"].as_str().map_or(String::new(), |s| format!(", {s}"));
            format!("the output of a {kind} ('{name}' from {file}{state})")
        };
        match self {
            Holds::Nothing => "nothing".into(),
            Holds::Sweep(m) => of(m, "sweep (`gearbif run`)"),
            Holds::Continuation(m) => of(m, "continuation (`gearbif continue`)"),
            Holds::Shards => "the shards of a sharded sweep (shards/, no manifest.json)".into(),
            Holds::NotAManifest(why) => format!("a {MANIFEST_FILE} that no gearbif wrote ({why})"),
            Holds::Other(name) => format!("files that are no gearbif output ({name}, …)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_is_read_by_its_manifest_and_entries() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert_eq!(Holds::of(&d.join("missing")).unwrap(), Holds::Nothing);
        assert_eq!(Holds::of(d).unwrap(), Holds::Nothing);
        std::fs::write(d.join(LOCK_FILE), "").unwrap();
        std::fs::write(d.join("tasks.parquet.123-4.partial"), "").unwrap();
        assert_eq!(Holds::of(d).unwrap(), Holds::Nothing, "scratch only");
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        assert_eq!(Holds::of(d).unwrap(), Holds::Other("notes.txt".into()));
        std::fs::create_dir(d.join(SHARD_DIR)).unwrap();
        assert_eq!(Holds::of(d).unwrap(), Holds::Shards);
        let sweep = r#"{"format":"gearbif-run/1","job":{"name":"s"},"job_file":"s.toml","state":"complete"}"#;
        std::fs::write(d.join(MANIFEST_FILE), sweep).unwrap();
        let h = Holds::of(d).unwrap();
        assert!(matches!(h, Holds::Sweep(_)), "{h:?}");
        assert_eq!(h.describe(), "the output of a sweep (`gearbif run`) ('s' from s.toml, complete)");
        std::fs::write(d.join(MANIFEST_FILE), r#"{"kind":"continuation","job":{"name":"c"}}"#).unwrap();
        assert!(matches!(Holds::of(d).unwrap(), Holds::Continuation(_)));
        std::fs::write(d.join(MANIFEST_FILE), r#"{"format":"other/1"}"#).unwrap();
        assert!(matches!(Holds::of(d).unwrap(), Holds::NotAManifest(_)));
        std::fs::write(d.join(MANIFEST_FILE), "not json").unwrap();
        assert!(matches!(Holds::of(d).unwrap(), Holds::NotAManifest(_)));
        let file = d.join("notes.txt");
        assert!(matches!(Holds::of(&file), Err(DirError::Refused(m)) if m.contains("is not a directory")));
    }
}

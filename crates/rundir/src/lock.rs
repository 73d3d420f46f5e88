//! The directory's lock: keeps two gearbif processes from writing into one output directory.
//!
//! An advisory lock (`flock`, through [`std::fs::File::try_lock`]) on `DIR/gearbif.lock`, held
//! for the life of a run, a merge or a plot. The kernel releases it when its process dies, so a
//! lock left by a killed run never blocks the `--resume` that follows; the holder's pid and
//! start time in the file are only there to say who holds it.
//!
//! The shards of one job run at once into one directory, so a shard takes `gearbif.lock`
//! *shared* (with the other shards; an unsharded run, a merge or a plot is kept out) and its own
//! `shards/shard-IIII-of-NNNN.lock` exclusively (the same shard twice is kept out).

use crate::contents::{LOCK_FILE, SHARD_DIR};
use crate::error::DirError;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// A held lock; released when dropped (or when the process ends, however it ends).
#[derive(Debug)]
pub struct DirLock {
    /// The file this process wrote its name into, emptied again on release.
    own: Option<File>,
    /// Locks held besides `own`.
    _held: Vec<File>,
}

/// Who holds a lock, as written into its file.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Holder {
    pid: u32,
    started_unix: f64,
    command: String,
}

impl DirLock {
    /// The whole directory `dir` (which must exist), for `command` (`run`, `merge`, `plot`,
    /// `continue`): refused, as the user's to resolve (exit 2), while any other gearbif holds
    /// it or runs a shard in it.
    pub fn exclusive(dir: &Path, command: &str) -> Result<DirLock, DirError> {
        let path = dir.join(LOCK_FILE);
        let mut file = open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(in_use(dir)),
            Err(TryLockError::Error(e)) => return Err(DirError::io(&path)(e)),
        }
        write_holder(&mut file, &path, command)?;
        Ok(DirLock { own: Some(file), _held: Vec::new() })
    }

    /// The directory `dir` (which must exist) shared with the shards of one run: refused
    /// while an unsharded run, a merge or a plot holds it. A shard then adds its own lock
    /// ([`DirLock::and_shard`]).
    pub fn shared(dir: &Path) -> Result<DirLock, DirError> {
        let path = dir.join(LOCK_FILE);
        let file = open(&path)?;
        match file.try_lock_shared() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(in_use(dir)),
            Err(TryLockError::Error(e)) => return Err(DirError::io(&path)(e)),
        }
        Ok(DirLock { own: None, _held: vec![file] })
    }

    /// Adds a shard's own lock, the file `shard_lock` in `dir/shards/` (which must exist), held
    /// for `command` (`run --shard I/N`): refused while another process runs the same shard.
    pub fn and_shard(mut self, dir: &Path, shard_lock: &Path, command: &str) -> Result<DirLock, DirError> {
        let path = shard_lock;
        let mut file = open(path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(in_use(dir)),
            Err(TryLockError::Error(e)) => return Err(DirError::io(path)(e)),
        }
        write_holder(&mut file, path, command)?;
        self.own = Some(file);
        Ok(self)
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Leave no stale name behind a clean exit (a killed process leaves its own, which
        // `in_use` sees is dead).
        if let Some(f) = &self.own {
            let _ = f.set_len(0);
        }
        // Unlocked explicitly, not by closing: a child forked meanwhile (a `git` the build
        // probe runs, say) shares the open file until it execs, and would hold the lock on.
        for f in self.own.iter().chain(&self._held) {
            let _ = f.unlock();
        }
    }
}

fn open(path: &Path) -> Result<File, DirError> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(DirError::io(path))
}

fn write_holder(file: &mut File, path: &Path, command: &str) -> Result<(), DirError> {
    let holder = Holder { pid: std::process::id(), started_unix: unix_now(), command: command.to_string() };
    let text = serde_json::to_string(&holder).expect("plain data serializes");
    (|| {
        file.set_len(0)?;
        file.rewind()?;
        file.write_all(text.as_bytes())?;
        file.write_all(b"\n")
    })()
    .map_err(DirError::io(path))
}

/// The refusal of a directory another gearbif holds, naming the live holders found.
fn in_use(dir: &Path) -> DirError {
    let mut files: Vec<PathBuf> = vec![dir.join(LOCK_FILE)];
    if let Ok(entries) = std::fs::read_dir(dir.join(SHARD_DIR)) {
        let mut shards: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "lock"))
            .collect();
        shards.sort();
        files.extend(shards);
    }
    let holders: Vec<String> = files
        .iter()
        .filter_map(|p| serde_json::from_str::<Holder>(&std::fs::read_to_string(p).ok()?).ok())
        .filter(|h| h.pid != std::process::id() && alive(h.pid))
        .map(|h| format!("pid {}, started {}: gearbif {}", h.pid, utc(h.started_unix), h.command))
        .collect();
    let who = if holders.is_empty() { "another process".to_string() } else { holders.join("; ") };
    DirError::Refused(format!(
        "{} is in use by gearbif ({who}); wait until it ends, or choose another directory",
        dir.display()
    ))
}

/// Seconds since the Unix epoch.
pub fn unix_now() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

/// Whether process `pid` exists (always true where there is no `/proc` to ask).
fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// `2026-12-15 18:40:01 UTC` (the proleptic Gregorian calendar of `days_from_civil`, inverted).
fn utc(unix: f64) -> String {
    let secs = unix.max(0.0) as i64;
    let (days, rest) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC", rest / 3600, rest / 60 % 60, rest % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0.0), "1970-01-01 00:00:00 UTC");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56.
        assert_eq!(utc(951_827_696.0), "2000-02-29 12:34:56 UTC");
        assert_eq!(utc(1_797_360_001.0), "2026-12-15 18:40:01 UTC");
    }

    /// A second exclusive lock, or a shard's, is refused while the first is held, and granted
    /// once it is dropped; two different shards share the directory, the same shard twice not.
    #[test]
    fn exclusive_and_shared() {
        let dir = tempfile::tempdir().unwrap();
        let dir = dir.path();
        let a = DirLock::exclusive(dir, "run").unwrap();
        let e = DirLock::exclusive(dir, "run").unwrap_err().to_string();
        // The holder is this process, which is not named.
        assert!(
            e.ends_with(
                "is in use by gearbif (another process); wait until it ends, or choose another directory"
            ),
            "{e}"
        );
        let shard = |i: u32| {
            let own = dir.join(SHARD_DIR).join(format!("shard-{i:04}-of-0002.lock"));
            DirLock::shared(dir).and_then(|l| l.and_shard(dir, &own, "run --shard"))
        };
        std::fs::create_dir(dir.join(SHARD_DIR)).unwrap();
        assert!(shard(0).is_err());
        drop(a);
        let s0 = shard(0).unwrap();
        let _s1 = shard(1).unwrap();
        assert!(shard(0).is_err());
        assert!(DirLock::exclusive(dir, "merge").is_err());
        drop(s0);
        assert!(shard(0).is_ok());
    }
}

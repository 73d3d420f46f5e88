//! # gearbif-rundir
//!
//! Who may write into an output directory, shared by `gearbif run`, `merge`, `plot` and
//! `continue` (so that `crates/continuation` needs nothing of `crates/sweep` for it):
//!
//! - [`DirLock`]: the directory's advisory lock, held for the life of a command;
//! - [`Holds`]: what a directory holds (nothing, a sweep's or a continuation's output, a
//!   sharded sweep's shards, a user's files), read before anything is written;
//! - [`Engine`]: the identity of the build that writes it (version, git commit, and whether the
//!   sources were modified from that commit), which a resume or merge must match.
//!
//! ```
//! use gearbif_rundir::{DirLock, Holds};
//!
//! let dir = std::env::temp_dir().join(format!("gearbif-rundir-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! assert_eq!(Holds::of(&dir).unwrap(), Holds::Nothing);
//! let lock = DirLock::exclusive(&dir, "continue").unwrap();
//! // The lock file is scratch: the directory still holds nothing of a job.
//! assert_eq!(Holds::of(&dir).unwrap(), Holds::Nothing);
//! assert!(DirLock::exclusive(&dir, "run").unwrap_err().to_string().contains("is in use by gearbif"));
//! drop(lock);
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

pub mod contents;
pub mod engine;
mod error;
pub mod lock;
#[cfg(test)]
mod probe;

pub use contents::{Holds, LOCK_FILE, MANIFEST_FILE, SHARD_DIR, is_scratch};
pub use engine::{ENGINE_VERSION, Engine, GIT_COMMIT, SOURCES};
pub use error::DirError;
pub use lock::{DirLock, unix_now};

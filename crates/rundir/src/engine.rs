//! The identity of the build that writes a directory: its version, its git commit, and
//! whether its sources were modified from that commit. A resume or merge adds rows of this
//! build to rows of the recorded one only when they are the same build.

use serde::{Deserialize, Serialize};

/// The engine's version.
pub const ENGINE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the engine was built from, or `unknown`.
pub const GIT_COMMIT: &str = match option_env!("GEARBIF_GIT_COMMIT") {
    Some(c) => c,
    None => "unknown",
};

/// Whether the sources the engine was built from are those of [`GIT_COMMIT`]: `clean`,
/// `modified-<16 hex digits>` (a hash of the differences, so two different modifications
/// differ), or `unknown` (no git at build time).
pub const SOURCES: &str = match option_env!("GEARBIF_SOURCES") {
    Some(s) => s,
    None => "unknown",
};

/// What manifests written before the sources were recorded say.
pub const UNRECORDED: &str = "unrecorded";

fn unrecorded() -> String {
    UNRECORDED.to_string()
}

/// A build of the engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Engine {
    pub name: String,
    pub version: String,
    pub git_commit: String,
    /// See [`SOURCES`]; [`UNRECORDED`] in manifests of builds that did not record it.
    #[serde(default = "unrecorded")]
    pub sources: String,
}

impl Engine {
    /// This build.
    pub fn this() -> Self {
        Engine {
            name: "gearbif".into(),
            version: ENGINE_VERSION.into(),
            git_commit: GIT_COMMIT.into(),
            sources: SOURCES.into(),
        }
    }

    /// Whether two builds compute the same rows: the same version, commit and sources. Two
    /// builds without git are the same when their versions are.
    pub fn same_build(&self, other: &Engine) -> bool {
        (&self.version, &self.git_commit, &self.sources)
            == (&other.version, &other.git_commit, &other.sources)
    }

    /// `gearbif 0.1.0 (commit abc123)`, with `from modified sources (<hash>)` when they were.
    pub fn describe(&self) -> String {
        let sources = match self.sources.as_str() {
            "clean" => String::new(),
            "unknown" if self.git_commit == "unknown" => String::new(),
            s => match s.strip_prefix("modified-") {
                Some(hash) => format!(" from modified sources ({hash})"),
                None => format!(" (sources {s})"),
            },
        };
        format!("{} {} (commit {}){sources}", self.name, self.version, self.git_commit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn engine(version: &str, commit: &str, sources: &str) -> Engine {
        Engine {
            name: "gearbif".into(),
            version: version.into(),
            git_commit: commit.into(),
            sources: sources.into(),
        }
    }

    #[test]
    fn builds_differ_by_version_commit_or_sources() {
        let clean = engine("0.1.0", "abc", "clean");
        assert!(clean.same_build(&clean.clone()));
        for other in [
            engine("0.1.1", "abc", "clean"),
            engine("0.1.0", "abd", "clean"),
            engine("0.1.0", "abc", "modified-0123456789abcdef"),
            engine("0.1.0", "abc", UNRECORDED),
        ] {
            assert!(!clean.same_build(&other) && !other.same_build(&clean), "{other:?}");
        }
        // Two different modifications of one commit are two builds; one modification is one.
        let a = engine("0.1.0", "abc", "modified-0123456789abcdef");
        assert!(!a.same_build(&engine("0.1.0", "abc", "modified-fedcba9876543210")));
        assert!(a.same_build(&a.clone()));
        // Without git: the version alone.
        let tarball = engine("0.1.0", "unknown", "unknown");
        assert!(tarball.same_build(&engine("0.1.0", "unknown", "unknown")));
        assert!(!tarball.same_build(&engine("0.2.0", "unknown", "unknown")));
        assert!(!tarball.same_build(&clean));
    }

    #[test]
    fn descriptions_say_what_was_modified() {
        assert_eq!(engine("0.1.0", "abc", "clean").describe(), "gearbif 0.1.0 (commit abc)");
        assert_eq!(engine("0.1.0", "unknown", "unknown").describe(), "gearbif 0.1.0 (commit unknown)");
        assert_eq!(
            engine("0.1.0", "abc", "modified-0123456789abcdef").describe(),
            "gearbif 0.1.0 (commit abc) from modified sources (0123456789abcdef)"
        );
        assert_eq!(
            engine("0.1.0", "abc", UNRECORDED).describe(),
            "gearbif 0.1.0 (commit abc) (sources unrecorded)"
        );
    }

    #[test]
    fn manifests_without_sources_read_as_unrecorded() {
        let e: Engine =
            serde_json::from_str(r#"{"name":"gearbif","version":"0.1.0","git_commit":"abc"}"#).unwrap();
        assert_eq!(e.sources, UNRECORDED);
        // This build says what it knows: both, or neither without git.
        let this = Engine::this();
        if this.git_commit == "unknown" {
            assert_eq!(this.sources, "unknown");
        }
        assert!(
            this.sources == "clean" || this.sources == "unknown" || this.sources.starts_with("modified-")
        );
    }
}

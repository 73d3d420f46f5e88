//! Which kind of job a file holds: a sweep (`[sweep]`, `gearbif run`) or a continuation
//! (`[continuation]`, `gearbif continue`). `gearbif check` reads either; `run` and `continue`
//! refuse the other kind by name instead of calling its section an unknown key.

use crate::error::JobError;
use crate::reader::Reader;

/// The kinds of job file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// `[sweep]`: seeded trajectories, `gearbif run`.
    Sweep,
    /// `[continuation]`: periodic orbits across a parameter, `gearbif continue`.
    Continuation,
}

impl JobKind {
    /// The kind of the job in `text`: a continuation when it has a `[continuation]` table and
    /// no `[sweep]`, else a sweep (whose reader then says what is wrong with anything else).
    pub fn of(text: &str) -> JobKind {
        JobKind::declared(text).unwrap_or(JobKind::Sweep)
    }

    /// The kind that `text` declares by having exactly one of the two sections, if it does.
    pub fn declared(text: &str) -> Option<JobKind> {
        let t = text.parse::<toml::Table>().ok()?;
        match (t.contains_key("sweep"), t.contains_key("continuation")) {
            (true, false) => Some(JobKind::Sweep),
            (false, true) => Some(JobKind::Continuation),
            _ => None,
        }
    }

    /// The command that runs this kind of job.
    pub fn command(self) -> &'static str {
        match self {
            JobKind::Sweep => "gearbif run",
            JobKind::Continuation => "gearbif continue",
        }
    }

    /// The section that makes a job this kind.
    pub fn section(self) -> &'static str {
        match self {
            JobKind::Sweep => "sweep",
            JobKind::Continuation => "continuation",
        }
    }

    /// The refusal of a job of this kind by a command for `expected`, at its section's key.
    pub fn refusal(self, r: &Reader<'_>, expected: JobKind) -> JobError {
        r.error(
            &[self.section()],
            format!(
                "this is a {} job ([{}]); run it with `{} {}`, not `{}`, which takes a [{}] job",
                self.section(),
                self.section(),
                self.command(),
                r.file().display(),
                expected.command(),
                expected.section(),
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_is_the_section() {
        assert_eq!(JobKind::of("name = \"a\"\n[sweep]\ninitial = 1\n"), JobKind::Sweep);
        assert_eq!(JobKind::of("name = \"a\"\n[continuation]\nrange = [1, 2]\n"), JobKind::Continuation);
        // Both, neither, or no TOML at all: the sweep's reader says what is wrong.
        assert_eq!(JobKind::of("[sweep]\n[continuation]\n"), JobKind::Sweep);
        assert_eq!(JobKind::of("name = \"a\"\n"), JobKind::Sweep);
        assert_eq!(JobKind::of("[continuation\n"), JobKind::Sweep);
        assert_eq!(JobKind::declared("[sweep]\n[continuation]\n"), None);
    }

    #[test]
    fn a_job_of_the_other_kind_is_refused_at_its_section() {
        let text = "name = \"a\"\n\n[continuation]\nparameter = \"model.omega\"\n";
        let path = std::path::Path::new("c.toml");
        let e = JobKind::Continuation.refusal(&Reader::new(path, text), JobKind::Sweep);
        assert_eq!((e.key.as_deref(), e.position), (Some("continuation"), Some((3, 2))));
        assert!(e.message.contains("`gearbif continue c.toml`, not `gearbif run`"), "{e}");
    }
}

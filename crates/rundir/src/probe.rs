//! What the build's sources are: the git commit, and whether the files that make the build
//! differ from it. Run by `build.rs` at build time and by the unit tests; only `std`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The identity of a source tree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Probe {
    /// `HEAD`'s commit, if `root` is in a git work tree.
    pub commit: Option<String>,
    /// `clean`, or `modified-<16 hex digits>` (a hash of the differences from `HEAD`: the diff
    /// of the tracked files and the untracked ones' names and contents), with `commit`.
    pub sources: Option<String>,
    /// The files and directories whose change may change the identity.
    pub watch: Vec<PathBuf>,
}

fn git(root: &Path, args: &[&str]) -> Option<Vec<u8>> {
    let out = Command::new("git").arg("-C").arg(root).arg("--no-optional-locks").args(args).output().ok()?;
    out.status.success().then_some(out.stdout)
}

fn text(bytes: Vec<u8>) -> String {
    String::from_utf8_lossy(&bytes).trim().to_string()
}

/// The paths below the workspace `root` that make the build: the manifests, the lock file, and
/// every crate's `src/` and `build.rs` (not tests, benchmarks, docs or jobs).
pub fn source_paths(root: &Path) -> Vec<String> {
    let mut paths: Vec<String> = ["Cargo.toml", "Cargo.lock", "build.rs", "src"].map(String::from).to_vec();
    let mut crates: Vec<String> = std::fs::read_dir(root.join("crates"))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    crates.sort();
    for c in crates {
        for part in ["Cargo.toml", "build.rs", "src"] {
            paths.push(format!("crates/{c}/{part}"));
        }
    }
    paths
}

/// 64-bit FNV-1a, continued from `h`.
fn fnv(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The identity of the sources below `root`.
pub fn probe(root: &Path) -> Probe {
    let paths = source_paths(root);
    let mut watch: Vec<PathBuf> = paths.iter().map(|p| root.join(p)).filter(|p| p.exists()).collect();
    let Some(commit) = git(root, &["rev-parse", "HEAD"]).map(text).filter(|c| !c.is_empty()) else {
        return Probe { commit: None, sources: None, watch };
    };
    // HEAD and the branch it points to: a commit changes the identity. In a linked worktree
    // HEAD is in its own git dir and the branches in the common one.
    let dir = |flag: &str| git(root, &["rev-parse", "--path-format=absolute", flag]).map(text);
    if let (Some(own), Some(common)) = (dir("--absolute-git-dir"), dir("--git-common-dir")) {
        watch.push(Path::new(&own).join("HEAD"));
        watch.push(Path::new(&common).join("packed-refs"));
        if let Some(r) = git(root, &["symbolic-ref", "-q", "HEAD"]).map(text) {
            watch.push(Path::new(&common).join(r));
        }
    }
    // Cargo takes a missing file as changed on every build, so only files that exist.
    watch.retain(|p| p.exists());

    let mut args = vec!["diff", "HEAD", "--binary", "--no-ext-diff", "--no-textconv", "--"];
    args.extend(paths.iter().map(String::as_str));
    let diff = git(root, &args);
    let mut args = vec!["ls-files", "--others", "--exclude-standard", "-z", "--"];
    args.extend(paths.iter().map(String::as_str));
    let untracked = git(root, &args);
    let (Some(diff), Some(untracked)) = (diff, untracked) else {
        return Probe { commit: Some(commit), sources: None, watch };
    };
    let mut names: Vec<&[u8]> = untracked.split(|&b| b == 0).filter(|n| !n.is_empty()).collect();
    names.sort();
    let sources = if diff.is_empty() && names.is_empty() {
        "clean".to_string()
    } else {
        let mut h = fnv(0xcbf2_9ce4_8422_2325, &diff);
        for name in names {
            let contents =
                std::fs::read(root.join(String::from_utf8_lossy(name).as_ref())).unwrap_or_default();
            h = fnv(fnv(fnv(h, b"\0"), name), b"\0");
            h = fnv(h, &contents);
        }
        format!("modified-{h:016x}")
    };
    Probe { commit: Some(commit), sources: Some(sources), watch }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(root: &Path, args: &[&str]) {
        let ok = Command::new("git")
            .arg("-C")
            .arg(root)
            .args(["-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"])
            .args(args)
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(ok, "git {args:?}");
    }

    /// A workspace with one crate, committed.
    fn repo() -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        std::fs::create_dir_all(root.join("crates/a/src")).unwrap();
        std::fs::create_dir_all(root.join("docs")).unwrap();
        for (path, text) in [
            ("Cargo.toml", "[workspace]\n"),
            ("crates/a/src/lib.rs", "pub fn f() -> u32 { 1 }\n"),
            ("docs/notes.md", "notes\n"),
            (".gitignore", "target/\n"),
        ] {
            std::fs::write(root.join(path), text).unwrap();
        }
        run(root, &["init", "-q"]);
        run(root, &["add", "."]);
        run(root, &["commit", "-q", "-m", "first"]);
        dir
    }

    #[test]
    fn a_modified_source_changes_the_identity_and_each_modification_has_its_own() {
        if Command::new("git").arg("--version").output().is_err() {
            return; // No git here: the build's identity is "unknown", tested in engine.rs.
        }
        let dir = repo();
        let root = dir.path();
        let clean = probe(root);
        assert_eq!(clean.sources.as_deref(), Some("clean"));
        assert_eq!(clean.commit.as_ref().map(String::len), Some(40), "{clean:?}");
        assert!(clean.watch.contains(&root.join("crates/a/src")), "{:?}", clean.watch);

        let lib = root.join("crates/a/src/lib.rs");
        std::fs::write(&lib, "pub fn f() -> u32 { 2 }\n").unwrap();
        let one = probe(root).sources.unwrap();
        assert!(one.starts_with("modified-") && one.len() == "modified-".len() + 16, "{one}");
        assert_eq!(probe(root).sources.unwrap(), one, "the same modification, the same identity");
        std::fs::write(&lib, "pub fn f() -> u32 { 3 }\n").unwrap();
        let two = probe(root).sources.unwrap();
        assert!(two.starts_with("modified-") && two != one, "{one} {two}");

        // Undone, the sources are the commit's again; files outside the build do not count.
        std::fs::write(&lib, "pub fn f() -> u32 { 1 }\n").unwrap();
        std::fs::write(root.join("docs/notes.md"), "other notes\n").unwrap();
        std::fs::create_dir_all(root.join("target")).unwrap();
        std::fs::write(root.join("target/junk.rs"), "x").unwrap();
        assert_eq!(probe(root).sources.as_deref(), Some("clean"));

        // An untracked source file counts, by its contents.
        std::fs::write(root.join("crates/a/src/new.rs"), "pub fn g() {}\n").unwrap();
        let new = probe(root).sources.unwrap();
        assert!(new.starts_with("modified-"), "{new}");
        std::fs::write(root.join("crates/a/src/new.rs"), "pub fn g() { }\n").unwrap();
        assert_ne!(probe(root).sources.unwrap(), new);

        // A commit makes it clean again, with another commit.
        run(root, &["add", "."]);
        run(root, &["commit", "-q", "-m", "second"]);
        let after = probe(root);
        assert_eq!(after.sources.as_deref(), Some("clean"));
        assert_ne!(after.commit, clean.commit);
    }

    #[test]
    fn outside_git_the_identity_is_unknown() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("src")).unwrap();
        let p = probe(dir.path());
        assert_eq!((p.commit, p.sources), (None, None));
        assert!(p.watch.contains(&dir.path().join("src")));
    }
}

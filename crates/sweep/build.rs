//! Records the git commit the engine is built from (`GEARBIF_GIT_COMMIT`), if git knows it.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=GEARBIF_GIT_COMMIT");
    if std::env::var_os("GEARBIF_GIT_COMMIT").is_some() {
        return;
    }
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        // Only files that exist: cargo takes a missing one (no packed-refs in a fresh clone)
        // as changed on every build, which rebuilt this crate and the binary every time. A ref
        // that moves into packed-refs removes its loose file, which is noticed.
        let watch = |path: String| {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        };
        watch(format!("{dir}/HEAD"));
        watch(format!("{dir}/packed-refs"));
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch(format!("{dir}/{r}"));
        }
    }
    if let Some(commit) = git(&["rev-parse", "HEAD"]).filter(|c| !c.is_empty()) {
        println!("cargo:rustc-env=GEARBIF_GIT_COMMIT={commit}");
    }
}

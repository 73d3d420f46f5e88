//! Records the identity of the sources the engine is built from: the git commit
//! (`GEARBIF_GIT_COMMIT`) and whether the files that make the build differ from it
//! (`GEARBIF_SOURCES`: `clean` or `modified-<hash>`). Outside git (a tarball) neither is set
//! and the engine's identity is `unknown`. A packager may set both variables instead.

#[path = "src/probe.rs"]
mod probe;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/probe.rs");
    println!("cargo:rerun-if-env-changed=GEARBIF_GIT_COMMIT");
    println!("cargo:rerun-if-env-changed=GEARBIF_SOURCES");
    if let Some(commit) = std::env::var_os("GEARBIF_GIT_COMMIT") {
        println!("cargo:rustc-env=GEARBIF_GIT_COMMIT={}", commit.to_string_lossy());
        if let Some(sources) = std::env::var_os("GEARBIF_SOURCES") {
            println!("cargo:rustc-env=GEARBIF_SOURCES={}", sources.to_string_lossy());
        }
        return;
    }
    let manifest_dir =
        std::path::PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    // crates/rundir -> the workspace root.
    let root = manifest_dir.join("../..");
    let root = root.canonicalize().unwrap_or(root);
    let p = probe::probe(&root);
    for path in &p.watch {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    if let Some(commit) = p.commit {
        println!("cargo:rustc-env=GEARBIF_GIT_COMMIT={commit}");
    }
    if let Some(sources) = p.sources {
        println!("cargo:rustc-env=GEARBIF_SOURCES={sources}");
    }
}

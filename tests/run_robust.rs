//! Runs that nobody can break (issue 13): a second process on a busy directory is refused (exit
//! 2) and the first one's tables are those of a single run; a lock left by a killed run does not
//! block its resume, and the partial files it left are removed; a resume by another build is
//! refused unless `--allow-engine-change`; SIGTERM and SIGINT keep every finished chunk, exit
//! 143 and 130, and `--resume` then gives the tables of an uninterrupted run.

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn chunk_count(out: &Path) -> usize {
    std::fs::read_dir(out.join("chunks"))
        .map(|rd| {
            rd.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("tasks-")).count()
        })
        .unwrap_or(0)
}

/// Every file under `dir` whose name ends with `suffix`.
fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().ends_with(suffix) {
                out.push(p);
            }
        }
    }
    out
}

fn start(job: &str, out: &Path, extra: &[&str]) -> Child {
    bin()
        .args(["run", job, "--out", out.to_str().unwrap(), "--quiet", "--no-plots"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `until` holds, failing if `child` ends first or it takes over two minutes.
fn wait_for(child: &mut Child, what: &str, until: impl Fn() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while !until() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status:?}) before {what}");
        }
        assert!(Instant::now() < deadline, "no {what} after two minutes");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn reference(dir: &Path) -> PathBuf {
    let out = dir.join("reference");
    ok(&gearbif(&["run", &job("resume.toml"), "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]));
    out
}

fn refused(out: &Output, needles: &[&str]) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "expected exit 2, stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    err
}

#[test]
fn a_second_run_on_a_busy_directory_gets_exit_2_and_the_first_run_is_not_disturbed() {
    let dir = scratch("robust-busy");
    let reference = reference(&dir);
    let out = dir.join("out");
    let job = job("resume.toml");
    let mut first = start(&job, &out, &["--threads", "1"]);
    // The manifest is written under the lock, so once it is there the lock is held.
    wait_for(&mut first, "the manifest", || out.join("manifest.json").is_file());
    let pid = format!("pid {}, started ", first.id());
    let s = out.to_str().unwrap();
    refused(
        &gearbif(&["run", &job, "--out", s, "--resume", "--quiet"]),
        &["is in use by gearbif (", &pid, "gearbif run"],
    );
    // A shard is refused too (for what the directory holds: an unsharded run).
    refused(&gearbif(&["run", &job, "--out", s, "--shard", "0/2", "--resume", "--quiet"]), &[s]);
    refused(&gearbif(&["merge", s, "--quiet"]), &["is in use by gearbif", &pid]);
    refused(&gearbif(&["plot", s, "--quiet"]), &["is in use by gearbif", &pid]);
    let output = first.wait_with_output().unwrap();
    assert!(output.status.success(), "the first run failed: {}", stderr(&output));
    assert_eq!(tables_bytes(&out), tables_bytes(&reference), "the tables differ from a single run's");
    // Released at the end: the directory can be resumed (complete) and plotted.
    ok(&gearbif(&["run", &job, "--out", s, "--resume", "--quiet", "--no-plots"]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scratch directory with the reference run, and a run of `resume.toml` into `out` killed
/// with SIGKILL (no clean-up at all) after two chunks: `(dir, reference, out, job, pid)`.
fn killed_run(name: &str) -> (PathBuf, PathBuf, PathBuf, String, u32) {
    let dir = scratch(name);
    let reference = reference(&dir);
    let out = dir.join("out");
    let job = job("resume.toml");
    let mut child = start(&job, &out, &[]);
    wait_for(&mut child, "two chunks", || chunk_count(&out) >= 2);
    child.kill().unwrap();
    child.wait().unwrap();
    (dir, reference, out, job, child.id())
}

#[test]
fn a_lock_left_by_a_killed_run_does_not_block_its_resume() {
    let (dir, reference, out, job, pid) = killed_run("robust-stale");
    // The dead run's name is still in the lock file, but the kernel has released the lock.
    let holder = std::fs::read_to_string(out.join("gearbif.lock")).unwrap();
    assert!(holder.contains(&format!("\"pid\":{pid}")), "{holder}");
    // Half-written files of the dead process (and of an older build's naming).
    let stale = [out.join("strobe/part-000031.parquet.4194000-7.partial"), out.join("manifest.json.partial")];
    for p in &stale {
        std::fs::write(p, b"cut off").unwrap();
    }
    ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume", "--quiet", "--no-plots"]));
    for p in &stale {
        assert!(!p.exists(), "{} is left", p.display());
    }
    assert!(files_ending(&out, ".partial").is_empty());
    assert_eq!(tables_bytes(&out), tables_bytes(&reference));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_resume_by_another_build_is_refused_unless_allowed_and_then_recorded() {
    let (dir, reference, out, job, _) = killed_run("robust-engine");
    // As if an older build had started the run.
    let mut m = manifest(&out);
    let this = m["engine"].clone();
    m["engine"]["version"] = "0.0.1-old".into();
    m["engine"]["git_commit"] = "0123abc".into();
    std::fs::write(out.join("manifest.json"), serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let before = chunk_count(&out);

    let s = out.to_str().unwrap();
    refused(
        &gearbif(&["run", &job, "--out", s, "--resume", "--quiet"]),
        &["cannot resume", "gearbif 0.0.1-old (commit 0123abc)", "--allow-engine-change"],
    );
    assert_eq!(chunk_count(&out), before, "a refused resume computed chunks");
    assert_eq!(manifest(&out)["engine"]["version"], "0.0.1-old", "a refused resume rewrote the manifest");

    ok(&gearbif(&["run", &job, "--out", s, "--resume", "--allow-engine-change", "--quiet", "--no-plots"]));
    let m = manifest(&out);
    assert_eq!(m["state"], "complete");
    assert_eq!(m["engine"], this, "the manifest names the build that finished the run");
    assert_eq!(m["previous_engines"][0]["version"], "0.0.1-old");
    assert_eq!(m["previous_engines"][0]["git_commit"], "0123abc");
    // Both "builds" are this one in truth, so the rows are those of a single run.
    assert_eq!(tables_bytes(&out), tables_bytes(&reference));
    // An uninterrupted run records no other build.
    assert!(manifest(&reference).get("previous_engines").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_resume_by_a_build_from_other_sources_of_the_same_commit_is_refused_unless_allowed() {
    let (dir, reference, out, job, _) = killed_run("robust-sources");
    let this = manifest(&out)["engine"].clone();
    let sources = this["sources"].as_str().expect("the engine records its sources").to_string();
    assert!(
        sources == "clean"
            || sources.starts_with("modified-")
            || (sources == "unknown" && this["git_commit"] == "unknown"),
        "{this}"
    );
    let s = out.to_str().unwrap();
    let other_dirty = if sources == "modified-0123456789abcdef" {
        "modified-fedcba9876543210"
    } else {
        "modified-0123456789abcdef"
    };
    // As if the run had been started by a build of this commit and version from other sources:
    // clean where this one is modified and the other way round, another modification, or a
    // build that did not record its sources.
    let fakes: Vec<Option<&str>> =
        vec![Some(if sources == "clean" { other_dirty } else { "clean" }), Some(other_dirty), None];
    for fake in fakes {
        let mut m = manifest(&out);
        match fake {
            Some(f) => m["engine"]["sources"] = f.into(),
            None => {
                m["engine"].as_object_mut().unwrap().remove("sources");
            }
        }
        std::fs::write(out.join("manifest.json"), serde_json::to_string_pretty(&m).unwrap()).unwrap();
        let before = chunk_count(&out);
        let err = refused(
            &gearbif(&["run", &job, "--out", s, "--resume", "--quiet"]),
            &["cannot resume", "--allow-engine-change"],
        );
        let said = match fake {
            Some("clean") => format!("(commit {}), and this is", this["git_commit"].as_str().unwrap()),
            Some(f) => format!("from modified sources ({})", f.strip_prefix("modified-").unwrap()),
            None => "(sources unrecorded)".to_string(),
        };
        assert!(err.contains(&said), "{fake:?}: stderr lacks {said:?}: {err}");
        assert_eq!(chunk_count(&out), before, "a refused resume computed chunks");
    }
    ok(&gearbif(&["run", &job, "--out", s, "--resume", "--allow-engine-change", "--quiet", "--no-plots"]));
    let m = manifest(&out);
    assert_eq!(m["engine"], this, "the manifest names the build that finished the run");
    assert_eq!(m["previous_engines"][0]["sources"], "unrecorded", "{m}");
    assert_eq!(tables_bytes(&out), tables_bytes(&reference));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Sends `signal` to the run once it has written a few chunks; it must exit `code`, keep every
/// finished chunk (and no partial file), say how to resume, and resume to the reference tables.
fn stopped_by(signal: &str, code: i32, name: &str) {
    let dir = scratch(&format!("robust-{name}"));
    let reference = reference(&dir);
    let out = dir.join("out");
    let job = job("resume.toml");
    let mut child = start(&job, &out, &[]);
    wait_for(&mut child, "three chunks", || chunk_count(&out) >= 3);
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(code), "stderr: {err}");
    assert!(err.contains(&format!("interrupted by {name}")) && err.contains("--resume"), "{err}");
    assert!(files_ending(&out, ".partial").is_empty(), "partial files are left");
    let m = manifest(&out);
    assert_eq!(m["state"], "running");
    let kept = chunk_count(&out);
    assert!(kept >= 3, "finished chunks were lost");
    assert_eq!(m["chunks"]["done"], kept as u64, "the manifest does not count the chunks kept");
    assert!(err.contains(&format!("{kept} of 32 chunks are done and kept")), "{err}");

    let resumed = ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume", "--no-plots"]));
    assert!(resumed.contains(&format!("{kept} of 32 chunks already done")), "{resumed}");
    assert_eq!(tables_bytes(&out), tables_bytes(&reference));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_keeps_the_finished_chunks_and_exits_143() {
    stopped_by("-TERM", 143, "SIGTERM");
}

#[test]
fn sigint_keeps_the_finished_chunks_and_exits_130() {
    stopped_by("-INT", 130, "SIGINT");
}

#[test]
fn shards_run_at_once_into_one_directory_but_the_same_shard_twice_does_not() {
    let dir = scratch("robust-shards");
    let reference = reference(&dir);
    let out = dir.join("out");
    let job = job("resume.toml");
    let s = out.to_str().unwrap();
    let mut first = start(&job, &out, &["--shard", "0/2", "--threads", "1"]);
    wait_for(&mut first, "the shard's manifest", || out.join("shards/shard-0000-of-0002.json").is_file());
    let pid = format!("pid {}, started ", first.id());
    refused(
        &gearbif(&["run", &job, "--out", s, "--shard", "0/2", "--resume", "--quiet"]),
        &["is in use by gearbif (", &pid, "gearbif run --shard 0/2"],
    );
    refused(&gearbif(&["run", &job, "--out", s, "--resume", "--quiet"]), &[s]);
    refused(&gearbif(&["merge", s, "--quiet"]), &["is in use by gearbif", &pid]);
    // The other shard runs beside it.
    ok(&gearbif(&["run", &job, "--out", s, "--shard", "1/2", "--quiet"]));
    let output = first.wait_with_output().unwrap();
    assert!(output.status.success(), "shard 0/2 failed: {}", stderr(&output));
    ok(&gearbif(&["merge", s, "--quiet", "--no-plots"]));
    assert_eq!(tables_bytes(&out), tables_bytes(&reference), "the merged tables differ from a single run's");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_of_another_build_merge_only_when_allowed_and_are_then_recorded() {
    let dir = scratch("robust-merge-engine");
    let job = job("shard-small.toml");
    let (single, out) = (dir.join("single"), dir.join("out"));
    let s = out.to_str().unwrap();
    ok(&gearbif(&["run", &job, "--out", single.to_str().unwrap(), "--quiet", "--no-plots"]));
    for shard in ["0/2", "1/2"] {
        ok(&gearbif(&["run", &job, "--out", s, "--shard", shard, "--quiet"]));
    }
    // As if shard 1 had been run by an older build.
    let path = out.join("shards/shard-0001-of-0002.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    m["engine"]["version"] = "0.0.1-old".into();
    std::fs::write(&path, serde_json::to_string_pretty(&m).unwrap()).unwrap();

    refused(&gearbif(&["merge", s, "--quiet"]), &["different builds", "0.0.1-old", "--allow-engine-change"]);
    assert!(!out.join("manifest.json").exists(), "a refused merge wrote the manifest");
    // What a killed merge left half-written goes.
    let cut_off = out.join("tasks.parquet.4194000-1.partial");
    std::fs::write(&cut_off, b"cut off").unwrap();
    ok(&gearbif(&["merge", s, "--allow-engine-change", "--quiet", "--no-plots"]));
    assert!(!cut_off.exists(), "a killed merge's partial file is left");
    let merged = manifest(&out);
    assert_eq!(merged["state"], "complete");
    assert_eq!(merged["engine"], manifest(&single)["engine"]);
    assert_eq!(merged["previous_engines"].as_array().map(Vec::len), Some(1), "{merged}");
    assert_eq!(merged["previous_engines"][0]["version"], "0.0.1-old");
    assert_eq!(tables_bytes(&out), tables_bytes(&single));
    let _ = std::fs::remove_dir_all(&dir);
}

//! `gearbif continue` follows `gearbif run`'s directory policy (SPEC §9): it refuses a finished
//! sweep's directory, one a live run holds, another continuation job's, and a user's non-empty
//! one, each with exit 2, a message that says why, and every file there unchanged byte for byte
//! (contents and mtimes); it replaces the output of its own job; `gearbif run` refuses a
//! continuation's directory likewise.

mod run_support;
use run_support::*;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// A quick continuation job (see `run_support`).
const LINEAR: &str = LINEAR_CONTINUATION;

/// Every file and directory under `dir`: its contents (none for a directory) and mtime.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, SystemTime)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let mtime = std::fs::metadata(&p).unwrap().modified().unwrap();
            let bytes = if p.is_dir() {
                stack.push(p.clone());
                Vec::new()
            } else {
                std::fs::read(&p).unwrap()
            };
            out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), (bytes, mtime));
        }
    }
    out
}

fn write_job(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    s(&path).to_string()
}

fn cont(job: &str, out: &Path) -> std::process::Output {
    gearbif(&["continue", job, "--out", s(out), "--quiet", "--no-plots"])
}

/// `continue JOB --out DIR` exits 2 with every needle in its message, and changes nothing in DIR.
fn refused(job: &str, out: &Path, needles: &[&str]) {
    let before = snapshot(out);
    assert!(!before.is_empty(), "the case needs files in {}", out.display());
    let r = cont(job, out);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    assert!(snapshot(out) == before, "{}: files changed by a refused continue: {err}", out.display());
}

#[test]
fn a_finished_sweeps_directory_is_refused_and_stays_resumable() {
    let dir = scratch("cdirs-sweep");
    let job = write_job(&dir, "c.toml", LINEAR);
    let out = dir.join("sweep");
    let sweep = crate::job("small-noisy.toml");
    ok(&gearbif(&["run", &sweep, "--out", s(&out), "--quiet", "--no-plots"]));
    refused(&job, &out, &[s(&out), "holds the output of a sweep", "'small-noisy'", "complete"]);
    // Its manifest is the sweep's still: a resume finds it complete.
    let err = ok(&gearbif(&["run", &sweep, "--out", s(&out), "--resume", "--no-plots"]));
    assert!(err.contains("already complete"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Takes `dir/gearbif.lock` as a live `gearbif run` would: the lock, and its holder's name.
fn hold_lock(dir: &Path) -> std::fs::File {
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(dir.join("gearbif.lock"))
        .unwrap();
    f.try_lock().unwrap();
    f.set_len(0).unwrap();
    let holder =
        format!("{{\"pid\":{},\"started_unix\":1797360001.0,\"command\":\"run\"}}\n", std::process::id());
    f.write_all(holder.as_bytes()).unwrap();
    f
}

#[test]
fn a_directory_a_live_run_holds_is_refused() {
    let dir = scratch("cdirs-live");
    let job = write_job(&dir, "c.toml", LINEAR);
    // A run under way: its manifest says running, and it holds the lock.
    let out = dir.join("live");
    ok(&gearbif(&["run", &crate::job("small-noisy.toml"), "--out", s(&out), "--quiet", "--no-plots"]));
    let mut m = manifest(&out);
    m["state"] = "running".into();
    std::fs::write(out.join("manifest.json"), serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let lock = hold_lock(&out);
    refused(&job, &out, &["holds the output of a sweep", "running"]);
    drop(lock);

    // The lock alone refuses even the continuation's own directory, naming the holder.
    let own = dir.join("own");
    ok(&cont(&job, &own));
    let lock = hold_lock(&own);
    let pid = format!("pid {}, started 2026-12-15 18:40:01 UTC: gearbif run", std::process::id());
    refused(&job, &own, &["is in use by gearbif", &pid]);
    drop(lock);
    ok(&cont(&job, &own));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn another_continuations_directory_is_refused_and_its_own_is_replaced() {
    let dir = scratch("cdirs-other");
    let job = write_job(&dir, "c.toml", LINEAR);
    let out = dir.join("out");
    ok(&cont(&job, &out));
    let first = std::fs::read(out.join("branches.parquet")).unwrap();
    let fingerprint = manifest(&out)["fingerprint"].as_str().unwrap().to_string();
    assert_eq!(manifest(&out)["format"], "gearbif-continuation/1");

    // Another job, even of the same name: its normalised job differs.
    let other = write_job(&dir, "other.toml", &LINEAR.replace("[3.8, 4.2]", "[3.9, 4.1]"));
    refused(
        &other,
        &out,
        &["another continuation job", "'continue-linear' from", &fingerprint, "other.toml"],
    );
    let renamed = write_job(&dir, "renamed.toml", &LINEAR.replace("continue-linear", "renamed"));
    refused(&renamed, &out, &["another continuation job"]);

    // The same job again replaces its output, with the same rows.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let before = std::fs::metadata(out.join("manifest.json")).unwrap().modified().unwrap();
    ok(&cont(&job, &out));
    assert!(std::fs::metadata(out.join("manifest.json")).unwrap().modified().unwrap() > before);
    assert_eq!(std::fs::read(out.join("branches.parquet")).unwrap(), first);
    // A job file that only spells out defaults is the same job.
    let same = write_job(&dir, "same.toml", &format!("{LINEAR}switch = true\n"));
    ok(&cont(&same, &out));

    // `gearbif run` refuses a continuation's directory too.
    let before = snapshot(&out);
    let r = gearbif(&["run", &crate::job("small-noisy.toml"), "--out", s(&out), "--quiet", "--no-plots"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("holds the output of a continuation"), "{}", stderr(&r));
    assert!(snapshot(&out) == before);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_users_non_empty_directory_is_refused() {
    let dir = scratch("cdirs-user");
    let job = write_job(&dir, "c.toml", LINEAR);
    let out = dir.join("mine");
    std::fs::create_dir_all(out.join("data")).unwrap();
    std::fs::write(out.join("data/measurements.csv"), "1,2\n").unwrap();
    std::fs::write(out.join("notes.txt"), "my notes\n").unwrap();
    refused(&job, &out, &["is not empty", "data"]);
    // A manifest.json of the user's own is no gearbif output either.
    std::fs::write(out.join("manifest.json"), "{\"mine\": true}\n").unwrap();
    refused(&job, &out, &["is not empty", "manifest.json that no gearbif wrote"]);
    // A file where the directory should be.
    let file = out.join("notes.txt");
    let r = cont(&job, &file);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("is not a directory"), "{}", stderr(&r));
    // An empty directory is written into.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    ok(&cont(&job, &empty));
    assert!(empty.join("branches.parquet").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

//! Resume: a `gearbif run` killed with SIGKILL at any moment, then resumed with `--resume`,
//! ends with the tables of an uninterrupted run; finished chunks are not recomputed; a
//! different job or a foreign directory is refused with exit code 2.

mod run_support;
use run_support::*;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant, SystemTime};

const TASKS: u64 = 96;
const CHUNK: u64 = 3;

fn chunk_files(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out.join("chunks"))
        .map(|rd| rd.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    v.retain(|n| n.ends_with(".parquet"));
    v.sort();
    v
}

/// Starts `gearbif run` and kills it with SIGKILL once `until` holds (or the run ends).
fn run_and_kill(job: &str, out: &Path, resume: bool, until: impl Fn() -> bool) -> bool {
    let mut cmd = bin();
    cmd.args(["run", job, "--out", out.to_str().unwrap(), "--quiet"]);
    if resume {
        cmd.arg("--resume");
    }
    let mut child = cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "the run failed on its own: {status:?}");
            return false;
        }
        if until() {
            child.kill().unwrap(); // SIGKILL on unix
            child.wait().unwrap();
            return true;
        }
        assert!(Instant::now() < deadline, "the run took too long");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn reference(dir: &Path) -> std::path::PathBuf {
    let out = dir.join("reference");
    ok(&gearbif(&["run", &job("resume.toml"), "--out", out.to_str().unwrap(), "--quiet"]));
    out
}

fn assert_same_tables(a: &Path, b: &Path) {
    let (ta, tb) = (table(&[a.join("tasks.parquet")]), table(&[b.join("tasks.parquet")]));
    assert_eq!(ta.rows.len() as u64, TASKS);
    assert_eq!(ta, tb, "tasks.parquet differs");
    let (sa, sb) = (table(&strobe_parts(a)), table(&strobe_parts(b)));
    assert_eq!(sa.rows.len() as u64, TASKS * 50);
    assert_eq!(sa, sb, "the strobe rows differ");
    let mut keys: Vec<(u64, u64)> = sb.rows.iter().map(|r| (r[0].u64(), r[1].u64())).collect();
    let n = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n, "duplicate strobe rows");
    assert_eq!(tables_bytes(a), tables_bytes(b), "the files differ byte for byte");
}

#[test]
fn killed_mid_run_and_resumed_gives_the_uninterrupted_tables_without_recomputing() {
    let dir = scratch("resume-kill");
    let out = dir.join("out");
    let job = job("resume.toml");

    // Kill once a few chunks are written.
    let killed = run_and_kill(&job, &out, false, || chunk_files(&out).len() >= 4);
    assert!(killed, "the run finished before it could be killed");
    let done_before = chunk_files(&out);
    assert!(done_before.len() < (TASKS / CHUNK) as usize, "killed after the last chunk");
    let m = manifest(&out);
    assert_eq!(m["state"], "running");
    // The strobe parts of the finished chunks, with their modification times.
    let parts_before: Vec<(String, SystemTime)> = done_before
        .iter()
        .map(|name| {
            let part = out.join("strobe").join(name.replace("tasks-", "part-"));
            let mtime =
                std::fs::metadata(&part).expect("a done chunk has its strobe part").modified().unwrap();
            (part.display().to_string(), mtime)
        })
        .collect();

    // Without --resume the directory is refused.
    let refused = gearbif(&["run", &job, "--out", out.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(stderr(&refused).contains("--resume"), "{}", stderr(&refused));

    // Resume to the end.
    let err = ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume"]));
    let skipped = done_before.len() as u64;
    let computed = TASKS - skipped * CHUNK;
    assert!(
        err.contains(&format!("computed {computed} tasks"))
            && err.contains(&format!("{skipped} of 32 chunks already done")),
        "the resumed run computes exactly the missing chunks: {err}"
    );
    for (part, mtime) in parts_before {
        assert_eq!(std::fs::metadata(&part).unwrap().modified().unwrap(), mtime, "{part} was rewritten");
    }
    let m = manifest(&out);
    assert_eq!(m["state"], "complete");
    assert_eq!(m["chunks"]["done"], 32);
    assert_eq!(m["timings"]["invocations"], 2);

    assert_same_tables(&reference(&dir), &out);

    // Resuming a complete run does nothing.
    let again = ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume"]));
    assert!(again.contains("already complete"), "{again}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn killed_at_any_moment_resumes_to_the_same_tables() {
    let dir = scratch("resume-any");
    let out = dir.join("out");
    let job = job("resume.toml");
    // Kills at moments from right after the start (before any file exists) to late in the run,
    // each invocation resuming the last.
    let (mut killed, mut mid_run) = (0, 0);
    for (i, delay_ms) in [0u64, 5, 40, 300, 600, 900, 1500].into_iter().enumerate() {
        let start = Instant::now();
        if run_and_kill(&job, &out, i > 0, || start.elapsed() >= Duration::from_millis(delay_ms)) {
            killed += 1;
            // Killed with finished chunks on disk and the job not done: a kill mid-run.
            let chunks = std::fs::read_dir(out.join("chunks")).map_or(0, |d| d.count());
            if chunks > 0 && !out.join("tasks.parquet").exists() {
                mid_run += 1;
            }
        }
        assert!(!out.join("tasks.parquet.partial").exists() || !out.join("tasks.parquet").exists());
    }
    // The test tests resumption only if the kills happened, some of them mid-run.
    assert!(killed >= 3 && mid_run >= 1, "{killed} invocations killed, {mid_run} mid-run");
    ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume", "--quiet"]));
    assert_same_tables(&reference(&dir), &out);
    for p in strobe_parts(&out) {
        assert!(!p.display().to_string().ends_with(".partial"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resuming_with_a_different_job_is_refused() {
    let dir = scratch("resume-other");
    let out = dir.join("out");
    ok(&gearbif(&["run", &job("small-noisy.toml"), "--out", out.to_str().unwrap(), "--quiet"]));
    let before = tables_bytes(&out);
    for resume in [true, false] {
        let mut args = vec!["run", "JOB", "--out", out.to_str().unwrap()];
        let other = job("resume.toml");
        args[1] = &other;
        if resume {
            args.push("--resume");
        }
        let r = gearbif(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{err}");
        assert!(
            err.contains("different job") && err.contains("small-noisy") && !err.contains("panicked"),
            "{err}"
        );
    }
    // A changed job file under the same name is a different job too.
    let edited = dir.join("edited.toml");
    let text =
        std::fs::read_to_string(job("small-noisy.toml")).unwrap().replace("record = 30", "record = 31");
    std::fs::write(&edited, text).unwrap();
    let r = gearbif(&["run", edited.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("fingerprint"), "{}", stderr(&r));
    // Issue #32: the refusal names the first key that differs, with both values.
    assert!(
        stderr(&r).contains("differ first at run.record: 30 in the directory's job, 31 in this one"),
        "{}",
        stderr(&r)
    );
    assert_eq!(tables_bytes(&out), before, "a refused run leaves the directory alone");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_directory_with_other_files_is_refused() {
    let dir = scratch("foreign");
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    for resume in [false, true] {
        let mut args =
            vec!["run".to_string(), job("small-noisy.toml"), "--out".into(), dir.display().to_string()];
        if resume {
            args.push("--resume".into());
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = gearbif(&args);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("not empty"), "{}", stderr(&r));
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Cuts the last byte off `path`.
fn truncate_by_one_byte(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    std::fs::write(path, &bytes[..bytes.len() - 1]).unwrap();
}

/// Issue #32: a chunk file cut short made every `--resume` compute all the other chunks and
/// then fail on it, until it was removed by hand. Now the resume reads the done chunks back
/// first, names the damaged ones, computes them alone, and ends with the uninterrupted tables.
#[test]
fn a_damaged_chunk_is_named_at_resume_and_recomputed_alone() {
    let dir = scratch("resume-damaged");
    let out = dir.join("out");
    let job = job("resume.toml");
    let killed = run_and_kill(&job, &out, false, || chunk_files(&out).len() >= 5);
    assert!(killed, "the run finished before it could be killed");
    let done: Vec<String> = chunk_files(&out).into_iter().filter(|n| n.starts_with("tasks-")).collect();
    assert!(done.len() >= 5 && done.len() < (TASKS / CHUNK) as usize, "{done:?}");
    // One chunk's task rows and another's strobe part, each one byte short.
    let tasks_file = out.join("chunks").join(&done[1]);
    let strobe_file = out.join("strobe").join(done[3].replace("tasks-", "part-"));
    truncate_by_one_byte(&tasks_file);
    truncate_by_one_byte(&strobe_file);
    let kept: Vec<(std::path::PathBuf, SystemTime)> = [0, 2, 4]
        .iter()
        .map(|&i| out.join("strobe").join(done[i].replace("tasks-", "part-")))
        .map(|p| {
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            (p, t)
        })
        .collect();

    let err = ok(&gearbif(&["run", &job, "--out", out.to_str().unwrap(), "--resume"]));
    for damaged in [&tasks_file, &strobe_file] {
        let name = damaged.file_name().unwrap().to_string_lossy();
        assert!(err.contains(&*name) && err.contains("computing it again"), "names {name}: {err}");
    }
    // Exactly the chunks not done, and the two damaged ones, are computed.
    let skipped = done.len() as u64 - 2;
    let computed = TASKS - skipped * CHUNK;
    assert!(
        err.contains(&format!("computed {computed} tasks"))
            && err.contains(&format!("{skipped} of 32 chunks already done")),
        "{err}"
    );
    for (p, t) in kept {
        assert_eq!(std::fs::metadata(&p).unwrap().modified().unwrap(), t, "{} was rewritten", p.display());
    }
    assert_same_tables(&reference(&dir), &out);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same for a shard that was complete: resumed, it recomputes its damaged chunk alone, and
/// the merge gives the tables of an unsharded run (a single shard owns every chunk, so no kill
/// is needed to leave chunk files behind).
#[test]
fn a_complete_shard_with_a_damaged_chunk_recomputes_it_on_resume() {
    let dir = scratch("resume-damaged-shard");
    let out = dir.join("out");
    let job = job("resume.toml");
    let o = out.to_str().unwrap();
    ok(&gearbif(&["run", &job, "--out", o, "--shard", "0/1", "--quiet"]));
    let tasks_file = out.join("chunks").join("tasks-000005.parquet");
    truncate_by_one_byte(&tasks_file);
    // The merge refuses it, naming the file.
    let refused = gearbif(&["merge", o, "--no-plots"]);
    assert_ne!(refused.status.code(), Some(0));
    assert!(stderr(&refused).contains("tasks-000005.parquet"), "{}", stderr(&refused));
    let err = ok(&gearbif(&["run", &job, "--out", o, "--shard", "0/1", "--resume"]));
    assert!(err.contains("tasks-000005.parquet") && err.contains("chunk 5 is damaged"), "{err}");
    assert!(err.contains(&format!("computed {CHUNK} tasks")), "{err}");
    ok(&gearbif(&["merge", o, "--no-plots", "--quiet"]));
    assert_same_tables(&reference(&dir), &out);
    let _ = std::fs::remove_dir_all(&dir);
}

//! Malformed job files: every one in tests/jobs/bad/ makes `gearbif check` and `gearbif run`
//! exit with code 2 and a message naming the file, the key, the line and the problem, as its
//! header comments say; nothing panics and no output directory is made.

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};

/// What a bad job's header says its error must contain.
#[derive(Debug, Default)]
struct Expect {
    key: Option<String>,
    line: Option<usize>,
    message: String,
}

fn expectations(path: &Path) -> Expect {
    let text = std::fs::read_to_string(path).unwrap();
    let mut e = Expect::default();
    for line in text.lines().take_while(|l| l.starts_with('#')) {
        let line = line.trim_start_matches('#').trim();
        if let Some(v) = line.strip_prefix("expect-key:") {
            e.key = Some(v.trim().to_string());
        } else if let Some(v) = line.strip_prefix("expect-line:") {
            e.line = Some(v.trim().parse().unwrap());
        } else if let Some(v) = line.strip_prefix("expect-message:") {
            e.message = v.trim().to_string();
        }
    }
    assert!(!e.message.is_empty(), "{}: no expect-message header", path.display());
    e
}

fn bad_jobs() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/jobs/bad");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    v.sort();
    v
}

fn assert_rejected(path: &Path, expect: &Expect, out_root: &Path) {
    let file = path.to_str().unwrap();
    let out = out_root.join(path.file_stem().unwrap());
    for args in [vec!["check", file], vec!["run", file, "--out", out.to_str().unwrap()]] {
        let r = gearbif(&args);
        let err = stderr(&r);
        let what = format!("gearbif {} {}: stderr {err:?}", args[0], path.display());
        assert_eq!(r.status.code(), Some(2), "{what}");
        assert!(!err.contains("panicked"), "{what}");
        assert!(r.stdout.is_empty(), "{what}: nothing on stdout");
        assert!(err.contains(file), "{what}: the message names the file");
        if let Some(line) = expect.line {
            assert!(err.contains(&format!("{file}:{line}:")), "{what}: the message names line {line}");
        }
        if let Some(key) = &expect.key {
            assert!(err.contains(&format!(": {key}: ")), "{what}: the message names the key {key}");
        }
        assert!(err.contains(&expect.message), "{what}: the message says {:?}", expect.message);
        assert_eq!(err.lines().count(), 1, "{what}: one line");
    }
    assert!(!out.exists(), "a bad job makes no output directory");
}

#[test]
fn every_bad_job_is_rejected_with_exit_code_2_and_a_located_message() {
    let jobs = bad_jobs();
    assert!(jobs.len() >= 12, "only {} bad jobs", jobs.len());
    let names: Vec<String> =
        jobs.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for must in [
        "unknown-key.toml",
        "wrong-type.toml",
        "no-such-axis.toml",
        "empty-range.toml",
        "negative-tolerance.toml",
        "duty-out-of-range.toml",
        "broken-toml.toml",
    ] {
        assert!(names.iter().any(|n| n == must), "tests/jobs/bad/{must} is missing");
    }
    let scratch = scratch("bad-jobs");
    for path in &jobs {
        assert_rejected(path, &expectations(path), &scratch);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

#[test]
fn a_job_file_that_is_not_utf8_is_rejected() {
    let dir = scratch("not-utf8");
    let path = dir.join("latin1.toml");
    // "name = \"caf\xe9\"" in Latin-1: byte 0xE9 is not UTF-8 on its own.
    let mut bytes = b"# Latin-1, not UTF-8\n".to_vec();
    bytes.extend_from_slice(b"name = \"caf\xe9\"\n[sweep]\ninitial = { list = [[-9.0, 1.0]] }\n");
    std::fs::write(&path, bytes).unwrap();
    let expect = Expect { key: None, line: Some(2), message: "not UTF-8".into() };
    assert_rejected(&path, &expect, &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_files_and_bad_arguments_exit_2() {
    let dir = scratch("bad-args");
    let missing = dir.join("nope.toml");
    for args in [
        vec!["check", missing.to_str().unwrap()],
        vec!["run", missing.to_str().unwrap()],
        vec!["run", "--threads", "two", "x.toml"],
        vec!["run"],
    ] {
        let r = gearbif(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"));
    }
    let r = gearbif(&[
        "run",
        &job("small-noisy.toml"),
        "--threads",
        "0",
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--threads"));
    let _ = std::fs::remove_dir_all(&dir);
}

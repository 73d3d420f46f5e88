//! Damaged run directories (issue #14, defect 5): every file read back is checked, so `plot`,
//! `merge` and `run --resume` exit 1 or 2 naming the file, and never panic (exit 101).

mod run_support;
use arrow_array::{Array, RecordBatch, UInt32Array};
use parquet::arrow::ArrowWriter;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use run_support::*;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::{Arc, OnceLock};

/// A failure that names the file, with no panic.
fn fails_naming(out: &Output, file: &str) {
    let err = stderr(out);
    assert!(matches!(out.status.code(), Some(1 | 2)), "exit {:?}: {err}", out.status.code());
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(file), "the message names {file}: {err}");
}

/// The job of tests/jobs/shard-small.toml, or a copy with another seed (another job).
fn job_file(dir: &Path, other: bool) -> String {
    let job = job("shard-small.toml");
    if !other {
        return job;
    }
    let path = dir.join("other.toml");
    std::fs::write(&path, std::fs::read_to_string(&job).unwrap().replace("seed = 11", "seed = 12")).unwrap();
    s(&path).to_string()
}

/// Finished runs and unmerged shards of two jobs, made once for all the tests.
struct Fixtures {
    root: PathBuf,
    /// Finished runs: this job's and another's.
    run: [PathBuf; 2],
    /// Both shards of a 2-way split run, not merged: this job's and another's.
    sharded: [PathBuf; 2],
    jobs: [String; 2],
}

fn fixtures() -> &'static Fixtures {
    static F: OnceLock<Fixtures> = OnceLock::new();
    F.get_or_init(|| {
        let root = scratch("damaged");
        let jobs = [job_file(&root, false), job_file(&root, true)];
        let run = [root.join("run-a"), root.join("run-b")];
        let sharded = [root.join("sharded-a"), root.join("sharded-b")];
        for i in 0..2 {
            ok(&gearbif(&["run", &jobs[i], "--out", s(&run[i]), "--quiet", "--no-plots"]));
            for sh in ["0/2", "1/2"] {
                ok(&gearbif(&["run", &jobs[i], "--out", s(&sharded[i]), "--shard", sh, "--quiet"]));
            }
        }
        Fixtures { root, run, sharded, jobs }
    })
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// Every file of a directory, relative to it, in name order.
fn files(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

#[test]
fn plot_names_a_strobe_part_of_a_larger_job() {
    let f = fixtures();
    let dir = f.root.join("foreign-part");
    copy_dir(&f.run[0], &dir);
    // small-noisy has 24 tasks in 5 chunks: its last part holds tasks 20..24, beyond this job's 12.
    let big = f.root.join("big");
    if !big.join("manifest.json").is_file() {
        ok(&gearbif(&["run", &job("small-noisy.toml"), "--out", s(&big), "--quiet", "--no-plots"]));
    }
    std::fs::copy(big.join("strobe/part-000004.parquet"), dir.join("strobe/part-000004.parquet")).unwrap();
    fails_naming(&gearbif(&["plot", s(&dir)]), "strobe");
    // In place of one of its own parts: written for another job.
    std::fs::remove_file(dir.join("strobe/part-000004.parquet")).unwrap();
    std::fs::copy(big.join("strobe/part-000003.parquet"), dir.join("strobe/part-000003.parquet")).unwrap();
    fails_naming(&gearbif(&["plot", s(&dir)]), "part-000003.parquet");
}

#[test]
fn merge_names_the_features_file_that_names_a_missing_attractor() {
    let f = fixtures();
    let dir = f.root.join("bad-features");
    copy_dir(&f.sharded[0], &dir);
    // The features are columns of the chunk's task rows: one task says it stopped on attractor
    // 999, which the prior does not hold.
    let path = dir.join("chunks/tasks-000001.parquet");
    let (batches, kv) = read(&path);
    let batch = &batches[0];
    let i = batch.schema().index_of("feature_stopped").expect("the chunk file holds its features");
    let stopped = batch.column(i).as_any().downcast_ref::<UInt32Array>().unwrap();
    assert!(stopped.is_null(0));
    let mut columns = batch.columns().to_vec();
    columns[i] = Arc::new(UInt32Array::from_iter((0..stopped.len()).map(|r| match r {
        0 => Some(999),
        r => stopped.is_valid(r).then(|| stopped.value(r)),
    })));
    let damaged = RecordBatch::try_new(batch.schema(), columns).unwrap();
    let kv: Vec<KeyValue> = kv.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect();
    let props = WriterProperties::builder().set_key_value_metadata(Some(kv)).build();
    let mut w =
        ArrowWriter::try_new(std::fs::File::create(&path).unwrap(), batch.schema(), Some(props)).unwrap();
    w.write(&damaged).unwrap();
    w.close().unwrap();
    fails_naming(&gearbif(&["merge", s(&dir), "--no-plots"]), "tasks-000001.parquet");
}

/// One way to damage a file.
#[derive(Debug, Clone)]
enum Damage {
    /// Cut it to this fraction of its length.
    Truncate(f64),
    Delete,
    /// Put the same file of the other job's directory in its place.
    Swap,
}

fn damage() -> impl Strategy<Value = (prop::sample::Index, Damage)> {
    let kind =
        prop_oneof![(0.0..1.0f64).prop_map(Damage::Truncate), Just(Damage::Delete), Just(Damage::Swap)];
    (any::<prop::sample::Index>(), kind)
}

/// Damages one file of `dir` (a copy of `from[0]`; `from[1]` is the other job's). Returns
/// `None`, leaving the file as it was, when the damage would change nothing a reader sees: the
/// other job has no such file or the same bytes, or the cut removes only trailing whitespace.
fn apply(dir: &Path, other: &Path, file: &Path, d: &Damage) -> Option<()> {
    let path = dir.join(file);
    match d {
        Damage::Truncate(f) => {
            let bytes = std::fs::read(&path).unwrap();
            let keep = ((bytes.len() as f64 * f) as usize).min(bytes.len().saturating_sub(1));
            // Cutting only trailing whitespace (a manifest's final newline) leaves the file
            // intact: not a damage any reader should refuse.
            if bytes[keep..].iter().all(u8::is_ascii_whitespace) {
                return None;
            }
            std::fs::write(&path, &bytes[..keep]).unwrap();
        }
        Damage::Delete => std::fs::remove_file(&path).unwrap(),
        Damage::Swap => {
            let theirs = other.join(file);
            if !theirs.is_file() {
                return None;
            }
            if std::fs::read(&theirs).unwrap() == std::fs::read(&path).unwrap() {
                return None; // the same bytes: nothing damaged
            }
            std::fs::copy(theirs, &path).unwrap();
        }
    }
    Some(())
}

/// Runs `command` on copies of `pair[0]` with one of the files it reads (`read`) damaged at
/// random, and asserts exit 1 or 2 without a panic; `deletable` says which files a command may
/// recover from losing, `redone` which it recomputes however they are damaged (exit 0).
fn property(
    name: &str,
    pair: &[PathBuf; 2],
    read: impl Fn(&Path) -> bool,
    deletable: impl Fn(&Path) -> bool,
    redone: impl Fn(&Path) -> bool,
    command: impl Fn(&Path) -> Output,
) {
    let f = fixtures();
    let candidates: Vec<PathBuf> =
        files(&pair[0]).into_iter().filter(|p| !p.to_string_lossy().contains(".lock") && read(p)).collect();
    let mut runner = TestRunner::new(Config { cases: 24, failure_persistence: None, ..Config::default() });
    runner
        .run(&damage(), |(index, d)| {
            let file = index.get(&candidates);
            let dir = f.root.join(format!("{name}-case"));
            copy_dir(&pair[0], &dir);
            if apply(&dir, &pair[1], file, &d).is_none() {
                return Ok(());
            }
            let out = command(&dir);
            let err = stderr(&out);
            prop_assert!(!err.contains("panicked"), "{file:?} {d:?}: {err}");
            let code = out.status.code();
            if redone(file) {
                prop_assert!(code == Some(0), "{file:?} {d:?}: exit {code:?}, stderr: {err}");
            } else if matches!(d, Damage::Delete) && deletable(file) {
                prop_assert!(matches!(code, Some(0..=2)), "{file:?} {d:?}: exit {code:?} {err}");
            } else {
                prop_assert!(matches!(code, Some(1 | 2)), "{file:?} {d:?}: exit {code:?}, stderr: {err}");
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn plot_of_a_damaged_run_fails_cleanly() {
    let f = fixtures();
    property("plot", &f.run, |_| true, |_| false, |_| false, |dir| gearbif(&["plot", s(dir)]));
}

#[test]
fn merge_of_damaged_shards_fails_cleanly() {
    let f = fixtures();
    property(
        "merge",
        &f.sharded,
        |_| true,
        |_| false,
        |_| false,
        |dir| gearbif(&["merge", s(dir), "--no-plots"]),
    );
}

#[test]
fn resume_of_a_damaged_shard_fails_cleanly_or_recomputes_what_was_lost() {
    // Shard 0 resumed reads the shards' manifests and its own chunks (0 and 2) back; what it
    // lost it runs again.
    let f = fixtures();
    let job = f.jobs[0].clone();
    let own = |p: &Path| {
        let name = p.to_string_lossy();
        name.starts_with("shards") || name.contains("000000.") || name.contains("000002.")
    };
    // Its own chunks' files, cut short or swapped for another job's, are named and computed
    // again (issue #32); its manifest is not.
    let chunk = |p: &Path| own(p) && !p.to_string_lossy().starts_with("shards");
    property(
        "resume",
        &f.sharded,
        own,
        |_| true,
        chunk,
        |dir| gearbif(&["run", &job, "--out", s(dir), "--shard", "0/2", "--resume", "--quiet"]),
    );
}

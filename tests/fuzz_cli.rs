//! Fuzzing the two parsers a user feeds by hand: job files (through `gearbif check`, which
//! reads, validates and calibrates a job without writing anything) and `gearbif trace`'s
//! arguments. Property: whatever the input, the binary exits 0 (accepted) or 2 (refused, with a
//! message), never panics (101, or a signal) and never hangs (a time bound per case).
//!
//! Job files are valid jobs mutated the way people and scripts get them wrong: a key deleted, a
//! value of another type, numbers out of range or not finite, huge axes, odd Unicode, a file
//! cut short. Every input that ever failed is kept in `tests/fuzz_corpus/` (`*.toml` for
//! `check`, `*.args` for `trace`, one argument a line) and replayed by
//! `the_corpus_of_past_failures_passes`.
//!
//! The case counts keep the whole file to about a minute in a debug build on two cores; the
//! seed is fixed so that CI runs the same cases every time (set `PROPTEST_CASES` for more).

mod run_support;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use run_support::bin;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};
use toml::Value;

/// No single case may take longer: a parse, a validation and a calibration of three tasks over
/// at most 200 periods each.
const TIME_BOUND: Duration = Duration::from_secs(15);

/// Runs `gearbif ARGS` and returns an error unless it exits 0 or 2 within the time bound.
fn exits_cleanly(args: &[String]) -> Result<(), String> {
    let dir = scratch_dir();
    let mut child = bin()
        .args(args)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let started = Instant::now();
    loop {
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        if started.elapsed() > TIME_BOUND {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("gearbif {args:?}: no answer within {TIME_BOUND:?}"));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if std::env::var_os("GEARBIF_FUZZ_LOG").is_some() {
        eprintln!(
            "FUZZ {} {:?} {}",
            args[0],
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).lines().next().unwrap_or("")
        );
    }
    let err = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Ok(()),
        // Refused, with a message.
        Some(2) if !err.contains("panicked") && !err.trim().is_empty() => Ok(()),
        code => Err(format!("gearbif {args:?}: exit {code:?}, stderr: {err}")),
    }
}

/// A directory for the cases' files (and for anything a case writes by accident).
fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gearbif-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn check(text: &[u8]) -> Result<(), String> {
    let path = scratch_dir().join("case.toml");
    std::fs::write(&path, text).unwrap();
    exits_cleanly(&["check".into(), path.display().to_string()])
        .map_err(|e| format!("{e}\njob file:\n{}", String::from_utf8_lossy(text)))
}

/// The valid jobs the mutations start from.
fn seeds() -> Vec<Value> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    [
        "tests/jobs/small-noisy.toml",
        "tests/jobs/basin-small.toml",
        "tests/jobs/shard-small.toml",
        "jobs/ci-small.toml",
    ]
    .iter()
    .map(|p| toml::from_str(&std::fs::read_to_string(root.join(p)).unwrap()).unwrap())
    .collect()
}

/// Every key path of a TOML value, tables and array elements included.
fn paths(v: &Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Table(t) => {
            for (k, child) in t {
                prefix.push(k.clone());
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                prefix.push(format!("#{i}"));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, k| match (v, k.strip_prefix('#')) {
        (Value::Array(a), Some(i)) => a.get_mut(i.parse::<usize>().ok()?),
        (Value::Table(t), None) => t.get_mut(k),
        _ => None,
    })
}

fn odd_strings() -> Vec<String> {
    vec![
        String::new(),
        "\u{202e}evil".into(),
        "名前".into(),
        "e\u{301}\u{301}\u{301}".into(),
        "\u{0}".into(),
        "🦀".repeat(40),
        "a".repeat(5000),
        "model.stiffness.sigma_k".into(),
        "../../etc".into(),
        "nan".into(),
    ]
}

fn odd_numbers() -> Vec<Value> {
    let f = [
        0.0,
        -0.0,
        -1.0,
        1e-320,
        1e308,
        -1e308,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        7.0,
        0.5,
        6.3,
        1e12,
    ];
    let i = [0, -1, 1, 2, 3, 1 << 31, 1 << 32, 1 << 53, 1_000_000_000_000, i64::MAX, i64::MIN];
    f.iter().map(|&x| Value::Float(x)).chain(i.iter().map(|&n| Value::Integer(n))).collect()
}

/// A replacement value of any type.
fn any_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        prop::sample::select(odd_numbers()),
        prop::sample::select(odd_strings()).prop_map(Value::String),
        any::<bool>().prop_map(Value::Boolean),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(odd_strings()), inner), 0..3)
                .prop_map(|kv| Value::Table(kv.into_iter().collect())),
        ]
    })
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(prop::sample::Index),
    Replace(prop::sample::Index, Value),
    /// An axis or a grid of this many values.
    Huge(prop::sample::Index, i64),
    RenameKey(prop::sample::Index, String),
    /// A number of the job scaled (negated, made huge or tiny, or NaN), its type kept where it
    /// can be.
    Scale(prop::sample::Index, f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    prop_oneof![
        1 => index().prop_map(Mutation::Delete),
        1 => (index(), any_value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        1 => (index(), prop::sample::select(vec![1 << 20, 1 << 31, 1 << 40, i64::MAX]))
            .prop_map(|(i, n)| Mutation::Huge(i, n)),
        1 => (index(), prop::sample::select(odd_strings())).prop_map(|(i, s)| Mutation::RenameKey(i, s)),
        2 => (index(), prop::sample::select(vec![-1.0, 0.0, 0.5, 2.0, 10.0, 1e3, 1e6, 1e-6, f64::NAN, f64::INFINITY]))
            .prop_map(|(i, f)| Mutation::Scale(i, f)),
    ]
}

fn apply(mut job: Value, mutations: &[Mutation]) -> Value {
    for m in mutations {
        let mut all = Vec::new();
        paths(&job, &mut Vec::new(), &mut all);
        if all.is_empty() {
            break;
        }
        let pick = |i: &prop::sample::Index| all[i.index(all.len())].clone();
        match m {
            Mutation::Delete(i) | Mutation::RenameKey(i, _) => {
                let path = pick(i);
                let (last, parent) = path.split_last().unwrap();
                let Some(parent) = at(&mut job, parent) else { continue };
                let removed = match (parent, last.strip_prefix('#')) {
                    (Value::Array(a), Some(k)) => Some(a.remove(k.parse().unwrap())),
                    (Value::Table(t), None) => t.remove(last),
                    _ => None,
                };
                if let (Mutation::RenameKey(_, name), Some(v)) = (m, removed)
                    && let Some(Value::Table(t)) = at(&mut job, parent_of(&path))
                {
                    t.insert(name.clone(), v);
                }
            }
            Mutation::Replace(i, v) => {
                if let Some(slot) = at(&mut job, &pick(i)) {
                    *slot = v.clone();
                }
            }
            Mutation::Scale(i, f) => {
                // Among the numbers only, so that most cases change one.
                let numbers: Vec<&Vec<String>> = all
                    .iter()
                    .filter(|p| {
                        let mut j = job.clone();
                        matches!(at(&mut j, p), Some(Value::Integer(_) | Value::Float(_)))
                    })
                    .collect();
                if numbers.is_empty() {
                    continue;
                }
                let path = numbers[i.index(numbers.len())].clone();
                if let Some(slot) = at(&mut job, &path) {
                    *slot = match *slot {
                        Value::Integer(n) if f.is_finite() && (n as f64 * f).abs() < 9e18 => {
                            Value::Integer((n as f64 * f) as i64)
                        }
                        Value::Integer(n) => Value::Float(n as f64 * f),
                        Value::Float(x) => Value::Float(x * f),
                        ref other => other.clone(),
                    };
                }
            }
            Mutation::Huge(i, n) => {
                // The count of a linspace or a grid, or a list made long.
                if let Some(slot) = at(&mut job, &pick(i)) {
                    match slot {
                        Value::Array(a) if a.len() == 3 => a[2] = Value::Integer(*n),
                        Value::Integer(_) => *slot = Value::Integer(*n),
                        _ => {}
                    }
                }
            }
        }
    }
    job
}

fn parent_of(path: &[String]) -> &[String] {
    &path[..path.len() - 1]
}

fn config(cases: u32) -> Config {
    Config {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(cases),
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(
            std::env::var("PROPTEST_RNG_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(13),
        ),
        max_shrink_iters: 200,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(400))]

    /// A valid job with one to three mutations, written out as TOML.
    #[test]
    fn mutated_job_files_exit_0_or_2(seed in 0usize..4, mutations in prop::collection::vec(mutation(), 1..4)) {
        let job = apply(seeds()[seed].clone(), &mutations);
        let text = toml::to_string(&job).unwrap_or_default();
        check(text.as_bytes()).map_err(TestCaseError::fail)?;
    }
}

proptest! {
    #![proptest_config(config(150))]

    /// A valid job file cut short at any byte (inside a UTF-8 sequence too), or with a byte
    /// changed.
    #[test]
    fn truncated_or_corrupted_job_files_exit_0_or_2(seed in 0usize..4, cut in any::<prop::sample::Index>(), byte in any::<u8>(), flip in any::<bool>()) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let file = ["tests/jobs/small-noisy.toml", "tests/jobs/basin-small.toml", "tests/jobs/shard-small.toml", "jobs/ci-small.toml"][seed];
        let mut bytes = std::fs::read(root.join(file)).unwrap();
        let at = cut.index(bytes.len());
        if flip { bytes[at] = byte } else { bytes.truncate(at) }
        check(&bytes).map_err(TestCaseError::fail)?;
    }
}

/// Mostly a plain value (so that a case gets past the argument parser to the integration),
/// now and then an odd one.
fn trace_number(plain: std::ops::Range<f64>) -> impl Strategy<Value = String> {
    let odd = prop::sample::select(vec![
        "nan",
        "inf",
        "-inf",
        "1e-320",
        "1e-300",
        "1e308",
        "-1e308",
        "0",
        "-0",
        "abc",
        "",
        "1e999",
        "0x10",
        "-9",
        "1",
        "6.283185307179586",
        "1e-17",
    ]);
    prop_oneof![4 => plain.prop_map(|x| x.to_string()), 1 => odd.prop_map(String::from)]
}

fn trace_count() -> impl Strategy<Value = String> {
    let odd = prop::sample::select(vec!["-1", "abc", "", "18446744073709551616", "4294967296", "1.5"]);
    prop_oneof![6 => (0u64..4).prop_map(|n| n.to_string()), 1 => odd.prop_map(String::from)]
}

fn trace_set() -> impl Strategy<Value = String> {
    let paths = prop::sample::select(vec![
        "zeta",
        "stiffness.sigma_k",
        "stiffness.duty",
        "stiffness.fault.teeth",
        "stiffness.wheel_teeth",
        "stiffness.sigma_delta_rel",
        "b0",
        "omega",
        "nope",
        "stiffness",
        "",
        "stiffness.fault",
    ]);
    let values = prop::sample::select(vec![
        "0.1",
        "nan",
        "inf",
        "-1",
        "[0,1]",
        "[]",
        "[1e9]",
        "\"x\"",
        "{a=1}",
        "true",
        "1e308",
        "名前",
        "",
        "0.5",
        "[-1]",
        "18446744073709551616",
        "0.05",
        "0.2",
        "30",
    ]);
    (paths, values).prop_map(|(p, v)| format!("{p}={v}"))
}

proptest! {
    #![proptest_config(config(300))]

    /// `gearbif trace` with any of its arguments odd. The periods stay few: a long trace is
    /// slow by request, not a hang.
    #[test]
    fn trace_arguments_exit_0_or_2(
        x0 in trace_number(-12.0..12.0), v0 in trace_number(-5.0..5.0), periods in trace_count(),
        transient in trace_count(), rtol in prop::option::weighted(0.3, trace_number(1e-12..1e-3)),
        atol in prop::option::weighted(0.3, trace_number(1e-12..1e-3)),
        dense in prop::option::weighted(0.3, trace_number(0.01..3.0)),
        phase in prop::option::weighted(0.3, trace_number(0.0..std::f64::consts::TAU)),
        sets in prop::collection::vec(trace_set(), 0..3),
        out in prop::option::weighted(0.3, prop::sample::select(vec!["t.parquet", "", ".", "sub/none/t.parquet", "名前.parquet"])),
    ) {
        let mut args: Vec<String> = vec!["trace".into(), format!("--x0={x0}"), format!("--v0={v0}"), format!("--periods={periods}"), format!("--transient={transient}")];
        for (flag, v) in [("--rtol", rtol), ("--atol", atol), ("--dense", dense), ("--section-phase", phase)] {
            if let Some(v) = v { args.push(format!("{flag}={v}")); }
        }
        for s in sets { args.push("--set".into()); args.push(s); }
        if let Some(o) = out { args.push(format!("--out={o}")); }
        exits_cleanly(&args).map_err(TestCaseError::fail)?;
    }
}

/// Every input the fuzzing ever found failing, replayed.
#[test]
fn the_corpus_of_past_failures_passes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    cases.sort();
    let mut ran = 0;
    for case in cases {
        let result = match case.extension().and_then(|e| e.to_str()) {
            Some("toml") => exits_cleanly(&["check".into(), case.display().to_string()]),
            Some("args") => {
                let text = std::fs::read_to_string(&case).unwrap();
                exits_cleanly(&text.lines().map(String::from).collect::<Vec<_>>())
            }
            _ => continue,
        };
        ran += 1;
        if let Err(e) = result {
            panic!("{}: {e}", case.display());
        }
    }
    assert!(ran > 0, "the corpus is empty");
}

//! `gearbif run` gives the same tables whatever the thread count, and they hold what SPEC §5
//! says: the columns and their types, rows in task order, the job in every file's metadata.

mod run_support;
use run_support::*;

#[test]
fn one_and_two_threads_give_identical_tables() {
    let dir = scratch("threads");
    let (one, two) = (dir.join("one"), dir.join("two"));
    let job = job("small-noisy.toml");
    ok(&gearbif(&["run", &job, "--out", one.to_str().unwrap(), "--threads", "1", "--quiet"]));
    ok(&gearbif(&["run", &job, "--out", two.to_str().unwrap(), "--threads", "2", "--quiet"]));

    let tasks = |d: &std::path::Path| table(&[d.join("tasks.parquet")]);
    let strobe = |d: &std::path::Path| table(&strobe_parts(d));
    assert_eq!(tasks(&one), tasks(&two));
    assert_eq!(strobe(&one), strobe(&two));
    // Stronger still: the files are byte for byte the same.
    let (a, b) = (tables_bytes(&one), tables_bytes(&two));
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between 1 and 2 threads");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tables_have_the_contract_columns_in_task_order() {
    let dir = scratch("columns");
    let out = dir.join("out");
    let err = ok(&gearbif(&["run", &job("small-noisy.toml"), "--out", out.to_str().unwrap()]));
    assert!(err.contains("24 tasks") && err.contains("escaped"), "summary line: {err}");

    let t = table(&[out.join("tasks.parquet")]);
    let names: Vec<&str> = t.columns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "task_id",
            "seed",
            "x0",
            "v0",
            "realization",
            "model.stiffness.sigma_k",
            "status",
            "label",
            "period",
            "attractor_id",
            "lyapunov_max",
            "lyapunov_min",
            "regular_fraction",
            "jumps",
            "rhs_evals",
            "events",
            "periods",
            "stop_reason",
            "mean_dwell_regular",
            "mean_dwell_chaotic",
            "clamped",
            "direction",
            "chain",
            "step",
            "x_start",
            "v_start",
            "regime",
            "contact_fraction",
            "gap_fraction",
            "back_fraction",
            "impacts_drive",
            "impacts_back",
            "x_rms",
            "x_mean",
            "x_min",
            "x_max",
            "label_reason",
            "joined_by"
        ]
    );
    let types: Vec<&str> = t.columns.iter().map(|(_, ty)| ty.as_str()).collect();
    assert_eq!(
        types,
        [
            "UInt64", "UInt64", "Float64", "Float64", "UInt32", "Float64", "Utf8", "Utf8", "UInt32",
            "UInt32", "Float64", "Float64", "Float64", "UInt32", "UInt64", "UInt64", "UInt64", "Utf8",
            "Float64", "Float64", "UInt64", "Utf8", "UInt64", "UInt32", "Float64", "Float64", "Utf8",
            "Float64", "Float64", "Float64", "Float64", "Float64", "Float64", "Float64", "Float64",
            "Float64", "Utf8", "Utf8"
        ]
    );
    // The response block: a known regime and fractions that sum to 1 wherever it was measured.
    let regime = t.column("regime");
    let fractions: Vec<Vec<Cell>> =
        ["contact_fraction", "gap_fraction", "back_fraction"].iter().map(|c| t.column(c)).collect();
    for (i, r) in regime.iter().enumerate() {
        if *r == Cell::Null {
            continue;
        }
        assert!(["no-impact", "single-sided", "double-sided"].contains(&r.str()), "{r:?}");
        let sum: f64 = fractions.iter().map(|f| f[i].f64()).sum();
        assert!((sum - 1.0).abs() < 1e-9, "task {i}: fractions sum to {sum}");
    }
    assert!(regime.iter().any(|r| *r != Cell::Null), "the tasks that stayed are measured");
    // 3 noise levels × 4 initial conditions × 2 realizations, realization fastest.
    assert_eq!(t.rows.len(), 24);
    let ids: Vec<u64> = t.column("task_id").iter().map(Cell::u64).collect();
    assert_eq!(ids, (0..24).collect::<Vec<_>>());
    let real: Vec<u64> = t.column("realization").iter().map(Cell::u64).collect();
    assert_eq!(&real[..4], [0, 1, 0, 1]);
    let sk: Vec<f64> = t.column("model.stiffness.sigma_k").iter().map(Cell::f64).collect();
    assert_eq!((sk[0], sk[7], sk[8], sk[23]), (0.0, 0.0, 0.1, 0.3));
    let x0: Vec<f64> = t.column("x0").iter().map(Cell::f64).collect();
    assert_eq!(x0[0], x0[1], "realizations share their initial condition");
    assert_eq!(x0[0], x0[8], "every noise level sees the same initial conditions");
    assert!(x0.iter().all(|x| (-12.0..4.0).contains(x)));
    let seeds: Vec<u64> = t.column("seed").iter().map(Cell::u64).collect();
    let mut distinct = seeds.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 24, "every task has its own seed");
    // SplitMix64 from the master seed 20040511: task 0 gets its first output.
    assert_eq!(seeds[0], gearbif_sweep::seed::task_seed(20040511, 0));
    // The escape bound of 11 is tight: some trajectories escape, and the run goes on.
    let status: Vec<String> = t.column("status").iter().map(|c| c.str().to_string()).collect();
    assert!(status.iter().any(|s| s == "ok") && status.iter().any(|s| s == "escaped"), "{status:?}");
    assert!(status.iter().all(|s| ["ok", "escaped", "step-underflow", "chattering"].contains(&s.as_str())));

    // Strobe rows: task order, then n; full records for trajectories that stayed, no NaN.
    let s = table(&strobe_parts(&out));
    let cols: Vec<(&str, &str)> = s.columns.iter().map(|(n, t)| (n.as_str(), t.as_str())).collect();
    assert_eq!(
        cols,
        [("task_id", "UInt64"), ("n", "UInt32"), ("tau", "Float64"), ("x", "Float64"), ("v", "Float64")]
    );
    let keys: Vec<(u64, u64)> = s.rows.iter().map(|r| (r[0].u64(), r[1].u64())).collect();
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "strobe rows are sorted by (task_id, n)");
    for (id, st) in status.iter().enumerate() {
        let n: Vec<u64> = keys.iter().filter(|k| k.0 == id as u64).map(|k| k.1).collect();
        if st == "ok" {
            assert_eq!(n, (21..=50).collect::<Vec<_>>(), "task {id}: n = transient+1 ..= transient+record");
        } else {
            assert!(n.len() < 30, "task {id} escaped but has all its strobe points");
        }
    }
    for r in &s.rows {
        let (tau, x, v) = (r[2].f64(), r[3].f64(), r[4].f64());
        assert!(tau.is_finite() && x.is_finite() && v.is_finite());
        assert!((tau - r[1].u64() as f64 * std::f64::consts::TAU).abs() < 1e-9, "section phase 0");
    }
    // Five chunks of five tasks (the last has four): one strobe part each.
    assert_eq!(strobe_parts(&out).len(), 5);
    assert!(!out.join("chunks").exists(), "per-chunk task rows are removed once tasks.parquet is whole");

    // The normalised job is in every Parquet file and in the manifest.
    let m = manifest(&out);
    assert_eq!(m["state"], "complete");
    assert_eq!(m["counts"]["tasks"], 24);
    assert_eq!(m["counts"]["strobe_rows"].as_u64(), Some(s.rows.len() as u64));
    assert_eq!(m["chunks"]["done"], 5);
    assert_eq!(m["job"]["run"]["chunk"], 5);
    let mut files = vec![out.join("tasks.parquet")];
    files.extend(strobe_parts(&out));
    for f in files {
        let (_, kv) = read(&f);
        let job = &kv.iter().find(|(k, _)| k == "gearbif.job").expect("gearbif.job in the metadata").1;
        let job: serde_json::Value = serde_json::from_str(job).unwrap();
        assert_eq!(job, m["job"], "{}", f.display());
        assert_eq!(job["sweep"]["axes"][0]["path"], "model.stiffness.sigma_k");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #32: `--threads` had no bound; 100,000 on a two-task job started thousands of threads
/// and held the machine for minutes. More threads than tasks, or than 4 per core, are capped
/// with a word on stderr (the tables are those of one thread), and 0 is refused; `merge` too.
#[test]
fn too_many_threads_are_capped_with_a_word_and_none_is_refused() {
    use std::time::{Duration, Instant};
    let dir = scratch("threads-capped");
    let file = dir.join("two.toml");
    std::fs::write(
        &file,
        "name = \"two\"\n[run]\ntransient = 20\nrecord = 10\nchunk = 1\n[sweep]\ninitial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }\n[analysis]\nlabel_periods = 20\nwindow = 10\n",
    )
    .unwrap();
    let job = file.to_str().unwrap();
    let (one, many) = (dir.join("one"), dir.join("many"));
    let started = Instant::now();
    ok(&gearbif(&["run", job, "--out", s(&one), "--threads", "1", "--quiet", "--no-plots"]));
    let single = started.elapsed();
    let started = Instant::now();
    let err = ok(&gearbif(&["run", job, "--out", s(&many), "--threads", "100000", "--quiet", "--no-plots"]));
    let capped = started.elapsed();
    assert!(capped < single + Duration::from_secs(2), "{capped:?} against {single:?} on one thread");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("--threads 100000: using 2 (the job has 2 tasks to run)"), "{err}");
    assert_eq!(tables_bytes(&one), tables_bytes(&many));
    assert_eq!(manifest(&many)["timings"]["threads"], 2);

    let zero = gearbif(&["run", job, "--out", s(&dir.join("zero")), "--threads", "0"]);
    assert_eq!(zero.status.code(), Some(2), "{}", stderr(&zero));
    assert!(stderr(&zero).contains("--threads: must be at least 1"), "{}", stderr(&zero));

    // A merge caps its pool the same way.
    let sharded = dir.join("sharded");
    for shard in ["0/2", "1/2"] {
        ok(&gearbif(&["run", job, "--out", s(&sharded), "--shard", shard, "--threads", "1", "--quiet"]));
    }
    let zero = gearbif(&["merge", s(&sharded), "--threads", "0", "--no-plots"]);
    assert_eq!(zero.status.code(), Some(2), "{}", stderr(&zero));
    let started = Instant::now();
    let err = ok(&gearbif(&["merge", s(&sharded), "--threads", "100000", "--quiet", "--no-plots"]));
    assert!(started.elapsed() < single + Duration::from_secs(2), "merge: {:?}", started.elapsed());
    assert!(err.contains("gearbif merge: --threads 100000: using 2"), "{err}");
    assert_eq!(tables_bytes(&one), tables_bytes(&sharded));
    let _ = std::fs::remove_dir_all(&dir);
}

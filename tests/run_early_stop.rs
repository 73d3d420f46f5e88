//! Early stopping and `record` change nothing a reader sees (issues #19 and #32), through the
//! real binary: every task's label, period, reason, attractor id and `joined_by`, and every
//! basin share, are identical with `early_stop` on and off and with `record = 0` and `200`, and
//! the response block of every task is non-null exactly where the full run's is and agrees with
//! it to 1e-6 (a stopped run reports its orbit's whole-orbit response).
//!
//! - B1 = 5.5 (issue #32): many starts wander over the chaotic saddle for 100 to 200 periods
//!   before they settle on the period-3 orbit; before, 60 periods in the pilots' saddle cells
//!   stopped them as `chaotic`, and `record = 200` (which waits for the record) did not.
//! - The shipped basin jobs' settings (`lyapunov = false`) on a reduced grid: before, a run
//!   stopped in the chaotic cells borrowed the pilots' `chaotic` without exponents, where the
//!   full run says `unresolved` / `no-exponents`.
//! - ω = 1.66, a period-8 orbit that contracts weakly: before, every stopped run's response was
//!   null (a run stopped within 1e-3 of the orbit, the response needs it settled to 1e-6).

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};

/// Runs `text` (a job) as `name` in `dir`; the output directory.
fn run(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    out
}

/// `text` with each `(from, to)` replaced, each of which must occur.
fn edit(text: &str, edits: &[(&str, &str)]) -> String {
    edits.iter().fold(text.to_string(), |t, (from, to)| {
        assert!(t.contains(from), "the job has no `{from}`");
        t.replace(from, to)
    })
}

/// The answers of a run that must not depend on early stopping or `record`.
fn answers(dir: &Path) -> (Vec<Vec<Cell>>, serde_json::Value) {
    let t = table(&[dir.join("tasks.parquet")]);
    let cols: Vec<Vec<Cell>> = ["label", "period", "label_reason", "attractor_id", "joined_by"]
        .iter()
        .map(|c| t.column(c))
        .collect();
    let rows = (0..t.rows.len()).map(|i| cols.iter().map(|c| c[i].clone()).collect()).collect();
    let m = manifest(dir);
    (rows, serde_json::json!({ "basins": m["basins"], "attractors": m["counts"]["attractors"] }))
}

/// Asserts that `fast` gives the answers of `full`, and its response block to 1e-6 where the
/// full run has one and nowhere else. Returns how many of `fast`'s tasks stopped early.
fn assert_same_answers(full: &Path, fast: &Path, what: &str) -> usize {
    let (a, b) = (answers(full), answers(fast));
    for (i, (x, y)) in a.0.iter().zip(&b.0).enumerate() {
        assert_eq!(x, y, "{what}: task {i} (label, period, reason, id, joined_by)");
    }
    assert_eq!(a.0.len(), b.0.len());
    assert_eq!(a.1, b.1, "{what}: the basins");
    let (tf, ts) = (table(&[full.join("tasks.parquet")]), table(&[fast.join("tasks.parquet")]));
    // The response block's numbers (after `regime`), as the store names them, and the regime.
    for name in gearbif_store::response_column_names() {
        for (i, (x, y)) in tf.column(name).iter().zip(ts.column(name)).enumerate() {
            match (x, &y) {
                (Cell::F64(_), Cell::F64(_)) => {
                    let (x, y) = (x.f64(), y.f64());
                    assert!((x - y).abs() <= 1e-6, "{what}: task {i} {name} {x} (full) vs {y}");
                }
                _ => assert_eq!(x, &y, "{what}: task {i} {name}"),
            }
        }
    }
    ts.column("stop_reason").iter().filter(|c| **c != Cell::Null).count()
}

#[test]
fn the_b1_5_5_grid_gets_the_full_runs_answers_with_early_stopping_and_any_record() {
    let dir = scratch("early-stop-b1-5.5");
    let full = std::fs::read_to_string(job("grid-b1-5.5.toml")).unwrap();
    let full = edit(&full, &[("record = 200", "record = 0")]);
    let on = edit(&full, &[("label_periods = 200", "label_periods = 200\nearly_stop = true")]);
    let off = run(&dir, "off", &full);
    let fast = run(&dir, "on", &on);
    let recorded = run(&dir, "on-200", &edit(&on, &[("record = 0", "record = 200")]));
    let stopped = assert_same_answers(&off, &fast, "early_stop, record = 0");
    assert_same_answers(&off, &recorded, "early_stop, record = 200");
    let labels = answers(&off).0;
    let periodic = labels.iter().filter(|r| r[0] == Cell::Str("periodic".into())).count();
    let chaotic = labels.iter().filter(|r| r[0] == Cell::Str("chaotic".into())).count();
    assert!(chaotic >= 10 && periodic >= 50, "both basins: {chaotic} chaotic, {periodic} periodic");
    assert!(stopped * 10 >= periodic * 8, "{stopped} of {periodic} periodic runs stopped early");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_shipped_basin_jobs_settings_get_the_full_runs_answers_with_early_stopping() {
    let dir = scratch("early-stop-shipped");
    for name in ["basin-ideal-exact", "basin-ideal"] {
        let shipped =
            std::fs::read_to_string(format!("{}/jobs/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
        // A 10 × 10 grid over the same region.
        let on =
            edit(&shipped, &[("-12.0, 4.0, 200]", "-12.0, 4.0, 10]"), ("-4.0, 4.0, 200]", "-4.0, 4.0, 10]")]);
        let off =
            run(&dir, &format!("{name}-off"), &edit(&on, &[("early_stop = true", "early_stop = false")]));
        let fast = run(&dir, &format!("{name}-on"), &on);
        let recorded = run(&dir, &format!("{name}-on-200"), &edit(&on, &[("record = 0", "record = 200")]));
        let stopped = assert_same_answers(&off, &fast, name);
        assert_same_answers(&off, &recorded, &format!("{name}, record = 200"));
        assert!(stopped >= 10, "{name}: {stopped} runs stopped early");
        // Without exponents nothing is chaotic: the chaotic cells are unresolved, and take no
        // basin share.
        let labels = answers(&fast).0;
        assert!(labels.iter().all(|r| r[0] != Cell::Str("chaotic".into())), "{name}");
        let unresolved = labels.iter().filter(|r| r[2] == Cell::Str("no-exponents".into())).count();
        assert!(unresolved >= 10, "{name}: {unresolved} no-exponents runs");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runs_stopped_on_a_weakly_contracting_orbit_report_its_whole_orbit_response() {
    let dir = scratch("early-stop-p8");
    // A 100-period transient: the runs stop while they still converge onto the orbit (after
    // the job's 400, most have settled to 1e-6 already).
    let on = std::fs::read_to_string(job("period8-early-stop.toml")).unwrap();
    let on = edit(&on, &[("transient = 400", "transient = 100")]);
    let full = run(&dir, "off", &edit(&on, &[("early_stop = true", "early_stop = false")]));
    let fast = run(&dir, "on", &on);
    let stopped = assert_same_answers(&full, &fast, "ω = 1.66");
    assert!(stopped >= 15, "early stopping stopped {stopped} of 20 runs");
    let t = table(&[fast.join("tasks.parquet")]);
    let (period, rms, stop) = (t.column("period"), t.column("x_rms"), t.column("stop_reason"));
    let period8: Vec<usize> = (0..period.len()).filter(|&i| period[i] == Cell::U32(8)).collect();
    assert!(period8.len() >= 10, "{} runs on the period-8 orbit", period8.len());
    let measured = period8.iter().filter(|&&i| stop[i] != Cell::Null && rms[i] != Cell::Null).count();
    assert!(measured >= 10, "{measured} runs on the period-8 orbit stopped with a response");
    let _ = std::fs::remove_dir_all(&dir);
}

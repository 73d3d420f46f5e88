//! Early stopping changes nothing a reader sees (issue #19, item 3), through the real binary: on
//! a grid of the ideal gear at ω = 1.66 (a period-8 orbit and the period-3 one), the job with
//! `early_stop = true` and the same job with `false` give every task the same label and period,
//! and the response features of the tasks on one orbit agree to 1e-6 (or are null), in both
//! jobs alike.

mod run_support;
use run_support::*;
use std::collections::BTreeMap;

#[test]
fn early_stopping_on_and_off_gives_the_same_labels_and_whole_orbit_features() {
    let dir = scratch("early-stop-p8");
    let on = std::fs::read_to_string(job("period8-early-stop.toml")).unwrap();
    let off_file = dir.join("off.toml");
    std::fs::write(&off_file, on.replace("early_stop = true", "early_stop = false")).unwrap();
    let run = |file: &str, name: &str| {
        let out = dir.join(name);
        ok(&gearbif(&["run", file, "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]));
        table(&[out.join("tasks.parquet")])
    };
    let (fast, full) = (run(&job("period8-early-stop.toml"), "on"), run(off_file.to_str().unwrap(), "off"));
    assert_eq!(fast.column("label"), full.column("label"), "the labels");
    assert_eq!(fast.column("period"), full.column("period"), "the periods");
    let stopped = fast.column("stop_reason").iter().filter(|c| **c != Cell::Null).count();
    assert!(stopped >= 15, "early stopping stopped {stopped} of 20 runs");
    let period8 = full.column("period").iter().filter(|p| **p == Cell::U32(8)).count();
    assert!(period8 >= 10, "{period8} runs on the period-8 orbit");
    // The features of each orbit (by the full job's attractor id), from both jobs.
    let ids = full.column("attractor_id");
    // The response block's numbers (after `regime`), as the store names them.
    let names: Vec<&str> = gearbif_store::response_column_names().skip(1).collect();
    let mut by_orbit: BTreeMap<u64, Vec<Vec<f64>>> = BTreeMap::new();
    for t in [&fast, &full] {
        let cols: Vec<Vec<Cell>> = names.iter().map(|n| t.column(n)).collect();
        for (i, id) in ids.iter().enumerate() {
            if *id == Cell::Null || cols[0][i] == Cell::Null {
                continue;
            }
            by_orbit.entry(id.u64()).or_default().push(cols.iter().map(|c| c[i].f64()).collect());
        }
    }
    assert!(by_orbit.values().map(Vec::len).sum::<usize>() >= 30, "most runs are measured");
    for (id, fs) in &by_orbit {
        for f in fs {
            for (k, name) in names.iter().enumerate() {
                assert!((f[k] - fs[0][k]).abs() < 1e-6, "orbit {id}: {name} {} vs {}", f[k], fs[0][k]);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

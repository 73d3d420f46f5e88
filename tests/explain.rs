//! `gearbif explain SWEEP_DIR` end to end, through the real binary, on a quasi-static sweep
//! small enough for a debug build: the continuations are seeded one per distinct periodic
//! attractor of the catalogue (by identity, not one per task), each from that attractor's own
//! orbit; reconcile.parquet is written; a rerun reuses every finished continuation and writes
//! none of them again; bad input exits 2.

mod run_support;
use arrow_array::{Array, ListArray, StringArray, UInt32Array};
use run_support::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::SystemTime;

/// The linear gear of `LINEAR_SWEEP` (B0 = 20 keeps the teeth in contact: one period-1 orbit),
/// run up and down in ω from two starts: 2 starts × 2 directions × 5 points = 20 tasks on one
/// attractor.
const FOLLOW_SWEEP: &str = r#"name = "linear-omega-follow"
seed = 1
[model]
b0 = 20.0
b1 = 4.0
[integrator]
method = "exact"
[run]
transient = 100
record = 10
[sweep]
"model.omega" = { linspace = [1.1, 1.3, 5] }
initial = { list = [[30.0, 0.0], [25.0, 1.0]] }
follow = "model.omega"
direction = "both"
[analysis]
label_periods = 100
[plot]
figures = ["bifurcation"]
width = 480
height = 360
"#;

/// The catalogue's periodic attractors: id -> (period, one orbit's first point per row).
fn periodic_attractors(sweep: &Path) -> BTreeMap<u32, Vec<(f64, f64)>> {
    let (batches, _) = read(&sweep.join("attractors.parquet"));
    let mut out: BTreeMap<u32, Vec<(f64, f64)>> = BTreeMap::new();
    for b in &batches {
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        let (id, label) = (col("attractor_id"), col("label"));
        let id = id.as_any().downcast_ref::<UInt32Array>().unwrap();
        let label = label.as_any().downcast_ref::<StringArray>().unwrap();
        let (x, v) = (col("x"), col("v"));
        let x = x.as_any().downcast_ref::<ListArray>().unwrap();
        let v = v.as_any().downcast_ref::<ListArray>().unwrap();
        let first = |a: &ListArray, i: usize| {
            a.value(i).as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().value(0)
        };
        for i in 0..b.num_rows() {
            if label.value(i) == "periodic" {
                out.entry(id.value(i)).or_default().push((first(x, i), first(v, i)));
            }
        }
    }
    out
}

fn mtimes(dir: &Path) -> BTreeMap<String, SystemTime> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if !p.ends_with("gearbif.lock") && !p.ends_with("explain.json") {
                out.insert(p.display().to_string(), e.metadata().unwrap().modified().unwrap());
            }
        }
    }
    out
}

#[test]
fn explain_seeds_one_continuation_per_orbit_reconciles_and_reruns_nothing() {
    let dir = scratch("explain");
    let (job, sweep) = (dir.join("sweep.toml"), dir.join("sweep"));
    std::fs::write(&job, FOLLOW_SWEEP).unwrap();
    ok(&gearbif(&["run", s(&job), "--out", s(&sweep), "--quiet", "--no-plots"]));
    let err = ok(&gearbif(&["explain", s(&sweep)]));

    let attractors = periodic_attractors(&sweep);
    let tasks = table(&[sweep.join("tasks.parquet")]).rows.len();
    assert_eq!(tasks, 20);
    // The one orbit moves by more than the catalogue's matching threshold per step of ω, so
    // the catalogue gives it an id at each point: five identities, one orbit.
    assert_eq!(attractors.len(), 5, "{attractors:?}");
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep.join("explain/explain.json")).unwrap()).unwrap();
    assert_eq!(index["state"], "complete");
    let conts = index["continuations"].as_array().unwrap();
    // One seed per distinct attractor id along the one model axis, not one per task; the
    // first is continued, and the others' orbits lie on its branch, so they are not started.
    let ids: Vec<u64> = conts.iter().map(|c| c["attractor_id"].as_u64().unwrap()).collect();
    assert_eq!(ids, attractors.keys().map(|&k| k as u64).collect::<Vec<_>>(), "{err}");
    let continued: Vec<&serde_json::Value> = conts.iter().filter(|c| c["outcome"] == "continued").collect();
    assert_eq!(continued.len(), 1, "{conts:?}");
    for c in conts.iter().filter(|c| c["outcome"] != "continued") {
        let on = c["outcome"].as_str().unwrap();
        assert!(on.starts_with("on branch 0 of ") && c["dir"].is_null(), "{c}");
    }
    for c in continued {
        assert_eq!(c["axis"], "model.omega");
        let out = Path::new(c["dir"].as_str().unwrap());
        let m = manifest(out);
        assert_eq!(m["state"], "complete");
        // Started from the catalogue's own orbit of that attractor at the seed's point.
        let start = &m["job"]["continuation"]["start"]["orbit"]["orbit"][0];
        let (x, v) = (start[0].as_f64().unwrap(), start[1].as_f64().unwrap());
        let rows = &attractors[&(c["attractor_id"].as_u64().unwrap() as u32)];
        assert!(rows.contains(&(x, v)), "{start} not among {rows:?}");
        assert_eq!(m["job"]["continuation"]["range"], serde_json::json!([1.1, 1.3]));
        assert_eq!(m["job"]["model"]["b0"], 20.0);
    }
    assert!(sweep.join("reconcile.parquet").is_file(), "{err}");
    assert!(sweep.join("figures/bifurcation.png").is_file(), "{err}");
    assert!(err.contains("1 continued, 0 reused, 4 already on a branch"), "{err}");

    // A rerun: every continuation reused, no table or job file of explain's rewritten.
    let before = mtimes(&sweep.join("explain"));
    assert!(before.keys().any(|k| k.ends_with("branches.parquet")), "{before:?}");
    let again = ok(&gearbif(&["explain", s(&sweep)]));
    assert!(again.contains("0 continued, 1 reused"), "{again}");
    assert_eq!(mtimes(&sweep.join("explain")), before);

    // Another sweep's explain directory is not written into.
    let other = dir.join("other");
    std::fs::write(&job, FOLLOW_SWEEP.replace("b1 = 4.0", "b1 = 4.1")).unwrap();
    ok(&gearbif(&["run", s(&job), "--out", s(&other), "--quiet", "--no-plots"]));
    let out = gearbif(&["explain", s(&other), "--out", s(&sweep.join("explain")), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("another sweep"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let dir = scratch("explain-bad");
    let refused = |args: &[&str], says: &str| {
        let out = gearbif(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    };
    refused(&["explain", s(&dir.join("missing"))], "no such directory");
    refused(&["explain", s(&dir)], "not a sweep's output directory");
    refused(&["explain"], "SWEEP_DIR");

    // A sweep with no model axis: the starts alone are swept.
    let job = dir.join("starts.toml");
    std::fs::write(
        &job,
        "name = \"starts\"\n[model]\nb0 = 20.0\n[run]\ntransient = 50\nrecord = 0\n[sweep]\ninitial = { list = [[30.0, 0.0], [25.0, 0.0]] }\n[analysis]\nlabel_periods = 100\n",
    )
    .unwrap();
    let starts = dir.join("starts");
    ok(&gearbif(&["run", s(&job), "--out", s(&starts), "--quiet", "--no-plots"]));
    refused(&["explain", s(&starts)], "no model axis");

    // An unfinished sweep.
    let m = starts.join("manifest.json");
    let text = std::fs::read_to_string(&m).unwrap().replace("\"complete\"", "\"running\"");
    std::fs::write(&m, text).unwrap();
    refused(&["explain", s(&starts)], "not finished");

    // A continuation's directory.
    let cont_job = dir.join("cont.toml");
    std::fs::write(&cont_job, LINEAR_CONTINUATION).unwrap();
    let cont = dir.join("cont");
    ok(&gearbif(&["continue", s(&cont_job), "--out", s(&cont), "--quiet", "--no-plots"]));
    refused(&["explain", s(&cont)], "continuation's directory");
    let _ = std::fs::remove_dir_all(&dir);
}

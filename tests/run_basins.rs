//! Basin maps: the ideal gear's grid of initial conditions shows both of its attractors, early
//! stopping gives every cell the attractor a full run gives it, and attractor ids and basin
//! fractions do not depend on the thread count.

mod run_support;
use run_support::*;

fn labels_and_ids(dir: &std::path::Path) -> Vec<(String, Option<u64>, Option<String>)> {
    let t = table(&[dir.join("tasks.parquet")]);
    let (label, id, stop) = (t.col("label"), t.col("attractor_id"), t.col("stop_reason"));
    t.rows
        .iter()
        .map(|r| {
            let id = match &r[id] {
                Cell::Null => None,
                c => Some(c.u64()),
            };
            let stop = match &r[stop] {
                Cell::Null => None,
                c => Some(c.str().to_string()),
            };
            (r[label].str().to_string(), id, stop)
        })
        .collect()
}

#[test]
fn a_basin_grid_shows_both_attractors_identically_on_one_and_two_threads() {
    let dir = scratch("basins");
    let (one, two, full) = (dir.join("one"), dir.join("two"), dir.join("full"));
    let job = job("basin-small.toml");
    ok(&gearbif(&["run", &job, "--out", one.to_str().unwrap(), "--threads", "1", "--quiet"]));
    let summary = ok(&gearbif(&["run", &job, "--out", two.to_str().unwrap(), "--threads", "2"]));

    // The same bytes, ids and basin fractions whatever the thread count.
    let (a, b) = (tables_bytes(&one), tables_bytes(&two));
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between 1 and 2 threads");
    }
    let (m1, m2) = (manifest(&one), manifest(&two));
    assert_eq!(m1["basins"], m2["basins"]);

    // Both attractors of Fig. 4c have a basin on the grid, and the fractions add up.
    let basins = m1["basins"].as_array().unwrap();
    let kinds: Vec<(&str, Option<u64>)> =
        basins.iter().map(|b| (b["label"].as_str().unwrap(), b["period"].as_u64())).collect();
    assert!(kinds.contains(&("periodic", Some(3))) && kinds.contains(&("chaotic", None)), "{kinds:?}");
    // Every cell of the grid is on one of them: the basins make up the whole grid, with no
    // failed and no unassigned run.
    let total: f64 = basins.iter().map(|b| b["fraction"].as_f64().unwrap()).sum();
    let members: u64 = basins.iter().map(|b| b["members"].as_u64().unwrap()).sum();
    assert_eq!(members, 20, "basin fractions add up to {total}");
    assert!((total - 1.0).abs() < 1e-12, "basin fractions add up to {total}");
    assert_eq!(m1["failed"][0]["failed"], 0);
    let ids = labels_and_ids(&one);
    assert!(ids.iter().all(|r| r.1.is_some()), "every cell has an attractor: {ids:?}");
    for b in basins {
        let (f, se) = (b["fraction"].as_f64().unwrap(), b["stderr"].as_f64().unwrap());
        assert!(f > 0.0 && (se - (f * (1.0 - f) / 20.0).sqrt()).abs() < 1e-12, "binomial error {b}");
    }
    assert!(
        summary.contains("basin") && summary.contains("periodic (period 3)"),
        "run prints the basins: {summary}"
    );

    // Early stopping ends the runs on the orbit early, with a reason, and gives the labels of a
    // full run; the chaotic ones run their whole labelled window (issue #32).
    let stopped = labels_and_ids(&one);
    let no_stop = dir.join("no-stop.toml");
    std::fs::write(
        &no_stop,
        std::fs::read_to_string(&job).unwrap().replace("early_stop = true", "early_stop = false"),
    )
    .unwrap();
    ok(&gearbif(&["run", no_stop.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]));
    let full_labels: Vec<String> = labels_and_ids(&full).into_iter().map(|r| r.0).collect();
    let stopped_labels: Vec<String> = stopped.iter().map(|r| r.0.clone()).collect();
    // Both label every cell by its own labelled periods, a stopped run by those it ran.
    assert_eq!(stopped_labels, full_labels);
    let periods = |d: &std::path::Path| -> Vec<u64> {
        table(&[d.join("tasks.parquet")]).column("periods").iter().map(Cell::u64).collect()
    };
    let (fast, slow) = (periods(&one), periods(&full));
    for (i, r) in stopped.iter().enumerate() {
        match r.0.as_str() {
            "periodic" => assert!(r.2.is_some() && fast[i] < slow[i], "cell {i} stops early: {r:?}"),
            _ => assert_eq!((&r.2, fast[i]), (&None, slow[i]), "cell {i} runs in full: {r:?}"),
        }
    }
    assert!(stopped.iter().filter(|r| r.2.is_some()).count() >= 5, "cells on the orbit: {stopped:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

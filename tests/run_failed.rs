//! Failed trajectories (issue #14, defects 2 and 4): a task that escapes is `unresolved` with
//! the reason `escaped`, belongs to no attractor, has no exponents and no regular fraction, and
//! its share of the sweep point is counted apart from the basins (`failed` in the manifest).

mod run_support;
use run_support::*;

#[test]
fn escaped_tasks_are_unresolved_uncatalogued_and_counted_apart() {
    let dir = scratch("failed");
    let out = dir.join("out");
    ok(&gearbif(&[
        "run",
        &job("failed-small.toml"),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]));
    let t = table(&[out.join("tasks.parquet")]);
    let col = |name: &str| t.column(name);
    let (status, label, reason, id) = (col("status"), col("label"), col("label_reason"), col("attractor_id"));
    let (lmax, rf, period) = (col("lyapunov_max"), col("regular_fraction"), col("period"));
    let sigma = col("model.stiffness.sigma_k");
    let mut escaped_at = [0u64; 2];
    for i in 0..t.rows.len() {
        let point = if sigma[i].f64() == 0.0 { 0 } else { 1 };
        if status[i].str() == "escaped" {
            escaped_at[point] += 1;
            assert_eq!((label[i].str(), reason[i].str()), ("unresolved", "escaped"), "task {i}");
            for (name, c) in [
                ("attractor_id", &id[i]),
                ("lyapunov_max", &lmax[i]),
                ("regular_fraction", &rf[i]),
                ("period", &period[i]),
            ] {
                assert_eq!(*c, Cell::Null, "task {i}: {name} of an escaped run");
            }
        } else {
            assert_eq!(status[i].str(), "ok");
            assert_ne!(id[i], Cell::Null, "task {i}: a finished chaotic run has its attractor");
            assert_eq!(reason[i], Cell::Null, "task {i}: a resolved label has no reason");
        }
    }
    // Both kinds at σ_k = 0, so the test sees the two sides; the noise makes most escape (which
    // of these chaotic paths reach the bound within 420 periods moves with the integrator's
    // rounding: all 4 did until Dormand–Prince's steps were booked as the clock makes them).
    assert!(escaped_at[0] > 0 && escaped_at[0] < 4, "{escaped_at:?}");
    assert!(escaped_at[1] >= 3, "{escaped_at:?}");
    // Some escaped after their transient, with strobe rows behind them: they had points to label.
    let strobe = table(&strobe_parts(&out));
    let tasks_with_rows: std::collections::BTreeSet<u64> =
        strobe.column("task_id").iter().map(Cell::u64).collect();
    let escaped_with_rows = (0..t.rows.len())
        .filter(|&i| status[i].str() == "escaped" && tasks_with_rows.contains(&(i as u64)))
        .count();
    assert!(escaped_with_rows > 0);

    let m = manifest(&out);
    let failed = m["failed"].as_array().expect("failed shares in the manifest");
    assert_eq!(failed.len(), 2, "one per sweep point");
    for (p, f) in failed.iter().enumerate() {
        assert_eq!(f["point"].as_u64(), Some(p as u64));
        assert_eq!(f["failed"].as_u64(), Some(escaped_at[p]));
        assert_eq!(f["fraction"].as_f64(), Some(escaped_at[p] as f64 / 4.0));
        let basins: f64 = m["basins"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|b| b["point"].as_u64() == Some(p as u64))
            .map(|b| b["fraction"].as_f64().unwrap())
            .sum();
        // Every finished run here is on the chaotic attractor: basins and failures make up the point.
        assert_eq!(basins + f["fraction"].as_f64().unwrap(), 1.0, "point {p}");
    }
    let members: u64 = m["basins"].as_array().unwrap().iter().map(|b| b["members"].as_u64().unwrap()).sum();
    assert_eq!(members, 8 - escaped_at[0] - escaped_at[1], "only the finished runs are members");
    let _ = std::fs::remove_dir_all(&dir);
}

//! Labels that say what a run's own end shows (issue #19), through the real binary: on a basin
//! grid at B1 = 5.5 where many runs settle on the period-3 orbit after a long chaotic
//! transient, no row is `chaotic` without a chaotic exponent or while its last strobe points lie
//! on a catalogued orbit, and every row's label agrees with an independent look at its own last
//! 100 strobe points.

mod run_support;
use run_support::*;
use std::collections::BTreeMap;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
}

/// The smallest p ≤ 64 with which every one of `pts` repeats p later within 1e-6.
fn period_of(pts: &[[f64; 2]]) -> Option<usize> {
    (1..=64).find(|&p| pts.len() > 3 * p && (0..pts.len() - p).all(|i| dist(pts[i], pts[i + p]) < 1e-6))
}

/// Whether each of the last 10 points lies within 1e-3 of a point of `orbit`.
fn ends_on(pts: &[[f64; 2]], orbit: &[[f64; 2]]) -> bool {
    pts[pts.len() - 10..].iter().all(|&p| orbit.iter().any(|&q| dist(p, q) < 1e-3))
}

/// attractors.parquet's periodic rows: id → points.
fn catalogued_orbits(path: &std::path::Path) -> BTreeMap<u64, Vec<[f64; 2]>> {
    use arrow_array::{Array, Float64Array, ListArray, UInt32Array};
    let (batches, _) = read(path);
    let mut out = BTreeMap::new();
    for b in batches {
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        let (id, period, x, v) = (col("attractor_id"), col("period"), col("x"), col("v"));
        let id = id.as_any().downcast_ref::<UInt32Array>().unwrap();
        let period = period.as_any().downcast_ref::<UInt32Array>().unwrap();
        let (x, v) = (
            x.as_any().downcast_ref::<ListArray>().unwrap(),
            v.as_any().downcast_ref::<ListArray>().unwrap(),
        );
        for i in 0..b.num_rows() {
            if period.is_null(i) {
                continue;
            }
            let (xs, vs) = (x.value(i), v.value(i));
            let (xs, vs) = (
                xs.as_any().downcast_ref::<Float64Array>().unwrap(),
                vs.as_any().downcast_ref::<Float64Array>().unwrap(),
            );
            out.insert(id.value(i) as u64, (0..xs.len()).map(|k| [xs.value(k), vs.value(k)]).collect());
        }
    }
    out
}

#[test]
fn no_transient_is_written_chaotic_and_every_label_agrees_with_the_runs_own_end() {
    let dir = scratch("labels-grid");
    let out = dir.join("out");
    ok(&gearbif(&["run", &job("grid-b1-5.5.toml"), "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let strobe = table(&strobe_parts(&out));
    let mut points: BTreeMap<u64, Vec<[f64; 2]>> = BTreeMap::new();
    let (sid, sx, sv) = (strobe.col("task_id"), strobe.col("x"), strobe.col("v"));
    for r in &strobe.rows {
        points.entry(r[sid].u64()).or_default().push([r[sx].f64(), r[sv].f64()]);
    }
    let orbits = catalogued_orbits(&out.join("attractors.parquet"));
    assert!(!orbits.is_empty());
    let c = |n: &str| tasks.column(n);
    let (ids, label, period, lmax, aid, joined) =
        (c("task_id"), c("label"), c("period"), c("lyapunov_max"), c("attractor_id"), c("joined_by"));
    let mut chaotic = 0;
    let mut late = 0;
    for i in 0..tasks.rows.len() {
        let pts = &points[&ids[i].u64()];
        assert_eq!(pts.len(), 200);
        let last = &pts[100..];
        let own = period_of(last);
        let on_orbit: Vec<u64> = orbits.iter().filter(|(_, o)| ends_on(pts, o)).map(|(&k, _)| k).collect();
        match label[i].str() {
            "chaotic" => {
                chaotic += 1;
                assert!(lmax[i].f64() >= 0.01, "task {i}: chaotic with λ_max {}", lmax[i].f64());
                assert!(on_orbit.is_empty(), "task {i}: chaotic, but its end lies on orbit {on_orbit:?}");
                assert_eq!(own, None, "task {i}: chaotic, but its last 100 points repeat");
            }
            "periodic" => {
                let p = period[i].u64() as usize;
                let k = aid[i].u64();
                // Its last 100 points repeat with its period, or it ended on its orbit.
                assert!(
                    own == Some(p) || on_orbit.contains(&k),
                    "task {i}: periodic {p} on {k}, its own end: period {own:?}, on {on_orbit:?}"
                );
                assert_eq!(orbits[&k].len(), p);
                if own != Some(p) {
                    late += 1;
                }
                if joined[i] != Cell::Null {
                    assert_eq!(joined[i].str(), "ended-on-orbit");
                }
            }
            other => {
                assert_eq!(own, None, "task {i}: {other}, but its last 100 points repeat");
                assert!(on_orbit.is_empty(), "task {i}: {other}, but its end lies on {on_orbit:?}");
                assert_eq!(aid[i], Cell::Null, "task {i}: an unresolved run is in no attractor");
            }
        }
    }
    // The grid holds both attractors, and runs that settled late.
    assert!(chaotic > 20 && late > 0, "chaotic {chaotic}, settled late {late}");
    let _ = std::fs::remove_dir_all(&dir);
}

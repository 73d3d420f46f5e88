//! `gearbif reconcile SWEEP_DIR CONT_DIR …` end to end, through the real binary: a sweep and a
//! continuation of the same gear agree where they must (a linear gear's one orbit is seen at
//! every sweep value inside its stable stretch; the hysteresis ends of a quasi-static sweep lie
//! at located folds), a branch the sweep misses is `not-seen`, a jump with its special points
//! removed is `unexplained`, and bad arguments exit 2.

mod run_support;
use arrow_array::{Array, Float64Array, StringArray, UInt32Array};
use gearbif_store::{
    BranchRow, BranchRows, ContinuationResults, OrbitColumns, ParquetSink, SpecialPoint, SpecialPointRows,
};
use run_support::*;
use std::path::{Path, PathBuf};

/// One row of reconcile.parquet, the columns the tests look at.
#[derive(Debug, Clone)]
struct Row {
    event: String,
    parameter: String,
    explained_by: String,
    from_value: f64,
    to_value: f64,
    special_point_value: Option<f64>,
    distance: Option<f64>,
    branch_id: Option<u32>,
    sampled: Option<u32>,
    seen: Option<u32>,
    from_label: Option<String>,
    to_label: Option<String>,
    from_period: Option<u32>,
    to_period: Option<u32>,
    other_value: Option<f64>,
    reason: Option<String>,
    unresolved_between: Option<u32>,
}

fn rows(path: &Path) -> Vec<Row> {
    let (batches, _) = read(path);
    let mut out = Vec::new();
    for b in &batches {
        let s =
            |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
        let f =
            |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone();
        let u =
            |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<UInt32Array>().unwrap().clone();
        let (event, explained, from_label, to_label) =
            (s("event"), s("explained_by"), s("from_label"), s("to_label"));
        let parameter = s("parameter");
        let (from, to, value, distance) =
            (f("from_value"), f("to_value"), f("special_point_value"), f("distance"));
        let (branch, sampled, seen) = (u("branch_id"), u("sampled"), u("seen"));
        let (from_period, to_period, other_value) = (u("from_period"), u("to_period"), f("other_value"));
        // Absent from a table written before they existed.
        let reason =
            b.column_by_name("reason").and_then(|c| c.as_any().downcast_ref::<StringArray>().cloned());
        let unresolved_between = b
            .column_by_name("unresolved_between")
            .and_then(|c| c.as_any().downcast_ref::<UInt32Array>().cloned());
        let of = |a: &Float64Array, i: usize| a.is_valid(i).then(|| a.value(i));
        let ou = |a: &UInt32Array, i: usize| a.is_valid(i).then(|| a.value(i));
        let os = |a: &StringArray, i: usize| a.is_valid(i).then(|| a.value(i).to_string());
        for i in 0..b.num_rows() {
            out.push(Row {
                event: event.value(i).into(),
                parameter: parameter.value(i).into(),
                explained_by: explained.value(i).into(),
                from_value: from.value(i),
                to_value: to.value(i),
                special_point_value: of(&value, i),
                distance: of(&distance, i),
                branch_id: ou(&branch, i),
                sampled: ou(&sampled, i),
                seen: ou(&seen, i),
                from_label: os(&from_label, i),
                to_label: os(&to_label, i),
                from_period: ou(&from_period, i),
                to_period: ou(&to_period, i),
                other_value: of(&other_value, i),
                reason: reason.as_ref().and_then(|a| os(a, i)),
                unresolved_between: unresolved_between.as_ref().and_then(|a| ou(a, i)),
            });
        }
    }
    out
}

/// Runs a sweep job and a continuation job (texts) into `dir/sweep` and `dir/cont`.
fn sweep_and_continuation(dir: &Path, sweep: &str, cont: &str) -> (PathBuf, PathBuf) {
    let (sj, cj) = (dir.join("sweep.toml"), dir.join("cont.toml"));
    std::fs::write(&sj, sweep).unwrap();
    std::fs::write(&cj, cont).unwrap();
    let (so, co) = (dir.join("sweep"), dir.join("cont"));
    ok(&gearbif(&["run", s(&sj), "--out", s(&so), "--quiet", "--no-plots"]));
    ok(&gearbif(&["continue", s(&cj), "--out", s(&co), "--quiet", "--no-plots"]));
    (so, co)
}

fn write(path: &Path, batch: arrow_array::RecordBatch) {
    let mut sink = ParquetSink::create(path, batch.schema(), &[]).unwrap();
    sink.write(&batch).unwrap();
    sink.finish().unwrap();
}

/// Branches for [`edited_copy`]: per branch its points `(parameter, x, v, stable)`.
type Branches = Vec<Vec<(f64, Vec<f64>, Vec<f64>, bool)>>;

/// A copy of the continuation in `from` whose branches are `edit`ed from its own (and whose
/// special points are kept, or dropped).
fn edited_copy(from: &Path, to: &Path, keep_special: bool, edit: impl Fn(&ContinuationResults) -> Branches) {
    edited_special(from, to, |c| if keep_special { c.special.clone() } else { Vec::new() }, edit);
}

/// [`edited_copy`] with the special points `special` gives.
fn edited_special(
    from: &Path,
    to: &Path,
    special: impl Fn(&ContinuationResults) -> Vec<SpecialPoint>,
    edit: impl Fn(&ContinuationResults) -> Branches,
) {
    std::fs::create_dir_all(to).unwrap();
    std::fs::copy(from.join("manifest.json"), to.join("manifest.json")).unwrap();
    let c = ContinuationResults::open(from).unwrap();
    let mut table = BranchRows::new(&c.parameter);
    for (b, points) in edit(&c).iter().enumerate() {
        for (i, (lambda, x, v, stable)) in points.iter().enumerate() {
            table.push(&BranchRow {
                orbit: OrbitColumns {
                    branch_id: b as u32,
                    point: i as u32,
                    parameter: *lambda,
                    period: x.len() as u32,
                    x,
                    v,
                    multipliers: [(0.5, 0.0), (0.5, 0.0)],
                },
                parent_branch: None,
                stable: *stable,
                x_min: 0.0,
                x_max: 1.0,
                regime: "no-impact",
                crossings_drive: 0,
                crossings_back: 0,
                newton_iterations: 1,
                residual: 0.0,
                det_m: 0.25,
            });
        }
    }
    write(&to.join("branches.parquet"), table.take_batch());
    let mut table = SpecialPointRows::new(&c.parameter);
    {
        for s in &special(&c) {
            let orbit = OrbitColumns {
                branch_id: s.branch_id,
                point: s.point,
                parameter: s.parameter,
                period: s.period,
                x: &s.x,
                v: &s.v,
                multipliers: [(0.5, 0.0), (0.5, 0.0)],
            };
            table.push(&orbit, &s.kind, "");
        }
    }
    write(&to.join("special_points.parquet"), table.take_batch());
}

#[test]
fn the_linear_gears_one_orbit_is_seen_and_a_branch_the_sweep_misses_is_not() {
    let dir = scratch("reconcile-linear");
    let (sweep, cont) = sweep_and_continuation(&dir, LINEAR_SWEEP, LINEAR_CONTINUATION);
    let err = ok(&gearbif(&["reconcile", s(&sweep), s(&cont)]));
    assert!(err.contains("gearbif reconcile: 1 rows"), "{err}");
    let r = rows(&sweep.join("reconcile.parquet"));
    // One attractor throughout, the period-1 orbit with no impacts: no event, one stretch,
    // the orbit found at the three sweep values strictly inside [3.8, 4.2].
    assert_eq!(r.len(), 1, "{r:?}");
    let row = &r[0];
    assert_eq!((row.event.as_str(), row.explained_by.as_str()), ("branch-stretch", "seen"));
    assert_eq!((row.sampled, row.seen), (Some(3), Some(3)));
    assert!(
        (row.from_value.min(row.to_value) - 3.8).abs() < 1e-9
            && (row.from_value.max(row.to_value) - 4.2).abs() < 1e-9
    );
    assert!(!sweep.join("reconcile.parquet.partial").exists());

    // The same branch moved by 1 in x (20 times the tolerance) is on no attractor of the
    // sweep; a stable stretch narrower than the sweep's step holds no sweep value; the true
    // branch beside them is still seen.
    let edited = dir.join("edited");
    edited_copy(&cont, &edited, true, |c| {
        let shifted = c
            .branches
            .iter()
            .map(|b| (b.parameter, b.x.iter().map(|x| x + 1.0).collect(), b.v.clone(), true))
            .collect();
        let narrow = vec![(3.91, vec![0.0], vec![0.0], true), (3.99, vec![0.0], vec![0.0], true)];
        let true_one = c.branches.iter().map(|b| (b.parameter, b.x.clone(), b.v.clone(), b.stable)).collect();
        vec![shifted, narrow, true_one]
    });
    ok(&gearbif(&["reconcile", s(&sweep), s(&edited), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    let by_branch: Vec<(Option<u32>, &str)> =
        r.iter().map(|r| (r.branch_id, r.explained_by.as_str())).collect();
    assert_eq!(by_branch, [(Some(0), "not-seen"), (Some(1), "not-sampled"), (Some(2), "seen")]);
    assert_eq!((r[0].sampled, r[0].seen), (Some(3), Some(0)));
    assert_eq!(r[1].sampled, Some(0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_exit_2_with_a_message() {
    let dir = scratch("reconcile-bad");
    let (sweep, cont) = sweep_and_continuation(&dir, LINEAR_SWEEP, LINEAR_CONTINUATION);
    let refused = |args: &[&str], says: &str| {
        let o = gearbif(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    };
    let missing = dir.join("missing");
    refused(&["reconcile", s(&missing), s(&cont)], "no such directory");
    refused(&["reconcile", s(&sweep), s(&missing)], "no such directory");
    refused(&["reconcile", s(&cont), s(&sweep)], "is a continuation's directory");
    refused(&["reconcile", s(&sweep), s(&sweep)], "not a continuation's output directory");
    refused(&["reconcile", s(&sweep)], "CONT_DIR");
    // A continuation in ω along a sweep in B1: no common parameter.
    let omega = dir.join("omega.toml");
    std::fs::write(
        &omega,
        LINEAR_CONTINUATION
            .replace("parameter = \"model.b1\"", "parameter = \"model.omega\"")
            .replace("range = [3.8, 4.2]", "range = [1.15, 1.25]"),
    )
    .unwrap();
    let omega_out = dir.join("omega");
    ok(&gearbif(&["continue", s(&omega), "--out", s(&omega_out), "--quiet", "--no-plots"]));
    refused(&["reconcile", s(&sweep), s(&omega_out)], "no common parameter");
    // The same parameter on another gear (ω = 1.3 instead of 1.2).
    let other = dir.join("other.toml");
    std::fs::write(&other, LINEAR_CONTINUATION.replace("omega = 1.2", "omega = 1.3")).unwrap();
    let other_out = dir.join("other");
    ok(&gearbif(&["continue", s(&other), "--out", s(&other_out), "--quiet", "--no-plots"]));
    refused(&["reconcile", s(&sweep), s(&other_out)], "model.omega: 1.3 vs 1.2");
    assert!(!sweep.join("reconcile.parquet").exists(), "nothing written when refused");
    let o = gearbif(&["reconcile", "--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("likely-boundary-crisis") && text.contains("SWEEP_DIR"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The (ω, B1) plane of tests/plot.rs's atlas job: regime boundaries between its cells.
const ATLAS_SWEEP: &str = r#"name = "reconcile-atlas"
seed = 1
[run]
transient = 200
record = 0
[sweep]
"model.omega" = { list = [0.8, 1.5, 2.6] }
"model.b1" = { list = [1.0, 4.0] }
initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
[analysis]
lyapunov = true
label_periods = 300
"#;

#[test]
fn a_cell_boundary_is_explained_by_a_curve_through_it_and_by_none_far_from_it() {
    let dir = scratch("reconcile-cells");
    let (sweep, cont) = sweep_and_continuation(&dir, ATLAS_SWEEP, LINEAR_CONTINUATION);
    // The continuation's tables with curves over (ω, B1), of the atlas's gear.
    let curved = dir.join("curved");
    edited_copy(&cont, &curved, true, |c| {
        vec![c.branches.iter().map(|b| (b.parameter, b.x.clone(), b.v.clone(), b.stable)).collect()]
    });
    let mut m = manifest(&curved);
    m["job"]["model"] = manifest(&sweep)["job"]["model"].clone();
    std::fs::write(curved.join("manifest.json"), serde_json::to_string(&m).unwrap()).unwrap();
    // A grazing curve far outside the plane explains nothing.
    write_curves(
        &curved,
        ["model.omega", "model.b1"],
        &[(0, "grazing", vec![(10.0, 0.0), (10.0, 10.0)])],
        &[],
    );
    ok(&gearbif(&["reconcile", s(&sweep), s(&curved), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    let cells: Vec<&Row> = r.iter().filter(|r| r.event.starts_with("cell-")).collect();
    assert!(
        !cells.is_empty(),
        "the plane has a regime boundary (no-impact at ω = 2.6, impacts at 0.8): {r:?}"
    );
    assert!(
        cells.iter().all(|r| r.explained_by == "unexplained" || r.explained_by == "likely-boundary-crisis"),
        "{cells:?}"
    );
    // A curve through the midpoint of the first boundary (across it) explains that one, at
    // distance 0.
    let first = cells[0].clone();
    let mid = (first.from_value + first.to_value) / 2.0;
    let curve = if first.parameter == "model.omega" {
        vec![(mid, 0.0), (mid, 5.0)]
    } else {
        vec![(0.0, mid), (3.0, mid)]
    };
    write_curves(&curved, ["model.omega", "model.b1"], &[(0, "grazing", curve)], &[]);
    ok(&gearbif(&["reconcile", s(&sweep), s(&curved), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    let again = r
        .iter()
        .find(|r| r.event == first.event && r.from_value == first.from_value && r.to_value == first.to_value)
        .unwrap();
    assert_eq!(again.explained_by, "grazing", "{again:?}");
    assert!(again.distance.unwrap() < 1e-12, "{again:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The up and down sweeps of tests/jobs/reconcile-omega.toml (jobs/omega-up-down.toml around
/// ω = 0.975) part at 0.975 alone: the up sweep on a period-3 orbit, the down one on a
/// period-18 orbit; below the interval both are on the period-3 orbit, above it on a chaotic
/// attractor. At the upper end the up sweep's period-3 orbit ends at its fold 0.977573301,
/// inside the step, which the continuation locates. At the lower end the down sweep leaves the
/// period-18 orbit, which the continuation (of period 3) does not hold: the period-3 orbit's
/// other fold 0.971251746 lies inside that step but is no point of the orbit that ends, and the
/// row is `unexplained`, its reason naming it. With the special points removed, the lower ends
/// are unexplained and the upper ones, where the down sweep comes off the chaotic attractor,
/// `likely-boundary-crisis`.
#[test]
fn the_hysteresis_ends_of_an_up_down_sweep_are_the_folds_of_the_orbit_that_ends() {
    let dir = scratch("reconcile-omega");
    let (sweep, cont) = (dir.join("sweep"), dir.join("cont"));
    ok(&gearbif(&["run", &job("reconcile-omega.toml"), "--out", s(&sweep), "--quiet", "--no-plots"]));
    ok(&gearbif(&["continue", &job("reconcile-omega-p3.toml"), "--out", s(&cont), "--quiet", "--no-plots"]));
    let err = ok(&gearbif(&["reconcile", s(&sweep), s(&cont)]));
    let r = rows(&sweep.join("reconcile.parquet"));
    let ends: Vec<&Row> = r.iter().filter(|r| r.event.starts_with("hysteresis")).collect();
    assert_eq!(ends.len(), 4, "two starts, two ends each: {ends:?}\n{err}");
    let folds = ContinuationResults::open(&cont).unwrap().special;
    for e in &ends {
        assert_eq!((e.from_label.as_deref(), e.to_label.as_deref()), (Some("periodic"), Some("periodic")));
        assert_eq!((e.from_period, e.to_period), (Some(3), Some(18)), "{e:?}");
        let (lo, hi) = (e.from_value.min(e.to_value), e.from_value.max(e.to_value));
        assert!((hi - lo - 1.0 / 120.0).abs() < 1e-12, "{e:?}");
        // The one-point interval's ends straddle 0.975.
        let which = if e.event == "hysteresis-lower" { hi } else { lo };
        assert!((which - 0.975).abs() < 1e-12, "{e:?}");
        if e.event == "hysteresis-upper" {
            assert_eq!(e.explained_by, "fold", "{e:?}");
            let at = e.special_point_value.unwrap();
            assert!(folds.iter().any(|f| f.kind == "fold" && f.period == 3 && f.parameter == at), "{e:?}");
            // Inside the step (0.0026 from its lower value).
            assert!(lo < at && at < hi && (at - 0.977573301).abs() < 1e-8, "{e:?}");
            assert_eq!(e.distance, Some(0.0));
        } else {
            assert_eq!((e.explained_by.as_str(), e.special_point_value), ("unexplained", None), "{e:?}");
            let why = e.reason.as_deref().unwrap_or("");
            assert!(
                why.contains("period 18 → period 3") && why.contains("fold of period 3 at 0.97125"),
                "{e:?}"
            );
        }
    }
    assert!(err.contains("hysteresis-upper model.omega") && err.contains("fold at 0.977573301"), "{err}");

    let bare = dir.join("bare");
    edited_copy(&cont, &bare, false, |c| {
        vec![c.branches.iter().map(|b| (b.parameter, b.x.clone(), b.v.clone(), b.stable)).collect()]
    });
    ok(&gearbif(&["reconcile", s(&sweep), s(&bare), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    let ends: Vec<&Row> = r.iter().filter(|r| r.event.starts_with("hysteresis")).collect();
    assert_eq!(ends.len(), 4);
    for e in &ends {
        // Above the interval the down sweep comes off a chaotic attractor: with no point to
        // explain the upper end, that chaos ending is the likely cause; the lower end has none.
        let expected = if e.event == "hysteresis-upper" { "likely-boundary-crisis" } else { "unexplained" };
        assert_eq!((e.explained_by.as_str(), e.special_point_value), (expected, None), "{e:?}");
        assert!(e.reason.as_deref().is_some_and(|w| w.contains("no special point lies between")), "{e:?}");
    }
    // The period-3 orbit's stable stretch through 0.975 is the up sweep's attractor.
    assert!(r.iter().any(|r| r.event == "branch-stretch" && r.explained_by == "seen"), "{r:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The ideal gear's (ω, B1) plane right of the period-1 orbit's doubling-grazing point, by brute
/// force: the period-1 orbit leaves its teeth in contact (no impact) at high ω and low B1, and
/// impacts single-sidedly beyond.
const GRAZING_ATLAS: &str = r#"name = "reconcile-grazing-atlas"
seed = 1
[integrator]
method = "exact"
[run]
transient = 200
record = 0
[sweep]
"model.omega" = { linspace = [1.9, 3.0, 12] }
"model.b1" = { linspace = [1.0, 6.0, 6] }
initial = { list = [[1.0, 0.0]] }
[analysis]
label_periods = 100
early_stop = true
"#;

/// The period-1 orbit continued in ω from the no-impact side and its grazing continued in
/// (ω, B1) (jobs/continue2-period1.toml, the grazing curve only, from `b1` over `b1_range`).
fn grazing_curve_job(b1: f64, b1_range: &str) -> String {
    format!(
        r#"name = "reconcile-grazing-curve"
[model]
omega = 3.0
b1 = {b1}
[run]
transient = 500
[continuation]
parameter = "model.omega"
range = [1.9, 3.5]
start = {{ x0 = 1.0, v0 = 0.0 }}
switch = false
step = 0.01
max_step = 0.05
max_period = 8
max_points = 2000
[continuation.curves]
parameter = "model.b1"
range = {b1_range}
kinds = ["grazing"]
"#
    )
}

/// Every boundary between no-impact and single-sided cells of a brute-force atlas lies within
/// one cell of the continued grazing curve, and is explained by it; where the curve was not
/// continued (a B1 range that stops short) the same boundaries above it are not. Two
/// continuation directories give one row per boundary, not one per directory.
#[test]
fn the_brute_force_atlas_boundaries_of_impact_lie_on_the_continued_grazing_curve() {
    let dir = scratch("reconcile-grazing");
    let (sweep, cont) = sweep_and_continuation(&dir, GRAZING_ATLAS, &grazing_curve_job(4.0, "[1.0, 6.0]"));
    ok(&gearbif(&["reconcile", s(&sweep), s(&cont), "--quiet"]));
    let impact = |r: &&Row| r.event == "cell-regime-change";
    let all = rows(&sweep.join("reconcile.parquet"));
    let boundaries: Vec<Row> = all.iter().filter(impact).cloned().collect();
    assert!(boundaries.len() >= 8, "the grazing line crosses the plane: {boundaries:?}");
    for r in &boundaries {
        assert_eq!(r.explained_by, "grazing", "{r:?}");
        assert_eq!(r.distance, Some(0.0), "crossed between the two cells: {r:?}");
    }

    // The curve continued over B1 ∈ [5, 6] only: the boundaries at B1 ≤ 4 have no curve near.
    let short = dir.join("short");
    let job = dir.join("short.toml");
    std::fs::write(&job, grazing_curve_job(5.5, "[5.0, 6.0]")).unwrap();
    ok(&gearbif(&["continue", s(&job), "--out", s(&short), "--quiet", "--no-plots"]));
    ok(&gearbif(&["reconcile", s(&sweep), s(&short), "--quiet"]));
    let cut = rows(&sweep.join("reconcile.parquet"));
    let unexplained = cut.iter().filter(impact).filter(|r| r.explained_by == "unexplained").count();
    assert!(unexplained >= 2, "{cut:?}");

    // Both directories: each boundary once, explained by the full curve.
    ok(&gearbif(&["reconcile", s(&sweep), s(&short), s(&cont), "--quiet"]));
    let both: Vec<Row> = rows(&sweep.join("reconcile.parquet")).into_iter().filter(|r| impact(&r)).collect();
    assert_eq!(both.len(), boundaries.len(), "{both:?}");
    assert!(both.iter().all(|r| r.explained_by == "grazing"), "{both:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The ideal gear's (ω, B1) plane across the period-1 orbit's period doubling, by brute force
/// from the paper's two starts: period 1 at high ω, period 2 below the doubling (ω ≈ 1.75–1.85
/// over B1 ∈ [3, 6]).
const DOUBLING_ATLAS: &str = r#"name = "reconcile-doubling-atlas"
seed = 1
[integrator]
method = "exact"
[run]
transient = 300
record = 0
[sweep]
"model.omega" = { linspace = [1.6, 2.0, 11] }
"model.b1" = { linspace = [3.0, 6.0, 7] }
initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
[analysis]
label_periods = 100
early_stop = true
"#;

/// The period-1 orbit continued down in ω from the no-impact side and its period doubling
/// continued in (ω, B1) (jobs/continue2-period1.toml, the doubling curve only).
const DOUBLING_CURVE: &str = r#"name = "reconcile-doubling-curve"
[model]
omega = 3.0
b1 = 4.0
[run]
transient = 500
[continuation]
parameter = "model.omega"
range = [1.6, 3.5]
start = { x0 = 1.0, v0 = 0.0 }
switch = false
step = 0.01
max_step = 0.05
max_period = 8
max_points = 2000
[continuation.curves]
parameter = "model.b1"
range = [1.0, 6.0]
kinds = ["period-doubling"]
"#;

/// What the tasks of one cell of a two-axis sweep say: each resolved task's period (`None` for
/// a non-periodic one) and label, and whether every task resolved.
#[derive(Debug, Default, Clone)]
struct CellTasks {
    periods: Vec<Option<u32>>,
    labels: Vec<String>,
    all_resolved: bool,
}

impl CellTasks {
    /// The cell's period where it is unambiguous: every task resolved, periodic, and of one
    /// period (two starts on attractors of different periods are a coexistence, whose cell
    /// takes its period by majority, not from the orbit the curve belongs to).
    fn period(&self) -> Option<u32> {
        let first = (*self.periods.first()?)?;
        (self.all_resolved && self.periods.iter().all(|p| *p == Some(first))).then_some(first)
    }
}

/// The cells of a sweep with axes `model.omega` and `model.b1`, keyed by the bits of (ω, B1).
fn cells(sweep: &Path) -> std::collections::BTreeMap<(u64, u64), CellTasks> {
    let (batches, _) = read(&sweep.join("tasks.parquet"));
    let mut out: std::collections::BTreeMap<(u64, u64), CellTasks> = Default::default();
    for b in &batches {
        let f =
            |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone();
        let s =
            |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
        let period =
            b.column_by_name("period").unwrap().as_any().downcast_ref::<UInt32Array>().unwrap().clone();
        let (omega, b1, status, label) = (f("model.omega"), f("model.b1"), s("status"), s("label"));
        for i in 0..b.num_rows() {
            let c = out
                .entry((omega.value(i).to_bits(), b1.value(i).to_bits()))
                .or_insert_with(|| CellTasks { all_resolved: true, ..Default::default() });
            let resolved = status.value(i) == "ok" && label.value(i) != "unresolved";
            c.all_resolved &= resolved;
            if resolved {
                c.periods.push(period.is_valid(i).then(|| period.value(i)));
                c.labels.push(label.value(i).to_string());
            }
        }
    }
    out
}

/// Where the polyline `pts` of (ω, B1) crosses `B1 = b1`: the ω of each crossing (a vertex on
/// the line counted once).
fn crossings_at(pts: &[(f64, f64)], b1: f64) -> Vec<f64> {
    pts.windows(2)
        .filter(|w| (w[0].1 <= b1) != (w[1].1 <= b1))
        .map(|w| w[0].0 + (b1 - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .collect()
}

/// Every period 1 ↔ 2 boundary between neighbouring cells of a brute-force atlas whose two
/// cells are unambiguous is crossed between them by the continued period-doubling curve and is
/// explained by it; conversely, wherever the doubling curve passes between two cells along ω
/// and the cell on its low-ω side (where the period-1 orbit has doubled) is seen at period 2 —
/// the doubling is supercritical there — the atlas's period changes within one cell.
#[test]
fn the_brute_force_atlas_period_boundaries_lie_on_the_continued_doubling_curve() {
    let dir = scratch("reconcile-doubling");
    let (sweep, cont) = sweep_and_continuation(&dir, DOUBLING_ATLAS, DOUBLING_CURVE);
    ok(&gearbif(&["reconcile", s(&sweep), s(&cont), "--quiet"]));
    let all = rows(&sweep.join("reconcile.parquet"));
    let cells = cells(&sweep);
    let omegas: Vec<f64> = (0..11).map(|i| 1.6 + 0.04 * i as f64).collect();
    let b1s: Vec<f64> = (0..7).map(|i| 3.0 + 0.5 * i as f64).collect();
    // The sweep's own values (linspace), matched to these to 1e-12.
    let values = |which: usize| -> Vec<f64> {
        let mut v: Vec<f64> =
            cells.keys().map(|k| f64::from_bits(if which == 0 { k.0 } else { k.1 })).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (sw_omega, sw_b1) = (values(0), values(1));
    assert_eq!((sw_omega.len(), sw_b1.len()), (omegas.len(), b1s.len()));
    let cell = |w: f64, b: f64| -> &CellTasks {
        let wi = sw_omega.iter().position(|x| (x - w).abs() < 1e-9).unwrap();
        let bi = sw_b1.iter().position(|x| (x - b).abs() < 1e-9).unwrap();
        &cells[&(sw_omega[wi].to_bits(), sw_b1[bi].to_bits())]
    };
    let mut grid = String::new();
    for &b in b1s.iter().rev() {
        grid += &format!("B1 = {b:.2}:");
        for &w in &omegas {
            let c = cell(w, b);
            grid += &match c.period() {
                Some(p) => format!(" {p:>3}"),
                None => format!(" {:>3}", if c.labels.iter().any(|l| l == "chaotic") { "ch" } else { "?" }),
            };
        }
        grid += "\n";
    }
    eprintln!("periods (ω from {} to {}):\n{grid}", omegas[0], omegas[10]);
    for (k, c) in &cells {
        if c.period().is_none() {
            eprintln!(
                "({}, {}): {:?} {:?} resolved {}",
                f64::from_bits(k.0),
                f64::from_bits(k.1),
                c.periods,
                c.labels,
                c.all_resolved
            );
        }
    }

    // 1. Every unambiguous period 1 ↔ 2 boundary is explained by the doubling curve.
    let one_two = |r: &&Row| {
        r.event == "cell-period-change"
            && matches!((r.from_period, r.to_period), (Some(1), Some(2)) | (Some(2), Some(1)))
    };
    let mut checked = 0;
    for r in all.iter().filter(one_two) {
        let other = r.other_value.unwrap();
        let (a, b) = if r.parameter == "model.omega" {
            (cell(r.from_value, other), cell(r.to_value, other))
        } else {
            (cell(other, r.from_value), cell(other, r.to_value))
        };
        eprintln!("{r:?}\n  sides {:?} {:?}", a.period(), b.period());
        if a.period().is_none() || b.period().is_none() {
            continue;
        }
        checked += 1;
        assert_eq!(r.explained_by, "period-doubling", "{r:?}");
        assert_eq!(r.distance, Some(0.0), "crossed between the two cells: {r:?}");
    }

    // 2. Where the curve passes between two cells along ω with period 2 seen on its low side,
    // the period changes within one cell: the first unambiguous cell above the crossing is at
    // period 1. One ambiguous cell may lie between (the cell next to the crossing where the two
    // starts part, or where one has not settled: near the doubling the period-2 orbit's
    // multiplier is close to −1 and the transient slow), and then the change is across it.
    let results = ContinuationResults::open(&cont).unwrap();
    let curves = results.curves.expect("the continuation has curves");
    let mut polylines: std::collections::BTreeMap<u32, Vec<(f64, f64)>> = Default::default();
    for p in curves.points.iter().filter(|p| p.kind == "period-doubling") {
        polylines.entry(p.curve_id).or_default().push((p.values[0], p.values[1]));
    }
    assert!(!polylines.is_empty(), "the doubling was continued");
    let mut crossed = 0;
    for &b in &b1s {
        for w_pd in polylines.values().flat_map(|pts| crossings_at(pts, b)) {
            let Some(i) = omegas.windows(2).position(|w| w[0] < w_pd && w_pd < w[1]) else { continue };
            // The low side: the cell below the crossing, or the one below it if that one is
            // ambiguous and the crossing lies within one cell of it.
            let low = [i, i.wrapping_sub(1)]
                .into_iter()
                .filter(|&j| j < omegas.len() && w_pd - omegas[j] <= 0.04 * 2.0)
                .find_map(|j| cell(omegas[j], b).period().map(|p| (j, p)));
            let high = [i + 1, i + 2]
                .into_iter()
                .filter(|&j| j < omegas.len())
                .find_map(|j| cell(omegas[j], b).period().map(|p| (j, p)));
            eprintln!("curve at B1 = {b}: ω = {w_pd:.6}, low side {low:?}, high side {high:?}");
            let Some((lo, 2)) = low else { continue };
            crossed += 1;
            let (hi, period) = high.expect("an unambiguous cell above the crossing");
            assert_eq!(
                period, 1,
                "the period does not change across the doubling at (ω, B1) = ({w_pd}, {b})"
            );
            assert!(hi - lo <= 3, "the change is spread over more than one cell beside the crossing");
        }
    }
    eprintln!("{checked} boundaries checked, {crossed} crossings of the curve with period 2 beside it");
    assert!(checked >= 3 && crossed >= 3, "{checked} boundaries, {crossed} crossings");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every row that names a special point, a curve's crossing or an attractor's grazing has it
/// between the two sampled values the event was seen between: nothing outside them explains.
fn assert_explained_inside(rows: &[Row], what: &str) -> usize {
    let mut n = 0;
    for r in rows.iter().filter(|r| r.event != "branch-stretch") {
        let (lo, hi) = (r.from_value.min(r.to_value), r.from_value.max(r.to_value));
        match r.special_point_value {
            Some(at) => {
                n += 1;
                assert!(lo <= at && at <= hi, "{what}: explained from outside its step: {r:?}");
                assert_eq!(r.distance, Some(0.0), "{what}: {r:?}");
            }
            None => assert!(
                ["unexplained", "likely-boundary-crisis"].contains(&r.explained_by.as_str()),
                "{what}: explained with no point: {r:?}"
            ),
        }
        if r.unresolved_between.is_some_and(|n| n > 0) {
            assert!(r.reason.as_deref().is_some_and(|w| w.contains("unresolved")), "{what}: {r:?}");
        }
        if r.explained_by == "unexplained" || r.explained_by == "likely-boundary-crisis" {
            assert!(r.reason.as_deref().is_some_and(|w| !w.is_empty()), "{what}: no reason: {r:?}");
        }
    }
    n
}

/// A shipped job's text with `from` replaced by `to` (which must be there: the test follows
/// the shipped job).
fn shipped(name: &str, edits: &[(&str, &str)]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("jobs").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{}: no `{from}`", path.display());
        text = text.replace(from, to);
    }
    text
}

/// Runs `sweep` and the continuations `conts` (job texts) in `dir`, reconciles them and returns
/// the rows.
fn reconciled(dir: &Path, sweep: &str, conts: &[&str]) -> Vec<Row> {
    let sj = dir.join("sweep.toml");
    std::fs::write(&sj, sweep).unwrap();
    let so = dir.join("sweep");
    ok(&gearbif(&["run", s(&sj), "--out", s(&so), "--quiet", "--no-plots"]));
    let mut args = vec!["reconcile".to_string(), s(&so).to_string()];
    for (i, c) in conts.iter().enumerate() {
        let (cj, co) = (dir.join(format!("cont{i}.toml")), dir.join(format!("cont{i}")));
        std::fs::write(&cj, c).unwrap();
        ok(&gearbif(&["continue", s(&cj), "--out", s(&co), "--quiet", "--no-plots"]));
        args.push(s(&co).to_string());
    }
    args.push("--quiet".into());
    ok(&gearbif(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    rows(&so.join("reconcile.parquet"))
}

/// The property over the shipped up/down sweeps reconciled against their continuation jobs
/// (docs/atlas.md), over reduced ranges with the shipped steps, starts and settings: ω over
/// [0.8667, 1.0083] (the resonance's period-1 → 4 cascade, the chaotic → period-6 change, the
/// period-3 orbit's coexistence at 0.975), B1 over [1.5, 2.3] (the period-1 orbit's doubling,
/// the period-2 orbit's cascade).
#[test]
fn every_explained_row_of_the_shipped_up_down_sweeps_lies_between_its_two_values() {
    let dir = scratch("reconcile-shipped-omega");
    let sweep = shipped(
        "omega-up-down.toml",
        &[("linspace = [0.5, 3.0, 301]", "linspace = [0.8666666666666667, 1.0083333333333333, 18]")],
    );
    let p3 = shipped("continue-period3-omega-low.toml", &[("range = [0.5, 3.0]", "range = [0.85, 1.05]")]);
    let p1 = shipped("continue-period1-omega-low.toml", &[("range = [0.5, 3.0]", "range = [0.85, 3.0]")]);
    let r = reconciled(&dir, &sweep, &[&p3, &p1]);
    let n = assert_explained_inside(&r, "omega-up-down");
    eprintln!("omega-up-down, reduced: {} rows, {n} explained by a point", r.len());
    assert!(n >= 4, "{r:?}");
    let _ = std::fs::remove_dir_all(&dir);

    let dir = scratch("reconcile-shipped-b1");
    let sweep = shipped("b1-up-down.toml", &[("linspace = [0.5, 6.0, 221]", "linspace = [1.5, 2.3, 33]")]);
    let p1 = shipped("continue-period1-b1.toml", &[("range = [0.5, 6.0]", "range = [0.5, 2.4]")]);
    let p2 = shipped("continue-period2-b1.toml", &[("range = [0.5, 6.0]", "range = [1.4, 2.4]")]);
    let r = reconciled(&dir, &sweep, &[&p1, &p2]);
    let n = assert_explained_inside(&r, "b1-up-down");
    eprintln!("b1-up-down, reduced: {} rows, {n} explained by a point", r.len());
    assert!(n >= 2, "{r:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reduced ω sweep of [`the_hysteresis_ends_of_an_up_down_sweep_are_the_folds_of_the_orbit_that_ends`]
/// with its causes known by construction: inside each end's step a fold of the orbit that ends
/// there (the period-3 orbit's own at the upper end, one of the period-18 orbit planted in the
/// middle of the lower step), and just outside each step a doubling of the same orbit (a
/// quarter step beyond its outer value). The folds explain the ends; with them removed no end is
/// explained (the upper ones are `likely-boundary-crisis`: the down sweep comes off a chaotic
/// attractor there), the reason naming the doubling outside, which explains no row whose step
/// it lies outside.
#[test]
fn a_point_inside_the_step_explains_and_one_just_outside_never_does() {
    let dir = scratch("reconcile-outside");
    let (sweep, cont) = (dir.join("sweep"), dir.join("cont"));
    ok(&gearbif(&["run", &job("reconcile-omega.toml"), "--out", s(&sweep), "--quiet", "--no-plots"]));
    ok(&gearbif(&["continue", &job("reconcile-omega-p3.toml"), "--out", s(&cont), "--quiet", "--no-plots"]));
    let h = 1.0 / 120.0;
    let (low, high) = ((0.975 - h, 0.975), (0.975, 0.975 + h));
    let fold3 = ContinuationResults::open(&cont)
        .unwrap()
        .special
        .into_iter()
        .find(|s| s.kind == "fold" && s.period == 3 && high.0 < s.parameter && s.parameter < high.1)
        .expect("the period-3 orbit's fold inside the upper step");
    let planted = |kind: &str, period: u32, at: f64| SpecialPoint {
        kind: kind.into(),
        parameter: at,
        period,
        x: fold3.x.iter().copied().cycle().take(period as usize).collect(),
        v: fold3.v.iter().copied().cycle().take(period as usize).collect(),
        ..fold3.clone()
    };
    let inside = [planted("fold", 18, (low.0 + low.1) / 2.0), fold3.clone()];
    let outside =
        [planted("period-doubling", 18, low.0 - h / 4.0), planted("period-doubling", 3, high.1 + h / 4.0)];
    let branches = |c: &ContinuationResults| -> Branches {
        vec![c.branches.iter().map(|b| (b.parameter, b.x.clone(), b.v.clone(), b.stable)).collect()]
    };
    let both = dir.join("both");
    edited_special(&cont, &both, |_| inside.iter().chain(&outside).cloned().collect(), branches);
    ok(&gearbif(&["reconcile", s(&sweep), s(&both), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    assert_explained_inside(&r, "folds and doublings");
    let ends: Vec<&Row> = r.iter().filter(|r| r.event.starts_with("hysteresis")).collect();
    assert_eq!(ends.len(), 4, "{ends:?}");
    for e in &ends {
        let fold = if e.event == "hysteresis-lower" { &inside[0] } else { &inside[1] };
        assert_eq!((e.explained_by.as_str(), e.special_point_value), ("fold", Some(fold.parameter)), "{e:?}");
    }

    let only_outside = dir.join("outside");
    edited_special(&cont, &only_outside, |_| outside.to_vec(), branches);
    ok(&gearbif(&["reconcile", s(&sweep), s(&only_outside), "--quiet"]));
    let r = rows(&sweep.join("reconcile.parquet"));
    assert_explained_inside(&r, "doublings outside");
    let ends: Vec<&Row> = r.iter().filter(|r| r.event.starts_with("hysteresis")).collect();
    assert_eq!(ends.len(), 4, "{ends:?}");
    for e in ends {
        let expected = if e.event == "hysteresis-upper" { "likely-boundary-crisis" } else { "unexplained" };
        assert_eq!((e.explained_by.as_str(), e.special_point_value), (expected, None), "{e:?}");
        let why = e.reason.as_deref().unwrap_or("");
        assert!(why.contains("no special point lies between") && why.contains("period-doubling"), "{e:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A continuation at another strobe section, or of a gear that differs in one model key, is
/// refused (exit 2) with the key named, and nothing is written.
#[test]
fn a_continuation_at_another_section_phase_or_model_key_is_refused() {
    let dir = scratch("reconcile-phase");
    let (sweep, cont) = sweep_and_continuation(&dir, LINEAR_SWEEP, LINEAR_CONTINUATION);
    ok(&gearbif(&["reconcile", s(&sweep), s(&cont), "--quiet"]));
    std::fs::remove_file(sweep.join("reconcile.parquet")).unwrap();
    let refused = |text: String, name: &str, says: &str| {
        let (j, o) = (dir.join(format!("{name}.toml")), dir.join(name));
        std::fs::write(&j, text).unwrap();
        ok(&gearbif(&["continue", s(&j), "--out", s(&o), "--quiet", "--no-plots"]));
        let out = gearbif(&["reconcile", s(&sweep), s(&o)]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{name}: {}", stderr(&out));
        assert!(!sweep.join("reconcile.parquet").exists(), "{name}: nothing written when refused");
    };
    refused(
        format!("{LINEAR_CONTINUATION}[run]\nsection_phase = 0.5\n"),
        "phase",
        "run.section_phase: 0.5 vs 0",
    );
    refused(
        LINEAR_CONTINUATION.replace("omega = 1.2", "omega = 1.2\nzeta = 0.07"),
        "zeta",
        "model.zeta: 0.07 vs 0.08",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

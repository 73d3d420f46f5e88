//! What a continuation finds must not depend on its step settings or its method (SPEC §9,
//! issues #18 and #28): every shipped one-parameter continuation job (`jobs/continue-*.toml`
//! but `continue2-*`) run with (step, max_step) = (0.01, 0.05), (0.005, 0.02), (0.05, 0.05),
//! (0.05, 0.2), (0.1, 0.1) and (0.1, 0.5) gives the same branches (period, parameter interval
//! to 1e-6, stable stretches to 1e-6) and the same special points (kind and parameter to
//! 1e-8); Dormand–Prince gives the exact method's special points to 1e-8. Every located fold
//! has a multiplier at +1 to 1e-6, every doubling one at −1, every grazing its extremum on its
//! edge to 1e-8, and every point of a doubled branch between its ends keeps a split away from
//! zero (a point of the parent taken for one of the doubled branch has none).
//!
//! In a debug build (CI) the two cascades in ω (`continue-period1-omega`,
//! `continue-period1-omega-low`) run at three of the six settings, the larger first steps
//! among them; a release build (`cargo test --release`) runs every job at all six.

use gearbif_continuation::{Continuation, ContinuationJob, continue_job, output::stable_stretches};
use gearbif_model::Method;
use std::path::Path;

const SETTINGS: [(f64, f64); 6] =
    [(0.01, 0.05), (0.005, 0.02), (0.05, 0.05), (0.05, 0.2), (0.1, 0.1), (0.1, 0.5)];

/// The settings a heavy job runs at: all six in release, three in debug.
fn heavy() -> &'static [(f64, f64)] {
    if cfg!(debug_assertions) { &[(0.01, 0.05), (0.05, 0.05), (0.1, 0.5)] } else { &SETTINGS }
}

fn job(name: &str, step: f64, max_step: f64, method: Method) -> ContinuationJob {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../jobs/{name}.toml"));
    let mut job = ContinuationJob::load(&path).unwrap();
    job.continuation.step = step;
    job.continuation.max_step = max_step;
    // The smallest steps need more points than a job's own limit allows on its longest branch
    // (continue-period1-omega-low's at (0.005, 0.02)): a limit, not a step setting.
    job.continuation.max_points = job.continuation.max_points.max(10_000);
    job.integrator.method = method;
    job
}

/// A branch as the invariance sees it: period, parameter interval, stable stretches.
type BranchKey = (usize, [f64; 2], Vec<[f64; 2]>);

fn branches(c: &Continuation) -> Vec<BranchKey> {
    c.branches
        .iter()
        .map(|b| {
            let lo = b.points.iter().map(|p| p.lambda).fold(f64::INFINITY, f64::min);
            let hi = b.points.iter().map(|p| p.lambda).fold(f64::NEG_INFINITY, f64::max);
            let mut stretches = stable_stretches(b);
            stretches.sort_by(|a, b| a[0].total_cmp(&b[0]));
            (b.period, [lo, hi], stretches)
        })
        .collect()
}

fn close(a: &[f64; 2], b: &[f64; 2], tol: f64) -> bool {
    (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol
}

/// Every item of `a` has its own partner in `b` and the other way round.
fn same_sets<T: std::fmt::Debug>(a: &[T], b: &[T], same: impl Fn(&T, &T) -> bool, what: &str) {
    let mut used = vec![false; b.len()];
    for x in a {
        let hit = (0..b.len()).find(|&j| !used[j] && same(x, &b[j]));
        assert!(hit.is_some(), "{what}: {x:?} has no partner in {b:#?}");
        used[hit.unwrap()] = true;
    }
    assert!(
        used.iter().all(|&u| u),
        "{what}: {:?} left over",
        b.iter().zip(&used).filter(|x| !x.1).collect::<Vec<_>>()
    );
}

fn same_branches(a: &Continuation, b: &Continuation, what: &str) {
    same_sets(
        &branches(a),
        &branches(b),
        |x, y| {
            x.0 == y.0
                && close(&x.1, &y.1, 1e-6)
                && x.2.len() == y.2.len()
                // Stretches in parameter order: a closed branch's start is anywhere on it.
                && x.2.iter().zip(&y.2).all(|(p, q)| close(p, q, 1e-6))
        },
        what,
    );
}

fn same_special(a: &Continuation, b: &Continuation, what: &str) {
    same_sets(
        &a.special_keys(),
        &b.special_keys(),
        |x, y| x.0 == y.0 && x.1 == y.1 && (x.2 - y.2).abs() <= 1e-8,
        what,
    );
}

/// The located points are where they say they are.
fn located_points_are_at_their_conditions(c: &Continuation) {
    for s in &c.special {
        let p = &c.branches[s.branch as usize].points[s.point];
        match s.kind {
            "fold" => assert!(p.distance_to(1.0) <= 1e-6, "fold at {}: {:?}", p.lambda, p.multipliers),
            "period-doubling" => {
                assert!(p.distance_to(-1.0) <= 1e-6, "doubling at {}: {:?}", p.lambda, p.multipliers)
            }
            "grazing" => {
                let e = if s.detail.starts_with("drive") { 0 } else { 1 };
                assert!(p.survey.margins[e].abs() <= 1e-8, "grazing at {}: {:?}", p.lambda, p.survey.margins);
            }
            _ => {}
        }
    }
    for b in c.branches.iter().filter(|b| b.parent.is_some()) {
        let half = b.period / 2;
        for p in &b.points[1..b.points.len() - 1] {
            let d = p.split(half);
            assert!(
                d[0].hypot(d[1]) > 1e-6,
                "branch {} (period {}) at {}: split {d:?}, an orbit of period {half}",
                b.id,
                b.period,
                p.lambda
            );
        }
    }
}

fn invariant(name: &str, settings: &[(f64, f64)]) {
    let runs: Vec<Continuation> =
        settings.iter().map(|&(s, m)| continue_job(&job(name, s, m, Method::Exact)).unwrap()).collect();
    for (c, setting) in runs.iter().zip(settings) {
        located_points_are_at_their_conditions(c);
        let what = format!("{name} at {setting:?} against {:?}", settings[0]);
        same_branches(&runs[0], c, &what);
        same_special(&runs[0], c, &what);
    }
}

#[test]
fn the_period_3_isola_in_omega_is_step_invariant() {
    invariant("continue-period3-omega", &SETTINGS);
}

#[test]
fn the_period_3_isola_at_low_speed_is_step_invariant() {
    invariant("continue-period3-omega-low", &SETTINGS);
}

#[test]
fn the_period_3_branch_in_b1_is_step_invariant() {
    invariant("continue-period3-b1", &SETTINGS);
}

#[test]
fn the_period_1_branch_in_b1_is_step_invariant() {
    invariant("continue-period1-b1", &SETTINGS);
}

#[test]
fn the_period_2_cascade_in_b1_is_step_invariant() {
    invariant("continue-period2-b1", &SETTINGS);
}

#[test]
fn the_period_1_cascade_is_step_invariant() {
    invariant("continue-period1-omega", heavy());
}

#[test]
fn the_period_1_cascade_at_low_speed_is_step_invariant() {
    invariant("continue-period1-omega-low", heavy());
}

/// Every shipped one-parameter continuation job has its test above.
#[test]
fn every_shipped_one_parameter_job_is_tested() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs");
    let this = include_str!("step_invariance.rs");
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if let Some(stem) = name.strip_suffix(".toml")
            && stem.starts_with("continue-")
        {
            assert!(this.contains(&format!("invariant(\"{stem}\"")), "{stem} has no invariance test");
        }
    }
}

/// Dormand–Prince at the job's tolerance (1e-10) finds the exact method's special points.
fn both_methods(name: &str) {
    let exact = continue_job(&job(name, 0.01, 0.05, Method::Exact)).unwrap();
    let dopri5 = continue_job(&job(name, 0.01, 0.05, Method::Dopri5)).unwrap();
    assert_eq!(exact.problem.integrator.method, Method::Exact);
    assert_eq!(dopri5.problem.integrator.method, Method::Dopri5);
    located_points_are_at_their_conditions(&dopri5);
    same_special(&exact, &dopri5, &format!("{name}: exact against dopri5"));
}

#[test]
fn both_methods_find_the_same_special_points_of_the_period_3_isola() {
    both_methods("continue-period3-omega");
}

#[test]
fn both_methods_find_the_same_special_points_in_b1() {
    both_methods("continue-period3-b1");
}

#[test]
fn both_methods_find_the_same_special_points_of_the_cascade() {
    both_methods("continue-period1-omega");
}

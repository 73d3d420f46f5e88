//! The ends of the range (SPEC §9, issue #28): a branch that starts on a bound of its range ends
//! on it, and a special point that lies on a bound is reported, not dropped with what lies
//! beyond it.

mod support;

use gearbif_continuation::{ContinuationJob, continue_job};
use std::path::Path;
use support::{job, linear_doubling};

const SETTINGS: [(f64, f64); 4] = [(0.01, 0.05), (0.005, 0.02), (0.05, 0.05), (0.1, 0.5)];

/// `jobs/continue-period1-b1.toml` starts at B1 = 0.5, the low bound of its range [0.5, 6]:
/// at every step setting the first branch runs from the bound (an `end` there, none beyond).
#[test]
fn a_branch_started_on_its_bound_ends_on_it() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs/continue-period1-b1.toml");
    for (step, max_step) in SETTINGS {
        let mut j = ContinuationJob::load(&path).unwrap();
        (j.continuation.step, j.continuation.max_step) = (step, max_step);
        let c = continue_job(&j).unwrap();
        let b = &c.branches[0];
        let lo = b.points.iter().map(|p| p.lambda).fold(f64::INFINITY, f64::min);
        assert_eq!(lo, 0.5, "at ({step}, {max_step}) branch 0 reaches B1 = {lo}");
        let ends: Vec<f64> = c
            .special
            .iter()
            .filter(|s| s.branch == 0 && s.kind == "end")
            .map(|s| b.points[s.point].lambda)
            .collect();
        assert!(ends.contains(&0.5), "at ({step}, {max_step}) the ends are at {ends:?}");
        // The bound is the start itself, written once.
        let on_bound = b.points.iter().filter(|p| p.lambda == 0.5).count();
        assert_eq!(on_bound, 1, "at ({step}, {max_step})");
    }
}

/// The linear gear (B0 = 30 keeps the teeth in contact) over ω, from `omega` in `range`.
fn linear(omega: f64, range: [f64; 2], step: f64, max_step: f64) -> String {
    format!(
        r#"
name = "linear"
[model]
b0 = 30.0
b1 = 1.0
omega = {omega}
[continuation]
parameter = "model.omega"
range = [{}, {}]
start = {{ x0 = 40.0, v0 = 0.0 }}
switch = false
step = {step}
max_step = {max_step}
"#,
        range[0], range[1]
    )
}

/// The linear gear's doublings are the Hill equation's, at ω = 1.7323199674 and 1.8262688115:
/// a range that ends on one, either end, reports it there (the branch's last point, an `end` at
/// the same point) at every step setting.
#[test]
fn a_doubling_on_a_bound_of_the_range_is_reported() {
    let (low, high) = (linear_doubling(1.7, 1.78), linear_doubling(1.78, 1.86));
    for (omega, range, bound) in [(1.5, [1.4, high], high), (2.0, [low, 2.2], low)] {
        for (step, max_step) in SETTINGS {
            let c = continue_job(&job(&linear(omega, range, step, max_step))).unwrap();
            let keys = c.special_keys();
            let on = |kind: &str| keys.iter().filter(|k| k.1 == kind && (k.2 - bound).abs() <= 1e-8).count();
            assert_eq!(on("period-doubling"), 1, "range {range:?} at ({step}, {max_step}): {keys:?}");
            assert_eq!(on("end"), 1, "range {range:?} at ({step}, {max_step}): {keys:?}");
            // Inside, the other doubling of the tongue and the other end.
            let doublings = keys.iter().filter(|k| k.1 == "period-doubling").count();
            assert_eq!(doublings, 2, "range {range:?} at ({step}, {max_step}): {keys:?}");
        }
    }
}

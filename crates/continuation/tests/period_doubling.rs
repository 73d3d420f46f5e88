//! The period-1 orbit at high ω continued down to its first period doubling: direct
//! simulation shows period 1 just before it and period 2 just beyond it, and the doubled
//! branch switched to there starts at the doubling with the orbit of period 2 that direct
//! simulation finds.

use gearbif_analysis::features::same_orbit;
use gearbif_analysis::periodic::detect_period;
use gearbif_continuation::{ContinuationJob, continue_job};
use gearbif_model::{RunSpec, Sample, simulate};
use gearbif_ode::Options;
use std::ops::ControlFlow;
use std::path::Path;

#[test]
fn beyond_a_period_doubling_the_gear_has_period_two() {
    let job = ContinuationJob::parse(
        r#"
        name = "pd"
        [model]
        omega = 2.0
        [continuation]
        parameter = "model.omega"
        range = [1.78, 2.0]
        start = { x0 = 1.0, v0 = 0.0 }
        max_period = 2
        "#,
        Path::new("pd.toml"),
    )
    .unwrap();
    let c = continue_job(&job).unwrap();
    let pd: Vec<_> = c.special.iter().filter(|s| s.kind == "period-doubling" && s.branch == 0).collect();
    assert_eq!(pd.len(), 1, "{:?}", c.special);
    let p = &c.branches[0].points[pd[0].point];
    assert!((p.multipliers[0].0 + 1.0).abs() < 1e-4 || (p.multipliers[1].0 + 1.0).abs() < 1e-4);
    // The orbit is stable above the doubling (high ω) and unstable below.
    let above = c.branches[0].points.iter().filter(|q| q.lambda > p.lambda + 1e-3).all(|q| q.stable());
    let below = c.branches[0].points.iter().filter(|q| q.lambda < p.lambda - 1e-3).all(|q| !q.stable());
    assert!(above && below);
    let settle = |omega: f64| {
        let params = c.problem.params(omega);
        let spec =
            RunSpec { x0: p.y[0], v0: p.y[1], transient: 3000, record: 40, section_phase: 0.0, escape: 1e6 };
        let mut pts = Vec::new();
        simulate::<2, _>(&params, 0, &spec, &Options::with_tolerances(1e-10, 1e-10), &mut |s: Sample<2>| {
            pts.push(s.y);
            ControlFlow::Continue(())
        });
        (detect_period(&pts, 8, 1e-7), pts)
    };
    assert_eq!(settle(p.lambda + 5e-3).0, Some(1));
    let (period, pts) = settle(p.lambda - 5e-3);
    assert_eq!(period, Some(2), "just beyond the doubling");
    // The doubled branch passes through that orbit.
    let child = &c.branches[1];
    assert_eq!((child.period, child.parent), (2, Some(0)));
    let at = child
        .points
        .iter()
        .min_by(|a, b| (a.lambda - p.lambda + 5e-3).abs().total_cmp(&(b.lambda - p.lambda + 5e-3).abs()))
        .unwrap();
    assert!(
        (at.lambda - (p.lambda - 5e-3)).abs() < 2e-3,
        "the doubled branch reaches ω = {}",
        p.lambda - 5e-3
    );
    assert!(same_orbit(&at.survey.points, &pts[pts.len() - 2..], 0.05));
}

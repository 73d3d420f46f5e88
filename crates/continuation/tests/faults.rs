//! A broken tooth is deterministic: the gear repeats every `Z = 50` forcing periods, so its
//! orbits are fixed points of the 50-fold strobe map from strobe index 0 and can be continued.
//! Direct simulation confirms that each continued point comes back after 50 periods but not
//! after 1; a period that is not a multiple of 50 is refused.

use gearbif_analysis::periodic::distance;
use gearbif_continuation::point::liouville_det;
use gearbif_continuation::{ContinuationJob, continue_job};
use gearbif_model::{RunSpec, Sample, simulate};
use gearbif_ode::Options;
use std::ops::ControlFlow;
use std::path::Path;

const JOB: &str = r#"
name = "fault"
[model]
omega = 3.0
[model.stiffness.fault]
teeth = [0]
[continuation]
parameter = "model.omega"
range = [2.95, 3.0]
start = { x0 = 1.0, v0 = 0.0 }
max_period = 50
step = 0.02
"#;

#[test]
fn a_broken_tooth_gives_orbits_of_the_wheels_period() {
    let job = ContinuationJob::parse(JOB, Path::new("fault.toml")).unwrap();
    let c = continue_job(&job).unwrap();
    assert_eq!(c.problem.base_period, 50);
    let b = &c.branches[0];
    assert_eq!(b.period, 50);
    assert!(b.points.len() >= 3);
    for p in &b.points {
        let params = c.problem.params(p.lambda);
        let spec =
            RunSpec { x0: p.y[0], v0: p.y[1], transient: 0, record: 50, section_phase: 0.0, escape: 1e6 };
        let mut pts = Vec::new();
        simulate::<2, _>(&params, 0, &spec, &Options::with_tolerances(1e-11, 1e-11), &mut |s: Sample<2>| {
            pts.push(s.y);
            ControlFlow::Continue(())
        });
        assert!(distance(pts[49], p.y) < 1e-7, "not back after 50 periods at ω = {}", p.lambda);
        assert!(distance(pts[0], p.y) > 1e-4, "the broken tooth leaves no period-1 orbit");
        let want = liouville_det(params.zeta, params.omega, 50);
        assert!((p.det() / want - 1.0).abs() < 1e-6, "det M = {} vs {want}", p.det());
    }
    let bad = JOB.replace("{ x0 = 1.0, v0 = 0.0 }", "{ orbit = [[1.0, 0.0]], period = 3 }");
    let job = ContinuationJob::parse(&bad, Path::new("fault.toml")).unwrap();
    let e = continue_job(&job).unwrap_err().to_string();
    assert!(e.contains("continuation.start") && e.contains("not a multiple"), "{e}");
}

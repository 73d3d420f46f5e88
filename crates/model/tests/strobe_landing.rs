//! `simulate` lands on the strobe times as `simulate_landed` does, so its strobe points are step
//! end points, not values of the fourth-order dense output.

use gearbif_model::{ModelParams, RunSpec, Sample, simulate, simulate_landed};
use gearbif_ode::Options;
use std::ops::ControlFlow;

#[test]
fn simulate_lands_on_the_strobe_times() {
    let p = ModelParams::default();
    let opts = Options::with_tolerances(1e-10, 1e-10);
    // A section phase away from the stiffness switches, so that landing adds a step end at
    // every strobe time.
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 2, record: 40, section_phase: 1.0, escape: 1e6 };
    let mut dense = Vec::new();
    let a = simulate::<2, _>(&p, 0, &spec, &opts, &mut |s: Sample<2>| {
        dense.push((s.index, s.tau, s.y));
        ControlFlow::Continue(())
    });
    let mut landed = Vec::new();
    let b = simulate_landed::<2, _>(&p, 0, &spec, &opts, |n, tau, y: &mut [f64; 2]| {
        if spec.strobe_range().contains(&n) {
            landed.push((n, tau, *y));
        }
        ControlFlow::Continue(())
    });
    assert_eq!(dense.len(), 40);
    assert_eq!(landed.len(), 40);
    let mut worst: f64 = 0.0;
    for (d, l) in dense.iter().zip(&landed) {
        assert_eq!((d.0, d.1), (l.0, l.1), "same strobe indices and times");
        worst = worst.max((d.2[0] - l.2[0]).abs()).max((d.2[1] - l.2[1]).abs());
    }
    assert_eq!(worst, 0.0, "simulate and simulate_landed take the same steps");
    assert_eq!(b.stats, a.stats);
}

//! The paper's Fig. 4: the ideal gear has a periodic attractor reached from [−9, 1] and a
//! non-periodic one reached from [−9, −1].

use gearbif_model::{ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::Options;
use std::ops::ControlFlow;

fn strobe(x0: f64, v0: f64, transient: u64, record: u64, tol: f64) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0, v0, transient, record, section_phase: 0.0, escape: 1e6 };
    let mut out = Vec::new();
    let end = simulate::<2, _>(
        &ModelParams::default(),
        0,
        &spec,
        &Options::with_tolerances(tol, tol),
        &mut |s: Sample<2>| {
            out.push(s.y);
            ControlFlow::Continue(())
        },
    );
    assert_eq!(end.status.as_str(), "ok");
    out
}

/// The smallest `p ≤ max_p` with every point within `tol` of the one `p` strobes later.
fn period(points: &[[f64; 2]], max_p: usize, tol: f64) -> Option<usize> {
    (1..=max_p).find(|&p| {
        points.windows(p + 1).all(|w| (w[0][0] - w[p][0]).abs().max((w[0][1] - w[p][1]).abs()) < tol)
    })
}

#[test]
fn from_minus_nine_plus_one_the_ideal_gear_settles_on_a_periodic_orbit() {
    let s = strobe(-9.0, 1.0, 400, 64, 1e-10);
    assert_eq!(period(&s, 16, 1e-7), Some(3), "strobe tail {:?}", &s[s.len() - 6..]);
}

#[test]
fn from_minus_nine_minus_one_it_does_not() {
    let s = strobe(-9.0, -1.0, 400, 200, 1e-10);
    assert_eq!(period(&s, 64, 1e-3), None);
    // It stays bounded, on the other attractor: its points are not those of the orbit.
    let orbit = strobe(-9.0, 1.0, 400, 3, 1e-10);
    let far = s.iter().filter(|p| orbit.iter().all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > 0.1)).count();
    assert!(far > s.len() * 9 / 10, "only {far} of {} points away from the periodic orbit", s.len());
    assert!(s.iter().all(|p| p[0].abs() < 50.0 && p[1].abs() < 50.0));
}

#[test]
fn the_strobe_from_dense_output_agrees_with_a_tight_run() {
    // The accuracy case: 300 periods at rtol = atol = 1e-8 against 1e-13.
    let coarse = strobe(-9.0, 1.0, 0, 300, 1e-8);
    let tight = strobe(-9.0, 1.0, 0, 300, 1e-13);
    let err = coarse
        .iter()
        .zip(&tight)
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f64::max);
    assert!(err < 1e-6, "strobe error {err:e}");
}

//! Both methods against a 40-digit arbiter of the model as written (forcing and mesh period
//! exactly 2π): 300 periods of the ideal gear from `[−9, 1]` (the Fig. 4 orbit), whose strobe
//! points `scripts/real_arbiter.py` computed in mpmath, with the period-3 orbit they settle on
//! (`tests/data/real-fig4.txt`; regenerate with `python3 scripts/real_arbiter.py fig4
//! crates/model/tests/data/real-fig4.txt`, mpmath installed).
//!
//! The errors are absolute, the largest of `|Δx|` and `|Δv|`. The first periods are a transient
//! that amplifies any error about tenfold near `n = 14`; the last 100 (`n = 201 … 300`) lie on
//! the period-3 orbit, where the error is the integrator's own. A clock that drifted against
//! the model's period (a time kept as `n·fl(2π) + t`) shows here: its strobe points were
//! 2.3e-14 … 4.8e-13 off, growing with `n`, and 1.2e-11 after 10⁴ periods.

use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, simulate};
use std::ops::ControlFlow;

const PERIODS: usize = 300;

/// The arbiter's strobe points `n = 1 … 300` and the orbit's points by `n mod 3`, each
/// correctly rounded to f64.
fn arbiter() -> (Vec<[f64; 2]>, [[f64; 2]; 3]) {
    let mut points = Vec::new();
    let mut orbit = [[f64::NAN; 2]; 3];
    for l in include_str!("data/real-fig4.txt").lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = l.split_whitespace().collect();
        let xv = |i: usize| [f[i].parse().unwrap(), f[i + 1].parse().unwrap()];
        if f[0] == "orbit" {
            orbit[f[1].parse::<usize>().unwrap()] = xv(2);
        } else {
            assert_eq!(f[0].parse::<usize>().unwrap(), points.len() + 1, "strobe points in order");
            points.push(xv(1));
        }
    }
    assert_eq!(points.len(), PERIODS);
    assert!(orbit.iter().flatten().all(|v| v.is_finite()));
    (points, orbit)
}

fn strobes(integ: &Integrator, periods: u64) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut out = Vec::with_capacity(periods as usize);
    let end = simulate::<2, _>(&ModelParams::default(), 0, &spec, integ, &mut |s: Sample<2>| {
        out.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    out
}

fn distance(a: &[f64; 2], b: &[f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
}

/// The largest error over strobe points `n ∈ from..=300`.
fn error(points: &[[f64; 2]], reference: &[[f64; 2]], from: usize) -> f64 {
    points[from - 1..PERIODS]
        .iter()
        .zip(&reference[from - 1..])
        .map(|(a, b)| distance(a, b))
        .fold(0.0, f64::max)
}

#[test]
fn dopri5_error_follows_its_tolerance_down_to_1e_13() {
    let (reference, _) = arbiter();
    let mut previous = f64::INFINITY;
    for tol in [1e-8, 1e-10, 1e-11, 1e-12, 1e-13] {
        let err = error(&strobes(&Integrator::dopri5(tol, tol), PERIODS as u64), &reference, 201);
        eprintln!("dopri5 at {tol:e}: strobe error {err:e} (points 201-300)");
        // About the tolerance at every tolerance (1.1–1.7 of it), and falling by most of each
        // tenfold step; at 1e-12 and 1e-13 within 5e-12 of the model as written.
        assert!(err <= 3.0 * tol, "tol {tol:e}: error {err:e}");
        assert!(err < previous / 3.0, "tol {tol:e}: error {err:e} after {previous:e}");
        assert!(tol > 1e-12 || err <= 5e-12, "tol {tol:e}: error {err:e}");
        previous = err;
    }
}

#[test]
fn the_exact_method_is_accurate_to_round_off() {
    let (reference, _) = arbiter();
    let exact = strobes(&Integrator::exact(), PERIODS as u64);
    let (all, orbit) = (error(&exact, &reference, 1), error(&exact, &reference, 201));
    eprintln!("exact: strobe error {orbit:e} (points 201-300), {all:e} (all 300)");
    assert!(orbit <= 2e-14, "on the orbit: {orbit:e}");
    assert!(all <= 3e-14, "over all 300 periods: {all:e}");
}

/// After 10⁴ periods the exact method is still on the arbiter's orbit to a few ulps: the strobe
/// map is the same map at every period, so nothing drifts.
#[test]
fn the_exact_method_stays_on_the_orbit_for_ten_thousand_periods() {
    let (_, orbit) = arbiter();
    let n = 10_000;
    let exact = strobes(&Integrator::exact(), n);
    let worst =
        (n as usize - 300..n as usize).map(|i| distance(&exact[i], &orbit[(i + 1) % 3])).fold(0.0, f64::max);
    let last = distance(&exact[n as usize - 1], &orbit[n as usize % 3]);
    eprintln!("exact: orbit error {last:e} at n = {n}, {worst:e} over the last 300");
    assert!(worst <= 1e-13, "after {n} periods: {worst:e}");
}

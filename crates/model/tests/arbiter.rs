//! Both methods against a 40-digit arbiter on the Fig. 4 orbit: 300 periods of the ideal gear
//! from `[−9, 1]`, whose strobe points `scripts/exact_arbiter.py` computed in mpmath
//! (`tests/data/arbiter-fig4-300.txt`; regenerate with `python3 scripts/exact_arbiter.py --x0 -9
//! --v0 1 --periods 300 --strobe-out crates/model/tests/data/arbiter-fig4-300.txt`).
//!
//! The errors are absolute, the largest of `|Δx|` and `|Δv|`. The first periods are a transient
//! that amplifies any error about tenfold near `n = 14`; the last 100 (`n = 201 … 300`) lie on
//! the period-3 orbit, where the error is the integrator's own.

use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, simulate};
use std::ops::ControlFlow;

const PERIODS: usize = 300;

/// The arbiter's strobe points `n = 1 … 300`, each correctly rounded to f64.
fn arbiter() -> Vec<[f64; 2]> {
    let points: Vec<[f64; 2]> = include_str!("data/arbiter-fig4-300.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .enumerate()
        .map(|(i, l)| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f[0].parse::<usize>().unwrap(), i + 1, "strobe points in order");
            [f[1].parse().unwrap(), f[2].parse().unwrap()]
        })
        .collect();
    assert_eq!(points.len(), PERIODS);
    points
}

fn strobes(integ: &Integrator) -> Vec<[f64; 2]> {
    let spec =
        RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: PERIODS as u64, section_phase: 0.0, escape: 1e6 };
    let mut out = Vec::with_capacity(PERIODS);
    let end = simulate::<2, _>(&ModelParams::default(), 0, &spec, integ, &mut |s: Sample<2>| {
        out.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    out
}

/// The largest error over strobe points `n ∈ from..=300`.
fn error(points: &[[f64; 2]], reference: &[[f64; 2]], from: usize) -> f64 {
    points[from - 1..]
        .iter()
        .zip(&reference[from - 1..])
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn dopri5_error_follows_its_tolerance_down_to_1e_13() {
    let reference = arbiter();
    let mut previous = f64::INFINITY;
    for tol in [1e-8, 1e-10, 1e-11, 1e-12, 1e-13] {
        let err = error(&strobes(&Integrator::dopri5(tol, tol)), &reference, 201);
        // About the tolerance at every tolerance (1.1–2.6 of it), and falling by most of each
        // tenfold step. Before the step length was booked as the clock makes it, the error
        // stopped at about 1.2e-11 from 1e-12 on and rose again at 1e-13 (2.7e-11).
        eprintln!("dopri5 at {tol:e}: strobe error {err:e} (points 201-300)");
        assert!(err <= 3.0 * tol, "tol {tol:e}: error {err:e}");
        assert!(err < previous / 3.0, "tol {tol:e}: error {err:e} after {previous:e}");
        previous = err;
    }
}
#[test]
fn the_exact_method_is_accurate_to_round_off() {
    let reference = arbiter();
    let exact = strobes(&Integrator::exact());
    let (all, orbit, tail) =
        (error(&exact, &reference, 1), error(&exact, &reference, 201), error(&exact, &reference, 293));
    // A few ulps of |x| ≈ 10 on the orbit (the last 8 points: 8.9e-15); the transient amplifies
    // the rounding about tenfold near n = 14 (2.5e-14).
    eprintln!("exact: strobe error {tail:e} (last 8), {orbit:e} (points 201-300), {all:e} (all 300)");
    assert!(tail <= 2e-14, "the last 8 points: {tail:e}");
    assert!(orbit <= 1e-14, "on the orbit: {orbit:e}");
    assert!(all <= 3e-14, "over all 300 periods: {all:e}");
}

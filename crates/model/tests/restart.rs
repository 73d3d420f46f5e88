//! Restart invariance: the strobe map is the same map at every period (the clock is a period
//! count and a phase, SPEC §14), so a run restarted from its own strobe point `n`, as `x0, v0`
//! at phase 0, continues as the uninterrupted run did — bit for bit with the exact method, to
//! its tolerance with Dormand–Prince (whose step size starts afresh). With the time kept as a
//! growing `n·fl(2π) + t` the forcing drifted against the stiffness by `n·(fl(2π) − 2π)`: from
//! the Fig. 4 orbit's point at `n = 297`, three periods ended 2.6e-13 from the uninterrupted
//! run.

use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, simulate};
use std::ops::ControlFlow;

/// Strobe points `1 ..= periods` from `(x0, v0)` at `τ = 0`.
fn strobes(x0: f64, v0: f64, periods: u64, integ: &Integrator) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0, v0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut out = Vec::with_capacity(periods as usize);
    let end = simulate::<2, _>(&ModelParams::default(), 0, &spec, integ, &mut |s: Sample<2>| {
        out.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    out
}

/// The largest difference between the run restarted from strobe point `n` and the
/// uninterrupted run, over the `later` strobe points after `n`.
fn restart_error(run: &[[f64; 2]], n: usize, later: u64, integ: &Integrator) -> f64 {
    let [x0, v0] = run[n - 1];
    let again = strobes(x0, v0, later, integ);
    again.iter().zip(&run[n..]).map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs())).fold(0.0, f64::max)
}

#[test]
fn the_exact_method_restarted_from_its_strobe_point_continues_bit_for_bit() {
    let exact = Integrator::exact();
    let run = strobes(-9.0, 1.0, 10_003, &exact);
    for n in [1, 297, 10_000] {
        let [x0, v0] = run[n - 1];
        let again = strobes(x0, v0, 3, &exact);
        assert_eq!(again[..], run[n..n + 3], "restarted from strobe point {n}");
    }
}

#[test]
fn dopri5_restarted_from_its_strobe_point_continues_to_its_tolerance() {
    for tol in [1e-10, 1e-12] {
        let dopri5 = Integrator::dopri5(tol, tol);
        let run = strobes(-9.0, 1.0, 10_003, &dopri5);
        for n in [1, 297, 10_000] {
            let err = restart_error(&run, n, 3, &dopri5);
            eprintln!("dopri5 at {tol:e}, restarted from {n}: {err:e}");
            assert!(err <= 3.0 * tol, "tol {tol:e}, restarted from {n}: {err:e}");
        }
    }
}

//! Order of convergence on smooth problems with known solutions.

use gearbif_ode::{NoObserver, Options, System, integrate};

/// The harmonic oscillator `x'' = −x`, solution `(cos t, −sin t)`.
struct Oscillator;
impl System<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        *dy = [y[1], -y[0]];
    }
}

/// The logistic-type equation `y' = −2t y²`, solution `y = 1/(1 + t²)`.
struct Rational;
impl System<1> for Rational {
    fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = -2.0 * t * y[0] * y[0];
    }
}

fn oscillator_error(opts: &Options, t_end: f64) -> (f64, u64) {
    let out = integrate(&mut Oscillator, 0.0, [1.0, 0.0], t_end, opts, &mut NoObserver);
    assert_eq!(out.t, t_end);
    let err = (out.y[0] - t_end.cos()).abs().max((out.y[1] + t_end.sin()).abs());
    (err, out.stats.rhs_evals)
}

#[test]
fn fixed_steps_converge_at_fifth_order() {
    let t_end = 10.0;
    let errors: Vec<f64> = [0.4, 0.2, 0.1, 0.05]
        .iter()
        .map(|&h| oscillator_error(&Options { fixed_step: Some(h), ..Options::default() }, t_end).0)
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((4.6..5.4).contains(&order), "observed order {order:.2} from errors {errors:?}");
    }
}

#[test]
fn fixed_steps_converge_at_fifth_order_on_a_nonlinear_problem() {
    let t_end = 3.0;
    let exact = 1.0 / (1.0 + t_end * t_end);
    let errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let opts = Options { fixed_step: Some(h), ..Options::default() };
            let out = integrate(&mut Rational, 0.0, [1.0], t_end, &opts, &mut NoObserver);
            (out.y[0] - exact).abs()
        })
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        // Still slightly pre-asymptotic at these steps (5.5, then 5.3): about fifth order.
        assert!((4.7..5.7).contains(&order), "observed order {order:.2} from errors {errors:?}");
    }
}

#[test]
fn adaptive_error_tracks_the_tolerance() {
    let t_end = 20.0;
    let mut last = (f64::INFINITY, 0);
    for k in 4..=11 {
        let tol = 10f64.powi(-k);
        let (err, evals) = oscillator_error(&Options::with_tolerances(tol, tol), t_end);
        // Global error stays within a modest factor of the local tolerance...
        assert!(err < 50.0 * tol, "tol {tol:e}: error {err:e}");
        assert!(err > 1e-3 * tol || err < 1e-14, "tol {tol:e}: error {err:e} suspiciously small");
        // ...and falls, with more work, as the tolerance tightens.
        assert!(err < last.0, "tol {tol:e}: error {err:e} did not fall below {:e}", last.0);
        assert!(evals > last.1);
        last = (err, evals);
    }
}

#[test]
fn work_grows_like_the_fifth_root_of_the_tolerance() {
    // For a fifth-order method, steps ∝ tol^(−1/5): ten times tighter costs 10^(1/5) ≈ 1.58×.
    let (_, e1) = oscillator_error(&Options::with_tolerances(1e-6, 1e-6), 100.0);
    let (_, e2) = oscillator_error(&Options::with_tolerances(1e-11, 1e-11), 100.0);
    let ratio = e2 as f64 / e1 as f64;
    assert!((7.0..13.0).contains(&ratio), "work ratio {ratio:.2} over five decades, expected about 10");
}

/// `y' = cos t`, solution `sin t`: a forcing whose phase is read off the clock.
struct Forced;
impl System<1> for Forced {
    fn rhs(&self, t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = t.cos();
    }
}

#[test]
fn far_from_the_origin_the_steps_are_those_the_clock_makes() {
    // At τ ≈ 2000 an ulp of τ is 2.3e-13. Each step must integrate exactly the span its clock
    // advances, `fl(t + h) − t`, or the forcing's phase slips against the state by up to half
    // an ulp per step, a random walk that floors the error near 1e-11 at tight tolerances.
    for (t0, tol) in [(2000.0, 1e-12), (2000.0, 1e-13), (20000.0, 1e-13)] {
        let t_end = t0 + 300.0;
        let mut steps_ok = true;
        let out = integrate(
            &mut Forced,
            t0,
            [f64::sin(t0)],
            t_end,
            &Options::with_tolerances(tol, tol),
            &mut |d: &gearbif_ode::Dense<1>| {
                steps_ok &= d.h() == d.t1() - d.t0();
                std::ops::ControlFlow::Continue(())
            },
        );
        let err = (out.y[0] - t_end.sin()).abs();
        // 1.2 and 3 times the tolerance; 12.5 times at 1e-12 when the clock slipped.
        assert!(err < 5.0 * tol, "t0 {t0} tol {tol:e}: error {err:e}");
        assert!(steps_ok, "every step's h is its clock span");
    }
}

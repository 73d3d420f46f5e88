//! Periodic orbits of the stroboscopic map: detection, Newton shooting on the p-fold map with
//! the monodromy matrix, and Floquet multipliers.

use faer::Mat;
use faer::prelude::Solve;
use gearbif_model::{Integrator, ModelParams, flow};
use gearbif_ode::{Outcome, Status};
use serde::Serialize;
use std::f64::consts::TAU;

/// The distance used between strobe points: the larger of `|Δx|` and `|Δv|`.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
}

/// The smallest period `p ≤ max_period` of the strobe sequence: every point of the last
/// `2·max_period + p` (or all, if fewer) lies within `tol` of the point `p` strobes later.
/// At least three repetitions must be seen.
pub fn detect_period(points: &[[f64; 2]], max_period: usize, tol: f64) -> Option<usize> {
    (1..=max_period).find(|&p| {
        if points.len() < 3 * p {
            return false;
        }
        let start = points.len().saturating_sub(2 * max_period + p);
        points[start..].windows(p + 1).all(|w| distance(w[0], w[p]) < tol)
    })
}

/// How many of the last points repeat `p` strobes later within `tol`: the length `j` of the
/// longest run of trailing indices `i` with `|points[i] − points[i − p]| < tol`. The last `j + p`
/// points then lie on an orbit of period `p` (to `tol`).
pub fn trailing_repeats(points: &[[f64; 2]], p: usize, tol: f64) -> usize {
    if p == 0 || points.len() <= p {
        return 0;
    }
    (p..points.len()).rev().take_while(|&i| distance(points[i], points[i - p]) < tol).count()
}

/// The smallest period `p ≤ max_period` of a sequence that *ended* on a periodic orbit after a
/// transient: the last `max(3p, min_points)` points each lie within `tol` of the point `p` earlier
/// (at least three repetitions, and never fewer than `min_points` points). [`detect_period`]
/// asks the same of the last `2·max_period + p` points, which a run that settled late in its
/// record does not have.
pub fn detect_settled_period(
    points: &[[f64; 2]],
    max_period: usize,
    tol: f64,
    min_points: usize,
) -> Option<usize> {
    (1..=max_period).find(|&p| {
        let need = (3 * p).max(min_points);
        trailing_repeats(points, p, tol) >= need
    })
}

/// The smallest period `p = q·m` (`q = 1, 2, …`) of a strobe sequence whose gear repeats
/// every `m` strobe periods (a revolution of a faulty wheel): every point of the last `3p` lies
/// within `tol` of the point `p` later, so three repetitions are seen. The bound is the record:
/// `3p ≤ points.len()`, that is `p ≤ label_periods / 3`.
pub fn detect_revolution_period(points: &[[f64; 2]], m: usize, tol: f64) -> Option<usize> {
    if m == 0 {
        return None;
    }
    (1..)
        .map(|q| q * m)
        .take_while(|&p| 3 * p <= points.len())
        .find(|&p| points[points.len() - 3 * p..].windows(p + 1).all(|w| distance(w[0], w[p]) < tol))
}

/// Newton's iteration on `F^p(y) − y = 0` takes at most this many steps.
pub const NEWTON_STEPS: usize = 12;
/// It stops when the residual is below `NEWTON_STOP · (1 + |y|)`.
pub const NEWTON_STOP: f64 = 1e-11;
/// The orbit is `refined` when the residual is below `NEWTON_REFINED · (1 + |y|)`.
pub const NEWTON_REFINED: f64 = 1e-8;

/// A periodic orbit refined by shooting.
#[derive(Debug, Clone, Serialize)]
pub struct Orbit {
    pub period: usize,
    /// The strobe index of `points[0]`: the orbit passes `points[i]` at `τ = 2π(n0 + i)`.
    pub n0: u64,
    /// The `p` points of the orbit on the section, in time order.
    pub points: Vec<[f64; 2]>,
    /// Floquet multipliers of the p-fold map (eigenvalues of the monodromy matrix), as
    /// `(re, im)`, largest modulus first.
    pub multipliers: [(f64, f64); 2],
    /// `|F^p(y) − y|` after the last Newton step.
    pub residual: f64,
    /// Whether Newton's iteration met its tolerance; if not, `points` are the detected ones.
    pub refined: bool,
}

impl Orbit {
    /// Stable when every multiplier lies inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.multipliers.iter().all(|&(re, im)| re.hypot(im) < 1.0)
    }

    /// The largest Lyapunov exponent the multipliers imply, per unit τ.
    pub fn lyapunov_from_multipliers(&self) -> [f64; 2] {
        let t = self.period as f64 * TAU;
        let m = |i: usize| self.multipliers[i].0.hypot(self.multipliers[i].1).ln() / t;
        [m(0), m(1)]
    }
}

/// Why an orbit's map or multipliers could not be computed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// The integration ended before its end time (`status` is not `Finished`).
    #[error("the integration ended ({}) at tau = {tau}", status_name(*.status))]
    Integration { status: Status, tau: f64 },
    /// The integration finished, but with a state that is not finite.
    #[error("the state is not finite at tau = {tau}")]
    NonFinite { tau: f64 },
    /// `|x|` or `|v|` exceeds the escape bound (the caller's; the flow map has none).
    #[error("|x| or |v| above {bound} at tau = {tau}")]
    Escaped { bound: f64, tau: f64 },
    /// The eigenvalues of the monodromy matrix could not be computed.
    #[error("the eigen-decomposition of the monodromy matrix {monodromy:?} failed")]
    Eigen { monodromy: [[f64; 2]; 2] },
}

fn status_name(status: Status) -> &'static str {
    match status {
        Status::Finished => "finished",
        Status::Stopped => "stopped",
        Status::StepUnderflow => "step-underflow",
        Status::Chattering => "chattering",
        Status::MaxSteps => "max-steps",
    }
}

/// `Ok` when the integration reached its end time with a finite state; otherwise why not.
pub fn finished<const N: usize>(out: &Outcome<N>) -> Result<(), OrbitError> {
    if out.status != Status::Finished {
        return Err(OrbitError::Integration { status: out.status, tau: out.t });
    }
    if !out.y.iter().all(|v| v.is_finite()) {
        return Err(OrbitError::NonFinite { tau: out.t });
    }
    Ok(())
}

/// The p-fold stroboscopic map from `y` at strobe index `n0`: `(F^p(y), M)` with the monodromy
/// matrix `M = ∂F^p/∂y`, or why the integration failed.
pub fn flow_map(
    params: &ModelParams,
    seed: u64,
    section_phase: f64,
    n0: u64,
    p: usize,
    y: [f64; 2],
    opts: impl Into<Integrator>,
) -> Result<([f64; 2], [[f64; 2]; 2]), OrbitError> {
    let t0 = n0 as f64 * TAU + section_phase;
    let t1 = (n0 + p as u64) as f64 * TAU + section_phase;
    let out = flow::<6>(params, seed, t0, [y[0], y[1], 1.0, 0.0, 0.0, 1.0], t1, opts);
    finished(&out)?;
    let z = out.y;
    Ok(([z[0], z[1]], [[z[2], z[4]], [z[3], z[5]]]))
}

/// Refines the orbit through `guess` (a strobe point at index `n0` of a detected period `p`)
/// by Newton's method on `F^p(y) − y = 0`, and computes its Floquet multipliers. An error
/// says why the map or the multipliers could not be computed; an orbit whose iteration did not
/// meet its tolerance comes back with `refined = false`.
pub fn refine_orbit(
    params: &ModelParams,
    seed: u64,
    section_phase: f64,
    n0: u64,
    p: usize,
    guess: [f64; 2],
    opts: impl Into<Integrator>,
) -> Result<Orbit, OrbitError> {
    let opts = &opts.into();
    let mut y = guess;
    let mut best: Option<([f64; 2], [[f64; 2]; 2], f64)> = None;
    for _ in 0..NEWTON_STEPS {
        let (fy, m) = flow_map(params, seed, section_phase, n0, p, y, opts)?;
        let r = [fy[0] - y[0], fy[1] - y[1]];
        let res = r[0].abs().max(r[1].abs());
        if best.as_ref().is_none_or(|b| res < b.2) {
            best = Some((y, m, res));
        } else {
            break; // Newton stopped converging (a kink of the map near the orbit).
        }
        if res < NEWTON_STOP * (1.0 + y[0].abs().max(y[1].abs())) {
            break;
        }
        // (M − I) δ = −r
        let a = Mat::<f64>::from_fn(2, 2, |i, j| m[i][j] - if i == j { 1.0 } else { 0.0 });
        let b = Mat::<f64>::from_fn(2, 1, |i, _| -r[i]);
        let delta = a.partial_piv_lu().solve(&b);
        if !(delta[(0, 0)].is_finite() && delta[(1, 0)].is_finite()) {
            break;
        }
        y = [y[0] + delta[(0, 0)], y[1] + delta[(1, 0)]];
    }
    let (y, m, residual) = best.expect("the first Newton step either fails or records its iterate");
    let refined = residual < NEWTON_REFINED * (1.0 + y[0].abs().max(y[1].abs()));
    let start = if refined { y } else { guess };
    let points = orbit_points(params, seed, section_phase, n0, p, start, opts)?;
    Ok(Orbit { period: p, n0, points, multipliers: multipliers(m)?, residual, refined })
}

/// The `p` section points of the orbit through `y` at `n0`.
fn orbit_points(
    params: &ModelParams,
    seed: u64,
    section_phase: f64,
    n0: u64,
    p: usize,
    y: [f64; 2],
    opts: &Integrator,
) -> Result<Vec<[f64; 2]>, OrbitError> {
    let mut points = vec![y];
    for i in 1..p {
        let (next, _) = flow_map(params, seed, section_phase, n0 + i as u64 - 1, 1, points[i - 1], opts)?;
        points.push(next);
    }
    Ok(points)
}

/// Eigenvalues of a 2×2 real matrix (faer), largest modulus first, or an error when the
/// decomposition fails or gives a value that is not finite.
pub fn multipliers(m: [[f64; 2]; 2]) -> Result<[(f64, f64); 2], OrbitError> {
    let a = Mat::<f64>::from_fn(2, 2, |i, j| m[i][j]);
    let failed = OrbitError::Eigen { monodromy: m };
    let mut ev: Vec<(f64, f64)> = a.eigenvalues().map_err(|_| failed)?.iter().map(|c| (c.re, c.im)).collect();
    if ev.len() != 2 || !ev.iter().all(|(re, im)| re.is_finite() && im.is_finite()) {
        return Err(failed);
    }
    ev.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
    Ok([ev[0], ev[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_the_smallest_period() {
        let orbit = [[1.0, 0.0], [2.0, 0.5], [3.0, -1.0]];
        let points: Vec<[f64; 2]> = (0..40).map(|i| orbit[i % 3]).collect();
        assert_eq!(detect_period(&points, 16, 1e-9), Some(3));
        let fixed: Vec<[f64; 2]> = vec![[1.0, 1.0]; 10];
        assert_eq!(detect_period(&fixed, 16, 1e-9), Some(1));
        let drift: Vec<[f64; 2]> = (0..40).map(|i| [i as f64 * 0.1, 0.0]).collect();
        assert_eq!(detect_period(&drift, 16, 1e-3), None);
        // Two repetitions are not enough evidence.
        assert_eq!(detect_period(&points[..8], 16, 1e-9), None);
    }

    #[test]
    fn a_flow_map_that_cannot_finish_says_why_and_where() {
        // Three steps cannot cover a forcing period: the map ends with `max-steps` before 2π.
        let opts =
            gearbif_ode::Options { max_steps: 3, ..gearbif_ode::Options::with_tolerances(1e-10, 1e-10) };
        let p = ModelParams::default();
        let err = flow_map(&p, 0, 0.0, 0, 1, [-9.0, 1.0], &opts).unwrap_err();
        let OrbitError::Integration { status: Status::MaxSteps, tau } = err else { panic!("{err:?}") };
        assert!(tau > 0.0 && tau < TAU, "tau = {tau}");
        assert!(err.to_string().starts_with("the integration ended (max-steps) at tau = "), "{err}");
        // Newton shooting hands the reason on instead of a bare failure.
        assert_eq!(refine_orbit(&p, 0, 0.0, 0, 1, [-9.0, 1.0], &opts).unwrap_err(), err);
        // A non-finite start finishes (the step control gives up) or not, but never succeeds.
        let nan = flow_map(&p, 0, 0.0, 0, 1, [f64::NAN, 1.0], &opts).unwrap_err();
        assert!(matches!(nan, OrbitError::Integration { .. } | OrbitError::NonFinite { .. }), "{nan:?}");
    }

    #[test]
    fn multipliers_that_cannot_be_computed_are_an_error_not_nan() {
        let m = [[f64::NAN, 0.0], [0.0, 0.5]];
        let Err(OrbitError::Eigen { monodromy }) = multipliers(m) else { panic!("NaN multipliers") };
        assert!(monodromy[0][0].is_nan() && monodromy[1][1] == 0.5, "the error names the matrix");
        let inf = [[f64::INFINITY, 1.0], [0.0, 0.5]];
        assert!(matches!(multipliers(inf), Err(OrbitError::Eigen { .. })));
    }

    #[test]
    fn multipliers_of_a_rotation_and_a_shear() {
        let (s, c) = 0.3f64.sin_cos();
        let rot = multipliers([[0.5 * c, -0.5 * s], [0.5 * s, 0.5 * c]]).unwrap();
        for (re, im) in rot {
            assert!((re.hypot(im) - 0.5).abs() < 1e-14);
            assert!((im.abs() - 0.5 * s).abs() < 1e-14);
        }
        let diag = multipliers([[0.2, 5.0], [0.0, -0.9]]).unwrap();
        assert!((diag[0].0 + 0.9).abs() < 1e-14 && (diag[1].0 - 0.2).abs() < 1e-14);
    }
}

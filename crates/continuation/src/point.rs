//! A point of a branch: a fixed point of the p-fold strobe map at one parameter value, with
//! its monodromy matrix, multipliers, tangent and the survey of its orbit; and the Newton
//! corrector that finds one.

use crate::problem::{Problem, Survey};
use faer::Mat;
use faer::prelude::Solve;
use gearbif_analysis::periodic::{OrbitError, multipliers};
use std::f64::consts::TAU;

/// Newton iterations per correction at most.
pub const MAX_NEWTON: u32 = 10;

/// A point `(y, λ)` with `F^p(y; λ) = y`.
#[derive(Debug, Clone)]
pub struct Point {
    pub lambda: f64,
    /// The followed strobe point, at `τ = 2πn + section_phase`, `n` a multiple of the base period.
    pub y: [f64; 2],
    pub period: usize,
    /// `M = ∂F^p/∂y` at the point.
    pub monodromy: [[f64; 2]; 2],
    /// `∂F^p/∂λ` (central difference, near the point).
    pub dparam: [f64; 2],
    pub multipliers: [(f64, f64); 2],
    /// The unit tangent of the branch in `(x, v, λ)`.
    pub tangent: [f64; 3],
    pub newton_iterations: u32,
    /// `|F^p(y) − y|∞` at the point.
    pub residual: f64,
    pub survey: Survey,
    /// At a period doubling taken as the first (or last) point of its doubled branch, where
    /// `det(M − I)` vanishes, the sign it has on that branch next to the doubling.
    pub fold_limit: Option<f64>,
}

/// Why a correction failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// Newton's iteration did not converge.
    Newton,
    /// The map, its survey or the multipliers could not be computed, and why: the trajectory
    /// escaped, the integration stopped, or the eigen-decomposition failed.
    Orbit(OrbitError),
}

impl From<OrbitError> for Failure {
    fn from(e: OrbitError) -> Self {
        Failure::Orbit(e)
    }
}

impl Point {
    pub fn u(&self) -> [f64; 3] {
        [self.y[0], self.y[1], self.lambda]
    }

    /// `det(M − I) = (μ1 − 1)(μ2 − 1)`: changes sign where a real multiplier passes +1 (a fold).
    pub fn fold_test(&self) -> f64 {
        if let Some(f) = self.fold_limit {
            return f;
        }
        let m = &self.monodromy;
        (m[0][0] - 1.0) * (m[1][1] - 1.0) - m[0][1] * m[1][0]
    }

    /// `det(M + I) = (μ1 + 1)(μ2 + 1)`: changes sign where a real multiplier passes −1.
    pub fn flip_test(&self) -> f64 {
        let m = &self.monodromy;
        (m[0][0] + 1.0) * (m[1][1] + 1.0) - m[0][1] * m[1][0]
    }

    pub fn det(&self) -> f64 {
        let m = &self.monodromy;
        m[0][0] * m[1][1] - m[0][1] * m[1][0]
    }

    /// Every multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.multipliers.iter().all(|&(re, im)| re.hypot(im) < 1.0)
    }

    /// Every multiplier inside the unit circle or within `tol` of it: a stable point, or the
    /// located fold or doubling that ends a stable stretch.
    pub fn stable_within(&self, tol: f64) -> bool {
        self.multipliers.iter().all(|&(re, im)| re.hypot(im) < 1.0 + tol)
    }

    /// `min |μ − target|` over the real multipliers (`+∞` for a complex pair).
    pub fn distance_to(&self, target: f64) -> f64 {
        let real = self.multipliers.iter().filter(|m| m.1.abs() < 1e-9);
        real.map(|m| (m.0 - target).abs()).fold(f64::INFINITY, f64::min)
    }

    /// `F^p(y) − y` along the orbit of a doubled branch (`half` its half period): zero where
    /// it meets the orbit of half its period, and of opposite sign on either side of it.
    pub fn split(&self, half: usize) -> [f64; 2] {
        let (a, b) = (self.survey.points[0], self.survey.points[half]);
        [b[0] - a[0], b[1] - a[1]]
    }

    /// The eigenvector of `M` for its real multiplier nearest −1, normalised.
    pub fn flip_vector(&self) -> [f64; 2] {
        let m = &self.monodromy;
        let mu = self
            .multipliers
            .iter()
            .map(|&(re, _)| re)
            .min_by(|a, b| (a + 1.0).abs().total_cmp(&(b + 1.0).abs()));
        let mu = mu.unwrap_or(-1.0);
        let a = [m[0][1], mu - m[0][0]];
        let b = [mu - m[1][1], m[1][0]];
        let e = if a[0].hypot(a[1]) >= b[0].hypot(b[1]) { a } else { b };
        let n = e[0].hypot(e[1]).max(f64::MIN_POSITIVE);
        [e[0] / n, e[1] / n]
    }
}

/// Liouville: `det M = exp(−(2ζ/ω)·2πp)` for every orbit of period `p`.
pub fn liouville_det(zeta: f64, omega: f64, p: usize) -> f64 {
    (-(2.0 * zeta / omega) * TAU * p as f64).exp()
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The null vector of `[M − I | ∂F/∂λ]` (the cross product of its rows), unit, oriented along
/// `along` (or towards increasing λ when `along` is zero).
fn tangent(m: &[[f64; 2]; 2], d: [f64; 2], along: [f64; 3]) -> [f64; 3] {
    let r1 = [m[0][0] - 1.0, m[0][1], d[0]];
    let r2 = [m[1][0], m[1][1] - 1.0, d[1]];
    let t = [r1[1] * r2[2] - r1[2] * r2[1], r1[2] * r2[0] - r1[0] * r2[2], r1[0] * r2[1] - r1[1] * r2[0]];
    let n = norm(t).max(f64::MIN_POSITIVE);
    let mut t = [t[0] / n, t[1] / n, t[2] / n];
    let reference = if norm(along) > 0.0 { dot(t, along) } else { t[2] };
    if reference < 0.0 {
        t = [-t[0], -t[1], -t[2]];
    }
    t
}

/// The point at a converged `(y, λ)`: its survey, multipliers and tangent (along `t`).
#[allow(clippy::too_many_arguments)]
fn finish(
    prob: &Problem,
    p: usize,
    y: [f64; 2],
    lambda: f64,
    m: [[f64; 2]; 2],
    d: [f64; 2],
    t: [f64; 3],
    newton_iterations: u32,
    residual: f64,
) -> Result<Point, Failure> {
    Ok(Point {
        lambda,
        y,
        period: p,
        monodromy: m,
        dparam: d,
        multipliers: multipliers(m)?,
        tangent: tangent(&m, d, t),
        newton_iterations,
        residual,
        survey: prob.survey(y, lambda, p)?,
        fold_limit: None,
    })
}

/// The residual below which Newton's iteration has converged at `y`.
fn tolerance(y: [f64; 2]) -> f64 {
    1e-9 * (1.0 + y[0].abs().max(y[1].abs()))
}

/// Solves the 3×3 system `[[M − I, d], [row]] δ = −rhs`; `None` if the solution is not finite.
fn newton_step(m: &[[f64; 2]; 2], d: [f64; 2], row: [f64; 3], rhs: [f64; 3]) -> Option<[f64; 3]> {
    let a = Mat::<f64>::from_fn(3, 3, |i, j| match (i, j) {
        (2, j) => row[j],
        (i, 2) => d[i],
        (i, j) => m[i][j] - if i == j { 1.0 } else { 0.0 },
    });
    let b = Mat::<f64>::from_fn(3, 1, |i, _| -rhs[i]);
    let delta = a.partial_piv_lu().solve(&b);
    let delta = [delta[(0, 0)], delta[(1, 0)], delta[(2, 0)]];
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}

/// Newton's iteration on `F^p(y; λ) − y = 0` with the arclength condition
/// `t · (u − u_pred) = 0`: from the predictor `pred = (x, v, λ)`, along the direction `t`.
/// With `t = (0, 0, 1)` it refines an orbit at fixed λ. The tangent of the result is oriented
/// along `t`.
pub fn correct(prob: &Problem, p: usize, pred: [f64; 3], t: [f64; 3]) -> Result<Point, Failure> {
    let mut u = pred;
    let d = prob.param_derivative([u[0], u[1]], u[2], p)?;
    let mut last_res = f64::INFINITY;
    let mut worse = 0;
    for it in 0..=MAX_NEWTON {
        let y = [u[0], u[1]];
        let (fy, m) = prob.map(y, u[2], p)?;
        let r = [fy[0] - y[0], fy[1] - y[1]];
        let res = r[0].abs().max(r[1].abs());
        if res < tolerance(y) {
            // The tangent needs the derivative at the point itself, not at the predictor: where
            // the branch turns fast the two tangents differ by more than the step's own turn.
            let d = if it == 0 { d } else { prob.param_derivative(y, u[2], p)? };
            return finish(prob, p, y, u[2], m, d, t, it, res);
        }
        if it == MAX_NEWTON {
            break;
        }
        if res >= last_res {
            worse += 1;
            if worse >= 2 {
                break;
            }
        }
        last_res = res;
        let c = dot(t, [u[0] - pred[0], u[1] - pred[1], u[2] - pred[2]]);
        let Some(delta) = newton_step(&m, d, t, [r[0], r[1], c]) else { break };
        for k in 0..3 {
            u[k] += delta[k];
        }
    }
    Err(Failure::Newton)
}

fn mul(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}

/// The orbit of period `2p` near a period doubling of period `p` at `pd` whose split
/// `F^p(y) − y` is `−2s` along the doubling's eigenvector `e`: Newton's iteration on
/// `F^{2p}(y; λ) − y = 0`, `e · (F^p(y; λ) − y) = −2s`, from `guess = (x, v, λ)`. Unlike the
/// arclength condition, the split condition holds on no orbit of period `p`, so the iteration
/// cannot fall back onto the parent branch however steep it is. The tangent of the result
/// points away from the doubling.
pub fn correct_split(
    prob: &Problem,
    pd: &Point,
    e: [f64; 2],
    s: f64,
    guess: [f64; 3],
) -> Result<Point, Failure> {
    let p = pd.period;
    let mut u = guess;
    let mut last_res = f64::INFINITY;
    let h = crate::problem::FD_STEP * u[2].abs().max(1.0);
    for it in 0..=MAX_NEWTON {
        let y = [u[0], u[1]];
        let (z, ma) = prob.map(y, u[2], p)?;
        let (w, mb) = prob.map(z, u[2], p)?;
        let m2 = mul(&mb, &ma);
        let r = [w[0] - y[0], w[1] - y[1]];
        let res = r[0].abs().max(r[1].abs());
        let split = e[0] * (z[0] - y[0]) + e[1] * (z[1] - y[1]) + 2.0 * s;
        // The parameter derivatives of F^p and F^{2p}, by the same central difference.
        let shifted = |dl: f64| -> Result<([f64; 2], [f64; 2]), Failure> {
            let z = prob.map_only(y, u[2] + dl, p)?;
            Ok((z, prob.map_only(z, u[2] + dl, p)?))
        };
        let ((zu, wu), (zd, wd)) = (shifted(h)?, shifted(-h)?);
        let d2 = [(wu[0] - wd[0]) / (2.0 * h), (wu[1] - wd[1]) / (2.0 * h)];
        if res < tolerance(y) && split.abs() < tolerance(y) {
            let away = [s.signum() * e[0], s.signum() * e[1], 0.0];
            return finish(prob, 2 * p, y, u[2], m2, d2, away, it, res);
        }
        if it == MAX_NEWTON || res.max(split.abs()) >= 4.0 * last_res {
            break;
        }
        last_res = res.max(split.abs());
        let dz = [(zu[0] - zd[0]) / (2.0 * h), (zu[1] - zd[1]) / (2.0 * h)];
        let row = [
            e[0] * (ma[0][0] - 1.0) + e[1] * ma[1][0],
            e[0] * ma[0][1] + e[1] * (ma[1][1] - 1.0),
            e[0] * dz[0] + e[1] * dz[1],
        ];
        let Some(delta) = newton_step(&m2, d2, row, [r[0], r[1], split]) else { break };
        for k in 0..3 {
            u[k] += delta[k];
        }
    }
    Err(Failure::Newton)
}

/// The orbit of `pt` taken as one of period `k·p` (`k` turns round it), with its monodromy
/// matrix `M^k` and survey over `k·p` periods: the first point of the branch of doubled
/// period at a doubling (`k = 2`), or one of its strobe points as the start (`shift`).
pub fn as_period(prob: &Problem, pt: &Point, k: usize, shift: usize) -> Result<Point, Failure> {
    let p = k * pt.period;
    let y = pt.survey.points[shift % pt.period];
    let (_, m) = prob.map(y, pt.lambda, p)?;
    let d = prob.param_derivative(y, pt.lambda, p)?;
    finish(prob, p, y, pt.lambda, m, d, [0.0, 0.0, 1.0], 0, pt.residual)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tangent_is_the_null_vector() {
        let m = [[0.3, 0.2], [-0.4, 0.1]];
        let d = [0.5, -1.5];
        let t = tangent(&m, d, [0.0, 0.0, 0.0]);
        assert!((norm(t) - 1.0).abs() < 1e-15 && t[2] > 0.0);
        for row in [[m[0][0] - 1.0, m[0][1], d[0]], [m[1][0], m[1][1] - 1.0, d[1]]] {
            assert!(dot(row, t).abs() < 1e-15);
        }
        assert!(tangent(&m, d, [-t[0], -t[1], -t[2]])[2] < 0.0);
    }
}

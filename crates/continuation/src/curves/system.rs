//! The defining system of a curve of special points in two parameters, and its Newton
//! corrector.
//!
//! A point of a curve is `u = (x, v, λ1, λ2)` with
//!
//! ```text
//! F^p(y; λ1, λ2) − y = 0          (a fixed point of the p-fold strobe map, y = (x, v))
//! c(y; λ1, λ2)       = 0          (the condition of the curve's kind)
//! ```
//!
//! where `c` is, for a 2×2 monodromy matrix `M`,
//! - fold: `det(M − I) = 1 − tr M + det M` (a real multiplier at +1),
//! - period doubling: `det(M + I) = 1 + tr M + det M` (a real multiplier at −1),
//! - grazing: the signed distance of the extremum of `x` nearest the edge to the edge
//!   ([`crate::problem::Survey::margins`]): the extremum is located on the orbit (`v = 0`, its
//!   time found by Illinois on the dense output), so the grazing time is solved for inside the
//!   survey rather than carried as a fifth unknown. The extremum's value is a smooth function of
//!   `(y, λ)` where `v = 0` (`∂x_e/∂q = ∂x/∂q + v·∂t_e/∂q`), and the acceleration is continuous
//!   across the edge, so `c` is C¹ through its zero and Newton's iteration converges on it.
//!
//! Three equations in four unknowns: a curve. The corrector adds one row `a·(u − u_pred) = 0`
//! (the pseudo-arclength condition along the tangent, or `a = e_k` to pin one coordinate). Its
//! Jacobian has `M − I` for the fixed point's state columns (the exact tangent dynamics); the
//! parameter columns and the row of `c` are central differences of the map (the second
//! derivatives of `F^p` that `∇ det(M ∓ I)` needs are not carried by the tangent dynamics).

use crate::parameter::Parameter;
use crate::point::{Failure, MAX_NEWTON, liouville_det};
use crate::problem::{FD_STEP, Problem, Survey};
use faer::Mat;
use faer::prelude::Solve;
use gearbif_analysis::periodic::{finished, multipliers};
use gearbif_model::{Gear, ModelParams, integrate_gear};
use gearbif_ode::NoObserver;
use std::f64::consts::TAU;

/// The condition that makes a fixed point special.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Condition {
    /// `det(M − I) = 0`.
    Fold,
    /// `det(M + I) = 0`.
    PeriodDoubling,
    /// The extremum of `x` nearest edge `e` (0: `x = 0`, 1: `x = −η`) lies on it.
    Grazing(usize),
}

impl Condition {
    /// The `kind` column of `curves.parquet`.
    pub fn as_str(self) -> &'static str {
        match self {
            Condition::Fold => "fold",
            Condition::PeriodDoubling => "period-doubling",
            Condition::Grazing(_) => "grazing",
        }
    }

    /// Whether the condition needs the orbit's survey (the extrema), not only the map.
    fn needs_survey(self) -> bool {
        matches!(self, Condition::Grazing(_))
    }

    fn value(self, m: &[[f64; 2]; 2], survey: Option<&Survey>) -> f64 {
        let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
        match self {
            Condition::Fold => 1.0 - tr + det,
            Condition::PeriodDoubling => 1.0 + tr + det,
            Condition::Grazing(e) => survey.map_or(f64::NAN, |s| s.margins[e]),
        }
    }
}

/// A fold or doubling point is converged when its multiplier is this close to `±1` (the
/// issue's 1e-8, with a margin for the eigen-solver).
pub const MULTIPLIER_TOL: f64 = 1e-9;
/// A grazing point is converged when its extremum is this close to its edge (the issue's 1e-10).
pub const MARGIN_TOL: f64 = 1e-11;

/// The gear in two parameters.
#[derive(Debug, Clone)]
pub struct Plane {
    /// The one-parameter problem (first parameter, at the job's model).
    pub problem: Problem,
    pub second: Parameter,
    /// `[range of λ1, range of λ2]`: a curve ends where it leaves either.
    pub ranges: [[f64; 2]; 2],
}

/// A point of a curve.
#[derive(Debug, Clone)]
pub struct CurvePoint {
    /// `(x, v, λ1, λ2)`.
    pub u: [f64; 4],
    pub period: usize,
    pub monodromy: [[f64; 2]; 2],
    pub multipliers: [(f64, f64); 2],
    pub survey: Survey,
    /// The unit tangent of the curve in `u`.
    pub tangent: [f64; 4],
    /// The Jacobian of the defining system at the point (rows: `F − y`, `c`; columns `u`).
    pub jacobian: [[f64; 4]; 3],
    pub newton_iterations: u32,
    /// `|F^p(y) − y|∞`.
    pub residual: f64,
    /// The condition's value `c` at the point.
    pub condition: f64,
}

impl CurvePoint {
    pub fn y(&self) -> [f64; 2] {
        [self.u[0], self.u[1]]
    }

    pub fn lambdas(&self) -> [f64; 2] {
        [self.u[2], self.u[3]]
    }

    pub fn det(&self) -> f64 {
        let m = &self.monodromy;
        m[0][0] * m[1][1] - m[0][1] * m[1][0]
    }

    /// `det(M − I)`.
    pub fn fold_test(&self) -> f64 {
        Condition::Fold.value(&self.monodromy, None)
    }

    /// `det(M + I)`.
    pub fn flip_test(&self) -> f64 {
        Condition::PeriodDoubling.value(&self.monodromy, None)
    }

    /// `min |μ − target|` over the real multipliers (`+∞` for a complex pair).
    pub fn distance_to(&self, target: f64) -> f64 {
        let real = self.multipliers.iter().filter(|m| m.1.abs() < 1e-9);
        real.map(|m| (m.0 - target).abs()).fold(f64::INFINITY, f64::min)
    }

    /// The tangent's part in the parameter plane, `(dλ1/ds, dλ2/ds)`.
    pub fn plane_tangent(&self) -> [f64; 2] {
        [self.tangent[2], self.tangent[3]]
    }
}

pub(crate) fn dot4(a: [f64; 4], b: [f64; 4]) -> f64 {
    a.iter().zip(&b).map(|(x, y)| x * y).sum()
}

pub(crate) fn dist4(a: [f64; 4], b: [f64; 4]) -> f64 {
    a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

fn det3(a: [[f64; 3]; 3]) -> f64 {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
}

/// The null vector of a 3×4 matrix (its generalised cross product: the signed 3×3 minors),
/// unit, oriented along `along` (towards increasing λ2 when `along` is zero).
pub(crate) fn null_vector(j: &[[f64; 4]; 3], along: [f64; 4]) -> [f64; 4] {
    let mut t = [0.0; 4];
    for (k, tk) in t.iter_mut().enumerate() {
        let minor = std::array::from_fn(|r| {
            let mut row = [0.0; 3];
            let mut c = 0;
            for (col, &v) in j[r].iter().enumerate() {
                if col != k {
                    row[c] = v;
                    c += 1;
                }
            }
            row
        });
        *tk = if k % 2 == 0 { det3(minor) } else { -det3(minor) };
    }
    let n = dot4(t, t).sqrt().max(f64::MIN_POSITIVE);
    let mut t = t.map(|c| c / n);
    let reference = if dot4(along, along) > 0.0 { dot4(t, along) } else { t[3] };
    if reference < 0.0 {
        t = t.map(|c| -c);
    }
    t
}

/// What one evaluation of the defining system gives.
struct Eval {
    fy: [f64; 2],
    m: [[f64; 2]; 2],
    /// The curve's condition, and the second one of a codimension-two point.
    c: [f64; 2],
    survey: Option<Survey>,
}

/// The fourth equation of the corrector.
#[derive(Debug, Clone, Copy)]
pub enum Fourth {
    /// `row·(u − pred) = 0`: the pseudo-arclength condition, or a pinned coordinate.
    Row { pred: [f64; 4], row: [f64; 4] },
    /// A second condition: the codimension-two point where the curve meets it.
    Condition(Condition),
}

/// How far off its edge, on the side where the orbit does not cross it, a codimension-two
/// point on a grazing is solved for: well inside [`MARGIN_TOL`].
const GRAZING_OFFSET: f64 = 2e-12;

/// A codimension-two point is converged once Newton's step moves neither parameter by more.
const CODIM2_STEP: f64 = 1e-11;

/// At most this many halvings of the Newton steps of a codimension-two solve on a grazing.
const MAX_HALVINGS: u32 = 40;

impl Plane {
    /// The one-parameter problem at `λ2`.
    pub fn at(&self, l2: f64) -> Problem {
        let mut p = self.problem.clone();
        p.base = self.second.set(&self.problem.base, l2);
        p
    }

    /// The model at `(λ1, λ2)`.
    pub fn params(&self, l: [f64; 2]) -> ModelParams {
        self.problem.parameter.set(&self.second.set(&self.problem.base, l[1]), l[0])
    }

    /// Liouville's `det M = exp(−(2ζ/ω)·2πp)` at `(λ1, λ2)`.
    pub fn liouville(&self, l: [f64; 2], p: usize) -> f64 {
        let m = self.params(l);
        liouville_det(m.zeta, m.omega, p)
    }

    fn eval(&self, conds: [Option<Condition>; 2], u: [f64; 4], p: usize) -> Result<Eval, Failure> {
        let prob = self.at(u[3]);
        let y = [u[0], u[1]];
        let (fy, m) = prob.map(y, u[2], p)?;
        let needs = conds.iter().flatten().any(|c| c.needs_survey());
        let survey = if needs { Some(prob.survey(y, u[2], p)?) } else { None };
        let mut c = conds.map(|c| c.map_or(0.0, |c| c.value(&m, survey.as_ref())));
        // A codimension-two point on a grazing is solved for just off the edge, on the side
        // where the orbit does not cross it: there the monodromy matrix is smooth, while on
        // the other the crossing adds a term in the square root of its depth.
        if let Some(Condition::Grazing(_)) = conds[1] {
            c[1] -= GRAZING_OFFSET;
        }
        if !c.iter().all(|c| c.is_finite()) {
            return Err(Failure::Newton);
        }
        Ok(Eval { fy, m, c, survey })
    }

    /// The Jacobian of `(F − y, c, c2)` at `u`, given the evaluation there (the last row is
    /// zero without a second condition).
    fn jacobian(
        &self,
        conds: [Option<Condition>; 2],
        u: [f64; 4],
        p: usize,
        at: &Eval,
    ) -> Result<[[f64; 4]; 4], Failure> {
        let mut j = [[0.0; 4]; 4];
        for (r, row) in j.iter_mut().enumerate().take(2) {
            row[0] = at.m[r][0] - if r == 0 { 1.0 } else { 0.0 };
            row[1] = at.m[r][1] - if r == 1 { 1.0 } else { 0.0 };
        }
        for k in 0..4 {
            let h = FD_STEP * u[k].abs().max(1.0);
            let mut up = u;
            up[k] += h;
            let mut down = u;
            down[k] -= h;
            let (a, b) = (self.eval(conds, up, p)?, self.eval(conds, down, p)?);
            for r in 0..2 {
                j[2 + r][k] = if conds[1].is_some() {
                    // At a codimension-two point on a grazing the condition's derivative
                    // grows like 1/√δ on the side where the orbit crosses the edge and is
                    // finite on the other: take the smaller one-sided difference, the limit
                    // the iteration converges with (a central one straddles the grazing).
                    let (fwd, back) = ((a.c[r] - at.c[r]) / h, (at.c[r] - b.c[r]) / h);
                    if fwd.abs() <= back.abs() { fwd } else { back }
                } else {
                    (a.c[r] - b.c[r]) / (2.0 * h)
                };
            }
            if k >= 2 {
                j[0][k] = (a.fy[0] - b.fy[0]) / (2.0 * h);
                j[1][k] = (a.fy[1] - b.fy[1]) / (2.0 * h);
            }
        }
        Ok(j)
    }

    /// Whether `c` is at its zero to the curve's tolerance.
    fn satisfied(cond: Condition, c: f64, mult: &[(f64, f64); 2]) -> bool {
        let dist = |target: f64| {
            mult.iter()
                .filter(|m| m.1.abs() < 1e-9)
                .map(|m| (m.0 - target).abs())
                .fold(f64::INFINITY, f64::min)
        };
        match cond {
            Condition::Fold => dist(1.0) <= MULTIPLIER_TOL,
            Condition::PeriodDoubling => dist(-1.0) <= MULTIPLIER_TOL,
            Condition::Grazing(_) => c.abs() <= MARGIN_TOL,
        }
    }

    /// Newton's iteration on the defining system with the row `row·(u − pred) = 0`, from `pred`.
    /// The tangent of the result is oriented along `along`.
    pub fn correct(
        &self,
        cond: Condition,
        p: usize,
        pred: [f64; 4],
        row: [f64; 4],
        along: [f64; 4],
    ) -> Result<CurvePoint, Failure> {
        self.solve(cond, p, pred, Fourth::Row { pred, row }, along)
    }

    /// Newton's iteration on the defining system and `fourth`, from `guess`.
    pub fn solve(
        &self,
        cond: Condition,
        p: usize,
        guess: [f64; 4],
        fourth: Fourth,
        along: [f64; 4],
    ) -> Result<CurvePoint, Failure> {
        let second = match fourth {
            Fourth::Condition(c) => Some(c),
            Fourth::Row { .. } => None,
        };
        let conds = [Some(cond), second];
        let mut u = guess;
        let mut last = f64::INFINITY;
        let mut worse = 0;
        // On a grazing, the last step and the margin of its edge before it: a step that takes
        // the orbit across the edge is halved until it does not (see below).
        let mut stepped: Option<([f64; 4], [f64; 4], f64)> = None;
        // The largest change of a parameter in the last Newton step: a codimension-two point is
        // taken only once it is below `CODIM2_STEP` (its multiplier's tolerance alone leaves
        // the parameters off by up to 1e-8 over the multiplier's slope, 4e-7 on the period-1
        // orbit's tongue edge).
        let mut moved = f64::INFINITY;
        let mut halvings = 0;
        let mut it = 0;
        while it <= MAX_NEWTON + 2 {
            let e = self.eval(conds, u, p)?;
            // The point is solved for on the side where the orbit does not cross the edge, and
            // the condition's derivatives are those of that side: a Newton step that lands
            // where the orbit crosses (its extremum beyond the edge, however little: the
            // survey counts no crossing shallower than its round-off guard, the map does) sees
            // the square-root term and is thrown off, so it is halved back towards the side it
            // came from.
            if let (Some(Condition::Grazing(edge)), Some((from, delta, before)), Some(sv)) =
                (second, stepped, e.survey.as_ref())
                && sv.margins[edge] < 0.0
                && before >= 0.0
                && halvings < MAX_HALVINGS
            {
                halvings += 1;
                let half = delta.map(|d| 0.5 * d);
                u = std::array::from_fn(|k| from[k] + half[k]);
                stepped = Some((from, half, before));
                moved = half[2].abs().max(half[3].abs());
                continue;
            }
            let r = [e.fy[0] - u[0], e.fy[1] - u[1]];
            let res = r[0].abs().max(r[1].abs());
            let tol = 1e-9 * (1.0 + u[0].abs().max(u[1].abs()));
            let j = self.jacobian(conds, u, p, &e)?;
            if res < tol {
                let mult = multipliers(e.m)?;
                // A codimension-two point on a grazing is held to the issue's tolerances
                // (1e-8, 1e-10): the square-root term next to the edge limits its digits.
                let codim2 = |c: Condition, v: f64| match c {
                    Condition::Grazing(_) => v.abs() <= 1e-10,
                    Condition::Fold => mult.iter().any(|m| m.1 == 0.0 && (m.0 - 1.0).abs() <= 1e-8),
                    Condition::PeriodDoubling => mult.iter().any(|m| m.1 == 0.0 && (m.0 + 1.0).abs() <= 1e-8),
                };
                let ok = match second {
                    None => Self::satisfied(cond, e.c[0], &mult),
                    Some(c) => {
                        let smooth = match (c, e.survey.as_ref()) {
                            (Condition::Grazing(edge), Some(sv)) => sv.margins[edge] > 0.0,
                            _ => true,
                        };
                        codim2(cond, e.c[0])
                            && codim2(c, e.c[1] + GRAZING_OFFSET)
                            && smooth
                            && (moved < CODIM2_STEP || it >= MAX_NEWTON)
                    }
                };
                if ok {
                    let survey = match e.survey {
                        Some(s) => s,
                        None => self.at(u[3]).survey([u[0], u[1]], u[2], p)?,
                    };
                    let curve_rows = [j[0], j[1], j[2]];
                    return Ok(CurvePoint {
                        u,
                        period: p,
                        monodromy: e.m,
                        multipliers: mult,
                        survey,
                        tangent: null_vector(&curve_rows, along),
                        jacobian: curve_rows,
                        newton_iterations: it,
                        residual: res,
                        condition: e.c[0],
                    });
                }
            }
            if it == MAX_NEWTON + 2 {
                break;
            }
            let size = res.max(e.c[0].abs()).max(e.c[1].abs());
            // At a converged fixed point the residuals are round-off and need not decrease
            // (a codimension-two point takes its last steps there, see `CODIM2_STEP`).
            if size >= last && res >= tol {
                worse += 1;
                if worse >= 2 {
                    break;
                }
            }
            last = size;
            let (last_row, last_value) = match fourth {
                Fourth::Row { pred, row } => (row, dot4(row, std::array::from_fn(|k| u[k] - pred[k]))),
                Fourth::Condition(_) => (j[3], e.c[1]),
            };
            let a = Mat::<f64>::from_fn(4, 4, |i, k| if i < 3 { j[i][k] } else { last_row[k] });
            let rhs = [r[0], r[1], e.c[0], last_value];
            let b = Mat::<f64>::from_fn(4, 1, |i, _| -rhs[i]);
            let delta = a.partial_piv_lu().solve(&b);
            let delta: [f64; 4] = std::array::from_fn(|k| delta[(k, 0)]);
            if !delta.iter().all(|d| d.is_finite()) {
                break;
            }
            stepped = e.survey.as_ref().zip(second).and_then(|(sv, c)| match c {
                Condition::Grazing(edge) => Some((u, delta, sv.margins[edge])),
                _ => None,
            });
            moved = delta[2].abs().max(delta[3].abs());
            for k in 0..4 {
                u[k] += delta[k];
            }
            it += 1;
        }
        Err(Failure::Newton)
    }

    /// The tangent at `p`, a codimension-two point where the curve of `cond` meets `other`, of
    /// the curve of `cond` through it, and the rows of that curve's Jacobian: the condition's
    /// row by the one-sided differences of the side where the orbit does not cross the edge (as
    /// [`Plane::solve`] takes them), so the tangent of the smooth side. Oriented along `along`.
    pub fn tangent_of(
        &self,
        cond: Condition,
        other: Condition,
        p: &CurvePoint,
        along: [f64; 4],
    ) -> Result<([f64; 4], [[f64; 4]; 3]), Failure> {
        let conds = [Some(cond), Some(other)];
        let e = self.eval(conds, p.u, p.period)?;
        let j = self.jacobian(conds, p.u, p.period, &e)?;
        let rows = [j[0], j[1], j[2]];
        Ok((null_vector(&rows, along), rows))
    }

    /// The point at arclength `s` from `from` along `t` (the pseudo-arclength corrector).
    pub fn step(
        &self,
        cond: Condition,
        from: &CurvePoint,
        t: [f64; 4],
        s: f64,
    ) -> Result<CurvePoint, Failure> {
        let pred = std::array::from_fn(|k| from.u[k] + s * t[k]);
        self.correct(cond, from.period, pred, t, t)
    }

    /// The point with coordinate `k` pinned at `value`, from the guess `guess`.
    pub fn pinned(
        &self,
        cond: Condition,
        p: usize,
        guess: [f64; 4],
        k: usize,
        value: f64,
        along: [f64; 4],
    ) -> Result<CurvePoint, Failure> {
        let mut pred = guess;
        pred[k] = value;
        let mut row = [0.0; 4];
        row[k] = 1.0;
        self.correct(cond, p, pred, row, along)
    }
}

/// The end of a grazing curve: where the extremum it follows is degenerate.
#[derive(Debug, Clone)]
pub struct GrazingEnd {
    pub point: CurvePoint,
    /// The time `τ` of the degenerate extremum on the orbit.
    pub tau: f64,
    /// `x(τ) − edge`, `v(τ)` and `x''(τ)` there, from the final evaluation.
    pub state: [f64; 3],
}

/// `x''` of an orbit at rest on an edge at time `τ`: there `g = 0` and the damping force
/// vanishes with `v`, so only the load acts, `(B0 + B1 cos(τ + Θ)) / ω²`.
pub fn edge_acceleration(m: &ModelParams, tau: f64) -> f64 {
    (m.b0 + m.b1 * (tau + m.theta).cos()) / (m.omega * m.omega)
}

/// The branch of `B0 + B1 cos(τ + Θ) = 0` a grazing end is solved on: `τ = σ·acos(−B0/B1) − Θ
/// + 2πn`, `(σ, n)` fixed from a first guess so that `τ` moves continuously with `u`.
#[derive(Debug, Clone, Copy)]
struct ZeroLoad {
    sign: f64,
    turn: f64,
}

impl ZeroLoad {
    /// The branch nearest `tau` at the model `m`, if the load vanishes at all.
    fn nearest(m: &ModelParams, tau: f64) -> Option<ZeroLoad> {
        let phi = Self::phase(m)?;
        [1.0, -1.0]
            .into_iter()
            .map(|sign| {
                let base = sign * phi - m.theta;
                let turn = ((tau - base) / TAU).round();
                (ZeroLoad { sign, turn }, (base + TAU * turn - tau).abs())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(z, _)| z)
    }

    fn phase(m: &ModelParams) -> Option<f64> {
        let c = -m.b0 / m.b1;
        (m.b1 != 0.0 && c.abs() <= 1.0).then(|| c.acos())
    }

    fn tau(self, m: &ModelParams) -> Option<f64> {
        Some(self.sign * Self::phase(m)? - m.theta + TAU * self.turn)
    }
}

impl Plane {
    /// `(x(τ) − edge, v(τ))` on the trajectory from the strobe point `(x, v)` of `u`, with `τ` on
    /// the zero-load branch `z`.
    fn at_zero_load(&self, u: [f64; 4], z: ZeroLoad, edge: usize) -> Result<([f64; 2], f64), Failure> {
        let prob = self.at(u[3]);
        let m = prob.params(u[2]);
        let tau = z.tau(&m).ok_or(Failure::Newton)?;
        let t0 = prob.section_phase;
        if tau.is_nan() || tau <= t0 {
            return Err(Failure::Newton);
        }
        let mut gear = Gear::<2>::new(&m, 0, t0, u[0]);
        let out = integrate_gear(&mut gear, t0, [u[0], u[1]], tau, &prob.integrator, &mut NoObserver);
        finished(&out)?;
        let level = if edge == 0 { 0.0 } else { -m.eta };
        Ok(([out.y[0] - level, out.y[1]], tau))
    }

    /// The end of a grazing curve of `edge` near `guess`: the fixed point whose orbit is at rest
    /// on the edge where the load vanishes, so that `x = edge`, `v = 0` and `x'' = 0` together
    /// (the extremum the curve follows and its neighbour of the other kind merge into an
    /// inflection there). Four equations in `u`, `F^p(y) − y = 0`, `x(τ) − edge = 0`,
    /// `v(τ) = 0`, with `τ(u)` the zero of the load nearest `tau_guess`; their Jacobian is
    /// `M − I` for the fixed point's state columns and central differences elsewhere. Along the
    /// curve the end is a cusp in `u` (the grazing of one extremum turns into the grazing of the
    /// other), so it is solved for directly, not bracketed.
    pub fn grazing_end(
        &self,
        p: usize,
        edge: usize,
        guess: [f64; 4],
        tau_guess: f64,
        along: [f64; 4],
    ) -> Result<GrazingEnd, Failure> {
        let z = ZeroLoad::nearest(&self.params([guess[2], guess[3]]), tau_guess).ok_or(Failure::Newton)?;
        let eval = |u: [f64; 4]| -> Result<([f64; 4], [[f64; 2]; 2]), Failure> {
            let (fy, m) = self.at(u[3]).map([u[0], u[1]], u[2], p)?;
            let (g, _) = self.at_zero_load(u, z, edge)?;
            Ok(([fy[0] - u[0], fy[1] - u[1], g[0], g[1]], m))
        };
        let mut u = guess;
        for it in 0..=MAX_NEWTON + 4 {
            let (r, m) = eval(u)?;
            let scale = 1.0 + u[0].abs().max(u[1].abs());
            let converged = r[0].abs().max(r[1].abs()) < 1e-10 * scale
                && r[2].abs() <= GRAZING_END_TOL
                && r[3].abs() <= GRAZING_END_TOL * scale;
            // The Jacobian: M − I and central differences.
            let mut j = [[0.0; 4]; 4];
            for (row, jr) in j.iter_mut().enumerate().take(2) {
                jr[0] = m[row][0] - if row == 0 { 1.0 } else { 0.0 };
                jr[1] = m[row][1] - if row == 1 { 1.0 } else { 0.0 };
            }
            for k in 0..4 {
                let h = FD_STEP * u[k].abs().max(1.0);
                let (mut up, mut down) = (u, u);
                up[k] += h;
                down[k] -= h;
                let (a, b) = (eval(up)?.0, eval(down)?.0);
                let first = if k >= 2 { 0 } else { 2 };
                for row in first..4 {
                    j[row][k] = (a[row] - b[row]) / (2.0 * h);
                }
            }
            if converged {
                return self.grazing_end_point(p, edge, u, z, m, [j[0], j[1], j[2]], along, it);
            }
            let a = Mat::<f64>::from_fn(4, 4, |i, k| j[i][k]);
            let b = Mat::<f64>::from_fn(4, 1, |i, _| -r[i]);
            let delta = a.partial_piv_lu().solve(&b);
            let delta: [f64; 4] = std::array::from_fn(|k| delta[(k, 0)]);
            if !delta.iter().all(|d| d.is_finite()) {
                break;
            }
            for k in 0..4 {
                u[k] += delta[k];
            }
        }
        Err(Failure::Newton)
    }

    /// The curve point of a converged grazing end, its survey's margin and extremum time those
    /// of the degenerate extremum: the survey finds extrema where `v` changes sign between its
    /// nodes, which it does not at an inflection where `v` only touches zero.
    #[allow(clippy::too_many_arguments)]
    fn grazing_end_point(
        &self,
        p: usize,
        edge: usize,
        u: [f64; 4],
        z: ZeroLoad,
        m: [[f64; 2]; 2],
        rows: [[f64; 4]; 3],
        along: [f64; 4],
        iterations: u32,
    ) -> Result<GrazingEnd, Failure> {
        let prob = self.at(u[3]);
        let (fy, _) = prob.map([u[0], u[1]], u[2], p)?;
        let (g, tau) = self.at_zero_load(u, z, edge)?;
        let mut survey = prob.survey([u[0], u[1]], u[2], p)?;
        survey.margins[edge] = g[0];
        survey.extremum_times[edge] = tau;
        let params = self.params([u[2], u[3]]);
        let point = CurvePoint {
            u,
            period: p,
            monodromy: m,
            multipliers: multipliers(m)?,
            survey,
            tangent: null_vector(&rows, along),
            jacobian: rows,
            newton_iterations: iterations,
            residual: (fy[0] - u[0]).abs().max((fy[1] - u[1]).abs()),
            condition: g[0],
        };
        Ok(GrazingEnd { point, tau, state: [g[0], g[1], edge_acceleration(&params, tau)] })
    }
}

/// A grazing end is converged when its orbit is this close to the edge, and at rest to this
/// (times the state's scale): inside the issue's 1e-10.
pub const GRAZING_END_TOL: f64 = 1e-11;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_null_vector_is_orthogonal_to_every_row() {
        let j = [[0.3, -1.2, 0.5, 2.0], [0.7, 0.1, -0.4, 0.3], [1.5, 0.2, 0.9, -0.6]];
        let t = null_vector(&j, [0.0; 4]);
        assert!((dot4(t, t) - 1.0).abs() < 1e-15 && t[3] > 0.0);
        for row in j {
            assert!(dot4(row, t).abs() < 1e-15, "{:?}", dot4(row, t));
        }
        assert!(null_vector(&j, t.map(|c| -c))[3] < 0.0);
    }
}

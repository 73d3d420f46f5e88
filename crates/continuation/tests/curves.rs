//! Curves of special points in two parameters (SPEC §11), checked against oracles:
//! - every point is at its condition (a multiplier at ±1 to 1e-8, the extremum on its edge to
//!   1e-10) and satisfies Liouville's `det M = exp(−(2ζ/ω)·2πp)`;
//! - a one-parameter continuation at a fixed second parameter finds its special point where
//!   the curve passes;
//! - two step settings give the same curve, the same flip coefficients on the doubling curves
//!   and the same codimension-two points;
//! - in the linear regime (the teeth never separate) the period-doubling curve is the vertical
//!   line of the Hill equation's parametric resonance, at the ω where the closed-form monodromy
//!   of the two constant-stiffness pieces has a multiplier −1, whatever B1;
//! - a codimension-two point satisfies both its conditions.

use gearbif_continuation::curves::criticality::{FLIP_STEP, flip_coefficient};
use gearbif_continuation::curves::walk::CurveEnd;
use gearbif_continuation::{Codim2Kind, Condition, Curves, continue_job};
use std::f64::consts::TAU;
use std::sync::OnceLock;

mod support;
use support::{LINEAR_DOUBLING, curves_of, job, linear_doubling};

/// The ideal gear's period-1 orbit at ω ∈ [1.6, 2.2] around B1 = 4: its period doubling and
/// its grazings, continued in B1 ∈ [3.5, 4.5].
fn period1(step: f64, max_step: f64) -> String {
    format!(
        r#"
name = "p1"
[model]
omega = 2.0
[continuation]
parameter = "model.omega"
range = [1.6, 2.2]
start = {{ x0 = 1.0, v0 = 0.0 }}
switch = false
step = {step}
max_step = {max_step}
[continuation.curves]
parameter = "model.b1"
range = [3.5, 4.5]
"#
    )
}

fn default_run() -> &'static (gearbif_continuation::Continuation, Curves) {
    static RUN: OnceLock<(gearbif_continuation::Continuation, Curves)> = OnceLock::new();
    RUN.get_or_init(|| curves_of(&period1(0.01, 0.05)))
}

#[test]
fn every_curve_point_is_at_its_condition_and_liouville_holds() {
    let (c, k) = default_run();
    assert!(!k.curves.is_empty(), "special points: {:?}", c.special_keys());
    let kinds: Vec<_> = k.curves.iter().map(|c| c.condition.as_str()).collect();
    assert!(kinds.contains(&"period-doubling") && kinds.contains(&"grazing"), "{kinds:?}");
    for curve in &k.curves {
        assert!(curve.points.len() > 3, "curve {} has {} points", curve.id, curve.points.len());
        for p in &curve.points {
            match curve.condition {
                Condition::Fold => assert!(p.distance_to(1.0) <= 1e-8, "{:?}", p.multipliers),
                Condition::PeriodDoubling => assert!(p.distance_to(-1.0) <= 1e-8, "{:?}", p.multipliers),
                Condition::Grazing(e) => {
                    assert!(p.survey.margins[e].abs() <= 1e-10, "{:?}", p.survey.margins)
                }
            }
            let l = k.plane.liouville(p.lambdas(), p.period);
            assert!((p.det() - l).abs() <= 1e-10 * l, "det M = {} against {l}", p.det());
            for (i, r) in k.plane.ranges.iter().enumerate() {
                assert!(p.u[2 + i] >= r[0] - 1e-9 && p.u[2 + i] <= r[1] + 1e-9, "{:?} outside {r:?}", p.u);
            }
        }
    }
    assert!(k.max_det_error() <= 1e-10);
}

/// A one-parameter continuation in ω at a B1 of a curve point finds the curve's special point
/// there, at the curve's ω.
#[test]
fn a_one_parameter_run_at_a_curve_point_finds_its_special_point() {
    let (_, k) = default_run();
    for curve in &k.curves {
        // A point inside the curve, away from its ends.
        let p = &curve.points[curve.points.len() / 3];
        let text = period1(0.01, 0.05).replace("omega = 2.0", &format!("omega = 2.0\nb1 = {:.17e}", p.u[3]));
        let text = text.replace("range = [3.5, 4.5]", "range = [1.0, 6.0]");
        let c = continue_job(&job(&text)).unwrap();
        let found = c
            .special_keys()
            .into_iter()
            .filter(|s| s.1 == curve.condition.as_str() && s.0 == curve.period)
            .map(|s| (s.2 - p.u[2]).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            found <= 1e-7,
            "curve {} ({}) at B1 = {}: nearest {} is {found:e} away",
            curve.id,
            curve.condition.as_str(),
            p.u[3],
            curve.condition.as_str()
        );
    }
}

/// Two step settings trace the same curves: each point of one lies on the other (the other's
/// curve, corrected at that B1 from its bracketing points, has the same ω to 1e-7).
#[test]
fn the_curves_do_not_depend_on_the_step_settings() {
    let (_, a) = default_run();
    let (_, b) = curves_of(&period1(0.005, 0.02));
    assert_eq!(a.curves.len(), b.curves.len());
    for (ca, cb) in a.curves.iter().zip(&b.curves) {
        assert_eq!((ca.condition, ca.period), (cb.condition, cb.period));
        let (mut compared, mut flips) = (0, 0);
        for p in ca.points.iter().step_by(3) {
            let l2 = p.u[3];
            let Some(w) = cb.points.windows(2).find(|w| {
                (w[0].u[3] - l2) * (w[1].u[3] - l2) <= 0.0
                    && w[0].u[3] != w[1].u[3]
                    && (w[0].u[2] - p.u[2]).abs() < 0.05
            }) else {
                continue;
            };
            let f = (l2 - w[0].u[3]) / (w[1].u[3] - w[0].u[3]);
            let guess: [f64; 4] = std::array::from_fn(|i| w[0].u[i] + f * (w[1].u[i] - w[0].u[i]));
            assert!((guess[2] - p.u[2]).abs() < 1e-3, "interpolated ω {} against {}", guess[2], p.u[2]);
            let q = b.plane.pinned(cb.condition, cb.period, guess, 3, l2, w[0].tangent).unwrap();
            assert!((q.u[2] - p.u[2]).abs() <= 1e-7, "curve {}: ω {} against {}", ca.id, q.u[2], p.u[2]);
            // The doubling's criticality there too (the flip coefficient of both points).
            if ca.condition == Condition::PeriodDoubling {
                let (fp, fq) =
                    (flip_coefficient(&a.plane, p, FLIP_STEP), flip_coefficient(&b.plane, &q, FLIP_STEP));
                if let (Some(fp), Some(fq)) = (fp, fq) {
                    let tol = 1e-5 * fp.coefficient.abs() + 2.0 * (fp.error + fq.error);
                    assert!((fp.coefficient - fq.coefficient).abs() <= tol, "{fp:?} against {fq:?}");
                    flips += 1;
                }
            }
            compared += 1;
        }
        assert!(compared > 3, "curve {}: {compared} points compared", ca.id);
        assert!(
            ca.condition != Condition::PeriodDoubling || flips > 3,
            "curve {}: {flips} coefficients",
            ca.id
        );
        // Both end the same way at the same place.
        for e in 0..2 {
            assert_eq!(std::mem::discriminant(&ca.ends[e]), std::mem::discriminant(&cb.ends[e]));
        }
        let (fa, la) = (&ca.points[0], &ca.points[ca.points.len() - 1]);
        let (fb, lb) = (&cb.points[0], &cb.points[cb.points.len() - 1]);
        for (x, y) in [(fa, fb), (la, lb)] {
            assert!((x.u[2] - y.u[2]).abs() < 1e-6 && (x.u[3] - y.u[3]).abs() < 1e-6, "{:?} {:?}", x.u, y.u);
        }
    }
    // The same codimension-two points (the degenerate doublings among them), to 1e-6.
    assert_eq!(a.codim2.len(), b.codim2.len());
    for p in &a.codim2 {
        assert!(
            b.codim2.iter().any(|q| q.kind == p.kind
                && (q.point.u[2] - p.point.u[2]).abs() < 1e-6
                && (q.point.u[3] - p.point.u[3]).abs() < 1e-6),
            "{:?} at {:?} only with the first step settings",
            p.kind,
            p.point.u
        );
    }
}

/// A codimension-two point is on each of its curves' conditions: at a fold- or doubling-
/// grazing the multiplier is at ±1 and the extremum on its edge; every `end` on a range is on
/// the bound.
#[test]
fn codimension_two_points_satisfy_both_conditions() {
    let (_, k) = default_run();
    for p in &k.codim2 {
        let q = &p.point;
        match p.kind {
            Codim2Kind::FoldGrazing | Codim2Kind::PeriodDoublingGrazing => {
                let target = if p.kind == Codim2Kind::FoldGrazing { 1.0 } else { -1.0 };
                assert!(q.distance_to(target) <= 1e-8, "{:?}: {:?}", p.kind, q.multipliers);
                let m = q.survey.margins;
                assert!(m[0].abs().min(m[1].abs()) <= 1e-10, "{:?}: margins {m:?}", p.kind);
            }
            Codim2Kind::End => {
                let on_bound =
                    (0..2).any(|i| k.plane.ranges[i].iter().any(|b| (q.u[2 + i] - b).abs() < 1e-12));
                assert!(on_bound || !p.detail.starts_with("range"), "{:?} {}", q.u, p.detail);
            }
            _ => {}
        }
    }
    // The period-doubling curve of the period-1 orbit crosses its grazing curves in this
    // window, or ends at one: every curve that ends at a grazing has its codim-2 point.
    for c in &k.curves {
        for (e, at) in c.ends.iter().zip([0, c.points.len() - 1]) {
            if let CurveEnd::Grazing { .. } = e {
                let q = &c.points[at];
                assert!(
                    k.codim2
                        .iter()
                        .any(|p| p.curves.contains(&c.id) && (p.point.u[3] - q.u[3]).abs() < 1e-12),
                    "curve {} ends at a grazing with no codim-2 point",
                    c.id
                );
            }
        }
    }
}

#[test]
fn the_linear_gears_doubling_curve_is_the_hill_equations_vertical_line() {
    // A large static load keeps the teeth in contact: the monodromy matrix does not depend on
    // the forcing, so the doubling happens at one ω for every B1.
    let (c, k) = curves_of(LINEAR_DOUBLING);
    let doublings: Vec<f64> =
        c.special_keys().into_iter().filter(|s| s.1 == "period-doubling").map(|s| s.2).collect();
    assert!(!doublings.is_empty(), "{:?}", c.special_keys());
    assert_eq!(k.curves.len(), doublings.len());
    for curve in &k.curves {
        let omega = curve.points[curve.start].u[2];
        let exact = linear_doubling(omega - 0.05, omega + 0.05);
        let b1 = curve.points.iter().map(|p| p.u[3]);
        let (lo, hi) = (b1.clone().fold(f64::INFINITY, f64::min), b1.fold(f64::NEG_INFINITY, f64::max));
        assert!(lo <= 0.5 + 1e-9 && hi >= 3.0 - 1e-9, "the line spans B1 ∈ [{lo}, {hi}]");
        for p in &curve.points {
            assert!(p.survey.x_min > 0.0, "the teeth separate at {:?}", p.u);
            assert!((p.u[2] - exact).abs() <= 1e-7, "ω = {} on the curve, {exact} in closed form", p.u[2]);
        }
    }
}

/// Where the period-1 orbit's doubling curve meets its drive-flank grazing, the orbit just
/// touches `x = 0` from the contact side: it is the linear gear's orbit, so the
/// `period-doubling-grazing` points are the edges of the Hill equation's instability tongue
/// (ω from the closed-form monodromy) at the B1 where the linear orbit's minimum touches the
/// edge (by an independent RK4 integration). Each is found once, to 1e-8 in ω and 1e-7 in B1:
/// located on the side where the orbit does not cross the edge (from the crossing side the
/// left one was 4.2e-7 off in ω and 1.7e-6 in B1).
#[test]
fn the_doubling_grazing_points_are_on_the_linear_tongue() {
    let text = period1(0.01, 0.05).replace("range = [3.5, 4.5]", "range = [2.0, 4.5]");
    let (_, k) = curves_of(&text);
    let edges = [linear_doubling(1.7, 1.78), linear_doubling(1.78, 1.86)];
    let pdg: Vec<_> = k.codim2.iter().filter(|p| p.kind == Codim2Kind::PeriodDoublingGrazing).collect();
    for omega in edges {
        let b1 = LinearOrbit::new(omega).grazing_b1();
        let near: Vec<_> = pdg
            .iter()
            .filter(|p| (p.point.u[2] - omega).abs() < 1e-5 && (p.point.u[3] - b1).abs() < 1e-5)
            .collect();
        assert_eq!(
            near.len(),
            1,
            "doubling-grazing rows near ({omega}, {b1}): {:?}",
            pdg.iter().map(|p| p.point.u).collect::<Vec<_>>()
        );
        let q = &near[0].point;
        assert!(
            (q.u[2] - omega).abs() <= 1e-8 && (q.u[3] - b1).abs() <= 1e-7,
            "{:?} against ({omega}, {b1})",
            q.u
        );
        assert!(q.survey.margins[0].abs() <= 1e-10 && q.distance_to(-1.0) <= 1e-8);
    }
    // The right one is where the doubling curve passes the grazing curve: one row, both curves.
    assert!(k.codim2.iter().any(|p| p.kind == Codim2Kind::PeriodDoublingGrazing && p.curves.len() == 2));
}

/// The linear gear's orbit by fixed-step RK4 (an integration independent of the engine's two
/// methods): `x'' + (2ζ/ω) x' + k(τ) x / ω² = (B0 + B1 cos τ) / ω²` with `k = k_max` on
/// `[0, 0.6·2π)` and `k_min` on the rest, the steps landing on the switch. The orbit is
/// `x = x_0 + B1·x_1` (`x_0` the response to `B0`, `x_1` to `cos τ`), each periodic part from
/// its monodromy matrix and its response from rest.
struct LinearOrbit {
    omega: f64,
    /// The periodic initial states of `x_0` and `x_1`.
    y0: [[f64; 2]; 2],
}

const RK_STEPS: usize = 20_000;

impl LinearOrbit {
    fn rhs(omega: f64, k: f64, t: f64, y: [f64; 2], force: [f64; 2]) -> [f64; 2] {
        let zeta = 0.08;
        let f = force[0] + force[1] * t.cos();
        [y[1], (f - 2.0 * zeta * omega * y[1] - k * y[0]) / (omega * omega)]
    }

    /// One RK4 step of `h` from `(t, y)` inside one stiffness phase, the one its middle is in
    /// (the stiffness at a step's end is its phase's, not the next one's).
    fn rk4(omega: f64, t: f64, y: [f64; 2], h: f64, force: [f64; 2]) -> [f64; 2] {
        let k = if (t + 0.5 * h).rem_euclid(TAU) < 0.6 * TAU { 1.0 } else { 0.5 };
        let f = |t: f64, y: [f64; 2]| Self::rhs(omega, k, t, y, force);
        let add = |y: [f64; 2], k: [f64; 2], c: f64| [y[0] + c * k[0], y[1] + c * k[1]];
        let k1 = f(t, y);
        let k2 = f(t + h / 2.0, add(y, k1, h / 2.0));
        let k3 = f(t + h / 2.0, add(y, k2, h / 2.0));
        let k4 = f(t + h, add(y, k3, h));
        [
            y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ]
    }

    /// The states at the grid times `0, h, …` over one period (both phases split evenly).
    fn grid() -> Vec<f64> {
        let n_hi = (RK_STEPS as f64 * 0.6) as usize;
        let n_lo = RK_STEPS - n_hi;
        let mut t: Vec<f64> = (0..n_hi).map(|i| 0.6 * TAU * i as f64 / n_hi as f64).collect();
        t.extend((0..=n_lo).map(|i| 0.6 * TAU + 0.4 * TAU * i as f64 / n_lo as f64));
        t
    }

    fn path(omega: f64, y: [f64; 2], force: [f64; 2]) -> Vec<[f64; 2]> {
        let g = Self::grid();
        let mut out = vec![y];
        for w in g.windows(2) {
            let last = *out.last().unwrap();
            out.push(Self::rk4(omega, w[0], last, w[1] - w[0], force));
        }
        out
    }

    fn new(omega: f64) -> Self {
        let zero = [0.0, 0.0];
        let c0 = Self::path(omega, [1.0, 0.0], zero).pop().unwrap();
        let c1 = Self::path(omega, [0.0, 1.0], zero).pop().unwrap();
        let m = [[c0[0], c1[0]], [c0[1], c1[1]]];
        let y0 = [[1.0, 0.0], [0.0, 1.0]].map(|force| {
            let p = Self::path(omega, zero, force).pop().unwrap();
            // (I − M) y = p
            let a = [[1.0 - m[0][0], -m[0][1]], [-m[1][0], 1.0 - m[1][1]]];
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            [(p[0] * a[1][1] - a[0][1] * p[1]) / det, (a[0][0] * p[1] - a[1][0] * p[0]) / det]
        });
        LinearOrbit { omega, y0 }
    }

    /// The `B1` at which the orbit's minimum of `x` touches `x = 0` (at `B0 = 1`): the least
    /// of `−x_0/x_1` where `x_1 < 0`, from the grid and then by golden section on single RK4
    /// steps from the grid point before.
    fn grazing_b1(&self) -> f64 {
        let g = Self::grid();
        let p0 = Self::path(self.omega, self.y0[0], [1.0, 0.0]);
        let p1 = Self::path(self.omega, self.y0[1], [0.0, 1.0]);
        let ratio = |i: usize, tau: f64| {
            let (a, b) = if tau == g[i] {
                (p0[i], p1[i])
            } else {
                (
                    Self::rk4(self.omega, g[i], p0[i], tau - g[i], [1.0, 0.0]),
                    Self::rk4(self.omega, g[i], p1[i], tau - g[i], [0.0, 1.0]),
                )
            };
            if b[0] < 0.0 { -a[0] / b[0] } else { f64::INFINITY }
        };
        let i = (0..g.len() - 1).min_by(|&a, &b| ratio(a, g[a]).total_cmp(&ratio(b, g[b]))).unwrap();
        // The minimum lies within a grid step either side of node i: golden section on
        // [g[i-1], g[i+1]], each value from the node before it.
        let at = |tau: f64| {
            let j = if tau >= g[i] { i } else { i - 1 };
            ratio(j, tau)
        };
        let (mut a, mut b) = (g[i - 1], g[i + 1]);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (c, d) = (b - r * (b - a), a + r * (b - a));
            if at(c) < at(d) { b = d } else { a = c }
        }
        at(0.5 * (a + b))
    }
}

/// The ideal gear's period-1 orbit near its doubling (ω ∈ [1.8, 1.9] at B1 = 4), and its
/// doubling curve over B1 ∈ [1, 4.5].
const HILL_LINE: &str = r#"
name = "hill-line"
[model]
omega = 1.85
[continuation]
parameter = "model.omega"
range = [1.8, 1.9]
start = { x0 = 1.0, v0 = 0.0 }
switch = false
[continuation.curves]
parameter = "model.b1"
range = [1.0, 4.5]
kinds = ["period-doubling"]
"#;

/// Below the doubling–grazing corner the period-1 orbit stays in contact, so the doubling curve
/// goes on past the corner as the linear orbit's doubling: the Hill equation's vertical line
/// ω = 1.8262688115, down to the range's low bound, one curve with the corner inside it.
#[test]
fn the_period1_doubling_curve_goes_on_past_the_corner_as_the_hill_line() {
    let (_, k) = curves_of(HILL_LINE);
    let hill = linear_doubling(1.78, 1.86);
    assert!((hill - 1.8262688115).abs() < 1e-10, "the Hill equation's doubling at {hill}");
    assert_eq!(k.curves.len(), 1, "{:?}", k.curves.iter().map(|c| c.condition).collect::<Vec<_>>());
    let curve = &k.curves[0];
    let b1 = |p: &gearbif_continuation::curves::CurvePoint| p.u[3];
    let lowest = curve.points.iter().map(b1).fold(f64::INFINITY, f64::min);
    assert!(lowest <= 1.0 + 1e-12, "the doubling curve stops at B1 = {lowest}; ends {:?}", curve.ends);
    // The line at B1 = 1 and 2, each corrected on the curve's system from the segment that
    // brackets it.
    for level in [1.0, 2.0] {
        let w = curve
            .points
            .windows(2)
            .find(|w| (b1(&w[0]) - level) * (b1(&w[1]) - level) <= 0.0)
            .unwrap_or_else(|| panic!("no segment at B1 = {level}"));
        let f = if b1(&w[1]) == b1(&w[0]) { 0.0 } else { (level - b1(&w[0])) / (b1(&w[1]) - b1(&w[0])) };
        let guess: [f64; 4] = std::array::from_fn(|i| w[0].u[i] + f * (w[1].u[i] - w[0].u[i]));
        let q = k.plane.pinned(curve.condition, curve.period, guess, 3, level, w[0].tangent).unwrap();
        assert!((q.u[2] - hill).abs() <= 1e-9, "ω = {} at B1 = {level}, the Hill line at {hill}", q.u[2]);
        assert!(q.survey.x_min > 0.0, "the teeth separate at B1 = {level}");
    }
    // Every point below the corner is on the line.
    let corner = LinearOrbit::new(hill).grazing_b1();
    for p in curve.points.iter().filter(|p| b1(p) < corner - 1e-3) {
        assert!((p.u[2] - hill).abs() <= 1e-8, "ω = {} at B1 = {}", p.u[2], b1(p));
    }
    // The corner is one point inside the curve.
    let pdg: Vec<_> = k.codim2.iter().filter(|p| p.kind == Codim2Kind::PeriodDoublingGrazing).collect();
    assert_eq!(pdg.len(), 1, "{pdg:?}");
    let at = pdg[0].at;
    assert!(
        at > 0 && at < curve.points.len() - 1,
        "the corner is the curve's point {at} of {}",
        curve.points.len()
    );
    assert!(
        (pdg[0].point.u[2] - hill).abs() <= 1e-8 && (pdg[0].point.u[3] - corner).abs() <= 1e-7,
        "{:?} against ({hill}, {corner})",
        pdg[0].point.u
    );
}

/// The conditions of an independent codimension-two solve.
#[derive(Debug, Clone, Copy)]
enum Test {
    /// `det(M − I) = 0`.
    Fold,
    /// `det(M + I) = 0`.
    Flip,
    /// The extremum nearest edge `e` on it, from the side where the orbit does not cross.
    Margin(usize),
}

/// A 4×4 linear solve by Gaussian elimination with partial pivoting.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> [f64; 4] {
    for c in 0..4 {
        let p = (c..4).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..4 {
            let f = a[r][c] / a[c][c];
            let pivot = a[c];
            for (x, p) in a[r].iter_mut().zip(pivot).skip(c) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 4];
    for r in (0..4).rev() {
        let s: f64 = (r + 1..4).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// A codimension-two point solved for independently of the curves: Newton's iteration on the
/// fixed point of the `p`-fold strobe map and two conditions, every map by Dormand–Prince at
/// `rtol = atol = 1e-12` (the curves use the exact method), every derivative a one-sided
/// difference on the side where the orbit does not cross the edge (the smooth side; on the
/// other the multipliers carry the square root of the depth), each Newton step that would take
/// the orbit across halved back.
fn independent(
    plane: &gearbif_continuation::curves::Plane,
    p: usize,
    conds: [Test; 2],
    guess: [f64; 4],
) -> [f64; 4] {
    let mut plane = plane.clone();
    plane.problem.integrator = gearbif_model::Integrator::dopri5(1e-12, 1e-12);
    let eval = |u: [f64; 4]| -> ([f64; 4], bool) {
        let prob = plane.at(u[3]);
        let (fy, m) = prob.map([u[0], u[1]], u[2], p).unwrap();
        let sv = prob.survey([u[0], u[1]], u[2], p).unwrap();
        let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
        let value = |c: Test| match c {
            Test::Fold => 1.0 - tr + det,
            Test::Flip => 1.0 + tr + det,
            Test::Margin(e) => sv.margins[e] - 1e-12,
        };
        let smooth = conds.iter().all(|c| match c {
            Test::Margin(e) => sv.margins[*e] > 0.0,
            _ => true,
        });
        ([fy[0] - u[0], fy[1] - u[1], value(conds[0]), value(conds[1])], smooth)
    };
    let mut u = guess;
    for _ in 0..30 {
        let (r, _) = eval(u);
        let mut j = [[0.0; 4]; 4];
        for k in 0..4 {
            let h = 1e-7 * u[k].abs().max(1.0);
            let mut up = u;
            up[k] += h;
            let (mut rk, smooth) = eval(up);
            let mut hk = h;
            if !smooth {
                up[k] = u[k] - h;
                rk = eval(up).0;
                hk = -h;
            }
            for i in 0..4 {
                j[i][k] = (rk[i] - r[i]) / hk;
            }
        }
        let d = solve4(j, r.map(|x| -x));
        let mut f = 1.0;
        let mut next: [f64; 4] = std::array::from_fn(|k| u[k] + d[k]);
        while !eval(next).1 && f > 1e-9 {
            f *= 0.5;
            next = std::array::from_fn(|k| u[k] + f * d[k]);
        }
        let moved = (0..4).map(|k| (next[k] - u[k]).abs()).fold(0.0, f64::max);
        u = next;
        if moved < 1e-12 {
            break;
        }
    }
    u
}

/// The shipped job `continue2-period3` (the Fig. 4 orbit's curves over B1 ∈ [1, 6]).
fn period3_run() -> &'static (gearbif_continuation::Continuation, Curves) {
    static RUN: OnceLock<(gearbif_continuation::Continuation, Curves)> = OnceLock::new();
    RUN.get_or_init(|| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs/continue2-period3.toml");
        curves_of(&std::fs::read_to_string(path).unwrap())
    })
}

/// The codimension-two points of `continue2-period3`, (ω, B1) to ten digits (docs/continuation.md).
const PERIOD3_POINTS: [(Codim2Kind, f64, f64); 11] = [
    (Codim2Kind::Cusp, 1.4687760591, 3.4773527113),
    (Codim2Kind::FoldGrazing, 1.4710726762, 3.4940421588),
    (Codim2Kind::FoldGrazing, 1.4245667968, 3.2563973498),
    (Codim2Kind::FoldGrazing, 1.4402740577, 3.2232606358),
    (Codim2Kind::FoldGrazing, 1.4187772594, 3.3429139752),
    (Codim2Kind::FoldGrazing, 1.3738422686, 5.1169223600),
    (Codim2Kind::PeriodDoublingGrazing, 1.5093380468, 3.8508457793),
    (Codim2Kind::PeriodDoublingGrazing, 1.4296155058, 4.9735255109),
    (Codim2Kind::DoubleGrazing, 1.3758085708, 5.1113574124),
    (Codim2Kind::DegeneratePeriodDoubling, 1.5367719196, 4.4169297953),
    (Codim2Kind::DegeneratePeriodDoubling, 1.6799890169, 4.8191240318),
];

/// No two rows of one kind lie within 1e-6 of each other in both parameters.
fn assert_no_duplicates(k: &Curves) {
    for (i, p) in k.codim2.iter().enumerate() {
        for q in &k.codim2[i + 1..] {
            let close =
                (p.point.u[2] - q.point.u[2]).abs() < 1e-6 && (p.point.u[3] - q.point.u[3]).abs() < 1e-6;
            assert!(!(close && p.kind == q.kind), "{:?} twice: {:?} and {:?}", p.kind, p.point.u, q.point.u);
        }
    }
}

#[test]
fn no_codimension_two_point_is_listed_twice() {
    assert_no_duplicates(&default_run().1);
    assert_no_duplicates(&period3_run().1);
}

/// Each codimension-two point of `continue2-period3` is found once, within 1e-7 of its pinned
/// value in both parameters; the ones on a grazing (fold-, doubling- and double grazing) also
/// within 1e-7 of the independent solve on the side where the orbit does not cross the edge
/// (Dormand–Prince at 1e-12, one-sided differences). Before they were located from the
/// crossing side the fold-grazing at (1.4710727, 3.4940422) was listed twice, 1.4e-6 apart.
#[test]
fn the_period3_codimension_two_points_are_each_found_once_where_an_independent_solve_puts_them() {
    let (_, k) = period3_run();
    for (kind, omega, b1) in PERIOD3_POINTS {
        let near: Vec<_> = k
            .codim2
            .iter()
            .filter(|p| {
                p.kind == kind && (p.point.u[2] - omega).abs() < 1e-5 && (p.point.u[3] - b1).abs() < 1e-5
            })
            .collect();
        assert_eq!(
            near.len(),
            1,
            "{kind:?} near ({omega}, {b1}): {:?}",
            near.iter().map(|p| p.point.u).collect::<Vec<_>>()
        );
        let q = &near[0].point;
        assert!(
            (q.u[2] - omega).abs() <= 1e-7 && (q.u[3] - b1).abs() <= 1e-7,
            "{kind:?} at {:?}, pinned at ({omega}, {b1})",
            q.u
        );
        let m = q.survey.margins;
        let edge = if m[0].abs() <= m[1].abs() { 0 } else { 1 };
        let conds = match kind {
            Codim2Kind::FoldGrazing => [Test::Fold, Test::Margin(edge)],
            Codim2Kind::PeriodDoublingGrazing => [Test::Flip, Test::Margin(edge)],
            Codim2Kind::DoubleGrazing => [Test::Margin(0), Test::Margin(1)],
            _ => continue,
        };
        let u = independent(&k.plane, q.period, conds, q.u);
        assert!(
            (u[2] - q.u[2]).abs() <= 1e-7 && (u[3] - q.u[3]).abs() <= 1e-7,
            "{kind:?} at {:?}, the independent solve at {u:?}",
            q.u
        );
    }
}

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
use support::{LINEAR_DOUBLING, curves_of, job};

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

type M2 = [[f64; 2]; 2];

fn mul(a: M2, b: M2) -> M2 {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}

/// The transition matrix over `h` of `x'' + c x' + kk x = 0` (underdamped).
fn phi(kk: f64, c: f64, h: f64) -> M2 {
    let w = (kk - c * c / 4.0).sqrt();
    let (e, cs, sn) = ((-c * h / 2.0).exp(), (w * h).cos(), (w * h).sin() / w);
    [[e * (cs + sn * c / 2.0), e * sn], [-e * kk * sn, e * (cs - sn * c / 2.0)]]
}

/// `det(M + I)` of the linear gear (teeth in contact throughout) at ω: `M` is the product of
/// the high phase's exponential (`k_max` for `d·2π`) and the low phase's (`k_min`).
fn linear_flip(omega: f64) -> f64 {
    let (zeta, duty, k_max, k_min) = (0.08, 0.6, 1.0, 0.5);
    let c = 2.0 * zeta / omega;
    let m =
        mul(phi(k_min / (omega * omega), c, (1.0 - duty) * TAU), phi(k_max / (omega * omega), c, duty * TAU));
    (m[0][0] + 1.0) * (m[1][1] + 1.0) - m[0][1] * m[1][0]
}

/// The ω in `[a, b]` where `linear_flip` vanishes, by bisection.
fn linear_doubling(mut a: f64, mut b: f64) -> f64 {
    let fa = linear_flip(a);
    assert!(fa * linear_flip(b) < 0.0);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (linear_flip(m) > 0.0) == (fa > 0.0) { a = m } else { b = m }
    }
    0.5 * (a + b)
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
/// touches `x = 0` from the contact side: it is the linear gear's orbit, so its monodromy matrix
/// is the closed-form product of the two stiffness phases' exponentials, and the
/// `period-doubling-grazing` points lie on the edges of the Hill equation's instability tongue.
#[test]
fn the_doubling_grazing_points_are_on_the_linear_tongue() {
    let text = period1(0.01, 0.05).replace("range = [3.5, 4.5]", "range = [2.0, 4.5]");
    let (_, k) = curves_of(&text);
    let pdg: Vec<_> = k.codim2.iter().filter(|p| p.kind == Codim2Kind::PeriodDoublingGrazing).collect();
    assert!(!pdg.is_empty(), "{:?}", k.codim2.iter().map(|p| p.kind).collect::<Vec<_>>());
    let edges = [linear_doubling(1.7, 1.78), linear_doubling(1.78, 1.86)];
    for p in pdg {
        let omega = p.point.u[2];
        let off = edges.iter().map(|e| (e - omega).abs()).fold(f64::INFINITY, f64::min);
        assert!(off <= 1e-6, "a doubling-grazing at ω = {omega}, {off:e} from the tongue's edges {edges:?}");
        assert!(p.point.survey.margins[0].abs() <= 1e-10 && p.point.distance_to(-1.0) <= 1e-8);
    }
    // The doubling curve itself ends there, and the two finds are one point.
    assert!(k.codim2.iter().any(|p| p.kind == Codim2Kind::PeriodDoublingGrazing && p.curves.len() == 2));
}

//! The criticality of the period doublings along the doubling curves (the flip coefficient
//! `c` of the normal form `η ↦ −η + c η³`) and the degenerate period doublings where it
//! changes sign, checked against oracles:
//! - the sign agrees with the branch of doubled period that the one-parameter continuation
//!   switches to: at a fixed second parameter on either side of a located degenerate doubling,
//!   for `c > 0` the doubled orbit lies where the `p`-orbit is unstable and is stable, for
//!   `c < 0` it lies where the `p`-orbit is stable and is unstable;
//! - the coefficient and the located point are properties of the map, not of the difference
//!   step: two steps agree;
//! - the linear gear (the teeth never separate) has an affine strobe map, whose `c` vanishes.

use gearbif_continuation::curves::criticality::{self, Flip, flip_coefficient};
use gearbif_continuation::{Codim2Kind, Condition, Continuation, Curves, continue_curves, continue_job};
use std::path::Path;
use std::sync::OnceLock;

mod support;
use support::{LINEAR_DOUBLING, job};

/// The shipped `jobs/continue2-period3.toml`: the Fig. 4 orbit's curves in (ω, B1).
fn period3() -> &'static (String, Continuation, Curves) {
    static RUN: OnceLock<(String, Continuation, Curves)> = OnceLock::new();
    RUN.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs/continue2-period3.toml");
        let text = std::fs::read_to_string(path).unwrap();
        let j = job(&text);
        let c = continue_job(&j).unwrap();
        let k = continue_curves(&j, &c).unwrap().expect("the job has curves");
        (text, c, k)
    })
}

fn coefficient(k: &Curves, p: &gearbif_continuation::curves::CurvePoint, step: f64) -> Flip {
    flip_coefficient(&k.plane, p, step).expect("a coefficient away from the grazings")
}

/// The Fig. 4 orbit's doubling curves change criticality: at least one degenerate period
/// doubling is located, on a doubling curve, at its conditions, with the coefficient's sign
/// changing across it and the coefficient there vanishing against its neighbours'.
#[test]
fn the_period3_doubling_curves_have_degenerate_doublings() {
    let (_, _, k) = period3();
    let dpd: Vec<_> = k.codim2.iter().filter(|p| p.kind == Codim2Kind::DegeneratePeriodDoubling).collect();
    assert!(!dpd.is_empty(), "{:?}", k.codim2.iter().map(|p| (p.kind, p.point.u)).collect::<Vec<_>>());
    for d in &dpd {
        let curve = &k.curves[d.curves[0] as usize];
        assert_eq!(curve.condition, Condition::PeriodDoubling);
        assert_eq!(curve.flip.len(), curve.points.len());
        let p = &curve.points[d.at];
        assert_eq!(p.u, d.point.u, "the row names its curve point");
        assert!(p.distance_to(-1.0) <= 1e-8, "{:?}", p.multipliers);
        let (before, after) = (curve.flip[d.at - 1].unwrap(), curve.flip[d.at + 1].unwrap());
        assert!(before * after < 0.0, "{before} and {after} either side of {:?}", p.u);
        let here = coefficient(k, p, criticality::FLIP_STEP).coefficient;
        assert!(
            here.abs() < 1e-4 * before.abs().min(after.abs()),
            "c = {here} at the point, {before}, {after}"
        );
        let (from, to) = if before > 0.0 { ("super", "sub") } else { ("sub", "super") };
        assert!(d.detail.contains(&format!("from {from}critical to {to}critical")), "{}", d.detail);
    }
}

/// The coefficient is a property of the map: at every doubling-curve point where it is
/// trusted, a step three times smaller gives it within the error estimates, and to 1e-5
/// (relative) where the extrapolations converged; the located
/// degenerate doublings move by less than 1e-6 in both parameters.
#[test]
fn the_coefficient_does_not_depend_on_the_difference_step() {
    let (_, _, k) = period3();
    let (mut compared, mut converged) = (0, 0);
    for curve in k.curves.iter().filter(|c| c.condition == Condition::PeriodDoubling) {
        for (p, c) in curve.points.iter().zip(&curve.flip) {
            let Some(c) = c else { continue };
            let a = coefficient(k, p, criticality::FLIP_STEP);
            assert_eq!(a.coefficient, *c);
            if a.sign(criticality::scale(p)).is_none() {
                continue;
            }
            let b = coefficient(k, p, criticality::FLIP_STEP / 3.0);
            let off = (a.coefficient - b.coefficient).abs();
            assert!(
                off <= 1e-6 * a.coefficient.abs() + 2.0 * (a.error + b.error),
                "{:?}: {a:?} against {b:?}",
                p.u
            );
            if a.error <= criticality::CONVERGED * a.coefficient.abs() {
                assert!(off <= 1e-5 * a.coefficient.abs(), "{:?}: {a:?} against {b:?}", p.u);
                converged += 1;
            }
            compared += 1;
        }
    }
    assert!(compared > 40 && converged > 40, "{compared} points compared, {converged} converged");
    for d in k.codim2.iter().filter(|p| p.kind == Codim2Kind::DegeneratePeriodDoubling) {
        let curve = &k.curves[d.curves[0] as usize];
        let (a, b) = (&curve.points[d.at - 1], &curve.points[d.at + 1]);
        let (q, _, _) = criticality::locate(&k.plane, a, b, criticality::FLIP_STEP / 3.0).unwrap();
        for i in 2..4 {
            assert!((q.u[i] - d.point.u[i]).abs() < 1e-6, "{:?} against {:?}", q.u, d.point.u);
        }
    }
}

/// The doubling on the curve at `b1`, its coefficient, and the one-parameter continuation in
/// ω through it with branch switching: `(ω of the doubling, c, continuation)`.
fn doubling_at(text: &str, k: &Curves, curve: usize, b1: f64) -> (f64, f64, Continuation) {
    let c = &k.curves[curve];
    let near = c.points.iter().min_by(|a, b| (a.u[3] - b1).abs().total_cmp(&(b.u[3] - b1).abs())).unwrap();
    let pd = k.plane.pinned(Condition::PeriodDoubling, c.period, near.u, 3, b1, near.tangent).unwrap();
    let flip = coefficient(k, &pd, criticality::FLIP_STEP);
    assert!(flip.sign(criticality::scale(&pd)).is_some(), "{flip:?}");
    // From the doubling's orbit just off it, over a small window around it.
    let omega = pd.u[2];
    let text = text
        .replace("omega = 1.5\n", &format!("omega = {:.17e}\n", omega + 2e-3))
        .replace("b1 = 4.0\n", &format!("b1 = {b1:.17e}\n"))
        .replace("range = [1.0, 2.5]", &format!("range = [{}, {}]", omega - 0.02, omega + 0.02))
        .replace(
            "start = { x0 = -9.0, v0 = 1.0 }",
            &format!("start = {{ orbit = [[{:.17e}, {:.17e}]], period = 3 }}", pd.u[0], pd.u[1]),
        )
        .replace("switch = false", "switch = true\nmax_period = 6")
        .replace("step = 0.01", "step = 0.002");
    let text = text.split("[continuation.curves]").next().unwrap().to_string();
    let run = continue_job(&job(&text)).unwrap();
    (omega, flip.coefficient, run)
}

/// At B1 either side of a degenerate doubling the doubled branch that the one-parameter run
/// switches to lies on the side of the doubling that the coefficient's sign says, with the
/// stability it says. (Next to a grazing the doubled orbits leave the smooth map's
/// neighbourhood within a tiny distance of the doubling: the check is made at the degenerate
/// doubling farthest from the grazings.)
#[test]
fn the_sign_of_the_coefficient_is_the_side_of_the_doubled_branch() {
    let (text, _, k) = period3();
    // The normal form holds while the doubled orbit stays off the grazings: the degenerate
    // doubling farthest from one, where its doubled orbits are widest.
    let off_edges = |p: &gearbif_continuation::curves::CurvePoint| {
        p.survey.margins.iter().map(|m| m.abs()).fold(f64::INFINITY, f64::min)
    };
    let d = k
        .codim2
        .iter()
        .filter(|p| p.kind == Codim2Kind::DegeneratePeriodDoubling)
        .max_by(|a, b| off_edges(&a.point).total_cmp(&off_edges(&b.point)))
        .expect("a degenerate doubling");
    assert!(off_edges(&d.point) > 1.0, "{:?}", d.point.survey.margins);
    let b1 = d.point.u[3];
    let mut signs = Vec::new();
    for offset in [-0.05, 0.05] {
        let (omega, c, run) = doubling_at(text, k, d.curves[0] as usize, b1 + offset);
        signs.push(c > 0.0);
        // The side of the doubling where the period-3 orbit is unstable, from its neighbours
        // on the branch.
        let sp = run
            .special
            .iter()
            .find(|s| s.kind == "period-doubling" && s.branch == 0)
            .unwrap_or_else(|| panic!("no doubling at B1 = {}: {:?}", b1 + offset, run.special_keys()));
        let parent = &run.branches[0];
        assert!((parent.points[sp.point].lambda - omega).abs() < 1e-7);
        let sides: Vec<(f64, bool)> = [sp.point - 1, sp.point + 1]
            .iter()
            .map(|&i| &parent.points[i])
            .map(|q| ((q.lambda - omega).signum(), q.stable()))
            .collect();
        assert!(sides[0].0 != sides[1].0 && sides[0].1 != sides[1].1, "{sides:?}");
        let unstable = if sides[0].1 { sides[1].0 } else { sides[0].0 };
        let near = |l: f64| (l - omega).abs() > 1e-6 && (l - omega).abs() < 4e-3;
        let child = run
            .branches
            .iter()
            .find(|b| b.period == 6 && b.parent == Some(0) && (b.points[0].lambda - omega).abs() < 1e-7)
            .unwrap_or_else(|| panic!("no doubled branch at ω = {omega}: {:?}", run.special_keys()));
        // Its stretch from the doubling to its first fold (near a degenerate doubling the
        // subcritical branch turns back at a fold of the doubled orbit, and is stable beyond).
        let fold = child.points[1].fold_test().signum();
        let close: Vec<_> = child.points[1..]
            .iter()
            .take_while(|q| q.fold_test().signum() == fold)
            .filter(|q| near(q.lambda))
            .collect();
        assert!(
            !close.is_empty(),
            "the doubled branch at B1 = {} has no point near the doubling",
            b1 + offset
        );
        for q in close {
            let side = (q.lambda - omega).signum();
            if c > 0.0 {
                assert!(
                    side == unstable && q.stable(),
                    "c = {c}: a doubled orbit at ω − ω_pd = {:e}, stable {}",
                    q.lambda - omega,
                    q.stable()
                );
            } else {
                assert!(
                    side != unstable && !q.stable(),
                    "c = {c}: a doubled orbit at ω − ω_pd = {:e}, stable {}",
                    q.lambda - omega,
                    q.stable()
                );
            }
        }
    }
    assert_ne!(signs[0], signs[1], "the criticality differs either side");
}

/// Under a large static load the teeth never separate: the strobe map is affine, its
/// derivatives of second and third order vanish, and so does the coefficient; no degenerate
/// doubling is reported on such a curve.
#[test]
fn the_linear_gears_doublings_have_a_vanishing_coefficient() {
    let j = job(LINEAR_DOUBLING);
    let c = continue_job(&j).unwrap();
    let k = continue_curves(&j, &c).unwrap().unwrap();
    assert!(!k.curves.is_empty());
    for curve in &k.curves {
        for (p, f) in curve.points.iter().zip(&curve.flip) {
            let f = f.expect("a coefficient on every point of the linear gear's curve");
            let s = criticality::scale(p);
            assert!(f.abs() * s * s < criticality::NEGLIGIBLE, "c = {f} at {:?}", p.u);
        }
    }
    assert!(k.codim2.iter().all(|p| p.kind != Codim2Kind::DegeneratePeriodDoubling));
}

/// The degenerate doublings do not depend on the continuation's step settings: with smaller
/// steps the curves are walked on other points, and the same points are located, to 1e-6 in
/// both parameters, with the same change of criticality.
#[test]
fn the_degenerate_doublings_do_not_depend_on_the_step_settings() {
    let (text, _, k) = period3();
    let finer = text.replace("step = 0.01\nmax_step = 0.05", "step = 0.004\nmax_step = 0.02");
    assert_ne!(&finer, text);
    let j = job(&finer);
    let c = continue_job(&j).unwrap();
    let fine = continue_curves(&j, &c).unwrap().unwrap();
    let dpd = |k: &Curves| -> Vec<_> {
        k.codim2.iter().filter(|p| p.kind == Codim2Kind::DegeneratePeriodDoubling).cloned().collect()
    };
    let (a, b) = (dpd(k), dpd(&fine));
    assert!(!a.is_empty());
    assert_eq!(a.len(), b.len());
    for p in &a {
        let q = b.iter().find(|q| (2..4).all(|i| (q.point.u[i] - p.point.u[i]).abs() < 1e-6)).unwrap_or_else(
            || {
                panic!(
                    "{:?} not found with finer steps: {:?}",
                    p.point.u,
                    b.iter().map(|q| q.point.u).collect::<Vec<_>>()
                )
            },
        );
        assert_eq!(p.detail.split(" (").next(), q.detail.split(" (").next());
    }
}

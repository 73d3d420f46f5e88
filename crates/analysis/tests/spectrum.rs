//! Lyapunov spectra and Floquet multipliers against exact results: Liouville's sum rule on
//! regular and chaotic trajectories, the closed forms of a forced linear oscillator (underdamped,
//! whose exponents are equal, and overdamped, whose exponents and real multipliers differ), the
//! consistency of QR exponents with the multipliers of a refined periodic orbit, and the chaotic
//! λ_max against an independent two-trajectory estimate.

use gearbif_analysis::tangent::run_tangent;
use gearbif_analysis::{Label, Thresholds, exponents, label, refine_orbit};
use gearbif_model::{ModelParams, RunSpec, Sample, StiffnessParams, simulate};
use gearbif_ode::Options;
use std::f64::consts::TAU;
use std::ops::ControlFlow;

struct Run {
    points: Vec<[f64; 2]>,
    logs: Vec<[f64; 2]>,
    last_n: u64,
}

fn run(p: &ModelParams, x0: f64, v0: f64, transient: u64, record: u64, tol: f64) -> Run {
    let spec = RunSpec { x0, v0, transient, record, section_phase: 0.0, escape: 1e6 };
    let mut r = Run { points: vec![], logs: vec![], last_n: 0 };
    let end = run_tangent(p, 0, &spec, Options::with_tolerances(tol, tol), |q| {
        if q.n > transient {
            r.points.push([q.x, q.v]);
            r.logs.push(q.log_stretch);
            r.last_n = q.n;
        }
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    r
}

#[test]
fn exponents_sum_to_minus_two_zeta_over_omega_on_both_attractors() {
    let p = ModelParams::default();
    let trace = -2.0 * p.zeta / p.omega;
    for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0)] {
        let r = run(&p, x0, v0, 100, 400, 1e-9);
        let [l1, l2] = exponents(&r.logs).unwrap();
        assert!((l1 + l2 - trace).abs() < 1e-6, "[{x0}, {v0}]: λ1 + λ2 = {} vs {trace}", l1 + l2);
        // Period by period, too.
        for l in &r.logs {
            assert!(((l[0] + l[1]) / TAU - trace).abs() < 1e-6);
        }
    }
}

#[test]
fn the_ideal_gear_is_periodic_from_one_side_and_chaotic_from_the_other() {
    let p = ModelParams::default();
    let th = Thresholds::default();
    let regular = run(&p, -9.0, 1.0, 300, 600, 1e-8);
    let [l1, _] = exponents(&regular.logs).unwrap();
    assert_eq!(label(&regular.points, Some(&regular.logs), &th), (Label::Periodic, Some(3)));
    assert!(l1 < -0.01, "a stable orbit contracts: λ_max = {l1}");

    let chaotic = run(&p, -9.0, -1.0, 300, 600, 1e-8);
    let [c1, c2] = exponents(&chaotic.logs).unwrap();
    assert_eq!(label(&chaotic.points, Some(&chaotic.logs), &th), (Label::Chaotic, None));
    // λ_max against Benettin's two-trajectory estimate along the same 600 periods: a neighbour
    // 1e-8 away, followed one period at a time and pulled back to 1e-8 along the separation.
    let b = two_trajectory_lyapunov(&p, &chaotic.points, 1e-8);
    assert!(c1 > 0.02 && (c1 - b).abs() < 3e-3, "λ_max = {c1} from QR, {b} from two trajectories");
    assert!((c2 - (-2.0 * p.zeta / p.omega - c1)).abs() < 1e-6, "λ_min = {c2}");
}

/// The strobe map's fixed point through the last point of `r`, by Newton shooting.
fn fixed_point(p: &ModelParams, r: &Run) -> gearbif_analysis::Orbit {
    let guess = *r.points.last().unwrap();
    refine_orbit(p, 0, 0.0, r.last_n, 1, guess, Options::with_tolerances(1e-12, 1e-12)).unwrap()
}

/// One strobe period of the ideal gear (2π-periodic, so every period may start at τ = 0).
fn one_period(p: &ModelParams, y: [f64; 2]) -> [f64; 2] {
    let spec = RunSpec { x0: y[0], v0: y[1], transient: 0, record: 1, section_phase: 0.0, escape: 1e6 };
    let mut out = y;
    simulate::<2, _>(p, 0, &spec, &Options::with_tolerances(1e-11, 1e-11), &mut |s: Sample<2>| {
        out = s.y;
        ControlFlow::Continue(())
    });
    out
}

/// The largest Lyapunov exponent per unit τ by two nearby trajectories (Benettin et al. 1976),
/// without the tangent dynamics: the mean log growth of a separation `d0`, renormalised every
/// period. The first strobe point is `y0`, the first step `y0 → F(y0)`.
fn two_trajectory_lyapunov(p: &ModelParams, path: &[[f64; 2]], d0: f64) -> f64 {
    // Each period starts from the tangent run's own strobe point, so that both estimates follow
    // one path (an independent integration of a chaotic path parts from it within a few hundred
    // periods, and its finite-time exponent differs by its sampling error).
    let mut sep = [1.0, 0.0];
    let mut sum = 0.0;
    let periods = path.len() - 1;
    for y0 in &path[..periods] {
        let y = one_period(p, *y0);
        let z = one_period(p, [y0[0] + d0 * sep[0], y0[1] + d0 * sep[1]]);
        let (dx, dv) = (z[0] - y[0], z[1] - y[1]);
        let d = dx.hypot(dv);
        sum += (d / d0).ln();
        sep = [dx / d, dv / d];
    }
    sum / (periods as f64 * TAU)
}

#[test]
fn an_overdamped_oscillator_has_two_different_exponents_and_real_multipliers() {
    // A soft constant stiffness, k = 0.002, with the teeth held in contact: x'' + c x' + w0² x
    // = b0 + b1 cos τ with w0² < c²/4, so A = [[0, 1], [−w0², −c]] has the real eigenvalues
    // r± = −c/2 ± √(c²/4 − w0²). The exponents are r+ and r−, not their mean, and the strobe
    // map's multipliers are the real exp(2π r±): this splits λ_max from λ_min, which the
    // complex pair of an underdamped orbit cannot.
    let k = 0.002;
    let p = ModelParams {
        stiffness: StiffnessParams { k_max: k, k_min: k, ..Default::default() },
        ..Default::default()
    };
    let c = 2.0 * p.zeta / p.omega;
    let w0sq = k / (p.omega * p.omega);
    let root = (c * c / 4.0 - w0sq).sqrt();
    let (rp, rm) = (-c / 2.0 + root, -c / 2.0 - root);
    let x_static = p.b0 / (p.omega * p.omega) / w0sq; // 500: far from the backlash edges
    let r = run(&p, x_static, 0.0, 400, 300, 1e-10);
    let [l1, l2] = exponents(&r.logs).unwrap();
    assert!(rp - rm > 0.08, "the two rates differ: {rp} {rm}");
    assert!((l1 - rp).abs() < 2e-3 && (l2 - rm).abs() < 2e-3, "({l1}, {l2}) vs ({rp}, {rm})");
    assert_eq!(label(&r.points, Some(&r.logs), &Thresholds::default()), (Label::Periodic, Some(1)));
    let orbit = fixed_point(&p, &r);
    assert!(orbit.refined);
    let want = [(rp * TAU).exp(), (rm * TAU).exp()];
    for (i, (re, im)) in orbit.multipliers.into_iter().enumerate() {
        assert!(im.abs() < 1e-12, "a real multiplier: {re} + {im}i");
        assert!((re / want[i] - 1.0).abs() < 1e-8, "μ{i} = {re} vs exp(2π r) = {}", want[i]);
    }
    let [f1, f2] = orbit.lyapunov_from_multipliers();
    assert!((f1 - rp).abs() < 1e-9 && (f2 - rm).abs() < 1e-9);
}

#[test]
fn the_refined_orbit_is_stable_and_its_multipliers_match_the_qr_exponents() {
    let p = ModelParams::default();
    let r = run(&p, -9.0, 1.0, 300, 300, 1e-9);
    let guess = *r.points.last().unwrap();
    let orbit = refine_orbit(&p, 0, 0.0, r.last_n, 3, guess, Options::with_tolerances(1e-12, 1e-12)).unwrap();
    assert!(orbit.refined, "Newton converged: residual {:e}", orbit.residual);
    assert!(orbit.residual < 1e-10);
    assert!(orbit.is_stable(), "multipliers {:?}", orbit.multipliers);
    // Newton's fixed point is the attractor the trajectory converged to.
    assert!(orbit.points.iter().any(|q| (q[0] - guess[0]).abs() < 1e-6 && (q[1] - guess[1]).abs() < 1e-6));
    // The product of the multipliers is det M = exp(−2ζ/ω · 3 · 2π) (Liouville).
    let (m0, m1) = (orbit.multipliers[0], orbit.multipliers[1]);
    let det = m0.0 * m1.0 - m0.1 * m1.1;
    let want = (-2.0 * p.zeta / p.omega * 3.0 * TAU).exp();
    assert!((det / want - 1.0).abs() < 1e-7, "det {det} vs {want}");
    // The QR exponents converge to the logs of the multipliers' moduli per unit τ.
    let [q1, q2] = exponents(&r.logs).unwrap();
    let [f1, f2] = orbit.lyapunov_from_multipliers();
    assert!((q1 - f1).abs() < 2e-3 && (q2 - f2).abs() < 2e-3, "QR ({q1}, {q2}) vs Floquet ({f1}, {f2})");
}

#[test]
fn forced_linear_oscillator_matches_its_closed_forms() {
    // Constant stiffness and a large static load keep the teeth in contact: the motion is that of
    // x'' + c x' + w0² x = b0 + b1 cos τ, whose tangent flow is exp(Aτ), A = [[0, 1], [−w0², −c]].
    let k = 0.8;
    let p = ModelParams {
        b0: 20.0,
        stiffness: StiffnessParams { k_max: k, k_min: k, ..Default::default() },
        ..Default::default()
    };
    let c = 2.0 * p.zeta / p.omega;
    let w0sq = k / (p.omega * p.omega);
    let wd = (w0sq - c * c / 4.0).sqrt();

    // Both exponents are the real part of A's eigenvalues, −c/2.
    let r = run(&p, 18.0, 0.0, 10, 400, 1e-10);
    let [l1, l2] = exponents(&r.logs).unwrap();
    assert!((l1 + c / 2.0).abs() < 2e-3 && (l2 + c / 2.0).abs() < 2e-3, "({l1}, {l2}) vs {}", -c / 2.0);
    assert!((l1 + l2 + c).abs() < 1e-9);

    // The periodic response is a fixed point of the strobe map, with multipliers exp((−c/2 ± i wd)·2π).
    assert_eq!(label(&r.points, Some(&r.logs), &Thresholds::default()), (Label::Periodic, Some(1)));
    let orbit = fixed_point(&p, &r);
    let modulus = (-c / 2.0 * TAU).exp();
    let angle = (wd * TAU).rem_euclid(TAU);
    for (re, im) in orbit.multipliers {
        assert!((re.hypot(im) - modulus).abs() < 1e-9, "|μ| = {} vs {modulus}", re.hypot(im));
        let a = im.atan2(re).rem_euclid(TAU);
        assert!((a - angle).abs() < 1e-8 || (a - (TAU - angle)).abs() < 1e-8, "arg μ = {a} vs ±{angle}");
    }
    // And the fixed point is the closed-form periodic solution at τ = 2πn.
    let d = w0sq - 1.0;
    let b1 = p.b1 / (p.omega * p.omega);
    let det = d * d + c * c;
    let (a, b) = (b1 * d / det, b1 * c / det);
    let x_star = 20.0 / (p.omega * p.omega) / w0sq + a;
    let v_star = b;
    assert!((orbit.points[0][0] - x_star).abs() < 1e-9 && (orbit.points[0][1] - v_star).abs() < 1e-9);
}

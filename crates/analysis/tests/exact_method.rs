//! The analysis on the exact method: the tangent map is the product of the pieces' closed-form
//! transition matrices, so Liouville's formula holds to round-off, Newton shooting converges,
//! and the spectrum and multipliers agree with Dormand–Prince's.

use gearbif_analysis::periodic::flow_map;
use gearbif_analysis::tangent::run_tangent;
use gearbif_analysis::{exponents, refine_orbit};
use gearbif_model::{Integrator, ModelParams, RunSpec, StiffnessParams};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

fn spectrum(p: &ModelParams, x0: f64, v0: f64, integ: &Integrator) -> ([f64; 2], Vec<[f64; 2]>) {
    let spec = RunSpec { x0, v0, transient: 0, record: 300, section_phase: 0.0, escape: 1e6 };
    let mut logs = Vec::new();
    let end = run_tangent(p, 7, &spec, integ, |q| {
        logs.push(q.log_stretch);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    (exponents(&logs).unwrap(), logs)
}

#[test]
fn exponents_sum_to_minus_two_zeta_over_omega_to_1e_12() {
    let noisy = ModelParams {
        stiffness: StiffnessParams { sigma_k: 0.3, sigma_delta_rel: Some(0.2), ..StiffnessParams::default() },
        ..ModelParams::default()
    };
    for (p, x0, v0) in
        [(ModelParams::default(), -9.0, 1.0), (ModelParams::default(), -9.0, -1.0), (noisy, -9.0, -1.0)]
    {
        let trace = -2.0 * p.zeta / p.omega;
        let ([l1, l2], logs) = spectrum(&p, x0, v0, &Integrator::exact());
        assert!((l1 + l2 - trace).abs() < 1e-12, "[{x0}, {v0}]: λ1 + λ2 − trace = {:e}", l1 + l2 - trace);
        for l in &logs {
            assert!(((l[0] + l[1]) / TAU - trace).abs() < 1e-12, "one period");
        }
    }
}

#[test]
fn the_spectrum_agrees_with_dopri5() {
    let p = ModelParams::default();
    let (exact, _) = spectrum(&p, -9.0, 1.0, &Integrator::exact());
    let (dopri, _) = spectrum(&p, -9.0, 1.0, &Integrator::dopri5(1e-11, 1e-11));
    for i in 0..2 {
        assert!((exact[i] - dopri[i]).abs() < 1e-7, "λ{}: {} vs {}", i + 1, exact[i], dopri[i]);
    }
}

#[test]
fn the_monodromy_matrix_has_liouvilles_determinant_to_1e_12() {
    // The period-3 orbit of Fig. 4, refined by Newton shooting on the exact method.
    let p = ModelParams::default();
    let c = 2.0 * p.zeta / p.omega;
    let orbit = refine_orbit(&p, 0, 0.0, 300, 3, [3.266, 2.332], Integrator::exact()).expect("an orbit");
    assert!(orbit.refined && orbit.residual < 1e-12, "residual {:e}", orbit.residual);
    let (fy, m) = flow_map(&p, 0, 0.0, 300, 3, orbit.points[0], Integrator::exact()).unwrap();
    assert!((fy[0] - orbit.points[0][0]).abs() < 1e-11 && (fy[1] - orbit.points[0][1]).abs() < 1e-11);
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let want = (-c * 3.0 * TAU).exp();
    assert!((det / want - 1.0).abs() < 1e-12, "det M = {det:e}, exp(−cT) = {want:e}");
    let product = orbit.multipliers[0].0.hypot(orbit.multipliers[0].1)
        * orbit.multipliers[1].0.hypot(orbit.multipliers[1].1);
    assert!((product / want - 1.0).abs() < 1e-9, "|μ1 μ2| = {product:e}");
    // The same orbit by Dormand–Prince shooting.
    let dp =
        refine_orbit(&p, 0, 0.0, 300, 3, [3.266, 2.332], gearbif_ode::Options::with_tolerances(1e-12, 1e-12))
            .unwrap();
    assert!((dp.points[0][0] - orbit.points[0][0]).abs() < 1e-9);
    assert!((dp.multipliers[0].0 - orbit.multipliers[0].0).abs() < 1e-7);
}

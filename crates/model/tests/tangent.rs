//! The gear's Jacobian and tangent dynamics (N = 6) against finite differences and Liouville's
//! formula `det Φ(τ) = exp(−2ζτ/ω)`, through stiffness switches and edge crossings.

use gearbif_model::{Gear, ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::{Options, System};
use std::ops::ControlFlow;

#[test]
fn jacobian_matches_finite_differences_in_every_piece() {
    let p = ModelParams {
        stiffness: gearbif_model::StiffnessParams { sigma_k: 0.2, ..Default::default() },
        ..Default::default()
    };
    for x in [3.0, -4.0, -12.0] {
        let gear = Gear::<2>::new(&p, 5, 0.0, x);
        let j = gear.jacobian(x);
        let (t, v) = (0.3, 0.7);
        let h = 1e-6;
        for (col, dy) in [[h, 0.0], [0.0, h]].iter().enumerate() {
            let (mut fp, mut fm) = ([0.0; 2], [0.0; 2]);
            gear.rhs(t, &[x + dy[0], v + dy[1]], &mut fp);
            gear.rhs(t, &[x - dy[0], v - dy[1]], &mut fm);
            for row in 0..2 {
                let fd = (fp[row] - fm[row]) / (2.0 * h);
                assert!(
                    (fd - j[row][col]).abs() < 1e-8,
                    "x = {x}: J[{row}][{col}] = {} vs {fd}",
                    j[row][col]
                );
            }
        }
        assert_eq!(j[0][0] + j[1][1], gear.jacobian_trace());

        // The Jacobian the tangent dynamics use: the N = 6 field's tangent part is J·Φ, with J
        // the finite-difference Jacobian of the state's field, for any Φ.
        let tangent = Gear::<6>::new(&p, 5, 0.0, x);
        let phi = [0.3, -1.7, 2.1, 0.4]; // columns (Φ11, Φ21), (Φ12, Φ22)
        let mut dy = [0.0; 6];
        tangent.rhs(t, &[x, v, phi[0], phi[1], phi[2], phi[3]], &mut dy);
        let fd: Vec<[f64; 2]> = [[h, 0.0], [0.0, h]]
            .iter()
            .map(|d| {
                let (mut fp, mut fm) = ([0.0; 2], [0.0; 2]);
                gear.rhs(t, &[x + d[0], v + d[1]], &mut fp);
                gear.rhs(t, &[x - d[0], v - d[1]], &mut fm);
                [(fp[0] - fm[0]) / (2.0 * h), (fp[1] - fm[1]) / (2.0 * h)]
            })
            .collect(); // fd[col][row] = ∂f_row/∂y_col
        for c in 0..2 {
            for row in 0..2 {
                let want = fd[0][row] * phi[2 * c] + fd[1][row] * phi[2 * c + 1];
                let got = dy[2 + 2 * c + row];
                assert!((got - want).abs() < 1e-7, "x = {x}: (JΦ)[{row}][{c}] = {got} vs {want}");
            }
        }
        // And the state part of the N = 6 field is the N = 2 field, to the bit.
        let mut f2 = [0.0; 2];
        gear.rhs(t, &[x, v], &mut f2);
        assert_eq!([dy[0], dy[1]], f2);
    }
}

fn end_state(p: &ModelParams, x0: f64, v0: f64, periods: u64, tol: f64) -> [f64; 6] {
    let spec = RunSpec { x0, v0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut last = [0.0; 6];
    simulate::<6, _>(p, 0, &spec, &Options::with_tolerances(tol, tol), &mut |s: Sample<6>| {
        last = s.y;
        ControlFlow::Continue(())
    });
    last
}

#[test]
fn liouville_holds_through_every_event() {
    // The trace of J is −2ζ/ω in every mode and g is continuous, so det Φ = exp(−2ζτ/ω) exactly.
    let p = ModelParams::default();
    for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0)] {
        let spec = RunSpec { x0, v0, transient: 0, record: 20, section_phase: 0.0, escape: 1e6 };
        let mut worst: f64 = 0.0;
        let end =
            simulate::<6, _>(&p, 0, &spec, &Options::with_tolerances(1e-11, 1e-11), &mut |s: Sample<6>| {
                let (a, b) = (s.y[2] * s.y[5], s.y[4] * s.y[3]);
                let want = (-2.0 * p.zeta / p.omega * s.tau).exp();
                // On the chaotic attractor Φ grows and det Φ = a − b cancels: measure the error
                // against the size of the products, the scale the integrator's tolerance acts on.
                worst = worst.max(((a - b) - want).abs() / want.max(a.abs() + b.abs()));
                ControlFlow::Continue(())
            });
        assert!(end.stats.events > 10 && end.stats.time_events > 10, "the run crosses edges and switches");
        assert!(worst < 1e-9, "[{x0}, {v0}]: det Φ off Liouville by {worst:e}");
    }
}

#[test]
fn tangent_flow_matches_finite_differences_of_the_flow() {
    // Over two periods from the regular initial condition (edges crossed, switches landed on),
    // Φ agrees with central differences of the end state in x0 and v0.
    let p = ModelParams::default();
    let (x0, v0, periods) = (-9.0, 1.0, 2);
    let base = end_state(&p, x0, v0, periods, 1e-12);
    let h = 1e-6;
    for (col, (dx, dv)) in [(h, 0.0), (0.0, h)].into_iter().enumerate() {
        let plus = end_state(&p, x0 + dx, v0 + dv, periods, 1e-12);
        let minus = end_state(&p, x0 - dx, v0 - dv, periods, 1e-12);
        for row in 0..2 {
            let fd = (plus[row] - minus[row]) / (2.0 * h);
            let phi = base[2 + 2 * col + row];
            assert!(
                (fd - phi).abs() < 1e-5 * (1.0 + phi.abs()),
                "Φ[{row}][{col}] = {phi} vs finite difference {fd}"
            );
        }
    }
}

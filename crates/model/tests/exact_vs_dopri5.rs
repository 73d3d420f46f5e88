//! The exact method against Dormand–Prince at tight tolerance, on every model variant, and
//! Dormand–Prince's error against the exact method as its tolerance falls.

use gearbif_model::{
    FaultKind, FaultParams, Integrator, ModelParams, NoiseMode, RunSpec, Sample, StiffnessParams,
    TrajectoryEnd, flow, simulate, simulate_landed_from,
};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

fn strobes(p: &ModelParams, seed: u64, x0: f64, v0: f64, periods: u64, integ: &Integrator) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0, v0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut out = vec![[x0, v0]];
    let end = simulate::<2, _>(p, seed, &spec, integ, &mut |s: Sample<2>| {
        out.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    out
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs()) / a[0].abs().max(a[1].abs()).max(1.0)
}

/// Every model variant the exact method must handle.
fn variants() -> Vec<(&'static str, ModelParams)> {
    let with = |s: StiffnessParams| ModelParams { stiffness: s, ..ModelParams::default() };
    let base = StiffnessParams::default();
    vec![
        ("ideal", ModelParams::default()),
        ("cycle noise", with(StiffnessParams { sigma_k: 0.1, sigma_delta_rel: Some(0.2), ..base.clone() })),
        (
            "tooth noise",
            with(StiffnessParams {
                sigma_k: 0.1,
                sigma_delta_rel: Some(0.2),
                noise: NoiseMode::Tooth,
                ..base.clone()
            }),
        ),
        // σ_k = 0.4 clamps k_hi at 0 now and then, and takes it below the critical k = ω²c²/4.
        ("strong amplitude noise", with(StiffnessParams { sigma_k: 0.4, ..base.clone() })),
        (
            "missing pulse",
            with(StiffnessParams {
                fault: FaultParams { teeth: vec![0], kind: FaultKind::MissingPulse, severity: 1.0 },
                ..base.clone()
            }),
        ),
        (
            "missing tooth",
            with(StiffnessParams {
                fault: FaultParams { teeth: vec![0, 1], kind: FaultKind::MissingTooth, severity: 1.0 },
                ..base.clone()
            }),
        ),
        // Every contact piece overdamped: k < ω²(ζ/ω)² = 0.0064.
        ("overdamped", with(StiffnessParams { k_max: 0.005, k_min: 0.003, ..base.clone() })),
    ]
}

#[test]
fn strong_noise_goes_below_critical_damping() {
    let p = &variants()[3].1;
    let critical = p.omega * p.omega * (p.zeta / p.omega).powi(2);
    let pieces = gearbif_model::StiffnessStream::pieces_until(&p.stiffness, 3, 300.0 * TAU);
    assert!(pieces.iter().any(|s| s.k < critical), "some k_hi below {critical}");
}

#[test]
fn the_periodic_orbit_agrees_with_tight_dopri5_over_300_periods() {
    let p = ModelParams::default();
    let exact = strobes(&p, 0, -9.0, 1.0, 300, &Integrator::exact());
    let dopri = strobes(&p, 0, -9.0, 1.0, 300, &Integrator::dopri5(1e-12, 1e-12));
    let worst = exact.iter().zip(&dopri).map(|(a, b)| distance(*a, *b)).fold(0.0, f64::max);
    assert!(worst < 1e-10, "strobe points differ by {worst:e}");
}

#[test]
fn every_variant_agrees_with_tight_dopri5_period_by_period_over_300_periods() {
    // Chaotic runs amplify any difference, so each period is restarted from the exact
    // method's strobe point: the comparison measures the integrators, not the chaos.
    let tight = Integrator::dopri5(1e-12, 1e-12);
    for (name, p) in variants() {
        let seed = 3;
        let exact = strobes(&p, seed, -9.0, -1.0, 300, &Integrator::exact());
        let (mut worst, mut ev_exact, mut ev_dopri) = (0.0f64, 0, 0);
        // One period of the realization's clock from strobe point n (phase 0 of period n).
        let period =
            |n: usize, integ: &Integrator| -> TrajectoryEnd<2> {
                let [x0, v0] = exact[n];
                let spec = RunSpec { x0, v0, transient: 0, record: 1, section_phase: 0.0, escape: 1e6 };
                simulate_landed_from::<2, _>(&p, seed, n as u64, &spec, integ, |_, _, _| {
                    ControlFlow::Continue(())
                })
            };
        for n in 0..300 {
            let a = period(n, &Integrator::exact());
            let b = period(n, &tight);
            assert_eq!(a.y, exact[n + 1], "{name}: a restart reproduces the run");
            worst = worst.max(distance(a.y, b.y));
            ev_exact += a.stats.events;
            ev_dopri += b.stats.events;
        }
        assert!(worst < 1e-9, "{name}: one period differs by {worst:e}");
        assert_eq!(ev_exact, ev_dopri, "{name}: edge crossings");
    }
}

#[test]
fn dopri5_error_follows_its_tolerance_down_to_1e_12() {
    let p = ModelParams::default();
    let exact = strobes(&p, 0, -9.0, 1.0, 300, &Integrator::exact());
    let mut previous = f64::INFINITY;
    for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
        let dopri = strobes(&p, 0, -9.0, 1.0, 300, &Integrator::dopri5(tol, tol));
        let err = exact.iter().zip(&dopri).map(|(a, b)| distance(*a, *b)).fold(0.0, f64::max);
        // Within a factor 10 of the tolerance at every tolerance (it is 2–4 today; with the
        // state at events and strobes read off the dense output it was 13 at 1e-12), and
        // falling by a good part of each hundredfold step: no floor.
        assert!(err < 10.0 * tol, "tol {tol:e}: error {err:e}");
        assert!(err < previous / 30.0, "tol {tol:e}: error {err:e} after {previous:e}");
        previous = err;
    }
}

#[test]
fn event_counts_agree_on_random_states() {
    // Thousands of random states over a few periods each: Dormand–Prince's grazing checks
    // and the exact method's crossing search see the same crossings.
    let p = ModelParams::default();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let tol = Integrator::dopri5(1e-10, 1e-10);
    let mut total = 0;
    for _ in 0..2000 {
        let (x0, v0, t0) = (uniform(-14.0, 5.0), uniform(-5.0, 5.0), uniform(0.0, TAU));
        let a = flow::<2>(&p, 0, t0, [x0, v0], t0 + 3.0 * TAU, Integrator::exact());
        let b = flow::<2>(&p, 0, t0, [x0, v0], t0 + 3.0 * TAU, &tol);
        assert_eq!(a.stats.events, b.stats.events, "from ({x0}, {v0}) at τ = {t0}");
        total += a.stats.events;
    }
    assert!(total > 4000, "the states do cross edges ({total} crossings)");
}

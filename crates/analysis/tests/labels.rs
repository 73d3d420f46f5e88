//! Honest labels (issues #12 and #14): a faulty wheel's orbit is periodic with its true period
//! (a multiple of the tooth count), slow convergence at a bifurcation is `unresolved` with its
//! reason rather than `quasiperiodic`, and a failed trajectory is unresolved and featureless.

use gearbif_analysis::{Label, Mapped, MapperSettings, Reason, Watch, map_trajectory};
use gearbif_model::{FaultParams, ModelParams, RunSpec, TrajectoryStatus};
use gearbif_ode::Options;

fn map(p: &ModelParams, transient: u64, label_periods: u64, escape: f64) -> Mapped {
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient, record: 0, section_phase: 0.0, escape };
    let settings = MapperSettings { lyapunov: true, label_periods, ..MapperSettings::default() };
    map_trajectory(
        p,
        0,
        &spec,
        Options::default(),
        &settings,
        Watch { early_stop: None, references: &[] },
        |_, _, _| {},
    )
}

#[test]
fn two_broken_teeth_lock_onto_an_orbit_whose_period_is_a_multiple_of_the_tooth_count() {
    // The stiffness repeats once per revolution, Z = 50 forcing periods: the period-3 orbit of
    // the ideal gear becomes one of period lcm(3, 50) = 150, beyond max_period = 64.
    let mut p = ModelParams::default();
    p.stiffness.fault = FaultParams { teeth: vec![0, 1], severity: 0.1, ..FaultParams::default() };
    let m = map(&p, 300, 1000, 1e6);
    assert_eq!(m.label, Label::Periodic, "reason {:?}", m.reason);
    let period = m.period.unwrap();
    assert_eq!(period % 50, 0, "period {period}");
    assert_eq!(period, 150);
    assert_eq!(m.features.orbit.len(), 150);
    assert!(m.lyapunov.unwrap()[0] < -0.02, "a stable orbit: {:?}", m.lyapunov);
    // The ideal gear's orbit keeps its period 3.
    let ideal = map(&ModelParams::default(), 300, 1000, 1e6);
    assert_eq!((ideal.label, ideal.period), (Label::Periodic, Some(3)));
}

#[test]
fn slow_convergence_at_a_period_doubling_is_unresolved_not_quasiperiodic() {
    // At ω = 1.825 the fixed point's multiplier is near −1 (λ_max ≈ −0.0017): after 300 periods
    // the points still alternate about it, repeating two apart within 1e-6 but not one apart.
    let p = ModelParams { omega: 1.825, ..ModelParams::default() };
    let m = map(&p, 300, 1000, 1e6);
    let l = m.lyapunov.unwrap()[0];
    assert!(l < 0.0 && l > -0.002, "λ_max {l}");
    assert_eq!((m.label, m.reason), (Label::Unresolved, Some(Reason::SlowConvergence)));
    // Given the time, it settles: the fixed point, period 1.
    let m = map(&p, 500, 1000, 1e6);
    assert_eq!((m.label, m.period, m.reason), (Label::Periodic, Some(1), None));
}

#[test]
fn a_trajectory_that_escapes_is_unresolved_with_its_reason_and_no_features() {
    // |x| on the chaotic attractor reaches well past 5: an escape bound of 5 stops it.
    let p = ModelParams::default();
    let spec = RunSpec { x0: -9.0, v0: -1.0, transient: 10, record: 0, section_phase: 0.0, escape: 5.0 };
    let settings = MapperSettings { lyapunov: true, label_periods: 200, ..MapperSettings::default() };
    let m = map_trajectory(
        &p,
        0,
        &spec,
        Options::default(),
        &settings,
        Watch { early_stop: None, references: &[] },
        |_, _, _| {},
    );
    assert_eq!(m.status, TrajectoryStatus::Escaped);
    assert_eq!((m.label, m.period, m.reason), (Label::Unresolved, None, Some(Reason::Escaped)));
    assert_eq!(m.lyapunov, None);
    assert!(m.features.orbit.is_empty() && m.features.cells.is_empty(), "nothing to catalogue");
}

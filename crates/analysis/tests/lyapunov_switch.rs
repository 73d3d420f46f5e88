//! Issue #14, defect 1: switching the Lyapunov spectrum on must change nothing of the trajectory
//! or its label. The tangent dynamics ride along on the state's steps (the step error is
//! measured on `(x, v)` alone), so the strobe points are the same doubles, and the period
//! tolerance follows the integration tolerance, so the ideal gear's period-3 orbit from
//! `[−9, 1]` is found at every tolerance from 1e-4 to 1e-10.

use gearbif_analysis::{Label, Mapped, MapperSettings, Watch, map_trajectory};
use gearbif_model::{ModelParams, RunSpec};
use gearbif_ode::Options;

fn run(lyapunov: bool, tol: f64) -> (Mapped, Vec<(u64, u64, u64, u64)>) {
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 300, record: 600, section_phase: 0.0, escape: 1e6 };
    let settings = MapperSettings { lyapunov, label_periods: 600, ..MapperSettings::default() };
    let mut rows = Vec::new();
    let m = map_trajectory(
        &ModelParams::default(),
        0,
        &spec,
        Options::with_tolerances(tol, tol),
        &settings,
        Watch { early_stop: None, references: &[] },
        |n, tau, p| rows.push((n, tau.to_bits(), p[0].to_bits(), p[1].to_bits())),
    );
    (m, rows)
}

#[test]
fn labels_and_strobe_rows_do_not_depend_on_the_lyapunov_switch() {
    for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let (on, rows_on) = run(true, tol);
        let (off, rows_off) = run(false, tol);
        assert_eq!(rows_on.len(), 600);
        assert!(rows_on == rows_off, "tol {tol:e}: the strobe rows differ with the tangent dynamics on");
        assert_eq!(on.stats.steps, off.stats.steps, "tol {tol:e}: the same steps");
        assert_eq!((on.label, on.period), (off.label, off.period), "tol {tol:e}");
        assert_eq!((on.label, on.period), (Label::Periodic, Some(3)), "tol {tol:e}: the period-3 orbit");
        assert_eq!(on.reason, None);
        let l = on.lyapunov.expect("exponents with the tangent dynamics");
        assert!(l[0] < -0.01, "tol {tol:e}: a stable orbit contracts, λ_max = {}", l[0]);
    }
}

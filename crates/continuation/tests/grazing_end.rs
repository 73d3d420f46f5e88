//! The end of a grazing curve (`grazing-end`, SPEC §11), checked against oracles.
//!
//! At low speed the ideal gear's period-1 orbit leaves the drive flank once a period. Its
//! drive-flank grazing, continued in (ω, B1) from B1 = 0.9, is that of a minimum of `x` at the
//! edge; as B1 grows the load at the grazing falls, and near (0.398, 1.227) the minimum meets the
//! maximum beside it and both turn into an inflection on the edge. There the curve ends. The
//! located point is checked on the orbit recomputed independently with Dormand–Prince at
//! tight tolerances from its strobe point: the orbit is periodic, and at the end's time it is on
//! the edge (to 1e-10), at rest, with `x'' = 0` (to 1e-8 of the load's scale). It does not move
//! with the continuation's step settings.

use gearbif_continuation::curves::Codim2;
use gearbif_continuation::curves::walk::CurveEnd;
use gearbif_continuation::{Codim2Kind, ContinuationJob, continue_curves, continue_job};
use gearbif_model::{EquationOfMotion, Gear, Integrator, Method, ModelParams, integrate_gear};
use gearbif_ode::NoObserver;
use std::path::Path;

/// The period-1 orbit at B1 = 0.9 over ω ∈ [0.39, 0.41] (stable between its doublings at
/// 0.3983 and 0.4051, where the start settles), and its grazings in (ω, B1).
fn job(step: f64, max_step: f64) -> String {
    format!(
        r#"
name = "grazing-end"
[model]
omega = 0.402
b1 = 0.9
[run]
transient = 500
[continuation]
parameter = "model.omega"
range = [0.39, 0.41]
start = {{ x0 = 1.0, v0 = 0.0 }}
switch = false
step = {step}
max_step = {max_step}
[continuation.curves]
parameter = "model.b1"
range = [0.5, 1.5]
kinds = ["grazing"]
"#
    )
}

/// The grazing ends of the job, with the model there.
fn ends(step: f64, max_step: f64) -> Vec<(Codim2, ModelParams)> {
    let j = ContinuationJob::parse(&job(step, max_step), Path::new("grazing-end.toml")).unwrap();
    let c = continue_job(&j).unwrap();
    let k = continue_curves(&j, &c).unwrap().expect("the job has curves");
    // Every curve that ends at a grazing end has its point, the curve's last or first.
    for curve in &k.curves {
        for (e, at) in curve.ends.iter().zip([0, curve.points.len() - 1]) {
            if let CurveEnd::GrazingEnd { .. } = e {
                let q = &curve.points[at];
                assert!(
                    k.codim2.iter().any(|p| p.kind == Codim2Kind::GrazingEnd && p.point.u == q.u),
                    "curve {} ends at a grazing end with no codim-2 point",
                    curve.id
                );
            }
        }
    }
    k.codim2
        .iter()
        .filter(|p| p.kind == Codim2Kind::GrazingEnd)
        .map(|p| (p.clone(), k.plane.params(p.point.lambdas())))
        .collect()
}

#[test]
fn a_grazing_end_is_on_the_edge_at_rest_with_no_acceleration_and_does_not_move_with_the_steps() {
    let found = ends(0.002, 0.01);
    assert_eq!(found.len(), 1, "{:?}", found.iter().map(|p| p.0.point.u).collect::<Vec<_>>());
    let (end, m) = &found[0];
    let q = &end.point;
    assert!((q.u[2] - 0.398).abs() < 2e-3 && (q.u[3] - 1.227).abs() < 2e-3, "{:?}", q.u);
    assert!(end.detail.contains("drive flank"), "{}", end.detail);
    eprintln!(
        "grazing end at (ω, B1) = ({:.9}, {:.9}), multipliers {:?}: {}",
        q.u[2], q.u[3], q.multipliers, end.detail
    );

    // The orbit again, by Dormand–Prince at 1e-12 from the strobe point.
    let dp = Integrator::new(Method::Dopri5, 1e-12, 1e-12);
    let run = |t1: f64| {
        let mut gear = Gear::<2>::new(m, 0, 0.0, q.u[0]);
        let out = integrate_gear(&mut gear, 0.0, [q.u[0], q.u[1]], t1, &dp, &mut NoObserver);
        (out.y, gear.k())
    };
    let (back, _) = run(std::f64::consts::TAU);
    assert!((back[0] - q.u[0]).abs().max((back[1] - q.u[1]).abs()) < 1e-8, "{back:?} against {:?}", q.u);
    let tau = q.survey.extremum_times[0];
    let (y, k) = run(tau);
    let load = (m.b0.abs() + m.b1.abs()) / (m.omega * m.omega);
    let acc = EquationOfMotion::new(m).acceleration(tau, y[0], y[1], k);
    assert!(y[0].abs() <= 1e-10, "x = {} at tau = {tau}", y[0]);
    assert!(y[1].abs() <= 1e-9, "v = {} at tau = {tau}", y[1]);
    assert!(acc.abs() <= 1e-8 * load, "x'' = {acc} against the load's {load}");
    // An inflection, not an extremum: v has one sign on both sides of τ, and the load (x'' on
    // the edge) changes sign there.
    let (before, after) = (run(tau - 1e-3).0, run(tau + 1e-3).0);
    assert!(before[1] * after[1] > 0.0, "v = {} before, {} after", before[1], after[1]);
    let load_at = |t: f64| m.b0 + m.b1 * (t + m.theta).cos();
    assert!(load_at(tau - 1e-3) * load_at(tau + 1e-3) < 0.0);

    // Other step settings: the same point.
    let other = ends(0.001, 0.004);
    assert_eq!(other.len(), 1);
    let r = &other[0].0.point;
    for i in 2..4 {
        assert!((r.u[i] - q.u[i]).abs() < 1e-8, "{:?} against {:?}", r.u, q.u);
    }
}

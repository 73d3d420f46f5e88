//! The period-3 orbit of the paper's Fig. 4 continued in ω (jobs/continue-period3-omega.toml),
//! checked against physics and against direct simulation:
//! - Liouville: `det M = exp(−(2ζ/ω)·2πp)` on every point of every branch;
//! - every stable point is an attractor of direct simulation, every clearly unstable one is left;
//! - at a located fold the brute-force orbit exists on one side and not on the other, 1e-5 away;
//! - at a located grazing the orbit's extremum is within 1e-8 of the edge;
//! - the branch through the start reproduces the mapper's orbit and multipliers.

use gearbif_analysis::features::same_orbit;
use gearbif_analysis::periodic::{distance, refine_orbit};
use gearbif_analysis::{MapperSettings, Watch, map_trajectory};
use gearbif_continuation::point::liouville_det;
use gearbif_continuation::walk::EndReason;
use gearbif_continuation::{Continuation, ContinuationJob, Point, continue_job};
use gearbif_model::{ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::Options;
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::OnceLock;

fn job() -> ContinuationJob {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs/continue-period3-omega.toml");
    ContinuationJob::load(&path).unwrap()
}

fn continuation() -> &'static Continuation {
    static C: OnceLock<Continuation> = OnceLock::new();
    C.get_or_init(|| continue_job(&job()).unwrap())
}

/// The strobe points at multiples of `p` of a trajectory from `y` at `λ`, for `periods`, with a
/// stop once `stop(point)` holds.
fn simulate_from(
    params: &ModelParams,
    y: [f64; 2],
    p: usize,
    periods: u64,
    mut stop: impl FnMut([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0: y[0], v0: y[1], transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut out = Vec::new();
    simulate::<2, _>(params, 0, &spec, &Options::with_tolerances(1e-10, 1e-10), &mut |s: Sample<2>| {
        if s.index.is_multiple_of(p as u64) {
            out.push(s.y);
            if stop(s.y) {
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    });
    out
}

fn params_at(c: &Continuation, p: &Point) -> ModelParams {
    c.problem.params(p.lambda)
}

#[test]
fn the_isolas_special_points_are_the_pinned_ones_and_liouville_holds_everywhere() {
    let c = continuation();
    let b = &c.branches[0];
    assert_eq!(b.period, 3);
    // Every special point of the job, pinned with the values of an independent computation:
    // the same job on Dormand–Prince at rtol = atol = 1e-12 (these are the exact method's;
    // the two agree to 5e-11 or better, see docs/continuation.md).
    let pinned: [(usize, &str, f64); 14] = [
        (3, "fold", 1.4062688951006848),
        (3, "fold", 1.506218588293166),
        (3, "fold", 1.5363795838467025),
        (3, "fold", 1.6730507186799344),
        (3, "grazing", 1.407632830582499),
        (3, "grazing", 1.4224504866782821),
        (3, "grazing", 1.5178806266336662),
        (3, "grazing", 1.5362474028993436),
        (3, "period-doubling", 1.517513840163114),
        (3, "period-doubling", 1.556973625094344),
        // The period-6 bubble: born unstable at the subcritical doubling at 1.51751, it turns at
        // its fold (1.51745, where it becomes stable) and dies at the supercritical one.
        (6, "end", 1.556973625094344),
        (6, "fold", 1.517449838582028),
        (6, "grazing", 1.5174834028091753),
        (6, "grazing", 1.5350441663821306),
    ];
    let found = c.special_keys();
    assert_eq!(found.len(), pinned.len(), "{found:#?}");
    for (f, p) in found.iter().zip(&pinned) {
        assert!(f.0 == p.0 && f.1 == p.1 && (f.2 - p.2).abs() < 1e-8, "{f:?} against the pinned {p:?}");
    }
    assert_eq!(c.branches.len(), 2);
    assert_eq!(c.branches[0].ends, [Some(EndReason::Closed); 2]);
    assert_eq!(c.branches[1].ends, [None, Some(EndReason::Rejoined)]);
    for b in &c.branches {
        for p in &b.points {
            let m = params_at(c, p);
            let want = liouville_det(m.zeta, m.omega, p.period);
            assert!((p.det() - want).abs() < 1e-10, "det M = {} vs {want} at ω = {}", p.det(), p.lambda);
        }
    }
}

#[test]
fn stable_points_attract_and_unstable_ones_are_left() {
    let c = continuation();
    let b = &c.branches[0];
    let stable: Vec<&Point> = b.points.iter().filter(|p| p.stable()).collect();
    let unstable: Vec<&Point> =
        b.points.iter().filter(|p| p.multipliers[0].0.hypot(p.multipliers[0].1) > 1.1).collect();
    assert!(stable.len() > 10 && unstable.len() > 10);
    for p in stable.iter().step_by(stable.len() / 4) {
        let y0 = [p.y[0] + 1e-3, p.y[1] - 1e-3];
        let pts = simulate_from(&params_at(c, p), y0, p.period, 300, |_| false);
        let d = distance(*pts.last().unwrap(), p.y);
        assert!(d < 1e-6, "stable orbit at ω = {} not attracting: {d}", p.lambda);
    }
    for p in unstable.iter().step_by(unstable.len() / 4) {
        let y0 = [p.y[0] + 1e-7, p.y[1] + 1e-7];
        let pts = simulate_from(&params_at(c, p), y0, p.period, 900, |y| distance(y, p.y) > 0.1);
        let d = distance(*pts.last().unwrap(), p.y);
        assert!(d > 0.1, "unstable orbit at ω = {} (μ = {:?}) not left: {d}", p.lambda, p.multipliers);
    }
}

#[test]
fn at_a_fold_the_orbit_exists_on_one_side_only() {
    let c = continuation();
    let b = &c.branches[0];
    // The fold that ends the stable segment through the start (ω = 1.5) on its high side.
    let fold = c
        .special
        .iter()
        .filter(|s| s.branch == 0 && s.kind == "fold")
        .map(|s| (s.point, &b.points[s.point]))
        .filter(|(_, p)| p.lambda > 1.5)
        .min_by(|a, b| a.1.lambda.total_cmp(&b.1.lambda))
        .unwrap();
    let (i, f) = fold;
    // Both neighbours lie on the side where the orbits exist.
    let side = (b.points[i - 1].lambda - f.lambda).signum();
    assert_eq!(side, (b.points[i + 1].lambda - f.lambda).signum(), "a fold turns the branch back");
    let near = |lambda: f64, periods: u64| {
        let params = c.problem.params(lambda);
        let pts = simulate_from(&params, f.y, 3, periods, |y| distance(y, f.y) > 1.0);
        distance(*pts.last().unwrap(), f.y)
    };
    let inside = near(f.lambda + side * 1e-5, 3000);
    assert!(inside < 0.05, "no orbit near the fold on its side: {inside}");
    let outside = near(f.lambda - side * 1e-5, 30_000);
    assert!(outside > 1.0, "the orbit persists beyond the fold: {outside}");
}

#[test]
fn at_a_grazing_an_extremum_touches_the_edge() {
    let c = continuation();
    let mut n = 0;
    for s in c.special.iter().filter(|s| s.kind == "grazing") {
        let p = &c.branches[s.branch as usize].points[s.point];
        let edge = if s.detail.starts_with("drive") { 0 } else { 1 };
        assert!(p.survey.margins[edge].abs() < 1e-8, "{}: margin {}", s.detail, p.survey.margins[edge]);
        n += 1;
    }
    assert!(n >= 2);
}

#[test]
fn the_start_is_the_mappers_orbit() {
    let c = continuation();
    let job = job();
    let b = &c.branches[0];
    let start = &b.points[b.start];
    assert_eq!(start.lambda, 1.5);
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 500, record: 0, section_phase: 0.0, escape: 1e6 };
    let opts = Options::with_tolerances(1e-10, 1e-10);
    let settings = MapperSettings { label_periods: 200, ..Default::default() };
    let mapped = map_trajectory(
        &job.model,
        0,
        &spec,
        &opts,
        &settings,
        Watch { early_stop: None, references: &[] },
        |_, _, _| {},
    );
    assert_eq!(mapped.period, Some(3));
    assert!(
        same_orbit(&mapped.features.orbit, &start.survey.points, 1e-6),
        "{:?} vs {:?}",
        mapped.features.orbit,
        start.survey.points
    );
    let n0 = mapped.orbit_n0.unwrap();
    let orbit = refine_orbit(&job.model, 0, 0.0, n0, 3, mapped.features.orbit[0], &opts).unwrap();
    for (a, b) in orbit.multipliers.iter().zip(&start.multipliers) {
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1.abs() - b.1.abs()).abs() < 1e-6, "{a:?} vs {b:?}");
    }
}

/// A doubling is subcritical or supercritical as direct simulation says: next to each end of
/// the period-6 bubble, its orbit is an attractor (the gear settles on it from the period-3
/// orbit it left) if and only if the branch is stable there, and is left otherwise.
#[test]
fn the_bubbles_ends_are_sub_or_supercritical_as_simulation_says() {
    let c = continuation();
    let bubble = &c.branches[1];
    assert_eq!(bubble.period, 6);
    let n = bubble.points.len();
    let ends: [(&Point, Vec<usize>); 2] =
        [(&bubble.points[0], (1..n).collect()), (&bubble.points[n - 1], (0..n - 1).rev().collect())];
    let mut seen = [false; 2];
    for (end, along) in ends {
        // The first point along the bubble from its end at least 2e-5 from it in ω.
        let q = along
            .into_iter()
            .map(|i| &bubble.points[i])
            .find(|q| (q.lambda - end.lambda).abs() > 2e-5)
            .unwrap();
        let params = params_at(c, q);
        if q.stable() {
            // From the period-3 orbit (unstable there), nudged: the gear settles on the bubble.
            let y0 = [end.y[0] + 1e-4, end.y[1]];
            let pts = simulate_from(&params, y0, 6, 20_000, |_| false);
            let last: Vec<[f64; 2]> = (0..2).map(|k| pts[pts.len() - 2 + k]).collect();
            let d = last
                .iter()
                .map(|&y| distance(y, q.y).min(distance(y, q.survey.points[3])))
                .fold(0.0, f64::max);
            assert!(d < 1e-5, "ω = {}: the stable period-6 orbit does not attract: {d}", q.lambda);
            seen[0] = true;
        } else {
            let y0 = [q.y[0] + 1e-9, q.y[1]];
            let pts = simulate_from(&params, y0, 6, 5_000, |y| distance(y, q.y) > 1e-3);
            let d = distance(*pts.last().unwrap(), q.y);
            assert!(d > 1e-3, "ω = {}: the unstable period-6 orbit is not left: {d}", q.lambda);
            seen[1] = true;
        }
    }
    // The doubling at 1.51751 is subcritical (the bubble begins unstable), the one at 1.55697
    // supercritical (it ends stable).
    assert_eq!(seen, [true, true]);
    assert!(!bubble.points[1].stable() && bubble.points[n - 2].stable());
}

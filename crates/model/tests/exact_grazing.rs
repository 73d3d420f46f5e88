//! Grazing: the exact method finds double crossings however shallow, and no crossing on a near
//! miss. The trajectories are built backwards from a local minimum `(x, v) = (−d, 0)` of the
//! drive-side piece of the ideal gear, so they dip `d` below the edge `x = 0` (or stay `|d|`
//! above it for `d < 0`) and come back.

use gearbif_model::exact::Piece;
use gearbif_model::{Gear, Integrator, ModelParams, flow};

/// The number of edge events of the exact method on `[τ* − 0.3, τ* + 0.3]` around a minimum of
/// depth `d` at `τ* = 1.5` (inside the first high-stiffness phase).
fn events_around_a_minimum(depth: f64) -> u64 {
    let p = ModelParams::default();
    let tau_min = 1.5;
    let (coef, _, _) = Gear::<2>::new(&p, 0, tau_min, 1.0).linear_piece();
    let at_min = Piece::new(&coef, tau_min, -depth, 0.0);
    let half = 0.3;
    let [x, v] = at_min.state(-half);
    assert!(x > 0.01 && v < 0.0, "the trajectory comes down from the drive side");
    let out = flow::<2>(&p, 0, tau_min - half, [x, v], tau_min + half, Integrator::exact());
    assert_eq!(out.status, gearbif_ode::Status::Finished);
    assert!(out.y[0] > 0.01 && out.y[1] > 0.0, "and goes back up");
    out.stats.events
}

#[test]
fn double_crossings_are_found_down_to_1e_14() {
    for depth in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-13, 1e-14] {
        assert_eq!(events_around_a_minimum(depth), 2, "a dip of depth {depth:e}");
    }
}

#[test]
fn near_misses_give_no_event() {
    for depth in [-1e-6, -1e-8, -1e-10, -1e-12] {
        assert_eq!(events_around_a_minimum(depth), 0, "a near miss by {:e}", -depth);
    }
}

#[test]
fn a_dip_costs_few_evaluations() {
    // The convex window clears a near miss in one go rather than creeping to the tangency.
    let p = ModelParams::default();
    let (coef, _, _) = Gear::<2>::new(&p, 0, 1.5, 1.0).linear_piece();
    let [x, v] = Piece::new(&coef, 1.5, -(-1e-12), 0.0).state(-0.3);
    let out = flow::<2>(&p, 0, 1.2, [x, v], 1.8, Integrator::exact());
    assert!(out.stats.rhs_evals < 60, "{} evaluations for one near miss", out.stats.rhs_evals);
}

#[test]
fn the_fig4_orbit_costs_at_most_11_evaluations_per_period() {
    // 3000 periods from [−9, 1]: about 4 pieces and 2 edge crossings per period. The end of
    // each piece is evaluated once and serves as its end state; the cubic bounds clear most
    // pieces from their two ends and bracket most roots from a piece's start, and a Halley step
    // whose error bound is below the time axis's resolution is taken without another
    // evaluation. (17.3 per period before.)
    let spec = gearbif_model::RunSpec {
        x0: -9.0,
        v0: 1.0,
        transient: 0,
        record: 3000,
        section_phase: 0.0,
        escape: 1e6,
    };
    let end =
        gearbif_model::simulate::<2, _>(&ModelParams::default(), 0, &spec, Integrator::exact(), &mut |_| {
            std::ops::ControlFlow::Continue(())
        });
    assert_eq!((end.stats.steps, end.stats.events), (11_989, 5_989), "the same pieces and crossings");
    let per_period = end.stats.rhs_evals as f64 / 3000.0;
    assert!(per_period <= 11.0, "{per_period} closed-form evaluations per period");
}

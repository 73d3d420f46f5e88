//! gearbif's event-aware Dormand–Prince 5(4) against a plain DOPRI5 (`ode_solvers::Dopri5`,
//! which knows nothing of the kinks and jumps of the gear) on the ideal gear from
//! `[x0, v0] = [−9, 1]`, `rtol = atol = 1e-8`.
//!
//! For 300 and 3000 forcing periods it prints, for both solvers, the right-hand-side
//! evaluations, accepted and rejected steps, events, the best wall time of several repetitions,
//! the ratio of the times, and the largest strobe error against a tight-tolerance gearbif
//! reference (`rtol = atol = 1e-13`), as a markdown table.
//!
//! ```text
//! cargo run --release --example compare_dopri5
//! ```

#[path = "../benches/support/plain_gear.rs"]
mod plain_gear;

use gearbif_model::{ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::{Options, Stats};
use plain_gear::peer_solver;
use std::f64::consts::TAU;
use std::hint::black_box;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

const X0: f64 = -9.0;
const V0: f64 = 1.0;
const TOL: f64 = 1e-8;
const REF_TOL: f64 = 1e-13;
const CHECK_TOL: f64 = 1e-12;

/// The strobe points `n = 1..=periods` and the work counts of gearbif.
fn run_gearbif(params: &ModelParams, periods: u64, tol: f64) -> (Vec<[f64; 2]>, Stats) {
    let spec = RunSpec { x0: X0, v0: V0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut strobe = Vec::with_capacity(periods as usize);
    let end = simulate::<2, _>(params, 0, &spec, &Options::with_tolerances(tol, tol), &mut |s: Sample<2>| {
        strobe.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    assert_eq!(strobe.len() as u64, periods);
    (strobe, end.stats)
}

/// The strobe points `n = 1..=periods` and the work counts of the plain DOPRI5, from its dense
/// output at `dx = 2π` (Hairer's default controller: safety 0.9, β = 0.04, factors 0.2..10).
fn run_peer(params: &ModelParams, periods: u64, tol: f64) -> (Vec<[f64; 2]>, ode_solvers::dop_shared::Stats) {
    let mut solver = peer_solver(params, periods, X0, V0, tol);
    let stats = solver.integrate().expect("plain DOPRI5 failed");
    let (ts, ys) = solver.results().get();
    // The dense output starts with the initial point at τ = 0.
    assert_eq!(ts.len() as u64, periods + 1, "one dense point per period and the start");
    for (n, &t) in ts.iter().enumerate() {
        assert!((t - n as f64 * TAU).abs() <= 1e-9 * t.max(1.0), "dense point {n} at {t}");
    }
    (ys[1..].iter().map(|y| [y[0], y[1]]).collect(), stats)
}

fn max_error(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs())).fold(0.0, f64::max)
}

fn best_of(reps: usize, mut f: impl FnMut()) -> Duration {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap()
}

fn main() {
    let params = ModelParams::default();
    println!(
        "Ideal gear (ModelParams::default()), [x0, v0] = [{X0}, {V0}], rtol = atol = {TOL:e}; \
         strobe error = max over strobe points of |Δx|, |Δv| against gearbif at rtol = atol = {REF_TOL:e}; \
         time = best of the repetitions shown."
    );
    println!();
    println!(
        "| periods | solver | RHS evals | accepted | rejected | state events | time events | best time (ms) | reps | time ratio gearbif/peer | max strobe error |"
    );
    println!("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut refs = Vec::new();
    for (periods, reps) in [(300u64, 21usize), (3000, 11)] {
        let (reference, _) = run_gearbif(&params, periods, REF_TOL);
        let (ours, st) = run_gearbif(&params, periods, TOL);
        let (peer, ps) = run_peer(&params, periods, TOL);
        let t_ours = best_of(reps, || {
            black_box(run_gearbif(black_box(&params), periods, TOL));
        });
        let t_peer = best_of(reps, || {
            black_box(run_peer(black_box(&params), periods, TOL));
        });
        let ratio = t_ours.as_secs_f64() / t_peer.as_secs_f64();
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        println!(
            "| {periods} | gearbif | {} | {} | {} | {} | {} | {:.2} | {reps} | {ratio:.3} | {:.2e} |",
            st.rhs_evals,
            st.steps,
            st.rejected,
            st.events,
            st.time_events,
            ms(t_ours),
            max_error(&ours, &reference),
        );
        println!(
            "| {periods} | ode_solvers::Dopri5 | {} | {} | {} | – | – | {:.2} | {reps} | 1 | {:.2e} |",
            ps.num_eval,
            ps.accepted_steps,
            ps.rejected_steps,
            ms(t_peer),
            max_error(&peer, &reference),
        );
        refs.push((periods, reference));
    }
    // The reference is gearbif's own; check it against the plain DOPRI5 at a tight tolerance,
    // which converges to the same solution by another route (no events, brute step control).
    println!();
    for (periods, reference) in &refs {
        let (peer, ps) = run_peer(&params, *periods, CHECK_TOL);
        println!(
            "Reference check, {periods} periods: ode_solvers::Dopri5 at rtol = atol = {CHECK_TOL:e} \
             ({} RHS evals) differs from the gearbif reference by at most {:.2e}.",
            ps.num_eval,
            max_error(&peer, reference),
        );
    }
}

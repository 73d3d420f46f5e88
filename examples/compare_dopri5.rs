//! The exact method against gearbif's event-aware Dormand–Prince 5(4) and a plain DOPRI5
//! (`ode_solvers::Dopri5`, which knows nothing of the kinks and jumps of the gear) on the ideal
//! gear from `[x0, v0] = [−9, 1]` (the period-3 orbit) and `[−9, −1]` (the chaotic attractor),
//! at `rtol = atol = 1e-8` and `1e-12`.
//!
//! For 300 and 3000 forcing periods it prints, per solver, the right-hand-side (or closed-form)
//! evaluations, steps (pieces for the exact method), events, the best wall time of several
//! repetitions, the time relative to the exact method, and the largest strobe error against
//! the exact method: over all strobe points, and over the first 20 (chaos amplifies any error
//! on `[−9, −1]`, so only the early points measure the integrator there). As a markdown table.
//!
//! ```text
//! cargo run --release --example compare_dopri5
//! ```

#[path = "../benches/support/plain_gear.rs"]
mod plain_gear;

use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::Stats;
use plain_gear::peer_solver;
use std::f64::consts::TAU;
use std::hint::black_box;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

/// The strobe points `n = 1..=periods` and the work counts of gearbif with `integ`.
fn run_gearbif(
    params: &ModelParams,
    x0: f64,
    v0: f64,
    periods: u64,
    integ: &Integrator,
) -> (Vec<[f64; 2]>, Stats) {
    let spec = RunSpec { x0, v0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut strobe = Vec::with_capacity(periods as usize);
    let end = simulate::<2, _>(params, 0, &spec, integ, &mut |s: Sample<2>| {
        strobe.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(end.status.as_str(), "ok");
    assert_eq!(strobe.len() as u64, periods);
    (strobe, end.stats)
}

/// The strobe points `n = 1..=periods` and the work counts of the plain DOPRI5, from its dense
/// output at `dx = 2π` (Hairer's default controller: safety 0.9, β = 0.04, factors 0.2..10).
fn run_peer(params: &ModelParams, x0: f64, v0: f64, periods: u64, tol: f64) -> (Vec<[f64; 2]>, Stats) {
    let mut solver = peer_solver(params, periods, x0, v0, tol);
    let stats = solver.integrate().expect("plain DOPRI5 failed");
    let (ts, ys) = solver.results().get();
    // The dense output starts with the initial point at τ = 0.
    assert_eq!(ts.len() as u64, periods + 1, "one dense point per period and the start");
    for (n, &t) in ts.iter().enumerate() {
        assert!((t - n as f64 * TAU).abs() <= 1e-9 * t.max(1.0), "dense point {n} at {t}");
    }
    let st = Stats {
        rhs_evals: stats.num_eval as u64,
        steps: stats.accepted_steps as u64,
        rejected: stats.rejected_steps as u64,
        ..Stats::default()
    };
    (ys[1..].iter().map(|y| [y[0], y[1]]).collect(), st)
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
        "Ideal gear (ModelParams::default()); strobe error = max of |Δx|, |Δv| against the exact \
         method; time = best of the repetitions; ratio = time / time of the exact method."
    );
    println!();
    println!(
        "| start | periods | solver | tol | evals | steps | events | best time (ms) | reps | ratio to exact | max strobe error | first 20 |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0)] {
        for (periods, reps) in [(300u64, 11usize), (3000, 5)] {
            let exact = Integrator::exact();
            let (reference, st) = run_gearbif(&params, x0, v0, periods, &exact);
            let t_exact = best_of(reps * 4, || {
                black_box(run_gearbif(black_box(&params), x0, v0, periods, &exact));
            });
            let row = |name: &str, tol: &str, st: &Stats, t: Duration, strobe: &[[f64; 2]]| {
                println!(
                    "| [{x0}, {v0}] | {periods} | {name} | {tol} | {} | {} | {} | {:.3} | {reps} | {:.1} | {:.2e} | {:.2e} |",
                    st.rhs_evals,
                    st.steps,
                    st.events,
                    ms(t),
                    t.as_secs_f64() / t_exact.as_secs_f64(),
                    max_error(strobe, &reference),
                    max_error(&strobe[..20], &reference[..20]),
                );
            };
            row("exact", "–", &st, t_exact, &reference);
            for tol in [1e-8, 1e-12] {
                let dp = Integrator::dopri5(tol, tol);
                let (ours, st) = run_gearbif(&params, x0, v0, periods, &dp);
                let t = best_of(reps, || {
                    black_box(run_gearbif(black_box(&params), x0, v0, periods, &dp));
                });
                row("gearbif dopri5", &format!("{tol:e}"), &st, t, &ours);
                let (peer, ps) = run_peer(&params, x0, v0, periods, tol);
                let t = best_of(reps, || {
                    black_box(run_peer(black_box(&params), x0, v0, periods, tol));
                });
                row("ode_solvers::Dopri5", &format!("{tol:e}"), &ps, t, &peer);
            }
        }
    }
}

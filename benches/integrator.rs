//! The integrators' benchmark (issues #2 and #9): the exact method, gearbif's event-aware
//! Dormand–Prince 5(4) and a plain DOPRI5 (`ode_solvers::Dopri5`, no events) on the ideal gear
//! (`ModelParams::default()`) from `[x0, v0] = [−9, 1]`, `rtol = atol = 1e-8`, collecting the
//! stroboscopic points of 300 and of 3000 forcing periods. All are in one criterion group, so
//! they are measured in the same run.
//!
//! ```text
//! cargo bench --bench integrator
//! ```
//!
//! The work counts and the accuracy of the same runs come from
//! `cargo run --release --example compare_dopri5`.

#[path = "support/plain_gear.rs"]
mod plain_gear;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, simulate};
use plain_gear::peer_solver;
use std::hint::black_box;
use std::ops::ControlFlow;
use std::time::Duration;

const X0: f64 = -9.0;
const V0: f64 = 1.0;
const TOL: f64 = 1e-8;

fn gearbif_strobe(params: &ModelParams, periods: u64, integ: &Integrator) -> Vec<[f64; 2]> {
    let spec = RunSpec { x0: X0, v0: V0, transient: 0, record: periods, section_phase: 0.0, escape: 1e6 };
    let mut strobe = Vec::with_capacity(periods as usize);
    let end = simulate::<2, _>(params, 0, &spec, integ, &mut |s: Sample<2>| {
        strobe.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(strobe.len() as u64, periods, "{:?}", end.status);
    strobe
}

/// The plain DOPRI5 with Hairer's default controller and its dense output every 2π. It ends a
/// hair past the last strobe time, as `examples/compare_dopri5.rs` explains, and may take more
/// than `Dopri5::new`'s 100,000 steps.
fn peer_strobe(params: &ModelParams, periods: u64) -> Vec<[f64; 2]> {
    let mut solver = peer_solver(params, periods, X0, V0, TOL);
    solver.integrate().expect("plain DOPRI5 failed");
    let ys = solver.results().get().1;
    assert_eq!(ys.len() as u64, periods + 1);
    ys[1..].iter().map(|y| [y[0], y[1]]).collect()
}

fn ideal_gear(c: &mut Criterion) {
    let params = ModelParams::default();
    let mut group = c.benchmark_group("ideal_gear_strobe");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    for periods in [300u64, 3000] {
        let dopri = Integrator::dopri5(TOL, TOL);
        group.bench_with_input(BenchmarkId::new("gearbif", periods), &periods, |b, &n| {
            b.iter(|| gearbif_strobe(black_box(&params), n, &dopri))
        });
        group.bench_with_input(BenchmarkId::new("exact", periods), &periods, |b, &n| {
            b.iter(|| gearbif_strobe(black_box(&params), n, &Integrator::exact()))
        });
        group.bench_with_input(BenchmarkId::new("ode_solvers_dopri5", periods), &periods, |b, &n| {
            b.iter(|| peer_strobe(black_box(&params), n))
        });
    }
    group.finish();
}

criterion_group!(benches, ideal_gear);
criterion_main!(benches);

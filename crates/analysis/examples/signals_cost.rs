//! What recording the vibration signals costs a task: the paper's gear from [−9, −1] (chaotic,
//! so every labelled period is integrated), 500 transient and 1000 labelled periods, with
//! Dormand–Prince at 1e-8, run `TASKS` times (default 8) bare (`off`), with a `SignalRecorder`
//! (`spectra`), a `MeshForceMeter` (`force`) or both (`on`) attached and finished. Timed as a
//! whole process (docs/performance.md, the dated log in docs/performance-history.md):
//!
//! ```sh
//! cargo build --release -p gearbif-analysis --example signals_cost
//! /usr/bin/time -v target/release/examples/signals_cost off
//! /usr/bin/time -v target/release/examples/signals_cost on
//! ```

use gearbif_analysis::signals::{MeshForceMeter, SignalRecorder, SpectrumSettings};
use gearbif_model::{Integrator, ModelParams, RunSpec, Sample, Step, TrajectoryObserver, simulate};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

struct Watch {
    recorder: Option<SignalRecorder>,
    force: Option<MeshForceMeter>,
    last: [f64; 2],
}

impl TrajectoryObserver<2> for Watch {
    fn strobe(&mut self, s: Sample<2>) -> ControlFlow<()> {
        self.last = s.y;
        ControlFlow::Continue(())
    }
    fn step(&mut self, step: &Step<'_, 2>) -> ControlFlow<()> {
        if let Some(r) = &mut self.recorder {
            r.step(step);
        }
        if let Some(f) = &mut self.force {
            f.step(step);
        }
        ControlFlow::Continue(())
    }
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let (record_signals, meter_force) = match mode.as_str() {
        "off" => (false, false),
        "spectra" => (true, false),
        "force" => (false, true),
        "on" => (true, true),
        _ => panic!("usage: signals_cost off|spectra|force|on [TASKS]"),
    };
    let tasks: u64 = std::env::args().nth(2).map_or(8, |s| s.parse().expect("a task count"));
    let p = ModelParams::default();
    let (transient, record) = (500, 1000);
    let spec = RunSpec { x0: -9.0, v0: -1.0, transient, record, section_phase: 0.0, escape: 1e6 };
    let (from, to) = (transient as f64 * TAU, (transient + record) as f64 * TAU);
    let mut checksum = 0.0;
    for seed in 0..tasks {
        let recorder = record_signals
            .then(|| SignalRecorder::new(&p, seed, from, record, &SpectrumSettings::default()).unwrap());
        let force = meter_force.then(|| MeshForceMeter::new(&p, seed, from, to));
        let mut w = Watch { recorder, force, last: [0.0; 2] };
        let spec = RunSpec { v0: spec.v0 - 1e-3 * seed as f64, ..spec.clone() };
        simulate::<2, _>(&p, seed, &spec, Integrator::dopri5(1e-8, 1e-8), &mut w);
        checksum += w.last[0];
        if let Some(r) = &w.recorder {
            let sig = r.finish(None).unwrap();
            checksum += sig.indicators.vib_rms + sig.x.len() as f64;
        }
        if let Some(f) = &w.force {
            checksum += f.finish().unwrap().max;
        }
    }
    println!("{tasks} tasks, {mode}: checksum {checksum}");
}

//! One trajectory of the gear: integrate, sample the stroboscopic section (and optionally an
//! evenly spaced time series) from the dense output, and stop on escape.

use crate::gear::Gear;
use crate::params::ModelParams;
use gearbif_ode::{Dense, Observer, Options, Stats, Status, integrate};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

/// What to integrate: the initial state and the stretch of time.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    pub x0: f64,
    pub v0: f64,
    /// Forcing periods discarded before the first strobe point.
    pub transient: u64,
    /// Strobe points kept after the transient.
    pub record: u64,
    /// The section is at `τ = 2πn + section_phase`, `section_phase ∈ [0, 2π)`.
    pub section_phase: f64,
    /// The trajectory has escaped once `|x|` or `|v|` exceeds this.
    pub escape: f64,
}

impl RunSpec {
    /// The first and last strobe indices `n`, which are `transient + 1 ..= transient + record`.
    pub fn strobe_range(&self) -> std::ops::RangeInclusive<u64> {
        self.transient + 1..=self.transient + self.record
    }

    /// The time of strobe point `n`.
    pub fn strobe_time(&self, n: u64) -> f64 {
        n as f64 * TAU + self.section_phase
    }

    /// The end of the integration: the last strobe point (or the end of the transient).
    pub fn end_time(&self) -> f64 {
        self.strobe_time(self.transient + self.record)
    }
}

/// How a trajectory ended, as the `status` column spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryStatus {
    Ok,
    Escaped,
    StepUnderflow,
    Chattering,
}

impl TrajectoryStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            TrajectoryStatus::Ok => "ok",
            TrajectoryStatus::Escaped => "escaped",
            TrajectoryStatus::StepUnderflow => "step-underflow",
            TrajectoryStatus::Chattering => "chattering",
        }
    }
}

/// A point of an evenly spaced sequence of times, `τ_i = offset + i·spacing`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    pub index: u64,
    pub tau: f64,
    pub y: [f64; N],
}

/// The times `offset + i·spacing` for `i` in `first..=last`, sampled from dense output as the
/// steps go by.
#[derive(Debug, Clone)]
pub struct Grid {
    pub offset: f64,
    pub spacing: f64,
    next: u64,
    last: u64,
}

impl Grid {
    pub fn new(offset: f64, spacing: f64, first: u64, last: u64) -> Self {
        Grid { offset, spacing, next: first, last }
    }

    /// The strobe times of `spec`.
    pub fn strobe(spec: &RunSpec) -> Self {
        let r = spec.strobe_range();
        Grid::new(spec.section_phase, TAU, *r.start(), *r.end())
    }

    fn time(&self, i: u64) -> f64 {
        i as f64 * self.spacing + self.offset
    }

    /// Emits every point of the grid in `[dense.t0, dense.t1]` not emitted before.
    pub fn sample<const N: usize>(
        &mut self,
        dense: &Dense<N>,
        mut emit: impl FnMut(Sample<N>) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        while self.next <= self.last {
            let tau = self.time(self.next);
            if tau > dense.t1() {
                break;
            }
            let index = self.next;
            self.next += 1;
            emit(Sample { index, tau, y: dense.at(tau) })?;
        }
        ControlFlow::Continue(())
    }
}

/// The end of one trajectory.
#[derive(Debug, Clone)]
pub struct TrajectoryEnd<const N: usize> {
    pub status: TrajectoryStatus,
    /// Whether an observer stopped it before its end time.
    pub stopped_early: bool,
    pub tau: f64,
    pub y: [f64; N],
    pub stats: Stats,
    /// How often amplitude noise was clamped at zero.
    pub clamped: u64,
}

/// Watches a trajectory's steps; the strobe points go to `strobe`, each step to `step`.
pub trait TrajectoryObserver<const N: usize> {
    /// A point on the stroboscopic section. `Break` stops the trajectory (early stopping).
    fn strobe(&mut self, sample: Sample<N>) -> ControlFlow<()>;
    /// Every accepted step, after its strobe points.
    fn step(&mut self, _dense: &Dense<N>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl<const N: usize, F: FnMut(Sample<N>) -> ControlFlow<()>> TrajectoryObserver<N> for F {
    fn strobe(&mut self, sample: Sample<N>) -> ControlFlow<()> {
        self(sample)
    }
}

struct Watch<'a, const N: usize, O> {
    strobes: Grid,
    escape: f64,
    escaped: bool,
    inner: &'a mut O,
}

impl<const N: usize, O: TrajectoryObserver<N>> Observer<N> for Watch<'_, N, O> {
    fn step(&mut self, dense: &Dense<N>) -> ControlFlow<()> {
        let y = dense.y1();
        if !(y[0].abs() <= self.escape && y[1].abs() <= self.escape) {
            self.escaped = true;
            return ControlFlow::Break(());
        }
        let inner = &mut *self.inner;
        self.strobes.sample(dense, |s| inner.strobe(s))?;
        inner.step(dense)
    }
}

/// Integrates the gear from `(spec.x0, spec.v0)` at `τ = 0` to `spec.end_time()`, with the
/// stiffness of realization `seed`, handing every strobe point and step to `observer`. With
/// `N = 6` the tangent dynamics ride along from `Φ(0) = I`.
pub fn simulate<const N: usize, O: TrajectoryObserver<N>>(
    params: &ModelParams,
    seed: u64,
    spec: &RunSpec,
    opts: &Options,
    observer: &mut O,
) -> TrajectoryEnd<N> {
    let mut gear = Gear::<N>::new(params, seed, 0.0, spec.x0);
    let mut y0 = [0.0; N];
    y0[0] = spec.x0;
    y0[1] = spec.v0;
    if N == 6 {
        y0[2] = 1.0;
        y0[5] = 1.0;
    }
    let mut watch =
        Watch { strobes: Grid::strobe(spec), escape: spec.escape, escaped: false, inner: observer };
    let out = integrate(&mut gear, 0.0, y0, spec.end_time(), opts, &mut watch);
    let status = match out.status {
        _ if watch.escaped => TrajectoryStatus::Escaped,
        Status::Finished | Status::Stopped => TrajectoryStatus::Ok,
        Status::StepUnderflow | Status::MaxSteps => TrajectoryStatus::StepUnderflow,
        Status::Chattering => TrajectoryStatus::Chattering,
    };
    TrajectoryEnd {
        status,
        stopped_early: out.status == Status::Stopped && !watch.escaped,
        tau: out.t,
        y: out.y,
        stats: out.stats,
        clamped: gear.clamped(),
    }
}

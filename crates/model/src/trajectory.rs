//! One trajectory of the gear: integrate (with either [`crate::Method`]), sample the
//! stroboscopic section (and optionally an evenly spaced time series) from each step's dense
//! output or closed form, and stop on escape.

use crate::gear::Gear;
use crate::method::{GearSystem, Integrator, Step, StepObserver, integrate_gear};
use crate::params::ModelParams;
use gearbif_ode::{Options, Outcome, Stats, Status, System};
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

    /// Emits every point of the grid in `[step.t0, step.t1]` not emitted before.
    pub fn sample<const N: usize>(
        &mut self,
        step: &Step<'_, N>,
        mut emit: impl FnMut(Sample<N>) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        while self.next <= self.last {
            let tau = self.time(self.next);
            if tau > step.t1() {
                break;
            }
            let index = self.next;
            self.next += 1;
            emit(Sample { index, tau, y: step.at(tau) })?;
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
    /// Every accepted step (a Dormand–Prince step or an exact piece), after its strobe points.
    fn step(&mut self, _step: &Step<'_, N>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl<const N: usize, F: FnMut(Sample<N>) -> ControlFlow<()>> TrajectoryObserver<N> for F {
    fn strobe(&mut self, sample: Sample<N>) -> ControlFlow<()> {
        self(sample)
    }
}

/// Guards each accepted step against escape and hands its strobe points and the step on.
struct StepGuard<'a, const N: usize, O> {
    strobes: Grid,
    escape: f64,
    escaped: bool,
    inner: &'a mut O,
}

impl<const N: usize, O: TrajectoryObserver<N>> StepObserver<N> for StepGuard<'_, N, O> {
    fn step(&mut self, step: &Step<'_, N>) -> ControlFlow<()> {
        let y = step.y1();
        if !(y[0].abs() <= self.escape && y[1].abs() <= self.escape) {
            self.escaped = true;
            return ControlFlow::Break(());
        }
        let inner = &mut *self.inner;
        self.strobes.sample(step, |s| inner.strobe(s))?;
        inner.step(step)
    }
}

fn initial_state<const N: usize>(spec: &RunSpec) -> [f64; N] {
    let mut y0 = [0.0; N];
    y0[0] = spec.x0;
    y0[1] = spec.v0;
    if N == 6 {
        y0[2] = 1.0;
        y0[5] = 1.0;
    }
    y0
}

/// The integrator's options for a trajectory: the step error is measured on `(x, v)` alone, so
/// that the tangent dynamics ride along on the state's steps and the strobe points do not
/// depend on whether they are integrated.
fn state_controlled(opts: &Options) -> Options {
    Options { error_components: Some(2), ..opts.clone() }
}

fn trajectory_end<const N: usize>(out: Outcome<N>, escaped: bool, clamped: u64) -> TrajectoryEnd<N> {
    let status = match out.status {
        _ if escaped => TrajectoryStatus::Escaped,
        Status::Finished | Status::Stopped => TrajectoryStatus::Ok,
        Status::StepUnderflow | Status::MaxSteps => TrajectoryStatus::StepUnderflow,
        Status::Chattering => TrajectoryStatus::Chattering,
    };
    TrajectoryEnd {
        status,
        stopped_early: out.status == Status::Stopped && !escaped,
        tau: out.t,
        y: out.y,
        stats: out.stats,
        clamped,
    }
}

/// Integrates the gear from `(spec.x0, spec.v0)` at `τ = 0` to `spec.end_time()`, with the
/// stiffness of realization `seed` and the method of `integrator` (a bare
/// `&gearbif_ode::Options` means Dormand–Prince), handing every strobe point (from the dense
/// output or the closed form) and every step to `observer`. With `N = 6` the tangent dynamics
/// ride along from `Φ(0) = I`.
pub fn simulate<const N: usize, O: TrajectoryObserver<N>>(
    params: &ModelParams,
    seed: u64,
    spec: &RunSpec,
    integrator: impl Into<Integrator>,
    observer: &mut O,
) -> TrajectoryEnd<N> {
    // The strobe times are landed on, so that each strobe point is a step's own end point, not
    // a value of the fourth-order dense output (whose error would floor the accuracy).
    let mut sys =
        Landing::new(params, seed, 0, spec, |_: u64, _: f64, _: &mut [f64; N]| ControlFlow::Continue(()));
    let mut watch =
        StepGuard { strobes: Grid::strobe(spec), escape: spec.escape, escaped: false, inner: observer };
    let mut integrator = integrator.into();
    integrator.options = state_controlled(&integrator.options);
    let out = sys.run(initial_state(spec), &integrator, &mut watch);
    sys.end(out, watch.escaped)
}

/// The gear with the strobe times and the ends of the forcing periods added to its time
/// events, so that the integration lands on each one and a hook may change the state at a
/// strobe time (the tangent vectors' re-orthonormalisation).
///
/// Its clock is a period count and a phase: the integration's time is the phase `t ∈ [0, 2π]`
/// within forcing period `frame`, and at the end of each period (`t = fl(2π)`, taken as 2π)
/// the frame moves on and `t` starts again from 0. The forcing and the stiffness are evaluated
/// from the phase, so the strobe map is the same map at every period: a run restarted from its
/// own strobe point continues as it did. Observers are shown the unwrapped time
/// `2π·frame + t`, which is how the strobe times have always been computed.
struct Landing<const N: usize, H> {
    gear: Gear<N>,
    spec: RunSpec,
    /// The forcing period the clock is in, and its start and end as observers see them.
    frame: u64,
    origin: f64,
    next_origin: f64,
    /// The start, and the end `(frame, phase)` of the run.
    start: (u64, f64),
    finish: (u64, f64),
    /// Strobe `n` of the run is strobe `offset + n` of the clock, in frame `offset + n`.
    offset: u64,
    next_n: u64,
    next_switch: f64,
    /// The clock has just wrapped (for [`System::time_after_event`]).
    wrapped: bool,
    /// The run reached its end.
    done: bool,
    hook: H,
}

impl<const N: usize, H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>> Landing<N, H> {
    fn new(params: &ModelParams, seed: u64, offset: u64, spec: &RunSpec, hook: H) -> Self {
        // A continued run starts on its clock's strobe time `offset`.
        let start = if offset == 0 { (0, 0.0) } else { (offset, spec.section_phase) };
        let finish = (offset + spec.transient + spec.record, spec.section_phase);
        let mut gear = Gear::<N>::in_frame(params, seed, start.0, start.1, spec.x0);
        let next_switch = gear.next_time_event(start.1).unwrap_or(f64::INFINITY);
        Landing {
            gear,
            spec: spec.clone(),
            frame: start.0,
            origin: start.0 as f64 * TAU,
            next_origin: (start.0 + 1) as f64 * TAU,
            start,
            finish,
            offset,
            next_n: 1,
            next_switch,
            wrapped: false,
            done: false,
            hook,
        }
    }

    /// Strobe `next_n`, when it is due at phase `t` of the current frame.
    fn strobe_due(&self, t: f64) -> bool {
        self.next_n <= *self.spec.strobe_range().end()
            && self.frame == self.offset + self.next_n
            && t == self.spec.section_phase
    }

    fn strobe(&mut self, t: f64, y: &mut [f64; N]) -> ControlFlow<()> {
        if !self.strobe_due(t) {
            return ControlFlow::Continue(());
        }
        let n = self.next_n;
        self.next_n += 1;
        let tau = self.shown(t);
        (self.hook)(n, tau, y)
    }

    /// The unwrapped time `2π·frame + t`; the end of a period shows as the next one's start.
    #[inline]
    fn shown(&self, t: f64) -> f64 {
        if t == TAU { self.next_origin } else { self.origin + t }
    }

    /// Puts the clock in forcing period `frame`.
    fn move_frame(&mut self, frame: u64) {
        self.frame = frame;
        self.origin = frame as f64 * TAU;
        self.next_origin = (frame + 1) as f64 * TAU;
    }

    /// Integrates from the start to the end (or until an observer or the hook stops it).
    fn run<O: StepObserver<N>>(
        &mut self,
        y0: [f64; N],
        integrator: &Integrator,
        observer: &mut O,
    ) -> Outcome<N> {
        if self.finish <= self.start {
            self.done = true;
            return Outcome { status: Status::Finished, t: self.start.1, y: y0, stats: Stats::default() };
        }
        let mut out = integrate_gear(self, self.start.1, y0, f64::INFINITY, integrator, observer);
        if self.done {
            out.status = Status::Finished;
        }
        out
    }

    /// The trajectory's end, from the integration's.
    fn end(&self, out: Outcome<N>, escaped: bool) -> TrajectoryEnd<N> {
        let clamped = self.gear.clamped_until(out.t);
        let tau = self.shown(out.t);
        trajectory_end(Outcome { t: tau, ..out }, escaped, clamped)
    }
}

impl<const N: usize, H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>> System<N> for Landing<N, H> {
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.gear.rhs(t, y, dy)
    }
    fn next_time_event(&mut self, t: f64) -> Option<f64> {
        let mut next = self.next_switch.min(TAU);
        let phase = self.spec.section_phase;
        if phase > t && (self.strobe_due(phase) || self.frame == self.finish.0) {
            next = next.min(phase);
        }
        Some(next)
    }
    fn apply_time_event(&mut self, t: f64, y: &mut [f64; N]) -> ControlFlow<()> {
        let wrap = t == TAU;
        let (frame, phase) = if wrap { (self.frame + 1, 0.0) } else { (self.frame, t) };
        if (frame, phase) == self.finish {
            // The end: its strobe point, and nothing after it (a stiffness switch there is the
            // next run's, as before the clock wrapped).
            self.done = true;
            if wrap {
                self.move_frame(self.frame + 1);
                let _ = self.strobe(0.0, y);
                self.move_frame(self.frame - 1);
            } else {
                let _ = self.strobe(t, y);
            }
            return ControlFlow::Break(());
        }
        if t == self.next_switch {
            self.gear.apply_time_event(t, y)?;
            self.next_switch = self.gear.next_time_event(t).unwrap_or(f64::INFINITY);
        }
        if wrap {
            self.move_frame(self.frame + 1);
            self.gear.next_frame();
            self.wrapped = true;
            self.next_switch = self.gear.next_time_event(0.0).unwrap_or(f64::INFINITY);
            // A switch within rounding of the period's end falls on the new period's start.
            while self.next_switch <= 0.0 {
                self.gear.apply_time_event(0.0, y)?;
                self.next_switch = self.gear.next_time_event(0.0).unwrap_or(f64::INFINITY);
            }
            return self.strobe(0.0, y);
        }
        self.strobe(t, y)
    }
    fn time_after_event(&mut self, t: f64) -> f64 {
        if std::mem::take(&mut self.wrapped) { 0.0 } else { t }
    }
    #[inline]
    fn shown_time(&self, t: f64) -> f64 {
        self.shown(t)
    }
    fn event_count(&self) -> usize {
        self.gear.event_count()
    }
    #[inline]
    fn event(&self, i: usize, t: f64, y: &[f64; N]) -> f64 {
        self.gear.event(i, t, y)
    }
    #[inline]
    fn event_rate(&self, i: usize, t: f64, y: &[f64; N], dy: &[f64; N]) -> Option<f64> {
        self.gear.event_rate(i, t, y, dy)
    }
    fn apply_state_event(&mut self, i: usize, t: f64, y: &mut [f64; N]) -> ControlFlow<()> {
        self.gear.apply_state_event(i, t, y)
    }
}

impl<const N: usize, H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>> GearSystem<N> for Landing<N, H> {
    fn gear(&self) -> &Gear<N> {
        &self.gear
    }
}

/// Like [`simulate`], but the integration lands exactly on every strobe time
/// `τ_n = 2πn + section_phase`, and `hook(n, τ_n, y)` may change the state there. It sees every
/// `n` from 1 to the last, the transient's too (`spec.strobe_range()` are the recorded ones), and
/// `Break` stops the trajectory.
/// The strobe times coincide with the stiffness switches for the default stiffness, so landing
/// on them costs nothing extra there.
pub fn simulate_landed<const N: usize, H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>>(
    params: &ModelParams,
    seed: u64,
    spec: &RunSpec,
    integrator: impl Into<Integrator>,
    hook: H,
) -> TrajectoryEnd<N> {
    simulate_landed_from(params, seed, 0, spec, integrator, hook)
}

/// The time at which a run that continues after `offset` forcing periods of its realization's
/// clock starts: `τ = 0` for a fresh run (`offset = 0`), else the strobe time
/// `2π·offset + section_phase`, where the run it continues ended.
pub fn start_time(spec: &RunSpec, offset: u64) -> f64 {
    if offset == 0 { 0.0 } else { spec.strobe_time(offset) }
}

/// [`simulate_landed`] for a run that continues its realization's clock: it starts from
/// `(spec.x0, spec.v0)` at [`start_time`]`(spec, offset)`, its strobe `n` (as `hook` and
/// `spec` count them, from 1) is at `τ = 2π(offset + n) + section_phase`, and the meshing
/// stiffness is the one realization `seed` has at those times. A quasi-static sweep chains
/// runs this way, each starting where the last one ended.
pub fn simulate_landed_from<const N: usize, H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>>(
    params: &ModelParams,
    seed: u64,
    offset: u64,
    spec: &RunSpec,
    integrator: impl Into<Integrator>,
    hook: H,
) -> TrajectoryEnd<N> {
    simulate_landed_from_with_steps(params, seed, offset, spec, integrator, hook, |_: &Step<'_, N>| {})
}

/// [`simulate_landed_from`], also handing every accepted step (a smooth piece, with its dense
/// output) to `on_step`, before the strobe hook at its end runs.
pub fn simulate_landed_from_with_steps<const N: usize, H, S>(
    params: &ModelParams,
    seed: u64,
    offset: u64,
    spec: &RunSpec,
    integrator: impl Into<Integrator>,
    hook: H,
    on_step: S,
) -> TrajectoryEnd<N>
where
    H: FnMut(u64, f64, &mut [f64; N]) -> ControlFlow<()>,
    S: FnMut(&Step<'_, N>),
{
    let mut sys = Landing::new(params, seed, offset, spec, hook);
    let mut steps = StepsOnly(on_step);
    let mut watch = StepGuard::<N, _> {
        strobes: Grid::new(0.0, 1.0, 1, 0),
        escape: spec.escape,
        escaped: false,
        inner: &mut steps,
    };
    let mut integrator = integrator.into();
    integrator.options = state_controlled(&integrator.options);
    let out = sys.run(initial_state(spec), &integrator, &mut watch);
    sys.end(out, watch.escaped)
}

/// An observer of steps alone (the landed integration has no strobe grid).
struct StepsOnly<S>(S);

impl<const N: usize, S: FnMut(&Step<'_, N>)> TrajectoryObserver<N> for StepsOnly<S> {
    fn strobe(&mut self, _sample: Sample<N>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    fn step(&mut self, step: &Step<'_, N>) -> ControlFlow<()> {
        (self.0)(step);
        ControlFlow::Continue(())
    }
}

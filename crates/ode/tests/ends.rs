//! The integrator's other ends and corner cases (issue #14): the step budget, a step-size
//! underflow at a singularity, a start outside the initial mode, a state event on a time event
//! or on a step's end, landing on a time event without a step, and the error norm over the
//! leading components only.

use gearbif_ode::{Dense, NoObserver, Options, Status, System, integrate};
use std::ops::ControlFlow;

/// `y' = y²`, `y(0) = 1`: `y = 1/(1 − t)` blows up at `t = 1`.
struct Blowup;
impl System<1> for Blowup {
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = y[0] * y[0];
    }
}

#[test]
fn the_step_budget_ends_the_integration_with_max_steps() {
    let opts = Options { max_steps: 7, ..Options::default() };
    let out = integrate(&mut Blowup, 0.0, [1.0], 0.5, &opts, &mut NoObserver);
    assert_eq!(out.status, Status::MaxSteps);
    assert_eq!(out.stats.steps, 7);
    assert!(out.t > 0.0 && out.t < 0.5);
    // The state reached is the solution there, to the tolerance.
    assert!((out.y[0] - 1.0 / (1.0 - out.t)).abs() < 1e-6 * out.y[0], "{} at {}", out.y[0], out.t);
}

#[test]
fn a_singularity_ends_in_a_step_underflow_not_a_hang_or_a_nan() {
    let out = integrate(&mut Blowup, 0.0, [1.0], 2.0, &Options::default(), &mut NoObserver);
    assert_eq!(out.status, Status::StepUnderflow);
    // It got as near the blow-up as its tolerance resolves, with a finite state.
    assert!((out.t - 1.0).abs() < 1e-6, "t = {}", out.t);
    assert!(out.y[0].is_finite() && out.y[0] > 1e8);
}

/// `x' = v`, `v' = a(mode)`: mode 0 (`x ≥ 0`, accelerating at `+1`) and mode 1 (`x < 0`,
/// decelerating at `−1`), one event function, the boundary `x = 0`; and time events at the
/// listed times. It logs everything that happens to it.
struct Switch {
    mode: usize,
    times: Vec<f64>,
    next: usize,
    log: Vec<(&'static str, f64)>,
    /// `Break` on every state event (after logging it).
    stop: bool,
}

impl Switch {
    fn new(mode: usize, times: &[f64]) -> Self {
        Switch { mode, times: times.to_vec(), next: 0, log: Vec::new(), stop: false }
    }
}

impl System<2> for Switch {
    fn rhs(&self, _t: f64, _y: &[f64; 2], dy: &mut [f64; 2]) {
        *dy = [_y[1], if self.mode == 0 { 1.0 } else { -1.0 }];
    }
    fn next_time_event(&mut self, t: f64) -> Option<f64> {
        while self.next < self.times.len() && self.times[self.next] <= t {
            self.next += 1;
        }
        self.times.get(self.next).copied()
    }
    fn apply_time_event(&mut self, t: f64, _y: &mut [f64; 2]) -> ControlFlow<()> {
        self.log.push(("time", t));
        ControlFlow::Continue(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event(&self, _i: usize, _t: f64, y: &[f64; 2]) -> f64 {
        if self.mode == 0 { y[0] } else { -y[0] }
    }
    fn event_rate(&self, _i: usize, _t: f64, _y: &[f64; 2], dy: &[f64; 2]) -> Option<f64> {
        Some(if self.mode == 0 { dy[0] } else { -dy[0] })
    }
    fn apply_state_event(&mut self, _i: usize, t: f64, _y: &mut [f64; 2]) -> ControlFlow<()> {
        self.mode = 1 - self.mode;
        self.log.push(("state", t));
        if self.stop { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    }
}

#[test]
fn a_start_outside_the_initial_mode_switches_before_the_first_step() {
    // x(0) = −1 in mode 0 (valid only for x ≥ 0): the mode switches at t = 0, and the motion
    // is mode 1's, x = −1 − t²/2, never mode 0's, which would cross back at t = √2.
    let mut sys = Switch::new(0, &[]);
    let out = integrate(&mut sys, 0.0, [-1.0, 0.0], 2.0, &Options::default(), &mut NoObserver);
    assert_eq!(out.status, Status::Finished);
    assert_eq!(sys.log, vec![("state", 0.0)]);
    assert_eq!(out.stats.events, 1);
    assert!((out.y[0] - (-1.0 - 2.0)).abs() < 1e-12, "x(2) = {}", out.y[0]);
}

#[test]
fn a_start_that_no_mode_admits_is_chattering() {
    // A system whose event function stays negative whatever the mode: the start switches at
    // most MAX_EVENTS times and reports chattering, without a step and without hanging.
    struct Nowhere;
    impl System<1> for Nowhere {
        fn rhs(&self, _t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = 0.0;
        }
        fn event_count(&self) -> usize {
            1
        }
        fn event(&self, _i: usize, _t: f64, _y: &[f64; 1]) -> f64 {
            -1.0
        }
    }
    let out = integrate(&mut Nowhere, 0.0, [0.0], 1.0, &Options::default(), &mut NoObserver);
    assert_eq!(out.status, Status::Chattering);
    assert_eq!(out.stats.events, gearbif_ode::MAX_EVENTS as u64);
    assert_eq!((out.t, out.stats.steps), (0.0, 0));
}

#[test]
fn a_state_event_on_a_time_event_applies_each_once() {
    // Mode 1 from x = −1, v = 1.5: x = −1 + 1.5t − t²/2 reaches 0 at t = 1, where a time event
    // falls too. The step is clipped to land on the time event; the crossing is located on the
    // dense output within rounding of it (on either side). Each is applied once: no crossing is
    // lost behind the time event, and none is seen twice.
    let mut sys = Switch::new(1, &[1.0]);
    let mut steps = Vec::new();
    let out = integrate(&mut sys, 0.0, [-1.0, 1.5], 1.5, &Options::default(), &mut |d: &Dense<2>| {
        steps.push((d.t0(), d.t1()));
        ControlFlow::Continue(())
    });
    assert_eq!(out.status, Status::Finished);
    let mut kinds: Vec<&str> = sys.log.iter().map(|e| e.0).collect();
    kinds.sort();
    assert_eq!(kinds, ["state", "time"], "{:?}", sys.log);
    assert!(sys.log.contains(&("time", 1.0)), "landed exactly: {:?}", sys.log);
    let crossing = sys.log.iter().find(|e| e.0 == "state").unwrap().1;
    assert!((crossing - 1.0).abs() < 1e-13, "the crossing at t = 1: {crossing}");
    // After both, mode 0 from (0, 0.5): x = 0.5(t − 1) + (t − 1)²/2.
    let s = 0.5;
    assert!((out.y[0] - (0.5 * s + s * s / 2.0)).abs() < 1e-12, "x(1.5) = {}", out.y[0]);
    // The steps join up, to the time axis' resolution: a crossing found a rounding error
    // before the time event is followed by a landing on it without a step.
    let joined = |w: &[(f64, f64)]| (w[1].0 - w[0].1).abs() <= 8.0 * f64::EPSILON;
    assert!(steps.windows(2).all(joined), "the steps join up: {steps:?}");
}

#[test]
fn a_state_event_on_a_step_end_is_applied_after_the_step() {
    // Mode 1 from x = −1, v = 1.5 reaches x = 0 at t = 1. With fixed steps of 1/2 the crossing
    // falls on the end of the second step (to rounding): the step is kept whole, and the event
    // is applied there, once, with the integration going on in mode 0.
    let mut sys = Switch::new(1, &[]);
    let opts = Options { fixed_step: Some(0.5), ..Options::default() };
    let mut ends = Vec::new();
    let out = integrate(&mut sys, 0.0, [-1.0, 1.5], 2.0, &opts, &mut |d: &Dense<2>| {
        ends.push(d.t1());
        ControlFlow::Continue(())
    });
    assert_eq!(out.status, Status::Finished);
    assert_eq!(sys.log.len(), 1, "{:?}", sys.log);
    assert!((sys.log[0].1 - 1.0).abs() < 1e-13, "{:?}", sys.log);
    assert!(ends.iter().any(|&t| (t - 1.0).abs() < 1e-13), "a step ends on the crossing: {ends:?}");
    // Mode 0 from (0, 0.5) at t = 1: x(2) = 0.5 + 0.5 = 1.
    assert!((out.y[0] - 1.0).abs() < 1e-12, "x(2) = {}", out.y[0]);
}

#[test]
fn a_time_event_a_rounding_error_away_is_landed_on_without_a_step() {
    // Two time events one ulp apart: after landing on the first, the second is below the time
    // axis' resolution, so it is applied where the integration stands, with no step taken.
    let t1 = 1.0f64;
    let t2 = f64::from_bits(t1.to_bits() + 1);
    let mut sys = Switch::new(0, &[t1, t2]);
    let mut steps_at = Vec::new();
    let out = integrate(&mut sys, 0.0, [1.0, 0.0], 2.0, &Options::default(), &mut |d: &Dense<2>| {
        steps_at.push((d.t0(), d.t1()));
        ControlFlow::Continue(())
    });
    assert_eq!(out.status, Status::Finished);
    assert_eq!(sys.log, vec![("time", t1), ("time", t2)]);
    assert_eq!(out.stats.time_events, 2);
    assert!(!steps_at.iter().any(|&(a, b)| a == t1 && b == t2), "no step from t1 to t2: {steps_at:?}");
    assert!(steps_at.iter().any(|&(a, _)| a == t2), "the next step starts at t2");
    assert!((out.y[0] - 3.0).abs() < 1e-12, "x = 1 + t²/2 = 3 at t = 2, got {}", out.y[0]);
}

/// A state whose first component is smooth and whose second rides along with a stiff rate: its
/// steps must be those of the first alone when the error covers one component.
struct Rider;
impl System<2> for Rider {
    fn rhs(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = t.cos();
        dy[1] = 40.0 * (40.0 * t).cos() * y[1].signum();
    }
}
struct Alone;
impl System<1> for Alone {
    fn rhs(&self, t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = t.cos();
    }
}

#[test]
fn the_error_covers_the_leading_components_and_the_others_ride_along() {
    let steps = |opts: &Options| {
        let mut ts = Vec::new();
        let out = integrate(&mut Rider, 0.0, [0.0, 1.0], 10.0, opts, &mut |d: &Dense<2>| {
            ts.push(d.t1().to_bits());
            ControlFlow::Continue(())
        });
        (ts, out.y[0].to_bits())
    };
    let mut alone = Vec::new();
    let a = integrate(&mut Alone, 0.0, [0.0], 10.0, &Options::default(), &mut |d: &Dense<1>| {
        alone.push(d.t1().to_bits());
        ControlFlow::Continue(())
    });
    let led = Options { error_components: Some(1), ..Options::default() };
    assert_eq!(steps(&led), (alone.clone(), a.y[0].to_bits()), "the same steps and the same doubles");
    // The control: with the error over both, the rider steers the steps.
    let (all, _) = steps(&Options::default());
    assert!(all.len() > 3 * alone.len(), "{} steps vs {}", all.len(), alone.len());
    assert!(Options { error_components: Some(0), ..Options::default() }.validate().is_err());
}

//! State and time events: location accuracy, grazing double crossings, exact landings.

use gearbif_ode::{Dense, Options, Status, System, integrate};
use std::ops::ControlFlow;

/// `x'' = 2`, so `x(t) = (t − c)² − δ` exactly, with the event function `x` (the mode is valid
/// while `x ≥ 0`). The exact solution is a quadratic, so the stepper's error estimate is zero
/// and it takes the largest step allowed.
struct Parabola {
    rate: bool,
    events: Vec<f64>,
}

impl System<2> for Parabola {
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        *dy = [y[1], 2.0];
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event(&self, _i: usize, _t: f64, y: &[f64; 2]) -> f64 {
        y[0]
    }
    fn event_rate(&self, _i: usize, _t: f64, _y: &[f64; 2], dy: &[f64; 2]) -> Option<f64> {
        self.rate.then_some(dy[0])
    }
    fn apply_state_event(&mut self, _i: usize, t: f64, _y: &mut [f64; 2]) -> ControlFlow<()> {
        self.events.push(t);
        ControlFlow::Break(())
    }
}

fn parabola_start(c: f64, delta: f64) -> [f64; 2] {
    [c * c - delta, -2.0 * c]
}

#[test]
fn grazing_double_crossing_inside_one_step_is_found() {
    // x = (t − 0.6)² − 1e-4 dips below zero on (0.59, 0.61) and comes back, all inside the one
    // step [0, 2] that the stepper takes. The ends of the step are both positive, and so are
    // the interior sample nodes θ = 1/4, 1/2, 3/4: only the extremum check can see the dip.
    let (c, delta) = (0.6, 1e-4);
    let x = |t: f64| (t - c) * (t - c) - delta;
    assert!(x(0.0) > 0.0 && x(2.0) > 0.0);
    assert!([0.5, 1.0, 1.5].iter().all(|&t| x(t) > 0.0));

    let opts = Options { h0: Some(2.0), h_max: 2.0, ..Options::default() };
    let mut steps = Vec::new();
    let mut sys = Parabola { rate: true, events: Vec::new() };
    let out = integrate(&mut sys, 0.0, parabola_start(c, delta), 2.0, &opts, &mut |d: &Dense<2>| {
        steps.push((d.t0(), d.t1()));
        ControlFlow::Continue(())
    });
    assert_eq!(out.status, Status::Stopped);
    assert_eq!(out.stats.steps, 1, "one step of the unconstrained stepper");
    let exact = c - delta.sqrt();
    assert_eq!(sys.events.len(), 1);
    assert!((sys.events[0] - exact).abs() < 1e-13, "event at {} vs {exact}", sys.events[0]);
    assert_eq!(steps, vec![(0.0, sys.events[0])]);
}

#[test]
fn without_the_rate_the_same_dip_would_be_missed() {
    // The control for the test above: sign checks at the nodes alone do not see the dip, which
    // is why systems supply event rates.
    let (c, delta) = (0.6, 1e-4);
    let opts = Options { h0: Some(2.0), h_max: 2.0, ..Options::default() };
    let mut sys = Parabola { rate: false, events: Vec::new() };
    let out = integrate(&mut sys, 0.0, parabola_start(c, delta), 2.0, &opts, &mut gearbif_ode::NoObserver);
    assert_eq!(out.status, Status::Finished);
    assert!(sys.events.is_empty());
}

#[test]
fn a_deeper_crossing_is_found_by_the_nodes_alone() {
    let (c, delta) = (0.6, 0.09); // x < 0 on (0.3, 0.9), which holds the node t = 0.5
    let opts = Options { h0: Some(2.0), h_max: 2.0, ..Options::default() };
    let mut sys = Parabola { rate: false, events: Vec::new() };
    integrate(&mut sys, 0.0, parabola_start(c, delta), 2.0, &opts, &mut gearbif_ode::NoObserver);
    assert_eq!(sys.events.len(), 1);
    assert!((sys.events[0] - 0.3).abs() < 1e-13);
}

/// Exponential decay with time events at given instants that record the state there.
struct Decay {
    times: Vec<f64>,
    next: usize,
    landed: Vec<(f64, f64)>,
}

impl System<1> for Decay {
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = -y[0];
    }
    fn next_time_event(&mut self, t: f64) -> Option<f64> {
        while self.next < self.times.len() && self.times[self.next] <= t {
            self.next += 1;
        }
        self.times.get(self.next).copied()
    }
    fn apply_time_event(&mut self, t: f64, y: &mut [f64; 1]) -> ControlFlow<()> {
        self.landed.push((t, y[0]));
        ControlFlow::Continue(())
    }
}

#[test]
fn time_events_are_landed_on_exactly_and_do_not_reset_the_step() {
    let times: Vec<f64> = (1..50).map(|i| i as f64 * 0.37).collect();
    let mut sys = Decay { times: times.clone(), next: 0, landed: Vec::new() };
    let opts = Options::with_tolerances(1e-10, 1e-10);
    let mut sizes = Vec::new();
    let out = integrate(&mut sys, 0.0, [1.0], 20.0, &opts, &mut |d: &Dense<1>| {
        sizes.push(d.t1() - d.t0());
        ControlFlow::Continue(())
    });
    assert_eq!(out.status, Status::Finished);
    assert_eq!(out.stats.time_events, times.len() as u64);
    for (&(t, y), &te) in sys.landed.iter().zip(&times) {
        assert_eq!(t, te, "landed exactly");
        assert!((y - (-t).exp()).abs() < 1e-9);
    }
    // Steps keep their size across the events: no step after the first few is tiny.
    let smallest = sizes[5..].iter().copied().fold(f64::INFINITY, f64::min);
    let unclipped = integrate(
        &mut Decay { times: vec![], next: 0, landed: vec![] },
        0.0,
        [1.0],
        20.0,
        &opts,
        &mut gearbif_ode::NoObserver,
    );
    assert!(
        out.stats.steps < unclipped.stats.steps + 2 * times.len() as u64,
        "{} steps with events vs {} without",
        out.stats.steps,
        unclipped.stats.steps
    );
    assert!(smallest > 1e-3, "smallest step {smallest}");
}

/// A ball bouncing on the floor with restitution: its bounces accumulate in finite time.
struct Bouncing;
impl System<2> for Bouncing {
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        *dy = [y[1], -9.81];
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event(&self, _i: usize, _t: f64, y: &[f64; 2]) -> f64 {
        y[0]
    }
    fn event_rate(&self, _i: usize, _t: f64, _y: &[f64; 2], dy: &[f64; 2]) -> Option<f64> {
        Some(dy[0])
    }
    fn apply_state_event(&mut self, _i: usize, _t: f64, y: &mut [f64; 2]) -> ControlFlow<()> {
        y[0] = 0.0;
        y[1] *= -0.5;
        ControlFlow::Continue(())
    }
}

#[test]
fn chattering_is_reported_not_hung_on() {
    // Bounce times form a geometric series converging to t* = 2·sqrt(2h/g)·(1/(1−e)) − …;
    // the integrator must stop there with a status, not loop forever.
    let out =
        integrate(&mut Bouncing, 0.0, [1.0, 0.0], 100.0, &Options::default(), &mut gearbif_ode::NoObserver);
    assert_eq!(out.status, Status::Chattering);
    let t_star = (2.0f64 / 9.81).sqrt() * (1.0 + 2.0 * 0.5 / (1.0 - 0.5));
    assert!((out.t - t_star).abs() < 1e-3, "stopped at {} vs accumulation point {t_star}", out.t);
    assert!(out.stats.events >= 64);
}

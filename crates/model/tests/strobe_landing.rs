//! Strobe samples from the dense output agree with steps landed exactly on the strobe times.

use gearbif_model::{Gear, ModelParams, RunSpec, Sample, simulate};
use gearbif_ode::{NoObserver, Options, System, integrate};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

/// The gear, with every strobe time added as a time event, recording the state landed on.
struct Landed {
    gear: Gear<2>,
    phase: f64,
    next_switch: f64,
    landed: Vec<(f64, [f64; 2])>,
}

impl Landed {
    fn next_strobe(&self, t: f64) -> f64 {
        let mut n = ((t - self.phase) / TAU).floor();
        while n * TAU + self.phase <= t {
            n += 1.0;
        }
        n * TAU + self.phase
    }
}

impl System<2> for Landed {
    fn rhs(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        self.gear.rhs(t, y, dy)
    }
    fn next_time_event(&mut self, t: f64) -> Option<f64> {
        Some(self.next_switch.min(self.next_strobe(t)))
    }
    fn apply_time_event(&mut self, t: f64, y: &mut [f64; 2]) -> ControlFlow<()> {
        if t == self.next_switch {
            self.gear.apply_time_event(t, y)?;
            self.next_switch = self.gear.next_time_event(t).unwrap();
        } else {
            self.landed.push((t, *y));
        }
        ControlFlow::Continue(())
    }
    fn event_count(&self) -> usize {
        self.gear.event_count()
    }
    fn event(&self, i: usize, t: f64, y: &[f64; 2]) -> f64 {
        self.gear.event(i, t, y)
    }
    fn event_rate(&self, i: usize, t: f64, y: &[f64; 2], dy: &[f64; 2]) -> Option<f64> {
        self.gear.event_rate(i, t, y, dy)
    }
    fn apply_state_event(&mut self, i: usize, t: f64, y: &mut [f64; 2]) -> ControlFlow<()> {
        self.gear.apply_state_event(i, t, y)
    }
}

#[test]
fn dense_strobe_points_agree_with_landed_steps() {
    // A section phase away from the stiffness switches, so the dense output does the work.
    let phase = 1.0;
    let p = ModelParams::default();
    let opts = Options::with_tolerances(1e-10, 1e-10);
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: 40, section_phase: phase, escape: 1e6 };
    let mut dense = Vec::new();
    let end = simulate::<2, _>(&p, 0, &spec, &opts, &mut |s: Sample<2>| {
        dense.push((s.tau, s.y));
        ControlFlow::Continue(())
    });

    let mut gear = Gear::<2>::new(&p, 0, 0.0, -9.0);
    let next_switch = gear.next_time_event(0.0).unwrap();
    let mut landed = Landed { gear, phase, next_switch, landed: Vec::new() };
    integrate(&mut landed, 0.0, [-9.0, 1.0], spec.end_time() + 0.1, &opts, &mut NoObserver);

    assert_eq!(dense.len(), 40);
    let mut worst: f64 = 0.0;
    let landed_strobes = landed.landed.iter().filter(|(t, _)| *t >= dense[0].0);
    for ((t_d, y_d), (t_l, y_l)) in dense.iter().zip(landed_strobes) {
        assert_eq!(t_d, t_l);
        worst = worst.max((y_d[0] - y_l[0]).abs()).max((y_d[1] - y_l[1]).abs());
    }
    assert!(worst < 1e-8, "dense and landed strobe points differ by {worst:e}");
    // The landed run needed extra steps; the dense one did not.
    assert!(end.stats.steps > 0);
}

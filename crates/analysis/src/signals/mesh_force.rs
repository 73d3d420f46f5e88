//! The elastic mesh force `k(τ) g(x, η)` over a stretch of a trajectory: its time mean and its
//! largest value, over the continuous trajectory (for a pair's `mesh_force_mean_n`,
//! `mesh_force_max_n` and `dynamic_factor`, [`gearbif_model::PairScales::physical`]).
//!
//! Every step lies on one piece of `k` (the switches are landed on) and of `g` (the integrator
//! restarts at each edge crossing), so on a step `k g` is `k x`, `0` or `k (x + η)`: its
//! integral and its extremes are those of `x`, which the response meter computes exactly on
//! the step (the dense output's quartic, or the closed form), and `k` is the stiffness of the
//! realization at the step's middle ([`FieldProbe`]).

use crate::response::ResponseMeter;
use gearbif_model::gear_pair::ForceStats;
use gearbif_model::{Contact, FieldProbe, ModelParams, Step};

/// Accumulates `∫ k g dτ` and `max k g` over the steps in `[from, to]`.
#[derive(Debug, Clone)]
pub struct MeshForceMeter {
    probe: FieldProbe,
    eta: f64,
    from: f64,
    to: f64,
    integral: f64,
    time: f64,
    max: f64,
}

impl MeshForceMeter {
    /// A meter of `[from, to]` for realization `seed` of `params`.
    pub fn new(params: &ModelParams, seed: u64, from: f64, to: f64) -> Self {
        MeshForceMeter {
            probe: FieldProbe::new(params, seed, from),
            eta: params.eta,
            from,
            to,
            integral: 0.0,
            time: 0.0,
            max: f64::NEG_INFINITY,
        }
    }

    /// Takes in one accepted step.
    pub fn step<const N: usize>(&mut self, step: &Step<'_, N>) {
        let (a, b) = (step.t0().max(self.from), step.t1().min(self.to));
        if b <= a || b.is_nan() {
            return;
        }
        let mut meter = ResponseMeter::new(self.eta, a, b);
        meter.step(step);
        let Some(r) = meter.finish() else { return };
        let k = self.probe.k(0.5 * (a + b));
        let x_mid = step.at(0.5 * (a + b))[0];
        // g on the step's piece: x, 0 or x + η (its mean and its largest value).
        let (mean_g, max_g) = match Contact::of(x_mid, self.eta) {
            Contact::Drive => (r.x_mean, r.x_max),
            Contact::Gap => (0.0, 0.0),
            Contact::Back => (r.x_mean + self.eta, r.x_max + self.eta),
        };
        self.integral += k * mean_g * (b - a);
        self.time += b - a;
        self.max = self.max.max(k * max_g);
    }

    /// The mean and largest `k g` over what was seen, or `None` if no time of the stretch was.
    pub fn finish(&self) -> Option<ForceStats> {
        (self.time > 0.0).then(|| ForceStats { mean: self.integral / self.time, max: self.max })
    }
}

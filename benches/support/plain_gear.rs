//! The gear as a plain vector field for a solver without events, shared by the benchmark and
//! the `compare_dopri5` example.

use gearbif_model::{ModelParams, backlash};
use ode_solvers::Vector2;

/// The gear's equation as one smooth-looking vector field: `g` is evaluated from `x` and `k`
/// from `τ` at every stage.
pub struct PlainGear {
    damping: f64,
    inv_omega2: f64,
    b0: f64,
    b1: f64,
    eta: f64,
    theta: f64,
    period: f64,
    high_span: f64,
    k_max: f64,
    k_min: f64,
}

impl PlainGear {
    /// The ideal gear of `p`: the rectangular stiffness, cycle `j` high on
    /// `[j·P, j·P + d·P)` at `k_max`, `k_min` for the rest (no noise, no faults, `φ = 0`).
    pub fn new(p: &ModelParams) -> Self {
        let s = &p.stiffness;
        assert!(s.phase == 0.0 && !s.is_noisy() && s.fault.teeth.is_empty(), "the ideal gear only");
        PlainGear {
            damping: 2.0 * p.zeta / p.omega,
            inv_omega2: 1.0 / (p.omega * p.omega),
            b0: p.b0,
            b1: p.b1,
            eta: p.eta,
            theta: p.theta,
            period: s.period,
            high_span: s.duty * s.period,
            k_max: s.k_max,
            k_min: s.k_min,
        }
    }

    fn k(&self, t: f64) -> f64 {
        if t.rem_euclid(self.period) < self.high_span { self.k_max } else { self.k_min }
    }
}

impl ode_solvers::System<f64, Vector2<f64>> for PlainGear {
    fn system(&self, t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
        let (x, v) = (y[0], y[1]);
        dy[0] = v;
        dy[1] = (self.b0 + self.b1 * (t + self.theta).cos()) * self.inv_omega2
            - self.damping * v
            - self.k(t) * backlash(x, self.eta) * self.inv_omega2;
    }
}

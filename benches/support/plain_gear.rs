//! The gear as a plain vector field for a solver without events, shared by the benchmark and
//! the `compare_dopri5` example.

use gearbif_model::{ModelParams, backlash};
use ode_solvers::{Dopri5, OutputType, Vector2};
use std::f64::consts::TAU;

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

/// The plain DOPRI5 over `periods` forcing periods from `(x0, v0)`, with Hairer's default
/// controller (safety 0.9, β = 0.04, factors 0.2..10) and dense output every 2π.
///
/// ode_solvers 0.6.2 adds a dense point at `x_end` from whichever step ends when its running
/// output time comes within 1e-9 of `x_end`, extrapolating if that step ends short of it. Ending
/// a hair past the last strobe time keeps every dense point inside its step (the running output
/// time `Σ 2π` drifts from `n·2π` by far less than this margin). `Dopri5::new` allows 100,000
/// steps, too few for 3000 periods: this is the same controller with room for more.
pub fn peer_solver(
    params: &ModelParams,
    periods: u64,
    x0: f64,
    v0: f64,
    tol: f64,
) -> Dopri5<f64, Vector2<f64>, PlainGear> {
    let t_end = periods as f64 * TAU + 1e-6;
    Dopri5::from_param(
        PlainGear::new(params),
        0.0,
        t_end,
        TAU,
        Vector2::new(x0, v0),
        tol,
        tol,
        0.9,
        0.04,
        0.2,
        10.0,
        t_end,
        0.0,
        u32::MAX - 1,
        1000,
        OutputType::Dense,
    )
}

//! The p-fold strobe map of a deterministic gear as a function of one parameter, its
//! monodromy matrix, its parameter derivative, and a survey of the continuous orbit.

use crate::parameter::Parameter;
use gearbif_analysis::periodic::{OrbitError, finished, flow_map};
use gearbif_model::{Gear, Grid, Integrator, ModelParams, Step, StepObserver, integrate_gear};
use gearbif_ode::{NoObserver, roots::illinois};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

/// The relative step of the central difference `∂F/∂λ ≈ (F(λ+h) − F(λ−h)) / 2h`,
/// `h = FD_STEP · max(1, |λ|)`, the same for both methods: its truncation error `O(h²)` is far
/// below the map's own error over `h` (about `1e-4` relative with Dormand–Prince at
/// `rtol = 1e-10`, round-off `1e-10` with the exact method). The derivative only steers
/// Newton's iteration and the tangent; the orbits it converges to and every located point are
/// set by the map itself.
pub const FD_STEP: f64 = 1e-6;

/// The largest period the gear's own forcing-and-stiffness cycle may have, in forcing periods.
pub const MAX_BASE_PERIOD: usize = 10_000;

/// A deterministic gear with one free parameter.
#[derive(Debug, Clone)]
pub struct Problem {
    pub base: ModelParams,
    pub parameter: Parameter,
    /// The method and tolerances every map, survey and settling run uses.
    pub integrator: Integrator,
    pub section_phase: f64,
    /// `m`: the gear is periodic with `2πm` (1 for the ideal gear; `Z` for a broken tooth on a
    /// wheel of `Z` teeth meshing once per forcing period). Orbit periods are multiples of it.
    pub base_period: usize,
    /// The escape bound on `|x|` and `|v|`.
    pub escape: f64,
}

/// What a trajectory does over one orbit: its strobe points, its extremes and crossings.
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The `p` strobe points in time order, starting from the followed one.
    pub points: Vec<[f64; 2]>,
    /// The extremes of `x` over the continuous trajectory.
    pub x_min: f64,
    pub x_max: f64,
    /// Crossings of `x = 0` (drive flank) and `x = −η` (back flank), both ways, per orbit.
    pub crossings: [u32; 2],
    /// For each edge, the signed distance of the local extremum of `x` nearest to it: positive
    /// when the extremum turns back before the edge, negative when it lies beyond it. Its zero
    /// is a grazing. `+∞` without extrema.
    pub margins: [f64; 2],
    /// For each edge, the time `τ` of that nearest extremum (`NaN` without extrema): where a
    /// grazing curve's extremum touches its edge, and so where its `x''` is read.
    pub extremum_times: [f64; 2],
}

impl Problem {
    /// The model at parameter value `lambda`.
    pub fn params(&self, lambda: f64) -> ModelParams {
        self.parameter.set(&self.base, lambda)
    }

    fn t0(&self) -> f64 {
        self.section_phase
    }

    fn t1(&self, p: usize) -> f64 {
        p as f64 * TAU + self.section_phase
    }

    /// `(F^p(y), M)` at `lambda`, with the monodromy matrix from the tangent dynamics.
    pub fn map(&self, y: [f64; 2], lambda: f64, p: usize) -> Result<([f64; 2], [[f64; 2]; 2]), OrbitError> {
        let (fy, m) = flow_map(&self.params(lambda), 0, self.section_phase, 0, p, y, &self.integrator)?;
        self.inside(fy, self.t1(p))?;
        Ok((fy, m))
    }

    /// `Ok` when `y` (reached at `tau`) is within the escape bound.
    fn inside(&self, y: [f64; 2], tau: f64) -> Result<(), OrbitError> {
        if y[0].abs().max(y[1].abs()) <= self.escape {
            Ok(())
        } else {
            Err(OrbitError::Escaped { bound: self.escape, tau })
        }
    }

    /// `F^p(y)` at `lambda` without the tangent dynamics.
    pub fn map_only(&self, y: [f64; 2], lambda: f64, p: usize) -> Result<[f64; 2], OrbitError> {
        let params = self.params(lambda);
        let mut gear = Gear::<2>::new(&params, 0, self.t0(), y[0]);
        let out = integrate_gear(&mut gear, self.t0(), y, self.t1(p), &self.integrator, &mut NoObserver);
        finished(&out)?;
        self.inside(out.y, out.t)?;
        Ok(out.y)
    }

    /// `∂F^p/∂λ` by a central difference (see [`FD_STEP`]).
    pub fn param_derivative(&self, y: [f64; 2], lambda: f64, p: usize) -> Result<[f64; 2], OrbitError> {
        let h = FD_STEP * lambda.abs().max(1.0);
        let up = self.map_only(y, lambda + h, p)?;
        let down = self.map_only(y, lambda - h, p)?;
        Ok([(up[0] - down[0]) / (2.0 * h), (up[1] - down[1]) / (2.0 * h)])
    }

    /// Integrates the orbit through `y` over `p` periods and surveys it.
    pub fn survey(&self, y: [f64; 2], lambda: f64, p: usize) -> Result<Survey, OrbitError> {
        let params = self.params(lambda);
        let mut gear = Gear::<2>::new(&params, 0, self.t0(), y[0]);
        let mut obs = SurveyObserver::new(params.eta, self.section_phase, p, y);
        let out = integrate_gear(&mut gear, self.t0(), y, self.t1(p), &self.integrator, &mut obs);
        finished(&out)?;
        self.inside(out.y, out.t)?;
        Ok(obs.finish())
    }
}

/// The smallest `m ≥ 1` such that `2πm` is a whole number of the stiffness's repeats (the mesh
/// period `P`, or `Z·P` with broken teeth), or `None` if there is none up to
/// [`MAX_BASE_PERIOD`].
pub fn base_period(model: &ModelParams) -> Option<usize> {
    let s = &model.stiffness;
    // A missing pulse of severity 0 changes nothing.
    let harmless = s.fault.kind == gearbif_model::FaultKind::MissingPulse && s.fault.severity == 0.0;
    let faulty = !s.fault.teeth.is_empty() && !harmless;
    let repeat = if faulty { s.period * s.wheel_teeth as f64 } else { s.period };
    (1..=MAX_BASE_PERIOD).find(|&m| {
        let q = m as f64 * TAU / repeat;
        q >= 0.5 && (q - q.round()).abs() < 1e-9 * q.max(1.0)
    })
}

/// The base period of the gear over a continuation in `parameter`: that of the fault even
/// where the continued severity passes 0, since a `Z`-periodic orbit stays one there.
pub fn base_period_over(model: &ModelParams, parameter: &Parameter) -> Option<usize> {
    if parameter.path() == "model.stiffness.fault.severity" {
        base_period(&parameter.set(model, 1.0))
    } else {
        base_period(model)
    }
}

struct SurveyObserver {
    eta: f64,
    strobes: Grid,
    points: Vec<[f64; 2]>,
    x_min: f64,
    x_max: f64,
    side: [bool; 2],
    crossings: [u32; 2],
    margins: [f64; 2],
    extremum_times: [f64; 2],
}

/// Which side of each edge `x` is on: `x > 0` (drive contact) and `x < −η` (back contact).
fn sides(x: f64, eta: f64) -> [bool; 2] {
    [x > 0.0, x < -eta]
}

impl SurveyObserver {
    fn new(eta: f64, section_phase: f64, p: usize, y: [f64; 2]) -> Self {
        SurveyObserver {
            eta,
            strobes: Grid::new(section_phase, TAU, 0, p as u64 - 1),
            points: Vec::with_capacity(p),
            x_min: y[0],
            x_max: y[0],
            side: sides(y[0], eta),
            crossings: [0, 0],
            margins: [f64::INFINITY; 2],
            extremum_times: [f64::NAN; 2],
        }
    }

    fn extremum(&mut self, t: f64, x: f64, minimum: bool) {
        self.x_min = self.x_min.min(x);
        self.x_max = self.x_max.max(x);
        for (i, edge) in [0.0, -self.eta].into_iter().enumerate() {
            let m = if minimum { x - edge } else { edge - x };
            if m.abs() < self.margins[i].abs() {
                self.margins[i] = m;
                self.extremum_times[i] = t;
            }
        }
    }

    fn finish(self) -> Survey {
        Survey {
            points: self.points,
            x_min: self.x_min,
            x_max: self.x_max,
            crossings: self.crossings,
            margins: self.margins,
            extremum_times: self.extremum_times,
        }
    }
}

/// Nodes per unit of τ (at least [`MIN_NODES`] per step) where the sign of `v` is checked for
/// extrema of `x`: a closed-form piece can span a whole stiffness phase, a Dormand–Prince step
/// a fraction of it, and neither may hide two turns of `x` between two nodes.
const NODES_PER_TAU: f64 = 4.0;
const MIN_NODES: usize = 4;

/// A step's middle this close to an edge (relative to `1 + η`) says nothing of its side.
const ON_EDGE: f64 = 1e-12;

impl StepObserver<2> for SurveyObserver {
    fn step(&mut self, step: &Step<'_, 2>) -> ControlFlow<()> {
        let points = &mut self.points;
        let _ = self.strobes.sample(step, |s| {
            points.push(s.y);
            ControlFlow::Continue(())
        });
        let (t0, t1) = (step.t0(), step.t1());
        let nodes = ((t1 - t0) * NODES_PER_TAU).ceil().max(MIN_NODES as f64) as usize;
        let v = |t: f64| step.at(t)[1];
        let mut t_a = t0;
        let mut v_a = step.y0()[1];
        for j in 1..=nodes {
            let t_b = if j == nodes { t1 } else { t0 + (t1 - t0) * j as f64 / nodes as f64 };
            let v_b = if j == nodes { step.y1()[1] } else { v(t_b) };
            // An extremum of x where v changes sign: a minimum from v < 0, a maximum from v > 0.
            if (v_a < 0.0 && v_b >= 0.0) || (v_a > 0.0 && v_b <= 0.0) {
                let minimum = v_a < 0.0;
                let s = if minimum { -1.0 } else { 1.0 };
                let tol = 1e-15 * t1.abs().max(1.0);
                let (lo, hi) = illinois(|t| s * v(t), t_a, t_b, s * v_a, s * v_b - f64::MIN_POSITIVE, tol);
                let t = 0.5 * (lo + hi);
                self.extremum(t, step.at(t)[0], minimum);
            }
            t_a = t_b;
            v_a = v_b;
        }
        let x1 = step.y1()[0];
        self.x_min = self.x_min.min(x1);
        self.x_max = self.x_max.max(x1);
        // No step straddles an edge (both methods stop at each crossing), so the side of its
        // middle is the side of the whole step; its ends may lie on the edge, either side of it
        // by round-off, and must not count a crossing and its return.
        let x_mid = step.at(0.5 * (t0 + t1))[0];
        let now = sides(x_mid, self.eta);
        for (e, edge) in [0.0, -self.eta].into_iter().enumerate() {
            if now[e] != self.side[e] && (x_mid - edge).abs() > ON_EDGE * (1.0 + self.eta) {
                self.crossings[e] += 1;
                self.side[e] = now[e];
            }
        }
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_base_period_of_faults_is_the_wheel() {
        let mut m = ModelParams::default();
        assert_eq!(base_period(&m), Some(1));
        m.stiffness.fault.teeth = vec![0];
        assert_eq!(base_period(&m), Some(50));
        m.stiffness.period = TAU / 2.0; // two meshes per forcing period: 25 forcing periods
        assert_eq!(base_period(&m), Some(25));
        m.stiffness.period = 1.0; // irrational against 2π
        assert_eq!(base_period(&m), None);
    }
}

//! How a trajectory of the gear is integrated: the method, its settings, and the one interface
//! through which observers see the solution whatever the method.
//!
//! - [`Method::Dopri5`]: adaptive Dormand–Prince 5(4) from [`gearbif_ode`];
//! - [`Method::Exact`]: closed-form propagation between kinks ([`crate::exact`]).
//!
//! Both hand each smooth stretch of the solution to a [`StepObserver`] as a [`Step`], which can
//! be evaluated anywhere on its interval (the dense output, or the closed form), so strobe
//! sampling, time series and the tangent dynamics need not know which method ran.

use crate::exact;
use crate::gear::Gear;
use gearbif_ode::{Dense, NoObserver, Observer, Options, Outcome, System, integrate};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// The integration method, as `[integrator] method` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) (the default).
    #[default]
    Dopri5,
    /// Closed-form propagation piece by piece.
    Exact,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Exact => "exact",
        }
    }

    /// Reads `"dopri5"` or `"exact"`.
    pub fn parse(s: &str) -> Result<Method, String> {
        match s {
            "dopri5" => Ok(Method::Dopri5),
            "exact" => Ok(Method::Exact),
            _ => Err(format!("unknown integration method {s:?}: expected \"dopri5\" or \"exact\"")),
        }
    }

    /// Whether this method can integrate a gear with damping ratio `zeta`. The exact method
    /// needs `ζ > 0`: undamped, a piece at resonance (`k/ω² = 1`, which amplitude noise can hit)
    /// has no harmonic particular solution of the form the closed form uses.
    pub fn supports_zeta(self, zeta: f64) -> Result<(), String> {
        if self == Method::Exact && zeta <= 0.0 {
            return Err(format!(
                "the exact method needs damping zeta > 0 (got {zeta}): an undamped piece at resonance \
                 has no closed form of the kind it uses; use method = \"dopri5\""
            ));
        }
        Ok(())
    }
}

/// The largest harmonic amplitude `f₁/√((a − 1)² + c²)` of a piece (`a = k/ω²`, `c = 2ζ/ω`,
/// `f₁ = B₁/ω²`) the exact method accepts. Near resonance (`a → 1`) with light damping a piece's
/// state is written as the response from rest to the forcing (no particular solution of that
/// size to cancel, see [`crate::exact::Piece`]), which keeps its digits (7e-15 from a 60-digit
/// reference at ω = 1, ζ = 1e-6, amplitude 2e6, where the particular solution's form was off
/// by 5.8e-9); but the crossing search's bounds on the derivatives of `x` grow with the
/// amplitude, and at 2e8 (ζ = 1e-8) its steps fell below the resolution of the time axis.
/// Beyond this limit the method refuses, with a reason naming `model.zeta`.
pub const MAX_HARMONIC_AMPLITUDE: f64 = 1e7;

/// `f₁/√((a − 1)² + c²)`, the harmonic particular solution's amplitude on a piece of stiffness
/// `k` (the gap's is that of `k = 0`).
pub fn harmonic_amplitude(params: &crate::ModelParams, k: f64) -> f64 {
    let w2 = params.omega * params.omega;
    let (a, c, f1) = (k / w2, 2.0 * params.zeta / params.omega, params.b1 / w2);
    f1.abs() / ((a - 1.0) * (a - 1.0) + c * c).sqrt()
}

impl Method {
    /// Whether the exact method's double-precision closed form holds for every piece these
    /// parameters can produce (see [`MAX_HARMONIC_AMPLITUDE`]): a reason naming `model.zeta`
    /// where a contact piece is at or near resonance (`k/ω² ≈ 1`) and too lightly damped.
    /// Dormand–Prince is not limited so.
    pub fn supports_model(self, params: &crate::ModelParams) -> Result<(), String> {
        if self != Method::Exact {
            return Ok(());
        }
        let s = &params.stiffness;
        let w2 = params.omega * params.omega;
        // The stiffnesses a piece can have: the two levels, a broken tooth's, no contact; with
        // amplitude noise any k_hi in a wide band about k_max (clamped at 0).
        let mut ks = vec![s.k_max, s.k_min, 0.0, s.k_max - s.fault.severity * (s.k_max - s.k_min)];
        let sigma = s.sigma_k_abs();
        if sigma > 0.0 {
            let (lo, hi) = ((s.k_max - 8.0 * sigma).max(0.0), s.k_max + 8.0 * sigma);
            ks.extend([lo, hi]);
            if (lo..=hi).contains(&w2) {
                ks.push(w2);
            }
        }
        let (k, amp) = ks
            .iter()
            .map(|&k| (k, harmonic_amplitude(params, k)))
            .fold((0.0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
        if amp > MAX_HARMONIC_AMPLITUDE {
            return Err(format!(
                "model.zeta = {}: a contact piece of stiffness {k} is at or near resonance \
                 (k/omega^2 = {:.6}) with damping too light for the exact method's double-precision \
                 closed form (its harmonic part's amplitude {amp:.3e} exceeds {MAX_HARMONIC_AMPLITUDE:e}, \
                 past which its crossing search cannot resolve the piece); use method = \"dopri5\" or more damping",
                params.zeta,
                k / w2
            ));
        }
        Ok(())
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The method and its settings. The exact method uses of `options` only the step budget
/// (`max_steps`, counted in pieces) and the chattering guard.
///
/// Every function that integrates the gear takes `impl Into<Integrator>`, so a bare
/// `&gearbif_ode::Options` still means Dormand–Prince with those options.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Integrator {
    pub method: Method,
    pub options: Options,
}

impl Integrator {
    /// Dormand–Prince with these tolerances, stepping to each located edge crossing.
    pub fn dopri5(rtol: f64, atol: f64) -> Self {
        Integrator::new(Method::Dopri5, rtol, atol)
    }

    /// The exact method.
    pub fn exact() -> Self {
        Integrator { method: Method::Exact, options: Options::default() }
    }

    /// `method` with these tolerances (which the exact method does not need). Dormand–Prince
    /// takes a real step to each located edge crossing (`Options::real_step_events`), so its
    /// error follows the tolerance down to 1e-12.
    pub fn new(method: Method, rtol: f64, atol: f64) -> Self {
        let options = Options { real_step_events: true, ..Options::with_tolerances(rtol, atol) };
        Integrator { method, options }
    }
}

impl From<Options> for Integrator {
    fn from(options: Options) -> Self {
        Integrator { method: Method::Dopri5, options }
    }
}

impl From<&Options> for Integrator {
    fn from(options: &Options) -> Self {
        Integrator { method: Method::Dopri5, options: options.clone() }
    }
}

impl From<&Integrator> for Integrator {
    fn from(i: &Integrator) -> Self {
        i.clone()
    }
}

/// One smooth stretch of the solution on `[t0, t1]`, as either method produced it.
#[derive(Debug, Clone, Copy)]
pub enum Step<'a, const N: usize> {
    /// A Dormand–Prince step with its fourth-order dense output.
    Dopri5(&'a Dense<N>),
    /// A closed-form piece, exact everywhere on its interval.
    Exact(&'a exact::Span<N>),
}

impl<const N: usize> Step<'_, N> {
    /// Start of the stretch.
    pub fn t0(&self) -> f64 {
        match self {
            Step::Dopri5(d) => d.t0(),
            Step::Exact(s) => s.t0(),
        }
    }

    /// End of the stretch.
    pub fn t1(&self) -> f64 {
        match self {
            Step::Dopri5(d) => d.t1(),
            Step::Exact(s) => s.t1(),
        }
    }

    /// The state at `t ∈ [t0, t1]`; at `t1` it is the state the integration continues from.
    #[inline]
    pub fn at(&self, t: f64) -> [f64; N] {
        match self {
            Step::Dopri5(d) => d.at(t),
            Step::Exact(s) => s.at(t),
        }
    }

    /// The state at the start.
    pub fn y0(&self) -> [f64; N] {
        match self {
            Step::Dopri5(d) => *d.y0(),
            Step::Exact(s) => s.y0(),
        }
    }

    /// The state at the end.
    pub fn y1(&self) -> [f64; N] {
        match self {
            Step::Dopri5(d) => *d.y1(),
            Step::Exact(s) => s.y1(),
        }
    }
}

/// Watches the smooth stretches of a solution.
pub trait StepObserver<const N: usize> {
    /// Called once per stretch, before any event at its end is applied; `Break` stops the
    /// integration at `step.t1()`.
    fn step(&mut self, step: &Step<'_, N>) -> ControlFlow<()>;
}

impl<const N: usize, F: FnMut(&Step<'_, N>) -> ControlFlow<()>> StepObserver<N> for F {
    fn step(&mut self, step: &Step<'_, N>) -> ControlFlow<()> {
        self(step)
    }
}

impl<const N: usize> StepObserver<N> for NoObserver {
    fn step(&mut self, _step: &Step<'_, N>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// A system built on the gear: the gear itself, or the gear with extra time events. The exact
/// method reads the linear piece in force from [`GearSystem::gear`] and takes every other
/// time event and mode switch through [`System`].
pub trait GearSystem<const N: usize>: System<N> {
    fn gear(&self) -> &Gear<N>;
}

impl<const N: usize> GearSystem<N> for Gear<N> {
    fn gear(&self) -> &Gear<N> {
        self
    }
}

/// Dormand–Prince's dense output seen as a [`Step`].
struct DenseSteps<'a, O>(&'a mut O);

impl<const N: usize, O: StepObserver<N>> Observer<N> for DenseSteps<'_, O> {
    fn step(&mut self, dense: &Dense<N>) -> ControlFlow<()> {
        self.0.step(&Step::Dopri5(dense))
    }
}

/// Integrates a gear system from `(t0, y0)` to `t_end` with the chosen method, handing every
/// smooth stretch to `observer`. The system must be in the mode valid at `y0`.
pub fn integrate_gear<const N: usize, S: GearSystem<N>, O: StepObserver<N>>(
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    integrator: &Integrator,
    observer: &mut O,
) -> Outcome<N> {
    match integrator.method {
        Method::Dopri5 => integrate(sys, t0, y0, t_end, &integrator.options, &mut DenseSteps(observer)),
        Method::Exact => exact::propagate(sys, t0, y0, t_end, &integrator.options, observer),
    }
}

/// The flow of the gear of realization `seed` from `(t0, y0)` to `t1`, with the tangent
/// dynamics when `N = 6` (`y0[2..]` then holds the initial fundamental matrix by columns).
pub fn flow<const N: usize>(
    params: &crate::ModelParams,
    seed: u64,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    integrator: impl Into<Integrator>,
) -> Outcome<N> {
    let mut gear = Gear::<N>::new(params, seed, t0, y0[0]);
    integrate_gear(&mut gear, t0, y0, t1, &integrator.into(), &mut NoObserver)
}

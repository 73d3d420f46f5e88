//! # gearbif-model
//!
//! The one-stage gear pair of Litak & Friswell (2005) with backlash and a time-varying meshing
//! stiffness that may be noisy or faulty:
//!
//! ```text
//! x'' + (2ζ/ω) x' + k(τ) g(x, η) / ω²  =  (B0 + B1 cos(τ + Θ)) / ω²
//! ```
//!
//! - [`params`]: every parameter, with the paper's defaults, and validation that names the key;
//! - [`backlash`] and [`Contact`]: the piecewise-linear `g(x, η)`;
//! - [`stiffness`]: `k(τ)` as a lazy stream of constant pieces, seeded per realization, with
//!   pitch and amplitude noise (per cycle or per tooth) and broken teeth;
//! - [`Gear`]: the vector field, its Jacobian and its modes, for [`gearbif_ode`]; the one
//!   formula for `x''` is [`EquationOfMotion`], which [`FieldProbe`] evaluates for observers
//!   (the acceleration and the elastic mesh force along a solution);
//! - [`Integrator`]: the method ([`Method::Dopri5`] or [`Method::Exact`], closed-form
//!   propagation between kinks, in [`exact`]) and its settings; either hands the observers a
//!   [`Step`] they can evaluate anywhere;
//! - [`gear_pair`]: a real pair in SI units ([`GearPair`], the `[gear]` keys) mapped to these
//!   parameters and back, and a response turned into µm and N;
//! - [`simulate`]: one trajectory with its stroboscopic samples;
//! - [`Regime`]: no-impact, single-sided or double-sided, from a response's smallest `x`.
//!
//! ```
//! use gearbif_model::{simulate, ModelParams, RunSpec, Sample};
//! use gearbif_ode::Options;
//! use std::ops::ControlFlow;
//!
//! let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 10, record: 5, section_phase: 0.0, escape: 1e6 };
//! let mut strobe = Vec::new();
//! let end = simulate::<2, _>(&ModelParams::default(), 1, &spec, &Options::default(), &mut |s: Sample<2>| {
//!     strobe.push(s.y);
//!     ControlFlow::Continue(())
//! });
//! assert_eq!(end.status.as_str(), "ok");
//! assert_eq!(strobe.len(), 5);
//! ```

pub mod exact;
mod gear;
pub mod gear_pair;
mod method;
pub mod params;
mod probe;
pub mod regime;
pub mod stiffness;
mod trajectory;

pub use gear::{Contact, EquationOfMotion, Gear, backlash};
pub use gear_pair::{GearMapping, GearPair, PairScales};
pub use method::{
    GearSystem, Integrator, MAX_HARMONIC_AMPLITUDE, Method, Step, StepObserver, flow, harmonic_amplitude,
    integrate_gear,
};
pub use params::{FaultKind, FaultParams, ModelParams, NoiseMode, ParamError, StiffnessParams};
pub use probe::FieldProbe;
pub use regime::Regime;
pub use stiffness::{Segment, StiffnessStream};
pub use trajectory::{
    Grid, RunSpec, Sample, TrajectoryEnd, TrajectoryObserver, TrajectoryStatus, simulate, simulate_landed,
    simulate_landed_from, simulate_landed_from_with_steps, start_time,
};

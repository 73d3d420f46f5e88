//! # gearbif-analysis
//!
//! What a trajectory of the gear settles on, from its stroboscopic section:
//!
//! - [`tangent`]: the tangent dynamics re-orthonormalised by QR (faer) once per forcing period,
//!   giving the Lyapunov spectrum; `λ_max + λ_min = −2ζ/ω` holds for every trajectory;
//! - [`periodic`]: the smallest period of the strobe sequence, Newton shooting on the p-fold
//!   stroboscopic map with the monodromy matrix, and the Floquet multipliers;
//! - [`label`]: `periodic`, `quasiperiodic`, `chaotic` or `unresolved`, with documented
//!   thresholds (`docs/analysis.md`).
//!
//! ```
//! use gearbif_analysis::{label, tangent::run_tangent, Label, Thresholds};
//! use gearbif_model::{ModelParams, RunSpec};
//! use gearbif_ode::Options;
//! use std::ops::ControlFlow;
//!
//! let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 300, record: 60, section_phase: 0.0, escape: 1e6 };
//! let (mut points, mut logs) = (Vec::new(), Vec::new());
//! run_tangent(&ModelParams::default(), 0, &spec, &Options::default(), |p| {
//!     if p.n > spec.transient {
//!         points.push([p.x, p.v]);
//!         logs.push(p.log_stretch);
//!     }
//!     ControlFlow::Continue(())
//! });
//! let (l, period) = label(&points, Some(&logs), &Thresholds::default());
//! assert_eq!((l, period), (Label::Periodic, Some(3)));
//! ```

pub mod label;
pub mod periodic;
pub mod tangent;

pub use label::{Label, Thresholds, exponents, label};
pub use periodic::{Orbit, detect_period, refine_orbit};

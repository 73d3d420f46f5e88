//! # gearbif-analysis
//!
//! What a trajectory of the gear settles on, from its stroboscopic section:
//!
//! - [`tangent`]: the tangent dynamics re-orthonormalised by QR (faer) once per forcing period,
//!   giving the Lyapunov spectrum; `λ_max + λ_min = −2ζ/ω` holds for every trajectory;
//! - [`periodic`]: the smallest period of the strobe sequence, Newton shooting on the p-fold
//!   stroboscopic map with the monodromy matrix, and the Floquet multipliers;
//! - [`label`]: `periodic`, `quasiperiodic`, `chaotic` or `unresolved` (with a [`Reason`]),
//!   with documented thresholds (`docs/analysis.md`); [`circle`]: the invariant-circle test that
//!   `quasiperiodic` needs;
//! - [`features`] and [`catalogue`]: trajectories grouped into attractors per sweep point
//!   (orbits up to a cyclic shift, other attractors by the overlap of their occupied cells),
//!   with deterministic ids, and early stopping once a trajectory is certain of one; [`ends`]:
//!   what a run's end says (it ended on an orbit, converges onto one, settled without a jump),
//!   the only way a run the labeller leaves unresolved joins an attractor;
//! - [`matching`]: those attractors joined along the sweep axes by the distance between their
//!   sets, so an attractor that moves with the parameters keeps one id;
//! - [`windows`]: windows of noisy trajectories labelled against the ideal gear's attractors,
//!   and their jumps;
//! - [`response`]: the impact regime, contact fractions, impacts, RMS and range of `x` over the
//!   continuous trajectory (SPEC §10), summed from the [`moments`] of each step or piece;
//! - [`signals`]: the order spectra of `x` and `x''` over whole wheel revolutions (FFT),
//!   the fault indicators of gear diagnostics, and the elastic mesh force (SPEC §12).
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

pub mod catalogue;
pub mod circle;
pub mod ends;
pub mod features;
pub mod label;
pub mod mapper;
pub mod matching;
pub mod moments;
pub mod periodic;
pub mod response;
pub mod signals;
pub mod tangent;
pub mod windows;

pub use catalogue::{Attractor, Catalogue, EarlyStop, Joined, MatchSettings, Origin, StopReason};
pub use ends::Convergence;
pub use features::Features;
pub use label::{Label, Reason, Thresholds, Verdict, classify, exponents, label, lyapunov_stderr};
pub use mapper::{Clock, Mapped, MapperSettings, Watch, map_link, map_trajectory, map_trajectory_from};
pub use matching::{Matching, match_along_axes, merge_within_points, set_distance};
pub use periodic::{Orbit, detect_period, detect_revolution_period, refine_orbit};
pub use response::{Response, ResponseMeter, ResponseWatch};
pub use windows::{JumpStats, Window, WindowKind, WindowMatch, jump_stats, label_window};

//! # gearbif-ode
//!
//! An explicit Dormand–Prince 5(4) integrator for piecewise-smooth systems, knowing nothing of
//! gears: first-same-as-last stages, Hairer's fourth-order dense output, PI step control on the
//! mixed tolerance `atol + rtol·|y|`, and generic over the state dimension `N`.
//!
//! A problem is a [`System`]: a vector field per mode, the *time events* at which the field
//! changes (landed on exactly, with the step size kept across them), and *state events*, the
//! boundaries of the modes (located on the dense output, with a check for grazing double
//! crossings inside a step, and restarted from). What to do with the solution is an
//! [`Observer`], which sees every accepted step's dense output. The counts of work come back in
//! [`Stats`].
//!
//! ```
//! use gearbif_ode::{integrate, Options, Status, System};
//! use std::ops::ControlFlow;
//!
//! /// A falling ball, `x'' = −1`, that stops when it reaches the floor `x = 0`.
//! struct Ball;
//! impl System<2> for Ball {
//!     fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
//!         *dy = [y[1], -1.0];
//!     }
//!     fn event_count(&self) -> usize { 1 }
//!     fn event(&self, _i: usize, _t: f64, y: &[f64; 2]) -> f64 { y[0] }
//!     fn apply_state_event(&mut self, _i: usize, _t: f64, _y: &mut [f64; 2]) -> ControlFlow<()> {
//!         ControlFlow::Break(())
//!     }
//! }
//!
//! let mut steps = 0;
//! let out = integrate(&mut Ball, 0.0, [2.0, 0.0], 10.0, &Options::default(), &mut |_: &_| {
//!     steps += 1;
//!     ControlFlow::Continue(())
//! });
//! assert_eq!(out.status, Status::Stopped);
//! assert!((out.t - 2.0).abs() < 1e-13); // x = 2 − t²/2 reaches 0 at t = 2
//! ```

// `!(x <= bound)` is deliberate throughout: a NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod dense;
mod events;
mod options;
pub mod roots;
mod solver;
mod system;
mod tableau;

pub use dense::Dense;
pub use options::{MAX_CHATTER_EVENTS, Options};
pub use solver::{Outcome, Stats, Status, integrate};
pub use system::{MAX_EVENTS, NoObserver, Observer, System};

//! The exact method: closed-form propagation of the gear between kinks.
//!
//! Between a stiffness switch and the next, and between backlash edges, the gear's equation is
//! linear with constant coefficients and harmonic forcing, so each piece is solved in closed
//! form:
//!
//! - [`kernel`]: the impulse and step responses `h`, `P` of `u'' + c u' + a u = 0` for every
//!   kind of piece (underdamped, critical, overdamped, gap), and its transition matrix;
//! - [`piece`]: one piece's solution as an increment from its start;
//! - [`crossing`]: the first edge crossing on a piece, by steps that cannot pass a root;
//! - [`integrals`]: `∫x` and `∫x²` over a stretch of a piece in closed form, from its ends;
//! - [`extrema`]: the range of `x` over a stretch, from the roots of `v`, certified from its
//!   ends;
//! - [`taylor`]: the Taylor expansion of a piece about a point, from the equation alone, for
//!   the moments and extrema of `x` where the closed forms above do not settle them;
//! - [`trig`]: `sin` and `cos` of the moderate angles of one piece, without a library call;
//! - [`propagate`]: the driver, which walks the pieces, lands on every time event, switches
//!   the contact at every crossing, carries the tangent dynamics as the product of the pieces'
//!   transition matrices, and hands each piece to the observer as a [`Span`].
//!
//! See `docs/exact.md` for the method and its choices.

pub mod crossing;
pub mod extrema;
pub mod integrals;
pub mod kernel;
pub mod piece;
mod propagate;
pub mod taylor;
mod trig;

pub use crossing::{Edge, Found, Search, first_crossing};
pub use kernel::Kernel;
pub use piece::{Coefficients, Piece, PointOnPiece, Shape};
pub use propagate::Span;
pub(crate) use propagate::propagate;
pub use taylor::Expansion;

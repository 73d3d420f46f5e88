//! What the integrator needs to know of a problem, and what it tells an observer.

use crate::Dense;
use std::ops::ControlFlow;

/// The most state-event functions a system may have.
pub const MAX_EVENTS: usize = 8;

/// A piecewise-smooth system `y' = f(t, y)` in `N` dimensions.
///
/// The system is in one *mode* at a time, and `rhs` is the smooth vector field of that mode,
/// evaluated wherever the stages fall (also a little past the mode's boundary), so that every
/// step integrates one smooth problem. The mode changes only at events:
///
/// - **time events**, known in advance (`next_time_event`): the integrator clips its step to
///   land on them exactly, then calls `apply_time_event`;
/// - **state events**: each `event(i, …)` is non-negative while the current mode is valid, and
///   the integrator locates the first time it turns negative on the dense output, restarts the
///   step there and calls `apply_state_event`, which switches the mode.
///
/// After any event the integrator evaluates `rhs` afresh, since the first-same-as-last stage
/// belongs to the old mode.
pub trait System<const N: usize> {
    /// The vector field of the current mode.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);

    /// The first time event strictly after `t`, or `None`. Called at the start and after every
    /// time event, so a system may generate its events lazily, in order. A time that is not
    /// after `t` would stall the integration, so it stops it instead (as `Stopped`).
    fn next_time_event(&mut self, _t: f64) -> Option<f64> {
        None
    }

    /// The integration has landed exactly on time event `t`. The state may be changed (a
    /// re-orthonormalisation, say); return `Break` to stop the integration there.
    fn apply_time_event(&mut self, _t: f64, _y: &mut [f64; N]) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    /// The time the integration goes on from after the time event at `t` was applied: `t`
    /// itself, or for a system that keeps its time as a phase within a period (a periodic
    /// forcing, so that its period map is the same map at every period), the same instant in
    /// the system's next frame, earlier than `t`. Every time the system takes or reports after
    /// that is in the new frame.
    fn time_after_event(&mut self, t: f64) -> f64 {
        t
    }

    /// The time an observer is shown for the system's own time `t` (the unwrapped time of a
    /// system whose clock wraps, [`System::time_after_event`]), for the steps of the current
    /// frame: `t` itself unless the clock has wrapped.
    fn shown_time(&self, t: f64) -> f64 {
        t
    }

    /// The number of state-event functions (at most [`MAX_EVENTS`]).
    fn event_count(&self) -> usize {
        0
    }

    /// Event function `i`: non-negative while the current mode is valid.
    fn event(&self, _i: usize, _t: f64, _y: &[f64; N]) -> f64 {
        1.0
    }

    /// The time derivative of event function `i` along `y' = dy`, if the system knows it. With
    /// it the integrator finds the minimum of an event function inside a step exactly, so a
    /// grazing double crossing cannot hide between sample points.
    fn event_rate(&self, _i: usize, _t: f64, _y: &[f64; N], _dy: &[f64; N]) -> Option<f64> {
        None
    }

    /// Event function `i` turned negative at `t` (the state is just past the boundary). Switch the
    /// mode; return `Break` to stop the integration there.
    fn apply_state_event(&mut self, _i: usize, _t: f64, _y: &mut [f64; N]) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Watches the accepted steps, each a smooth piece of the solution with its dense output.
pub trait Observer<const N: usize> {
    /// Called once per accepted step, before any event at its end is applied. `dense` covers
    /// `[dense.t0(), dense.t1()]`. Return `Break` to stop the integration at `dense.t1()`.
    fn step(&mut self, dense: &Dense<N>) -> ControlFlow<()>;
}

impl<const N: usize, F: FnMut(&Dense<N>) -> ControlFlow<()>> Observer<N> for F {
    fn step(&mut self, dense: &Dense<N>) -> ControlFlow<()> {
        self(dense)
    }
}

/// An observer that looks at nothing.
pub struct NoObserver;

impl<const N: usize> Observer<N> for NoObserver {
    fn step(&mut self, _dense: &Dense<N>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

//! The gear's vector field, its Jacobian and its modes, as an integrable [`System`].

use crate::exact::{Coefficients, Edge};
use crate::params::ModelParams;
use crate::stiffness::{Segment, StiffnessStream};
use gearbif_ode::System;
use std::ops::ControlFlow;

/// The backlash function: continuous and piecewise linear, with the dead zone on the back side,
///
/// ```text
/// g(x, η) = x        for x > 0
///         = 0        for −η ≤ x ≤ 0
///         = x + η    for x < −η
/// ```
pub fn backlash(x: f64, eta: f64) -> f64 {
    if x > 0.0 {
        x
    } else if x < -eta {
        x + eta
    } else {
        0.0
    }
}

/// Which linear piece of `g` the trajectory is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// `x > 0`: the drive side is in contact, `g = x`.
    Drive,
    /// `−η ≤ x ≤ 0`: inside the backlash gap, `g = 0`.
    Gap,
    /// `x < −η`: the back side is in contact, `g = x + η`.
    Back,
}

impl Contact {
    /// The piece that holds `x` (a point on an edge counts as inside the gap).
    pub fn of(x: f64, eta: f64) -> Contact {
        if x > 0.0 {
            Contact::Drive
        } else if x < -eta {
            Contact::Back
        } else {
            Contact::Gap
        }
    }

    /// `(g, ∂g/∂x)` on this piece, continued beyond its edges.
    #[inline]
    pub fn g(self, x: f64, eta: f64) -> (f64, f64) {
        match self {
            Contact::Drive => (x, 1.0),
            Contact::Gap => (0.0, 0.0),
            Contact::Back => (x + eta, 1.0),
        }
    }
}

/// The right-hand side of Eq. (1) solved for the acceleration,
///
/// ```text
/// x'' = (B0 + B1 cos(τ + Θ)) / ω²  −  (2ζ/ω) x'  −  k g(x, η) / ω²,
/// ```
///
/// for a stiffness `k` in force. The integrator's vector field ([`Gear`]) and the observers that
/// evaluate `x''` along a solution ([`crate::FieldProbe`]) share this one formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquationOfMotion {
    damping: f64,
    inv_omega2: f64,
    b0: f64,
    b1: f64,
    eta: f64,
    theta: f64,
}

impl EquationOfMotion {
    pub fn new(params: &ModelParams) -> Self {
        EquationOfMotion {
            damping: 2.0 * params.zeta / params.omega,
            inv_omega2: 1.0 / (params.omega * params.omega),
            b0: params.b0,
            b1: params.b1,
            eta: params.eta,
            theta: params.theta,
        }
    }

    /// `x''` at `(τ, x, v)` under stiffness `k`, with `g` on the piece that holds `x`.
    #[inline]
    pub fn acceleration(&self, t: f64, x: f64, v: f64, k: f64) -> f64 {
        self.acceleration_scaled(t, v, k * self.inv_omega2, backlash(x, self.eta))
    }

    /// The elastic mesh force `k g(x, η)`, in units of the reference stiffness times the length
    /// scale of `x` (the damping force is not part of it: see docs/model.md).
    #[inline]
    pub fn elastic_force(&self, x: f64, k: f64) -> f64 {
        k * backlash(x, self.eta)
    }

    /// `x''` from `k/ω²` and the value of `g`.
    #[inline]
    fn acceleration_scaled(&self, t: f64, v: f64, k_over_omega2: f64, g: f64) -> f64 {
        (self.b0 + self.b1 * (t + self.theta).cos()) * self.inv_omega2 - self.damping * v - k_over_omega2 * g
    }
}

/// The gear pair of Eq. (1) as a first-order system in `(x, v)`, optionally with its tangent
/// dynamics: with `N = 6` the state is `(x, v, Φ11, Φ21, Φ12, Φ22)`, the columns of the
/// fundamental matrix `Φ' = J(τ) Φ`, where
///
/// ```text
/// J = [ 0                  1     ]
///     [ −k(τ) g'(x)/ω²   −2ζ/ω ]
/// ```
///
/// Modes are the pieces of `g` (state events at the backlash edges `x = 0` and `x = −η`) and the
/// pieces of `k` (time events at the stiffness switches). Because `g` is continuous, `Φ` needs
/// no saltation at an edge: only `J` switches.
#[derive(Debug, Clone)]
pub struct Gear<const N: usize> {
    eom: EquationOfMotion,
    stiffness: StiffnessStream,
    piece: Segment,
    contact: Contact,
    /// The clamps of the pieces in force so far, the current one included.
    clamped: u64,
}

impl<const N: usize> Gear<N> {
    /// The gear at time `t0` and position `x0`, with the stiffness of realization `seed`.
    /// The parameters must be valid (see [`ModelParams::validate`]).
    pub fn new(params: &ModelParams, seed: u64, t0: f64, x0: f64) -> Self {
        Self::in_frame(params, seed, 0, t0, x0)
    }

    /// [`Gear::new`] with its times counted from `2π·frame` (`t0` is such a time): the forcing
    /// is `cos(t + Θ)` of that time, and the stiffness is placed in the frame, so that a
    /// trajectory can keep its time as a period count and a phase ([`Gear::next_frame`]).
    pub fn in_frame(params: &ModelParams, seed: u64, frame: u64, t0: f64, x0: f64) -> Self {
        assert!(N == 2 || N == 6, "the gear has 2 states, or 6 with its tangent dynamics");
        let mut stiffness = StiffnessStream::starting_near_in_frame(&params.stiffness, seed, frame, t0);
        let mut piece = stiffness.next_segment();
        stiffness.advance(&mut piece, t0);
        Gear {
            eom: EquationOfMotion::new(params),
            stiffness,
            clamped: piece.clamps as u64,
            piece,
            contact: Contact::of(x0, params.eta),
        }
    }

    /// Counts the gear's times from one forcing period later: time `t` becomes `t − 2π`, exactly
    /// for the forcing (a phase) and for the stiffness (placed anew in the next frame).
    pub fn next_frame(&mut self) {
        self.stiffness.rebase(1, &mut self.piece);
    }

    /// The stiffness now in force.
    pub fn k(&self) -> f64 {
        self.piece.k
    }

    /// The piece of `g` now in force.
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// How often amplitude noise was clamped at zero in the stiffness pieces this gear has had in
    /// force: its own clamps, from the piece that covers its start time (never those of the
    /// cycles a continued stream draws before it, issue #19) to the current one.
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// [`Gear::clamped`] of a trajectory that ended at `t`: a piece switched to at `t` itself
    /// (an integration stopped on a stiffness switch) was never used.
    pub fn clamped_until(&self, t: f64) -> u64 {
        if self.piece.start >= t { self.clamped - self.piece.clamps as u64 } else { self.clamped }
    }

    /// The trace of the Jacobian, `−2ζ/ω`, whatever the mode: the sum of the Lyapunov exponents.
    pub fn jacobian_trace(&self) -> f64 {
        -self.eom.damping
    }

    /// The linear equation of the current mode, `x'' + c x' + a x = f₀ + f₁ cos(τ + Θ)`, and
    /// the edge functions that bound it (as [`System::event`] numbers them): what the exact
    /// method solves in closed form.
    pub fn linear_piece(&self) -> (Coefficients, [Edge; 2], usize) {
        let e = &self.eom;
        let k = self.piece.k * e.inv_omega2;
        let (g0, dg) = self.contact.g(0.0, e.eta);
        let coef = Coefficients {
            a: k * dg,
            c: e.damping,
            f0: e.b0 * e.inv_omega2 - k * g0,
            f1: e.b1 * e.inv_omega2,
            theta: e.theta,
        };
        let edge = |index, sign, at| Edge { index, sign, at };
        let (edges, n) = match self.contact {
            Contact::Drive => ([edge(0, 1.0, 0.0), edge(0, 1.0, 0.0)], 1),
            Contact::Gap => ([edge(0, -1.0, 0.0), edge(1, 1.0, -e.eta)], 2),
            Contact::Back => ([edge(0, -1.0, -e.eta), edge(0, -1.0, -e.eta)], 1),
        };
        (coef, edges, n)
    }

    /// The Jacobian `∂f/∂(x, v)` of the current mode, row-major.
    #[inline]
    pub fn jacobian(&self, x: f64) -> [[f64; 2]; 2] {
        let (_, dg) = self.contact.g(x, self.eom.eta);
        [[0.0, 1.0], [-self.piece.k * dg * self.eom.inv_omega2, -self.eom.damping]]
    }
}

impl<const N: usize> System<N> for Gear<N> {
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        let (x, v) = (y[0], y[1]);
        let e = &self.eom;
        let (g, dg) = self.contact.g(x, e.eta);
        let k = self.piece.k * e.inv_omega2;
        dy[0] = v;
        dy[1] = e.acceleration_scaled(t, v, k, g);
        if N == 6 {
            // Φ' = J Φ, column by column.
            let a = -k * dg;
            for col in [2, 4] {
                dy[col] = y[col + 1];
                dy[col + 1] = a * y[col] - e.damping * y[col + 1];
            }
        }
    }

    fn next_time_event(&mut self, _t: f64) -> Option<f64> {
        Some(self.piece.end)
    }

    fn apply_time_event(&mut self, _t: f64, _y: &mut [f64; N]) -> ControlFlow<()> {
        self.piece = self.stiffness.next_segment();
        self.clamped += self.piece.clamps as u64;
        ControlFlow::Continue(())
    }

    fn event_count(&self) -> usize {
        2
    }

    /// Event 0 watches the edge `x = 0`, event 1 the edge `x = −η`; each is non-negative on the
    /// side of the current piece and inactive (`+1`) where that edge does not bound it.
    #[inline]
    fn event(&self, i: usize, _t: f64, y: &[f64; N]) -> f64 {
        let x = y[0];
        match (self.contact, i) {
            (Contact::Drive, 0) => x,
            (Contact::Gap, 0) => -x,
            (Contact::Gap, 1) => x + self.eom.eta,
            (Contact::Back, 0) => -(x + self.eom.eta),
            _ => 1.0,
        }
    }

    #[inline]
    fn event_rate(&self, i: usize, _t: f64, _y: &[f64; N], dy: &[f64; N]) -> Option<f64> {
        let v = dy[0];
        Some(match (self.contact, i) {
            (Contact::Drive, 0) | (Contact::Gap, 1) => v,
            (Contact::Gap, 0) | (Contact::Back, 0) => -v,
            _ => 0.0,
        })
    }

    fn apply_state_event(&mut self, i: usize, _t: f64, _y: &mut [f64; N]) -> ControlFlow<()> {
        self.contact = match (self.contact, i) {
            (Contact::Drive, 0) => Contact::Gap,
            (Contact::Gap, 0) => Contact::Drive,
            (Contact::Gap, 1) => Contact::Back,
            (Contact::Back, 0) => Contact::Gap,
            (c, _) => c,
        };
        ControlFlow::Continue(())
    }
}

//! The fourth-order continuous extension of one Dormand–Prince step.

/// Dense output of one accepted step on `[t0, t0 + h]`.
///
/// With `θ = (t − t0)/h` and `r = 1 − θ`, Hairer's `contd5` form is
///
/// ```text
/// y(θ) = c1 + θ (c2 + r (c3 + θ (c4 + r c5)))
/// ```
///
/// It equals the step's end points exactly at `θ = 0` and `θ = 1`, and so does its
/// derivative, which makes it a Hermite interpolant with one extra fourth-order term.
#[derive(Clone, Debug)]
pub struct Dense<const N: usize> {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) h: f64,
    pub(crate) c: [[f64; N]; 5],
    /// The state at `t1`, exactly as the integrator continues from it.
    pub(crate) y1: [f64; N],
}

impl<const N: usize> Dense<N> {
    /// Start of the step.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the step (the step may have been cut short at a state event, so this can be
    /// less than `t0 + h`, and `t1` is exact where the step landed on a time event).
    pub fn t1(&self) -> f64 {
        self.t1
    }

    /// Normalised position `θ` of time `t` in the step.
    #[inline]
    pub fn theta(&self, t: f64) -> f64 {
        (t - self.t0) / self.h
    }

    /// Time at normalised position `θ`; `θ = 1` maps to the full step's end exactly.
    #[inline]
    pub fn time(&self, theta: f64) -> f64 {
        self.t0 + theta * self.h
    }

    /// The interpolated state at `θ`.
    #[inline]
    pub fn at_theta(&self, theta: f64) -> [f64; N] {
        std::array::from_fn(|i| self.component_at_theta(i, theta))
    }

    /// One component of the interpolated state at `θ`.
    #[inline]
    pub fn component_at_theta(&self, i: usize, theta: f64) -> f64 {
        let s = theta;
        let r = 1.0 - s;
        let c = &self.c;
        c[0][i] + s * (c[1][i] + r * (c[2][i] + s * (c[3][i] + r * c[4][i])))
    }

    /// The interpolated state at time `t`; at `t1` it is the integrator's own state there.
    #[inline]
    pub fn at(&self, t: f64) -> [f64; N] {
        if t == self.t1 { self.y1 } else { self.at_theta(self.theta(t)) }
    }

    /// The step's length `h` (`t1 − t0` unless the step was cut short at a state event).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The interpolant of component `i` as a polynomial in `θ`, `Σ_k p[k] θ^k`, for exact
    /// integrals and extrema over the step. Expanding `c1 + θ(c2 + r(c3 + θ(c4 + r c5)))`
    /// with `r = 1 − θ` gives `p = [c1, c2 + c3, c4 + c5 − c3, −(c4 + 2c5), c5]`.
    pub fn polynomial(&self, i: usize) -> [f64; 5] {
        let c = |k: usize| self.c[k][i];
        [c(0), c(1) + c(2), c(3) + c(4) - c(2), -(c(3) + 2.0 * c(4)), c(4)]
    }

    /// The state at the end of the step, `t1`.
    pub fn y1(&self) -> &[f64; N] {
        &self.y1
    }

    /// The state at the start of the step, `t0`.
    pub fn y0(&self) -> &[f64; N] {
        &self.c[0]
    }

    /// The time derivative of the interpolant at `θ`.
    #[inline]
    pub fn derivative_at_theta(&self, theta: f64) -> [f64; N] {
        let s = theta;
        let r = 1.0 - s;
        let c = &self.c;
        let inv_h = 1.0 / self.h;
        std::array::from_fn(|i| {
            let a = c[3][i] + r * c[4][i];
            let b = c[2][i] + s * a;
            let db = a - s * c[4][i];
            let cc = c[1][i] + r * b;
            let dcc = -b + r * db;
            (cc + s * dcc) * inv_h
        })
    }
}

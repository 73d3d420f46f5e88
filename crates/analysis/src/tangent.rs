//! The tangent dynamics of a trajectory, re-orthonormalised once per forcing period.
//!
//! The fundamental matrix `Φ` rides along with the state (`N = 6`). At every strobe time its QR
//! factorisation `Φ = Q R` (faer) replaces `Φ` by `Q` and records `ln |R_11|`, `ln |R_22|`: the
//! stretching of the leading direction and of the area, period by period. Their running means
//! per unit τ are the Lyapunov exponents (Benettin et al.), and their sum is `ln |det Φ|`, which
//! Liouville's formula fixes at `−2ζ/ω` per unit τ.

use faer::Mat;
use gearbif_model::{Integrator, ModelParams, RunSpec, TrajectoryEnd, simulate_landed};
use std::ops::ControlFlow;

/// One forcing period of a tangent trajectory, at its strobe time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Period {
    /// The strobe index: this is `τ = 2πn + section_phase`.
    pub n: u64,
    pub tau: f64,
    pub x: f64,
    pub v: f64,
    /// `ln |R_11|` and `ln |R_22|` of the QR step closing this period.
    pub log_stretch: [f64; 2],
}

/// Replaces the tangent columns `(y[2], y[3])`, `(y[4], y[5])` by their orthonormal `Q` and
/// returns `ln |R_11|`, `ln |R_22|`.
pub fn orthonormalize(y: &mut [f64; 6]) -> [f64; 2] {
    let phi = Mat::<f64>::from_fn(2, 2, |i, j| y[2 + 2 * j + i]);
    let qr = phi.qr();
    let r = qr.R();
    let log = [r[(0, 0)].abs().ln(), r[(1, 1)].abs().ln()];
    let q = qr.compute_Q();
    for j in 0..2 {
        for i in 0..2 {
            y[2 + 2 * j + i] = q[(i, j)];
        }
    }
    log
}

/// Integrates the gear with its tangent dynamics and hands every period (the transient's too)
/// to `on_period`; `Break` stops the trajectory.
pub fn run_tangent(
    params: &ModelParams,
    seed: u64,
    spec: &RunSpec,
    opts: impl Into<Integrator>,
    mut on_period: impl FnMut(Period) -> ControlFlow<()>,
) -> TrajectoryEnd<6> {
    simulate_landed::<6, _>(params, seed, spec, opts, |n, tau, y| {
        let log_stretch = orthonormalize(y);
        on_period(Period { n, tau, x: y[0], v: y[1], log_stretch })
    })
}

#[cfg(test)]
mod tests {
    use super::orthonormalize;

    #[test]
    fn qr_keeps_the_determinant_and_orthonormalises() {
        let mut y = [0.0, 0.0, 3.0, 4.0, 1.0, 2.0]; // Φ = [[3, 1], [4, 2]], det 2
        let [l1, l2] = orthonormalize(&mut y);
        assert!((l1 - 5f64.ln()).abs() < 1e-14, "|first column| = 5");
        assert!((l1 + l2 - 2f64.ln()).abs() < 1e-14, "ln R11 + ln R22 = ln |det Φ|");
        let (c1, c2) = ([y[2], y[3]], [y[4], y[5]]);
        assert!((c1[0] * c1[0] + c1[1] * c1[1] - 1.0).abs() < 1e-15);
        assert!((c2[0] * c2[0] + c2[1] * c2[1] - 1.0).abs() < 1e-15);
        assert!((c1[0] * c2[0] + c1[1] * c2[1]).abs() < 1e-15);
        // Q's first column is along Φ's first column.
        assert!((c1[0] * 4.0 - c1[1] * 3.0).abs() < 1e-14);
    }
}

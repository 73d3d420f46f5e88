//! Finding the first state event inside an accepted step.
//!
//! The signs of an event function at the two ends of a step are not enough: a trajectory that
//! grazes a boundary crosses it twice inside one step and comes back. So each step is cut into
//! `event_samples` pieces and the event function is checked at every node of the dense output.
//! Where the system gives the event function's rate, a piece whose rate turns from negative to
//! positive holds a local minimum; the minimum is located (a root of the rate) and checked too,
//! so a double crossing is found however shallow it is. The first crossing is then narrowed by
//! the Illinois method on the dense output to the resolution of the time axis.

use crate::roots::illinois;
use crate::{Dense, System};

/// Scratch space for the interior nodes of one step, allocated once per integration.
pub(crate) struct EventScan<const N: usize> {
    pieces: usize,
    ys: Vec<[f64; N]>,
    dys: Vec<[f64; N]>,
}

impl<const N: usize> EventScan<N> {
    pub(crate) fn new(pieces: usize) -> Self {
        EventScan { pieces, ys: vec![[0.0; N]; pieces + 1], dys: vec![[0.0; N]; pieces + 1] }
    }
}

/// The first event function to turn negative in the step, and where: `(i, θ)` with the state
/// at `θ` just past the boundary (event `i` is negative there, but within the resolution of
/// the time axis from the root).
pub(crate) fn first_crossing<const N: usize, S: System<N> + ?Sized>(
    sys: &S,
    dense: &Dense<N>,
    y0: &[f64; N],
    f0: &[f64; N],
    y1: &[f64; N],
    f1: &[f64; N],
    scan: &mut EventScan<N>,
) -> Option<(usize, f64)> {
    let k = scan.pieces;
    let theta = |j: usize| j as f64 / k as f64;
    let time = |th: f64| if th >= 1.0 { dense.t1 } else { dense.time(th) };
    scan.ys[0] = *y0;
    scan.dys[0] = *f0;
    scan.ys[k] = *y1;
    scan.dys[k] = *f1;
    for j in 1..k {
        scan.ys[j] = dense.at_theta(theta(j));
        scan.dys[j] = dense.derivative_at_theta(theta(j));
    }
    let tol = 2.0 * f64::EPSILON * dense.t1.abs().max(1.0) / dense.h;
    let value = |i: usize, th: f64| sys.event(i, time(th), &dense.at_theta(th));
    let rate = |i: usize, th: f64| {
        sys.event_rate(i, time(th), &dense.at_theta(th), &dense.derivative_at_theta(th)).unwrap_or(0.0)
    };

    let mut best: Option<(usize, f64)> = None;
    for i in 0..sys.event_count() {
        let limit = best.map_or(1.0, |b| b.1);
        // The mode is valid at the start of the step by construction; rounding may leave the
        // value a hair below zero right after an event, which is not a new crossing.
        let mut e_prev = sys.event(i, dense.t0, &scan.ys[0]).max(0.0);
        let mut r_prev = sys.event_rate(i, dense.t0, &scan.ys[0], &scan.dys[0]);
        for j in 1..=k {
            let th_prev = theta(j - 1);
            if th_prev >= limit {
                break;
            }
            let th = theta(j);
            let e = sys.event(i, time(th), &scan.ys[j]);
            let r = sys.event_rate(i, time(th), &scan.ys[j], &scan.dys[j]);
            let mut bracket = (e < 0.0).then_some((th, e));
            if bracket.is_none()
                && let (Some(rp), Some(rj)) = (r_prev, r)
                && rp < 0.0
                && rj > 0.0
            {
                // A local minimum inside the piece: is it below the boundary?
                let (a, b) = illinois(|s| -rate(i, s), th_prev, th, -rp, -rj, tol);
                let th_min = 0.5 * (a + b);
                let e_min = value(i, th_min);
                if e_min < 0.0 {
                    bracket = Some((th_min, e_min));
                }
            }
            if let Some((th_b, e_b)) = bracket {
                let (_, b) = illinois(|s| value(i, s), th_prev, th_b, e_prev, e_b, tol);
                if b < limit || best.is_none() {
                    best = Some((i, b));
                }
                break;
            }
            e_prev = e;
            r_prev = r;
        }
    }
    best
}

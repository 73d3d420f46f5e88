//! What the end of a run says about the attractor it belongs to, where its labelled stretch as a
//! whole does not say it (issue #19): whether it ended on a periodic orbit, whether it converges
//! onto one at the rate its own contraction allows, and whether it settled onto its orbit from
//! its start without a jump (the continuity of a quasi-static sweep's chain).
//!
//! Every test compares the run's points with the orbit point of the same phase: the orbit's
//! points are in time order, and the phase is fixed by the run's last point (the orbit point it
//! lies closest to), so a run that follows the orbit in the wrong order is far from it.

use crate::periodic::distance;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The distances of `points` to the points of `orbit` (in time order) of the same phase, the
/// phase set by the last point. Empty when either is.
pub fn phase_distances(points: &[[f64; 2]], orbit: &[[f64; 2]]) -> Vec<f64> {
    let (Some(&last), p) = (points.last(), orbit.len()) else { return Vec::new() };
    if p == 0 {
        return Vec::new();
    }
    let nearest = (0..p).min_by(|&i, &j| distance(last, orbit[i]).total_cmp(&distance(last, orbit[j])));
    let k = nearest.unwrap_or(0);
    let n = points.len();
    // points[n − 1] is at orbit[k]; points[i] is at orbit[k − (n − 1 − i)] (mod p).
    points.iter().enumerate().map(|(i, &q)| distance(q, orbit[(k + p - (n - 1 - i) % p) % p])).collect()
}

/// Whether a run ended on `orbit`: each of its last `count` points lies within `tol` of the orbit
/// point that follows the previous one. The evidence early stopping accepts (`stop_periodic`
/// points within `stop_tol`), so that a run joins an orbit on the same evidence whether it was
/// stopped there or ran on.
pub fn ends_on_orbit(tail: &[[f64; 2]], orbit: &[[f64; 2]], count: usize, tol: f64) -> Option<f64> {
    if count == 0 || tail.len() < count {
        return None;
    }
    let d = phase_distances(&tail[tail.len() - count..], orbit);
    (d.iter().all(|&x| x < tol)).then(|| d[d.len() - 1])
}

/// How a run that did not end on an orbit is found to converge onto one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Convergence {
    /// The distance (the maximum over the last block of periods) below which a run may be
    /// converging onto an orbit: the linear contraction near the orbit is what is tested.
    pub within: f64,
    /// Blocks of at least this many periods (a whole number of the orbit's) are compared.
    pub block: usize,
    /// At least this many blocks.
    pub blocks: usize,
    /// The observed rate (log of the distance's decay per period) lies within this factor of the
    /// rate the run's own exponent gives, in both halves of the tail.
    pub rate_factor: f64,
}

impl Default for Convergence {
    fn default() -> Self {
        Convergence { within: 1e-2, block: 8, blocks: 4, rate_factor: 2.0 }
    }
}

/// Whether `tail` converges onto `orbit`: its phase distances to the orbit, as the maxima over
/// blocks of whole orbits, fall geometrically to below `within`, at the rate its own largest
/// Lyapunov exponent `lyapunov_max` (per unit τ) gives, `exp(λ_max·2π)` per period, in the first
/// and in the second half of the tail alike. A run converging onto another orbit nearby (or
/// still wandering) shows distances that level off at that orbit's distance: its second half
/// decays far slower than its exponent says. Returns the last distance.
pub fn converges_to(
    tail: &[[f64; 2]],
    orbit: &[[f64; 2]],
    lyapunov_max: f64,
    c: &Convergence,
) -> Option<f64> {
    let p = orbit.len();
    let expected = lyapunov_max * TAU; // ln of the decay per period
    if p == 0 || expected.is_nan() || expected >= 0.0 {
        return None;
    }
    let block = p * c.block.div_ceil(p);
    let blocks = tail.len() / block;
    if blocks < c.blocks.max(3) {
        return None;
    }
    let d = phase_distances(&tail[tail.len() - blocks * block..], orbit);
    let maxima: Vec<f64> = d.chunks_exact(block).map(|b| b.iter().copied().fold(0.0, f64::max)).collect();
    let last = maxima[blocks - 1];
    if last.is_nan() || last >= c.within || maxima.iter().any(|&m| m.is_nan() || m <= 0.0) {
        return None;
    }
    let mid = (blocks - 1) / 2;
    let rate = |a: usize, b: usize| (maxima[b] / maxima[a]).ln() / ((b - a) * block) as f64;
    let (first, second) = (rate(0, mid), rate(mid, blocks - 1));
    let near = |r: f64| r < 0.0 && r <= expected / c.rate_factor && r >= expected * c.rate_factor;
    (near(first) && near(second)).then_some(d[d.len() - 1])
}

/// Whether a run settled onto its periodic orbit from its start without a jump: the phase
/// distances of its strobe points `path` (its start first) to its orbit (the last `p` points)
/// never exceed `slack` times the start's distance shrunk at the rate of its own exponent,
/// `d_n ≤ slack·d_0·exp(λ_max·2π·n) + tol`. A run that passed the ghost of a vanished orbit or a
/// chaotic transient before it settled fails: it lingers far longer than its contraction allows.
pub fn settled_smoothly(path: &[[f64; 2]], p: usize, lyapunov_max: f64, slack: f64, tol: f64) -> bool {
    settled_smoothly_across(path, 0, &[], p, lyapunov_max, slack, tol)
}

/// [`settled_smoothly`] for a path kept in two stretches: `head` (strobe points `0..h`, the start
/// first), then `skipped` points not kept, then `rest` (strobe points `h + skipped ..`, which
/// hold the orbit, the last `p`). Each point is compared with the orbit point of its own phase
/// and the bound shrinks over the skipped points too, so the answer is the whole path's on the
/// points kept (issue #32: a transient longer than the head was read as if it followed on, and
/// its phases were off by the skip).
pub fn settled_smoothly_across(
    head: &[[f64; 2]],
    skipped: u64,
    rest: &[[f64; 2]],
    p: usize,
    lyapunov_max: f64,
    slack: f64,
    tol: f64,
) -> bool {
    let n = head.len() + rest.len();
    // The orbit must lie in one stretch.
    if p == 0 || n < 2 * p || lyapunov_max.is_nan() || lyapunov_max >= 0.0 || (skipped > 0 && rest.len() < p)
    {
        return false;
    }
    let at = |i: usize| if i < head.len() { head[i] } else { rest[i - head.len()] };
    let orbit: Vec<[f64; 2]> = (n - p..n).map(at).collect();
    let last = at(n - 1);
    let nearest = (0..p).min_by(|&i, &j| distance(last, orbit[i]).total_cmp(&distance(last, orbit[j])));
    let k = nearest.unwrap_or(0);
    // The strobe index of the i-th point kept; the last is at orbit[k].
    let index = |i: usize| if i < head.len() { i as u64 } else { i as u64 + skipped };
    let end = index(n - 1);
    let phase_distance =
        |i: usize| distance(at(i), orbit[(k + p - ((end - index(i)) % p as u64) as usize) % p]);
    let rate = (lyapunov_max * TAU).exp();
    let mut bound = slack * phase_distance(0);
    (0..n).all(|i| {
        if i == head.len() && i > 0 {
            // Shrunk over the skipped points as if they had been compared.
            for _ in 0..skipped {
                bound *= rate;
            }
        }
        let ok = phase_distance(i) <= bound + tol;
        bound *= rate;
        ok
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORBIT: [[f64; 2]; 3] = [[1.0, 0.0], [2.0, 1.0], [0.5, -1.0]];

    /// `n` points approaching ORBIT (phase 0 first) with the distance `d0·r^i` off each.
    fn approach(n: usize, d0: f64, r: f64) -> Vec<[f64; 2]> {
        (0..n).map(|i| ORBIT[i % 3]).enumerate().map(|(i, q)| [q[0] + d0 * r.powi(i as i32), q[1]]).collect()
    }

    #[test]
    fn phases_follow_the_orbit_in_time_order() {
        let pts = approach(7, 0.0, 1.0);
        assert!(phase_distances(&pts, &ORBIT).iter().all(|&d| d == 0.0));
        // The same points against the orbit in the reverse order are far from it.
        let reversed = [ORBIT[2], ORBIT[1], ORBIT[0]];
        assert!(phase_distances(&pts, &reversed).iter().any(|&d| d > 0.5));
        assert!(ends_on_orbit(&pts, &ORBIT, 5, 1e-3).is_some());
        assert!(ends_on_orbit(&pts, &reversed, 5, 1e-3).is_none());
    }

    #[test]
    fn convergence_at_the_runs_own_rate_is_told_from_a_distance_that_levels_off() {
        let r: f64 = 0.97;
        let lambda = r.ln() / TAU;
        let c = Convergence::default();
        let tail = approach(120, 1e-3, r);
        let d = converges_to(&tail, &ORBIT, lambda, &c).expect("converging at its own rate");
        assert!((d - 1e-3 * r.powi(119)).abs() < 1e-15);
        // Towards another orbit 1e-4 away: the distance to ORBIT levels off at 1e-4.
        let other: Vec<[f64; 2]> = tail.iter().map(|q| [q[0] + 1e-4, q[1]]).collect();
        assert_eq!(converges_to(&other, &ORBIT, lambda, &c), None);
        // Converging five times slower than the exponent says: not this orbit's contraction.
        assert_eq!(converges_to(&approach(120, 1e-3, r.powf(0.2)), &ORBIT, lambda, &c), None);
        // Too far from the orbit, or too short to tell.
        assert_eq!(converges_to(&approach(120, 10.0, r), &ORBIT, lambda, &c), None);
        assert_eq!(converges_to(&tail[..20], &ORBIT, lambda, &c), None);
        assert_eq!(converges_to(&tail, &ORBIT, 0.0, &c), None, "no contraction, no convergence");
    }

    #[test]
    fn a_smooth_approach_is_told_from_a_lingering_one() {
        let r: f64 = 0.6;
        let lambda = r.ln() / TAU;
        assert!(settled_smoothly(&approach(60, 1.0, r), 3, lambda, 4.0, 1e-9));
        // Lingering near its start for ten periods (a ghost) before the same approach.
        let mut lingering = approach(10, 1.0, 1.0);
        lingering.extend(approach(60, 1.0, r).into_iter().skip(10));
        assert!(!settled_smoothly(&lingering, 3, lambda, 4.0, 1e-9));
        assert!(!settled_smoothly(&approach(60, 1.0, r), 3, 0.01, 4.0, 1e-9), "it must contract");
    }

    /// Issue #32: a path kept as a head, a skip and the rest gives the whole path's answer, and
    /// joining the stretches up (as the mapper did for transients longer than its head) puts
    /// the rest's points at the wrong phase whenever the skip is not a whole number of periods.
    #[test]
    fn a_path_with_a_skip_keeps_its_phases() {
        let r: f64 = 0.9;
        let lambda = r.ln() / TAU;
        let whole = approach(400, 1.0, r);
        for (h, skipped) in [(50, 99), (50, 100), (61, 250), (30, 2)] {
            let (head, rest) = (&whole[..h], &whole[h + skipped..]);
            let want = settled_smoothly(&whole, 3, lambda, 4.0, 1e-9);
            assert!(want);
            assert_eq!(
                settled_smoothly_across(head, skipped as u64, rest, 3, lambda, 4.0, 1e-9),
                want,
                "{h} {skipped}"
            );
            let joined: Vec<[f64; 2]> = head.iter().chain(rest).copied().collect();
            assert_eq!(settled_smoothly(&joined, 3, lambda, 4.0, 1e-9), skipped % 3 == 0, "{h} {skipped}");
        }
        // A ghost in the head is still seen across a skip.
        let mut lingering = approach(30, 1.0, 1.0);
        lingering.extend(approach(400, 1.0, r).into_iter().skip(30));
        assert!(!settled_smoothly(&lingering, 3, lambda, 4.0, 1e-9));
        assert!(!settled_smoothly_across(&lingering[..40], 101, &lingering[141..], 3, lambda, 4.0, 1e-9));
        // Without the orbit in the rest there is nothing to tell by.
        assert!(!settled_smoothly_across(&whole[..300], 50, &whole[350..352], 3, lambda, 4.0, 1e-9));
    }
}

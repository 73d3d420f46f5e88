//! Positive evidence of quasiperiodic motion: strobe points on an invariant circle.
//!
//! A map restricted to an invariant closed curve is a circle homeomorphism, and a circle
//! homeomorphism keeps the cyclic order of points: if the curve is star-shaped about the points'
//! centre, the number of points in the arc from `p_n` to `p_{n+1}` (counted by angle about the
//! centre) changes by at most a couple from one `n` to the next, the points at the record's two
//! ends being the only ones without an image or preimage. A chaotic cloud scrambles the order,
//! and a spiral onto a slowly converging focus keeps it but moves inwards, so the points must also
//! keep their mean distance from the centre between the two halves of the record. The mean
//! advance of the angle per step is then the rotation number.

use std::f64::consts::TAU;

/// The fewest points the test looks at.
pub const MIN_CIRCLE_POINTS: usize = 64;

/// The rotation number (turns per strobe period, in `[0, 1)`) of `points` if they lie on an
/// invariant circle: at least `order` of consecutive steps keep the cyclic order (the arc
/// count from one point to the next changes by at most 2), no angular gap exceeds a tenth of a
/// turn, and the mean radius of the two halves agrees within 5 %.
pub fn invariant_circle(points: &[[f64; 2]], order: f64) -> Option<f64> {
    let n = points.len();
    if n < MIN_CIRCLE_POINTS {
        return None;
    }
    // Centre and scale each coordinate so that the angle does not depend on the units.
    let mean = |k: usize| points.iter().map(|p| p[k]).sum::<f64>() / n as f64;
    let (cx, cv) = (mean(0), mean(1));
    let spread =
        |k: usize, c: f64| (points.iter().map(|p| (p[k] - c).powi(2)).sum::<f64>() / n as f64).sqrt();
    let (sx, sv) = (spread(0, cx), spread(1, cv));
    if !(sx > 0.0 && sv > 0.0) {
        return None;
    }
    let polar: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let (u, w) = ((p[0] - cx) / sx, (p[1] - cv) / sv);
            (w.atan2(u).rem_euclid(TAU), u.hypot(w))
        })
        .collect();

    let mean_radius = |s: &[(f64, f64)]| s.iter().map(|q| q.1).sum::<f64>() / s.len() as f64;
    let (r1, r2) = (mean_radius(&polar[..n / 2]), mean_radius(&polar[n / 2..]));
    // A NaN radius fails too.
    if (r1 - r2).abs() > 0.05 * r1.max(r2) || r1.is_nan() || r2.is_nan() {
        return None;
    }

    let mut by_angle: Vec<usize> = (0..n).collect();
    by_angle.sort_by(|&i, &j| polar[i].0.total_cmp(&polar[j].0));
    let largest_gap = by_angle
        .windows(2)
        .map(|w| polar[w[1]].0 - polar[w[0]].0)
        .chain(std::iter::once(polar[by_angle[0]].0 + TAU - polar[by_angle[n - 1]].0))
        .fold(0.0, f64::max);
    if largest_gap > 0.1 * TAU {
        return None;
    }
    let mut rank = vec![0usize; n];
    for (r, &i) in by_angle.iter().enumerate() {
        rank[i] = r;
    }
    let shift: Vec<i64> =
        (0..n - 1).map(|i| (rank[i + 1] as i64 - rank[i] as i64).rem_euclid(n as i64)).collect();
    let kept = shift
        .windows(2)
        .filter(|w| {
            let d = (w[1] - w[0]).rem_euclid(n as i64);
            d.min(n as i64 - d) <= 2
        })
        .count();
    if (kept as f64) < order * (shift.len() - 1) as f64 {
        return None;
    }
    // Each step advances by less than a turn, so the lifted advance is the wrapped one.
    let advance = polar.windows(2).map(|w| (w[1].0 - w[0].0).rem_euclid(TAU)).sum::<f64>() / (n - 1) as f64;
    Some((advance / TAU).rem_euclid(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An irrational rotation on an ellipse, seen through a smooth change of coordinates.
    fn torus(n: usize, rho: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = TAU * rho * i as f64;
                let r = 1.0 + 0.2 * (2.0 * a).cos();
                [3.0 + 2.0 * r * a.cos(), -1.0 + 0.5 * r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn a_rotation_on_a_closed_curve_is_a_circle_with_its_rotation_number() {
        let rho = (5f64.sqrt() - 1.0) / 2.0 * 0.3; // irrational, about 0.185
        let got = invariant_circle(&torus(1000, rho), 0.95).expect("an invariant circle");
        assert!((got - rho).abs() < 1e-3, "rotation number {got} vs {rho}");
    }

    #[test]
    fn a_spiral_and_a_cloud_are_not_circles() {
        // A focus converging slowly (multipliers 0.995·e^{±0.7i}): order kept, radius shrinks.
        let spiral: Vec<[f64; 2]> = (0..1000)
            .map(|i| {
                let r = 0.995f64.powi(i);
                [r * (0.7 * i as f64).cos(), r * (0.7 * i as f64).sin()]
            })
            .collect();
        assert_eq!(invariant_circle(&spiral, 0.95), None);
        // The logistic map's chaos, embedded as (x_n, x_{n+1}): a curve, but not an order-keeping one.
        let mut x = 0.3f64;
        let mut xs = Vec::new();
        for _ in 0..1001 {
            xs.push(x);
            x = 3.99 * x * (1.0 - x);
        }
        let cloud: Vec<[f64; 2]> = xs.windows(2).map(|w| [w[0], w[1]]).collect();
        assert_eq!(invariant_circle(&cloud, 0.95), None);
    }
}

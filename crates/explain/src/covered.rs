//! Whether an orbit is already on a continued branch: "one branch per orbit". A seed whose
//! orbit lies on a branch of an earlier continuation (at the seed's parameter, every strobe
//! point within [`TOLERANCE`] of the branch's orbit interpolated there) is not started again.

use gearbif_store::{BranchPoint, ContinuationResults};

/// How far (in `x` and `v`) a seed's strobe point may lie from the branch's interpolated orbit.
/// The same scale reconcile pairs attractors with branches at: catalogue orbits are refined by
/// Newton's method or settled, and two orbits of one period lie much further apart.
pub const TOLERANCE: f64 = 0.05;

/// How far past a branch's last point (in the parameter) the branch still counts as there.
const ENDS: f64 = 1e-8;

/// The largest distance from a point of `orbit` to the nearest point of `set`.
fn set_distance(orbit: &[[f64; 2]], set: &[[f64; 2]]) -> f64 {
    orbit
        .iter()
        .map(|a| set.iter().map(|b| (a[0] - b[0]).hypot(a[1] - b[1])).fold(f64::INFINITY, f64::min))
        .fold(0.0, f64::max)
}

fn points(b: &BranchPoint) -> Vec<[f64; 2]> {
    b.x.iter().zip(&b.v).map(|(&x, &v)| [x, v]).collect()
}

/// The orbit between two neighbouring branch points at `lambda`, their points paired by the
/// cyclic shift that fits best.
fn between(p: &BranchPoint, q: &BranchPoint, lambda: f64) -> Vec<[f64; 2]> {
    let (a, b) = (points(p), points(q));
    let n = a.len();
    let cost = |s: usize| {
        (0..n).map(|i| (a[i][0] - b[(i + s) % n][0]).hypot(a[i][1] - b[(i + s) % n][1])).sum::<f64>()
    };
    let s = (0..n).min_by(|&s, &t| cost(s).total_cmp(&cost(t))).unwrap_or(0);
    let t =
        if q.parameter != p.parameter { (lambda - p.parameter) / (q.parameter - p.parameter) } else { 0.0 };
    (0..n)
        .map(|i| {
            let c = b[(i + s) % n];
            [a[i][0] + t * (c[0] - a[i][0]), a[i][1] + t * (c[1] - a[i][1])]
        })
        .collect()
}

/// The branch of `results` of period `period` whose orbit at `lambda` has every point of
/// `orbit` within [`TOLERANCE`], if any.
pub fn on_branch(results: &ContinuationResults, lambda: f64, period: u32, orbit: &[[f64; 2]]) -> Option<u32> {
    let pts = &results.branches;
    pts.windows(2).find_map(|w| {
        let (p, q) = (&w[0], &w[1]);
        let (lo, hi) = (p.parameter.min(q.parameter), p.parameter.max(q.parameter));
        let fits = p.branch_id == q.branch_id
            && p.period == period
            && q.period == period
            && p.x.len() == period as usize
            && q.x.len() == period as usize
            // A branch's end is located on its range's bound to rounding, and a seed at the
            // sweep's last value is on it there.
            && (lo - ENDS..=hi + ENDS).contains(&lambda);
        (fits && set_distance(orbit, &between(p, q, lambda)) <= TOLERANCE).then_some(p.branch_id)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bp(branch: u32, parameter: f64, x: &[f64]) -> BranchPoint {
        BranchPoint {
            branch_id: branch,
            point: 0,
            parameter,
            period: x.len() as u32,
            x: x.to_vec(),
            v: vec![0.0; x.len()],
            stable: true,
            regime: String::new(),
            x_min: 0.0,
            x_max: 0.0,
        }
    }

    #[test]
    fn an_orbit_is_on_a_branch_where_the_interpolated_orbit_passes_through_it() {
        let results = ContinuationResults {
            dir: "c".into(),
            parameter: "model.omega".into(),
            // Branch 0 of period 2, its points listed in another cyclic order at 1.1; branch 1
            // of period 1 starts where branch 0 ends, and no pair across them is used.
            branches: vec![
                bp(0, 1.0, &[1.0, 3.0]),
                bp(0, 1.1, &[4.0, 2.0]),
                bp(1, 1.2, &[9.0]),
                bp(1, 1.3, &[9.0]),
            ],
            special: Vec::new(),
            curves: None,
        };
        assert_eq!(on_branch(&results, 1.05, 2, &[[3.5, 0.0], [1.5, 0.0]]), Some(0));
        assert_eq!(on_branch(&results, 1.05, 2, &[[3.5, 0.0], [1.6, 0.0]]), None, "0.1 off");
        assert_eq!(on_branch(&results, 1.05, 1, &[[1.5, 0.0]]), None, "another period");
        assert_eq!(on_branch(&results, 1.15, 1, &[[9.0, 0.0]]), None, "between two branches");
        assert_eq!(on_branch(&results, 1.25, 1, &[[9.0, 0.01]]), Some(1));
    }
}

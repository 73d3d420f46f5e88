//! What a trajectory's strobe points look like, in a form that can be compared across
//! trajectories: a canonical periodic orbit, or the cells of a grid that its points occupy
//! (the featurizing of Attractors.jl's recurrence mapper).

use crate::label::Label;
use crate::periodic::distance;
use serde::{Deserialize, Serialize};

/// The side of the square cells of the occupancy grid on the section, in units of `x` and `v`.
pub const DEFAULT_CELL: f64 = 0.25;

/// The cell holding a point, packed into one integer: the grid is fixed in absolute units, so
/// cells of different trajectories (and different runs) are comparable.
pub fn cell_of(p: [f64; 2], cell: f64) -> u64 {
    let ix = (p[0] / cell).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    let iv = (p[1] / cell).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    ((ix as u32 as u64) << 32) | iv as u32 as u64
}

/// The centre of a packed cell.
pub fn cell_centre(c: u64, cell: f64) -> [f64; 2] {
    let ix = (c >> 32) as u32 as i32;
    let iv = c as u32 as i32;
    [(ix as f64 + 0.5) * cell, (iv as f64 + 0.5) * cell]
}

/// The sorted, distinct cells occupied by `points`.
pub fn occupancy(points: &[[f64; 2]], cell: f64) -> Vec<u64> {
    let mut cells: Vec<u64> = points.iter().map(|&p| cell_of(p, cell)).collect();
    cells.sort_unstable();
    cells.dedup();
    cells
}

/// `|A ∩ B| / min(|A|, |B|)` of two sorted cell sets.
pub fn overlap(a: &[u64], b: &[u64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let (mut i, mut j, mut common) = (0, 0, 0usize);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                common += 1;
                i += 1;
                j += 1;
            }
        }
    }
    common as f64 / a.len().min(b.len()) as f64
}

/// The orbit's points rotated to start at the lexicographically smallest, so that the same
/// orbit seen from different phases looks the same.
pub fn canonical_orbit(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let start = (0..points.len())
        .min_by(|&i, &j| points[i][0].total_cmp(&points[j][0]).then(points[i][1].total_cmp(&points[j][1])))
        .unwrap_or(0);
    points[start..].iter().chain(&points[..start]).copied().collect()
}

/// Whether two orbits of the same period are one, up to a cyclic shift, within `tol`.
pub fn same_orbit(a: &[[f64; 2]], b: &[[f64; 2]], tol: f64) -> bool {
    a.len() == b.len()
        && !a.is_empty()
        && (0..b.len()).any(|s| a.iter().enumerate().all(|(i, &p)| distance(p, b[(i + s) % b.len()]) < tol))
}

/// A trajectory's features: its label and the shape of its strobe points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Features {
    pub label: Label,
    /// The period, for periodic trajectories.
    pub period: Option<u32>,
    /// The canonical orbit (periodic) or empty.
    pub orbit: Vec<[f64; 2]>,
    /// The occupied cells (non-periodic) or empty.
    pub cells: Vec<u64>,
    /// `[λ_max, λ_min]` per unit τ, when computed.
    pub lyapunov: Option<[f64; 2]>,
    /// The last strobe points of a run that is not periodic, in time order: the evidence of its
    /// end ([`crate::ends`]) by which it may join a catalogued orbit. Empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tail: Vec<[f64; 2]>,
}

impl Features {
    /// The features of a trajectory that has none to compare (it failed): unresolved, with no
    /// orbit and no cells, so it matches no attractor and founds none.
    pub fn none() -> Self {
        Features {
            label: Label::Unresolved,
            period: None,
            orbit: Vec::new(),
            cells: Vec::new(),
            lyapunov: None,
            tail: Vec::new(),
        }
    }

    /// The features of a labelled trajectory from its post-transient strobe points.
    pub fn new(
        label: Label,
        period: Option<usize>,
        points: &[[f64; 2]],
        lyapunov: Option<[f64; 2]>,
        cell: f64,
    ) -> Self {
        match period {
            Some(p) if label == Label::Periodic && points.len() >= p => Features {
                label,
                period: Some(p as u32),
                orbit: canonical_orbit(&points[points.len() - p..]),
                cells: Vec::new(),
                lyapunov,
                tail: Vec::new(),
            },
            _ => Features {
                label,
                period: None,
                orbit: Vec::new(),
                cells: occupancy(points, cell),
                lyapunov,
                tail: Vec::new(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_round_trip_and_negative_coordinates_are_distinct() {
        for p in [[-9.7, -1.9], [3.2, 2.3], [0.0, -0.1], [-0.1, 0.0]] {
            let c = cell_of(p, 0.25);
            let centre = cell_centre(c, 0.25);
            assert!((centre[0] - p[0]).abs() <= 0.125 + 1e-12 && (centre[1] - p[1]).abs() <= 0.125 + 1e-12);
        }
        assert_ne!(cell_of([-0.1, 0.1], 0.25), cell_of([0.1, 0.1], 0.25));
    }

    #[test]
    fn overlap_of_sets() {
        assert_eq!(overlap(&[1, 2, 3, 4], &[3, 4, 5]), 2.0 / 3.0);
        assert_eq!(overlap(&[1, 2], &[]), 0.0);
    }

    #[test]
    fn orbits_match_up_to_a_cyclic_shift() {
        let a = [[1.0, 0.0], [2.0, 1.0], [0.5, -1.0]];
        let b = [[2.0, 1.0], [0.5, -1.0], [1.0, 0.0 + 1e-9]];
        assert!(same_orbit(&a, &b, 1e-6));
        assert_eq!(
            canonical_orbit(&a),
            canonical_orbit(&b[..]).iter().map(|p| [p[0], (p[1] * 1e6).round() / 1e6]).collect::<Vec<_>>()
        );
        let c = [[2.0, 1.0], [1.0, 0.0], [0.5, -1.0]]; // the same points in another order
        assert!(!same_orbit(&a, &c, 1e-6));
    }
}

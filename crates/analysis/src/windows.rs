//! Windows of a noisy or faulty trajectory, labelled against the attractors of the ideal gear
//! at the same parameters, and the jump statistics they give (the paper's Figs. 5–8).
//!
//! Each window of `window` periods has a finite-time exponent (the mean of `ln |R_11|` per unit
//! τ over the window). It is *regular* when that exponent is negative (the window contracts, as
//! on a stable orbit) and *chaotic* when it is positive. Its `attractor_id` is the reference
//! attractor of that kind it lies closest to: for an orbit, the mean distance of the window's
//! points to the orbit, if below `near`; for a chaotic attractor, the share of its points in
//! the attractor's cells (or their neighbours), if at least one half.

use crate::catalogue::Attractor;
use crate::features::cell_of;
use crate::label::Label;
use crate::periodic::distance;
use serde::{Deserialize, Serialize};

/// One labelled window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub index: u32,
    pub label: Label,
    pub attractor_id: Option<u32>,
    pub ftle: f64,
}

/// The mean distance from `points` to the nearest point of `orbit`.
fn mean_distance(points: &[[f64; 2]], orbit: &[[f64; 2]]) -> f64 {
    let total: f64 =
        points.iter().map(|&p| orbit.iter().map(|&q| distance(p, q)).fold(f64::INFINITY, f64::min)).sum();
    total / points.len() as f64
}

/// The share of `points` in `cells` or their eight neighbours.
fn share_in_cells(points: &[[f64; 2]], cells: &[u64], cell: f64) -> f64 {
    let hit = points
        .iter()
        .filter(|&&p| {
            (-1..=1).any(|dx| {
                (-1..=1).any(|dv| {
                    let q = [p[0] + dx as f64 * cell, p[1] + dv as f64 * cell];
                    cells.binary_search(&cell_of(q, cell)).is_ok()
                })
            })
        })
        .count();
    hit as f64 / points.len() as f64
}

/// Labels one window from its points and finite-time exponent, against `references`.
pub fn label_window(
    index: u32,
    points: &[[f64; 2]],
    ftle: f64,
    references: &[&Attractor],
    near: f64,
    cell: f64,
) -> Window {
    if points.is_empty() || !ftle.is_finite() {
        return Window { index, label: Label::Unresolved, attractor_id: None, ftle };
    }
    let label = if ftle < 0.0 { Label::Periodic } else { Label::Chaotic };
    let attractor_id = match label {
        Label::Periodic => references
            .iter()
            .filter(|a| a.label == Label::Periodic)
            .map(|a| (a.id, mean_distance(points, &a.orbit)))
            .filter(|&(_, d)| d < near)
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(id, _)| id),
        _ => references
            .iter()
            .filter(|a| a.label != Label::Periodic)
            .map(|a| (a.id, share_in_cells(points, &a.cells, cell)))
            .filter(|&(_, s)| s >= 0.5)
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(id, _)| id),
    };
    Window { index, label, attractor_id, ftle }
}

/// What a trajectory's windows add up to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpStats {
    /// The share of windows that are regular.
    pub regular_fraction: f64,
    /// Changes between regular and chaotic from one window to the next.
    pub jumps: u32,
    /// Mean length of a run of regular windows, in periods (`None` if there was none).
    pub mean_dwell_regular: Option<f64>,
    /// Mean length of a run of chaotic windows, in periods.
    pub mean_dwell_chaotic: Option<f64>,
}

/// The jump statistics of labelled windows of `window` periods each.
pub fn jump_stats(windows: &[Window], window: u64) -> JumpStats {
    let kinds: Vec<Label> =
        windows.iter().map(|w| w.label).filter(|l| matches!(l, Label::Periodic | Label::Chaotic)).collect();
    let regular = kinds.iter().filter(|&&l| l == Label::Periodic).count();
    let jumps = kinds.windows(2).filter(|w| w[0] != w[1]).count() as u32;
    let mean_run = |of: Label| {
        let runs: Vec<usize> =
            kinds.chunk_by(|a, b| a == b).filter(|r| r[0] == of).map(|r| r.len()).collect();
        (!runs.is_empty()).then(|| runs.iter().sum::<usize>() as f64 / runs.len() as f64 * window as f64)
    };
    JumpStats {
        regular_fraction: if kinds.is_empty() { 0.0 } else { regular as f64 / kinds.len() as f64 },
        jumps,
        mean_dwell_regular: mean_run(Label::Periodic),
        mean_dwell_chaotic: mean_run(Label::Chaotic),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(label: Label) -> Window {
        Window { index: 0, label, attractor_id: None, ftle: 0.0 }
    }

    #[test]
    fn jumps_and_dwell_times() {
        use Label::*;
        let ws: Vec<Window> =
            [Periodic, Periodic, Chaotic, Chaotic, Chaotic, Periodic].into_iter().map(w).collect();
        let s = jump_stats(&ws, 100);
        assert_eq!(s.jumps, 2);
        assert!((s.regular_fraction - 0.5).abs() < 1e-15);
        assert_eq!(s.mean_dwell_regular, Some(150.0));
        assert_eq!(s.mean_dwell_chaotic, Some(300.0));
    }
}

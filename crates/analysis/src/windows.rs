//! Windows of a noisy or faulty trajectory, labelled against the attractors of the ideal gear
//! at the same parameters, and the jump statistics they give (the paper's Figs. 5–8).
//!
//! Each window of `window` periods has a finite-time exponent (the mean of `ln |R_11|` per unit
//! τ over the window). It is *regular* when that exponent is negative (the window contracts, as
//! on a stable orbit) and *chaotic* when it is positive. Its `attractor_id` is the reference
//! attractor of that kind it lies closest to: for an orbit, the mean distance of the window's
//! points to the orbit, if below `near`; for a chaotic attractor, the share of its points in
//! the attractor's cells (or their neighbours), if at least `share`.

use crate::catalogue::Attractor;
use crate::features::cell_of;
use crate::label::Label;
use crate::periodic::distance;
use serde::{Deserialize, Serialize};

/// What a window of a trajectory does: contract or stretch. Not a trajectory's [`Label`]: a
/// regular window of a noisy run is no periodic orbit. The `label` column of `windows.parquet`
/// spells it as it always has (`periodic`, `chaotic`, `unresolved`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WindowKind {
    /// A negative finite-time exponent: the window contracts, as on a stable orbit.
    Regular,
    /// A positive finite-time exponent.
    Chaotic,
    /// No points or no finite exponent.
    Unresolved,
}

impl WindowKind {
    /// The spelling of the `label` column of `windows.parquet`.
    pub fn as_str(self) -> &'static str {
        match self {
            WindowKind::Regular => "periodic",
            WindowKind::Chaotic => "chaotic",
            WindowKind::Unresolved => "unresolved",
        }
    }
}

/// How windows are assigned reference attractors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindowMatch {
    /// A regular window lies within this mean distance of a reference orbit to be assigned it.
    pub near: f64,
    /// A chaotic window has at least this share of its points in a reference attractor's cells
    /// (or their neighbours) to be assigned it.
    pub share: f64,
    /// The side of the occupancy cells.
    pub cell: f64,
}

/// One labelled window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub index: u32,
    pub kind: WindowKind,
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
    by: &WindowMatch,
) -> Window {
    if points.is_empty() || !ftle.is_finite() {
        return Window { index, kind: WindowKind::Unresolved, attractor_id: None, ftle };
    }
    let (near, cell) = (by.near, by.cell);
    let kind = if ftle < 0.0 { WindowKind::Regular } else { WindowKind::Chaotic };
    let attractor_id = match kind {
        WindowKind::Regular => references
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
            .filter(|&(_, s)| s >= by.share)
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(id, _)| id),
    };
    Window { index, kind, attractor_id, ftle }
}

/// What a trajectory's windows add up to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpStats {
    /// The share of windows that are regular (`None` without a complete window).
    pub regular_fraction: Option<f64>,
    /// Changes between regular and chaotic from one window to the next.
    pub jumps: u32,
    /// Mean length of a run of regular windows, in periods (`None` if there was none).
    pub mean_dwell_regular: Option<f64>,
    /// Mean length of a run of chaotic windows, in periods.
    pub mean_dwell_chaotic: Option<f64>,
}

/// The jump statistics of labelled windows of `window` periods each.
pub fn jump_stats(windows: &[Window], window: u64) -> JumpStats {
    let kinds: Vec<WindowKind> = windows
        .iter()
        .map(|w| w.kind)
        .filter(|k| matches!(k, WindowKind::Regular | WindowKind::Chaotic))
        .collect();
    let regular = kinds.iter().filter(|&&k| k == WindowKind::Regular).count();
    let jumps = kinds.windows(2).filter(|w| w[0] != w[1]).count() as u32;
    let mean_run = |of: WindowKind| {
        let runs: Vec<usize> =
            kinds.chunk_by(|a, b| a == b).filter(|r| r[0] == of).map(|r| r.len()).collect();
        (!runs.is_empty()).then(|| runs.iter().sum::<usize>() as f64 / runs.len() as f64 * window as f64)
    };
    JumpStats {
        regular_fraction: (!kinds.is_empty()).then(|| regular as f64 / kinds.len() as f64),
        jumps,
        mean_dwell_regular: mean_run(WindowKind::Regular),
        mean_dwell_chaotic: mean_run(WindowKind::Chaotic),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(kind: WindowKind) -> Window {
        Window { index: 0, kind, attractor_id: None, ftle: 0.0 }
    }

    #[test]
    fn jumps_and_dwell_times() {
        use WindowKind::*;
        let ws: Vec<Window> =
            [Regular, Regular, Chaotic, Chaotic, Chaotic, Regular].into_iter().map(w).collect();
        let s = jump_stats(&ws, 100);
        assert_eq!(s.jumps, 2);
        assert_eq!(s.regular_fraction, Some(0.5));
        assert_eq!(s.mean_dwell_regular, Some(150.0));
        assert_eq!(s.mean_dwell_chaotic, Some(300.0));
    }

    #[test]
    fn without_a_complete_window_there_is_no_regular_fraction() {
        // Issue #14, defect 4: not 0.0, which would say "never regular".
        let s = jump_stats(&[], 100);
        assert_eq!((s.regular_fraction, s.jumps, s.mean_dwell_regular), (None, 0, None));
        assert_eq!(jump_stats(&[w(WindowKind::Unresolved)], 100).regular_fraction, None);
    }
}

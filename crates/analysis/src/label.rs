//! Labels of a trajectory from its strobe points and its stretching rates.

use crate::periodic::detect_period;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// What a trajectory settled on, as the `label` column spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Label {
    Periodic,
    Quasiperiodic,
    Chaotic,
    Unresolved,
}

impl Label {
    pub fn as_str(self) -> &'static str {
        match self {
            Label::Periodic => "periodic",
            Label::Quasiperiodic => "quasiperiodic",
            Label::Chaotic => "chaotic",
            Label::Unresolved => "unresolved",
        }
    }
}

/// The thresholds of the labeller (see `docs/analysis.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Thresholds {
    /// The longest period looked for.
    pub max_period: usize,
    /// Strobe points `p` apart within this distance (max of `|Δx|`, `|Δv|`) repeat.
    pub period_tol: f64,
    /// `λ_max` above this (per unit τ), in both halves of the record, is chaos.
    pub chaos: f64,
    /// `|λ_max|` below this, without a period, is quasiperiodic motion.
    pub zero: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds { max_period: 64, period_tol: 1e-6, chaos: 0.01, zero: 2e-3 }
    }
}

/// The Lyapunov exponents per unit τ from per-period `ln |R_11|`, `ln |R_22|`.
pub fn exponents(log_stretch: &[[f64; 2]]) -> Option<[f64; 2]> {
    if log_stretch.is_empty() {
        return None;
    }
    let t = log_stretch.len() as f64 * TAU;
    let sum = log_stretch.iter().fold([0.0, 0.0], |a, l| [a[0] + l[0], a[1] + l[1]]);
    Some([sum[0] / t, sum[1] / t])
}

/// The label of a trajectory and its period: periodic if the strobe points repeat, else by
/// the largest Lyapunov exponent (when the stretching rates are known).
pub fn label(
    points: &[[f64; 2]],
    log_stretch: Option<&[[f64; 2]]>,
    th: &Thresholds,
) -> (Label, Option<usize>) {
    if let Some(p) = detect_period(points, th.max_period, th.period_tol) {
        return (Label::Periodic, Some(p));
    }
    let Some(logs) = log_stretch.filter(|l| l.len() >= 4) else {
        return (Label::Unresolved, None);
    };
    let half = logs.len() / 2;
    let (Some(all), Some(a), Some(b)) = (exponents(logs), exponents(&logs[..half]), exponents(&logs[half..]))
    else {
        return (Label::Unresolved, None);
    };
    let lmax = all[0];
    if lmax > th.chaos && a[0].min(b[0]) > 0.5 * th.chaos {
        (Label::Chaotic, None)
    } else if lmax.abs() < th.zero && a[0].abs() < th.zero && b[0].abs() < th.zero {
        (Label::Quasiperiodic, None)
    } else {
        (Label::Unresolved, None)
    }
}

//! Labels of a trajectory from its strobe points and its stretching rates, and the reason an
//! unresolved one is unresolved.

use crate::circle::invariant_circle;
use crate::periodic::{detect_period, detect_revolution_period, detect_settled_period, distance};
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

/// Why a trajectory is `unresolved`, as the `label_reason` column spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reason {
    /// The trajectory left the escape bound.
    Escaped,
    /// The integrator stopped on too many edge crossings in too short a time.
    Chattering,
    /// The integrator's step size underflowed (or its step budget ran out).
    StepUnderflow,
    /// No period, and no exponents to tell chaos from the rest (`lyapunov = false`).
    NoExponents,
    /// Fewer labelled points than the labeller needs.
    TooShort,
    /// The exponent over the first half of the labelled periods differs from the second's by
    /// more than `chaos`: the trajectory changed its nature during the record.
    Transient,
    /// `λ_max` is near zero (or weakly positive) without the evidence of an invariant circle:
    /// typically a multiplier near the unit circle at a bifurcation, where the strobe points
    /// converge too slowly to repeat within the record.
    SlowConvergence,
    /// The trajectory contracts fast enough that a periodic orbit would have been seen, but no
    /// period within the bound repeats (see `max_period`).
    LongPeriod,
}

impl Reason {
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Escaped => "escaped",
            Reason::Chattering => "chattering",
            Reason::StepUnderflow => "step-underflow",
            Reason::NoExponents => "no-exponents",
            Reason::TooShort => "too-short",
            Reason::Transient => "transient",
            Reason::SlowConvergence => "slow-convergence",
            Reason::LongPeriod => "long-period",
        }
    }
}

/// The thresholds of the labeller (see `docs/analysis.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Thresholds {
    /// The longest period looked for (on the one-period strobe map).
    pub max_period: usize,
    /// Strobe points `p` apart within this distance (max of `|Δx|`, `|Δv|`) repeat: the floor of
    /// the tolerance, see `period_tol_per_tol`.
    pub period_tol: f64,
    /// The period tolerance grows with the integration tolerance: it is
    /// `max(period_tol, period_tol_per_tol · max(rtol, atol))` (see [`Thresholds::for_tolerance`]).
    pub period_tol_per_tol: f64,
    /// `λ_max` above this (per unit τ), in both halves of the record, is chaos.
    pub chaos: f64,
    /// `|λ_max|` below this, with an invariant circle, is quasiperiodic motion.
    pub zero: f64,
    /// Batches of the labelled periods for the standard error of `λ_max`.
    pub batches: usize,
    /// An invariant circle keeps the cyclic order of its points in at least this share of steps.
    pub circle_order: f64,
    /// The points of a detected orbit of period `p > 1` lie at least this many period
    /// tolerances apart; closer, they are a sequence still converging with a multiplier near
    /// −1 (at a period doubling), not an orbit.
    pub orbit_separation: f64,
    /// A run that settled on a periodic orbit late in its record (after a chaotic transient,
    /// say) is periodic when its last `max(3p, settled_points)` points repeat `p` later, while it
    /// contracts there: fewer than the `2·max_period + p` of the detection over the record.
    pub settled_points: usize,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            max_period: 64,
            period_tol: 1e-6,
            period_tol_per_tol: 10.0,
            chaos: 0.01,
            zero: 2e-3,
            batches: 10,
            circle_order: 0.95,
            orbit_separation: 100.0,
            settled_points: 24,
        }
    }
}

impl Thresholds {
    /// These thresholds with the period tolerance of an integration at `rtol`, `atol`: a
    /// strobe point carries an error of some multiple of the tolerance, so a tolerance fixed in
    /// absolute terms would find no period in a coarse integration.
    pub fn for_tolerance(&self, rtol: f64, atol: f64) -> Thresholds {
        let scaled = self.period_tol_per_tol * rtol.max(atol);
        Thresholds { period_tol: self.period_tol.max(scaled), ..self.clone() }
    }
}

/// The labeller's verdict on one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub label: Label,
    /// The period in strobe points (periodic).
    pub period: Option<usize>,
    /// Why the label is `unresolved` (`None` for the others).
    pub reason: Option<Reason>,
}

impl Verdict {
    fn unresolved(reason: Reason) -> Self {
        Verdict { label: Label::Unresolved, period: None, reason: Some(reason) }
    }

    fn resolved(label: Label, period: Option<usize>) -> Self {
        Verdict { label, period, reason: None }
    }
}

/// A detected period `p > 1` is an orbit only when its points lie `orbit_separation` period
/// tolerances apart; closer, the sequence is still converging (at a period doubling).
fn periodic_or_converging(points: &[[f64; 2]], p: usize, th: &Thresholds) -> Verdict {
    let orbit = &points[points.len() - p..];
    let apart = th.orbit_separation * th.period_tol;
    let separated =
        orbit.iter().enumerate().all(|(i, &a)| orbit[i + 1..].iter().all(|&b| distance(a, b) >= apart));
    if separated {
        Verdict::resolved(Label::Periodic, Some(p))
    } else {
        Verdict::unresolved(Reason::SlowConvergence)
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

/// The standard error of `λ_max` by batch means: the spread of the exponents of `batches`
/// consecutive batches of periods over `√batches`.
pub fn lyapunov_stderr(log_stretch: &[[f64; 2]], batches: usize) -> Option<f64> {
    let len = log_stretch.len() / batches.max(2);
    if len == 0 {
        return None;
    }
    let means: Vec<f64> = log_stretch.chunks_exact(len).filter_map(|c| exponents(c).map(|e| e[0])).collect();
    let k = means.len() as f64;
    let mean = means.iter().sum::<f64>() / k;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1.0);
    Some((var / k).sqrt())
}

/// The label of a trajectory of the ideal gear and its period: see [`classify`].
pub fn label(
    points: &[[f64; 2]],
    log_stretch: Option<&[[f64; 2]]>,
    th: &Thresholds,
) -> (Label, Option<usize>) {
    let v = classify(points, log_stretch, th, None);
    (v.label, v.period)
}

/// The verdict on a trajectory from its labelled strobe points and, when known, its per-period
/// stretching rates. `revolution` is the gear's period in strobe points when its stiffness
/// repeats once per revolution (broken teeth, per-tooth noise): a periodic orbit then has a period
/// that is a multiple of it, looked for beyond `max_period` as long as the points show three
/// repetitions.
///
/// Without a period: `chaotic` when `λ_max > chaos` overall and above `chaos/2` in each half;
/// `quasiperiodic` only with the positive evidence of an invariant circle (the points keep their
/// cyclic order around their centre, and `|λ_max|` is below `zero` and within two standard
/// errors of 0); otherwise `unresolved` with its [`Reason`].
pub fn classify(
    points: &[[f64; 2]],
    log_stretch: Option<&[[f64; 2]]>,
    th: &Thresholds,
    revolution: Option<usize>,
) -> Verdict {
    if let Some(p) = detect_period(points, th.max_period, th.period_tol) {
        return periodic_or_converging(points, p, th);
    }
    // Settled late: the end repeats, and the run contracts there (a chaotic record can come
    // back near an unstable orbit, but it does not contract onto it).
    if let Some(p) = detect_settled_period(points, th.max_period, th.period_tol, th.settled_points) {
        let need = (3 * p).max(th.settled_points);
        let contracts = log_stretch
            .filter(|l| l.len() >= need)
            .and_then(|l| exponents(&l[l.len() - need..]))
            .is_none_or(|e| e[0] < 0.0);
        if contracts {
            return periodic_or_converging(points, p, th);
        }
    }
    // The revolution's orbits are near-repeats of a shorter one by nature (a small fault
    // perturbs a period-3 orbit into a period-150 one): no separation test there.
    if let Some(m) = revolution
        && let Some(p) = detect_revolution_period(points, m, th.period_tol)
    {
        return Verdict::resolved(Label::Periodic, Some(p));
    }
    let Some(logs) = log_stretch else {
        return Verdict::unresolved(Reason::NoExponents);
    };
    if logs.len() < 4 || points.len() < 4 {
        return Verdict::unresolved(Reason::TooShort);
    }
    let half = logs.len() / 2;
    let (Some(all), Some(a), Some(b)) = (exponents(logs), exponents(&logs[..half]), exponents(&logs[half..]))
    else {
        return Verdict::unresolved(Reason::TooShort);
    };
    let lmax = all[0];
    if !lmax.is_finite() {
        return Verdict::unresolved(Reason::TooShort);
    }
    if lmax > th.chaos && a[0].min(b[0]) > 0.5 * th.chaos {
        return Verdict::resolved(Label::Chaotic, None);
    }
    if (a[0] - b[0]).abs() > th.chaos {
        return Verdict::unresolved(Reason::Transient);
    }
    let stderr = lyapunov_stderr(logs, th.batches).unwrap_or(f64::INFINITY);
    if lmax.abs() < th.zero
        && lmax.abs() <= 2.0 * stderr
        && invariant_circle(points, th.circle_order).is_some()
    {
        return Verdict::resolved(Label::Quasiperiodic, None);
    }
    // A contraction this strong over half the record would have brought a periodic orbit
    // within the period tolerance: the period is beyond the bound, not slow to show.
    let contraction = lmax * TAU * half as f64;
    if lmax < -th.zero && contraction < th.period_tol.ln() {
        Verdict::unresolved(Reason::LongPeriod)
    } else {
        Verdict::unresolved(Reason::SlowConvergence)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_period_tolerance_follows_the_integration_tolerance_above_its_floor() {
        let th = Thresholds::default();
        assert_eq!(th.for_tolerance(1e-8, 1e-8).period_tol, 1e-6, "the floor");
        assert_eq!(th.for_tolerance(1e-4, 1e-6).period_tol, 1e-3, "10·max(rtol, atol)");
        assert_eq!(th.for_tolerance(1e-9, 1e-5).period_tol, 1e-4);
    }

    /// Points of an irrational rotation on a closed curve, and stretching rates whose mean is
    /// zero: the positive evidence `quasiperiodic` needs.
    fn torus(n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let rho = 0.2 * 2f64.sqrt();
        let points = (0..n).map(|i| (TAU * rho * i as f64).sin_cos()).map(|(s, c)| [2.0 * c, s]).collect();
        let logs = (0..n).map(|i| [0.01 * (TAU * rho * i as f64).cos(), -0.5]).collect();
        (points, logs)
    }

    #[test]
    fn quasiperiodic_needs_an_invariant_circle_not_only_a_zero_exponent() {
        let th = Thresholds::default();
        let (points, logs) = torus(1000);
        let v = classify(&points, Some(&logs), &th, None);
        assert_eq!((v.label, v.reason), (Label::Quasiperiodic, None));
        // The same exponents on points that scramble the circle's order: no evidence.
        let scrambled: Vec<[f64; 2]> = (0..1000).map(|i| points[(i * 617) % 1000]).collect();
        let v = classify(&scrambled, Some(&logs), &th, None);
        assert_eq!((v.label, v.reason), (Label::Unresolved, Some(Reason::SlowConvergence)));
        // Without exponents nothing but a period can be told.
        assert_eq!(classify(&points, None, &th, None).reason, Some(Reason::NoExponents));
    }

    #[test]
    fn a_clear_contraction_without_a_period_is_a_long_period_and_a_change_of_half_a_transient() {
        let th = Thresholds::default();
        let (points, _) = torus(1000);
        let contracting = vec![[-0.3, -0.4]; 1000]; // λ_max = −0.3/2π per unit τ
        assert_eq!(classify(&points, Some(&contracting), &th, None).reason, Some(Reason::LongPeriod));
        let changing: Vec<[f64; 2]> =
            (0..1000).map(|i| if i < 500 { [0.5, -1.0] } else { [-0.3, -0.4] }).collect();
        assert_eq!(classify(&points, Some(&changing), &th, None).reason, Some(Reason::Transient));
        let chaotic = vec![[0.4, -1.0]; 1000];
        assert_eq!(classify(&points, Some(&chaotic), &th, None).label, Label::Chaotic);
    }
}

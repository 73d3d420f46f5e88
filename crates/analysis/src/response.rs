//! What a gear engineer reads off a response (SPEC §10): the impact regime, the share of time
//! in contact, in the gap and on the back flank, the impacts per forcing period, and the RMS,
//! mean and range of the displacement, all over the continuous trajectory.
//!
//! [`ResponseMeter`] watches the integrator's accepted steps. Every step is one smooth piece
//! (the integrator restarts at each located edge crossing), so a step lies on one piece of the
//! backlash and the fractions are sums of step lengths: integrals over time, not counts of
//! samples. `∫x dτ` and `∫x² dτ` are integrated exactly from the dense output's quartic in `θ`,
//! and the extrema of `x` include the quartic's interior extrema, not only the step ends.

use gearbif_model::exact::Span;
use gearbif_model::{Contact, Regime, Step};
use gearbif_ode::Dense;
use gearbif_ode::roots::illinois;
use std::collections::VecDeque;
use std::f64::consts::TAU;

/// A response's features over a stretch of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// From `x_min`, by [`Regime::of`].
    pub regime: Regime,
    /// Share of the time with `x > 0` (the drive flanks in contact).
    pub contact_fraction: f64,
    /// Share of the time with `−η ≤ x ≤ 0` (inside the backlash).
    pub gap_fraction: f64,
    /// Share of the time with `x < −η` (the back flanks in contact).
    pub back_fraction: f64,
    /// Crossings from the gap into drive-flank contact, per forcing period `2π`.
    pub impacts_drive: f64,
    /// Crossings from the gap into back-flank contact, per forcing period.
    pub impacts_back: f64,
    /// `√⟨x²⟩`, the time average over the stretch.
    pub x_rms: f64,
    /// `⟨x⟩`, the time average.
    pub x_mean: f64,
    pub x_min: f64,
    pub x_max: f64,
    /// The length of the stretch in forcing periods.
    pub periods: f64,
}

/// Accumulates a [`Response`] over the steps that fall in `[from, to]` (clipped to it).
#[derive(Debug, Clone)]
pub struct ResponseMeter {
    eta: f64,
    from: f64,
    to: f64,
    /// Time on the drive flank, in the gap, on the back flank.
    time: [f64; 3],
    /// Entries into drive and into back contact.
    entries: [u64; 2],
    int_x: f64,
    int_x2: f64,
    x_min: f64,
    x_max: f64,
    /// The piece of the backlash the trajectory was last seen clearly on.
    piece: Option<Contact>,
}

/// A step whose middle lies closer to an edge than this (in `x`) is too close to tell its
/// piece from a rounding error of the edge crossing (located to about 1e-13 in `τ`): it does
/// not change the piece that entries are counted from.
const EDGE_SLACK: f64 = 1e-10;

impl ResponseMeter {
    /// A meter of the stretch `[from, to]` of `τ`, for backlash `η`.
    pub fn new(eta: f64, from: f64, to: f64) -> Self {
        ResponseMeter {
            eta,
            from,
            to,
            time: [0.0; 3],
            entries: [0; 2],
            int_x: 0.0,
            int_x2: 0.0,
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            piece: None,
        }
    }

    /// Takes in one accepted step (a Dormand–Prince step or an exact piece); component 0 of
    /// the state is `x`.
    pub fn step<const N: usize>(&mut self, step: &Step<'_, N>) {
        let (t0, t1) = (step.t0(), step.t1());
        if t1 <= t0 || t1.is_nan() || t0 >= self.to {
            return;
        }
        let x_mid = match step {
            Step::Dopri5(dense) => dense.component_at_theta(0, 0.5 * dense.theta(t1)),
            Step::Exact(span) => span.at(0.5 * (t0 + t1))[0],
        };
        let here = Contact::of(x_mid, self.eta);
        if x_mid.abs().min((x_mid + self.eta).abs()) > EDGE_SLACK {
            if let Some(before) = self.piece
                && before != here
                && t0 >= self.from
            {
                match here {
                    Contact::Drive => self.entries[0] += 1,
                    Contact::Back => self.entries[1] += 1,
                    Contact::Gap => {}
                }
            }
            self.piece = Some(here);
        }
        let (a, b) = (t0.max(self.from), t1.min(self.to));
        if b <= a {
            return;
        }
        let slot = match here {
            Contact::Drive => 0,
            Contact::Gap => 1,
            Contact::Back => 2,
        };
        self.time[slot] += b - a;
        let (ix, ix2, lo, hi) = match step {
            Step::Dopri5(dense) => dense_moments(dense, a, b),
            Step::Exact(span) => exact_moments(span, a, b),
        };
        self.int_x += ix;
        self.int_x2 += ix2;
        self.x_min = self.x_min.min(lo);
        self.x_max = self.x_max.max(hi);
    }

    /// Adds what `other` saw (a later stretch) to this meter's sums.
    pub fn absorb(&mut self, other: &ResponseMeter) {
        for (t, o) in self.time.iter_mut().zip(other.time) {
            *t += o;
        }
        for (e, o) in self.entries.iter_mut().zip(other.entries) {
            *e += o;
        }
        self.int_x += other.int_x;
        self.int_x2 += other.int_x2;
        self.x_min = self.x_min.min(other.x_min);
        self.x_max = self.x_max.max(other.x_max);
        self.piece = other.piece.or(self.piece);
    }

    /// The features of what was seen, or `None` if no time of the stretch was.
    pub fn finish(&self) -> Option<Response> {
        let total: f64 = self.time.iter().sum();
        if total <= 0.0 || total.is_nan() {
            return None;
        }
        let periods = total / TAU;
        Some(Response {
            regime: Regime::of(self.x_min, self.eta),
            contact_fraction: self.time[0] / total,
            gap_fraction: self.time[1] / total,
            back_fraction: self.time[2] / total,
            impacts_drive: self.entries[0] as f64 / periods,
            impacts_back: self.entries[1] as f64 / periods,
            x_rms: (self.int_x2 / total).max(0.0).sqrt(),
            x_mean: self.int_x / total,
            x_min: self.x_min,
            x_max: self.x_max,
            periods,
        })
    }
}

/// The response of one trajectory as the mapper sees it: forcing period by period, the
/// labelled periods `first..=last` (strobe indices) summed, and the last `keep` periods kept
/// one by one, so that a periodic run is measured over a whole number of its orbits (issue
/// #19) and a run that stops on a known attractor over the periods that made it certain.
#[derive(Debug, Clone)]
pub struct ResponseWatch {
    eta: f64,
    section_phase: f64,
    offset: u64,
    first: u64,
    last: u64,
    /// The period in progress, `(τ_{n−1}, τ_n]`.
    current: ResponseMeter,
    labelled: ResponseMeter,
    recent: VecDeque<ResponseMeter>,
    keep: usize,
}

impl ResponseWatch {
    /// Watches the periods ending at strobe points `first..=last` of a run whose strobe `n` is at
    /// `τ_n = 2π(offset + n) + section_phase` (`offset` periods of its clock ran before it),
    /// keeping the last `keep` periods of any run for [`ResponseWatch::finish`].
    pub fn new(eta: f64, section_phase: f64, offset: u64, first: u64, last: u64, keep: usize) -> Self {
        let strobe = |n: u64| (offset + n) as f64 * TAU + section_phase;
        ResponseWatch {
            eta,
            section_phase,
            offset,
            first,
            last,
            current: ResponseMeter::new(eta, f64::NEG_INFINITY, strobe(1)),
            labelled: ResponseMeter::new(eta, strobe(first.saturating_sub(1)), strobe(last)),
            recent: VecDeque::with_capacity(keep + 1),
            keep,
        }
    }

    /// Takes in one accepted step (they land on the strobe times).
    pub fn step<const N: usize>(&mut self, step: &Step<'_, N>) {
        self.current.step(step);
    }

    /// The trajectory has reached strobe point `n`: period `n` is complete.
    pub fn strobe(&mut self, n: u64) {
        let strobe = |n: u64| (self.offset + n) as f64 * TAU + self.section_phase;
        let mut next = ResponseMeter::new(self.eta, strobe(n), strobe(n + 1));
        next.piece = self.current.piece;
        let done = std::mem::replace(&mut self.current, next);
        if (self.first..=self.last).contains(&n) {
            self.labelled.absorb(&done);
        }
        if self.keep > 0 {
            if self.recent.len() == self.keep {
                self.recent.pop_front();
            }
            self.recent.push_back(done);
        }
    }

    /// The features over the labelled periods that ran, or, for a run that stopped before
    /// they began, over its last `tail` periods (at most `keep`).
    pub fn finish(&self, tail: usize) -> Option<Response> {
        self.labelled.finish().or_else(|| self.last(tail.min(self.recent.len())))
    }

    /// The features over the last `periods` periods that ran (the one ending at the last strobe
    /// point seen among them): `None` for none, or for more than were kept.
    pub fn last(&self, periods: usize) -> Option<Response> {
        if periods == 0 || periods > self.recent.len() {
            return None;
        }
        let mut sum = ResponseMeter::new(self.eta, 0.0, 0.0);
        for m in self.recent.iter().skip(self.recent.len() - periods) {
            sum.absorb(m);
        }
        sum.finish()
    }

    /// How many of the last periods are kept.
    pub fn kept(&self) -> usize {
        self.recent.len()
    }
}

/// `(∫x, ∫x², min x, max x)` over `[a, b]` of a Dormand–Prince step: exact on its quartic.
fn dense_moments<const N: usize>(dense: &Dense<N>, a: f64, b: f64) -> (f64, f64, f64, f64) {
    let h = dense.h();
    let (ta, tb) = (dense.theta(a), dense.theta(b));
    let p = dense.polynomial(0);
    let (lo, hi) = extrema(&p, ta, tb, dense.at(a)[0], dense.at(b)[0]);
    (h * integral(&p, ta, tb), h * integral(&square(&p), ta, tb), lo, hi)
}

/// Gauss–Legendre nodes and weights on `[−1, 1]`, 8 points (exact for degree 15).
const GAUSS: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// Sub-intervals of an exact piece for quadrature and the search for extrema: short against
/// the forcing period and the contact's natural period.
const EXACT_PANEL: f64 = 0.25;

/// `(∫x, ∫x², min x, max x)` over `[a, b]` of an exact piece: 8-point Gauss–Legendre on
/// panels of [`EXACT_PANEL`] (the piece is analytic, so this is exact to round-off for
/// the gear's time scales), and the extrema at the ends and at every sign change of `v`
/// between panel ends, located by Illinois on `v`.
fn exact_moments<const N: usize>(span: &Span<N>, a: f64, b: f64) -> (f64, f64, f64, f64) {
    let panels = ((b - a) / EXACT_PANEL).ceil().max(1.0) as usize;
    let w = (b - a) / panels as f64;
    let (mut ix, mut ix2) = (0.0, 0.0);
    let first = span.at(a);
    let (mut lo, mut hi) = (first[0], first[0]);
    let mut left = (a, first[1]);
    for k in 0..panels {
        let (l, r) = (a + k as f64 * w, if k + 1 == panels { b } else { a + (k + 1) as f64 * w });
        let (mid, half) = (0.5 * (l + r), 0.5 * (r - l));
        for (node, weight) in GAUSS {
            let x = span.at(mid + half * node)[0];
            ix += weight * half * x;
            ix2 += weight * half * x * x;
        }
        let end = span.at(r);
        lo = lo.min(end[0]);
        hi = hi.max(end[0]);
        let (tl, vl) = left;
        if (vl > 0.0 && end[1] < 0.0) || (vl < 0.0 && end[1] > 0.0) {
            let sg = if vl > 0.0 { 1.0 } else { -1.0 };
            let (t0, t1) = illinois(|t| sg * span.at(t)[1], tl, r, sg * vl, sg * end[1], 1e-15);
            let x = span.at(0.5 * (t0 + t1))[0];
            lo = lo.min(x);
            hi = hi.max(x);
        }
        left = (r, end[1]);
    }
    (ix, ix2, lo, hi)
}

/// `∫_a^b Σ_k p_k θ^k dθ`, by Horner on the antiderivative.
fn integral<const M: usize>(p: &[f64; M], a: f64, b: f64) -> f64 {
    let anti = |t: f64| p.iter().enumerate().rev().fold(0.0, |acc, (k, &c)| acc * t + c / (k + 1) as f64) * t;
    anti(b) - anti(a)
}

/// The coefficients of `p²`.
fn square(p: &[f64; 5]) -> [f64; 9] {
    let mut q = [0.0; 9];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in p.iter().enumerate() {
            q[i + j] += a * b;
        }
    }
    q
}

fn horner(p: &[f64], t: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * t + c)
}

/// The smallest and largest value of the quartic `p` on `[a, b]`, whose end values are `pa`
/// and `pb`: the ends and every root of `p'` inside. The roots of `p''` (a quadratic) split
/// `[a, b]` into pieces on which `p'` is monotone, so each holds at most one root, bracketed.
fn extrema(p: &[f64; 5], a: f64, b: f64, pa: f64, pb: f64) -> (f64, f64) {
    let d1 = [p[1], 2.0 * p[2], 3.0 * p[3], 4.0 * p[4]];
    let mut cuts = vec![a];
    cuts.extend(quadratic_roots(12.0 * p[4], 6.0 * p[3], 2.0 * p[2]).into_iter().filter(|&r| r > a && r < b));
    cuts.push(b);
    cuts.sort_by(f64::total_cmp);
    let (mut lo, mut hi) = (pa.min(pb), pa.max(pb));
    for w in cuts.windows(2) {
        let (l, r) = (w[0], w[1]);
        let (fl, fr) = (horner(&d1, l), horner(&d1, r));
        if (fl >= 0.0) == (fr >= 0.0) {
            continue;
        }
        // Orient so that f(l) ≥ 0 > f(r), as the root finder wants.
        let s = if fl >= 0.0 { 1.0 } else { -1.0 };
        let (x0, x1) = illinois(|t| s * horner(&d1, t), l, r, s * fl, s * fr, 1e-15);
        let v = horner(p, 0.5 * (x0 + x1));
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo, hi)
}

/// The real roots of `c2 t² + c1 t + c0` (of the linear equation where `c2 = 0`).
fn quadratic_roots(c2: f64, c1: f64, c0: f64) -> Vec<f64> {
    if c2 == 0.0 {
        return if c1 == 0.0 { Vec::new() } else { vec![-c0 / c1] };
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return Vec::new();
    }
    // The stable form: q = −(c1 + sign(c1)·√disc)/2, roots q/c2 and c0/q.
    let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
    if q == 0.0 { vec![0.0] } else { vec![q / c2, c0 / q] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_integrals_and_extrema_are_exact() {
        // p = 1 − 3θ² + θ⁴: ∫₀¹ p = 1 − 1 + 1/5, and ∫₀¹ p² term by term.
        let p = [1.0, 0.0, -3.0, 0.0, 1.0];
        assert!((integral(&p, 0.0, 1.0) - 0.2).abs() < 1e-15);
        let want = 1.0 - 2.0 + 9.0 / 5.0 + 2.0 / 5.0 - 6.0 / 7.0 + 1.0 / 9.0;
        assert!((integral(&square(&p), 0.0, 1.0) - want).abs() < 1e-14);
        // On [−2, 2] the interior minima sit at θ = ±√1.5 with p = 1 − 4.5 + 2.25 = −1.25; on
        // [−1, 1] they lie outside, the ends give −1, and the interior maximum p(0) = 1.
        let (lo, hi) = extrema(&p, -2.0, 2.0, horner(&p, -2.0), horner(&p, 2.0));
        assert!((lo + 1.25).abs() < 1e-14 && (hi - 5.0).abs() < 1e-14, "{lo} {hi}");
        let (lo, hi) = extrema(&p, -1.0, 1.0, horner(&p, -1.0), horner(&p, 1.0));
        assert!((lo + 1.0).abs() < 1e-14 && (hi - 1.0).abs() < 1e-14, "{lo} {hi}");
        // p' with three roots: p = θ²(θ − 1)² on [−0.1, 0.9] has the ends 0.0121 and 0.0081,
        // and inside them the minimum 0 at θ = 0 and the maximum 1/16 at θ = 1/2.
        let p = [0.0, 0.0, 1.0, -2.0, 1.0];
        let (lo, hi) = extrema(&p, -0.1, 0.9, horner(&p, -0.1), horner(&p, 0.9));
        assert!(lo.abs() < 1e-15 && (hi - 0.0625).abs() < 1e-15, "{lo} {hi}");
    }
}

//! Which located special point explains an event between two sweep values.
//!
//! An event lies between two neighbouring resolved sweep values `a` and `b` (a hysteresis end
//! between the last value where the up and down chains agree and the first where they part, or
//! a change between two resolved neighbours of a line). A special point explains it only when
//! - its parameter lies in `[min(a, b), max(a, b)]`: nothing outside the two values explains,
//!   however near (an unresolved task between them widens nothing: `a` and `b` are the resolved
//!   values either side of it);
//! - its kind and its orbit's period fit the two sides ([`fit`]): the side that ends is where
//!   the sweep's attractor stops (a chain's earlier side, either side on independent points),
//!   and only a point where that attractor's stable orbit ends — or, for a side that is not
//!   periodic, where the orbit the sweep lands on begins — is the cause.
//!
//! Among the points that fit, the best fit first, then the one nearest the value where the
//! ending side was last seen (the first thing the sweep met after it). Where none fits and the
//! side that ends is chaotic, the event is `likely-boundary-crisis` (a chaotic attractor ends
//! where it touches an unstable orbit, which a continuation of periodic orbits does not locate);
//! otherwise `unexplained`; either way with a reason ([`Verdict::reason`]).

use gearbif_store::{EventSide, SpecialPoint};

/// The special point kinds an event accepts, the preferred first ([`explain`], the older
/// interface; [`explain_event`] decides by [`fit`] instead).
pub type Accepts = &'static [&'static str];

pub const HYSTERESIS: Accepts = &["fold", "period-doubling", "grazing"];
pub const REGIME: Accepts = &["grazing", "fold", "period-doubling"];
pub const DOUBLING: Accepts = &["period-doubling", "fold", "grazing"];
pub const JUMP: Accepts = &["fold", "grazing", "period-doubling"];

/// What [`explain`] or [`explain_event`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The continuation (its index among those given).
    pub continuation: usize,
    pub branch_id: u32,
    pub point: u32,
    pub kind: String,
    pub value: f64,
    /// From the special point to `[min(a, b), max(a, b)]`: always 0, as only a point between
    /// the two values explains.
    pub distance: f64,
}

/// The distance from `x` to the interval `[lo, hi]`.
pub fn distance_to(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo - x
    } else if x > hi {
        x - hi
    } else {
        0.0
    }
}

/// Whether a special point of period `p` and this kind belongs to an event whose sides have
/// the periods `periods` (any, where no side is periodic).
fn period_fits(kind: &str, p: u32, periods: &[Option<u32>]) -> bool {
    let known: Vec<u32> = periods.iter().flatten().copied().collect();
    known.is_empty() || known.iter().any(|&q| q == p || (kind == "period-doubling" && q == 2 * p))
}

/// The special point among `special` (each with its continuation's index) of a kind `accepts`
/// and a period of one of `periods` that lies between sweep values `a` and `b`, if any: the
/// preferred kind first, then the one nearest `a`. Kept for callers that choose the kinds
/// themselves; the rows use [`explain_event`].
pub fn explain(
    special: &[(usize, &SpecialPoint)],
    a: f64,
    b: f64,
    accepts: Accepts,
    periods: &[Option<u32>],
) -> Option<Found> {
    let (lo, hi) = (a.min(b), a.max(b));
    special
        .iter()
        .filter(|(_, s)| lo <= s.parameter && s.parameter <= hi)
        .filter_map(|&(c, s)| {
            let rank = accepts.iter().position(|k| *k == s.kind)?;
            period_fits(&s.kind, s.period, periods).then_some((rank, c, s))
        })
        .min_by(|x, y| x.0.cmp(&y.0).then((x.2.parameter - a).abs().total_cmp(&(y.2.parameter - a).abs())))
        .map(|(_, c, s)| found(c, s))
}

fn found(c: usize, s: &SpecialPoint) -> Found {
    Found {
        continuation: c,
        branch_id: s.branch_id,
        point: s.point,
        kind: s.kind.clone(),
        value: s.parameter,
        distance: 0.0,
    }
}

/// Which side of an event is the one the sweep leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// The `from` side (a chain's earlier task; a hysteresis interval's upper end, where the up
    /// chain leaves its attractor).
    From,
    /// The `to` side (a hysteresis interval's lower end, where the down chain leaves its own).
    To,
    /// Either (independent points, a two-axis sweep's cells: no direction).
    Either,
}

/// The period of a periodic side.
fn periodic(s: &EventSide) -> Option<u32> {
    match s.label.as_deref() {
        Some("periodic") | None => s.period,
        _ => None,
    }
}

/// `Some(k)` where `hi = lo · 2^k`, `k ≥ 1`.
fn doublings(lo: u32, hi: u32) -> Option<u32> {
    (lo > 0 && hi > lo && hi.is_multiple_of(lo) && (hi / lo).is_power_of_two())
        .then(|| (hi / lo).trailing_zeros())
}

fn regimes_differ(a: &EventSide, b: &EventSide) -> bool {
    a.regime.is_some() && b.regime.is_some() && a.regime != b.regime
}

/// How well a special point (or curve) of `kind` on an orbit of period `period` explains the
/// sweep leaving side `ends` for side `begins`: `Some(rank)`, lower better, or `None` where it
/// cannot be the cause.
/// - The same period on both sides: on one attractor (the same `attractor_id`, or unknown) and
///   in another regime, a grazing of that orbit, before a fold or doubling of it; on two
///   attractors the sweep tells apart (a jump to another orbit of the period), a fold of it, a
///   doubling, then a grazing where the regime changes.
/// - A period doubling or halving (`q = 2^k p` or `p = 2^k q`): a doubling of an orbit of the
///   cascade between them (the one at the smaller period first, for a halving the one the
///   ending orbit was born at), before a fold of the ending orbit, and, where the regime changes
///   too, a grazing of either orbit last.
/// - A periodic side that ends, otherwise: a fold of its orbit, then a doubling of it (which
///   ends its stable stretch), then, where the regime changes too, a grazing of it.
/// - A side that ends and is not periodic (chaotic, quasiperiodic) for a periodic one: a fold of
///   the orbit it lands on (born there: intermittency, mode locking, a crisis), then a doubling
///   of it (its stable stretch begins there), then, where the regime changes, a grazing of it.
/// - Two non-periodic sides: no special point of a periodic orbit (a chaotic attractor's own
///   grazing is [`attractor_grazing`]'s).
pub fn fit(kind: &str, period: u32, ends: &EventSide, begins: &EventSide) -> Option<u32> {
    let graze = regimes_differ(ends, begins);
    match (periodic(ends), periodic(begins)) {
        (Some(p), Some(q)) if p == q => {
            // Two attractors the sweep tells apart: a jump from one orbit to another, which ends
            // where the first does; else one orbit across an edge.
            let other = ends.attractor_id.is_some()
                && begins.attractor_id.is_some()
                && ends.attractor_id != begins.attractor_id;
            match kind {
                "grazing" if period == p && graze => Some(if other { 2 } else { 0 }),
                "fold" if period == p => Some(if other { 0 } else { 1 }),
                "period-doubling" if period == p => Some(if other { 1 } else { 2 }),
                _ => None,
            }
        }
        (Some(p), Some(q)) if doublings(p.min(q), p.max(q)).is_some() => {
            let k = doublings(p.min(q), p.max(q)).unwrap_or(0);
            let cascade = (0..k).any(|j| period == p.min(q) << j);
            let first = if p < q { p } else { p / 2 };
            match kind {
                "period-doubling" if period == first => Some(0),
                "period-doubling" if cascade => Some(1),
                "fold" if period == p => Some(2),
                // The regime part of a change that is also a doubling (a grazing of either
                // orbit between them).
                "grazing" if graze && (period == p || period == q) => Some(3),
                _ => None,
            }
        }
        (Some(p), _) => match kind {
            "fold" if period == p => Some(0),
            "period-doubling" if period == p => Some(1),
            "grazing" if period == p && graze => Some(2),
            _ => None,
        },
        (None, Some(q)) if ends.label.is_some() => match kind {
            "fold" if period == q => Some(0),
            "period-doubling" if period == q => Some(1),
            "grazing" if period == q && graze => Some(2),
            _ => None,
        },
        _ => None,
    }
}

/// [`fit`] with the side that ends given by `ending` (both ways for [`Ending::Either`]).
pub fn fit_event(kind: &str, period: u32, from: &EventSide, to: &EventSide, ending: Ending) -> Option<u32> {
    match ending {
        Ending::From => fit(kind, period, from, to),
        Ending::To => fit(kind, period, to, from),
        Ending::Either => fit(kind, period, from, to).into_iter().chain(fit(kind, period, to, from)).min(),
    }
}

/// What explains an event, or why nothing does.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The special point's kind, `likely-boundary-crisis` or `unexplained`.
    pub explained_by: String,
    pub found: Option<Found>,
    /// Why nothing explains it (for `likely-boundary-crisis` and `unexplained`).
    pub reason: Option<String>,
}

/// A side in words: `period 3`, `chaotic`.
pub fn describe(s: &EventSide) -> String {
    match (s.label.as_deref(), s.period) {
        (Some("periodic") | None, Some(p)) => format!("period {p}"),
        (Some(l), _) => l.to_string(),
        (None, None) => "?".into(),
    }
}

/// What would have explained the sweep leaving `ends` for `begins`, in words.
pub(crate) fn wanted(ends: &EventSide, begins: &EventSide) -> String {
    let graze = if regimes_differ(ends, begins) { ", or a grazing of it" } else { "" };
    match (periodic(ends), periodic(begins)) {
        (Some(p), Some(q)) if p == q => format!("a fold or doubling of a period-{p} orbit{graze}"),
        (Some(p), Some(q)) if doublings(p.min(q), p.max(q)).is_some() => {
            format!(
                "a period doubling of the period-{} orbit or of its cascade to period {}",
                p.min(q),
                p.max(q)
            )
        }
        (Some(p), _) => format!("a fold or doubling of the period-{p} orbit that ends{graze}"),
        (None, Some(q)) if ends.label.is_some() => {
            format!("a fold or doubling of the period-{q} orbit it lands on{graze}")
        }
        _ => "a crisis or grazing of the attractor itself, which no periodic orbit's special point is".into(),
    }
}

/// One way an event may have happened: the sweep left side `ends` for side `begins`, and
/// `ends` was last seen at `last_seen` (one of the event's two values).
#[derive(Debug, Clone, Copy)]
pub struct Case<'a> {
    pub ends: &'a EventSide,
    pub begins: &'a EventSide,
    pub last_seen: f64,
}

/// The special point among `special` that explains the sweep leaving one side of the event
/// between sweep values `from_value` and `to_value` for the other ([`fit`], [`Ending`]), or
/// why none does.
pub fn explain_event(
    special: &[(usize, &SpecialPoint)],
    from_value: f64,
    to_value: f64,
    from: &EventSide,
    to: &EventSide,
    ending: Ending,
) -> Verdict {
    let forward = Case { ends: from, begins: to, last_seen: from_value };
    let backward = Case { ends: to, begins: from, last_seen: to_value };
    let cases: &[Case] = match ending {
        Ending::From => &[forward],
        Ending::To => &[backward],
        Ending::Either => &[forward, backward],
    };
    explain_cases(special, from_value, to_value, cases)
}

/// [`explain_event`] for an event that may have happened in any of `cases` (a hysteresis end,
/// where either chain may be the one that changed): the best fit over all of them.
pub fn explain_cases(
    special: &[(usize, &SpecialPoint)],
    from_value: f64,
    to_value: f64,
    cases: &[Case],
) -> Verdict {
    let (lo, hi) = (from_value.min(to_value), from_value.max(to_value));
    let inside: Vec<&(usize, &SpecialPoint)> =
        special.iter().filter(|(_, s)| s.kind != "end" && lo <= s.parameter && s.parameter <= hi).collect();
    let best = inside
        .iter()
        .flat_map(|&&(c, s)| {
            cases.iter().filter_map(move |k| {
                let rank = fit(&s.kind, s.period, k.ends, k.begins)?;
                Some((rank, (s.parameter - k.last_seen).abs(), c, s))
            })
        })
        .min_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
    if let Some((_, _, c, s)) = best {
        return Verdict { explained_by: s.kind.clone(), found: Some(found(c, s)), reason: None };
    }
    let chaotic_ends = cases.iter().any(|k| k.ends.label.as_deref() == Some("chaotic"));
    let step = format!("between {lo} and {hi}");
    let what: Vec<String> =
        cases.iter().map(|k| format!("{} → {}", describe(k.ends), describe(k.begins))).collect();
    let what = what.join(" or ");
    let reason = if inside.is_empty() {
        let nearest = special
            .iter()
            .filter(|(_, s)| s.kind != "end")
            .min_by(|x, y| distance_to(x.1.parameter, lo, hi).total_cmp(&distance_to(y.1.parameter, lo, hi)));
        let near = nearest.map_or(String::new(), |(_, s)| {
            format!(
                " (the nearest, a {} of a period-{} orbit at {}, lies {:.3e} outside)",
                s.kind,
                s.period,
                s.parameter,
                distance_to(s.parameter, lo, hi)
            )
        });
        format!("{what}: no special point lies {step}{near}")
    } else {
        let listed: Vec<String> = inside
            .iter()
            .map(|(_, s)| format!("{} of period {} at {}", s.kind, s.period, s.parameter))
            .collect();
        let needs: Vec<String> = cases.iter().map(|k| wanted(k.ends, k.begins)).collect();
        format!("{what}: {step} lie only {}, and it needs {}", listed.join(", "), needs.join(" or "))
    };
    Verdict {
        explained_by: if chaotic_ends { "likely-boundary-crisis" } else { "unexplained" }.into(),
        found: None,
        reason: Some(reason),
    }
}

/// The edge of the gap a change of regime crosses (`x = 0` out of contact, `x = −η` the back
/// flank), from the two regimes' names.
pub fn edge(from: &str, to: &str, eta: f64) -> Option<f64> {
    let mut pair = [from, to];
    pair.sort_unstable();
    match pair {
        ["no-impact", "single-sided"] | ["double-sided", "no-impact"] => Some(0.0),
        ["double-sided", "single-sided"] => Some(-eta),
        _ => None,
    }
}

/// Where a chaotic attractor's own smallest `x` (`x_min`, measured at the two sweep values
/// `a` and `b`) crosses the edge `edge`, interpolated linearly in the parameter: `None` unless
/// the two lie on opposite sides of it (one at most on it).
pub fn attractor_grazing(a: f64, x_min_a: f64, b: f64, x_min_b: f64, edge: f64) -> Option<f64> {
    let (da, db) = (x_min_a - edge, x_min_b - edge);
    if !(da.is_finite() && db.is_finite()) || da * db > 0.0 || da == db {
        return None;
    }
    Some(a + da / (da - db) * (b - a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sp(kind: &str, parameter: f64, period: u32) -> SpecialPoint {
        SpecialPoint {
            branch_id: 0,
            point: 0,
            kind: kind.into(),
            parameter,
            period,
            x: vec![0.0; period as usize],
            v: vec![0.0; period as usize],
        }
    }

    fn side(label: &str, period: Option<u32>, regime: &str) -> EventSide {
        EventSide { attractor_id: None, label: Some(label.into()), period, regime: Some(regime.into()) }
    }

    #[test]
    fn only_a_point_between_the_two_values_explains() {
        let pts = [sp("grazing", 1.005, 1), sp("fold", 1.012, 3), sp("fold", 1.2, 1), sp("end", 1.0, 1)];
        let special: Vec<(usize, &SpecialPoint)> = pts.iter().map(|s| (0, s)).collect();
        // The fold 0.002 past the step [1.0, 1.01] explains nothing there.
        assert!(explain(&special, 1.0, 1.01, HYSTERESIS, &[Some(3), None]).is_none());
        let f = explain(&special, 1.0, 1.02, HYSTERESIS, &[Some(3), None]).unwrap();
        assert_eq!((f.kind.as_str(), f.value, f.distance), ("fold", 1.012, 0.0));
        assert_eq!(explain(&special, 1.01, 1.0, REGIME, &[]).unwrap().kind, "grazing");
        assert!(explain(&[(0, &pts[3])], 0.99, 1.01, JUMP, &[]).is_none(), "`end` explains nothing");

        let (p3, chaos) = (side("periodic", Some(3), "single-sided"), side("chaotic", None, "double-sided"));
        // Inside [1.0, 1.01] only a grazing of a period-1 orbit: it does not end period 3.
        let v = explain_event(&special, 1.0, 1.01, &p3, &chaos, Ending::From);
        assert_eq!((v.explained_by.as_str(), v.found.as_ref()), ("unexplained", None));
        let why = v.reason.unwrap();
        assert!(why.contains("grazing of period 1 at 1.005") && why.contains("period-3"), "{why}");
        let v = explain_event(&special, 1.1, 1.15, &p3, &chaos, Ending::From);
        let why = v.reason.unwrap();
        assert!(
            why.contains("no special point lies between 1.1 and 1.15") && why.contains("at 1.2"),
            "{why}"
        );
        let v = explain_event(&special, 1.0, 1.02, &p3, &chaos, Ending::From);
        assert_eq!(v.found.map(|f| f.value), Some(1.012));
        // The chaotic side ending with nothing inside: a likely crisis, with its reason.
        let v = explain_event(&special, 1.3, 1.31, &chaos, &p3, Ending::From);
        assert_eq!(v.explained_by, "likely-boundary-crisis");
        assert!(v.reason.is_some());
    }

    #[test]
    fn the_kind_and_period_must_fit_the_two_sides() {
        let p = |q: u32| side("periodic", Some(q), "single-sided");
        // A fold of the orbit that ends, not of the one the sweep lands on.
        assert_eq!(fit("fold", 3, &p(3), &p(18)), Some(0));
        assert_eq!(fit("fold", 18, &p(3), &p(18)), None);
        assert_eq!(fit("grazing", 3, &p(3), &p(18)), None, "no regime change: no grazing");
        // 1 → 4: a doubling of period 1 first, of period 2 next; of period 4 none.
        assert_eq!(fit("period-doubling", 1, &p(1), &p(4)), Some(0));
        assert_eq!(fit("period-doubling", 2, &p(1), &p(4)), Some(1));
        assert_eq!(fit("period-doubling", 4, &p(1), &p(4)), None);
        // 4 → 2 (a halving): the doubling of the period-2 orbit.
        assert_eq!(fit("period-doubling", 2, &p(4), &p(2)), Some(0));
        // 1 → 2 across an edge as well: the doubling first, a grazing of either orbit after.
        let no_impact = |q: u32| side("periodic", Some(q), "no-impact");
        assert_eq!(fit("grazing", 1, &no_impact(1), &p(2)), Some(3));
        assert_eq!(fit("grazing", 1, &p(1), &p(2)), None, "no regime change: no grazing");
        // The same orbit across an edge: its grazing.
        let other = side("periodic", Some(1), "no-impact");
        assert_eq!(fit("grazing", 1, &p(1), &other), Some(0));
        assert_eq!(fit("grazing", 2, &p(1), &other), None);
        // Two attractors of one period: the first one's fold before any grazing.
        let (mut a, mut b) = (p(3), side("periodic", Some(3), "double-sided"));
        (a.attractor_id, b.attractor_id) = (Some(4), Some(7));
        assert!(fit("fold", 3, &a, &b) < fit("grazing", 3, &a, &b));
        b.attractor_id = Some(4);
        assert!(fit("fold", 3, &a, &b) > fit("grazing", 3, &a, &b));
        // A chaotic side ends onto period 6: the period-6 orbit born at a fold.
        let chaos = side("chaotic", None, "double-sided");
        assert_eq!(fit("fold", 6, &chaos, &side("periodic", Some(6), "double-sided")), Some(0));
        assert_eq!(fit("period-doubling", 3, &chaos, &p(6)), None);
        assert_eq!(fit("fold", 1, &chaos, &chaos), None);
        // Which side ends decides.
        assert_eq!(fit_event("fold", 18, &p(3), &p(18), Ending::To), Some(0));
        assert_eq!(fit_event("fold", 18, &p(3), &p(18), Ending::Either), Some(0));
        assert_eq!(fit_event("fold", 18, &p(3), &p(18), Ending::From), None);
        // Among fitting points inside, the best fit, then the nearest the ending side.
        let pts = [sp("period-doubling", 0.882, 2), sp("period-doubling", 0.877, 1), sp("grazing", 0.876, 1)];
        let special: Vec<(usize, &SpecialPoint)> = pts.iter().map(|s| (0, s)).collect();
        let v = explain_event(&special, 0.875, 0.8833, &p(1), &p(4), Ending::From);
        assert_eq!(v.found.map(|f| (f.kind, f.value)), Some(("period-doubling".into(), 0.877)));
    }

    #[test]
    fn a_chaotic_attractors_extremum_crossing_an_edge() {
        assert_eq!(edge("no-impact", "single-sided", 10.0), Some(0.0));
        assert_eq!(edge("double-sided", "single-sided", 10.0), Some(-10.0));
        assert_eq!(edge("single-sided", "single-sided", 10.0), None);
        let at = attractor_grazing(1.0, -9.0, 1.1, -11.0, -10.0).unwrap();
        assert!((at - 1.05).abs() < 1e-12);
        assert_eq!(attractor_grazing(1.0, -9.0, 1.1, -9.5, -10.0), None, "both on one side");
    }
}

//! The events of a sweep along the continued parameter: each end of each hysteresis interval,
//! and each change of regime, period, label or attractor between neighbouring points of a
//! chain (a follow job) or of one start's line (independent points), each paired with the
//! special point that explains it ([`crate::explain`]).

use crate::explain::{self, Case, Ending, Found, Verdict};
use crate::sweep::{Interval, Sweep, Task};
use crate::{Context, Line};
use gearbif_store::{EventSide, ReconcileRow};
use std::collections::BTreeMap;

fn side(t: &Task) -> EventSide {
    EventSide {
        attractor_id: t.attractor_id,
        label: Some(t.label.clone()),
        period: t.period,
        regime: t.regime.clone(),
    }
}

/// Fills in what explains the event, or why nothing does: the side that ends is `ending`.
fn explained(ctx: &Context, mut row: ReconcileRow, ending: Ending) -> ReconcileRow {
    let v = explain::explain_event(&ctx.special, row.from_value, row.to_value, &row.from, &row.to, ending);
    apply(ctx, &mut row, v);
    row
}

/// Writes a verdict into its row.
fn apply(ctx: &Context, row: &mut ReconcileRow, v: Verdict) {
    row.explained_by = v.explained_by;
    if let Some(Found { continuation, branch_id, point, value, distance, .. }) = v.found {
        row.special_point_value = Some(value);
        row.distance = Some(distance);
        row.continuation = Some(ctx.names[continuation].clone());
        row.branch_id = Some(branch_id);
        row.special_point = Some(point);
    }
    row.reason = join(v.reason, unresolved_note(row));
}

/// Two notes in one `reason`.
pub(crate) fn join(a: Option<String>, b: Option<String>) -> Option<String> {
    match (a, b) {
        (Some(a), Some(b)) => Some(format!("{a}; {b}")),
        (a, b) => a.or(b),
    }
}

/// The note a row with unresolved tasks between its values carries.
pub(crate) fn unresolved_note(row: &ReconcileRow) -> Option<String> {
    row.unresolved_between.filter(|&n| n > 0).map(|n| {
        format!(
            "{n} unresolved task{} between {} and {}: the event lies anywhere between them",
            if n == 1 { " lies" } else { "s lie" },
            row.from_value,
            row.to_value
        )
    })
}

/// A chaotic attractor on both sides of a regime change: explained by its own `x_min` crossing
/// the edge between the two values (`attractor-grazing`, at the interpolated parameter).
fn attractor_grazing(sweep: &Sweep, row: &mut ReconcileRow, a: &Task, b: &Task) -> bool {
    let chaotic = |t: &Task| t.label == "chaotic";
    let (Some(ra), Some(rb)) = (a.regime.as_deref(), b.regime.as_deref()) else { return false };
    if !(chaotic(a) && chaotic(b)) || ra == rb {
        return false;
    }
    let eta = sweep.model.get("eta").and_then(|v| v.as_f64());
    let (Some(eta), Some(xa), Some(xb)) = (eta, a.x_min, b.x_min) else {
        row.reason = Some(
            "a chaotic attractor changes regime, but the sweep gives no x_min (or model.eta) to locate it"
                .into(),
        );
        return false;
    };
    let Some(e) = explain::edge(ra, rb, eta) else { return false };
    match explain::attractor_grazing(row.from_value, xa, row.to_value, xb, e) {
        Some(at) => {
            row.explained_by = "attractor-grazing".into();
            row.special_point_value = Some(at);
            row.distance = Some(0.0);
            row.reason = unresolved_note(row);
            true
        }
        None => {
            row.reason = Some(format!(
                "the chaotic attractor's x_min ({xa} at {}, {xb} at {}) does not cross the edge x = {e}",
                row.from_value, row.to_value
            ));
            false
        }
    }
}

/// The rows of both ends of every hysteresis interval along the parameter (on the lines the
/// continuations are of): an end that is the sweep's own first or last value has no neighbour
/// outside the interval and is no event. The outer value of an end is the nearest where both
/// chains resolved; the unresolved values passed on the way are counted, not ignored.
pub fn hysteresis(ctx: &Context, sweep: &Sweep, lines: &[Line]) -> Vec<ReconcileRow> {
    let values = sweep.values(ctx.axis);
    let by_chain: BTreeMap<u64, &Line> =
        lines.iter().filter_map(|l| l.tasks.first().and_then(|t| t.chain).map(|c| (c, l))).collect();
    let mut rows = Vec::new();
    for h in sweep.hysteresis.iter().filter(|h| crate::continuation::relative(&h.path) == ctx.relative) {
        let (Some(up), Some(down)) = (by_chain.get(&h.up.chain), by_chain.get(&h.down.chain)) else {
            continue; // a line of other axis values than the continuations'
        };
        let (lo, hi) = (h.from.min(h.to), h.from.max(h.to));
        let index = |x: f64| values.iter().position(|&v| v == x);
        let (Some(i_lo), Some(i_hi)) = (index(lo), index(hi)) else { continue };
        fn at<'t>(l: &Line<'t>, axis: usize, v: f64) -> Option<&'t Task> {
            l.tasks.iter().copied().find(|t| t.axes[axis] == v)
        }
        let both_resolved =
            |v: f64| [up, down].iter().all(|l| at(l, ctx.axis, v).is_some_and(Task::resolved));
        // The nearest value beyond `from` (exclusive) in the direction of `by` where both chains
        // resolved, and the values skipped.
        let outer = |from: usize, down_by: bool| -> Option<(f64, u32)> {
            let mut skipped = 0;
            let mut k = from;
            loop {
                k = if down_by { k.checked_sub(1)? } else { k + 1 };
                let v = *values.get(k)?;
                if both_resolved(v) {
                    return Some((v, skipped));
                }
                skipped += 1;
            }
        };
        let ends = [
            ("hysteresis-lower", outer(i_lo, true).map(|(o, n)| (o, lo, n)), lo),
            ("hysteresis-upper", outer(i_hi, false).map(|(o, n)| (hi, o, n)), hi),
        ];
        for (event, step, inside) in ends {
            let Some((a, b, skipped)) = step else { continue };
            let outside = if inside == a { b } else { a };
            let regime = |l: &Line| at(l, ctx.axis, inside).and_then(|t| t.regime.clone());
            let mut row = ReconcileRow {
                event: event.into(),
                parameter: sweep.axes[ctx.axis].clone(),
                from_value: a,
                to_value: b,
                x0: Some(h.x0),
                v0: Some(h.v0),
                realization: Some(h.realization),
                from: interval_side(h, true, regime(up)),
                to: interval_side(h, false, regime(down)),
                unresolved_between: Some(skipped),
                ..Default::default()
            };
            // Outside the interval the two chains are on one attractor; inside, either chain may
            // be the one that changed: the down chain leaving its attractor for it (going down
            // at the lower end, onto it going up at the upper), or the up chain.
            let (Some(xu), Some(xd)) = (at(up, ctx.axis, outside), at(down, ctx.axis, outside)) else {
                continue;
            };
            let (x_up, x_down) = (side(xu), side(xd));
            let changed =
                |s: &EventSide, x: &EventSide| s.attractor_id != x.attractor_id || s.period != x.period;
            let (up_changed, down_changed) = (changed(&row.from, &x_up), changed(&row.to, &x_down));
            let mut cases = Vec::new();
            let lower = event == "hysteresis-lower";
            // Up chain: outside → inside at the lower end, inside → outside at the upper.
            if up_changed || !down_changed {
                cases.push(if lower {
                    Case { ends: &x_up, begins: &row.from, last_seen: outside }
                } else {
                    Case { ends: &row.from, begins: &x_up, last_seen: inside }
                });
            }
            if down_changed || !up_changed {
                cases.push(if lower {
                    Case { ends: &row.to, begins: &x_down, last_seen: inside }
                } else {
                    Case { ends: &x_down, begins: &row.to, last_seen: outside }
                });
            }
            let v = explain::explain_cases(&ctx.special, a, b, &cases);
            apply(ctx, &mut row, v);
            rows.push(row);
        }
    }
    rows
}

/// The up (`from`) or down (`to`) side of an interval.
fn interval_side(h: &Interval, up: bool, regime: Option<String>) -> EventSide {
    let s = if up { &h.up } else { &h.down };
    EventSide { attractor_id: Some(s.attractor_id), label: Some(s.label.clone()), period: s.period, regime }
}

/// A row for each pair of neighbouring resolved tasks of a line that differ, named by the first
/// thing that differs: `regime-change`, `period-change`, `label-change`, `attractor-change`.
/// Unresolved tasks between the two are counted in `unresolved_between`.
pub fn changes(ctx: &Context, sweep: &Sweep, lines: &[Line]) -> Vec<ReconcileRow> {
    let mut rows = Vec::new();
    for line in lines {
        let resolved: Vec<(usize, &Task)> =
            line.tasks.iter().copied().enumerate().filter(|(_, t)| t.resolved()).collect();
        for pair in resolved.windows(2) {
            let ((ia, a), (ib, b)) = (pair[0], pair[1]);
            let event = if a.regime.is_some() && b.regime.is_some() && a.regime != b.regime {
                "regime-change"
            } else if a.period.is_some() && b.period.is_some() && a.period != b.period {
                "period-change"
            } else if a.label != b.label {
                "label-change"
            } else if a.attractor_id != b.attractor_id {
                "attractor-change"
            } else {
                continue;
            };
            // Along a chain the earlier side is the one that ends; on independent points either.
            let ending = if a.chain.is_some() { Ending::From } else { Ending::Either };
            let mut row = ReconcileRow {
                event: event.into(),
                parameter: sweep.axes[ctx.axis].clone(),
                from_value: a.axes[ctx.axis],
                to_value: b.axes[ctx.axis],
                x0: Some(a.x0),
                v0: Some(a.v0),
                realization: Some(a.realization),
                direction: a.direction.clone(),
                from: side(a),
                to: side(b),
                unresolved_between: Some((ib - ia - 1) as u32),
                ..Default::default()
            };
            if attractor_grazing(sweep, &mut row, a, b) {
                rows.push(row);
                continue;
            }
            let note = row.reason.take();
            let mut row = explained(ctx, row, ending);
            if row.special_point_value.is_none() {
                row.reason = join(note, row.reason.take());
            }
            rows.push(row);
        }
    }
    rows
}

//! The boundaries of a two-axis sweep's regime map, paired with a continuation's curves
//! (`curves.parquet`) over the same two parameters.
//!
//! A cell is a sweep point; its regime, period and label are those most of its resolved tasks
//! have (a tie goes to the first in sorted order); a cell with no resolved task is passed over,
//! and its neighbours along the axis meet across it (`unresolved_between` counts such cells).
//! Between two neighbouring cells a different regime is a `cell-regime-change`, else a
//! different period a `cell-period-change`. A curve explains the boundary only where its
//! polyline crosses the segment between the two cells' points and its kind and period fit the
//! two cells ([`crate::explain::fit`], either side ending): the best fit, then the crossing
//! nearest the middle. Two chaotic cells of different regimes are explained by the attractor's
//! own `x_min` crossing the edge between them (`attractor-grazing`, the mean over the cell's
//! tasks of its label and regime).

use crate::continuation::{Continuation, relative};
use crate::explain::{self, Ending};
use crate::sweep::{Sweep, Task};
use gearbif_store::{CurvePoint, Curves, EventSide, ReconcileRow};
use std::collections::BTreeMap;

/// How far a curve could pass from the midpoint of two cells, in cells, to explain their
/// boundary, before a curve had to cross between them. Nothing reads it now.
#[deprecated(note = "a curve explains a boundary only where it crosses between the two cells")]
pub const MAX_CELLS: f64 = 1.0;

/// The most frequent of `items` (the first in sorted order on a tie).
fn majority<T: Ord + Clone>(items: impl Iterator<Item = T>) -> Option<T> {
    let mut counts: BTreeMap<T, usize> = BTreeMap::new();
    for i in items {
        *counts.entry(i).or_default() += 1;
    }
    let best = counts.values().copied().max()?;
    counts.into_iter().find(|(_, n)| *n == best).map(|(k, _)| k)
}

/// What a cell's tasks mostly are.
#[derive(Debug, Clone, Default)]
struct Cell {
    regime: Option<String>,
    period: Option<u32>,
    label: Option<String>,
    /// How many of its tasks resolved.
    resolved: usize,
    /// The mean `x_min` of its resolved tasks of its label and regime.
    x_min: Option<f64>,
}

fn cell(tasks: &[&Task]) -> Cell {
    let ok: Vec<&&Task> = tasks.iter().filter(|t| t.resolved()).collect();
    let regime = majority(ok.iter().filter_map(|t| t.regime.clone()));
    let label = majority(ok.iter().map(|t| t.label.clone()));
    let x: Vec<f64> = ok
        .iter()
        .filter(|t| Some(&t.label) == label.as_ref() && t.regime == regime)
        .filter_map(|t| t.x_min)
        .collect();
    Cell {
        regime,
        label,
        period: majority(ok.iter().map(|t| t.period)).flatten(),
        resolved: ok.len(),
        x_min: (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64),
    }
}

/// Where segment `p`–`q` meets segment `a`–`b`: the fraction along `p`–`q`, touching included.
fn crossing(p: (f64, f64), q: (f64, f64), a: (f64, f64), b: (f64, f64)) -> Option<f64> {
    let cross = |u: (f64, f64), v: (f64, f64)| u.0 * v.1 - u.1 * v.0;
    let (r, s) = ((q.0 - p.0, q.1 - p.1), (b.0 - a.0, b.1 - a.1));
    let d = cross(r, s);
    let ap = (a.0 - p.0, a.1 - p.1);
    if d == 0.0 {
        // Parallel: a curve lying along the segment crosses nothing between the two cells.
        return None;
    }
    let (t, u) = (cross(ap, s) / d, cross(ap, r) / d);
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// A curve's kind and its points (with the orbit's period) in the plane of the sweep's two axes.
type Polyline = (String, Vec<((f64, f64), u32)>);

/// A continuation with curves over two axes of the sweep: the axes' indices, in the curves'
/// column order.
type Fitting<'a> = (&'a Continuation, &'a Curves, usize, usize);

/// The rows of every regime or period boundary between neighbouring cells, where some of
/// `conts` have curves over two axes of the sweep and the sweep's other axes have one value
/// each: one row per boundary, with the nearest curve of any of them.
pub fn boundaries(sweep: &Sweep, conts: &[&Continuation], rel_axes: &[String]) -> Vec<ReconcileRow> {
    // Every continuation's curves over two axes of the sweep, taken together: a boundary is one
    // event, explained by the nearest curve of any of them (not one row per directory).
    let fitting: Vec<Fitting<'_>> = conts
        .iter()
        .filter_map(|c| {
            let curves = c.results.curves.as_ref()?;
            let [Some(a), Some(b)] =
                curves.parameters.clone().map(|p| rel_axes.iter().position(|x| *x == relative(&p)))
            else {
                return None;
            };
            Some((*c, curves, a, b))
        })
        .collect();
    let Some(&(_, _, ia, ib)) = fitting.first() else { return Vec::new() };
    let values: Vec<Vec<f64>> = (0..sweep.axes.len()).map(|k| sweep.values(k)).collect();
    if ia == ib || values[ia].len() < 2 || values[ib].len() < 2 {
        return Vec::new();
    }
    if (0..sweep.axes.len()).any(|k| k != ia && k != ib && values[k].len() > 1) {
        return Vec::new();
    }
    let index = |k: usize, v: f64| values[k].iter().position(|&x| x == v);
    let mut tasks: BTreeMap<(usize, usize), Vec<&Task>> = BTreeMap::new();
    for t in &sweep.tasks {
        if let (Some(a), Some(b)) = (index(ia, t.axes[ia]), index(ib, t.axes[ib])) {
            tasks.entry((a, b)).or_default().push(t);
        }
    }
    let cells: BTreeMap<(usize, usize), Cell> = tasks.iter().map(|(&k, ts)| (k, cell(ts))).collect();
    // The curves' polylines, each point as (axis ia, axis ib).
    // Keyed by (continuation, curve id); a continuation with the two axes the other way round
    // has its points swapped, one over other axes is left out.
    let mut polylines: BTreeMap<(usize, u32), Polyline> = BTreeMap::new();
    for (c, (_, curves, a, b)) in fitting.iter().enumerate() {
        let swap = match (*a, *b) {
            (a, b) if (a, b) == (ia, ib) => false,
            (a, b) if (a, b) == (ib, ia) => true,
            _ => continue,
        };
        for CurvePoint { curve_id, kind, values: v, period, .. } in &curves.points {
            let point = if swap { (v[1], v[0]) } else { (v[0], v[1]) };
            polylines
                .entry((c, *curve_id))
                .or_insert_with(|| (kind.clone(), Vec::new()))
                .1
                .push((point, *period));
        }
    }
    let eta = sweep.model.get("eta").and_then(|v| v.as_f64());
    let mut rows = Vec::new();
    for (&(a, b), here) in cells.iter().filter(|(_, c)| c.resolved > 0) {
        for along_a in [true, false] {
            // The next cell along the axis with a resolved task, and the cells passed over.
            let mut skipped = 0;
            let mut k = 1;
            let (next, there) = loop {
                let next = if along_a { (a + k, b) } else { (a, b + k) };
                match cells.get(&next) {
                    Some(c) if c.resolved > 0 => break (Some(next), c),
                    Some(_) => {
                        skipped += 1;
                        k += 1;
                    }
                    None => break (None, here),
                }
            };
            let Some(next) = next else { continue };
            let event = if here.regime.is_some() && there.regime.is_some() && here.regime != there.regime {
                "cell-regime-change"
            } else if here.period.is_some() && there.period.is_some() && here.period != there.period {
                "cell-period-change"
            } else {
                continue;
            };
            let p = (values[ia][a], values[ib][b]);
            let q = (values[ia][next.0], values[ib][next.1]);
            let side = |c: &Cell| EventSide {
                attractor_id: None,
                label: c.label.clone(),
                period: c.period,
                regime: c.regime.clone(),
            };
            let (from, to) = (side(here), side(there));
            // Every curve of a kind and period that fits, where it crosses p–q.
            let best = polylines
                .iter()
                .flat_map(|(&id, (kind, pts))| {
                    let (from, to) = (&from, &to);
                    pts.windows(2).filter_map(move |w| {
                        let rank = explain::fit_event(kind, w[0].1, from, to, Ending::Either)?;
                        let t = crossing(p, q, w[0].0, w[1].0)?;
                        Some((rank, (t - 0.5).abs(), t, id, kind))
                    })
                })
                .min_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
            let (change, other) = if along_a { (ia, ib) } else { (ib, ia) };
            let (from_value, to_value) = if along_a { (p.0, q.0) } else { (p.1, q.1) };
            let mut row = ReconcileRow {
                event: event.into(),
                parameter: sweep.axes[change].clone(),
                from_value,
                to_value,
                other_parameter: Some(sweep.axes[other].clone()),
                other_value: Some(if along_a { p.1 } else { p.0 }),
                from,
                to,
                unresolved_between: Some(skipped),
                ..Default::default()
            };
            let chaotic = |c: &Cell| c.label.as_deref() == Some("chaotic");
            let grazing = match (&here.regime, &there.regime, eta, here.x_min, there.x_min) {
                (Some(r1), Some(r2), Some(eta), Some(x1), Some(x2)) if chaotic(here) && chaotic(there) => {
                    explain::edge(r1, r2, eta)
                        .and_then(|e| explain::attractor_grazing(from_value, x1, to_value, x2, e))
                }
                _ => None,
            };
            match (best, grazing) {
                (Some((_, _, t, id, kind)), _) => {
                    row.explained_by = kind.clone();
                    row.distance = Some(0.0);
                    row.special_point_value = Some(from_value + t * (to_value - from_value));
                    row.curve_id = Some(id.1);
                    row.continuation = Some(fitting[id.0].0.name.clone());
                }
                (None, Some(at)) => {
                    row.explained_by = "attractor-grazing".into();
                    row.distance = Some(0.0);
                    row.special_point_value = Some(at);
                }
                (None, None) => {
                    let crossing_any: Vec<String> = polylines
                        .iter()
                        .filter(|(_, (_, pts))| {
                            pts.windows(2).any(|w| crossing(p, q, w[0].0, w[1].0).is_some())
                        })
                        .map(|(id, (kind, pts))| format!("{kind} curve {} of period {}", id.1, pts[0].1))
                        .collect();
                    let what = format!("{} ↔ {}", explain::describe(&row.from), explain::describe(&row.to));
                    let needs = explain::wanted(&row.from, &row.to);
                    row.reason = Some(if crossing_any.is_empty() {
                        format!("{what}: no curve passes between the two cells; it needs {needs}")
                    } else {
                        format!(
                            "{what}: only {} pass between the two cells, and it needs {needs}",
                            crossing_any.join(", ")
                        )
                    });
                    row.explained_by = if chaotic(here) || chaotic(there) {
                        "likely-boundary-crisis"
                    } else {
                        "unexplained"
                    }
                    .into();
                }
            }
            row.reason = crate::events::join(row.reason.take(), crate::events::unresolved_note(&row));
            rows.push(row);
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_of_two_segments() {
        assert_eq!(crossing((0.0, 0.0), (1.0, 0.0), (0.25, -1.0), (0.25, 1.0)), Some(0.25));
        assert_eq!(crossing((0.0, 0.0), (1.0, 0.0), (1.5, -1.0), (1.5, 1.0)), None, "beyond the far cell");
        assert_eq!(crossing((0.0, 0.0), (1.0, 0.0), (0.5, 0.1), (0.5, 1.0)), None, "stops short of it");
        assert_eq!(crossing((0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0)), None, "along it");
    }

    #[test]
    fn majorities() {
        assert_eq!(majority(["b", "a", "b", "a"].into_iter()), Some("a"), "a tie goes to the first");
        assert_eq!(majority(["b", "a", "b"].into_iter()), Some("b"));
    }
}

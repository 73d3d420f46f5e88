//! The seeds of explain's continuations: one per distinct periodic attractor of the sweep's
//! catalogue, by its identity (`attractor_id`, which the catalogue keeps along every axis for
//! an attractor that moves continuously), not one per task or per sweep point.

use gearbif_reconcile::sweep::{AttractorAt, Sweep};
use std::collections::BTreeMap;

/// A periodic attractor where the sweep saw it: the start of a continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct Seed {
    pub attractor_id: u32,
    pub period: u32,
    /// The sweep point it is taken at: one value per sweep axis, in the sweep's order.
    pub axes: Vec<f64>,
    /// Its orbit's strobe points at that point, as the catalogue has them.
    pub orbit: Vec<[f64; 2]>,
    /// How many sweep points the attractor was seen at.
    pub seen_at: usize,
}

/// Whether a catalogue row is a usable periodic orbit: a period, and that many finite points.
fn usable(a: &AttractorAt) -> bool {
    let Some(p) = a.period else { return false };
    a.label == "periodic"
        && p > 0
        && a.x.len() == p as usize
        && a.v.len() == p as usize
        && a.x.iter().chain(&a.v).all(|z| z.is_finite())
}

/// One seed per distinct periodic attractor id, in id order, each at the middle one (in the
/// order of the sweep's axis values) of the sweep points where it was seen: away from the
/// ends of its extent, where it is born or dies and Newton's start is worst.
pub fn seeds(sweep: &Sweep) -> Vec<Seed> {
    let mut by_id: BTreeMap<u32, Vec<&AttractorAt>> = BTreeMap::new();
    for a in sweep.attractors.iter().filter(|a| usable(a)) {
        by_id.entry(a.id).or_default().push(a);
    }
    by_id
        .into_iter()
        .filter_map(|(id, mut rows)| {
            rows.sort_by(|a, b| {
                a.axes
                    .iter()
                    .zip(&b.axes)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            // An id holds one period along its extent; a row of another period (a doubling the
            // matching joined) would seed another orbit, so the most frequent period is taken.
            let mut periods: BTreeMap<u32, usize> = BTreeMap::new();
            for r in &rows {
                *periods.entry(r.period.unwrap_or(0)).or_default() += 1;
            }
            let period = periods.iter().max_by_key(|&(p, n)| (*n, std::cmp::Reverse(*p))).map(|(&p, _)| p)?;
            let rows: Vec<&AttractorAt> = rows.into_iter().filter(|r| r.period == Some(period)).collect();
            let a = rows[rows.len() / 2];
            Some(Seed {
                attractor_id: id,
                period,
                axes: a.axes.clone(),
                orbit: a.x.iter().zip(&a.v).map(|(&x, &v)| [x, v]).collect(),
                seen_at: rows.len(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(id: u32, label: &str, period: Option<u32>, omega: f64, x: &[f64]) -> AttractorAt {
        AttractorAt {
            id,
            label: label.into(),
            period,
            axes: vec![omega],
            x: x.to_vec(),
            v: vec![0.5; x.len()],
        }
    }

    #[test]
    fn one_seed_per_periodic_identity_at_its_middle_point() {
        let sweep = Sweep {
            dir: "s".into(),
            name: "s".into(),
            axes: vec!["model.omega".into()],
            follow: None,
            model: serde_json::json!({}),
            run: serde_json::json!({}),
            tasks: Vec::new(),
            hysteresis: Vec::new(),
            attractors: vec![
                row(3, "periodic", Some(1), 1.2, &[1.2]),
                row(3, "periodic", Some(1), 1.0, &[1.0]),
                row(3, "periodic", Some(1), 1.1, &[1.1]),
                row(5, "chaotic", None, 1.0, &[0.0, 1.0, 2.0]),
                row(7, "periodic", Some(2), 1.0, &[1.0, 2.0]),
                row(7, "periodic", Some(2), 1.1, &[1.0]), // a damaged row: fewer points than its period
            ],
        };
        let s = seeds(&sweep);
        assert_eq!(
            s.iter().map(|s| (s.attractor_id, s.period, s.seen_at)).collect::<Vec<_>>(),
            [(3, 1, 3), (7, 2, 1)]
        );
        assert_eq!(s[0].axes, [1.1], "the middle of the three points, in axis order");
        assert_eq!(s[0].orbit, [[1.1, 0.5]]);
    }
}

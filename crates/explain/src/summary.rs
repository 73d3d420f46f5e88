//! What explain prints: for each kind of event and cell boundary, how many there are and how
//! many are explained, and each one left unexplained with its reason.

use gearbif_reconcile::ReconcileRow;
use std::collections::BTreeMap;

/// Whether a row's event is explained: by a special point, a curve or a located crisis.
/// `likely-boundary-crisis` (a chaotic side ending with nothing located) and `unexplained`
/// are not; a branch stretch is no event.
pub fn explained(r: &ReconcileRow) -> bool {
    !matches!(r.explained_by.as_str(), "unexplained" | "likely-boundary-crisis")
}

/// The rows that are events (not branch stretches).
pub fn events(rows: &[ReconcileRow]) -> impl Iterator<Item = &ReconcileRow> {
    rows.iter().filter(|r| r.event != "branch-stretch")
}

/// Per event kind: (events, explained, by what).
pub fn counts(rows: &[ReconcileRow]) -> BTreeMap<String, (usize, usize, BTreeMap<String, usize>)> {
    let mut by: BTreeMap<String, (usize, usize, BTreeMap<String, usize>)> = BTreeMap::new();
    for r in events(rows) {
        let e = by.entry(r.event.clone()).or_default();
        e.0 += 1;
        e.1 += usize::from(explained(r));
        *e.2.entry(r.explained_by.clone()).or_default() += 1;
    }
    by
}

/// One line per event kind: `regime-change: 120 of 124 explained (grazing 100, fold 20, unexplained 4)`.
pub fn lines(rows: &[ReconcileRow]) -> Vec<String> {
    counts(rows)
        .into_iter()
        .map(|(event, (n, ok, by))| {
            let parts: Vec<String> = by.into_iter().map(|(k, c)| format!("{k} {c}")).collect();
            format!("{event}: {ok} of {n} explained ({})", parts.join(", "))
        })
        .collect()
}

/// A side of an event in words.
fn side(label: Option<&str>, period: Option<u32>, regime: Option<&str>) -> String {
    let what = match (label, period) {
        (Some("periodic"), Some(p)) => format!("period {p}"),
        (Some(l), _) => l.to_string(),
        (None, _) => "?".into(),
    };
    match regime {
        Some(r) => format!("{what} {r}"),
        None => what,
    }
}

/// The reason a row is not explained, in words.
pub fn reason(r: &ReconcileRow) -> String {
    let cells = r.event.starts_with("cell-");
    match (r.explained_by.as_str(), cells) {
        ("likely-boundary-crisis", _) => {
            "a chaotic side ends with no special point or curve between the two values, and no crisis was located".into()
        }
        (_, true) => "no curve of a fitting kind passes within one cell of the boundary".into(),
        _ => "no located special point of a fitting kind and period lies between the two values".into(),
    }
}

/// One line per event that is not explained: where, between what, and why.
pub fn unexplained(rows: &[ReconcileRow]) -> Vec<String> {
    events(rows)
        .filter(|r| !explained(r))
        .map(|r| {
            let other = match (&r.other_parameter, r.other_value) {
                (Some(p), Some(v)) => format!(" at {p} = {v}"),
                _ => String::new(),
            };
            let start = match (r.x0, r.v0) {
                (Some(x), Some(v)) => format!(" from [{x}, {v}]"),
                _ => String::new(),
            };
            let dir = r.direction.as_deref().map_or(String::new(), |d| format!(" {d}"));
            format!(
                "{} {} in ({}, {}){other}{start}{dir}: {} -> {}: {}: {}",
                r.event,
                r.parameter,
                r.from_value,
                r.to_value,
                side(r.from.label.as_deref(), r.from.period, r.from.regime.as_deref()),
                side(r.to.label.as_deref(), r.to.period, r.to.regime.as_deref()),
                r.explained_by,
                reason(r)
            )
        })
        .collect()
}

//! `gearbif reconcile SWEEP_DIR CONT_DIR …`: the work is `gearbif_reconcile::reconcile`; this
//! prints what it found.

use crate::cli::ReconcileArgs;
use crate::failure::Failure;
use gearbif_reconcile::{ReconcileError, ReconcileRow};
use std::collections::BTreeMap;

fn failure(e: ReconcileError) -> Failure {
    if e.is_input() { Failure::input(e.to_string()) } else { Failure::Other(e.into()) }
}

pub fn run(args: &ReconcileArgs) -> Result<(), Failure> {
    let report = gearbif_reconcile::reconcile(&args.sweep, &args.continuations).map_err(failure)?;
    if args.quiet {
        return Ok(());
    }
    eprintln!("gearbif reconcile: {} rows -> {}", report.rows.len(), report.path.display());
    for line in summary(&report.rows) {
        eprintln!("  {line}");
    }
    for r in report.rows.iter().filter(|r| r.event.starts_with("hysteresis")) {
        eprintln!("  {}", hysteresis_line(r));
    }
    for note in &report.notes {
        eprintln!("gearbif reconcile: note: {note}");
    }
    Ok(())
}

/// One line per event kind: how many, and by what they are explained.
fn summary(rows: &[ReconcileRow]) -> Vec<String> {
    let mut by: BTreeMap<&str, BTreeMap<&str, usize>> = BTreeMap::new();
    for r in rows {
        *by.entry(&r.event).or_default().entry(&r.explained_by).or_default() += 1;
    }
    by.into_iter()
        .map(|(event, kinds)| {
            let n: usize = kinds.values().sum();
            let parts: Vec<String> = kinds.into_iter().map(|(k, c)| format!("{k} {c}")).collect();
            format!("{event}: {n} ({})", parts.join(", "))
        })
        .collect()
}

/// A hysteresis end in one line: where, between what, and what explains it.
fn hysteresis_line(r: &ReconcileRow) -> String {
    let side = |s: &gearbif_store::EventSide| match (s.label.as_deref(), s.period) {
        (Some("periodic"), Some(p)) => format!("period {p}"),
        (Some(l), _) => l.to_string(),
        (None, _) => "?".into(),
    };
    let start = match (r.x0, r.v0) {
        (Some(x), Some(v)) => format!(" from [{x}, {v}]"),
        _ => String::new(),
    };
    let why = match (r.special_point_value, r.branch_id) {
        (Some(at), Some(b)) => {
            format!(" at {at:.9} (branch {b} of {})", r.continuation.as_deref().unwrap_or("?"))
        }
        _ => r.reason.as_deref().map_or(String::new(), |w| format!(" ({w})")),
    };
    format!(
        "{} {} in ({}, {}){start}: up {}, down {}: {}{why}",
        r.event,
        r.parameter,
        r.from_value,
        r.to_value,
        side(&r.from),
        side(&r.to),
        r.explained_by
    )
}

//! `gearbif explain SWEEP_DIR`: the work is `gearbif_explain::explain`; this draws the sweep's
//! figures with the continuations over them and prints what is explained.

use crate::cli::ExplainArgs;
use crate::failure::Failure;
use gearbif_explain::{ExplainError, Outcome, summary};

fn failure(e: ExplainError) -> Failure {
    if e.is_input() { Failure::input(e.to_string()) } else { Failure::Other(e.into()) }
}

pub fn run(args: &ExplainArgs) -> Result<(), Failure> {
    let clock = std::time::Instant::now();
    let report = gearbif_explain::explain(&args.sweep, args.out.as_deref()).map_err(failure)?;
    let (figures, drawn) = crate::plot::draw_fitting(&args.sweep, &report.continuations)?;
    if args.quiet {
        return Ok(());
    }
    let count = |f: fn(&Outcome) -> bool| report.started.iter().filter(|s| f(&s.outcome)).count();
    eprintln!(
        "gearbif explain: {} seeds along {} axes: {} continued, {} reused, {} already on a branch, {} failed -> {} ({:.1} s)",
        report.started.iter().map(|s| s.seed.attractor_id).collect::<std::collections::BTreeSet<_>>().len(),
        report.started.iter().map(|s| s.axis.as_str()).collect::<std::collections::BTreeSet<_>>().len(),
        count(|o| *o == Outcome::Ran),
        count(|o| *o == Outcome::Reused),
        count(|o| matches!(o, Outcome::OnBranch { .. })),
        count(|o| matches!(o, Outcome::Failed(_))),
        report.dir.display(),
        clock.elapsed().as_secs_f64(),
    );
    for s in &report.started {
        if let Outcome::Failed(why) = &s.outcome {
            eprintln!(
                "  {} (attractor {}, period {}) did not start: {why}",
                s.name, s.seed.attractor_id, s.seed.period
            );
        }
    }
    eprintln!("gearbif explain: {} rows -> {}", report.rows.len(), report.reconcile.display());
    for line in summary::lines(&report.rows) {
        eprintln!("  {line}");
    }
    for c in &report.crises {
        let saddle = c.saddle.as_ref().map_or(String::new(), |(d, b, p, dist)| {
            format!(" saddle: branch {b} (period {p}, {dist:.3} from the attractor) of {}", d.display())
        });
        match (c.survives, c.escapes) {
            (Some(s), Some(e)) => eprintln!(
                "  boundary-crisis {} in ({}, {}): the chaotic attractor {} survives at {s:.9}, escapes at {e:.9};{saddle}",
                c.parameter,
                c.from_value,
                c.to_value,
                c.attractor_id.map_or("?".into(), |a| a.to_string())
            ),
            _ => eprintln!(
                "  crisis {} in ({}, {}) not located: {}{saddle}",
                c.parameter, c.from_value, c.to_value, c.note
            ),
        }
    }
    for line in summary::unexplained(&report.rows) {
        eprintln!("  unexplained: {line}");
    }
    for note in &report.notes {
        eprintln!("gearbif explain: note: {note}");
    }
    eprintln!("{} ({drawn} continuations drawn over them)", crate::plot::summary(&args.sweep, &figures));
    Ok(())
}

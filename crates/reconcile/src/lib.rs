//! # gearbif-reconcile
//!
//! Pairs what a sweep saw with what a continuation located (SPEC §11, `gearbif reconcile
//! SWEEP_DIR CONT_DIR …`), and writes `SWEEP_DIR/reconcile.parquet`, one row per event:
//! - each end of each hysteresis interval along a continued parameter, and each change of
//!   regime, period, label or attractor between neighbouring points of a chain (or of one
//!   start's line of independent points), with the located special point that explains it, or
//!   `likely-boundary-crisis` (a chaotic side ends with no special point between), or
//!   `unexplained`, with the reason ([`explain`], [`events`]): only a point between the two
//!   sampled values, of a kind and period that fit the two sides, explains;
//! - each stable stretch of each continued branch with the sweep attractor that lies on it:
//!   `seen`, `not-seen` or `not-sampled` ([`stretches`]);
//! - on a two-axis sweep, with a continuation's curves over both axes (`curves.parquet`), each
//!   boundary of regime or period between neighbouring cells with a curve of the right kind
//!   and period crossing between the two cells ([`cells`]).
//!
//! Sweep and continuations must be of one gear (every `[model]` key outside the swept and
//! continued parameters) and one section (`run.section_phase`); otherwise nothing is written
//! and the error names the key.
//!
//! Both kinds of directory are read through their tables ([`sweep::Sweep`],
//! [`gearbif_store::ContinuationResults`]), never through the crates that wrote them. The rules
//! and tolerances are written down in docs/atlas.md ("Reconcile").
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! let report = gearbif_reconcile::reconcile(
//!     Path::new("results/omega-up-down"),
//!     &[PathBuf::from("results/continue-period3-omega")],
//! )?;
//! println!("{} rows in {}", report.rows.len(), report.path.display());
//! # Ok::<(), gearbif_reconcile::ReconcileError>(())
//! ```

pub mod cells;
pub mod continuation;
mod error;
pub mod events;
pub mod explain;
pub mod stretches;
pub mod sweep;

pub use continuation::Continuation;
pub use error::ReconcileError;
pub use gearbif_store::ReconcileRow;
pub use sweep::Sweep;

use gearbif_store::{ParquetSink, ReconcileRows, SpecialPoint};
use std::path::{Path, PathBuf};

/// The continuations in one sweep axis, and their special points, for the event finders.
pub struct Context<'a> {
    /// The sweep axis of the continued parameter.
    pub axis: usize,
    /// Its path below `model.`.
    pub relative: String,
    pub continuations: Vec<&'a Continuation>,
    /// Their names, as the rows give them.
    pub names: Vec<String>,
    /// Every special point, with the index of its continuation in `continuations`.
    pub special: Vec<(usize, &'a SpecialPoint)>,
}

/// One start's tasks along the continued parameter, in order: a chain by its steps, or the
/// independent points of one start by the parameter.
pub struct Line<'a> {
    pub tasks: Vec<&'a sweep::Task>,
}

/// What was written.
#[derive(Debug)]
pub struct Report {
    pub path: PathBuf,
    pub rows: Vec<ReconcileRow>,
    /// Things the user should know (a continuation on no line of the sweep, say).
    pub notes: Vec<String>,
}

/// Continuations along one sweep axis at one point of the other axes: the axis, the other
/// axes' values (`None` at the axis itself), the continuations.
type Group<'a> = (usize, Vec<Option<f64>>, Vec<&'a Continuation>);

/// Values of the other sweep axes equal to the continuation's gear, to rounding.
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Reconciles the sweep in `sweep_dir` with the continuations in `continuation_dirs` and writes
/// `sweep_dir/reconcile.parquet` (a temporary name, renamed when complete).
pub fn reconcile(sweep_dir: &Path, continuation_dirs: &[PathBuf]) -> Result<Report, ReconcileError> {
    if continuation_dirs.is_empty() {
        return Err(ReconcileError::Input(
            "give at least one continuation directory after the sweep's".into(),
        ));
    }
    let sweep = Sweep::open(sweep_dir)?;
    let continuations: Vec<Continuation> =
        continuation_dirs.iter().map(|d| Continuation::open(d)).collect::<Result<_, _>>()?;
    let rel_axes: Vec<String> = sweep.axes.iter().map(|a| continuation::relative(a)).collect();
    let sweep_shown = sweep_dir.display();

    // Each continuation's place in the sweep: its parameter's axis, and the same gear elsewhere.
    let mut groups: Vec<Group> = Vec::new();
    let mut notes = Vec::new();
    for cont in &continuations {
        let rel = continuation::relative(&cont.results.parameter);
        let curve_axes: Vec<String> = cont
            .results
            .curves
            .as_ref()
            .map(|c| c.parameters.iter().map(|p| continuation::relative(p)).collect())
            .unwrap_or_default();
        let axis = rel_axes.iter().position(|a| *a == rel);
        let curves_fit = !curve_axes.is_empty() && curve_axes.iter().all(|p| rel_axes.contains(p));
        if axis.is_none() && !curves_fit {
            return Err(ReconcileError::Input(format!(
                "{}: its parameter model.{rel} is none of the axes of the sweep in {sweep_shown} ({}): no common parameter to reconcile along",
                cont.name,
                if sweep.axes.is_empty() { "it has none".to_string() } else { sweep.axes.join(", ") }
            )));
        }
        let mut skip = rel_axes.clone();
        skip.push(rel.clone());
        skip.extend(curve_axes);
        let diff = continuation::differences(&cont.model, &sweep.model, &skip);
        if !diff.is_empty() {
            return Err(ReconcileError::Input(format!(
                "{} and {sweep_shown} are not of the same gear outside the swept and continued parameters (the continuation's value vs the sweep's): {}",
                cont.name,
                diff.join("; ")
            )));
        }
        // The strobe section: at another phase the same orbit has other strobe points, and no
        // stretch would be seen.
        let phase =
            |run: &serde_json::Value| run.get("section_phase").and_then(|v| v.as_f64()).unwrap_or(0.0);
        let (cp, sp) = (phase(&cont.run), phase(&sweep.run));
        if cp != sp {
            return Err(ReconcileError::Input(format!(
                "{} and {sweep_shown} are not of the same section (the continuation's value vs the sweep's): run.section_phase: {cp} vs {sp}",
                cont.name
            )));
        }
        if let Some(axis) = axis {
            // The other axes at the continuation's gear: its lines of the sweep.
            let fixed: Vec<Option<f64>> = rel_axes
                .iter()
                .enumerate()
                .map(|(j, a)| {
                    (j != axis).then(|| continuation::model_value(&cont.model, a).and_then(|v| v.as_f64()))?
                })
                .collect();
            let missing = rel_axes.iter().enumerate().any(|(j, a)| {
                j != axis && continuation::model_value(&cont.model, a).and_then(|v| v.as_f64()).is_none()
            });
            if missing {
                notes.push(format!("{}: its gear has no value for every other axis of the sweep", cont.name));
                continue;
            }
            match groups.iter_mut().find(|g| g.0 == axis && g.1 == fixed) {
                Some(g) => g.2.push(cont),
                None => groups.push((axis, fixed, vec![cont])),
            }
        }
    }

    let mut rows = Vec::new();
    for (axis, fixed, conts) in &groups {
        let on_line = |axes: &[f64]| fixed.iter().zip(axes).all(|(f, &v)| f.is_none_or(|f| same(f, v)));
        let lines = lines(&sweep, *axis, &on_line);
        if lines.is_empty() {
            let at: Vec<String> =
                fixed.iter().zip(&sweep.axes).filter_map(|(f, a)| f.map(|f| format!("{a} = {f}"))).collect();
            notes.push(format!(
                "{}: the sweep has no line along {} at {}; only its curves (if any) are reconciled",
                conts.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
                sweep.axes[*axis],
                at.join(", ")
            ));
            continue;
        }
        let ctx = Context {
            axis: *axis,
            relative: rel_axes[*axis].clone(),
            names: conts.iter().map(|c| c.name.clone()).collect(),
            special: conts
                .iter()
                .enumerate()
                .flat_map(|(i, c)| c.results.special.iter().map(move |s| (i, s)))
                .collect(),
            continuations: conts.clone(),
        };
        rows.extend(events::hysteresis(&ctx, &sweep, &lines));
        rows.extend(events::changes(&ctx, &sweep, &lines));
        rows.extend(stretches::stretches(&ctx, &sweep, on_line));
    }
    let all: Vec<&Continuation> = continuations.iter().collect();
    rows.extend(cells::boundaries(&sweep, &all, &rel_axes));

    let path = sweep_dir.join("reconcile.parquet");
    // Held while the table is written: no run, merge or plot changes the sweep meanwhile.
    let _lock = gearbif_rundir::DirLock::exclusive(sweep_dir, "reconcile")
        .map_err(|e| ReconcileError::Input(e.to_string()))?;
    let meta = serde_json::json!({
        "sweep": sweep.name,
        "continuations": continuations.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
    });
    let mut table = ReconcileRows::default();
    for r in &rows {
        table.push(r);
    }
    let mut sink = ParquetSink::create(
        &path,
        ReconcileRows::schema(),
        &[("gearbif.reconcile".into(), meta.to_string())],
    )?;
    sink.write(&table.take_batch())?;
    sink.finish()?;
    Ok(Report { path, rows, notes })
}

/// The sweep's lines along axis `axis` whose other axis values `on_line` accepts: a follow
/// job's chains along it by their steps, or else each start's (and direction's, and
/// realization's) tasks ordered by the parameter.
fn lines<'a>(sweep: &'a Sweep, axis: usize, on_line: &impl Fn(&[f64]) -> bool) -> Vec<Line<'a>> {
    use std::collections::BTreeMap;
    let chained = sweep.follow.as_deref().map(continuation::relative)
        == Some(continuation::relative(&sweep.axes[axis]));
    let mut by_key: BTreeMap<Vec<u64>, Vec<&sweep::Task>> = BTreeMap::new();
    for t in sweep.tasks.iter().filter(|t| on_line(&t.axes)) {
        let key = match (chained, t.chain) {
            (true, Some(c)) => vec![c],
            _ => {
                let mut k = vec![t.x0.to_bits(), t.v0.to_bits(), t.realization as u64];
                k.push(match t.direction.as_deref() {
                    Some("up") => 1,
                    Some("down") => 2,
                    _ => 0,
                });
                k.extend(t.axes.iter().enumerate().filter(|&(j, _)| j != axis).map(|(_, v)| v.to_bits()));
                k
            }
        };
        by_key.entry(key).or_default().push(t);
    }
    by_key
        .into_values()
        .map(|mut tasks| {
            if chained {
                tasks.sort_by_key(|t| t.step);
            } else {
                tasks.sort_by(|a, b| a.axes[axis].total_cmp(&b.axes[axis]));
            }
            Line { tasks }
        })
        .collect()
}

//! Boundary crises located: where a chaotic attractor ends between two sweep values along a
//! chain and no local bifurcation lies between them (reconcile's `likely-boundary-crisis`), the
//! attractor has collided with a saddle orbit. The saddle is the unstable orbit, among the
//! continued branches along that parameter at the same gear, whose strobe points the
//! attractor's come closest to at the value where it was last seen; the crisis parameter is
//! bracketed by escape: from many starts on the attractor (settled at that value), runs of
//! [`Escape::periods`] periods at a parameter either survive (stay off every periodic orbit) or escape, and the two sweep values are bisected on "every
//! start survives" against "some start escapes" ([`Escape::bisections`] times), the surviving
//! end confirmed by runs ten times longer (and the bisection redone at that length where one
//! escapes: past a crisis a chaotic transient outlasts any fixed run). The row then
//! says `boundary-crisis`, with the saddle's branch and the bracket (`crisis_survives`,
//! `crisis_escapes`); where no saddle branch is near or the runs do not confirm the two sides,
//! it stays `likely-boundary-crisis` and [`Crisis::note`] says why.

use crate::error::ExplainError;
use gearbif_continuation::{ContinuationJob, Problem};
use gearbif_reconcile::ReconcileRow;
use gearbif_reconcile::sweep::Sweep;
use gearbif_store::{ContinuationResults, ParquetSink, ReconcileRows};
use std::path::{Path, PathBuf};

/// How the escape runs are made.
#[derive(Debug, Clone, Copy)]
pub struct Escape {
    /// Periods each run must last on the attractor to survive.
    pub periods: usize,
    /// Periods each start is first settled for at the value where the attractor was seen.
    pub settle: usize,
    /// The most starts (attractor points, evenly picked).
    pub starts: usize,
    /// Halvings of the bracket.
    pub bisections: usize,
    /// Sweep steps back along the chain looked at where runs from the value the attractor was
    /// last seen at escape too.
    pub back_steps: usize,
}

impl Default for Escape {
    fn default() -> Self {
        Escape { periods: 5000, settle: 200, starts: 8, bisections: 8, back_steps: 4 }
    }
}

/// A located crisis, or why one was not.
#[derive(Debug, Clone, PartialEq)]
pub struct Crisis {
    pub parameter: String,
    /// The event's two sweep values, the chaotic side first.
    pub from_value: f64,
    pub to_value: f64,
    pub attractor_id: Option<u32>,
    /// The saddle: its continuation's directory, branch, period and distance to the attractor.
    pub saddle: Option<(PathBuf, u32, u32, f64)>,
    /// Where every start survived, and where one escaped.
    pub survives: Option<f64>,
    pub escapes: Option<f64>,
    /// Empty when located; else why not.
    pub note: String,
}

impl Crisis {
    pub fn located(&self) -> bool {
        self.note.is_empty()
    }

    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "parameter": self.parameter,
            "from_value": self.from_value,
            "to_value": self.to_value,
            "attractor_id": self.attractor_id,
            "saddle": self.saddle.as_ref().map(|(d, b, p, dist)| serde_json::json!({"continuation": d, "branch_id": b, "period": p, "distance": dist})),
            "survives": self.survives,
            "escapes": self.escapes,
            "note": self.note,
        })
    }
}

/// A continuation along a parameter: its results and the problem its job poses.
struct Saddles {
    dir: PathBuf,
    results: ContinuationResults,
    job: ContinuationJob,
}

fn open(dir: &Path) -> Result<Saddles, ExplainError> {
    let path = dir.join(gearbif_rundir::MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).map_err(ExplainError::io(&path))?;
    let m: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| ExplainError::Other(format!("{}: {e}", path.display())))?;
    let job: ContinuationJob = serde_json::from_value(m["job"].clone())
        .map_err(|e| ExplainError::Other(format!("{}: job: {e}", path.display())))?;
    Ok(Saddles { dir: dir.to_path_buf(), results: ContinuationResults::open(dir)?, job })
}

/// The smallest distance from a point of `a` to a point of `b`.
fn closest(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .flat_map(|p| b.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
        .fold(f64::INFINITY, f64::min)
}

/// The unstable orbit nearest to `points` at `lambda` among the branches of `s`: (branch,
/// period, distance, its orbit there).
fn nearest_saddle(s: &Saddles, lambda: f64, points: &[[f64; 2]]) -> Option<(u32, u32, f64)> {
    s.results
        .branches
        .windows(2)
        .filter(|w| {
            let (p, q) = (&w[0], &w[1]);
            p.branch_id == q.branch_id
                && !p.stable
                && !q.stable
                && p.parameter.min(q.parameter) <= lambda
                && lambda <= p.parameter.max(q.parameter)
        })
        .map(|w| {
            let orbit: Vec<[f64; 2]> = w[0].x.iter().zip(&w[0].v).map(|(&x, &v)| [x, v]).collect();
            (w[0].branch_id, w[0].period, closest(points, &orbit))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
}

/// Whether a run from `y` at `lambda` stays on the chaotic attractor for `periods`: it escapes
/// when it leaves the escape bound, settles onto a periodic orbit (a strobe point repeating
/// within 1e-7 at some period up to 64): the attractor a chaotic one jumps to at a boundary
/// crisis is the periodic orbit the sweep finds beyond it.
fn survives(prob: &Problem, lambda: f64, mut y: [f64; 2], periods: usize) -> bool {
    const MEMORY: usize = 64;
    let mut last: Vec<[f64; 2]> = Vec::with_capacity(MEMORY);
    for n in 0..periods {
        y = match prob.map_only(y, lambda, 1) {
            Ok(y) => y,
            Err(_) => return false,
        };
        if n % MEMORY == MEMORY - 1 && last.len() == MEMORY {
            let scale = 1e-7 * (1.0 + y[0].abs() + y[1].abs());
            if last.iter().any(|q| (q[0] - y[0]).abs() + (q[1] - y[1]).abs() < scale) {
                return false;
            }
        }
        if last.len() == MEMORY {
            last.remove(0);
        }
        last.push(y);
    }
    true
}

/// Brackets the crisis between `seen` (where the attractor was seen) and `gone` by escape
/// runs from `starts` (settled at `seen`): `(survives, escapes)`, or why not.
pub fn bracket(
    prob: &Problem,
    seen: f64,
    gone: f64,
    points: &[[f64; 2]],
    escape: &Escape,
) -> Result<(f64, f64), String> {
    let step = (points.len() / escape.starts.max(1)).max(1);
    let mut starts = Vec::new();
    for p in points.iter().step_by(step).take(escape.starts) {
        let mut y = *p;
        for _ in 0..escape.settle {
            y = prob.map_only(y, seen, 1).map_err(|e| format!("a start at {seen} did not settle: {e}"))?;
        }
        starts.push(y);
    }
    let all_for = |lambda: f64, n: usize| starts.iter().all(|&y| survives(prob, lambda, y, n));
    let all = |lambda: f64| all_for(lambda, escape.periods);
    if all(gone) {
        return Err(format!(
            "at {gone}, where the sweep no longer saw the attractor, every run from it survives {} periods",
            escape.periods
        ));
    }
    // The sweep sees an attractor for its label periods alone; close to a crisis a chaotic
    // transient outlasts them, so where runs from `seen` escape too, the bracket's surviving
    // end is looked for back along the chain, a step at a time.
    let step = gone - seen;
    let mut low = seen;
    let mut back = 0;
    while !all(low) {
        back += 1;
        if back > escape.back_steps {
            return Err(format!(
                "runs from the attractor escape within {} periods at every value from {seen} back to {low}: a long transient, not an attractor, there",
                escape.periods
            ));
        }
        low = seen - step * back as f64;
    }
    // The escaping end stays where the sweep saw the attractor gone.
    let seen = low;

    // The surviving end: the largest value where every start survives.
    let bisect = |mut s: f64, mut e: f64, n: usize| {
        for _ in 0..escape.bisections {
            let mid = 0.5 * (s + e);
            if all_for(mid, n) { s = mid } else { e = mid }
        }
        (s, e)
    };
    let (mut s, _) = bisect(seen, gone, escape.periods);
    // Just past a crisis the chaotic transient outlasts any fixed run, so the surviving end is
    // confirmed by runs ten times longer; where one escapes, the bisection is redone at that
    // length from the last value every start survived.
    let long = 10 * escape.periods;
    if !all_for(s, long) {
        if !all_for(seen, long) {
            return Err(format!("runs from the attractor at {seen} escape within {long} periods"));
        }
        s = bisect(seen, s, long).0;
    }
    // The escaping end: the smallest value past `s` where at least half the starts escape
    // within the run (a single escape there may be a long transient's rare early end).
    let most_escape = |lambda: f64| {
        let escaped = starts.iter().filter(|&&y| !survives(prob, lambda, y, escape.periods)).count();
        2 * escaped >= starts.len()
    };
    if !most_escape(gone) {
        return Err(format!(
            "at {gone}, where the sweep no longer saw the attractor, most runs from it survive {} periods",
            escape.periods
        ));
    }
    let (mut lo, mut e) = (s, gone);
    for _ in 0..escape.bisections {
        let mid = 0.5 * (lo + e);
        if most_escape(mid) { e = mid } else { lo = mid }
    }
    Ok((s, e))
}

/// Locates the crises of `rows` marked `likely-boundary-crisis` along a chain (the chaotic side
/// first) among the saddles of `continuations`, and marks the located ones `boundary-crisis`.
pub fn locate(
    sweep: &Sweep,
    continuations: &[PathBuf],
    rows: &mut [ReconcileRow],
    escape: &Escape,
) -> Result<Vec<Crisis>, ExplainError> {
    let conts: Vec<Saddles> = continuations.iter().map(|d| open(d)).collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for row in rows.iter_mut().filter(|r| {
        r.explained_by == "likely-boundary-crisis"
            && !r.event.starts_with("cell-")
            && !r.event.starts_with("hysteresis")
            && r.from.label.as_deref() == Some("chaotic")
    }) {
        let Some(axis) = sweep.axes.iter().position(|a| *a == row.parameter) else { continue };
        let mut c = Crisis {
            parameter: row.parameter.clone(),
            from_value: row.from_value,
            to_value: row.to_value,
            attractor_id: row.from.attractor_id,
            saddle: None,
            survives: None,
            escapes: None,
            note: String::new(),
        };
        // The attractor where it was last seen. On a one-axis sweep its id and value name it;
        // a row of a two-axis sweep does not say which line of the other axis it lies on.
        if sweep.axes.len() != 1 {
            c.note = "crises are located on sweeps over one parameter".into();
            out.push(c);
            continue;
        }
        let points: Vec<[f64; 2]> = sweep
            .attractors
            .iter()
            .filter(|a| Some(a.id) == row.from.attractor_id && a.axes[axis] == row.from_value)
            .flat_map(|a| a.x.iter().zip(&a.v).map(|(&x, &v)| [x, v]).collect::<Vec<_>>())
            .collect();
        if points.is_empty() {
            c.note = "the chaotic attractor's points are not in the catalogue at the value where it was seen"
                .into();
            out.push(c);
            continue;
        }
        let along: Vec<&Saddles> = conts
            .iter()
            .filter(|s| {
                gearbif_reconcile::continuation::relative(&s.results.parameter)
                    == gearbif_reconcile::continuation::relative(&row.parameter)
            })
            .collect();
        let best = along
            .iter()
            .filter_map(|s| nearest_saddle(s, row.from_value, &points).map(|n| (*s, n)))
            .min_by(|a, b| a.1.2.total_cmp(&b.1.2));
        let Some((s, (branch, period, distance))) = best else {
            c.note = format!("no continued branch along {} is unstable at {}", row.parameter, row.from_value);
            out.push(c);
            continue;
        };
        c.saddle = Some((s.dir.clone(), branch, period, distance));
        let prob = gearbif_continuation::branches::problem(&s.job)?;
        match bracket(&prob, row.from_value, row.to_value, &points, escape) {
            Ok((sv, es)) => {
                c.survives = Some(sv);
                c.escapes = Some(es);
                row.explained_by = "boundary-crisis".into();
                row.special_point_value = Some(0.5 * (sv + es));
                row.distance = Some(0.0);
                row.continuation = Some(s.dir.display().to_string());
                row.branch_id = Some(branch);
                row.special_point = None;
                row.crisis_survives = Some(sv);
                row.crisis_escapes = Some(es);
            }
            Err(why) => c.note = why,
        }
        out.push(c);
    }
    Ok(out)
}

/// Writes `rows` over `path` (reconcile.parquet, under the sweep directory's lock).
pub fn rewrite(
    path: &Path,
    sweep: &Sweep,
    continuations: &[PathBuf],
    rows: &[ReconcileRow],
) -> Result<(), ExplainError> {
    let _lock = gearbif_rundir::DirLock::exclusive(&sweep.dir, "explain")?;
    let meta = serde_json::json!({
        "sweep": sweep.name,
        "continuations": continuations.iter().map(|c| c.display().to_string()).collect::<Vec<_>>(),
        "crises": "located by gearbif explain",
    });
    let mut table = ReconcileRows::default();
    for r in rows {
        table.push(r);
    }
    let mut sink = ParquetSink::create(
        path,
        ReconcileRows::schema(),
        &[("gearbif.reconcile".into(), meta.to_string())],
    )?;
    sink.write(&table.take_batch())?;
    sink.finish()?;
    Ok(())
}

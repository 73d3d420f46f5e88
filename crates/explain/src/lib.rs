//! # gearbif-explain
//!
//! A finished sweep explained without hand-written continuation jobs (SPEC §13, `gearbif
//! explain SWEEP_DIR`):
//! - [`seeds`]: one seed per distinct periodic attractor of the sweep's catalogue, by identity;
//! - [`jobs`]: for each seed and each swept model axis, a continuation job over the sweep's
//!   range of that axis from the seed's orbit (with the curves over the other axis on a sweep
//!   over two), written as a job file and read back by the one job reader;
//! - [`covered`]: a seed whose orbit is already on a branch of an earlier continuation along the
//!   same axis, at the same values of the others, is not started again;
//! - [`directory`]: the continuations go into one directory (default `SWEEP_DIR/explain/`)
//!   under `gearbif continue`'s rules and lock, each keyed by its job's fingerprint, so a rerun
//!   reuses every finished one;
//! - [`crisis`]: where a chaotic attractor ends between two sweep values and nothing local
//!   explains it, the saddle orbit it collides with among the continued unstable branches, and
//!   the crisis parameter bracketed by long runs from the attractor;
//! - then the sweep is reconciled against all of them (`gearbif-reconcile`, into
//!   `SWEEP_DIR/reconcile.parquet`), its located crises written as `boundary-crisis` rows, and
//!   [`summary`] counts what is explained.
//!
//! It reads the sweep through reconcile's reader ([`gearbif_reconcile::Sweep`]) and the
//! continuations through the store's ([`gearbif_store::ContinuationResults`]).
//!
//! ```no_run
//! use std::path::Path;
//! let report = gearbif_explain::explain(Path::new("results/omega-up-down"), None)?;
//! for line in gearbif_explain::summary::lines(&report.rows) {
//!     println!("{line}");
//! }
//! # Ok::<(), gearbif_explain::ExplainError>(())
//! ```

pub mod covered;
pub mod crisis;
pub mod directory;
mod error;
pub mod jobs;
pub mod seeds;
pub mod summary;

pub use directory::{Done, ExplainDir};
pub use error::ExplainError;
pub use seeds::Seed;

use gearbif_reconcile::{ReconcileRow, Sweep};
use gearbif_store::ContinuationResults;
use jobs::SweepGear;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What became of one seed along one axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Continued now.
    Ran,
    /// A finished continuation of the same job was in the directory.
    Reused,
    /// Its orbit is on this branch of an earlier continuation (its name): not started.
    OnBranch { continuation: String, branch: u32 },
    /// The continuation refused the start (Newton found no orbit there, say): why.
    Failed(String),
}

/// A seed along one axis.
#[derive(Debug, Clone)]
pub struct Started {
    pub seed: Seed,
    /// The continued axis's path.
    pub axis: String,
    /// The job's name.
    pub name: String,
    /// Its output directory (for `Ran` and `Reused`).
    pub dir: Option<PathBuf>,
    pub outcome: Outcome,
}

/// What an explain did.
#[derive(Debug)]
pub struct Report {
    /// The explain directory.
    pub dir: PathBuf,
    pub sweep: PathBuf,
    pub started: Vec<Started>,
    /// The continuations' directories, in the order they were started.
    pub continuations: Vec<PathBuf>,
    /// `SWEEP_DIR/reconcile.parquet` and its rows.
    pub reconcile: PathBuf,
    pub rows: Vec<ReconcileRow>,
    /// Every chaotic side ending that reconcile left a likely crisis: located, or why not.
    pub crises: Vec<crisis::Crisis>,
    pub notes: Vec<String>,
}

/// The sweep's manifest (already checked to be a finished sweep's by [`Sweep::open`]).
fn manifest(dir: &Path) -> Result<Value, ExplainError> {
    let path = dir.join(gearbif_rundir::MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).map_err(ExplainError::io(&path))?;
    serde_json::from_str(&text).map_err(|e| ExplainError::Other(format!("{}: {e}", path.display())))
}

/// The gear and axes every job of this sweep shares; a sweep with no model axis is refused.
fn sweep_gear(sweep: &Sweep, manifest: &Value) -> Result<SweepGear, ExplainError> {
    let mut axes = Vec::new();
    let mut index = Vec::new();
    for (i, path) in sweep.axes.iter().enumerate() {
        let values = sweep.values(i);
        if !path.starts_with("model.") || values.len() < 2 {
            continue;
        }
        axes.push((path.clone(), [values[0], values[values.len() - 1]]));
        index.push(i);
    }
    if axes.is_empty() {
        return Err(ExplainError::Input(format!(
            "{}: the sweep has no model axis of two values or more (its axes: {}); `gearbif explain` continues orbits along a swept model parameter",
            sweep.dir.display(),
            if sweep.axes.is_empty() { "none".to_string() } else { sweep.axes.join(", ") }
        )));
    }
    if axes.len() > 2 {
        return Err(ExplainError::Input(format!(
            "{}: the sweep has {} model axes ({}); `gearbif explain` explains a sweep over one model parameter or an atlas over two",
            sweep.dir.display(),
            axes.len(),
            axes.iter().map(|a| a.0.as_str()).collect::<Vec<_>>().join(", ")
        )));
    }
    let section_phase = manifest["job"]["run"]["section_phase"].as_f64().unwrap_or(0.0);
    Ok(SweepGear { name: sweep.name.clone(), model: sweep.model.clone(), section_phase, axes, index })
}

/// A continuation already run, for the coverage test.
struct Done1 {
    name: String,
    /// The continued model axis (index into [`SweepGear::axes`]) and the seed's sweep point.
    axis: usize,
    at: Vec<f64>,
    results: ContinuationResults,
}

/// Explains the finished sweep in `sweep_dir`: continuations into `out` (default
/// `sweep_dir/explain`), reconcile into `sweep_dir/reconcile.parquet`, crises located.
pub fn explain(sweep_dir: &Path, out: Option<&Path>) -> Result<Report, ExplainError> {
    let sweep = Sweep::open(sweep_dir)?;
    let manifest = manifest(sweep_dir)?;
    let gear = sweep_gear(&sweep, &manifest)?;
    let seeds = seeds::seeds(&sweep);
    if seeds.is_empty() {
        return Err(ExplainError::Input(format!(
            "{}: the sweep's catalogue (attractors.parquet) holds no periodic attractor to continue",
            sweep_dir.display()
        )));
    }
    let out = out.map_or_else(|| sweep_dir.join("explain"), Path::to_path_buf);
    let sweep_id = serde_json::json!({
        "name": sweep.name,
        "fingerprint": manifest["fingerprint"],
        "dir": sweep_dir,
    });
    let dir = ExplainDir::claim(&out, &sweep_id)?;
    let failed_before = dir.failed();

    let mut started = Vec::new();
    let mut done: Vec<Done1> = Vec::new();
    let mut failed = serde_json::Map::new();
    for k in 0..gear.axes.len() {
        let axis = gear.index[k];
        let others = |at: &[f64]| -> Vec<u64> {
            gear.index.iter().filter(|&&j| j != axis).map(|&j| at[j].to_bits()).collect()
        };
        for seed in &seeds {
            let (name, text) = jobs::job_text(&gear, seed, k);
            let covered =
                done.iter().filter(|d| d.axis == k && others(&d.at) == others(&seed.axes)).find_map(|d| {
                    covered::on_branch(&d.results, seed.axes[axis], seed.period, &seed.orbit)
                        .map(|b| (d.name.clone(), b))
                });
            let mut s = Started {
                seed: seed.clone(),
                axis: gear.axes[k].0.clone(),
                name: name.clone(),
                dir: None,
                outcome: Outcome::Ran,
            };
            if let Some((continuation, branch)) = covered {
                s.outcome = Outcome::OnBranch { continuation, branch };
                started.push(s);
                continue;
            }
            let job = jobs::parse(&text, &dir.job_file(&name))?;
            let key = job.fingerprint();
            if let Some(why) = failed_before.get(&key).and_then(|w| w.as_str()) {
                failed.insert(key, why.into());
                s.outcome = Outcome::Failed(why.to_string());
                started.push(s);
                continue;
            }
            match dir.continuation(&job, &text) {
                Ok((path, how)) => {
                    let results = ContinuationResults::open(&path)?;
                    s.outcome = if how == Done::Reused { Outcome::Reused } else { Outcome::Ran };
                    s.dir = Some(path);
                    done.push(Done1 { name: name.clone(), axis: k, at: seed.axes.clone(), results });
                }
                // The start is the catalogue's; a continuation that cannot start from it (no
                // orbit converges there) leaves the others to explain the sweep.
                Err(ExplainError::Input(why)) => {
                    failed.insert(key, why.clone().into());
                    s.outcome = Outcome::Failed(why);
                }
                Err(e) => return Err(e),
            }
            started.push(s);
        }
    }
    let continuations: Vec<PathBuf> = started.iter().filter_map(|s| s.dir.clone()).collect();
    let mut notes = Vec::new();
    if continuations.is_empty() {
        return Err(ExplainError::Other(format!(
            "{}: no continuation could start from the sweep's {} periodic attractors",
            sweep_dir.display(),
            seeds.len()
        )));
    }
    let report = gearbif_reconcile::reconcile(sweep_dir, &continuations)?;
    notes.extend(report.notes);
    let mut rows = report.rows;
    let crises = crisis::locate(&sweep, &continuations, &mut rows, &crisis::Escape::default())?;
    if crises.iter().any(crisis::Crisis::located) {
        crisis::rewrite(&report.path, &sweep, &continuations, &rows)?;
    }
    dir.write_index(&serde_json::json!({
        "kind": directory::KIND,
        "state": "complete",
        "sweep": sweep_id,
        "engine": gearbif_rundir::Engine::this(),
        "continuations": started.iter().map(|s| serde_json::json!({
            "name": s.name,
            "axis": s.axis,
            "attractor_id": s.seed.attractor_id,
            "period": s.seed.period,
            "at": s.seed.axes,
            "dir": s.dir,
            "outcome": match &s.outcome {
                Outcome::Ran | Outcome::Reused => "continued".to_string(),
                Outcome::OnBranch { continuation, branch } => format!("on branch {branch} of {continuation}"),
                Outcome::Failed(why) => format!("failed: {why}"),
            },
        })).collect::<Vec<_>>(),
        "failed": failed,
        "crises": crises.iter().map(crisis::Crisis::to_json).collect::<Vec<_>>(),
    }))?;
    Ok(Report {
        dir: out,
        sweep: sweep_dir.to_path_buf(),
        started,
        continuations,
        reconcile: report.path,
        rows,
        crises,
        notes,
    })
}

//! A finished sweep's directory, read through its tables (SPEC §5, §8): the tasks with their
//! axis values, labels, periods, regimes and chains; the hysteresis intervals; the attractor
//! catalogue per sweep point.

use crate::error::ReconcileError;
use arrow_array::{Array, Float64Array, ListArray, RecordBatch, StringArray, UInt32Array, UInt64Array};
use gearbif_rundir::contents::Holds;
use gearbif_store::ParquetSource;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What one sweep task ended on.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    pub id: u64,
    pub x0: f64,
    pub v0: f64,
    pub realization: u32,
    /// One value per sweep axis, in [`Sweep::axes`]' order.
    pub axes: Vec<f64>,
    pub status: String,
    pub label: String,
    pub period: Option<u32>,
    pub attractor_id: Option<u32>,
    pub regime: Option<String>,
    pub direction: Option<String>,
    pub chain: Option<u64>,
    pub step: Option<u32>,
    /// The smallest and largest `x` the response meter measured over the labelled stretch (over
    /// the continuous trajectory, not the strobe points: `regime` is read off `x_min`).
    pub x_min: Option<f64>,
    pub x_max: Option<f64>,
}

impl Task {
    /// Whether the task ended on an attractor the labeller named: `ok` and not `unresolved`.
    pub fn resolved(&self) -> bool {
        self.status == "ok" && self.label != "unresolved"
    }
}

/// One side of a hysteresis interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Side {
    pub attractor_id: u32,
    pub label: String,
    pub period: Option<u32>,
    pub chain: u64,
}

/// A row of `hysteresis.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    pub path: String,
    pub from: f64,
    pub to: f64,
    pub x0: f64,
    pub v0: f64,
    pub realization: u32,
    pub up: Side,
    pub down: Side,
}

/// An attractor at one sweep point (a row of `attractors.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct AttractorAt {
    pub id: u32,
    pub label: String,
    pub period: Option<u32>,
    /// One value per sweep axis, in [`Sweep::axes`]' order.
    pub axes: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
}

/// A finished sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub dir: PathBuf,
    pub name: String,
    /// The sweep axes' paths (their columns' names), in file order.
    pub axes: Vec<String>,
    /// The followed axis of a quasi-static sweep.
    pub follow: Option<String>,
    /// The manifest's normalised `[model]`.
    pub model: Value,
    /// The manifest's normalised `[run]` (its `section_phase` places the strobe points).
    pub run: Value,
    pub tasks: Vec<Task>,
    pub hysteresis: Vec<Interval>,
    pub attractors: Vec<AttractorAt>,
}

fn read(path: &Path) -> Result<Vec<RecordBatch>, ReconcileError> {
    Ok(ParquetSource::open(path)?.batches(1 << 16)?.collect::<Result<_, _>>()?)
}

fn col<'a, T: 'static>(b: &'a RecordBatch, name: &str, path: &Path) -> Result<&'a T, ReconcileError> {
    b.column_by_name(name).and_then(|a| a.as_any().downcast_ref::<T>()).ok_or_else(|| {
        ReconcileError::Damaged(format!("{}: no column '{name}' of the expected type", path.display()))
    })
}

fn opt<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> Option<&'a T> {
    b.column_by_name(name).and_then(|a| a.as_any().downcast_ref::<T>())
}

fn str_at(a: Option<&StringArray>, i: usize) -> Option<String> {
    a.filter(|a| a.is_valid(i)).map(|a| a.value(i).to_string())
}

fn u32_at(a: Option<&UInt32Array>, i: usize) -> Option<u32> {
    a.filter(|a| a.is_valid(i)).map(|a| a.value(i))
}

fn list_at(a: &ListArray, i: usize) -> Vec<f64> {
    if a.is_null(i) {
        return Vec::new();
    }
    let v = a.value(i);
    v.as_any()
        .downcast_ref::<Float64Array>()
        .map(|f| (0..f.len()).map(|j| if f.is_null(j) { f64::NAN } else { f.value(j) }).collect())
        .unwrap_or_default()
}

impl Sweep {
    /// Reads the finished, unsharded sweep in `dir`; anything else is the caller's mistake.
    pub fn open(dir: &Path) -> Result<Sweep, ReconcileError> {
        let shown = dir.display();
        let manifest = match Holds::of(dir).map_err(|e| ReconcileError::Input(e.to_string()))? {
            Holds::Sweep(m) => m,
            Holds::Nothing if !dir.exists() => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: no such directory; give a sweep's output directory (`gearbif run`)"
                )));
            }
            Holds::Continuation(_) => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: is a continuation's directory; give the sweep's first, then the continuations: gearbif reconcile SWEEP_DIR CONT_DIR"
                )));
            }
            Holds::Shards => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: holds the shards of a sharded run; join them with `gearbif merge {shown}` first"
                )));
            }
            other => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: not a sweep's output directory ({})",
                    other.describe()
                )));
            }
        };
        if manifest["state"].as_str() != Some("complete") {
            return Err(ReconcileError::Input(format!(
                "{shown}: the run is not finished; finish it with `gearbif run JOB.toml --out {shown} --resume` first"
            )));
        }
        let job = &manifest["job"];
        let axes: Vec<String> = job["sweep"]["axes"]
            .as_array()
            .map(|a| a.iter().filter_map(|x| x["path"].as_str().map(str::to_string)).collect())
            .unwrap_or_default();
        let follow = job["sweep"]["follow"]["path"].as_str().map(str::to_string);
        let tasks = read_tasks(&dir.join("tasks.parquet"), &axes)?;
        let hysteresis = match dir.join("hysteresis.parquet") {
            p if p.is_file() => read_hysteresis(&p)?,
            _ => Vec::new(),
        };
        let attractors = match dir.join("attractors.parquet") {
            p if p.is_file() => read_attractors(&p, &axes)?,
            _ => Vec::new(),
        };
        Ok(Sweep {
            dir: dir.to_path_buf(),
            name: job["name"].as_str().unwrap_or("").to_string(),
            axes,
            follow,
            model: job["model"].clone(),
            run: job["run"].clone(),
            tasks,
            hysteresis,
            attractors,
        })
    }

    /// The distinct values of axis `a`, ascending.
    pub fn values(&self, a: usize) -> Vec<f64> {
        let mut v: Vec<f64> = self.tasks.iter().map(|t| t.axes[a]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}

fn read_tasks(path: &Path, axes: &[String]) -> Result<Vec<Task>, ReconcileError> {
    let mut out = Vec::new();
    for b in read(path)? {
        let id = col::<UInt64Array>(&b, "task_id", path)?;
        let x0 = col::<Float64Array>(&b, "x0", path)?;
        let v0 = col::<Float64Array>(&b, "v0", path)?;
        let realization = col::<UInt32Array>(&b, "realization", path)?;
        let axis: Vec<&Float64Array> =
            axes.iter().map(|a| col::<Float64Array>(&b, a, path)).collect::<Result<_, _>>()?;
        let status = col::<StringArray>(&b, "status", path)?;
        let label = col::<StringArray>(&b, "label", path)?;
        let (period, attractor) = (opt::<UInt32Array>(&b, "period"), opt::<UInt32Array>(&b, "attractor_id"));
        let (regime, direction) = (opt::<StringArray>(&b, "regime"), opt::<StringArray>(&b, "direction"));
        let (chain, step) = (opt::<UInt64Array>(&b, "chain"), opt::<UInt32Array>(&b, "step"));
        let (x_min, x_max) = (opt::<Float64Array>(&b, "x_min"), opt::<Float64Array>(&b, "x_max"));
        let f64_at = |a: Option<&Float64Array>, i: usize| a.filter(|a| a.is_valid(i)).map(|a| a.value(i));
        for i in 0..b.num_rows() {
            out.push(Task {
                id: id.value(i),
                x0: x0.value(i),
                v0: v0.value(i),
                realization: realization.value(i),
                axes: axis.iter().map(|a| a.value(i)).collect(),
                status: status.value(i).to_string(),
                label: label.value(i).to_string(),
                period: u32_at(period, i),
                attractor_id: u32_at(attractor, i),
                regime: str_at(regime, i),
                direction: str_at(direction, i),
                chain: chain.filter(|a| a.is_valid(i)).map(|a| a.value(i)),
                step: u32_at(step, i),
                x_min: f64_at(x_min, i),
                x_max: f64_at(x_max, i),
            });
        }
    }
    Ok(out)
}

fn read_hysteresis(path: &Path) -> Result<Vec<Interval>, ReconcileError> {
    let mut out = Vec::new();
    for b in read(path)? {
        let p = col::<StringArray>(&b, "path", path)?;
        let (from, to) = (col::<Float64Array>(&b, "from", path)?, col::<Float64Array>(&b, "to", path)?);
        let (x0, v0) = (col::<Float64Array>(&b, "x0", path)?, col::<Float64Array>(&b, "v0", path)?);
        let realization = col::<UInt32Array>(&b, "realization", path)?;
        let side = |dir: &str, i: usize| -> Result<Side, ReconcileError> {
            Ok(Side {
                attractor_id: col::<UInt32Array>(&b, &format!("{dir}_attractor_id"), path)?.value(i),
                label: col::<StringArray>(&b, &format!("{dir}_label"), path)?.value(i).to_string(),
                period: u32_at(opt::<UInt32Array>(&b, &format!("{dir}_period")), i),
                chain: col::<UInt64Array>(&b, &format!("chain_{dir}"), path)?.value(i),
            })
        };
        for i in 0..b.num_rows() {
            out.push(Interval {
                path: p.value(i).to_string(),
                from: from.value(i),
                to: to.value(i),
                x0: x0.value(i),
                v0: v0.value(i),
                realization: realization.value(i),
                up: side("up", i)?,
                down: side("down", i)?,
            });
        }
    }
    Ok(out)
}

fn read_attractors(path: &Path, axes: &[String]) -> Result<Vec<AttractorAt>, ReconcileError> {
    let mut out = Vec::new();
    for b in read(path)? {
        let id = col::<UInt32Array>(&b, "attractor_id", path)?;
        let kind = opt::<StringArray>(&b, "kind");
        let label = col::<StringArray>(&b, "label", path)?;
        let period = opt::<UInt32Array>(&b, "period");
        let axis: Vec<&Float64Array> =
            axes.iter().map(|a| col::<Float64Array>(&b, a, path)).collect::<Result<_, _>>()?;
        let (x, v) = (col::<ListArray>(&b, "x", path)?, col::<ListArray>(&b, "v", path)?);
        for i in 0..b.num_rows() {
            // A noisy run's reference attractors are the ideal gear's, not the sweep's.
            if kind.is_some_and(|k| k.value(i) == "reference") {
                continue;
            }
            out.push(AttractorAt {
                id: id.value(i),
                label: label.value(i).to_string(),
                period: u32_at(period, i),
                axes: axis.iter().map(|a| a.value(i)).collect(),
                x: list_at(x, i),
                v: list_at(v, i),
            });
        }
    }
    Ok(out)
}

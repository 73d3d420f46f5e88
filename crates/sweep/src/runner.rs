//! The parallel runner: chunks of tasks on a local rayon pool, each chunk streamed to its own
//! Parquet files as it finishes, resumable after a kill at any moment.
//!
//! Chunks run in parallel and so do the tasks inside a chunk (rayon's work stealing balances
//! both). A chunk's results are collected in task order, then written: first its strobe part,
//! then its task rows; the task rows' appearance under their final name marks the chunk done.
//! When every chunk is done, `tasks.parquet` is assembled from the chunks' task rows in chunk
//! order, the manifest is marked complete, and the per-chunk task rows are removed.
//!
//! Nothing here depends on the thread count or on the order in which chunks finish: a chunk's
//! files are a function of the job and the chunk index alone.

use crate::analysis::{self, Assigned, Basin, Prior, TaskFeatures};
use crate::error::SweepError;
use crate::job::Job;
use crate::layout::{Layout, Manifest, RunState, StatusCounts, Timings, chunk_number, unix_now};
use crate::tasks::{Task, TaskList};
use arrow_array::{Array, RecordBatch, StringArray, UInt32Array};
use gearbif_analysis::{Catalogue, Label, Mapped, MapperSettings};
use gearbif_model::{ModelParams, RunSpec};
use gearbif_ode::Options;
use gearbif_store::{
    AttractorRow, AttractorRows, ParquetSink, ParquetSource, StrobeRows, TaskRow, TaskRows, WindowRows,
    strobe_encodings,
};
use rayon::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How often, at most, the manifest is rewritten while a run goes on.
const MANIFEST_INTERVAL: Duration = Duration::from_secs(5);

/// Rows per batch when `tasks.parquet` is assembled.
const ASSEMBLY_BATCH: usize = 1 << 16;

/// What `run` is asked to do.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output directory.
    pub out: PathBuf,
    /// The job file, as given (recorded in the manifest).
    pub job_file: PathBuf,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Finish the run already in `out` instead of refusing to touch it.
    pub resume: bool,
}

/// Hears how a run advances. Called from worker threads.
pub trait Progress: Sync {
    /// The run starts with `done` of `total` tasks already done (by an earlier invocation).
    fn begin(&self, _total: u64, _done: u64) {}
    /// `tasks` more tasks are done.
    fn advance(&self, _tasks: u64) {}
}

/// A [`Progress`] that ignores everything.
pub struct NoProgress;
impl Progress for NoProgress {}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub out: PathBuf,
    pub tasks: u64,
    pub chunks: u64,
    /// Chunks found done at the start (resume).
    pub chunks_skipped: u64,
    /// Tasks integrated by this invocation.
    pub tasks_computed: u64,
    pub strobe_rows: u64,
    pub status: StatusCounts,
    /// Wall-clock seconds of this invocation.
    pub wall_seconds: f64,
    /// Seconds spent integrating in this invocation, summed over tasks.
    pub task_seconds: f64,
    pub threads: usize,
    /// The directory already held the complete output; nothing was done.
    pub already_complete: bool,
    /// Basin fractions per sweep point.
    pub basins: Vec<Basin>,
    /// Attractors in the catalogue.
    pub attractors: u64,
}

/// Runs `job` into `opts.out`. See the module docs for the layout and the resume rules.
pub fn run(job: &Job, opts: &RunOptions, progress: &dyn Progress) -> Result<RunSummary, SweepError> {
    let started = Instant::now();
    let threads = match opts.threads {
        Some(0) => return Err(SweepError::Refused("--threads: must be at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let tasks = TaskList::new(job);
    let layout = Layout::new(&opts.out);
    let existing = prepare_dir(job, opts, &layout)?;

    if let Some(m) = &existing
        && m.state == RunState::Complete
    {
        if !layout.tasks().is_file() {
            return Err(SweepError::Corrupt(format!(
                "{}: the manifest says complete but tasks.parquet is missing",
                layout.dir.display()
            )));
        }
        remove_dir_if_present(&layout.chunk_dir())?;
        let status = m.counts.status.clone().unwrap_or_default();
        return Ok(RunSummary {
            out: layout.dir.clone(),
            tasks: tasks.len(),
            chunks: tasks.chunks(),
            chunks_skipped: tasks.chunks(),
            tasks_computed: 0,
            strobe_rows: m.counts.strobe_rows.unwrap_or(0),
            status,
            wall_seconds: started.elapsed().as_secs_f64(),
            task_seconds: 0.0,
            threads,
            already_complete: true,
            basins: m.basins.clone(),
            attractors: m.counts.attractors.unwrap_or(0),
        });
    }

    let mut manifest = existing.unwrap_or_else(|| {
        let mut m = Manifest::new(job, &opts.job_file, tasks.chunks());
        m.timings.started_unix = unix_now();
        m
    });
    manifest.counts.tasks = tasks.len();
    manifest.timings.invocations += 1;
    manifest.timings.threads = threads;
    manifest.timings.updated_unix = unix_now();
    let previous = manifest.timings.clone();
    manifest.write(&layout.manifest())?;

    for d in [layout.strobe_dir(), layout.chunk_dir()] {
        std::fs::create_dir_all(&d).map_err(SweepError::io(&d))?;
    }
    for d in [layout.dir.clone(), layout.strobe_dir(), layout.chunk_dir()] {
        remove_partials(&d)?;
    }
    let done = scan_done(&layout, tasks.chunks())?;
    manifest.set_done(&done);
    manifest.write(&layout.manifest())?;

    let todo: Vec<u64> = (0..tasks.chunks()).filter(|&c| !done[c as usize]).collect();
    let skipped = tasks.chunks() - todo.len() as u64;
    let done_tasks: u64 = (0..tasks.chunks())
        .filter(|&c| done[c as usize])
        .map(|c| {
            let r = tasks.chunk_range(c);
            r.end - r.start
        })
        .sum();
    progress.begin(tasks.len(), done_tasks);

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("gearbif-worker-{i}"))
        .build()
        .map_err(|e| SweepError::Corrupt(format!("cannot start {threads} worker threads: {e}")))?;
    let options = Options::with_tolerances(job.integrator.rtol, job.integrator.atol);
    let prior = pool.install(|| analysis::prior(&tasks, &options))?;
    let ctx = Ctx {
        tasks: &tasks,
        layout: &layout,
        job_json: job.to_json(),
        axis_names: job.axis_names(),
        options,
        settings: analysis::mapper_settings(job),
        prior,
        progress,
        task_nanos: AtomicU64::new(0),
        computed: AtomicU64::new(0),
        state: Mutex::new(Live { manifest, done, last_write: Instant::now() }),
        started,
        previous,
    };
    pool.install(|| todo.par_iter().with_max_len(1).try_for_each(|&c| ctx.run_chunk(c)))?;

    let assembled = assemble(&layout, &tasks, &ctx.job_json, ctx.prior.catalogue.clone())?;
    let (strobe_rows, status) = (assembled.strobe_rows, assembled.status.clone());
    let mut live = ctx.state.into_inner().expect("no worker panicked holding the state");
    let m = &mut live.manifest;
    m.state = RunState::Complete;
    m.counts.strobe_rows = Some(strobe_rows);
    m.counts.status = Some(status.clone());
    m.counts.attractors = Some(assembled.attractors);
    m.basins = assembled.basins.clone();
    m.timings = ctx_timings(&ctx.previous, started, &ctx.task_nanos, &ctx.computed);
    m.set_done(&live.done);
    m.write(&layout.manifest())?;
    remove_dir_if_present(&layout.chunk_dir())?;
    if job.run.record == 0 {
        remove_dir_if_present(&layout.strobe_dir())?;
    }

    Ok(RunSummary {
        out: layout.dir.clone(),
        tasks: tasks.len(),
        chunks: tasks.chunks(),
        chunks_skipped: skipped,
        tasks_computed: ctx.computed.load(Ordering::Relaxed),
        strobe_rows,
        status,
        wall_seconds: started.elapsed().as_secs_f64(),
        task_seconds: ctx.task_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
        threads,
        already_complete: false,
        basins: assembled.basins,
        attractors: assembled.attractors,
    })
}

/// Checks what `out` holds and returns its manifest, if any. A missing or empty directory is
/// created; a directory with a manifest is accepted only with `resume` and the same job; any
/// other non-empty directory is refused.
fn prepare_dir(job: &Job, opts: &RunOptions, layout: &Layout) -> Result<Option<Manifest>, SweepError> {
    let dir = &layout.dir;
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Refused(format!("--out {}: exists and is not a directory", dir.display())));
    }
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let manifest = Manifest::read(&layout.manifest())?;
    let Some(m) = manifest else {
        let mut entries = std::fs::read_dir(dir).map_err(SweepError::io(dir))?;
        let other = entries.any(|e| e.is_ok_and(|e| !e.file_name().to_string_lossy().ends_with(".partial")));
        if other {
            return Err(SweepError::Refused(format!(
                "{}: the directory is not empty and holds no gearbif manifest.json; refusing to write into it (choose another --out)",
                dir.display()
            )));
        }
        return Ok(None);
    };
    let fingerprint = job.fingerprint();
    let their_name = m.job.get("name").and_then(|n| n.as_str()).unwrap_or("?").to_string();
    if m.fingerprint != fingerprint {
        let what = if opts.resume { "cannot resume" } else { "refusing to write" };
        return Err(SweepError::Refused(format!(
            "{what}: {} holds a run of a different job ('{their_name}' from {}, fingerprint {}), not of {} ('{}', fingerprint {fingerprint}); the normalised jobs differ. Choose another --out, or remove the directory to start over",
            dir.display(),
            m.job_file,
            m.fingerprint,
            opts.job_file.display(),
            job.name,
        )));
    }
    if !opts.resume {
        let state = match m.state {
            RunState::Complete => "the complete output".to_string(),
            RunState::Running => format!(
                "an unfinished run ({} of {} chunks done at its last update)",
                m.chunks.done, m.chunks.total
            ),
        };
        return Err(SweepError::Refused(format!(
            "{} already holds {state} of this job; pass --resume to finish or keep it, or choose another --out",
            dir.display()
        )));
    }
    Ok(Some(m))
}

fn remove_partials(dir: &Path) -> Result<(), SweepError> {
    for entry in std::fs::read_dir(dir).map_err(SweepError::io(dir))? {
        let entry = entry.map_err(SweepError::io(dir))?;
        if entry.file_name().to_string_lossy().ends_with(".partial") {
            std::fs::remove_file(entry.path()).map_err(SweepError::io(entry.path()))?;
        }
    }
    Ok(())
}

fn remove_dir_if_present(dir: &Path) -> Result<(), SweepError> {
    match std::fs::remove_dir_all(dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(dir)(e)),
        _ => Ok(()),
    }
}

/// Which chunks are done: those whose `chunks/tasks-*.parquet` exists.
fn scan_done(layout: &Layout, chunks: u64) -> Result<Vec<bool>, SweepError> {
    let mut done = vec![false; chunks as usize];
    let dir = layout.chunk_dir();
    for entry in std::fs::read_dir(&dir).map_err(SweepError::io(&dir))? {
        let entry = entry.map_err(SweepError::io(&dir))?;
        if let Some(c) = chunk_number(&entry.file_name().to_string_lossy(), "tasks")
            && c < chunks
        {
            done[c as usize] = true;
        }
    }
    Ok(done)
}

/// What the workers share.
struct Ctx<'a> {
    tasks: &'a TaskList,
    layout: &'a Layout,
    job_json: String,
    axis_names: Vec<String>,
    options: Options,
    settings: MapperSettings,
    prior: Prior,
    progress: &'a dyn Progress,
    task_nanos: AtomicU64,
    computed: AtomicU64,
    state: Mutex<Live>,
    started: Instant,
    previous: Timings,
}

/// The manifest while the run goes on.
struct Live {
    manifest: Manifest,
    done: Vec<bool>,
    last_write: Instant,
}

/// One task's results.
struct TaskOutput {
    task: Task,
    mapped: Mapped,
    strobe: StrobeRows,
}

fn ctx_timings(previous: &Timings, started: Instant, nanos: &AtomicU64, computed: &AtomicU64) -> Timings {
    Timings {
        updated_unix: unix_now(),
        wall_seconds: previous.wall_seconds + started.elapsed().as_secs_f64(),
        task_seconds: previous.task_seconds + nanos.load(Ordering::Relaxed) as f64 * 1e-9,
        tasks_computed: previous.tasks_computed + computed.load(Ordering::Relaxed),
        ..previous.clone()
    }
}

impl Ctx<'_> {
    fn metadata(&self, chunk: serde_json::Value) -> Vec<(String, String)> {
        vec![
            ("gearbif.job".to_string(), self.job_json.clone()),
            ("gearbif.version".to_string(), crate::layout::ENGINE_VERSION.to_string()),
            ("gearbif.chunk".to_string(), chunk.to_string()),
        ]
    }

    fn run_task(&self, id: u64, model: &ModelParams) -> TaskOutput {
        let task = self.tasks.task(id);
        let job = self.tasks.job();
        let spec = RunSpec {
            x0: task.x0,
            v0: task.v0,
            transient: job.run.transient,
            record: job.run.record,
            section_phase: job.run.section_phase,
            escape: job.integrator.escape,
        };
        let mut rows = StrobeRows::default();
        let t0 = Instant::now();
        let mapped = self.prior.map(&task, model, &spec, &self.options, &self.settings, |n, tau, p| {
            // A non-finite point is skipped, never written.
            if tau.is_finite() && p.iter().all(|v| v.is_finite()) {
                rows.push(id, n as u32, tau, p[0], p[1]);
            }
        });
        self.task_nanos.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.computed.fetch_add(1, Ordering::Relaxed);
        self.progress.advance(1);
        TaskOutput { task, mapped, strobe: rows }
    }

    fn run_chunk(&self, c: u64) -> Result<(), SweepError> {
        let range = self.tasks.chunk_range(c);
        let first_point = self.tasks.task(range.start).point;
        let last_point = self.tasks.task(range.end - 1).point;
        // Consecutive tasks share their model point: build each model once per chunk.
        let models: Vec<(ModelParams, Vec<f64>)> = (first_point..=last_point)
            .into_par_iter()
            .map(|p| {
                let values = self.tasks.point_values(p);
                let m = self.tasks.model(p).map_err(|e| {
                    let point: Vec<String> =
                        self.axis_names.iter().zip(&values).map(|(a, v)| format!("{a} = {v}")).collect();
                    SweepError::Refused(format!(
                        "the sweep point {} gives an invalid model: {e}",
                        point.join(", ")
                    ))
                })?;
                Ok((m, values))
            })
            .collect::<Result<_, SweepError>>()?;
        let mut outputs: Vec<TaskOutput> = range
            .clone()
            .into_par_iter()
            .map(|id| {
                let point = self.tasks.task(id).point;
                self.run_task(id, &models[(point - first_point) as usize].0)
            })
            .collect();

        let strobe_rows: u64 = outputs.iter().map(|o| o.strobe.len() as u64).sum();
        let chunk_meta = json!({
            "chunk": c, "first_task": range.start, "tasks": range.end - range.start, "strobe_rows": strobe_rows,
        });
        if self.tasks.job().run.record > 0 {
            let mut sink = ParquetSink::create_with(
                &self.layout.strobe_part(c),
                StrobeRows::schema(),
                &self.metadata(chunk_meta.clone()),
                strobe_encodings,
            )?;
            for o in &mut outputs {
                if !o.strobe.is_empty() {
                    sink.write(&o.strobe.take_batch())?;
                }
            }
            sink.finish()?;
        }
        // Windows and features first: the task rows' final name marks the chunk done.
        if outputs.iter().any(|o| !o.mapped.windows.is_empty()) {
            let mut windows = WindowRows::default();
            for o in &outputs {
                for w in &o.mapped.windows {
                    windows.push(o.task.id, w.index, w.label.as_str(), w.attractor_id, w.ftle);
                }
            }
            let mut sink = ParquetSink::create(
                &self.layout.chunk_windows(c),
                WindowRows::schema(),
                &self.metadata(chunk_meta.clone()),
            )?;
            sink.write(&windows.take_batch())?;
            sink.finish()?;
        }
        let features: Vec<TaskFeatures> = outputs
            .iter()
            .map(|o| TaskFeatures {
                task_id: o.task.id,
                point: o.task.point,
                seed: o.task.seed,
                stopped: o.mapped.stopped.map(|s| s.0),
                orbit_n0: o.mapped.orbit_n0,
                features: o.mapped.features.clone(),
            })
            .collect();
        write_json(&self.layout.chunk_features(c), &features)?;
        let mut rows = TaskRows::new(&self.axis_names);
        for o in &outputs {
            let (t, m) = (&o.task, &o.mapped);
            let regular_fraction = m.jumps.map(|j| j.regular_fraction).or(match m.label {
                Label::Periodic => Some(1.0),
                Label::Chaotic => Some(0.0),
                _ => None,
            });
            rows.push(&TaskRow {
                task_id: t.id,
                seed: t.seed,
                x0: t.x0,
                v0: t.v0,
                realization: t.realization,
                axes: &models[(t.point - first_point) as usize].1,
                status: m.status.as_str(),
                label: m.label.as_str(),
                period: m.period,
                attractor_id: None,
                lyapunov_max: m.lyapunov.map(|l| l[0]),
                lyapunov_min: m.lyapunov.map(|l| l[1]),
                regular_fraction,
                jumps: m.jumps.map_or(0, |j| j.jumps),
                rhs_evals: m.stats.rhs_evals,
                events: m.stats.events,
                periods: m.periods,
                stop_reason: m.stopped.map(|s| s.1.as_str()),
                mean_dwell_regular: m.jumps.and_then(|j| j.mean_dwell_regular),
                mean_dwell_chaotic: m.jumps.and_then(|j| j.mean_dwell_chaotic),
                clamped: m.clamped,
            });
        }
        let mut sink = ParquetSink::create(
            &self.layout.chunk_tasks(c),
            TaskRows::schema(&self.axis_names),
            &self.metadata(chunk_meta),
        )?;
        sink.write(&rows.take_batch())?;
        sink.finish()?;

        let mut live = self.state.lock().expect("no worker panicked holding the state");
        live.done[c as usize] = true;
        if live.last_write.elapsed() >= MANIFEST_INTERVAL {
            live.last_write = Instant::now();
            let timings = ctx_timings(&self.previous, self.started, &self.task_nanos, &self.computed);
            let Live { manifest, done, .. } = &mut *live;
            manifest.timings = timings;
            manifest.set_done(done);
            manifest.write(&self.layout.manifest())?;
        }
        Ok(())
    }
}

/// What assembling the chunks gave.
pub(crate) struct Assembled {
    pub strobe_rows: u64,
    pub status: StatusCounts,
    pub basins: Vec<Basin>,
    pub attractors: u64,
}

/// Writes an atomic JSON file.
fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let tmp = gearbif_store::temporary_path(path);
    let text = serde_json::to_vec(value).expect("plain data serializes");
    std::fs::write(&tmp, text).map_err(SweepError::io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(SweepError::io(path))
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, SweepError> {
    let bytes = std::fs::read(path).map_err(SweepError::io(path))?;
    serde_json::from_slice(&bytes).map_err(|e| SweepError::Corrupt(format!("{}: {e}", path.display())))
}

/// Assembles the job's tables from its chunks, in task order: the attractor catalogue (the
/// prior's attractors first, then each task's, matched or new), `tasks.parquet` with the
/// attractor ids, `attractors.parquet` and `windows.parquet`.
fn assemble(
    layout: &Layout,
    tasks: &TaskList,
    job_json: &str,
    mut catalogue: Catalogue,
) -> Result<Assembled, SweepError> {
    let job = tasks.job();
    let axis_names = job.axis_names();
    let meta = vec![
        ("gearbif.job".to_string(), job_json.to_string()),
        ("gearbif.version".to_string(), crate::layout::ENGINE_VERSION.to_string()),
    ];

    let mut assigned: Vec<Assigned> = Vec::with_capacity(tasks.len() as usize);
    for c in 0..tasks.chunks() {
        let path = layout.chunk_features(c);
        let features: Vec<TaskFeatures> = read_json(&path)?;
        for f in &features {
            if f.task_id != assigned.len() as u64 {
                return Err(SweepError::Corrupt(format!(
                    "{}: task {} out of order",
                    path.display(),
                    f.task_id
                )));
            }
            assigned.push(analysis::assign(&mut catalogue, f));
        }
    }
    analysis::refine(&mut catalogue, tasks);
    let basins = analysis::basins(&catalogue, tasks);

    let schema = TaskRows::schema(&axis_names);
    let id_col = schema.index_of("attractor_id").expect("tasks schema has attractor_id");
    let label_col = schema.index_of("label").expect("tasks schema has label");
    let mut sink = ParquetSink::create(&layout.tasks(), schema.clone(), &meta)?;
    let mut strobe_rows = 0;
    let mut status = StatusCounts::default();
    let mut next_task = 0u64;
    for c in 0..tasks.chunks() {
        let path = layout.chunk_tasks(c);
        let source = ParquetSource::open(&path)?;
        let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
        if source.metadata_value("gearbif.job").as_deref() != Some(job_json) {
            return Err(corrupt("written for a different job"));
        }
        let chunk: serde_json::Value = source
            .metadata_value("gearbif.chunk")
            .and_then(|s| serde_json::from_str(&s).ok())
            .ok_or_else(|| corrupt("no gearbif.chunk metadata"))?;
        strobe_rows +=
            chunk["strobe_rows"].as_u64().ok_or_else(|| corrupt("no strobe_rows in gearbif.chunk"))?;
        let range = tasks.chunk_range(c);
        if source.num_rows() != range.end - range.start {
            return Err(corrupt("wrong number of rows"));
        }
        for batch in source.batches(ASSEMBLY_BATCH)? {
            let batch = batch?;
            let ids = batch
                .column_by_name("task_id")
                .and_then(|a| a.as_any().downcast_ref::<arrow_array::UInt64Array>())
                .ok_or_else(|| corrupt("no task_id column"))?;
            for id in ids.values() {
                if *id != next_task {
                    return Err(corrupt(&format!("task {id} where task {next_task} was expected")));
                }
                next_task += 1;
            }
            let st = batch
                .column_by_name("status")
                .and_then(|a| a.as_any().downcast_ref::<StringArray>())
                .ok_or_else(|| corrupt("no status column"))?;
            for i in 0..st.len() {
                status.add(st.value(i));
            }
            let these = &assigned[ids.value(0) as usize..=ids.value(ids.len() - 1) as usize];
            let mut columns = batch.columns().to_vec();
            columns[id_col] = Arc::new(UInt32Array::from_iter(these.iter().map(|a| a.attractor_id)));
            columns[label_col] =
                Arc::new(StringArray::from_iter_values(these.iter().map(|a| a.label.as_str())));
            let batch = RecordBatch::try_new(schema.clone(), columns)
                .map_err(|e| corrupt(&format!("columns differ from the tasks schema: {e}")))?;
            sink.write(&batch)?;
        }
    }
    sink.finish()?;

    let mut rows = AttractorRows::new(&axis_names);
    for a in &catalogue.attractors {
        let (x, v): (Vec<f64>, Vec<f64>) = if a.orbit.is_empty() {
            a.cells
                .iter()
                .map(|&c| gearbif_analysis::features::cell_centre(c, catalogue.settings.cell))
                .map(|p| (p[0], p[1]))
                .unzip()
        } else {
            a.orbit.iter().map(|p| (p[0], p[1])).unzip()
        };
        let basin = basins.iter().find(|b| b.attractor_id == a.id);
        rows.push(&AttractorRow {
            attractor_id: a.id,
            kind: if a.reference { "reference" } else { "attractor" },
            label: a.label.as_str(),
            period: a.period,
            axes: &tasks.point_values(a.point),
            members: a.members,
            basin_fraction: basin.map(|b| b.fraction),
            basin_stderr: basin.map(|b| b.stderr),
            x: &x,
            v: &v,
            lyapunov_max: a.lyapunov_max,
            multipliers: a.multipliers,
            refined: a.period.map(|_| a.multipliers.is_some()),
        });
    }
    let mut sink = ParquetSink::create(&layout.attractors(), AttractorRows::schema(&axis_names), &meta)?;
    sink.write(&rows.take_batch())?;
    sink.finish()?;

    let mut sink = ParquetSink::create(&layout.windows(), WindowRows::schema(), &meta)?;
    for c in 0..tasks.chunks() {
        let path = layout.chunk_windows(c);
        if !path.is_file() {
            continue;
        }
        for batch in ParquetSource::open(&path)?.batches(ASSEMBLY_BATCH)? {
            sink.write(&batch?)?;
        }
    }
    sink.finish()?;

    Ok(Assembled { strobe_rows, status, basins, attractors: catalogue.attractors.len() as u64 })
}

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
//!
//! A sharded run ([`RunOptions::shard`]) does the same for its own chunks only, keeps its own
//! manifest and assembles nothing; [`merge`] checks the shards and then ends the job through
//! the same `complete` as an unsharded run, so the tables are the same.

use crate::analysis::{self, Assigned, Basin, Prior, TaskFeatures};
use crate::error::SweepError;
use crate::job::Job;
use crate::layout::{Layout, Manifest, RunState, ShardInfo, StatusCounts, Timings, chunk_number, unix_now};
use crate::shard::Shard;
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
    /// Run only this shard's chunks (see [`Shard`]); the tables are left to [`merge`].
    pub shard: Option<Shard>,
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
    /// The shard run, if it was one: `tasks`, `chunks`, `strobe_rows` and `status` are then
    /// the shard's, and there are no basins or attractors (the merge makes those).
    pub shard: Option<Shard>,
}

/// Runs `job` into `opts.out`. See the module docs for the layout and the resume rules.
///
/// With `opts.shard`, only the shard's chunks are run, into their usual files, and the shard's
/// progress goes to its own manifest, `shards/shard-IIII-of-NNNN.json`: `manifest.json` and
/// the assembled tables are left to [`merge`]. The shards of a job can run at once into one
/// directory, since no file is written by two of them.
pub fn run(job: &Job, opts: &RunOptions, progress: &dyn Progress) -> Result<RunSummary, SweepError> {
    let started = Instant::now();
    let threads = match opts.threads {
        Some(0) => return Err(SweepError::Refused("--threads: must be at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let tasks = TaskList::new(job);
    let layout = Layout::new(&opts.out);
    let shard = opts.shard;
    // The chunks of this invocation: the job's, or the shard's.
    let owned: Vec<u64> = match shard {
        Some(s) => s.chunks(tasks.chunks()).collect(),
        None => (0..tasks.chunks()).collect(),
    };
    let chunk_tasks = |c: u64| {
        let r = tasks.chunk_range(c);
        r.end - r.start
    };
    let owned_tasks: u64 = owned.iter().map(|&c| chunk_tasks(c)).sum();
    let manifest_path = shard.map_or_else(|| layout.manifest(), |s| layout.shard_manifest(s));
    let finished = |m: &Manifest| RunSummary {
        out: layout.dir.clone(),
        tasks: m.counts.tasks,
        chunks: owned.len() as u64,
        chunks_skipped: owned.len() as u64,
        tasks_computed: 0,
        strobe_rows: m.counts.strobe_rows.unwrap_or(0),
        status: m.counts.status.clone().unwrap_or_default(),
        wall_seconds: started.elapsed().as_secs_f64(),
        task_seconds: 0.0,
        threads,
        already_complete: true,
        basins: m.basins.clone(),
        attractors: m.counts.attractors.unwrap_or(0),
        shard,
    };

    let existing = match shard {
        None => prepare_dir(job, opts, &layout)?,
        Some(s) => match prepare_shard_dir(job, opts, &layout, s)? {
            ShardStart::Merged(m) => return Ok(RunSummary { chunks: tasks.chunks(), ..finished(&m) }),
            ShardStart::Own(m) => m,
        },
    };

    if let Some(m) = &existing
        && m.state == RunState::Complete
    {
        match shard {
            None => {
                if !layout.tasks().is_file() {
                    return Err(SweepError::Corrupt(format!(
                        "{}: the manifest says complete but tasks.parquet is missing",
                        layout.dir.display()
                    )));
                }
                remove_dir_if_present(&layout.chunk_dir())?;
                return Ok(finished(m));
            }
            // A complete shard whose chunk files are all there has nothing to do; one that
            // lost some (removed by hand) recomputes them below.
            Some(s) => {
                let done = scan_done(&layout, tasks.chunks(), Some(s))?;
                if owned.iter().all(|&c| done[c as usize]) {
                    return Ok(finished(m));
                }
            }
        }
    }

    let mut manifest = existing.unwrap_or_else(|| {
        let mut m = Manifest::new(job, &opts.job_file, tasks.chunks());
        m.timings.started_unix = unix_now();
        m
    });
    manifest.state = RunState::Running;
    manifest.shard = shard.map(|s| ShardInfo { index: s.index, count: s.count, chunks: owned.len() as u64 });
    manifest.counts.tasks = owned_tasks;
    manifest.timings.invocations += 1;
    manifest.timings.threads = threads;
    manifest.timings.updated_unix = unix_now();
    let previous = manifest.timings.clone();
    manifest.write(&manifest_path)?;

    for d in [layout.strobe_dir(), layout.chunk_dir()] {
        std::fs::create_dir_all(&d).map_err(SweepError::io(&d))?;
    }
    match shard {
        None => {
            for d in [layout.dir.clone(), layout.strobe_dir(), layout.chunk_dir()] {
                remove_partials(&d)?;
            }
        }
        // Only its own: the other shards may be writing theirs right now.
        Some(_) => remove_own_partials(&layout, &owned, &manifest_path)?,
    }
    let done = scan_done(&layout, tasks.chunks(), shard)?;
    manifest.set_done(&done);
    manifest.write(&manifest_path)?;

    let todo: Vec<u64> = owned.iter().copied().filter(|&c| !done[c as usize]).collect();
    let skipped = (owned.len() - todo.len()) as u64;
    let done_tasks: u64 = owned.iter().filter(|&&c| done[c as usize]).map(|&c| chunk_tasks(c)).sum();
    progress.begin(owned_tasks, done_tasks);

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
        manifest_path: &manifest_path,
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

    let mut live = ctx.state.into_inner().expect("no worker panicked holding the state");
    let timings = || ctx_timings(&ctx.previous, started, &ctx.task_nanos, &ctx.computed);
    let (strobe_rows, status, basins, attractors) = match shard {
        None => {
            let a = complete(&layout, &tasks, &ctx.job_json, &ctx.prior, &mut live.manifest, timings)?;
            (a.strobe_rows, a.status, a.basins, a.attractors)
        }
        Some(_) => {
            // The shard's chunks, checked and counted; the tables are the merge's to write.
            let (strobe_rows, status) = count_chunks(&layout, &tasks, &owned, &ctx.job_json)?;
            let m = &mut live.manifest;
            m.state = RunState::Complete;
            m.counts.strobe_rows = Some(strobe_rows);
            m.counts.status = Some(status.clone());
            m.timings = timings();
            m.set_done(&live.done);
            m.write(&manifest_path)?;
            (strobe_rows, status, Vec::new(), 0)
        }
    };

    Ok(RunSummary {
        out: layout.dir.clone(),
        tasks: owned_tasks,
        chunks: owned.len() as u64,
        chunks_skipped: skipped,
        tasks_computed: ctx.computed.load(Ordering::Relaxed),
        strobe_rows,
        status,
        wall_seconds: started.elapsed().as_secs_f64(),
        task_seconds: ctx.task_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
        threads,
        already_complete: false,
        basins,
        attractors,
        shard,
    })
}

/// The end of a job, sharded or not, once every chunk is done: assembles the tables from the
/// chunks' files ([`assemble`], from the prior's catalogue), writes `manifest` complete to
/// `manifest.json` with `timings()`, and removes `chunks/` (and `strobe/` when nothing is
/// recorded). The end of an unsharded run and [`merge`] both call it, so a merged job's tables
/// are those of a single run.
fn complete(
    layout: &Layout,
    tasks: &TaskList,
    job_json: &str,
    prior: &Prior,
    manifest: &mut Manifest,
    timings: impl FnOnce() -> Timings,
) -> Result<Assembled, SweepError> {
    let assembled = assemble(layout, tasks, job_json, prior.catalogue.clone())?;
    manifest.state = RunState::Complete;
    manifest.counts.tasks = tasks.len();
    manifest.counts.strobe_rows = Some(assembled.strobe_rows);
    manifest.counts.status = Some(assembled.status.clone());
    manifest.counts.attractors = Some(assembled.attractors);
    manifest.basins = assembled.basins.clone();
    manifest.timings = timings();
    manifest.set_done(&vec![true; tasks.chunks() as usize]);
    manifest.write(&layout.manifest())?;
    remove_dir_if_present(&layout.chunk_dir())?;
    if tasks.job().run.record == 0 {
        remove_dir_if_present(&layout.strobe_dir())?;
    }
    Ok(assembled)
}

/// The refusal to touch a directory that holds a run of another job.
fn different_job(dir: &Path, theirs: &Manifest, job: &Job, opts: &RunOptions) -> SweepError {
    let their_name = theirs.job.get("name").and_then(|n| n.as_str()).unwrap_or("?");
    let what = if opts.resume { "cannot resume" } else { "refusing to write" };
    SweepError::Refused(format!(
        "{what}: {} holds a run of a different job ('{their_name}' from {}, fingerprint {}), not of {} ('{}', fingerprint {}); the normalised jobs differ. Choose another --out, or remove the directory to start over",
        dir.display(),
        theirs.job_file,
        theirs.fingerprint,
        opts.job_file.display(),
        job.name,
        job.fingerprint(),
    ))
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
        if layout.shard_dir().is_dir() {
            let count = std::fs::read_dir(layout.shard_dir())
                .map_err(SweepError::io(layout.shard_dir()))?
                .find_map(|e| Shard::from_file_name(&e.ok()?.file_name().to_string_lossy()))
                .map_or("N".to_string(), |s| s.count.to_string());
            return Err(SweepError::Refused(format!(
                "{}: holds the shards of a sharded run (shards/) and no manifest.json; run its shards with --shard I/{count}, then `gearbif merge {}`, or choose another --out",
                dir.display(),
                dir.display()
            )));
        }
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
    if m.fingerprint != job.fingerprint() {
        return Err(different_job(dir, &m, job, opts));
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

/// Where a shard starts.
enum ShardStart {
    /// The job is merged already: nothing to do.
    Merged(Manifest),
    /// The shard's own manifest, if it has one.
    Own(Option<Manifest>),
}

/// Entries a sharded run's directory may hold besides `shards/`: other shards' files, and the
/// tables of a merge that was cut off before it wrote `manifest.json`.
const SHARDED_ENTRIES: [&str; 6] =
    ["shards", "strobe", "chunks", "tasks.parquet", "attractors.parquet", "windows.parquet"];

/// [`prepare_dir`] for shard `shard`: the directory may hold the other shards of the same job
/// and split (they may be running), but no unsharded run, no other job, no other split.
fn prepare_shard_dir(
    job: &Job,
    opts: &RunOptions,
    layout: &Layout,
    shard: Shard,
) -> Result<ShardStart, SweepError> {
    let dir = &layout.dir;
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Refused(format!("--out {}: exists and is not a directory", dir.display())));
    }
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let fingerprint = job.fingerprint();
    if let Some(m) = Manifest::read(&layout.manifest())? {
        if m.fingerprint != fingerprint {
            return Err(different_job(dir, &m, job, opts));
        }
        let of = match m.shards {
            Some(n) => format!("merged from {n} shards"),
            None => "of an unsharded run".to_string(),
        };
        return match m.state {
            RunState::Complete if opts.resume => Ok(ShardStart::Merged(m)),
            RunState::Complete => Err(SweepError::Refused(format!(
                "{} already holds the complete output of this job ({of}); pass --resume to keep it, or choose another --out",
                dir.display()
            ))),
            RunState::Running => Err(SweepError::Refused(format!(
                "{} holds an unfinished unsharded run of this job ({} of {} chunks done at its last update); finish it without --shard (`gearbif run {} --out {} --resume`), or choose another --out",
                dir.display(),
                m.chunks.done,
                m.chunks.total,
                opts.job_file.display(),
                dir.display()
            ))),
        };
    }
    // Shards create shards/ before anything else, so a directory with gearbif files but no
    // shards/ is not a sharded run's.
    let mut foreign = None;
    let mut any = false;
    for entry in std::fs::read_dir(dir).map_err(SweepError::io(dir))? {
        let name = entry.map_err(SweepError::io(dir))?.file_name().to_string_lossy().into_owned();
        if name.ends_with(".partial") {
            continue;
        }
        any = true;
        if !SHARDED_ENTRIES.contains(&name.as_str()) {
            foreign.get_or_insert(name);
        }
    }
    if foreign.is_some() || (any && !layout.shard_dir().is_dir()) {
        return Err(SweepError::Refused(format!(
            "{}: the directory is not empty and holds neither a gearbif manifest.json nor shards/{}; refusing to write into it (choose another --out)",
            dir.display(),
            foreign.map_or(String::new(), |f| format!(" (it holds {f})"))
        )));
    }
    let shard_dir = layout.shard_dir();
    std::fs::create_dir_all(&shard_dir).map_err(SweepError::io(&shard_dir))?;
    for entry in std::fs::read_dir(&shard_dir).map_err(SweepError::io(&shard_dir))? {
        let entry = entry.map_err(SweepError::io(&shard_dir))?;
        let Some(other) = Shard::from_file_name(&entry.file_name().to_string_lossy()) else { continue };
        if other.count != shard.count {
            return Err(SweepError::Refused(format!(
                "--shard {shard}: {} holds shards of a split into {} ({}); the shards of one directory split the job the same way: use --shard I/{}, or choose another --out",
                dir.display(),
                other.count,
                entry.path().display(),
                other.count
            )));
        }
        if other != shard
            && let Some(m) = Manifest::read(&entry.path())?
            && m.fingerprint != fingerprint
        {
            return Err(different_job(dir, &m, job, opts));
        }
    }
    let own = Manifest::read(&layout.shard_manifest(shard))?;
    if let Some(m) = &own {
        if m.fingerprint != fingerprint {
            return Err(different_job(dir, m, job, opts));
        }
        if !opts.resume {
            let state = match m.state {
                RunState::Complete => "complete".to_string(),
                RunState::Running => format!(
                    "unfinished, {} of its {} chunks done at its last update",
                    m.chunks.done,
                    m.shard.map_or(0, |s| s.chunks)
                ),
            };
            return Err(SweepError::Refused(format!(
                "{} already holds shard {shard} of this job ({state}); pass --resume to finish or keep it, or choose another --out",
                dir.display()
            )));
        }
    }
    Ok(ShardStart::Own(own))
}

/// Removes the `.partial` files of a shard's own chunks and manifest, and no other.
fn remove_own_partials(layout: &Layout, owned: &[u64], manifest: &Path) -> Result<(), SweepError> {
    let mut paths = vec![gearbif_store::temporary_path(manifest)];
    for &c in owned {
        for p in
            [layout.strobe_part(c), layout.chunk_tasks(c), layout.chunk_features(c), layout.chunk_windows(c)]
        {
            paths.push(gearbif_store::temporary_path(&p));
        }
    }
    for p in paths {
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(SweepError::io(&p)(e)),
            _ => {}
        }
    }
    Ok(())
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

/// Which chunks are done: those whose `chunks/tasks-*.parquet` exists (and, for a shard, that
/// it owns).
fn scan_done(layout: &Layout, chunks: u64, shard: Option<Shard>) -> Result<Vec<bool>, SweepError> {
    let mut done = vec![false; chunks as usize];
    let dir = layout.chunk_dir();
    for entry in std::fs::read_dir(&dir).map_err(SweepError::io(&dir))? {
        let entry = entry.map_err(SweepError::io(&dir))?;
        if let Some(c) = chunk_number(&entry.file_name().to_string_lossy(), "tasks")
            && c < chunks
            && shard.is_none_or(|s| s.owns(c))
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
    /// `manifest.json`, or the shard's manifest.
    manifest_path: &'a Path,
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
                    windows.push(o.task.id, w.index, w.kind.as_str(), w.attractor_id, w.ftle);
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
            // Without windows (the ideal gear) the label says it; with windows but none
            // complete, nothing does.
            let regular_fraction = match m.jumps {
                Some(j) => j.regular_fraction,
                None => match m.label {
                    Label::Periodic => Some(1.0),
                    Label::Chaotic => Some(0.0),
                    _ => None,
                },
            };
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
            manifest.write(self.manifest_path)?;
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

/// Opens chunk `c`'s task rows, checks that they were written for this job and hold the
/// chunk's tasks, and returns them with the chunk's strobe row count.
fn open_chunk(
    path: &Path,
    tasks: &TaskList,
    c: u64,
    job_json: &str,
) -> Result<(ParquetSource, u64), SweepError> {
    let source = ParquetSource::open(path)?;
    let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
    if source.metadata_value("gearbif.job").as_deref() != Some(job_json) {
        return Err(corrupt("written for a different job"));
    }
    let chunk: serde_json::Value = source
        .metadata_value("gearbif.chunk")
        .and_then(|s| serde_json::from_str(&s).ok())
        .ok_or_else(|| corrupt("no gearbif.chunk metadata"))?;
    if chunk["chunk"].as_u64() != Some(c) {
        return Err(corrupt(&format!("holds chunk {} where chunk {c} was expected", chunk["chunk"])));
    }
    let strobe_rows =
        chunk["strobe_rows"].as_u64().ok_or_else(|| corrupt("no strobe_rows in gearbif.chunk"))?;
    let range = tasks.chunk_range(c);
    if source.num_rows() != range.end - range.start {
        return Err(corrupt("wrong number of rows"));
    }
    Ok((source, strobe_rows))
}

/// The strobe rows and statuses of `chunks`, each checked by [`open_chunk`]: a shard's counts.
fn count_chunks(
    layout: &Layout,
    tasks: &TaskList,
    chunks: &[u64],
    job_json: &str,
) -> Result<(u64, StatusCounts), SweepError> {
    let (mut strobe_rows, mut status) = (0, StatusCounts::default());
    for &c in chunks {
        let path = layout.chunk_tasks(c);
        let (source, rows) = open_chunk(&path, tasks, c, job_json)?;
        strobe_rows += rows;
        for batch in source.batches(ASSEMBLY_BATCH)? {
            let batch = batch?;
            let st = batch
                .column_by_name("status")
                .and_then(|a| a.as_any().downcast_ref::<StringArray>())
                .ok_or_else(|| SweepError::Corrupt(format!("{}: no status column", path.display())))?;
            for i in 0..st.len() {
                status.add(st.value(i));
            }
        }
    }
    Ok((strobe_rows, status))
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
        let (source, rows) = open_chunk(&path, tasks, c, job_json)?;
        let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
        strobe_rows += rows;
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

/// What `merge` is asked to do.
#[derive(Debug, Clone)]
pub struct MergeOptions {
    /// The directory the shards ran into.
    pub dir: PathBuf,
    /// Worker threads for the catalogue; `None` uses every core.
    pub threads: Option<usize>,
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeSummary {
    pub out: PathBuf,
    /// The job's name.
    pub name: String,
    /// How many shards were merged (0 when `already_complete` and it was no sharded run).
    pub shards: u64,
    pub tasks: u64,
    pub chunks: u64,
    pub strobe_rows: u64,
    pub status: StatusCounts,
    pub attractors: u64,
    pub basins: Vec<Basin>,
    /// Wall-clock seconds of the merge.
    pub wall_seconds: f64,
    /// `manifest.json` was complete already; nothing was done.
    pub already_complete: bool,
}

/// One shard's manifest, found in `shards/`.
struct Found {
    shard: Shard,
    path: PathBuf,
    manifest: Manifest,
}

/// `0/3, 2/3`.
fn shard_list<'a>(shards: impl IntoIterator<Item = &'a Found>) -> String {
    shards.into_iter().map(|f| f.shard.to_string()).collect::<Vec<_>>().join(", ")
}

/// Reads `shards/`: every shard manifest, each consistent with its name, sorted by index.
fn read_shards(layout: &Layout) -> Result<Vec<Found>, SweepError> {
    let dir = layout.shard_dir();
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(SweepError::io(&dir)(e)),
    };
    let mut found: Vec<Found> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(SweepError::io(&dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if name.ends_with(".partial") {
            continue;
        }
        let Some(shard) = Shard::from_file_name(&name) else {
            return Err(SweepError::Refused(format!(
                "{}: not a shard manifest (they are named shard-IIII-of-NNNN.json); remove it and merge again",
                path.display()
            )));
        };
        let manifest = Manifest::read(&path)?
            .ok_or_else(|| SweepError::Refused(format!("{}: removed while being read", path.display())))?;
        match manifest.shard {
            Some(info) if (info.index, info.count) == (shard.index, shard.count) => {}
            other => {
                let holds =
                    other.map_or("no shard at all".to_string(), |i| format!("shard {}/{}", i.index, i.count));
                return Err(SweepError::Refused(format!(
                    "{}: inconsistent: its name says shard {shard} but it holds {holds}; remove it, rerun that shard with --resume, and merge again",
                    path.display()
                )));
            }
        }
        if let Some(twin) = found.iter().find(|f| f.shard == shard) {
            return Err(SweepError::Refused(format!(
                "shard {shard} is there twice, as {} and {}; remove one and merge again",
                twin.path.display(),
                path.display()
            )));
        }
        found.push(Found { shard, path, manifest });
    }
    found.sort_by_key(|f| f.shard.index);
    Ok(found)
}

/// Joins the shards of a job in `opts.dir` into the tables and `manifest.json` of a single run
/// of that job, identical to them. Refused (the user's to fix) when a shard is missing or
/// unfinished, when the shards are of different jobs, splits or builds, or when a chunk's files
/// are missing. Done through `complete`, as the end of an unsharded run is. A directory that
/// is complete already is left as it is.
pub fn merge(opts: &MergeOptions) -> Result<MergeSummary, SweepError> {
    let started = Instant::now();
    let layout = Layout::new(&opts.dir);
    let dir = &layout.dir;
    if !dir.is_dir() {
        return Err(SweepError::Refused(format!("{}: no such directory", dir.display())));
    }
    let show = dir.display();
    let found = read_shards(&layout)?;
    if let Some(m) = Manifest::read(&layout.manifest())? {
        let name = m.job.get("name").and_then(|n| n.as_str()).unwrap_or("?").to_string();
        if m.state == RunState::Running {
            return Err(SweepError::Refused(format!(
                "{show} holds an unfinished unsharded run of '{name}' ({} of {} chunks done), not shards: there is nothing to merge; finish it with `gearbif run {} --out {show} --resume`",
                m.chunks.done, m.chunks.total, m.job_file
            )));
        }
        return Ok(MergeSummary {
            out: dir.clone(),
            name,
            shards: m.shards.unwrap_or(0),
            tasks: m.counts.tasks,
            chunks: m.chunks.total,
            strobe_rows: m.counts.strobe_rows.unwrap_or(0),
            status: m.counts.status.clone().unwrap_or_default(),
            attractors: m.counts.attractors.unwrap_or(0),
            basins: m.basins.clone(),
            wall_seconds: started.elapsed().as_secs_f64(),
            already_complete: true,
        });
    }
    if found.is_empty() {
        return Err(SweepError::Refused(format!(
            "{show}: no shards to merge (no {show}/shards/shard-IIII-of-NNNN.json); run every shard first, `gearbif run JOB.toml --shard I/N --out {show}` for I = 0 … N-1"
        )));
    }

    // One split, one job, one build.
    let first = &found[0];
    let count = first.shard.count;
    if let Some(other) = found.iter().find(|f| f.shard.count != count) {
        let (a, b): (Vec<&Found>, Vec<&Found>) = found.iter().partition(|f| f.shard.count == count);
        return Err(SweepError::Refused(format!(
            "{show} holds shards of two splits of the job: {} (of {count}) and {} (of {}); a job is merged from one split: remove the shards of the other from {show}/shards/ and merge again",
            shard_list(a),
            shard_list(b),
            other.shard.count
        )));
    }
    let job_of = |m: &Manifest| {
        let name = m.job.get("name").and_then(|n| n.as_str()).unwrap_or("?");
        format!("'{name}' (fingerprint {}, from {})", m.fingerprint, m.job_file)
    };
    if found.iter().any(|f| f.manifest.fingerprint != first.manifest.fingerprint) {
        let mut jobs: Vec<(String, Vec<&Found>)> = Vec::new();
        for f in &found {
            match jobs.iter_mut().find(|(fp, _)| *fp == f.manifest.fingerprint) {
                Some((_, v)) => v.push(f),
                None => jobs.push((f.manifest.fingerprint.clone(), vec![f])),
            }
        }
        let list: Vec<String> = jobs
            .iter()
            .map(|(_, v)| format!("shards {} of {}", shard_list(v.iter().copied()), job_of(&v[0].manifest)))
            .collect();
        return Err(SweepError::Refused(format!(
            "{show} holds shards of different jobs: {}; the shards of one directory must come from one job: remove the others and rerun those shards with the right job",
            list.join("; ")
        )));
    }
    let build = |e: &crate::layout::Engine| format!("{} {} (commit {})", e.name, e.version, e.git_commit);
    let same_build = |a: &crate::layout::Engine, b: &crate::layout::Engine| {
        (&a.version, &a.git_commit) == (&b.version, &b.git_commit)
    };
    if let Some(other) = found.iter().find(|f| !same_build(&f.manifest.engine, &first.manifest.engine)) {
        return Err(SweepError::Refused(format!(
            "the shards were computed by different builds: shard {} by {}, shard {} by {}; rerun the odd ones with the build that ran the others, so that the tables are those of a single run",
            first.shard,
            build(&first.manifest.engine),
            other.shard,
            build(&other.manifest.engine)
        )));
    }
    let this = crate::layout::Engine::this();
    if !same_build(&first.manifest.engine, &this) {
        return Err(SweepError::Refused(format!(
            "the shards were computed by {}, but this is {}: merge with the build that ran the shards, so that the tables are those of a single run",
            build(&first.manifest.engine),
            build(&this)
        )));
    }

    // Every shard, finished.
    let job_file = &first.manifest.job_file;
    let missing: Vec<u64> = (0..count).filter(|i| !found.iter().any(|f| f.shard.index == *i)).collect();
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().map(|i| format!("{i}/{count}")).collect();
        let example = missing[0];
        return Err(SweepError::Refused(format!(
            "{show}: missing {} of the {count} shards: {} (no {}); run them (`gearbif run {job_file} --shard {example}/{count} --out {show} --resume`, …) and merge again",
            missing.len(),
            list.join(", "),
            layout.shard_manifest(Shard { index: example, count }).display()
        )));
    }
    let unfinished: Vec<&Found> = found.iter().filter(|f| f.manifest.state != RunState::Complete).collect();
    if !unfinished.is_empty() {
        let list: Vec<String> = unfinished
            .iter()
            .map(|f| {
                let info = f.manifest.shard.expect("checked by read_shards");
                format!(
                    "{} ({} of {} chunks done at its last update)",
                    f.shard, f.manifest.chunks.done, info.chunks
                )
            })
            .collect();
        return Err(SweepError::Refused(format!(
            "{show}: {} of the {count} shards not finished: {}; wait for them, or finish them (`gearbif run {job_file} --shard {} --out {show} --resume`, …), and merge again",
            unfinished.len(),
            list.join(", "),
            unfinished[0].shard
        )));
    }

    // The job, as the shards ran it.
    let job: Job = serde_json::from_value(first.manifest.job.clone()).map_err(|e| {
        SweepError::Corrupt(format!("{}: its job does not read back: {e}", first.path.display()))
    })?;
    if job.fingerprint() != first.manifest.fingerprint {
        return Err(SweepError::Corrupt(format!(
            "{}: its job reads back with fingerprint {}, not {}",
            first.path.display(),
            job.fingerprint(),
            first.manifest.fingerprint
        )));
    }
    let tasks = TaskList::new(&job);
    for f in &found {
        let chunks = f.shard.chunks(tasks.chunks()).count() as u64;
        let info = f.manifest.shard.expect("checked by read_shards");
        if f.manifest.chunks.total != tasks.chunks()
            || info.chunks != chunks
            || f.manifest.chunks.done != chunks
        {
            return Err(SweepError::Corrupt(format!(
                "{}: says {} of {} chunks done of the job's {}, where shard {} has {chunks} of {}",
                f.path.display(),
                f.manifest.chunks.done,
                info.chunks,
                f.manifest.chunks.total,
                f.shard,
                tasks.chunks()
            )));
        }
    }
    let shard_tasks: u64 = found.iter().map(|f| f.manifest.counts.tasks).sum();
    if shard_tasks != tasks.len() {
        return Err(SweepError::Corrupt(format!(
            "{show}: the shards' manifests count {shard_tasks} tasks, the job has {}",
            tasks.len()
        )));
    }
    // Every chunk's files.
    for f in &found {
        let lost: Vec<u64> = f
            .shard
            .chunks(tasks.chunks())
            .filter(|&c| {
                !layout.chunk_tasks(c).is_file()
                    || !layout.chunk_features(c).is_file()
                    || (job.run.record > 0 && !layout.strobe_part(c).is_file())
            })
            .collect();
        if let Some(&c) = lost.first() {
            return Err(SweepError::Refused(format!(
                "{show}: shard {} says it is complete, but the files of its chunk{} {} are missing (such as {}); rerun it (`gearbif run {job_file} --shard {} --out {show} --resume` recomputes them) and merge again",
                f.shard,
                if lost.len() > 1 { "s" } else { "" },
                lost.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "),
                layout.chunk_tasks(c).display(),
                f.shard
            )));
        }
    }

    let threads = match opts.threads {
        Some(0) => return Err(SweepError::Refused("--threads: must be at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("gearbif-merge-{i}"))
        .build()
        .map_err(|e| SweepError::Corrupt(format!("cannot start {threads} worker threads: {e}")))?;
    let options = Options::with_tolerances(job.integrator.rtol, job.integrator.atol);
    let prior = pool.install(|| analysis::prior(&tasks, &options))?;
    let mut manifest = Manifest::new(&job, Path::new(job_file), tasks.chunks());
    manifest.shards = Some(count);
    let timings = || {
        let all: Vec<&Timings> = found.iter().map(|f| &f.manifest.timings).collect();
        Timings {
            started_unix: all.iter().map(|t| t.started_unix).fold(f64::INFINITY, f64::min),
            updated_unix: unix_now(),
            wall_seconds: all.iter().map(|t| t.wall_seconds).sum::<f64>() + started.elapsed().as_secs_f64(),
            task_seconds: all.iter().map(|t| t.task_seconds).sum(),
            tasks_computed: all.iter().map(|t| t.tasks_computed).sum(),
            invocations: all.iter().map(|t| t.invocations).sum(),
            threads: all.iter().map(|t| t.threads).max().unwrap_or(0),
        }
    };
    let assembled =
        pool.install(|| complete(&layout, &tasks, &job.to_json(), &prior, &mut manifest, timings))?;
    Ok(MergeSummary {
        out: dir.clone(),
        name: job.name.clone(),
        shards: count,
        tasks: tasks.len(),
        chunks: tasks.chunks(),
        strobe_rows: assembled.strobe_rows,
        status: assembled.status,
        attractors: assembled.attractors,
        basins: assembled.basins,
        wall_seconds: started.elapsed().as_secs_f64(),
        already_complete: false,
    })
}

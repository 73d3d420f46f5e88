//! The parallel runner: a job becomes a [`plan`] of chunks, the [`execute`] queue runs them on
//! a local rayon pool and streams each chunk to its own Parquet files as it finishes, the
//! directory's [`state`] says what is done (resume after a kill at any moment), and
//! [`assemble`] makes the final tables when every chunk is done. [`merge()`] ends a sharded job.
//!
//! When every chunk is done, `tasks.parquet` is assembled from the chunks' task rows in chunk
//! order, the manifest is marked complete, and the per-chunk task rows are removed. Nothing
//! depends on the thread count or on the order in which chunks finish: a chunk's files are a
//! function of the job and the chunk index alone.
//!
//! A sharded run ([`RunOptions::shard`]) does the same for its own chunks only, keeps its own
//! manifest and assembles nothing; [`merge()`] checks the shards and then ends the job through
//! the same `complete` as an unsharded run, so the tables are the same.

pub mod assemble;
mod chunk_features;
pub mod execute;
pub mod merge;
mod physical;
pub mod plan;
mod signals;
pub mod state;

pub use execute::{THREADS_PER_CORE, ThreadCount, thread_count};
pub use merge::{MergeOptions, MergeSummary, merge, merge_with};

use crate::analysis::{self, Basin};
use crate::error::SweepError;
use crate::job::Job;
use crate::layout::{Layout, Manifest, RunState, ShardInfo, StatusCounts, unix_now};
use crate::shard::Shard;
use crate::tasks::TaskList;
use assemble::{complete, count_chunks};
use execute::{Executor, Live, Outcome, worker_pool};
use plan::Plan;
use state::{
    ShardStart, check_engine, prepare_dir, prepare_shard_dir, recheck_done, remove_dir_if_present,
    remove_own_partials, remove_partials, scan_done,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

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
    /// Run only this shard's chunks (see [`Shard`]); the tables are left to [`merge()`].
    pub shard: Option<Shard>,
    /// Resume a run that another build (engine version or git commit) started, instead of
    /// refusing to; both builds are then recorded in the manifest.
    pub allow_engine_change: bool,
    /// Set (by a signal handler, say) to stop: no new task starts, the chunks in flight are
    /// finished if their tasks are, or dropped, and the run ends with
    /// [`SweepError::Interrupted`], every finished chunk kept for `--resume`.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Hears how a run advances. Called from worker threads.
pub trait Progress: Sync {
    /// The run starts with `done` of `total` tasks already done (by an earlier invocation).
    fn begin(&self, _total: u64, _done: u64) {}
    /// `tasks` more tasks are done.
    fn advance(&self, _tasks: u64) {}
    /// A word for the user about how the run goes (a capped `--threads`, a damaged chunk
    /// recomputed), one line.
    fn note(&self, _line: &str) {}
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
/// the assembled tables are left to [`merge()`]. The shards of a job can run at once into one
/// directory, since no file is written by two of them.
pub fn run(job: &Job, opts: &RunOptions, progress: &dyn Progress) -> Result<RunSummary, SweepError> {
    let started = Instant::now();
    let tasks = TaskList::new(job);
    let layout = Layout::new(&opts.out);
    let shard = opts.shard;
    // The chunks of this invocation: the job's, or the shard's.
    let plan = Plan::new(&tasks, shard);
    let owned = plan.owned();
    let owned_tasks = plan.owned_tasks();
    let (pool, count) = worker_pool(opts.threads, owned_tasks, "worker")?;
    if let Some(note) = &count.note {
        progress.note(note);
    }
    let threads = count.threads;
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

    // The lock is held until the run returns.
    let (_lock, existing) = match shard {
        None => prepare_dir(job, opts, &layout)?,
        Some(s) => match prepare_shard_dir(job, opts, &layout, s)? {
            ShardStart::Merged(m) => return Ok(RunSummary { chunks: tasks.chunks(), ..finished(&m) }),
            ShardStart::Own(lock, m) => (lock, m),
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
            // A damaged one is recomputed below.
            Some(s) => {
                let mut done = scan_done(&layout, tasks.chunks(), Some(s))?;
                if owned.iter().all(|&c| done[c as usize])
                    && recheck_done(&layout, &tasks, owned, &mut done, &job.to_json(), progress)?.is_empty()
                {
                    return Ok(finished(m));
                }
            }
        }
    }

    // There is work to do: with this build only, unless told otherwise.
    if let Some(m) = &existing {
        check_engine(&layout, m, opts)?;
    }
    let mut manifest = existing.unwrap_or_else(|| {
        let mut m = Manifest::new(job, &opts.job_file, tasks.chunks());
        m.timings.started_unix = unix_now();
        m
    });
    manifest.adopt_this_engine();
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
        Some(_) => remove_own_partials(&layout, owned, &manifest_path)?,
    }
    let mut done = scan_done(&layout, tasks.chunks(), shard)?;
    // Read back as assembly (or the merge) will read them: a damaged chunk is named and redone.
    recheck_done(&layout, &tasks, owned, &mut done, &job.to_json(), progress)?;
    manifest.set_done(&done);
    manifest.write(&manifest_path)?;

    let todo: Vec<u64> = owned.iter().copied().filter(|&c| !done[c as usize]).collect();
    let skipped = (owned.len() - todo.len()) as u64;
    let done_tasks: u64 = owned.iter().filter(|&&c| done[c as usize]).map(|&c| plan.chunk_len(c)).sum();
    progress.begin(owned_tasks, done_tasks);

    let options = job.integrator.integrator();
    let prior = pool.install(|| analysis::prior(&tasks, &options))?;
    let ctx = Executor {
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
        stop: opts.stop.clone(),
    };
    let outcome = ctx.execute(&pool, &plan, &todo)?;

    let mut guard = ctx.state.lock().expect("no worker panicked holding the state");
    let live = &mut *guard;
    let timings = || ctx.timings();
    if outcome == Outcome::Stopped {
        live.manifest.timings = timings();
        live.manifest.set_done(&live.done);
        live.manifest.write(&manifest_path)?;
        let done = owned.iter().filter(|&&c| live.done[c as usize]).count() as u64;
        return Err(SweepError::Interrupted { done, total: owned.len() as u64 });
    }
    let (strobe_rows, status, basins, attractors) = match shard {
        None => {
            let a = complete(&layout, &tasks, &ctx.job_json, &ctx.prior, &mut live.manifest, timings)?;
            (a.strobe_rows, a.status, a.basins, a.attractors)
        }
        Some(_) => {
            // The shard's chunks, checked and counted; the tables are the merge's to write.
            let (strobe_rows, status) = count_chunks(&layout, &tasks, owned, &ctx.job_json)?;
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

//! The executor: runs the chunks of a [`Plan`] on a rayon pool and writes each chunk's files.
//!
//! Chunks run in parallel and so do the chains inside a chunk (rayon's work stealing balances
//! both). A chunk's results are collected in task order, then written: first its strobe part,
//! then its windows and features, then its task rows; the task rows' appearance under their
//! final name marks the chunk done. Nothing here depends on the thread count or on the order in
//! which chunks finish, and nothing here knows why a chunk exists: that is the plan's.

use super::Progress;
use super::physical;
use super::plan::{ChunkPlan, Plan};
use crate::analysis::{Prior, TaskFeatures};
use crate::error::SweepError;
use crate::layout::{Layout, Manifest, Timings, unix_now};
use crate::tasks::{Task, TaskList};
use gearbif_analysis::{Clock, Label, Mapped, MapperSettings};
use gearbif_model::{Integrator, ModelParams, RunSpec};
use gearbif_store::{ParquetSink, StrobeRows, TaskRow, TaskRows, TaskStart, WindowRows, strobe_encodings};
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How often, at most, the manifest is rewritten while a run goes on.
const MANIFEST_INTERVAL: Duration = Duration::from_secs(5);

/// Threads per core a pool is given at most: more only contend for the cores.
pub const THREADS_PER_CORE: usize = 4;

/// How many workers a pool gets, and the word to say when that is fewer than were asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ThreadCount {
    pub threads: usize,
    /// Why `--threads` was capped, as one line for stderr (`None` when it was not).
    pub note: Option<String>,
}

/// The workers for `work` tasks: every core when `requested` is `None`, else `requested` capped
/// at the tasks (a task never runs on two threads) and at [`THREADS_PER_CORE`] per core (more
/// start thousands of threads that only contend, issue #32: 100,000 asked for on two tasks held a
/// machine for minutes). 0 is refused.
pub fn thread_count(requested: Option<usize>, work: u64) -> Result<ThreadCount, SweepError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let n = match requested {
        Some(0) => return Err(SweepError::Refused("--threads: must be at least 1".into())),
        Some(n) => n,
        None => return Ok(ThreadCount { threads: cores, note: None }),
    };
    let by_work = usize::try_from(work).unwrap_or(usize::MAX).max(1);
    let by_cores = cores.saturating_mul(THREADS_PER_CORE);
    let threads = n.min(by_work).min(by_cores);
    let note = (threads < n).then(|| {
        let why = if threads == by_work {
            format!("the job has {work} task{} to run", if work == 1 { "" } else { "s" })
        } else {
            format!("{THREADS_PER_CORE} per core on {cores} core{}", if cores == 1 { "" } else { "s" })
        };
        format!("--threads {n}: using {threads} ({why}); more would only wait")
    });
    Ok(ThreadCount { threads, note })
}

/// A pool of workers named `gearbif-{role}-i` for `work` tasks ([`thread_count`]), its size and
/// the word to say if `threads` was capped.
pub(crate) fn worker_pool(
    threads: Option<usize>,
    work: u64,
    role: &str,
) -> Result<(rayon::ThreadPool, ThreadCount), SweepError> {
    let count = thread_count(threads, work)?;
    let threads = count.threads;
    let role = role.to_string();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(move |i| format!("gearbif-{role}-{i}"))
        .build()
        .map_err(|source| SweepError::Threads { threads, source })?;
    Ok((pool, count))
}

/// What the workers share.
pub(super) struct Executor<'a> {
    pub tasks: &'a TaskList,
    pub layout: &'a Layout,
    /// `manifest.json`, or the shard's manifest.
    pub manifest_path: &'a Path,
    pub job_json: String,
    pub axis_names: Vec<String>,
    pub options: Integrator,
    pub settings: MapperSettings,
    pub prior: Prior,
    pub progress: &'a dyn Progress,
    pub task_nanos: AtomicU64,
    pub computed: AtomicU64,
    pub state: Mutex<Live>,
    pub started: Instant,
    /// The timings of earlier invocations.
    pub previous: Timings,
    /// Set when the run is to stop (see `RunOptions::stop`).
    pub stop: Option<Arc<AtomicBool>>,
}

/// How an execution ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Outcome {
    /// Every chunk asked for is done.
    Finished,
    /// Stopped before that; the chunks done are marked in the state.
    Stopped,
}

/// The manifest while the run goes on.
pub(super) struct Live {
    pub manifest: Manifest,
    pub done: Vec<bool>,
    pub last_write: Instant,
}

/// One task's results.
struct TaskOutput {
    task: Task,
    /// The state it started from.
    start: [f64; 2],
    mapped: Mapped,
    strobe: StrobeRows,
}

/// Where the next task of a chain starts: the state and the clock (periods of the chain's
/// realization run so far).
#[derive(Debug, Clone, Copy)]
struct Handover {
    state: [f64; 2],
    offset: u64,
}

impl Handover {
    /// The next task starts where `out` was at its handover strobe point, `at` periods after its
    /// own start (fixed by its schedule: transient + label_periods, whatever `record` and early
    /// stopping do, issue #19), on the clock after those periods; after a failed task (escaped,
    /// step underflow, chattering) it starts again from the chain's initial condition, the clock
    /// still running.
    fn after(out: &TaskOutput, offset: u64, at: u64) -> Handover {
        let m = &out.mapped;
        let ok = m.status == gearbif_model::TrajectoryStatus::Ok;
        let state = m.handover.filter(|s| ok && s.iter().all(|v| v.is_finite()));
        Handover { state: state.unwrap_or([out.task.x0, out.task.v0]), offset: offset + at }
    }
}

/// The strobe point of a chain task's own schedule at which it hands over to the next: the end of
/// its labelled periods.
fn handover_at(tasks: &TaskList) -> u64 {
    let job = tasks.job();
    job.run.transient + job.analysis.label_periods
}

impl Executor<'_> {
    /// Runs chunks `todo` of `plan`, each on its own, in parallel on `pool`, until they are
    /// done or the stop flag is set.
    pub fn execute(
        &self,
        pool: &rayon::ThreadPool,
        plan: &Plan<'_>,
        todo: &[u64],
    ) -> Result<Outcome, SweepError> {
        let result = pool
            .install(|| todo.par_iter().with_max_len(1).try_for_each(|&c| self.run_chunk(&plan.chunk(c))));
        match result {
            Ok(()) => Ok(Outcome::Finished),
            Err(SweepError::Interrupted { .. }) => Ok(Outcome::Stopped),
            Err(e) => Err(e),
        }
    }

    /// `Err(Interrupted)` once the run is to stop.
    fn check_stop(&self) -> Result<(), SweepError> {
        match &self.stop {
            Some(flag) if flag.load(Ordering::Relaxed) => Err(SweepError::Interrupted { done: 0, total: 0 }),
            _ => Ok(()),
        }
    }

    /// The timings of every invocation so far, this one included.
    pub fn timings(&self) -> Timings {
        let (previous, started, nanos, computed) =
            (&self.previous, self.started, &self.task_nanos, &self.computed);
        Timings {
            updated_unix: unix_now(),
            wall_seconds: previous.wall_seconds + started.elapsed().as_secs_f64(),
            task_seconds: previous.task_seconds + nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            tasks_computed: previous.tasks_computed + computed.load(Ordering::Relaxed),
            ..previous.clone()
        }
    }

    fn metadata(&self, chunk: serde_json::Value) -> Vec<(String, String)> {
        vec![
            ("gearbif.job".to_string(), self.job_json.clone()),
            ("gearbif.version".to_string(), crate::layout::ENGINE_VERSION.to_string()),
            ("gearbif.chunk".to_string(), chunk.to_string()),
        ]
    }

    /// Runs task `id` from `from` (the chain's handover; `None` for a chain's first task,
    /// which starts from its initial condition at `τ = 0`). A chain task keeps its state at
    /// [`handover_at`] for the next.
    fn run_task(&self, id: u64, model: &ModelParams, from: Option<Handover>) -> TaskOutput {
        let task = self.tasks.task(id);
        let job = self.tasks.job();
        let Handover { state: start, offset } =
            from.unwrap_or(Handover { state: [task.x0, task.v0], offset: 0 });
        let spec = RunSpec {
            x0: start[0],
            v0: start[1],
            transient: job.run.transient,
            record: job.run.record,
            section_phase: job.run.section_phase,
            escape: job.integrator.escape,
        };
        let mut rows = StrobeRows::default();
        let t0 = Instant::now();
        let clock = Clock { offset, handover: task.link.map(|_| handover_at(self.tasks)) };
        let mapped =
            self.prior.map_from(&task, clock, model, &spec, &self.options, &self.settings, |n, tau, p| {
                // A non-finite point is skipped, never written.
                if tau.is_finite() && p.iter().all(|v| v.is_finite()) {
                    rows.push(id, n as u32, tau, p[0], p[1]);
                }
            });
        self.task_nanos.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.computed.fetch_add(1, Ordering::Relaxed);
        self.progress.advance(1);
        TaskOutput { task, start, mapped, strobe: rows }
    }

    /// Runs a chain's tasks in order, each from where the one before it ended; a stop request
    /// is heard before each task.
    fn run_chain<'m>(
        &self,
        chain: &[u64],
        model_of: impl Fn(u64) -> &'m ModelParams,
    ) -> Result<Vec<TaskOutput>, SweepError> {
        let mut from: Option<Handover> = None;
        let mut out = Vec::with_capacity(chain.len());
        for &id in chain {
            self.check_stop()?;
            let o = self.run_task(id, model_of(self.tasks.task(id).point), from);
            from = Some(Handover::after(&o, from.map_or(0, |h| h.offset), handover_at(self.tasks)));
            out.push(o);
        }
        Ok(out)
    }

    fn run_chunk(&self, chunk: &ChunkPlan) -> Result<(), SweepError> {
        self.check_stop()?;
        let (c, range) = (chunk.index, chunk.tasks.clone());
        // Tasks share their model points: build each model once per chunk.
        let mut points: Vec<u64> = range.clone().map(|id| self.tasks.task(id).point).collect();
        points.sort_unstable();
        points.dedup();
        let slot = |point: u64| points.binary_search(&point).expect("a point of the chunk");
        let models: Vec<(ModelParams, Vec<f64>, Option<gearbif_model::PairScales>)> = points
            .par_iter()
            .map(|&p| p)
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
                let scales = physical::scales_at(self.tasks, p)
                    .map_err(|e| SweepError::Refused(format!("sweep point {p}: {e}")))?;
                Ok((m, values, scales))
            })
            .collect::<Result<_, SweepError>>()?;
        // Chains in parallel, each chain's tasks in order; the rows go out in task order. A stop
        // drops the chunk before its files are begun; once its tasks are done, it is written.
        let mut outputs: Vec<TaskOutput> = chunk
            .chains
            .par_iter()
            .map(|chain| self.run_chain(&chain.tasks, |point| &models[slot(point)].0))
            .collect::<Result<Vec<_>, SweepError>>()?
            .into_iter()
            .flatten()
            .collect();
        outputs.sort_by_key(|o| o.task.id);

        let strobe_rows: u64 = outputs.iter().map(|o| o.strobe.len() as u64).sum();
        let window_rows: u64 = outputs.iter().map(|o| o.mapped.windows.len() as u64).sum();
        let spectra = super::signals::chunk_rows(
            self.tasks,
            outputs
                .iter()
                .map(|o| (o.task.id, o.mapped.signals.as_ref(), models[slot(o.task.point)].2.as_ref())),
        );
        let mut chunk_meta = json!({
            "chunk": c, "first_task": range.start, "tasks": range.end - range.start, "strobe_rows": strobe_rows,
            "window_rows": window_rows,
        });
        if let Some(s) = &spectra {
            chunk_meta["spectra_rows"] = json!(s.len());
        }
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
        // Windows first: the task rows' final name marks the chunk done.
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
        super::signals::write_chunk(
            &self.layout.chunk_spectra(c),
            spectra,
            &self.metadata(chunk_meta.clone()),
        )?;
        let features: Vec<TaskFeatures> = outputs
            .iter()
            .map(|o| TaskFeatures {
                task_id: o.task.id,
                point: o.task.point,
                seed: o.task.seed,
                stopped: o.mapped.stopped.map(|s| s.0),
                orbit_n0: o.mapped.orbit_n0,
                features: o.mapped.features.clone(),
                settled_smoothly: o.mapped.settled_smoothly,
                windowed: o.mapped.jumps.is_some(),
            })
            .collect();
        let mut rows = TaskRows::with_blocks(&self.axis_names, self.tasks.job().task_blocks());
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
                axes: &models[slot(t.point)].1,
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
                start: TaskStart {
                    direction: t.link.map(|l| l.direction.as_str()),
                    chain: t.link.map(|l| l.chain),
                    step: t.link.map(|l| l.step),
                    x_start: o.start[0],
                    v_start: o.start[1],
                },
                response: m.response.as_ref().map(crate::response_row::response_cells),
                label_reason: m.reason.map(|r| r.as_str()),
                joined_by: None,
                indicators: super::signals::indicator_cells(m.signals.as_ref()),
            });
            if let Some(scales) = &models[slot(t.point)].2 {
                rows.push_physical(&physical::cells(scales, m));
            }
        }
        // The catalogue's features ride along as columns of the task rows (`chunk_features`).
        let batch = super::chunk_features::with_features(&rows.take_batch(), &features);
        let mut sink =
            ParquetSink::create(&self.layout.chunk_tasks(c), batch.schema(), &self.metadata(chunk_meta))?;
        sink.write(&batch)?;
        sink.finish()?;

        let mut live = self.state.lock().expect("no worker panicked holding the state");
        live.done[c as usize] = true;
        if live.last_write.elapsed() >= MANIFEST_INTERVAL {
            live.last_write = Instant::now();
            let timings = self.timings();
            let Live { manifest, done, .. } = &mut *live;
            manifest.timings = timings;
            manifest.set_done(done);
            manifest.write(self.manifest_path)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_capped_at_the_tasks_and_at_four_per_core_with_a_word() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert!(matches!(thread_count(Some(0), 10), Err(SweepError::Refused(_))));
        assert_eq!(thread_count(None, 2).unwrap(), ThreadCount { threads: cores, note: None });
        assert_eq!(thread_count(Some(1), 2).unwrap(), ThreadCount { threads: 1, note: None });
        assert_eq!(thread_count(Some(2), 2).unwrap().note, None);
        let t = thread_count(Some(100_000), 2).unwrap();
        assert_eq!(t.threads, 2.min(THREADS_PER_CORE * cores));
        assert_eq!(
            t.note.as_deref(),
            Some("--threads 100000: using 2 (the job has 2 tasks to run); more would only wait")
        );
        let t = thread_count(Some(100_000), 1 << 40).unwrap();
        assert_eq!(t.threads, THREADS_PER_CORE * cores);
        assert!(t.note.unwrap().contains("4 per core"));
        // An empty shard still gets a worker.
        assert_eq!(thread_count(Some(3), 0).unwrap().threads, 1);
    }
}

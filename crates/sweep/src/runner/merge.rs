//! `gearbif merge`: the shards of a job, checked and joined into the tables and `manifest.json`
//! of a single run of that job, through the same `complete` as the end of an unsharded run.

use super::assemble::complete;
use super::execute::worker_pool;
use super::state::remove_partials;
use crate::analysis::{self, Basin};
use crate::error::SweepError;
use crate::job::Job;
use crate::layout::{Engine, Layout, Manifest, RunState, StatusCounts, Timings, unix_now};
use crate::shard::Shard;
use crate::tasks::TaskList;
use gearbif_rundir::DirLock;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `merge` is asked to do.
#[derive(Debug, Clone)]
pub struct MergeOptions {
    /// The directory the shards ran into.
    pub dir: PathBuf,
    /// Worker threads for the catalogue; `None` uses every core.
    pub threads: Option<usize>,
    /// Merge shards computed by different builds (engine version or git commit), or by a build
    /// other than this one, instead of refusing to; every build is then recorded in the manifest.
    pub allow_engine_change: bool,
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
        if name.ends_with(".partial") || name.ends_with(".lock") {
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
    merge_with(opts, &super::NoProgress)
}

/// [`merge`], telling `progress` its notes (a capped `threads`).
pub fn merge_with(opts: &MergeOptions, progress: &dyn super::Progress) -> Result<MergeSummary, SweepError> {
    let started = Instant::now();
    let layout = Layout::new(&opts.dir);
    let dir = &layout.dir;
    if !dir.is_dir() {
        return Err(SweepError::Refused(format!("{}: no such directory", dir.display())));
    }
    let show = dir.display();
    // A directory with neither is no run: left untouched, and refused below.
    let _lock = match layout.manifest().is_file() || layout.shard_dir().is_dir() {
        true => Some(DirLock::exclusive(&layout.dir, "merge")?),
        false => None,
    };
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
    let this = Engine::this();
    if !opts.allow_engine_change {
        if let Some(other) = found.iter().find(|f| !f.manifest.engine.same_build(&first.manifest.engine)) {
            return Err(SweepError::Refused(format!(
                "the shards were computed by different builds: shard {} by {}, shard {} by {}; rerun the odd ones with the build that ran the others, so that the tables are those of a single run (or pass --allow-engine-change to merge them knowingly)",
                first.shard,
                first.manifest.engine.describe(),
                other.shard,
                other.manifest.engine.describe()
            )));
        }
        if !first.manifest.engine.same_build(&this) {
            return Err(SweepError::Refused(format!(
                "the shards were computed by {}, but this is {}: merge with the build that ran the shards, so that the tables are those of a single run (or pass --allow-engine-change to merge them knowingly)",
                first.manifest.engine.describe(),
                this.describe()
            )));
        }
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
                !layout.chunk_tasks(c).is_file() || (job.run.record > 0 && !layout.strobe_part(c).is_file())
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

    let (pool, threads) = worker_pool(opts.threads, tasks.len(), "merge")?;
    if let Some(note) = &threads.note {
        progress.note(note);
    }
    let options = job.integrator.integrator();
    let prior = pool.install(|| analysis::prior(&tasks, &options))?;
    let mut manifest = Manifest::new(&job, Path::new(job_file), tasks.chunks());
    manifest.shards = Some(count);
    for f in &found {
        for e in f.manifest.previous_engines.iter().chain([&f.manifest.engine]) {
            if !e.same_build(&this) && !manifest.previous_engines.iter().any(|p| p.same_build(e)) {
                manifest.previous_engines.push(e.clone());
            }
        }
    }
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
    // What a killed merge (or shard) left half-written: the lock says no one is writing now.
    for d in [layout.dir.clone(), layout.strobe_dir(), layout.chunk_dir(), layout.shard_dir()] {
        remove_partials(&d)?;
    }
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

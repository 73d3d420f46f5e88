//! The output directory's state: what a directory may hold before a run writes into it, what is
//! done already (resume), and the clean-up of what a killed run left half-written.
//!
//! A chunk is done when its task rows exist under their final name; everything else a run
//! writes first goes to a temporary `.partial` name, so a kill leaves only those to remove. The
//! directory is locked ([`DirLock`]) before anything is written, so the partial files found are
//! never those of a live process. The shards of a job may run at once into one directory: a
//! shard checks only that the others are of the same job and split, and removes only its own
//! partial files.

use super::assemble::read_back;
use super::{Progress, RunOptions};
use crate::error::SweepError;
use crate::job::Job;
use crate::layout::{Engine, Layout, Manifest, RunState, chunk_number};
use crate::shard::Shard;
use crate::tasks::TaskList;
use gearbif_rundir::{DirLock, Holds, is_scratch};
use std::collections::HashSet;
use std::path::Path;

/// Creates `layout.dir` unless it is there; refuses a path that is not a directory.
fn create_dir(layout: &Layout) -> Result<(), SweepError> {
    let dir = &layout.dir;
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Refused(format!("--out {}: exists and is not a directory", dir.display())));
    }
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))
}

/// Refuses to add this build's chunks to those of another build, unless told to
/// (`--allow-engine-change`).
pub(super) fn check_engine(layout: &Layout, m: &Manifest, opts: &RunOptions) -> Result<(), SweepError> {
    let this = Engine::this();
    if opts.allow_engine_change || m.engine.same_build(&this) {
        return Ok(());
    }
    Err(SweepError::Refused(format!(
        "cannot resume: {} holds a run started by {}, and this is {}; its finished chunks would be mixed with this build's in one table. Resume with the build that started it, or pass --allow-engine-change to mix them knowingly (both builds are then recorded in the manifest)",
        layout.dir.display(),
        m.engine.describe(),
        this.describe()
    )))
}

/// The refusal to touch a directory that holds a run of another job, naming the first key of
/// the normalised jobs that differs and both its values.
fn different_job(dir: &Path, theirs: &Manifest, job: &Job, opts: &RunOptions) -> SweepError {
    let their_name = theirs.job.get("name").and_then(|n| n.as_str()).unwrap_or("?");
    let what = if opts.resume { "cannot resume" } else { "refusing to write" };
    let ours: serde_json::Value = serde_json::from_str(&job.to_json()).expect("a job's JSON reads back");
    let differs = match first_difference(&theirs.job, &ours, "") {
        Some((path, a, b)) => {
            format!("the normalised jobs differ first at {path}: {a} in the directory's job, {b} in this one")
        }
        // Equal jobs under different fingerprints: an older build's normalisation.
        None => "the normalised jobs are equal, but their fingerprints differ (an older build's?)".into(),
    };
    SweepError::Refused(format!(
        "{what}: {} holds a run of a different job ('{their_name}' from {}, fingerprint {}), not of {} ('{}', fingerprint {}); {differs}. Choose another --out, or remove the directory to start over",
        dir.display(),
        theirs.job_file,
        theirs.fingerprint,
        opts.job_file.display(),
        job.name,
        job.fingerprint(),
    ))
}

/// The first place (a dotted path, `[i]` for an array's items) where `a` and `b` differ, with
/// both values as JSON (`absent` for a missing key), in `a`'s key order, then `b`'s own keys.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    let show = |v: Option<&Value>| match v {
        None => "absent".to_string(),
        Some(v) => {
            let s = v.to_string();
            if s.chars().count() > 80 { format!("{}…", s.chars().take(80).collect::<String>()) } else { s }
        }
    };
    let here = |a: Option<&Value>, b: Option<&Value>| Some((path.to_string(), show(a), show(b)));
    let join = |key: &str| if path.is_empty() { key.to_string() } else { format!("{path}.{key}") };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = first_difference(va, vb, &join(k)) {
                            return Some(d);
                        }
                    }
                    None => return Some((join(k), show(Some(va)), show(None))),
                }
            }
            y.iter().find(|(k, _)| !x.contains_key(*k)).map(|(k, vb)| (join(k), show(None), show(Some(vb))))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(va, vb, &format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            let items = |n: usize| format!("{n} item{}", if n == 1 { "" } else { "s" });
            (x.len() != y.len()).then(|| (path.to_string(), items(x.len()), items(y.len())))
        }
        _ if a == b => None,
        _ => here(Some(a), Some(b)),
    }
}

/// Checks what `out` holds, locks it, and returns the lock and its manifest, if any. A missing
/// or empty directory is created; a directory with a manifest is accepted only with `resume`
/// and the same job; a continuation's output and any other non-empty directory are refused
/// (before the lock file is made).
pub(super) fn prepare_dir(
    job: &Job,
    opts: &RunOptions,
    layout: &Layout,
) -> Result<(DirLock, Option<Manifest>), SweepError> {
    let dir = &layout.dir;
    create_dir(layout)?;
    match Holds::of(dir)? {
        Holds::Shards => {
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
        Holds::Other(_) => {
            return Err(SweepError::Refused(format!(
                "{}: the directory is not empty and holds no gearbif manifest.json; refusing to write into it (choose another --out)",
                dir.display()
            )));
        }
        held @ Holds::Continuation(_) => {
            return Err(SweepError::Refused(format!(
                "refusing to write: {} holds {}, not a run of {} ('{}'); choose another --out",
                dir.display(),
                held.describe(),
                opts.job_file.display(),
                job.name
            )));
        }
        Holds::Nothing | Holds::Sweep(_) | Holds::NotAManifest(_) => {}
    }
    let lock = DirLock::exclusive(dir, "run")?;
    let Some(m) = Manifest::read(&layout.manifest())? else { return Ok((lock, None)) };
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
    Ok((lock, Some(m)))
}

/// Where a shard starts.
pub(super) enum ShardStart {
    /// The job is merged already: nothing to do.
    Merged(Manifest),
    /// The shard's lock, and its own manifest if it has one.
    Own(DirLock, Option<Manifest>),
}

/// Entries a sharded run's directory may hold besides `shards/`: other shards' files, and the
/// tables of a merge that was cut off before it wrote `manifest.json`.
const SHARDED_ENTRIES: [&str; 8] = [
    "shards",
    "strobe",
    "chunks",
    "tasks.parquet",
    "attractors.parquet",
    "windows.parquet",
    "hysteresis.parquet",
    "spectra.parquet",
];

/// [`prepare_dir`] for shard `shard`: the directory may hold the other shards of the same job
/// and split (they may be running), but no unsharded run, no other job, no other split.
pub(super) fn prepare_shard_dir(
    job: &Job,
    opts: &RunOptions,
    layout: &Layout,
    shard: Shard,
) -> Result<ShardStart, SweepError> {
    let dir = &layout.dir;
    create_dir(layout)?;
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
        if is_scratch(&name) {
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
    let lock = DirLock::shared(dir)?;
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
    let lock = lock.and_shard(dir, &layout.shard_lock(shard), &format!("run --shard {shard}"))?;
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
    Ok(ShardStart::Own(lock, own))
}

/// Removes the temporary files of a shard's own chunks and manifest (whatever process made
/// them: the shard's lock says none of them is alive), and no other.
pub(super) fn remove_own_partials(layout: &Layout, owned: &[u64], manifest: &Path) -> Result<(), SweepError> {
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut own: HashSet<String> = HashSet::from([name(manifest)]);
    for &c in owned {
        for p in [
            layout.strobe_part(c),
            layout.chunk_tasks(c),
            layout.chunk_features_json(c),
            layout.chunk_windows(c),
            layout.chunk_spectra(c),
        ] {
            own.insert(name(&p));
        }
    }
    for dir in [layout.strobe_dir(), layout.chunk_dir(), layout.shard_dir()] {
        remove_partials_if(&dir, |target| own.contains(target))?;
    }
    Ok(())
}

/// Removes every temporary file in `dir`: for a process that holds the whole directory.
pub(super) fn remove_partials(dir: &Path) -> Result<(), SweepError> {
    remove_partials_if(dir, |_| true)
}

/// Removes the temporary files in `dir` (if it exists) whose final name is `ours`.
fn remove_partials_if(dir: &Path, ours: impl Fn(&str) -> bool) -> Result<(), SweepError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(SweepError::io(dir)(e)),
    };
    for entry in entries {
        let entry = entry.map_err(SweepError::io(dir))?;
        if gearbif_store::partial_target(&entry.file_name().to_string_lossy()).is_some_and(&ours) {
            match std::fs::remove_file(entry.path()) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(SweepError::io(entry.path())(e));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

pub(super) fn remove_dir_if_present(dir: &Path) -> Result<(), SweepError> {
    match std::fs::remove_dir_all(dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(dir)(e)),
        _ => Ok(()),
    }
}

/// Which chunks are done: those whose `chunks/tasks-*.parquet` exists (and, for a shard, that
/// it owns).
pub(super) fn scan_done(layout: &Layout, chunks: u64, shard: Option<Shard>) -> Result<Vec<bool>, SweepError> {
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

/// Whether `e` says that a chunk's files are damaged (cut short, of another job, missing a
/// companion, undecodable), as opposed to a failure to read them at all (permissions, say).
fn is_damage(e: &SweepError) -> bool {
    let gone = |e: &std::io::Error| e.kind() == std::io::ErrorKind::NotFound;
    match e {
        SweepError::Corrupt(_) => true,
        SweepError::Store(gearbif_store::StoreError::Parquet { .. }) => true,
        SweepError::Store(gearbif_store::StoreError::Io { source, .. }) => gone(source),
        SweepError::Io { source, .. } => gone(source),
        _ => false,
    }
}

/// Reads back each chunk of `owned` that `done` marks done, as assembly will; a damaged one is
/// named in a note to `progress`, its files are removed and it is marked to do again, so that a
/// resume recomputes it alone instead of recomputing the rest and then failing on it (issue #32).
/// Returns the chunks found damaged.
pub(super) fn recheck_done(
    layout: &Layout,
    tasks: &TaskList,
    owned: &[u64],
    done: &mut [bool],
    job_json: &str,
    progress: &dyn Progress,
) -> Result<Vec<u64>, SweepError> {
    let mut damaged = Vec::new();
    for &c in owned {
        if !done[c as usize] {
            continue;
        }
        let mut status = crate::layout::StatusCounts::default();
        let Err(e) = read_back(layout, tasks, c, job_json, &mut status) else { continue };
        if !is_damage(&e) {
            return Err(e);
        }
        progress.note(&format!("chunk {c} is damaged ({e}); computing it again"));
        remove_chunk(layout, c)?;
        done[c as usize] = false;
        damaged.push(c);
    }
    Ok(damaged)
}

/// Removes chunk `c`'s files, its task rows (which mark it done) first.
fn remove_chunk(layout: &Layout, c: u64) -> Result<(), SweepError> {
    for p in [
        layout.chunk_tasks(c),
        layout.strobe_part(c),
        layout.chunk_features_json(c),
        layout.chunk_windows(c),
        layout.chunk_spectra(c),
    ] {
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(SweepError::io(&p)(e)),
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::first_difference;
    use serde_json::json;

    fn diff(a: serde_json::Value, b: serde_json::Value) -> Option<(String, String, String)> {
        first_difference(&a, &b, "")
    }

    #[test]
    fn the_first_difference_is_named_by_its_dotted_path_with_both_values() {
        let a = json!({"name": "a", "run": {"transient": 500, "record": 30}, "sweep": {"axes": [{"path": "model.omega", "n": 3}]}});
        assert_eq!(diff(a.clone(), a.clone()), None);
        let mut b = a.clone();
        b["run"]["record"] = json!(31);
        assert_eq!(diff(a.clone(), b), Some(("run.record".into(), "30".into(), "31".into())));
        let mut b = a.clone();
        b["sweep"]["axes"][0]["path"] = json!("model.zeta");
        assert_eq!(
            diff(a.clone(), b),
            Some(("sweep.axes[0].path".into(), "\"model.omega\"".into(), "\"model.zeta\"".into()))
        );
        let mut b = a.clone();
        b["sweep"]["axes"].as_array_mut().unwrap().push(json!({"path": "model.zeta"}));
        assert_eq!(diff(a.clone(), b), Some(("sweep.axes".into(), "1 item".into(), "2 items".into())));
        let mut b = a.clone();
        b["run"]["chunk"] = json!(8);
        assert_eq!(diff(a.clone(), b.clone()), Some(("run.chunk".into(), "absent".into(), "8".into())));
        assert_eq!(diff(b, a.clone()), Some(("run.chunk".into(), "8".into(), "absent".into())));
        // A long value is cut.
        let mut b = a.clone();
        b["name"] = json!("x".repeat(200));
        let (_, _, long) = diff(a, b).unwrap();
        assert!(long.chars().count() <= 81 && long.ends_with('…'), "{long}");
    }
}

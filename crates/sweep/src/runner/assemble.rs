//! Assembly: the job's final tables from its chunks' files, once every chunk is done.
//!
//! `tasks.parquet` is the chunks' task rows in chunk order with the attractor ids of the
//! catalogue matched along the axes; `attractors.parquet`, `windows.parquet` and, for a follow
//! job run both ways, `hysteresis.parquet` follow, and `spectra.parquet` for a job that records
//! spectra (`signals`). The end of an unsharded run and
//! `gearbif merge` both end the job here, through `complete`, so their tables are the same.

use super::chunk_features::read_chunk_features;
use crate::analysis::{self, Assigned, Basin, FailedShare, PointOrbits, Prior, TaskFeatures};
use crate::error::SweepError;
use crate::hysteresis;
use crate::layout::{Layout, Manifest, RunState, StatusCounts, Timings};
use crate::tasks::TaskList;
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array};
use gearbif_analysis::{Catalogue, Label};
use gearbif_store::{
    AttractorRow, AttractorRows, PHYSICAL_COLUMNS, PHYSICAL_MEASURED, ParquetSink, ParquetSource, TaskRows,
    WindowRows, blank_rows, response_column_names,
};
use std::path::Path;
use std::sync::Arc;

/// Rows per batch when `tasks.parquet` is assembled, and (at least) per row group of it.
const ASSEMBLY_BATCH: usize = 1 << 16;

/// What assembling the chunks gave.
pub(crate) struct Assembled {
    pub strobe_rows: u64,
    pub status: StatusCounts,
    pub basins: Vec<Basin>,
    /// Per sweep point, the share of its trajectories that failed.
    pub failed: Vec<FailedShare>,
    pub attractors: u64,
}

/// The end of a job, sharded or not, once every chunk is done: assembles the tables from the
/// chunks' files ([`assemble`], from the prior's catalogue), writes `manifest` complete to
/// `manifest.json` with `timings()`, and removes `chunks/` (and `strobe/` when nothing is
/// recorded). The end of an unsharded run and `merge` both call it, so a merged job's tables
/// are those of a single run.
pub(super) fn complete(
    layout: &Layout,
    tasks: &TaskList,
    job_json: &str,
    prior: &Prior,
    manifest: &mut Manifest,
    timings: impl FnOnce() -> Timings,
) -> Result<Assembled, SweepError> {
    let assembled = assemble(layout, tasks, job_json, prior.catalogue.clone(), &prior.pilots)?;
    manifest.state = RunState::Complete;
    manifest.counts.tasks = tasks.len();
    manifest.counts.strobe_rows = Some(assembled.strobe_rows);
    manifest.counts.status = Some(assembled.status.clone());
    manifest.counts.attractors = Some(assembled.attractors);
    manifest.basins = assembled.basins.clone();
    manifest.failed = assembled.failed.clone();
    manifest.timings = timings();
    manifest.set_done(&vec![true; tasks.chunks() as usize]);
    manifest.write(&layout.manifest())?;
    super::state::remove_dir_if_present(&layout.chunk_dir())?;
    if tasks.job().run.record == 0 {
        super::state::remove_dir_if_present(&layout.strobe_dir())?;
    }
    Ok(assembled)
}

/// Opens chunk `c`'s task rows, checks that they were written for this job and hold the
/// chunk's tasks, and that its strobe part and windows are there as it wrote them; returns
/// the rows with the chunk's strobe row count.
fn open_chunk(
    layout: &Layout,
    tasks: &TaskList,
    c: u64,
    job_json: &str,
) -> Result<(ParquetSource, u64), SweepError> {
    let path = &layout.chunk_tasks(c);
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
    let window_rows = chunk["window_rows"].as_u64();
    let recorded = tasks.job().run.record > 0;
    companion(&layout.strobe_part(c), recorded.then_some(strobe_rows), job_json)?;
    companion(&layout.chunk_windows(c), window_rows.filter(|&n| n > 0), job_json)?;
    companion(&layout.chunk_spectra(c), chunk["spectra_rows"].as_u64().filter(|&n| n > 0), job_json)?;
    Ok((source, strobe_rows))
}

/// Checks a file that goes with a chunk's task rows (its strobe part, its windows): when
/// `rows` says it was written, it is there, for this job, with that many rows.
fn companion(path: &Path, rows: Option<u64>, job_json: &str) -> Result<(), SweepError> {
    let Some(rows) = rows else { return Ok(()) };
    let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
    if !path.is_file() {
        return Err(corrupt("missing: its chunk's task rows say it was written"));
    }
    let source = ParquetSource::open(path)?;
    if source.metadata_value("gearbif.job").as_deref() != Some(job_json) {
        return Err(corrupt("written for a different job"));
    }
    if source.num_rows() != rows {
        return Err(corrupt(&format!("{} rows where its chunk wrote {rows}", source.num_rows())));
    }
    Ok(())
}

/// The strobe rows and statuses of `chunks`, each checked by [`read_back`]: a shard's counts.
pub(super) fn count_chunks(
    layout: &Layout,
    tasks: &TaskList,
    chunks: &[u64],
    job_json: &str,
) -> Result<(u64, StatusCounts), SweepError> {
    let (mut strobe_rows, mut status) = (0, StatusCounts::default());
    for &c in chunks {
        strobe_rows += read_back(layout, tasks, c, job_json, &mut status)?;
    }
    Ok((strobe_rows, status))
}

/// Reads chunk `c`'s files back as assembly reads them ([`open_chunk`], its statuses and its
/// features); adds its statuses to `status` and returns its strobe row count.
pub(super) fn read_back(
    layout: &Layout,
    tasks: &TaskList,
    c: u64,
    job_json: &str,
    status: &mut StatusCounts,
) -> Result<u64, SweepError> {
    let path = layout.chunk_tasks(c);
    let (source, rows) = open_chunk(layout, tasks, c, job_json)?;
    for batch in source.batches_of(&["status"], ASSEMBLY_BATCH)? {
        count_status(&batch?, &path, status)?;
    }
    // The features too, which only the merge reads: a shard ends with whole chunks.
    let features = feature_file(layout, c);
    let range = tasks.chunk_range(c);
    let held: Vec<TaskFeatures> = read_chunk_features(layout, c)?;
    let ids: Vec<u64> = held.iter().map(|t| t.task_id).collect();
    let wrong = held.iter().find(|t| t.task_id >= tasks.len() || tasks.task(t.task_id).seed != t.seed);
    if ids != range.clone().collect::<Vec<_>>() || wrong.is_some() {
        return Err(SweepError::Corrupt(format!(
            "{}: does not hold the features of chunk {c}'s tasks {}..{}",
            features.display(),
            range.start,
            range.end
        )));
    }
    Ok(rows)
}

/// The file chunk `c`'s features were read from, for messages: its task rows, or the JSON of
/// an older build beside rows without them.
fn feature_file(layout: &Layout, c: u64) -> std::path::PathBuf {
    let json = layout.chunk_features_json(c);
    if json.is_file() { json } else { layout.chunk_tasks(c) }
}

fn string_column<'a>(batch: &'a RecordBatch, name: &str) -> Option<&'a StringArray> {
    batch.column_by_name(name).and_then(|a| a.as_any().downcast_ref::<StringArray>())
}

/// Adds the `status` column of a chunk's task rows (read from `path`) to `status`.
fn count_status(batch: &RecordBatch, path: &Path, status: &mut StatusCounts) -> Result<(), SweepError> {
    let st = batch
        .column_by_name("status")
        .and_then(|a| a.as_any().downcast_ref::<StringArray>())
        .ok_or_else(|| SweepError::Corrupt(format!("{}: no status column", path.display())))?;
    for i in 0..st.len() {
        status.add(st.value(i));
    }
    Ok(())
}

/// Assembles the job's tables from its chunks, in task order: the attractor catalogue (the
/// prior's attractors first, then each task's, matched or new), `tasks.parquet` with the
/// attractor ids, `attractors.parquet` and `windows.parquet`.
fn assemble(
    layout: &Layout,
    tasks: &TaskList,
    job_json: &str,
    mut catalogue: Catalogue,
    pilots: &Catalogue,
) -> Result<Assembled, SweepError> {
    let job = tasks.job();
    let axis_names = job.axis_names();
    let meta = vec![
        ("gearbif.job".to_string(), job_json.to_string()),
        ("gearbif.version".to_string(), crate::layout::ENGINE_VERSION.to_string()),
    ];

    // The orbits each point's runs found, so that a run whose end lies on one joins it
    // whichever task founds it (ids stay in task order).
    let mut orbits = PointOrbits::new(&catalogue);
    for c in 0..tasks.chunks() {
        read_chunk_features(layout, c)?.iter().for_each(|f| orbits.add(f));
    }
    let mut assigned: Vec<Assigned> = Vec::with_capacity(tasks.len() as usize);
    let (mut settled, mut windowed) = (Vec::new(), Vec::new());
    for c in 0..tasks.chunks() {
        let path = feature_file(layout, c);
        let features = read_chunk_features(layout, c)?;
        for f in &features {
            if f.task_id != assigned.len() as u64 {
                return Err(SweepError::Corrupt(format!(
                    "{}: task {} out of order",
                    path.display(),
                    f.task_id
                )));
            }
            let a = analysis::assign(&mut catalogue, pilots, tasks, f, &orbits)
                .map_err(|e| SweepError::Corrupt(format!("{}: {e}", path.display())))?;
            assigned.push(a);
            settled.push(f.settled_smoothly);
            windowed.push(f.windowed);
        }
    }
    if assigned.len() as u64 != tasks.len() {
        return Err(SweepError::Corrupt(format!(
            "{}: the chunks' features hold {} of the job's {} tasks",
            layout.chunk_dir().display(),
            assigned.len(),
            tasks.len()
        )));
    }
    // One attractor of a point, one catalogue entry, before any id is written (issue #32).
    analysis::merge_within_points(&mut catalogue, &mut assigned);
    analysis::refine(&mut catalogue, tasks);
    // Every attractor id written from here on is the matched one.
    let links = analysis::chain_links(tasks, &assigned, &settled);
    let matching = analysis::match_catalogue(&catalogue, tasks, &links);
    let matched = |id: Option<u32>| id.map(|i| matching.ids[i as usize]);
    for a in &mut assigned {
        a.attractor_id = matched(a.attractor_id);
    }
    let mut basins = analysis::basins(&catalogue, tasks);
    for b in &mut basins {
        b.attractor_id = matching.ids[b.attractor_id as usize];
    }

    let schema = TaskRows::schema_with(&axis_names, job.task_blocks());
    // The task rows without the chunk files' feature columns.
    let task_columns: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    let column = |name: &str| schema.index_of(name).expect("the tasks schema has its columns");
    let (id_col, label_col, period_col) = (column("attractor_id"), column("label"), column("period"));
    let (reason_col, joined_col, regular_col) =
        (column("label_reason"), column("joined_by"), column("regular_fraction"));
    // The physical block's DTE and mesh force (a `[gear]` job's) are measured over the same
    // stretch as the response; its point and vibration columns are not.
    let physical =
        job.task_blocks().physical.then_some(PHYSICAL_COLUMNS[..PHYSICAL_MEASURED].iter().copied());
    let response_cols: Vec<usize> =
        response_column_names().chain(physical.into_iter().flatten()).map(column).collect();
    let mut failed = vec![0u64; tasks.points() as usize];
    let mut sink = ParquetSink::create(&layout.tasks(), schema.clone(), &meta)?;
    let mut strobe_rows = 0;
    let mut status = StatusCounts::default();
    let mut next_task = 0u64;
    let mut buffered = 0usize;
    for c in 0..tasks.chunks() {
        let path = layout.chunk_tasks(c);
        let (source, rows) = open_chunk(layout, tasks, c, job_json)?;
        let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
        strobe_rows += rows;
        for batch in source.batches_of(&task_columns, ASSEMBLY_BATCH)? {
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
            if ids.is_empty() {
                continue;
            }
            count_status(&batch, &path, &mut status)?;
            let st = string_column(&batch, "status").ok_or_else(|| corrupt("no status column"))?;
            for (i, id) in ids.values().iter().enumerate() {
                if st.value(i) != "ok" {
                    failed[tasks.task(*id).point as usize] += 1;
                }
            }
            let reasons =
                string_column(&batch, "label_reason").ok_or_else(|| corrupt("no label_reason column"))?;
            let range = ids.value(0) as usize..=ids.value(ids.len() - 1) as usize;
            let these = &assigned[range.clone()];
            let mut columns = batch.columns().to_vec();
            columns[id_col] = Arc::new(UInt32Array::from_iter(these.iter().map(|a| a.attractor_id)));
            columns[label_col] =
                Arc::new(StringArray::from_iter_values(these.iter().map(|a| a.label.as_str())));
            columns[period_col] = Arc::new(UInt32Array::from_iter(these.iter().map(|a| a.period)));
            // A run that joined an orbit by its end is periodic now, and loses its reason...
            columns[reason_col] = Arc::new(StringArray::from_iter(these.iter().enumerate().map(|(i, a)| {
                (a.label == Label::Unresolved && reasons.is_valid(i)).then(|| reasons.value(i))
            })));
            columns[joined_col] =
                Arc::new(StringArray::from_iter(these.iter().map(|a| a.joined.map(|j| j.as_str()))));
            // ...its regular fraction is that of a periodic run (unless its windows give one)...
            let regular = batch.column(regular_col).as_any().downcast_ref::<Float64Array>();
            let regular = regular.ok_or_else(|| corrupt("regular_fraction is not f64"))?;
            let by_label = these.iter().zip(&windowed[range]).map(|(a, &w)| a.joined.is_some() && !w);
            columns[regular_col] = Arc::new(Float64Array::from_iter(
                regular.iter().zip(by_label).map(|(v, label)| if label { Some(1.0) } else { v }),
            ));
            // ...and its response, measured over a stretch not (all) on the orbit, is none.
            let blank: Vec<bool> = these.iter().map(|a| a.joined.is_some()).collect();
            for &c in &response_cols {
                let col: &ArrayRef = batch.column(c);
                columns[c] = blank_rows(col, &blank).ok_or_else(|| corrupt("a response column's type"))?;
            }
            let batch = RecordBatch::try_new(schema.clone(), columns)
                .map_err(|e| corrupt(&format!("columns differ from the tasks schema: {e}")))?;
            sink.write(&batch)?;
            // Row groups of about ASSEMBLY_BATCH rows, so that the writer holds that many rows,
            // not the whole table (their bounds depend on the job alone).
            buffered += batch.num_rows();
            if buffered >= ASSEMBLY_BATCH {
                sink.flush()?;
                buffered = 0;
            }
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
        let id = matching.ids[a.id as usize];
        let basin = basins.iter().find(|b| b.attractor_id == id && b.point == a.point);
        rows.push(&AttractorRow {
            attractor_id: id,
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
            // Only a converged orbit publishes multipliers (`analysis::refine`).
            refined: a.period.map(|_| a.multipliers.is_some()),
            born: matching.born[a.id as usize],
            dies: matching.dies[a.id as usize],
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
            sink.write(&rematch_windows(batch?, &matching.ids, &path)?)?;
        }
    }
    sink.finish()?;

    super::signals::assemble(layout, tasks, &meta)?;

    if let Some(mut rows) = hysteresis::rows(tasks, &hysteresis::intervals(tasks, &assigned))
        && tasks.chains().is_some_and(|c| c.directions() == 2)
    {
        let batch = rows.take_batch();
        let mut sink = ParquetSink::create(&layout.hysteresis(), batch.schema(), &meta)?;
        sink.write(&batch)?;
        sink.finish()?;
    }

    let failed = analysis::failed_shares(&failed, tasks);
    Ok(Assembled { strobe_rows, status, basins, failed, attractors: matching.count as u64 })
}

/// A chunk's windows with their (reference) attractor ids matched along the axes.
fn rematch_windows(batch: RecordBatch, ids: &[u32], path: &Path) -> Result<RecordBatch, SweepError> {
    let corrupt = |what: &str| SweepError::Corrupt(format!("{}: {what}", path.display()));
    let schema = batch.schema();
    let col = schema.index_of("attractor_id").map_err(|_| corrupt("no attractor_id column"))?;
    let old = batch
        .column(col)
        .as_any()
        .downcast_ref::<UInt32Array>()
        .ok_or_else(|| corrupt("attractor_id is not u32"))?;
    let new: UInt32Array = old.iter().map(|id| id.and_then(|i| ids.get(i as usize).copied())).collect();
    let mut columns = batch.columns().to_vec();
    columns[col] = Arc::new(new);
    RecordBatch::try_new(schema, columns).map_err(|e| corrupt(&e.to_string()))
}

//! A chunk's attractor features ([`TaskFeatures`]): written as binary columns of its task rows
//! (`gearbif_store::FeatureRows`), read back for the catalogue at assembly.
//!
//! Directories written by builds before the binary columns kept each chunk's features in
//! `chunks/features-NNNNNN.json` beside task rows without them; those are read as they are, so
//! `gearbif merge` and `run --resume` finish such a directory (with `--allow-engine-change`, as
//! for any directory of another build).

use crate::analysis::TaskFeatures;
use crate::error::SweepError;
use crate::layout::Layout;
use arrow_array::{Array, RecordBatch, UInt64Array};
use gearbif_analysis::{Features, Label};
use gearbif_store::{
    FEATURE_COLUMNS, FEATURE_MARKER, FeatureRow, FeatureRows, ParquetSource, read_feature_rows,
};
use std::path::Path;

/// Rows per batch when features are read back.
const FEATURE_BATCH: usize = 1 << 16;

/// `rows` (a chunk's task rows) with the columns of `features` (the same tasks, in the same
/// order) appended: what `chunks/tasks-NNNNNN.parquet` holds.
///
/// A task that stopped early on a pilot's orbit keeps its own orbit like any periodic run: it is
/// assigned by it ([`crate::analysis::assign`]) and may be the first to find it
/// ([`crate::analysis::PointOrbits`]). It has no cells and no tail.
pub(super) fn with_features(rows: &RecordBatch, features: &[TaskFeatures]) -> RecordBatch {
    let mut columns = FeatureRows::default();
    for t in features {
        let f = &t.features;
        columns.push(&FeatureRow {
            point: t.point,
            stopped: t.stopped,
            orbit_n0: t.orbit_n0,
            label: f.label.as_str(),
            period: f.period,
            orbit: &f.orbit,
            cells: &f.cells,
            lyapunov: f.lyapunov,
            tail: &f.tail,
            settled_smoothly: t.settled_smoothly,
            windowed: t.windowed,
        });
    }
    columns.append_to(rows).expect("one feature row per task row")
}

fn label_of(s: &str) -> Option<Label> {
    [Label::Periodic, Label::Quasiperiodic, Label::Chaotic, Label::Unresolved]
        .into_iter()
        .find(|l| l.as_str() == s)
}

/// The features of chunk `c`, in the order its file holds them: from the feature columns of its
/// task rows, or from `chunks/features-NNNNNN.json` beside rows of an older build without them.
/// A damaged file is named in the error.
pub(super) fn read_chunk_features(layout: &Layout, c: u64) -> Result<Vec<TaskFeatures>, SweepError> {
    let path = layout.chunk_tasks(c);
    let source = ParquetSource::open(&path)?;
    if !source.has_column(FEATURE_MARKER) {
        return read_legacy(&layout.chunk_features_json(c));
    }
    let corrupt = |what: String| SweepError::Corrupt(format!("{}: {what}", path.display()));
    let names: Vec<&str> = ["task_id", "seed"].into_iter().chain(FEATURE_COLUMNS).collect();
    let mut out = Vec::with_capacity(source.num_rows() as usize);
    for batch in source.batches_of(&names, FEATURE_BATCH)? {
        let batch = batch?;
        let u64s = |name: &str| {
            batch
                .column_by_name(name)
                .and_then(|a| a.as_any().downcast_ref::<UInt64Array>())
                .filter(|a| a.null_count() == 0)
                .ok_or_else(|| corrupt(format!("no {name} column of u64 without nulls")))
        };
        let (ids, seeds) = (u64s("task_id")?, u64s("seed")?);
        for (i, r) in read_feature_rows(&batch).map_err(corrupt)?.into_iter().enumerate() {
            let label = label_of(&r.label).ok_or_else(|| corrupt(format!("row {i}: label {}", r.label)))?;
            out.push(TaskFeatures {
                task_id: ids.value(i),
                point: r.point,
                seed: seeds.value(i),
                stopped: r.stopped,
                orbit_n0: r.orbit_n0,
                features: Features {
                    label,
                    period: r.period,
                    orbit: r.orbit,
                    cells: r.cells,
                    lyapunov: r.lyapunov,
                    tail: r.tail,
                },
                settled_smoothly: r.settled_smoothly,
                windowed: r.windowed,
            });
        }
    }
    Ok(out)
}

/// Features as older builds wrote them: a JSON array.
fn read_legacy(path: &Path) -> Result<Vec<TaskFeatures>, SweepError> {
    let bytes = std::fs::read(path).map_err(SweepError::io(path))?;
    serde_json::from_slice(&bytes).map_err(|e| SweepError::Corrupt(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{ArrayRef, UInt64Array};
    use gearbif_store::ParquetSink;
    use std::sync::Arc;

    fn task(id: u64, stopped: Option<u32>, features: Features) -> TaskFeatures {
        TaskFeatures {
            task_id: id,
            point: id % 3,
            seed: 1000 + id,
            stopped,
            orbit_n0: Some(40 + id),
            features,
            settled_smoothly: (id == 1).then_some(false),
            windowed: id == 2,
        }
    }

    /// What the catalogue reads back is what the run wrote, bit for bit, a run stopped on a
    /// pilot's orbit included (its own orbit is what it is assigned by); a directory of an older
    /// build is read from its JSON.
    #[test]
    fn features_come_back_from_the_chunk_file_and_from_an_older_builds_json() {
        let periodic = Features {
            label: Label::Periodic,
            period: Some(3),
            orbit: vec![[3.266, 2.332], [-1.0 / 3.0, 0.1], [1e-300, -7.5]],
            cells: Vec::new(),
            lyapunov: Some([-0.01, -0.2]),
            tail: Vec::new(),
        };
        let chaotic = Features {
            label: Label::Chaotic,
            period: None,
            orbit: Vec::new(),
            cells: vec![3, 1 << 33, u64::MAX],
            lyapunov: None,
            tail: vec![[0.5, 0.25]],
        };
        let written = vec![
            task(0, None, periodic.clone()),
            task(1, None, chaotic.clone()),
            task(2, Some(4), periodic.clone()),
        ];
        let dir = tempfile::tempdir().unwrap();
        let layout = Layout::new(dir.path());
        std::fs::create_dir_all(layout.chunk_dir()).unwrap();
        let ids: ArrayRef = Arc::new(UInt64Array::from(vec![0u64, 1, 2]));
        let seeds: ArrayRef = Arc::new(UInt64Array::from(vec![1000u64, 1001, 1002]));
        let rows = RecordBatch::try_from_iter([("task_id", ids.clone()), ("seed", seeds.clone())]).unwrap();
        let batch = with_features(&rows, &written);
        let mut sink = ParquetSink::create(&layout.chunk_tasks(5), batch.schema(), &[]).unwrap();
        sink.write(&batch).unwrap();
        sink.finish().unwrap();

        let read = read_chunk_features(&layout, 5).unwrap();
        assert_eq!(read, written);

        // An older build's chunk: task rows without the features, and the features in JSON.
        let mut sink = ParquetSink::create(&layout.chunk_tasks(6), rows.schema(), &[]).unwrap();
        sink.write(&rows).unwrap();
        sink.finish().unwrap();
        let missing = read_chunk_features(&layout, 6).unwrap_err().to_string();
        assert!(missing.contains("features-000006.json"), "{missing}");
        std::fs::write(layout.chunk_features_json(6), serde_json::to_vec(&written).unwrap()).unwrap();
        assert_eq!(read_chunk_features(&layout, 6).unwrap(), written);
    }
}

//! An atomic, zstd-compressed Parquet file.

use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterPropertiesBuilder};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A failure to write a table, with the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {source}")]
    Parquet { path: PathBuf, source: parquet::errors::ParquetError },
}

/// Rows per row group: large enough for good compression and fast scans, small enough that a
/// writer's buffer stays a few tens of megabytes.
pub const ROW_GROUP_ROWS: usize = 1 << 20;

/// The temporary name a file is written under before it is renamed to `path`:
/// `NAME.PID-N.partial`, unique to this process (its id) and to this call (a counter), so that
/// two processes, or two writers in one, never write or rename each other's half-written file.
pub fn temporary_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}-{n}.partial", std::process::id()));
    path.with_file_name(name)
}

/// The final name of a temporary file name made by [`temporary_path`] (`NAME` of
/// `NAME.PID-N.partial`, or of the older `NAME.partial`), or `None` if it is not one.
pub fn partial_target(name: &str) -> Option<&str> {
    let stem = name.strip_suffix(".partial")?;
    let unique = stem.rsplit_once('.').filter(|(_, tag)| {
        tag.split_once('-').is_some_and(|(pid, n)| {
            [pid, n].iter().all(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()))
        })
    });
    Some(unique.map_or(stem, |(target, _)| target))
}

/// A Parquet file being written. It appears under its final name only when finished; dropped
/// unfinished, it removes its temporary file.
pub struct ParquetSink {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<ArrowWriter<File>>,
    /// Finished: the file is under its final name.
    renamed: bool,
}

impl ParquetSink {
    /// Starts `path` (written under a [`temporary_path`] until finished) with `schema` and key-value
    /// `metadata`.
    pub fn create(path: &Path, schema: SchemaRef, metadata: &[(String, String)]) -> Result<Self, StoreError> {
        Self::create_with(path, schema, metadata, |b| b)
    }

    /// Like [`ParquetSink::create`], with the writer properties adjusted by `tune` (column
    /// encodings, say; see [`crate::strobe_encodings`]).
    pub fn create_with(
        path: &Path,
        schema: SchemaRef,
        metadata: &[(String, String)],
        tune: impl FnOnce(WriterPropertiesBuilder) -> WriterPropertiesBuilder,
    ) -> Result<Self, StoreError> {
        let tmp = temporary_path(path);
        let file = File::create(&tmp).map_err(|source| StoreError::Io { path: tmp.clone(), source })?;
        let kv = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
        let props = tune(
            WriterProperties::builder()
                .set_compression(Compression::ZSTD(ZstdLevel::try_new(3).expect("zstd level 3 is valid")))
                .set_statistics_enabled(EnabledStatistics::Page)
                .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
                .set_key_value_metadata(Some(kv)),
        )
        .build();
        let writer = ArrowWriter::try_new(file, schema, Some(props)).map_err(|source| {
            let _ = std::fs::remove_file(&tmp);
            StoreError::Parquet { path: tmp.clone(), source }
        })?;
        Ok(ParquetSink { path: path.to_path_buf(), tmp, writer: Some(writer), renamed: false })
    }

    fn parquet_err(&self, source: parquet::errors::ParquetError) -> StoreError {
        StoreError::Parquet { path: self.tmp.clone(), source }
    }

    /// Appends a batch of rows (buffered into the current row group).
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), StoreError> {
        let w = self.writer.as_mut().expect("writer is open until finish");
        w.write(batch).map_err(|e| StoreError::Parquet { path: self.tmp.clone(), source: e })
    }

    /// Closes the current row group, so the rows buffered so far go to disk.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        let w = self.writer.as_mut().expect("writer is open until finish");
        w.flush().map_err(|e| StoreError::Parquet { path: self.tmp.clone(), source: e })
    }

    /// Bytes buffered in memory for the current row group.
    pub fn in_progress_bytes(&self) -> usize {
        self.writer.as_ref().map_or(0, |w| w.in_progress_size())
    }

    /// Writes the footer, syncs, and renames the file to its final name. Returns its size.
    pub fn finish(mut self) -> Result<u64, StoreError> {
        let writer = self.writer.take().expect("finish is called once");
        let file = writer.into_inner().map_err(|e| self.parquet_err(e))?;
        let io = |source| StoreError::Io { path: self.tmp.clone(), source };
        file.sync_all().map_err(io)?;
        let bytes = file.metadata().map_err(io)?.len();
        drop(file);
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|source| StoreError::Io { path: self.path.clone(), source })?;
        self.renamed = true;
        Ok(bytes)
    }
}

impl Drop for ParquetSink {
    /// Unfinished, or failed while finishing (a full disk, say): the temporary file goes.
    fn drop(&mut self) {
        if !self.renamed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two temporary names of one file differ, carry this process's id, and lead back to the
    /// file's name; names that are not temporary are told apart.
    #[test]
    fn temporary_names_are_unique_and_lead_back() {
        let path = Path::new("/d/chunks/tasks-000003.parquet");
        let (a, b) = (temporary_path(path), temporary_path(path));
        assert_ne!(a, b);
        let a = a.file_name().unwrap().to_str().unwrap().to_string();
        assert!(a.contains(&format!(".{}-", std::process::id())), "{a}");
        assert_eq!(partial_target(&a), Some("tasks-000003.parquet"));
        assert_eq!(partial_target("manifest.json.partial"), Some("manifest.json"));
        assert_eq!(partial_target("a.b.12-x.partial"), Some("a.b.12-x"));
        assert_eq!(partial_target("tasks-000003.parquet"), None);
    }
}

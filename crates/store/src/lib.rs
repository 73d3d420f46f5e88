//! # gearbif-store
//!
//! Arrow schemas of gearbif's tables and a Parquet writer that never leaves a half-written file
//! under its final name: it writes to a temporary name beside it and renames on [`ParquetSink::finish`].
//! Files are zstd-compressed, carry page-level column statistics, and hold the job or model as
//! JSON in their key-value metadata.
//!
//! ```
//! use gearbif_store::{ParquetSink, StrobeRows};
//! let dir = std::env::temp_dir().join(format!("gearbif-store-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("strobe.parquet");
//! let mut rows = StrobeRows::default();
//! rows.push(0, 1, std::f64::consts::TAU, -1.5, 0.25);
//! let mut sink = ParquetSink::create(&path, StrobeRows::schema(), &[("gearbif.model".into(), "{}".into())]).unwrap();
//! sink.write(&rows.take_batch()).unwrap();
//! let bytes = sink.finish().unwrap();
//! assert!(bytes > 0 && path.exists());
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod analysis_tables;
mod continuation_read;
mod continuation_tables;
mod curve_tables;
mod encodings;
mod feature_table;
mod hysteresis_table;
mod indicator_columns;
mod physical_columns;
mod read;
mod reconcile_table;
mod response_columns;
mod sink;
mod spectra_table;
mod tables;
mod task_table;

pub use analysis_tables::{AttractorRow, AttractorRows, WindowRows};
pub use continuation_read::{
    BranchPoint, Codim2Point, ContinuationResults, CurvePoint, Curves, SpecialPoint,
};
pub use continuation_tables::{BranchRow, BranchRows, OrbitColumns, SpecialPointRows};
pub use curve_tables::{Codim2Row, Codim2Rows, CurveRow, CurveRows, PlaneOrbit};
pub use encodings::strobe_encodings;
pub use feature_table::{
    FEATURE_COLUMNS, FEATURE_MARKER, FeatureRow, FeatureRows, OwnedFeatureRow, read_feature_rows,
};
pub use hysteresis_table::{HysteresisRow, HysteresisRows};
pub use indicator_columns::{IndicatorCells, indicator_column_names};
pub use physical_columns::{PHYSICAL_COLUMNS, PHYSICAL_MEASURED, PhysicalCells};
pub use read::{BatchIter, ParquetSource};
pub use reconcile_table::{EventSide, ReconcileRow, ReconcileRows};
pub use response_columns::{ResponseCells, blank_rows, response_column_names};
pub use sink::{ParquetSink, StoreError, partial_target, temporary_path};
pub use spectra_table::{PhysicalLine, SpectraRows};
pub use tables::{SeriesRows, StrobeRows};
pub use task_table::{TaskBlocks, TaskRow, TaskRows, TaskStart};

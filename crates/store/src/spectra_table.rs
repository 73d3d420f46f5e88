//! Rows of `spectra.parquet` (SPEC §12): one row per (task, signal, line) of the order spectra
//! of a task's transmission error and acceleration.

use arrow_array::builder::{ArrayBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Column buffers of `spectra.parquet`: `task_id` (u64), `signal` (string: `x` or
/// `acceleration`), `order` (f64, in multiples of the mesh frequency), `amplitude` (f64: the
/// signed mean at order 0, the one-sided peak amplitude elsewhere; `docs/analysis.md`).
/// (Parquet's dictionary encoding stores `signal`'s two values once per page.)
#[derive(Debug)]
pub struct SpectraRows {
    task_id: UInt64Builder,
    signal: StringBuilder,
    order: Float64Builder,
    amplitude: Float64Builder,
}

impl Default for SpectraRows {
    fn default() -> Self {
        SpectraRows {
            task_id: UInt64Builder::new(),
            signal: StringBuilder::new(),
            order: Float64Builder::new(),
            amplitude: Float64Builder::new(),
        }
    }
}

impl SpectraRows {
    pub fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("task_id", DataType::UInt64, false),
            Field::new("signal", DataType::Utf8, false),
            Field::new("order", DataType::Float64, false),
            Field::new("amplitude", DataType::Float64, false),
        ]))
    }

    /// The lines `(order, amplitude)` of one signal of one task, in order.
    pub fn push_lines(&mut self, task_id: u64, signal: &str, lines: impl IntoIterator<Item = (f64, f64)>) {
        for (order, amplitude) in lines {
            self.task_id.append_value(task_id);
            self.signal.append_value(signal);
            self.order.append_value(order);
            self.amplitude.append_value(amplitude);
        }
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rows as a record batch, leaving the buffer empty.
    pub fn take_batch(&mut self) -> RecordBatch {
        let cols: Vec<ArrayRef> = vec![
            Arc::new(self.task_id.finish()),
            Arc::new(self.signal.finish()),
            Arc::new(self.order.finish()),
            Arc::new(self.amplitude.finish()),
        ];
        RecordBatch::try_new(Self::schema(), cols).expect("columns match the schema")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ParquetSink, ParquetSource};
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt64Type};

    #[test]
    fn lines_go_in_and_come_back_with_the_job_in_the_metadata() {
        let mut rows = SpectraRows::default();
        rows.push_lines(7, "x", [(0.0, -1.5), (1.0 / 3.0, 0.25), (1.0, 2.0)]);
        rows.push_lines(7, "acceleration", [(0.0, 1e-17), (1.0, 4.5)]);
        rows.push_lines(9, "x", [(0.02, 1e-3)]);
        assert_eq!(rows.len(), 6);
        let dir = std::env::temp_dir().join(format!("gearbif-spectra-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("spectra.parquet");
        let meta = [("gearbif.job".to_string(), "{\"name\":\"t\"}".to_string())];
        let mut sink = ParquetSink::create(&path, SpectraRows::schema(), &meta).unwrap();
        sink.write(&rows.take_batch()).unwrap();
        sink.finish().unwrap();
        assert!(rows.is_empty());
        let src = ParquetSource::open(&path).unwrap();
        assert_eq!(src.metadata_value("gearbif.job").as_deref(), Some("{\"name\":\"t\"}"));
        let batches: Vec<RecordBatch> = src.batches(1024).unwrap().map(Result::unwrap).collect();
        let b = &batches[0];
        let schema = b.schema();
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(names, ["task_id", "signal", "order", "amplitude"]);
        let ids: Vec<u64> = b.column(0).as_primitive::<UInt64Type>().values().to_vec();
        assert_eq!(ids, [7, 7, 7, 7, 7, 9]);
        let signal = b.column(1).as_string::<i32>();
        let spelt: Vec<&str> = signal.iter().map(Option::unwrap).collect();
        assert_eq!(spelt, ["x", "x", "x", "acceleration", "acceleration", "x"]);
        let order: Vec<f64> = b.column(2).as_primitive::<Float64Type>().values().to_vec();
        assert_eq!(order[1], 1.0 / 3.0);
        assert_eq!(b.column(3).as_primitive::<Float64Type>().value(0), -1.5);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

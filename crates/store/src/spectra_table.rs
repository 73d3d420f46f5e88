//! Rows of `spectra.parquet` (SPEC §12): one row per (task, signal, line) of the order spectra
//! of a task's transmission error and acceleration; a `[gear]` job's rows add the line in the
//! pair's units.

use arrow_array::builder::{ArrayBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// A line in a pair's units: its frequency, its orders of the two shafts, its amplitude in
/// µm (`x`) or m/s² (`acceleration`) at the task's own speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalLine {
    pub frequency_hz: f64,
    /// Multiples of the pinion's rotation frequency (`Z1` per mesh order).
    pub pinion_order: f64,
    /// Multiples of the wheel's rotation frequency (`Z2` per mesh order).
    pub wheel_order: f64,
    pub amplitude_si: f64,
}

/// The physical columns' buffers.
#[derive(Debug)]
struct PhysicalBuilders {
    frequency_hz: Float64Builder,
    pinion_order: Float64Builder,
    wheel_order: Float64Builder,
    amplitude_si: Float64Builder,
    unit: StringBuilder,
}

/// Column buffers of `spectra.parquet`: `task_id` (u64), `signal` (string: `x` or
/// `acceleration`), `order` (f64, in multiples of the mesh frequency), `amplitude` (f64: the
/// signed mean at order 0, the one-sided peak amplitude elsewhere; `docs/analysis.md`); for a
/// `[gear]` job ([`SpectraRows::with_physical`]) then `frequency_hz`, `pinion_order`,
/// `wheel_order`, `amplitude_si` and `unit` (`um` for `x`, `m/s^2` for `acceleration`).
/// (Parquet's dictionary encoding stores `signal`'s and `unit`'s two values once per page.)
#[derive(Debug)]
pub struct SpectraRows {
    task_id: UInt64Builder,
    signal: StringBuilder,
    order: Float64Builder,
    amplitude: Float64Builder,
    physical: Option<PhysicalBuilders>,
}

impl Default for SpectraRows {
    fn default() -> Self {
        SpectraRows {
            task_id: UInt64Builder::new(),
            signal: StringBuilder::new(),
            order: Float64Builder::new(),
            amplitude: Float64Builder::new(),
            physical: None,
        }
    }
}

impl SpectraRows {
    /// Rows with the physical columns of a `[gear]` job.
    pub fn with_physical() -> Self {
        SpectraRows {
            physical: Some(PhysicalBuilders {
                frequency_hz: Float64Builder::new(),
                pinion_order: Float64Builder::new(),
                wheel_order: Float64Builder::new(),
                amplitude_si: Float64Builder::new(),
                unit: StringBuilder::new(),
            }),
            ..SpectraRows::default()
        }
    }

    /// The schema without the physical columns.
    pub fn schema() -> SchemaRef {
        Self::schema_with(false)
    }

    /// The schema, with the physical columns if `physical`.
    pub fn schema_with(physical: bool) -> SchemaRef {
        let mut fields = vec![
            Field::new("task_id", DataType::UInt64, false),
            Field::new("signal", DataType::Utf8, false),
            Field::new("order", DataType::Float64, false),
            Field::new("amplitude", DataType::Float64, false),
        ];
        if physical {
            fields.extend([
                Field::new("frequency_hz", DataType::Float64, false),
                Field::new("pinion_order", DataType::Float64, false),
                Field::new("wheel_order", DataType::Float64, false),
                Field::new("amplitude_si", DataType::Float64, false),
                Field::new("unit", DataType::Utf8, false),
            ]);
        }
        Arc::new(Schema::new(fields))
    }

    /// This buffer's schema.
    pub fn own_schema(&self) -> SchemaRef {
        Self::schema_with(self.physical.is_some())
    }

    /// The lines `(order, amplitude)` of one signal of one task, in order (rows without the
    /// physical columns).
    pub fn push_lines(&mut self, task_id: u64, signal: &str, lines: impl IntoIterator<Item = (f64, f64)>) {
        assert!(self.physical.is_none(), "rows with the physical columns take push_physical_lines");
        for (order, amplitude) in lines {
            self.push_line(task_id, signal, order, amplitude);
        }
    }

    /// The lines `(order, amplitude, physical)` of one signal of one task, its amplitudes in
    /// `unit` (rows made by [`SpectraRows::with_physical`]).
    pub fn push_physical_lines(
        &mut self,
        task_id: u64,
        signal: &str,
        unit: &str,
        lines: impl IntoIterator<Item = (f64, f64, PhysicalLine)>,
    ) {
        for (order, amplitude, p) in lines {
            self.push_line(task_id, signal, order, amplitude);
            let b = self.physical.as_mut().expect("rows made by SpectraRows::with_physical");
            b.frequency_hz.append_value(p.frequency_hz);
            b.pinion_order.append_value(p.pinion_order);
            b.wheel_order.append_value(p.wheel_order);
            b.amplitude_si.append_value(p.amplitude_si);
            b.unit.append_value(unit);
        }
    }

    fn push_line(&mut self, task_id: u64, signal: &str, order: f64, amplitude: f64) {
        self.task_id.append_value(task_id);
        self.signal.append_value(signal);
        self.order.append_value(order);
        self.amplitude.append_value(amplitude);
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rows as a record batch, leaving the buffer empty.
    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(self.task_id.finish()),
            Arc::new(self.signal.finish()),
            Arc::new(self.order.finish()),
            Arc::new(self.amplitude.finish()),
        ];
        if let Some(b) = &mut self.physical {
            cols.extend::<[ArrayRef; 5]>([
                Arc::new(b.frequency_hz.finish()),
                Arc::new(b.pinion_order.finish()),
                Arc::new(b.wheel_order.finish()),
                Arc::new(b.amplitude_si.finish()),
                Arc::new(b.unit.finish()),
            ]);
        }
        RecordBatch::try_new(self.own_schema(), cols).expect("columns match the schema")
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

//! Rows of `tasks.parquet`: one per trajectory, with one column per sweep axis.

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// One trajectory's row of `tasks.parquet`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskRow<'a> {
    pub task_id: u64,
    pub seed: u64,
    pub x0: f64,
    pub v0: f64,
    pub realization: u32,
    /// The value of each sweep axis, in the order of [`TaskRows::new`]'s names.
    pub axes: &'a [f64],
    /// `ok`, `escaped`, `step-underflow` or `chattering`.
    pub status: &'a str,
    pub rhs_evals: u64,
    pub events: u64,
}

/// Column buffers of `tasks.parquet`: `task_id` (u64), `seed` (u64), `x0`, `v0`,
/// `realization` (u32), one f64 column per sweep axis named by its path, `status` (string),
/// `rhs_evals` (u64), `events` (u64).
#[derive(Debug, Clone)]
pub struct TaskRows {
    schema: SchemaRef,
    task_id: Vec<u64>,
    seed: Vec<u64>,
    x0: Vec<f64>,
    v0: Vec<f64>,
    realization: Vec<u32>,
    axes: Vec<Vec<f64>>,
    status: Vec<String>,
    rhs_evals: Vec<u64>,
    events: Vec<u64>,
}

impl TaskRows {
    /// Buffers for a job whose sweep axes have these names (paths such as
    /// `model.stiffness.sigma_k`), in column order.
    pub fn new(axis_names: &[String]) -> Self {
        TaskRows {
            schema: Self::schema(axis_names),
            task_id: Vec::new(),
            seed: Vec::new(),
            x0: Vec::new(),
            v0: Vec::new(),
            realization: Vec::new(),
            axes: vec![Vec::new(); axis_names.len()],
            status: Vec::new(),
            rhs_evals: Vec::new(),
            events: Vec::new(),
        }
    }

    /// The schema of `tasks.parquet` for these sweep axes.
    pub fn schema(axis_names: &[String]) -> SchemaRef {
        let mut fields = vec![
            Field::new("task_id", DataType::UInt64, false),
            Field::new("seed", DataType::UInt64, false),
            Field::new("x0", DataType::Float64, false),
            Field::new("v0", DataType::Float64, false),
            Field::new("realization", DataType::UInt32, false),
        ];
        fields.extend(axis_names.iter().map(|n| Field::new(n, DataType::Float64, false)));
        fields.extend([
            Field::new("status", DataType::Utf8, false),
            Field::new("rhs_evals", DataType::UInt64, false),
            Field::new("events", DataType::UInt64, false),
        ]);
        Arc::new(Schema::new(fields))
    }

    /// Appends a row. It must have one value per axis.
    pub fn push(&mut self, row: &TaskRow<'_>) {
        assert_eq!(row.axes.len(), self.axes.len(), "one value per sweep axis");
        self.task_id.push(row.task_id);
        self.seed.push(row.seed);
        self.x0.push(row.x0);
        self.v0.push(row.v0);
        self.realization.push(row.realization);
        for (col, &v) in self.axes.iter_mut().zip(row.axes) {
            col.push(v);
        }
        self.status.push(row.status.to_string());
        self.rhs_evals.push(row.rhs_evals);
        self.events.push(row.events);
    }

    pub fn len(&self) -> usize {
        self.task_id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.task_id.is_empty()
    }

    /// The rows as a record batch, leaving the buffers empty.
    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from(std::mem::take(&mut self.task_id))),
            Arc::new(UInt64Array::from(std::mem::take(&mut self.seed))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.x0))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.v0))),
            Arc::new(UInt32Array::from(std::mem::take(&mut self.realization))),
        ];
        for col in &mut self.axes {
            cols.push(Arc::new(Float64Array::from(std::mem::take(col))));
        }
        cols.push(Arc::new(StringArray::from(std::mem::take(&mut self.status))));
        cols.push(Arc::new(UInt64Array::from(std::mem::take(&mut self.rhs_evals))));
        cols.push(Arc::new(UInt64Array::from(std::mem::take(&mut self.events))));
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_columns_sit_between_the_inputs_and_the_results() {
        let mut rows = TaskRows::new(&["model.stiffness.sigma_k".to_string()]);
        rows.push(&TaskRow {
            task_id: 3,
            seed: 9,
            x0: -9.0,
            v0: 1.0,
            realization: 0,
            axes: &[0.25],
            status: "ok",
            rhs_evals: 100,
            events: 4,
        });
        let batch = rows.take_batch();
        let names: Vec<_> = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
        assert_eq!(
            names,
            [
                "task_id",
                "seed",
                "x0",
                "v0",
                "realization",
                "model.stiffness.sigma_k",
                "status",
                "rhs_evals",
                "events"
            ]
        );
        assert_eq!(batch.num_rows(), 1);
        assert!(rows.is_empty());
    }
}

//! Column buffers for the row tables, with their Arrow schemas.

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Rows of `strobe/part-*.parquet`: `task_id` (u64), `n` (u32), `tau`, `x`, `v`.
#[derive(Debug, Default, Clone)]
pub struct StrobeRows {
    task_id: Vec<u64>,
    n: Vec<u32>,
    tau: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
}

impl StrobeRows {
    pub fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("task_id", DataType::UInt64, false),
            Field::new("n", DataType::UInt32, false),
            Field::new("tau", DataType::Float64, false),
            Field::new("x", DataType::Float64, false),
            Field::new("v", DataType::Float64, false),
        ]))
    }

    pub fn push(&mut self, task_id: u64, n: u32, tau: f64, x: f64, v: f64) {
        self.task_id.push(task_id);
        self.n.push(n);
        self.tau.push(tau);
        self.x.push(x);
        self.v.push(v);
    }

    pub fn len(&self) -> usize {
        self.n.len()
    }

    pub fn is_empty(&self) -> bool {
        self.n.is_empty()
    }

    /// The rows as a record batch, leaving the buffer empty.
    pub fn take_batch(&mut self) -> RecordBatch {
        let cols: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from(std::mem::take(&mut self.task_id))),
            Arc::new(UInt32Array::from(std::mem::take(&mut self.n))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.tau))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.x))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.v))),
        ];
        RecordBatch::try_new(Self::schema(), cols).expect("columns match the schema")
    }
}

/// Rows of a dense time series (`gearbif trace --dense`): `tau`, `x`, `v`, and the stiffness `k`.
#[derive(Debug, Default, Clone)]
pub struct SeriesRows {
    tau: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
    k: Vec<f64>,
}

impl SeriesRows {
    pub fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("tau", DataType::Float64, false),
            Field::new("x", DataType::Float64, false),
            Field::new("v", DataType::Float64, false),
            Field::new("k", DataType::Float64, false),
        ]))
    }

    pub fn push(&mut self, tau: f64, x: f64, v: f64, k: f64) {
        self.tau.push(tau);
        self.x.push(x);
        self.v.push(v);
        self.k.push(k);
    }

    pub fn len(&self) -> usize {
        self.tau.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tau.is_empty()
    }

    /// The time of the last row.
    pub fn last_tau(&self) -> Option<f64> {
        self.tau.last().copied()
    }

    /// Sets every row's `k` to `k_of(tau)`.
    pub fn map_k(&mut self, k_of: impl Fn(f64) -> f64) {
        for (k, &tau) in self.k.iter_mut().zip(&self.tau) {
            *k = k_of(tau);
        }
    }

    /// The rows as a record batch, leaving the buffer empty.
    pub fn take_batch(&mut self) -> RecordBatch {
        let cols: Vec<ArrayRef> = vec![
            Arc::new(Float64Array::from(std::mem::take(&mut self.tau))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.x))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.v))),
            Arc::new(Float64Array::from(std::mem::take(&mut self.k))),
        ];
        RecordBatch::try_new(Self::schema(), cols).expect("columns match the schema")
    }
}

//! Rows of `hysteresis.parquet` (SPEC §8): the intervals of a followed axis where the up and
//! down chains of one start sit on different attractors.

use arrow_array::builder::{Float64Builder, StringBuilder, UInt32Builder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// One interval of one start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HysteresisRow<'a> {
    /// The followed axis's path.
    pub path: &'a str,
    /// Its values at the interval's first and last sweep points (`from ≤ to` in file order).
    pub from: f64,
    pub to: f64,
    /// Sweep points in the interval.
    pub points: u32,
    /// The start: its group (see the chains of the job), chains, initial condition, realization.
    pub group: u64,
    pub chain_up: u64,
    pub chain_down: u64,
    pub x0: f64,
    pub v0: f64,
    pub realization: u32,
    /// The values of the other sweep axes, in the order of [`HysteresisRows::new`]'s names.
    pub axes: &'a [f64],
    pub up_attractor_id: u32,
    pub up_label: &'a str,
    pub down_attractor_id: u32,
    pub down_label: &'a str,
    /// The period of each side's attractor (periodic ones).
    pub up_period: Option<u32>,
    pub down_period: Option<u32>,
}

/// Column buffers of `hysteresis.parquet`: `path`, `from`, `to`, `points`, `group`,
/// `chain_up`, `chain_down`, `x0`, `v0`, `realization`, one f64 column per other sweep axis,
/// `up_attractor_id`, `up_label`, `down_attractor_id`, `down_label`, `up_period`, `down_period`.
#[derive(Debug)]
pub struct HysteresisRows {
    schema: SchemaRef,
    path: StringBuilder,
    from: Float64Builder,
    to: Float64Builder,
    points: UInt32Builder,
    group: UInt64Builder,
    chain_up: UInt64Builder,
    chain_down: UInt64Builder,
    x0: Float64Builder,
    v0: Float64Builder,
    realization: UInt32Builder,
    axes: Vec<Float64Builder>,
    up_attractor_id: UInt32Builder,
    up_label: StringBuilder,
    down_attractor_id: UInt32Builder,
    down_label: StringBuilder,
    up_period: UInt32Builder,
    down_period: UInt32Builder,
}

impl HysteresisRows {
    /// Buffers for a job whose other (not followed) axes have these names.
    pub fn new(axis_names: &[String]) -> Self {
        HysteresisRows {
            schema: Self::schema(axis_names),
            path: StringBuilder::new(),
            from: Float64Builder::new(),
            to: Float64Builder::new(),
            points: UInt32Builder::new(),
            group: UInt64Builder::new(),
            chain_up: UInt64Builder::new(),
            chain_down: UInt64Builder::new(),
            x0: Float64Builder::new(),
            v0: Float64Builder::new(),
            realization: UInt32Builder::new(),
            axes: (0..axis_names.len()).map(|_| Float64Builder::new()).collect(),
            up_attractor_id: UInt32Builder::new(),
            up_label: StringBuilder::new(),
            down_attractor_id: UInt32Builder::new(),
            down_label: StringBuilder::new(),
            up_period: UInt32Builder::new(),
            down_period: UInt32Builder::new(),
        }
    }

    pub fn schema(axis_names: &[String]) -> SchemaRef {
        let mut fields = vec![
            Field::new("path", DataType::Utf8, false),
            Field::new("from", DataType::Float64, false),
            Field::new("to", DataType::Float64, false),
            Field::new("points", DataType::UInt32, false),
            Field::new("group", DataType::UInt64, false),
            Field::new("chain_up", DataType::UInt64, false),
            Field::new("chain_down", DataType::UInt64, false),
            Field::new("x0", DataType::Float64, false),
            Field::new("v0", DataType::Float64, false),
            Field::new("realization", DataType::UInt32, false),
        ];
        fields.extend(axis_names.iter().map(|n| Field::new(n, DataType::Float64, false)));
        fields.extend([
            Field::new("up_attractor_id", DataType::UInt32, false),
            Field::new("up_label", DataType::Utf8, false),
            Field::new("down_attractor_id", DataType::UInt32, false),
            Field::new("down_label", DataType::Utf8, false),
            Field::new("up_period", DataType::UInt32, true),
            Field::new("down_period", DataType::UInt32, true),
        ]);
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &HysteresisRow<'_>) {
        assert_eq!(r.axes.len(), self.axes.len(), "one value per other sweep axis");
        self.path.append_value(r.path);
        self.from.append_value(r.from);
        self.to.append_value(r.to);
        self.points.append_value(r.points);
        self.group.append_value(r.group);
        self.chain_up.append_value(r.chain_up);
        self.chain_down.append_value(r.chain_down);
        self.x0.append_value(r.x0);
        self.v0.append_value(r.v0);
        self.realization.append_value(r.realization);
        for (col, &v) in self.axes.iter_mut().zip(r.axes) {
            col.append_value(v);
        }
        self.up_attractor_id.append_value(r.up_attractor_id);
        self.up_label.append_value(r.up_label);
        self.down_attractor_id.append_value(r.down_attractor_id);
        self.down_label.append_value(r.down_label);
        self.up_period.append_option(r.up_period);
        self.down_period.append_option(r.down_period);
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(self.path.finish()),
            Arc::new(self.from.finish()),
            Arc::new(self.to.finish()),
            Arc::new(self.points.finish()),
            Arc::new(self.group.finish()),
            Arc::new(self.chain_up.finish()),
            Arc::new(self.chain_down.finish()),
            Arc::new(self.x0.finish()),
            Arc::new(self.v0.finish()),
            Arc::new(self.realization.finish()),
        ];
        for col in &mut self.axes {
            cols.push(Arc::new(col.finish()));
        }
        cols.extend::<[ArrayRef; 6]>([
            Arc::new(self.up_attractor_id.finish()),
            Arc::new(self.up_label.finish()),
            Arc::new(self.down_attractor_id.finish()),
            Arc::new(self.down_label.finish()),
            Arc::new(self.up_period.finish()),
            Arc::new(self.down_period.finish()),
        ]);
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

//! Rows of `windows.parquet` and `attractors.parquet`.

use crate::task_table::finite;
use arrow_array::builder::{
    BooleanBuilder, Float64Builder, ListBuilder, StringBuilder, UInt32Builder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Rows of `windows.parquet`: `task_id` (u64), `window` (u32), `label`, `attractor_id` (u32,
/// null when no reference attractor is near), `ftle` (per unit τ).
#[derive(Debug, Default)]
pub struct WindowRows {
    task_id: UInt64Builder,
    window: UInt32Builder,
    label: StringBuilder,
    attractor_id: UInt32Builder,
    ftle: Float64Builder,
    len: usize,
}

impl WindowRows {
    pub fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("task_id", DataType::UInt64, false),
            Field::new("window", DataType::UInt32, false),
            Field::new("label", DataType::Utf8, false),
            Field::new("attractor_id", DataType::UInt32, true),
            Field::new("ftle", DataType::Float64, true),
        ]))
    }

    pub fn push(&mut self, task_id: u64, window: u32, label: &str, attractor_id: Option<u32>, ftle: f64) {
        self.task_id.append_value(task_id);
        self.window.append_value(window);
        self.label.append_value(label);
        self.attractor_id.append_option(attractor_id);
        self.ftle.append_option(finite(Some(ftle)));
        self.len += 1;
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let cols: Vec<ArrayRef> = vec![
            Arc::new(self.task_id.finish()),
            Arc::new(self.window.finish()),
            Arc::new(self.label.finish()),
            Arc::new(self.attractor_id.finish()),
            Arc::new(self.ftle.finish()),
        ];
        self.len = 0;
        RecordBatch::try_new(Self::schema(), cols).expect("columns match the schema")
    }
}

/// One attractor of the catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct AttractorRow<'a> {
    pub attractor_id: u32,
    /// `attractor` (found by the job's trajectories) or `reference` (of the ideal gear at the
    /// same parameters, for the windows of noisy runs).
    pub kind: &'a str,
    pub label: &'a str,
    pub period: Option<u32>,
    /// The sweep point's axis values.
    pub axes: &'a [f64],
    /// Trajectories of the job on it.
    pub members: u64,
    /// `members` over the sweep point's trajectories, and its binomial standard error.
    pub basin_fraction: Option<f64>,
    pub basin_stderr: Option<f64>,
    /// Its points on the section: the orbit (periodic), or the centres of its cells.
    pub x: &'a [f64],
    pub v: &'a [f64],
    pub lyapunov_max: Option<f64>,
    /// Floquet multipliers (periodic orbits): real and imaginary parts.
    pub multipliers: Option<[(f64, f64); 2]>,
    /// Whether Newton's shooting converged on the orbit.
    pub refined: Option<bool>,
    /// Matched along the axis of births and deaths: no attractor of this id at the previous
    /// point (`born`) or at the next (`dies`); false at the axis's ends.
    pub born: bool,
    pub dies: bool,
}

/// Rows of `attractors.parquet`; see [`AttractorRow`] for the columns.
#[derive(Debug)]
pub struct AttractorRows {
    schema: SchemaRef,
    attractor_id: UInt32Builder,
    kind: StringBuilder,
    label: StringBuilder,
    period: UInt32Builder,
    axes: Vec<Float64Builder>,
    members: UInt64Builder,
    basin_fraction: Float64Builder,
    basin_stderr: Float64Builder,
    x: ListBuilder<Float64Builder>,
    v: ListBuilder<Float64Builder>,
    lyapunov_max: Float64Builder,
    multiplier_re: ListBuilder<Float64Builder>,
    multiplier_im: ListBuilder<Float64Builder>,
    refined: BooleanBuilder,
    born: BooleanBuilder,
    dies: BooleanBuilder,
}

fn list(name: &str, nullable: bool) -> Field {
    Field::new(name, DataType::List(Arc::new(Field::new("item", DataType::Float64, true))), nullable)
}

impl AttractorRows {
    pub fn new(axis_names: &[String]) -> Self {
        AttractorRows {
            schema: Self::schema(axis_names),
            attractor_id: UInt32Builder::new(),
            kind: StringBuilder::new(),
            label: StringBuilder::new(),
            period: UInt32Builder::new(),
            axes: (0..axis_names.len()).map(|_| Float64Builder::new()).collect(),
            members: UInt64Builder::new(),
            basin_fraction: Float64Builder::new(),
            basin_stderr: Float64Builder::new(),
            x: ListBuilder::new(Float64Builder::new()),
            v: ListBuilder::new(Float64Builder::new()),
            lyapunov_max: Float64Builder::new(),
            multiplier_re: ListBuilder::new(Float64Builder::new()),
            multiplier_im: ListBuilder::new(Float64Builder::new()),
            refined: BooleanBuilder::new(),
            born: BooleanBuilder::new(),
            dies: BooleanBuilder::new(),
        }
    }

    pub fn schema(axis_names: &[String]) -> SchemaRef {
        let mut fields = vec![
            Field::new("attractor_id", DataType::UInt32, false),
            Field::new("kind", DataType::Utf8, false),
            Field::new("label", DataType::Utf8, false),
            Field::new("period", DataType::UInt32, true),
        ];
        fields.extend(axis_names.iter().map(|n| Field::new(n, DataType::Float64, false)));
        fields.extend([
            Field::new("members", DataType::UInt64, false),
            Field::new("basin_fraction", DataType::Float64, true),
            Field::new("basin_stderr", DataType::Float64, true),
            list("x", false),
            list("v", false),
            Field::new("lyapunov_max", DataType::Float64, true),
            list("multiplier_re", true),
            list("multiplier_im", true),
            Field::new("refined", DataType::Boolean, true),
            Field::new("born", DataType::Boolean, false),
            Field::new("dies", DataType::Boolean, false),
        ]);
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &AttractorRow<'_>) {
        assert_eq!(r.axes.len(), self.axes.len(), "one value per sweep axis");
        self.attractor_id.append_value(r.attractor_id);
        self.kind.append_value(r.kind);
        self.label.append_value(r.label);
        self.period.append_option(r.period);
        for (col, &v) in self.axes.iter_mut().zip(r.axes) {
            col.append_value(v);
        }
        self.members.append_value(r.members);
        self.basin_fraction.append_option(finite(r.basin_fraction));
        self.basin_stderr.append_option(finite(r.basin_stderr));
        self.x.values().append_slice(r.x);
        self.x.append(true);
        self.v.values().append_slice(r.v);
        self.v.append(true);
        self.lyapunov_max.append_option(finite(r.lyapunov_max));
        match r.multipliers {
            Some(m) => {
                for (b, f) in [(&mut self.multiplier_re, 0), (&mut self.multiplier_im, 1)] {
                    for &(re, im) in &m {
                        b.values().append_option(finite(Some(if f == 0 { re } else { im })));
                    }
                    b.append(true);
                }
            }
            None => {
                self.multiplier_re.append(false);
                self.multiplier_im.append(false);
            }
        }
        self.refined.append_option(r.refined);
        self.born.append_value(r.born);
        self.dies.append_value(r.dies);
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(self.attractor_id.finish()),
            Arc::new(self.kind.finish()),
            Arc::new(self.label.finish()),
            Arc::new(self.period.finish()),
        ];
        for col in &mut self.axes {
            cols.push(Arc::new(col.finish()));
        }
        cols.extend::<[ArrayRef; 11]>([
            Arc::new(self.members.finish()),
            Arc::new(self.basin_fraction.finish()),
            Arc::new(self.basin_stderr.finish()),
            Arc::new(self.x.finish()),
            Arc::new(self.v.finish()),
            Arc::new(self.lyapunov_max.finish()),
            Arc::new(self.multiplier_re.finish()),
            Arc::new(self.multiplier_im.finish()),
            Arc::new(self.refined.finish()),
            Arc::new(self.born.finish()),
            Arc::new(self.dies.finish()),
        ]);
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

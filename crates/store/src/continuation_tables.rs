//! Rows of `branches.parquet` and `special_points.parquet` (SPEC §9): continued periodic
//! orbits, one row per point of a branch, and the special points found on the branches.

use crate::task_table::finite;
use arrow_array::builder::{BooleanBuilder, Float64Builder, ListBuilder, StringBuilder, UInt32Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

fn list(name: &str) -> Field {
    Field::new(name, DataType::List(Arc::new(Field::new("item", DataType::Float64, true))), false)
}

/// What a row of either table says of its orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitColumns<'a> {
    pub branch_id: u32,
    pub point: u32,
    /// The continued parameter's value (its column is named by its path).
    pub parameter: f64,
    pub period: u32,
    /// The orbit's strobe points, starting from the one with the largest `x`.
    pub x: &'a [f64],
    pub v: &'a [f64],
    /// The Floquet multipliers `(re, im)`.
    pub multipliers: [(f64, f64); 2],
}

/// The fields from the parameter's column to `multiplier_im`, shared by both tables.
fn orbit_fields(parameter: &str) -> [Field; 6] {
    [
        Field::new(parameter, DataType::Float64, false),
        Field::new("period", DataType::UInt32, false),
        list("x"),
        list("v"),
        list("multiplier_re"),
        list("multiplier_im"),
    ]
}

/// The columns both tables share, in their order.
struct OrbitBuilders {
    branch_id: UInt32Builder,
    point: UInt32Builder,
    parameter: Float64Builder,
    period: UInt32Builder,
    x: ListBuilder<Float64Builder>,
    v: ListBuilder<Float64Builder>,
    multiplier_re: ListBuilder<Float64Builder>,
    multiplier_im: ListBuilder<Float64Builder>,
}

impl OrbitBuilders {
    fn new() -> Self {
        OrbitBuilders {
            branch_id: UInt32Builder::new(),
            point: UInt32Builder::new(),
            parameter: Float64Builder::new(),
            period: UInt32Builder::new(),
            x: ListBuilder::new(Float64Builder::new()),
            v: ListBuilder::new(Float64Builder::new()),
            multiplier_re: ListBuilder::new(Float64Builder::new()),
            multiplier_im: ListBuilder::new(Float64Builder::new()),
        }
    }

    /// The columns from the parameter to `multiplier_im`, in their order.
    fn finish_orbit(&mut self) -> [ArrayRef; 6] {
        [
            Arc::new(self.parameter.finish()),
            Arc::new(self.period.finish()),
            Arc::new(self.x.finish()),
            Arc::new(self.v.finish()),
            Arc::new(self.multiplier_re.finish()),
            Arc::new(self.multiplier_im.finish()),
        ]
    }

    fn push(&mut self, o: &OrbitColumns<'_>) {
        self.branch_id.append_value(o.branch_id);
        self.point.append_value(o.point);
        self.parameter.append_value(o.parameter);
        self.period.append_value(o.period);
        for (b, values) in [(&mut self.x, o.x), (&mut self.v, o.v)] {
            for &x in values {
                b.values().append_option(finite(Some(x)));
            }
            b.append(true);
        }
        for &(re, im) in &o.multipliers {
            self.multiplier_re.values().append_option(finite(Some(re)));
            self.multiplier_im.values().append_option(finite(Some(im)));
        }
        self.multiplier_re.append(true);
        self.multiplier_im.append(true);
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchRow<'a> {
    pub orbit: OrbitColumns<'a>,
    /// The branch this one was switched to from (at a period doubling), if any.
    pub parent_branch: Option<u32>,
    pub stable: bool,
    /// Over the whole orbit (the continuous trajectory).
    pub x_min: f64,
    pub x_max: f64,
    /// `no-impact`, `single-sided` or `double-sided` (SPEC §10).
    pub regime: &'a str,
    /// Crossings of `x = 0` and of `x = −η`, both ways, per `p` periods.
    pub crossings_drive: u32,
    pub crossings_back: u32,
    pub newton_iterations: u32,
    /// `|F^p(y) − y|∞` at the point.
    pub residual: f64,
    /// `det M`, which Liouville's formula fixes at `exp(−(2ζ/ω)·2πp)`.
    pub det_m: f64,
}

/// Rows of `branches.parquet`.
pub struct BranchRows {
    schema: SchemaRef,
    orbit: OrbitBuilders,
    parent_branch: UInt32Builder,
    stable: BooleanBuilder,
    x_min: Float64Builder,
    x_max: Float64Builder,
    regime: StringBuilder,
    crossings_drive: UInt32Builder,
    crossings_back: UInt32Builder,
    newton_iterations: UInt32Builder,
    residual: Float64Builder,
    det_m: Float64Builder,
}

impl BranchRows {
    /// The rows of a continuation in `parameter` (the path that names its column).
    pub fn new(parameter: &str) -> Self {
        BranchRows {
            schema: Self::schema(parameter),
            orbit: OrbitBuilders::new(),
            parent_branch: UInt32Builder::new(),
            stable: BooleanBuilder::new(),
            x_min: Float64Builder::new(),
            x_max: Float64Builder::new(),
            regime: StringBuilder::new(),
            crossings_drive: UInt32Builder::new(),
            crossings_back: UInt32Builder::new(),
            newton_iterations: UInt32Builder::new(),
            residual: Float64Builder::new(),
            det_m: Float64Builder::new(),
        }
    }

    pub fn schema(parameter: &str) -> SchemaRef {
        let mut fields = vec![
            Field::new("branch_id", DataType::UInt32, false),
            Field::new("point", DataType::UInt32, false),
            Field::new("parent_branch", DataType::UInt32, true),
        ];
        fields.extend(orbit_fields(parameter));
        fields.extend([
            Field::new("stable", DataType::Boolean, false),
            Field::new("x_min", DataType::Float64, true),
            Field::new("x_max", DataType::Float64, true),
            Field::new("regime", DataType::Utf8, false),
            Field::new("crossings_drive", DataType::UInt32, false),
            Field::new("crossings_back", DataType::UInt32, false),
            Field::new("newton_iterations", DataType::UInt32, false),
            Field::new("residual", DataType::Float64, true),
            Field::new("det_m", DataType::Float64, true),
        ]);
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &BranchRow<'_>) {
        self.orbit.push(&r.orbit);
        self.parent_branch.append_option(r.parent_branch);
        self.stable.append_value(r.stable);
        self.x_min.append_option(finite(Some(r.x_min)));
        self.x_max.append_option(finite(Some(r.x_max)));
        self.regime.append_value(r.regime);
        self.crossings_drive.append_value(r.crossings_drive);
        self.crossings_back.append_value(r.crossings_back);
        self.newton_iterations.append_value(r.newton_iterations);
        self.residual.append_option(finite(Some(r.residual)));
        self.det_m.append_option(finite(Some(r.det_m)));
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let o = &mut self.orbit;
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(o.branch_id.finish()),
            Arc::new(o.point.finish()),
            Arc::new(self.parent_branch.finish()),
        ];
        cols.extend(o.finish_orbit());
        cols.extend::<[ArrayRef; 9]>([
            Arc::new(self.stable.finish()),
            Arc::new(self.x_min.finish()),
            Arc::new(self.x_max.finish()),
            Arc::new(self.regime.finish()),
            Arc::new(self.crossings_drive.finish()),
            Arc::new(self.crossings_back.finish()),
            Arc::new(self.newton_iterations.finish()),
            Arc::new(self.residual.finish()),
            Arc::new(self.det_m.finish()),
        ]);
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

/// Rows of `special_points.parquet`: the shared orbit columns with `kind` after `point`, and
/// `detail` (which flank grazes, why a branch ends, which branch a doubling switched to).
pub struct SpecialPointRows {
    schema: SchemaRef,
    orbit: OrbitBuilders,
    kind: StringBuilder,
    detail: StringBuilder,
}

impl SpecialPointRows {
    pub fn new(parameter: &str) -> Self {
        SpecialPointRows {
            schema: Self::schema(parameter),
            orbit: OrbitBuilders::new(),
            kind: StringBuilder::new(),
            detail: StringBuilder::new(),
        }
    }

    pub fn schema(parameter: &str) -> SchemaRef {
        let mut fields = vec![
            Field::new("branch_id", DataType::UInt32, false),
            Field::new("point", DataType::UInt32, false),
            Field::new("kind", DataType::Utf8, false),
        ];
        fields.extend(orbit_fields(parameter));
        fields.push(Field::new("detail", DataType::Utf8, false));
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, orbit: &OrbitColumns<'_>, kind: &str, detail: &str) {
        self.orbit.push(orbit);
        self.kind.append_value(kind);
        self.detail.append_value(detail);
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let o = &mut self.orbit;
        let mut cols: Vec<ArrayRef> =
            vec![Arc::new(o.branch_id.finish()), Arc::new(o.point.finish()), Arc::new(self.kind.finish())];
        cols.extend(o.finish_orbit());
        cols.push(Arc::new(self.detail.finish()));
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

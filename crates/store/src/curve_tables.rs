//! Rows of `curves.parquet` and `codim2_points.parquet` (SPEC §11): the curves of special
//! points continued in two parameters, one row per point, and the codimension-two points on
//! them. The orbit columns follow `branches.parquet`: `x`, `v` are lists (the orbit's strobe
//! points from the one with the largest `x`), `multiplier_re`, `multiplier_im` lists of two.

use crate::task_table::finite;
use arrow_array::builder::{Float64Builder, ListBuilder, StringBuilder, UInt32Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

fn list(name: &str, item: DataType) -> Field {
    Field::new(name, DataType::List(Arc::new(Field::new("item", item, true))), false)
}

/// What a row of either table says of its orbit, at `(λ1, λ2)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneOrbit<'a> {
    /// The two parameters' values (their columns are named by their paths).
    pub parameters: [f64; 2],
    pub period: u32,
    pub x: &'a [f64],
    pub v: &'a [f64],
    pub multipliers: [(f64, f64); 2],
}

struct PlaneBuilders {
    parameters: [Float64Builder; 2],
    period: UInt32Builder,
    x: ListBuilder<Float64Builder>,
    v: ListBuilder<Float64Builder>,
    multiplier_re: ListBuilder<Float64Builder>,
    multiplier_im: ListBuilder<Float64Builder>,
}

impl PlaneBuilders {
    fn new() -> Self {
        PlaneBuilders {
            parameters: [Float64Builder::new(), Float64Builder::new()],
            period: UInt32Builder::new(),
            x: ListBuilder::new(Float64Builder::new()),
            v: ListBuilder::new(Float64Builder::new()),
            multiplier_re: ListBuilder::new(Float64Builder::new()),
            multiplier_im: ListBuilder::new(Float64Builder::new()),
        }
    }

    fn fields(parameters: [&str; 2]) -> [Field; 7] {
        [
            Field::new("period", DataType::UInt32, false),
            Field::new(parameters[0], DataType::Float64, false),
            Field::new(parameters[1], DataType::Float64, false),
            list("x", DataType::Float64),
            list("v", DataType::Float64),
            list("multiplier_re", DataType::Float64),
            list("multiplier_im", DataType::Float64),
        ]
    }

    fn push(&mut self, o: &PlaneOrbit<'_>) {
        self.period.append_value(o.period);
        for (b, v) in self.parameters.iter_mut().zip(o.parameters) {
            b.append_value(v);
        }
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

    fn finish(&mut self) -> [ArrayRef; 7] {
        let [a, b] = &mut self.parameters;
        [
            Arc::new(self.period.finish()),
            Arc::new(a.finish()),
            Arc::new(b.finish()),
            Arc::new(self.x.finish()),
            Arc::new(self.v.finish()),
            Arc::new(self.multiplier_re.finish()),
            Arc::new(self.multiplier_im.finish()),
        ]
    }
}

/// One point of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveRow<'a> {
    pub curve_id: u32,
    pub point: u32,
    /// `fold`, `period-doubling` or `grazing`.
    pub kind: &'a str,
    pub orbit: PlaneOrbit<'a>,
    /// The special point of the one-parameter run the curve grew from.
    pub from_branch: u32,
    pub from_point: u32,
    /// The defining condition's value: `det(M − I)`, `det(M + I)` or the grazing margin.
    pub condition: f64,
    /// `det M`, which Liouville's formula fixes at `exp(−(2ζ/ω)·2πp)`.
    pub det_m: f64,
    /// `|F^p(y) − y|∞`.
    pub residual: f64,
    pub crossings_drive: u32,
    pub crossings_back: u32,
    /// On a period-doubling curve, the coefficient `c` of the doubling's normal form
    /// `η ↦ −η + c η³` (positive: supercritical); `None` on other curves and where it could not
    /// be computed (next to a grazing).
    pub flip_coefficient: Option<f64>,
}

/// Rows of `curves.parquet`.
pub struct CurveRows {
    schema: SchemaRef,
    curve_id: UInt32Builder,
    point: UInt32Builder,
    kind: StringBuilder,
    orbit: PlaneBuilders,
    from_branch: UInt32Builder,
    from_point: UInt32Builder,
    condition: Float64Builder,
    det_m: Float64Builder,
    residual: Float64Builder,
    crossings_drive: UInt32Builder,
    crossings_back: UInt32Builder,
    flip_coefficient: Float64Builder,
}

impl CurveRows {
    /// The rows of curves in `parameters` (the paths that name their columns).
    pub fn new(parameters: [&str; 2]) -> Self {
        CurveRows {
            schema: Self::schema(parameters),
            curve_id: UInt32Builder::new(),
            point: UInt32Builder::new(),
            kind: StringBuilder::new(),
            orbit: PlaneBuilders::new(),
            from_branch: UInt32Builder::new(),
            from_point: UInt32Builder::new(),
            condition: Float64Builder::new(),
            det_m: Float64Builder::new(),
            residual: Float64Builder::new(),
            crossings_drive: UInt32Builder::new(),
            crossings_back: UInt32Builder::new(),
            flip_coefficient: Float64Builder::new(),
        }
    }

    pub fn schema(parameters: [&str; 2]) -> SchemaRef {
        let mut fields = vec![
            Field::new("curve_id", DataType::UInt32, false),
            Field::new("point", DataType::UInt32, false),
            Field::new("kind", DataType::Utf8, false),
        ];
        fields.extend(PlaneBuilders::fields(parameters));
        fields.extend([
            Field::new("from_branch", DataType::UInt32, false),
            Field::new("from_point", DataType::UInt32, false),
            Field::new("condition", DataType::Float64, true),
            Field::new("det_m", DataType::Float64, true),
            Field::new("residual", DataType::Float64, true),
            Field::new("crossings_drive", DataType::UInt32, false),
            Field::new("crossings_back", DataType::UInt32, false),
            Field::new("flip_coefficient", DataType::Float64, true),
        ]);
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &CurveRow<'_>) {
        self.curve_id.append_value(r.curve_id);
        self.point.append_value(r.point);
        self.kind.append_value(r.kind);
        self.orbit.push(&r.orbit);
        self.from_branch.append_value(r.from_branch);
        self.from_point.append_value(r.from_point);
        self.condition.append_option(finite(Some(r.condition)));
        self.det_m.append_option(finite(Some(r.det_m)));
        self.residual.append_option(finite(Some(r.residual)));
        self.crossings_drive.append_value(r.crossings_drive);
        self.crossings_back.append_value(r.crossings_back);
        self.flip_coefficient.append_option(finite(r.flip_coefficient));
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(self.curve_id.finish()),
            Arc::new(self.point.finish()),
            Arc::new(self.kind.finish()),
        ];
        cols.extend(self.orbit.finish());
        cols.extend::<[ArrayRef; 8]>([
            Arc::new(self.from_branch.finish()),
            Arc::new(self.from_point.finish()),
            Arc::new(self.condition.finish()),
            Arc::new(self.det_m.finish()),
            Arc::new(self.residual.finish()),
            Arc::new(self.crossings_drive.finish()),
            Arc::new(self.crossings_back.finish()),
            Arc::new(self.flip_coefficient.finish()),
        ]);
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

/// One codimension-two point.
#[derive(Debug, Clone, PartialEq)]
pub struct Codim2Row<'a> {
    /// `cusp`, `degenerate-period-doubling`, `fold-grazing`, `period-doubling-grazing`,
    /// `double-grazing`, `grazing-end` or `end`.
    pub kind: &'a str,
    pub orbit: PlaneOrbit<'a>,
    /// The curves that meet there (`curve_id`s of `curves.parquet`).
    pub curve_ids: &'a [u32],
    /// The curve row it is: `(curve_id, point)` of the first curve.
    pub curve_point: (u32, u32),
    /// Which conditions meet, or why a curve ends.
    pub detail: &'a str,
}

/// Rows of `codim2_points.parquet`.
pub struct Codim2Rows {
    schema: SchemaRef,
    kind: StringBuilder,
    orbit: PlaneBuilders,
    curve_ids: ListBuilder<UInt32Builder>,
    curve_id: UInt32Builder,
    point: UInt32Builder,
    detail: StringBuilder,
}

impl Codim2Rows {
    pub fn new(parameters: [&str; 2]) -> Self {
        Codim2Rows {
            schema: Self::schema(parameters),
            kind: StringBuilder::new(),
            orbit: PlaneBuilders::new(),
            curve_ids: ListBuilder::new(UInt32Builder::new()),
            curve_id: UInt32Builder::new(),
            point: UInt32Builder::new(),
            detail: StringBuilder::new(),
        }
    }

    pub fn schema(parameters: [&str; 2]) -> SchemaRef {
        let mut fields = vec![Field::new("kind", DataType::Utf8, false)];
        fields.extend(PlaneBuilders::fields(parameters));
        fields.extend([
            list("curve_ids", DataType::UInt32),
            Field::new("curve_id", DataType::UInt32, false),
            Field::new("point", DataType::UInt32, false),
            Field::new("detail", DataType::Utf8, false),
        ]);
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &Codim2Row<'_>) {
        self.kind.append_value(r.kind);
        self.orbit.push(&r.orbit);
        for &c in r.curve_ids {
            self.curve_ids.values().append_value(c);
        }
        self.curve_ids.append(true);
        self.curve_id.append_value(r.curve_point.0);
        self.point.append_value(r.curve_point.1);
        self.detail.append_value(r.detail);
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = vec![Arc::new(self.kind.finish())];
        cols.extend(self.orbit.finish());
        cols.extend::<[ArrayRef; 4]>([
            Arc::new(self.curve_ids.finish()),
            Arc::new(self.curve_id.finish()),
            Arc::new(self.point.finish()),
            Arc::new(self.detail.finish()),
        ]);
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

//! Rows of `reconcile.parquet` (SPEC §11): each event of a sweep (a hysteresis end, a change
//! between neighbouring sweep points or cells) with what explains it, and each stable stretch
//! of a continued branch with the sweep attractor on it.

use arrow_array::builder::{Float64Builder, StringBuilder, UInt32Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// What one side of an event was: the sweep's attractor there (or the branch's orbit).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EventSide {
    pub attractor_id: Option<u32>,
    pub label: Option<String>,
    pub period: Option<u32>,
    pub regime: Option<String>,
}

/// One row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReconcileRow {
    /// `hysteresis-start`, `hysteresis-end`, `regime-change`, `period-change`, `label-change`,
    /// `attractor-change`, `cell-regime-change`, `cell-period-change` or `branch-stretch`.
    pub event: String,
    /// The path of the parameter the event lies along.
    pub parameter: String,
    /// The two sweep values the event lies between (in the chain's order), or a stretch's ends.
    pub from_value: f64,
    pub to_value: f64,
    /// A two-axis sweep's other parameter and its value (the cells' row or column).
    pub other_parameter: Option<String>,
    pub other_value: Option<f64>,
    /// The start the event was seen from (one-parameter events).
    pub x0: Option<f64>,
    pub v0: Option<f64>,
    pub realization: Option<u32>,
    /// `up` or `down` for a follow job's chains.
    pub direction: Option<String>,
    pub from: EventSide,
    pub to: EventSide,
    /// The special point's kind, a curve's kind, `likely-boundary-crisis`, `unexplained`;
    /// for a stretch `seen`, `not-seen` or `not-sampled`.
    pub explained_by: String,
    pub special_point_value: Option<f64>,
    /// From the special point (or curve) to the event's interval, in the parameter (in cells
    /// for a curve).
    pub distance: Option<f64>,
    /// The continuation directory it came from (as given), its branch and point, or its curve.
    pub continuation: Option<String>,
    pub branch_id: Option<u32>,
    pub special_point: Option<u32>,
    pub curve_id: Option<u32>,
    /// A stretch: the sweep values inside it, and those where its orbit was found.
    pub sampled: Option<u32>,
    pub seen: Option<u32>,
    /// Why an event is `unexplained` (or only `likely-boundary-crisis`), and what else the
    /// reader should know of it (an unresolved task between its two values).
    pub reason: Option<String>,
    /// The unresolved tasks (or cells) of the line between the event's two values: the event is
    /// somewhere between them, not nearer either.
    pub unresolved_between: Option<u32>,
    /// A located `boundary-crisis`: its parameter's bracket, the value nearest the crisis where
    /// the chaotic attractor survived long runs from every start, and the one where it escaped.
    pub crisis_survives: Option<f64>,
    pub crisis_escapes: Option<f64>,
}

/// Column buffers of `reconcile.parquet`.
#[derive(Debug)]
pub struct ReconcileRows {
    schema: SchemaRef,
    strings: Vec<StringBuilder>,
    floats: Vec<Float64Builder>,
    ints: Vec<UInt32Builder>,
}

/// The columns by type, in the order of the schema's groups.
const STRINGS: [(&str, bool); 11] = [
    ("event", false),
    ("parameter", false),
    ("other_parameter", true),
    ("direction", true),
    ("from_label", true),
    ("to_label", true),
    ("from_regime", true),
    ("to_regime", true),
    ("explained_by", false),
    ("continuation", true),
    ("reason", true),
];
const FLOATS: [&str; 9] = [
    "from_value",
    "to_value",
    "other_value",
    "x0",
    "v0",
    "special_point_value",
    "distance",
    "crisis_survives",
    "crisis_escapes",
];
const INTS: [&str; 11] = [
    "realization",
    "from_attractor",
    "to_attractor",
    "from_period",
    "to_period",
    "branch_id",
    "special_point",
    "curve_id",
    "sampled",
    "seen",
    "unresolved_between",
];

impl Default for ReconcileRows {
    fn default() -> Self {
        ReconcileRows {
            schema: Self::schema(),
            strings: (0..STRING_COLS).map(|_| StringBuilder::new()).collect(),
            floats: (0..FLOAT_COLS).map(|_| Float64Builder::new()).collect(),
            ints: (0..INTS.len()).map(|_| UInt32Builder::new()).collect(),
        }
    }
}

const STRING_COLS: usize = STRINGS.len();
const FLOAT_COLS: usize = FLOATS.len();

impl ReconcileRows {
    /// `event`, `parameter`, `other_parameter`, `direction`, `from_label`, `to_label`,
    /// `from_regime`, `to_regime`, `explained_by`, `continuation`, `reason` (strings); `from_value`,
    /// `to_value`, `other_value`, `x0`, `v0`, `special_point_value`, `distance`, `crisis_survives`,
    /// `crisis_escapes` (f64);
    /// `realization`, `from_attractor`, `to_attractor`, `from_period`, `to_period`,
    /// `branch_id`, `special_point`, `curve_id`, `sampled`, `seen`, `unresolved_between` (u32).
    pub fn schema() -> SchemaRef {
        let mut fields: Vec<Field> =
            STRINGS.iter().map(|&(n, null)| Field::new(n, DataType::Utf8, null)).collect();
        fields.extend(FLOATS.iter().enumerate().map(|(i, &n)| Field::new(n, DataType::Float64, i > 1)));
        fields.extend(INTS.iter().map(|&n| Field::new(n, DataType::UInt32, true)));
        Arc::new(Schema::new(fields))
    }

    pub fn push(&mut self, r: &ReconcileRow) {
        let strings: [Option<&str>; STRING_COLS] = [
            Some(&r.event),
            Some(&r.parameter),
            r.other_parameter.as_deref(),
            r.direction.as_deref(),
            r.from.label.as_deref(),
            r.to.label.as_deref(),
            r.from.regime.as_deref(),
            r.to.regime.as_deref(),
            Some(&r.explained_by),
            r.continuation.as_deref(),
            r.reason.as_deref(),
        ];
        for (b, s) in self.strings.iter_mut().zip(strings) {
            b.append_option(s);
        }
        let floats: [Option<f64>; FLOAT_COLS] = [
            Some(r.from_value),
            Some(r.to_value),
            r.other_value,
            r.x0,
            r.v0,
            r.special_point_value,
            r.distance,
            r.crisis_survives,
            r.crisis_escapes,
        ];
        for (b, f) in self.floats.iter_mut().zip(floats) {
            b.append_option(f);
        }
        let ints = [
            r.realization,
            r.from.attractor_id,
            r.to.attractor_id,
            r.from.period,
            r.to.period,
            r.branch_id,
            r.special_point,
            r.curve_id,
            r.sampled,
            r.seen,
            r.unresolved_between,
        ];
        for (b, i) in self.ints.iter_mut().zip(ints) {
            b.append_option(i);
        }
    }

    pub fn take_batch(&mut self) -> RecordBatch {
        let mut cols: Vec<ArrayRef> = Vec::new();
        cols.extend(self.strings.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        cols.extend(self.floats.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        cols.extend(self.ints.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        RecordBatch::try_new(self.schema.clone(), cols).expect("columns match the schema")
    }
}

//! The response columns of `tasks.parquet` (SPEC §10), one block after the run's own columns:
//! `regime`, `contact_fraction`, `gap_fraction`, `back_fraction`, `impacts_drive`,
//! `impacts_back`, `x_rms`, `x_mean`, `x_min`, `x_max`. All are null where a trajectory gave no
//! labelled time to measure.

use crate::task_table::finite;
use arrow_array::builder::{Float64Builder, StringBuilder};
use arrow_array::{Array, ArrayRef, Float64Array, StringArray};
use arrow_schema::{DataType, Field};
use std::sync::Arc;

/// One trajectory's response features, as the columns hold them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseCells<'a> {
    /// `no-impact`, `single-sided` or `double-sided`.
    pub regime: &'a str,
    pub contact_fraction: f64,
    pub gap_fraction: f64,
    pub back_fraction: f64,
    /// Per forcing period.
    pub impacts_drive: f64,
    pub impacts_back: f64,
    pub x_rms: f64,
    pub x_mean: f64,
    pub x_min: f64,
    pub x_max: f64,
}

/// The f64 columns after `regime`, in order.
const NUMBERS: [&str; 9] = [
    "contact_fraction",
    "gap_fraction",
    "back_fraction",
    "impacts_drive",
    "impacts_back",
    "x_rms",
    "x_mean",
    "x_min",
    "x_max",
];

/// Column buffers of the response block.
#[derive(Debug, Default)]
pub(crate) struct ResponseColumns {
    regime: StringBuilder,
    numbers: [Float64Builder; 9],
}

impl ResponseCells<'_> {
    fn numbers(&self) -> [f64; 9] {
        [
            self.contact_fraction,
            self.gap_fraction,
            self.back_fraction,
            self.impacts_drive,
            self.impacts_back,
            self.x_rms,
            self.x_mean,
            self.x_min,
            self.x_max,
        ]
    }
}

impl ResponseColumns {
    pub(crate) fn fields() -> Vec<Field> {
        let mut fields = vec![Field::new("regime", DataType::Utf8, true)];
        fields.extend(NUMBERS.iter().map(|n| Field::new(*n, DataType::Float64, true)));
        fields
    }

    pub(crate) fn push(&mut self, cells: Option<&ResponseCells<'_>>) {
        self.regime.append_option(cells.map(|c| c.regime));
        let values = cells.map(ResponseCells::numbers);
        for (i, col) in self.numbers.iter_mut().enumerate() {
            col.append_option(finite(values.map(|v| v[i])));
        }
    }

    pub(crate) fn finish(&mut self) -> Vec<ArrayRef> {
        let mut cols: Vec<ArrayRef> = vec![Arc::new(self.regime.finish())];
        cols.extend(self.numbers.iter_mut().map(|c| Arc::new(c.finish()) as ArrayRef));
        cols
    }
}

/// The names of the response block's columns, in order.
pub fn response_column_names() -> impl Iterator<Item = &'static str> {
    std::iter::once("regime").chain(NUMBERS)
}

/// A response column (`regime`'s strings or the f64 of the others) with the rows where `blank`
/// is true made null: the block of a row whose measurement does not describe its label (a run
/// joined to an orbit by the evidence of its end). `None` for a column of another type.
pub fn blank_rows(column: &ArrayRef, blank: &[bool]) -> Option<ArrayRef> {
    if let Some(a) = column.as_any().downcast_ref::<Float64Array>() {
        let out: Float64Array = a.iter().zip(blank).map(|(v, &b)| v.filter(|_| !b)).collect();
        return Some(Arc::new(out));
    }
    let a = column.as_any().downcast_ref::<StringArray>()?;
    let out: StringArray = a.iter().zip(blank).map(|(v, &b)| v.filter(|_| !b)).collect();
    Some(Arc::new(out))
}

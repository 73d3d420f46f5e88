//! The physical columns of a `[gear]` job's `tasks.parquet` (SPEC §12), one block after every
//! other column but the indicators (`docs/model.md`, "Physical outputs"):
//!
//! - `dte_mean_um`, `dte_rms_um` (it holds the mean), `dte_pp_um`: the dynamic transmission
//!   error in µm; `mesh_force_mean_n`, `mesh_force_max_n`: the elastic mesh force in N;
//!   `dynamic_factor`: its largest value over the static load (the old name of
//!   `mesh_force_peak_factor`);
//! - `dte_ac_rms_um`: the DTE's RMS about its mean; `mesh_force_peak_factor`; and
//!   `mesh_force_peak_over_ka`, the peak factor over the external load's `K_A`;
//! - the sweep point's pair: `application_factor` (`K_A = 1 + F1/F0`), `kv_iso_b` (ISO 6336-1's
//!   `K_v` by Method B, null without `gear.face_width_mm`), `resonance_ratio_n` (`n1 / n_E1`,
//!   on the mean mesh stiffness), `mesh_frequency_hz`;
//! - the vibration in m/s² at the task's own speed: `vib_rms_m_s2`, `vib_peak_m_s2` (null
//!   where the task has no spectrum).
//!
//! All f64, null where the run gave nothing to measure. Jobs without `[gear]` have no such
//! columns.

use crate::task_table::finite;
use arrow_array::ArrayRef;
use arrow_array::builder::Float64Builder;
use arrow_schema::{DataType, Field};
use std::sync::Arc;

/// The names of the physical block's columns, in order.
pub const PHYSICAL_COLUMNS: [&str; 15] = [
    "dte_mean_um",
    "dte_rms_um",
    "dte_pp_um",
    "mesh_force_mean_n",
    "mesh_force_max_n",
    "dynamic_factor",
    "dte_ac_rms_um",
    "mesh_force_peak_factor",
    "mesh_force_peak_over_ka",
    "application_factor",
    "kv_iso_b",
    "resonance_ratio_n",
    "mesh_frequency_hz",
    "vib_rms_m_s2",
    "vib_peak_m_s2",
];

/// How many of [`PHYSICAL_COLUMNS`], from the first, are measured over the response's stretch
/// (the DTE and the mesh force); the rest are the sweep point's and the spectrum window's.
pub const PHYSICAL_MEASURED: usize = 9;

/// One task's physical columns, each group `None` where it was not measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhysicalCells {
    /// `dte_mean_um`, `dte_rms_um`, `dte_pp_um`, `dte_ac_rms_um` (from the task's response).
    pub dte: Option<[f64; 4]>,
    /// `mesh_force_mean_n`, `mesh_force_max_n`, `mesh_force_peak_factor`,
    /// `mesh_force_peak_over_ka` (from the mesh-force meter; `dynamic_factor` repeats the third).
    pub force: Option<[f64; 4]>,
    /// `application_factor`, `kv_iso_b`, `resonance_ratio_n`, `mesh_frequency_hz`: the point's.
    pub point: Option<[Option<f64>; 4]>,
    /// `vib_rms_m_s2`, `vib_peak_m_s2` (from the task's spectrum window).
    pub vibration: Option<[Option<f64>; 2]>,
}

/// Column buffers of the physical block.
#[derive(Debug, Default)]
pub(crate) struct PhysicalColumns {
    numbers: [Float64Builder; 15],
}

impl PhysicalColumns {
    pub(crate) fn fields() -> Vec<Field> {
        PHYSICAL_COLUMNS.iter().map(|n| Field::new(*n, DataType::Float64, true)).collect()
    }

    pub(crate) fn push(&mut self, cells: &PhysicalCells) {
        let (d, f) = (cells.dte, cells.force);
        let point = cells.point.unwrap_or_default();
        let vibration = cells.vibration.unwrap_or_default();
        let values: [Option<f64>; 15] = [
            d.map(|v| v[0]),
            d.map(|v| v[1]),
            d.map(|v| v[2]),
            f.map(|v| v[0]),
            f.map(|v| v[1]),
            f.map(|v| v[2]),
            d.map(|v| v[3]),
            f.map(|v| v[2]),
            f.map(|v| v[3]),
            point[0],
            point[1],
            point[2],
            point[3],
            vibration[0],
            vibration[1],
        ];
        for (col, v) in self.numbers.iter_mut().zip(values) {
            col.append_option(finite(v));
        }
    }

    pub(crate) fn finish(&mut self) -> Vec<ArrayRef> {
        self.numbers.iter_mut().map(|c| Arc::new(c.finish()) as ArrayRef).collect()
    }
}

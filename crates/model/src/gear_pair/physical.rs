//! A response in the pair's units: the dynamic transmission error in µm and the dynamic mesh
//! force in N, from the nondimensional quantities they are made of.
//!
//! The **dynamic mesh force** is the elastic tooth force `k(t) g(X, b)` alone, which is
//! `F0 · k(τ) g(x, η)` in the model's units (`k_max b_c = F0`). It is zero in the backlash and
//! negative on the back flank. The damping term `c X'` is left out: the model's viscous damping
//! acts in the gap too, where no tooth force can act, so it is not a mesh force. The **mesh
//! force peak factor** is the largest mesh force over the static load, `max k g` in those units
//! (`dynamic_factor` is its old name). It is not ISO 6336's `K_v`: it holds the external load's
//! fluctuation (ISO's `K_A`) and the abrupt stiffness step of a pair without tip relief;
//! `mesh_force_peak_over_ka` divides the first out. Over a whole number of periods of a periodic
//! orbit the mean of `k g` is `B0 = 1` (the mean of Eq. (1)), so the mean mesh force is the
//! static load.
//!
//! With a `static_te_um`, the model's `x` is the elastic mesh deflection `(X − e)/b_c`, the
//! quantity the mesh force acts on: the `dte_*` values are then the deflection's, and the
//! kinematic transmission error `e_a cos(Ωt + Θ)` is to be added for the angular DTE.

use super::PairScales;

/// `x` over a stretch of the trajectory (the response features of SPEC §10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplacementStats {
    pub mean: f64,
    /// `√⟨x²⟩`.
    pub rms: f64,
    pub min: f64,
    pub max: f64,
}

/// The nondimensional elastic mesh force `k(τ) g(x, η)` over a stretch: its time mean and its
/// largest value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceStats {
    pub mean: f64,
    pub max: f64,
}

/// The physical columns of a `[gear]` task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalResponse {
    /// `b_c ⟨x⟩`: the mean transmission error under load (it holds the static deflection).
    pub dte_mean_um: f64,
    /// `b_c √⟨x²⟩`.
    pub dte_rms_um: f64,
    /// `b_c (x_max − x_min)`.
    pub dte_pp_um: f64,
    /// `F0 ⟨k g⟩`.
    pub mesh_force_mean_n: f64,
    /// `F0 max k g`.
    pub mesh_force_max_n: f64,
    /// `max k g`: the largest dynamic mesh force over the static load `F0` (the old name of
    /// `mesh_force_peak_factor`).
    pub dynamic_factor: f64,
    /// `b_c √(⟨x²⟩ − ⟨x⟩²)`: the DTE's RMS about its mean (`dte_rms_um` holds the mean).
    pub dte_ac_rms_um: f64,
    /// `max k g`, under the name that says what it is.
    pub mesh_force_peak_factor: f64,
    /// `max k g / K_A`: the peak beyond the external load's own peak, to read beside ISO's `K_v`.
    pub mesh_force_peak_over_ka: f64,
}

impl PairScales {
    /// The response in µm and N.
    pub fn physical(&self, x: &DisplacementStats, force: &ForceStats) -> PhysicalResponse {
        let b = self.length_scale_um;
        PhysicalResponse {
            dte_mean_um: b * x.mean,
            dte_rms_um: b * x.rms,
            dte_pp_um: b * (x.max - x.min),
            mesh_force_mean_n: self.static_load_n * force.mean,
            mesh_force_max_n: self.static_load_n * force.max,
            dynamic_factor: force.max,
            dte_ac_rms_um: b * (x.rms * x.rms - x.mean * x.mean).max(0.0).sqrt(),
            mesh_force_peak_factor: force.max,
            mesh_force_peak_over_ka: force.max / self.application_factor,
        }
    }

    /// A nondimensional acceleration (units of `b_c Ω²`) in m/s².
    pub fn acceleration_m_s2(&self, a: f64) -> f64 {
        a * self.acceleration_scale_m_s2
    }

    /// A nondimensional displacement (units of `b_c`) in µm.
    pub fn displacement_um(&self, x: f64) -> f64 {
        x * self.length_scale_um
    }

    /// The frequency in Hz of an order of the mesh frequency.
    pub fn frequency_hz(&self, mesh_order: f64) -> f64 {
        mesh_order * self.mesh_frequency_hz
    }
}

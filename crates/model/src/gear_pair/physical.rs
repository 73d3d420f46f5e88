//! A response in the pair's units: the dynamic transmission error in µm and the dynamic mesh
//! force in N, from the nondimensional quantities they are made of.
//!
//! The **dynamic mesh force** is the elastic tooth force `k(t) g(X, b)` alone, which is
//! `F0 · k(τ) g(x, η)` in the model's units (`k_max b_c = F0`). It is zero in the backlash and
//! negative on the back flank. The damping term `c X'` is left out: the model's viscous damping
//! acts in the gap too, where no tooth force can act, so it is not a mesh force. The **dynamic
//! factor** is the largest mesh force over the static load, `max k g` in those units. Over a
//! whole number of periods of a periodic orbit the mean of `k g` is `B0 = 1` (the mean of Eq. (1)),
//! so the mean mesh force is the static load.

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
    /// `max k g`: the largest dynamic mesh force over the static load `F0`.
    pub dynamic_factor: f64,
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
        }
    }
}

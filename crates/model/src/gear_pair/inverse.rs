//! The inverse mapping: a `[model]` plus a pair's scales (its masses, base radii, `k_max`,
//! torque, and the other member's tooth count) to the `[gear]` values that map to it.
//!
//! Each free gear value is the inverse of one forward division `q = fl(a / c)`: the one
//! multiplication `a = fl(q c)`. That is the double nearest the centre `q c` of the interval of
//! reals that divide to `q`, so if any double maps to `q` bit for bit, it does. None does where
//! that interval, `ulp(q)·c` wide, falls between two doubles: where the gear value's grid is
//! relatively coarser than the model value's (22 857 rpm sits high in its binade, ω = 1.5 in the
//! middle of its own). The model then comes back as the nearest double the division reaches,
//! 1 ulp away. The duty comes back through the contact ratio's decimal `1 + d`
//! (`mapping::duty_of`): exactly for a duty of up to 15 significant digits, within the grid of
//! [1, 2) (2.2e-16) for one given to full precision. The other direction, a `[gear]` job
//! against the `[model]` it maps to, is exact: the mapped values keep their bits through TOML
//! (`docs/model.md`).

use super::mapping::{
    contact_ratio_of, equivalent_mass, length_scale_um, natural_frequency, resonance_speed_rpm,
    with_static_te,
};
use super::{FaultyMember, GearPair};
use crate::params::{ModelParams, ParamError};
use std::f64::consts::TAU;

impl GearPair {
    /// The pair with this one's scales (`mass_kg` or the inertias and base radii, the pinion's
    /// base radius, `k_max_n_per_m`, `torque_nm`, the tooth count of the member without the
    /// faults, `faults_on`, and the form of the fluctuation: `torque_fluctuation_nm` if this
    /// pair gives it, else `te_amplitude_um`) whose mapping is `model`. The speed, `k_min`, the
    /// contact ratio, the damping ratio, the backlash, the fluctuation's amplitude and the
    /// faulty member's teeth come from `model`.
    ///
    /// `model` must be a pair's image: `b0 = 1` (the length scale is the static deflection),
    /// `stiffness.k_max = 1` (the stiffness scale is `k_max`) and `stiffness.period = 2π`;
    /// the error names the key that is not.
    pub fn matching(&self, model: &ModelParams) -> Result<GearPair, ParamError> {
        model.validate()?;
        let s = &model.stiffness;
        let refuse = |path: &str, v: f64, why: &str| ParamError {
            path: path.to_string(),
            message: format!("a [gear] pair maps to {why}, got {v}"),
        };
        if model.b0 != 1.0 {
            return Err(refuse(
                "model.b0",
                model.b0,
                "B0 = 1 (x is in static deflections); divide b1 and eta by b0 for the same motion",
            ));
        }
        if s.k_max != 1.0 {
            return Err(refuse("model.stiffness.k_max", s.k_max, "k_max = 1 (k is in units of k_max)"));
        }
        if s.period != TAU {
            return Err(refuse(
                "model.stiffness.period",
                s.period,
                "period = 2π (one mesh cycle per forcing period)",
            ));
        }
        let mut out = self.clone();
        match self.faults_on {
            FaultyMember::Wheel => out.wheel_teeth = Some(s.wheel_teeth),
            FaultyMember::Pinion => out.pinion_teeth = Some(s.wheel_teeth),
        }
        // Placeholders for the values the model determines, so that validation checks the scales.
        out.speed_rpm = Some(1.0);
        out.k_min_n_per_m = self.k_max_n_per_m;
        out.contact_ratio = Some(1.5);
        out.damping_ratio = Some(0.0);
        out.backlash_um = Some(1.0);
        // The form of the fluctuation that takes B1: the torque, else the legacy force TE, else
        // (a pair with only `static_te_um`) the static TE; a static TE beside another form is
        // kept as given and the other form takes the rest of B1.
        let torque_form = self.torque_fluctuation_nm.is_some();
        let static_only = !torque_form && self.te_amplitude_um.is_none() && self.static_te_um.is_some();
        (out.torque_fluctuation_nm, out.te_amplitude_um) =
            if torque_form || static_only { (Some(0.0), None) } else { (None, Some(0.0)) };
        let p = out.validate()?;

        let omega_n = natural_frequency(p.k_max, equivalent_mass(p.mass, p.r1));
        // Each value inverts one division of `mapping.rs` (ω = n/n_res, k_min/k_max, b/b_c,
        // T_a/T or e_a/b_c) by one multiplication.
        out.speed_rpm = Some(model.omega * resonance_speed_rpm(omega_n, p.z_pinion));
        out.k_min_n_per_m = Some(s.k_min * p.k_max);
        out.contact_ratio = Some(contact_ratio_of(s.duty));
        out.damping_ratio = Some(model.zeta);
        let b_c_um = length_scale_um(p.torque, p.r1, p.k_max);
        out.backlash_um = Some(model.eta * b_c_um);
        if static_only {
            // B1 = ω² e_a / b_c.
            out.torque_fluctuation_nm = None;
            out.static_te_um = Some(model.b1 / (model.omega * model.omega) * b_c_um);
            return Ok(out);
        }
        let rest = model.b1 - with_static_te(0.0, model.omega, p.static_te_um, b_c_um);
        if torque_form {
            out.torque_fluctuation_nm = Some(rest * p.torque);
        } else {
            out.te_amplitude_um = Some(rest * b_c_um);
        }
        Ok(out)
    }
}

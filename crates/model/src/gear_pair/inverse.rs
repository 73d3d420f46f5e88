//! The inverse mapping: a `[model]` plus a pair's scales (its masses, base radii, `k_max`,
//! torque, and the other member's tooth count) to the `[gear]` values that map to it.
//!
//! Each free gear value is found by inverting one forward formula of `mapping.rs`; the naive
//! inverse (`η b_c` for the backlash, say) can come back from the forward division 1 ulp off, so
//! the doubles next to it are tried too and the one whose forward image is the model's value bit
//! for bit is taken. Such a preimage exists unless the forward map skips the target: where the
//! gear value's grid is relatively coarser than the model value's (22 857 rpm sits high in its
//! binade, ω = 1.5 in the middle of its own), some targets have none, and the model comes back
//! as the nearest double the formula reaches, 1 ulp away. The duty comes back through the
//! contact ratio's decimal `1 + d` (`mapping::duty_of`): exactly for a duty of up to 15
//! significant digits, within the grid of [1, 2) (2.2e-16) for one given to full precision.
//! The other direction, a `[gear]` job against the `[model]` it maps to, is exact: the mapped
//! values keep their bits through TOML (`docs/model.md`).

use super::mapping::{
    b1_of, contact_ratio_of, equivalent_mass, length_scale_um, natural_frequency, ratio, resonance_speed_rpm,
};
use super::{FaultyMember, Fluctuation, GearPair};
use crate::params::{ModelParams, ParamError};
use std::f64::consts::TAU;

/// How many doubles on either side of the naive inverse are tried.
const SEARCH_ULPS: usize = 4;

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
        let torque_form = self.torque_fluctuation_nm.is_some();
        (out.torque_fluctuation_nm, out.te_amplitude_um) =
            if torque_form { (Some(0.0), None) } else { (None, Some(0.0)) };
        let p = out.validate()?;

        let omega_n = natural_frequency(p.k_max, equivalent_mass(p.mass, p.r1));
        let n_res = resonance_speed_rpm(omega_n, p.z_pinion);
        out.speed_rpm = Some(preimage(model.omega, model.omega * n_res, |n| ratio(n, n_res)));
        out.k_min_n_per_m = Some(preimage(s.k_min, s.k_min * p.k_max, |k| ratio(k, p.k_max)));
        out.contact_ratio = Some(contact_ratio_of(s.duty));
        out.damping_ratio = Some(model.zeta);
        let b_c_um = length_scale_um(p.torque, p.r1, p.k_max);
        out.backlash_um = Some(preimage(model.eta, model.eta * b_c_um, |b| ratio(b, b_c_um)));
        if torque_form {
            let guess = model.b1 * p.torque;
            out.torque_fluctuation_nm =
                Some(preimage(model.b1, guess, |t| b1_of(Fluctuation::Torque(t), p.torque, b_c_um)));
        } else {
            let guess = model.b1 * b_c_um;
            out.te_amplitude_um = Some(preimage(model.b1, guess, |e| {
                b1_of(Fluctuation::TransmissionError(e), p.torque, b_c_um)
            }));
        }
        Ok(out)
    }
}

/// The double nearest `guess` (within [`SEARCH_ULPS`]) whose image under `forward` is `target`
/// bit for bit, or, when none is, the one whose image is nearest `target`.
fn preimage(target: f64, guess: f64, forward: impl Fn(f64) -> f64) -> f64 {
    let miss = |v: f64| forward(v).to_bits().abs_diff(target.to_bits());
    let mut best = (miss(guess), guess);
    let (mut up, mut down) = (guess, guess);
    for _ in 0..SEARCH_ULPS {
        if best.0 == 0 {
            break;
        }
        up = up.next_up();
        down = down.next_down();
        for v in [up, down] {
            let m = miss(v);
            if m < best.0 {
                best = (m, v);
            }
        }
    }
    best.1
}

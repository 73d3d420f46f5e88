//! A real gear pair in SI units, and its mapping to the nondimensional model of Eq. (1)
//! (`docs/model.md`, "From a real gear pair").
//!
//! The pinion (`Z1` teeth, base radius `r1`, speed `n` in rpm on its shaft) drives the wheel
//! (`Z2`, `r2`) against a static torque `T` on the pinion. Along the line of action the relative
//! displacement `X = r1 ψ1 − r2 ψ2` (the dynamic transmission error) obeys
//!
//! ```text
//! m_e X'' + c X' + k(t) g(X, b) = F0 + F1 cos(Ω t)
//! ```
//!
//! with the equivalent mass `m_e = 1 / (r1²/I1 + r2²/I2)`, the mesh stiffness `k(t)` switching
//! between `k_max` (two pairs) and `k_min` (one pair), the total backlash `b`, the static mesh
//! load `F0 = T / r1` and the mesh frequency `Ω = 2π Z1 n / 60`. With `τ = Ω t` and
//! `X = b_c x` it is Eq. (1) for
//!
//! ```text
//! ω_n = √(k_max / m_e)      ω = Ω / ω_n = n / n_res, n_res = 60 ω_n / (2π Z1)
//! ζ = c / (2 √(k_max m_e))
//! b_c = F0 / k_max          B0 = 1              B1 = F1 / F0
//! η = b / b_c               k_max → 1           k_min → k_min / k_max
//! d = ε − 1 (contact ratio ε)                   P = 2π (one mesh cycle per forcing period)
//! ```
//!
//! [`GearPair`] holds the `[gear]` keys as a job file gives them (each optional, so a missing
//! one is reported by name); [`GearPair::map`] validates them and returns a [`GearMapping`]: the
//! nondimensional parameters and the pair's [`PairScales`], which turn a response back into
//! micrometres and newtons ([`PairScales::physical`]). [`GearPair::matching`] is the inverse: the
//! pair with this one's scales whose mapping is a given `[model]`.

mod inverse;
pub mod iso;
mod mapping;
mod physical;

pub use iso::{CvFactors, KvMethodB};
pub use mapping::{GearMapping, IsoScales, PairScales};
pub use physical::{DisplacementStats, ForceStats, PhysicalResponse};

use crate::params::{ParamError, override_at};
use serde::{Deserialize, Serialize};

/// Which member of the pair carries the broken teeth: its tooth count is the model's
/// `wheel_teeth` `Z`, and its revolution is the one the faulty stiffness repeats with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultyMember {
    /// The driven wheel (the default, as in the paper's 50-tooth wheel).
    #[default]
    Wheel,
    /// The driving pinion.
    Pinion,
}

/// The `[gear]` section: a gear pair in SI units (µm for the backlash and the transmission
/// error, as gear engineers quote them). Every key is optional here so that a missing one is
/// reported by its name; [`GearPair::map`] says which are required.
///
/// - mass: `mass_kg` (the equivalent mass along the line of action), or `pinion_inertia_kg_m2`
///   and `wheel_inertia_kg_m2` with both base radii;
/// - stiffness: `k_max_n_per_m` (two pairs in contact), `k_min_n_per_m` (one pair), and the
///   `contact_ratio` ε (1 < ε < 2), whose excess over 1 is the duty `d`;
/// - `damping_ratio` ζ, relative to `k_max` and `m_e`;
/// - `backlash_um`: the total backlash along the line of action;
/// - load: `torque_nm` on the pinion with `pinion_base_radius_m`; the fluctuation as either
///   `torque_fluctuation_nm` (the amplitude of a harmonic torque at the mesh frequency) or
///   `te_amplitude_um` (a static transmission error `e_a cos Ωt`, whose force `k_max e_a` is
///   taken at the double-contact stiffness, equivalent to a torque `k_max e_a r1`: kept for old
///   job files, not a displacement); `static_te_um`, a static transmission error
///   `e(t) = e_a cos(Ωt + Θ)` as the displacement it is (the mesh force is `k g(X − e)`), alone or
///   beside either of the other two;
/// - for ISO 6336-1's `K_v` (Method B) beside the model's mesh force: `face_width_mm`, and the
///   effective deviations `pitch_deviation_um` (`f_pb,eff`), `profile_deviation_um`
///   (`f_fα,eff`) and `tip_relief_um` (`C_a`), each 0 by default, as the model's gear has none;
/// - `pinion_teeth`, `wheel_teeth`, `speed_rpm` (of the pinion's shaft), `faults_on`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GearPair {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pinion_teeth: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_teeth: Option<u32>,
    /// The pinion's shaft speed, rpm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_rpm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pinion_inertia_kg_m2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_inertia_kg_m2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pinion_base_radius_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_base_radius_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_max_n_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_min_n_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backlash_um: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_fluctuation_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub te_amplitude_um: Option<f64>,
    /// A static transmission error's amplitude, µm: a displacement excitation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_te_um: Option<f64>,
    /// The face width `b`, mm (ISO's specific loading `F_t / b`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub face_width_mm: Option<f64>,
    /// ISO's effective base pitch deviation `f_pb,eff`, µm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_deviation_um: Option<f64>,
    /// ISO's effective profile form deviation `f_fα,eff`, µm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_deviation_um: Option<f64>,
    /// ISO's tip relief `C_a` (or `C_ay` of running-in), µm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_relief_um: Option<f64>,
    pub faults_on: FaultyMember,
}

/// How the load fluctuates.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fluctuation {
    /// A harmonic torque on the pinion of this amplitude, N·m.
    Torque(f64),
    /// A static transmission error of this amplitude, µm.
    TransmissionError(f64),
}

/// The mass along the line of action, as it was given.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mass {
    Equivalent(f64),
    /// `(I1, I2, r2)`; `r1` is the pair's pinion base radius.
    Inertias(f64, f64, f64),
}

/// What ISO 6336-1's Method B needs beyond the model's pair.
#[derive(Debug, Clone, Copy, PartialEq)]
struct IsoInput {
    face_width_mm: Option<f64>,
    pitch_deviation_um: f64,
    profile_deviation_um: f64,
    tip_relief_um: f64,
}

/// A validated pair: every value present, positive where it must be.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Valid {
    z_pinion: u32,
    z_wheel: u32,
    speed_rpm: f64,
    mass: Mass,
    r1: f64,
    k_max: f64,
    k_min: f64,
    contact_ratio: f64,
    zeta: f64,
    backlash_um: f64,
    torque: f64,
    fluctuation: Fluctuation,
    /// A static transmission error's amplitude, µm (0 for none).
    static_te_um: f64,
    iso: IsoInput,
    faults_on: FaultyMember,
}

fn err(key: &str, message: impl Into<String>) -> ParamError {
    ParamError { path: format!("gear.{key}"), message: message.into() }
}

fn required<T: Copy>(key: &str, v: Option<T>, what: &str) -> Result<T, ParamError> {
    v.ok_or_else(|| err(key, format!("missing: {what}")))
}

fn positive(key: &str, v: Option<f64>, what: &str) -> Result<f64, ParamError> {
    let v = required(key, v, what)?;
    if v > 0.0 && v.is_finite() { Ok(v) } else { Err(err(key, format!("must be positive, got {v}"))) }
}

fn non_negative(key: &str, v: f64) -> Result<f64, ParamError> {
    if v >= 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(err(key, format!("must be zero or positive, got {v}")))
    }
}

impl GearPair {
    /// The `[model]` keys a `[gear]` section determines; a job with `[gear]` must not set them.
    pub const MODEL_KEYS: [&'static str; 10] = [
        "model.omega",
        "model.zeta",
        "model.b0",
        "model.b1",
        "model.eta",
        "model.stiffness.k_max",
        "model.stiffness.k_min",
        "model.stiffness.duty",
        "model.stiffness.period",
        "model.stiffness.wheel_teeth",
    ];

    /// Validates the pair and maps it to the nondimensional model; the error names the first
    /// missing or non-physical key (`gear.KEY`).
    pub fn map(&self) -> Result<GearMapping, ParamError> {
        Ok(GearMapping::of(&self.validate()?))
    }

    /// A copy with the key at `path` (`gear.KEY` or `KEY`) set to `value`: a sweep axis such
    /// as `gear.speed_rpm`. Unknown keys and values of the wrong type name the path.
    pub fn with_override(&self, path: &str, value: toml::Value) -> Result<GearPair, ParamError> {
        override_at(self, "gear", path, value)
    }

    fn validate(&self) -> Result<Valid, ParamError> {
        let z_pinion = required("pinion_teeth", self.pinion_teeth, "the pinion's tooth count")?;
        let z_wheel = required("wheel_teeth", self.wheel_teeth, "the wheel's tooth count")?;
        for (key, z) in [("pinion_teeth", z_pinion), ("wheel_teeth", z_wheel)] {
            if z == 0 {
                return Err(err(key, "must be at least 1"));
            }
        }
        let speed_rpm = positive("speed_rpm", self.speed_rpm, "the pinion's shaft speed in rpm")?;
        let r1 =
            positive("pinion_base_radius_m", self.pinion_base_radius_m, "the pinion's base radius in m")?;
        let mass = match (self.mass_kg, self.pinion_inertia_kg_m2, self.wheel_inertia_kg_m2) {
            (Some(m), None, None) => Mass::Equivalent(positive("mass_kg", Some(m), "")?),
            (None, i1, i2) if i1.is_some() || i2.is_some() => {
                let what = "give both inertias (kg·m²) and wheel_base_radius_m, or mass_kg";
                Mass::Inertias(
                    positive("pinion_inertia_kg_m2", i1, what)?,
                    positive("wheel_inertia_kg_m2", i2, what)?,
                    positive("wheel_base_radius_m", self.wheel_base_radius_m, what)?,
                )
            }
            (None, _, _) => {
                return Err(err(
                    "mass_kg",
                    "missing: the equivalent mass in kg, or pinion_inertia_kg_m2 and wheel_inertia_kg_m2",
                ));
            }
            (Some(_), _, _) => {
                return Err(err("mass_kg", "give either mass_kg or the two inertias, not both"));
            }
        };
        if let Some(r2) = self.wheel_base_radius_m {
            let r2 = positive("wheel_base_radius_m", Some(r2), "")?;
            // Base radii are m z cos α / 2 for either member, profile shift or not: their ratio
            // is the tooth ratio, or the line of action is not one line.
            let teeth = z_wheel as f64 / z_pinion as f64;
            if ((r2 / r1) / teeth - 1.0).abs() > BASE_RADIUS_TOLERANCE {
                return Err(err(
                    "wheel_base_radius_m",
                    format!(
                        "{r2} m over pinion_base_radius_m = {r1} m is {}, not the tooth ratio {z_wheel}/{z_pinion} = {teeth}: \
                         base radii of a meshing pair are in the ratio of their teeth",
                        r2 / r1
                    ),
                ));
            }
        }
        let k_max =
            positive("k_max_n_per_m", self.k_max_n_per_m, "the double-contact mesh stiffness in N/m")?;
        let k_min =
            positive("k_min_n_per_m", self.k_min_n_per_m, "the single-contact mesh stiffness in N/m")?;
        if k_min > k_max {
            return Err(err(
                "k_min_n_per_m",
                format!("one pair in contact cannot be stiffer than two: {k_min} > k_max_n_per_m = {k_max}"),
            ));
        }
        let contact_ratio = required("contact_ratio", self.contact_ratio, "the contact ratio ε (1 < ε < 2)")?;
        if !(contact_ratio > 1.0 && contact_ratio < 2.0) {
            return Err(err(
                "contact_ratio",
                format!(
                    "must be in (1, 2), got {contact_ratio}: the stiffness alternates between one and two \
                     pairs in contact, for a duty d = ε − 1 in (0, 1)"
                ),
            ));
        }
        let zeta = non_negative("damping_ratio", required("damping_ratio", self.damping_ratio, "ζ")?)?;
        if zeta > 1.0 {
            return Err(err(
                "damping_ratio",
                format!(
                    "{zeta} is above critical damping (1): a gear mesh's damping ratio is of order 0.02–0.2, \
                     relative to k_max and the equivalent mass"
                ),
            ));
        }
        let backlash_um = positive("backlash_um", self.backlash_um, "the total backlash in µm")?;
        let torque = positive("torque_nm", self.torque_nm, "the static torque on the pinion in N·m")?;
        let static_te_um = match self.static_te_um {
            Some(e) => non_negative("static_te_um", e)?,
            None => 0.0,
        };
        let fluctuation = match (self.torque_fluctuation_nm, self.te_amplitude_um) {
            (Some(t), None) => Fluctuation::Torque(non_negative("torque_fluctuation_nm", t)?),
            (None, Some(e)) => Fluctuation::TransmissionError(non_negative("te_amplitude_um", e)?),
            (None, None) if self.static_te_um.is_some() => Fluctuation::Torque(0.0),
            (None, None) => {
                return Err(err(
                    "torque_fluctuation_nm",
                    "missing: the load fluctuation, as torque_fluctuation_nm (N·m), static_te_um (µm) or te_amplitude_um (µm); 0 for none",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(err(
                    "te_amplitude_um",
                    "give either torque_fluctuation_nm or te_amplitude_um, not both",
                ));
            }
        };
        let face_width_mm = match self.face_width_mm {
            Some(b) => Some(positive("face_width_mm", Some(b), "")?),
            None => None,
        };
        let deviation = |key: &str, v: Option<f64>| v.map_or(Ok(0.0), |v| non_negative(key, v));
        let iso = IsoInput {
            face_width_mm,
            pitch_deviation_um: deviation("pitch_deviation_um", self.pitch_deviation_um)?,
            profile_deviation_um: deviation("profile_deviation_um", self.profile_deviation_um)?,
            tip_relief_um: deviation("tip_relief_um", self.tip_relief_um)?,
        };
        Ok(Valid {
            z_pinion,
            z_wheel,
            speed_rpm,
            mass,
            r1,
            k_max,
            k_min,
            contact_ratio,
            zeta,
            backlash_um,
            torque,
            fluctuation,
            static_te_um,
            iso,
            faults_on: self.faults_on,
        })
    }

    /// What a valid pair may still get wrong, in words (`gearbif check` and `run` print them):
    /// a load fluctuation larger than the static load, which reverses the mesh force every
    /// cycle (rattle: the teeth cross the backlash to the back flank), and the legacy
    /// `te_amplitude_um`, a force rather than a displacement. Empty for an invalid pair.
    pub fn warnings(&self) -> Vec<String> {
        // The speed does not enter them (a `gear.speed_rpm` axis may give it).
        let pair = GearPair { speed_rpm: self.speed_rpm.or(Some(1.0)), ..self.clone() };
        let Ok(p) = pair.validate() else { return Vec::new() };
        let mut out = Vec::new();
        match p.fluctuation {
            Fluctuation::Torque(t) if t > p.torque => out.push(format!(
                "gear.torque_fluctuation_nm: {t} N·m exceeds the static torque_nm = {} N·m: the load \
                 reverses every mesh cycle (the teeth cross the backlash to the back flank)",
                p.torque
            )),
            Fluctuation::TransmissionError(e) => out.push(format!(
                "gear.te_amplitude_um: {e} µm is taken as the force k_max·e_a at every speed (a torque \
                 fluctuation of k_max·e_a·r1), not as a displacement; static_te_um is the transmission \
                 error as a displacement excitation"
            )),
            _ => {}
        }
        out
    }
}

/// How far the base radii's ratio may be from the tooth ratio (relative): the rounding of
/// radii given to four or five digits.
const BASE_RADIUS_TOLERANCE: f64 = 1e-3;

#[cfg(test)]
mod tests;

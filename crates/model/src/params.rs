//! The model's parameters, with the paper's defaults, and their validation.

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// A parameter that fails validation, named by its dotted path in a job file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct ParamError {
    /// The key path, such as `model.stiffness.duty`.
    pub path: String,
    pub message: String,
}

fn err(path: &str, message: impl Into<String>) -> ParamError {
    ParamError { path: path.to_string(), message: message.into() }
}

/// The gear pair of Litak & Friswell (2005), Eq. (1), in nondimensional form:
///
/// ```text
/// x'' + (2ζ/ω) x' + k(τ) g(x, η) / ω²  =  (B0 + B1 cos(τ + Θ)) / ω²
/// ```
///
/// Every field defaults to the paper's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    /// Excitation frequency ω.
    pub omega: f64,
    /// Damping ζ.
    pub zeta: f64,
    /// Static load B0.
    #[serde(alias = "B0")]
    pub b0: f64,
    /// Amplitude of the load's fluctuation B1.
    #[serde(alias = "B1")]
    pub b1: f64,
    /// Backlash η: the width of the dead zone of `g`.
    pub eta: f64,
    /// Phase Θ of the forcing.
    pub theta: f64,
    /// The meshing stiffness `k(τ)`.
    pub stiffness: StiffnessParams,
    /// Accepted here too, as a shorthand for `stiffness.fault`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<FaultParams>,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            omega: 1.5,
            zeta: 0.08,
            b0: 1.0,
            b1: 4.0,
            eta: 10.0,
            theta: 0.0,
            stiffness: StiffnessParams::default(),
            fault: None,
        }
    }
}

/// How the random draws of the stiffness are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseMode {
    /// Fresh draws in every mesh cycle.
    #[default]
    Cycle,
    /// Draws per tooth (`j mod Z`), made once per realization: they repeat every revolution.
    Tooth,
}

/// How a broken tooth changes the stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// The broken tooth's high phase loses a fraction `severity` of its height.
    #[default]
    MissingPulse,
    /// The broken tooth is not there: single contact where two teeth would mesh, and no
    /// contact at all where it would carry the load alone.
    MissingTooth,
}

/// Broken teeth on the wheel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaultParams {
    /// The broken teeth, each in `0..Z`.
    pub teeth: Vec<u32>,
    pub kind: FaultKind,
    /// For `missing-pulse`: the fraction of the high phase lost, in `[0, 1]`.
    pub severity: f64,
}

impl Default for FaultParams {
    fn default() -> Self {
        FaultParams { teeth: Vec::new(), kind: FaultKind::MissingPulse, severity: 1.0 }
    }
}

/// The rectangular meshing stiffness: cycle `j` starts at `τ_j = j·P + φ + ε_j`, holds
/// `k_hi,j = k_max + σ_k ξ_j` for `d·P`, then `k_min` until `τ_{j+1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StiffnessParams {
    /// Mesh period `P` (default 2π, the forcing period).
    pub period: f64,
    /// Duty `d`: the fraction of each cycle with two tooth pairs in contact.
    pub duty: f64,
    /// Stiffness with two pairs in contact.
    pub k_max: f64,
    /// Stiffness with one pair in contact.
    pub k_min: f64,
    /// Phase `φ` of the first cycle.
    pub phase: f64,
    /// Teeth `Z` on the wheel.
    #[serde(alias = "z")]
    pub wheel_teeth: u32,
    /// Pitch noise σ_δ, absolute (in τ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_delta: Option<f64>,
    /// Pitch noise σ_δ in multiples of the single-contact span δ̄ = (1 − d)·P.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_delta_rel: Option<f64>,
    /// Amplitude noise σ_k, absolute: `k_hi,j = k_max + σ_k ξ_j` (SPEC's reading).
    pub sigma_k: f64,
    /// Amplitude noise in multiples of the stiffness variation `|k_max − k_min|`:
    /// `σ_k = sigma_k_rel·|k_max − k_min|` (the reading of issue #15; docs/model.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_k_rel: Option<f64>,
    pub noise: NoiseMode,
    pub fault: FaultParams,
}

impl Default for StiffnessParams {
    fn default() -> Self {
        StiffnessParams {
            period: TAU,
            duty: 0.6,
            k_max: 1.0,
            k_min: 0.5,
            phase: 0.0,
            wheel_teeth: 50,
            sigma_delta: None,
            sigma_delta_rel: None,
            sigma_k: 0.0,
            sigma_k_rel: None,
            noise: NoiseMode::Cycle,
            fault: FaultParams::default(),
        }
    }
}

impl StiffnessParams {
    /// The single-contact span δ̄ = (1 − d)·P.
    pub fn single_contact_span(&self) -> f64 {
        (1.0 - self.duty) * self.period
    }

    /// The pitch noise σ_δ in τ, whichever way it was given.
    pub fn sigma_delta_abs(&self) -> f64 {
        match (self.sigma_delta, self.sigma_delta_rel) {
            (Some(s), _) => s,
            (None, Some(r)) => r * self.single_contact_span(),
            (None, None) => 0.0,
        }
    }

    /// The amplitude noise σ_k in units of stiffness, whichever way it was given.
    pub fn sigma_k_abs(&self) -> f64 {
        match self.sigma_k_rel {
            Some(r) => r * (self.k_max - self.k_min).abs(),
            None => self.sigma_k,
        }
    }

    /// Whether the stiffness is random.
    pub fn is_noisy(&self) -> bool {
        self.sigma_delta_abs() > 0.0 || self.sigma_k_abs() > 0.0
    }

    /// Whether `k(τ)` repeats only once per revolution of the wheel (broken teeth, or noise
    /// drawn per tooth), not once per mesh cycle.
    pub fn repeats_per_revolution(&self) -> bool {
        !self.fault.teeth.is_empty() || (self.noise == NoiseMode::Tooth && self.is_noisy())
    }

    /// For a stiffness that repeats once per revolution, the revolution `Z·P` in forcing periods
    /// `2π`, when it is a whole number `m`: the gear is then `m·2π`-periodic and a periodic orbit
    /// has a period that is a multiple of `m` strobe points. `None` otherwise.
    pub fn revolution_periods(&self) -> Option<u64> {
        if !self.repeats_per_revolution() {
            return None;
        }
        self.wheel_revolution_periods()
    }

    /// One revolution of the wheel, `Z·P`, in forcing periods `2π`, when it is a whole number
    /// (`Z` for the default `P = 2π`), whether or not the stiffness repeats with it: the
    /// window of a spectrum is a whole number of these. `None` otherwise.
    pub fn wheel_revolution_periods(&self) -> Option<u64> {
        let m = self.wheel_teeth as f64 * self.period / TAU;
        let whole = m.round();
        (whole >= 1.0 && (m - whole).abs() <= 1e-9 * m).then_some(whole as u64)
    }
}

impl ModelParams {
    /// Moves the `model.fault` shorthand into `model.stiffness.fault`.
    pub fn normalized(mut self) -> Result<Self, ParamError> {
        if let Some(f) = self.fault.take() {
            if self.stiffness.fault != FaultParams::default() {
                return Err(err(
                    "model.fault",
                    "given twice: both model.fault and model.stiffness.fault are set",
                ));
            }
            self.stiffness.fault = f;
        }
        Ok(self)
    }

    /// Checks every parameter; the error names the first bad one by its job-file path.
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite = |path: &str, v: f64| {
            if v.is_finite() { Ok(()) } else { Err(err(path, format!("must be a finite number, got {v}"))) }
        };
        let positive = |path: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(err(path, format!("must be positive, got {v}")))
            }
        };
        let non_negative = |path: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(err(path, format!("must be zero or positive, got {v}")))
            }
        };
        positive("model.omega", self.omega)?;
        non_negative("model.zeta", self.zeta)?;
        finite("model.b0", self.b0)?;
        finite("model.b1", self.b1)?;
        positive("model.eta", self.eta)?;
        finite("model.theta", self.theta)?;
        let s = &self.stiffness;
        positive("model.stiffness.period", s.period)?;
        if !(s.duty > 0.0 && s.duty < 1.0) {
            return Err(err("model.stiffness.duty", format!("must be in (0, 1), got {}", s.duty)));
        }
        non_negative("model.stiffness.k_max", s.k_max)?;
        non_negative("model.stiffness.k_min", s.k_min)?;
        finite("model.stiffness.phase", s.phase)?;
        if s.wheel_teeth == 0 {
            return Err(err("model.stiffness.wheel_teeth", "must be at least 1"));
        }
        match (s.sigma_delta, s.sigma_delta_rel) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "model.stiffness.sigma_delta",
                    "give either sigma_delta (absolute) or sigma_delta_rel (relative to (1 - duty)·period), not both",
                ));
            }
            (Some(v), None) => non_negative("model.stiffness.sigma_delta", v)?,
            (None, Some(v)) => non_negative("model.stiffness.sigma_delta_rel", v)?,
            (None, None) => {}
        }
        non_negative("model.stiffness.sigma_k", s.sigma_k)?;
        if let Some(r) = s.sigma_k_rel {
            non_negative("model.stiffness.sigma_k_rel", r)?;
            // sigma_k = 0 is its default, and so also what a job that never set it holds.
            if s.sigma_k != 0.0 {
                return Err(err(
                    "model.stiffness.sigma_k_rel",
                    format!(
                        "give either sigma_k (absolute, here {}) or sigma_k_rel (relative to |k_max - k_min|), not both",
                        s.sigma_k
                    ),
                ));
            }
        }
        let f = &s.fault;
        if !(0.0..=1.0).contains(&f.severity) {
            return Err(err(
                "model.stiffness.fault.severity",
                format!("must be in [0, 1], got {}", f.severity),
            ));
        }
        for (i, &t) in f.teeth.iter().enumerate() {
            if t >= s.wheel_teeth {
                return Err(err(
                    "model.stiffness.fault.teeth",
                    format!("tooth {t} is not on a wheel of {} teeth (0..{})", s.wheel_teeth, s.wheel_teeth),
                ));
            }
            if f.teeth[..i].contains(&t) {
                return Err(err("model.stiffness.fault.teeth", format!("tooth {t} is listed twice")));
            }
        }
        if self.fault.is_some() {
            return Err(err("model.fault", "call normalized() before validate()"));
        }
        Ok(())
    }
}

impl ModelParams {
    /// A copy with the parameter at dotted `path` (relative to `[model]`, with or without a
    /// leading `model.`) set to `value`. Unknown paths and values of the wrong type are errors
    /// that name the path. The result is normalized but not validated.
    pub fn with_override(&self, path: &str, value: toml::Value) -> Result<ModelParams, ParamError> {
        override_at(self, "model", path, value)?.normalized()
    }
}

/// A copy of `this`, the `[section]` table of a job file, with the key at dotted `path`
/// (relative to the section, with or without a leading `section.`) set to `value`, by way of
/// its TOML form. Unknown paths and values of the wrong type are errors that name the path.
pub(crate) fn override_at<T: Serialize + serde::de::DeserializeOwned>(
    this: &T,
    section: &str,
    path: &str,
    value: toml::Value,
) -> Result<T, ParamError> {
    let rel = path.strip_prefix(section).and_then(|r| r.strip_prefix('.')).unwrap_or(path);
    let full = format!("{section}.{rel}");
    let mut root = toml::Value::try_from(this).map_err(|e| err(&full, e.to_string()))?;
    let mut node = &mut root;
    let keys: Vec<&str> = rel.split('.').collect();
    for (depth, key) in keys.iter().enumerate() {
        if key.is_empty() {
            return Err(err(&full, "empty key in the path"));
        }
        let table = node
            .as_table_mut()
            .ok_or_else(|| err(&full, format!("`{}` is not a table", keys[..depth].join("."))))?;
        if depth + 1 == keys.len() {
            table.insert(key.to_string(), value);
            break;
        }
        node = table.entry(key.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
    }
    root.try_into().map_err(|e: toml::de::Error| err(&full, e.message().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers() {
        let p = ModelParams::default();
        assert_eq!((p.omega, p.zeta, p.b0, p.b1, p.eta), (1.5, 0.08, 1.0, 4.0, 10.0));
        assert!((p.stiffness.single_contact_span() - 0.8 * std::f64::consts::PI).abs() < 1e-15);
        p.validate().unwrap();
    }

    #[test]
    fn relative_pitch_noise_is_in_units_of_the_single_contact_span() {
        let mut s = StiffnessParams { sigma_delta_rel: Some(0.2), ..Default::default() };
        assert!((s.sigma_delta_abs() - 0.2 * 0.8 * std::f64::consts::PI).abs() < 1e-15);
        s.sigma_delta = Some(0.1);
        let p = ModelParams { stiffness: s, ..Default::default() };
        assert_eq!(p.validate().unwrap_err().path, "model.stiffness.sigma_delta");
    }

    #[test]
    fn validation_names_the_key() {
        let mut p = ModelParams::default();
        p.stiffness.duty = 1.5;
        assert_eq!(p.validate().unwrap_err().path, "model.stiffness.duty");
        let mut p = ModelParams::default();
        p.stiffness.fault.teeth = vec![50];
        assert_eq!(p.validate().unwrap_err().path, "model.stiffness.fault.teeth");
        let p = ModelParams { zeta: -0.1, ..ModelParams::default() };
        assert_eq!(p.validate().unwrap_err().path, "model.zeta");
    }

    #[test]
    fn fault_shorthand_moves_into_the_stiffness() {
        let p = ModelParams {
            fault: Some(FaultParams { teeth: vec![0, 1], ..Default::default() }),
            ..Default::default()
        };
        let p = p.normalized().unwrap();
        assert_eq!(p.stiffness.fault.teeth, vec![0, 1]);
        p.validate().unwrap();
    }
}

//! The continued parameter: a numeric model field by its dotted path, set directly.

use gearbif_model::ModelParams;

/// The numeric, deterministic fields of the model, by their path below `model.`.
pub const PATHS: [&str; 11] = [
    "omega",
    "zeta",
    "b0",
    "b1",
    "eta",
    "theta",
    "stiffness.duty",
    "stiffness.k_max",
    "stiffness.k_min",
    "stiffness.phase",
    "stiffness.fault.severity",
];

/// Paths of the model that are numbers but cannot be continued, and why.
fn refused(rel: &str) -> Option<&'static str> {
    match rel {
        "stiffness.sigma_k" | "stiffness.sigma_delta" | "stiffness.sigma_delta_rel" => Some(
            "is a noise parameter: any value above 0 makes the strobe map random, and only a deterministic gear has periodic orbits to continue",
        ),
        // The strobe map is the gear's Poincaré map only where the mesh period P is a rational
        // multiple of 2π (its base period 2πm, m the least such multiple): no interval of P
        // keeps m, and between the rationals the gear is quasi-periodic with no fixed points.
        "stiffness.period" => Some(
            "changes the period of the meshing stiffness, and with it the base period of the strobe map: the gear is periodic only where P is a rational multiple of 2π, which no interval of P stays, so its orbits cannot be continued in P; continue in model.omega instead (it scales the mesh and forcing frequencies together)",
        ),
        "stiffness.wheel_teeth" | "stiffness.z" => {
            Some("is a whole number (the teeth on the wheel); a continuation needs a real parameter")
        }
        _ => None,
    }
}

/// The parameter, by its normalised path (`model.omega`): also its column's name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Parameter {
    rel: &'static str,
}

impl Parameter {
    /// The parameter at `path` (with or without `model.`; `B0`, `B1` and the `model.fault`
    /// shorthand are accepted), or why it cannot be continued.
    pub fn new(path: &str) -> Result<Parameter, String> {
        let rel = path.strip_prefix("model.").unwrap_or(path);
        let rel = match rel {
            "B0" => "b0",
            "B1" => "b1",
            "fault.severity" => "stiffness.fault.severity",
            r => r,
        };
        if let Some(why) = refused(rel) {
            return Err(format!("model.{rel} {why}"));
        }
        PATHS.iter().find(|&&p| p == rel).map(|&rel| Parameter { rel }).ok_or_else(|| {
            format!(
                "model.{rel} is not a numeric parameter of the model; give one of {}",
                PATHS.iter().map(|p| format!("model.{p}")).collect::<Vec<_>>().join(", ")
            )
        })
    }

    /// The path, such as `model.omega`.
    pub fn path(&self) -> String {
        format!("model.{}", self.rel)
    }

    fn field<'m>(&self, m: &'m mut ModelParams) -> &'m mut f64 {
        let s = &mut m.stiffness;
        match self.rel {
            "omega" => &mut m.omega,
            "zeta" => &mut m.zeta,
            "b0" => &mut m.b0,
            "b1" => &mut m.b1,
            "eta" => &mut m.eta,
            "theta" => &mut m.theta,
            "stiffness.duty" => &mut s.duty,
            "stiffness.k_max" => &mut s.k_max,
            "stiffness.k_min" => &mut s.k_min,
            "stiffness.phase" => &mut s.phase,
            "stiffness.fault.severity" => &mut s.fault.severity,
            other => unreachable!("{other} is one of PATHS"),
        }
    }

    /// The parameter's value in `model`.
    pub fn get(&self, model: &ModelParams) -> f64 {
        *self.field(&mut model.clone())
    }

    /// `model` with the parameter set to `value`.
    pub fn set(&self, model: &ModelParams, value: f64) -> ModelParams {
        let mut m = model.clone();
        *self.field(&mut m) = value;
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_normalised_and_noise_is_refused() {
        assert_eq!(Parameter::new("omega").unwrap().path(), "model.omega");
        assert_eq!(Parameter::new("model.B1").unwrap().path(), "model.b1");
        let p = Parameter::new("model.stiffness.k_min").unwrap();
        assert_eq!(p.get(&p.set(&ModelParams::default(), 0.7)), 0.7);
        assert!(Parameter::new("model.stiffness.sigma_k").unwrap_err().contains("noise"));
        assert!(Parameter::new("model.omgea").unwrap_err().contains("not a numeric parameter"));
        assert!(Parameter::new("model.stiffness.period").unwrap_err().contains("base period"));
        // Every path names a field of the model as serde spells it.
        let json = serde_json::to_value(ModelParams::default()).unwrap();
        for p in PATHS {
            let ptr = format!("/{}", p.replace('.', "/"));
            assert!(json.pointer(&ptr).is_some_and(|v| v.is_f64()), "{p}");
        }
    }
}

//! The continuation job explain writes for a seed along one sweep axis: the sweep's gear at the
//! seed's sweep point, the orbit as the start, the sweep's range of that axis, and for a sweep
//! over two model axes the curves of its special points over the other axis's range. The job is
//! written as a TOML file a user can rerun with `gearbif continue`, and read back by the one
//! job reader, so it is validated as any hand-written job is.

use crate::seeds::Seed;
use gearbif_continuation::ContinuationJob;
use serde_json::Value;
use std::path::Path;

/// What a sweep gives every job: its name, model, section phase and axes with their ranges.
#[derive(Debug, Clone)]
pub struct SweepGear {
    pub name: String,
    /// The sweep's normalised `[model]`.
    pub model: Value,
    pub section_phase: f64,
    /// The sweep's model axes: path (as the sweep names it) and `[min, max]` of its values.
    pub axes: Vec<(String, [f64; 2])>,
    /// For each of `axes`, its index among all the sweep's axes.
    pub index: Vec<usize>,
}

/// A JSON value as TOML (`null`s dropped: TOML has none, and a missing key is the default).
fn to_toml(v: &Value) -> Option<toml::Value> {
    Some(match v {
        Value::Null => return None,
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => toml::Value::Integer(i),
            (_, Some(f)) => toml::Value::Float(f),
            _ => return None,
        },
        Value::String(s) => toml::Value::String(s.clone()),
        Value::Array(a) => toml::Value::Array(a.iter().filter_map(to_toml).collect()),
        Value::Object(o) => {
            toml::Value::Table(o.iter().filter_map(|(k, v)| Some((k.clone(), to_toml(v)?))).collect())
        }
    })
}

/// `model` with the value at the path `rel` (below `model.`) set to `x`.
fn set(model: &mut Value, rel: &str, x: f64) {
    let mut at = model;
    let keys: Vec<&str> = rel.split('.').collect();
    for k in &keys[..keys.len() - 1] {
        if !at[*k].is_object() {
            at[*k] = Value::Object(Default::default());
        }
        at = &mut at[*k];
    }
    at[keys[keys.len() - 1]] = serde_json::json!(x);
}

/// A job name's part for an axis: its path below `model.`.
pub fn short(path: &str) -> String {
    gearbif_reconcile::continuation::relative(path)
}

/// The continuation of `seed` along the sweep's model axis `k` (an index into
/// [`SweepGear::axes`]), with the curves over the other model axis when the sweep has two: the
/// job's name and its TOML text.
pub fn job_text(gear: &SweepGear, seed: &Seed, k: usize) -> (String, String) {
    let (path, range) = &gear.axes[k];
    let mut model = gear.model.clone();
    for (j, (p, _)) in gear.axes.iter().enumerate() {
        set(&mut model, &short(p), seed.axes[gear.index[j]]);
    }
    let name = format!("{}-{}-a{}", gear.name, short(path), seed.attractor_id);
    let orbit: Vec<Value> = seed.orbit.iter().map(|p| serde_json::json!([p[0], p[1]])).collect();
    let mut continuation = serde_json::json!({
        "parameter": path,
        "range": range,
        "start": { "orbit": orbit, "period": seed.period },
        "switch": true,
    });
    if gear.axes.len() == 2 {
        let (other, other_range) = &gear.axes[1 - k];
        continuation["curves"] = serde_json::json!({
            "parameter": other,
            "range": other_range,
            "kinds": ["fold", "period-doubling", "grazing"],
        });
    }
    let job = serde_json::json!({
        "name": name,
        "model": model,
        "run": { "section_phase": gear.section_phase },
        "continuation": continuation,
    });
    let table = to_toml(&job).expect("a job is an object");
    let text = format!(
        "# Written by `gearbif explain` for the sweep '{}': its attractor {} (period {}) at {}.\n{}",
        gear.name,
        seed.attractor_id,
        seed.period,
        gear.axes
            .iter()
            .enumerate()
            .map(|(j, (p, _))| format!("{p} = {}", seed.axes[gear.index[j]]))
            .collect::<Vec<_>>()
            .join(", "),
        toml::to_string(&table).expect("TOML from TOML values")
    );
    (name, text)
}

/// Reads the job back through the continuation job reader; `file` names it in errors.
pub fn parse(text: &str, file: &Path) -> Result<ContinuationJob, crate::ExplainError> {
    ContinuationJob::parse(text, file).map_err(|e| crate::ExplainError::Input(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_becomes_a_job_the_reader_accepts() {
        let gear = SweepGear {
            name: "atlas".into(),
            model: serde_json::json!({"omega": 1.5, "b1": 2.2, "zeta": 0.05, "stiffness": {"sigma_k": 0.0}, "theta": null}),
            section_phase: 0.25,
            axes: vec![("model.omega".into(), [1.0, 2.0]), ("model.b1".into(), [1.0, 3.0])],
            index: vec![0, 1],
        };
        let seed =
            Seed { attractor_id: 4, period: 1, axes: vec![1.25, 2.5], orbit: vec![[0.5, -0.25]], seen_at: 1 };
        let (name, text) = job_text(&gear, &seed, 0);
        assert_eq!(name, "atlas-omega-a4");
        let job = parse(&text, Path::new("a.toml")).unwrap();
        assert_eq!((job.model.omega, job.model.b1), (1.25, 2.5), "the gear at the seed's point");
        assert_eq!(job.run.section_phase, 0.25);
        assert_eq!(job.continuation.parameter, "model.omega");
        assert_eq!(job.continuation.range, [1.0, 2.0]);
        let curves = job.continuation.curves.as_ref().unwrap();
        assert_eq!((curves.parameter.as_str(), curves.range), ("model.b1", [1.0, 3.0]));
        assert_eq!(
            job.continuation.start,
            gearbif_continuation::Start::Orbit { orbit: vec![[0.5, -0.25]], period: 1 }
        );
    }
}

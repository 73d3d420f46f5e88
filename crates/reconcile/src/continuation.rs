//! A `gearbif continue` directory, read through the store's reader
//! ([`gearbif_store::ContinuationResults`]) and its manifest (the gear it was run for).

use crate::error::ReconcileError;
use gearbif_rundir::contents::Holds;
use gearbif_store::ContinuationResults;
use serde_json::Value;
use std::path::Path;

/// A continuation's results and the gear they are of.
#[derive(Debug, Clone)]
pub struct Continuation {
    /// The directory as the user named it (for the `continuation` column).
    pub name: String,
    pub results: ContinuationResults,
    /// The manifest's normalised `[model]` (the gear at the start).
    pub model: Value,
    /// The manifest's normalised `[run]` (its `section_phase`).
    pub run: Value,
}

impl Continuation {
    pub fn open(dir: &Path) -> Result<Continuation, ReconcileError> {
        let shown = dir.display();
        let manifest = match Holds::of(dir).map_err(|e| ReconcileError::Input(e.to_string()))? {
            Holds::Continuation(m) => m,
            Holds::Nothing if !dir.exists() => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: no such directory; give a continuation's output directory (`gearbif continue`)"
                )));
            }
            other => {
                return Err(ReconcileError::Input(format!(
                    "{shown}: not a continuation's output directory (it holds {})",
                    other.describe()
                )));
            }
        };
        if manifest["state"].as_str() != Some("complete") {
            return Err(ReconcileError::Input(format!("{shown}: the continuation is not finished")));
        }
        let results = ContinuationResults::open(dir)?;
        Ok(Continuation {
            name: shown.to_string(),
            results,
            model: manifest["job"]["model"].clone(),
            run: manifest["job"]["run"].clone(),
        })
    }
}

/// `path` below `model.` with the aliases the job readers accept (`B1`, `fault.severity`).
pub fn relative(path: &str) -> String {
    let rel = path.strip_prefix("model.").unwrap_or(path);
    match rel {
        "B0" => "b0".into(),
        "B1" => "b1".into(),
        "fault.severity" => "stiffness.fault.severity".into(),
        r => r.into(),
    }
}

/// The value at the relative path `rel` of a `[model]` JSON object.
pub fn model_value<'a>(model: &'a Value, rel: &str) -> Option<&'a Value> {
    rel.split('.').try_fold(model, |v, key| v.get(key))
}

/// `model` with the values at the relative paths `skip` removed.
fn without(model: &Value, skip: &[String]) -> Value {
    let mut m = model.clone();
    for rel in skip {
        let mut keys: Vec<&str> = rel.split('.').collect();
        let last = keys.pop().unwrap_or_default();
        if let Some(obj) = keys.iter().try_fold(&mut m, |v, k| v.get_mut(*k)).and_then(|v| v.as_object_mut())
        {
            obj.remove(last);
        }
    }
    m
}

/// The leaves where two `[model]` objects differ, as `path: a vs b`.
pub fn differences(a: &Value, b: &Value, skip: &[String]) -> Vec<String> {
    fn walk(prefix: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let null = Value::Null;
                    walk(&format!("{prefix}.{k}"), x.get(k).unwrap_or(&null), y.get(k).unwrap_or(&null), out);
                }
            }
            _ if a != b => out.push(format!("{prefix}: {a} vs {b}")),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("model", &without(a, skip), &without(b, skip), &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_differ_only_outside_the_skipped_paths() {
        let a = serde_json::json!({"omega": 1.5, "b1": 2.2, "stiffness": {"sigma_k": 0.0, "duty": 0.5}});
        let b = serde_json::json!({"omega": 3.0, "b1": 2.2, "stiffness": {"sigma_k": 0.0, "duty": 0.6}});
        assert_eq!(differences(&a, &b, &["omega".into()]), vec!["model.stiffness.duty: 0.5 vs 0.6"]);
        assert!(differences(&a, &b, &["omega".into(), "stiffness.duty".into()]).is_empty());
        assert_eq!(relative("model.B1"), "b1");
        assert_eq!(model_value(&a, "stiffness.duty"), Some(&serde_json::json!(0.5)));
    }
}

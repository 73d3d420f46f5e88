//! Reading a model from a TOML file and `--set` overrides.

use crate::failure::Failure;
use gearbif_model::{GearPair, ModelParams};
use std::path::Path;

/// Reads a file as UTF-8 text; a missing or non-UTF-8 file is an input error naming it.
pub fn read_text(path: &Path) -> Result<String, Failure> {
    let bytes =
        std::fs::read(path).map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
    String::from_utf8(bytes).map_err(|e| {
        Failure::input(format!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })
}

/// A `--set` value: TOML (numbers, booleans, arrays, quoted strings), or else a bare string.
pub fn parse_value(text: &str) -> toml::Value {
    format!("v = {text}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// `--set PATH=VALUE` split at its `=`.
fn split_set(set: &str) -> Result<(&str, &str), Failure> {
    let (path, value) = set.split_once('=').ok_or_else(|| {
        Failure::input(format!("--set {set}: expected PATH=VALUE, such as stiffness.sigma_k=0.1"))
    })?;
    Ok((path.trim(), value.trim()))
}

/// The model of `file` (its `[model]` table, or the whole file) with `sets` applied, validated.
/// A `gear.KEY=VALUE` set changes the file's `[gear]` pair before it is mapped (a speed of a
/// `gear.speed_rpm` sweep, say); the others change the mapped model.
pub fn load_model(file: Option<&Path>, sets: &[String]) -> Result<ModelParams, Failure> {
    let (gear_sets, sets): (Vec<&String>, Vec<&String>) =
        sets.iter().partition(|s| s.trim_start().starts_with("gear."));
    let mut params = match file {
        None => ModelParams::default(),
        Some(path) => {
            let text = read_text(path)?;
            let mut table: toml::Table = text
                .parse()
                .map_err(|e: toml::de::Error| Failure::input(format!("{}: {e}", path.display())))?;
            let gear = match table.remove("gear") {
                Some(toml::Value::Table(g)) => Some(g),
                Some(_) => return Err(Failure::input(format!("{}: gear: expected a table", path.display()))),
                None => None,
            };
            let model = match table.remove("model") {
                Some(toml::Value::Table(m)) => m,
                Some(_) => {
                    return Err(Failure::input(format!("{}: model: expected a table", path.display())));
                }
                // A job file with `[gear]` and no `[model]`: the pair gives the whole model.
                None if gear.is_some() => toml::Table::new(),
                None => table,
            };
            if gear.is_some() {
                refuse_mapped_keys(path, &model)?;
            }
            let p: ModelParams = toml::Value::Table(model).try_into().map_err(|e: toml::de::Error| {
                Failure::input(format!("{}: model: {}", path.display(), e.message()))
            })?;
            let p = p.normalized().map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
            match gear {
                None => p,
                Some(g) => map_pair(path, g, &p, &gear_sets)?,
            }
        }
    };
    if let (Some(set), false) = (gear_sets.first(), params_from_gear(file)) {
        return Err(Failure::input(format!(
            "--set {set}: gear.* keys need a --model file with a [gear] section"
        )));
    }
    for set in sets {
        let (path, value) = split_set(set)?;
        params = params
            .with_override(path, parse_value(value))
            .map_err(|e| Failure::input(format!("--set {set}: {e}")))?;
    }
    let origin = file.map_or("model".to_string(), |p| p.display().to_string());
    params.validate().map_err(|e| Failure::input(format!("{origin}: {e}")))?;
    Ok(params)
}

/// Whether `file` has a `[gear]` section (a `gear.*` set needs one).
fn params_from_gear(file: Option<&Path>) -> bool {
    file.and_then(|p| std::fs::read_to_string(p).ok())
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| t.get("gear").is_some_and(toml::Value::is_table))
}

/// A `[model]` key the file's `[gear]` maps is refused, as in jobs (`gearbif_job::gear`): the
/// pair and the number would disagree.
fn refuse_mapped_keys(path: &Path, model: &toml::Table) -> Result<(), Failure> {
    for (key, value) in model {
        let nested: Vec<String> = match value {
            toml::Value::Table(t) => t.keys().map(|k| format!("{key}.{k}")).collect(),
            _ => vec![key.clone()],
        };
        if let Some(k) = nested.iter().find(|k| gearbif_job::gear::is_mapped(k)) {
            return Err(Failure::input(format!(
                "{}: model.{k}: given by the [gear] section; set it there, in SI units",
                path.display()
            )));
        }
    }
    Ok(())
}

/// The model `[gear]` maps to, over the `[model]` keys it leaves open (broken teeth, noise):
/// the same model a job with this `[gear]` integrates.
fn map_pair(
    path: &Path,
    gear: toml::Table,
    open: &ModelParams,
    sets: &[&String],
) -> Result<ModelParams, Failure> {
    let mut pair: GearPair = toml::Value::Table(gear)
        .try_into()
        .map_err(|e: toml::de::Error| Failure::input(format!("{}: gear: {}", path.display(), e.message())))?;
    for set in sets {
        let (key, value) = split_set(set)?;
        pair = pair
            .with_override(key, parse_value(value))
            .map_err(|e| Failure::input(format!("--set {set}: {e}")))?;
    }
    let mapping =
        pair.map().map_err(|e| Failure::input(format!("{}: {}: {}", path.display(), e.path, e.message)))?;
    Ok(mapping.apply(open))
}

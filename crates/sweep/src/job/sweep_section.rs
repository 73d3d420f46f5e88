//! Reading and validating `[sweep]` (SPEC §4): the axes in file order, `follow` and
//! `direction`, the initial conditions, and every combination of axis values checked against
//! the model (or the gear pair) it gives.

use super::{Axis, Direction, FULL_VALIDATION_POINTS, Follow, Job, SweepSection, is_gear_path};
use crate::axis::{AxisSpec, InitialSpec};
use gearbif_job::gear::is_mapped;
use gearbif_job::{JobError, Reader};
use gearbif_model::{GearPair, ModelParams};

const AXIS_TAGS: [&str; 3] = ["list", "linspace", "logspace"];

/// Applies one axis value to a model: as a float, or as an integer for integer parameters.
pub fn apply_axis(
    model: &ModelParams,
    path: &str,
    value: f64,
) -> Result<ModelParams, gearbif_model::ParamError> {
    match model.with_override(path, toml::Value::Float(value)) {
        Ok(m) => Ok(m),
        Err(e) if value.fract() == 0.0 && value.abs() < 2f64.powi(53) => {
            model.with_override(path, toml::Value::Integer(value as i64)).map_err(|_| e)
        }
        Err(e) => Err(e),
    }
}

/// The `gear.*` axes of `[sweep]` with their first values, for the job's base point (they may
/// give a key that `[gear]` leaves out). Without `[gear]`, such an axis is refused.
pub(super) fn first_gear_values(
    r: &Reader<'_>,
    sweep: &toml::Table,
    gear: bool,
) -> Result<Vec<(String, f64)>, JobError> {
    let mut axes = Vec::new();
    for (key, value) in sweep.iter().filter(|(k, _)| k.as_str() == "gear" || is_gear_path(k)) {
        collect_axes(r, &mut vec!["sweep".to_string(), key.clone()], value, &mut axes, gear)?;
    }
    Ok(axes
        .into_iter()
        .filter(|(_, spec, _)| !spec.is_empty())
        .map(|(path, spec, _)| (path, spec.value(0)))
        .collect())
}

pub(super) fn parse_sweep(
    r: &Reader<'_>,
    table: &toml::Table,
    model: &ModelParams,
    gear: Option<&GearPair>,
) -> Result<SweepSection, JobError> {
    let mut initial = None;
    let mut realizations = 1u32;
    let mut follow: Option<String> = None;
    let mut direction: Option<Direction> = None;
    // (path, spec, its key path in the file)
    let mut axes: Vec<(String, AxisSpec, Vec<String>)> = Vec::new();
    for (key, value) in table {
        match key.as_str() {
            "initial" => {
                let spec: InitialSpec = value.clone().try_into().map_err(|e: toml::de::Error| {
                    r.error(&["sweep", "initial"], format!("{}; expected {{ list = [[x0, v0], …] }}, {{ grid = {{ x0 = [a, b, n], v0 = [a, b, n] }} }} or {{ random = {{ n = N, x0 = [a, b], v0 = [a, b] }} }}", e.message().trim()))
                })?;
                validate_initial(r, &spec)?;
                initial = Some(spec);
            }
            "realizations" => {
                realizations =
                    value.as_integer().and_then(|n| u32::try_from(n).ok()).filter(|&n| n >= 1).ok_or_else(
                        || {
                            r.error(
                                &["sweep", "realizations"],
                                format!("must be a whole number from 1 to {}, got {value}", u32::MAX),
                            )
                        },
                    )?;
            }
            "follow" => {
                let path = value.as_str().ok_or_else(|| {
                    r.error(
                        &["sweep", "follow"],
                        format!("must be the path of one of the sweep's axes, as a string, such as follow = \"model.omega\"; got {value}"),
                    )
                })?;
                follow = Some(path.to_string());
            }
            "direction" => {
                let d = value.clone().try_into().map_err(|_| {
                    r.error(
                        &["sweep", "direction"],
                        format!("must be \"up\", \"down\" or \"both\", got {value}"),
                    )
                })?;
                direction = Some(d);
            }
            _ => collect_axes(
                r,
                &mut vec!["sweep".to_string(), key.clone()],
                value,
                &mut axes,
                gear.is_some(),
            )?,
        }
    }
    let initial = initial.ok_or_else(|| {
        r.error(
            &["sweep"],
            "missing key `initial`: give the initial conditions, such as initial = { list = [[-9.0, 1.0]] }",
        )
    })?;

    // File order, whether a path was written as one quoted key or as nested tables.
    axes.sort_by_key(|(_, _, at)| r.span_of(at).map_or(usize::MAX, |s| s.start));
    for (i, (path, _, at)) in axes.iter().enumerate() {
        if axes[..i].iter().any(|(p, _, _)| p == path) {
            return Err(r.error(at, format!("the axis {path} is given twice")));
        }
    }
    let mut out = Vec::new();
    for (path, spec, at) in &axes {
        validate_axis(r, model, path, spec, at, gear)?;
        out.push(Axis { path: path.clone(), spec: spec.clone() });
    }
    if let Some(pair) = gear {
        for (i, (_, spec, at)) in axes.iter().enumerate().filter(|(_, (p, _, _))| is_gear_path(p)) {
            validate_gear_axis(r, model, pair, &out, i, spec, at)?;
        }
    }
    let follow = validate_follow(r, &out, &initial, follow, direction)?;
    Ok(SweepSection { axes: out, initial, realizations, follow })
}

/// `follow` must name one of the axes by its path and needs a fixed set of starts; `direction`
/// needs `follow`.
fn validate_follow(
    r: &Reader<'_>,
    axes: &[Axis],
    initial: &InitialSpec,
    follow: Option<String>,
    direction: Option<Direction>,
) -> Result<Option<Follow>, JobError> {
    let Some(path) = follow else {
        return match direction {
            Some(_) => Err(r.error(
                &["sweep", "direction"],
                "direction needs follow: name the axis to follow, such as follow = \"model.omega\"",
            )),
            None => Ok(None),
        };
    };
    let Some(axis) = axes.iter().find(|a| a.path == path) else {
        let names: Vec<&str> = axes.iter().map(|a| a.path.as_str()).collect();
        let have = if names.is_empty() {
            "the sweep has no model axis".to_string()
        } else {
            format!("its axes are {}", names.join(", "))
        };
        return Err(r.error(&["sweep", "follow"], format!("{path:?} is not an axis of this sweep; {have}")));
    };
    if matches!(initial, InitialSpec::Random { .. }) {
        return Err(r.error(
            &["sweep", "follow"],
            "a quasi-static sweep follows each start along its axis, so it takes initial = { list = … } or { grid = … }, not random initial conditions",
        ));
    }
    Ok(Some(Follow { path: axis.path.clone(), direction: direction.unwrap_or(Direction::Both) }))
}

/// Walks `sweep.<key>`: a table with `list`, `linspace` or `logspace` is an axis whose path is
/// its key path below `sweep`; other tables are descended (`model.stiffness.sigma_k = {…}`
/// without quotes makes nested tables).
fn collect_axes(
    r: &Reader<'_>,
    at: &mut Vec<String>,
    value: &toml::Value,
    axes: &mut Vec<(String, AxisSpec, Vec<String>)>,
    gear: bool,
) -> Result<(), JobError> {
    let path = at[1..].join(".");
    if is_gear_path(&path) || path == "gear" {
        if !gear {
            return Err(r.error(
                at,
                "a gear.* axis sweeps a key of [gear], and this job has no [gear] section; sweep a model.* parameter, or define the model by a [gear] pair",
            ));
        }
    } else if gear && is_mapped(&path) {
        return Err(r.error(
            at,
            format!(
                "{path} is mapped from [gear] in this job; sweep the pair's own key instead (such as \"gear.speed_rpm\" for model.omega)"
            ),
        ));
    } else if !path.starts_with("model.") && path != "model" {
        return Err(r.error(
            at,
            "unknown key; [sweep] takes `initial`, `realizations`, `follow`, `direction` and model parameter axes such as \"model.stiffness.sigma_k\" = { linspace = [0.0, 0.4, 201] }",
        ));
    }
    let Some(table) = value.as_table() else {
        return Err(r.error(at, format!("an axis is a table {{ list = [...] }}, {{ linspace = [a, b, n] }} or {{ logspace = [a, b, n] }}, got {}", value.type_str())));
    };
    if table.keys().any(|k| AXIS_TAGS.contains(&k.as_str())) {
        let spec: AxisSpec = value.clone().try_into().map_err(|e: toml::de::Error| {
            r.error(at, format!("{}; expected {{ list = [v, …] }}, {{ linspace = [a, b, n] }} or {{ logspace = [a, b, n] }}", e.message().trim()))
        })?;
        axes.push((path, spec, at.clone()));
        return Ok(());
    }
    if table.is_empty() {
        return Err(r.error(at, "an empty table is not an axis; give { list = [...] }, { linspace = [a, b, n] } or { logspace = [a, b, n] }"));
    }
    for (k, v) in table {
        at.push(k.clone());
        collect_axes(r, at, v, axes, gear)?;
        at.pop();
    }
    Ok(())
}

fn validate_axis(
    r: &Reader<'_>,
    model: &ModelParams,
    path: &str,
    spec: &AxisSpec,
    at: &[String],
    gear: Option<&GearPair>,
) -> Result<(), JobError> {
    let (tag, a, b, n) = match spec {
        AxisSpec::List(v) => {
            if v.is_empty() {
                return Err(r.error(at, "empty range: the list has no values"));
            }
            ("list", 0.0, 0.0, v.len() as u64)
        }
        &AxisSpec::Linspace(a, b, n) => ("linspace", a, b, n),
        &AxisSpec::Logspace(a, b, n) => ("logspace", a, b, n),
    };
    let mut at_tag = at.to_vec();
    at_tag.push(tag.to_string());
    if n == 0 {
        return Err(r.error(&at_tag, format!("empty range: {tag} = [a, b, n] needs n ≥ 1, got n = 0")));
    }
    if n > 10_000_000 {
        return Err(r.error(&at_tag, format!("{n} values on one axis is too many (at most 10^7)")));
    }
    if !(a.is_finite() && b.is_finite()) {
        return Err(r.error(&at_tag, "the ends must be finite numbers"));
    }
    if matches!(spec, AxisSpec::Logspace(..)) && (a.abs() > 300.0 || b.abs() > 300.0) {
        return Err(r.error(&at_tag, "logspace takes exponents (decades): 10^a to 10^b, with |a|, |b| ≤ 300"));
    }
    if gear.is_some() && is_gear_path(path) {
        // Checked against the pair once every axis is known (`validate_gear_axis`).
        return Ok(());
    }
    if let Some(kind) = non_numeric_kind(model, path) {
        return Err(r.error(
            at,
            format!("not a numeric model parameter: {path} is {kind}; only numbers can be swept"),
        ));
    }
    // Every value alone on the base model: the path must exist, be numeric, and give a valid model.
    let values = spec.values();
    let checks = if values.len() > 2_000 {
        vec![values[0], values[values.len() / 2], values[values.len() - 1]]
    } else {
        values
    };
    for (i, &v) in checks.iter().enumerate() {
        if !v.is_finite() {
            return Err(r.error(at, format!("value {i} is not a finite number")));
        }
        let m = apply_axis(model, path, v)
            .map_err(|e| r.error(at, format!("not a numeric model parameter: {}", e.message)))?;
        m.validate().map_err(|e| r.error(at, format!("{path} = {v} gives an invalid model: {e}")))?;
    }
    Ok(())
}

/// Every value of the `gear.*` axis `i` (its sampled values past 2000), the other axes at their
/// first values, maps to a valid model; the error names the axis and the pair's key.
fn validate_gear_axis(
    r: &Reader<'_>,
    base: &ModelParams,
    pair: &GearPair,
    axes: &[Axis],
    i: usize,
    spec: &AxisSpec,
    at: &[String],
) -> Result<(), JobError> {
    let values = spec.values();
    let checks = if values.len() > 2_000 {
        vec![values[0], values[values.len() / 2], values[values.len() - 1]]
    } else {
        values
    };
    let mut point: Vec<f64> = axes.iter().map(|a| a.spec.value(0)).collect();
    for v in checks {
        point[i] = v;
        crate::tasks::model_at(base, Some(pair), axes, &point)
            .and_then(|m| m.validate())
            .map_err(|e| r.error(at, format!("{} = {v} gives an invalid pair: {e}", axes[i].path)))?;
    }
    Ok(())
}

/// What the parameter at `path` is, if it is in the model and not a number ("a string", …).
pub fn non_numeric_kind(model: &ModelParams, path: &str) -> Option<String> {
    let mut node = toml::Value::try_from(model).ok()?;
    for key in path.strip_prefix("model.").unwrap_or(path).split('.') {
        node = node.as_table_mut()?.remove(key)?;
    }
    match node {
        toml::Value::Float(_) | toml::Value::Integer(_) => None,
        toml::Value::Table(_) => Some("a table of parameters".into()),
        other => Some(format!("{} ({other})", article(other.type_str()))),
    }
}

fn article(kind: &str) -> String {
    if kind.starts_with(['a', 'e', 'i', 'o', 'u']) { format!("an {kind}") } else { format!("a {kind}") }
}

fn validate_initial(r: &Reader<'_>, spec: &InitialSpec) -> Result<(), JobError> {
    let at = |tag: &str, key: &str| -> Vec<String> {
        ["sweep", "initial", tag, key].iter().filter(|s| !s.is_empty()).map(|s| s.to_string()).collect()
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    match spec {
        InitialSpec::List(points) => {
            if points.is_empty() {
                return Err(r.error(&at("list", ""), "empty range: the list has no initial conditions"));
            }
            if let Some(i) = points.iter().position(|p| !finite(p)) {
                return Err(r.error(&at("list", &i.to_string()), "initial conditions must be finite numbers"));
            }
        }
        InitialSpec::Grid { x0, v0 } => {
            for (key, (a, b, n)) in [("x0", x0), ("v0", v0)] {
                if *n == 0 {
                    return Err(r.error(&at("grid", key), "empty range: [a, b, n] needs n ≥ 1"));
                }
                if !finite(&[*a, *b]) {
                    return Err(r.error(&at("grid", key), "the ends must be finite numbers"));
                }
            }
            if spec.checked_len().is_none_or(|n| n > 1 << 40) {
                return Err(r.error(&at("grid", ""), "too many grid points"));
            }
        }
        InitialSpec::Random { n, x0, v0 } => {
            if *n == 0 {
                return Err(r.error(&at("random", "n"), "empty range: n must be at least 1"));
            }
            for (key, box_) in [("x0", x0), ("v0", v0)] {
                if !finite(box_) || box_[0] > box_[1] {
                    return Err(r.error(
                        &at("random", key),
                        format!("must be [a, b] with finite a ≤ b, got [{}, {}]", box_[0], box_[1]),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Validates the combinations of axis values: all of them for up to
/// [`FULL_VALIDATION_POINTS`] model points, else the corners of the box. Also checks that the
/// task count fits.
pub(super) fn validate_points(r: &Reader<'_>, job: &Job) -> Result<(), JobError> {
    let tasks = crate::TaskList::checked_len(job)
        .ok_or_else(|| r.error(&["sweep"], "the task count overflows 64 bits"))?;
    if tasks > 1 << 48 {
        return Err(r.error(&["sweep"], format!("{tasks} tasks is too many (at most 2^48)")));
    }
    let axes = &job.sweep.axes;
    if axes.len() < 2 {
        return Ok(());
    }
    let lens: Vec<u64> = axes.iter().map(|a| a.spec.len()).collect();
    let points: u64 = lens.iter().product();
    let combos: Box<dyn Iterator<Item = Vec<u64>>> = if points <= FULL_VALIDATION_POINTS {
        Box::new((0..points).map(move |p| crate::tasks::digits(p, &lens)))
    } else {
        let lens2 = lens.clone();
        Box::new((0..1u64 << axes.len().min(16)).map(move |mask| {
            lens2.iter().enumerate().map(|(i, &n)| if mask >> i & 1 == 1 { n - 1 } else { 0 }).collect()
        }))
    };
    for idx in combos {
        let values: Vec<f64> = idx.iter().zip(axes).map(|(&i, a)| a.spec.value(i)).collect();
        let m = crate::tasks::model_at(&job.model, job.gear.as_ref().map(|g| &g.input), axes, &values);
        if let Err(e) = m.and_then(|m| m.validate().map(|_| ())) {
            let point: Vec<String> =
                axes.iter().zip(&values).map(|(a, v)| format!("{} = {v}", a.path)).collect();
            return Err(
                r.error(&["sweep"], format!("the point {} gives an invalid model: {e}", point.join(", ")))
            );
        }
    }
    Ok(())
}

//! `gearbif continue` job files: `[model]`, `[integrator]`, `[run]` and `[continuation]`
//! (SPEC §9), read with the located errors every job shares (file, line, key).

use crate::error::JobError;
use crate::gear::{GearRecord, gear_model, is_mapped};
use crate::identity::fingerprint;
use crate::kind::JobKind;
use crate::parameter::Parameter;
use crate::reader::{Reader, read_text};
use crate::sections::{IntegratorSection, check_integrator, check_section_phase};
use gearbif_model::{GearPair, Method, ModelParams};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The default tolerances of a continuation: tighter than a sweep's, because the Newton
/// corrector and the located special points are only as good as the map.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// A validated, normalised continuation job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationJob {
    pub name: String,
    pub model: ModelParams,
    /// `[gear]`, when the model is a gear pair's mapping (absent from the JSON otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear: Option<GearRecord>,
    pub integrator: IntegratorSection,
    pub run: RunSection,
    pub continuation: ContinuationSection,
    /// Where the job came from, for messages about it found later (not part of the job).
    #[serde(skip)]
    pub source: Source,
}

/// The job file and where its `continuation.start` key is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Source {
    pub file: PathBuf,
    pub start_position: Option<(usize, usize)>,
}

/// `[run]` of a continuation: how long to settle a `{ x0, v0 }` start, and the section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSection {
    /// Forcing periods integrated from `(x0, v0)` before the orbit is looked for.
    pub transient: u64,
    /// The section is at `τ = 2πn + section_phase`.
    pub section_phase: f64,
}

impl Default for RunSection {
    fn default() -> Self {
        RunSection { transient: 500, section_phase: 0.0 }
    }
}

/// Where the first orbit comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// Settle a trajectory from `(x0, v0)` for `run.transient` periods and take its orbit.
    Settle { x0: f64, v0: f64 },
    /// A point of the orbit (the first of `orbit`, at a strobe time `2πn`, `n` a multiple of
    /// the gear's own period) and its period.
    Orbit { orbit: Vec<[f64; 2]>, period: u32 },
}

/// `[continuation]`, normalised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSection {
    /// The parameter's normalised path, such as `model.omega`: also its column's name.
    pub parameter: String,
    /// A branch ends where it leaves `[range[0], range[1]]`.
    pub range: [f64; 2],
    pub start: Start,
    /// At a period doubling, also follow the branch of period `2p`.
    pub switch: bool,
    /// The first arclength step, and its bounds (in the norm of `(x, v, parameter)`).
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// The most points per direction of one branch.
    pub max_points: u32,
    /// The longest period looked for at the start and followed after doublings.
    pub max_period: u32,
    /// The most branches (the first and those switched to).
    pub max_branches: u32,
    /// `[continuation.curves]`: the special points continued in a second parameter (SPEC §11).
    /// Absent from the normalised job when the file has none, so the fingerprint of a
    /// one-parameter job is what it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curves: Option<CurvesSection>,
}

/// The kinds of special point whose curves can be continued, in their normalised order.
pub const CURVE_KINDS: [&str; 3] = ["fold", "period-doubling", "grazing"];

/// `[continuation.curves]`, normalised: the second parameter, its range, and which kinds of
/// special point of the one-parameter run are continued in both parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvesSection {
    /// The second parameter's normalised path, such as `model.b1`: also its column's name.
    pub parameter: String,
    /// A curve ends where its second parameter leaves `[range[0], range[1]]`.
    pub range: [f64; 2],
    /// A subset of [`CURVE_KINDS`], in that order.
    pub kinds: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurves {
    parameter: Option<String>,
    range: Option<Vec<f64>>,
    kinds: Option<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawContinuation {
    parameter: Option<String>,
    range: Option<Vec<f64>>,
    start: Option<toml::Table>,
    switch: bool,
    step: f64,
    min_step: f64,
    max_step: f64,
    max_points: u32,
    max_period: u32,
    max_branches: u32,
    curves: Option<RawCurves>,
}

impl Default for RawContinuation {
    fn default() -> Self {
        RawContinuation {
            parameter: None,
            range: None,
            start: None,
            switch: true,
            step: 0.01,
            min_step: 1e-7,
            max_step: 0.05,
            max_points: 5000,
            max_period: 64,
            max_branches: 16,
            curves: None,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJob {
    name: String,
    /// Accepted for symmetry with sweep jobs; a deterministic gear draws no random numbers.
    #[serde(default)]
    #[allow(dead_code)]
    seed: u64,
    #[serde(default)]
    model: ModelParams,
    #[serde(default)]
    gear: Option<GearPair>,
    #[serde(default)]
    integrator: toml::Table,
    #[serde(default)]
    run: RunSection,
    continuation: RawContinuation,
}

impl ContinuationJob {
    /// Reads and validates a continuation job file. A file that cannot be read, is not UTF-8,
    /// is not TOML, or breaks a rule is an error naming the file, the key and the line.
    pub fn load(path: &Path) -> Result<ContinuationJob, JobError> {
        ContinuationJob::parse(&read_text(path)?, path)
    }

    /// Parses and validates the text of a continuation job; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<ContinuationJob, JobError> {
        let r = Reader::new(file, text);
        let raw: RawJob = r.sections(JobKind::Continuation)?;
        r.check_name(&raw.name)?;
        let (model, gear) = gear_model(&r, raw.model, raw.gear, &[])?;
        refuse_noise(&r, &model)?;

        let mut integ = raw.integrator;
        let method_given = integ.contains_key("method");
        for key in ["rtol", "atol"] {
            integ.entry(key).or_insert(toml::Value::Float(DEFAULT_TOLERANCE));
        }
        let integrator: IntegratorSection = toml::Value::Table(integ)
            .try_into()
            .map_err(|e: toml::de::Error| r.error(&["integrator"], e.message().trim().to_string()))?;
        check_integrator(&r, &integrator)?;

        check_section_phase(&r, raw.run.section_phase)?;
        let continuation = parse_section(&r, raw.continuation, &model)?;
        if gear.is_some() && is_mapped(&continuation.parameter) {
            return Err(r.error(
                &["continuation", "parameter"],
                format!(
                    "{} is mapped from [gear] in this job, so it cannot be continued on its own; continue a job with the nondimensional [model] (`gearbif check` prints the pair's mapping)",
                    continuation.parameter
                ),
            ));
        }
        let integrator = choose_method(&r, integrator, method_given, &model, &continuation)?;
        Ok(ContinuationJob {
            name: raw.name,
            model,
            gear,
            integrator,
            run: raw.run,
            continuation,
            source: Source {
                file: file.to_path_buf(),
                start_position: r.position_of(&["continuation", "start"]),
            },
        })
    }

    /// The normalised job as compact JSON: what `gearbif.job` holds in every output file.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a job serializes")
    }

    /// [`fingerprint`] of [`ContinuationJob::to_json`]: equal for equal normalised jobs.
    pub fn fingerprint(&self) -> String {
        fingerprint(&self.to_json())
    }

    /// The continued parameter.
    pub fn parameter(&self) -> Parameter {
        Parameter::new(&self.continuation.parameter).expect("validated when the job was read")
    }

    /// A problem found with the job after it was read (the start settles on no orbit, say),
    /// named by its file and key.
    pub fn error_at(&self, key: &[&str], message: impl Into<String>) -> JobError {
        let start = key == ["continuation", "start"];
        JobError {
            file: self.source.file.clone(),
            key: Some(key.join(".")),
            position: if start { self.source.start_position } else { None },
            message: message.into(),
        }
    }
}

/// `[integrator] method`: the exact method by default wherever the gear allows it (`ζ > 0`
/// over the whole range), Dormand–Prince otherwise; a method the gear does not allow is refused.
fn choose_method(
    r: &Reader<'_>,
    mut integrator: IntegratorSection,
    given: bool,
    model: &ModelParams,
    c: &ContinuationSection,
) -> Result<IntegratorSection, JobError> {
    let mut zetas = vec![model.zeta];
    if c.parameter == "model.zeta" {
        zetas.extend(c.range);
    }
    if let Some(k) = c.curves.as_ref().filter(|k| k.parameter == "model.zeta") {
        zetas.extend(k.range);
    }
    // The ends of a zeta range, and the model's own: the exact method's closed form must hold
    // at each (no piece too near resonance for its damping).
    let holds = |z: f64| {
        let m = ModelParams { zeta: z, ..model.clone() };
        Method::Exact.supports_zeta(z).is_ok() && Method::Exact.supports_model(&m).is_ok()
    };
    if !given {
        let exact = zetas.iter().all(|&z| holds(z));
        integrator.method = if exact { Method::Exact } else { Method::Dopri5 };
    }
    for z in zetas {
        integrator.method.supports_zeta(z).map_err(|m| r.error(&["integrator", "method"], m))?;
        let m = ModelParams { zeta: z, ..model.clone() };
        integrator.method.supports_model(&m).map_err(|e| r.error(&["model", "zeta"], e))?;
    }
    Ok(integrator)
}

/// A noisy stiffness has no periodic orbits: name the key that makes it noisy.
fn refuse_noise(r: &Reader<'_>, model: &ModelParams) -> Result<(), JobError> {
    let s = &model.stiffness;
    let noisy = [
        ("sigma_k", Some(s.sigma_k)),
        ("sigma_delta", s.sigma_delta),
        ("sigma_delta_rel", s.sigma_delta_rel),
    ];
    for (key, value) in noisy {
        if let Some(v) = value.filter(|&v| v > 0.0) {
            return Err(r.error(
                &["model", "stiffness", key],
                format!(
                    "is {v}: a noisy stiffness makes the strobe map random, and `gearbif continue` follows the periodic orbits of a deterministic gear (faults are allowed); set it to 0, or sweep the noise with `gearbif run`"
                ),
            ));
        }
    }
    Ok(())
}

fn parse_section(
    r: &Reader<'_>,
    c: RawContinuation,
    model: &ModelParams,
) -> Result<ContinuationSection, JobError> {
    let at = |key: &str| vec!["continuation".to_string(), key.to_string()];
    let path = c.parameter.ok_or_else(|| {
        r.error(
            &["continuation"],
            "missing key `parameter`: the model path to continue in, such as \"model.omega\"",
        )
    })?;
    let parameter = Parameter::new(&path).map_err(|m| r.error(&at("parameter"), m))?;
    let range = c.range.ok_or_else(|| {
        r.error(&["continuation"], "missing key `range`: [low, high] of the parameter, such as [1.3, 1.7]")
    })?;
    let [lo, hi] =
        parse_range(r, &["continuation", "range"], range, model, &parameter, "where the branch starts")?;
    let start = c.start.ok_or_else(|| {
        r.error(
            &["continuation"],
            "missing key `start`: { x0 = …, v0 = … } or { orbit = [[x, v], …], period = p }",
        )
    })?;
    let start = parse_start(r, start)?;
    for (key, v) in [("step", c.step), ("min_step", c.min_step), ("max_step", c.max_step)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(r.error(&at(key), format!("must be a positive, finite number, got {v}")));
        }
    }
    if !(c.min_step <= c.step && c.step <= c.max_step) {
        return Err(r.error(
            &at("step"),
            format!("must lie in [min_step, max_step] = [{}, {}], got {}", c.min_step, c.max_step, c.step),
        ));
    }
    for (key, v) in
        [("max_points", c.max_points), ("max_period", c.max_period), ("max_branches", c.max_branches)]
    {
        if v == 0 {
            return Err(r.error(&at(key), "must be at least 1"));
        }
    }
    if let Start::Orbit { period, .. } = &start
        && *period > c.max_period
    {
        return Err(r.error(&at("start"), format!("period {period} is above max_period = {}", c.max_period)));
    }
    let curves = c.curves.map(|k| parse_curves(r, k, model, &parameter)).transpose()?;
    Ok(ContinuationSection {
        parameter: parameter.path(),
        range: [lo, hi],
        start,
        switch: c.switch,
        step: c.step,
        min_step: c.min_step,
        max_step: c.max_step,
        max_points: c.max_points,
        max_period: c.max_period,
        max_branches: c.max_branches,
        curves,
    })
}

/// A `[low, high]` range of `parameter` at the key `key`: finite, not empty, a valid model at
/// both ends, and holding the model's own value (`what` says what starts there).
fn parse_range(
    r: &Reader<'_>,
    key: &[&str],
    range: Vec<f64>,
    model: &ModelParams,
    parameter: &Parameter,
    what: &str,
) -> Result<[f64; 2], JobError> {
    let [lo, hi] = range[..] else {
        return Err(r.error(key, format!("must be [low, high], got {} numbers", range.len())));
    };
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(r.error(key, "the ends must be finite numbers"));
    }
    if lo >= hi {
        return Err(r.error(key, format!("empty range: [{lo}, {hi}] needs low < high")));
    }
    for v in [lo, hi] {
        parameter
            .set(model, v)
            .validate()
            .map_err(|e| r.error(key, format!("{} = {v} gives an invalid model: {e}", parameter.path())))?;
    }
    let start_value = parameter.get(model);
    if !(lo..=hi).contains(&start_value) {
        return Err(r.error(
            key,
            format!("the model's {} = {start_value} ({what}) is outside [{lo}, {hi}]", parameter.path()),
        ));
    }
    Ok([lo, hi])
}

/// `[continuation.curves]`: a second parameter other than the first, its range around the
/// model's value of it, and the kinds (all three by default).
fn parse_curves(
    r: &Reader<'_>,
    k: RawCurves,
    model: &ModelParams,
    first: &Parameter,
) -> Result<CurvesSection, JobError> {
    let at = |key: &'static str| ["continuation", "curves", key];
    let path = k.parameter.ok_or_else(|| {
        r.error(
            &["continuation", "curves"],
            "missing key `parameter`: the second model path the special points are continued in, such as \"model.b1\"",
        )
    })?;
    let parameter = Parameter::new(&path).map_err(|m| r.error(&at("parameter"), m))?;
    if parameter == *first {
        return Err(r.error(
            &at("parameter"),
            format!(
                "{} is already the continuation's parameter; the curves need a second one, such as model.b1",
                parameter.path()
            ),
        ));
    }
    let range = k.range.ok_or_else(|| {
        r.error(
            &["continuation", "curves"],
            "missing key `range`: [low, high] of the second parameter, such as [1.0, 6.0]",
        )
    })?;
    let range = parse_range(
        r,
        &at("range"),
        range,
        model,
        &parameter,
        "where the one-parameter run is made and the curves start",
    )?;
    let kinds = match k.kinds {
        None => CURVE_KINDS.iter().map(|s| s.to_string()).collect(),
        Some(given) => {
            if given.is_empty() {
                return Err(r.error(&at("kinds"), format!("is empty; give some of {CURVE_KINDS:?}")));
            }
            if let Some(bad) = given.iter().find(|g| !CURVE_KINDS.contains(&g.as_str())) {
                return Err(r.error(
                    &at("kinds"),
                    format!("unknown kind \"{bad}\": the curves are of {CURVE_KINDS:?}"),
                ));
            }
            CURVE_KINDS.iter().filter(|c| given.iter().any(|g| g == *c)).map(|s| s.to_string()).collect()
        }
    };
    Ok(CurvesSection { parameter: parameter.path(), range, kinds })
}

fn parse_start(r: &Reader<'_>, t: toml::Table) -> Result<Start, JobError> {
    let at = ["continuation", "start"];
    let expected = "expected { x0 = …, v0 = … } or { orbit = [[x, v], …], period = p }";
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Settle {
        x0: f64,
        v0: f64,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Orbit {
        orbit: Vec<[f64; 2]>,
        period: u32,
    }
    let bad = |e: toml::de::Error| r.error(&at, format!("{}; {expected}", e.message().trim()));
    let start = if t.contains_key("orbit") || t.contains_key("period") {
        let o: Orbit = toml::Value::Table(t).try_into().map_err(bad)?;
        if o.orbit.is_empty() {
            return Err(r.error(&at, "the orbit has no points"));
        }
        if o.period == 0 {
            return Err(r.error(&at, "period must be at least 1"));
        }
        Start::Orbit { orbit: o.orbit, period: o.period }
    } else {
        let s: Settle = toml::Value::Table(t).try_into().map_err(bad)?;
        Start::Settle { x0: s.x0, v0: s.v0 }
    };
    let finite = match &start {
        Start::Settle { x0, v0 } => x0.is_finite() && v0.is_finite(),
        Start::Orbit { orbit, .. } => orbit.iter().flatten().all(|v| v.is_finite()),
    };
    if !finite {
        return Err(r.error(&at, "the start must be finite numbers"));
    }
    Ok(start)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "name = \"c\"\n[model]\nomega = 1.5\n[continuation]\nparameter = \"model.omega\"\nrange = [1.3, 1.7]\nstart = { x0 = -9.0, v0 = 1.0 }\n";

    fn parse(text: &str) -> Result<ContinuationJob, JobError> {
        ContinuationJob::parse(text, Path::new("c.toml"))
    }

    #[test]
    fn defaults_and_normalisation() {
        let j = parse(BASE).unwrap();
        assert_eq!((j.integrator.rtol, j.integrator.atol), (1e-10, 1e-10));
        assert_eq!(j.integrator.method, Method::Exact);
        let j = parse(&BASE.replace("[model]\n", "[integrator]\nmethod = \"dopri5\"\n[model]\n")).unwrap();
        assert_eq!(j.integrator.method, Method::Dopri5);
        // Undamped, the exact method cannot be the default, and is refused when asked for.
        let undamped = BASE.replace("omega = 1.5", "omega = 1.5\nzeta = 0.0");
        assert_eq!(parse(&undamped).unwrap().integrator.method, Method::Dopri5);
        let e =
            parse(&undamped.replace("[model]\n", "[integrator]\nmethod = \"exact\"\n[model]\n")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("integrator.method"), "{e}");
        let zeta = BASE.replace("\"model.omega\"", "\"model.zeta\"").replace("[1.3, 1.7]", "[0.0, 0.1]");
        assert_eq!(
            parse(&zeta.replace("omega = 1.5", "zeta = 0.05")).unwrap().integrator.method,
            Method::Dopri5
        );
        assert_eq!(j.run.transient, 500);
        assert!(j.continuation.switch);
        assert_eq!(j.continuation.start, Start::Settle { x0: -9.0, v0: 1.0 });
        let j =
            parse(&BASE.replace("\"model.omega\"", "\"B1\"").replace("[1.3, 1.7]", "[3.0, 5.0]")).unwrap();
        assert_eq!(j.continuation.parameter, "model.b1");
        let j =
            parse(&BASE.replace("{ x0 = -9.0, v0 = 1.0 }", "{ orbit = [[3.2, 2.3]], period = 3 }")).unwrap();
        assert_eq!(j.continuation.start, Start::Orbit { orbit: vec![[3.2, 2.3]], period: 3 });
    }

    /// A continuation of a `[gear]` pair continues its mapped model; a parameter the pair maps
    /// is refused.
    #[test]
    fn a_gear_pair_is_continued_in_a_key_it_leaves_open() {
        let gear = "[gear]\npinion_teeth = 20\nwheel_teeth = 50\nspeed_rpm = 9000.0\nmass_kg = 0.5\npinion_base_radius_m = 0.025\nk_max_n_per_m = 2e8\nk_min_n_per_m = 1e8\ncontact_ratio = 1.6\ndamping_ratio = 0.08\nbacklash_um = 100.0\ntorque_nm = 50.0\nte_amplitude_um = 40.0\n";
        let text = format!(
            "name = \"c\"\n{gear}[continuation]\nparameter = \"model.theta\"\nrange = [-0.5, 0.5]\nstart = {{ x0 = -9.0, v0 = 1.0 }}\n"
        );
        let j = parse(&text).unwrap();
        let g = j.gear.as_ref().unwrap();
        assert_eq!((j.model.omega, j.model.stiffness.duty), (g.mapped.omega, 0.6));
        assert!((j.model.omega - 0.3 * std::f64::consts::PI).abs() < 1e-15);
        assert!(j.to_json().contains("\"gear\":{\"input\""), "{}", j.to_json());
        let e =
            parse(&text.replace("\"model.theta\"", "\"model.omega\"").replace("[-0.5, 0.5]", "[0.5, 1.5]"))
                .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("continuation.parameter"), "{e}");
        assert!(e.message.contains("mapped from [gear]"), "{e}");
        let e = parse(&text.replace("backlash_um = 100.0", "backlash_um = 0.0")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("gear.backlash_um"), "{e}");
        // Without [gear] the JSON has no gear key (the fingerprints of older jobs stand).
        assert!(!parse(BASE).unwrap().to_json().contains("gear"));
    }

    #[test]
    fn bad_input_names_the_key_and_line() {
        let e = parse(&BASE.replace("[1.3, 1.7]", "[1.7, 1.3]")).unwrap_err();
        assert_eq!((e.key.as_deref(), e.position.map(|p| p.0)), (Some("continuation.range"), Some(6)));
        assert!(e.message.contains("empty range"), "{e}");
        let e = parse(&BASE.replace("\"model.omega\"", "\"model.omegaa\"")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("continuation.parameter"));
        let e = parse(&format!("{BASE}[model.stiffness]\nsigma_k = 0.1\n")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("model.stiffness.sigma_k"));
        assert!(e.message.contains("noisy"), "{e}");
        let e = parse(&BASE.replace("[1.3, 1.7]", "[1.6, 1.7]")).unwrap_err();
        assert!(e.message.contains("outside"), "{e}");
        let e = parse(&BASE.replace("v0 = 1.0", "w0 = 1.0")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("continuation.start"));
    }

    #[test]
    fn curves_section() {
        let curves = format!("{BASE}[continuation.curves]\nparameter = \"B1\"\nrange = [1.0, 6.0]\n");
        let j = parse(&curves).unwrap();
        let k = j.continuation.curves.as_ref().unwrap();
        assert_eq!(k.parameter, "model.b1");
        assert_eq!(k.range, [1.0, 6.0]);
        assert_eq!(k.kinds, CURVE_KINDS);
        // Without the section the normalised job (and its fingerprint) has no `curves` key.
        assert!(!parse(BASE).unwrap().to_json().contains("curves"));
        let some =
            curves.replace("range = [1.0, 6.0]\n", "range = [1.0, 6.0]\nkinds = [\"grazing\", \"fold\"]\n");
        assert_eq!(parse(&some).unwrap().continuation.curves.unwrap().kinds, ["fold", "grazing"]);
        let bad = |text: String, key: &str, says: &str, line: usize| {
            let e = parse(&text).unwrap_err();
            assert_eq!(e.key.as_deref(), Some(key), "{e}");
            assert!(e.message.contains(says), "{e}");
            assert_eq!(e.position.map(|p| p.0), Some(line), "{e}");
        };
        bad(
            curves.replace("range = [1.0, 6.0]\n", "range = [1.0, 6.0]\nkinds = [\"cusp\"]\n"),
            "continuation.curves.kinds",
            "unknown kind \"cusp\"",
            11,
        );
        bad(curves.replace("\"B1\"", "\"model.omega\""), "continuation.curves.parameter", "already", 9);
        bad(curves.replace("[1.0, 6.0]", "[5.0, 6.0]"), "continuation.curves.range", "outside", 10);
        bad(curves.replace("[1.0, 6.0]", "[6.0, 1.0]"), "continuation.curves.range", "empty range", 10);
        bad(
            curves.replace("\"B1\"", "\"model.stiffness.period\""),
            "continuation.curves.parameter",
            "base period",
            9,
        );
        bad(
            curves.replace("range = [1.0, 6.0]\n", "range = [1.0, 6.0]\nkinds = []\n"),
            "continuation.curves.kinds",
            "empty",
            11,
        );
        bad(
            curves.replace("range = [1.0, 6.0]\n", "range = [1.0, 6.0]\nstep = 0.1\n"),
            "continuation.curves.step",
            "unknown field",
            11,
        );
    }
}

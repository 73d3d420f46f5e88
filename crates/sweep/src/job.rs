//! Job files (SPEC §4): reading, validation with located errors, and the normalised job.
//!
//! A job file is TOML. Unknown keys are errors, every error names the file, the key path and
//! the line, and the validated job is *normalised*: every default filled in, the model's
//! shorthands resolved, the sweep axes in file order. Its JSON ([`Job::to_json`]) goes into
//! every output file, and its hash ([`Job::fingerprint`]) tells whether two runs are the same job.

use crate::axis::{AxisSpec, InitialSpec};
use crate::plot_section::{PlotSection, RawPlot};
use gearbif_analysis::signals::SpectrumSettings;
use gearbif_job::gear::gear_model;
use gearbif_job::sections::RawRun;
use gearbif_job::{GearRecord, JobKind};
use gearbif_model::{GearPair, ModelParams};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod sweep_section;

pub use sweep_section::{apply_axis, non_numeric_kind};
use sweep_section::{first_gear_values, parse_sweep, validate_points};

pub use gearbif_job::sections::{CHUNK_ROWS, DEFAULT_CHUNKS, MAX_CHUNK, default_chunk, default_chunk_for};
pub use gearbif_job::{
    IntegratorSection, JobError, Reader, RunSection, check_integrator, fnv1a64, validate_name,
};

/// The most model points (the product of the sweep axes' lengths) whose every combination is
/// validated up front; past this only each value alone and the corners of the box are.
pub const FULL_VALIDATION_POINTS: u64 = 10_000;

/// A validated, normalised job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    pub name: String,
    /// The master seed.
    pub seed: u64,
    /// The model: `[model]` as written, or for a `[gear]` job the pair's mapping (at the first
    /// values of its `gear.*` axes) over the `[model]` keys it leaves open.
    pub model: ModelParams,
    /// `[gear]`: the pair as written, its mapped parameters and its scales. Absent from the JSON
    /// of jobs without one, so their fingerprints are those of older builds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear: Option<GearRecord>,
    pub integrator: IntegratorSection,
    pub run: RunSection,
    pub sweep: SweepSection,
    pub analysis: AnalysisSection,
    /// `[plot]`: the figures and how to draw them (see `plot_section`).
    #[serde(default)]
    pub plot: PlotSection,
}

/// One sweep axis: a numeric model parameter by its dotted path, and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Such as `model.stiffness.sigma_k`, or `gear.speed_rpm` in a `[gear]` job; also the name
    /// of its column in `tasks.parquet`.
    pub path: String,
    #[serde(flatten)]
    pub spec: AxisSpec,
}

impl Axis {
    /// Whether the axis sweeps a key of `[gear]` (mapped per point) rather than of `[model]`.
    pub fn is_gear(&self) -> bool {
        is_gear_path(&self.path)
    }
}

/// Whether a sweep path names a key of `[gear]`.
pub fn is_gear_path(path: &str) -> bool {
    path.starts_with("gear.")
}

/// `[sweep]`, normalised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSection {
    /// The model axes in file order; the first varies slowest.
    pub axes: Vec<Axis>,
    pub initial: InitialSpec,
    /// Noise realizations per point, varying fastest.
    pub realizations: u32,
    /// `follow` and `direction`: a quasi-static sweep along one axis (SPEC §8). Absent from the
    /// JSON of jobs without one, so their fingerprints are those of older builds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub follow: Option<Follow>,
}

/// Which way a quasi-static sweep runs along its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// The axis in file order.
    Up,
    /// The axis in reverse order.
    Down,
    /// Up, then down from where the up chain ended.
    Both,
}

impl Direction {
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Both => "both",
        }
    }
}

/// `[sweep] follow = "PATH"` and `direction`: the tasks along axis `path` form chains, each
/// starting from the previous one's final state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Follow {
    /// The followed axis, one of the sweep's.
    pub path: String,
    pub direction: Direction,
}

/// `[analysis]`: validated and recorded; the labeller that uses it comes later.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisSection {
    /// Lyapunov spectrum from the variational equations.
    pub lyapunov: bool,
    /// Periods after the transient that the labeller may use.
    pub label_periods: u64,
    /// Stop a trajectory once its attractor is certain.
    pub early_stop: bool,
    /// Periods per label window.
    pub window: u64,
    /// The longest period the labeller looks for.
    pub max_period: u32,
    /// Attractors of neighbouring sweep points are one when the Hausdorff distance between
    /// their strobe sets (orbit points, or the centres of occupied cells) is below this, in
    /// units of `x` and `v` (see docs/analysis.md). Left out of the job's JSON at its default.
    #[serde(skip_serializing_if = "is_default_match_distance")]
    pub match_distance: f64,
    /// `spectra`: the order spectra (`spectra.parquet`) and fault indicators of every task
    /// (SPEC §12); `None` when not written, which means [`spectra_default`]. Left out of the
    /// job's JSON when not written, and so are the three settings below at their defaults: the
    /// fingerprints of jobs without them are those of older builds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectra: Option<bool>,
    /// Samples of `x` and `x''` per forcing period (see [`SpectrumSettings`]).
    #[serde(skip_serializing_if = "is_default_samples")]
    pub spectrum_samples: u32,
    /// The band of the stored lines, `fm0` and `fm4`, in orders of the mesh frequency.
    #[serde(skip_serializing_if = "is_default_max_order")]
    pub spectrum_max_order: f64,
    /// Below this fraction of the band's rms the difference signal is noise: `fm4` is null.
    #[serde(skip_serializing_if = "is_default_floor")]
    pub difference_floor: f64,
}

/// Whether a job that does not say `[analysis] spectra` records spectra: a `[gear]` job does
/// (SPEC §12), others do not (the one place this default is decided).
pub fn spectra_default(job: &Job) -> bool {
    job.gear.is_some()
}

fn is_default_samples(s: &u32) -> bool {
    *s == SpectrumSettings::default().spectrum_samples
}

fn is_default_max_order(m: &f64) -> bool {
    *m == SpectrumSettings::default().spectrum_max_order
}

fn is_default_floor(f: &f64) -> bool {
    *f == SpectrumSettings::default().difference_floor
}

impl AnalysisSection {
    /// The spectrum keys as the signal recorder takes them.
    pub fn spectrum_settings(&self) -> SpectrumSettings {
        SpectrumSettings {
            spectrum_samples: self.spectrum_samples,
            spectrum_max_order: self.spectrum_max_order,
            difference_floor: self.difference_floor,
        }
    }
}

/// The fewest labelled periods of a job with exponents (`lyapunov = true`, the only way a run
/// is found chaotic or quasiperiodic): a non-periodic attractor is known by the cells its points
/// occupy, and two runs on one chaotic set are one attractor when half the cells of each lie
/// next to the other's (`gearbif_analysis::merge_within_points`). With 30 labelled points of
/// the ideal gear's ~100-cell chaotic set that still fails for one pair of runs of a follow job
/// over B1 ∈ [4, 5] (a hysteresis row of the attractor against itself); with 40 it holds
/// (`tests/run_early_stop.rs`).
pub const MIN_CELL_PERIODS: u64 = 40;

/// The default `[analysis] match_distance`.
pub const DEFAULT_MATCH_DISTANCE: f64 = 1.0;

fn is_default_match_distance(d: &f64) -> bool {
    *d == DEFAULT_MATCH_DISTANCE
}

impl Default for AnalysisSection {
    fn default() -> Self {
        AnalysisSection {
            lyapunov: false,
            label_periods: 1000,
            early_stop: false,
            window: 100,
            max_period: 64,
            match_distance: DEFAULT_MATCH_DISTANCE,
            spectra: None,
            spectrum_samples: SpectrumSettings::default().spectrum_samples,
            spectrum_max_order: SpectrumSettings::default().spectrum_max_order,
            difference_floor: SpectrumSettings::default().difference_floor,
        }
    }
}

/// The job file as written, before the sweep is parsed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJob {
    name: String,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    model: ModelParams,
    #[serde(default)]
    gear: Option<GearPair>,
    #[serde(default)]
    integrator: IntegratorSection,
    #[serde(default)]
    run: RawRun,
    sweep: toml::Table,
    #[serde(default)]
    analysis: AnalysisSection,
    #[serde(default)]
    plot: RawPlot,
}

impl Job {
    /// Reads and validates a job file. A file that cannot be read, is not UTF-8, is not TOML,
    /// or breaks a rule is an error naming the file, the key and the line.
    pub fn load(path: &Path) -> Result<Job, JobError> {
        Job::parse(&gearbif_job::read_text(path)?, path)
    }

    /// Parses and validates the text of a job file; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Job, JobError> {
        let r = Reader::new(file, text);
        let raw: RawJob = r.sections(JobKind::Sweep)?;
        r.check_name(&raw.name)?;
        let gear_axes = first_gear_values(&r, &raw.sweep, raw.gear.is_some())?;
        let (model, gear) = gear_model(&r, raw.model, raw.gear, &gear_axes)?;

        let integ = raw.integrator;
        check_integrator(&r, &integ)?;
        let chunk_given = raw.run.chunk_given();
        let run = raw.run.normalise(&r)?;

        let a = &raw.analysis;
        if a.label_periods == 0 {
            return Err(r.error(&["analysis", "label_periods"], "must be at least 1"));
        }
        if a.lyapunov && a.label_periods < MIN_CELL_PERIODS {
            return Err(r.error(
                &["analysis", "label_periods"],
                format!(
                    "{} labelled periods are too few for the cells of a non-periodic run: with lyapunov = true, at least {MIN_CELL_PERIODS} (fewer fill too few of a chaotic set's cells for two runs on it to be found one attractor)",
                    a.label_periods
                ),
            ));
        }
        if a.window == 0 || a.window > a.label_periods {
            return Err(r.error(
                &["analysis", "window"],
                format!("must be in 1..=label_periods ({}), got {}", a.label_periods, a.window),
            ));
        }
        if a.max_period == 0 {
            return Err(r.error(&["analysis", "max_period"], "must be at least 1"));
        }
        if !(a.match_distance > 0.0 && a.match_distance.is_finite()) {
            return Err(r.error(
                &["analysis", "match_distance"],
                format!("must be a positive, finite distance, got {}", a.match_distance),
            ));
        }

        let sweep = parse_sweep(&r, &raw.sweep, &model, gear.as_ref().map(|g| &g.input))?;
        let mut job = Job {
            name: raw.name,
            seed: raw.seed,
            model,
            gear,
            integrator: integ,
            run,
            sweep,
            analysis: raw.analysis,
            plot: PlotSection::default(),
        };
        validate_points(&r, &job)?;
        if !chunk_given && let Some(n) = crate::tasks::TaskList::checked_len(&job) {
            job.run.chunk = default_chunk_for(job.run.record, n);
            // A follow job's chunks hold whole groups (`ChainLayout::chunk_size` rounds down),
            // so a large one's default is rounded up to whole groups: at most DEFAULT_CHUNKS
            // chunks still (issue #32: rounded down, 65 to 72).
            if n > 64 * DEFAULT_CHUNKS
                && let Some(chains) = crate::chains::ChainLayout::of(&job)
            {
                job.run.chunk = job.run.chunk.div_ceil(chains.group_len()) * chains.group_len();
            }
        }
        check_method(&r, &job)?;
        check_spectra(&r, &job)?;
        job.plot = raw.plot.normalise(&job).map_err(|(path, m)| r.error(&path, m))?;
        Ok(job)
    }

    /// The normalised job as compact JSON: what `gearbif.job` holds in every output file.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a job serializes")
    }

    /// A 64-bit FNV-1a hash of [`Job::to_json`], as 16 hex digits: equal for equal normalised
    /// jobs. It identifies a job; it is not a cryptographic hash.
    pub fn fingerprint(&self) -> String {
        gearbif_job::fingerprint(&self.to_json())
    }

    /// The paths of the sweep axes, in column order.
    pub fn axis_names(&self) -> Vec<String> {
        self.sweep.axes.iter().map(|a| a.path.clone()).collect()
    }

    /// The optional blocks of this job's task table: physical columns for a `[gear]` job,
    /// fault indicators where it records spectra.
    pub fn task_blocks(&self) -> gearbif_store::TaskBlocks {
        gearbif_store::TaskBlocks { physical: self.gear.is_some(), indicators: self.spectra() }
    }

    /// Whether the tasks record spectra and fault indicators: `[analysis] spectra`, or
    /// [`spectra_default`] when the file does not say.
    pub fn spectra(&self) -> bool {
        self.analysis.spectra.unwrap_or_else(|| spectra_default(self))
    }

    /// The spectrum settings when the job records spectra.
    pub fn spectrum(&self) -> Option<SpectrumSettings> {
        self.spectra().then(|| self.analysis.spectrum_settings())
    }

    /// The most periods a task integrates, `transient + max(record, label_periods)`; early
    /// stopping may end it sooner.
    pub fn periods_per_task(&self) -> u64 {
        // The labeller sees `label_periods` after the transient, whatever `record` is.
        self.run.transient + self.run.record.max(self.analysis.label_periods)
    }
}

/// The spectrum keys are valid for the job's gear (its Nyquist order, from the mesh period), and
/// with `spectra` on, a wheel revolution is a whole number of forcing periods and the labelled
/// periods hold at least one of them: the window of a spectrum is whole revolutions.
fn check_spectra(r: &Reader<'_>, job: &Job) -> Result<(), JobError> {
    let a = &job.analysis;
    let s = &job.model.stiffness;
    // Bins per mesh order over one forcing period are 2π/P; the Nyquist bin is samples/2.
    let nyquist = a.spectrum_samples as f64 / 2.0 * std::f64::consts::TAU / s.period;
    a.spectrum_settings().validate(nyquist).map_err(|e| {
        let at: Vec<&str> = e.path.split('.').collect();
        r.error(&at, e.message)
    })?;
    if !job.spectra() {
        return Ok(());
    }
    let at = ["analysis", "spectra"];
    let axis_moves = |p: &str| job.sweep.axes.iter().any(|x| x.path == p);
    // A [gear] job's faulty member's teeth are the model's wheel_teeth.
    let faulty_teeth_axis = match job.gear.as_ref().map(|g| g.input.faults_on) {
        Some(gearbif_model::gear_pair::FaultyMember::Pinion) => "gear.pinion_teeth",
        _ => "gear.wheel_teeth",
    };
    if axis_moves("model.stiffness.period")
        || axis_moves("model.stiffness.wheel_teeth")
        || axis_moves(faulty_teeth_axis)
    {
        return Err(r.error(
            &at,
            "needs one wheel revolution for the whole sweep: the mesh period and the wheel's teeth cannot be sweep axes",
        ));
    }
    let Some(m) = s.wheel_revolution_periods() else {
        return Err(r.error(
            &at,
            format!(
                "a revolution of the wheel, Z·P = {} forcing periods, is not a whole number of them: no window of a spectrum is whole",
                s.wheel_teeth as f64 * s.period / std::f64::consts::TAU
            ),
        ));
    };
    if a.label_periods < m {
        return Err(r.error(
            &at,
            format!(
                "needs label_periods ({}) of at least one wheel revolution, {m} forcing periods{}",
                a.label_periods,
                if a.spectra.is_none() {
                    " (a [gear] job records spectra unless it says `spectra = false`)"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(())
}

/// The integration method can integrate every point of the sweep (the exact method needs `ζ > 0`).
fn check_method(r: &Reader<'_>, job: &Job) -> Result<(), JobError> {
    let method = job.integrator.method;
    let mut zetas = vec![job.model.zeta];
    for axis in job.sweep.axes.iter().filter(|a| a.path == "model.zeta" || a.path == "gear.damping_ratio") {
        zetas.extend((0..axis.spec.len()).map(|i| axis.spec.value(i)));
    }
    let mut omegas = vec![job.model.omega];
    for axis in job.sweep.axes.iter().filter(|a| a.path == "model.omega") {
        omegas.extend((0..axis.spec.len()).map(|i| axis.spec.value(i)));
    }
    for zeta in zetas {
        method.supports_zeta(zeta).map_err(|m| r.error(&["integrator", "method"], m))?;
        for &omega in &omegas {
            let model = gearbif_model::ModelParams { zeta, omega, ..job.model.clone() };
            method.supports_model(&model).map_err(|m| r.error(&["model", "zeta"], m))?;
        }
    }
    Ok(())
}

/// Where `gearbif run` writes by default: `results/<job name>/`.
pub fn default_out_dir(job: &Job) -> PathBuf {
    Path::new("results").join(&job.name)
}

#[cfg(test)]
mod tests;

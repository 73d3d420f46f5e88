//! The analysis side of a run (issue #4): what is known before the tasks run (the reference
//! attractors of the ideal gear, for the windows of noisy runs, and a pilot catalogue for early
//! stopping), each task's mapping, and the job's attractor catalogue assembled in task order.
//!
//! Everything here is a function of the job alone: the prior is recomputed identically by every
//! invocation, resume and shard, and the catalogue is assembled from the chunks in task order.

use crate::error::SweepError;
use crate::job::Job;
use crate::tasks::{Task, TaskList};
use gearbif_analysis::{
    Attractor, Catalogue, EarlyStop, Features, Label, Mapped, MapperSettings, MatchSettings, Matching,
    Origin, Thresholds, Watch, map_trajectory, map_trajectory_from, match_along_axes, refine_orbit,
};
use gearbif_model::{FaultParams, Integrator, ModelParams, RunSpec};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Pilot trajectories per sweep point for early stopping.
pub const PILOT_TRAJECTORIES: u64 = 16;

/// Tolerance of the Newton shooting that refines periodic attractors.
pub const SHOOTING_TOL: f64 = 1e-12;

/// The mapper's settings for a job.
pub fn mapper_settings(job: &Job) -> MapperSettings {
    let a = &job.analysis;
    MapperSettings {
        lyapunov: a.lyapunov,
        label_periods: a.label_periods,
        window: a.window,
        thresholds: Thresholds { max_period: a.max_period as usize, ..Thresholds::default() },
        matching: MatchSettings::default(),
        ..MapperSettings::default()
    }
}

/// The ideal gear at the same parameters: no noise, no broken teeth.
pub fn ideal(m: &ModelParams) -> ModelParams {
    let mut m = m.clone();
    m.stiffness.sigma_delta = None;
    m.stiffness.sigma_delta_rel = None;
    m.stiffness.sigma_k = 0.0;
    m.stiffness.sigma_k_rel = None;
    m.stiffness.fault = FaultParams::default();
    m
}

/// Whether a model departs from the ideal gear (noise or broken teeth).
pub fn is_perturbed(m: &ModelParams) -> bool {
    m.stiffness.is_noisy() || !m.stiffness.fault.teeth.is_empty()
}

/// Initial conditions of the reference runs: the paper's two and a 3×3 grid over the region of
/// its Fig. 4c.
fn reference_initials() -> Vec<[f64; 2]> {
    let mut v = vec![[-9.0, 1.0], [-9.0, -1.0]];
    for x0 in [-12.0, -4.0, 4.0] {
        for v0 in [-4.0, 0.0, 4.0] {
            v.push([x0, v0]);
        }
    }
    v
}

/// What is known before the tasks run.
#[derive(Debug, Clone)]
pub struct Prior {
    /// Reference attractors, then the pilot's attractors; the job's own follow at assembly.
    pub catalogue: Catalogue,
    /// Per sweep point: the reference attractors its windows are labelled against.
    pub references: Vec<Vec<u32>>,
    /// Per sweep point: whether its tasks stop early.
    pub early_stop: Vec<bool>,
}

fn spec_for(job: &Job, x0: f64, v0: f64) -> RunSpec {
    RunSpec {
        x0,
        v0,
        transient: job.run.transient,
        record: 0,
        section_phase: job.run.section_phase,
        escape: job.integrator.escape,
    }
}

fn quiet() -> Watch<'static> {
    Watch { early_stop: None, references: &[] }
}

/// Computes the prior of a job: a pure function of the job.
pub fn prior(tasks: &TaskList, opts: &Integrator) -> Result<Prior, SweepError> {
    let job = tasks.job();
    let settings = mapper_settings(job);
    let full = MapperSettings { lyapunov: true, ..settings.clone() };
    let points = tasks.points();
    let models: Vec<ModelParams> = (0..points)
        .map(|p| tasks.model(p).map_err(|e| SweepError::Refused(format!("sweep point {p}: {e}"))))
        .collect::<Result<_, _>>()?;
    let mut catalogue = Catalogue::new(settings.matching.clone());
    let mut references = vec![Vec::new(); points as usize];
    let mut early_stop = vec![false; points as usize];

    // Reference attractors, shared by the sweep points with the same ideal gear.
    if settings.window > 0 && settings.lyapunov {
        let mut groups: HashMap<String, Vec<u32>> = HashMap::new();
        for p in 0..points {
            let m = &models[p as usize];
            if !is_perturbed(m) {
                continue;
            }
            let reference = ideal(m);
            let key = serde_json::to_string(&reference).expect("a model serializes");
            if let Some(ids) = groups.get(&key) {
                references[p as usize] = ids.clone();
                continue;
            }
            let mapped: Vec<Mapped> = reference_initials()
                .par_iter()
                .map(|&[x0, v0]| {
                    map_trajectory(&reference, 0, &spec_for(job, x0, v0), opts, &full, quiet(), |_, _, _| {})
                })
                .collect();
            let mut ids = Vec::new();
            for m in &mapped {
                if let Some(id) =
                    catalogue.assign_reference(p, &m.features, Origin { seed: 0, n0: m.orbit_n0 })
                    && !ids.contains(&id)
                {
                    ids.push(id);
                }
            }
            groups.insert(key, ids.clone());
            references[p as usize] = ids;
        }
    }

    // Pilot catalogues for early stopping, on the sweep points without noise.
    if job.analysis.early_stop {
        let initial = tasks.initial_count();
        for p in 0..points {
            if models[p as usize].stiffness.is_noisy() {
                continue;
            }
            early_stop[p as usize] = true;
            let n = PILOT_TRAJECTORIES.min(initial);
            let pilots: Vec<Task> = (0..n).map(|i| tasks.task(tasks.id_at(p, i * initial / n, 0))).collect();
            let mapped: Vec<Mapped> = pilots
                .par_iter()
                .map(|t| {
                    map_trajectory(
                        &models[p as usize],
                        t.seed,
                        &spec_for(job, t.x0, t.v0),
                        opts,
                        &full,
                        quiet(),
                        |_, _, _| {},
                    )
                })
                .collect();
            for (t, m) in pilots.iter().zip(&mapped) {
                if m.status == gearbif_model::TrajectoryStatus::Ok {
                    catalogue.assign(p, &m.features, Origin { seed: t.seed, n0: m.orbit_n0 });
                }
            }
        }
    }
    for a in &mut catalogue.attractors {
        a.members = 0;
    }
    Ok(Prior { catalogue, references, early_stop })
}

impl Prior {
    /// Maps one task of `point`.
    pub fn map(
        &self,
        task: &Task,
        model: &ModelParams,
        spec: &RunSpec,
        opts: &Integrator,
        settings: &MapperSettings,
        on_record: impl FnMut(u64, f64, [f64; 2]),
    ) -> Mapped {
        self.map_from(task, 0, model, spec, opts, settings, on_record)
    }

    /// Maps one task of `point` that continues its realization's clock after `offset` periods
    /// (a link of a chain; see [`gearbif_analysis::map_trajectory_from`]).
    #[allow(clippy::too_many_arguments)]
    pub fn map_from(
        &self,
        task: &Task,
        offset: u64,
        model: &ModelParams,
        spec: &RunSpec,
        opts: &Integrator,
        settings: &MapperSettings,
        on_record: impl FnMut(u64, f64, [f64; 2]),
    ) -> Mapped {
        let p = task.point as usize;
        let refs: Vec<&Attractor> =
            self.references[p].iter().map(|&id| &self.catalogue.attractors[id as usize]).collect();
        let early_stop =
            self.early_stop[p].then(|| EarlyStop::new(&self.catalogue, task.point)).filter(|e| !e.is_empty());
        map_trajectory_from(
            model,
            task.seed,
            offset,
            spec,
            opts,
            settings,
            Watch { early_stop, references: &refs },
            on_record,
        )
    }
}

/// What the catalogue needs of a task, kept per chunk until assembly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskFeatures {
    pub task_id: u64,
    pub point: u64,
    pub seed: u64,
    /// The pilot attractor the run stopped on.
    pub stopped: Option<u32>,
    pub orbit_n0: Option<u64>,
    pub features: Features,
}

/// A task's place in the catalogue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assigned {
    pub attractor_id: Option<u32>,
    /// The label, which an unresolved run takes from the non-periodic attractor it joined.
    pub label: Label,
}

/// Whether features are of a bounded motion that contracts but does not repeat (a periodic
/// orbit shaken by noise, or one not yet settled): unresolved, with `λ_max < −zero`.
fn contracting(f: &Features) -> bool {
    f.label == Label::Unresolved
        && !f.cells.is_empty()
        && f.lyapunov.is_some_and(|l| l[0] < -Thresholds::default().zero)
}

/// Adds a task to the catalogue, in task order. Features read back from a chunk file are
/// checked against the task list: the task's seed and sweep point, and the attractor a run stopped on,
/// which must be one of the prior's at that point. The error says what is wrong; the caller
/// names the file. A contracting unresolved run that matches no attractor founds one of its
/// own, so that it can be matched along the axes.
pub fn assign(catalogue: &mut Catalogue, tasks: &TaskList, t: &TaskFeatures) -> Result<Assigned, String> {
    if t.task_id >= tasks.len() {
        return Err(format!("task {} is not a task of this job ({} tasks)", t.task_id, tasks.len()));
    }
    let task = tasks.task(t.task_id);
    if t.seed != task.seed {
        return Err(format!(
            "task {} has seed {}, where the job gives it {}: another job's",
            t.task_id, t.seed, task.seed
        ));
    }
    let point = task.point;
    if t.point != point {
        return Err(format!(
            "task {} at sweep point {}, where the job has it at {point}",
            t.task_id, t.point
        ));
    }
    let origin = Origin { seed: t.seed, n0: t.orbit_n0 };
    let id = match t.stopped {
        Some(id) => {
            let known =
                catalogue.attractors.get(id as usize).is_some_and(|a| a.point == point && !a.reference);
            if !known {
                return Err(format!(
                    "task {} stopped on attractor {id}, which the prior does not hold at its sweep point",
                    t.task_id
                ));
            }
            catalogue.add_member(id);
            Some(id)
        }
        None => catalogue
            .assign(t.point, &t.features, origin)
            .or_else(|| contracting(&t.features).then(|| catalogue.found(t.point, &t.features, origin))),
    };
    let label = match (t.features.label, id) {
        (Label::Unresolved, Some(id)) => catalogue.attractors[id as usize].label,
        (l, _) => l,
    };
    Ok(Assigned { attractor_id: id, label })
}

/// Refines the periodic attractors of the catalogue by Newton shooting and records their
/// Floquet multipliers (in parallel; the result does not depend on the order).
pub fn refine(catalogue: &mut Catalogue, tasks: &TaskList) {
    let job = tasks.job();
    // Dormand–Prince shoots at a tight tolerance; the exact method is exact anyway.
    let opts = Integrator::new(job.integrator.method, SHOOTING_TOL, SHOOTING_TOL);
    let results: Vec<Option<gearbif_analysis::Orbit>> = catalogue
        .attractors
        .par_iter()
        .map(|a| {
            let (Some(p), Some(n0), Some(&guess)) = (a.period, a.origin.n0, a.orbit.first()) else {
                return None;
            };
            let model = tasks.model(a.point).ok()?;
            let model = if a.reference { ideal(&model) } else { model };
            // A failed shooting (its reason is the error) leaves the detected orbit in place.
            refine_orbit(&model, a.origin.seed, job.run.section_phase, n0, p as usize, guess, &opts).ok()
        })
        .collect();
    for (a, r) in catalogue.attractors.iter_mut().zip(results) {
        publish(a, r);
    }
}

/// Records a refinement in the catalogue: only an orbit whose Newton iteration converged
/// replaces the detected points and publishes Floquet multipliers (the multipliers of an
/// unconverged iterate belong to no orbit).
fn publish(a: &mut Attractor, refined: Option<gearbif_analysis::Orbit>) {
    if let Some(orbit) = refined.filter(|o| o.refined) {
        a.multipliers = Some(orbit.multipliers);
        a.orbit = gearbif_analysis::features::canonical_orbit(&orbit.points);
    }
}

/// One attractor's share of its sweep point's trajectories.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basin {
    pub point: u64,
    /// The sweep point's axis values, by path.
    pub axes: serde_json::Map<String, serde_json::Value>,
    pub attractor_id: u32,
    pub label: Label,
    pub period: Option<u32>,
    pub members: u64,
    pub fraction: f64,
    /// The binomial standard error `sqrt(f(1 − f)/n)`.
    pub stderr: f64,
}

/// The share of a sweep point's trajectories that failed (escaped, chattered, underflowed):
/// they belong to no attractor, so the basin fractions of a point and its failed share sum to
/// at most 1 (the rest is unresolved).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedShare {
    pub point: u64,
    /// The sweep point's axis values, by path.
    pub axes: serde_json::Map<String, serde_json::Value>,
    pub failed: u64,
    pub fraction: f64,
    /// The binomial standard error `sqrt(f(1 − f)/n)`.
    pub stderr: f64,
}

/// The failed share of every sweep point, from the failed trajectories' counts per point.
pub fn failed_shares(failed: &[u64], tasks: &TaskList) -> Vec<FailedShare> {
    let n = tasks.tasks_per_point() as f64;
    failed
        .iter()
        .enumerate()
        .map(|(point, &count)| {
            let f = count as f64 / n;
            FailedShare {
                point: point as u64,
                axes: axes_of(tasks, point as u64),
                failed: count,
                fraction: f,
                stderr: (f * (1.0 - f) / n).sqrt(),
            }
        })
        .collect()
}

fn axes_of(tasks: &TaskList, point: u64) -> serde_json::Map<String, serde_json::Value> {
    let names = tasks.job().axis_names();
    names.iter().zip(tasks.point_values(point)).map(|(k, v)| (k.clone(), serde_json::json!(v))).collect()
}

/// Basin fractions of the job's attractors, per sweep point.
pub fn basins(catalogue: &Catalogue, tasks: &TaskList) -> Vec<Basin> {
    let n = tasks.tasks_per_point() as f64;
    catalogue
        .attractors
        .iter()
        .filter(|a| !a.reference)
        .map(|a| {
            let f = a.members as f64 / n;
            Basin {
                point: a.point,
                axes: axes_of(tasks, a.point),
                attractor_id: a.id,
                label: a.label,
                period: a.period,
                members: a.members,
                fraction: f,
                stderr: (f * (1.0 - f) / n).sqrt(),
            }
        })
        .collect()
}

/// The axis along which births and deaths are read: the followed one, else the figures' x
/// axis, else the first.
pub fn births_axis(job: &Job) -> Option<usize> {
    let names = job.axis_names();
    let by_path = |p: &String| names.iter().position(|n| n == p);
    job.sweep
        .follow
        .as_ref()
        .and_then(|f| by_path(&f.path))
        .or_else(|| job.plot.x_axis.as_ref().and_then(by_path))
        .or((!names.is_empty()).then_some(0))
}

/// The catalogue's attractors matched along the job's axes (`[analysis] match_distance`).
pub fn match_catalogue(catalogue: &Catalogue, tasks: &TaskList) -> Matching {
    let job = tasks.job();
    let lens: Vec<u64> = job.sweep.axes.iter().map(|a| a.spec.len()).collect();
    match_along_axes(catalogue, &lens, job.analysis.match_distance, births_axis(job))
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearbif_analysis::Orbit;

    fn attractor() -> Attractor {
        Attractor {
            id: 0,
            point: 0,
            label: Label::Periodic,
            period: Some(1),
            orbit: vec![[1.0, 2.0]],
            cells: Vec::new(),
            lyapunov_max: None,
            multipliers: None,
            members: 1,
            reference: false,
            origin: Origin::default(),
        }
    }

    fn orbit(refined: bool) -> Orbit {
        Orbit {
            period: 1,
            n0: 10,
            points: vec![[1.5, 2.5]],
            multipliers: [(0.5, 0.0), (0.2, 0.0)],
            residual: if refined { 1e-13 } else { 1e-3 },
            refined,
        }
    }

    #[test]
    fn only_a_converged_orbit_is_refined_and_publishes_multipliers() {
        // Issue #14, defect 3: an unconverged Newton iterate's multipliers were published.
        let mut a = attractor();
        publish(&mut a, Some(orbit(false)));
        assert_eq!((a.multipliers, a.orbit.clone()), (None, vec![[1.0, 2.0]]), "the detected orbit stays");
        publish(&mut a, None);
        assert_eq!(a.multipliers, None);
        publish(&mut a, Some(orbit(true)));
        assert_eq!((a.multipliers, a.orbit), (Some([(0.5, 0.0), (0.2, 0.0)]), vec![[1.5, 2.5]]));
    }
}

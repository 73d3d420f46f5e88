//! The analysis side of a run (issue #4): what is known before the tasks run (the reference
//! attractors of the ideal gear, for the windows of noisy runs, and a pilot catalogue for early
//! stopping), each task's mapping, and the job's attractor catalogue assembled in task order.
//!
//! Everything here is a function of the job alone: the prior is recomputed identically by every
//! invocation, resume and shard, and the catalogue is assembled from the chunks in task order.

use crate::error::SweepError;
use crate::job::Job;
use crate::tasks::{Task, TaskList};
use gearbif_analysis::features::same_orbit;
use gearbif_analysis::{
    Attractor, Catalogue, Clock, EarlyStop, Features, Joined, Label, Mapped, MapperSettings, MatchSettings,
    Matching, Origin, Response, Thresholds, Watch, map_link, map_trajectory, match_along_axes, refine_orbit,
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
        mesh_force: job.gear.is_some(),
        spectra: job.spectrum(),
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
    /// Reference attractors; the job's own follow at assembly.
    pub catalogue: Catalogue,
    /// Per sweep point: the reference attractors its windows are labelled against.
    pub references: Vec<Vec<u32>>,
    /// Per sweep point: whether its tasks stop early.
    pub early_stop: Vec<bool>,
    /// The pilots' attractors, which early-stopped runs watch for. They are not the job's: the
    /// job's catalogue is built from its tasks alone, so its ids, basins and the orbits a run
    /// may join by its end are those of the same job without early stopping (issue #32).
    pub pilots: Catalogue,
    /// Per pilot attractor (by id): the response of the pilot that found it, over the whole
    /// orbits of its settled end, which a run stopped on the orbit reports.
    pub pilot_responses: Vec<Option<Response>>,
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
    // The prior's runs are not tasks: only their labels and features are kept, so no spectra
    // and no response features, except the pilots' orbits' responses.
    let full = MapperSettings { lyapunov: true, spectra: None, response: false, ..settings.clone() };
    let pilot_settings = MapperSettings { response: settings.response, ..full.clone() };
    let points = tasks.points();
    let models: Vec<ModelParams> = (0..points)
        .map(|p| tasks.model(p).map_err(|e| SweepError::Refused(format!("sweep point {p}: {e}"))))
        .collect::<Result<_, _>>()?;
    let mut catalogue = Catalogue::new(settings.matching.clone());
    let mut pilot_catalogue = Catalogue::new(settings.matching.clone());
    let mut pilot_responses = Vec::new();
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

    // Pilot catalogues for early stopping, on the sweep points without noise and without
    // windows (a stopped run has none). A follow job's tasks run to their handover state, which
    // is their end: nothing to stop early for.
    if job.analysis.early_stop && job.sweep.follow.is_none() {
        let initial = tasks.initial_count();
        for p in 0..points {
            if models[p as usize].stiffness.is_noisy() || !references[p as usize].is_empty() {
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
                        &pilot_settings,
                        quiet(),
                        |_, _, _| {},
                    )
                })
                .collect();
            for (t, m) in pilots.iter().zip(&mapped) {
                if m.status == gearbif_model::TrajectoryStatus::Ok {
                    let founded = pilot_catalogue.attractors.len();
                    let id = pilot_catalogue.assign(p, &m.features, Origin { seed: t.seed, n0: m.orbit_n0 });
                    if id == Some(founded as u32) {
                        pilot_responses.push(m.response.filter(|_| m.label == Label::Periodic));
                    }
                }
            }
        }
    }
    for a in &mut catalogue.attractors {
        a.members = 0;
    }
    Ok(Prior { catalogue, references, early_stop, pilots: pilot_catalogue, pilot_responses })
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
        self.map_from(task, Clock::default(), model, spec, opts, settings, on_record)
    }

    /// Maps one task of `point` that continues its realization's clock (a link of a chain;
    /// see [`gearbif_analysis::map_link`]).
    #[allow(clippy::too_many_arguments)]
    pub fn map_from(
        &self,
        task: &Task,
        clock: Clock,
        model: &ModelParams,
        spec: &RunSpec,
        opts: &Integrator,
        settings: &MapperSettings,
        on_record: impl FnMut(u64, f64, [f64; 2]),
    ) -> Mapped {
        let p = task.point as usize;
        let refs: Vec<&Attractor> =
            self.references[p].iter().map(|&id| &self.catalogue.attractors[id as usize]).collect();
        let early_stop = self.early_stop[p]
            .then(|| EarlyStop::with_responses(&self.pilots, task.point, &self.pilot_responses))
            .filter(|e| !e.is_empty());
        map_link(
            model,
            task.seed,
            clock,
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
    /// The pilot attractor the run stopped on (its features are its own all the same).
    pub stopped: Option<u32>,
    pub orbit_n0: Option<u64>,
    pub features: Features,
    /// Whether a periodic run with exponents settled onto its orbit from its start without a
    /// jump (the continuity of a chain, for the matching).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settled_smoothly: Option<bool>,
    /// Whether its regular fraction comes from its windows (noisy or faulty gears), not its label.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub windowed: bool,
}

/// A task's place in the catalogue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assigned {
    pub attractor_id: Option<u32>,
    /// The label: the labeller's, or `periodic` for a run that joined an orbit by its end.
    pub label: Label,
    pub period: Option<u32>,
    /// How a run the labeller did not call periodic joined an orbit (`None` otherwise).
    pub joined: Option<Joined>,
}

/// The periodic orbits of each sweep point that the end of a run which is not periodic may show
/// it on: those the job's periodic runs found (stopped early or not), each once (the first, in
/// task order), with where each was found for its refinement. The pilots' are not among them:
/// a run joins an orbit on the evidence the same job without early stopping has.
#[derive(Debug, Clone, Default)]
pub struct PointOrbits {
    by_point: HashMap<u64, (Vec<Features>, Vec<Origin>)>,
    orbit_tol: f64,
}

impl PointOrbits {
    /// None yet, with the catalogue's orbit tolerance.
    pub fn new(catalogue: &Catalogue) -> Self {
        PointOrbits { by_point: HashMap::new(), orbit_tol: catalogue.settings.orbit_tol }
    }

    /// Adds a periodic task's orbit (in task order).
    pub fn add(&mut self, t: &TaskFeatures) {
        if t.features.label == Label::Periodic && !t.features.orbit.is_empty() {
            let origin = Origin { seed: t.seed, n0: t.orbit_n0 };
            self.insert(t.point, t.features.clone(), origin);
        }
    }

    fn insert(&mut self, point: u64, f: Features, origin: Origin) {
        let (orbits, origins) = self.by_point.entry(point).or_default();
        let tol = self.orbit_tol;
        if !orbits.iter().any(|o| o.period == f.period && same_orbit(&o.orbit, &f.orbit, tol)) {
            orbits.push(f);
            origins.push(origin);
        }
    }

    fn at(&self, point: u64) -> (&[Features], &[Origin]) {
        self.by_point.get(&point).map_or((&[], &[]), |(f, o)| (&f[..], &o[..]))
    }
}

/// Adds a task to the catalogue, in task order. Features read back from a chunk file are
/// checked against the task list: the task's seed and sweep point, and the orbit a run stopped
/// on, which must be one of the `pilots`' at that point. The error says what is wrong; the caller
/// names the file. A stopped run is assigned by its own features like any other.
///
/// A resolved run founds or matches an attractor. A run that is not periodic but whose end lies
/// on (or converges onto) one of its point's `orbits` joins that orbit
/// ([`Catalogue::join_by_end`]), taking its label and period; an unresolved run that does
/// not stays unresolved, in no attractor (issue #19: it never joins by its cells or founds one).
pub fn assign(
    catalogue: &mut Catalogue,
    pilots: &Catalogue,
    tasks: &TaskList,
    t: &TaskFeatures,
    orbits: &PointOrbits,
) -> Result<Assigned, String> {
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
    if let Some(id) = t.stopped {
        let known = pilots
            .attractors
            .get(id as usize)
            .is_some_and(|a| a.point == point && a.label == Label::Periodic && a.period == t.features.period);
        if !known {
            return Err(format!(
                "task {} stopped on attractor {id}, which the prior does not hold at its sweep point",
                t.task_id
            ));
        }
    }
    let (candidates, origins) = orbits.at(point);
    if let Some((k, how)) = catalogue.join_by_end(&t.features, candidates) {
        let orbit = &candidates[k];
        let id = catalogue.assign(point, orbit, origins[k]);
        return Ok(Assigned {
            attractor_id: id,
            label: Label::Periodic,
            period: orbit.period,
            joined: Some(how),
        });
    }
    let origin = Origin { seed: t.seed, n0: t.orbit_n0 };
    let id = catalogue.assign(point, &t.features, origin);
    Ok(Assigned { attractor_id: id, label: t.features.label, period: t.features.period, joined: None })
}

/// Makes one catalogue entry of the non-periodic attractors of one point that lie within a cell
/// of each other ([`gearbif_analysis::merge_within_points`]), and moves the tasks' `assigned`
/// ids along: after every task is assigned, before refinement, links and matching.
pub fn merge_within_points(catalogue: &mut Catalogue, assigned: &mut [Assigned]) {
    let moved = gearbif_analysis::merge_within_points(catalogue);
    for a in assigned {
        a.attractor_id = a.attractor_id.map(|i| moved[i as usize]);
    }
}

/// The chain links the matching takes before distances: for each task of a follow job that
/// started from the previous task's handover (its chain's step before, on a periodic
/// attractor) and settled onto its own orbit without a jump, the pair of their catalogue
/// attractors (`assigned` before matching, by task id). A continuous branch keeps its period or
/// doubles (or halves) it at a period doubling; a run that settles fast onto an orbit of another
/// period fell from a vanished one, so periods must agree up to that factor of 2.
pub fn chain_links(tasks: &TaskList, assigned: &[Assigned], settled: &[Option<bool>]) -> Vec<(usize, usize)> {
    let Some(layout) = tasks.chains() else { return Vec::new() };
    let continuous = |p: u32, q: u32| p == q || p == 2 * q || q == 2 * p;
    let mut links = Vec::new();
    for id in 0..tasks.len() {
        if layout.link(id).step == 0 || settled[id as usize] != Some(true) {
            continue;
        }
        let (before, here) = (assigned[id as usize - 1], assigned[id as usize]);
        if let (Some(a), Some(b), Some(p), Some(q)) =
            (before.attractor_id, here.attractor_id, before.period, here.period)
            && before.label == Label::Periodic
            && continuous(p, q)
        {
            links.push((a as usize, b as usize));
        }
    }
    links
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

/// The catalogue's attractors matched along the job's axes (`[analysis] match_distance`), the
/// chain `links` first.
pub fn match_catalogue(catalogue: &Catalogue, tasks: &TaskList, links: &[(usize, usize)]) -> Matching {
    let job = tasks.job();
    let lens: Vec<u64> = job.sweep.axes.iter().map(|a| a.spec.len()).collect();
    match_along_axes(catalogue, &lens, job.analysis.match_distance, births_axis(job), links)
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

    fn features(label: Label, points: &[[f64; 2]], lyapunov: Option<[f64; 2]>) -> Features {
        let period = (label == Label::Periodic).then_some(points.len());
        Features::new(label, period, points, lyapunov, 0.25)
    }

    /// Issue #19: an unresolved run that contracts but does not repeat founded an attractor of
    /// its own, and such a cloud, nearer the orbit's previous position than the orbit itself,
    /// took the orbit's continuous id. Now it founds nothing, a run converging onto the orbit at
    /// its own rate joins it, and two orbits of one period 0.3 apart each keep their own id.
    #[test]
    fn an_unresolved_cloud_never_takes_an_orbits_id_and_close_orbits_keep_theirs() {
        let text = "name = \"m\"\n[sweep]\n\"model.b1\" = { list = [3.6, 3.65, 3.7, 3.75, 3.8] }\ninitial = { list = [[-9.0, 1.0], [-9.0, -1.0], [2.0, 0.0], [1.0, 1.0]] }\n";
        let job = Job::parse(text, std::path::Path::new("m.toml")).unwrap();
        let tasks = TaskList::new(&job);
        let orbit = |p: u64, shift: f64| -> Vec<[f64; 2]> {
            let s = 0.1 * p as f64 + shift;
            vec![[-9.6 + s, 0.5], [-8.0 + s, -1.0], [2.2 + s, 1.5]]
        };
        let lambda = -0.02;
        let mut all = Vec::new();
        for p in 0..5u64 {
            let id = |k: u64| tasks.id_at(p, k, 0);
            let t = |k: u64, f: Features| TaskFeatures {
                task_id: id(k),
                point: p,
                seed: tasks.task(id(k)).seed,
                stopped: None,
                orbit_n0: Some(100),
                features: f,
                settled_smoothly: None,
                windowed: false,
            };
            all.push(t(0, features(Label::Periodic, &orbit(p, 0.0), Some([-0.05, -0.06]))));
            all.push(t(1, features(Label::Periodic, &orbit(p, 0.3), Some([-0.05, -0.06]))));
            // A contracting cloud where the orbit was at the point before.
            let cloud: Vec<[f64; 2]> = (0..200)
                .map(|i| orbit(p.saturating_sub(1), 0.0)[i % 3])
                .enumerate()
                .map(|(i, q)| [q[0] + 0.05 * (i as f64 * 0.7).sin(), q[1] + 0.05 * (i as f64 * 1.3).cos()])
                .collect();
            let mut f = features(Label::Unresolved, &cloud, Some([lambda, -0.1]));
            f.tail = cloud[cloud.len() - 64..].to_vec();
            all.push(t(2, f));
            // A run converging onto the first orbit at its own rate, still 1e-3 away at its end.
            let slow = -0.004;
            let r = (slow * std::f64::consts::TAU).exp();
            let conv: Vec<[f64; 2]> = (0..200)
                .map(|i| {
                    let q = orbit(p, 0.0)[i % 3];
                    [q[0] + 0.2 * r.powi(i as i32), q[1]]
                })
                .collect();
            let mut f = features(Label::Unresolved, &conv, Some([slow, -0.1]));
            f.tail = conv[conv.len() - 64..].to_vec();
            all.push(t(3, f));
        }
        all.sort_by_key(|t| t.task_id);
        let mut catalogue = Catalogue::new(MatchSettings::default());
        let pilots = Catalogue::new(MatchSettings::default());
        let mut orbits = PointOrbits::new(&catalogue);
        all.iter().for_each(|t| orbits.add(t));
        let assigned: Vec<Assigned> =
            all.iter().map(|t| assign(&mut catalogue, &pilots, &tasks, t, &orbits).unwrap()).collect();
        assert_eq!(catalogue.attractors.len(), 10, "two orbits per point, nothing founded by the clouds");
        let m = match_catalogue(&catalogue, &tasks, &[]);
        let id_of = |k: usize| -> Vec<Option<u32>> {
            all.iter()
                .zip(&assigned)
                .filter(|(t, _)| tasks.initial_index(t.task_id) == k as u64)
                .map(|(_, a)| a.attractor_id.map(|i| m.ids[i as usize]))
                .collect()
        };
        let (first, second) = (id_of(0), id_of(1));
        assert!(first.iter().all(|i| *i == first[0] && i.is_some()), "{first:?}");
        assert!(second.iter().all(|i| *i == second[0] && i.is_some()), "{second:?}");
        assert_ne!(first[0], second[0]);
        assert!(id_of(2).iter().all(Option::is_none), "the clouds take no id");
        assert_eq!(id_of(3), first, "the converging runs join the first orbit");
        let joined: Vec<_> = all
            .iter()
            .zip(&assigned)
            .filter(|(t, _)| tasks.initial_index(t.task_id) == 3)
            .map(|(_, a)| (a.label, a.joined))
            .collect();
        assert!(joined.iter().all(|j| *j == (Label::Periodic, Some(Joined::Converging))), "{joined:?}");
        assert_eq!(m.count, 2);
    }
}

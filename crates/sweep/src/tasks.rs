//! The task list: a pure function of the job.
//!
//! Tasks are the cartesian product of the model axes (in file order, the first varying
//! slowest), then the initial conditions, then the realizations (fastest). Task `i` is found by
//! reading `i` in the mixed radix of those lengths, so no list is ever built. Its seed is
//! [`task_seed`]`(job.seed, i)`. Chunk `c` holds tasks `c·chunk .. min((c+1)·chunk, len)`.

use crate::job::{Axis, Job, apply_axis};
use crate::seed::task_seed;
use gearbif_model::{ModelParams, ParamError};
use std::ops::Range;

/// One trajectory to integrate.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    pub id: u64,
    pub seed: u64,
    pub x0: f64,
    pub v0: f64,
    pub realization: u32,
    /// The index of its model point (its position in the product of the model axes).
    pub point: u64,
}

/// The tasks of a job.
#[derive(Debug, Clone)]
pub struct TaskList {
    job: Job,
    axis_lens: Vec<u64>,
    points: u64,
    initial: u64,
    realizations: u64,
    len: u64,
}

/// `index` in the mixed radix `lens` (the last digit fastest).
pub fn digits(mut index: u64, lens: &[u64]) -> Vec<u64> {
    let mut out = vec![0; lens.len()];
    for (d, &n) in out.iter_mut().zip(lens).rev() {
        *d = index % n;
        index /= n;
    }
    out
}

/// The model with each axis set to its value.
pub fn model_at(base: &ModelParams, axes: &[Axis], values: &[f64]) -> Result<ModelParams, ParamError> {
    let mut m = base.clone();
    for (a, &v) in axes.iter().zip(values) {
        m = apply_axis(&m, &a.path, v)?;
    }
    Ok(m)
}

impl TaskList {
    /// The task count of a job, or `None` if it overflows.
    pub fn checked_len(job: &Job) -> Option<u64> {
        let points = job.sweep.axes.iter().try_fold(1u64, |acc, a| acc.checked_mul(a.spec.len()))?;
        points.checked_mul(job.sweep.initial.checked_len()?)?.checked_mul(job.sweep.realizations as u64)
    }

    /// The tasks of a validated job.
    pub fn new(job: &Job) -> Self {
        let axis_lens: Vec<u64> = job.sweep.axes.iter().map(|a| a.spec.len()).collect();
        let points = axis_lens.iter().product();
        let initial = job.sweep.initial.len();
        let realizations = job.sweep.realizations as u64;
        let len = Self::checked_len(job).expect("a validated job's task count fits");
        TaskList { job: job.clone(), axis_lens, points, initial, realizations, len }
    }

    pub fn job(&self) -> &Job {
        &self.job
    }

    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Model points: the product of the axes' lengths (1 without axes).
    pub fn points(&self) -> u64 {
        self.points
    }

    /// Initial conditions per model point.
    pub fn initial_count(&self) -> u64 {
        self.initial
    }

    /// Task `id`, `id < len()`.
    pub fn task(&self, id: u64) -> Task {
        assert!(id < self.len, "task {id} of {}", self.len);
        let realization = id % self.realizations;
        let rest = id / self.realizations;
        let k = rest % self.initial;
        let point = rest / self.initial;
        let (x0, v0) = self.job.sweep.initial.point(k, self.job.seed);
        Task { id, seed: task_seed(self.job.seed, id), x0, v0, realization: realization as u32, point }
    }

    /// The axis values of model point `point`, in axis order.
    pub fn point_values(&self, point: u64) -> Vec<f64> {
        digits(point, &self.axis_lens)
            .iter()
            .zip(&self.job.sweep.axes)
            .map(|(&i, a)| a.spec.value(i))
            .collect()
    }

    /// The validated model of point `point`.
    pub fn model(&self, point: u64) -> Result<ModelParams, ParamError> {
        let m = model_at(&self.job.model, &self.job.sweep.axes, &self.point_values(point))?;
        m.validate()?;
        Ok(m)
    }

    /// Tasks per chunk.
    pub fn chunk_size(&self) -> u64 {
        self.job.run.chunk
    }

    /// How many chunks the job has.
    pub fn chunks(&self) -> u64 {
        self.len.div_ceil(self.chunk_size())
    }

    /// The task ids of chunk `c`.
    pub fn chunk_range(&self, c: u64) -> Range<u64> {
        let start = c * self.chunk_size();
        start..(start + self.chunk_size()).min(self.len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn job(text: &str) -> Job {
        Job::parse(text, Path::new("t.toml")).unwrap()
    }

    #[test]
    fn realizations_vary_fastest_then_initial_then_axes_in_file_order() {
        let j = job(r#"
            name = "t"
            seed = 5
            [sweep]
            "model.zeta" = { list = [0.05, 0.1] }
            "model.stiffness.sigma_k" = { linspace = [0.0, 0.2, 3] }
            initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
            realizations = 2
        "#);
        let t = TaskList::new(&j);
        assert_eq!(t.len(), 2 * 3 * 2 * 2);
        let a = t.task(0);
        assert_eq!((a.x0, a.v0, a.realization, a.point), (-9.0, 1.0, 0, 0));
        assert_eq!(t.task(1).realization, 1);
        assert_eq!((t.task(2).v0, t.task(2).realization), (-1.0, 0));
        assert_eq!(t.task(4).point, 1);
        assert_eq!(t.point_values(1), [0.05, 0.1]);
        assert_eq!(t.point_values(3), [0.1, 0.0]);
        let m = t.model(5).unwrap();
        assert_eq!((m.zeta, m.stiffness.sigma_k), (0.1, 0.2));
        assert_eq!(t.task(23).point, 5);
        assert_eq!(t.task(7).seed, task_seed(5, 7));
    }

    #[test]
    fn chunks_cover_the_tasks_once() {
        let j = job(
            "name = \"t\"\n[run]\nchunk = 4\n[sweep]\ninitial = { grid = { x0 = [0.0, 1.0, 5], v0 = [0.0, 1.0, 2] } }\n",
        );
        let t = TaskList::new(&j);
        assert_eq!(t.chunks(), 3);
        let ids: Vec<u64> = (0..t.chunks()).flat_map(|c| t.chunk_range(c)).collect();
        assert_eq!(ids, (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn integer_parameters_take_whole_axis_values() {
        let j = job(
            "name = \"t\"\n[sweep]\n\"model.stiffness.wheel_teeth\" = { list = [20, 50] }\ninitial = { list = [[0.0, 0.0]] }\n",
        );
        assert_eq!(TaskList::new(&j).model(0).unwrap().stiffness.wheel_teeth, 20);
    }
}

//! `check`: what a job will do and roughly what it will cost, from a short calibration run.

use crate::error::SweepError;
use crate::job::Job;
use crate::tasks::TaskList;
use gearbif_model::{RunSpec, Sample, simulate};
use std::f64::consts::TAU;
use std::ops::ControlFlow;
use std::time::Instant;

/// Periods each calibration trajectory integrates at most.
pub const CALIBRATION_PERIODS: u64 = 200;

/// The calibration: a few tasks integrated briefly and timed.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The tasks integrated (the first, the middle and the last).
    pub tasks: Vec<u64>,
    /// Periods integrated in all (fewer than asked where a trajectory escaped).
    pub periods: f64,
    pub seconds: f64,
    /// Wall-clock seconds per forcing period of one trajectory on one core.
    pub seconds_per_period: f64,
}

/// What `gearbif check` reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub tasks: u64,
    pub chunks: u64,
    /// Model points (the product of the axes), initial conditions per point, realizations.
    pub points: u64,
    pub initial: u64,
    pub realizations: u64,
    /// `transient + max(record, label_periods)`: the most a task integrates.
    pub periods_per_task: u64,
    /// Trajectory-periods in all: `tasks × periods_per_task`.
    pub trajectory_periods: f64,
    pub strobe_rows: f64,
    pub calibration: Calibration,
    /// The estimated cost: `trajectory_periods × seconds_per_period`.
    pub core_seconds: f64,
}

/// Counts the job's work and times a calibration of up to three of its tasks.
pub fn estimate(job: &Job) -> Result<Estimate, SweepError> {
    let tasks = TaskList::new(job);
    let mut sample = vec![0, tasks.len() / 2, tasks.len() - 1];
    sample.dedup();
    let periods = job.periods_per_task().clamp(1, CALIBRATION_PERIODS);
    let options = job.integrator.integrator();
    let (mut seconds, mut integrated) = (0.0, 0.0);
    for &id in &sample {
        let t = tasks.task(id);
        let model = tasks.model(t.point).map_err(|e| SweepError::Refused(format!("task {id}: {e}")))?;
        let spec = RunSpec {
            x0: t.x0,
            v0: t.v0,
            transient: periods,
            record: 0,
            section_phase: job.run.section_phase,
            escape: job.integrator.escape,
        };
        let started = Instant::now();
        let end =
            simulate::<2, _>(&model, t.seed, &spec, &options, &mut |_: Sample<2>| ControlFlow::Continue(()));
        seconds += started.elapsed().as_secs_f64();
        integrated += (end.tau / TAU).max(1e-3);
    }
    let seconds_per_period = seconds / integrated;
    let trajectory_periods = tasks.len() as f64 * job.periods_per_task() as f64;
    Ok(Estimate {
        tasks: tasks.len(),
        chunks: tasks.chunks(),
        points: tasks.points(),
        initial: tasks.initial_count(),
        realizations: job.sweep.realizations as u64,
        periods_per_task: job.periods_per_task(),
        trajectory_periods,
        strobe_rows: tasks.len() as f64 * job.run.record as f64,
        calibration: Calibration { tasks: sample, periods: integrated, seconds, seconds_per_period },
        core_seconds: trajectory_periods * seconds_per_period,
    })
}

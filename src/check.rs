//! `gearbif check`: validate a job, count its tasks, and estimate its cost.

use crate::cli::CheckArgs;
use crate::failure::Failure;
use crate::run::{failure, load_job};
use gearbif_sweep::{TaskList, default_out_dir, estimate};

pub fn run(args: &CheckArgs) -> Result<(), Failure> {
    let job = load_job(&args.job)?;
    let tasks = TaskList::new(&job);
    let e = estimate(&job).map_err(failure)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    println!("{}: job '{}' is valid (fingerprint {})", args.job.display(), job.name, job.fingerprint());
    let mut factors: Vec<String> =
        job.sweep.axes.iter().map(|a| format!("{} ({})", a.spec.len(), a.path)).collect();
    factors.push(format!("{} (initial)", e.initial));
    factors.push(format!("{} (realizations)", e.realizations));
    if let Some(c) = tasks.chains().filter(|c| c.directions() == 2) {
        factors.push(format!("{} (directions)", c.directions()));
    }
    println!("tasks: {} = {}", e.tasks, factors.join(" × "));
    if let Some(c) = tasks.chains() {
        println!(
            "chains: {} of {} tasks along {} ({}), each task from the previous one's final state; {} start{} of {} tasks run one after the other",
            c.groups * c.directions(),
            c.len,
            job.sweep.axes[c.axis].path,
            c.direction.as_str(),
            c.groups,
            if c.groups == 1 { "" } else { "s" },
            c.group_len()
        );
    }
    println!("chunks: {} of up to {} tasks", e.chunks, tasks.chunk_size());
    println!(
        "periods to integrate: {} per task at most (transient {} + the longer of record {} and label_periods {}), {:.4e} trajectory-periods in all",
        e.periods_per_task,
        job.run.transient,
        job.run.record,
        job.analysis.label_periods,
        e.trajectory_periods
    );
    println!("strobe rows: {:.0}", e.strobe_rows);
    let c = &e.calibration;
    println!(
        "calibration: tasks {:?}, {:.0} periods in {:.3} s: {:.3e} s per trajectory-period",
        c.tasks, c.periods, c.seconds, c.seconds_per_period
    );
    println!(
        "estimate: {:.1} core-seconds ({:.1} s on {cores} cores)",
        e.core_seconds,
        e.core_seconds / cores as f64
    );
    println!("output: {}/", default_out_dir(&job).display());
    let figures: Vec<&str> = job.plot.figures.iter().map(|f| f.name()).collect();
    println!("figures: {}", if figures.is_empty() { "none".to_string() } else { figures.join(", ") });
    if e.realizations > 1
        && !job.model.stiffness.is_noisy()
        && job.sweep.axes.iter().all(|a| !a.path.contains("sigma"))
    {
        println!(
            "note: the model has no noise, so its {} realizations repeat the same trajectory",
            e.realizations
        );
    }
    let a = &job.analysis;
    println!(
        "analysis: {} labelled periods after the transient, windows of {}, Lyapunov spectrum {}, early stopping {}",
        a.label_periods,
        a.window,
        if a.lyapunov { "on" } else { "off" },
        if a.early_stop { "on" } else { "off" }
    );
    Ok(())
}

//! `gearbif run`: the job on every core, with a progress bar; the work is `gearbif_sweep::run`.
//! `gearbif merge`: the shards of a run joined; the work is `gearbif_sweep::merge`.

use crate::cli::{MergeArgs, RunArgs};
use crate::failure::Failure;
use gearbif_sweep::analysis::Basin;
use gearbif_sweep::runner::MergeSummary;
use gearbif_sweep::{Job, MergeOptions, Progress, RunOptions, RunSummary, SweepError, default_out_dir};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;
use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// A sweep error as a command failure: the user's to fix (exit 2) or not (exit 1).
pub fn failure(e: SweepError) -> Failure {
    if e.is_user_error() { Failure::input(e.to_string()) } else { Failure::Other(e.into()) }
}

/// Reads and validates a job file.
pub fn load_job(path: &std::path::Path) -> Result<Job, Failure> {
    Job::load(path).map_err(|e| failure(e.into()))
}

/// The progress bar on stderr: tasks done of total, trajectories per second, ETA.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn begin(&self, total: u64, done: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.reset_eta();
        if !self.0.is_hidden() {
            self.0.enable_steady_tick(Duration::from_millis(250));
        }
    }

    fn advance(&self, tasks: u64) {
        self.0.inc(tasks);
    }

    fn note(&self, line: &str) {
        self.0.suspend(|| eprintln!("gearbif run: {line}"));
    }
}

/// The notes of a merge, on stderr.
struct MergeNotes;

impl Progress for MergeNotes {
    fn note(&self, line: &str) {
        eprintln!("gearbif merge: {line}");
    }
}

fn bar(visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let style =
        ProgressStyle::with_template("{elapsed_precise} [{wide_bar}] {pos}/{len} tasks · {rate} · ETA {eta}")
            .expect("the template is valid")
            .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1} trajectories/s", s.per_sec());
            })
            .progress_chars("=> ");
    ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr()).with_style(style)
}

/// SIGINT and SIGTERM, as a stop flag for the runner and the exit code they ask for (128 + the
/// signal's number). A second signal while the first is handled ends the process at once.
struct Signals {
    stop: Arc<AtomicBool>,
    code: Arc<AtomicUsize>,
}

impl Signals {
    fn install() -> Result<Signals, Failure> {
        let stop = Arc::new(AtomicBool::new(false));
        let code = Arc::new(AtomicUsize::new(0));
        for signal in [SIGINT, SIGTERM] {
            let exit = 128 + signal as usize;
            // Registered first, so it sees the flag as it was before this signal set it.
            flag::register_conditional_shutdown(signal, exit as i32, Arc::clone(&stop))?;
            flag::register_usize(signal, Arc::clone(&code), exit)?;
            flag::register(signal, Arc::clone(&stop))?;
        }
        Ok(Signals { stop, code })
    }

    /// The failure of a run stopped by a signal: which, what is kept, and how to resume.
    fn failure(&self, args: &RunArgs, out: &std::path::Path, done: u64, total: u64) -> Failure {
        let code = match self.code.load(Ordering::Relaxed) {
            0 => 128 + SIGTERM as usize,
            c => c,
        };
        let name = if code == 128 + SIGINT as usize { "SIGINT" } else { "SIGTERM" };
        let shard = args.shard.map_or(String::new(), |s| format!(" --shard {s}"));
        Failure::Interrupted {
            code: code as u8,
            message: format!(
                "interrupted by {name}: {done} of {total} chunks are done and kept in {}; finish the run with `gearbif run {}{shard} --out {} --resume`",
                out.display(),
                args.job.display(),
                out.display()
            ),
        }
    }
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let job = load_job(&args.job)?;
    if !args.quiet {
        for w in job.gear.iter().flat_map(|g| g.input.warnings()) {
            eprintln!("{}: warning: {w}", args.job.display());
        }
    }
    let out = args.out.clone().unwrap_or_else(|| default_out_dir(&job));
    let signals = Signals::install()?;
    let opts = RunOptions {
        out: out.clone(),
        job_file: args.job.clone(),
        threads: args.threads,
        resume: args.resume,
        shard: args.shard,
        allow_engine_change: args.allow_engine_change,
        stop: Some(Arc::clone(&signals.stop)),
    };
    let progress = Bar(bar(!args.quiet && std::io::stderr().is_terminal()));
    let result = gearbif_sweep::run(&job, &opts, &progress);
    progress.0.finish_and_clear();
    let summary = match result {
        Err(SweepError::Interrupted { done, total }) => return Err(signals.failure(args, &out, done, total)),
        r => r.map_err(failure)?,
    };
    if !args.quiet {
        eprintln!("{}", summary_line(&job, &summary));
        for line in basin_lines(&summary.basins) {
            eprintln!("{line}");
        }
    }
    if !args.no_plots {
        plot_after_run(&summary.out, summary.already_complete, args.quiet)?;
    }
    Ok(())
}

pub fn merge(args: &MergeArgs) -> Result<(), Failure> {
    let opts = MergeOptions {
        dir: args.dir.clone(),
        threads: args.threads,
        allow_engine_change: args.allow_engine_change,
    };
    let summary = gearbif_sweep::runner::merge_with(&opts, &MergeNotes).map_err(failure)?;
    if !args.quiet {
        eprintln!("{}", merge_line(&summary));
        for line in basin_lines(&summary.basins) {
            eprintln!("{line}");
        }
    }
    // As at the end of an unsharded run.
    if !args.no_plots {
        plot_after_run(&summary.out, summary.already_complete, args.quiet)?;
    }
    Ok(())
}

fn merge_line(s: &MergeSummary) -> String {
    let dir = s.out.display();
    if s.already_complete {
        return format!("gearbif merge: {}: already complete in {dir}; nothing to do", s.name);
    }
    let st = &s.status;
    format!(
        "gearbif merge: {}: {} shards, {} tasks ({} ok, {} escaped, {} step-underflow, {} chattering), {} strobe rows, {} attractors; merged in {:.2} s -> {dir}",
        s.name,
        s.shards,
        s.tasks,
        st.ok,
        st.escaped,
        st.step_underflow,
        st.chattering,
        s.strobe_rows,
        s.attractors,
        s.wall_seconds,
    )
}

/// Basin fractions per sweep point, at most a screenful.
fn basin_lines(basins: &[Basin]) -> Vec<String> {
    const MAX: usize = 40;
    let mut lines: Vec<String> = basins
        .iter()
        .take(MAX)
        .map(|b| {
            let point: Vec<String> = b.axes.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let at = if point.is_empty() { String::new() } else { format!(" at {}", point.join(", ")) };
            let period = b.period.map_or(String::new(), |p| format!(" (period {p})"));
            format!(
                "  basin{at}: attractor {} {}{period}: {:.4} ± {:.4} ({} trajectories)",
                b.attractor_id,
                b.label.as_str(),
                b.fraction,
                b.stderr,
                b.members
            )
        })
        .collect();
    if basins.len() > MAX {
        lines.push(format!("  … {} more in manifest.json", basins.len() - MAX));
    }
    lines
}

fn summary_line(job: &Job, s: &RunSummary) -> String {
    let dir = s.out.display();
    let shard = s.shard.map_or(String::new(), |sh| format!(" shard {sh}:"));
    if s.already_complete {
        return format!("gearbif run: {}:{shard} already complete in {dir}; nothing to do", job.name);
    }
    let st = &s.status;
    let resumed = if s.chunks_skipped > 0 {
        format!(", resumed with {} of {} chunks already done", s.chunks_skipped, s.chunks)
    } else {
        String::new()
    };
    let rate = s.tasks_computed as f64 / s.wall_seconds.max(1e-9);
    let then = if s.shard.is_some() {
        format!("; once every shard is done: gearbif merge {dir}")
    } else {
        String::new()
    };
    format!(
        "gearbif run: {}:{shard} {} tasks ({} ok, {} escaped, {} step-underflow, {} chattering), {} strobe rows; computed {} tasks in {:.2} s on {} threads, {rate:.1} trajectories/s{resumed} -> {dir}{then}",
        job.name,
        s.tasks,
        st.ok,
        st.escaped,
        st.step_underflow,
        st.chattering,
        s.strobe_rows,
        s.tasks_computed,
        s.wall_seconds,
        s.threads,
    )
}

/// Draws the figures of a run that has just completed (`--no-plots` skips this). A shard's run,
/// whose tables are left to `gearbif merge`, has none to draw yet, and a run that was already
/// complete keeps the figures it has. A failure is reported; the tables stay as they are.
fn plot_after_run(out: &std::path::Path, already_complete: bool, quiet: bool) -> Result<(), Failure> {
    if crate::plot::check_finished(out).is_err() || (already_complete && out.join("figures").is_dir()) {
        return Ok(());
    }
    let written = crate::plot::draw(out).map_err(|e| {
        Failure::Other(anyhow::anyhow!(
            "the run is complete in {dir}, but drawing its figures failed: {e}; the tables are intact: draw the figures again with `gearbif plot {dir}`",
            dir = out.display()
        ))
    })?;
    if !quiet {
        eprintln!("{}", crate::plot::summary(out, &written));
    }
    Ok(())
}

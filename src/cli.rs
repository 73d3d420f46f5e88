//! The command line (SPEC §3). Its spelling is a contract with users' scripts.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "gearbif",
    version,
    about = "Batch bifurcation engine for a gear pair with backlash and faulty meshing stiffness"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Integrate one trajectory; print a JSON summary and write its strobe points or time series.
    Trace(TraceArgs),
    /// Run a job: every task on every core, streamed to Parquet in DIR; resumable.
    Run(RunArgs),
    /// Validate a job; print its task count and an estimate of its cost.
    Check(CheckArgs),
    /// Draw the figures a finished run's job calls for into DIR/figures/*.png.
    Plot(PlotArgs),
    /// Join the shards of a sharded run in DIR into the tables of a single run.
    Merge(MergeArgs),
    /// Continue a periodic orbit across a parameter: its branches, stability, folds, period
    /// doublings and grazings, into DIR.
    Continue(ContinueArgs),
    /// Pair a sweep's hysteresis ends and jumps with continuations' located special points, and
    /// their stable branches with the sweep's attractors, into SWEEP_DIR/reconcile.parquet.
    #[command(long_about = RECONCILE_ABOUT)]
    Reconcile(ReconcileArgs),
    /// Explain a finished sweep: continue every distinct periodic attractor of its catalogue
    /// along its model axes into DIR, reconcile the sweep against them, and draw its figures
    /// with the branches or curves over them.
    Explain(ExplainArgs),
}

#[derive(Args, Debug, Clone)]
pub struct ExplainArgs {
    /// A finished sweep's output directory (`gearbif run`) with one or two model axes;
    /// reconcile.parquet and the figures are written into it.
    #[arg(value_name = "SWEEP_DIR")]
    pub sweep: PathBuf,
    /// Where the continuations go [default: SWEEP_DIR/explain/]; a rerun reuses the finished ones.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No summary lines.
    #[arg(long)]
    pub quiet: bool,
}

const RECONCILE_ABOUT: &str = "Pair a sweep's hysteresis ends and jumps with continuations' located special points, and their stable branches with the sweep's attractors, into SWEEP_DIR/reconcile.parquet (one row per event; docs/atlas.md, \"Reconcile\").

Each end of a hysteresis interval, and each change of regime, period, label or attractor between neighbouring resolved points of a chain, is explained only by a special point between the two sweep values (never one outside them) whose kind and period fit the side that ends (a fold or doubling of its orbit, a doubling for p <-> 2^k p, a grazing for a regime change, the orbit landed on for a chaotic side); a chaotic attractor's regime change by its own x_min crossing the edge (attractor-grazing); else it is likely-boundary-crisis (a chaotic side ends) or unexplained, with the reason. Each stable stretch of a branch is seen (a periodic attractor of its period within 0.05 of its orbit at a sweep value inside it), not-seen, or not-sampled. With curves.parquet over two axes of the sweep, each regime or period boundary between neighbouring cells is explained only by a curve of a fitting kind and period crossing between the two cells.

The continuations' parameter must be an axis of the sweep (or their curves' two parameters two of its axes), and their gear and section the sweep's (every model key outside the swept and continued parameters, and run.section_phase); otherwise the command exits with 2, naming the key.";

#[derive(Args, Debug, Clone)]
pub struct ReconcileArgs {
    /// A finished sweep's output directory (`gearbif run`); reconcile.parquet is written into it.
    #[arg(value_name = "SWEEP_DIR")]
    pub sweep: PathBuf,
    /// One or more continuations' output directories (`gearbif continue`) in a parameter the
    /// sweep varies.
    #[arg(value_name = "CONT_DIR", required = true)]
    pub continuations: Vec<PathBuf>,
    /// No summary lines.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug, Clone)]
pub struct ContinueArgs {
    /// The continuation job file (TOML with a [continuation] section, see docs/continuation.md).
    #[arg(value_name = "JOB.toml")]
    pub job: PathBuf,
    /// The output directory [default: results/<job name>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No summary lines.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw figures/branches.png.
    #[arg(long)]
    pub no_plots: bool,
}

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// The job file (TOML, see docs/jobs.md).
    #[arg(value_name = "JOB.toml")]
    pub job: PathBuf,
    /// The output directory [default: results/<job name>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads [default: every core]; more than the tasks or 4 per core are capped, with
    /// a word on stderr.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run only shard I of N (0 ≤ I < N): the chunks c with c mod N = I, into DIR beside the
    /// other shards; join them with `gearbif merge DIR`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<gearbif_sweep::Shard>,
    /// Finish an interrupted run in DIR: chunks already written are kept, the rest computed.
    #[arg(long)]
    pub resume: bool,
    /// With --resume: finish a run that another build of gearbif (version or git commit)
    /// started, mixing the two builds' chunks; both are recorded in the manifest.
    #[arg(long)]
    pub allow_engine_change: bool,
    /// No progress bar and no summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw the figures at the end (draw them later with `gearbif plot DIR`).
    #[arg(long)]
    pub no_plots: bool,
}

#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The output directory the shards ran into (`gearbif run JOB.toml --shard I/N --out DIR`).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Worker threads [default: every core]; more than the tasks or 4 per core are capped, with
    /// a word on stderr.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Merge shards computed by different builds of gearbif (or by another build than this
    /// one); every build is recorded in the manifest.
    #[arg(long)]
    pub allow_engine_change: bool,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw the figures at the end (draw them later with `gearbif plot DIR`).
    #[arg(long)]
    pub no_plots: bool,
}

#[derive(Args, Debug, Clone)]
pub struct PlotArgs {
    /// The output directory of a finished run.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Take the `[plot]` section from this job file instead of the run's: its other sections
    /// must be the run's.
    #[arg(long, value_name = "JOB.toml")]
    pub job: Option<PathBuf>,
    /// Draw a continuation (`gearbif continue`'s directory) over the figures: its branches on
    /// the bifurcation and response figures in its parameter (stable solid, unstable dashed,
    /// special points marked), its curves and codimension-two points on the atlas. Repeatable.
    #[arg(long, value_name = "CONT_DIR")]
    pub over: Vec<PathBuf>,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug, Clone)]
pub struct CheckArgs {
    /// The job file (TOML, see docs/jobs.md).
    #[arg(value_name = "JOB.toml")]
    pub job: PathBuf,
}

#[derive(Args, Debug, Clone)]
pub struct TraceArgs {
    /// A TOML file with the model: a `[model]` table (a job file will do) or the bare model keys.
    #[arg(long, value_name = "FILE.toml")]
    pub model: Option<PathBuf>,
    /// Set one model parameter, such as `stiffness.sigma_k=0.1` or `stiffness.fault.teeth=[0,1]`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Initial displacement x(0).
    #[arg(long, allow_hyphen_values = true)]
    pub x0: f64,
    /// Initial velocity x'(0).
    #[arg(long, allow_hyphen_values = true)]
    pub v0: f64,
    /// Forcing periods to record after the transient (one strobe point each).
    #[arg(long)]
    pub periods: u64,
    /// Forcing periods to integrate first and discard.
    #[arg(long, default_value_t = 0)]
    pub transient: u64,
    /// Integration method: `dopri5` (adaptive Dormand–Prince) or `exact` (closed form between
    /// kinks; the tolerances are then unused).
    #[arg(long, default_value = "dopri5", value_name = "METHOD")]
    pub method: String,
    /// Relative tolerance.
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    pub rtol: f64,
    /// Absolute tolerance.
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    pub atol: f64,
    /// Write a time series every DT in τ (after the transient) instead of the strobe points.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub dense: Option<f64>,
    /// Where to write the rows (Parquet).
    #[arg(long, value_name = "FILE.parquet")]
    pub out: Option<PathBuf>,
    /// Seed of the stiffness realization (noise only).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Phase of the stroboscopic section, in [0, 2π).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub section_phase: f64,
}

//! # gearbif
//!
//! A parallel batch bifurcation engine for a gear pair with backlash and a time-varying,
//! possibly faulty or random meshing stiffness (Litak & Friswell, *Nonlinear Dynamics* 41, 2005).
//!
//! The binary is only the command line; the work is done by the crates in `crates/`:
//! `gearbif-model` (the gear), `gearbif-ode` (the integrator), `gearbif-sweep` (jobs, tasks,
//! the parallel runner), `gearbif-continuation` (periodic orbits across a parameter), `gearbif-reconcile` (sweeps
//! against continuations), `gearbif-explain` (a sweep explained by the continuations it seeds) and
//! `gearbif-store` (Parquet).
//!
//! Exit codes: 0 on success, 2 for bad arguments or input files (with a message naming the file
//! and key), 1 for any other failure.

mod check;
mod cli;
mod continuation;
mod explain;
mod failure;
mod model_input;
mod plot;
mod reconcile;
mod run;
mod trace;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with success; usage errors exit 2.
            let _ = e.print();
            return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
        }
    };
    let result = match cli.command {
        cli::Command::Trace(args) => trace::run(&args),
        cli::Command::Run(args) => run::run(&args),
        cli::Command::Check(args) => check::run(&args),
        cli::Command::Plot(args) => plot::run(&args),
        cli::Command::Merge(args) => run::merge(&args),
        cli::Command::Continue(args) => continuation::run(&args),
        cli::Command::Reconcile(args) => reconcile::run(&args),
        cli::Command::Explain(args) => explain::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("gearbif: {f}");
            ExitCode::from(f.exit_code())
        }
    }
}

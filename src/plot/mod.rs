//! `gearbif plot DIR`: the figures a finished run's job calls for (its `[plot]` section, or
//! what its sweep suggests), drawn with plotters into `DIR/figures/<figure>.png`.
//!
//! The tables are read back with the parquet crate's arrow reader ([`data`]); each figure is
//! one function of [`figures`] (the basin fractions and the frequency response have their own
//! modules, [`basin_fraction`] and [`response`], the waterfall and the indicators [`spectra`]); the font is embedded ([`style`]), so no
//! system font is needed.

mod atlas;
mod basin_fraction;
pub mod branches;
mod canvas;
mod curve_panels;
pub mod curves;
mod data;
mod figures;
mod labels;
mod overlay;
mod response;
mod spectra;
mod style;

use crate::cli::PlotArgs;
use crate::failure::Failure;
use anyhow::anyhow;
use data::RunData;
use gearbif_sweep::{Figure, Job};
use std::path::{Path, PathBuf};

pub use data::check_finished;

pub fn run(args: &PlotArgs) -> Result<(), Failure> {
    if branches::is_continuation(&args.dir) {
        // A `gearbif continue` directory has one figure, and no [plot] section to take.
        if args.job.is_some() {
            return Err(Failure::input(format!(
                "{}: a continuation directory has no [plot] section to replace; drop --job",
                args.dir.display()
            )));
        }
        if let Some(over) = args.over.first() {
            return Err(Failure::input(format!(
                "--over {}: draws a continuation over a sweep's figures, and {} is a continuation's directory; give a sweep's",
                over.display(),
                args.dir.display()
            )));
        }
        // Held while the figure is drawn, as for a run: no continuation rewrites the tables.
        let _lock = gearbif_rundir::DirLock::exclusive(&args.dir, "plot")
            .map_err(|e| crate::run::failure(e.into()))?;
        let mut written = vec![branches::draw(&args.dir)?];
        if curves::has_curves(&args.dir) {
            written.push(curves::draw(&args.dir)?);
        }
        if !args.quiet {
            eprintln!("{}", summary(&args.dir, &written));
        }
        return Ok(());
    }
    let plot_from = args.job.as_deref().map(crate::run::load_job).transpose()?;
    let written = draw_over(
        &args.dir,
        plot_from.as_ref().map(|j| (args.job.as_deref().unwrap_or(Path::new("")), j)),
        &args.over,
    )?;
    if !args.quiet {
        eprintln!("{}", summary(&args.dir, &written));
    }
    Ok(())
}

/// The line that says what was drawn.
pub fn summary(dir: &Path, written: &[PathBuf]) -> String {
    let names: Vec<String> =
        written.iter().filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).collect();
    format!(
        "gearbif plot: {} figure{} in {}: {}",
        names.len(),
        if names.len() == 1 { "" } else { "s" },
        dir.join("figures").display(),
        if names.is_empty() { "none called for".to_string() } else { names.join(", ") }
    )
}

/// Draws every figure of the run in `dir` and returns the files written. A directory that is
/// not a finished run is an input error (exit 2); a figure that cannot be drawn is an error
/// (exit 1) once the others have been drawn.
pub fn draw(dir: &Path) -> Result<Vec<PathBuf>, Failure> {
    draw_with(dir, None)
}

/// [`draw`], with the `[plot]` section of another job file (given by its path, for messages),
/// whose other sections must be the run's.
pub fn draw_with(dir: &Path, plot_from: Option<(&Path, &Job)>) -> Result<Vec<PathBuf>, Failure> {
    draw_over(dir, plot_from, &[])
}

/// [`draw_over`] with those of the continuations in `over` that fit a figure of the run (the
/// others are left out, not refused): `gearbif explain`'s, some of which run along an axis no
/// figure has. Returns the figures and how many continuations were drawn.
pub fn draw_fitting(dir: &Path, over: &[PathBuf]) -> Result<(Vec<PathBuf>, usize), Failure> {
    let run = RunData::open(dir)?;
    let mut fit = Vec::new();
    for d in over {
        if overlay::Overlay::open(d)?.fits(&run) {
            fit.push(d.clone());
        }
    }
    Ok((draw_over(dir, None, &fit)?, fit.len()))
}

/// [`draw_with`], with the continuations in `over` drawn over the figures they fit (each must
/// fit one: its parameter the x axis of a bifurcation or response figure, or its curves over
/// the atlas's two axes; else exit 2).
pub fn draw_over(
    dir: &Path,
    plot_from: Option<(&Path, &Job)>,
    over: &[PathBuf],
) -> Result<Vec<PathBuf>, Failure> {
    let overlays: Vec<overlay::Overlay> =
        over.iter().map(|d| overlay::Overlay::open(d)).collect::<Result<_, _>>()?;
    // Held while the figures are drawn: no run or merge may change the tables meanwhile. (A
    // directory that is no run is left untouched, for `RunData::open` to refuse.)
    let layout = gearbif_sweep::Layout::new(dir);
    let _lock = match layout.manifest().is_file() {
        true => {
            Some(gearbif_sweep::DirLock::exclusive(dir, "plot").map_err(|e| crate::run::failure(e.into()))?)
        }
        false => None,
    };
    let mut run = RunData::open(dir)?;
    if let Some((file, job)) = plot_from {
        let same = Job { plot: run.job.plot.clone(), ..job.clone() };
        if same != run.job {
            return Err(Failure::input(format!(
                "{}: job '{}' is not the job of the run in {} ('{}', fingerprint {}) in more than its [plot] section; give the job file the run was made from",
                file.display(),
                job.name,
                dir.display(),
                run.job.name,
                run.job.fingerprint(),
            )));
        }
        run.job.plot = job.plot.clone();
    }
    run.over = overlays;
    overlay::check(&run, dir)?;
    style::register_fonts();
    let out = dir.join("figures");
    std::fs::create_dir_all(&out).map_err(|e| anyhow!("{}: {e}", out.display()))?;
    // Half-written figures of a killed plot: the lock says that their process is gone.
    for entry in std::fs::read_dir(&out).map_err(|e| anyhow!("{}: {e}", out.display()))?.flatten() {
        if gearbif_store::partial_target(&entry.file_name().to_string_lossy()).is_some() {
            std::fs::remove_file(entry.path()).map_err(|e| anyhow!("{}: {e}", entry.path().display()))?;
        }
    }
    let mut written = Vec::new();
    let mut failed = Vec::new();
    for &figure in &run.job.plot.figures {
        let path = out.join(format!("{}.png", figure.name()));
        let result = match figure {
            Figure::Bifurcation => figures::bifurcation(&run, &path),
            Figure::Poincare => figures::poincare(&run, &path),
            Figure::Basin => figures::basin(&run, &path),
            Figure::Timeseries => figures::timeseries(&run, &path),
            Figure::Stiffness => figures::stiffness(&run, &path),
            Figure::RegularFraction => figures::regular_fraction(&run, &path),
            Figure::BasinFraction => basin_fraction::basin_fraction(&run, &path),
            Figure::Response => response::response(&run, &path),
            Figure::Atlas => atlas::atlas(&run, &path),
            Figure::Waterfall => spectra::waterfall(&run, &path),
            Figure::Indicators => spectra::indicators(&run, &path),
        };
        match result {
            Ok(()) => written.push(path),
            Err(e) => failed.push(format!("{}: {e:#}", figure.name())),
        }
    }
    if !failed.is_empty() {
        return Err(Failure::Other(anyhow!(
            "{} of {} figures could not be drawn in {}: {}",
            failed.len(),
            run.job.plot.figures.len(),
            out.display(),
            failed.join("; ")
        )));
    }
    Ok(written)
}

//! `gearbif continue`: a periodic orbit continued across a parameter; the work is
//! `gearbif_continuation::OutDir::run`, the figure is `plot::branches`, both under the
//! directory's lock.

use crate::cli::ContinueArgs;
use crate::failure::Failure;
use gearbif_continuation::{ContinuationError, ContinuationJob, OutDir};
use std::path::{Path, PathBuf};

pub fn failure(e: ContinuationError) -> Failure {
    if e.is_user_error() { Failure::input(e.to_string()) } else { Failure::Other(e.into()) }
}

/// Reads and validates a continuation job file.
pub fn load_job(path: &Path) -> Result<ContinuationJob, Failure> {
    ContinuationJob::load(path).map_err(|e| failure(e.into()))
}

/// Where `gearbif continue` writes by default: `results/<job name>/`.
pub fn default_out_dir(job: &ContinuationJob) -> PathBuf {
    Path::new("results").join(&job.name)
}

pub fn run(args: &ContinueArgs) -> Result<(), Failure> {
    let job = load_job(&args.job)?;
    let out = args.out.clone().unwrap_or_else(|| default_out_dir(&job));
    // Held until the figure is drawn.
    let dir = OutDir::claim(&job, &out, &args.job).map_err(failure)?;
    let summary = dir.run(&job, &args.job).map_err(failure)?;
    if !args.quiet {
        eprintln!(
            "gearbif continue: {}: {} branches, {} points, {} special points in {:.2} s (max |det M - exp(-(2ζ/ω)·2πp)| = {:.1e}) -> {}",
            job.name,
            summary.branches,
            summary.points,
            summary.special_points,
            summary.seconds,
            summary.max_det_error,
            out.display()
        );
        for line in special_lines(&out)? {
            eprintln!("{line}");
        }
    }
    if !args.no_plots {
        let path = crate::plot::branches::draw(&out)?;
        if !args.quiet {
            eprintln!("gearbif continue: figure {}", path.display());
        }
    }
    Ok(())
}

/// One line per special point, from the manifest.
fn special_lines(out: &Path) -> Result<Vec<String>, Failure> {
    let text = std::fs::read_to_string(out.join("manifest.json"))?;
    let m: serde_json::Value = serde_json::from_str(&text)?;
    let column = m["job"]["continuation"]["parameter"].as_str().unwrap_or("parameter").to_string();
    Ok(m["special_points"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|s| {
            let mu: Vec<String> = s["multipliers"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|c| {
                    let (re, im) = (c[0].as_f64().unwrap_or(f64::NAN), c[1].as_f64().unwrap_or(f64::NAN));
                    if im == 0.0 { format!("{re:.6}") } else { format!("{re:.6}{im:+.6}i") }
                })
                .collect();
            format!(
                "  branch {} point {}: {} at {column} = {:.10} (period {}, multipliers {}){}",
                s["branch_id"],
                s["point"],
                s["kind"].as_str().unwrap_or(""),
                s[column.as_str()].as_f64().unwrap_or(f64::NAN),
                s["period"],
                mu.join(", "),
                s["detail"].as_str().filter(|d| !d.is_empty()).map_or(String::new(), |d| format!(" {d}")),
            )
        })
        .collect())
}

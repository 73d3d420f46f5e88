//! `gearbif plot DIR --over CONT_DIR`: a continuation drawn over a sweep's figures (SPEC §11).
//! On the `bifurcation` figure its branches' strobe points, on the `response` figure their
//! `x_max` and `x_min`, both over the same parameter (stable solid, unstable dashed, in
//! [`BRANCH`], its special points marked as in `branches.png`); on the `atlas` its curves
//! coloured by kind and its codimension-two points, labelled.

use super::branches::{draw_lines, draw_special, marker, strobe_lines, value_lines};
use super::canvas::{Chart, LegendGroup, de};
use super::data::RunData;
use super::style::*;
use crate::failure::Failure;
use gearbif_reconcile::continuation::{model_value, relative};
use gearbif_store::ContinuationResults;
use gearbif_sweep::Figure;
use plotters::prelude::*;
use std::path::Path;

/// The colour of every continued branch drawn over a sweep: none of the figures' own colours.
pub const BRANCH: RGBColor = RGBColor(120, 0, 160);

/// The colour of a curve of each kind on the atlas.
pub fn curve_colour(kind: &str) -> RGBColor {
    match kind {
        "fold" => RGBColor(0, 0, 0),
        "period-doubling" => RGBColor(200, 0, 200),
        "grazing" => RGBColor(0, 90, 0),
        _ => RGBColor(90, 90, 90),
    }
}

/// A continuation to draw over the run's figures.
pub struct Overlay {
    pub name: String,
    pub results: ContinuationResults,
    /// Its manifest's `[model]`: the values of the sweep's other axes it was run at.
    pub model: serde_json::Value,
}

impl Overlay {
    /// Reads `dir`, which must be a finished continuation's (else exit 2).
    pub fn open(dir: &Path) -> Result<Overlay, Failure> {
        let c = gearbif_reconcile::Continuation::open(dir).map_err(|e| {
            if e.is_input() { Failure::input(format!("--over {e}")) } else { Failure::Other(e.into()) }
        })?;
        Ok(Overlay { name: c.name, results: c.results, model: c.model })
    }

    fn parameter(&self) -> String {
        relative(&self.results.parameter)
    }

    /// Whether it is drawn on a point of the sweep whose axis values are `values`, the figure's
    /// x axis being axis `ax`: the other axes at its gear's values.
    pub fn on_point(&self, run: &RunData, values: &[f64], ax: usize) -> bool {
        run.job.sweep.axes.iter().zip(values).enumerate().all(|(j, (a, &v))| {
            j == ax
                || model_value(&self.model, &relative(&a.path))
                    .and_then(|m| m.as_f64())
                    .is_some_and(|m| (m - v).abs() <= 1e-9 * m.abs().max(1.0))
        })
    }

    /// Whether it is drawn on some figure of the run.
    pub fn fits(&self, run: &RunData) -> bool {
        self.fits_line(run) || self.fits_atlas(run)
    }

    /// Whether its parameter is the x axis of the run's line figures.
    fn fits_line(&self, run: &RunData) -> bool {
        let lines = run.job.plot.figures.iter().any(|f| matches!(f, Figure::Bifurcation | Figure::Response));
        lines && run.job.plot.x_axis.as_deref().is_some_and(|x| relative(x) == self.parameter())
    }

    /// Whether its curves are over the run's atlas's two axes.
    fn fits_atlas(&self, run: &RunData) -> bool {
        let Some(curves) = &self.results.curves else { return false };
        let axes: Vec<String> =
            run.job.sweep.axes.iter().filter(|a| a.spec.len() >= 2).map(|a| relative(&a.path)).collect();
        let mut mine: Vec<String> = curves.parameters.iter().map(|p| relative(p)).collect();
        let mut theirs = axes.clone();
        mine.sort();
        theirs.sort();
        run.job.plot.figures.contains(&Figure::Atlas) && mine == theirs
    }
}

/// Refuses (exit 2) a continuation that fits none of the figures the run draws.
pub fn check(run: &RunData, dir: &Path) -> Result<(), Failure> {
    for o in &run.over {
        if !o.fits_line(run) && !o.fits_atlas(run) {
            let axes: Vec<&str> = run.job.sweep.axes.iter().map(|a| a.path.as_str()).collect();
            return Err(Failure::input(format!(
                "--over {}: its parameter model.{}{} does not meet the figures of {} (figures {}; x axis {}; axes {}): a continuation is drawn over a bifurcation or response figure in its own parameter, and its curves over an atlas of their two parameters",
                o.name,
                o.parameter(),
                o.results.curves.as_ref().map_or(String::new(), |c| format!(
                    " (curves over {} and {})",
                    c.parameters[0], c.parameters[1]
                )),
                dir.display(),
                run.job.plot.figures.iter().map(|f| f.name()).collect::<Vec<_>>().join(", "),
                run.job.plot.x_axis.as_deref().unwrap_or("none"),
                if axes.is_empty() { "none".to_string() } else { axes.join(", ") },
            )));
        }
    }
    Ok(())
}

/// What of a branch a line figure shows.
#[derive(Clone, Copy, PartialEq)]
pub enum Show {
    /// The orbit's strobe points (the bifurcation diagram), with the special points.
    Strobe,
    /// Its `x_max` and `x_min` over the whole orbit (the response figure).
    Extremes,
}

/// Draws the continuations that fit a panel of a line figure (x axis `ax`) at the point `values`.
pub fn draw_on_line(
    chart: &mut Chart,
    run: &RunData,
    values: &[f64],
    ax: usize,
    show: Show,
) -> anyhow::Result<()> {
    for o in run.over.iter().filter(|o| o.fits_line(run) && o.on_point(run, values, ax)) {
        let rows = &o.results.branches;
        match show {
            Show::Strobe => {
                draw_lines(chart, &strobe_lines(rows), |_| BRANCH)?;
                let pts: Vec<(f64, f64, &str)> = o
                    .results
                    .special
                    .iter()
                    .flat_map(|s| s.x.iter().map(move |&x| (s.parameter, x, s.kind.as_str())))
                    .collect();
                draw_special(chart, &pts)?;
            }
            Show::Extremes => {
                draw_lines(chart, &value_lines(rows, |r| r.x_max), |_| BRANCH)?;
                draw_lines(chart, &value_lines(rows, |r| r.x_min), |_| BRANCH)?;
            }
        }
    }
    Ok(())
}

/// Draws the curves and codimension-two points of the continuations that fit the atlas, whose
/// x axis is the path `x_path`.
pub fn draw_on_atlas(chart: &mut Chart, run: &RunData, x_path: &str) -> anyhow::Result<()> {
    for o in run.over.iter().filter(|o| o.fits_atlas(run)) {
        let Some(curves) = &o.results.curves else { continue };
        // Which of the curve's two parameters goes across.
        let swap = relative(&curves.parameters[0]) != relative(x_path);
        let xy = |v: [f64; 2]| if swap { (v[1], v[0]) } else { (v[0], v[1]) };
        let mut k = 0;
        let pts = &curves.points;
        while k < pts.len() {
            let end = (k..pts.len()).find(|&i| pts[i].curve_id != pts[k].curve_id).unwrap_or(pts.len());
            let line: Vec<(f64, f64)> = pts[k..end].iter().map(|p| xy(p.values)).collect();
            let c = curve_colour(&pts[k].kind);
            chart.draw_series(LineSeries::new(line, c.stroke_width(3))).map_err(de)?;
            k = end;
        }
        for p in &curves.codim2 {
            let at = xy(p.values);
            chart
                .draw_series([EmptyElement::at(at)
                    + Circle::new((0, 0), 6, WHITE.filled())
                    + Circle::new((0, 0), 6, BLACK.stroke_width(2))
                    + Text::new(p.kind.clone(), (9, -16), text(LEGEND_SIZE))])
                .map_err(de)?;
        }
    }
    Ok(())
}

/// The legend of what the continuations add to a figure, if they add anything: to the atlas
/// (`atlas`), or to a line figure, with the special points' markers where it shows `Strobe`.
pub fn legend(run: &RunData, atlas: bool, show: Show) -> Option<LegendGroup> {
    let mut entries = Vec::new();
    for o in &run.over {
        if atlas && o.fits_atlas(run) {
            let mut kinds: Vec<&str> =
                o.results.curves.iter().flat_map(|c| c.points.iter().map(|p| p.kind.as_str())).collect();
            kinds.sort();
            kinds.dedup();
            entries.extend(kinds.into_iter().map(|k| (curve_colour(k), format!("{k} curve"))));
            if o.results.curves.as_ref().is_some_and(|c| !c.codim2.is_empty()) {
                entries.push((WHITE, "○ codimension-two point".to_string()));
            }
        } else if !atlas && o.fits_line(run) {
            entries.push((BRANCH, "continued: stable solid, unstable dashed".to_string()));
            if show == Show::Extremes {
                continue;
            }
            let mut kinds: Vec<&str> = o.results.special.iter().map(|s| s.kind.as_str()).collect();
            kinds.sort();
            kinds.dedup();
            entries.extend(kinds.into_iter().map(|k| (marker(k).1, format!("{} {k}", marker(k).0))));
        }
    }
    // Each entry once, however many continuations share it.
    let mut seen = std::collections::HashSet::new();
    entries.retain(|e| seen.insert(e.1.clone()));
    (!entries.is_empty()).then(|| LegendGroup { heading: Some("--over: continuation".into()), entries })
}

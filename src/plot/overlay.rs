//! `gearbif plot DIR --over CONT_DIR`: a continuation drawn over a sweep's figures (SPEC §11).
//! On the `bifurcation` figure its branches' strobe points, on the `response` figure their
//! `x_max` and `x_min`, both over the same parameter (stable solid, unstable dashed, one pixel
//! wide in [`BRANCH`] so that the sweep's own points stay visible, its special points
//! marked small as in `branches.png`), and on the bifurcation figure the events of the sweep's
//! `reconcile.parquet` that a point explains, as ticks along the top at the explaining
//! parameter; on the `atlas` its curves coloured by kind and its codimension-two points as
//! numbered markers (no two labels overlapping, [`super::labels`]) with a table beside the map.
//! A curve's end at its range's bound is no codimension-two point and is not drawn.

use super::branches::{draw_lines_styled, draw_special_sized, marker, strobe_lines, value_lines};
use super::canvas::{Area, Chart, LegendGroup, de};
use super::data::{RunData, batches};
use super::style::*;
use crate::failure::Failure;
use arrow_array::{Array, Float64Array, StringArray};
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
    /// The ranges it was run over: the continued parameter's and its curves' other one's, by
    /// path below `model.`.
    pub ranges: Vec<(String, [f64; 2])>,
}

impl Overlay {
    /// Reads `dir`, which must be a finished continuation's (else exit 2).
    pub fn open(dir: &Path) -> Result<Overlay, Failure> {
        let c = gearbif_reconcile::Continuation::open(dir).map_err(|e| {
            if e.is_input() { Failure::input(format!("--over {e}")) } else { Failure::Other(e.into()) }
        })?;
        let manifest: serde_json::Value = std::fs::read_to_string(dir.join("manifest.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        let job = &manifest["job"]["continuation"];
        let range = |v: &serde_json::Value| -> Option<[f64; 2]> { Some([v[0].as_f64()?, v[1].as_f64()?]) };
        let ranges =
            [(&job["parameter"], &job["range"]), (&job["curves"]["parameter"], &job["curves"]["range"])]
                .into_iter()
                .filter_map(|(p, r)| Some((relative(p.as_str()?), range(r)?)))
                .collect();
        Ok(Overlay { name: c.name, results: c.results, model: c.model, ranges })
    }

    /// Whether `[a, b]` (the values of `parameters`) lies on a bound of the ranges it was run
    /// over: where a curve stops because its range does, not at a codimension-two point.
    fn on_bound(&self, parameters: &[String; 2], values: [f64; 2]) -> bool {
        on_bound(&self.ranges, parameters, values)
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

/// Whether `values` (of `parameters`) lie on a bound of one of `ranges` (by path below
/// `model.`), to rounding.
fn on_bound(ranges: &[(String, [f64; 2])], parameters: &[String; 2], values: [f64; 2]) -> bool {
    parameters.iter().zip(values).any(|(p, v)| {
        ranges
            .iter()
            .any(|(q, r)| *q == relative(p) && r.iter().any(|&b| (v - b).abs() <= 1e-9 * b.abs().max(1.0)))
    })
}

/// The look of a branch over a sweep's points: one pixel wide, so that they show beside it.
fn thin(_: u32) -> ShapeStyle {
    BRANCH.stroke_width(1)
}

/// Draws the continuations that fit a panel of a line figure (x axis `ax`) at the point `values`,
/// and, on the bifurcation figure (`Strobe`), the sweep's explained events of the panel's start
/// `start` (every start's where the panel shows them all).
pub fn draw_on_line(
    chart: &mut Chart,
    run: &RunData,
    values: &[f64],
    ax: usize,
    show: Show,
    start: Option<(f64, f64)>,
) -> anyhow::Result<()> {
    let mut drawn = false;
    for o in run.over.iter().filter(|o| o.fits_line(run) && o.on_point(run, values, ax)) {
        drawn = true;
        let rows = &o.results.branches;
        match show {
            Show::Strobe => {
                draw_lines_styled(chart, &strobe_lines(rows), thin)?;
                // The range's ends (`end`) say nothing about the sweep: left out.
                let pts: Vec<(f64, f64, &str)> = o
                    .results
                    .special
                    .iter()
                    .filter(|s| s.kind != "end")
                    .flat_map(|s| s.x.iter().map(move |&x| (s.parameter, x, s.kind.as_str())))
                    .collect();
                draw_special_sized(chart, &pts, 3, false)?;
            }
            Show::Extremes => {
                draw_lines_styled(chart, &value_lines(rows, |r| r.x_max), thin)?;
                draw_lines_styled(chart, &value_lines(rows, |r| r.x_min), thin)?;
            }
        }
    }
    if drawn && show == Show::Strobe {
        let path = &run.job.sweep.axes[ax].path;
        let top = chart.y_range().end;
        let events: Vec<Explained> = explained(run)
            .into_iter()
            .filter(|e| relative(&e.parameter) == relative(path))
            .filter(|e| start.is_none_or(|(x0, v0)| e.start == Some((x0, v0))))
            .collect();
        chart
            .draw_series(events.iter().map(|e| {
                let c = marker(if e.kind == "attractor-grazing" { "grazing" } else { &e.kind }).1;
                EmptyElement::at((e.value, top)) + Polygon::new(vec![(-4, 0), (4, 0), (0, 8)], c.filled())
            }))
            .map_err(de)?;
    }
    Ok(())
}

/// An event of the sweep's `reconcile.parquet` that a point explains.
struct Explained {
    parameter: String,
    /// The special point's (or the crossing's) parameter.
    value: f64,
    kind: String,
    start: Option<(f64, f64)>,
}

/// The explained events of the sweep's `reconcile.parquet`, if it has one (none if it cannot be
/// read: the marks are an aid, not the figure).
fn explained(run: &RunData) -> Vec<Explained> {
    let path = run.dir.join("reconcile.parquet");
    let mut out = Vec::new();
    let Ok(reader) = batches(&path, None) else { return out };
    for batch in reader.flatten() {
        let s =
            |n: &str| batch.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<StringArray>().cloned());
        let f = |n: &str| {
            batch.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<Float64Array>().cloned())
        };
        let (Some(event), Some(param), Some(by), Some(at)) =
            (s("event"), s("parameter"), s("explained_by"), f("special_point_value"))
        else {
            continue;
        };
        let (x0, v0) = (f("x0"), f("v0"));
        let get =
            |a: &Option<Float64Array>, i: usize| a.as_ref().filter(|a| a.is_valid(i)).map(|a| a.value(i));
        for i in 0..batch.num_rows() {
            if event.value(i) == "branch-stretch" || event.value(i).starts_with("cell-") || !at.is_valid(i) {
                continue;
            }
            out.push(Explained {
                parameter: param.value(i).to_string(),
                value: at.value(i),
                kind: by.value(i).to_string(),
                start: get(&x0, i).zip(get(&v0, i)),
            });
        }
    }
    out
}

/// A codimension-two point drawn on the atlas: its number, kind and place (x across).
pub struct Numbered {
    pub number: usize,
    pub kind: String,
    pub at: (f64, f64),
}

/// The codimension-two points of the continuations that fit the atlas and lie inside its
/// ranges, numbered in order: every kind but `end` at a bound of the curves' ranges (the curve
/// stops there because its range does), each once where two curves meet at it. An `end`
/// elsewhere (a curve stopped on a failure) is listed too.
pub fn numbered(
    run: &RunData,
    x_path: &str,
    xr: &std::ops::Range<f64>,
    yr: &std::ops::Range<f64>,
) -> Vec<Numbered> {
    let mut out = Vec::new();
    for o in run.over.iter().filter(|o| o.fits_atlas(run)) {
        let Some(curves) = &o.results.curves else { continue };
        let swap = relative(&curves.parameters[0]) != relative(x_path);
        for p in &curves.codim2 {
            if p.kind == "end" && o.on_bound(&curves.parameters, p.values) {
                continue;
            }
            let at = if swap { (p.values[1], p.values[0]) } else { (p.values[0], p.values[1]) };
            // One point met from two curves (located to 1e-6) is one point.
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(1.0);
            let again =
                out.iter().any(|n: &Numbered| n.kind == p.kind && close(n.at.0, at.0) && close(n.at.1, at.1));
            if !again && xr.contains(&at.0) && yr.contains(&at.1) {
                out.push(Numbered { number: out.len() + 1, kind: p.kind.clone(), at });
            }
        }
    }
    out
}

/// Draws the curves of the continuations that fit the atlas (x axis the path `x_path`) and the
/// codimension-two points `points` ([`numbered`]) as numbered markers.
pub fn draw_on_atlas(
    chart: &mut Chart,
    run: &RunData,
    x_path: &str,
    points: &[Numbered],
) -> anyhow::Result<()> {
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
    }
    const R: i32 = 5;
    let style = text(LABEL_SIZE);
    let area = chart.plotting_area();
    let anchors: Vec<(i32, i32)> = points.iter().map(|p| chart.backend_coord(&p.at)).collect();
    let sizes: Vec<(i32, i32)> = points
        .iter()
        .map(|p| {
            let (w, h) = area.estimate_text_size(&p.number.to_string(), &style).unwrap_or((8, 13));
            (w as i32 + 2, h as i32 + 2)
        })
        .collect();
    let (xs, ys) = area.get_pixel_range();
    let boxes =
        super::labels::place(&anchors, &sizes, R, (xs.start, ys.start, xs.end - xs.start, ys.end - ys.start));
    for ((p, &(ax, ay)), b) in points.iter().zip(&anchors).zip(&boxes) {
        let (dx, dy) = (b.0 - ax, b.1 - ay);
        // A leader from the marker to a label set away from it.
        let centre = (dx + b.2 / 2, dy + b.3 / 2);
        let far = centre.0.abs().max(centre.1.abs()) > 3 * R;
        let leader = PathElement::new(vec![(0, 0), if far { centre } else { (0, 0) }], BLACK.stroke_width(1));
        chart
            .draw_series([EmptyElement::at(p.at)
                + leader
                + Rectangle::new([(dx, dy), (dx + b.2, dy + b.3)], WHITE.mix(0.85).filled())
                + Text::new(p.number.to_string(), (dx + 1, dy + 1), style.clone())
                + Circle::new((0, 0), R, WHITE.filled())
                + Circle::new((0, 0), R, BLACK.stroke_width(2))])
            .map_err(de)?;
    }
    Ok(())
}

/// The table of the numbered codimension-two points as a group of the legend (a narrow figure).
pub fn table_group(points: &[Numbered], x_name: &str, y_name: &str) -> LegendGroup {
    LegendGroup {
        heading: Some(format!("codimension-two points: kind, {x_name}, {y_name}")),
        entries: points
            .iter()
            .map(|p| (WHITE, format!("{}  {}  {:.4}, {:.4}", p.number, p.kind, p.at.0, p.at.1)))
            .collect(),
    }
}

/// The table of the numbered codimension-two points, beside the map: number, kind, and the
/// point's two parameters (x across, y up).
pub fn draw_table(area: &Area, points: &[Numbered], x_name: &str, y_name: &str) -> anyhow::Result<()> {
    let size = LEGEND_SIZE.min(14);
    let row = size as i32 + 6;
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new("codimension-two points", (6, 12), text(LEGEND_SIZE))).map_err(de)?;
    let cols = [6, 34, 34 + (w as i32 - 40) * 11 / 20, 34 + (w as i32 - 40) * 31 / 40];
    let mut y = 12 + row + 4;
    for (c, head) in cols.iter().zip(["", "kind", x_name, y_name]) {
        area.draw(&Text::new(head.to_string(), (*c, y), text(size))).map_err(de)?;
    }
    y += row;
    for (i, p) in points.iter().enumerate() {
        if y > h as i32 - row {
            let more = points.len() - i;
            area.draw(&Text::new(format!("… {more} more"), (6, y), text(size))).map_err(de)?;
            break;
        }
        let cells =
            [p.number.to_string(), p.kind.clone(), format!("{:.4}", p.at.0), format!("{:.4}", p.at.1)];
        for (k, (c, s)) in cols.iter().zip(cells).enumerate() {
            // The kind's column is the widest: its text is fitted to it.
            let width = cols.get(k + 1).map_or(w as i32 - c, |n| n - c - 4).max(8) as u32;
            let (line, style) = super::canvas::fit(area, &s, size, width);
            area.draw(&Text::new(line, (*c, y), style)).map_err(de)?;
        }
        y += row;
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
                entries.push((WHITE, "○ n: codimension-two point n (table)".to_string()));
            }
        } else if !atlas && o.fits_line(run) {
            entries.push((BRANCH, "continued: stable solid, unstable dashed".to_string()));
            if show == Show::Extremes {
                continue;
            }
            if !explained(run).is_empty() {
                entries.push((BLACK, "▼ along the top: an event explained there".to_string()));
            }
            let mut kinds: Vec<&str> =
                o.results.special.iter().map(|s| s.kind.as_str()).filter(|k| *k != "end").collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curves_end_at_its_range_is_on_a_bound_and_one_inside_is_not() {
        let ranges = vec![("omega".to_string(), [1.0, 2.5]), ("b1".to_string(), [1.0, 6.0])];
        let params = ["model.omega".to_string(), "model.B1".to_string()];
        assert!(on_bound(&ranges, &params, [1.7, 6.0]), "B1 at its range's top");
        assert!(on_bound(&ranges, &params, [2.5, 3.0]), "ω at its range's top");
        assert!(!on_bound(&ranges, &params, [1.7049, 5.099]), "a curve stopped inside both ranges");
        assert!(!on_bound(&[], &params, [1.0, 1.0]), "no ranges known: nothing is left out");
    }
}

//! The frame every figure is drawn in: the title, panels, charts, the legend strip, scatter
//! points sized to their number, and the captions that name a panel's start and sweep point.

use super::data::RunData;
use super::style::*;
use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::{BTreeSet, HashMap};
use std::ops::Range;
use std::path::Path;

pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Points of one colour.
pub(super) type Points = Vec<(f64, f64)>;

/// Width of the legend strip, in pixels.
const LEGEND_WIDTH: u32 = 270;

pub(super) fn de<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

/// A heading (or none) and coloured entries.
pub(super) struct LegendGroup {
    pub heading: Option<String>,
    pub entries: Vec<(RGBColor, String)>,
}

/// Draws a figure into `path`: a white page, the title, then `body` on the area below it.
pub(super) fn figure(
    run: &RunData,
    path: &Path,
    title: &str,
    body: impl FnOnce(&Area) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (w, h) = (run.job.plot.width, run.job.plot.height);
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        let (line, style) = fit(&root, title, TITLE_SIZE, w.saturating_sub(16));
        let (tw, _) = root.estimate_text_size(&line, &style).map_err(de)?;
        root.draw(&Text::new(line, ((w.saturating_sub(tw) / 2) as i32, 8), style)).map_err(de)?;
        let (_, area) = root.split_vertically(TITLE_SIZE + 18);
        body(&area)?;
        root.present().map_err(de)?;
    }
    write_png(path, w, h, &buf)
}

/// `line` in the largest font size from `size` down to 9 that fits `width` pixels, cut short
/// with '…' if even that does not.
pub(super) fn fit(area: &Area, line: &str, size: u32, width: u32) -> (String, TextStyle<'static>) {
    let fits = |l: &str, s: u32| area.estimate_text_size(l, &text(s)).is_ok_and(|(w, _)| w <= width);
    for s in (9..=size).rev() {
        if fits(line, s) {
            return (line.to_string(), text(s));
        }
    }
    let mut chars: Vec<char> = line.chars().collect();
    while chars.len() > 1 {
        chars.pop();
        let cut: String = chars.iter().collect::<String>() + "…";
        if fits(&cut, 9) {
            return (cut, text(9));
        }
    }
    (line.to_string(), text(9))
}

/// Splits off the legend strip on the right and draws the legend into it.
pub(super) fn with_legend<'a>(area: &Area<'a>, groups: &[LegendGroup]) -> anyhow::Result<Area<'a>> {
    if groups.iter().all(|g| g.entries.is_empty()) {
        return Ok(area.clone());
    }
    let (w, _) = area.dim_in_pixel();
    let legend_w = LEGEND_WIDTH.min(w / 3);
    let (plots, legend) = area.split_horizontally(w - legend_w);
    let (lw, lh) = legend.dim_in_pixel();
    let row = LEGEND_SIZE as i32 + 8;
    let mut y = 12;
    let bottom = lh as i32 - row;
    'groups: for g in groups {
        if let Some(h) = &g.heading {
            if y > bottom {
                break;
            }
            let (line, style) = fit(&legend, h, LEGEND_SIZE, lw.saturating_sub(8));
            legend.draw(&Text::new(line, (6, y), style)).map_err(de)?;
            y += row;
        }
        for (i, (c, label)) in g.entries.iter().enumerate() {
            if y > bottom {
                let more = g.entries.len() - i;
                legend.draw(&Text::new(format!("… {more} more"), (6, y), text(LEGEND_SIZE))).map_err(de)?;
                break 'groups;
            }
            let s = LEGEND_SIZE as i32;
            legend.draw(&Rectangle::new([(12, y + 2), (12 + s - 2, y + s)], c.filled())).map_err(de)?;
            let (line, style) = fit(&legend, label, LEGEND_SIZE, lw.saturating_sub(22 + s as u32));
            legend.draw(&Text::new(line, (18 + s, y), style)).map_err(de)?;
            y += row;
        }
        y += row / 2;
    }
    Ok(plots)
}

/// The panel areas for `n` panels.
pub(super) fn panels<'a>(area: &Area<'a>, n: usize) -> Vec<Area<'a>> {
    let (rows, cols) = grid(n);
    area.split_evenly((rows, cols)).into_iter().take(n).collect()
}

/// Axes, labels and mesh of one panel.
pub(super) fn chart<'a, 'b>(
    area: &'b Area<'a>,
    caption: &str,
    x: Range<f64>,
    y: Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> anyhow::Result<
    ChartContext<
        'b,
        BitMapBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
> {
    let (cw, _) = area.dim_in_pixel();
    let (caption, style) = fit(area, caption, CAPTION_SIZE, cw.saturating_sub(12));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, style)
        .margin(6)
        .margin_right(18)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)
        .map_err(de)?;
    let fmt = |v: &f64| num(*v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(text(LABEL_SIZE))
        .axis_desc_style(text(DESC_SIZE))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(218, 218, 218))
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// Marker radius for a panel of `n` points: a pixel when dense, a dot when sparse.
pub(super) fn radius(n: usize) -> i32 {
    match n {
        0..=400 => 3,
        401..=5_000 => 2,
        5_001..=60_000 => 1,
        _ => 0,
    }
}

/// A chart of two f64 axes on a bitmap.
pub(super) type Chart<'b, 'a> = ChartContext<
    'b,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One scatter panel, each colour a series.
pub(super) fn scatter(
    area: &Area,
    caption: &str,
    x: Range<f64>,
    y: Range<f64>,
    descs: (&str, &str),
    series: &[(RGBColor, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    scatter_over(area, caption, x, y, descs, series, |_| Ok(()))
}

/// [`scatter`] over what `over` draws first (a continuation's branches: the sweep's own points
/// stay visible where they lie on them).
pub(super) fn scatter_over(
    area: &Area,
    caption: &str,
    x: Range<f64>,
    y: Range<f64>,
    descs: (&str, &str),
    series: &[(RGBColor, Vec<(f64, f64)>)],
    over: impl FnOnce(&mut Chart) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut chart = chart(area, caption, x, y, descs.0, descs.1)?;
    let total: usize = series.iter().map(|s| s.1.len()).sum();
    let (xr, yr) = (chart.x_range(), chart.y_range());
    over(&mut chart)?;
    for (c, pts) in series {
        // A periodic orbit repeats a few points: draw them big enough to see.
        let r = if few_places(pts, &xr, &yr) { 4 } else { radius(total) };
        if r == 0 {
            chart.draw_series(pts.iter().map(|&p| Pixel::new(p, *c))).map_err(de)?;
        } else {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, r, c.filled()))).map_err(de)?;
        }
    }
    if total == 0 {
        no_points(area)?;
    }
    Ok(())
}

/// Whether `pts` fall on at most a few dozen places of a fine grid over the ranges.
pub(super) fn few_places(pts: &[(f64, f64)], x: &Range<f64>, y: &Range<f64>) -> bool {
    const CELLS: f64 = 500.0;
    let cell = |v: f64, r: &Range<f64>| ((v - r.start) / (r.end - r.start) * CELLS) as i64;
    let mut places = std::collections::HashSet::new();
    for &(px, py) in pts {
        places.insert((cell(px, x), cell(py, y)));
        if places.len() > 48 {
            return false;
        }
    }
    !pts.is_empty()
}

pub(super) fn no_points(area: &Area) -> anyhow::Result<()> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new("no points", (w as i32 / 2 - 30, h as i32 / 2), text(DESC_SIZE))).map_err(de)
}

/// `"[x₀, v₀] = [-9, 1]"`.
pub(super) fn initial_caption(x0: f64, v0: f64) -> String {
    format!("[x₀, v₀] = [{}, {}]", num(x0), num(v0))
}

/// `"σ_k = 0.1, ω = 1.5"` for the axes at these indices.
pub(super) fn axes_caption(run: &RunData, values: &[f64], which: &[usize]) -> String {
    which
        .iter()
        .map(|&i| format!("{} = {}", symbol(&run.job.sweep.axes[i].path), num(values[i])))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The caption of model point `p`: every axis value, or the job's model without axes.
pub(super) fn point_caption(run: &RunData, p: u64) -> String {
    let values = run.tasks.point_values(p);
    let all: Vec<usize> = (0..values.len()).collect();
    if all.is_empty() { "the job's model".to_string() } else { axes_caption(run, &values, &all) }
}

/// What a title says of panels left out and points thinned.
pub(super) fn notes(shown: usize, total: u64, what: &str, stride: u64) -> String {
    let mut s = String::new();
    if (shown as u64) < total {
        s += &format!(" ({shown} of {total} {what})");
    }
    if stride > 1 {
        s += &format!(" (1 in {stride} strobe points)");
    }
    s
}

pub(super) fn describe_attractor(run: &RunData, id: Option<u32>) -> String {
    let Some(id) = id else { return "no attractor".to_string() };
    match run.attractors.get(&id) {
        Some(a) => {
            let period = a.period.map_or(String::new(), |p| format!(", period {p}"));
            let reference = if a.reference { " (reference)" } else { "" };
            format!("#{id} {}{period}{reference}", a.label)
        }
        None => format!("#{id}"),
    }
}

/// Colours of the attractors of one panel: by rank of id, grey for none.
pub(super) fn attractor_colours(ids: &BTreeSet<Option<u32>>) -> HashMap<Option<u32>, RGBColor> {
    let mut out = HashMap::new();
    let mut rank = 0;
    for id in ids {
        let c = match id {
            None => GREY,
            Some(_) => {
                rank += 1;
                palette(rank - 1)
            }
        };
        out.insert(*id, c);
    }
    out
}

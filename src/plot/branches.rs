//! `figures/branches.png` of a `gearbif continue` directory: the continued branches over the
//! parameter, stable solid and unstable dashed, with their special points marked. The upper
//! panel shows the orbits' strobe points `x` (comparable with a sweep's bifurcation diagram),
//! the lower one `x_max` and `x_min` over the whole orbit, with the backlash edges.

use super::canvas::{Area, chart, de};
use super::style::*;
use anyhow::{Context, anyhow};
use gearbif_store::{BranchPoint, ContinuationResults};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const WIDTH: u32 = 1400;
const HEIGHT: u32 = 1000;
const LEGEND: u32 = 300;

/// Lines of one stability: `(stable, branch, points)`.
pub(super) type Lines = Vec<(bool, u32, Vec<(f64, f64)>)>;

/// The cyclic shift of `b` that best matches `a` (the `x` lists start at the largest `x`,
/// which may change from one point to the next).
fn best_shift(a: &[f64], b: &[f64]) -> usize {
    let p = a.len().min(b.len()).max(1);
    (0..p)
        .min_by(|&s, &t| {
            let cost = |s: usize| (0..p).map(|i| (a[i] - b[(i + s) % p]).abs()).sum::<f64>();
            cost(s).total_cmp(&cost(t))
        })
        .unwrap_or(0)
}

/// Polylines through each strobe component of each branch, cut where the stability changes.
pub(super) fn strobe_lines(rows: &[BranchPoint]) -> Lines {
    let mut lines: Lines = Vec::new();
    let mut k = 0;
    while k < rows.len() {
        let b = rows[k].branch_id;
        let end = rows[k..].iter().position(|r| r.branch_id != b).map_or(rows.len(), |e| k + e);
        let p = rows[k].x.len();
        let mut perm: Vec<usize> = (0..p).collect();
        let mut open: Vec<usize> = Vec::new();
        for i in k..end {
            let r = &rows[i];
            if i > k {
                let s = best_shift(&rows[i - 1].x, &r.x);
                perm.iter_mut().for_each(|q| *q = (*q + s) % p);
            }
            let changed = i > k && rows[i - 1].stable != r.stable;
            if i == k || changed || r.x.len() != p {
                let mut fresh = Vec::new();
                for (j, &q) in perm.iter().enumerate() {
                    let mut pts = Vec::new();
                    if changed {
                        pts.push(*lines[open[j]].2.last().expect("open lines have points"));
                    }
                    pts.push((r.parameter, r.x[q]));
                    lines.push((r.stable, b, pts));
                    fresh.push(lines.len() - 1);
                }
                open = fresh;
            } else {
                for (j, &q) in perm.iter().enumerate() {
                    lines[open[j]].2.push((r.parameter, r.x[q]));
                }
            }
        }
        k = end;
    }
    lines
}

/// Polylines of `value(row)` per branch, cut where the stability changes.
pub(super) fn value_lines(rows: &[BranchPoint], value: impl Fn(&BranchPoint) -> f64) -> Lines {
    let mut lines: Lines = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let pt = (r.parameter, value(r));
        let continues = i > 0 && rows[i - 1].branch_id == r.branch_id;
        if continues && rows[i - 1].stable == r.stable {
            lines.last_mut().expect("a line is open").2.push(pt);
        } else {
            let mut pts = Vec::new();
            if continues {
                pts.push(*lines.last().expect("a line is open").2.last().expect("has points"));
            }
            pts.push(pt);
            lines.push((r.stable, r.branch_id, pts));
        }
    }
    lines
}

/// The marker of a special point's kind.
pub(super) fn marker(kind: &str) -> (&'static str, RGBColor) {
    match kind {
        "fold" => ("▲", RGBColor(0, 0, 0)),
        "period-doubling" => ("■", RGBColor(214, 39, 40)),
        "grazing" => ("●", RGBColor(44, 160, 44)),
        _ => ("✕", RGBColor(90, 90, 90)),
    }
}

pub(super) fn draw_special<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    pts: &[(f64, f64, &str)],
) -> anyhow::Result<()> {
    draw_special_sized(chart, pts, 5, true)
}

/// [`draw_special`] with markers of half-size `r` pixels, filled or (over a sweep's points,
/// which must stay visible) outlined.
pub(super) fn draw_special_sized<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    pts: &[(f64, f64, &str)],
    r: i32,
    filled: bool,
) -> anyhow::Result<()> {
    let of = |kind: &'static str| pts.iter().filter(move |p| p.2 == kind).map(|&(l, x, _)| (l, x));
    let style = |kind| {
        let c = marker(kind).1;
        if filled { c.filled() } else { c.stroke_width(1) }
    };
    if filled {
        chart.draw_series(of("fold").map(|c| TriangleMarker::new(c, r + 2, style("fold")))).map_err(de)?;
    } else {
        // A triangle's outline (plotters' marker is always filled).
        let (t, b) = (-(r + 2), r + 1);
        let outline = vec![(0, t), (r + 2, b), (-(r + 2), b), (0, t)];
        chart
            .draw_series(
                of("fold").map(|c| EmptyElement::at(c) + PathElement::new(outline.clone(), style("fold"))),
            )
            .map_err(de)?;
    }
    chart
        .draw_series(
            of("period-doubling")
                .map(|c| EmptyElement::at(c) + Rectangle::new([(-r, -r), (r, r)], style("period-doubling"))),
        )
        .map_err(de)?;
    chart.draw_series(of("grazing").map(|c| Circle::new(c, r, style("grazing")))).map_err(de)?;
    chart
        .draw_series(of("end").map(|c| Cross::new(c, r + 1, marker("end").1.stroke_width(2))))
        .map_err(de)?;
    Ok(())
}

/// Draws `lines`, each in `colour(branch)`: stable solid, unstable dashed.
pub(super) fn draw_lines<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    lines: &Lines,
    colour: impl Fn(u32) -> RGBColor,
) -> anyhow::Result<()> {
    draw_lines_styled(chart, lines, |b| colour(b).stroke_width(2))
}

/// [`draw_lines`] in the style `style(branch)` gives (thin and translucent over a sweep).
pub(super) fn draw_lines_styled<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    lines: &Lines,
    style: impl Fn(u32) -> ShapeStyle,
) -> anyhow::Result<()> {
    for (stable, branch, pts) in lines {
        let style = style(*branch);
        if *stable {
            chart.draw_series(LineSeries::new(pts.iter().copied(), style)).map_err(de)?;
        } else {
            chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 7, 5, style)).map_err(de)?;
        }
    }
    Ok(())
}

/// Whether `dir` holds the output of `gearbif continue` (its manifest says so).
pub fn is_continuation(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|m| m["kind"] == "continuation")
}

/// Draws `dir/figures/branches.png` from the continuation's tables; returns its path.
pub fn draw(dir: &Path) -> anyhow::Result<PathBuf> {
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("manifest.json")).with_context(|| format!("{}", dir.display()))?,
    )?;
    let job = &manifest["job"];
    let parameter =
        job["continuation"]["parameter"].as_str().ok_or_else(|| anyhow!("manifest without a parameter"))?;
    let eta = job["model"]["eta"].as_f64().unwrap_or(10.0);
    let results = ContinuationResults::open(dir)?;
    if results.parameter != parameter {
        return Err(anyhow!("{}: the tables' parameter is not the manifest's {parameter}", dir.display()));
    }
    let (rows, special) = (&results.branches, &results.special);
    let periods: Vec<(u32, usize)> = {
        let mut v: Vec<(u32, usize)> = rows.iter().map(|r| (r.branch_id, r.x.len())).collect();
        v.dedup_by_key(|e| e.0);
        v
    };
    register_fonts();
    let out = dir.join("figures");
    std::fs::create_dir_all(&out).with_context(|| format!("{}", out.display()))?;
    let path = out.join("branches.png");
    let mut buf = vec![255u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        let title = format!(
            "{}: periodic orbits continued in {}",
            job["name"].as_str().unwrap_or(""),
            symbol(parameter)
        );
        root.draw(&Text::new(title, (12, 8), text(TITLE_SIZE))).map_err(de)?;
        let (_, body) = root.split_vertically(TITLE_SIZE + 18);
        let (panels, legend) = body.split_horizontally(WIDTH - LEGEND);
        let (top, bottom) = panels.split_vertically((HEIGHT - TITLE_SIZE - 18) / 2);
        let lam = padded_extent(rows.iter().map(|r| r.parameter));
        let strobe_y = padded_extent(rows.iter().flat_map(|r| r.x.iter().copied()));
        let mut c = chart(
            &top,
            "strobe points of the orbit",
            lam.clone(),
            strobe_y,
            &symbol(parameter),
            "x at τ = 2πn",
        )?;
        draw_lines(&mut c, &strobe_lines(rows), |b| palette(b as usize))?;
        let pts: Vec<(f64, f64, &str)> = special
            .iter()
            .flat_map(|s| s.x.iter().map(move |&x| (s.parameter, x, s.kind.as_str())))
            .collect();
        draw_special(&mut c, &pts)?;
        let ext_y = padded_extent(rows.iter().flat_map(|r| [r.x_min, r.x_max]).chain([0.0, -eta]));
        let mut c = chart(
            &bottom,
            "x_max and x_min over the orbit; grey: the backlash edges x = 0, x = -η",
            lam.clone(),
            ext_y,
            &symbol(parameter),
            "x",
        )?;
        for edge in [0.0, -eta] {
            c.draw_series(LineSeries::new([(lam.start, edge), (lam.end, edge)], GREY.stroke_width(1)))
                .map_err(de)?;
        }
        draw_lines(&mut c, &value_lines(rows, |r| r.x_max), |b| palette(b as usize))?;
        draw_lines(&mut c, &value_lines(rows, |r| r.x_min), |b| palette(b as usize))?;
        draw_legend(&legend, &periods)?;
        root.present().map_err(de)?;
    }
    write_png(&path, WIDTH, HEIGHT, &buf)?;
    Ok(path)
}

fn padded_extent(values: impl IntoIterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = extent(values).unwrap_or((-1.0, 1.0));
    padded(lo, hi, 0.05)
}

fn draw_legend(area: &Area, periods: &[(u32, usize)]) -> anyhow::Result<()> {
    let mut y = 40;
    let line =
        |area: &Area, y: i32, s: String| area.draw(&Text::new(s, (40, y - 8), text(LEGEND_SIZE))).map_err(de);
    for &(b, p) in periods.iter().take(20) {
        let c = palette(b as usize);
        area.draw(&PathElement::new([(4, y), (32, y)], c.stroke_width(3))).map_err(de)?;
        line(area, y, format!("branch {b}, period {p}"))?;
        y += 24;
    }
    y += 12;
    area.draw(&PathElement::new([(4, y), (32, y)], BLACK.stroke_width(2))).map_err(de)?;
    line(area, y, "stable".into())?;
    y += 24;
    area.draw(&plotters::element::DashedPathElement::new([(4, y), (32, y)], 7, 5, BLACK.stroke_width(2)))
        .map_err(de)?;
    line(area, y, "unstable".into())?;
    y += 36;
    for kind in ["fold", "period-doubling", "grazing", "end"] {
        let (glyph, c) = marker(kind);
        area.draw(&Text::new(glyph, (12, y - 9), text(LEGEND_SIZE).color(&c))).map_err(de)?;
        line(area, y, kind.into())?;
        y += 24;
    }
    Ok(())
}

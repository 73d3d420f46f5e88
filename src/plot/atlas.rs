//! The regime map of a sweep over two model parameters (SPEC §11, `[plot] figures = ["atlas"]`):
//! the parameter plane with one cell per sweep point, coloured by `[plot] colour_by`.
//!
//! A cell gathers every task of its sweep point: all initial conditions, realizations and, in a
//! follow job, both directions. What it shows:
//! - `regime`, `label`, `period`: the value most of the cell's tasks have (ties go to the value
//!   first in the legend); a dot in the middle marks a cell whose tasks do not all agree;
//! - `attractors`: how many distinct attractors the cell's resolved tasks sit on;
//! - `lyapunov_max`, `x_rms`: the mean over the cell's tasks that have the value.
//!
//! Whatever the colour, a cell whose resolved tasks sit on two or more different attractors
//! (up and down chains of one start that part, or two starts that end apart) is hatched: there
//! the history decides the response.

use super::canvas::*;
use super::data::{RunData, TaskResult};
use super::overlay;
use super::style::*;
use anyhow::anyhow;
use gearbif_sweep::ColourBy;
use plotters::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Width of the table of codimension-two points beside the map, in pixels.
const TABLE_WIDTH: u32 = 330;

/// What a cell is coloured by: a category (with its legend rank) or a number.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum CellValue {
    Category(String),
    Number(f64),
    Missing,
}

/// One sweep point of the plane, aggregated over its tasks.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Cell {
    pub value: CellValue,
    /// The tasks do not all share the category drawn.
    pub mixed: bool,
    /// Distinct attractors among the cell's resolved tasks.
    pub attractors: usize,
}

/// The category of one task for a categorical `colour_by`.
fn category(by: ColourBy, t: &TaskResult) -> Option<String> {
    match by {
        ColourBy::Label => Some(t.label.to_string()),
        ColourBy::Regime => Some(t.regime.as_deref().unwrap_or("unmeasured").to_string()),
        ColourBy::Period => Some(match (&*t.label, t.period) {
            ("periodic", Some(p)) => format!("period {p}"),
            (l, _) => l.to_string(),
        }),
        _ => None,
    }
}

/// Where a category goes in the legend (and how ties are broken).
fn rank(by: ColourBy, c: &str) -> (usize, u32, String) {
    let fixed = |list: &[&str]| list.iter().position(|&l| l == c).unwrap_or(list.len());
    match by {
        ColourBy::Regime => (fixed(&REGIMES), 0, c.into()),
        ColourBy::Label => (fixed(&LABELS), 0, c.into()),
        _ => match c.strip_prefix("period ").and_then(|p| p.parse::<u32>().ok()) {
            Some(p) => (0, p, String::new()),
            None => (1 + fixed(&LABELS), 0, c.into()),
        },
    }
}

/// Aggregates the tasks of one cell (SPEC §11). `tasks` are the cell's task results.
pub(super) fn cell(by: ColourBy, tasks: &[&TaskResult]) -> Cell {
    let attractors = tasks
        .iter()
        .filter(|t| &*t.label != "unresolved")
        .filter_map(|t| t.attractor_id)
        .collect::<BTreeSet<_>>()
        .len();
    let mean = |f: fn(&TaskResult) -> Option<f64>| {
        let v: Vec<f64> = tasks.iter().filter_map(|t| f(t)).filter(|v| v.is_finite()).collect();
        if v.is_empty() {
            CellValue::Missing
        } else {
            CellValue::Number(v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    let (value, mixed) = match by {
        ColourBy::Attractors => (CellValue::Number(attractors as f64), false),
        ColourBy::LyapunovMax => (mean(|t| t.lyapunov_max), false),
        ColourBy::XRms => (mean(|t| t.x_rms), false),
        _ => {
            let mut counts: BTreeMap<(usize, u32, String), (String, usize)> = BTreeMap::new();
            for t in tasks {
                let c = category(by, t).unwrap_or_default();
                counts.entry(rank(by, &c)).or_insert((c, 0)).1 += 1;
            }
            // The most common; the first in legend order among equals.
            let best = counts.values().fold(None::<&(String, usize)>, |b, e| match b {
                Some(b) if b.1 >= e.1 => Some(b),
                _ => Some(e),
            });
            match best {
                Some((c, _)) => (CellValue::Category(c.clone()), counts.len() > 1),
                None => (CellValue::Missing, false),
            }
        }
    };
    Cell { value, mixed, attractors }
}

/// Cell edges along an axis of sorted distinct values: halfway between neighbours, and half a
/// neighbour's distance beyond the ends.
fn edges(values: &[f64]) -> Vec<f64> {
    match values.len() {
        0 => Vec::new(),
        1 => vec![values[0] - 0.5, values[0] + 0.5],
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(values[0] - (values[1] - values[0]) / 2.0);
            e.extend(values.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(values[n - 1] + (values[n - 1] - values[n - 2]) / 2.0);
            e
        }
    }
}

/// A diverging map for signed values (blue below zero, red above) and viridis otherwise,
/// at `f ∈ [0, 1]`.
fn ramp(f: f64, diverging: bool) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let stops: &[(f64, [f64; 3])] = if diverging {
        &[(0.0, [33.0, 102.0, 172.0]), (0.5, [247.0, 247.0, 247.0]), (1.0, [178.0, 24.0, 43.0])]
    } else {
        &[
            (0.0, [68.0, 1.0, 84.0]),
            (0.25, [59.0, 82.0, 139.0]),
            (0.5, [33.0, 145.0, 140.0]),
            (0.75, [94.0, 201.0, 98.0]),
            (1.0, [253.0, 231.0, 37.0]),
        ]
    };
    let i = stops.windows(2).position(|w| f <= w[1].0).unwrap_or(stops.len() - 2);
    let ((a, ca), (b, cb)) = (stops[i], stops[i + 1]);
    let t = if b > a { (f - a) / (b - a) } else { 0.0 };
    let c = |k: usize| (ca[k] + t * (cb[k] - ca[k])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The colour of a category of `by`.
fn category_colour(by: ColourBy, c: &str) -> RGBColor {
    match by {
        ColourBy::Regime => regime_colour(c),
        ColourBy::Label => label_colour(c),
        _ => match c.strip_prefix("period ").and_then(|p| p.parse::<usize>().ok()) {
            Some(p) => palette(p.saturating_sub(1)),
            None if c == "chaotic" => RGBColor(40, 40, 40),
            None => label_colour(c),
        },
    }
}

/// What `colour_by` is called in the figure.
fn describe(by: ColourBy) -> &'static str {
    match by {
        ColourBy::Regime => "impact regime",
        ColourBy::Label => "label",
        ColourBy::Period => "period",
        ColourBy::Attractors => "number of attractors",
        ColourBy::LyapunovMax => "λ_max (mean over the cell)",
        ColourBy::XRms => "x_rms (mean over the cell)",
    }
}

/// The plane of the two model axes with more than one value, `[plot] x_axis` across.
pub fn atlas(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let by = plot.colour_by;
    let axes = &job.sweep.axes;
    let swept: Vec<usize> = (0..axes.len()).filter(|&i| axes[i].spec.len() >= 2).collect();
    let [a, b] = swept[..] else {
        return Err(anyhow!("the atlas needs exactly two model axes of more than one value"));
    };
    let (xa, ya) = match plot.x_axis.as_deref() {
        Some(p) if axes[b].path == p => (b, a),
        _ => (a, b),
    };
    // The tasks of each sweep point.
    let mut members: Vec<Vec<&TaskResult>> = vec![Vec::new(); run.tasks.points() as usize];
    for id in 0..run.tasks.len() {
        let t = run.tasks.task(id);
        members[t.point as usize].push(&run.results[id as usize]);
    }
    let mut xs = BTreeSet::new();
    let mut ys = BTreeSet::new();
    let mut cells = Vec::with_capacity(members.len());
    for (p, tasks) in members.iter().enumerate() {
        let v = run.tasks.point_values(p as u64);
        xs.insert(v[xa].to_bits());
        ys.insert(v[ya].to_bits());
        cells.push(((v[xa], v[ya]), cell(by, tasks)));
    }
    let sorted = |s: BTreeSet<u64>| {
        let mut v: Vec<f64> = s.into_iter().map(f64::from_bits).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let (xv, yv) = (sorted(xs), sorted(ys));
    let (xe, ye) = (edges(&xv), edges(&yv));
    let span = |v: &[f64], x: f64| v.partition_point(|&e| e < x);

    // The colour of each value, and the legend.
    let numbers: Vec<f64> = cells
        .iter()
        .filter_map(|(_, c)| match c.value {
            CellValue::Number(n) => Some(n),
            _ => None,
        })
        .collect();
    let diverging = by == ColourBy::LyapunovMax;
    let (lo, hi) = match (extent(numbers.iter().copied()), diverging) {
        (Some((lo, hi)), true) => {
            let m = lo.abs().max(hi.abs()).max(1e-12);
            (-m, m)
        }
        (Some((lo, hi)), false) => (lo, if hi > lo { hi } else { lo + 1.0 }),
        (None, _) => (0.0, 1.0),
    };
    let colour_of = |v: &CellValue| match v {
        CellValue::Category(c) => category_colour(by, c),
        CellValue::Number(n) if by == ColourBy::Attractors && *n == 0.0 => GREY,
        CellValue::Number(n) if by == ColourBy::Attractors => palette(*n as usize - 1),
        CellValue::Number(n) => ramp((n - lo) / (hi - lo), diverging),
        CellValue::Missing => GREY,
    };
    let mut entries: Vec<(RGBColor, String)> = match by {
        ColourBy::Attractors => {
            let counts: BTreeSet<u64> = numbers.iter().map(|&n| n as u64).collect();
            counts
                .into_iter()
                .map(|n| {
                    let what = match n {
                        0 => "no resolved attractor".to_string(),
                        1 => "1 attractor".to_string(),
                        n => format!("{n} attractors"),
                    };
                    (colour_of(&CellValue::Number(n as f64)), what)
                })
                .collect()
        }
        ColourBy::LyapunovMax | ColourBy::XRms => (0..=6)
            .map(|i| {
                let v = lo + (hi - lo) * i as f64 / 6.0;
                (colour_of(&CellValue::Number(v)), num(v))
            })
            .collect(),
        _ => {
            let present: BTreeSet<(usize, u32, String)> = cells
                .iter()
                .filter_map(|(_, c)| match &c.value {
                    CellValue::Category(s) => Some(rank(by, s)),
                    _ => None,
                })
                .collect();
            let names: BTreeMap<(usize, u32, String), String> = cells
                .iter()
                .filter_map(|(_, c)| match &c.value {
                    CellValue::Category(s) => Some((rank(by, s), s.clone())),
                    _ => None,
                })
                .collect();
            let name =
                |s: &str| if by == ColourBy::Regime { regime_name(s).to_string() } else { s.to_string() };
            present.iter().map(|r| (category_colour(by, &names[r]), name(&names[r]))).collect()
        }
    };
    if cells.iter().any(|(_, c)| c.value == CellValue::Missing) {
        entries.push((GREY, "not measured".into()));
    }
    let mut marks = Vec::new();
    if cells.iter().any(|(_, c)| c.mixed) {
        marks.push((BLACK, "dot: the cell's tasks differ".to_string()));
    }
    let coexist = cells.iter().filter(|(_, c)| c.attractors >= 2).count();
    if coexist > 0 {
        marks.push((BLACK, format!("hatched: ≥ 2 attractors coexist ({coexist} cells)")));
    }
    let mut legend = vec![LegendGroup { heading: Some(describe(by).to_string()), entries }];
    if !marks.is_empty() {
        legend.push(LegendGroup { heading: Some("marks".into()), entries: marks });
    }
    legend.extend(overlay::legend(run, true, overlay::Show::Strobe));
    let per = run.tasks.tasks_per_point();
    let title = format!(
        "{}: {} over ({}, {}), {per} task{} per cell",
        job.name,
        describe(by),
        symbol(&axes[xa].path),
        symbol(&axes[ya].path),
        if per == 1 { "" } else { "s" }
    );
    let (xr, yr) = (xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1]);
    let points = overlay::numbered(run, &axes[xa].path, &xr, &yr);
    // The codimension-two points' table beside the map: a strip of its own on a wide figure,
    // else a group of the legend's (a narrow map would be hidden by the strip).
    let strip = !points.is_empty() && plot.width >= 2 * TABLE_WIDTH + 400;
    let (x_name, y_name) = (symbol(&axes[xa].path), symbol(&axes[ya].path));
    if !points.is_empty() && !strip {
        legend.push(overlay::table_group(&points, &x_name, &y_name));
    }
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        let plots = if !strip {
            plots
        } else {
            let (w, _) = plots.dim_in_pixel();
            let (map, table) = plots.split_horizontally(w - TABLE_WIDTH.min(w / 3));
            overlay::draw_table(&table, &points, &x_name, &y_name)?;
            map
        };
        let caption = format!("{} × {} sweep points", xv.len(), yv.len());
        let mut chart = chart(
            &plots,
            &caption,
            xr.clone(),
            yr.clone(),
            &symbol(&axes[xa].path),
            &symbol(&axes[ya].path),
        )?;
        let rect = |(x, y): (f64, f64)| {
            let (i, j) = (span(&xv, x), span(&yv, y));
            ((xe[i], ye[j]), (xe[i + 1], ye[j + 1]))
        };
        chart
            .draw_series(cells.iter().map(|&(xy, ref c)| {
                let (p, q) = rect(xy);
                Rectangle::new([p, q], colour_of(&c.value).filled())
            }))
            .map_err(de)?;
        // Hatching: two diagonals of the cell's lower-left to upper-right.
        let hatch = cells.iter().filter(|(_, c)| c.attractors >= 2).flat_map(|&(xy, _)| {
            let ((x0, y0), (x1, y1)) = rect(xy);
            let (mx, my) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
            [
                PathElement::new(vec![(x0, y0), (x1, y1)], BLACK.stroke_width(1)),
                PathElement::new(vec![(x0, my), (mx, y1)], BLACK.stroke_width(1)),
                PathElement::new(vec![(mx, y0), (x1, my)], BLACK.stroke_width(1)),
            ]
        });
        chart.draw_series(hatch).map_err(de)?;
        chart
            .draw_series(
                cells.iter().filter(|(_, c)| c.mixed).map(|&(xy, _)| Circle::new(xy, 2, BLACK.filled())),
            )
            .map_err(de)?;
        overlay::draw_on_atlas(&mut chart, run, &axes[xa].path, &points)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(label: &str, period: Option<u32>, attractor: Option<u32>, regime: &str) -> TaskResult {
        TaskResult {
            label: label.into(),
            period,
            attractor_id: attractor,
            regime: Some(regime.into()),
            ..Default::default()
        }
    }

    #[test]
    fn a_cell_takes_the_common_value_and_counts_its_attractors() {
        let p3 = task("periodic", Some(3), Some(1), "double-sided");
        let chaos = task("chaotic", None, Some(2), "double-sided");
        let p1 = task("periodic", Some(1), Some(0), "single-sided");
        let lost = task("unresolved", None, None, "double-sided");
        // Two starts that part: two attractors, one regime, two labels.
        let c = cell(ColourBy::Regime, &[&p3, &chaos]);
        assert_eq!((c.value, c.mixed, c.attractors), (CellValue::Category("double-sided".into()), false, 2));
        let c = cell(ColourBy::Label, &[&p3, &chaos]);
        // A tie goes to the label first in the legend.
        assert_eq!((c.value, c.mixed), (CellValue::Category("periodic".into()), true));
        let c = cell(ColourBy::Period, &[&p1, &p3, &p3]);
        assert_eq!((c.value, c.mixed, c.attractors), (CellValue::Category("period 3".into()), true, 2));
        // An unresolved run is on no attractor: it neither adds one nor counts as coexistence.
        let c = cell(ColourBy::Attractors, &[&p1, &lost, &p1]);
        assert_eq!((c.value, c.attractors), (CellValue::Number(1.0), 1));
        assert_eq!(cell(ColourBy::Attractors, &[&lost]).value, CellValue::Number(0.0));
    }

    #[test]
    fn numbers_are_averaged_over_the_tasks_that_have_them() {
        let mut a = task("chaotic", None, Some(1), "double-sided");
        a.lyapunov_max = Some(0.1);
        a.x_rms = Some(2.0);
        let mut b = a.clone();
        b.lyapunov_max = None;
        b.x_rms = Some(4.0);
        assert_eq!(cell(ColourBy::LyapunovMax, &[&a, &b]).value, CellValue::Number(0.1));
        assert_eq!(cell(ColourBy::XRms, &[&a, &b]).value, CellValue::Number(3.0));
        assert_eq!(cell(ColourBy::LyapunovMax, &[&b]).value, CellValue::Missing);
    }

    #[test]
    fn cells_meet_halfway_between_sweep_values() {
        assert_eq!(edges(&[1.0, 2.0, 4.0]), [0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[2.0]), [1.5, 2.5]);
        assert_eq!(ramp(0.5, true), RGBColor(247, 247, 247));
        assert_eq!(ramp(0.0, false), RGBColor(68, 1, 84));
        assert_eq!(ramp(1.0, false), RGBColor(253, 231, 37));
    }
}

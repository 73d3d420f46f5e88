//! The frequency-response figure: what a gear-rattle study plots against speed. For every task,
//! its RMS displacement `x_rms` (a dot) and the range `[x_min, x_max]` the continuous trajectory
//! covers (a bar), against the `x_axis` parameter, coloured by the impact regime; dashed lines
//! mark the backlash edges `x = 0` and `x = −η`.

use super::canvas::{LegendGroup, chart, de, figure, initial_caption, no_points, notes, panels, with_legend};
use super::data::RunData;
use super::overlay;
use super::style::*;
use anyhow::anyhow;
use plotters::prelude::*;
use std::collections::BTreeSet;
use std::path::Path;

/// One task's marks: the axis value, `x_rms`, `x_min`, `x_max` and its regime's index.
type Mark = (f64, f64, f64, f64, usize);

pub fn response(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let x_axis = plot.x_axis.as_deref().ok_or_else(|| anyhow!("the job has no model axis"))?;
    let axes = &job.sweep.axes;
    let ax = axes.iter().position(|a| a.path == x_axis).ok_or_else(|| anyhow!("{x_axis}: not an axis"))?;
    let k = run.initial_count();
    let per_initial = k <= plot.max_panels as u64;
    let panel_count = if per_initial { k as usize } else { 1 };
    let mut marks: Vec<Vec<Mark>> = vec![Vec::new(); panel_count];
    let mut captions = vec![String::new(); panel_count];
    let mut seen = BTreeSet::new();
    let mut missing = 0u64;
    for id in 0..run.tasks.len() {
        let t = run.tasks.task(id);
        let s = if per_initial { run.initial_index(id) as usize } else { 0 };
        if captions[s].is_empty() {
            captions[s] =
                if per_initial { initial_caption(t.x0, t.v0) } else { format!("all {k} initial conditions") };
        }
        let r = &run.results[id as usize];
        let (Some(regime), Some(rms), Some(lo), Some(hi)) = (&r.regime, r.x_rms, r.x_min, r.x_max) else {
            missing += 1;
            continue;
        };
        let ri = REGIMES.iter().position(|g| *g == &**regime).unwrap_or(REGIMES.len() - 1);
        seen.insert(ri);
        marks[s].push((run.tasks.point_values(t.point)[ax], rms, lo, hi, ri));
    }
    let xs = axes[ax].spec.values();
    let (xlo, xhi) = extent(xs.iter().copied()).unwrap_or((0.0, 1.0));
    let xr = padded(xlo, xhi, 0.03);
    let all = marks.iter().flatten();
    // The continued branches drawn over it (`--over`) are inside the axes too.
    let branches = run
        .over
        .iter()
        .flat_map(|o| o.results.branches.iter())
        .filter(|b| (xlo..=xhi).contains(&b.parameter));
    let (ylo, yhi) = extent(all.flat_map(|m| [m.2, m.3]).chain(branches.flat_map(|b| [b.x_min, b.x_max])))
        .unwrap_or((-1.0, 1.0));
    let yr = padded(ylo.min(0.0), yhi.max(0.0), 0.05);
    let eta = job.model.eta;
    let sym = symbol(x_axis);
    let mut title = format!("{}: response, x_rms and [x_min, x_max] against {sym}", job.name);
    title += &notes(panel_count, k, "initial conditions", 1);
    if missing > 0 {
        title += &format!(" ({missing} tasks unmeasured)");
    }
    let mut legend = vec![
        LegendGroup {
            heading: Some("impact regime".into()),
            entries: seen
                .iter()
                .map(|&i| (regime_colour(REGIMES[i]), regime_name(REGIMES[i]).to_string()))
                .collect(),
        },
        LegendGroup {
            heading: Some("dot x_rms, bar [x_min, x_max]".into()),
            entries: vec![(GREY, format!("dashed: x = 0, x = −η = {}", num(-eta)))],
        },
    ];
    legend.extend(overlay::legend(run, false, overlay::Show::Extremes));
    // The panels mix the other axes' values: the branches are drawn where there are none.
    let first = run.tasks.point_values(0);
    // Bars as wide as a fraction of the spacing of the axis values.
    let half = 0.25 * (xr.end - xr.start) / (xs.len().max(2) as f64 * 1.5);
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((a, caption), ms) in panels(&plots, panel_count).iter().zip(&captions).zip(&marks) {
            let mut chart = chart(a, caption, xr.clone(), yr.clone(), &sym, "x")?;
            for edge in [0.0, -eta].into_iter().filter(|e| yr.contains(e)) {
                let dashes =
                    DashedLineSeries::new([(xr.start, edge), (xr.end, edge)], 6, 4, GREY.stroke_width(1));
                chart.draw_series(dashes).map_err(de)?;
            }
            for &(x, _, lo, hi, ri) in ms {
                let c = regime_colour(REGIMES[ri]).mix(0.45);
                chart
                    .draw_series([Rectangle::new([(x - half, lo), (x + half, hi)], c.filled())])
                    .map_err(de)?;
            }
            for &(x, rms, _, _, ri) in ms {
                chart
                    .draw_series([Circle::new((x, rms), 3, regime_colour(REGIMES[ri]).filled())])
                    .map_err(de)?;
            }
            if axes.len() == 1 {
                overlay::draw_on_line(&mut chart, run, &first, ax, overlay::Show::Extremes, None)?;
            }
            if ms.is_empty() {
                no_points(a)?;
            }
        }
        Ok(())
    })
}

//! Basin fractions against a parameter: one curve per matched attractor id (the ids of
//! `attractors.parquet`, matched along the axes), one panel per value of the other axes.

use super::canvas::{
    LegendGroup, axes_caption, chart, de, describe_attractor, figure, notes, panels, with_legend,
};
use super::curve_panels::CurvePanels;
use super::data::{RunData, batches, column, optional};
use super::style::*;
use arrow_array::{Array, Float64Array, StringArray, UInt32Array};
use gearbif_sweep::tasks::digits;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// One attractor at one sweep point: its id and its basin fraction.
struct AtPoint {
    id: u32,
    /// Index along the x axis, and the panel (combination of the other axes).
    x_index: u64,
    combo: u64,
    fraction: f64,
}

/// The job's own attractors (not the references) at each sweep point, from `attractors.parquet`.
fn read(run: &RunData, ax: usize, others: &[usize]) -> anyhow::Result<Vec<AtPoint>> {
    let path = run.dir.join("attractors.parquet");
    let axes = &run.job.sweep.axes;
    let lens: Vec<u64> = axes.iter().map(|a| a.spec.len()).collect();
    let mut out = Vec::new();
    for batch in batches(&path, None)? {
        let batch = batch?;
        let ids = column::<UInt32Array>(&batch, "attractor_id", &path)?;
        let kind = column::<StringArray>(&batch, "kind", &path)?;
        let fraction = optional::<Float64Array>(&batch, "basin_fraction");
        let values: Vec<&Float64Array> =
            axes.iter().map(|a| column::<Float64Array>(&batch, &a.path, &path)).collect::<Result<_, _>>()?;
        for i in 0..batch.num_rows() {
            let Some(f) = fraction.filter(|c| c.is_valid(i)).map(|c| c.value(i)) else { continue };
            if kind.value(i) == "reference" {
                continue;
            }
            // The point's index along each axis, from its values.
            let idx: Vec<u64> = axes
                .iter()
                .zip(&values)
                .map(|(a, col)| {
                    let v = col.value(i);
                    (0..a.spec.len()).find(|&k| a.spec.value(k) == v).unwrap_or(0)
                })
                .collect();
            let combo = others.iter().fold(0u64, |acc, &o| acc * lens[o] + idx[o]);
            out.push(AtPoint { id: ids.value(i), x_index: idx[ax], combo, fraction: f });
        }
    }
    Ok(out)
}

/// Basin fraction against the `x_axis` parameter, one curve per attractor id.
pub fn basin_fraction(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let CurvePanels { x_axis, ax, lens, others, combos, chosen, slot } = CurvePanels::of(run)?;
    let axes = &job.sweep.axes;
    let rows = read(run, ax, &others)?;
    // [panel] id → (x index, fraction), by x.
    let mut curves: Vec<BTreeMap<u32, Vec<(u64, f64)>>> = vec![BTreeMap::new(); chosen.len()];
    for r in &rows {
        if let Some(&s) = slot.get(&r.combo) {
            curves[s].entry(r.id).or_default().push((r.x_index, r.fraction));
        }
    }
    // Colours by the rank of the id among all drawn; the legend lists the first few.
    let ids: Vec<u32> = {
        let mut v: Vec<u32> = curves.iter().flat_map(|c| c.keys().copied()).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let colour = |id: u32| palette(ids.binary_search(&id).unwrap_or(0));
    let captions: Vec<String> = chosen
        .iter()
        .map(|&c| {
            let d = digits(c as u64, &others.iter().map(|&i| lens[i]).collect::<Vec<_>>());
            let mut values = vec![0.0; axes.len()];
            for (&o, &k) in others.iter().zip(&d) {
                values[o] = axes[o].spec.value(k);
            }
            axes_caption(run, &values, &others)
        })
        .collect();
    let xs = axes[ax].spec.values();
    let (xlo, xhi) = extent(xs.iter().copied()).unwrap_or((0.0, 1.0));
    let sym = symbol(x_axis);
    let title = format!(
        "{}: basin fraction against {sym}, one curve per attractor{}",
        job.name,
        notes(chosen.len(), combos, "panels", 1)
    );
    let shown = ids.len().min(2 * PALETTE.len());
    let mut entries: Vec<(RGBColor, String)> =
        ids[..shown].iter().map(|&id| (colour(id), describe_attractor(run, Some(id)))).collect();
    if ids.len() > shown {
        entries.push((GREY, format!("… {} more", ids.len() - shown)));
    }
    let legend = [LegendGroup { heading: Some("attractor".into()), entries }];
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((s, caption), a) in captions.iter().enumerate().zip(panels(&plots, chosen.len())) {
            let caption = if caption.is_empty() {
                "share of the tasks of each point".to_string()
            } else {
                caption.clone()
            };
            let mut chart = chart(&a, &caption, padded(xlo, xhi, 0.03), -0.05..1.05, &sym, "basin fraction")?;
            for (&id, pts) in &curves[s] {
                let c = colour(id);
                // Consecutive points are joined; a gap (the attractor absent) breaks the curve.
                for run_pts in pts.chunk_by(|a, b| b.0 == a.0 + 1) {
                    let line: Vec<(f64, f64)> = run_pts.iter().map(|&(k, f)| (xs[k as usize], f)).collect();
                    chart.draw_series(LineSeries::new(line.clone(), c.stroke_width(2))).map_err(de)?;
                    chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, c.filled()))).map_err(de)?;
                }
            }
        }
        Ok(())
    })
}

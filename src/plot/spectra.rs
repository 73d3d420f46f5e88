//! The figures of a job that records spectra (SPEC §12):
//!
//! - `waterfall`: for a sweep of one model axis, the order spectrum of the acceleration of every
//!   task of realization 0 against the swept parameter, one panel per initial condition and,
//!   for a follow job, per direction (the run-up and the run-down side by side, so hysteresis
//!   shows). Each stored line (`spectra.parquet`, orders above 0) is a cell at its order and
//!   sweep point, coloured by its amplitude in dB: for a `[gear]` job in dB re 1 m/s² of the
//!   physical amplitude at the task's own speed (`amplitude_si`), otherwise in dB below the
//!   figure's largest line; lines more than [`FLOOR_DB`] below the largest are left white.
//!   Weaker lines are drawn first, so where cells touch the stronger one shows.
//! - `indicators`: each fault indicator (`vib_rms`, `vib_crest_factor`, `vib_kurtosis`, `fm0`,
//!   `fm4`) against the `x_axis` parameter: per case (a point of the other axes and an initial
//!   condition) the median over its realizations as a line and the 10–90 % band
//!   (interpolated quantiles, [`quantile`]) shaded, one colour per case.

use super::canvas::{
    LegendGroup, axes_caption, chart, de, figure, initial_caption, no_points, panels, with_legend,
};
use super::data::{RunData, batches, column};
use super::style::*;
use anyhow::{Context, anyhow};
use arrow_array::{Float64Array, StringArray, UInt64Array};
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// The dynamic range of the waterfall's colours, in dB below the largest line.
pub const FLOOR_DB: f64 = 80.0;

/// The indicator columns, in panel order.
pub const INDICATORS: [&str; 5] = ["vib_rms", "vib_crest_factor", "vib_kurtosis", "fm0", "fm4"];

/// Viridis at `f ∈ [0, 1]`.
pub fn viridis(f: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let f = f.clamp(0.0, 1.0);
    let i = STOPS.windows(2).position(|w| f <= w[1].0).unwrap_or(STOPS.len() - 2);
    let ((a, ca), (b, cb)) = (STOPS[i], STOPS[i + 1]);
    let t = (f - a) / (b - a);
    let c = |k: usize| (ca[k] + t * (cb[k] - ca[k])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The colour of a line `db` dB relative to the largest (0 at the top, −FLOOR_DB at the bottom).
pub fn db_colour(db: f64) -> RGBColor {
    viridis(1.0 + db / FLOOR_DB)
}

/// The lines `(order, amplitude)` of `signal` of the tasks `want` accepts, orders above 0: the
/// physical amplitude (`amplitude_si`) where the file has one and `physical` asks for it.
fn lines(
    run: &RunData,
    signal: &str,
    physical: bool,
    want: impl Fn(u64) -> bool,
) -> anyhow::Result<BTreeMap<u64, Vec<(f64, f64)>>> {
    let path = run.dir.join("spectra.parquet");
    if !path.is_file() {
        return Err(anyhow!("{}: missing; the run recorded no spectra", path.display()));
    }
    let mut out: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for batch in batches(&path, None)? {
        let batch = batch.with_context(|| format!("{}", path.display()))?;
        let ids = column::<UInt64Array>(&batch, "task_id", &path)?;
        let sig = column::<StringArray>(&batch, "signal", &path)?;
        let order = column::<Float64Array>(&batch, "order", &path)?;
        let amp = if physical {
            column::<Float64Array>(&batch, "amplitude_si", &path)?
        } else {
            column::<Float64Array>(&batch, "amplitude", &path)?
        };
        for i in 0..batch.num_rows() {
            let id = ids.value(i);
            if id >= run.tasks.len() {
                return Err(anyhow!("{}: task {id} is not one of the job's", path.display()));
            }
            if sig.value(i) == signal && order.value(i) > 0.0 && want(id) {
                out.entry(id).or_default().push((order.value(i), amp.value(i)));
            }
        }
    }
    Ok(out)
}

/// Cell edges along sorted distinct values: halfway between neighbours.
fn edges(values: &[f64]) -> Vec<f64> {
    match values.len() {
        0 => Vec::new(),
        1 => vec![values[0] - 0.5, values[0] + 0.5],
        n => {
            let mut e = vec![values[0] - (values[1] - values[0]) / 2.0];
            e.extend(values.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(values[n - 1] + (values[n - 1] - values[n - 2]) / 2.0);
            e
        }
    }
}

pub fn waterfall(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let axes = &job.sweep.axes;
    let ax = axes
        .iter()
        .position(|a| a.spec.len() >= 2)
        .ok_or_else(|| anyhow!("the waterfall needs a model axis of more than one value"))?;
    // A panel per initial condition, and per direction of a follow job (up first).
    let both = job.sweep.follow.as_ref().is_some_and(|f| f.direction == gearbif_sweep::Direction::Both);
    let directions: u64 = if both { 2 } else { 1 };
    let down =
        |id: u64| run.tasks.task(id).link.is_some_and(|l| l.direction == gearbif_sweep::Direction::Down);
    let panel_of = |id: u64| run.initial_index(id) * directions + (directions == 2 && down(id)) as u64;
    let k = run.initial_count() * directions;
    let panel_count = k.min(job.plot.max_panels as u64) as usize;
    let want = |id: u64| run.tasks.task(id).realization == 0 && (panel_of(id) as usize) < panel_count;
    // A [gear] job's lines in m/s² at each task's own speed, in dB re 1 m/s².
    let physical = job.gear.is_some();
    let by_task = lines(run, "acceleration", physical, want)?;
    let top = by_task.values().flatten().map(|l| l.1.abs()).fold(0.0f64, f64::max);
    let reference = if physical { 1.0 } else { top };
    // The colour scale's top: the largest line, up to a whole 10 dB for a physical scale.
    let top_db = match 20.0 * (top / reference).log10() {
        db if physical => (db / 10.0).ceil() * 10.0,
        db => db,
    };
    let max_order = job.analysis.spectrum_max_order;
    let z = job.model.stiffness.wheel_teeth as f64;
    let xs = axes[ax].spec.values();
    let mut sorted = xs.clone();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let xe = edges(&sorted);
    // A line's cell is 1/Z of the mesh order high, but at least a pixel or two of the panel.
    let half = (0.5 / z).max(max_order / 400.0);
    let mut cells: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new(); panel_count];
    let caption_of = |id: u64| {
        let t = run.tasks.task(id);
        let c = initial_caption(t.x0, t.v0);
        match directions {
            2 if down(id) => format!("{c}, run-down"),
            2 => format!("{c}, run-up"),
            _ => c,
        }
    };
    let mut captions = vec![String::new(); panel_count];
    for (&id, ls) in &by_task {
        let t = run.tasks.task(id);
        let s = panel_of(id) as usize;
        captions[s] = caption_of(id);
        let x = run.tasks.point_values(t.point)[ax];
        let i = sorted.partition_point(|&v| v < x);
        for &(order, a) in ls {
            let db = 20.0 * (a.abs() / reference).log10();
            if db >= top_db - FLOOR_DB {
                cells[s].push((xe[i], xe[i + 1], order, db));
            }
        }
    }
    for s in 0..panel_count {
        if captions[s].is_empty() {
            let t = run.tasks.task(run.tasks.id_at(0, s as u64 / directions, 0));
            captions[s] = initial_caption(t.x0, t.v0);
        }
        cells[s].sort_by(|a, b| a.3.total_cmp(&b.3));
    }
    let sym = symbol(&axes[ax].path);
    let title = if physical {
        format!(
            "{}: order spectrum of the acceleration against {sym}, dB re 1 m/s² at each speed (largest {} m/s²)",
            job.name,
            num(top)
        )
    } else {
        format!(
            "{}: order spectrum of the acceleration x'' against {sym}, dB below the largest line ({})",
            job.name,
            num(top)
        )
    };
    let steps: Vec<f64> = (0..=8).map(|i| top_db - (i as f64) * FLOOR_DB / 8.0).collect();
    let legend = [LegendGroup {
        heading: Some(if physical { "dB re 1 m/s²".into() } else { "amplitude, dB".into() }),
        entries: steps.iter().map(|&db| (db_colour(db - top_db), num(db))).collect(),
    }];
    let (xr, yr) = (xe[0]..xe[xe.len() - 1], 0.0..max_order + half);
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((a, caption), cs) in panels(&plots, panel_count).iter().zip(&captions).zip(&cells) {
            let mut chart = chart(a, caption, xr.clone(), yr.clone(), &sym, "order of the mesh frequency")?;
            chart
                .draw_series(cs.iter().map(|&(x0, x1, o, db)| {
                    Rectangle::new([(x0, o - half), (x1, o + half)], db_colour(db - top_db).filled())
                }))
                .map_err(de)?;
            if cs.is_empty() {
                no_points(a)?;
            }
        }
        Ok(())
    })
}

/// The `q`-quantile of sorted `v` (linear interpolation between order statistics).
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Per case, per `x` value: the median, the 10 % and the 90 % quantile of the values.
type Bands = BTreeMap<u64, Vec<(f64, f64, f64, f64)>>;

pub fn indicators(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let x_axis = job.plot.x_axis.as_deref().ok_or_else(|| anyhow!("the job has no model axis"))?;
    let axes = &job.sweep.axes;
    let ax = axes.iter().position(|a| a.path == x_axis).ok_or_else(|| anyhow!("{x_axis}: not an axis"))?;
    let others: Vec<usize> = (0..axes.len()).filter(|&i| i != ax && axes[i].spec.len() >= 2).collect();
    // A case: the point of the other axes and the initial condition; its key sorts them.
    let case_of = |id: u64| {
        let t = run.tasks.task(id);
        let v = run.tasks.point_values(t.point);
        let key: Vec<u64> = others.iter().map(|&i| v[i].to_bits()).collect();
        (key, run.initial_index(id))
    };
    let mut case_keys: Vec<(Vec<u64>, u64)> = (0..run.tasks.len()).map(case_of).collect();
    case_keys.sort();
    case_keys.dedup();
    let case_index = |id: u64| case_keys.binary_search(&case_of(id)).expect("a case of the run") as u64;
    let mut captions = Vec::new();
    for (key, init) in &case_keys {
        let id = (0..run.tasks.len()).find(|&id| case_of(id) == (key.clone(), *init)).unwrap_or(0);
        let t = run.tasks.task(id);
        let v = run.tasks.point_values(t.point);
        let mut c = axes_caption(run, &v, &others);
        if run.initial_count() > 1 {
            c = if c.is_empty() {
                initial_caption(t.x0, t.v0)
            } else {
                format!("{c}, {}", initial_caption(t.x0, t.v0))
            };
        }
        captions.push(if c.is_empty() { "all tasks".to_string() } else { c });
    }
    let bands: Vec<Bands> = INDICATORS
        .iter()
        .map(|&name| {
            let mut values: BTreeMap<(u64, u64), Vec<f64>> = BTreeMap::new();
            for id in 0..run.tasks.len() {
                let r = &run.results[id as usize];
                let Some(v) = r.indicator(name) else { continue };
                let x = run.tasks.point_values(run.tasks.task(id).point)[ax];
                values.entry((case_index(id), x.to_bits())).or_default().push(v);
            }
            let mut b = Bands::new();
            for ((case, x), mut v) in values {
                v.sort_by(f64::total_cmp);
                b.entry(case).or_default().push((
                    f64::from_bits(x),
                    quantile(&v, 0.5),
                    quantile(&v, 0.1),
                    quantile(&v, 0.9),
                ));
            }
            for pts in b.values_mut() {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            b
        })
        .collect();
    let (xlo, xhi) = extent(axes[ax].spec.values()).unwrap_or((0.0, 1.0));
    let xr = padded(xlo, xhi, 0.03);
    let sym = symbol(x_axis);
    let title = format!(
        "{}: fault indicators against {sym}, median and 10–90 % band over {} realization{}",
        job.name,
        job.sweep.realizations,
        if job.sweep.realizations == 1 { "" } else { "s" }
    );
    let legend = [LegendGroup {
        heading: Some("case".into()),
        entries: captions.iter().enumerate().map(|(i, c)| (palette(i), c.clone())).collect(),
    }];
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((a, name), b) in panels(&plots, INDICATORS.len()).iter().zip(INDICATORS).zip(&bands) {
            let (lo, hi) = extent(b.values().flatten().flat_map(|p| [p.2, p.3])).unwrap_or((0.0, 1.0));
            let mut chart = chart(a, name, xr.clone(), padded(lo, hi, 0.05), &sym, name)?;
            for (&case, pts) in b {
                let c = palette(case as usize);
                let mut band: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.3)).collect();
                band.extend(pts.iter().rev().map(|p| (p.0, p.2)));
                chart.draw_series([Polygon::new(band, c.mix(0.2).filled())]).map_err(de)?;
                chart
                    .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
                    .map_err(de)?;
                chart.draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 3, c.filled()))).map_err(de)?;
            }
            if b.is_empty() {
                no_points(a)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.1), 1.4);
        assert!((quantile(&v, 0.9) - 4.6).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.9), 7.0);
        assert_eq!(db_colour(0.0), RGBColor(253, 231, 37));
        assert_eq!(db_colour(-FLOOR_DB), RGBColor(68, 1, 84));
    }
}

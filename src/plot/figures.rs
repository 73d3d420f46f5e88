//! The figures, one function each. Every figure is a PNG of `[plot] width × height` pixels: a
//! title naming the job, panels, and a legend strip on the right where colours mean something.

use super::canvas::*;
use super::curve_panels::CurvePanels;
use super::data::{RunData, StrobePoint, stride};
use super::overlay;
use super::style::*;
use anyhow::{Context, anyhow};
use gearbif_model::StiffnessStream;
use gearbif_sweep::tasks::digits;
use gearbif_sweep::{ColourBy, InitialSpec, TimeAxis};
use plotters::prelude::*;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

/// Strobe `x` against the `x_axis` parameter, one panel per initial condition (and per value of
/// the other axes), coloured by the task's label (Fig. 8), or for a follow job by the sweep's
/// direction (up, then down drawn over it: where they part, the branches differ).
pub fn bifurcation(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let x_axis = plot.x_axis.as_deref().ok_or_else(|| anyhow!("the job has no model axis"))?;
    let axes = &job.sweep.axes;
    let ax = axes.iter().position(|a| a.path == x_axis).ok_or_else(|| anyhow!("{x_axis}: not an axis"))?;
    let lens: Vec<u64> = axes.iter().map(|a| a.spec.len()).collect();
    let others: Vec<usize> = (0..axes.len()).filter(|&i| i != ax).collect();
    let k = run.initial_count();
    let per_initial = k <= plot.max_panels as u64;
    let initial_panels = if per_initial { k } else { 1 };
    let combos: u64 = others.iter().map(|&i| lens[i]).product();
    let total = combos * initial_panels;
    let chosen = spread(total.min(usize::MAX as u64) as usize, plot.max_panels as usize);
    let slot: HashMap<u64, usize> = chosen.iter().enumerate().map(|(i, &key)| (key as u64, i)).collect();

    let n = run.tasks.len();
    let mut panel_of = vec![None; n as usize];
    let mut xval = vec![f64::NAN; n as usize];
    let mut captions = vec![String::new(); chosen.len()];
    let mut panel_values = vec![Vec::new(); chosen.len()];
    let mut panel_start = vec![None; chosen.len()];
    let mut wanted = 0u64;
    for id in 0..n {
        let t = run.tasks.task(id);
        let d = digits(t.point, &lens);
        let combo = others.iter().fold(0u64, |acc, &i| acc * lens[i] + d[i]);
        let ic = if per_initial { run.initial_index(id) } else { 0 };
        if let Some(&s) = slot.get(&(combo * initial_panels + ic)) {
            panel_of[id as usize] = Some(s);
            let values = run.tasks.point_values(t.point);
            xval[id as usize] = values[ax];
            wanted += 1;
            if captions[s].is_empty() {
                let mut parts = Vec::new();
                if per_initial {
                    parts.push(initial_caption(t.x0, t.v0));
                } else {
                    parts.push(format!("all {k} initial conditions"));
                }
                let other = axes_caption(run, &values, &others);
                if !other.is_empty() {
                    parts.push(other);
                }
                captions[s] = parts.join(", ");
                panel_values[s] = values.clone();
                panel_start[s] = per_initial.then_some((t.x0, t.v0));
            }
        }
    }
    let stride = stride(wanted * job.run.record, plot.max_points);
    let points = run.strobe(|id| panel_of[id as usize].is_some(), stride)?;
    let windows = run.windows(|id| panel_of[id as usize].is_some())?;
    // The series: the task's impact regime (colour_by = "regime"), a follow job's directions
    // (up, down), or else the labels.
    let by_regime = plot.colour_by == ColourBy::Regime;
    let follow = !by_regime && run.tasks.chains().is_some();
    let kinds: Vec<(RGBColor, &str)> = if by_regime {
        REGIMES.iter().map(|&r| (regime_colour(r), regime_name(r))).collect()
    } else if follow {
        DIRECTIONS.to_vec()
    } else {
        LABELS.iter().map(|&l| (label_colour(l), l)).collect()
    };
    let mut series: Vec<Vec<Vec<(f64, f64)>>> = vec![vec![Vec::new(); kinds.len()]; chosen.len()];
    let mut seen = BTreeSet::new();
    for p in &points {
        let s = panel_of[p.task as usize].expect("only wanted tasks are read");
        let li = match run.tasks.task(p.task).link {
            _ if by_regime => {
                let r = run.results[p.task as usize].regime.as_deref().unwrap_or("unmeasured");
                REGIMES.iter().position(|g| *g == r).unwrap_or(REGIMES.len() - 1)
            }
            Some(l) => (l.direction != gearbif_sweep::Direction::Up) as usize,
            None => {
                let label = run.point_label(&windows, p.task, p.n);
                LABELS.iter().position(|l| *l == label).unwrap_or(LABELS.len() - 1)
            }
        };
        seen.insert(li);
        series[s][li].push((xval[p.task as usize], p.x));
    }
    let values = axes[ax].spec.values();
    let (xlo, xhi) = extent(values.iter().copied()).unwrap_or((0.0, 1.0));
    // The continued branches drawn over it (`--over`) are inside the axes too.
    let branches = run
        .over
        .iter()
        .flat_map(|o| o.results.branches.iter())
        .filter(|b| (xlo..=xhi).contains(&b.parameter));
    let (ylo, yhi) = extent(points.iter().map(|p| p.x).chain(branches.flat_map(|b| b.x.iter().copied())))
        .unwrap_or((-1.0, 1.0));
    let sym = symbol(x_axis);
    let title = format!(
        "{}: bifurcation diagram, strobe x against {sym}{}",
        job.name,
        notes(chosen.len(), total, "panels", stride)
    );
    let heading = match (by_regime, follow, windows.is_empty()) {
        (true, _, _) => "impact regime",
        (false, true, _) => "sweep direction",
        (false, false, true) => "task label",
        (false, false, false) => "window label",
    };
    let mut legend = vec![LegendGroup {
        heading: Some(heading.into()),
        entries: seen.iter().map(|&i| (kinds[i].0, kinds[i].1.to_string())).collect(),
    }];
    legend.extend(overlay::legend(run, false, overlay::Show::Strobe));
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        let areas = panels(&plots, chosen.len());
        let panels = captions.iter().zip(series).zip(&panel_values).zip(&panel_start);
        for (a, (((caption, s), values), &start)) in areas.iter().zip(panels) {
            let coloured: Vec<(RGBColor, Vec<(f64, f64)>)> =
                s.into_iter().enumerate().map(|(i, pts)| (kinds[i].0, pts)).collect();
            let (xr, yr) = (padded(xlo, xhi, 0.03), padded(ylo, yhi, 0.05));
            scatter_over(a, caption, xr, yr, (&sym, "x"), &coloured, |c| {
                overlay::draw_on_line(c, run, values, ax, overlay::Show::Strobe, start)
            })?;
        }
        Ok(())
    })
}

/// Strobe `(x, v)` coloured by the task's attractor, one panel per sweep point (Fig. 4c).
pub fn poincare(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let points_total = run.tasks.points();
    let chosen: Vec<u64> =
        spread(points_total as usize, plot.max_panels as usize).into_iter().map(|p| p as u64).collect();
    let per_point = run.initial_count() * run.realizations();
    let slot: HashMap<u64, usize> = chosen.iter().enumerate().map(|(i, &p)| (p, i)).collect();
    let panel = |id: u64| slot.get(&(id / per_point)).copied();
    let wanted = chosen.len() as u64 * per_point;
    let stride = stride(wanted * job.run.record, plot.max_points);
    let pts = run.strobe(|id| panel(id).is_some(), stride)?;
    let mut ids: Vec<BTreeSet<Option<u32>>> = vec![BTreeSet::new(); chosen.len()];
    for &p in &chosen {
        let s = slot[&p];
        for id in p * per_point..(p + 1) * per_point {
            ids[s].insert(run.results[id as usize].attractor_id);
        }
    }
    let colours: Vec<HashMap<Option<u32>, RGBColor>> = ids.iter().map(attractor_colours).collect();
    let mut series: Vec<BTreeMap<Option<u32>, Points>> = vec![BTreeMap::new(); chosen.len()];
    let mut drawn: Vec<BTreeSet<Option<u32>>> = vec![BTreeSet::new(); chosen.len()];
    for p in &pts {
        let s = panel(p.task).expect("only wanted tasks are read");
        let a = run.results[p.task as usize].attractor_id;
        drawn[s].insert(a);
        series[s].entry(a).or_default().push((p.x, p.v));
    }
    let legend: Vec<LegendGroup> = chosen
        .iter()
        .enumerate()
        .map(|(s, &p)| LegendGroup {
            heading: (chosen.len() > 1 || !job.sweep.axes.is_empty()).then(|| point_caption(run, p)),
            entries: drawn[s].iter().map(|a| (colours[s][a], describe_attractor(run, *a))).collect(),
        })
        .collect();
    let (xlo, xhi) = extent(pts.iter().map(|p| p.x)).unwrap_or((-1.0, 1.0));
    let (vlo, vhi) = extent(pts.iter().map(|p| p.v)).unwrap_or((-1.0, 1.0));
    let title = format!(
        "{}: Poincaré map, strobe (x, v) at τ = 2πn{} by attractor{}",
        job.name,
        if job.run.section_phase == 0.0 {
            String::new()
        } else {
            format!(" + {}", num(job.run.section_phase))
        },
        notes(chosen.len(), points_total, "sweep points", stride)
    );
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for (s, a) in panels(&plots, chosen.len()).iter().enumerate() {
            let coloured: Vec<(RGBColor, Vec<(f64, f64)>)> =
                std::mem::take(&mut series[s]).into_iter().map(|(id, v)| (colours[s][&id], v)).collect();
            let caption = if job.sweep.axes.is_empty() {
                format!("{} initial conditions", run.initial_count())
            } else {
                point_caption(run, chosen[s])
            };
            scatter(
                a,
                &caption,
                padded(xlo, xhi, 0.05),
                padded(vlo, vhi, 0.05),
                ("x", "v = dx/dτ"),
                &coloured,
            )?;
        }
        Ok(())
    })
}

/// The initial conditions coloured by the attractor they reach (realization 0), one panel per
/// sweep point.
pub fn basin(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let points_total = run.tasks.points();
    let chosen: Vec<u64> =
        spread(points_total as usize, plot.max_panels as usize).into_iter().map(|p| p as u64).collect();
    let (k, r) = (run.initial_count(), run.realizations());
    // Cell size of a grid; dots for random initial conditions.
    let cell = match job.sweep.initial {
        InitialSpec::Grid { x0, v0 } => {
            let step = |(a, b, n): (f64, f64, u64)| {
                if n > 1 { (b - a) / (n - 1) as f64 } else { (b - a).abs().max(1.0) }
            };
            Some((step(x0), step(v0)))
        }
        _ => None,
    };
    let mut panels_data = Vec::new();
    let mut legend = Vec::new();
    for &p in &chosen {
        let mut ids = BTreeSet::new();
        let mut cells = Vec::with_capacity(k as usize);
        for i in 0..k {
            let id = (p * k + i) * r;
            let t = run.tasks.task(id);
            let a = run.results[id as usize].attractor_id;
            ids.insert(a);
            cells.push((t.x0, t.v0, a));
        }
        let colours = attractor_colours(&ids);
        let share = |a: &Option<u32>| cells.iter().filter(|c| c.2 == *a).count() as f64 / cells.len() as f64;
        legend.push(LegendGroup {
            heading: (chosen.len() > 1 || !job.sweep.axes.is_empty()).then(|| point_caption(run, p)),
            entries: ids
                .iter()
                .map(|a| (colours[a], format!("{}: {:.1}%", describe_attractor(run, *a), 100.0 * share(a))))
                .collect(),
        });
        panels_data.push((p, cells, colours));
    }
    let starts = || panels_data.iter().flat_map(|p| &p.1);
    let (xlo, xhi) = extent(starts().map(|c| c.0)).unwrap_or((-1.0, 1.0));
    let (vlo, vhi) = extent(starts().map(|c| c.1)).unwrap_or((-1.0, 1.0));
    let (xr, vr) = match cell {
        Some((dx, dv)) => (xlo - dx / 2.0..xhi + dx / 2.0, vlo - dv / 2.0..vhi + dv / 2.0),
        None => (padded(xlo, xhi, 0.02), padded(vlo, vhi, 0.02)),
    };
    let realization = if r > 1 { ", realization 0" } else { "" };
    let title = format!(
        "{}: basins of attraction, initial conditions by attractor{realization}{}",
        job.name,
        notes(chosen.len(), points_total, "sweep points", 1)
    );
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((p, cells, colours), a) in panels_data.iter().zip(panels(&plots, chosen.len())) {
            let caption = if job.sweep.axes.is_empty() {
                format!("{k} initial conditions")
            } else {
                point_caption(run, *p)
            };
            let mut chart = chart(&a, &caption, xr.clone(), vr.clone(), "x₀", "v₀")?;
            match cell {
                Some((dx, dv)) => {
                    chart
                        .draw_series(cells.iter().map(|&(x, v, id)| {
                            Rectangle::new(
                                [(x - dx / 2.0, v - dv / 2.0), (x + dx / 2.0, v + dv / 2.0)],
                                colours[&id].filled(),
                            )
                        }))
                        .map_err(de)?;
                }
                None => {
                    let rad = radius(cells.len()).max(1);
                    chart
                        .draw_series(
                            cells.iter().map(|&(x, v, id)| Circle::new((x, v), rad, colours[&id].filled())),
                        )
                        .map_err(de)?;
                }
            }
        }
        Ok(())
    })
}

/// Strobe `x` against `τ` or `n` for the `timeseries_tasks`, coloured by the label of each
/// point's window when the task has windows (noisy and faulty gears), else by its own label.
pub fn timeseries(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let ids = &plot.timeseries_tasks;
    let stride = stride(ids.len() as u64 * job.run.record, plot.max_points);
    let pts: Vec<StrobePoint> = run.strobe(|id| ids.contains(&id), stride)?;
    let windows = run.windows(|id| ids.contains(&id))?;
    let t_of = |n: u32| match plot.time {
        TimeAxis::Tau => std::f64::consts::TAU * n as f64 + job.run.section_phase,
        TimeAxis::N => n as f64,
    };
    let mut series: Vec<BTreeMap<usize, Vec<(f64, f64)>>> = vec![BTreeMap::new(); ids.len()];
    let mut seen = BTreeSet::new();
    let slot: HashMap<u64, usize> = ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    for p in &pts {
        let s = slot[&p.task];
        let label = run.point_label(&windows, p.task, p.n);
        let li = LABELS.iter().position(|l| *l == label).unwrap_or(LABELS.len() - 1);
        seen.insert(li);
        series[s].entry(li).or_default().push((t_of(p.n), p.x));
    }
    let first = job.run.transient + 1;
    let last = job.run.transient + job.run.record;
    let (tlo, thi) = (t_of(first.min(u32::MAX as u64) as u32), t_of(last.min(u32::MAX as u64) as u32));
    let (ylo, yhi) = extent(pts.iter().map(|p| p.x)).unwrap_or((-1.0, 1.0));
    let coloured_by = if windows.is_empty() { "task label" } else { "window label" };
    let legend = [LegendGroup {
        heading: Some(coloured_by.into()),
        entries: seen.iter().map(|&i| (label_colour(LABELS[i]), LABELS[i].to_string())).collect(),
    }];
    let tdesc = match plot.time {
        TimeAxis::Tau => "τ",
        TimeAxis::N => "n",
    };
    let title = format!("{}: time series, strobe x against {tdesc}{}", job.name, notes(0, 0, "", stride));
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        let areas = plots.split_evenly((ids.len().max(1), 1));
        for (s, (&id, a)) in ids.iter().zip(&areas).enumerate() {
            let t = run.tasks.task(id);
            let res = &run.results[id as usize];
            let mut parts = vec![format!("task {id}: {}", initial_caption(t.x0, t.v0))];
            let at = point_caption(run, t.point);
            if !job.sweep.axes.is_empty() {
                parts.push(at);
            }
            if job.sweep.realizations > 1 {
                parts.push(format!("realization {}", t.realization));
            }
            let period = res.period.map_or(String::new(), |p| format!(" (period {p})"));
            let mut caption = format!("{}: {}{period}", parts.join(", "), res.label);
            if let Some(f) = res.regular_fraction.filter(|_| windows.contains_key(&id)) {
                caption += &format!(", regular fraction {}", num(f));
            }
            let coloured: Vec<(RGBColor, Vec<(f64, f64)>)> = std::mem::take(&mut series[s])
                .into_iter()
                .map(|(li, v)| (label_colour(LABELS[li]), v))
                .collect();
            scatter(a, &caption, padded(tlo, thi, 0.01), padded(ylo, yhi, 0.05), (tdesc, "x"), &coloured)?;
        }
        Ok(())
    })
}

/// The meshing stiffness `k(τ)` of each sweep point over `stiffness_cycles` mesh cycles, as the
/// realization of the point's first task saw it (Fig. 3).
pub fn stiffness(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let plot = &job.plot;
    let points_total = run.tasks.points();
    let chosen: Vec<u64> =
        spread(points_total as usize, plot.max_panels as usize).into_iter().map(|p| p as u64).collect();
    let mut curves = Vec::new();
    for &p in &chosen {
        let model = run.tasks.model(p).with_context(|| format!("the model of sweep point {p}"))?;
        let s = &model.stiffness;
        let id = run.first_task(p);
        let seed = run.tasks.task(id).seed;
        let (t0, t1) = (
            plot.stiffness_from_cycle as f64 * s.period,
            (plot.stiffness_from_cycle + plot.stiffness_cycles) as f64 * s.period,
        );
        let mut line = Vec::new();
        for seg in StiffnessStream::pieces_until(s, seed, t1) {
            if seg.end <= t0 || seg.start >= t1 {
                continue;
            }
            line.push((seg.start.max(t0), seg.k));
            line.push((seg.end.min(t1), seg.k));
        }
        let noisy = s.sigma_k_abs() > 0.0
            || s.sigma_delta.is_some_and(|v| v > 0.0)
            || s.sigma_delta_rel.is_some_and(|v| v > 0.0);
        let swept = |path: &str| job.sweep.axes.iter().any(|a| a.path == path);
        let mut parts = Vec::new();
        if !job.sweep.axes.is_empty() {
            parts.push(point_caption(run, p));
        }
        if job.sweep.axes.is_empty() || !noisy && s.fault.teeth.is_empty() {
            parts.push(format!("d = {}, k_max = {}, k_min = {}", num(s.duty), num(s.k_max), num(s.k_min)));
        }
        match s.sigma_k_rel {
            Some(r) if r > 0.0 && !swept("model.stiffness.sigma_k_rel") => {
                parts.push(format!("σ_k = {} |k_max − k_min|", num(r)))
            }
            None if s.sigma_k > 0.0 && !swept("model.stiffness.sigma_k") => {
                parts.push(format!("σ_k = {}", num(s.sigma_k)))
            }
            _ => {}
        }
        match (s.sigma_delta, s.sigma_delta_rel) {
            (Some(v), _) if v > 0.0 && !swept("model.stiffness.sigma_delta") => {
                parts.push(format!("σ_δ = {}", num(v)))
            }
            (_, Some(v)) if v > 0.0 && !swept("model.stiffness.sigma_delta_rel") => {
                parts.push(format!("σ_δ = {} δ", num(v)))
            }
            _ => {}
        }
        if !s.fault.teeth.is_empty() {
            let teeth: Vec<String> = s.fault.teeth.iter().map(|t| t.to_string()).collect();
            let kind = match s.fault.kind {
                gearbif_model::FaultKind::MissingPulse if !swept("model.stiffness.fault.severity") => {
                    format!("missing pulse, severity {}", num(s.fault.severity))
                }
                gearbif_model::FaultKind::MissingPulse => "missing pulse".to_string(),
                gearbif_model::FaultKind::MissingTooth => "missing tooth".to_string(),
            };
            parts.push(format!("broken teeth {} of {} ({kind})", teeth.join(", "), s.wheel_teeth));
        }
        let mut caption = parts.join(", ");
        if noisy {
            caption += &format!(", realization of task {id}");
        }
        curves.push((caption, t0..t1, line));
    }
    let (klo, khi) = extent(curves.iter().flat_map(|c| c.2.iter().map(|p| p.1))).unwrap_or((0.0, 1.0));
    let (klo, khi) = (klo.min(0.0), khi.max(klo + 1e-9));
    let span = khi - klo;
    let title = format!(
        "{}: meshing stiffness k(τ), mesh cycles {} to {}{}",
        job.name,
        plot.stiffness_from_cycle,
        plot.stiffness_from_cycle + plot.stiffness_cycles,
        notes(chosen.len(), points_total, "sweep points", 1)
    );
    figure(run, path, &title, |area| {
        for ((caption, tr, line), a) in curves.iter().zip(panels(area, chosen.len())) {
            let mut chart =
                chart(&a, caption, tr.clone(), klo - 0.05 * span..khi + 0.12 * span, "τ", "k(τ)")?;
            chart
                .draw_series(LineSeries::new(line.iter().copied(), PALETTE[0].stroke_width(2)))
                .map_err(de)?;
        }
        Ok(())
    })
}

/// Mean `regular_fraction` over realizations against the `x_axis` parameter, ± its standard
/// error, one curve per initial condition (pooled when there are more than 10), one panel per
/// value of the other axes.
pub fn regular_fraction(run: &RunData, path: &Path) -> anyhow::Result<()> {
    let job = &run.job;
    let CurvePanels { x_axis, ax, lens, others, combos, chosen, slot } = CurvePanels::of(run)?;
    let axes = &job.sweep.axes;
    let k = run.initial_count();
    let per_initial = k <= PALETTE.len() as u64;
    let curves = if per_initial { k as usize } else { 1 };
    let nx = lens[ax] as usize;
    // [panel][curve][x] → (n, sum, sum of squares)
    let mut acc = vec![vec![vec![(0u64, 0f64, 0f64); nx]; curves]; chosen.len()];
    let mut captions = vec![String::new(); chosen.len()];
    let mut names = vec![String::new(); curves];
    for id in 0..run.tasks.len() {
        let t = run.tasks.task(id);
        let d = digits(t.point, &lens);
        let combo = others.iter().fold(0u64, |acc, &i| acc * lens[i] + d[i]);
        let Some(&s) = slot.get(&combo) else { continue };
        let c = if per_initial { run.initial_index(id) as usize } else { 0 };
        if names[c].is_empty() {
            names[c] =
                if per_initial { initial_caption(t.x0, t.v0) } else { format!("all {k} initial conditions") };
        }
        if captions[s].is_empty() {
            let values = run.tasks.point_values(t.point);
            captions[s] = axes_caption(run, &values, &others);
        }
        if let Some(f) = run.results[id as usize].regular_fraction {
            let e = &mut acc[s][c][d[ax] as usize];
            e.0 += 1;
            e.1 += f;
            e.2 += f * f;
        }
    }
    let xs = axes[ax].spec.values();
    let (xlo, xhi) = extent(xs.iter().copied()).unwrap_or((0.0, 1.0));
    let xr = padded(xlo, xhi, 0.03);
    let cap = 0.006 * (xr.end - xr.start);
    let sym = symbol(x_axis);
    let r = job.sweep.realizations;
    let title = format!(
        "{}: regular fraction against {sym}, mean of {r} realization{} ± standard error{}",
        job.name,
        if r == 1 { "" } else { "s" },
        notes(chosen.len(), combos, "panels", 1)
    );
    let legend = [LegendGroup {
        heading: Some("initial condition".into()),
        entries: names.iter().enumerate().map(|(c, n)| (palette(c), n.clone())).collect(),
    }];
    figure(run, path, &title, |area| {
        let plots = with_legend(area, &legend)?;
        for ((s, caption), a) in captions.iter().enumerate().zip(panels(&plots, chosen.len())) {
            let caption = if caption.is_empty() {
                "each task's share of regular windows (1 or 0 by its label without windows)".to_string()
            } else {
                caption.clone()
            };
            let mut chart = chart(&a, &caption, xr.clone(), -0.05..1.05, &sym, "regular fraction")?;
            for (c, row) in acc[s].iter().enumerate() {
                let colour = palette(c);
                let stats: Vec<(f64, f64, f64)> = row
                    .iter()
                    .zip(&xs)
                    .filter(|((n, _, _), _)| *n > 0)
                    .map(|(&(n, sum, sq), &x)| {
                        let mean = sum / n as f64;
                        let se = if n > 1 {
                            ((sq - n as f64 * mean * mean).max(0.0) / (n - 1) as f64 / n as f64).sqrt()
                        } else {
                            0.0
                        };
                        (x, mean, se)
                    })
                    .collect();
                chart
                    .draw_series(LineSeries::new(
                        stats.iter().map(|&(x, m, _)| (x, m)),
                        colour.stroke_width(2),
                    ))
                    .map_err(de)?;
                chart
                    .draw_series(stats.iter().map(|&(x, m, _)| Circle::new((x, m), 3, colour.filled())))
                    .map_err(de)?;
                for &(x, m, se) in stats.iter().filter(|s| s.2 > 0.0) {
                    let style = colour.stroke_width(1);
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, m - se), (x, m + se)], style),
                            PathElement::new(vec![(x - cap, m - se), (x + cap, m - se)], style),
                            PathElement::new(vec![(x - cap, m + se), (x + cap, m + se)], style),
                        ])
                        .map_err(de)?;
                }
            }
        }
        Ok(())
    })
}

//! The panels of a figure of curves against the `x_axis` parameter.

use super::data::RunData;
use super::style::spread;
use anyhow::anyhow;
use std::collections::HashMap;

/// Curves against the `x_axis` parameter, one panel per value of the other axes: which panels
/// are drawn (`chosen`, at most `max_panels` of the `combos`) and each combination's panel.
pub struct CurvePanels<'a> {
    pub x_axis: &'a str,
    /// The x axis's index, the axes' lengths, the other axes' indices.
    pub ax: usize,
    pub lens: Vec<u64>,
    pub others: Vec<usize>,
    pub combos: u64,
    pub chosen: Vec<usize>,
    pub slot: HashMap<u64, usize>,
}

impl<'a> CurvePanels<'a> {
    pub fn of(run: &'a RunData) -> anyhow::Result<Self> {
        let x_axis = run.job.plot.x_axis.as_deref().ok_or_else(|| anyhow!("the job has no model axis"))?;
        let axes = &run.job.sweep.axes;
        let ax =
            axes.iter().position(|a| a.path == x_axis).ok_or_else(|| anyhow!("{x_axis}: not an axis"))?;
        let lens: Vec<u64> = axes.iter().map(|a| a.spec.len()).collect();
        let others: Vec<usize> = (0..axes.len()).filter(|&i| i != ax).collect();
        let combos: u64 = others.iter().map(|&i| lens[i]).product();
        let chosen = spread(combos as usize, run.job.plot.max_panels as usize);
        let slot = chosen.iter().enumerate().map(|(i, &c)| (c as u64, i)).collect();
        Ok(CurvePanels { x_axis, ax, lens, others, combos, chosen, slot })
    }
}

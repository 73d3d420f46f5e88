//! The observer that samples `x` and `x''` on a uniform grid while a task runs.
//!
//! The grid is the midpoints of `spectrum_samples` equal cells per forcing period,
//! `τ_i = from + (i + ½)·2π/s`: with the default stiffness (switches at `τ = 2πj` and
//! `2πj + 2πd`) and an even `s`, no sample falls on a switch, where `x''` jumps, so the samples
//! of a periodic orbit repeat exactly from period to period. Each sample is read off the step
//! that covers it (the dense output, or the closed form) and `x''` is the vector field there,
//! so recording changes neither the steps nor any strobe point.

use super::analyse::{Signals, analyse};
use super::{SignalError, SpectrumSettings, Window};
use gearbif_model::{FieldProbe, Grid, ModelParams, Step};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

/// Samples of `x` and `x''` over `periods` forcing periods from `τ = from`.
#[derive(Debug, Clone)]
pub struct SignalRecorder {
    probe: FieldProbe,
    grid: Grid,
    settings: SpectrumSettings,
    revolution: u64,
    wheel_teeth: u32,
    x: Vec<f64>,
    acceleration: Vec<f64>,
}

impl SignalRecorder {
    /// A recorder of realization `seed` of `params` for the `periods` forcing periods from
    /// `from` (the labelled periods: `from` is the strobe time that ends the transient). Fails
    /// on bad settings and on a wheel whose revolution is not a whole number of forcing periods.
    pub fn new(
        params: &ModelParams,
        seed: u64,
        from: f64,
        periods: u64,
        settings: &SpectrumSettings,
    ) -> Result<Self, SignalError> {
        let s = &params.stiffness;
        let revolution = s
            .wheel_revolution_periods()
            .ok_or(SignalError::Incommensurate(s.wheel_teeth as f64 * s.period / TAU))?;
        let per_period = settings.spectrum_samples as u64;
        // Bins per mesh order over one period are 2π/P = m/Z; the Nyquist bin is s/2.
        settings.validate(per_period as f64 / 2.0 * s.wheel_teeth as f64 / revolution as f64)?;
        let spacing = TAU / per_period as f64;
        let total = periods * per_period;
        // First index past the last: an empty grid when nothing is to be recorded.
        let grid = match total.checked_sub(1) {
            Some(last) => Grid::new(from + 0.5 * spacing, spacing, 0, last),
            None => Grid::new(from, spacing, 1, 0),
        };
        let capacity = total.min(1 << 24) as usize;
        Ok(SignalRecorder {
            probe: FieldProbe::new(params, seed, from),
            grid,
            settings: *settings,
            revolution,
            wheel_teeth: s.wheel_teeth,
            x: Vec::with_capacity(capacity),
            acceleration: Vec::with_capacity(capacity),
        })
    }

    /// Takes in one accepted step: the grid points it covers are sampled.
    pub fn step<const N: usize>(&mut self, step: &Step<'_, N>) {
        let (probe, x, a) = (&mut self.probe, &mut self.x, &mut self.acceleration);
        let _ = self.grid.sample(step, |s| {
            x.push(s.y[0]);
            a.push(probe.acceleration(s.tau, s.y[0], s.y[1]));
            ControlFlow::Continue(())
        });
    }

    /// Whole forcing periods sampled so far.
    pub fn recorded_periods(&self) -> u64 {
        self.x.len() as u64 / self.settings.spectrum_samples as u64
    }

    /// The window for a run of period `period` (if periodic), over the periods recorded.
    pub fn window(&self, period: Option<u32>) -> Result<Window, SignalError> {
        Window::choose(self.recorded_periods(), self.revolution, self.wheel_teeth, period.map(u64::from))
    }

    /// The samples `(x, x'')` of `window` (the latest `window.periods` recorded).
    pub fn samples(&self, window: &Window) -> (&[f64], &[f64]) {
        let s = self.settings.spectrum_samples as usize;
        let end = self.recorded_periods() as usize * s;
        let start = end - window.periods as usize * s;
        (&self.x[start..end], &self.acceleration[start..end])
    }

    /// The spectra and indicators of the run, whose label gave `period` (if periodic).
    pub fn finish(&self, period: Option<u32>) -> Result<Signals, SignalError> {
        let window = self.window(period)?;
        let (x, a) = self.samples(&window);
        Ok(analyse(x, a, &window, &self.settings))
    }
}

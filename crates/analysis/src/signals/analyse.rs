//! A window's spectra and indicators from its samples: what a run's row of `spectra.parquet`
//! and its indicator columns hold.

use super::indicators::{Indicators, indicators};
use super::spectrum::{Line, Spectrum};
use super::{SpectrumSettings, Window};

/// The two signals of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// The transmission error `x`.
    X,
    /// The acceleration `x''`, the vibration signal.
    Acceleration,
}

impl Signal {
    /// The name the `signal` column uses.
    pub fn as_str(self) -> &'static str {
        match self {
            Signal::X => "x",
            Signal::Acceleration => "acceleration",
        }
    }
}

/// The lines of both signals over one window, and the indicators of the acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct Signals {
    pub window: Window,
    pub x: Vec<Line>,
    pub acceleration: Vec<Line>,
    pub indicators: Indicators,
}

impl Signals {
    /// The lines of `signal`.
    pub fn lines(&self, signal: Signal) -> &[Line] {
        match signal {
            Signal::X => &self.x,
            Signal::Acceleration => &self.acceleration,
        }
    }
}

/// The spectra of `x` and `acceleration`, the window's samples, and the indicators.
pub fn analyse(x: &[f64], acceleration: &[f64], window: &Window, settings: &SpectrumSettings) -> Signals {
    let max_order = settings.spectrum_max_order;
    let lines = |s: &Spectrum| s.lines(max_order, |k| window.is_line(k));
    let sx = Spectrum::of(x, window.bins_per_order);
    let sa = Spectrum::of(acceleration, window.bins_per_order);
    Signals {
        window: *window,
        x: lines(&sx),
        acceleration: lines(&sa),
        indicators: indicators(acceleration, &sa, window, settings),
    }
}

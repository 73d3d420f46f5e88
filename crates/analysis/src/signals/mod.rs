//! Vibration signals of a trajectory, as a gear analyst reads them (SPEC §12): the order
//! spectra of the transmission error `x` and of the acceleration `x''`, and the condition
//! indicators of gear diagnostics on the acceleration (`docs/analysis.md`, "Spectra and fault
//! indicators").
//!
//! - [`SignalRecorder`] watches a run's steps and samples `x` and `x''` (the vector field at the
//!   continuous trajectory, [`gearbif_model::FieldProbe`]) on a uniform grid over the labelled
//!   periods; it changes nothing of the integration, and costs nothing when not attached;
//! - [`Window`] picks the stretch analysed: the latest whole number of wheel revolutions that is
//!   also a whole number of the orbit's periods (periodic runs), or of revolutions alone;
//! - [`Spectrum`] is the FFT of a window (`realfft`), with one-sided peak amplitudes per order
//!   of the mesh frequency; [`Window::is_line`] says which lines a row stores;
//! - [`indicators`] computes `vib_rms`, `vib_crest_factor`, `vib_kurtosis`, `fm0` and `fm4`;
//! - [`MeshForceMeter`] the time mean and the largest value of the elastic mesh force
//!   `k(τ) g(x, η)` over a stretch, for a pair's `mesh_force_*_n` and `dynamic_factor`.

mod analyse;
pub mod indicators;
mod mesh_force;
mod recorder;
pub mod spectrum;
mod window;

pub use analyse::{Signal, Signals, analyse};
pub use indicators::{Indicators, indicators};
pub use mesh_force::MeshForceMeter;
pub use recorder::SignalRecorder;
pub use spectrum::{Line, Spectrum};
pub use window::Window;

use gearbif_model::ParamError;
use serde::{Deserialize, Serialize};

/// How spectra and indicators are computed (keys for the job's `[analysis]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpectrumSettings {
    /// Samples per forcing period `2π` (the Nyquist order is half of it for `P = 2π`).
    pub spectrum_samples: u32,
    /// The analysis band in orders of the mesh frequency: the lines stored, the mesh harmonics
    /// of `fm0` and the band of `fm4`'s difference signal.
    pub spectrum_max_order: f64,
    /// `fm4` is null when the difference signal's rms is below this fraction of the band's AC
    /// rms: what is left is integration error, not a signal.
    pub difference_floor: f64,
}

impl Default for SpectrumSettings {
    fn default() -> Self {
        SpectrumSettings { spectrum_samples: 64, spectrum_max_order: 5.0, difference_floor: 1e-6 }
    }
}

impl SpectrumSettings {
    /// Checks the settings for a gear whose Nyquist order is `nyquist_order` (samples per mesh
    /// period over 2); the error names the `[analysis]` key.
    pub fn validate(&self, nyquist_order: f64) -> Result<(), ParamError> {
        let err = |key: &str, message: String| ParamError { path: format!("analysis.{key}"), message };
        if self.spectrum_samples < 4 || !self.spectrum_samples.is_multiple_of(2) {
            return Err(err(
                "spectrum_samples",
                format!("must be even and at least 4, got {}", self.spectrum_samples),
            ));
        }
        let m = self.spectrum_max_order;
        if !(m > 0.0 && m <= nyquist_order) {
            return Err(err(
                "spectrum_max_order",
                format!(
                    "must be positive and at most the Nyquist order {nyquist_order} of spectrum_samples, got {m}"
                ),
            ));
        }
        let f = self.difference_floor;
        if !(f > 0.0 && f < 1.0) {
            return Err(err("difference_floor", format!("must be in (0, 1), got {f}")));
        }
        Ok(())
    }
}

/// Why a run has no spectrum.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    #[error(transparent)]
    Settings(#[from] ParamError),
    #[error(
        "a revolution of the wheel, Z·P = {0} forcing periods, is not a whole number of them: no window is whole in both"
    )]
    Incommensurate(f64),
    #[error("{recorded} periods recorded, fewer than the {needed} of one revolution of the wheel")]
    TooShort { recorded: u64, needed: u64 },
}

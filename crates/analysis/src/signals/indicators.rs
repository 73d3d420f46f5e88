//! The condition indicators of gear diagnostics, on the acceleration over a window of whole
//! wheel revolutions (`docs/analysis.md` gives the sources):
//!
//! - `vib_rms = √⟨a²⟩`;
//! - `vib_crest_factor = max |a| / vib_rms`;
//! - `vib_kurtosis = ⟨(a − ā)⁴⟩ / ⟨(a − ā)²⟩²` (3 for a Gaussian, 1.5 for a sine);
//! - `fm0 = (max a − min a) / Σ_n A_n`, the peak-to-peak over the sum of the mesh harmonics'
//!   amplitudes (orders `n = 1 … ⌊max_order⌋`) (Stewart 1977);
//! - `fm4`: the kurtosis of the difference signal `d`, the window band-passed to
//!   `(0, max_order]` without the mesh harmonics and their first-order sidebands `n ± 1/Z`
//!   (Stewart 1977; Zakrajsek, Townsend & Decker 1993). Null when `d` is below the floor
//!   (a signal made of mesh harmonics alone has none).

use super::spectrum::Spectrum;
use super::{SpectrumSettings, Window};

/// The indicators of one window; a ratio with a zero denominator is null.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indicators {
    pub vib_rms: f64,
    pub vib_crest_factor: Option<f64>,
    pub vib_kurtosis: Option<f64>,
    pub fm0: Option<f64>,
    pub fm4: Option<f64>,
}

/// `√⟨s²⟩`.
pub fn rms(s: &[f64]) -> f64 {
    (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt()
}

/// `max |s| / rms`, null for a zero signal.
pub fn crest_factor(s: &[f64]) -> Option<f64> {
    let r = rms(s);
    (r > 0.0).then(|| s.iter().fold(0.0f64, |m, v| m.max(v.abs())) / r)
}

/// The fourth standardised moment `⟨(s − s̄)⁴⟩ / ⟨(s − s̄)²⟩²`, null for a constant signal.
pub fn kurtosis(s: &[f64]) -> Option<f64> {
    let n = s.len() as f64;
    let mean = s.iter().sum::<f64>() / n;
    let (m2, m4) = s.iter().fold((0.0, 0.0), |(m2, m4), v| {
        let d = (v - mean) * (v - mean);
        (m2 + d, m4 + d * d)
    });
    let (m2, m4) = (m2 / n, m4 / n);
    (m2 > 0.0).then(|| m4 / (m2 * m2))
}

/// The indicators of the window `samples`, whose spectrum is `spectrum`.
pub fn indicators(
    samples: &[f64],
    spectrum: &Spectrum,
    window: &Window,
    settings: &SpectrumSettings,
) -> Indicators {
    let max_order = settings.spectrum_max_order;
    let b = window.bins_per_order as usize;
    let harmonics: f64 = (1..)
        .map(|n| n * b)
        .take_while(|&k| spectrum.order(k) <= max_order)
        .map(|k| spectrum.amplitude(k))
        .sum();
    let (lo, hi) =
        samples.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let in_band = |k: u64| k > 0 && spectrum.order(k as usize) <= max_order;
    let band_power: f64 =
        (1..spectrum.bins()).filter(|&k| in_band(k as u64)).map(|k| spectrum.power(k)).sum();
    let difference = spectrum.synthesize(|k| in_band(k) && !window.is_mesh_or_sideband(k));
    let floor = settings.difference_floor * band_power.sqrt();
    Indicators {
        vib_rms: rms(samples),
        vib_crest_factor: crest_factor(samples),
        vib_kurtosis: kurtosis(samples),
        fm0: (harmonics > 0.0).then(|| (hi - lo) / harmonics),
        fm4: if rms(&difference) > floor { kurtosis(&difference) } else { None },
    }
}

//! The one-sided spectrum of a uniformly sampled window, by a real FFT (`realfft`).
//!
//! For `N` samples `s_i` with discrete Fourier coefficients `c_k = (1/N) Σ_i s_i e^{−2πi ik/N}`:
//!
//! - order 0 (DC) holds the mean `c_0` itself, signed;
//! - `0 < k < N/2`: the one-sided peak amplitude `A_k = 2 |c_k|` (a sine `A sin(…)` on bin `k`
//!   has `A_k = A`);
//! - `k = N/2` (Nyquist, `N` even): `|c_k|`.
//!
//! Parseval then reads `⟨s²⟩ = c_0² + Σ_{0<k<N/2} A_k²/2 + |c_{N/2}|²`.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

/// A spectral line: an order of the mesh frequency and its amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub order: f64,
    pub amplitude: f64,
}

/// The coefficients `c_k`, `k = 0 ..= N/2`, of one window.
#[derive(Debug, Clone)]
pub struct Spectrum {
    coefficients: Vec<Complex64>,
    samples: usize,
    bins_per_order: u64,
}

impl Spectrum {
    /// The spectrum of `samples` (at least 2), whose bin `bins_per_order` is the mesh frequency.
    pub fn of(samples: &[f64], bins_per_order: u64) -> Spectrum {
        let n = samples.len();
        assert!(n >= 2, "a spectrum needs two samples");
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut input = samples.to_vec();
        let mut coefficients = fft.make_output_vec();
        fft.process(&mut input, &mut coefficients).expect("buffers of the planned lengths");
        let scale = 1.0 / n as f64;
        for c in &mut coefficients {
            *c *= scale;
        }
        Spectrum { coefficients, samples: n, bins_per_order }
    }

    /// The number of bins, `N/2 + 1`.
    pub fn bins(&self) -> usize {
        self.coefficients.len()
    }

    /// The order of bin `k`, in multiples of the mesh frequency.
    pub fn order(&self, k: usize) -> f64 {
        k as f64 / self.bins_per_order as f64
    }

    fn is_nyquist(&self, k: usize) -> bool {
        self.samples.is_multiple_of(2) && k == self.samples / 2
    }

    /// Bin `k`'s amplitude: the signed mean at `k = 0`, else the one-sided peak amplitude.
    pub fn amplitude(&self, k: usize) -> f64 {
        let c = self.coefficients[k];
        if k == 0 {
            c.re
        } else if self.is_nyquist(k) {
            c.norm()
        } else {
            2.0 * c.norm()
        }
    }

    /// Bin `k`'s share of the mean square: `c_0²`, `A_k²/2`, or `|c_{N/2}|²`.
    pub fn power(&self, k: usize) -> f64 {
        let c = self.coefficients[k];
        if k == 0 || self.is_nyquist(k) { c.norm_sqr() } else { 2.0 * c.norm_sqr() }
    }

    /// `⟨s²⟩` from the spectrum (Parseval): the sum of [`Spectrum::power`] over all bins.
    pub fn mean_square(&self) -> f64 {
        (0..self.bins()).map(|k| self.power(k)).sum()
    }

    /// The lines up to `max_order` whose bins `keep` selects, DC included if selected.
    pub fn lines(&self, max_order: f64, keep: impl Fn(u64) -> bool) -> Vec<Line> {
        (0..self.bins())
            .take_while(|&k| self.order(k) <= max_order)
            .filter(|&k| keep(k as u64))
            .map(|k| Line { order: self.order(k), amplitude: self.amplitude(k) })
            .collect()
    }

    /// The signal made of the bins `keep` selects alone (an inverse FFT): the window band-passed
    /// or with lines removed.
    pub fn synthesize(&self, keep: impl Fn(u64) -> bool) -> Vec<f64> {
        let n = self.samples;
        let ifft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
        let mut kept: Vec<Complex64> = (0..self.bins())
            .map(|k| if keep(k as u64) { self.coefficients[k] } else { Complex64::new(0.0, 0.0) })
            .collect();
        // A real signal's DC and Nyquist coefficients are real; drop the round-off.
        kept[0].im = 0.0;
        if n.is_multiple_of(2) {
            kept[n / 2].im = 0.0;
        }
        let mut out = ifft.make_output_vec();
        ifft.process(&mut kept, &mut out).expect("buffers of the planned lengths");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_sine_on_a_bin_has_its_amplitude_and_parseval_holds() {
        let n = 640;
        let s: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / n as f64;
                0.5 + 3.0 * (TAU * 10.0 * t + 0.3).sin()
                    + 0.25 * (TAU * 37.0 * t).cos()
                    + 0.1 * (TAU * 320.0 * t).cos()
            })
            .collect();
        let sp = Spectrum::of(&s, 10);
        assert!((sp.amplitude(0) - 0.5).abs() < 1e-14);
        assert!((sp.amplitude(10) - 3.0).abs() < 1e-13 && (sp.order(10) - 1.0).abs() < 1e-15);
        assert!((sp.amplitude(37) - 0.25).abs() < 1e-13);
        assert!((sp.amplitude(320) - 0.1).abs() < 1e-13, "Nyquist: {}", sp.amplitude(320));
        assert!(sp.amplitude(11) < 1e-13);
        let ms = s.iter().map(|v| v * v).sum::<f64>() / n as f64;
        assert!((sp.mean_square() / ms - 1.0).abs() < 1e-13);
        // Synthesis of every bin gives the samples back; of bin 10 alone, the sine.
        let all = sp.synthesize(|_| true);
        assert!(all.iter().zip(&s).all(|(a, b)| (a - b).abs() < 1e-12));
        let one = sp.synthesize(|k| k == 10);
        let want = |i: usize| 3.0 * (TAU * 10.0 * i as f64 / n as f64 + 0.3).sin();
        assert!(one.iter().enumerate().all(|(i, v)| (v - want(i)).abs() < 1e-12));
    }
}

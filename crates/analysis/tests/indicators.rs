//! The fault indicators on synthetic signals whose values are known: a mesh-frequency sine
//! (crest factor √2, kurtosis 1.5, FM0 = 2, no difference signal), a sine with a periodic
//! impulse train once per wheel revolution (a broken tooth: FM4 far above 3), and a sine with
//! Gaussian noise (FM4 near 3, the value for a healthy gear in the literature).

use gearbif_analysis::signals::indicators::{crest_factor, kurtosis, rms};
use gearbif_analysis::signals::{Spectrum, SpectrumSettings, Window, indicators};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::{SQRT_2, TAU};

/// Two revolutions of a 50-tooth wheel, 64 samples per mesh period.
const WINDOW: Window = Window { periods: 100, revolution: 50, orbit_period: None, bins_per_order: 100 };
const N: usize = 100 * 64;

fn mesh_sine(amplitude: f64) -> Vec<f64> {
    (0..N).map(|i| amplitude * (TAU * i as f64 / 64.0).sin()).collect()
}

fn indicators_of(s: &[f64]) -> gearbif_analysis::signals::Indicators {
    let settings = SpectrumSettings::default();
    indicators(s, &Spectrum::of(s, WINDOW.bins_per_order), &WINDOW, &settings)
}

#[test]
fn a_sine_has_crest_factor_root_two_and_kurtosis_one_and_a_half() {
    let s = mesh_sine(2.5);
    assert!((rms(&s) - 2.5 / SQRT_2).abs() < 1e-13);
    assert!((crest_factor(&s).unwrap() - SQRT_2).abs() < 1e-13);
    assert!((kurtosis(&s).unwrap() - 1.5).abs() < 1e-13);
    let ind = indicators_of(&s);
    assert!(
        (ind.vib_crest_factor.unwrap() - SQRT_2).abs() < 1e-13
            && (ind.vib_kurtosis.unwrap() - 1.5).abs() < 1e-13
    );
    // Peak-to-peak 5 over the one mesh harmonic's amplitude 2.5.
    assert!((ind.fm0.unwrap() - 2.0).abs() < 1e-12, "{ind:?}");
    assert_eq!(ind.fm4, None, "a signal of mesh harmonics alone has no difference signal");
    assert_eq!(kurtosis(&[1.0; 8]), None);
    assert_eq!(crest_factor(&[0.0; 8]), None);
}

#[test]
fn an_impulse_once_per_revolution_makes_fm4_large() {
    let mut s = mesh_sine(1.0);
    for rev in 0..2 {
        s[rev * 50 * 64 + 17] += 4.0;
    }
    let ind = indicators_of(&s);
    assert!(ind.fm4.unwrap() > 3.0, "{ind:?}");
    assert!(ind.fm4.unwrap() > 50.0, "an impulse in the difference signal is far from Gaussian: {ind:?}");
    // The raw kurtosis barely sees two samples in 6400 (the sine's 1.5 dominates): that is why
    // FM4 takes the kurtosis of the signal without its regular meshing part.
    assert!(ind.vib_crest_factor.unwrap() > 4.0 && ind.vib_kurtosis.unwrap() < 3.0, "{ind:?}");
    let clean = indicators_of(&mesh_sine(1.0));
    assert!(ind.fm0.unwrap() > clean.fm0.unwrap());
}

#[test]
fn gaussian_noise_on_the_mesh_sine_gives_fm4_near_three() {
    let mut rng = ChaCha8Rng::seed_from_u64(1977);
    let s: Vec<f64> = mesh_sine(1.0)
        .into_iter()
        .map(|v| {
            let n: f64 = StandardNormal.sample(&mut rng);
            v + 0.1 * n
        })
        .collect();
    let ind = indicators_of(&s);
    // Band-passed to orders ≤ 5 the noise is still Gaussian: kurtosis 3 ± a few standard
    // errors (√(24/n) for n independent values, about 1000 here).
    assert!((ind.fm4.unwrap() - 3.0).abs() < 0.5, "{ind:?}");
}

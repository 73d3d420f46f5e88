//! Spectra, indicators and the mesh force of the engine's own runs, against oracles: the
//! closed-form periodic solution of the linear (never separating) gear, the period-3 orbit's
//! lines at multiples of 1/3 only, a broken tooth's sidebands at multiples of 1/Z, Parseval,
//! the mean of Eq. (1) for the mesh force, and the invariance of all of it to the method.

use gearbif_analysis::detect_period;
use gearbif_analysis::signals::{Line, MeshForceMeter, SignalRecorder, Spectrum, SpectrumSettings};
use gearbif_model::{
    FaultParams, Integrator, ModelParams, RunSpec, Sample, Step, TrajectoryObserver, simulate,
};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

struct Watch {
    recorder: SignalRecorder,
    force: MeshForceMeter,
    strobe: Vec<[f64; 2]>,
    ends: Vec<(f64, [f64; 2])>,
}

impl TrajectoryObserver<2> for Watch {
    fn strobe(&mut self, s: Sample<2>) -> ControlFlow<()> {
        self.strobe.push(s.y);
        ControlFlow::Continue(())
    }
    fn step(&mut self, step: &Step<'_, 2>) -> ControlFlow<()> {
        self.recorder.step(step);
        self.force.step(step);
        self.ends.push((step.t1(), step.y1()));
        ControlFlow::Continue(())
    }
}

/// A run of `record` periods after `transient`, with the signals recorded over the record.
fn run(
    p: &ModelParams,
    x0: f64,
    v0: f64,
    transient: u64,
    record: u64,
    method: Integrator,
    settings: &SpectrumSettings,
) -> Watch {
    let spec = RunSpec { x0, v0, transient, record, section_phase: 0.0, escape: 1e6 };
    let (from, to) = (transient as f64 * TAU, (transient + record) as f64 * TAU);
    let mut w = Watch {
        recorder: SignalRecorder::new(p, 0, from, record, settings).unwrap(),
        force: MeshForceMeter::new(p, 0, from, to),
        strobe: Vec::new(),
        ends: Vec::new(),
    };
    let end = simulate::<2, _>(p, 0, &spec, method, &mut w);
    assert_eq!(end.status.as_str(), "ok");
    w
}

fn linear_gear() -> ModelParams {
    ModelParams { b0: 20.0, ..ModelParams::default() }
}

fn with_fault(p: &ModelParams, teeth: Vec<u32>, severity: f64) -> ModelParams {
    let mut p = p.clone();
    p.stiffness.fault = FaultParams { teeth, severity, ..Default::default() };
    p
}

/// The largest amplitude of a line of nonzero order.
fn largest(lines: &[Line]) -> f64 {
    lines.iter().filter(|l| l.order > 0.0).fold(0.0, |m, l| m.max(l.amplitude.abs()))
}

/// The same orders, and amplitudes within `tol` of the largest line.
fn same_lines(a: &[Line], b: &[Line], tol: f64) {
    let top = largest(a);
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        assert_eq!(p.order, q.order);
        assert!(
            (p.amplitude - q.amplitude).abs() < tol * top,
            "order {}: {} vs {}",
            p.order,
            p.amplitude,
            q.amplitude
        );
    }
}

fn is_multiple(order: f64, of: f64) -> bool {
    let q = order / of;
    (q - q.round()).abs() < 1e-9
}

#[path = "support/closed_form.rs"]
mod closed_form;

#[test]
fn the_linear_gears_period_one_orbit_has_whole_orders_at_the_closed_form_amplitudes() {
    let p = linear_gear();
    let settings = SpectrumSettings::default();
    let w = run(&p, 12.0, 0.0, 300, 100, Integrator::exact(), &settings);
    let (x, _) = w.recorder.samples(&w.recorder.window(Some(1)).unwrap());
    assert!(
        x.iter().all(|&v| v > 1.0),
        "the teeth never separate: min x = {}",
        x.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    let sig = w.recorder.finish(Some(1)).unwrap();
    assert_eq!((sig.window.periods, sig.window.orbit_period), (100, Some(1)));
    let cf = closed_form::Linear::new(&p);
    for signal in [&sig.x, &sig.acceleration] {
        let top = largest(signal);
        for l in signal.iter().filter(|l| !is_multiple(l.order, 1.0)) {
            assert!(l.amplitude < 1e-10 * top, "order {}: {} of {top}", l.order, l.amplitude);
        }
    }
    let top = largest(&sig.x);
    for l in sig.x.iter().filter(|l| is_multiple(l.order, 1.0)) {
        let want = cf.sampled_amplitude(l.order.round() as i64, settings.spectrum_samples as i64);
        assert!(
            (l.amplitude - want).abs() < 1e-9 * top,
            "order {}: {} vs closed form {want}",
            l.order,
            l.amplitude
        );
        // The aliases are small: the sampled line is nearly the Fourier coefficient itself,
        // 2|c_n| (the mean c_0 at order 0).
        let n = l.order.round() as i64;
        let cn = if n == 0 { cf.coefficient(0).re } else { 2.0 * cf.coefficient(n).norm() };
        assert!((l.amplitude - cn).abs() < 1e-4 * top, "order {}: {} vs 2|c_n| = {cn}", l.order, l.amplitude);
    }
    assert!(sig.x.iter().filter(|l| l.order == 1.0).all(|l| l.amplitude > 0.1 * top));
}

/// The period of the strobe sequence (a revolution's multiple for a faulty wheel).
fn period_of(w: &Watch) -> Option<u32> {
    detect_period(&w.strobe, 64, 1e-9)
        .or_else(|| gearbif_analysis::detect_revolution_period(&w.strobe, 50, 1e-9))
        .map(|p| p as u32)
}

#[test]
fn the_period_3_orbit_has_lines_at_multiples_of_a_third_only() {
    let w =
        run(&ModelParams::default(), -9.0, 1.0, 500, 300, Integrator::exact(), &SpectrumSettings::default());
    assert_eq!(period_of(&w), Some(3));
    let sig = w.recorder.finish(Some(3)).unwrap();
    assert_eq!((sig.window.periods, sig.window.orbit_period, sig.window.bins_per_order), (300, Some(3), 300));
    for (name, lines) in [("x", &sig.x), ("acceleration", &sig.acceleration)] {
        let top = largest(lines);
        let thirds = lines.iter().filter(|l| is_multiple(l.order, 1.0 / 3.0)).count();
        assert_eq!(thirds, 16, "{name}: orders 0, 1/3, …, 5");
        for l in lines {
            if is_multiple(l.order, 1.0 / 3.0) {
                continue;
            }
            assert!(is_multiple(l.order, 1.0 / 50.0), "{name}: order {} is not a stored line", l.order);
            assert!(l.amplitude < 1e-10 * top, "{name}: order {}: {:e} of {top}", l.order, l.amplitude);
        }
        // The subharmonics are there: the orbit is not mesh-periodic.
        let third = lines.iter().find(|l| (l.order - 1.0 / 3.0).abs() < 1e-12).unwrap();
        assert!(third.amplitude > 1e-2 * top, "{name}: 1/3 at {}", third.amplitude);
    }
    // And every bin of the FFT up to the Nyquist order, not only the stored ones.
    let (_, a) = w.recorder.samples(&sig.window);
    let sp = Spectrum::of(a, sig.window.bins_per_order);
    let top = (1..sp.bins()).map(|k| sp.amplitude(k)).fold(0.0, f64::max);
    for k in (1..sp.bins()).filter(|k| k % 100 != 0) {
        assert!(sp.amplitude(k) < 1e-10 * top, "bin {k}: {:e}", sp.amplitude(k));
    }
}

#[test]
fn a_broken_tooth_adds_sidebands_at_multiples_of_one_over_z() {
    let settings = SpectrumSettings::default();
    let ideal = run(&linear_gear(), 12.0, 0.0, 300, 150, Integrator::exact(), &settings);
    let faulty =
        run(&with_fault(&linear_gear(), vec![0], 0.2), 12.0, 0.0, 300, 150, Integrator::exact(), &settings);
    assert_eq!((period_of(&ideal), period_of(&faulty)), (Some(1), Some(50)));
    let (ideal, faulty) =
        (ideal.recorder.finish(Some(1)).unwrap(), faulty.recorder.finish(Some(50)).unwrap());
    assert!(
        faulty.x.iter().all(|l| is_multiple(l.order, 1.0 / 50.0)),
        "every stored line is at a multiple of 1/Z"
    );
    for (i, f) in [(&ideal.x, &faulty.x), (&ideal.acceleration, &faulty.acceleration)] {
        let (top_i, top_f) = (largest(i), largest(f));
        let at =
            |lines: &[Line], o: f64| lines.iter().find(|l| (l.order - o).abs() < 1e-12).unwrap().amplitude;
        for o in [1.0 - 1.0 / 50.0, 1.0 + 1.0 / 50.0, 2.0 - 2.0 / 50.0, 1.0 + 3.0 / 50.0, 3.0 + 1.0 / 50.0] {
            assert!(at(i, o) < 1e-10 * top_i, "ideal: {o}: {:e}", at(i, o));
            assert!(at(f, o) > 1e-5 * top_f, "faulty: a sideband at {o}: {:e} of {top_f}", at(f, o));
        }
    }
}

#[test]
fn parseval_holds_over_the_stored_lines_of_a_periodic_window_and_over_every_bin() {
    // With the band up to the Nyquist order, the stored lines of a periodic window hold all its
    // energy: ⟨s²⟩ = c_0² + Σ A²/2 (+ the Nyquist bin's |c|²).
    let all = SpectrumSettings { spectrum_max_order: 32.0, ..SpectrumSettings::default() };
    let w = run(&ModelParams::default(), -9.0, 1.0, 500, 150, Integrator::exact(), &all);
    let sig = w.recorder.finish(Some(3)).unwrap();
    let (x, a) = w.recorder.samples(&sig.window);
    let mean_square = |s: &[f64]| s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64;
    for (name, samples, lines) in [("x", x, &sig.x), ("acceleration", a, &sig.acceleration)] {
        let nyquist = samples.len() / 2;
        let from_lines: f64 = lines
            .iter()
            .map(|l| {
                let k = (l.order * sig.window.bins_per_order as f64).round() as usize;
                if k == 0 || k == nyquist {
                    l.amplitude * l.amplitude
                } else {
                    l.amplitude * l.amplitude / 2.0
                }
            })
            .sum();
        let ms = mean_square(samples);
        assert!((from_lines / ms - 1.0).abs() < 1e-9, "{name}: lines {from_lines} vs ⟨s²⟩ {ms}");
    }
    // Any window, periodic or not: over every bin.
    let chaotic =
        run(&ModelParams::default(), -9.0, -1.0, 100, 100, Integrator::exact(), &SpectrumSettings::default());
    assert_eq!(period_of(&chaotic), None);
    let sig = chaotic.recorder.finish(None).unwrap();
    let (_, a) = chaotic.recorder.samples(&sig.window);
    let sp = Spectrum::of(a, sig.window.bins_per_order);
    assert!((sp.mean_square() / mean_square(a) - 1.0).abs() < 1e-12);
}

#[test]
fn fm4_separates_a_broken_tooth_from_the_ideal_gear() {
    let settings = SpectrumSettings::default();
    let indicators = |p: &ModelParams, x0: f64, v0: f64| {
        let w = run(p, x0, v0, 500, 300, Integrator::exact(), &settings);
        w.recorder.finish(period_of(&w)).unwrap().indicators
    };
    // A loaded gear (B0 = 20): the ideal one's acceleration is made of mesh harmonics alone,
    // so it has no difference signal; one broken tooth at severity 1 makes it impulsive.
    let ideal = indicators(&linear_gear(), 12.0, 0.0);
    let faulty = indicators(&with_fault(&linear_gear(), vec![0], 1.0), 12.0, 0.0);
    assert_eq!(ideal.fm4, None);
    assert!(faulty.fm4.unwrap() > 10.0, "{faulty:?}");
    assert!(faulty.fm0.unwrap() > ideal.fm0.unwrap() && faulty.vib_crest_factor > ideal.vib_crest_factor);
    // The paper's gear from [−9, 1]: the tooth breaks the period-3 orbit up, and fm4 rises
    // past the Gaussian 3 (docs/analysis.md: on the chaotic attractor it does not separate).
    let ideal = indicators(&ModelParams::default(), -9.0, 1.0);
    let faulty = indicators(&with_fault(&ModelParams::default(), vec![0], 1.0), -9.0, 1.0);
    assert!(ideal.fm4.unwrap() < 3.0 && faulty.fm4.unwrap() > 3.0, "{ideal:?} vs {faulty:?}");
}

#[test]
fn the_mean_mesh_force_is_the_mean_of_the_equation_of_motion() {
    // Integrating Eq. (1) over [τ0, τ1] of length T: ⟨k g⟩ = B0 + B1 (sin(τ1+Θ) − sin(τ0+Θ))/T
    // − ω² Δv/T − 2ζω Δx/T, whatever the motion. Here on the chaotic attractor.
    let p = ModelParams::default();
    let (transient, record) = (100, 60);
    let w = run(&p, -9.0, -1.0, transient, record, Integrator::exact(), &SpectrumSettings::default());
    let (t0, t1) = (transient as f64 * TAU, (transient + record) as f64 * TAU);
    let state_at = |t: f64| w.ends.iter().find(|(te, _)| *te == t).unwrap().1;
    let (y0, y1) = (state_at(t0), state_at(t1));
    let len = t1 - t0;
    let want = p.b0 + p.b1 * ((t1 + p.theta).sin() - (t0 + p.theta).sin()) / len
        - p.omega * p.omega * (y1[1] - y0[1]) / len
        - 2.0 * p.zeta * p.omega * (y1[0] - y0[0]) / len;
    let f = w.force.finish().unwrap();
    assert!((f.mean - want).abs() < 1e-10, "⟨k g⟩ = {} vs {want}", f.mean);
    assert!((f.mean - 1.0).abs() > 1e-4, "the boundary terms matter on a chaotic stretch: {}", f.mean);
    // The largest force against a fine sampling of k(τ) g(x) along the run's own steps.
    let fine = run(
        &p,
        -9.0,
        -1.0,
        transient,
        record,
        Integrator::exact(),
        &SpectrumSettings { spectrum_samples: 4096, spectrum_max_order: 5.0, ..SpectrumSettings::default() },
    );
    // The samples are the window's periods, the latest ones (not the first of a longer record),
    // so the largest force is compared over the same stretch: that of a run of the same
    // trajectory recording just those periods.
    let window = fine.recorder.window(None).unwrap();
    let (x, _) = fine.recorder.samples(&window);
    let skip = record - window.periods;
    let from = (transient + skip) as f64 * TAU;
    let same = run(
        &p,
        -9.0,
        -1.0,
        transient + skip,
        window.periods,
        Integrator::exact(),
        &SpectrumSettings::default(),
    );
    let max = same.force.finish().unwrap().max;
    assert!(f.max >= max, "the stretch's largest force is at most the whole record's");
    let mut probe = gearbif_model::FieldProbe::new(&p, 0, from);
    let dt = TAU / 4096.0;
    let sampled = x
        .iter()
        .enumerate()
        .map(|(i, &xi)| probe.elastic_force(from + (i as f64 + 0.5) * dt, xi))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(max >= sampled && max - sampled < 1e-3 * max, "max k g = {max} vs sampled {sampled}");
}

#[test]
fn signals_do_not_depend_on_the_method_nor_change_a_strobe_point() {
    let settings = SpectrumSettings::default();
    let p = with_fault(&ModelParams::default(), vec![0, 1], 0.1);
    let exact = run(&p, -9.0, 1.0, 400, 450, Integrator::exact(), &settings);
    let dopri = run(&p, -9.0, 1.0, 400, 450, Integrator::dopri5(1e-11, 1e-11), &settings);
    assert_eq!((period_of(&exact), period_of(&dopri)), (Some(150), Some(150)));
    let (e, d) = (exact.recorder.finish(Some(150)).unwrap(), dopri.recorder.finish(Some(150)).unwrap());
    same_lines(&e.x, &d.x, 1e-6);
    same_lines(&e.acceleration, &d.acceleration, 1e-6);
    let (ie, id) = (e.indicators, d.indicators);
    assert!(
        (ie.vib_rms / id.vib_rms - 1.0).abs() < 1e-6
            && (ie.fm4.unwrap() / id.fm4.unwrap() - 1.0).abs() < 1e-4
    );
    // The recorder only reads the steps: the strobe points are those of a run without it.
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 400, record: 450, section_phase: 0.0, escape: 1e6 };
    let mut bare = Vec::new();
    simulate::<2, _>(&p, 0, &spec, Integrator::dopri5(1e-11, 1e-11), &mut |s: Sample<2>| {
        bare.push(s.y);
        ControlFlow::Continue(())
    });
    assert_eq!(bare, dopri.strobe);
}

#[test]
fn the_sample_rate_changes_the_low_orders_by_their_aliases_only() {
    let coarse =
        run(&ModelParams::default(), -9.0, 1.0, 500, 150, Integrator::exact(), &SpectrumSettings::default());
    let fine = run(
        &ModelParams::default(),
        -9.0,
        1.0,
        500,
        150,
        Integrator::exact(),
        &SpectrumSettings { spectrum_samples: 256, ..SpectrumSettings::default() },
    );
    let (c, f) = (coarse.recorder.finish(Some(3)).unwrap(), fine.recorder.finish(Some(3)).unwrap());
    same_lines(&c.x, &f.x, 1e-4);
    let (ic, ifi) = (c.indicators, f.indicators);
    assert!((ic.vib_rms / ifi.vib_rms - 1.0).abs() < 1e-2, "{ic:?} vs {ifi:?}");
    assert!((ic.fm0.unwrap() / ifi.fm0.unwrap() - 1.0).abs() < 5e-2, "{ic:?} vs {ifi:?}");
}

#[test]
fn a_window_needs_a_whole_revolution_and_a_commensurate_wheel() {
    let p = ModelParams::default();
    let w = run(&p, -9.0, 1.0, 10, 40, Integrator::exact(), &SpectrumSettings::default());
    assert!(w.recorder.finish(None).is_err(), "40 periods are not a revolution of 50");
    let mut odd = p.clone();
    odd.stiffness.period = 0.8 * std::f64::consts::PI;
    odd.stiffness.wheel_teeth = 49;
    assert!(SignalRecorder::new(&odd, 0, 0.0, 100, &SpectrumSettings::default()).is_err());
    let bad = SpectrumSettings { spectrum_max_order: 40.0, ..SpectrumSettings::default() };
    let e = SignalRecorder::new(&p, 0, 0.0, 100, &bad).unwrap_err();
    assert!(e.to_string().starts_with("analysis.spectrum_max_order"), "{e}");
}

/// The floor of `fm4`: on a mesh-periodic orbit the difference signal is integration error
/// alone, some 1e-12 of the band at every tolerance (the numerical orbit repeats), far below the
/// floor (1e-6), so `fm4` is null whatever the tolerance; without the floor it would be the
/// kurtosis of round-off, a number that changes with the tolerance.
#[test]
fn fm4_is_null_on_a_mesh_periodic_orbit_at_every_tolerance() {
    for tol in [1e-6, 1e-8, 1e-10] {
        let w = run(
            &linear_gear(),
            12.0,
            0.0,
            300,
            100,
            Integrator::dopri5(tol, tol),
            &SpectrumSettings::default(),
        );
        let sig = w.recorder.finish(Some(1)).unwrap();
        let (_, a) = w.recorder.samples(&sig.window);
        let sp = Spectrum::of(a, sig.window.bins_per_order);
        let in_band = |k: usize| k > 0 && sp.order(k) <= 5.0;
        let band: f64 = (0..sp.bins()).filter(|&k| in_band(k)).map(|k| sp.power(k)).sum();
        let rest: f64 = (0..sp.bins())
            .filter(|&k| in_band(k) && !sig.window.is_mesh_or_sideband(k as u64))
            .map(|k| sp.power(k))
            .sum();
        assert!(
            (rest / band).sqrt() < 1e-9,
            "tol {tol}: difference rms {:e} of the band",
            (rest / band).sqrt()
        );
        assert_eq!(sig.indicators.fm4, None, "tol {tol}");
    }
}

//! Response features over the continuous trajectory (SPEC §10), checked against independent
//! oracles: the closed-form steady state of the linear case, and the edge crossings logged by a
//! wrapper around the gear's own state events in a separate integration, not by the meter.

use gearbif_analysis::{MapperSettings, Response, Watch, map_trajectory};
use gearbif_model::{Contact, Gear, ModelParams, Regime, RunSpec, StiffnessParams};
use gearbif_ode::{Dense, Options, System, integrate};
use std::f64::consts::TAU;
use std::ops::ControlFlow;

const TRANSIENT: u64 = 300;
const LABELLED: u64 = 200;

fn opts() -> Options {
    Options { rtol: 1e-10, atol: 1e-10, ..Options::default() }
}

fn response_of(p: &ModelParams, x0: f64, v0: f64) -> Response {
    let spec = RunSpec { x0, v0, transient: TRANSIENT, record: 0, section_phase: 0.0, escape: 1e6 };
    let settings =
        MapperSettings { lyapunov: false, label_periods: LABELLED, window: 0, ..MapperSettings::default() };
    let m = map_trajectory(
        p,
        0,
        &spec,
        opts(),
        &settings,
        Watch { early_stop: None, references: &[] },
        |_, _, _| {},
    );
    m.response.expect("the labelled periods ran")
}

/// The gear, logging the piece it enters at every state event.
struct Logged {
    gear: Gear<2>,
    log: Vec<(f64, Contact)>,
}

impl System<2> for Logged {
    fn rhs(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        self.gear.rhs(t, y, dy)
    }
    fn next_time_event(&mut self, t: f64) -> Option<f64> {
        self.gear.next_time_event(t)
    }
    fn apply_time_event(&mut self, t: f64, y: &mut [f64; 2]) -> ControlFlow<()> {
        self.gear.apply_time_event(t, y)
    }
    fn event_count(&self) -> usize {
        self.gear.event_count()
    }
    fn event(&self, i: usize, t: f64, y: &[f64; 2]) -> f64 {
        self.gear.event(i, t, y)
    }
    fn event_rate(&self, i: usize, t: f64, y: &[f64; 2], dy: &[f64; 2]) -> Option<f64> {
        self.gear.event_rate(i, t, y, dy)
    }
    fn apply_state_event(&mut self, i: usize, t: f64, y: &mut [f64; 2]) -> ControlFlow<()> {
        let flow = self.gear.apply_state_event(i, t, y);
        self.log.push((t, self.gear.contact()));
        flow
    }
}

/// What an independent integration's event log says of the labelled periods: entries into
/// drive and back contact, the time on each piece, and `x`'s range sampled finely.
struct EventLog {
    entries: [u64; 2],
    time: [f64; 3],
    sampled: (f64, f64),
    strobe: (f64, f64),
}

/// The log over the last `periods` labelled periods (the whole orbits a periodic run is
/// measured over).
fn event_log(p: &ModelParams, x0: f64, v0: f64, periods: f64) -> EventLog {
    let to = (TRANSIENT + LABELLED) as f64 * TAU;
    let from = to - periods * TAU;
    let mut sys = Logged { gear: Gear::new(p, 0, 0.0, x0), log: Vec::new() };
    let mut sampled = (f64::INFINITY, f64::NEG_INFINITY);
    let mut observe = |d: &Dense<2>| {
        if d.t0() >= from {
            for k in 0..=64 {
                let x = d.at_theta(k as f64 / 64.0 * d.theta(d.t1()))[0];
                sampled = (sampled.0.min(x), sampled.1.max(x));
            }
        }
        ControlFlow::Continue(())
    };
    let start = Contact::of(x0, p.eta);
    integrate(&mut sys, 0.0, [x0, v0], to, &opts(), &mut observe);
    let slot = |c: Contact| match c {
        Contact::Drive => 0,
        Contact::Gap => 1,
        Contact::Back => 2,
    };
    let (mut entries, mut time) = ([0u64; 2], [0.0; 3]);
    // Walk the pieces: (start time, piece), clipped to the labelled periods.
    let mut pieces = vec![(0.0, start)];
    pieces.extend(sys.log.iter().copied());
    for (k, &(t, c)) in pieces.iter().enumerate() {
        let end = pieces.get(k + 1).map_or(to, |e| e.0);
        let (a, b) = (t.max(from), end.min(to));
        if b > a {
            time[slot(c)] += b - a;
        }
        if k > 0 && (from..to).contains(&t) && c != Contact::Gap {
            entries[usize::from(c == Contact::Back)] += 1;
        }
    }
    // Strobe points over the labelled periods, from a second run (the range the strobe alone gives).
    let spec = RunSpec { x0, v0, transient: TRANSIENT, record: LABELLED, section_phase: 0.0, escape: 1e6 };
    let mut strobe = (f64::INFINITY, f64::NEG_INFINITY);
    gearbif_model::simulate::<2, _>(p, 0, &spec, &opts(), &mut |s: gearbif_model::Sample<2>| {
        strobe = (strobe.0.min(s.y[0]), strobe.1.max(s.y[0]));
        ControlFlow::Continue(())
    });
    EventLog { entries, time, sampled, strobe }
}

fn assert_fractions_sum_to_one(r: &Response) {
    let sum = r.contact_fraction + r.gap_fraction + r.back_fraction;
    assert!((sum - 1.0).abs() < 1e-12, "fractions sum to {sum}");
    assert!([r.contact_fraction, r.gap_fraction, r.back_fraction].iter().all(|f| (0.0..=1.0).contains(f)));
    // A periodic run is measured over the whole orbits of its settled end: here every labelled
    // period has settled, so the largest multiple of its period in them.
    let whole = r.periods.round();
    assert!(
        (r.periods - whole).abs() < 1e-9 && whole <= LABELLED as f64 && whole > LABELLED as f64 - 64.0,
        "{}",
        r.periods
    );
}

/// Checks the meter against the event log of an independent integration.
fn check_against_event_log(p: &ModelParams, x0: f64, v0: f64, regime: Regime) -> Response {
    let r = response_of(p, x0, v0);
    assert_fractions_sum_to_one(&r);
    let periods = r.periods.round();
    let log = event_log(p, x0, v0, periods);
    assert_eq!(r.regime, regime, "{r:?}");
    assert_eq!((r.impacts_drive * periods).round() as u64, log.entries[0], "drive impacts: {r:?}");
    assert_eq!((r.impacts_back * periods).round() as u64, log.entries[1], "back impacts: {r:?}");
    let total = periods * TAU;
    for (got, want) in [r.contact_fraction, r.gap_fraction, r.back_fraction].iter().zip(log.time) {
        assert!((got - want / total).abs() < 1e-7, "fraction {got} vs the event log's {}", want / total);
    }
    // The continuous extrema: never inside the finely sampled range, barely beyond it, and
    // beyond what the strobe points alone show.
    assert!(
        r.x_min <= log.sampled.0 + 1e-9 && r.x_min > log.sampled.0 - 1e-3,
        "{} vs {:?}",
        r.x_min,
        log.sampled
    );
    assert!(
        r.x_max >= log.sampled.1 - 1e-9 && r.x_max < log.sampled.1 + 1e-3,
        "{} vs {:?}",
        r.x_max,
        log.sampled
    );
    assert!(r.x_min < log.strobe.0 - 0.1 && r.x_max > log.strobe.1 + 0.1, "{r:?} vs strobe {:?}", log.strobe);
    r
}

#[test]
fn the_period_3_orbit_is_double_sided_with_crossings_as_the_event_log_counts_them() {
    let r = check_against_event_log(&ModelParams::default(), -9.0, 1.0, Regime::DoubleSided);
    assert!(r.back_fraction > 0.1 && r.impacts_back > 0.5, "{r:?}");
}

#[test]
fn a_weakly_forced_orbit_is_single_sided_with_crossings_as_the_event_log_counts_them() {
    let p = ModelParams { b1: 2.0, ..ModelParams::default() };
    let r = check_against_event_log(&p, 1.0, 0.0, Regime::SingleSided);
    assert_eq!((r.back_fraction, r.impacts_back), (0.0, 0.0));
    assert!(r.gap_fraction > 0.1 && r.impacts_drive > 0.4, "{r:?}");
}

#[test]
fn a_large_preload_never_separates_the_teeth() {
    let p = ModelParams { b0: 20.0, ..ModelParams::default() };
    let r = check_against_event_log(&p, 20.0, 0.0, Regime::NoImpact);
    assert_eq!((r.contact_fraction, r.gap_fraction, r.back_fraction), (1.0, 0.0, 0.0));
    assert_eq!((r.impacts_drive, r.impacts_back), (0.0, 0.0));
    assert!(r.x_min > 0.0);
}

#[test]
fn x_rms_of_the_linear_period_1_orbit_matches_its_closed_form() {
    // Constant stiffness k and no separation: x'' + (2ζ/ω)x' + (k/ω²)x = (B0 + B1 cos τ)/ω² has
    // the steady state x = B0/k + A cos(τ − φ), A = (B1/ω²)/√((k/ω² − 1)² + (2ζ/ω)²), so
    // ⟨x⟩ = B0/k, ⟨x²⟩ = (B0/k)² + A²/2 and x ranges over B0/k ± A.
    let k = 0.8;
    let stiffness = StiffnessParams { k_max: k, k_min: k, ..StiffnessParams::default() };
    let p = ModelParams { b0: 10.0, stiffness, ..ModelParams::default() };
    let w2 = p.omega * p.omega;
    let a = (p.b1 / w2) / ((k / w2 - 1.0).powi(2) + (2.0 * p.zeta / p.omega).powi(2)).sqrt();
    let mean = p.b0 / k;
    let r = response_of(&p, mean, 0.0);
    assert_eq!(r.regime, Regime::NoImpact);
    let rms = (mean * mean + a * a / 2.0).sqrt();
    assert!((r.x_rms - rms).abs() < 1e-8, "x_rms {} vs {rms}", r.x_rms);
    assert!((r.x_mean - mean).abs() < 1e-8, "x_mean {} vs {mean}", r.x_mean);
    assert!((r.x_min - (mean - a)).abs() < 1e-8 && (r.x_max - (mean + a)).abs() < 1e-8, "{r:?}, A = {a}");
}

//! The meshing stiffness k(τ) against its definition (SPEC §1) at hand-checked instants, for
//! every fault kind and noise mode, and the reproducibility of its seeded switch lists.

use gearbif_model::stiffness::value_at;
use gearbif_model::{FaultKind, FaultParams, NoiseMode, Segment, StiffnessParams, StiffnessStream};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::TAU;

const P: f64 = TAU;
const HIGH: f64 = 0.6 * TAU; // d·P

fn pieces(p: &StiffnessParams, seed: u64, periods: f64) -> Vec<Segment> {
    StiffnessStream::pieces_until(p, seed, periods * P)
}

fn k(pieces: &[Segment], tau: f64) -> f64 {
    value_at(pieces, tau).expect("covered")
}

fn faulty(teeth: Vec<u32>, kind: FaultKind, severity: f64) -> StiffnessParams {
    StiffnessParams { fault: FaultParams { teeth, kind, severity }, ..StiffnessParams::default() }
}

#[test]
fn ideal_gear_is_a_rectangular_wave() {
    let s = pieces(&StiffnessParams::default(), 7, 5.0);
    for j in 0..5 {
        let t = j as f64 * P;
        assert_eq!(k(&s, t), 1.0, "k rises to k_max at τ_j (right-continuous)");
        assert_eq!(k(&s, t + 0.5 * HIGH), 1.0);
        assert_eq!(k(&s, t + HIGH), 0.5, "then k_min after d·P");
        assert_eq!(k(&s, t + P - 1e-9), 0.5);
    }
    // Switches are exactly at j·P and j·P + d·P.
    let switches: Vec<f64> = s.iter().map(|p| p.end).take(4).collect();
    assert_eq!(switches, vec![HIGH, P, P + HIGH, 2.0 * P]);
}

#[test]
fn ideal_gear_parameters_move_the_switches() {
    let p =
        StiffnessParams { duty: 0.3, k_max: 2.0, k_min: 0.25, phase: 1.0, period: 3.0, ..Default::default() };
    let s = StiffnessStream::pieces_until(&p, 0, 20.0);
    assert_eq!(k(&s, 0.5), 0.25, "before the first cycle at φ = 1: single contact");
    assert_eq!(k(&s, 1.0), 2.0);
    assert_eq!(k(&s, 1.0 + 0.9 - 1e-12), 2.0);
    assert_eq!(k(&s, 1.0 + 0.9 + 1e-12), 0.25);
    assert_eq!(k(&s, 4.0 + 0.1), 2.0);
}

#[test]
fn one_missing_pulse_loses_its_high_phase_once_per_revolution() {
    let s = pieces(&faulty(vec![0], FaultKind::MissingPulse, 1.0), 0, 102.0);
    // Tooth 0 meshes in cycles 0, 50, 100: no high phase there.
    for j in [0.0, 50.0, 100.0] {
        assert_eq!(k(&s, j * P + 0.1), 0.5, "cycle {j}");
    }
    for j in [1.0, 49.0, 51.0, 99.0, 101.0] {
        assert_eq!(k(&s, j * P + 0.1), 1.0, "cycle {j}");
    }
    // Severity scales the loss: k_hi − s·(k_hi − k_min).
    let s = pieces(&faulty(vec![0], FaultKind::MissingPulse, 0.4), 0, 2.0);
    assert!((k(&s, 0.1) - (1.0 - 0.4 * 0.5)).abs() < 1e-15);
    assert_eq!(k(&s, HIGH + 0.1), 0.5);
}

#[test]
fn two_neighbouring_missing_pulses() {
    let s = pieces(&faulty(vec![0, 1], FaultKind::MissingPulse, 1.0), 0, 53.0);
    for j in [0.0, 1.0, 50.0, 51.0] {
        assert_eq!(k(&s, j * P + 0.1), 0.5, "cycle {j}");
    }
    for j in [2.0, 49.0, 52.0] {
        assert_eq!(k(&s, j * P + 0.1), 1.0, "cycle {j}");
    }
}

#[test]
fn one_missing_tooth_leaves_a_window_without_contact() {
    let s = pieces(&faulty(vec![0], FaultKind::MissingTooth, 1.0), 0, 3.0);
    // Cycle 0: teeth 49 and 0 would share the high phase; 0 is missing → single contact.
    assert_eq!(k(&s, 0.1), 0.5);
    // Then tooth 0 alone would carry the load → no contact at all.
    assert_eq!(k(&s, HIGH + 0.1), 0.0);
    // Cycle 1: teeth 0 and 1 → only 1 → single contact; then 1 alone → single contact.
    assert_eq!(k(&s, P + 0.1), 0.5);
    assert_eq!(k(&s, P + HIGH + 0.1), 0.5);
    // Cycle 2 is whole again.
    assert_eq!(k(&s, 2.0 * P + 0.1), 1.0);
    assert_eq!(k(&s, 2.0 * P + HIGH + 0.1), 0.5);
}

#[test]
fn two_missing_teeth_leave_a_longer_window_without_contact() {
    let s = pieces(&faulty(vec![0, 1], FaultKind::MissingTooth, 1.0), 0, 4.0);
    let expect = [
        (0.1, 0.5),            // teeth 49, 0: only 49
        (HIGH + 0.1, 0.0),     // tooth 0 alone: missing
        (P + 0.1, 0.0),        // teeth 0, 1: both missing
        (P + HIGH + 0.1, 0.0), // tooth 1 alone: missing
        (2.0 * P + 0.1, 0.5),  // teeth 1, 2: only 2
        (2.0 * P + HIGH + 0.1, 0.5),
        (3.0 * P + 0.1, 1.0),
    ];
    for (tau, want) in expect {
        assert_eq!(k(&s, tau), want, "τ = {tau}");
    }
}

/// The documented draw order: stream 0 gives ε, stream 1 gives ξ, one draw per cycle from
/// cycle j0 = floor(−φ/P) − 2 on (here j0 = −2).
fn draws(seed: u64, stream: u64, n: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

#[test]
fn pitch_noise_per_cycle_follows_the_documented_stream() {
    let sigma = 0.1;
    let p = StiffnessParams { sigma_delta: Some(sigma), ..Default::default() };
    let s = pieces(&p, 42, 30.0);
    let eps = draws(42, 0, 40);
    // Cycle j's start is j·P + σ ε_j (no overlaps at this σ), and its high phase lasts d·P.
    let high: Vec<&Segment> = s.iter().filter(|p| p.k == 1.0).collect();
    for (j, piece) in high.iter().enumerate().skip(1).take(25) {
        let start = j as f64 * P + sigma * eps[j + 2];
        assert!((piece.start - start).abs() < 1e-12, "cycle {j}: {} vs {start}", piece.start);
        assert!((piece.end - piece.start - HIGH).abs() < 1e-12);
    }
}

#[test]
fn relative_pitch_noise_has_the_right_spread_and_never_overlaps() {
    let p = StiffnessParams { sigma_delta_rel: Some(0.3), ..Default::default() };
    let s = pieces(&p, 3, 4000.0);
    let high: Vec<&Segment> = s.iter().filter(|p| p.k == 1.0).collect();
    let eps: Vec<f64> = high.iter().skip(1).map(|p| p.start - (p.start / P).round() * P).collect();
    let sd = (eps.iter().map(|e| e * e).sum::<f64>() / eps.len() as f64).sqrt();
    let want = 0.3 * 0.8 * std::f64::consts::PI;
    assert!((sd - want).abs() < 0.05 * want, "σ_δ measured {sd}, wanted {want}");
    for w in high.windows(2) {
        assert!(w[1].start >= w[0].end - 1e-12, "a cycle starts before the previous high phase ends");
    }
}

#[test]
fn amplitude_noise_per_cycle_and_clamping() {
    let p = StiffnessParams { sigma_k: 0.1, ..Default::default() };
    let s = pieces(&p, 5, 20.0);
    let xi = draws(5, 1, 30);
    for j in 1..15 {
        let want = 1.0 + 0.1 * xi[j + 2];
        assert!((k(&s, j as f64 * P + 0.1) - want).abs() < 1e-15, "cycle {j}");
        assert_eq!(k(&s, j as f64 * P + HIGH + 0.1), 0.5, "the low phase is not noisy");
    }
    // A huge σ_k drives k_hi negative about half the time: clamped at 0 and counted.
    let p = StiffnessParams { sigma_k: 50.0, ..Default::default() };
    let mut stream = StiffnessStream::new(&p, 1);
    let mut min = f64::INFINITY;
    for _ in 0..400 {
        min = min.min(stream.next_segment().k);
    }
    assert_eq!(min, 0.0);
    let frac = stream.clamped() as f64 / stream.cycles() as f64;
    assert!((0.4..0.6).contains(&frac), "clamped fraction {frac}");
}

#[test]
fn tooth_noise_repeats_every_revolution() {
    for p in [
        StiffnessParams { sigma_k: 0.1, noise: NoiseMode::Tooth, ..Default::default() },
        StiffnessParams { sigma_delta: Some(0.05), noise: NoiseMode::Tooth, ..Default::default() },
    ] {
        let s = pieces(&p, 11, 160.0);
        for j in [1.0, 7.0, 33.0] {
            let (a, b) = (j * P + 0.3, (j + 50.0) * P + 0.3);
            assert_eq!(k(&s, a), k(&s, b), "k at cycle {j} and one revolution later");
            let sa = s.iter().find(|q| q.start <= a && a < q.end).unwrap().start;
            let sb = s.iter().find(|q| q.start <= b && b < q.end).unwrap().start;
            assert!((sb - sa - 50.0 * P).abs() < 1e-9, "the pitch error repeats");
        }
        // Cycle noise, by contrast, does not repeat: neither the heights (amplitude noise) nor
        // the starts (pitch noise) of a cycle come back a revolution later.
        let c = StiffnessParams { noise: NoiseMode::Cycle, ..p.clone() };
        let s = pieces(&c, 11, 160.0);
        let start = |t: f64| s.iter().find(|q| q.start <= t && t < q.end).unwrap().start;
        let repeats = (1..40)
            .filter(|&j| {
                let (a, b) = (j as f64 * P + 0.3, (j + 50) as f64 * P + 0.3);
                k(&s, a) == k(&s, b) && (start(b) - start(a) - 50.0 * P).abs() < 1e-9
            })
            .count();
        assert_eq!(repeats, 0, "{c:?}: cycles that repeat a revolution later");
    }
}

#[test]
fn the_seed_alone_fixes_the_switch_list() {
    let p = StiffnessParams { sigma_delta_rel: Some(0.2), sigma_k: 0.1, ..Default::default() };
    let a = pieces(&p, 99, 200.0);
    let b = pieces(&p, 99, 200.0);
    assert_eq!(a, b);
    // Generated on another thread, the same.
    let p2 = p.clone();
    let c = std::thread::spawn(move || pieces(&p2, 99, 200.0)).join().unwrap();
    assert_eq!(a, c);
    assert_ne!(a, pieces(&p, 100, 200.0));
}

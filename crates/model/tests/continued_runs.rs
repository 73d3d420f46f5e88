//! A run that continues its realization's clock (the links of a quasi-static sweep's chain):
//! the stiffness stream positioned near a later time has the pieces of the stream from the
//! start, and a trajectory integrated in two continued parts agrees with one uninterrupted
//! run at tight tolerance, noise and a broken tooth included.

use gearbif_model::{
    ModelParams, NoiseMode, RunSpec, StiffnessParams, StiffnessStream, simulate_landed, simulate_landed_from,
    start_time,
};
use gearbif_ode::Options;
use std::ops::ControlFlow;

fn noisy(mode: NoiseMode, sigma_delta_rel: Option<f64>, sigma_k: f64) -> StiffnessParams {
    let mut s = ModelParams::default().stiffness;
    s.noise = mode;
    s.sigma_delta_rel = sigma_delta_rel;
    s.sigma_k = sigma_k;
    s.fault.teeth = vec![3];
    s
}

/// The pieces from `t0` on are the same numbers, whether the stream starts near `t0` (by cycle
/// index, where it can) or generates every cycle from the start.
#[test]
fn a_stream_started_near_a_time_has_the_pieces_of_the_stream_from_the_start() {
    let cases = [
        ModelParams::default().stiffness,
        noisy(NoiseMode::Tooth, None, 0.2),
        noisy(NoiseMode::Tooth, Some(0.2), 0.2),
        noisy(NoiseMode::Cycle, Some(0.2), 0.2),
    ];
    for params in cases {
        for t0 in [0.0, 1.0, 2.0 * std::f64::consts::PI * 777.0 + 0.3] {
            let mut from_start = StiffnessStream::new(&params, 42);
            let mut near = StiffnessStream::starting_near(&params, 42, t0);
            let skip = |s: &mut StiffnessStream| loop {
                let p = s.next_segment();
                if p.end > t0 {
                    return p;
                }
            };
            let (mut a, mut b) = (skip(&mut from_start), skip(&mut near));
            // The first piece may start earlier in one of them; its end and value agree.
            assert_eq!((a.end, a.k), (b.end, b.k), "{params:?} at {t0}");
            for _ in 0..500 {
                a = from_start.next_segment();
                b = near.next_segment();
                assert_eq!(a, b, "{params:?} at {t0}");
            }
        }
    }
}

/// 60 periods in one run, and 25 then 35 continued from the first part's final state and
/// clock: the strobe points of the second part are those of the uninterrupted run's last 35.
#[test]
fn a_run_continued_on_its_clock_agrees_with_one_run() {
    let p = ModelParams { stiffness: noisy(NoiseMode::Cycle, Some(0.2), 0.1), ..ModelParams::default() };
    let opts = Options::with_tolerances(1e-12, 1e-12);
    let spec = |x0, v0, record| RunSpec { x0, v0, transient: 0, record, section_phase: 0.5, escape: 1e6 };
    let mut whole = Vec::new();
    simulate_landed::<2, _>(&p, 9, &spec(-9.0, 1.0, 60), &opts, |n, tau, y: &mut [f64; 2]| {
        whole.push((n, tau, *y));
        ControlFlow::Continue(())
    });
    let first = simulate_landed::<2, _>(&p, 9, &spec(-9.0, 1.0, 25), &opts, |_, _, _: &mut [f64; 2]| {
        ControlFlow::Continue(())
    });
    let next = spec(first.y[0], first.y[1], 35);
    assert_eq!(start_time(&next, 25), first.tau, "the continuation starts where the first part ended");
    let mut second = Vec::new();
    simulate_landed_from::<2, _>(&p, 9, 25, &next, &opts, |n, tau, y: &mut [f64; 2]| {
        second.push((n, tau, *y));
        ControlFlow::Continue(())
    });
    assert_eq!(second.len(), 35);
    let mut worst: f64 = 0.0;
    for (&(n, tau, y), &(wn, wtau, wy)) in second.iter().zip(&whole[25..]) {
        assert_eq!((n + 25, tau), (wn, wtau), "strobe n of the continuation is strobe 25 + n of the clock");
        worst = worst.max((y[0] - wy[0]).abs()).max((y[1] - wy[1]).abs());
    }
    assert!(worst < 1e-7, "the continued run departs from the uninterrupted one by {worst:e}");
}

/// Issue #19, item 5: a continued run counted the clamps of every cycle its stream drew from
/// cycle 0, the cycles before its start included, so `clamped` grew along a chain. A run's
/// clamps are those of the high phases it has in force: counted here from the stream itself,
/// the pieces of zero stiffness (clamped amplitudes; `k_min > 0`, no faults) that start in the
/// run's span `[t0, t_end)` (strobe times, so no high phase straddles an end).
#[test]
fn a_run_counts_the_clamps_of_its_own_span_only() {
    let mut p = ModelParams::default();
    p.stiffness.sigma_k = 0.6; // k_max + σ_k ξ < 0 for ξ < −1/0.6: about 5 % of the cycles
    let opts = Options::with_tolerances(1e-8, 1e-8);
    let spec = |record| RunSpec { x0: -9.0, v0: 1.0, transient: 0, record, section_phase: 0.0, escape: 1e6 };
    let pieces = StiffnessStream::pieces_until(&p.stiffness, 7, 2.0 * std::f64::consts::PI * 700.0);
    let own =
        |t0: f64, t1: f64| pieces.iter().filter(|s| s.k == 0.0 && s.start >= t0 && s.start < t1).count();
    let mut seen = 0;
    for (offset, record) in [(0, 150), (150, 150), (300, 250), (550, 150)] {
        let s = spec(record);
        let end = simulate_landed_from::<2, _>(&p, 7, offset, &s, &opts, |_, _, _| ControlFlow::Continue(()));
        let (t0, t1) = (start_time(&s, offset), s.strobe_time(offset + record));
        let want = own(t0, t1);
        assert!(want > 0, "the span [{t0}, {t1}) holds clamps");
        assert_eq!(end.clamped as usize, want, "offset {offset}: the run's own clamps");
        seen += want;
    }
    // The four spans tile [0, 700 periods): their clamps add up to the stream's there.
    assert_eq!(seen, own(0.0, 2.0 * std::f64::consts::PI * 700.0));
    // A run stopped on a strobe time (a switch too) has not used the piece starting there.
    let s = spec(150);
    let stop_at = 40;
    let end = simulate_landed_from::<2, _>(&p, 7, 150, &s, &opts, |n, _, _| {
        if n == stop_at { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    });
    let (t0, t1) = (start_time(&s, 150), s.strobe_time(150 + stop_at));
    assert_eq!(end.tau, t1);
    assert_eq!(end.clamped as usize, own(t0, t1));
}

//! Resonant, lightly damped pieces: at ω = 1 the high stiffness `k = 1` puts the contact piece
//! at resonance (`k/ω² = 1`), where the closed form with the harmonic particular solution
//! cancels two terms of size about `2/ζ`. The exact method must agree with a 60-digit reference
//! of the model (`scripts/real_arbiter.py resonant`, `tests/data/real-resonant.txt`) to 1e-11
//! over three periods from `[−9, 1]`, or refuse with a reason that names `model.zeta`; it must
//! never finish `ok` with a wrong answer.

use gearbif_model::{Integrator, Method, ModelParams, RunSpec, Sample, simulate};
use std::collections::BTreeMap;
use std::ops::ControlFlow;

/// The reference's strobe points by ζ.
fn reference() -> BTreeMap<String, Vec<[f64; 2]>> {
    let mut out: BTreeMap<String, Vec<[f64; 2]>> = BTreeMap::new();
    for l in include_str!("data/real-resonant.txt").lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = l.split_whitespace().collect();
        if let Ok(n) = f[1].parse::<usize>() {
            let points = out.entry(f[0].to_string()).or_default();
            assert_eq!(n, points.len() + 1);
            points.push([f[2].parse().unwrap(), f[3].parse().unwrap()]);
        }
    }
    out
}

fn model(zeta: f64) -> ModelParams {
    ModelParams { omega: 1.0, zeta, ..ModelParams::default() }
}

#[test]
fn resonant_lightly_damped_pieces_are_accurate_or_refused() {
    let reference = reference();
    assert_eq!(reference.len(), 3);
    let mut computed = 0;
    for (zeta, want) in &reference {
        let p = model(zeta.parse().unwrap());
        let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: 3, section_phase: 0.0, escape: 1e6 };
        let mut got = Vec::new();
        let end = simulate::<2, _>(&p, 0, &spec, Integrator::exact(), &mut |s: Sample<2>| {
            got.push(s.y);
            ControlFlow::Continue(())
        });
        match Method::Exact.supports_model(&p) {
            Err(why) => {
                eprintln!("zeta {zeta}: refused: {why}");
                assert!(why.starts_with("model.zeta"), "the reason names the key: {why}");
                assert_ne!(end.status.as_str(), "ok", "zeta {zeta}: refused, yet the run says ok");
            }
            Ok(()) => {
                assert_eq!(end.status.as_str(), "ok", "zeta {zeta}");
                let err = got
                    .iter()
                    .zip(want)
                    .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
                    .fold(0.0, f64::max);
                eprintln!("zeta {zeta}: strobe error {err:e}");
                assert!(err <= 1e-11, "zeta {zeta}: error {err:e}");
                computed += 1;
            }
        }
    }
    // The resonant form holds at ζ = 1e-6 (the particular solution's form was off by 5.8e-9).
    assert!(computed >= 1, "at least ζ = 1e-6 is computed");
}

/// Dormand–Prince is not limited so: at ζ = 1e-8 it still agrees with the reference.
#[test]
fn dopri5_integrates_the_resonant_gear() {
    let want = &reference()["1e-8"];
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: 3, section_phase: 0.0, escape: 1e6 };
    let mut got = Vec::new();
    let end =
        simulate::<2, _>(&model(1e-8), 0, &spec, Integrator::dopri5(1e-12, 1e-12), &mut |s: Sample<2>| {
            got.push(s.y);
            ControlFlow::Continue(())
        });
    assert_eq!(end.status.as_str(), "ok");
    let err =
        got.iter().zip(want).map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs())).fold(0.0, f64::max);
    eprintln!("dopri5 at 1e-12, zeta 1e-8: strobe error {err:e}");
    assert!(err <= 1e-10, "error {err:e}");
}

/// At ζ = 1e-200 `c²` underflows and the particular solution's amplitude is infinite: refused,
/// and a run never says `ok` (it did, wrong by 7, when the forcing was dropped there).
#[test]
fn an_underflowing_damping_is_refused_not_dropped() {
    let p = model(1e-200);
    let why = Method::Exact.supports_model(&p).unwrap_err();
    assert!(why.starts_with("model.zeta"), "{why}");
    let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 0, record: 3, section_phase: 0.0, escape: 1e6 };
    let end =
        simulate::<2, _>(&p, 0, &spec, Integrator::exact(), &mut |_: Sample<2>| ControlFlow::Continue(()));
    assert_ne!(end.status.as_str(), "ok");
}

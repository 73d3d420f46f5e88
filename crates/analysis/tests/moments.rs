//! The moments and extrema of `x` over each exact piece of real trajectories, against an
//! independent oracle: composite Gauss–Legendre quadrature of the closed form (hundreds of
//! evaluations per piece) and its extrema located by dense sampling refined with golden
//! sections, on every kind of piece the model makes.

use gearbif_analysis::moments::Moments;
use gearbif_model::{
    FaultKind, FaultParams, Integrator, ModelParams, RunSpec, Sample, Step, StiffnessParams,
    TrajectoryObserver, simulate,
};
use std::ops::ControlFlow;

/// Gauss–Legendre, 5 points on [−1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// `(∫x, ∫x², min x, max x)` of `x(t)` on `[a, b]` by brute force.
fn oracle(x: impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64, f64, f64) {
    let panels = 400;
    let w = (b - a) / panels as f64;
    let (mut ix, mut ix2) = (0.0, 0.0);
    let (mut lo, mut hi) = (x(a).min(x(b)), x(a).max(x(b)));
    for k in 0..panels {
        let mid = a + (k as f64 + 0.5) * w;
        for (node, weight) in GAUSS5 {
            let v = x(mid + 0.5 * w * node);
            ix += 0.5 * w * weight * v;
            ix2 += 0.5 * w * weight * v * v;
        }
    }
    // Interior extrema: a sampled local extremum refined by golden sections.
    let n = 4000;
    let t = |i: usize| a + (b - a) * i as f64 / n as f64;
    for i in 1..n {
        let (l, m, r) = (x(t(i - 1)), x(t(i)), x(t(i + 1)));
        for sign in [1.0, -1.0] {
            if sign * m <= sign * l && sign * m <= sign * r {
                let (mut p, mut q) = (t(i - 1), t(i + 1));
                for _ in 0..80 {
                    let g = 0.381_966_011_250_105;
                    let (u, v) = (p + g * (q - p), q - g * (q - p));
                    if sign * x(u) < sign * x(v) { q = v } else { p = u }
                }
                let e = x(0.5 * (p + q));
                lo = lo.min(e);
                hi = hi.max(e);
            }
        }
    }
    (ix, ix2, lo, hi)
}

struct Check {
    pieces: usize,
    worst: [f64; 3],
}

impl TrajectoryObserver<2> for Check {
    fn strobe(&mut self, _s: Sample<2>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    fn step(&mut self, step: &Step<'_, 2>) -> ControlFlow<()> {
        let Step::Exact(span) = step else { panic!("an exact run") };
        let (t0, t1) = (span.t0(), span.t1());
        // The whole piece, and a stretch strictly inside it.
        for (a, b) in [(t0, t1), (t0 + 0.3 * (t1 - t0), t0 + 0.8 * (t1 - t0))] {
            let m = Moments::of(step, a, b);
            let (ix, ix2, lo, hi) = oracle(|t| span.at(t)[0], a, b);
            let scale = lo.abs().max(hi.abs()).max(1.0);
            let errs = [
                (m.int_x - ix).abs() / (scale * (b - a)),
                (m.int_x2 - ix2).abs() / (scale * scale * (b - a)),
                (m.x_min - lo).abs().max((m.x_max - hi).abs()) / scale,
            ];
            assert!(m.duration == b - a);
            for (w, e) in self.worst.iter_mut().zip(errs) {
                *w = w.max(e);
            }
        }
        self.pieces += 1;
        ControlFlow::Continue(())
    }
}

#[test]
fn exact_pieces_moments_and_extrema_match_brute_force() {
    let with = |s: StiffnessParams| ModelParams { stiffness: s, ..ModelParams::default() };
    let base = StiffnessParams::default();
    let variants = [
        ("ideal", ModelParams::default()),
        ("noisy", with(StiffnessParams { sigma_k: 0.3, sigma_delta_rel: Some(0.2), ..base.clone() })),
        (
            "missing tooth",
            with(StiffnessParams {
                fault: FaultParams { teeth: vec![0, 1], kind: FaultKind::MissingTooth, severity: 1.0 },
                ..base.clone()
            }),
        ),
        ("overdamped", with(StiffnessParams { k_max: 0.005, k_min: 0.003, ..base.clone() })),
        // A slow gear: k/ω² = 16 on contact, pieces longer than one expansion reaches.
        ("stiff", ModelParams { omega: 0.25, ..ModelParams::default() }),
    ];
    for (name, p) in variants {
        for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0), (2.0, 0.0)] {
            let spec = RunSpec { x0, v0, transient: 0, record: 12, section_phase: 0.0, escape: 1e6 };
            let mut check = Check { pieces: 0, worst: [0.0; 3] };
            let end = simulate::<2, _>(&p, 3, &spec, Integrator::exact(), &mut check);
            assert_eq!(end.status.as_str(), "ok", "{name}");
            assert!(check.pieces > 12, "{name}: {} pieces", check.pieces);
            let [ix, ix2, ext] = check.worst;
            assert!(ix < 1e-13 && ix2 < 1e-13, "{name} from ({x0}, {v0}): ∫x {ix:e}, ∫x² {ix2:e}");
            assert!(ext < 1e-13, "{name} from ({x0}, {v0}): extrema {ext:e}");
        }
    }
}

//! The gear against the closed-form solutions of its linear pieces, and its edge crossings
//! against crossing times known in closed form.

use gearbif_model::{Gear, ModelParams, StiffnessParams};
use gearbif_ode::{NoObserver, Options, System, integrate};
use std::ops::ControlFlow;

/// Records the state events of a gear.
struct Recorded {
    gear: Gear<2>,
    events: Vec<(usize, f64, f64)>,
}

impl System<2> for Recorded {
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
        self.events.push((i, t, y[0]));
        self.gear.apply_state_event(i, t, y)
    }
}

fn constant_stiffness(k: f64) -> StiffnessParams {
    StiffnessParams { k_max: k, k_min: k, ..StiffnessParams::default() }
}

/// `x'' + c x' + w0² x = b0 + b1 cos τ`, underdamped, from `(x0, v0)` at τ = 0.
fn forced_oscillator(c: f64, w0sq: f64, b0: f64, b1: f64, x0: f64, v0: f64, tau: f64) -> (f64, f64) {
    // Particular solution x_p = b0/w0² + A cos τ + B sin τ.
    let d = w0sq - 1.0;
    let det = d * d + c * c;
    let (a, b) = (b1 * d / det, b1 * c / det);
    let xp = |t: f64| b0 / w0sq + a * t.cos() + b * t.sin();
    let vp = |t: f64| -a * t.sin() + b * t.cos();
    let wd = (w0sq - c * c / 4.0).sqrt();
    let (c1, c2) = (x0 - xp(0.0), 0.0);
    let c2 = c2 + (v0 - vp(0.0) + c / 2.0 * c1) / wd;
    let e = (-c * tau / 2.0).exp();
    let (s, co) = (wd * tau).sin_cos();
    let x = xp(tau) + e * (c1 * co + c2 * s);
    let v = vp(tau) + e * (-c / 2.0 * (c1 * co + c2 * s) + wd * (-c1 * s + c2 * co));
    (x, v)
}

#[test]
fn drive_side_contact_with_constant_stiffness_matches_the_closed_form() {
    // B0 = 20 keeps the teeth in contact (x stays near B0/k = 20): g = x throughout.
    let k = 0.8;
    let p = ModelParams { b0: 20.0, stiffness: constant_stiffness(k), ..ModelParams::default() };
    p.validate().unwrap();
    let (x0, v0) = (18.0, 0.5);
    let mut sys = Recorded { gear: Gear::new(&p, 0, 0.0, x0), events: Vec::new() };
    let opts = Options::with_tolerances(1e-13, 1e-13);
    let w2 = p.omega * p.omega;
    for tau in [1.0, 7.5, 30.0] {
        let out = integrate(
            &mut Recorded { gear: Gear::new(&p, 0, 0.0, x0), events: vec![] },
            0.0,
            [x0, v0],
            tau,
            &opts,
            &mut NoObserver,
        );
        let (x, v) = forced_oscillator(2.0 * p.zeta / p.omega, k / w2, p.b0 / w2, p.b1 / w2, x0, v0, tau);
        assert!((out.y[0] - x).abs() < 1e-10, "τ = {tau}: x {} vs {x}", out.y[0]);
        assert!((out.y[1] - v).abs() < 1e-10, "τ = {tau}: v {} vs {v}", out.y[1]);
    }
    integrate(&mut sys, 0.0, [x0, v0], 30.0, &opts, &mut NoObserver);
    assert!(sys.events.is_empty(), "the trajectory never left the contact piece");
}

#[test]
fn meshing_stiffness_switches_keep_the_closed_form_piece_by_piece() {
    // With the default rectangular k(τ), each constant piece is a forced linear oscillator:
    // restart the closed form at every switch and compare at the end of each piece.
    let p = ModelParams { b0: 20.0, ..ModelParams::default() };
    let (x0, v0) = (18.0, 0.0);
    let opts = Options::with_tolerances(1e-13, 1e-13);
    let pieces = gearbif_model::StiffnessStream::pieces_until(&p.stiffness, 0, 4.0 * std::f64::consts::TAU);
    let w2 = p.omega * p.omega;
    let c = 2.0 * p.zeta / p.omega;
    let (mut x, mut v, mut t) = (x0, v0, 0.0);
    for piece in &pieces {
        let dt = piece.end - t;
        // Shift time so the forcing phase is right: cos(τ) = cos((τ − t) + t).
        let (xs, vs) = shifted_forced(c, piece.k / w2, p.b0 / w2, p.b1 / w2, t, x, v, dt);
        let out =
            integrate(&mut Gear::<2>::new(&p, 0, 0.0, x0), 0.0, [x0, v0], piece.end, &opts, &mut NoObserver);
        assert!(
            (out.y[0] - xs).abs() < 1e-10 && (out.y[1] - vs).abs() < 1e-10,
            "at τ = {}: {:?} vs {:?}",
            piece.end,
            out.y,
            (xs, vs)
        );
        (x, v, t) = (xs, vs, piece.end);
    }
}

/// The forced oscillator from `(x, v)` at time `t0`, evaluated at `t0 + dt`, with forcing
/// `b0 + b1 cos τ`: write `cos τ = cos t0 cos s − sin t0 sin s` and superpose.
#[allow(clippy::too_many_arguments)]
fn shifted_forced(c: f64, w0sq: f64, b0: f64, b1: f64, t0: f64, x: f64, v: f64, dt: f64) -> (f64, f64) {
    // Linear superposition: response to b0 + b1 cos t0 · cos s from (x, v), plus the response to
    // −b1 sin t0 · sin s from rest. The latter is the cos-forced response shifted by π/2 in s.
    let (xa, va) = forced_oscillator(c, w0sq, b0, b1 * t0.cos(), x, v, dt);
    let (xb, vb) = sine_forced_from_rest(c, w0sq, -b1 * t0.sin(), dt);
    (xa + xb, va + vb)
}

/// Response of `x'' + c x' + w0² x = f sin s` from rest.
fn sine_forced_from_rest(c: f64, w0sq: f64, f: f64, s: f64) -> (f64, f64) {
    let d = w0sq - 1.0;
    let det = d * d + c * c;
    // Particular: A cos s + B sin s with (d A + c B) = 0, (−c A + d B) = f.
    let (a, b) = (-f * c / det, f * d / det);
    let wd = (w0sq - c * c / 4.0).sqrt();
    let c1 = -a;
    let c2 = (-b + c / 2.0 * c1) / wd;
    let e = (-c * s / 2.0).exp();
    let (sn, co) = (wd * s).sin_cos();
    let x = a * s.cos() + b * s.sin() + e * (c1 * co + c2 * sn);
    let v = -a * s.sin() + b * s.cos() + e * (-c / 2.0 * (c1 * co + c2 * sn) + wd * (-c1 * sn + c2 * co));
    (x, v)
}

/// Inside the gap (`g = 0`) with `B1 = 0`: `x'' + c x' = b`, so
/// `x(τ) = x0 + (b/c) τ + (v0 − b/c)(1 − e^{−cτ})/c`.
fn gap_solution(c: f64, b: f64, x0: f64, v0: f64, tau: f64) -> f64 {
    x0 + b / c * tau + (v0 - b / c) * (-(-c * tau).exp_m1()) / c
}

fn gap_velocity(c: f64, b: f64, v0: f64, tau: f64) -> f64 {
    b / c + (v0 - b / c) * (-c * tau).exp()
}

fn newton_root(f: impl Fn(f64) -> f64, df: impl Fn(f64) -> f64, mut t: f64) -> f64 {
    for _ in 0..50 {
        let dt = f(t) / df(t);
        t -= dt;
        if dt.abs() < 1e-16 * t.abs() {
            break;
        }
    }
    t
}

#[test]
fn gap_piece_matches_its_closed_form_and_the_edge_is_located_to_1e_12() {
    let p = ModelParams { b1: 0.0, ..ModelParams::default() };
    let c = 2.0 * p.zeta / p.omega;
    let b = p.b0 / (p.omega * p.omega);
    let (x0, v0) = (-5.0, 0.3);
    // Crossing of the drive-side edge x = 0, found by Newton on the closed form.
    let t_cross = newton_root(|t| gap_solution(c, b, x0, v0, t), |t| gap_velocity(c, b, v0, t), 3.0);
    assert!(gap_solution(c, b, x0, v0, t_cross).abs() < 1e-14);

    let opts = Options::with_tolerances(1e-12, 1e-12);
    // Before the crossing the state follows the closed form.
    let mut sys = Recorded { gear: Gear::new(&p, 0, 0.0, x0), events: Vec::new() };
    let before = integrate(&mut sys, 0.0, [x0, v0], 0.9 * t_cross, &opts, &mut NoObserver);
    assert!((before.y[0] - gap_solution(c, b, x0, v0, 0.9 * t_cross)).abs() < 1e-10);
    assert!(sys.events.is_empty());

    let mut sys = Recorded { gear: Gear::new(&p, 0, 0.0, x0), events: Vec::new() };
    integrate(&mut sys, 0.0, [x0, v0], t_cross + 1.0, &opts, &mut NoObserver);
    let (i, t_event, x_event) = sys.events[0];
    assert_eq!(i, 0, "the drive-side edge");
    assert!(
        (t_event - t_cross).abs() < 1e-12,
        "located at {t_event}, closed form {t_cross}, off by {:e}",
        t_event - t_cross
    );
    assert!(x_event.abs() < 1e-12);
}

#[test]
fn back_side_edge_is_located_to_1e_12() {
    // Moving down through the gap towards x = −η with B0 = 0 (so b = 0: x = x0 + v0(1 − e^{−cτ})/c).
    let p = ModelParams { b0: 0.0, b1: 0.0, ..ModelParams::default() };
    let c = 2.0 * p.zeta / p.omega;
    let (x0, v0) = (-2.0, -3.0);
    let t_cross = -((1.0 - (-p.eta - x0) * c / v0).ln()) / c;
    assert!((gap_solution(c, 0.0, x0, v0, t_cross) + p.eta).abs() < 1e-13);
    let mut sys = Recorded { gear: Gear::new(&p, 0, 0.0, x0), events: Vec::new() };
    integrate(
        &mut sys,
        0.0,
        [x0, v0],
        t_cross + 0.5,
        &Options::with_tolerances(1e-12, 1e-12),
        &mut NoObserver,
    );
    let (i, t_event, x_event) = sys.events[0];
    assert_eq!(i, 1, "the back-side edge");
    assert!((t_event - t_cross).abs() < 1e-12, "off by {:e}", t_event - t_cross);
    assert!((x_event + p.eta).abs() < 1e-12);
}

#[test]
fn no_step_straddles_an_edge() {
    // Every step of a long trajectory lies on one piece of g: the sign of x (and of x + η) does
    // not change inside it, which is what makes each step integrate a smooth problem.
    let p = ModelParams::default();
    let eta = p.eta;
    let mut bad = 0;
    let mut steps = 0;
    let mut gear = Gear::<2>::new(&p, 0, 0.0, -9.0);
    integrate(&mut gear, 0.0, [-9.0, -1.0], 200.0, &Options::default(), &mut |d: &gearbif_ode::Dense<2>| {
        steps += 1;
        let xs: Vec<f64> = (1..16).map(|j| d.at(d.t0() + (d.t1() - d.t0()) * j as f64 / 16.0)[0]).collect();
        let piece = |x: f64| {
            if x > 1e-9 {
                1
            } else if x < -eta - 1e-9 {
                -1
            } else if x < -1e-9 && x > -eta + 1e-9 {
                0
            } else {
                9
            }
        };
        let ps: Vec<i32> = xs.iter().map(|&x| piece(x)).filter(|&q| q != 9).collect();
        if ps.windows(2).any(|w| w[0] != w[1]) {
            bad += 1;
        }
        ControlFlow::Continue(())
    });
    assert!(steps > 100);
    assert_eq!(bad, 0, "{bad} of {steps} steps straddle an edge");
}

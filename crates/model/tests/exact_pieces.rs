//! The exact method's single pieces against their textbook closed forms (particular solution
//! plus homogeneous modes), for every kind of piece, to 1e-14 relative; and a piece that starts
//! on an edge keeps full relative accuracy next to it.

use gearbif_model::exact::{Coefficients, Piece};

/// The textbook solution of `x'' + c x' + a x = f0 + f1 cos(τ + Θ)` from `(τ0, x0, v0)`:
/// `x = x_p + x_h + modes`, with the modes fitted to the initial state. Well conditioned for
/// the cases below (no tiny `a`, roots apart or exactly double).
fn textbook(k: &Coefficients, tau0: f64, x0: f64, v0: f64, t: f64) -> [f64; 2] {
    let Coefficients { a, c, f0, f1, theta } = *k;
    let den = (a - 1.0).powi(2) + c * c;
    let (al, be) = (f1 * (a - 1.0) / den, f1 * c / den);
    let xh = |tau: f64| al * (tau + theta).cos() + be * (tau + theta).sin();
    let vh = |tau: f64| -al * (tau + theta).sin() + be * (tau + theta).cos();
    if a == 0.0 {
        // Roots 0 and −c: x = x_h + f0 t/c + D1 + D2 e^{−ct}.
        let d2 = -(v0 - vh(tau0) - f0 / c) / c;
        let d1 = x0 - xh(tau0) - d2;
        let e = (-c * t).exp();
        return [xh(tau0 + t) + f0 * t / c + d1 + d2 * e, vh(tau0 + t) + f0 / c - c * d2 * e];
    }
    let xp = f0 / a;
    let u0 = x0 - xp - xh(tau0);
    let du0 = v0 - vh(tau0);
    let s = c / 2.0;
    let d = s * s - a;
    let (u, du) = if d < 0.0 {
        let q = (-d).sqrt();
        let (c1, c2) = (u0, (du0 + s * u0) / q);
        let e = (-s * t).exp();
        let (sn, cs) = (q * t).sin_cos();
        (e * (c1 * cs + c2 * sn), e * (-s * (c1 * cs + c2 * sn) + q * (-c1 * sn + c2 * cs)))
    } else if d == 0.0 {
        let (c1, c2) = (u0, du0 + s * u0);
        let e = (-s * t).exp();
        (e * (c1 + c2 * t), e * (c2 - s * (c1 + c2 * t)))
    } else {
        let q = d.sqrt();
        let (r1, r2) = (-s + q, -s - q);
        let c1 = (du0 - r2 * u0) / (r1 - r2);
        let c2 = u0 - c1;
        let (e1, e2) = ((r1 * t).exp(), (r2 * t).exp());
        (c1 * e1 + c2 * e2, r1 * c1 * e1 + r2 * c2 * e2)
    };
    [xp + xh(tau0 + t) + u, vh(tau0 + t) + du]
}

fn check(name: &str, k: Coefficients, tau0: f64, x0: f64, v0: f64) {
    let piece = Piece::new(&k, tau0, x0, v0);
    let (s, p0) = (piece.start(), piece.point(0.0));
    assert!((s.acc - p0.acc).abs() <= 1e-15 * s.acc.abs().max(1.0), "{name}: x''(0)");
    assert_eq!((s.x, s.v), (p0.x, p0.v), "{name}: the start");
    for t in [1e-6, 0.01, 0.3, 0.9, 1.7, 2.5, 3.7] {
        let got = piece.state(t);
        let want = textbook(&k, tau0, x0, v0, t);
        for i in 0..2 {
            let scale = want[i].abs().max(1.0);
            assert!(
                (got[i] - want[i]).abs() <= 1e-14 * scale,
                "{name}: component {i} at t = {t}: {} vs {} ({:e})",
                got[i],
                want[i],
                (got[i] - want[i]) / scale
            );
        }
    }
}

/// The paper's damping `c = 2ζ/ω` and forcing.
fn gear(a: f64, f0: f64) -> Coefficients {
    Coefficients { a, c: 2.0 * 0.08 / 1.5, f0, f1: 4.0 / 2.25, theta: 0.0 }
}

#[test]
fn underdamped_contact() {
    check("k_max", gear(1.0 / 2.25, 1.0 / 2.25), 2.0, 3.1, -1.2);
    check("k_min", gear(0.5 / 2.25, 1.0 / 2.25), 40.0, 0.7, 2.2);
    // The back flank: g = x + η, so f0 = (B0 − kη)/ω².
    check("back", gear(1.0 / 2.25, (1.0 - 10.0) / 2.25), 7.0, -10.5, -0.4);
    check("stiff", Coefficients { theta: 0.7, ..gear(9.0, 2.0) }, 1.0, 0.3, 0.1);
}

#[test]
fn critically_damped_contact() {
    let c = 0.5;
    check("critical", Coefficients { a: c * c / 4.0, c, f0: 0.4, f1: 1.2, theta: 0.3 }, 3.0, 1.0, -0.5);
}

#[test]
fn overdamped_contact() {
    check("overdamped", Coefficients { a: 0.1, c: 1.0, f0: 0.4, f1: 1.2, theta: 0.0 }, 3.0, 2.0, 0.5);
    check("heavily", Coefficients { a: 0.02, c: 3.0, f0: 0.1, f1: 1.0, theta: 0.0 }, 0.5, -1.0, 4.0);
}

#[test]
fn gap_and_no_contact_windows() {
    // In the gap g = 0; a missing-tooth window has k = 0: the same equation with roots 0, −c.
    check("gap", gear(0.0, 1.0 / 2.25), 1.0, -4.0, -2.0);
    check("gap, long", gear(0.0, 1.0 / 2.25), 100.0, -9.0, 1.0);
}

#[test]
fn near_critical_pieces_are_continuous_in_the_discriminant() {
    // Across a = c²/4 the solution is smooth: the formulas at a·(1 ± 1e-12) agree with the
    // exactly critical piece to about 1e-12 of the change, not to √(1e-12).
    let c = 0.5;
    let base = Coefficients { a: c * c / 4.0, c, f0: 0.4, f1: 1.2, theta: 0.3 };
    let crit = Piece::new(&base, 3.0, 1.0, -0.5);
    for rel in [1e-12, -1e-12, 1e-15, -1e-15] {
        let near = Piece::new(&Coefficients { a: base.a * (1.0 + rel), ..base }, 3.0, 1.0, -0.5);
        for t in [0.5, 2.0, 3.7] {
            let (a, b) = (crit.state(t), near.state(t));
            let d = (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
            assert!(d <= 10.0 * rel.abs() + 1e-15, "a(1{rel:+e}) at t = {t}: moved by {d:e}");
        }
    }
}

#[test]
fn a_piece_starting_on_an_edge_keeps_relative_accuracy() {
    // From x0 = 0 the increment form gives x(t) with full relative precision even where
    // |x(t)| ≪ the size of the particular solution: compare with the Taylor series
    // x = v0 t + x''(0) t²/2 + x'''(0) t³/6 for tiny t.
    let k = gear(1.0 / 2.25, 1.0 / 2.25);
    let (tau0, v0) = (1.3, 0.8);
    let piece = Piece::new(&k, tau0, 0.0, v0);
    let acc = k.f0 + k.f1 * (tau0 + k.theta).cos() - k.c * v0;
    let jerk = -k.f1 * (tau0 + k.theta).sin() - k.a * v0 - k.c * acc;
    for t in [1e-12, 1e-9, 1e-6] {
        let want = v0 * t + acc * t * t / 2.0 + jerk * t * t * t / 6.0;
        let got = piece.state(t)[0];
        assert!(((got - want) / want).abs() < 1e-14, "t = {t}: {got:e} vs {want:e}");
    }
}

#[test]
fn transition_matrices_are_the_derivatives_of_the_flow() {
    // E(t) = ∂(x, v)(t)/∂(x0, v0), checked by central differences on the closed form.
    for k in
        [gear(1.0 / 2.25, 0.4), gear(0.0, 0.4), Coefficients { a: 0.1, c: 1.0, f0: 0.4, f1: 1.2, theta: 0.0 }]
    {
        let (x0, v0, t) = (0.5, -0.3, 2.2);
        let e = Piece::new(&k, 1.0, x0, v0).transition(t);
        let d = 1e-5;
        for (j, (dx, dv)) in [(d, 0.0), (0.0, d)].into_iter().enumerate() {
            let p = Piece::new(&k, 1.0, x0 + dx, v0 + dv).state(t);
            let m = Piece::new(&k, 1.0, x0 - dx, v0 - dv).state(t);
            for i in 0..2 {
                let fd = (p[i] - m[i]) / (2.0 * d);
                assert!((fd - e[i][j]).abs() < 1e-8, "E[{i}][{j}] = {} vs {fd}", e[i][j]);
            }
        }
    }
}

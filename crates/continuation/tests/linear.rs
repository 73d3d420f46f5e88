//! A linear case: with a static load B0 large enough that the teeth never separate, the gear
//! is a damped oscillator with a rectangular stiffness, and its period-1 orbit is the sum of
//! closed-form pieces. The continued branch must match it in the orbit, in `x_min` and
//! `x_max`, and in the multipliers, and report no special point but its two ends. The range of
//! ω keeps the natural frequencies `√k/ω` (k from 0.5 to 1) between 1/2 and 1, away from the
//! parametric resonances of the rectangular stiffness, whose real multipliers below −1 would be
//! period doublings of the linear gear.

use gearbif_continuation::{ContinuationJob, continue_job};
use std::f64::consts::TAU;
use std::path::Path;

type V2 = [f64; 2];
type M2 = [[f64; 2]; 2];

fn mul(a: M2, b: M2) -> M2 {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}

fn apply(a: M2, v: V2) -> V2 {
    [a[0][0] * v[0] + a[0][1] * v[1], a[1][0] * v[0] + a[1][1] * v[1]]
}

/// One piece of constant stiffness `k` of `x'' + c x' + (k/ω²) x = (B0 + B1 cos τ)/ω²`.
struct Piece {
    kk: f64,
    c: f64,
    b0: f64,
    a: f64,
    b: f64,
}

impl Piece {
    fn new(k: f64, omega: f64, zeta: f64, b0: f64, b1: f64) -> Piece {
        let (kk, c, f) = (k / (omega * omega), 2.0 * zeta / omega, b1 / (omega * omega));
        let det = (kk - 1.0).powi(2) + c * c;
        Piece { kk, c, b0: b0 / k, a: f * (kk - 1.0) / det, b: f * c / det }
    }

    /// The particular solution `B0/k + a cos τ + b sin τ` and its derivative.
    fn particular(&self, t: f64) -> V2 {
        [self.b0 + self.a * t.cos() + self.b * t.sin(), -self.a * t.sin() + self.b * t.cos()]
    }

    /// The homogeneous transition matrix over `h` (underdamped).
    fn phi(&self, h: f64) -> M2 {
        let w = (self.kk - self.c * self.c / 4.0).sqrt();
        let (e, cs, sn) = ((-self.c * h / 2.0).exp(), (w * h).cos(), (w * h).sin() / w);
        let h2 = self.c / 2.0;
        [[e * (cs + sn * h2), e * sn], [e * (-self.kk * sn), e * (cs + sn * (-self.c + h2))]]
    }

    fn at(&self, t0: f64, y0: V2, t: f64) -> V2 {
        let p0 = self.particular(t0);
        let d = apply(self.phi(t - t0), [y0[0] - p0[0], y0[1] - p0[1]]);
        let p = self.particular(t);
        [p[0] + d[0], p[1] + d[1]]
    }
}

/// The closed-form orbit at ω: its strobe point, monodromy matrix, and x extremes.
fn closed_form(omega: f64) -> (V2, M2, f64, f64) {
    let (zeta, b0, b1) = (0.08, 20.0, 4.0);
    let hi = Piece::new(1.0, omega, zeta, b0, b1);
    let lo = Piece::new(0.5, omega, zeta, b0, b1);
    let t1 = 0.6 * TAU;
    let (f1, f2) = (hi.phi(t1), lo.phi(TAU - t1));
    let m = mul(f2, f1);
    // y0 = F(y0), F affine: y0 = (I − M)^{-1} F(0).
    let f0 = lo.at(t1, hi.at(0.0, [0.0, 0.0], t1), TAU);
    let a = [[1.0 - m[0][0], -m[0][1]], [-m[1][0], 1.0 - m[1][1]]];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let y0 = [(a[1][1] * f0[0] - a[0][1] * f0[1]) / det, (-a[1][0] * f0[0] + a[0][0] * f0[1]) / det];
    let y1 = hi.at(0.0, y0, t1);
    let xs = (0..=200_000).map(|i| {
        let t = TAU * i as f64 / 200_000.0;
        if t < t1 { hi.at(0.0, y0, t)[0] } else { lo.at(t1, y1, t)[0] }
    });
    let (x_min, x_max) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    (y0, m, x_min, x_max)
}

#[test]
fn the_linear_branch_is_the_closed_form_orbit() {
    let job = ContinuationJob::parse(
        r#"
        name = "linear"
        [model]
        b0 = 20.0
        omega = 1.2
        [continuation]
        parameter = "model.omega"
        range = [1.15, 1.3]
        start = { x0 = 30.0, v0 = 0.0 }
        step = 0.01
        max_step = 0.02
        "#,
        Path::new("linear.toml"),
    )
    .unwrap();
    let c = continue_job(&job).unwrap();
    assert_eq!(c.branches.len(), 1);
    let b = &c.branches[0];
    assert!(b.points.len() >= 8, "{} points", b.points.len());
    assert!((b.points[0].lambda - 1.15).abs() < 1e-8 && (b.points.last().unwrap().lambda - 1.3).abs() < 1e-8);
    for p in &b.points {
        let (y0, m, x_min, x_max) = closed_form(p.lambda);
        assert!(
            (p.y[0] - y0[0]).abs() < 1e-7 && (p.y[1] - y0[1]).abs() < 1e-7,
            "{} vs {y0:?} at ω = {}",
            p.y[0],
            p.lambda
        );
        assert!((p.survey.x_min - x_min).abs() < 1e-6 && (p.survey.x_max - x_max).abs() < 1e-6);
        assert!(x_min > 0.0 && p.survey.crossings == [0, 0]);
        for (got, want) in p.monodromy.iter().flatten().zip(m.iter().flatten()) {
            assert!((got - want).abs() < 1e-7, "M at ω = {}", p.lambda);
        }
        // The multipliers of the closed form: eigenvalues of M.
        let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
        let disc = tr * tr / 4.0 - det;
        let mods: Vec<f64> = p.multipliers.iter().map(|&(re, im)| re.hypot(im)).collect();
        if disc < 0.0 {
            for &(re, im) in &p.multipliers {
                assert!((re - tr / 2.0).abs() < 1e-7 && (im.abs() - (-disc).sqrt()).abs() < 1e-7);
            }
        } else {
            let r = [tr / 2.0 + disc.sqrt(), tr / 2.0 - disc.sqrt()];
            let mut got: Vec<f64> = p.multipliers.iter().map(|m| m.0).collect();
            got.sort_by(f64::total_cmp);
            assert!((got[0] - r[1]).abs() < 1e-7 && (got[1] - r[0]).abs() < 1e-7);
        }
        assert!(mods.iter().all(|&m| m < 1.0) && p.stable());
    }
    // No fold, doubling or grazing: only the two ends, on the range's ends.
    let kinds: Vec<&str> = c.special.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, ["end", "end"], "{:?}", c.special);
}

/// A branch that runs into the escape bound ends there, and its `end` point says why: the
/// bound, and where the orbit passed it. The bound is set between the start's strobe point
/// and the largest one the unbounded branch reaches, so the bounded branch must stop short.
#[test]
fn a_branch_that_escapes_records_the_reason() {
    let text = |escape: f64, start: &str| {
        format!(
            r#"
            name = "linear"
            [model]
            b0 = 20.0
            omega = 1.2
            [integrator]
            escape = {escape:e}
            [continuation]
            parameter = "model.omega"
            range = [1.15, 1.3]
            start = {start}
            step = 0.01
            max_step = 0.02
            "#
        )
    };
    let job = |escape: f64, start: &str| {
        ContinuationJob::parse(&text(escape, start), Path::new("linear.toml")).unwrap()
    };
    let size = |y: [f64; 2]| y[0].abs().max(y[1].abs());
    let free = continue_job(&job(1e6, "{ x0 = 30.0, v0 = 0.0 }")).unwrap();
    let b = &free.branches[0];
    let (start, top) = (size(b.points[b.start].y), b.points.iter().map(|p| size(p.y)).fold(0.0, f64::max));
    assert!(top > start * 1.01, "the orbit grows along the branch: {start} to {top}");
    let bound = 0.5 * (start + top);
    // Start on the orbit itself: the transient from (30, 0) would pass the bound.
    let y = b.points[b.start].y;
    let c =
        continue_job(&job(bound, &format!("{{ orbit = [[{:e}, {:e}]], period = 1 }}", y[0], y[1]))).unwrap();
    let ends: Vec<&str> = c.special.iter().filter(|s| s.kind == "end").map(|s| s.detail.as_str()).collect();
    let escaped = format!("escaped: |x| or |v| above {bound} at tau = ");
    assert!(ends.iter().any(|d| d.starts_with(&escaped)), "{ends:?}");
    assert!(c.branches[0].points.iter().all(|p| size(p.y) <= bound));
}

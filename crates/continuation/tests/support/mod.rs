//! What the continuation's test files share: reading a job's text, running it with its curves,
//! and the linear gear's doubling job.

#![allow(dead_code)] // each test file uses a part

use gearbif_continuation::{Continuation, ContinuationJob, Curves, continue_curves, continue_job};
use std::f64::consts::TAU;
use std::path::Path;

/// The job of `text` (named `test.toml` in errors); a test's job is valid.
pub fn job(text: &str) -> ContinuationJob {
    ContinuationJob::parse(text, Path::new("test.toml")).unwrap()
}

/// The one-parameter run of `text` and its curves.
pub fn curves_of(text: &str) -> (Continuation, Curves) {
    let j = job(text);
    let c = continue_job(&j).unwrap();
    let k = continue_curves(&j, &c).unwrap().expect("the job has curves");
    (c, k)
}

/// A large static load keeps the teeth in contact: the period-1 orbit over ω ∈ [1.4, 2.2] and
/// its doubling curve over B1 ∈ [0.5, 3].
pub const LINEAR_DOUBLING: &str = r#"
name = "linear"
[model]
b0 = 30.0
b1 = 1.0
omega = 1.5
[continuation]
parameter = "model.omega"
range = [1.4, 2.2]
start = { x0 = 40.0, v0 = 0.0 }
switch = false
[continuation.curves]
parameter = "model.b1"
range = [0.5, 3.0]
kinds = ["period-doubling"]
"#;

// The oracle of the linear gear's doubling: the closed form of its two linear phases.

type M2 = [[f64; 2]; 2];

fn mul(a: M2, b: M2) -> M2 {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}

/// The transition matrix over `h` of `x'' + c x' + kk x = 0` (underdamped).
pub fn phi(kk: f64, c: f64, h: f64) -> M2 {
    let w = (kk - c * c / 4.0).sqrt();
    let (e, cs, sn) = ((-c * h / 2.0).exp(), (w * h).cos(), (w * h).sin() / w);
    [[e * (cs + sn * c / 2.0), e * sn], [-e * kk * sn, e * (cs - sn * c / 2.0)]]
}

/// `det(M + I)` of the gear with its teeth in contact throughout (the default ζ = 0.08, duty
/// 0.6, k_max = 1, k_min = 0.5): the high phase's exponential times the low phase's.
pub fn linear_flip(omega: f64) -> f64 {
    let (zeta, duty, k_max, k_min) = (0.08, 0.6, 1.0, 0.5);
    let c = 2.0 * zeta / omega;
    let m =
        mul(phi(k_min / (omega * omega), c, (1.0 - duty) * TAU), phi(k_max / (omega * omega), c, duty * TAU));
    (m[0][0] + 1.0) * (m[1][1] + 1.0) - m[0][1] * m[1][0]
}

/// The ω in `[a, b]` where `linear_flip` vanishes, by bisection.
pub fn linear_doubling(mut a: f64, mut b: f64) -> f64 {
    let fa = linear_flip(a);
    assert!(fa * linear_flip(b) < 0.0);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (linear_flip(m) > 0.0) == (fa > 0.0) { a = m } else { b = m }
    }
    0.5 * (a + b)
}

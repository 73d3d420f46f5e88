//! A bracketing root finder for the event functions on the dense output.

/// Finds a sign change of `f` in `[a, b]`, where `f(a) ≥ 0 > f(b)`, by the Illinois
/// variant of regula falsi. Returns the final bracket `(a, b)` with `f(a) ≥ 0 > f(b)`,
/// narrowed until `b − a ≤ tol` (or until no floating-point number lies between them).
///
/// Illinois keeps the bracket, so the result is never outside `[a, b]`, and it halves the
/// retained end's value when the same end survives twice, which gives superlinear
/// convergence without the one-sided stalls of plain regula falsi.
pub fn illinois(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
) -> (f64, f64) {
    debug_assert!(fa >= 0.0 && fb < 0.0);
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut m = (a * fb - b * fa) / (fb - fa);
        // Fall back to bisection where the secant leaves the open bracket (flat f, rounding).
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
            if !(m > a && m < b) {
                break;
            }
        }
        let fm = f(m);
        if fm >= 0.0 {
            a = m;
            fa = fm;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = m;
            fb = fm;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::illinois;

    #[test]
    fn finds_cubic_root_to_machine_precision() {
        let f = |x: f64| 2.0 - x * x * x; // root 2^(1/3), f ≥ 0 left of it
        let (a, b) = illinois(f, 0.0, 2.0, f(0.0), f(2.0), 1e-15);
        let r = 2f64.cbrt();
        assert!(a <= r + 1e-15 && b >= r - 1e-15, "{a} {b}");
        assert!(b - a <= 1e-15);
        assert!(f(a) >= 0.0 && f(b) < 0.0);
    }

    #[test]
    fn handles_root_at_flat_end() {
        let f = |x: f64| (1.0 - x).powi(5); // very flat near the root at 1
        let (a, b) = illinois(|x| f(x) - 1e-30, 0.0, 1.5, f(0.0), f(1.5), 1e-14);
        assert!((b - a) <= 1e-14);
        assert!((a - 1.0).abs() < 1e-5);
    }
}

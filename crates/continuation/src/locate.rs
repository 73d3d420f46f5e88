//! Special points between two points of a branch, located on the arclength by the Illinois
//! variant of regula falsi on a test function, bracketed by which side of the point each
//! iterate lies on, to `LAMBDA_TOL` in the parameter.

use crate::point::Point;
use crate::problem::Problem;
use crate::walk::step_to;

/// Location stops once the bracket is this narrow in the parameter (the issue asks for 1e-8).
pub const LAMBDA_TOL: f64 = 1e-10;

/// What changes between two points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real multiplier through +1: test function `det(M − I)`.
    Fold,
    /// A real multiplier through −1: test function `det(M + I)`.
    PeriodDoubling,
    /// The crossings of edge 0 (`x = 0`) or 1 (`x = −η`) change: test function the signed
    /// distance of the nearest extremum of `x` to the edge ([`crate::problem::Survey::margins`]).
    Grazing(usize),
    /// The parameter passes the low (0) or high (1) end of the range: test function `λ − bound`.
    Range(usize),
}

impl Kind {
    /// The `kind` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Fold => "fold",
            Kind::PeriodDoubling => "period-doubling",
            Kind::Grazing(_) => "grazing",
            Kind::Range(_) => "end",
        }
    }
}

fn value(kind: Kind, p: &Point, range: [f64; 2]) -> f64 {
    match kind {
        Kind::Fold => p.fold_test(),
        Kind::PeriodDoubling => p.flip_test(),
        Kind::Grazing(e) => p.survey.margins[e],
        Kind::Range(i) => p.lambda - range[i],
    }
}

/// Which side of the special point `p` is on: `true` on `a`'s.
fn same_side(kind: Kind, a: &Point, p: &Point, range: [f64; 2]) -> bool {
    match kind {
        Kind::Fold => (a.fold_test() > 0.0) == (p.fold_test() > 0.0),
        Kind::PeriodDoubling => (a.flip_test() > 0.0) == (p.flip_test() > 0.0),
        Kind::Grazing(e) => a.survey.crossings[e] == p.survey.crossings[e],
        Kind::Range(i) => outside(i, a.lambda, range) == outside(i, p.lambda, range),
    }
}

/// Whether `lambda` lies beyond the range's low (`i = 0`) or high (`i = 1`) bound; the bound
/// itself is inside.
pub fn outside(i: usize, lambda: f64, range: [f64; 2]) -> bool {
    if i == 0 { lambda < range[0] } else { lambda > range[1] }
}

/// Whether the point `p` on `b`'s side is at the special point: a fold or doubling whose
/// multiplier is at `±1` to [`MULTIPLIER_TOL`], a grazing whose extremum is on its edge to
/// [`MARGIN_TOL`]. Near a turning point the parameter hardly moves, so its bracket alone does
/// not say the state is there.
fn arrived(kind: Kind, p: &Point) -> bool {
    match kind {
        Kind::Fold => p.distance_to(1.0) <= MULTIPLIER_TOL,
        Kind::PeriodDoubling => p.distance_to(-1.0) <= MULTIPLIER_TOL,
        Kind::Grazing(e) => p.survey.margins[e].abs() <= MARGIN_TOL,
        Kind::Range(_) => true,
    }
}

/// A located fold or doubling has its multiplier this close to `+1` or `−1`.
pub const MULTIPLIER_TOL: f64 = 1e-8;
/// A located grazing has its extremum this close to the edge.
pub const MARGIN_TOL: f64 = 1e-10;

/// Locates the change of `kind` between `a` and `b` (at arclength `s` from `a` along `t`);
/// `range` is the parameter range, for [`Kind::Range`].
/// Returns the arclength and the point on `b`'s side (on `a`'s for the range, so a branch ends
/// inside it), within [`LAMBDA_TOL`] of the special point in the parameter; `None` if the
/// corrector fails inside the step.
pub fn locate(
    prob: &Problem,
    (a, b): (&Point, &Point),
    t: [f64; 3],
    s: f64,
    kind: Kind,
    range: [f64; 2],
) -> Option<(f64, Point)> {
    locate_on(|m| step_to(prob, a, t, m).ok(), (a, b), s, kind, range)
}

/// [`locate`] on any parametrisation of the segment: `at(m)` is the point at `m ∈ (0, s)`,
/// `a` and `b` those at `0` and `s`.
pub fn locate_on(
    at: impl FnMut(f64) -> Option<Point>,
    (a, b): (&Point, &Point),
    s: f64,
    kind: Kind,
    range: [f64; 2],
) -> Option<(f64, Point)> {
    // A walk from a point on the bound leaves the range at once: it ends where it starts.
    if matches!(kind, Kind::Range(_)) && value(kind, a, range) == 0.0 {
        return Some((0.0, a.clone()));
    }
    let (lo, hi) = illinois(
        (a, b),
        s,
        at,
        |p| value(kind, p, range),
        |p| same_side(kind, a, p, range),
        |lo, hi| (hi.lambda - lo.lambda).abs() < LAMBDA_TOL && arrived(kind, hi),
        // The secant, unless it hugs an end (a limit value at `a` has no magnitude to trust).
        |lo| lo.fold_limit.is_none(),
    )?;
    Some(if matches!(kind, Kind::Range(_)) { (lo.s, lo.p) } else { (hi.s, hi.p) })
}

/// One end of an [`illinois`] bracket: its arclength, the test function's value there, the point.
pub(crate) struct End<P> {
    pub s: f64,
    pub f: f64,
    pub p: P,
}

/// Illinois (regula falsi that halves the value at the end kept twice) on the arclength from
/// `a` (at 0) to `b` (at `s`), for the special points of branches ([`locate_on`]) and of curves
/// (`curves::walk`): `at(m)` is the point at `m` (`None` ends the search), `value` the test
/// function, `same_side` whether a point is on `a`'s side, `done(lo, hi)` whether the bracket's
/// points are close enough, `secant_ok(lo)` whether the secant may be taken from `lo`. Stops
/// also when the bracket is 1e-14 of `s` wide. Returns the bracket's two ends.
#[allow(clippy::too_many_arguments)]
pub(crate) fn illinois<P: Clone>(
    (a, b): (&P, &P),
    s: f64,
    mut at: impl FnMut(f64) -> Option<P>,
    value: impl Fn(&P) -> f64,
    same_side: impl Fn(&P) -> bool,
    done: impl Fn(&P, &P) -> bool,
    secant_ok: impl Fn(&P) -> bool,
) -> Option<(End<P>, End<P>)> {
    let mut lo = End { s: 0.0, f: value(a), p: a.clone() };
    let mut hi = End { s, f: value(b), p: b.clone() };
    let mut kept = 0i8;
    for _ in 0..200 {
        if done(&lo.p, &hi.p) || hi.s - lo.s < 1e-14 * s.max(1.0) {
            break;
        }
        let mid = 0.5 * (lo.s + hi.s);
        let secant = (lo.s * hi.f - hi.s * lo.f) / (hi.f - lo.f);
        let opposite = (lo.f > 0.0) != (hi.f > 0.0);
        let inside = secant > lo.s + 1e-3 * (hi.s - lo.s) && secant < hi.s - 1e-3 * (hi.s - lo.s);
        let m = if opposite && inside && secant_ok(&lo.p) { secant } else { mid };
        let p = at(m)?;
        let f = value(&p);
        if same_side(&p) {
            lo = End { s: m, f, p };
            if kept == -1 {
                hi.f *= 0.5;
            }
            kept = -1;
        } else {
            hi = End { s: m, f, p };
            if kept == 1 {
                lo.f *= 0.5;
            }
            kept = 1;
        }
    }
    Some((lo, hi))
}

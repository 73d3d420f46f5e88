//! The exact method's driver: piece after piece, with the same events, statistics and
//! observer interface as Dormand–Prince.

use super::crossing::{Search, first_crossing};
use super::piece::{Piece, PointOnPiece, Shape};
use crate::method::{GearSystem, Step, StepObserver};
use gearbif_ode::{MAX_CHATTER_EVENTS, MAX_EVENTS, Options, Outcome, Stats, Status};

/// One piece of an exact trajectory on `[t0, t1]`: the closed form of `(x, v)` and, with
/// `N = 6`, of the fundamental matrix `Φ(t) = E(t − t0) Φ(t0)`.
#[derive(Debug, Clone)]
pub struct Span<const N: usize> {
    piece: Piece,
    /// The end in the integration's clock, and as observers see it.
    t1_clock: f64,
    t1: f64,
    y0: [f64; N],
    y1: [f64; N],
    /// The closed form's point at `t1`.
    end: PointOnPiece,
}

impl<const N: usize> Span<N> {
    /// The span of `piece` from `y0`, still of length zero: the driver builds the piece in
    /// place, searches it, then [`Span::finish`]es it (a span is about 250 bytes, and a copy
    /// per piece shows in the profile).
    #[inline]
    fn begin(piece: Piece, y0: [f64; N]) -> Self {
        let end = piece.start();
        Span { t1_clock: piece.s0, t1: piece.tau0, piece, y0, y1: y0, end }
    }

    /// Ends the span at `t1` of the integration's clock, shown as `shown`, whose point there is
    /// `end` if already evaluated.
    #[inline]
    fn finish(&mut self, t1: f64, shown: f64, end: Option<PointOnPiece>) {
        let dt = t1 - self.piece.s0;
        self.end = end.unwrap_or_else(|| self.piece.point(dt));
        self.t1_clock = t1;
        self.t1 = shown;
        self.y1 = state_on(&self.piece, &self.y0, dt, [self.end.x, self.end.v]);
    }

    /// The closed form's point at `t1` (`x`, `v` those of [`Span::y1`], with `x''` and the
    /// forcing's phase there).
    pub fn end(&self) -> &PointOnPiece {
        &self.end
    }

    /// The start, as observers see the time (the unwrapped `τ`).
    pub fn t0(&self) -> f64 {
        self.piece.tau0
    }

    /// The end, as observers see the time.
    pub fn t1(&self) -> f64 {
        self.t1
    }

    /// The piece's length in the integration's clock (`t1 − t0` up to the rounding of the
    /// unwrapped times).
    pub fn duration(&self) -> f64 {
        self.t1_clock - self.piece.s0
    }

    pub fn y0(&self) -> [f64; N] {
        self.y0
    }

    pub fn y1(&self) -> [f64; N] {
        self.y1
    }

    /// The piece's closed form.
    pub fn piece(&self) -> &Piece {
        &self.piece
    }

    /// The state at `t ∈ [t0, t1]` (times as observers see them).
    #[inline]
    pub fn at(&self, t: f64) -> [f64; N] {
        if t == self.t1 { self.y1 } else { self.state(t - self.piece.tau0) }
    }

    fn state(&self, dt: f64) -> [f64; N] {
        state_on(&self.piece, &self.y0, dt, self.piece.state(dt))
    }
}

/// The state `dt` into `piece` from `y0` at its start, whose `(x, v)` there is `xv`; with
/// `N = 6` the fundamental matrix's columns are carried by the piece's transition matrix.
#[inline]
fn state_on<const N: usize>(piece: &Piece, y0: &[f64; N], dt: f64, xv: [f64; 2]) -> [f64; N] {
    let mut y = *y0;
    y[0] = xv[0];
    y[1] = xv[1];
    if N == 6 {
        let e = piece.transition(dt);
        for col in [2, 4] {
            let (p, q) = (y0[col], y0[col + 1]);
            y[col] = e[0][0] * p + e[0][1] * q;
            y[col + 1] = e[1][0] * p + e[1][1] * q;
        }
    }
    y
}

/// The recent state events, for the chattering guard of [`Options`].
struct Chatter {
    times: [f64; MAX_CHATTER_EVENTS],
    count: usize,
}

impl Chatter {
    /// Records an event at `t`; true when too many fell within `opts.chatter_span`.
    fn push(&mut self, t: f64, opts: &Options) -> bool {
        let n = opts.chatter_events.min(MAX_CHATTER_EVENTS);
        let slot = self.count % n;
        let oldest = self.times[slot];
        self.times[slot] = t;
        self.count += 1;
        self.count > n && t - oldest <= opts.chatter_span
    }
}

/// The shapes of the last few equations met: a trajectory of the ideal gear alternates between
/// three (the gap and two contact stiffnesses, or a few more), and a shape costs a kernel's
/// series coefficients to build. The keys `(a, c, f₁)` sit apart from the shapes (NaN in an
/// empty slot matches nothing), so a lookup compares a few adjacent numbers.
struct Shapes {
    keys: [[f64; 3]; 4],
    shapes: [Shape; 4],
    next: usize,
}

impl Shapes {
    fn new() -> Self {
        Shapes { keys: [[f64::NAN; 3]; 4], shapes: [Shape::new(0.0, 0.0, 0.0); 4], next: 0 }
    }

    #[inline]
    fn get(&mut self, a: f64, c: f64, f1: f64) -> &Shape {
        let hit = self.keys.iter().position(|k| k[0] == a && k[1] == c && k[2] == f1);
        let i = hit.unwrap_or_else(|| {
            let i = self.next;
            self.next = (i + 1) % self.keys.len();
            self.keys[i] = [a, c, f1];
            self.shapes[i] = Shape::new(a, c, f1);
            i
        });
        &self.shapes[i]
    }
}

/// Propagates `sys` from `(t0, y0)` to `t_end` in closed form. `stats.steps` counts pieces
/// and `stats.rhs_evals` closed-form evaluations; events and time events are as for
/// Dormand–Prince, and so is every status.
pub(crate) fn propagate<const N: usize, S: GearSystem<N>, O: StepObserver<N>>(
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    opts: &Options,
    observer: &mut O,
) -> Outcome<N> {
    let mut stats = Stats::default();
    let (mut t, mut y) = (t0, y0);
    let status = run(sys, &mut t, &mut y, t_end, opts, observer, &mut stats);
    Outcome { status, t, y, stats }
}

fn run<const N: usize, S: GearSystem<N>, O: StepObserver<N>>(
    sys: &mut S,
    t: &mut f64,
    y: &mut [f64; N],
    t_end: f64,
    opts: &Options,
    observer: &mut O,
    stats: &mut Stats,
) -> Status {
    // Settle the mode valid at the start, as Dormand–Prince does.
    let mut settled = false;
    for _ in 0..MAX_EVENTS {
        let Some(i) = (0..sys.event_count()).find(|&i| sys.event(i, *t, y) < 0.0) else {
            settled = true;
            break;
        };
        stats.events += 1;
        if sys.apply_state_event(i, *t, y).is_break() {
            return Status::Stopped;
        }
    }
    if !settled {
        return Status::Chattering;
    }
    let mut chatter = Chatter { times: [f64::NEG_INFINITY; MAX_CHATTER_EVENTS], count: 0 };
    let mut next_te = sys.next_time_event(*t);
    let mut shapes = Shapes::new();
    loop {
        if *t >= t_end {
            return Status::Finished;
        }
        if stats.steps >= opts.max_steps {
            return Status::MaxSteps;
        }
        let stop = next_te.map_or(t_end, |te| te.min(t_end));
        if stop > *t {
            let (coef, edges, n_edges) = sys.gear().linear_piece();
            let shape = shapes.get(coef.a, coef.c, coef.f1);
            if shape.amplitude() > crate::method::MAX_HARMONIC_AMPLITUDE {
                // A resonant, lightly damped piece the double-precision closed form cannot
                // hold (see `Method::supports_model`): stop rather than go on wrong.
                return Status::StepUnderflow;
            }
            let shown = sys.shown_time(*t);
            let mut span =
                Span::begin(Piece::from_shape_at(shape, coef.f0, coef.theta, *t, shown, y[0], y[1]), *y);
            let piece = &span.piece;
            let found = first_crossing(piece, &edges[..n_edges], stop - *t, &mut stats.rhs_evals);
            let (t_new, event) = match found.search {
                Search::Clear => (stop, None),
                Search::Crossing { index, t: dt } => ((*t + dt).min(stop), Some(index)),
                Search::Failed => return Status::StepUnderflow,
            };
            // The search's last evaluation is the end state when it was made at the end.
            let end = found.at.filter(|(dt, _)| *dt == t_new - piece.s0).map(|(_, p)| p);
            if end.is_none() {
                stats.rhs_evals += 1;
            }
            span.finish(t_new, sys.shown_time(t_new), end);
            stats.steps += 1;
            let flow = observer.step(&Step::Exact(&span));
            *t = t_new;
            *y = span.y1;
            if flow.is_break() {
                return Status::Stopped;
            }
            if let Some(i) = event {
                stats.events += 1;
                if sys.apply_state_event(i, *t, y).is_break() {
                    return Status::Stopped;
                }
                if chatter.push(*t, opts) {
                    return Status::Chattering;
                }
                continue;
            }
        }
        // Landed on the stop: the end, or a time event.
        if *t >= t_end {
            return Status::Finished;
        }
        if next_te.is_some_and(|te| te <= *t) {
            stats.time_events += 1;
            let flow = sys.apply_time_event(*t, y);
            let wrapped = sys.time_after_event(*t);
            if wrapped != *t {
                // The clock wrapped: the chattering guard's times move with it.
                for r in &mut chatter.times {
                    *r -= *t - wrapped;
                }
                *t = wrapped;
            }
            next_te = sys.next_time_event(*t);
            if flow.is_break() || next_te.is_some_and(|te| te <= *t || te.is_nan()) {
                return Status::Stopped;
            }
        }
    }
}

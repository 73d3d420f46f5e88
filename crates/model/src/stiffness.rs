//! The meshing stiffness `k(τ)` as a lazy, seeded stream of constant pieces.
//!
//! Cycle `j` (one tooth entering contact) starts at `τ_j = j·P + φ + ε_j`, never before the end
//! of the previous high phase. A second tooth pair is then in contact for `d·P`, at `k_hi,j`;
//! after that one pair carries the load, at `k_min`, until `τ_{j+1}`. With amplitude noise
//! `k_hi,j = max(0, k_max + σ_k ξ_j)`. Broken teeth change a cycle as [`FaultKind`] says.
//!
//! Times are those of a frame: a stream counts them from `2π·m` for a whole number `m` of
//! forcing periods ([`StiffnessStream::rebase`]), so that a trajectory can keep its time as a
//! period count and a phase. Each switch is kept as a cycle index and offsets from the cycle's
//! nominal start `j·P`, which do not depend on the frame, and is placed in the frame as
//! `(j·P − 2π·m) + offsets`: with `P = 2π` (the default, taken as exactly the forcing period)
//! that is `(j − m)·2π + offsets`, the same numbers in every frame, so an ideal gear's
//! stiffness is the same function of the phase in every period.
//!
//! The draws `ε_j ~ N(0, σ_δ²)` and `ξ_j ~ N(0, 1)` come from two ChaCha8 streams (stream 0
//! and 1) keyed by the task's seed, in cycle order, so the pieces depend on the seed alone. In
//! `tooth` mode the `Z` draws of each kind are made once, up front, and reused every revolution.

use crate::params::{FaultKind, NoiseMode, StiffnessParams};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::TAU;

/// The low part of 2π: `TAU + TAU_LO` is 2π to about 32 digits.
const TAU_LO: f64 = 2.4492935982947064e-16;

/// A switch time independent of the frame: `((j·P − 2π·m) + φ + eps) + extra` in frame `m`
/// (summed in that order, as the absolute times always were).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mark {
    j: i64,
    eps: f64,
    extra: f64,
}

impl Mark {
    /// The same switch `d` later.
    fn plus(self, d: f64) -> Mark {
        Mark { extra: self.extra + d, ..self }
    }

    const NEVER: Mark = Mark { j: 0, eps: f64::NEG_INFINITY, extra: 0.0 };
}

/// What places a [`Mark`] in a frame: the mesh period, the phase `φ` and the frame.
#[derive(Debug, Clone, Copy)]
struct Clock {
    period: f64,
    phase: f64,
    frame: i64,
}

impl Clock {
    /// The time of `mark` in the frame.
    #[inline]
    fn time(self, mark: Mark) -> f64 {
        let origin = if self.period == TAU {
            (mark.j - self.frame) as f64 * TAU
        } else {
            // j·P − 2π·m, the products exact (two-product) and 2π to 32 digits, so that the
            // difference keeps its digits however large the frame.
            let (j, m) = (mark.j as f64, self.frame as f64);
            let p = j * self.period;
            let q = m * TAU;
            let (pe, qe) = (j.mul_add(self.period, -p), m.mul_add(TAU, -q));
            (p - q) + (pe - qe - m * TAU_LO)
        };
        ((origin + self.phase) + mark.eps) + mark.extra
    }

    /// `seg`'s times in the frame.
    #[inline]
    fn retime(self, seg: &mut Segment) {
        if seg.start != f64::NEG_INFINITY {
            seg.start = self.time(seg.from);
        }
        seg.end = self.time(seg.to);
    }
}

/// A piece of constant stiffness on `[start, end)`, in the times of its stream's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub start: f64,
    pub end: f64,
    pub k: f64,
    /// The high phases in it whose amplitude was clamped at zero (equal neighbours are merged,
    /// so a piece may hold more than one).
    pub clamps: u32,
    /// `start` and `end` independent of the frame.
    from: Mark,
    to: Mark,
}

/// One mesh cycle before it is cut into pieces.
#[derive(Debug, Clone, Copy)]
struct Cycle {
    j: i64,
    start: f64,
    mark: Mark,
    k_hi: f64,
    /// `k_max + σ_k ξ_j` was negative and `k_hi` is its clamp at 0.
    clamped: bool,
}

/// Merging equal neighbours never looks further ahead than this many pieces.
const MAX_MERGE: usize = 256;

/// The stiffness of one realization, generated lazily and in order.
#[derive(Debug, Clone)]
pub struct StiffnessStream {
    p: StiffnessParams,
    sigma_delta: f64,
    /// σ_k in units of stiffness (`sigma_k`, or `sigma_k_rel·|k_max − k_min|`).
    sigma_k: f64,
    high_span: f64,
    broken: Vec<bool>,
    pitch: ChaCha8Rng,
    amplitude: ChaCha8Rng,
    tooth_eps: Vec<f64>,
    tooth_xi: Vec<f64>,
    /// The cycle whose pieces are produced next, and the one after it (its start ends them).
    current: Cycle,
    next: Cycle,
    /// The pieces of `current` not yet handed out.
    pending: [Option<Segment>; 2],
    peeked: Option<Segment>,
    first: bool,
    clamped: u64,
    cycles: u64,
    /// Times are counted from `2π·frame`.
    frame: i64,
}

impl StiffnessStream {
    /// The stiffness of the realization with this `seed`. The parameters must be valid.
    pub fn new(params: &StiffnessParams, seed: u64) -> Self {
        Self::from_cycle(params, seed, Self::first_cycle(params), 0)
    }

    /// The same stream as [`StiffnessStream::new`], positioned so that its first pieces cover
    /// time `t0`: its pieces from there on are those of `new` (up to where a run of more than
    /// 256 equal pieces is cut). Where every cycle is a function of its index alone (no pitch
    /// noise, and amplitude noise only per tooth, drawn up front) it starts a few cycles
    /// before `t0` at once; with `cycle` noise the draws come in cycle order, so it generates
    /// every cycle from the start (about one draw of each kind per cycle, cheap next to the
    /// integration of the same span). Continuing a trajectory at a later time (a quasi-static
    /// sweep's chain) calls this.
    pub fn starting_near(params: &StiffnessParams, seed: u64, t0: f64) -> Self {
        Self::starting_near_in_frame(params, seed, 0, t0)
    }

    /// [`StiffnessStream::starting_near`] in frame `frame`: its times are counted from
    /// `2π·frame`, and `t0` is such a time.
    pub fn starting_near_in_frame(params: &StiffnessParams, seed: u64, frame: u64, t0: f64) -> Self {
        let frame = frame as i64;
        let t0 = t0 + frame as f64 * TAU;
        let first = Self::first_cycle(params);
        // Cycle starts are then `j·P + φ` (no pitch noise, and a high phase that cannot reach
        // the next cycle), and amplitudes are drawn up front or not at all.
        let by_index = params.sigma_delta_abs() == 0.0
            && (params.noise == NoiseMode::Tooth || params.sigma_k == 0.0)
            && params.duty < 0.999;
        let near = ((t0 - params.phase) / params.period).floor();
        if by_index && near.is_finite() && near - 2.0 > first as f64 && near < 2f64.powi(52) {
            Self::from_cycle(params, seed, near as i64 - 2, frame)
        } else {
            Self::from_cycle(params, seed, first, frame)
        }
    }

    /// Two cycles before τ = 0, so the first piece covers the start of any run.
    fn first_cycle(params: &StiffnessParams) -> i64 {
        (-params.phase / params.period).floor() as i64 - 2
    }

    fn from_cycle(params: &StiffnessParams, seed: u64, j0: i64, frame: i64) -> Self {
        let z = params.wheel_teeth as usize;
        let mut pitch = ChaCha8Rng::seed_from_u64(seed);
        pitch.set_stream(0);
        let mut amplitude = ChaCha8Rng::seed_from_u64(seed);
        amplitude.set_stream(1);
        let sigma_delta = params.sigma_delta_abs();
        let (mut tooth_eps, mut tooth_xi) = (Vec::new(), Vec::new());
        if params.noise == NoiseMode::Tooth {
            if sigma_delta > 0.0 {
                tooth_eps = (0..z).map(|_| sigma_delta * normal(&mut pitch)).collect();
            }
            if params.sigma_k_abs() > 0.0 {
                tooth_xi = (0..z).map(|_| normal(&mut amplitude)).collect();
            }
        }
        let mut broken = vec![false; z];
        for &t in &params.fault.teeth {
            broken[t as usize] = true;
        }
        let placeholder = Cycle { j: 0, start: 0.0, mark: Mark::NEVER, k_hi: 0.0, clamped: false };
        let mut s = StiffnessStream {
            p: params.clone(),
            sigma_delta,
            sigma_k: params.sigma_k_abs(),
            high_span: params.duty * params.period,
            broken,
            pitch,
            amplitude,
            tooth_eps,
            tooth_xi,
            current: placeholder,
            next: placeholder,
            pending: [None, None],
            peeked: None,
            first: true,
            clamped: 0,
            cycles: 0,
            frame,
        };
        s.current = s.make_cycle(j0, None);
        s.next = s.make_cycle(j0 + 1, Some(s.current));
        s.cut_current();
        s
    }

    /// How often amplitude noise drove `k_hi` below zero (and was clamped to 0), over every
    /// cycle the stream has drawn (those before a continued run's start and the one drawn
    /// ahead included; a trajectory counts its own with [`crate::Gear::clamped`]).
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// How many mesh cycles have been generated.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// The clock that places marks in the stream's frame.
    #[inline]
    fn clock(&self) -> Clock {
        Clock { period: self.p.period, phase: self.p.phase, frame: self.frame }
    }

    /// The time of `mark` in the stream's frame.
    #[inline]
    fn time(&self, mark: Mark) -> f64 {
        self.clock().time(mark)
    }

    /// Moves the stream's frame `periods` forcing periods on: its times, and those of `piece`
    /// (a piece it handed out), are then counted from `2π·(frame + periods)`.
    pub fn rebase(&mut self, periods: u64, piece: &mut Segment) {
        self.frame += periods as i64;
        let clock = self.clock();
        clock.retime(piece);
        self.current.start = clock.time(self.current.mark);
        self.next.start = clock.time(self.next.mark);
        for seg in self.pending.iter_mut().flatten() {
            clock.retime(seg);
        }
        if let Some(seg) = self.peeked.as_mut() {
            clock.retime(seg);
        }
    }

    fn tooth(&self, j: i64) -> usize {
        j.rem_euclid(self.p.wheel_teeth as i64) as usize
    }

    fn make_cycle(&mut self, j: i64, prev: Option<Cycle>) -> Cycle {
        self.cycles += 1;
        let tooth = self.tooth(j);
        let eps = match self.p.noise {
            _ if self.sigma_delta == 0.0 => 0.0,
            NoiseMode::Cycle => self.sigma_delta * normal(&mut self.pitch),
            NoiseMode::Tooth => self.tooth_eps[tooth],
        };
        let xi = match self.p.noise {
            _ if self.sigma_k == 0.0 => 0.0,
            NoiseMode::Cycle => normal(&mut self.amplitude),
            NoiseMode::Tooth => self.tooth_xi[tooth],
        };
        let nominal_mark = Mark { j, eps, extra: 0.0 };
        let nominal = self.time(nominal_mark);
        // Overlapping noisy windows: a cycle starts no earlier than the previous high phase ends.
        let (start, mark) = match prev {
            Some(c) if c.start + self.high_span > nominal => {
                let m = c.mark.plus(self.high_span);
                (self.time(m), m)
            }
            _ => (nominal, nominal_mark),
        };
        let mut k_hi = self.p.k_max + self.sigma_k * xi;
        let clamped = k_hi < 0.0;
        if clamped {
            k_hi = 0.0;
            self.clamped += 1;
        }
        Cycle { j, start, mark, k_hi, clamped }
    }

    fn present(&self, j: i64) -> bool {
        !self.broken[self.tooth(j)]
    }

    /// Cuts `current` into its high and low pieces.
    fn cut_current(&mut self) {
        let c = self.current;
        let high_mark = c.mark.plus(self.high_span);
        let high_end = self.time(high_mark);
        // Whether the high phase's stiffness is made from the (possibly clamped) draw.
        let (k_high, k_low, drawn) = match self.p.fault.kind {
            FaultKind::MissingPulse => {
                let k_high = if self.present(c.j) {
                    c.k_hi
                } else {
                    c.k_hi - self.p.fault.severity * (c.k_hi - self.p.k_min)
                };
                (k_high, self.p.k_min, true)
            }
            FaultKind::MissingTooth => {
                // Teeth j−1 and j share the high phase of cycle j; tooth j alone carries the low.
                let both = self.present(c.j - 1) && self.present(c.j);
                let k_high = match (self.present(c.j - 1), self.present(c.j)) {
                    (true, true) => c.k_hi,
                    (false, false) => 0.0,
                    _ => self.p.k_min,
                };
                (k_high, if self.present(c.j) { self.p.k_min } else { 0.0 }, both)
            }
        };
        let start = if self.first { f64::NEG_INFINITY } else { c.start };
        self.first = false;
        let clamps = u32::from(c.clamped && drawn);
        self.pending[0] =
            Some(Segment { start, end: high_end, k: k_high, clamps, from: c.mark, to: high_mark });
        self.pending[1] = (self.next.start > high_end).then_some(Segment {
            start: high_end,
            end: self.next.start,
            k: k_low,
            clamps: 0,
            from: high_mark,
            to: self.next.mark,
        });
    }

    fn raw_next(&mut self) -> Segment {
        loop {
            for slot in 0..2 {
                if let Some(s) = self.pending[slot].take() {
                    return s;
                }
            }
            self.current = self.next;
            self.next = self.make_cycle(self.current.j + 1, Some(self.current));
            self.cut_current();
        }
    }

    /// The next piece of constant stiffness. Neighbours of equal stiffness are merged, so each
    /// piece's end is a real switch (up to a bounded look-ahead).
    pub fn next_segment(&mut self) -> Segment {
        let mut s = self.peeked.take().unwrap_or_else(|| self.raw_next());
        for _ in 0..MAX_MERGE {
            let n = self.raw_next();
            if n.k == s.k {
                s.end = n.end;
                s.to = n.to;
                s.clamps += n.clamps;
            } else {
                self.peeked = Some(n);
                break;
            }
        }
        s
    }

    /// Moves `piece`, the last piece this stream handed out, on to the one in force at `t`
    /// (right-continuous: at a switch, the new piece).
    pub fn advance(&mut self, piece: &mut Segment, t: f64) {
        while piece.end <= t {
            *piece = self.next_segment();
        }
    }

    /// The pieces that cover `[0, tau_end]`, for plots and checks.
    pub fn pieces_until(params: &StiffnessParams, seed: u64, tau_end: f64) -> Vec<Segment> {
        let mut stream = StiffnessStream::new(params, seed);
        let mut out = Vec::new();
        loop {
            let s = stream.next_segment();
            if s.end > 0.0 {
                out.push(s);
            }
            if s.end >= tau_end {
                return out;
            }
        }
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// The value of piecewise-constant pieces at `tau` (right-continuous), or `None` outside them.
pub fn value_at(pieces: &[Segment], tau: f64) -> Option<f64> {
    let i = pieces.partition_point(|s| s.end <= tau);
    pieces.get(i).filter(|s| s.start <= tau).map(|s| s.k)
}

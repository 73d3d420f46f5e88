//! The integration loop: Dormand–Prince steps, step control, time and state events.

use crate::events::{EventScan, first_crossing};
use crate::options::MAX_CHATTER_EVENTS;
use crate::tableau::*;
use crate::{Dense, MAX_EVENTS, Observer, Options, System};
use std::ops::ControlFlow;

/// Why an integration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Reached the end time.
    Finished,
    /// The observer or the system asked to stop.
    Stopped,
    /// The step size fell below the resolution of the time axis.
    StepUnderflow,
    /// Too many state events in too short a time (see [`Options::chatter_events`]).
    Chattering,
    /// The step budget [`Options::max_steps`] ran out.
    MaxSteps,
}

/// Work counts of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Located state events.
    pub events: u64,
    /// Time events landed on.
    pub time_events: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.rhs_evals += o.rhs_evals;
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.events += o.events;
        self.time_events += o.time_events;
    }
}

/// The end of an integration.
#[derive(Clone, Debug)]
pub struct Outcome<const N: usize> {
    pub status: Status,
    /// The time reached.
    pub t: f64,
    /// The state at `t`.
    pub y: [f64; N],
    pub stats: Stats,
}

/// Integrates `sys` from `(t0, y0)` to `t_end` (forward in time) with Dormand–Prince 5(4).
///
/// Every accepted step goes to `observer` with its dense output. Time events are landed on
/// exactly, and the step size proposed before the clip is kept for the step after it. State
/// events are located on the dense output (with the interior and extremum checks of
/// [`crate::events`]) and the step is cut there, so no step straddles a mode boundary.
///
/// The system must already be in the mode that is valid at `y0`; an event function that is
/// negative at `t0` is applied as an event at once. A system whose clock wraps
/// ([`System::time_after_event`]) has `t_end` in its last frame, or ends the integration
/// itself (a time event that returns `Break`, with `t_end` infinite).
pub fn integrate<const N: usize, S: System<N>, O: Observer<N>>(
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    opts: &Options,
    observer: &mut O,
) -> Outcome<N> {
    Integrator::new(sys, t0, y0, opts).run(t_end, observer)
}

struct Integrator<'a, const N: usize, S: System<N>> {
    sys: &'a mut S,
    opts: &'a Options,
    t: f64,
    y: [f64; N],
    /// `f(t, y)` in the current mode (the first stage of the next step).
    f: [f64; N],
    h: f64,
    fac_old: f64,
    last_rejected: bool,
    next_time_event: Option<f64>,
    stats: Stats,
    /// The stages of the last step that the dense output needs: k1, k3, k4, k5, k6.
    stages: [[f64; N]; 5],
    recent_events: [f64; MAX_CHATTER_EVENTS],
    n_events: usize,
}

impl<'a, const N: usize, S: System<N>> Integrator<'a, N, S> {
    fn new(sys: &'a mut S, t0: f64, y0: [f64; N], opts: &'a Options) -> Self {
        assert!(sys.event_count() <= MAX_EVENTS, "at most {MAX_EVENTS} event functions");
        let next_time_event = sys.next_time_event(t0);
        let mut it = Integrator {
            sys,
            opts,
            t: t0,
            y: y0,
            f: [0.0; N],
            h: 0.0,
            fac_old: 1e-4,
            last_rejected: false,
            next_time_event,
            stats: Stats::default(),
            stages: [[0.0; N]; 5],
            recent_events: [f64::NEG_INFINITY; MAX_CHATTER_EVENTS],
            n_events: 0,
        };
        it.eval_f();
        it.h = match (opts.fixed_step, opts.h0) {
            (Some(h), _) | (None, Some(h)) => h,
            (None, None) => it.initial_step(),
        };
        it
    }

    fn eval_f(&mut self) {
        self.sys.rhs(self.t, &self.y, &mut self.f);
        self.stats.rhs_evals += 1;
    }

    /// Hairer's `hinit`: a first step from the sizes of `y`, `f` and an estimate of `f'`.
    fn initial_step(&mut self) -> f64 {
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let m = self.opts.controlled(N);
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..m {
            let sk = atol + rtol * self.y[i].abs();
            dnf += (self.f[i] / sk).powi(2);
            dny += (self.y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
        h = h.min(self.opts.h_max);
        let y1: [f64; N] = std::array::from_fn(|i| self.y[i] + h * self.f[i]);
        let mut f1 = [0.0; N];
        self.sys.rhs(self.t + h, &y1, &mut f1);
        self.stats.rhs_evals += 1;
        let der2: f64 = (0..m).map(|i| ((f1[i] - self.f[i]) / (atol + rtol * self.y[i].abs())).powi(2)).sum();
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(0.2) };
        (100.0 * h).min(h1).min(self.opts.h_max)
    }

    /// Applies, at the start, any event whose function is already negative.
    fn settle_initial_mode(&mut self) -> Option<Status> {
        for _ in 0..MAX_EVENTS {
            let i = (0..self.sys.event_count()).find(|&i| self.sys.event(i, self.t, &self.y) < 0.0)?;
            self.stats.events += 1;
            if self.sys.apply_state_event(i, self.t, &mut self.y).is_break() {
                return Some(Status::Stopped);
            }
            self.eval_f();
        }
        Some(Status::Chattering)
    }

    fn run<O: Observer<N>>(mut self, t_end: f64, observer: &mut O) -> Outcome<N> {
        let status = self.run_loop(t_end, observer);
        Outcome { status, t: self.t, y: self.y, stats: self.stats }
    }

    fn run_loop<O: Observer<N>>(&mut self, t_end: f64, observer: &mut O) -> Status {
        if let Some(status) = self.settle_initial_mode() {
            return status;
        }
        let fixed = self.opts.fixed_step.is_some();
        let expo = 0.2 - self.opts.beta * 0.75;
        let mut scan = EventScan::<N>::new(self.opts.event_samples);
        loop {
            if self.t >= t_end {
                return Status::Finished;
            }
            if self.stats.steps >= self.opts.max_steps {
                return Status::MaxSteps;
            }
            // Clip the step to the next stop: the end or a time event, landing on it exactly.
            let h_proposed = self.h.min(self.opts.h_max);
            let stop_at = self.next_time_event.map_or(t_end, |te| te.min(t_end));
            let (h, t_new, clipped) = if self.t + 1.01 * h_proposed >= stop_at {
                (stop_at - self.t, stop_at, true)
            } else {
                // The step the stages take is the one the clock makes: `t + h` rounds, and a
                // step of `h` booked as `fl(t + h) − t` would shift the forcing's phase against
                // the state by up to half an ulp of `t` every step (the floor near 1e-11).
                let t_new = self.t + h_proposed;
                (t_new - self.t, t_new, false)
            };
            let resolution = 8.0 * f64::EPSILON * self.t.abs().max(1.0);
            if h <= resolution {
                if !clipped {
                    return Status::StepUnderflow;
                }
                // Already at the stop, up to rounding: land on it without a step.
                self.t = stop_at;
                if self.land_on_stop(t_end).is_break() {
                    return Status::Stopped;
                }
                continue;
            }

            let (y_new, f_new, err_vec) = self.stage(h, t_new);
            let err = if fixed { 0.0 } else { self.error_norm(&y_new, &err_vec) };

            if !(err <= 1.0) {
                // Rejected (or not finite): shrink and try again.
                self.stats.rejected += 1;
                let fac11 = if err.is_finite() { err.powf(expo) } else { 1.0 / self.opts.fac_min };
                self.h = h / (1.0 / self.opts.fac_min).min(fac11 / self.opts.safety);
                self.last_rejected = true;
                continue;
            }

            // Accepted: propose the next step (PI controller).
            self.stats.steps += 1;
            let mut h_next = if fixed {
                self.opts.fixed_step.unwrap_or(h)
            } else {
                let fac11 = err.powf(expo);
                let fac = (fac11 / self.fac_old.powf(self.opts.beta) / self.opts.safety)
                    .clamp(1.0 / self.opts.fac_max, 1.0 / self.opts.fac_min);
                self.fac_old = err.max(1e-4);
                let mut hn = h / fac;
                if self.last_rejected {
                    hn = hn.min(h);
                }
                hn
            };
            self.last_rejected = false;
            if clipped && !fixed {
                // A step shortened to land on an event says little about the scale of the
                // solution: keep the size proposed before the clip.
                h_next = h_next.max(h_proposed);
            }
            self.h = h_next;

            let mut dense = self.dense_output(h, t_new, &y_new, &f_new);
            let crossing = if self.sys.event_count() > 0 {
                first_crossing(&*self.sys, &dense, &self.y, &self.f, &y_new, &f_new, &mut scan)
            } else {
                None
            };

            match crossing {
                Some((i, theta)) if theta < 1.0 => {
                    let mut t_ev = dense.time(theta);
                    let mut h_ev = t_ev - self.t;
                    if h_ev > 0.0 && self.opts.real_step_events {
                        // A real step to the event: the fourth-order dense output's error would
                        // otherwise floor the accuracy at tight tolerances. One Newton step on
                        // that real step then moves the event time onto the boundary.
                        let (mut y_ev, mut f_ev, _) = self.stage(h_ev, t_ev);
                        let e = self.sys.event(i, t_ev, &y_ev);
                        if let Some(rate) = self.sys.event_rate(i, t_ev, &y_ev, &f_ev)
                            && rate != 0.0
                            && (e / rate).abs() < 0.5 * h_ev
                            && e != 0.0
                        {
                            h_ev -= e / rate;
                            t_ev = self.t + h_ev;
                            h_ev = t_ev - self.t;
                            (y_ev, f_ev, _) = self.stage(h_ev, t_ev);
                        }
                        // The state handed on must be just past the boundary, as the system and
                        // the observers expect: nudge the time forward if it is not.
                        for _ in 0..4 {
                            let e = self.sys.event(i, t_ev, &y_ev);
                            if e < 0.0 || h_ev >= h {
                                break;
                            }
                            let rate = self.sys.event_rate(i, t_ev, &y_ev, &f_ev).unwrap_or(0.0);
                            let push = if rate < 0.0 { e / -rate } else { 0.0 };
                            h_ev = (h_ev + push + 4.0 * f64::EPSILON * t_ev.abs().max(1.0)).min(h);
                            t_ev = self.t + h_ev;
                            h_ev = t_ev - self.t;
                            (y_ev, f_ev, _) = self.stage(h_ev, t_ev);
                        }
                        dense = self.dense_output(h_ev, t_ev, &y_ev, &f_ev);
                    } else {
                        dense.y1 = dense.at_theta(theta);
                        dense.t1 = t_ev;
                    }
                    self.t = t_ev;
                    self.y = dense.y1;
                    if self.show(observer, &dense).is_break() {
                        return Status::Stopped;
                    }
                    if let Some(s) = self.apply_state_event(i) {
                        return s;
                    }
                }
                other => {
                    if self.show(observer, &dense).is_break() {
                        self.t = t_new;
                        self.y = y_new;
                        return Status::Stopped;
                    }
                    self.t = t_new;
                    self.y = y_new;
                    self.f = f_new;
                    if let Some((i, _)) = other
                        && let Some(s) = self.apply_state_event(i)
                    {
                        return s;
                    }
                    if clipped && self.land_on_stop(t_end).is_break() {
                        return Status::Stopped;
                    }
                }
            }
        }
    }

    /// One Dormand–Prince step of size `h` from the current point: the new state, its
    /// derivative (the FSAL stage) and the error estimate's vector.
    #[inline]
    fn stage(&mut self, h: f64, t_new: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let (t, y, k1) = (self.t, self.y, self.f);
        let sys = &*self.sys;
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut k5 = [0.0; N];
        let mut k6 = [0.0; N];
        let mut k7 = [0.0; N];
        let ys: [f64; N] = std::array::from_fn(|i| y[i] + h * A21 * k1[i]);
        sys.rhs(t + C2 * h, &ys, &mut k2);
        let ys: [f64; N] = std::array::from_fn(|i| y[i] + h * (A31 * k1[i] + A32 * k2[i]));
        sys.rhs(t + C3 * h, &ys, &mut k3);
        let ys: [f64; N] = std::array::from_fn(|i| y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]));
        sys.rhs(t + C4 * h, &ys, &mut k4);
        let ys: [f64; N] =
            std::array::from_fn(|i| y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]));
        sys.rhs(t + C5 * h, &ys, &mut k5);
        let ys: [f64; N] = std::array::from_fn(|i| {
            y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
        });
        sys.rhs(t_new, &ys, &mut k6);
        let y_new: [f64; N] = std::array::from_fn(|i| {
            y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i])
        });
        sys.rhs(t_new, &y_new, &mut k7);
        self.stats.rhs_evals += 6;
        let err: [f64; N] = std::array::from_fn(|i| {
            h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        });
        // Keep the stages the dense output needs.
        self.stages = [k1, k3, k4, k5, k6];
        (y_new, k7, err)
    }

    /// The RMS of the error over the controlled components, scaled by their tolerances.
    fn error_norm(&self, y_new: &[f64; N], err: &[f64; N]) -> f64 {
        let m = self.opts.controlled(N);
        let mut sum = 0.0;
        for i in 0..m {
            let sk = self.opts.atol + self.opts.rtol * self.y[i].abs().max(y_new[i].abs());
            sum += (err[i] / sk).powi(2);
        }
        (sum / m as f64).sqrt()
    }

    fn dense_output(&self, h: f64, t_new: f64, y_new: &[f64; N], f_new: &[f64; N]) -> Dense<N> {
        let [k1, k3, k4, k5, k6] = &self.stages;
        let y = &self.y;
        let mut c = [[0.0; N]; 5];
        for i in 0..N {
            let ydiff = y_new[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            c[0][i] = y[i];
            c[1][i] = ydiff;
            c[2][i] = bspl;
            c[3][i] = ydiff - h * f_new[i] - bspl;
            c[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * f_new[i]);
        }
        Dense { t0: self.t, t1: t_new, h, c, y1: *y_new }
    }

    /// The step ended on a mode boundary: switch the mode and restart from there.
    fn apply_state_event(&mut self, i: usize) -> Option<Status> {
        self.stats.events += 1;
        let stop = self.sys.apply_state_event(i, self.t, &mut self.y).is_break();
        self.eval_f();
        if stop {
            return Some(Status::Stopped);
        }
        let n = self.opts.chatter_events.min(MAX_CHATTER_EVENTS);
        let slot = self.n_events % n;
        let oldest = self.recent_events[slot];
        self.recent_events[slot] = self.t;
        self.n_events += 1;
        if self.n_events > n && self.t - oldest <= self.opts.chatter_span {
            return Some(Status::Chattering);
        }
        None
    }

    /// Hands a step to the observer, in the times the system shows ([`System::shown_time`]).
    #[inline]
    fn show<O: Observer<N>>(&self, observer: &mut O, dense: &Dense<N>) -> ControlFlow<()> {
        let (t0, t1) = (self.sys.shown_time(dense.t0), self.sys.shown_time(dense.t1));
        if t0 == dense.t0 && t1 == dense.t1 {
            observer.step(dense)
        } else {
            observer.step(&Dense { t0, t1, ..dense.clone() })
        }
    }

    /// The step landed on the end or on a time event.
    fn land_on_stop(&mut self, t_end: f64) -> ControlFlow<()> {
        if self.t >= t_end {
            return ControlFlow::Continue(());
        }
        if self.next_time_event.is_some_and(|te| te <= self.t) {
            self.stats.time_events += 1;
            let flow = self.sys.apply_time_event(self.t, &mut self.y);
            let t = self.sys.time_after_event(self.t);
            if t != self.t {
                // The clock wrapped: the chattering guard's times move with it.
                let shift = self.t - t;
                for r in &mut self.recent_events {
                    *r -= shift;
                }
                self.t = t;
            }
            self.next_time_event = self.sys.next_time_event(self.t);
            self.eval_f();
            flow?;
            if self.next_time_event.is_some_and(|te| !(te > self.t)) {
                // A system whose next time event does not advance would stall the integration.
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    }
}

//! The attractor mapper: one trajectory in, its label, exponents, features, windows and (with
//! early stopping) the catalogued attractor it is certain of out. Basin maps, bifurcation
//! diagrams and jump statistics are loops over [`map_trajectory`].

use crate::catalogue::{Attractor, EarlyStop, MatchSettings, StopReason};
use crate::ends::settled_smoothly_across;
use crate::features::Features;
use crate::label::{Label, Reason, Thresholds, classify, exponents};
use crate::periodic::trailing_repeats;
use crate::response::{Response, ResponseWatch};
use crate::signals::{MeshForceMeter, SignalError, SignalRecorder, Signals, SpectrumSettings};
use crate::tangent::orthonormalize;
use crate::windows::{JumpStats, Window, WindowMatch, jump_stats, label_window};
use gearbif_model::gear_pair::ForceStats;
use gearbif_model::{
    Integrator, ModelParams, RunSpec, TrajectoryEnd, TrajectoryStatus, simulate_landed_from_with_steps,
};
use gearbif_ode::Stats;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::f64::consts::TAU;
use std::ops::ControlFlow;

/// How trajectories are analysed (the job's `[analysis]`, resolved).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapperSettings {
    /// Integrate the tangent dynamics for the Lyapunov spectrum and the windows' exponents.
    pub lyapunov: bool,
    /// Periods after the transient that the labeller uses.
    pub label_periods: u64,
    /// Periods per window (0: no windows).
    pub window: u64,
    pub thresholds: Thresholds,
    pub matching: MatchSettings,
    /// A regular window lies within this mean distance of a reference orbit to be assigned it.
    pub near: f64,
    /// A chaotic window has at least this share of its points in a reference attractor's cells
    /// (or their neighbours) to be assigned it.
    pub share: f64,
    /// Measure the elastic mesh force `k g` over the labelled periods ([`Mapped::mesh_force`]):
    /// for a `[gear]` job's physical columns; off, it costs nothing.
    #[serde(default)]
    pub mesh_force: bool,
    /// Record the order spectra and fault indicators of the labelled periods
    /// ([`crate::signals`]); `None`: no recorder, nothing sampled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spectra: Option<SpectrumSettings>,
    /// Measure the response features ([`Mapped::response`]); off (for runs whose label alone
    /// is wanted, such as a job's pilots), no step is measured and `response` is `None`.
    #[serde(default = "measured", skip_serializing_if = "is_measured")]
    pub response: bool,
}

fn measured() -> bool {
    true
}

fn is_measured(response: &bool) -> bool {
    *response
}

impl Default for MapperSettings {
    fn default() -> Self {
        MapperSettings {
            lyapunov: true,
            label_periods: 1000,
            window: 100,
            thresholds: Thresholds::default(),
            matching: MatchSettings::default(),
            near: 1.0,
            share: 0.5,
            mesh_force: false,
            spectra: None,
            response: true,
        }
    }
}

/// Everything the mapper learnt of one trajectory.
#[derive(Debug, Clone)]
pub struct Mapped {
    pub status: gearbif_model::TrajectoryStatus,
    pub stats: Stats,
    pub label: Label,
    pub period: Option<u32>,
    /// Why the label is `unresolved`: a failed trajectory's status, or the labeller's reason.
    pub reason: Option<Reason>,
    /// `[λ_max, λ_min]` per unit τ over the labelled periods (not for early-stopped runs: their
    /// labelled periods were cut short).
    pub lyapunov: Option<[f64; 2]>,
    pub features: Features,
    /// The strobe index of `features.orbit[0]` (periodic).
    pub orbit_n0: Option<u64>,
    /// The catalogued orbit the run stopped on, and why.
    pub stopped: Option<(u32, StopReason)>,
    /// Periods integrated in all.
    pub periods: u64,
    pub windows: Vec<Window>,
    pub jumps: Option<JumpStats>,
    /// How often amplitude noise was clamped at zero.
    pub clamped: u64,
    /// The response features: a periodic run's over the whole orbits of its settled end (`None`
    /// when not one orbit settled), or for a run stopped on a catalogued orbit the orbit's (as
    /// the run that found it measured it); any other's over the labelled periods that ran; `None`
    /// if no time was measured.
    pub response: Option<Response>,
    /// The state `(x, v)` where the run ended, at `τ = end_tau`.
    pub end_state: [f64; 2],
    pub end_tau: f64,
    /// The state at the strobe point [`Clock::handover`] names (if the run got there): where the
    /// next link of a quasi-static sweep's chain starts.
    pub handover: Option<[f64; 2]>,
    /// For a periodic run with exponents: whether it settled onto its orbit from its start
    /// without a jump ([`crate::ends::settled_smoothly`]), the continuity a chain's matching
    /// relies on.
    pub settled_smoothly: Option<bool>,
    /// With [`MapperSettings::mesh_force`]: the mean and largest elastic mesh force over the
    /// labelled periods that ran (`None` for a failed run, or when none ran).
    pub mesh_force: Option<ForceStats>,
    /// With [`MapperSettings::spectra`]: the spectra and indicators of the labelled periods, or
    /// why there are none (too few periods ran, say). `None` without a recorder or for a failed
    /// trajectory.
    pub signals: Option<Result<Signals, SignalError>>,
}

/// What to watch for while mapping: catalogued attractors to stop on, and the reference
/// (noise-free) attractors that windows are labelled against.
pub struct Watch<'a> {
    pub early_stop: Option<EarlyStop<'a>>,
    pub references: &'a [&'a Attractor],
}

/// Maps one trajectory. `on_record(n, τ, [x, v])` receives the `spec.record` strobe points after
/// the transient; the labeller sees `settings.label_periods` of them, whatever `record` is. With
/// early stopping the run ends once its label is certain, but never before the recorded points
/// are all written: it must be on a catalogued orbit (a streak of `stop_periodic` points, looked
/// for only after the transient, which must still hold when the run may stop), and the labeller
/// must already call its own labelled points so far periodic with that orbit's period, so that
/// its label, period and orbit are those the full run would give (issue #32). It is labelled
/// by that verdict, and reports the orbit's whole-orbit response.
///
/// A trajectory that fails (escapes, chatters, underflows) is `unresolved` with its status as
/// the reason, and has no exponents and no features: it joins no attractor.
pub fn map_trajectory(
    params: &ModelParams,
    seed: u64,
    spec: &RunSpec,
    opts: impl Into<Integrator>,
    settings: &MapperSettings,
    watch: Watch<'_>,
    on_record: impl FnMut(u64, f64, [f64; 2]),
) -> Mapped {
    map_trajectory_from(params, seed, 0, spec, opts, settings, watch, on_record)
}

/// [`map_trajectory`] for a run that continues its realization's clock after `offset` forcing
/// periods (see [`gearbif_model::simulate_landed_from`]): the links of a quasi-static sweep's
/// chain. Strobe indices `n` count from the run's own start; `τ` is the clock's.
#[allow(clippy::too_many_arguments)]
pub fn map_trajectory_from(
    params: &ModelParams,
    seed: u64,
    offset: u64,
    spec: &RunSpec,
    opts: impl Into<Integrator>,
    settings: &MapperSettings,
    watch: Watch<'_>,
    on_record: impl FnMut(u64, f64, [f64; 2]),
) -> Mapped {
    let clock = Clock { offset, handover: None };
    map_link(params, seed, clock, spec, opts, settings, watch, on_record)
}

/// Where a run sits on its realization's clock, and the strobe point at which it hands its state
/// over to the next run of a quasi-static sweep's chain.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Clock {
    /// Periods of the clock before the run starts.
    pub offset: u64,
    /// The strobe index whose state [`Mapped::handover`] gives; the run never stops before it.
    pub handover: Option<u64>,
}

/// [`map_trajectory_from`] for a link of a chain: the state at strobe `clock.handover` is kept
/// for the next link, and early stopping waits for it, so what is handed over depends on the
/// task's schedule alone, never on `record` or on early stopping (issue #19).
#[allow(clippy::too_many_arguments)]
pub fn map_link(
    params: &ModelParams,
    seed: u64,
    clock: Clock,
    spec: &RunSpec,
    opts: impl Into<Integrator>,
    settings: &MapperSettings,
    watch: Watch<'_>,
    on_record: impl FnMut(u64, f64, [f64; 2]),
) -> Mapped {
    let opts = &opts.into();
    if settings.lyapunov {
        drive::<6>(params, seed, clock, spec, opts, settings, watch, on_record)
    } else {
        drive::<2>(params, seed, clock, spec, opts, settings, watch, on_record)
    }
}

/// The transient's strobe points kept for [`settled_smoothly_across`] (the first ones, from the
/// start; the rest of a longer transient is skipped).
const PATH_CAP: usize = 4096;

/// Periods kept one by one for the response of a periodic run (at most).
const RESPONSE_KEEP: u64 = 4096;

/// A run settled onto its orbit without a jump when its distances to it stay below this many
/// times its start's distance, shrunk at its own rate ([`settled_smoothly_across`]).
const SETTLE_SLACK: f64 = 4.0;

#[allow(clippy::too_many_arguments)]
fn drive<const N: usize>(
    params: &ModelParams,
    seed: u64,
    clock: Clock,
    spec: &RunSpec,
    opts: &Integrator,
    settings: &MapperSettings,
    mut watch: Watch<'_>,
    mut on_record: impl FnMut(u64, f64, [f64; 2]),
) -> Mapped {
    let offset = clock.offset;
    let transient = spec.transient;
    let full = RunSpec { record: spec.record.max(settings.label_periods), ..spec.clone() };
    let last_record = transient + spec.record;
    // The recorded points are written in full and a chain's handover state is reached; with
    // neither to wait for, a run may stop at once.
    let stop_from = (if spec.record == 0 { 0 } else { last_record }).max(clock.handover.unwrap_or(0));
    let last_label = transient + settings.label_periods;
    // A stop at the run's last strobe point would save nothing: the run ends there anyway.
    let last = transient + full.record;
    // The exact method is accurate to round-off: its thresholds are those of the tightest
    // Dormand–Prince tolerance the thresholds know.
    let (rtol, atol) = match opts.method {
        gearbif_model::Method::Exact => (1e-12, 1e-12),
        gearbif_model::Method::Dopri5 => (opts.options.rtol, opts.options.atol),
    };
    let thresholds = settings.thresholds.for_tolerance(rtol, atol);
    let revolution = params.stiffness.revolution_periods().map(|m| m as usize);
    let mut certain = None;
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(settings.label_periods.min(1 << 16) as usize);
    let mut logs: Vec<[f64; 2]> = Vec::new();
    let mut path: Vec<[f64; 2]> = vec![[spec.x0, spec.v0]];
    let mut handover = None;
    let mut first_label_n = None;
    let mut stopped = None;
    let mut periods = 0;
    let stop_keep = if watch.early_stop.is_some() { settings.matching.stop_periodic as u64 } else { 0 };
    let keep = stop_keep.max(settings.label_periods.min(RESPONSE_KEEP)) as usize;
    let response = settings.response.then(|| {
        RefCell::new(ResponseWatch::new(
            params.eta,
            spec.section_phase,
            offset,
            transient + 1,
            last_label,
            keep,
        ))
    });
    // The labelled periods, `(τ_transient, τ_last_label]` on the run's clock: the response
    // watch's labelled window. A run recording spectra does not stop before their end.
    let strobe = |n: u64| (offset + n) as f64 * TAU + spec.section_phase;
    let mut force =
        settings.mesh_force.then(|| MeshForceMeter::new(params, seed, strobe(transient), strobe(last_label)));
    let mut recorder = settings
        .spectra
        .as_ref()
        .map(|s| SignalRecorder::new(params, seed, strobe(transient), settings.label_periods, s));
    let stop_from = if recorder.is_some() { stop_from.max(last_label) } else { stop_from };
    let on_step = |step: &gearbif_model::Step<'_, N>| {
        if let Some(r) = &response {
            r.borrow_mut().step(step);
        }
        if let Some(f) = &mut force {
            f.step(step);
        }
        if let Some(Ok(r)) = &mut recorder {
            r.step(step);
        }
    };
    let end: TrajectoryEnd<N> = simulate_landed_from_with_steps::<N, _, _>(
        params,
        seed,
        offset,
        &full,
        opts,
        |n, tau, y| {
            periods = n;
            if let Some(r) = &response {
                r.borrow_mut().strobe(n);
            }
            let stretch = (N == 6).then(|| {
                let y6: &mut [f64; 6] = (&mut y[..]).try_into().expect("N is 6");
                orthonormalize(y6)
            });
            let p = [y[0], y[1]];
            if clock.handover == Some(n) {
                handover = Some(p);
            }
            if n <= transient && path.len() <= PATH_CAP {
                path.push(p);
            }
            if n > transient && n <= last_record {
                on_record(n, tau, p);
            }
            if n > transient && n <= last_label {
                first_label_n.get_or_insert(n);
                points.push(p);
                if let Some(s) = stretch {
                    logs.push(s);
                }
            }
            if n > transient
                && let Some(es) = &mut watch.early_stop
            {
                certain = es.push(p);
            }
            let on = |(id, _): (u32, StopReason)| {
                let period = watch.early_stop.as_ref().and_then(|es| es.attractor(id)).and_then(|a| a.period);
                let logs = (N == 6).then_some(&logs[..]);
                period
                    .is_some_and(|p| repeats_as_labelled(&points, logs, p as usize, &thresholds, revolution))
            };
            if n >= stop_from
                && n < last
                && let Some(hit) = certain.filter(|&h| on(h))
            {
                stopped = Some(hit);
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
        on_step,
    );
    let response = response.map(RefCell::into_inner);
    let mesh_force = force.and_then(|f| f.finish());
    let stop_tail = settings.matching.stop_periodic as usize;
    if let Some(reason) = failure(end.status) {
        return failed(&end, reason, periods, response.and_then(|r| r.finish(stop_tail)), handover);
    }

    let logs_opt = (N == 6 && !logs.is_empty()).then_some(&logs[..]);
    // The job's own rule labels every run, a stopped one too: its labelled points so far gave
    // the stop's verdict (periodic, the orbit's period).
    let verdict = classify(&points, logs_opt, &thresholds, revolution);
    let lyapunov = if stopped.is_some() { None } else { logs_opt.and_then(exponents) };
    let (label, period) = (verdict.label, verdict.period.map(|p| p as u32));
    let signals = recorder.map(|r| r.and_then(|r| r.finish(period)));
    // A periodic run is measured over the whole orbits of its settled end (issue #19: an
    // early-stopped one over 10 periods cut its orbit); one stopped on a catalogued orbit
    // reports the orbit's, measured over the whole orbits of the full run that found it (its
    // own few settled orbits may still lie 1e-5 off a weakly contracting orbit, issue #32); any
    // other over its labelled periods.
    let orbit_response = stopped.and_then(|(id, _)| watch.early_stop.as_ref().and_then(|es| es.response(id)));
    let response = response.and_then(|r| match period {
        Some(_) if orbit_response.is_some() => orbit_response,
        Some(p) => r.last(orbit_window(&points, p as usize, thresholds.period_tol, r.kept())),
        None => r.finish(stop_tail),
    });
    let mut features =
        Features::new(label, period.map(|p| p as usize), &points, lyapunov, settings.matching.cell);
    if label != Label::Periodic && stopped.is_none() && !params.stiffness.is_noisy() {
        // The evidence of its end, by which a run that is not periodic may still join an orbit
        // (`Catalogue::join_by_end`), and no more than it reads (issue #32: 256 points of every
        // unresolved run were kept, of which 10 were read): its last `stop_periodic` points for
        // `ends_on_orbit`, and the long tail `converges_to` reads only for an unresolved run with
        // a negative exponent.
        let converging = label == Label::Unresolved && lyapunov.is_some_and(|l| l[0] < 0.0);
        let keep = if converging {
            (4 * settings.thresholds.max_period).max(64)
        } else {
            settings.matching.stop_periodic as usize
        };
        features.tail = points[points.len().saturating_sub(keep)..].to_vec();
    }
    let orbit_n0 = match (period, first_label_n) {
        (Some(p), Some(first)) if !features.orbit.is_empty() => {
            let tail = &points[points.len() - p as usize..];
            let k = tail.iter().position(|q| *q == features.orbit[0]).unwrap_or(0);
            Some(first + (points.len() - p as usize + k) as u64)
        }
        _ => None,
    };
    let settled = match (period, lyapunov) {
        (Some(p), Some(l)) if stopped.is_none() => {
            // The transient's strobe points past the head kept in `path` are skipped, not
            // joined up: the points keep their phases (issue #32).
            let skipped = first_label_n.map_or(0, |first| first.saturating_sub(path.len() as u64));
            Some(settled_smoothly_across(
                &path,
                skipped,
                &points,
                p as usize,
                l[0],
                SETTLE_SLACK,
                thresholds.period_tol,
            ))
        }
        _ => None,
    };

    let (windows, jumps) =
        if settings.window > 0 && !watch.references.is_empty() && N == 6 && stopped.is_none() {
            let w = settings.window as usize;
            let by = WindowMatch { near: settings.near, share: settings.share, cell: settings.matching.cell };
            let windows: Vec<Window> = points
                .chunks_exact(w)
                .zip(logs.chunks_exact(w))
                .enumerate()
                .map(|(i, (pts, ls))| {
                    let ftle = ls.iter().map(|l| l[0]).sum::<f64>() / (w as f64 * TAU);
                    label_window(i as u32, pts, ftle, watch.references, &by)
                })
                .collect();
            let stats = jump_stats(&windows, settings.window);
            (windows, Some(stats))
        } else {
            (Vec::new(), None)
        };

    Mapped {
        status: end.status,
        stats: end.stats,
        label,
        period,
        reason: verdict.reason,
        lyapunov,
        features,
        orbit_n0,
        stopped,
        periods,
        windows,
        jumps,
        clamped: end.clamped,
        response,
        end_state: [end.y[0], end.y[1]],
        end_tau: end.tau,
        handover,
        settled_smoothly: settled,
        mesh_force,
        signals,
    }
}

/// Whether the labeller already calls `points` (a run's labelled points so far, with their
/// stretching rates when known) periodic with period `p`: the evidence an early stop needs
/// besides the catalogued orbit. The trailing repeats are checked first, as they are cheap and
/// every route to a period needs at least `2p` of them.
fn repeats_as_labelled(
    points: &[[f64; 2]],
    logs: Option<&[[f64; 2]]>,
    p: usize,
    thresholds: &Thresholds,
    revolution: Option<usize>,
) -> bool {
    trailing_repeats(points, p, thresholds.period_tol) >= 2 * p && {
        let v = classify(points, logs, thresholds, revolution);
        v.label == Label::Periodic && v.period == Some(p)
    }
}

/// The periods a periodic run of period `p` is measured over: the largest whole number of
/// orbits among the periods between its last points that repeat `p` later within `tol` (its
/// settled end), at most `kept`; 0 when not one orbit has settled.
fn orbit_window(points: &[[f64; 2]], p: usize, tol: f64, kept: usize) -> usize {
    let repeats = trailing_repeats(points, p, tol);
    if repeats == 0 {
        return 0;
    }
    // points[len − repeats − p ..] lie on the orbit: the periods between them.
    let on_orbit = (repeats + p).min(points.len()) - 1;
    on_orbit.min(kept) / p * p
}

/// The reason a trajectory with this status failed, if it did.
fn failure(status: TrajectoryStatus) -> Option<Reason> {
    match status {
        TrajectoryStatus::Ok => None,
        TrajectoryStatus::Escaped => Some(Reason::Escaped),
        TrajectoryStatus::Chattering => Some(Reason::Chattering),
        TrajectoryStatus::StepUnderflow => Some(Reason::StepUnderflow),
    }
}

/// What is reported of a failed trajectory: its status and work, nothing to catalogue.
fn failed<const N: usize>(
    end: &TrajectoryEnd<N>,
    reason: Reason,
    periods: u64,
    response: Option<Response>,
    handover: Option<[f64; 2]>,
) -> Mapped {
    Mapped {
        status: end.status,
        stats: end.stats,
        label: Label::Unresolved,
        period: None,
        reason: Some(reason),
        lyapunov: None,
        features: Features::none(),
        orbit_n0: None,
        stopped: None,
        periods,
        windows: Vec::new(),
        jumps: None,
        clamped: end.clamped,
        response,
        end_state: [end.y[0], end.y[1]],
        end_tau: end.tau,
        handover,
        settled_smoothly: None,
        mesh_force: None,
        signals: None,
    }
}

//! The attractor catalogue of a job: trajectories' features grouped into attractors per sweep
//! point, with deterministic ids, and the early-stopping test against it.
//!
//! Periodic orbits match when they have the same period and agree point by point within
//! `orbit_tol` up to a cyclic shift. Other attractors match when the cells their strobe points
//! occupy overlap by at least `min_overlap` of the smaller set (Attractors.jl's featurizing
//! idea); a match adds the new cells to the attractor. Ids are given in the order in which
//! `assign` is called, so feeding trajectories in task order gives ids that do not depend on
//! threads, chunks or shards.
//!
//! Only resolved trajectories (periodic, chaotic, quasiperiodic) found or match attractors. An
//! unresolved one never joins by its cells (a transient visiting a chaotic set's cells is no
//! evidence of being on it, issue #19): it joins an orbit only by the evidence of its own end
//! ([`crate::ends`], [`Catalogue::join_by_end`]). Non-periodic attractors of one point that the
//! overlap test split (short records fill few of their cells) are joined afterwards by
//! [`crate::matching::merge_within_points`], before ids are handed out.
//!
//! Early stopping ([`EarlyStop`]) watches the catalogued *orbits* only: a run in a chaotic
//! set's cells may still settle on an orbit before its labelled periods end (issue #32), so
//! nothing short of those periods tells a full run's label there.

use crate::ends::{Convergence, converges_to, ends_on_orbit};
use crate::features::{Features, overlap, same_orbit};
use crate::label::Label;
use crate::periodic::distance;
use crate::response::Response;
use serde::{Deserialize, Serialize};

/// How attractors are matched and when a trajectory is certain of one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MatchSettings {
    /// Periodic orbits agree point by point within this distance.
    pub orbit_tol: f64,
    /// Cell sets overlap by at least this fraction of the smaller.
    pub min_overlap: f64,
    /// The side of the occupancy cells.
    pub cell: f64,
    /// Early stop: this many consecutive strobe points on a catalogued orbit, each within
    /// `stop_tol` of the orbit point that follows the last (and the run's own points repeat, see
    /// [`crate::mapper`]).
    pub stop_periodic: u32,
    pub stop_tol: f64,
    /// When a run that is not periodic converges onto a catalogued orbit.
    pub convergence: Convergence,
}

impl Default for MatchSettings {
    fn default() -> Self {
        MatchSettings {
            orbit_tol: 1e-4,
            min_overlap: 0.5,
            cell: crate::features::DEFAULT_CELL,
            stop_periodic: 10,
            stop_tol: 1e-3,
            convergence: Convergence::default(),
        }
    }
}

/// One attractor of the catalogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attractor {
    pub id: u32,
    /// The sweep point (index into the product of the model axes) it belongs to.
    pub point: u64,
    pub label: Label,
    pub period: Option<u32>,
    /// The orbit's points (periodic), canonically rotated.
    pub orbit: Vec<[f64; 2]>,
    /// The occupied cells (non-periodic), sorted.
    pub cells: Vec<u64>,
    /// `λ_max` of the first trajectory that found it, when computed.
    pub lyapunov_max: Option<f64>,
    /// Floquet multipliers `(re, im)` of a refined periodic orbit.
    pub multipliers: Option<[(f64, f64); 2]>,
    /// Trajectories assigned to it.
    pub members: u64,
    /// A reference attractor (of the ideal gear at the sweep point's parameters, for windows)
    /// rather than one of the job's own.
    #[serde(default)]
    pub reference: bool,
    /// Where it was first seen, for refining it: the realization's seed and, for an orbit, the
    /// strobe index of `orbit[0]`.
    #[serde(default)]
    pub origin: Origin,
}

/// Where a trajectory's features come from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Origin {
    pub seed: u64,
    pub n0: Option<u64>,
}

/// The attractors found so far.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Catalogue {
    pub settings: MatchSettings,
    pub attractors: Vec<Attractor>,
}

impl Catalogue {
    pub fn new(settings: MatchSettings) -> Self {
        Catalogue { settings, attractors: Vec::new() }
    }

    /// The job's own attractors at one sweep point.
    pub fn of_point(&self, point: u64) -> impl Iterator<Item = &Attractor> {
        self.attractors.iter().filter(move |a| a.point == point && !a.reference)
    }

    /// The reference attractors filed under one sweep point.
    pub fn references_of(&self, point: u64) -> impl Iterator<Item = &Attractor> {
        self.attractors.iter().filter(move |a| a.point == point && a.reference)
    }

    /// The catalogued attractor these features belong to, if any.
    pub fn find(&self, point: u64, f: &Features) -> Option<u32> {
        self.find_kind(point, f, false)
    }

    fn find_kind(&self, point: u64, f: &Features, reference: bool) -> Option<u32> {
        let s = &self.settings;
        self.attractors
            .iter()
            .filter(|a| a.point == point && a.reference == reference)
            .find(|a| match f.label {
                Label::Periodic => a.period == f.period && same_orbit(&a.orbit, &f.orbit, s.orbit_tol),
                Label::Unresolved => false,
                _ => a.label == f.label && overlap(&a.cells, &f.cells) >= s.min_overlap,
            })
            .map(|a| a.id)
    }

    /// The id of the attractor of a trajectory at `point` with features `f`: an existing one
    /// that matches, or a new one. An unresolved trajectory neither matches nor founds one.
    pub fn assign(&mut self, point: u64, f: &Features, origin: Origin) -> Option<u32> {
        self.assign_kind(point, f, origin, false)
    }

    /// Like [`Catalogue::assign`], for the reference attractors filed under `point`.
    pub fn assign_reference(&mut self, point: u64, f: &Features, origin: Origin) -> Option<u32> {
        self.assign_kind(point, f, origin, true)
    }

    fn assign_kind(&mut self, point: u64, f: &Features, origin: Origin, reference: bool) -> Option<u32> {
        if let Some(id) = self.find_kind(point, f, reference) {
            let a = &mut self.attractors[id as usize];
            a.members += 1;
            if !f.cells.is_empty() {
                let mut cells = std::mem::take(&mut a.cells);
                cells.extend_from_slice(&f.cells);
                cells.sort_unstable();
                cells.dedup();
                a.cells = cells;
            }
            return Some(id);
        }
        if f.label == Label::Unresolved {
            return None;
        }
        let id = self.attractors.len() as u32;
        self.attractors.push(Attractor {
            id,
            point,
            label: f.label,
            period: f.period,
            orbit: f.orbit.clone(),
            cells: f.cells.clone(),
            lyapunov_max: f.lyapunov.map(|l| l[0]),
            multipliers: None,
            members: 1,
            reference,
            origin,
        });
        Some(id)
    }

    /// The orbit among `orbits` (periodic features of trajectories at `point`) that the end of a
    /// trajectory which is not periodic shows it on, and how ([`Joined`]): the one it ended on
    /// (its last `stop_periodic` points within `stop_tol`, the early-stopping evidence), else,
    /// for an unresolved trajectory with a negative exponent, the one its last points converge
    /// onto at the rate that exponent gives. The closest such orbit wins; its index is returned.
    pub fn join_by_end(&self, f: &Features, orbits: &[Features]) -> Option<(usize, Joined)> {
        if f.label == Label::Periodic || f.tail.is_empty() {
            return None;
        }
        let s = &self.settings;
        let closest = |test: &dyn Fn(&Features) -> Option<f64>| {
            orbits
                .iter()
                .enumerate()
                .filter(|(_, o)| o.label == Label::Periodic)
                .filter_map(|(i, o)| test(o).map(|d| (d, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, i)| i)
        };
        if let Some(o) = closest(&|o| ends_on_orbit(&f.tail, &o.orbit, s.stop_periodic as usize, s.stop_tol))
        {
            return Some((o, Joined::EndedOnOrbit));
        }
        let lmax = f.lyapunov.map(|l| l[0]).filter(|_| f.label == Label::Unresolved)?;
        closest(&|o| converges_to(&f.tail, &o.orbit, lmax, &s.convergence)).map(|o| (o, Joined::Converging))
    }
}

/// How a trajectory that the labeller did not call periodic was found on a periodic orbit by
/// the evidence of its end, as the `joined_by` column spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Joined {
    /// Its last points lie on the orbit (a chaotic or otherwise unsettled record that ended there).
    EndedOnOrbit,
    /// Its last points converge onto the orbit at the rate its exponent gives.
    Converging,
}

impl Joined {
    pub fn as_str(self) -> &'static str {
        match self {
            Joined::EndedOnOrbit => "ended-on-orbit",
            Joined::Converging => "converging",
        }
    }
}

/// Why a trajectory stopped before its end, as the `stop_reason` column spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// It stayed on a catalogued periodic orbit for `stop_periodic` periods, and its own points
    /// repeat as the labeller asks.
    OnOrbit,
}

impl StopReason {
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::OnOrbit => "on-orbit",
        }
    }
}

/// Watches a trajectory's strobe points and says when it sits on a catalogued orbit of its
/// sweep point. Non-periodic attractors are not watched (see the module docs).
pub struct EarlyStop<'a> {
    settings: &'a MatchSettings,
    candidates: Vec<(&'a Attractor, Streak)>,
    /// Per attractor id of the catalogue: the response measured over whole orbits of the run
    /// that found it, which a run stopped on it reports (SPEC §10).
    responses: &'a [Option<Response>],
}

#[derive(Clone, Copy, Default)]
struct Streak {
    /// The orbit index matched last (periodic).
    phase: usize,
    count: u32,
}

impl<'a> EarlyStop<'a> {
    /// Watches for the orbits of `point` in `catalogue`.
    pub fn new(catalogue: &'a Catalogue, point: u64) -> Self {
        Self::with_responses(catalogue, point, &[])
    }

    /// Like [`EarlyStop::new`], with the whole-orbit response of each attractor of the catalogue
    /// (by id), which a run that stops on it reports.
    pub fn with_responses(catalogue: &'a Catalogue, point: u64, responses: &'a [Option<Response>]) -> Self {
        let candidates = catalogue
            .of_point(point)
            .filter(|a| a.label == Label::Periodic && !a.orbit.is_empty())
            .map(|a| (a, Streak::default()))
            .collect();
        EarlyStop { settings: &catalogue.settings, candidates, responses }
    }

    /// The whole-orbit response of the watched attractor `id`, if known.
    pub fn response(&self, id: u32) -> Option<Response> {
        self.responses.get(id as usize).copied().flatten()
    }

    /// The watched attractor with this id.
    pub fn attractor(&self, id: u32) -> Option<&'a Attractor> {
        self.candidates.iter().map(|(a, _)| *a).find(|a| a.id == id)
    }

    /// Whether there is anything to stop on.
    pub fn is_empty(&self) -> bool {
        self.candidates.is_empty()
    }

    /// The next strobe point. Returns the orbit and the reason while the trajectory follows it
    /// (the streak holds), `None` while it does not: a streak that breaks takes it back. Every
    /// candidate sees every point.
    pub fn push(&mut self, p: [f64; 2]) -> Option<(u32, StopReason)> {
        let s = self.settings;
        let mut certain = None;
        for (a, streak) in &mut self.candidates {
            let n = a.orbit.len();
            let expected = (streak.phase + 1) % n;
            if streak.count > 0 && distance(p, a.orbit[expected]) < s.stop_tol {
                streak.phase = expected;
                streak.count += 1;
            } else if let Some(j) = (0..n).find(|&j| distance(p, a.orbit[j]) < s.stop_tol) {
                *streak = Streak { phase: j, count: 1 };
            } else {
                streak.count = 0;
            }
            if streak.count >= s.stop_periodic {
                certain = certain.or(Some((a.id, StopReason::OnOrbit)));
            }
        }
        certain
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::Features;

    fn periodic(points: &[[f64; 2]]) -> Features {
        Features::new(Label::Periodic, Some(points.len()), points, None, 0.25)
    }

    #[test]
    fn ids_follow_first_appearance_and_orbits_match_across_phases() {
        let mut c = Catalogue::new(MatchSettings::default());
        let a = [[1.0, 0.0], [2.0, 1.0], [0.5, -1.0]];
        let b = [[2.0, 1.0], [0.5, -1.0], [1.0, 0.0]];
        assert_eq!(c.assign(0, &periodic(&a), Origin::default()), Some(0));
        assert_eq!(
            c.assign(0, &periodic(&b), Origin::default()),
            Some(0),
            "the same orbit, seen one strobe later"
        );
        assert_eq!(
            c.assign(1, &periodic(&a), Origin::default()),
            Some(1),
            "another sweep point, another attractor"
        );
        let cloud: Vec<[f64; 2]> =
            (0..200).map(|i| [(i as f64 * 0.37).sin() * 3.0, (i as f64 * 0.73).cos()]).collect();
        let chaotic = Features::new(Label::Chaotic, None, &cloud, Some([0.05, -0.2]), 0.25);
        assert_eq!(c.assign(0, &chaotic, Origin::default()), Some(2));
        let later = Features::new(Label::Chaotic, None, &cloud[50..], Some([0.05, -0.2]), 0.25);
        assert_eq!(c.assign(0, &later, Origin::default()), Some(2));
        assert_eq!(c.attractors[0].members, 2);
        // Unresolved, on the catalogued cloud's cells: overlap is no evidence, it joins nothing
        // (issue #19: transients were written chaotic this way)...
        assert_eq!(
            c.assign(0, &Features::new(Label::Unresolved, None, &cloud, None, 0.25), Origin::default()),
            None
        );
        assert_eq!(c.attractors[2].members, 2);
        // ...and elsewhere founds nothing.
        let far: Vec<[f64; 2]> = cloud.iter().map(|p| [p[0] + 100.0, p[1]]).collect();
        assert_eq!(
            c.assign(0, &Features::new(Label::Unresolved, None, &far, None, 0.25), Origin::default()),
            None
        );
    }

    #[test]
    fn early_stop_needs_a_streak_on_the_orbit_in_order() {
        let mut c = Catalogue::new(MatchSettings { stop_periodic: 4, ..MatchSettings::default() });
        let orbit = [[1.0, 0.0], [2.0, 1.0], [0.5, -1.0]];
        c.assign(0, &periodic(&orbit), Origin::default());
        let mut es = EarlyStop::new(&c, 0);
        // Near the points but out of order: never certain.
        for p in [orbit[0], orbit[2], orbit[1], orbit[0], orbit[2]] {
            assert_eq!(es.push(p), None);
        }
        let mut es = EarlyStop::new(&c, 0);
        let seq = [orbit[1], orbit[2], orbit[0], orbit[1]];
        let got: Vec<_> = seq.iter().map(|&p| es.push([p[0] + 1e-5, p[1]])).collect();
        assert_eq!(got, vec![None, None, None, Some((0, StopReason::OnOrbit))]);
        assert!(EarlyStop::new(&c, 1).is_empty());
    }
}

//! Attractors matched along the sweep axes (SPEC §8): the catalogue's attractors, one per sweep
//! point, joined into attractors that move continuously with the parameters, so that one
//! attractor keeps one id along an axis, and births and deaths are seen.
//!
//! Each attractor is a set of points on the section: its orbit (periodic) or the centres of
//! the cells it occupies. Two attractors at neighbouring sweep points (one index apart along
//! one axis, the others equal) are at the *robust Hausdorff distance* of their sets: the larger
//! of the two directed distances (in the norm max(|Δx|, |Δv|)), each the 90th percentile (the maximum for sets of fewer than
//! ten points) of the distances from one set's points to the nearest point of the other, so a
//! few outlying cells of a chaotic set do not part it from its neighbour. Along each axis in
//! turn, point by point, the pairs closer than the threshold are matched one to one, closest
//! first (ties by catalogue order); matched attractors share an id. An id never holds two
//! attractors of one point, and reference attractors match only reference attractors.
//!
//! Before the distances, *links* are matched: pairs known to be one attractor whatever their
//! distance, because a quasi-static sweep's task started on the first and settled onto the
//! second without a jump (the chain's continuity; near resonance an orbit moves further per step
//! than any threshold that keeps neighbouring attractors apart, issue #19).
//!
//! Matched ids are numbered by the catalogue order of their first attractor, so they depend on
//! the catalogue alone (and it on task order), never on threads or shards.
//!
//! Before any of this, [`merge_within_points`] makes one catalogue entry of the non-periodic
//! attractors of one point that lie within a cell of each other: the overlap test that groups
//! runs into attractors splits one chaotic attractor when a short record fills few of its cells
//! (issue #32: 40 labelled points of a ~100-cell set).

use crate::catalogue::{Attractor, Catalogue};
use crate::features::cell_centre;
use crate::periodic::distance;
use std::collections::HashMap;

/// The share of a set's points whose nearest-point distance the robust Hausdorff distance
/// bounds.
pub const HAUSDORFF_QUANTILE: f64 = 0.9;

/// The catalogue's attractors joined along the axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// Per catalogue attractor (by its index): its matched id.
    pub ids: Vec<u32>,
    /// Per catalogue attractor: no attractor of its id at the previous point along the axis
    /// of births and deaths (and it is not at that axis's first point, nor a reference).
    pub born: Vec<bool>,
    /// Per catalogue attractor: none of its id at the next point (and it is not at the last).
    pub dies: Vec<bool>,
    /// How many matched ids there are.
    pub count: u32,
}

/// The points of an attractor on the section.
pub fn support(a: &Attractor, cell: f64) -> Vec<[f64; 2]> {
    if a.orbit.is_empty() { a.cells.iter().map(|&c| cell_centre(c, cell)).collect() } else { a.orbit.clone() }
}

/// Points bucketed by squares of side `r`, to find each point's nearest neighbour within `r`.
struct Buckets<'a> {
    r: f64,
    points: &'a [[f64; 2]],
    map: HashMap<(i64, i64), Vec<usize>>,
}

impl<'a> Buckets<'a> {
    fn new(points: &'a [[f64; 2]], r: f64) -> Self {
        let mut map: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            map.entry(Self::key(p, r)).or_default().push(i);
        }
        Buckets { r, points, map }
    }

    fn key(p: &[f64; 2], r: f64) -> (i64, i64) {
        ((p[0] / r).floor() as i64, (p[1] / r).floor() as i64)
    }

    /// The distance to the nearest point, if one is within `r`.
    fn nearest(&self, p: &[f64; 2]) -> Option<f64> {
        let (kx, kv) = Self::key(p, self.r);
        let mut best: Option<f64> = None;
        for dx in -1..=1 {
            for dv in -1..=1 {
                for &i in self.map.get(&(kx + dx, kv + dv)).into_iter().flatten() {
                    let d = distance(*p, self.points[i]);
                    if d < self.r && best.is_none_or(|b| d < b) {
                        best = Some(d);
                    }
                }
            }
        }
        best
    }
}

/// The share of a set's cells that must lie within a cell of the other set's for two
/// non-periodic attractors of one point to be one ([`merge_within_points`]): the median, as the
/// windows' `share = 0.5` of points in an attractor's cells or their neighbours.
pub const MERGE_QUANTILE: f64 = 0.5;

/// The directed robust distance from `a` to `b` at `quantile`, if below `cap`.
fn directed(a: &[[f64; 2]], b: &Buckets<'_>, cap: f64, quantile: f64) -> Option<f64> {
    let mut d: Vec<f64> = Vec::with_capacity(a.len());
    let allowed = if a.len() < 10 { 0 } else { a.len() - (quantile * a.len() as f64).ceil() as usize };
    let mut misses = 0;
    for p in a {
        match b.nearest(p) {
            Some(x) => d.push(x),
            None => {
                misses += 1;
                if misses > allowed {
                    return None;
                }
            }
        }
    }
    if a.is_empty() {
        return None;
    }
    // The k-th smallest of all |a| distances, misses counting as infinite.
    let k = a.len() - allowed - 1;
    d.sort_by(f64::total_cmp);
    d.get(k).copied().filter(|&x| x < cap)
}

/// The robust Hausdorff distance between two sets (see the module docs), if below `cap`.
pub fn set_distance(a: &[[f64; 2]], b: &[[f64; 2]], cap: f64) -> Option<f64> {
    set_distance_at(a, b, cap, HAUSDORFF_QUANTILE)
}

/// [`set_distance`] with each directed distance taken at `quantile` of the nearest-point
/// distances (the maximum for sets of fewer than ten points).
pub fn set_distance_at(a: &[[f64; 2]], b: &[[f64; 2]], cap: f64, quantile: f64) -> Option<f64> {
    let (ba, bb) = (Buckets::new(a, cap), Buckets::new(b, cap));
    let ab = directed(a, &bb, cap, quantile)?;
    let ba = directed(b, &ba, cap, quantile)?;
    Some(ab.max(ba))
}

/// Non-periodic attractors of one sweep point and of one label (the job's own, not references,
/// whose ids the windows already hold), whose cell sets are at most one cell apart in the robust
/// Hausdorff distance at the median ([`set_distance_at`] of their cells' centres at
/// [`MERGE_QUANTILE`]; a neighbouring cell's centre is one cell away) are one attractor: two
/// short samples of one chaotic set fill its cells in different places, but most of each lies
/// next to the other's, where another attractor of the point lies cells away. Each group becomes its first
/// attractor (in catalogue order), with the union of the cells and the sum of the members; the
/// others are removed and the catalogue renumbered. Returns, for each old index, the new one.
///
/// Groups are closed under the relation (a chain of near sets is one), and attractors are
/// compared as the catalogue holds them, after every run was assigned, so the result depends on
/// the catalogue alone.
pub fn merge_within_points(catalogue: &mut Catalogue) -> Vec<u32> {
    let all = &catalogue.attractors;
    let cell = catalogue.settings.cell;
    // A neighbouring cell's centre is `cell` away; the next ring's is `2 cell`.
    let cap = 1.5 * cell;
    let mut root: Vec<usize> = (0..all.len()).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    let mergeable =
        |a: &Attractor| !a.reference && a.label != crate::label::Label::Periodic && a.orbit.is_empty();
    let supports: Vec<Option<Vec<[f64; 2]>>> =
        all.iter().map(|a| mergeable(a).then(|| support(a, cell))).collect();
    let mut by_point: HashMap<u64, Vec<usize>> = HashMap::new();
    for (i, a) in all.iter().enumerate().filter(|(_, a)| mergeable(a)) {
        by_point.entry(a.point).or_default().push(i);
    }
    let mut groups: Vec<&Vec<usize>> = by_point.values().filter(|v| v.len() > 1).collect();
    groups.sort_unstable();
    for group in groups {
        for (k, &i) in group.iter().enumerate() {
            for &j in &group[k + 1..] {
                let (Some(a), Some(b)) = (&supports[i], &supports[j]) else { continue };
                if all[i].label == all[j].label && set_distance_at(a, b, cap, MERGE_QUANTILE).is_some() {
                    let (ri, rj) = (find(&mut root, i), find(&mut root, j));
                    root[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let roots: Vec<usize> = (0..all.len()).map(|i| find(&mut root, i)).collect();
    let mut new_index = vec![0u32; all.len()];
    let mut kept: Vec<Attractor> = Vec::with_capacity(all.len());
    for (i, a) in catalogue.attractors.drain(..).enumerate() {
        let r = roots[i];
        if r == i {
            new_index[i] = kept.len() as u32;
            kept.push(Attractor { id: kept.len() as u32, ..a });
        } else {
            // Its root comes first in catalogue order, so it is kept already.
            new_index[i] = new_index[r];
            let into = &mut kept[new_index[r] as usize];
            into.members += a.members;
            into.cells.extend_from_slice(&a.cells);
            into.cells.sort_unstable();
            into.cells.dedup();
        }
    }
    catalogue.attractors = kept;
    new_index
}

/// Union–find over catalogue attractors whose components remember their sweep points.
struct Components {
    parent: Vec<usize>,
    points: Vec<Vec<u64>>,
}

impl Components {
    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Joins the components of `a` and `b` unless they share a sweep point; whether they are
    /// one now.
    fn join(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return true;
        }
        if self.points[ra].iter().any(|p| self.points[rb].binary_search(p).is_ok()) {
            return false;
        }
        let (keep, gone) = if ra < rb { (ra, rb) } else { (rb, ra) };
        let moved = std::mem::take(&mut self.points[gone]);
        self.points[keep].extend(moved);
        self.points[keep].sort_unstable();
        self.parent[gone] = keep;
        true
    }
}

/// `index` in the mixed radix `lens` (the last digit fastest).
fn digits(mut index: u64, lens: &[u64]) -> Vec<u64> {
    let mut out = vec![0; lens.len()];
    for (d, &n) in out.iter_mut().zip(lens).rev() {
        *d = index % n;
        index /= n;
    }
    out
}

/// Matches the attractors of `catalogue` along every axis of a sweep whose axes have lengths
/// `lens` (points numbered in their mixed radix, the last fastest): first the `links` (pairs of
/// catalogue indices at neighbouring points known to be one attractor), then the pairs closer
/// than `threshold`. Births and deaths are read along axis `along`.
pub fn match_along_axes(
    catalogue: &Catalogue,
    lens: &[u64],
    threshold: f64,
    along: Option<usize>,
    links: &[(usize, usize)],
) -> Matching {
    let all = &catalogue.attractors;
    let cell = catalogue.settings.cell;
    let supports: Vec<Vec<[f64; 2]>> = all.iter().map(|a| support(a, cell)).collect();
    let mut by_point: HashMap<u64, Vec<usize>> = HashMap::new();
    for (i, a) in all.iter().enumerate() {
        by_point.entry(a.point).or_default().push(i);
    }
    let linked: std::collections::HashSet<(usize, usize)> =
        links.iter().flat_map(|&(a, b)| [(a, b), (b, a)]).collect();
    let mut comps =
        Components { parent: (0..all.len()).collect(), points: all.iter().map(|a| vec![a.point]).collect() };
    let mut stride = 1u64;
    let strides: Vec<u64> = lens
        .iter()
        .rev()
        .map(|&n| {
            let s = stride;
            stride *= n;
            s
        })
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    let mut points: Vec<u64> = by_point.keys().copied().collect();
    points.sort_unstable();
    for (axis, &step) in strides.iter().enumerate() {
        for &p in &points {
            if digits(p, lens)[axis] == 0 {
                continue;
            }
            let (Some(here), Some(before)) = (by_point.get(&p), by_point.get(&(p - step))) else { continue };
            // (0 for a link, 1 for a distance; the distance; before; here)
            let mut pairs: Vec<(u8, f64, usize, usize)> = Vec::new();
            for &b in before {
                for &h in here {
                    if all[b].reference != all[h].reference {
                        continue;
                    }
                    if linked.contains(&(b, h)) {
                        pairs.push((0, 0.0, b, h));
                    } else if let Some(d) = set_distance(&supports[b], &supports[h], threshold) {
                        pairs.push((1, d, b, h));
                    }
                }
            }
            pairs.sort_by(|x, y| {
                x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2)).then(x.3.cmp(&y.3))
            });
            let (mut used_b, mut used_h) = (Vec::new(), Vec::new());
            for (_, _, b, h) in pairs {
                if used_b.contains(&b) || used_h.contains(&h) {
                    continue;
                }
                if comps.join(b, h) {
                    used_b.push(b);
                    used_h.push(h);
                }
            }
        }
    }

    // Ids by the catalogue order of each component's first attractor.
    let mut id_of_root: HashMap<usize, u32> = HashMap::new();
    let mut ids = Vec::with_capacity(all.len());
    for i in 0..all.len() {
        let r = comps.find(i);
        let next = id_of_root.len() as u32;
        ids.push(*id_of_root.entry(r).or_insert(next));
    }
    let count = id_of_root.len() as u32;

    let (mut born, mut dies) = (vec![false; all.len()], vec![false; all.len()]);
    if let Some(axis) = along.filter(|&a| a < lens.len()) {
        let step = strides[axis];
        let has = |point: u64, id: u32| by_point.get(&point).is_some_and(|v| v.iter().any(|&j| ids[j] == id));
        // Reference attractors are filed under one point of those that share them.
        for (i, a) in all.iter().enumerate().filter(|(_, a)| !a.reference) {
            let k = digits(a.point, lens)[axis];
            born[i] = k > 0 && !has(a.point - step, ids[i]);
            dies[i] = k + 1 < lens[axis] && !has(a.point + step, ids[i]);
        }
    }
    Matching { ids, born, dies, count }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue::{MatchSettings, Origin};
    use crate::features::Features;
    use crate::label::Label;

    /// Issue #32: two short samples of one chaotic set, whose cells overlap by less than half,
    /// are one attractor after the merge, and a set three cells away stays apart; orbits and
    /// other points are left alone.
    #[test]
    fn samples_of_one_chaotic_set_are_merged_and_a_set_apart_is_not() {
        let mut c = Catalogue::new(MatchSettings::default());
        let cell = c.settings.cell;
        // A band of 40 cells along x; the two samples take alternate cells of it.
        let band = |offset: usize| -> Vec<[f64; 2]> {
            (0..20).map(|i| [((2 * i + offset) as f64 + 0.5) * cell, 0.5 * cell]).collect()
        };
        let chaotic = |pts: &[[f64; 2]]| Features::new(Label::Chaotic, None, pts, Some([0.05, -0.2]), cell);
        c.assign(0, &orbit(&[[-5.0, 0.0]]), Origin::default());
        assert_eq!(c.assign(0, &chaotic(&band(0)), Origin::default()), Some(1));
        assert_eq!(c.assign(0, &chaotic(&band(1)), Origin::default()), Some(2), "no overlap at all");
        let far: Vec<[f64; 2]> = band(0).iter().map(|p| [p[0], p[1] + 3.0 * cell]).collect();
        assert_eq!(c.assign(0, &chaotic(&far), Origin::default()), Some(3));
        assert_eq!(c.assign(1, &chaotic(&band(1)), Origin::default()), Some(4), "another point");
        let map = merge_within_points(&mut c);
        assert_eq!(map, [0, 1, 1, 2, 3]);
        assert_eq!(c.attractors.len(), 4);
        assert_eq!((c.attractors[1].members, c.attractors[1].cells.len()), (2, 40));
        assert!(c.attractors.iter().enumerate().all(|(i, a)| a.id == i as u32));
        assert_eq!(c.attractors[2].cells.len(), 20, "the set three cells away keeps its own");
    }

    fn orbit(points: &[[f64; 2]]) -> Features {
        Features::new(Label::Periodic, Some(points.len()), points, None, 0.25)
    }

    #[test]
    fn the_robust_distance_ignores_a_tenth_of_outliers_and_no_more() {
        let a: Vec<[f64; 2]> = (0..100).map(|i| [i as f64 * 0.1, 0.0]).collect();
        let mut b: Vec<[f64; 2]> = a.iter().map(|p| [p[0], 0.05]).collect();
        assert_eq!(set_distance(&a, &b, 0.5), Some(0.05));
        for p in b.iter_mut().take(10) {
            p[1] = 7.0; // ten outliers: their directed distances are beyond the cap
        }
        // b → a: 10 of 100 points have no neighbour, allowed; a → b: a's first ten points
        // are 0.1 .. 1 away from b's nearest kept point, the 90th percentile still 0.05.
        assert_eq!(set_distance(&a, &b, 0.5), Some(0.05));
        b[10][1] = 7.0;
        assert_eq!(set_distance(&b, &a, 0.5), None, "eleven outliers are too many");
        // Small sets: the maximum.
        assert_eq!(set_distance(&[[0.0, 0.0], [1.0, 0.0]], &[[0.0, 0.1], [1.0, -0.3]], 0.5), Some(0.3));
        assert_eq!(set_distance(&[[0.0, 0.0]], &[[0.6, 0.0]], 0.5), None);
    }

    /// A toy one-axis sweep of five points: an orbit that drifts by 0.1 per point throughout,
    /// a second born at point 2 and dying after point 3, and one far away at point 4 alone.
    #[test]
    fn a_drifting_orbit_keeps_its_id_and_births_and_deaths_are_recorded() {
        let mut c = Catalogue::new(MatchSettings::default());
        for p in 0..5u64 {
            let s = p as f64 * 0.1;
            c.assign(p, &orbit(&[[1.0 + s, 0.0], [2.0 + s, 1.0], [0.5 + s, -1.0]]), Origin::default());
            if p == 2 || p == 3 {
                c.assign(p, &orbit(&[[-5.0 + s, 0.0]]), Origin::default());
            }
            if p == 4 {
                c.assign(p, &orbit(&[[-5.0, 3.0]]), Origin::default());
            }
        }
        let m = match_along_axes(&c, &[5], 0.5, Some(0), &[]);
        let drifting: Vec<u32> =
            c.attractors.iter().filter(|a| a.orbit.len() == 3).map(|a| m.ids[a.id as usize]).collect();
        assert_eq!(drifting, [0, 0, 0, 0, 0]);
        let born: Vec<(u64, u32)> = c
            .attractors
            .iter()
            .filter(|a| m.born[a.id as usize])
            .map(|a| (a.point, m.ids[a.id as usize]))
            .collect();
        let dies: Vec<(u64, u32)> = c
            .attractors
            .iter()
            .filter(|a| m.dies[a.id as usize])
            .map(|a| (a.point, m.ids[a.id as usize]))
            .collect();
        assert_eq!(born, [(2, 1), (4, 2)]);
        assert_eq!(dies, [(3, 1)]);
        assert_eq!(m.count, 3);
        // A threshold below the drift parts the drifting orbit at every step.
        let m = match_along_axes(&c, &[5], 0.05, Some(0), &[]);
        assert_eq!(m.count as usize, c.attractors.len());
    }

    #[test]
    fn an_id_never_holds_two_attractors_of_one_point() {
        // A 2 × 2 grid whose four corners hold one orbit each and a second orbit at (1, 1):
        // matched along axis 0 and along axis 1, the loop would close on two orbits of (1, 1).
        let mut c = Catalogue::new(MatchSettings::default());
        let o = |x: f64| orbit(&[[x, 0.0]]);
        c.assign(0, &o(0.0), Origin::default());
        c.assign(1, &o(0.2), Origin::default());
        c.assign(2, &o(0.1), Origin::default());
        c.assign(3, &o(0.45), Origin::default());
        c.assign(3, &o(0.1), Origin::default());
        let m = match_along_axes(&c, &[2, 2], 0.5, None, &[]);
        let at3: Vec<u32> =
            c.attractors.iter().filter(|a| a.point == 3).map(|a| m.ids[a.id as usize]).collect();
        assert_ne!(at3[0], at3[1]);
        assert_eq!(m.ids[0], m.ids[1]);
    }
}

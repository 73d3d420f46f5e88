//! The chains of a quasi-static sweep (SPEC §8): which tasks form which chain, in which order,
//! and with which seed. A pure function of the job, like the task list it orders.
//!
//! With `[sweep] follow = "PATH"`, the tasks that differ only in the followed axis form a
//! chain. A *group* is one start: a point of the other axes, an initial condition and a
//! realization (in that order, the last fastest, as in the task list). Its chains are its
//! directions, `up` (the axis in file order) and `down` (reversed), and with `direction = "both"`
//! the down chain continues from the up chain's last state. So a group is one quasi-static run
//! of the rig, and its tasks are numbered consecutively in the order they run:
//!
//! ```text
//! task id = (group · D + d) · L + step        chain = group · D + d
//! ```
//!
//! with `L` the followed axis's length, `D` the directions (1 or 2) and `d` the direction's
//! index. Every task of a group starts from the previous task's handover state (see
//! docs/jobs.md), except the group's first, which starts from the initial condition. A group's
//! tasks share one seed, [`task_seed`]`(master, i)` with `i` the id that the start's task at the
//! followed axis's first value has in the same job without `follow` ([`ChainLayout::seed`]): it
//! depends on the start alone, not on `direction`, so `up`, `down` and `both` see one noise
//! realization per start. Its realization runs on one clock through the whole group. Chunks
//! hold whole groups (see [`ChainLayout::chunk_size`]), so a shard or a resume never splits a
//! chain.

use crate::job::{Direction, Job};
use crate::seed::task_seed;

/// How the tasks of a follow job are laid out in chains.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainLayout {
    /// The followed axis's index among the sweep's axes.
    pub axis: usize,
    /// Its length `L`: the tasks per chain.
    pub len: u64,
    /// As the job says it.
    pub direction: Direction,
    /// Groups: points of the other axes × initial conditions × realizations.
    pub groups: u64,
    /// The product of the lengths of the axes after the followed one.
    pub inner: u64,
    /// Initial conditions × realizations: the groups per point of the other axes.
    pub per_point: u64,
}

/// A task's place in its chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    /// The group (one start) the task belongs to.
    pub group: u64,
    /// The chain's number, `group · D + d`.
    pub chain: u64,
    /// `Up` or `Down`, never `Both`.
    pub direction: Direction,
    /// The index along the chain, from 0.
    pub step: u32,
    /// The index along the followed axis: `step` going up, `L − 1 − step` going down.
    pub axis_index: u64,
}

impl ChainLayout {
    /// The layout of a follow job, `None` for other jobs.
    pub fn of(job: &Job) -> Option<ChainLayout> {
        let follow = job.sweep.follow.as_ref()?;
        let axis = job.sweep.axes.iter().position(|a| a.path == follow.path)?;
        let len = job.sweep.axes[axis].spec.len();
        let others: u64 = job
            .sweep
            .axes
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != axis)
            .map(|(_, a)| a.spec.len())
            .product();
        let inner: u64 = job.sweep.axes[axis + 1..].iter().map(|a| a.spec.len()).product();
        let per_point = job.sweep.initial.len() * job.sweep.realizations as u64;
        let groups = others * per_point;
        Some(ChainLayout { axis, len, direction: follow.direction, groups, inner, per_point })
    }

    /// Directions per group: 2 for `both`, else 1.
    pub fn directions(&self) -> u64 {
        if self.direction == Direction::Both { 2 } else { 1 }
    }

    /// Tasks per group.
    pub fn group_len(&self) -> u64 {
        self.directions() * self.len
    }

    /// The task ids of a group, in the order they run.
    pub fn group_tasks(&self, group: u64) -> std::ops::Range<u64> {
        group * self.group_len()..(group + 1) * self.group_len()
    }

    /// The seed of every task of a group: [`task_seed`] of the id that the group's start has
    /// at the followed axis's first value in the same job without `follow` (the other axes, the
    /// initial condition and the realization in their places). It depends on the start alone,
    /// never on `direction` (issue #19).
    pub fn seed(&self, master: u64, group: u64) -> u64 {
        task_seed(master, self.unfollowed_id(group))
    }

    /// The id of group `group`'s task at the followed axis's first value in the task order of
    /// the job without `follow` (SPEC §4's product: axes, initial conditions, realizations).
    pub fn unfollowed_id(&self, group: u64) -> u64 {
        let (other, rest) = (group / self.per_point, group % self.per_point);
        let (before, after) = (other / self.inner, other % self.inner);
        let point = before * self.len * self.inner + after;
        point * self.per_point + rest
    }

    /// Tasks per chunk: `chunk` rounded down to whole groups, at least one.
    pub fn chunk_size(&self, chunk: u64) -> u64 {
        (chunk / self.group_len()).max(1) * self.group_len()
    }

    /// Where task `id` sits.
    pub fn link(&self, id: u64) -> Link {
        let group = id / self.group_len();
        let within = id % self.group_len();
        let d = within / self.len;
        let step = within % self.len;
        let direction = match (self.direction, d) {
            (Direction::Both, 0) | (Direction::Up, _) => Direction::Up,
            _ => Direction::Down,
        };
        let axis_index = if direction == Direction::Up { step } else { self.len - 1 - step };
        Link { group, chain: group * self.directions() + d, direction, step: step as u32, axis_index }
    }

    /// The id of the task of `group` at `axis_index` going `direction` (`Up` or `Down`), if
    /// the job runs that way.
    pub fn task_at(&self, group: u64, direction: Direction, axis_index: u64) -> Option<u64> {
        let d = match (self.direction, direction) {
            (Direction::Both, Direction::Up) | (Direction::Up, Direction::Up) => 0,
            (Direction::Both, Direction::Down) => 1,
            (Direction::Down, Direction::Down) => 0,
            _ => return None,
        };
        let step = if direction == Direction::Up { axis_index } else { self.len - 1 - axis_index };
        Some(group * self.group_len() + d * self.len + step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TaskList;
    use std::path::Path;

    fn job(extra: &str) -> Job {
        Job::parse(
            &format!(
                "name = \"c\"\nseed = 9\n[sweep]\n\"model.zeta\" = {{ list = [0.05, 0.1] }}\n\"model.omega\" = {{ linspace = [1.0, 2.0, 3] }}\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0]] }}\n{extra}"
            ),
            Path::new("c.toml"),
        )
        .unwrap()
    }

    #[test]
    fn a_group_runs_up_then_down_and_its_tasks_cover_the_product_twice() {
        let j = job("follow = \"model.omega\"\n");
        let t = TaskList::new(&j);
        let c = ChainLayout::of(&j).unwrap();
        assert_eq!((c.axis, c.len, c.groups, c.group_len()), (1, 3, 4, 6));
        assert_eq!(t.len(), 2 * 3 * 2 * 2);
        // Group 1 is zeta = 0.05 from the second start: omega up 1, 1.5, 2, then down 2, 1.5, 1.
        let omegas: Vec<f64> = c.group_tasks(1).map(|id| t.point_values(t.task(id).point)[1]).collect();
        assert_eq!(omegas, [1.0, 1.5, 2.0, 2.0, 1.5, 1.0]);
        let links: Vec<(u64, Direction, u32)> = c
            .group_tasks(1)
            .map(|id| t.task(id).link.map(|l| (l.chain, l.direction, l.step)).unwrap())
            .collect();
        assert_eq!(links[0], (2, Direction::Up, 0));
        assert_eq!(links[5], (3, Direction::Down, 2));
        for id in c.group_tasks(1) {
            let task = t.task(id);
            assert_eq!((task.x0, task.v0, task.seed), (-9.0, -1.0, c.seed(9, 1)));
            assert_eq!(t.point_values(task.point)[0], 0.05);
            let l = task.link.unwrap();
            assert_eq!(c.task_at(l.group, l.direction, l.axis_index), Some(id));
        }
        // Every (point, start) appears once per direction.
        let mut seen: Vec<(u64, u64, Direction)> = (0..t.len())
            .map(|id| {
                let task = t.task(id);
                (task.point, task.v0.to_bits(), task.link.unwrap().direction)
            })
            .collect();
        seen.sort_by_key(|s| (s.0, s.1, s.2 as u8));
        seen.dedup();
        assert_eq!(seen.len(), 24);
        // Chunks hold whole groups.
        assert_eq!(t.chunk_size(), 60);
        let j = job("follow = \"model.omega\"\n[run]\nchunk = 13\n");
        assert_eq!(TaskList::new(&j).chunk_size(), 12);
    }

    #[test]
    fn one_direction_gives_one_chain_per_group() {
        let j = job("follow = \"model.zeta\"\ndirection = \"down\"\n");
        let t = TaskList::new(&j);
        let c = ChainLayout::of(&j).unwrap();
        assert_eq!((c.len, c.groups, t.len()), (2, 6, 12));
        let first = t.task(0);
        assert_eq!(t.point_values(first.point), [0.1, 1.0]);
        assert_eq!(first.link.map(|l| (l.chain, l.direction)), Some((0, Direction::Down)));
        assert_eq!(c.task_at(0, Direction::Up, 0), None);
    }

    /// Issue #19, item 6: chain seeds came from task ids, which depend on the number of
    /// directions, so `up` and `both` gave every start but the first another noise realization.
    #[test]
    fn a_starts_seed_does_not_depend_on_the_direction() {
        let seeds = |extra: &str| {
            let j = job(&format!("follow = \"model.omega\"\n{extra}"));
            let (t, c) = (TaskList::new(&j), ChainLayout::of(&j).unwrap());
            (0..c.groups).map(|g| t.task(c.group_tasks(g).start).seed).collect::<Vec<u64>>()
        };
        let both = seeds("direction = \"both\"\n");
        assert_eq!(both, seeds("direction = \"up\"\n"));
        assert_eq!(both, seeds("direction = \"down\"\n"));
        // Each is the seed of the same start at ω = 1 (the followed axis's first value) in the
        // job without follow: ζ, then the initial condition, the last fastest.
        let plain = TaskList::new(&job(""));
        for (g, (zeta, ic)) in [(0.05, 0), (0.05, 1), (0.1, 0), (0.1, 1)].into_iter().enumerate() {
            let id = (0..plain.len())
                .find(|&id| {
                    let t = plain.task(id);
                    plain.point_values(t.point) == [zeta, 1.0] && plain.initial_index(id) == ic
                })
                .unwrap();
            assert_eq!(both[g], plain.task(id).seed, "group {g}");
        }
        let distinct: std::collections::BTreeSet<_> = both.iter().collect();
        assert_eq!(distinct.len(), 4);
    }
}

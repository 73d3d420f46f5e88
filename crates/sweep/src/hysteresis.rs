//! Hysteresis (SPEC §8): where the up and down chains of one start of a follow job sit on
//! different attractors, as intervals of the followed axis.
//!
//! For each start (a group of [`crate::chains`]) the tasks at each index of the followed axis
//! are paired, one going up and one going down. An interval is a maximal run of consecutive
//! indices where both tasks have an attractor, the two attractors differ, and the pair of
//! attractors, labels and periods stays the same. Only `direction = "both"` has pairs.
//!
//! Only resolved attractors count (SPEC §8): a task the labeller left unresolved has an
//! attractor only if the evidence of its end put it on an orbit; otherwise the pair is no
//! evidence of two attractors, and it is left out, never written (issue #19).

use crate::analysis::Assigned;
use crate::job::Direction;
use crate::tasks::TaskList;
use gearbif_store::{HysteresisRow, HysteresisRows};

/// One interval of one start.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    pub group: u64,
    /// The followed axis's first and last index in the interval.
    pub first: u64,
    pub last: u64,
    pub up: Assigned,
    pub down: Assigned,
}

/// The intervals of a follow job in group order, then axis order, from each task's matched
/// attractor (`assigned[task_id]`).
pub fn intervals(tasks: &TaskList, assigned: &[Assigned]) -> Vec<Interval> {
    let Some(layout) = tasks.chains().filter(|c| c.direction == Direction::Both) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for group in 0..layout.groups {
        let mut open: Option<Interval> = None;
        for i in 0..layout.len {
            let at = |d| assigned[layout.task_at(group, d, i).expect("both directions") as usize];
            let (up, down) = (at(Direction::Up), at(Direction::Down));
            let differ = matches!((up.attractor_id, down.attractor_id), (Some(a), Some(b)) if a != b);
            match &mut open {
                Some(o) if differ && o.up == up && o.down == down => o.last = i,
                _ => {
                    out.extend(open.take());
                    if differ {
                        open = Some(Interval { group, first: i, last: i, up, down });
                    }
                }
            }
        }
        out.extend(open);
    }
    out
}

/// `hysteresis.parquet`'s rows for these intervals.
pub fn rows(tasks: &TaskList, intervals: &[Interval]) -> Option<HysteresisRows> {
    let layout = tasks.chains()?;
    let job = tasks.job();
    let path = &job.sweep.axes[layout.axis].path;
    let others: Vec<String> =
        job.axis_names().into_iter().enumerate().filter(|(i, _)| *i != layout.axis).map(|(_, n)| n).collect();
    let mut rows = HysteresisRows::new(&others);
    for iv in intervals {
        let up_first = tasks.task(layout.task_at(iv.group, Direction::Up, iv.first).expect("both"));
        let up_last = tasks.task(layout.task_at(iv.group, Direction::Up, iv.last).expect("both"));
        let down_chain = layout.task_at(iv.group, Direction::Down, iv.first).map(|id| layout.link(id).chain);
        let mut values = tasks.point_values(up_first.point);
        let from = values.remove(layout.axis);
        let to = tasks.point_values(up_last.point)[layout.axis];
        rows.push(&HysteresisRow {
            path,
            from,
            to,
            points: (iv.last - iv.first + 1) as u32,
            group: iv.group,
            chain_up: up_first.link.map_or(0, |l| l.chain),
            chain_down: down_chain.unwrap_or(0),
            x0: up_first.x0,
            v0: up_first.v0,
            realization: up_first.realization,
            axes: &values,
            up_attractor_id: iv.up.attractor_id.expect("an interval's attractors are known"),
            up_label: iv.up.label.as_str(),
            down_attractor_id: iv.down.attractor_id.expect("an interval's attractors are known"),
            down_label: iv.down.label.as_str(),
            up_period: iv.up.period,
            down_period: iv.down.period,
        });
    }
    Some(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::job::Job;
    use gearbif_analysis::Label;
    use std::path::Path;

    #[test]
    fn intervals_are_the_runs_where_up_and_down_differ() {
        let text = "name = \"h\"\n[sweep]\n\"model.omega\" = { linspace = [1.0, 2.0, 6] }\ninitial = { list = [[-9.0, 1.0]] }\nfollow = \"model.omega\"\n";
        let job = Job::parse(text, Path::new("h.toml")).unwrap();
        let tasks = TaskList::new(&job);
        let a = |id: u32, label, period| Assigned { attractor_id: Some(id), label, period, joined: None };
        let (p, c) = (a(0, Label::Periodic, Some(3)), a(1, Label::Chaotic, None));
        // Up along ω: p p p c c c; down (ω reversed): c c p p p p, so by ω index down is
        // p p p p c c: they differ at ω indices 3 (up c, down p) and nowhere else...
        let up = [p, p, p, c, c, c];
        let down_by_index = [p, p, p, p, c, c];
        let mut assigned = vec![p; 12];
        let layout = tasks.chains().unwrap();
        for i in 0..6 {
            assigned[layout.task_at(0, Direction::Up, i).unwrap() as usize] = up[i as usize];
            assigned[layout.task_at(0, Direction::Down, i).unwrap() as usize] = down_by_index[i as usize];
        }
        let ivs = intervals(&tasks, &assigned);
        assert_eq!(ivs, [Interval { group: 0, first: 3, last: 3, up: c, down: p }]);
        let batch = rows(&tasks, &ivs).unwrap().take_batch();
        let col = |n: &str| batch.column_by_name(n).unwrap().clone();
        let from = col("from");
        let from = from.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
        assert!((from.value(0) - 1.6).abs() < 1e-12, "{}", from.value(0));
        let period = col("down_period");
        let period = period.as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap();
        assert_eq!((period.value(0), col("up_period").is_null(0)), (3, true));
        // ...and an unknown attractor is no evidence of hysteresis.
        assigned[layout.task_at(0, Direction::Down, 3).unwrap() as usize].attractor_id = None;
        assert!(intervals(&tasks, &assigned).is_empty());
    }
}

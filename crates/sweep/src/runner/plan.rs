//! The plan of work: which chunks this invocation owns, and what each chunk runs.
//!
//! A job's tasks are grouped into chunks (the unit of output and of resume: a chunk's files
//! are a function of the job and the chunk index alone). Inside a chunk, tasks are grouped
//! into [`Chain`]s: the chains of a chunk run in parallel, the tasks of a chain in order, and
//! a chunk never splits a chain. Each task of a chain starts from the final state of the one
//! before it. In a follow job (SPEC §8) a chain is a group of [`crate::chains`]: one start's
//! up chain and then its down chain, as the rig would run them; in any other job every task is
//! a chain of its own.

use crate::shard::Shard;
use crate::tasks::TaskList;
use std::ops::Range;

/// The chunks of one invocation: all of the job's, or one shard's.
pub struct Plan<'a> {
    tasks: &'a TaskList,
    owned: Vec<u64>,
}

/// One chunk: its tasks, as chains.
#[derive(Debug, Clone, PartialEq)]
pub struct ChunkPlan {
    pub index: u64,
    /// The chunk's task ids, contiguous.
    pub tasks: Range<u64>,
    /// The chunk's tasks grouped into chains, in task order of their first task; every task of
    /// `tasks` is in exactly one chain.
    pub chains: Vec<Chain>,
}

/// Tasks that run one after the other, in this order, on one worker.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub tasks: Vec<u64>,
}

impl<'a> Plan<'a> {
    /// The plan of `tasks`, restricted to `shard`'s chunks if there is one.
    pub fn new(tasks: &'a TaskList, shard: Option<Shard>) -> Self {
        let owned = match shard {
            Some(s) => s.chunks(tasks.chunks()).collect(),
            None => (0..tasks.chunks()).collect(),
        };
        Plan { tasks, owned }
    }

    pub fn tasks(&self) -> &'a TaskList {
        self.tasks
    }

    /// The chunks this invocation runs, ascending.
    pub fn owned(&self) -> &[u64] {
        &self.owned
    }

    /// The number of tasks in chunk `c`.
    pub fn chunk_len(&self, c: u64) -> u64 {
        let r = self.tasks.chunk_range(c);
        r.end - r.start
    }

    /// The tasks of the owned chunks.
    pub fn owned_tasks(&self) -> u64 {
        self.owned.iter().map(|&c| self.chunk_len(c)).sum()
    }

    /// What chunk `c` runs.
    pub fn chunk(&self, c: u64) -> ChunkPlan {
        let tasks = self.tasks.chunk_range(c);
        let chains = match self.tasks.chains() {
            // Chunks hold whole groups (`TaskList::chunk_size`).
            Some(layout) => {
                let g = layout.group_len();
                (tasks.start / g..tasks.end.div_ceil(g))
                    .map(|group| Chain { tasks: layout.group_tasks(group).collect() })
                    .collect()
            }
            None => tasks.clone().map(|t| Chain { tasks: vec![t] }).collect(),
        };
        ChunkPlan { index: c, tasks, chains }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::job::Job;
    use std::path::Path;

    fn job(chunk: u64) -> Job {
        let text = format!(
            "name = \"plan\"\nseed = 1\n[run]\ntransient = 1\nrecord = 1\nchunk = {chunk}\n[sweep]\n\"model.stiffness.sigma_k\" = {{ list = [0.0, 0.1, 0.2] }}\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0]] }}\n"
        );
        Job::parse(&text, Path::new("plan.toml")).unwrap()
    }

    /// Every task is in exactly one chain of exactly one chunk, and a shard owns its chunks.
    #[test]
    fn chains_cover_each_task_once() {
        let job = job(4);
        let tasks = TaskList::new(&job);
        let plan = Plan::new(&tasks, None);
        assert_eq!(plan.owned(), &[0, 1]);
        let mut seen = Vec::new();
        for &c in plan.owned() {
            let chunk = plan.chunk(c);
            assert_eq!(chunk.index, c);
            let mut ids: Vec<u64> = chunk.chains.iter().flat_map(|ch| ch.tasks.clone()).collect();
            ids.sort_unstable();
            assert_eq!(ids, chunk.tasks.clone().collect::<Vec<_>>());
            seen.extend(ids);
        }
        assert_eq!(seen, (0..tasks.len()).collect::<Vec<_>>());
        assert_eq!(plan.owned_tasks(), 6);
        let shard = Plan::new(&tasks, Shard::new(1, 2));
        assert_eq!((shard.owned(), shard.owned_tasks()), (&[1][..], 2));
    }

    /// A follow job's chunks hold whole groups (up then down), in task order, and a shard
    /// takes whole chunks, so never part of a chain.
    #[test]
    fn a_follow_jobs_chains_are_its_groups() {
        let text = "name = \"plan\"\n[run]\ntransient = 1\nrecord = 1\nchunk = 13\n[sweep]\n\"model.stiffness.sigma_k\" = { list = [0.0, 0.1, 0.2] }\ninitial = { list = [[-9.0, 1.0], [-9.0, -1.0], [1.0, 1.0]] }\nfollow = \"model.stiffness.sigma_k\"\n";
        let job = Job::parse(text, Path::new("plan.toml")).unwrap();
        let tasks = TaskList::new(&job);
        let plan = Plan::new(&tasks, None);
        assert_eq!((tasks.len(), tasks.chunk_size(), plan.owned()), (18, 12, &[0, 1][..]));
        let chunk = plan.chunk(0);
        assert_eq!(chunk.chains, [Chain { tasks: (0..6).collect() }, Chain { tasks: (6..12).collect() }]);
        assert_eq!(plan.chunk(1).chains, [Chain { tasks: (12..18).collect() }]);
        let shard = Plan::new(&tasks, Shard::new(1, 2));
        assert_eq!(shard.owned_tasks(), 6);
    }
}

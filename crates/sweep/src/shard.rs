//! Shards: a deterministic share of a job's chunks, for running one job on several machines.
//!
//! Shard `I` of `N` owns the chunks `c` with `c mod N = I` (round robin, so that a stretch of
//! costly sweep points is spread over every shard). Chunks are numbered over the whole job, and
//! so are their files, so the shards of a job can run at once into one directory on a shared
//! file system: no file is written by two shards. Each shard keeps its own manifest,
//! `shards/shard-IIII-of-NNNN.json`; `gearbif merge` checks them and assembles the tables.

use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count`, as given to `--shard I/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Shard `index` of `count`; `None` unless `index < count`.
    pub fn new(index: u64, count: u64) -> Option<Shard> {
        (index < count).then_some(Shard { index, count })
    }

    /// Whether chunk `c` belongs to this shard.
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index
    }

    /// The chunks of this shard among `0..chunks`, in order.
    pub fn chunks(&self, chunks: u64) -> impl Iterator<Item = u64> + use<> {
        (self.index..chunks).step_by(self.count.min(usize::MAX as u64) as usize)
    }

    /// The name of its manifest, `shard-IIII-of-NNNN.json`.
    pub fn file_name(&self) -> String {
        format!("shard-{:04}-of-{:04}.json", self.index, self.count)
    }

    /// Reads a manifest's name back: `shard-IIII-of-NNNN.json` (at least four digits each).
    pub fn from_file_name(name: &str) -> Option<Shard> {
        let rest = name.strip_prefix("shard-")?.strip_suffix(".json")?;
        let (i, n) = rest.split_once("-of-")?;
        let digits = |s: &str| s.len() >= 4 && s.bytes().all(|b| b.is_ascii_digit());
        if !(digits(i) && digits(n)) {
            return None;
        }
        Shard::new(i.parse().ok()?, n.parse().ok()?)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/N`: two whole numbers, `N ≥ 1` and `0 ≤ I < N`.
    fn from_str(s: &str) -> Result<Shard, String> {
        let expected = "expected I/N, shard I of N with 0 ≤ I < N, such as 0/8";
        let number = |t: &str| -> Result<u64, String> {
            if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                return Err(format!("'{s}' is not of the form I/N ({expected})"));
            }
            t.parse().map_err(|_| format!("'{s}': {t} is too large ({expected})"))
        };
        let (i, n) = s.split_once('/').ok_or_else(|| format!("'{s}' is not of the form I/N ({expected})"))?;
        let (index, count) = (number(i)?, number(n)?);
        if count == 0 {
            return Err(format!("'{s}': the shard count N must be at least 1 ({expected})"));
        }
        Shard::new(index, count).ok_or_else(|| {
            format!("'{s}': the shard index I must be below N = {count}, the shards being 0 to {}", count - 1)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_own_every_chunk_once() {
        for count in 1..7 {
            let mut owners = vec![0; 20];
            for index in 0..count {
                let s = Shard::new(index, count).unwrap();
                for c in s.chunks(20) {
                    assert!(s.owns(c));
                    owners[c as usize] += 1;
                }
                assert_eq!(s.chunks(20).count(), (0..20).filter(|&c| s.owns(c)).count());
            }
            assert!(owners.iter().all(|&o| o == 1), "{count}: {owners:?}");
        }
        assert_eq!(Shard::new(1, 3).unwrap().chunks(8).collect::<Vec<_>>(), [1, 4, 7]);
        assert_eq!(Shard::new(4, 5).unwrap().chunks(3).count(), 0);
    }

    #[test]
    fn i_over_n_parses_and_bad_values_say_why() {
        assert_eq!("3/8".parse(), Ok(Shard { index: 3, count: 8 }));
        assert_eq!("0/1".parse(), Ok(Shard { index: 0, count: 1 }));
        for (bad, says) in [
            ("3/3", "below N = 3"),
            ("5/2", "shards being 0 to 1"),
            ("0/0", "at least 1"),
            ("abc", "not of the form I/N"),
            ("1/", "not of the form I/N"),
            ("/4", "not of the form I/N"),
            ("-1/4", "not of the form I/N"),
            ("1/4/5", "not of the form I/N"),
            (" 1/4", "not of the form I/N"),
            ("1.0/4", "not of the form I/N"),
            ("1/99999999999999999999", "too large"),
        ] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn manifest_names_round_trip() {
        let s = Shard::new(3, 8).unwrap();
        assert_eq!(s.file_name(), "shard-0003-of-0008.json");
        assert_eq!(Shard::from_file_name(&s.file_name()), Some(s));
        let big = Shard::new(12345, 20000).unwrap();
        assert_eq!(Shard::from_file_name(&big.file_name()), Some(big));
        for bad in
            ["shard-3-of-8.json", "shard-0008-of-0008.json", "shard-0001-of-0008.json.partial", "x.json"]
        {
            assert_eq!(Shard::from_file_name(bad), None, "{bad}");
        }
    }
}

//! Splitting a study over processes: `--shard I/N`.
//!
//! The cases to solve (every case but the duplicates, which share their
//! original's outcome) are dealt out in manifest order: the `k`-th of
//! them belongs to shard `k mod N`. Every case is in exactly one shard,
//! whatever the others; the assignment depends only on the manifest. A
//! shard also solves, without writing them, the cases its own cases
//! warm-start from (the baseline, usually) when another shard owns them:
//! the runner is deterministic, so the warm start is the one a single run
//! hands over, and the lap times are the same to the last bit.

use std::fmt;
use std::str::FromStr;

use crate::study::Study;

/// Shard `index` of `count` (0-based: `0/4` ... `3/4`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: usize,
    /// Number of shards, at least 1.
    pub count: usize,
}

impl Shard {
    /// The whole study as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 {
            return Err("the number of shards N must be at least 1, got 0".into());
        }
        if index >= count {
            return Err(format!(
                "shard index {index} is out of range for {count} shards: expected 0 to {}",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard that owns case `i` of `study` (a duplicate belongs to its
    /// original's shard).
    pub fn owner(study: &Study, i: usize, count: usize) -> usize {
        let i = study.cases[i].duplicate_of.unwrap_or(i);
        let k = study.cases[..i]
            .iter()
            .filter(|c| c.duplicate_of.is_none())
            .count();
        k % count.max(1)
    }

    /// Whether this shard owns case `i` of `study`.
    pub fn owns(&self, study: &Study, i: usize) -> bool {
        Self::owner(study, i, self.count) == self.index
    }

    /// `shard-I-of-N`, a file-name label.
    pub fn label(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/N` (`0/4`).
    fn from_str(s: &str) -> Result<Self, String> {
        let shown = crate::persist::quote(s);
        let (i, n) = s.split_once('/').ok_or_else(|| {
            format!("expected I/N (shard I of N, counted from 0, e.g. 0/4), got {shown}")
        })?;
        let parse = |v: &str, what: &str| {
            v.trim().parse::<usize>().map_err(|_| {
                format!("expected I/N with whole numbers I >= 0 and N >= 1, got {shown} ({what} is not a whole number)")
            })
        };
        Shard::new(parse(i, "I")?, parse(n, "N")?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_reject_what_is_out_of_range() {
        assert_eq!("1/4".parse::<Shard>(), Ok(Shard { index: 1, count: 4 }));
        assert_eq!("0/1".parse::<Shard>(), Ok(Shard::ALL));
        let e = "4/4".parse::<Shard>().unwrap_err();
        assert!(e.contains("out of range") && e.contains("0 to 3"), "{e}");
        let e = "0/0".parse::<Shard>().unwrap_err();
        assert!(e.contains("at least 1"), "{e}");
        for bad in ["3", "a/4", "1/b", "-1/4", "1/4/5", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(Shard { index: 2, count: 3 }.to_string(), "2/3");
        assert_eq!(Shard { index: 2, count: 3 }.label(), "shard-2-of-3");
    }
}

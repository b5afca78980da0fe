//! Sample-index ranges `[a, b)` and shards.

use std::fmt;
use std::ops::Range;

/// A sorted set of disjoint, non-adjacent sample-index ranges.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RangeSet(Vec<Range<u32>>);

impl RangeSet {
    /// The empty set.
    pub fn new() -> Self {
        RangeSet(Vec::new())
    }

    /// The set holding just `r`.
    pub fn single(r: Range<u32>) -> Self {
        let mut s = RangeSet::new();
        s.insert(r);
        s
    }

    /// The ranges, sorted.
    pub fn ranges(&self) -> &[Range<u32>] {
        &self.0
    }

    /// Samples covered.
    pub fn count(&self) -> u64 {
        self.0.iter().map(|r| (r.end - r.start) as u64).sum()
    }

    /// One past the last index covered (0 when empty).
    pub fn end(&self) -> u32 {
        self.0.last().map_or(0, |r| r.end)
    }

    /// True when the set is exactly `[0, n)` for some `n` (or empty).
    pub fn is_prefix(&self) -> bool {
        self.0.is_empty() || (self.0.len() == 1 && self.0[0].start == 0)
    }

    /// The first range of `other` that overlaps one of these, if any.
    pub fn overlap(&self, other: &RangeSet) -> Option<Range<u32>> {
        other
            .0
            .iter()
            .find(|b| self.0.iter().any(|a| a.start < b.end && b.start < a.end))
            .cloned()
    }

    /// Adds `r` (empty ranges are ignored); the caller ensures it overlaps nothing.
    pub fn insert(&mut self, r: Range<u32>) {
        if r.start >= r.end {
            return;
        }
        self.0.push(r);
        self.0.sort_by_key(|r| r.start);
        let mut merged: Vec<Range<u32>> = Vec::with_capacity(self.0.len());
        for r in self.0.drain(..) {
            match merged.last_mut() {
                Some(last) if last.end >= r.start => last.end = last.end.max(r.end),
                _ => merged.push(r),
            }
        }
        self.0 = merged;
    }

    /// The gaps of `[0, end)` that no range covers.
    pub fn gaps(&self) -> Vec<Range<u32>> {
        let mut out = Vec::new();
        let mut at = 0;
        for r in &self.0 {
            if r.start > at {
                out.push(at..r.start);
            }
            at = r.end;
        }
        out
    }

    /// Parses the [`Display`](fmt::Display) form: `a-b,c-d` (`-` for empty).
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut set = RangeSet::new();
        if text == "-" {
            return Ok(set);
        }
        for part in text.split(',') {
            let (a, b) = part
                .split_once('-')
                .ok_or_else(|| format!("bad sample range `{part}`"))?;
            let a: u32 = a
                .parse()
                .map_err(|_| format!("bad sample range `{part}`"))?;
            let b: u32 = b
                .parse()
                .map_err(|_| format!("bad sample range `{part}`"))?;
            if a >= b || set.overlap(&RangeSet::single(a..b)).is_some() {
                return Err(format!("bad sample range `{part}`"));
            }
            set.insert(a..b);
        }
        Ok(set)
    }
}

impl fmt::Display for RangeSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("-");
        }
        let parts: Vec<String> = self
            .0
            .iter()
            .map(|r| format!("{}-{}", r.start, r.end))
            .collect();
        f.write_str(&parts.join(","))
    }
}

/// Shard `k` of `n` (0-based, as Slurm array indices and Kubernetes'
/// `JOB_COMPLETION_INDEX` count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: u32,
    pub n: u32,
}

impl Shard {
    /// Parses `K/N` with `0 ≤ K < N`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard `{text}`: expected K/N with 0 <= K < N (e.g. 0/4)");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: u32 = k.trim().parse().map_err(|_| bad())?;
        let n: u32 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// This shard's sample indices out of `0..spp`: the `N` ranges partition
    /// `0..spp` in order, their sizes differing by at most one.
    pub fn range(&self, spp: u32) -> Range<u32> {
        let at = |k: u32| (k as u64 * spp as u64 / self.n as u64) as u32;
        at(self.k)..at(self.k + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_samples() {
        for spp in [1, 7, 64, 100] {
            for n in 1..=9 {
                let mut set = RangeSet::new();
                for k in 0..n {
                    let r = Shard { k, n }.range(spp);
                    assert!(set.overlap(&RangeSet::single(r.clone())).is_none() || r.is_empty());
                    set.insert(r);
                }
                assert_eq!(set, RangeSet::single(0..spp), "spp {spp}, n {n}");
            }
        }
        assert_eq!(Shard::parse("2/4"), Ok(Shard { k: 2, n: 4 }));
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn range_sets_merge_report_gaps_and_round_trip() {
        let mut s = RangeSet::new();
        s.insert(8..16);
        s.insert(0..4);
        assert_eq!(s.gaps(), vec![4..8]);
        assert!(!s.is_prefix());
        assert_eq!(s.overlap(&RangeSet::single(3..5)), Some(3..5));
        assert_eq!(s.overlap(&RangeSet::single(4..8)), None);
        s.insert(4..8);
        assert_eq!(s, RangeSet::single(0..16));
        assert!(s.is_prefix());
        let mut t = RangeSet::new();
        t.insert(0..4);
        t.insert(9..12);
        assert_eq!(RangeSet::parse(&t.to_string()), Ok(t.clone()));
        assert_eq!(t.to_string(), "0-4,9-12");
        assert_eq!(RangeSet::parse("-"), Ok(RangeSet::new()));
        for bad in ["", "3-3", "5-2", "0-4,2-6", "a-b", "1"] {
            assert!(RangeSet::parse(bad).is_err(), "{bad}");
        }
    }
}

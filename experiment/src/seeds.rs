//! Which seeds an experiment runs.
//!
//! Every seed is an independent job, so a scheduler's job array can run slices of one
//! experiment and `merge` can put them together. `--seeds N` means the seeds `0..N`;
//! `--seed-range` takes Rust's two range forms, `A..B` (half-open: A up to B, without B) and
//! `A..=B` (inclusive), so slice `k` of size `n` is `k*n..(k+1)*n` and consecutive slices
//! neither overlap nor leave gaps.

use std::fmt;
use std::ops::Range;

use thiserror::Error;

/// A set of seeds, kept as sorted, disjoint, non-adjacent half-open ranges.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Seeds {
    ranges: Vec<Range<u64>>,
}

/// A seed range could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SeedRangeError {
    #[error("seed range `{text}` is not of the form `A..B` (half-open) or `A..=B` (inclusive)")]
    Form { text: String },
    #[error("seed range `{text}`: `{number}` is not a whole number from 0 to 2^64-1")]
    Number { text: String, number: String },
    #[error("seed range `{text}` holds no seed (its end must be above its start)")]
    Empty { text: String },
    #[error("seed range `{text}` goes past the largest seed, 2^64-1")]
    TooLarge { text: String },
    #[error("no seeds: `--seeds` needs at least 1")]
    NoSeeds,
}

impl Seeds {
    /// The seeds `0..count`, as `--seeds count` asks.
    pub fn first(count: u64) -> Result<Seeds, SeedRangeError> {
        if count == 0 {
            return Err(SeedRangeError::NoSeeds);
        }
        Ok(Seeds { ranges: vec![Range { start: 0, end: count }] })
    }

    /// The seeds of a `--seed-range` argument: `A..B` (B not included) or `A..=B`.
    pub fn parse_range(text: &str) -> Result<Seeds, SeedRangeError> {
        let trimmed = text.trim();
        let (start, end, inclusive) = if let Some((start, end)) = trimmed.split_once("..=") {
            (start, end, true)
        } else if let Some((start, end)) = trimmed.split_once("..") {
            (start, end, false)
        } else {
            return Err(SeedRangeError::Form { text: text.to_string() });
        };
        let number = |piece: &str| {
            let piece = piece.trim();
            if piece.is_empty() {
                return Err(SeedRangeError::Form { text: text.to_string() });
            }
            piece.parse::<u64>().map_err(|_| SeedRangeError::Number {
                text: text.to_string(),
                number: piece.to_string(),
            })
        };
        let start = number(start)?;
        let mut end = number(end)?;
        if inclusive {
            end = end.checked_add(1).ok_or(SeedRangeError::TooLarge { text: text.to_string() })?;
        }
        if end <= start {
            return Err(SeedRangeError::Empty { text: text.to_string() });
        }
        Ok(Seeds { ranges: vec![Range { start, end }] })
    }

    /// The given seeds, in any order, repeats ignored. No seed may be 2^64-1, which no range
    /// can end after: `--seed-range` refuses it and so does reading results.csv.
    pub(crate) fn from_seeds(seeds: impl IntoIterator<Item = u64>) -> Seeds {
        let mut all: Vec<u64> = seeds.into_iter().collect();
        all.sort_unstable();
        all.dedup();
        let mut ranges: Vec<Range<u64>> = Vec::new();
        for seed in all {
            match ranges.last_mut() {
                Some(last) if last.end == seed => last.end = seed.saturating_add(1),
                _ => ranges.push(seed..seed.saturating_add(1)),
            }
        }
        Seeds { ranges }
    }

    /// The seeds in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = u64> + '_ {
        self.ranges.iter().flat_map(Clone::clone)
    }

    /// The half-open ranges the seeds form, in increasing order.
    pub fn ranges(&self) -> &[Range<u64>] {
        &self.ranges
    }

    /// How many seeds there are.
    pub fn len(&self) -> u64 {
        self.ranges.iter().map(|range| range.end - range.start).sum()
    }

    /// Whether there are no seeds.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }
}

impl fmt::Display for Seeds {
    /// The ranges as `A..B`, joined by commas (`0..10, 20..30`).
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (index, range) in self.ranges.iter().enumerate() {
            if index > 0 {
                formatter.write_str(", ")?;
            }
            write!(formatter, "{}..{}", range.start, range.end)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_range_forms_are_read() {
        let half_open = Seeds::parse_range("10..20").unwrap();
        assert_eq!(half_open.iter().collect::<Vec<_>>(), (10..20).collect::<Vec<_>>());
        let inclusive = Seeds::parse_range("10..=19").unwrap();
        assert_eq!(inclusive, half_open);
        assert_eq!(Seeds::parse_range(" 3 .. 4 ").unwrap().iter().collect::<Vec<_>>(), [3]);
        assert_eq!(Seeds::first(3).unwrap().to_string(), "0..3");
        assert_eq!(Seeds::first(3).unwrap().len(), 3);
    }

    #[test]
    fn bad_ranges_say_why() {
        assert_eq!(Seeds::parse_range("10"), Err(SeedRangeError::Form { text: "10".into() }));
        assert_eq!(Seeds::parse_range("..4"), Err(SeedRangeError::Form { text: "..4".into() }));
        assert_eq!(
            Seeds::parse_range("a..4"),
            Err(SeedRangeError::Number { text: "a..4".into(), number: "a".into() })
        );
        assert_eq!(
            Seeds::parse_range("-1..4"),
            Err(SeedRangeError::Number { text: "-1..4".into(), number: "-1".into() })
        );
        assert_eq!(Seeds::parse_range("4..4"), Err(SeedRangeError::Empty { text: "4..4".into() }));
        assert_eq!(
            Seeds::parse_range("5..=4"),
            Err(SeedRangeError::Empty { text: "5..=4".into() })
        );
        let top = format!("0..={}", u64::MAX);
        assert_eq!(Seeds::parse_range(&top), Err(SeedRangeError::TooLarge { text: top.clone() }));
        assert_eq!(Seeds::first(0), Err(SeedRangeError::NoSeeds));
    }

    #[test]
    fn seeds_gather_into_ranges() {
        let seeds = Seeds::from_seeds([7, 1, 2, 3, 9, 8, 2, 20]);
        assert_eq!(seeds.ranges(), &[1..4, 7..10, 20..21]);
        assert_eq!(seeds.to_string(), "1..4, 7..10, 20..21");
        assert_eq!(seeds.len(), 7);
        assert!(Seeds::from_seeds([]).is_empty());
    }
}

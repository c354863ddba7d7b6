//! An experiment's results, one row a (seed, set, request), and the summary over seeds that
//! the table, summary.json and the figure show.
//!
//! A summary is computed from the rows alone, in their sorted order, so a run and the merge of
//! its slices give the same numbers to the last bit.

use serde::Serialize;

use crate::experiment::{Experiment, Reference};
use crate::run::RequestOutcome;
use crate::seeds::Seeds;
use crate::stats::Stats;
use crate::strategy::StrategySet;

/// One request's outcome, with the job it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub seed: u64,
    pub set: StrategySet,
    pub outcome: RequestOutcome,
}

/// The rows of an experiment and the settings they were run with.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    pub experiment: Experiment,
    pub requests: u32,
    pub move_probability: f64,
    /// The seeds that have rows.
    pub seeds: Seeds,
    /// The sets in the order of the table and the rows.
    pub sets: Vec<StrategySet>,
    /// Sorted by seed, set (in the order of `sets`) and request.
    pub rows: Vec<Row>,
}

/// The numbers of the table and summary.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub experiment: String,
    pub title: String,
    pub requests: u32,
    pub move_probability: f64,
    pub seeds: SeedsSummary,
    pub sets: Vec<SetSummary>,
}

/// Which seeds the summary is over.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedsSummary {
    pub count: u64,
    /// Half-open ranges `[start, end)` in increasing order.
    pub ranges: Vec<[u64; 2]>,
}

/// One set's numbers over its seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetSummary {
    pub set: StrategySet,
    /// Seeds with rows for this set.
    pub seeds: u64,
    /// Requests made over all those seeds.
    pub requests: u64,
    /// Requests satisfied over all those seeds.
    pub successful_requests: u64,
    /// Successes of each seed's sequence, over the seeds.
    pub successes: Stats,
    /// Each seed's mean rooms searched over its successful requests, over the seeds with at
    /// least one success (`count` says how many).
    pub rooms_when_successful: Stats,
    /// The paper's figure for the set, if it gives one.
    pub paper: Option<Reference>,
}

impl Results {
    /// The statistics of every set over its seeds.
    pub fn summary(&self) -> Summary {
        let sets = self.sets.iter().map(|set| self.set_summary(set)).collect();
        Summary {
            experiment: self.experiment.name.to_string(),
            title: self.experiment.title.to_string(),
            requests: self.requests,
            move_probability: self.move_probability,
            seeds: SeedsSummary {
                count: self.seeds.len(),
                ranges: self.seeds.ranges().iter().map(|range| [range.start, range.end]).collect(),
            },
            sets,
        }
    }

    fn set_summary(&self, set: &StrategySet) -> SetSummary {
        // Rows are sorted by seed, so each seed's rows of this set are consecutive.
        let mut per_seed: Vec<(u64, u32, u32, u64)> = Vec::new();
        for row in self.rows.iter().filter(|row| &row.set == set) {
            if per_seed.last().is_none_or(|last| last.0 != row.seed) {
                per_seed.push((row.seed, 0, 0, 0));
            }
            let last = per_seed.last_mut().expect("pushed above");
            last.1 += 1;
            if row.outcome.success {
                last.2 += 1;
                last.3 += u64::from(row.outcome.rooms);
            }
        }
        let successes: Vec<f64> = per_seed.iter().map(|seed| f64::from(seed.2)).collect();
        let rooms: Vec<f64> = per_seed
            .iter()
            .filter(|seed| seed.2 > 0)
            .map(|seed| seed.3 as f64 / f64::from(seed.2))
            .collect();
        SetSummary {
            set: set.clone(),
            seeds: per_seed.len() as u64,
            requests: per_seed.iter().map(|seed| u64::from(seed.1)).sum(),
            successful_requests: per_seed.iter().map(|seed| u64::from(seed.2)).sum(),
            successes: Stats::of(&successes),
            rooms_when_successful: Stats::of(&rooms),
            paper: self.experiment.reference(set).cloned(),
        }
    }
}

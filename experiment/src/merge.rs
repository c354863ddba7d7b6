//! Putting results back together: the rows of several output directories (slices of one
//! experiment run by a scheduler's job array, say) become one `Results`, as if one run had
//! made them all.
//!
//! Merging refuses what would make the table wrong: slices run with different settings, a
//! request that appears twice, and a seed's sequence with requests missing. Sets are told
//! apart by their labels, as in a run: `E+L` in one slice and `L+E` in another are two rows of
//! the table.

use std::collections::HashMap;
use std::path::PathBuf;

use serde::Deserialize;
use thiserror::Error;

use crate::csv_file::ReadRow;
use crate::experiment::Experiment;
use crate::results::{Results, Row};
use crate::seeds::Seeds;
use crate::strategy::StrategySet;

/// The settings of a run, as summary.json records them.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Settings {
    pub experiment: String,
    pub requests: u32,
    pub move_probability: f64,
}

/// One output directory, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Its summary.json, named in errors about the settings.
    pub summary_file: PathBuf,
    /// Its results.csv, named in errors about rows.
    pub results_file: PathBuf,
    pub settings: Settings,
    pub rows: Vec<ReadRow>,
}

/// The inputs cannot be merged.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MergeError {
    #[error("nothing to merge")]
    NoInputs,
    #[error("no rows in {}", .0.display())]
    NoRows(PathBuf),
    #[error("{}: unknown experiment `{name}` (known: {known})", file.display())]
    UnknownExperiment { file: PathBuf, name: String, known: String },
    #[error(
        "{} and {} were run with different settings: {what}; merge only slices of one run",
        first.display(),
        second.display()
    )]
    Settings { first: PathBuf, second: PathBuf, what: String },
    #[error(
        "seed {seed}, set {set}, request {request} appears twice: {}, line {first_line}, and {}, line {second_line}",
        first.display(),
        second.display()
    )]
    Duplicate {
        seed: u64,
        set: String,
        request: u32,
        first: PathBuf,
        first_line: u64,
        second: PathBuf,
        second_line: u64,
    },
    #[error("{}, line {line}: request {request} is past the run's {requests} requests", file.display())]
    RequestTooLarge { file: PathBuf, line: u64, request: u32, requests: u32 },
    #[error(
        "seed {seed}, set {set} has {found} of its {requests} requests (request {missing} is missing; first seen in {})",
        file.display()
    )]
    Incomplete { seed: u64, set: String, found: u32, requests: u32, missing: u32, file: PathBuf },
}

/// Merges the inputs' rows into one `Results`, sorted by seed, set and request. The sets are
/// ordered as they first appear, taking the inputs in the order given.
pub fn merge(inputs: Vec<Input>) -> Result<Results, MergeError> {
    let first = inputs.first().ok_or(MergeError::NoInputs)?;
    let settings = first.settings.clone();
    let first_summary = first.summary_file.clone();
    let experiment =
        Experiment::named(&settings.experiment).ok_or_else(|| MergeError::UnknownExperiment {
            file: first_summary.clone(),
            name: settings.experiment.clone(),
            known: Experiment::all()
                .iter()
                .map(|experiment| experiment.name)
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    for input in &inputs[1..] {
        let other = &input.settings;
        let what = if other.experiment != settings.experiment {
            Some(format!("experiment {} and {}", settings.experiment, other.experiment))
        } else if other.requests != settings.requests {
            Some(format!("{} and {} requests", settings.requests, other.requests))
        } else if other.move_probability != settings.move_probability {
            Some(format!(
                "move probability {} and {}",
                settings.move_probability, other.move_probability
            ))
        } else {
            None
        };
        if let Some(what) = what {
            return Err(MergeError::Settings {
                first: first_summary.clone(),
                second: input.summary_file.clone(),
                what,
            });
        }
    }

    let mut sets: Vec<StrategySet> = Vec::new();
    // Where each (seed, set, request) was seen, and where each (seed, set) was first seen.
    let mut seen: HashMap<(u64, usize, u32), (usize, u64)> = HashMap::new();
    let mut sequences: HashMap<(u64, usize), usize> = HashMap::new();
    let mut keyed: Vec<((u64, usize, u32), Row)> = Vec::new();
    for (input_index, input) in inputs.iter().enumerate() {
        if input.rows.is_empty() {
            return Err(MergeError::NoRows(input.results_file.clone()));
        }
        for ReadRow { line, row } in &input.rows {
            let set_index = match sets.iter().position(|set| *set == row.set) {
                Some(index) => index,
                None => {
                    sets.push(row.set.clone());
                    sets.len() - 1
                }
            };
            let request = row.outcome.request;
            if request > settings.requests {
                return Err(MergeError::RequestTooLarge {
                    file: input.results_file.clone(),
                    line: *line,
                    request,
                    requests: settings.requests,
                });
            }
            let key = (row.seed, set_index, request);
            if let Some(&(earlier_input, earlier_line)) = seen.get(&key) {
                return Err(MergeError::Duplicate {
                    seed: row.seed,
                    set: row.set.label(),
                    request,
                    first: inputs[earlier_input].results_file.clone(),
                    first_line: earlier_line,
                    second: input.results_file.clone(),
                    second_line: *line,
                });
            }
            seen.insert(key, (input_index, *line));
            sequences.entry((row.seed, set_index)).or_insert(input_index);
            keyed.push((key, row.clone()));
        }
    }
    keyed.sort_by_key(|(key, _)| *key);

    // The rows are sorted, so each sequence's requests are consecutive and in order; with no
    // request twice and none past the end, a sequence is whole when it has them all.
    let mut index = 0;
    while index < keyed.len() {
        let (seed, set_index, _) = keyed[index].0;
        let length = keyed[index..]
            .iter()
            .take_while(|((row_seed, row_set, _), _)| (*row_seed, *row_set) == (seed, set_index))
            .count();
        if length != settings.requests as usize {
            let missing = keyed[index..index + length]
                .iter()
                .zip(1..)
                .find(|(((_, _, request), _), expected)| request != expected)
                .map_or(length as u32 + 1, |(_, expected)| expected);
            return Err(MergeError::Incomplete {
                seed,
                set: sets[set_index].label(),
                found: length as u32,
                requests: settings.requests,
                missing,
                file: inputs[sequences[&(seed, set_index)]].results_file.clone(),
            });
        }
        index += length;
    }

    let rows: Vec<Row> = keyed.into_iter().map(|(_, row)| row).collect();
    Ok(Results {
        experiment,
        requests: settings.requests,
        move_probability: settings.move_probability,
        seeds: Seeds::from_seeds(rows.iter().map(|row| row.seed)),
        sets,
        rows,
    })
}

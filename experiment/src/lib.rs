//! The machinery of Tern's experiments, after section 5 of the paper: a robot finds a sequence
//! of objects and people in a simulated building with different sets of find strategies, and
//! the experiment counts its successes and the rooms it searched.
//!
//! The crate does everything around one run of the robot and nothing of the run itself:
//!
//! - `Experiment` describes one experiment (its name, sets, figure panels and the paper's
//!   figures); `Experiment::strategies` is section 5.1's.
//! - `Plan` and `run` run every (seed, set) `Job` on a pool of threads through a `Runner`,
//!   the trait the robot agent is wired in behind, and report `ProgressEvent`s.
//! - `Results` holds the rows, sorted by seed, set and request, so the same seeds give the
//!   same rows on any number of threads; `Results::summary` gives the statistics over seeds.
//! - `files` writes an output directory (results.csv, summary.json, table.txt, figure.svg,
//!   figure.png) and reads directories back; `merge` combines slices of one run.
//!
//! It prints nothing (`clippy.toml` forbids it): the command prints the table and shows
//! progress. docs/EXPERIMENTS.md describes the command and the files.

pub mod csv_file;
pub mod experiment;
pub mod figure;
pub mod files;
pub mod merge;
pub mod results;
pub mod run;
pub mod seeds;
pub mod stats;
pub mod strategy;
pub mod table;

pub use experiment::{Experiment, Panel, Reference};
pub use files::{OutputError, Outputs};
pub use merge::{MergeError, Settings};
pub use results::{Results, Row, SetSummary, Summary};
pub use run::{
    Job, NoProgress, Plan, Progress, ProgressEvent, RequestOutcome, RunError, RunExperimentError,
    Runner, run,
};
pub use seeds::{SeedRangeError, Seeds};
pub use stats::Stats;
pub use strategy::{Family, StrategySet, StrategySetError};

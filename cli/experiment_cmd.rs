//! `tern experiment ...`: the paper's experiments, run by the robot agent over many seeds.
//!
//! `tern experiment strategies` runs section 5.1's comparison of strategy sets: every (seed,
//! set) job is one robot answering a sequence of find requests in the default building, run
//! on a pool of threads; the table is printed and the output directory gets results.csv,
//! summary.json, table.txt and the figure. `tern experiment merge` combines the directories
//! of slices run apart (a scheduler's job array) into one. docs/EXPERIMENTS.md describes both.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use tern_experiment::{Experiment, Plan, ProgressEvent, Seeds, StrategySet, files, table};
use tern_robot::RobotRunner;

use crate::GlobalOptions;

#[derive(Debug, clap::Subcommand)]
pub enum ExperimentCommand {
    /// Section 5.1: how each family of find strategies contributes (Figure 7).
    Strategies(StrategiesArgs),
    /// Combine the output directories of slices of one experiment into one.
    Merge(MergeArgs),
}

#[derive(Debug, clap::Args)]
pub struct StrategiesArgs {
    /// Run seeds 0 to N-1.
    #[arg(long, value_name = "N", conflicts_with = "seed_range")]
    pub seeds: Option<u64>,
    /// Run the seeds A..B (B not included) or A..=B, for a slice of a larger run.
    #[arg(long, value_name = "A..B")]
    pub seed_range: Option<String>,
    /// Find requests per seed and set.
    #[arg(long, default_value_t = 20)]
    pub requests: u32,
    /// The chance that each object and person moves to another room after each request.
    #[arg(long = "move", value_name = "P", default_value_t = 0.2)]
    pub move_probability: f64,
    /// The strategy sets, such as S,S+L,S+L+E (default: the paper's six).
    #[arg(long, value_name = "SETS")]
    pub sets: Option<String>,
    /// Where to write results.csv, summary.json, table.txt and the figure.
    #[arg(long, value_name = "DIR", default_value = "experiment-strategies")]
    pub out: PathBuf,
    /// Threads to run jobs on (default: one per core).
    #[arg(long, value_name = "J", default_value_t = 0)]
    pub jobs: usize,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The output directories of the slices.
    #[arg(required = true)]
    pub directories: Vec<PathBuf>,
    /// Where to write the merged results.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

pub fn run(command: ExperimentCommand, _global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let result = match command {
        ExperimentCommand::Strategies(args) => strategies(&args),
        ExperimentCommand::Merge(args) => merge(&args),
    };
    result.or_else(|error| {
        eprintln!("error: {error:#}");
        Ok(ExitCode::from(2))
    })
}

fn strategies(args: &StrategiesArgs) -> anyhow::Result<ExitCode> {
    let seeds = match (&args.seeds, &args.seed_range) {
        (_, Some(range)) => Seeds::parse_range(range)?,
        (Some(count), None) => Seeds::first(*count)?,
        (None, None) => Seeds::first(10)?,
    };
    let mut plan = Plan::new(Experiment::strategies(), seeds);
    if let Some(sets) = &args.sets {
        plan.sets = StrategySet::parse_list(sets)?;
    }
    plan.requests = args.requests;
    plan.move_probability = args.move_probability;
    plan.check()?;
    let runner = RobotRunner::default_building();
    let jobs = plan.jobs().len() as u64;
    let results = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(jobs);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} jobs, {elapsed} ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(plan.experiment.name);
        let progress = |event: &ProgressEvent<'_>| match event {
            ProgressEvent::JobFinished { .. } | ProgressEvent::JobFailed { .. } => bar.inc(1),
            ProgressEvent::Started { .. } | ProgressEvent::Finished { .. } => {}
        };
        let results = tern_experiment::run(&plan, &runner, args.jobs, &progress);
        bar.finish_and_clear();
        results?
    } else {
        let progress = |event: &ProgressEvent<'_>| eprintln!("{event}");
        tern_experiment::run(&plan, &runner, args.jobs, &progress)?
    };
    crate::stdout::write(&table::render(&results.summary()))?;
    let written = files::write(&results, &args.out)?;
    for path in written {
        crate::stdout::write_line(&format!("wrote {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    if args.directories.iter().any(|directory| directory == &args.out) {
        bail!("the merged output must go to a directory of its own, not one of the slices");
    }
    let results = files::read_and_merge(&args.directories).context("cannot merge the slices")?;
    crate::stdout::write(&table::render(&results.summary()))?;
    for path in files::write(&results, &args.out)? {
        crate::stdout::write_line(&format!("wrote {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

//! Running an experiment: one job a (seed, set), run in parallel on a pool of threads, with
//! the outcomes gathered in a fixed order whatever the number of threads.
//!
//! The crate knows nothing of the robot. A `Runner` runs one job, a whole sequence of find
//! requests, and reports each request's outcome; the command hands in the runner that starts
//! the robot agent in the simulated building, and the tests hand in a fake one.

use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;
use thiserror::Error;

use crate::experiment::Experiment;
use crate::results::{Results, Row};
use crate::seeds::Seeds;
use crate::strategy::StrategySet;

/// One sequence of find requests: what a `Runner` runs.
///
/// The seed alone decides the sequence of targets and how the world changes between
/// requests; the set only decides which strategies the agent may use. So, as in the paper,
/// every set of one seed is tested on the same sequence and the same moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub seed: u64,
    pub set: StrategySet,
    /// Find requests in the sequence.
    pub requests: u32,
    /// The chance that each object and person is moved to a new random place after each
    /// request.
    pub move_probability: f64,
}

/// What came of one find request.
#[derive(Debug, Clone, PartialEq)]
pub struct RequestOutcome {
    /// The request's number in its sequence, from 1.
    pub request: u32,
    /// What was to be found (an object or a person), as the runner names it.
    pub target: String,
    /// Whether the agent found it.
    pub success: bool,
    /// Distinct rooms searched; what the experiments report when the request succeeded.
    pub rooms: u32,
    /// Decision cycles the request took, when the runner counts them.
    pub decisions: Option<u64>,
    /// Actions started, when the runner counts them.
    pub actions: Option<u64>,
    /// Metres driven, when the runner measures it.
    pub distance: Option<f64>,
    /// Simulated seconds, when the runner measures it.
    pub time: Option<f64>,
}

impl RequestOutcome {
    /// An outcome with the required columns only.
    pub fn new(request: u32, target: impl Into<String>, success: bool, rooms: u32) -> Self {
        RequestOutcome {
            request,
            target: target.into(),
            success,
            rooms,
            decisions: None,
            actions: None,
            distance: None,
            time: None,
        }
    }
}

/// A runner could not run a job; the experiment stops with it.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{message}")]
pub struct RunError {
    pub message: String,
}

impl RunError {
    pub fn new(message: impl Into<String>) -> RunError {
        RunError { message: message.into() }
    }
}

/// Runs one job: a sequence of `job.requests` find requests, answered in order.
///
/// A runner is shared by the threads of the pool, so it must be `Sync`; each call must depend
/// on the job alone (its seed, not a generator shared between calls), or the experiment is
/// not reproducible.
pub trait Runner: Sync {
    fn run(&self, job: &Job) -> Result<Vec<RequestOutcome>, RunError>;
}

/// What happened, for a progress bar or a log; events come from the pool's threads, in no
/// fixed order between jobs.
#[derive(Debug, Clone, Copy)]
pub enum ProgressEvent<'a> {
    /// The experiment is about to run `jobs` jobs.
    Started { experiment: &'a str, jobs: usize },
    /// A job ended well; `done` jobs of `jobs` have ended.
    JobFinished { job: &'a Job, successes: u32, done: usize, jobs: usize },
    /// A job failed; no job starts after this one.
    JobFailed { job: &'a Job, error: &'a RunExperimentError, done: usize, jobs: usize },
    /// Every job has ended or been given up.
    Finished { experiment: &'a str, done: usize, jobs: usize },
}

impl fmt::Display for ProgressEvent<'_> {
    /// A plain line, for when the output is not a terminal.
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProgressEvent::Started { experiment, jobs } => {
                write!(formatter, "{experiment}: {jobs} jobs")
            }
            ProgressEvent::JobFinished { job, successes, done, jobs } => write!(
                formatter,
                "[{done}/{jobs}] seed {} set {}: {successes} of {} found",
                job.seed, job.set, job.requests
            ),
            ProgressEvent::JobFailed { error, done, jobs, .. } => {
                write!(formatter, "[{done}/{jobs}] failed: {error}")
            }
            ProgressEvent::Finished { experiment, done, jobs } => {
                write!(formatter, "{experiment}: {done} of {jobs} jobs done")
            }
        }
    }
}

/// Told of every event; a closure `Fn(&ProgressEvent)` is one.
pub trait Progress: Sync {
    fn event(&self, event: &ProgressEvent<'_>);
}

impl<F: Fn(&ProgressEvent<'_>) + Sync> Progress for F {
    fn event(&self, event: &ProgressEvent<'_>) {
        self(event)
    }
}

/// A `Progress` that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn event(&self, _event: &ProgressEvent<'_>) {}
}

/// What to run: an experiment, its seeds and sets, and the settings of every job.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub experiment: Experiment,
    pub seeds: Seeds,
    /// In the order given; the order of the table, the files and the jobs of each seed.
    pub sets: Vec<StrategySet>,
    pub requests: u32,
    pub move_probability: f64,
}

/// An experiment could not be run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunExperimentError {
    #[error("no seeds to run")]
    NoSeeds,
    #[error("no strategy sets to run")]
    NoSets,
    #[error("set `{0}` is given twice")]
    DuplicateSet(String),
    #[error("a job needs at least one request")]
    NoRequests,
    #[error("the move probability must be between 0 and 1, not {0}")]
    MoveProbability(f64),
    #[error("could not start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
    #[error("seed {seed}, set {set}: {error}")]
    Run { seed: u64, set: String, error: RunError },
    #[error("seed {seed}, set {set}: the runner's outcomes are wrong: {message}")]
    Outcomes { seed: u64, set: String, message: String },
}

impl Plan {
    /// The experiment's own sets, requests and move probability, on the given seeds.
    pub fn new(experiment: Experiment, seeds: Seeds) -> Plan {
        Plan {
            sets: experiment.sets.clone(),
            requests: experiment.requests,
            move_probability: experiment.move_probability,
            experiment,
            seeds,
        }
    }

    /// Every job, by seed and then by set in the order given.
    pub fn jobs(&self) -> Vec<Job> {
        self.seeds
            .iter()
            .flat_map(|seed| {
                self.sets.iter().map(move |set| Job {
                    seed,
                    set: set.clone(),
                    requests: self.requests,
                    move_probability: self.move_probability,
                })
            })
            .collect()
    }

    /// Checks what `run` would refuse, without running anything.
    pub fn check(&self) -> Result<(), RunExperimentError> {
        if self.seeds.is_empty() {
            return Err(RunExperimentError::NoSeeds);
        }
        if self.sets.is_empty() {
            return Err(RunExperimentError::NoSets);
        }
        for (index, set) in self.sets.iter().enumerate() {
            if self.sets[..index].contains(set) {
                return Err(RunExperimentError::DuplicateSet(set.label()));
            }
        }
        if self.requests == 0 {
            return Err(RunExperimentError::NoRequests);
        }
        if !(0.0..=1.0).contains(&self.move_probability) {
            return Err(RunExperimentError::MoveProbability(self.move_probability));
        }
        Ok(())
    }
}

/// Runs every job of the plan on `threads` threads (0: one per core) and gathers the
/// outcomes, sorted by seed, set (in the order given) and request.
///
/// The pool is the call's own, so the experiment's threads are exactly the ones asked for.
/// When a job fails no other job starts, and the error of the first failed job in that order
/// is returned.
pub fn run(
    plan: &Plan,
    runner: &dyn Runner,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Results, RunExperimentError> {
    plan.check()?;
    let jobs = plan.jobs();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|index| format!("experiment-{index}"))
        .build()
        .map_err(|error| RunExperimentError::Threads { threads, message: error.to_string() })?;
    let experiment = plan.experiment.name;
    progress.event(&ProgressEvent::Started { experiment, jobs: jobs.len() });
    let done = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let outcomes: Vec<Option<Result<Vec<RequestOutcome>, RunExperimentError>>> =
        pool.install(|| {
            jobs.par_iter()
                .map(|job| {
                    if failed.load(Ordering::Relaxed) {
                        return None;
                    }
                    let result = run_one(runner, job);
                    let done = done.fetch_add(1, Ordering::Relaxed) + 1;
                    match &result {
                        Ok(outcomes) => {
                            let successes =
                                outcomes.iter().filter(|outcome| outcome.success).count();
                            progress.event(&ProgressEvent::JobFinished {
                                job,
                                successes: successes as u32,
                                done,
                                jobs: jobs.len(),
                            });
                        }
                        Err(error) => {
                            failed.store(true, Ordering::Relaxed);
                            progress.event(&ProgressEvent::JobFailed {
                                job,
                                error,
                                done,
                                jobs: jobs.len(),
                            });
                        }
                    }
                    Some(result)
                })
                .collect()
        });
    progress.event(&ProgressEvent::Finished {
        experiment,
        done: done.load(Ordering::Relaxed),
        jobs: jobs.len(),
    });
    let mut rows = Vec::with_capacity(jobs.len() * plan.requests as usize);
    for (job, result) in jobs.iter().zip(outcomes) {
        match result {
            Some(Ok(outcomes)) => rows.extend(outcomes.into_iter().map(|outcome| Row {
                seed: job.seed,
                set: job.set.clone(),
                outcome,
            })),
            Some(Err(error)) => return Err(error),
            None => {}
        }
    }
    Ok(Results {
        experiment: plan.experiment.clone(),
        requests: plan.requests,
        move_probability: plan.move_probability,
        seeds: plan.seeds.clone(),
        sets: plan.sets.clone(),
        rows,
    })
}

/// Runs one job and checks that its outcomes are one a request, in order, with sensible
/// numbers.
fn run_one(runner: &dyn Runner, job: &Job) -> Result<Vec<RequestOutcome>, RunExperimentError> {
    let outcomes = runner.run(job).map_err(|error| RunExperimentError::Run {
        seed: job.seed,
        set: job.set.label(),
        error,
    })?;
    let wrong = |message: String| RunExperimentError::Outcomes {
        seed: job.seed,
        set: job.set.label(),
        message,
    };
    if outcomes.len() != job.requests as usize {
        return Err(wrong(format!("{} outcomes for {} requests", outcomes.len(), job.requests)));
    }
    for (index, outcome) in outcomes.iter().enumerate() {
        if outcome.request as usize != index + 1 {
            return Err(wrong(format!(
                "outcome {} is numbered {}, expected {}",
                index + 1,
                outcome.request,
                index + 1
            )));
        }
        for (name, value) in [("distance", outcome.distance), ("time", outcome.time)] {
            if let Some(value) = value
                && !value.is_finite()
            {
                return Err(wrong(format!("request {}: {name} is {value}", outcome.request)));
            }
        }
    }
    Ok(outcomes)
}

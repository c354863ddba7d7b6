//! A deterministic fake of the robot: the seed alone picks the targets (as the real runner
//! must), and a generator seeded by the seed and the set decides what is found and how many
//! rooms it took, with odds that grow with the families in the set.

// Each test file uses some of these helpers, not all of them.
#![allow(dead_code)]

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tern_experiment::{Family, Job, RequestOutcome, RunError, Runner};

const TARGETS: [&str; 8] =
    ["red block", "blue mug", "stapler", "Alice", "green ball", "Bob", "lamp", "book, paperback"];

/// The fake runner; `fail_seed` makes the jobs of that seed fail.
#[derive(Debug, Default)]
pub struct FakeRobot {
    pub fail_seed: Option<u64>,
    /// Leaves the last request's outcome out, for testing the check of outcomes.
    pub drop_last: bool,
}

impl Runner for FakeRobot {
    fn run(&self, job: &Job) -> Result<Vec<RequestOutcome>, RunError> {
        if self.fail_seed == Some(job.seed) {
            return Err(RunError::new(format!("the robot got stuck on seed {}", job.seed)));
        }
        let mut targets = ChaCha8Rng::seed_from_u64(job.seed);
        let families = job.set.families().iter().fold(0u64, |mask, family| {
            mask | match family {
                Family::ShortTerm => 1,
                Family::LongTerm => 2,
                Family::Interaction => 4,
                Family::External => 8,
            }
        });
        let mut chance =
            ChaCha8Rng::seed_from_u64(job.seed.wrapping_mul(31).wrapping_add(families));
        let odds = match (job.set.contains(Family::External), job.set.contains(Family::LongTerm)) {
            (true, _) => 1.0,
            (false, true) => 0.7,
            (false, false) => 0.1,
        };
        let mut outcomes = Vec::new();
        for request in 1..=job.requests {
            let target = TARGETS[targets.random_range(0..TARGETS.len())];
            let success = chance.random_bool(odds);
            let most_rooms = if job.set.contains(Family::ShortTerm) { 4 } else { 8 };
            let rooms = chance.random_range(1..=most_rooms);
            let mut outcome = RequestOutcome::new(request, target, success, rooms);
            outcome.decisions = Some(chance.random_range(10..500));
            outcome.distance = Some(f64::from(rooms) * 7.25);
            outcomes.push(outcome);
        }
        if self.drop_last {
            outcomes.pop();
        }
        Ok(outcomes)
    }
}

/// A fresh directory for one test's files, under cargo's temporary directory for tests.
pub fn scratch(name: &str) -> PathBuf {
    let directory = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tern-experiment").join(name);
    #[allow(clippy::disallowed_methods, reason = "tests make their own scratch directories")]
    {
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).expect("a scratch directory");
    }
    directory
}

//! The robot as the experiments' [`Runner`]: one job is one robot in the default building
//! answering a sequence of find requests, with the world's shuffle between them (section 5).
//!
//! The seed decides everything but the strategies: the world is made with it (so its shuffles
//! draw alike whatever the robot does) and so is the sequence of targets, drawn uniformly
//! from the building's objects and people by a generator of its own. Every strategy set of
//! one seed therefore meets the same requests and the same moves.

use std::sync::Arc;

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tern_experiment::{Family, Job, RequestOutcome, RunError, Runner, StrategySet};
use tern_session::{MemoryOutput, SharedOutput};
use tern_world::{Entity, Map, Scenario};

use crate::bridge::Strategies;
use crate::session::{RobotOptions, RobotSession};

/// Mixed into the seed for the targets' generator, so that it draws apart from the world's.
const TARGETS_STREAM: u64 = 0x0074_6172_6765_7473; // "targets" in ASCII

/// Runs jobs with the robot agent in one map.
#[derive(Debug, Clone)]
pub struct RobotRunner {
    pub map: Arc<Map>,
    pub scenario: Scenario,
    /// Decisions a request may take.
    pub max_decisions: u64,
}

impl RobotRunner {
    /// The default building, with no answers from anyone: the paper's experiments leave
    /// interaction out.
    pub fn default_building() -> RobotRunner {
        RobotRunner {
            map: Arc::new(Map::default_building()),
            scenario: Scenario::empty(),
            max_decisions: 20_000,
        }
    }
}

/// The strategy families a set switches on.
pub fn strategies(set: &StrategySet) -> Strategies {
    Strategies {
        short_term: set.contains(Family::ShortTerm),
        long_term: set.contains(Family::LongTerm),
        interaction: set.contains(Family::Interaction),
        external: set.contains(Family::External),
    }
}

/// The targets of a seed's requests: objects and people of the map, drawn uniformly.
pub fn targets(map: &Map, seed: u64, requests: u32) -> Vec<Entity> {
    let everything: Vec<Entity> = map
        .objects()
        .iter()
        .map(|object| Entity::Object(object.id))
        .chain(map.people().iter().map(|person| Entity::Person(person.id)))
        .collect();
    let mut generator = ChaCha8Rng::seed_from_u64(seed ^ TARGETS_STREAM);
    (0..requests).map(|_| everything[generator.random_range(0..everything.len())]).collect()
}

impl Runner for RobotRunner {
    fn run(&self, job: &Job) -> Result<Vec<RequestOutcome>, RunError> {
        let options = RobotOptions {
            map: self.map.clone(),
            scenario: self.scenario.clone(),
            seed: job.seed,
            strategies: strategies(&job.set),
            steps_per_decision: 1,
            max_decisions: self.max_decisions,
            watch: 0,
            agent: vec![crate::session::ROBOT_AGENT],
        };
        // Nothing of the agent's is shown; its errors are kept to be reported.
        let quiet = MemoryOutput::shared();
        let output: SharedOutput = quiet.clone();
        let mut robot = RobotSession::new(&options, output.clone(), output)
            .map_err(|error| RunError::new(error.to_string()))?;
        let mut outcomes = Vec::new();
        for (index, target) in targets(&self.map, job.seed, job.requests).into_iter().enumerate() {
            if index > 0 {
                robot
                    .robot()
                    .lock()
                    .world
                    .shuffle(job.move_probability)
                    .map_err(|error| RunError::new(error.to_string()))?;
            }
            let outcome = robot.find(target, |_| {});
            let errors = quiet.lock().map(|mut memory| memory.take_errors()).unwrap_or_default();
            if !errors.is_empty() {
                return Err(RunError::new(format!(
                    "request {} ({}): the agent reported errors: {}",
                    index + 1,
                    outcome.target,
                    errors.trim()
                )));
            }
            let actions = robot.robot().lock().world.metrics().actions;
            let mut result = RequestOutcome::new(
                index as u32 + 1,
                outcome.target.clone(),
                outcome.found,
                outcome.rooms as u32,
            );
            result.decisions = Some(outcome.decisions);
            result.actions = Some(actions as u64);
            result.distance = Some(outcome.distance);
            result.time = Some(outcome.time);
            outcomes.push(result);
        }
        Ok(outcomes)
    }
}

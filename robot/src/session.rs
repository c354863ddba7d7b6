//! The robot session: an agent with the standard library, in a world, answering requests.
//!
//! [`RobotSession::new`] makes a `tern_session::Session`, turns on semantic and episodic
//! memory, loads semantic memory with what the robot knows before it starts (the building's
//! locations and the map's facts), sources `stdlib/robot.soar` from the embedded standard
//! library and attaches the [`Bridge`]. [`RobotSession::find`] puts one find request to the
//! robot and runs decisions until the agent reports it done.

use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tern_runtime::{RunUnit, StopReason};
use tern_session::{
    Output, OutputFormat, Reply, Session, SessionOptions, SharedOutput, lock_output,
};
use tern_world::{Entity, Fact, Map, Scenario, World};

use crate::bridge::{Bridge, Event, Request, RobotHandle, Strategies};

/// The file of the standard library that sources the whole robot agent.
pub const ROBOT_AGENT: &str = "robot.soar";

/// How a robot session is set up.
#[derive(Debug, Clone)]
pub struct RobotOptions {
    pub map: Arc<Map>,
    pub scenario: Scenario,
    pub seed: u64,
    pub strategies: Strategies,
    /// World steps per decision cycle.
    pub steps_per_decision: u32,
    /// Decisions a request may take before the session gives up on it.
    pub max_decisions: u64,
    /// Soar's watch level for the agent's trace (0 for none).
    pub watch: u8,
    /// The files of the standard library to source, in order: [`ROBOT_AGENT`], or some of
    /// its folders' `load.soar` for a unit agent of a few capabilities.
    pub agent: Vec<&'static str>,
}

impl RobotOptions {
    /// The default building with its scenario, every strategy, and `seed`.
    pub fn default_building(seed: u64) -> RobotOptions {
        let map = Arc::new(Map::default_building());
        let scenario = Scenario::default_building(&map).unwrap_or_else(|_| Scenario::empty());
        RobotOptions {
            map,
            scenario,
            seed,
            strategies: Strategies::ALL,
            steps_per_decision: 1,
            max_decisions: 20_000,
            watch: 0,
            agent: vec![ROBOT_AGENT],
        }
    }
}

/// Why a robot session could not start.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("the standard library does not load: {0}")]
    Stdlib(String),
    #[error("semantic memory refused the map's facts: {0}")]
    Facts(String),
}

/// How one find request went.
#[derive(Debug, Clone, PartialEq)]
pub struct FindOutcome {
    pub request: u64,
    /// The map id asked for.
    pub target: String,
    /// Whether the agent reported it found, naming the target.
    pub found: bool,
    /// The object the agent said it found, if any.
    pub reported: Option<String>,
    /// Where the target is at the end.
    pub location: String,
    /// Rooms searched (the world's metric since the request began).
    pub rooms: usize,
    /// Metres driven.
    pub distance: f64,
    /// Simulated seconds.
    pub time: f64,
    /// Decision cycles the request took.
    pub decisions: u64,
    /// Whether the run stopped at the decision limit (or the agent halted) before a report.
    pub timed_out: bool,
}

/// An agent with the standard library in a world. See the module's header.
#[derive(Debug)]
pub struct RobotSession {
    pub session: Session,
    robot: RobotHandle,
    max_decisions: u64,
}

impl RobotSession {
    /// Starts a robot: see the module's header. `output` receives the agent's trace and the
    /// replies of commands, `errors` its diagnostics.
    pub fn new(
        options: &RobotOptions,
        output: SharedOutput,
        errors: SharedOutput,
    ) -> Result<RobotSession, RobotError> {
        let quiet = Arc::new(AtomicBool::new(true));
        let output =
            tern_session::shared_output(TraceOutput { inner: output, quiet: quiet.clone() });
        let mut session = Session::new(output, SessionOptions::default()).with_errors(errors);
        let world =
            World::new(options.map.clone(), options.seed).with_scenario(options.scenario.clone());
        let setup = format!(
            "watch {watch}\n\
             smem --enable\n\
             epmem --set learning on\n\
             epmem --set trigger output\n\
             epmem --set exclusions io\n\
             epmem --set exclusions percept\n\
             epmem --set exclusions top-state\n",
            watch = options.watch
        );
        if !session.execute_line(&setup) {
            return Err(RobotError::Stdlib("the robot's settings were refused".into()));
        }
        if !session.execute_line(&facts_source(&options.map)) {
            return Err(RobotError::Facts("see the errors above".into()));
        }
        for file in &options.agent {
            crate::stdlib::source_into(&mut session, file).map_err(RobotError::Stdlib)?;
        }
        if session.had_errors() {
            return Err(RobotError::Stdlib("see the errors above".into()));
        }
        let (bridge, robot) = Bridge::new(world, options.strategies, options.steps_per_decision);
        session.agent_mut().set_environment(Some(Box::new(bridge)));
        // From now on, the replies of commands are shown.
        quiet.store(false, Ordering::Relaxed);
        Ok(RobotSession { session, robot, max_decisions: options.max_decisions })
    }

    /// The world, the requests and what happened, shared with the bridge.
    pub fn robot(&self) -> &RobotHandle {
        &self.robot
    }

    /// Puts a find request for `target` to the robot and runs until the agent reports it
    /// done, or the decision limit. `on_events` sees what the robot does as it happens.
    pub fn find(&mut self, target: Entity, mut on_events: impl FnMut(&[Event])) -> FindOutcome {
        let request = {
            let mut state = self.robot.lock();
            state.world.begin_request();
            state.request(Request::Find(target))
        };
        let start = self.session.agent().decision_cycle();
        let mut timed_out = true;
        while self.session.agent().decision_cycle() - start < self.max_decisions {
            let outcome = self.session.agent_mut().run(RunUnit::Decisions, Some(1));
            let events = self.robot.lock().take_events();
            if !events.is_empty() {
                on_events(&events);
            }
            if self.robot.lock().outcome(request).is_some() {
                timed_out = false;
                break;
            }
            if outcome.decisions == 0 || outcome.stop == StopReason::Interrupted {
                // Halted, or interrupted from outside: the request is left where it is.
                break;
            }
            if outcome.stop == StopReason::MemoryStore {
                // A memory's database failed: said once on the error output, and the request
                // is left where it is, as the database refuses to go on until it is reopened.
                for failure in self.session.agent_mut().take_store_failures() {
                    self.session.error(&tern_session::CommandError::Usage(failure.to_string()));
                }
                break;
            }
        }
        let decisions = self.session.agent().decision_cycle() - start;
        let state = self.robot.lock();
        let world = &state.world;
        let map = world.map();
        let key = world.key(target).to_owned();
        let location = map.location(world.location_of(target)).key.clone();
        let reported = state
            .outcome(request)
            .and_then(|outcome| if outcome.found { outcome.object.clone() } else { None });
        let metrics = world.metrics();
        FindOutcome {
            request,
            found: reported.as_deref() == Some(key.as_str()),
            target: key,
            reported,
            location,
            rooms: metrics.rooms_searched(),
            distance: metrics.distance,
            time: metrics.time,
            decisions,
            timed_out,
        }
    }
}

/// Why [`RobotSession::run_until_waiting`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pause {
    /// Nothing is running and nothing has happened for [`IDLE_DECISIONS`] decisions: the
    /// robot waits for the instructor.
    Quiescent,
    /// The robot asked the instructor something and waits for the answer.
    Question,
    /// The decision limit was reached first: a runaway, stopped.
    Limit,
    /// The agent halted, or was interrupted from outside.
    Halted,
}

/// Decisions without an action running, an event or a message to take in after which the
/// robot counts as waiting for the instructor (3 simulated seconds).
pub const IDLE_DECISIONS: u64 = 30;

impl RobotSession {
    /// Runs decisions until the robot waits for the instructor (it is idle, or asked a
    /// question) or `max_decisions` have run; `on_events` sees what the robot does as it
    /// happens. Returns why it stopped and the decisions run.
    pub fn run_until_waiting(
        &mut self,
        max_decisions: u64,
        mut on_events: impl FnMut(&[Event]),
    ) -> (Pause, u64) {
        let start = self.session.agent().decision_cycle();
        let mut idle = 0;
        loop {
            let ran = self.session.agent().decision_cycle() - start;
            {
                let state = self.robot.lock();
                if state.awaiting_reply() && !state.has_incoming() {
                    return (Pause::Question, ran);
                }
            }
            if idle >= IDLE_DECISIONS {
                return (Pause::Quiescent, ran);
            }
            if ran >= max_decisions {
                return (Pause::Limit, ran);
            }
            let outcome = self.session.agent_mut().run(RunUnit::Decisions, Some(1));
            let events = self.robot.lock().take_events();
            if !events.is_empty() {
                on_events(&events);
            }
            if outcome.decisions == 0 || outcome.stop == StopReason::Interrupted {
                return (Pause::Halted, self.session.agent().decision_cycle() - start);
            }
            let state = self.robot.lock();
            let busy = state.world.current().is_some() || state.has_incoming();
            idle = if busy || !events.is_empty() { 0 } else { idle + 1 };
        }
    }

    /// The decision limit of a request, which also bounds a run between two lines of a chat.
    pub fn max_decisions(&self) -> u64 {
        self.max_decisions
    }
}

/// The `smem --add` that gives the robot what it knows before it starts: one long-term
/// identifier per location, and one per fact of the map.
pub fn facts_source(map: &Map) -> String {
    let mut text = String::from("smem --add {\n");
    for location in map.locations() {
        let _ = writeln!(
            text,
            "  (<l{}> ^type location ^id {} ^name {} ^kind {})",
            location.id.index(),
            quoted(&location.key),
            quoted(&location.name),
            location.kind
        );
    }
    for (index, fact) in map.facts().iter().enumerate() {
        match *fact {
            Fact::Storage { object, location } => {
                let _ = writeln!(
                    text,
                    "  (<f{index}> ^type object ^id {} ^storage {})",
                    quoted(&map.object(object).description.key),
                    quoted(&map.location(location).key)
                );
            }
            Fact::Office { person, location } => {
                let description = &map.person(person).description;
                let _ = writeln!(
                    text,
                    "  (<f{index}> ^type person ^id {} ^name {} ^office {})",
                    quoted(&description.key),
                    quoted(&description.name),
                    quoted(&map.location(location).key)
                );
            }
        }
    }
    text.push_str("}\n");
    text
}

/// A symbol written so that the parser reads it back as the same string.
fn quoted(text: &str) -> String {
    format!("|{}|", text.replace('|', "\\|"))
}

/// The robot's output: the agent's trace and errors always, the replies of commands only once
/// the robot has started (the replies to its own setup, such as `Semantic memory enabled.`,
/// are of no interest to whoever watches the robot).
struct TraceOutput {
    inner: SharedOutput,
    quiet: Arc<AtomicBool>,
}

impl std::fmt::Debug for TraceOutput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceOutput").field("quiet", &self.quiet).finish_non_exhaustive()
    }
}

impl Output for TraceOutput {
    fn reply(&mut self, reply: Reply, format: OutputFormat) {
        if !self.quiet.load(Ordering::Relaxed) {
            lock_output(&self.inner).reply(reply, format);
        }
    }

    fn write_text(&mut self, text: &str) {
        lock_output(&self.inner).write_text(text);
    }

    fn write_error(&mut self, text: &str) {
        lock_output(&self.inner).write_error(text);
    }
}

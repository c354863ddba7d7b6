//! `tern robot ...`: the robot agent of the paper, finding things in the simulated building.
//!
//! `tern robot find TARGET` starts the robot (the standard library in an agent, the default
//! building or `--map`), puts one find request to it, and prints each action as it starts and
//! ends and what the robot says, then `found OBJECT in LOCATION: N rooms searched, D m
//! driven, T s` or `not found`. `tern robot requests FILE` runs a sequence of requests (one id
//! a line), with the world's `shuffle 0.2` after each. Exit codes: 0 when everything asked for
//! was found, 1 when something was not, 2 for a bad map, scenario, target or file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, bail};
use tern_robot::{Event, FindOutcome, RobotOptions, RobotSession, Strategies};
use tern_world::{ActionStatus, Entity, FailureReason, Map, Scenario};

use crate::GlobalOptions;
use crate::stdout::{OutputError, SessionStdout};

/// The probability with which each object and person moves between requests (section 5).
const MOVE_PROBABILITY: f64 = 0.2;

#[derive(Debug, clap::Subcommand)]
pub enum RobotCommand {
    /// Find one object or person (by its id in the map: red-soda, bob).
    Find(FindArgs),
    /// Run a sequence of find requests from a file, one id a line, shuffling in between.
    Requests(RequestsArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct WorldArgs {
    /// The map file; the default building when not given.
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// The scenario file (people's answers); the default building's when no map is given.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The seed of the world's generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The strategy families to use: S (short-term memory), L (long-term memory), I
    /// (interaction), E (external search).
    #[arg(long, default_value = "S,L,I,E")]
    pub strategies: String,
    /// Soar's watch level for the agent's decision trace (0: only the robot's actions).
    #[arg(long, default_value_t = 0)]
    pub watch: u8,
    /// Decision cycles a request may take before the robot is stopped.
    #[arg(long, default_value_t = 20_000)]
    pub max_decisions: u64,
    /// Write a picture of the building with the path driven: `.svg`, or `.png` (no text).
    #[arg(long, value_name = "FILE")]
    pub picture: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct FindArgs {
    /// The id of the object or person to find.
    pub target: String,
    #[command(flatten)]
    pub world: WorldArgs,
}

#[derive(Debug, clap::Args)]
pub struct RequestsArgs {
    /// A file with one object or person id a line (`#` starts a comment).
    pub file: PathBuf,
    #[command(flatten)]
    pub world: WorldArgs,
}

pub fn run(command: RobotCommand, _global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let result = match command {
        RobotCommand::Find(args) => find(&args),
        RobotCommand::Requests(args) => requests(&args),
    };
    result.or_else(|error| {
        // A closed stdout ends the command quietly (main tells it apart); anything else is
        // a bad target, map, scenario or file.
        if error.downcast_ref::<OutputError>().is_some() {
            return Err(error);
        }
        eprintln!("error: {error:#}");
        Ok(ExitCode::from(2))
    })
}

fn find(args: &FindArgs) -> anyhow::Result<ExitCode> {
    let options = options(&args.world)?;
    let target = entity(&options.map, &args.target)?;
    let (mut robot, mut printer) = start(&options)?;
    let outcome = robot.find(target, |events| printer.events(events));
    printer.outcome(&outcome);
    printer.result()?;
    picture(&robot, args.world.picture.as_deref())?;
    Ok(if outcome.found { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn requests(args: &RequestsArgs) -> anyhow::Result<ExitCode> {
    let options = options(&args.world)?;
    let text = read(&args.file)?;
    let mut targets = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let target = entity(&options.map, line)
            .with_context(|| format!("{}:{}", args.file.display(), number + 1))?;
        targets.push(target);
    }
    let (mut robot, mut printer) = start(&options)?;
    let mut found = 0;
    for (index, target) in targets.iter().enumerate() {
        if index > 0 {
            robot.robot().lock().world.shuffle(MOVE_PROBABILITY)?;
        }
        let key = robot.robot().lock().world.key(*target).to_owned();
        printer.line(&format!("request {}: find {key}", index + 1));
        let outcome = robot.find(*target, |events| printer.events(events));
        printer.outcome(&outcome);
        printer.result()?;
        found += usize::from(outcome.found);
    }
    printer.line(&format!("{found} of {} found", targets.len()));
    printer.result()?;
    picture(&robot, args.world.picture.as_deref())?;
    Ok(if found == targets.len() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

pub(crate) fn options(args: &WorldArgs) -> anyhow::Result<RobotOptions> {
    let strategies = Strategies::parse(&args.strategies).map_err(anyhow::Error::msg)?;
    let map = match &args.map {
        None => Map::default_building(),
        Some(path) => Map::from_toml(&read(path)?).map_err(|errors| {
            let problems = errors.0.iter().map(|e| (e.line(), e.message()));
            problem_list("the map has problems", path, problems)
        })?,
    };
    let scenario = match (&args.scenario, &args.map) {
        (Some(path), _) => Scenario::from_toml(&read(path)?, &map).map_err(|errors| {
            let problems = errors.0.iter().map(|e| (e.line(), e.message()));
            problem_list("the scenario does not fit the map", path, problems)
        })?,
        (None, None) => Scenario::default_building(&map).map_err(|_| {
            anyhow::anyhow!("the default scenario does not fit the default building")
        })?,
        (None, Some(_)) => Scenario::empty(),
    };
    let mut options = RobotOptions::default_building(args.seed);
    options.map = Arc::new(map);
    options.scenario = scenario;
    options.strategies = strategies;
    options.watch = args.watch;
    options.max_decisions = args.max_decisions;
    Ok(options)
}

fn read(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// An error listing a file's problems, one `FILE:LINE: message` a line.
fn problem_list(
    what: &str,
    path: &Path,
    problems: impl Iterator<Item = (usize, String)>,
) -> anyhow::Error {
    let lines: Vec<String> =
        problems.map(|(line, message)| format!("{}:{line}: {message}", path.display())).collect();
    anyhow::anyhow!("{what}:\n{}", lines.join("\n"))
}

fn entity(map: &Map, key: &str) -> anyhow::Result<Entity> {
    if let Some(object) = map.find_object(key) {
        return Ok(Entity::Object(object));
    }
    if let Some(person) = map.find_person(key) {
        return Ok(Entity::Person(person));
    }
    bail!("`{key}` is neither an object nor a person of the map (`tern world show` lists them)")
}

/// Starts a robot whose trace goes to stdout, and the printer of what it does.
pub(crate) fn start(options: &RobotOptions) -> anyhow::Result<(RobotSession, Printer)> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let stdout = SessionStdout::new(interrupt.clone());
    let output = tern_session::shared_output(stdout.clone());
    let errors = tern_session::shared_output(std::io::stderr());
    let mut robot = RobotSession::new(options, output, errors)?;
    // A stdout that fails stops the run, as it stops `tern run`.
    robot.session.agent_mut().set_interrupt_flag(Some(interrupt.clone()));
    Ok((robot, Printer { stdout, interrupt, failure: None }))
}

/// Writes the robot's actions, what it says and the outcomes to stdout, keeping the first
/// failure to write (and stopping the robot then).
#[derive(Debug)]
pub(crate) struct Printer {
    /// The agent's trace goes here; its failures count as the printer's.
    stdout: SessionStdout,
    interrupt: Arc<AtomicBool>,
    failure: Option<OutputError>,
}

impl Printer {
    pub(crate) fn line(&mut self, text: &str) {
        if self.failure.is_some() || self.stdout.failed() {
            self.interrupt.store(true, Ordering::SeqCst);
            return;
        }
        if let Err(error) = crate::stdout::write_line(text) {
            self.failure = Some(error);
            self.interrupt.store(true, Ordering::SeqCst);
        }
    }

    /// The first failure of a write, the printer's or the trace's.
    pub(crate) fn result(&mut self) -> Result<(), OutputError> {
        match self.failure.take() {
            Some(error) => Err(error),
            None => self.stdout.result(),
        }
    }

    fn events(&mut self, events: &[Event]) {
        for event in events {
            let line = match event {
                Event::Said { text, to, .. } => format!("robot to {to}: {text}"),
                Event::Asked { to, answer: Some(answer), .. } => format!("{to}: {answer}"),
                Event::Asked { answer: None, .. } | Event::Reported(_) => continue,
                other => match action_line(other) {
                    Some(line) => line,
                    None => continue,
                },
            };
            self.line(&line);
        }
    }

    fn outcome(&mut self, outcome: &FindOutcome) {
        let rooms = match outcome.rooms {
            1 => "1 room searched".to_owned(),
            rooms => format!("{rooms} rooms searched"),
        };
        let line = if outcome.found {
            format!(
                "found {} in {}: {rooms}, {:.1} m driven, {:.1} s",
                outcome.target, outcome.location, outcome.distance, outcome.time
            )
        } else if outcome.timed_out {
            format!(
                "not found: the robot was stopped after {} decisions ({rooms})",
                outcome.decisions
            )
        } else {
            format!("not found ({rooms}, {:.1} m driven)", outcome.distance)
        };
        self.line(&line);
    }
}

/// The line of an action's start or end, or of a refused command, with the simulated time;
/// none for what the robot says and hears.
pub(crate) fn action_line(event: &Event) -> Option<String> {
    Some(match event {
        Event::Started { time, text, .. } => format!("{time:>7.1} s  start  {text}"),
        Event::Ended { time, text, status, .. } => {
            let how = match status {
                ActionStatus::Running => "running".to_owned(),
                ActionStatus::Success => "done".to_owned(),
                ActionStatus::Failure(FailureReason::Interrupted) => "stopped".to_owned(),
                ActionStatus::Failure(reason) => format!("failed ({reason})"),
            };
            format!("{time:>7.1} s  end    {text}: {how}")
        }
        Event::Refused { command, reason, .. } => format!("refused command {command}: {reason}"),
        Event::Said { .. } | Event::Asked { .. } | Event::Reported(_) => return None,
    })
}

pub(crate) fn picture(robot: &RobotSession, path: Option<&Path>) -> anyhow::Result<()> {
    let Some(path) = path else { return Ok(()) };
    let state = robot.robot().lock();
    let bytes = match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => tern_world::picture::svg(&state.world)?.into_bytes(),
        Some("png") => tern_world::picture::png(&state.world)?,
        _ => bail!("the picture must be a .svg or .png file, not {}", path.display()),
    };
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

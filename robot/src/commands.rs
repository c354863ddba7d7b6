//! Output-link commands, read into the world's actions.
//!
//! A command is `(output-link ^NAME C)` with its arguments under `C`. Each is checked before
//! anything happens: a missing or unknown argument makes the command an error (`^status error
//! ^reason ...`) and nothing is done. docs/ROBOT.md lists every command and its arguments.

use tern_runtime::wm::WmeId;
use tern_world::{Action, FaceTarget, Listener, Map, Point};

/// A command the bridge understood.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// A world action.
    Act(Action),
    /// `stop`: interrupt the running action.
    Stop,
    /// `complete-request`: the agent is done with a request.
    CompleteRequest { request: u64, found: bool, object: Option<String> },
}

/// Every command name the bridge knows, for the error that names them.
pub const COMMAND_NAMES: &[&str] = &[
    "drive-to-location",
    "go-to-waypoint",
    "turn",
    "face",
    "scan",
    "pick-up",
    "put-down",
    "give",
    "say",
    "ask",
    "stop",
    "complete-request",
];

/// The arguments of a command: (WME, attribute, value) as the output link gives them.
struct Arguments<'a> {
    command: &'a str,
    fields: &'a [(WmeId, String, String)],
}

impl Arguments<'_> {
    fn get(&self, attr: &str) -> Option<&str> {
        self.fields.iter().find(|(_, a, _)| a == attr).map(|(_, _, value)| value.as_str())
    }

    fn required(&self, attr: &str) -> Result<&str, String> {
        self.get(attr).ok_or_else(|| format!("{} needs ^{attr}", self.command))
    }

    fn number(&self, attr: &str) -> Result<Option<f64>, String> {
        match self.get(attr) {
            None => Ok(None),
            Some(text) => match text.parse::<f64>() {
                Ok(value) if value.is_finite() => Ok(Some(value)),
                _ => Err(format!("{} needs a number for ^{attr}, not {text}", self.command)),
            },
        }
    }

    fn required_number(&self, attr: &str) -> Result<f64, String> {
        self.number(attr)?.ok_or_else(|| format!("{} needs ^{attr}", self.command))
    }

    fn listener(&self, map: &Map) -> Result<Listener, String> {
        match self.get("to") {
            None => Ok(Listener::Instructor),
            Some(to) if to.eq_ignore_ascii_case("instructor") => Ok(Listener::Instructor),
            Some(to) => map
                .find_person(to)
                .map(Listener::Person)
                .ok_or_else(|| format!("{} ^to {to}: no such person", self.command)),
        }
    }
}

/// Reads one command.
pub fn parse(name: &str, fields: &[(WmeId, String, String)], map: &Map) -> Result<Command, String> {
    let args = Arguments { command: name, fields };
    let action = match name {
        "drive-to-location" => {
            let location = args.required("location")?;
            let id = map.find_location(location).ok_or_else(|| {
                format!("drive-to-location ^location {location}: no such location")
            })?;
            Action::DriveTo(id)
        }
        "go-to-waypoint" => {
            let waypoint = args.required("waypoint")?;
            let index = waypoint
                .strip_prefix("wp")
                .and_then(|digits| digits.parse::<usize>().ok())
                .filter(|&index| index < map.topology().graph().node_count())
                .ok_or_else(|| format!("go-to-waypoint ^waypoint {waypoint}: no such waypoint"))?;
            Action::GoToWaypoint(petgraph_index(index))
        }
        "turn" => {
            let degrees = match (args.number("angle")?, args.get("direction")) {
                (Some(angle), _) => angle,
                (None, Some("left")) => 90.0,
                (None, Some("right")) => -90.0,
                (None, Some("around")) => 180.0,
                (None, Some(other)) => {
                    return Err(format!("turn ^direction {other}: use left, right or around"));
                }
                (None, None) => return Err("turn needs ^angle (degrees) or ^direction".into()),
            };
            Action::Turn(degrees.to_radians())
        }
        "face" => match (args.number("heading")?, args.number("x")?, args.number("y")?) {
            (Some(heading), _, _) => Action::Face(FaceTarget::Heading(heading.to_radians())),
            (None, Some(x), Some(y)) => Action::Face(FaceTarget::Position(Point::new(x, y))),
            _ => return Err("face needs ^heading (degrees) or ^x and ^y".into()),
        },
        "scan" => Action::Scan,
        "pick-up" => Action::PickUp(object(&args, map)?),
        "put-down" => Action::PutDown,
        "give" => {
            let object = object(&args, map)?;
            let person = args.required("person")?;
            let person = map
                .find_person(person)
                .ok_or_else(|| format!("give ^person {person}: no such person"))?;
            Action::Give { object, person }
        }
        "say" => Action::Say { to: args.listener(map)?, text: args.required("text")?.to_owned() },
        "ask" => {
            Action::Ask { to: args.listener(map)?, question: args.required("question")?.to_owned() }
        }
        "stop" => return Ok(Command::Stop),
        "complete-request" => {
            let request = args.required_number("request")?;
            if request.fract() != 0.0 || request < 1.0 {
                return Err(format!("complete-request ^request {request}: not a request number"));
            }
            let found = match args.required("outcome")? {
                "found" => true,
                "not-found" => false,
                other => {
                    return Err(format!(
                        "complete-request ^outcome {other}: use found or not-found"
                    ));
                }
            };
            let object = args.get("object").map(str::to_owned);
            return Ok(Command::CompleteRequest { request: request as u64, found, object });
        }
        other => {
            return Err(format!(
                "unknown command {other}; the commands are {}",
                COMMAND_NAMES.join(", ")
            ));
        }
    };
    Ok(Command::Act(action))
}

fn object(args: &Arguments<'_>, map: &Map) -> Result<tern_world::ObjectId, String> {
    let object = args.required("object")?;
    map.find_object(object)
        .ok_or_else(|| format!("{} ^object {object}: no such object", args.command))
}

fn petgraph_index(index: usize) -> tern_world::topology::NodeIndex {
    tern_world::topology::NodeIndex::new(index)
}

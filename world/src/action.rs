//! The robot's actions and how they end.
//!
//! An action is started with [`crate::World::start`] and runs over the following steps; its
//! status is `Running` until it ends in `Success` or `Failure`, with a reason. Manipulation
//! and speech take one step; driving and turning take as many steps as the distance and the
//! angle need at the configured speeds.

use std::fmt;

use thiserror::Error;

use crate::geometry::{Point, show_number};
use crate::map::{LocationId, ObjectId, PersonId};
use crate::scenario::Listener;

/// A thing the robot can perceive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Entity {
    Object(ObjectId),
    Person(PersonId),
}

/// Where to turn to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaceTarget {
    /// An absolute heading in radians, counter-clockwise from east.
    Heading(f64),
    /// A position, such as one the agent remembers an object at.
    Position(Point),
}

/// What the agent can ask the robot to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Drive along the shortest route to the centre of a room or hallway.
    DriveTo(LocationId),
    /// Drive along the shortest route to a waypoint of the topological map (its index in
    /// [`crate::topology::Topology::graph`]).
    GoToWaypoint(crate::topology::NodeIndex),
    /// Turn on the spot by this many radians (positive is counter-clockwise).
    Turn(f64),
    /// Turn on the spot, the short way, to face a heading or a position.
    Face(FaceTarget),
    /// Turn a full circle counter-clockwise, seeing everything visible along the way.
    Scan,
    /// Pick up a visible object within reach; the robot holds one object at a time.
    PickUp(ObjectId),
    /// Put the held object down in front of the robot.
    PutDown,
    /// Hand the held object to a visible person.
    Give { object: ObjectId, person: PersonId },
    /// Say something to the instructor or to a visible person.
    Say { to: Listener, text: String },
    /// Ask the instructor or a visible person a question; the answer comes from the scenario.
    Ask { to: Listener, question: String },
}

impl Action {
    /// The action's name as the agent's output link spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Action::DriveTo(_) => "drive-to-location",
            Action::GoToWaypoint(_) => "go-to-waypoint",
            Action::Turn(_) => "turn",
            Action::Face(_) => "face",
            Action::Scan => "scan",
            Action::PickUp(_) => "pick-up",
            Action::PutDown => "put-down",
            Action::Give { .. } => "give",
            Action::Say { .. } => "say",
            Action::Ask { .. } => "ask",
        }
    }
}

/// Names an action for its status reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ActionId(pub(crate) usize);

impl ActionId {
    pub fn index(self) -> usize {
        self.0
    }
}

impl fmt::Display for ActionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a{}", self.0 + 1)
    }
}

/// How an action is going.
#[derive(Debug, Clone, PartialEq)]
pub enum ActionStatus {
    Running,
    Success,
    Failure(FailureReason),
}

impl ActionStatus {
    pub fn is_running(&self) -> bool {
        matches!(self, ActionStatus::Running)
    }
}

impl fmt::Display for ActionStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ActionStatus::Running => f.write_str("running"),
            ActionStatus::Success => f.write_str("success"),
            ActionStatus::Failure(reason) => write!(f, "failure: {reason}"),
        }
    }
}

/// Why an action failed. The messages name things by their map-file ids.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FailureReason {
    #[error("interrupted")]
    Interrupted,
    #[error("no route to {location}")]
    NoRoute { location: String },
    #[error("{what} is not visible")]
    NotVisible { entity: Entity, what: String },
    #[error("{what} is {} m away, beyond reach", show_number(*.distance))]
    OutOfReach { object: ObjectId, what: String, distance: f64 },
    #[error("already holding {holding}")]
    HandsFull { holding: String },
    #[error("not holding {what}")]
    NotHolding { what: String },
    #[error("{who} does not answer `{question}`")]
    NoAnswer { who: String, question: String },
    #[error("{what} is held by {who}")]
    HeldBy { what: String, who: String },
    #[error("there is nothing to say")]
    NothingToSay,
    #[error("{0}")]
    BadArgument(String),
}

/// Everything about one action: what it was, when it ran, how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionRecord {
    pub id: ActionId,
    pub action: Action,
    pub status: ActionStatus,
    /// The step at which the action was started.
    pub started: u64,
    /// The step at which it ended.
    pub ended: Option<u64>,
    /// What the robot saw while the action ran, in the order first seen.
    pub seen: Vec<Entity>,
    /// For `ask`: the answer.
    pub answer: Option<String>,
    /// For `drive-to-location`: metres driven.
    pub distance: f64,
}

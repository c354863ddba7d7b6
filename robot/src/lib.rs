//! tern-robot: the mobile robot of the paper, as a Tern agent in the simulated building.
//!
//! [`bridge`] makes a [`tern_world::World`] the agent's environment (percepts on the input
//! link, commands from the output link); [`links`] keeps the input link changing only where
//! the world changed; [`commands`] reads output-link commands into world actions; [`interaction`] puts the
//! instructor's sentences on the input link as frames; [`stdlib`]
//! embeds the standard library (stdlib/), the rules that make every decision the robot
//! takes. docs/ROBOT.md is the reference for the links, the standard library and the
//! commands.

pub mod bridge;
pub mod commands;
pub mod interaction;
pub mod links;
pub mod runner;
pub mod session;
pub mod stdlib;

pub use bridge::{Bridge, Event, Request, RequestOutcome, RobotHandle, RobotState, Strategies};
pub use runner::RobotRunner;
pub use session::{FindOutcome, IDLE_DECISIONS, Pause, RobotError, RobotOptions, RobotSession};

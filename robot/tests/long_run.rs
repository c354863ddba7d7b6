//! What a long robot run needs from the engine: the symbol collector frees the identifiers and
//! numbers the robot makes every decision (new poses on its input link, a new wait operator)
//! without changing anything the robot does.

use std::sync::{Arc, Mutex};

use tern_robot::{RobotOptions, RobotSession};
use tern_world::Entity;

/// The decision trace and outcomes of a few requests, with the collector running at every
/// input phase or only when it would.
fn run(collect_every_decision: bool) -> (String, Vec<String>, u64) {
    let mut options = RobotOptions::default_building(3);
    options.watch = 1;
    let trace = Arc::new(Mutex::new(Vec::new()));
    let output: tern_session::SharedOutput = trace.clone();
    let errors = tern_session::shared_output(std::io::stderr());
    let mut robot = RobotSession::new(&options, output, errors).expect("the robot starts");
    robot.session.agent_mut().set_collect_every_decision(collect_every_decision);
    let mut outcomes = Vec::new();
    for key in ["red-box", "green-box", "bob", "red-soda"] {
        let map = &options.map;
        let target = map
            .find_object(key)
            .map(Entity::Object)
            .or_else(|| map.find_person(key).map(Entity::Person))
            .expect("in the map");
        let outcome = robot.find(target, |_| {});
        outcomes.push(format!("{outcome:?}"));
    }
    let freed = robot.session.agent().collector_stats().identifiers_freed;
    let text = String::from_utf8_lossy(&trace.lock().unwrap()).into_owned();
    (text, outcomes, freed)
}

#[test]
fn collecting_symbols_every_decision_changes_nothing_the_robot_does() {
    let (trace, outcomes, _) = run(false);
    let (collected_trace, collected_outcomes, freed) = run(true);
    assert!(freed > 100, "the collector freed {freed} identifiers");
    assert_eq!(collected_outcomes, outcomes);
    assert!(
        collected_trace == trace,
        "the decision traces differ:\n{}",
        first_difference(&trace, &collected_trace)
    );
}

fn first_difference(a: &str, b: &str) -> String {
    let line = a.lines().zip(b.lines()).position(|(x, y)| x != y).unwrap_or(0);
    let around = |text: &str| -> String {
        text.lines().skip(line.saturating_sub(2)).take(5).collect::<Vec<_>>().join("\n")
    };
    format!("at line {line}:\n{}\nagainst\n{}", around(a), around(b))
}

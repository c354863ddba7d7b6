//! End-to-end find requests in the default building, each needing one strategy: the robot
//! runs the standard library's rules through the bridge, and each test asserts success, the
//! strategies the agent selected (read from its decision trace) and the rooms searched.

use std::sync::{Arc, Mutex};

use tern_robot::{FindOutcome, RobotOptions, RobotSession, Strategies};
use tern_world::{Entity, Map};

/// The names of the find strategies, as the agent's operators are named.
const STRATEGIES: &[&str] =
    &["face", "go-to-location", "think", "recall", "ask", "scan", "explore"];

/// A robot whose decision trace (watch 1) is kept in memory.
struct Harness {
    robot: RobotSession,
    options: RobotOptions,
    trace: Arc<Mutex<Vec<u8>>>,
    read: usize,
}

impl Harness {
    fn new(options: RobotOptions) -> Harness {
        let mut options = options;
        options.watch = 1;
        let trace = Arc::new(Mutex::new(Vec::new()));
        let output: tern_session::SharedOutput = trace.clone();
        let errors = tern_session::shared_output(std::io::stderr());
        let robot = RobotSession::new(&options, output, errors).expect("the robot starts");
        Harness { robot, options, trace, read: 0 }
    }

    fn strategies(families: &str) -> RobotOptions {
        let mut options = RobotOptions::default_building(1);
        options.strategies = Strategies::parse(families).expect("families");
        options
    }

    fn target(&self, key: &str) -> Entity {
        let map = &self.options.map;
        map.find_object(key)
            .map(Entity::Object)
            .or_else(|| map.find_person(key).map(Entity::Person))
            .expect("in the map")
    }

    /// Finds `key`, returning the outcome and the strategies selected, in order.
    fn find(&mut self, key: &str) -> (FindOutcome, Vec<String>) {
        let target = self.target(key);
        let outcome = self.robot.find(target, |_| {});
        let trace = self.trace.lock().unwrap();
        let text = String::from_utf8_lossy(&trace[self.read..]).into_owned();
        self.read = trace.len();
        let selected = text
            .lines()
            .filter_map(|line| {
                let name = line.trim_end().strip_suffix(')')?.rsplit_once('(')?.1;
                STRATEGIES.contains(&name).then(|| name.to_owned())
            })
            .collect();
        (outcome, selected)
    }
}

/// The default building with one line of its map file changed.
fn building_with(from: &str, to: &str) -> Arc<Map> {
    let text = include_str!("../../world/maps/building.toml");
    assert_eq!(text.matches(from).count(), 1, "`{from}` is one line of the default building");
    Arc::new(Map::from_toml(&text.replace(from, to)).expect("the changed building is sound"))
}

#[test]
fn an_object_in_view_is_found_at_once() {
    // The robot starts facing the red box, south-east of it in the lobby.
    let mut options = Harness::strategies("S");
    options.map = building_with("heading = 0.0", "heading = -45.0");
    let mut robot = Harness::new(options);
    let (outcome, strategies) = robot.find("red-box");
    assert!(outcome.found, "{outcome:?}");
    assert!(strategies.is_empty(), "{strategies:?}");
    assert_eq!(outcome.rooms, 1);
    assert_eq!(outcome.location, "R5");
}

#[test]
fn an_object_seen_earlier_in_this_room_is_faced() {
    // Looking around the lobby when it starts, the robot sees the orange soda behind it.
    let mut robot = Harness::new(Harness::strategies("S"));
    let (outcome, strategies) = robot.find("orange-soda");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["face"]);
    assert_eq!(outcome.rooms, 1);
    // Facing the soda, it has the large package behind it.
    let (outcome, strategies) = robot.find("large-package");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["face"]);
}

#[test]
fn an_object_seen_in_another_room_is_recalled() {
    // The lobby's red box, seen when the robot starts, is forgotten when the robot explores
    // for the green box in the lounge; episodic memory still has it.
    let mut robot = Harness::new(Harness::strategies("L,E"));
    let (outcome, _) = robot.find("green-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(outcome.location, "R8");
    let (outcome, strategies) = robot.find("red-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "recall", "go-to-location"]);
    assert_eq!(outcome.rooms, 2, "the lounge, where the robot was, and the lobby");
}

#[test]
fn a_soda_is_found_where_semantic_memory_says_it_is_kept() {
    let mut robot = Harness::new(Harness::strategies("L"));
    let (outcome, strategies) = robot.find("red-soda");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "go-to-location"]);
    assert_eq!(outcome.location, "R1");
    assert_eq!(outcome.rooms, 2, "the lobby and the kitchen");
}

#[test]
fn bob_is_found_in_his_office() {
    // Bob's office is the lab (a fact in semantic memory); here he is in it.
    let mut options = Harness::strategies("L");
    options.map = building_with("at = [6.0, 24.0]", "at = [36.0, 22.0]");
    let mut robot = Harness::new(options);
    let (outcome, strategies) = robot.find("bob");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "go-to-location"]);
    assert_eq!(outcome.location, "R4");
}

#[test]
fn an_object_nowhere_known_is_found_by_exploring() {
    let mut robot = Harness::new(Harness::strategies("S,L,E"));
    let (outcome, strategies) = robot.find("green-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "recall", "scan", "explore"]);
    assert_eq!(outcome.location, "R8");
    assert!(outcome.rooms >= 2, "{outcome:?}");
}

#[test]
fn a_wrong_belief_falls_back_to_the_next_strategy() {
    // The red soda is kept in the kitchen, but it is in the lounge.
    let mut options = Harness::strategies("S,L,E");
    options.map = building_with("at = [2.0, 28.0]", "at = [36.0, 7.0]");
    let mut robot = Harness::new(options);
    let (outcome, strategies) = robot.find("red-soda");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies[..2], ["think", "go-to-location"]);
    assert_eq!(strategies.last().map(String::as_str), Some("explore"));
    assert_eq!(outcome.location, "R8");
}

#[test]
fn with_no_strategy_left_the_robot_asks_for_help() {
    let mut robot = Harness::new(Harness::strategies("S"));
    let (outcome, strategies) = robot.find("green-box");
    assert!(!outcome.found, "{outcome:?}");
    assert!(!outcome.timed_out, "{outcome:?}");
    assert!(strategies.is_empty(), "{strategies:?}");
    let said: Vec<String> = robot
        .robot
        .robot()
        .lock()
        .world
        .dialogue()
        .iter()
        .map(|utterance| utterance.text.clone())
        .collect();
    assert_eq!(said, ["I can't find the green box. Can you help?"]);
}

/// `options` with a scenario in which the instructor answers `Where is the green box?` with
/// `answer`.
fn answering(mut options: RobotOptions, answer: &str) -> RobotOptions {
    let scenario = format!(
        "[[answer]]\nwho = \"instructor\"\nquestion = \"Where is the green box?\"\nanswer = \"{answer}\"\n"
    );
    options.scenario = tern_world::Scenario::from_toml(&scenario, &options.map)
        .expect("a scenario of the default building");
    options
}

#[test]
fn the_instructor_says_where_to_look() {
    let options = answering(Harness::strategies("I"), "It is in the lounge.");
    let mut robot = Harness::new(options);
    let (outcome, strategies) = robot.find("green-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["ask", "go-to-location"]);
    assert_eq!(outcome.rooms, 2, "the lobby and the lounge");
    let state = robot.robot.robot().lock();
    let dialogue: Vec<&str> = state.world.dialogue().iter().map(|u| u.text.as_str()).collect();
    assert_eq!(dialogue, ["Where is the green box?", "It is in the lounge."]);
}

#[test]
fn people_the_robot_meets_are_stored_in_semantic_memory() {
    // Henry, who has no office, is in the lobby where the robot starts.
    let mut robot = Harness::new(Harness::strategies("S"));
    let (outcome, _) = robot.find("henry");
    assert!(outcome.found, "{outcome:?}");
    assert!(robot.robot.session.execute_line("smem --query {(<p> ^type person ^id henry)}"));
    let text = String::from_utf8_lossy(&robot.trace.lock().unwrap()[robot.read..]).into_owned();
    assert!(text.contains("^name Henry"), "{text}");
}

/// The folders every find needs: the states, the world model, requests, and the subtask.
const FIND_OBJECT_BASE: [&str; 4] =
    ["common/load.soar", "world-model/load.soar", "tasks/load.soar", "find-object/load.soar"];

/// A unit agent of the find-object base and `extra`, every family switched on.
fn unit_agent(extra: &[&'static str]) -> RobotOptions {
    let mut options = Harness::strategies("S,L,I,E");
    options.agent = FIND_OBJECT_BASE.iter().copied().chain(extra.iter().copied()).collect();
    options
}

#[test]
fn find_object_alone_has_only_short_term_memory_and_gives_up() {
    let mut robot = Harness::new(unit_agent(&[]));
    let (outcome, strategies) = robot.find("orange-soda");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["face"]);
    let (outcome, strategies) = robot.find("green-box");
    assert!(!outcome.found && !outcome.timed_out, "{outcome:?}");
    assert!(strategies.is_empty(), "{strategies:?}");
}

#[test]
fn memory_alone_adds_think_and_recall() {
    let mut robot = Harness::new(unit_agent(&["memory/load.soar"]));
    let (outcome, strategies) = robot.find("red-soda");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "go-to-location"]);
    let (outcome, strategies) = robot.find("green-box");
    assert!(!outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["think", "recall"]);
}

#[test]
fn search_alone_adds_scan_and_explore() {
    let mut robot = Harness::new(unit_agent(&["search/load.soar"]));
    let (outcome, strategies) = robot.find("green-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["scan", "explore"]);
    assert_eq!(outcome.location, "R8");
}

#[test]
fn interaction_alone_adds_ask() {
    // The answer is a frame whose reference (`The lounge.`) reference resolution resolves.
    let agent = unit_agent(&["reference/load.soar", "interaction/load.soar"]);
    let mut robot = Harness::new(answering(agent, "The lounge."));
    let (outcome, strategies) = robot.find("green-box");
    assert!(outcome.found, "{outcome:?}");
    assert_eq!(strategies, ["ask", "go-to-location"]);
}

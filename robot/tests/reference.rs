//! Reference resolution (stdlib/reference/, section 3.1 and Figure 2 of the paper): unit
//! agents of the find-object base with reference/ and interaction/, told sentences as the
//! instructor in person, one test a cognitive status (DL, VIS, STM, LTM, NEW, `it`, `this`) and
//! one for each candidate set of `the NP` that holds two equal matches (the robot asks `Which
//! X?`). Each asserts the resolution operators the agent selected (read from its decision
//! trace) and what the robot said and did.

use std::sync::{Arc, Mutex};

use tern_robot::{Pause, RobotOptions, RobotSession, Strategies};
use tern_world::Map;

/// The operators of reference resolution, as the agent names them.
const RESOLUTION: &[&str] = &[
    "resolve-from-dialogue",
    "resolve-from-vision",
    "resolve-from-working-memory",
    "query-semantic-memory",
    "resolve-from-semantic-memory",
    "resolve-activated",
    "resolve-speaker",
    "create-representation",
    "ask-which",
    "resolve-clarified",
];

/// A robot talked to by the instructor in person, whose decision trace is kept in memory.
struct Conversation {
    robot: RobotSession,
    trace: Arc<Mutex<Vec<u8>>>,
    read: usize,
    said: usize,
}

impl Conversation {
    /// A unit agent of `folders` (each a stdlib `load.soar`) with the strategy `families`, in
    /// the default building (or `map`). The robot looks around first.
    fn new(families: &str, folders: &[&'static str], map: Option<Arc<Map>>) -> Conversation {
        let mut options = RobotOptions::default_building(1);
        options.strategies = Strategies::parse(families).expect("families");
        options.agent = folders.to_vec();
        options.watch = 1;
        if let Some(map) = map {
            options.map = map;
        }
        let trace = Arc::new(Mutex::new(Vec::new()));
        let output: tern_session::SharedOutput = trace.clone();
        let errors = tern_session::shared_output(std::io::stderr());
        let robot = RobotSession::new(&options, output, errors).expect("the robot starts");
        robot.robot().lock().live_instructor = true;
        let mut conversation = Conversation { robot, trace, read: 0, said: 0 };
        conversation.run();
        conversation
    }

    fn run(&mut self) -> Pause {
        let (pause, _) = self.robot.run_until_waiting(20_000, |_| {});
        assert_ne!(pause, Pause::Limit, "a runaway");
        pause
    }

    /// Tells the robot `sentence` and runs it until it waits; returns why it stopped. The
    /// trace that [`Conversation::selected`] reads starts again here.
    fn tell(&mut self, sentence: &str) -> Pause {
        self.read = self.trace.lock().unwrap().len();
        self.robot.robot().lock().tell(sentence).expect("the sentence parses");
        self.run()
    }

    /// The operators of reference resolution selected since the last sentence, in order.
    fn operators(&self) -> Vec<String> {
        self.selected(RESOLUTION)
    }

    /// The operators among `names` selected since the last sentence, in order.
    fn selected(&self, names: &[&str]) -> Vec<String> {
        let trace = self.trace.lock().unwrap();
        let text = String::from_utf8_lossy(&trace[self.read..]).into_owned();
        text.lines()
            .filter_map(|line| {
                let name = line.trim_end().strip_suffix(')')?.rsplit_once('(')?.1;
                names.contains(&name).then(|| name.to_owned())
            })
            .collect()
    }

    /// What the robot said since the last call.
    fn said(&mut self) -> Vec<String> {
        let state = self.robot.robot().lock();
        let dialogue = state.world.dialogue();
        let said = dialogue[self.said..]
            .iter()
            .filter(|utterance| utterance.from == tern_world::Party::Robot)
            .map(|utterance| utterance.text.clone())
            .collect();
        self.said = dialogue.len();
        said
    }
}

/// The find-object base, reference resolution and the dialogue.
const DIALOGUE: [&str; 6] = [
    "common/load.soar",
    "world-model/load.soar",
    "tasks/load.soar",
    "reference/load.soar",
    "find-object/load.soar",
    "interaction/load.soar",
];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    DIALOGUE.iter().copied().chain(extra.iter().copied()).collect()
}

/// The default building with one line of its map file changed.
fn building_with(from: &str, to: &str) -> Arc<Map> {
    let text = include_str!("../../world/maps/building.toml");
    assert_eq!(text.matches(from).count(), 1, "`{from}` is one line of the default building");
    Arc::new(Map::from_toml(&text.replace(from, to)).expect("the changed building is sound"))
}

#[test]
fn an_unknown_object_is_a_new_representation_that_find_object_anchors() {
    // No stapler in the lobby, none in semantic memory: NEW. Told where it is, the robot
    // resolves `the stapler` in the dialogue (DL) and the room in working memory (STM).
    let mut chat = Conversation::new("S,I", &DIALOGUE, None);
    assert_eq!(chat.tell("Find the stapler"), Pause::Question);
    assert_eq!(
        chat.operators(),
        ["query-semantic-memory", "resolve-from-semantic-memory", "create-representation"]
    );
    assert_eq!(chat.said(), ["Where is the stapler?"]);
    assert_eq!(chat.tell("I don't know"), Pause::Quiescent);
    assert_eq!(chat.operators(), ["resolve-speaker"]);
    assert_eq!(chat.said(), ["I can't find the stapler. Can you help?"]);
    assert_eq!(chat.tell("The stapler is in the storage room"), Pause::Quiescent);
    assert_eq!(chat.operators(), ["resolve-from-dialogue", "resolve-from-working-memory"]);
    // It drives to the storage room, and sees the stapler through the door on its way.
    assert_eq!(chat.selected(&["go-to-location"]), ["go-to-location"]);
    assert_eq!(chat.said(), ["I found the green stapler."]);
}

#[test]
fn it_is_the_most_recent_object_of_the_dialogue() {
    let mut chat = Conversation::new("S,I", &DIALOGUE, None);
    chat.tell("Find the stapler");
    chat.tell("I don't know");
    chat.said();
    chat.tell("It is in the storage room");
    assert_eq!(chat.operators(), ["resolve-from-dialogue", "resolve-from-working-memory"]);
    assert_eq!(chat.said(), ["I found the green stapler."]);
}

#[test]
fn here_it_is_makes_the_robot_look_where_it_is() {
    // `it` is the stapler the robot asked about; the robot looks around the lobby again,
    // finds no stapler there, and asks for help.
    let mut chat = Conversation::new("S,I", &DIALOGUE, None);
    chat.tell("Find the stapler");
    chat.said();
    chat.tell("Here it is");
    assert_eq!(chat.operators(), ["resolve-from-dialogue"]);
    assert_eq!(
        chat.selected(&["accept-belief", "go-to-location"]),
        ["accept-belief", "go-to-location"]
    );
    assert_eq!(chat.said(), ["I can't find the stapler. Can you help?"]);
}

#[test]
fn an_indefinite_description_is_always_new() {
    // The red box the robot saw when it looked around is not what `a box` refers to: the new
    // box is anchored only to a box the robot sees, and with only short-term memory it
    // knows no place to look.
    let mut chat = Conversation::new("S", &DIALOGUE, None);
    chat.tell("Find a box");
    assert_eq!(chat.operators(), ["create-representation"]);
    assert_eq!(chat.said(), ["I can't find the box. Can you help?"]);
}

#[test]
fn a_visible_object_is_resolved_by_vision() {
    // The robot starts facing the red box.
    let map = building_with("heading = 0.0", "heading = -45.0");
    let mut chat = Conversation::new("S", &DIALOGUE, Some(map));
    chat.tell("Find the red box");
    assert_eq!(chat.operators(), ["resolve-from-vision"]);
    assert_eq!(chat.said(), ["I found the red box."]);
}

#[test]
fn an_object_seen_before_is_resolved_in_working_memory() {
    // Looking around the lobby, the robot saw the orange soda behind it.
    let mut chat = Conversation::new("S", &DIALOGUE, None);
    chat.tell("Find the orange soda");
    assert_eq!(chat.operators(), ["resolve-from-working-memory"]);
    assert_eq!(chat.selected(&["face"]), ["face"]);
    assert_eq!(chat.said(), ["I found the orange soda."]);
}

#[test]
fn a_person_known_only_to_semantic_memory_is_resolved_there() {
    // Bob's office is the lab, a fact of semantic memory; here he is in it.
    let map = building_with("at = [6.0, 24.0]", "at = [36.0, 22.0]");
    let mut chat = Conversation::new("S,L", &with(&["memory/load.soar"]), Some(map));
    chat.tell("Find Bob");
    assert_eq!(chat.operators(), ["query-semantic-memory", "resolve-from-semantic-memory"]);
    assert_eq!(chat.selected(&["think", "go-to-location"]), ["think", "go-to-location"]);
    assert_eq!(chat.said(), ["I found Bob."]);
}

#[test]
fn this_is_the_object_the_robot_faces() {
    let map = building_with("heading = 0.0", "heading = -45.0");
    let mut chat = Conversation::new("S", &DIALOGUE, Some(map));
    chat.tell("Find this box");
    assert_eq!(chat.operators(), ["resolve-activated"]);
    assert_eq!(chat.said(), ["I found the red box."]);
}

#[test]
fn two_visible_matches_make_the_robot_ask_which() {
    // In the kitchen, facing south: the white and the blue mug are both in view.
    let map = Arc::new(
        Map::from_toml(
            &include_str!("../../world/maps/building.toml")
                .replace("at = [5.0, 5.0]", "at = [5.0, 26.0]")
                .replace("heading = 0.0", "heading = -90.0"),
        )
        .expect("the changed building is sound"),
    );
    let mut chat = Conversation::new("S", &DIALOGUE, Some(map));
    assert_eq!(chat.tell("Find the mug"), Pause::Question);
    assert_eq!(chat.operators(), ["ask-which"]);
    assert_eq!(chat.said(), ["Which mug?"]);
    chat.tell("The white one");
    assert_eq!(chat.operators(), ["resolve-clarified"]);
    assert_eq!(chat.said(), ["I found the white mug."]);
}

#[test]
fn two_matches_in_the_dialogue_make_the_robot_ask_which() {
    // Told to find a red book and then a blue one, the robot has two books in the dialogue.
    let mut chat = Conversation::new("S", &DIALOGUE, None);
    chat.tell("Find a red book");
    chat.tell("Find a blue book");
    chat.said();
    assert_eq!(chat.tell("Find the book"), Pause::Question);
    assert_eq!(chat.operators(), ["ask-which"]);
    assert_eq!(chat.said(), ["Which book?"]);
    chat.tell("The red one");
    assert_eq!(chat.operators(), ["resolve-clarified"]);
}

#[test]
fn you_are_in_a_room_is_answered_with_where_the_robot_is() {
    let mut chat = Conversation::new("S", &DIALOGUE, None);
    chat.tell("You are in the kitchen");
    assert_eq!(chat.operators(), ["resolve-speaker", "resolve-from-working-memory"]);
    assert_eq!(chat.said(), ["I am in the lobby."]);
}

//! The world as an agent's environment: percepts on the input link, commands from the output
//! link.
//!
//! [`Bridge`] implements the runtime's [`Environment`] for a [`World`]. In every input phase
//! it advances the world by a fixed number of steps (none before the first decision), then
//! brings the input link up to date: the robot, the map (once), what is visible, the status of
//! each command, the instructor's messages (as frames, [`crate::interaction`]), the request
//! being worked on and the strategy settings. Only what changed is
//! touched (see [`crate::links`]). In every output phase it reads the commands the agent put
//! on the output link and starts their actions. docs/ROBOT.md is the reference for both
//! links.
//!
//! The bridge translates and decides nothing: which command to give, when and why is the
//! agent's knowledge, in stdlib/.

use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};

use tern_runtime::agent::Environment;
use tern_runtime::io::{InputLink, OutputLink};
use tern_runtime::wm::WmeId;
use tern_world::topology::WaypointKind;
use tern_world::{
    Action, ActionId, ActionStatus, Entity, Holder, Listener, Map, Party, Percepts, World,
};

use crate::commands::{self, Command};
use crate::interaction::{Incoming, InteractionLink};
use crate::links::{Node, Value};

/// Metres are put on the input link to the centimetre, angles to a tenth of a degree, and
/// distances and bearings of what is seen to a decimetre and a degree: finer changes are
/// below what the rules act on, and would only churn working memory.
const POSITION_STEP: f64 = 0.01;
const HEADING_STEP: f64 = 0.1;
const DISTANCE_STEP: f64 = 0.1;
const BEARING_STEP: f64 = 1.0;

/// The strategy families the agent may use (section 5.1 of the paper), put on the input link
/// as `^settings` for the rules to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Strategies {
    /// S: face a remembered position, go to a believed location.
    pub short_term: bool,
    /// L: think (semantic memory), recall (episodic memory).
    pub long_term: bool,
    /// I: ask the instructor.
    pub interaction: bool,
    /// E: scan the current location, explore every location.
    pub external: bool,
}

impl Strategies {
    pub const ALL: Strategies =
        Strategies { short_term: true, long_term: true, interaction: true, external: true };

    /// Reads a list of family letters such as `S,L,E` or `S+L+E` (I is interaction).
    pub fn parse(text: &str) -> Result<Strategies, String> {
        let mut strategies =
            Strategies { short_term: false, long_term: false, interaction: false, external: false };
        for family in text.split([',', '+']).map(str::trim) {
            let flag = match family.to_ascii_uppercase().as_str() {
                "S" => &mut strategies.short_term,
                "L" => &mut strategies.long_term,
                "I" => &mut strategies.interaction,
                "E" => &mut strategies.external,
                _ => {
                    return Err(format!(
                        "unknown strategy family `{family}`; use S (short-term memory), L \
                         (long-term memory), I (interaction) and E (external search), such as S,L,E"
                    ));
                }
            };
            *flag = true;
        }
        Ok(strategies)
    }
}

/// What the robot is asked to do by the experiments and `tern robot`: a find request names
/// its target by the map's id, as a fiducial would. The instructor's sentences are messages
/// instead ([`RobotState::tell`]), which the agent's rules interpret.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    Find(Entity),
}

/// How the agent reported a request done (`^complete-request`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RequestOutcome {
    pub request: u64,
    pub found: bool,
    /// The map id of the object the agent says it found.
    pub object: Option<String>,
    /// The world step at which it was reported.
    pub step: u64,
}

/// Something the robot did, for a front end to show as it happens.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// An action started, at `time` simulated seconds (`text` as `tern_world::text::describe_action` writes it).
    Started { time: f64, action: ActionId, text: String },
    /// An action ended.
    Ended { time: f64, action: ActionId, text: String, status: ActionStatus },
    /// The robot said something.
    Said { time: f64, to: String, text: String },
    /// The robot asked something, and what it heard back.
    Asked { time: f64, to: String, question: String, answer: Option<String> },
    /// A command on the output link was malformed (and nothing was done).
    Refused { time: f64, command: String, reason: String },
    /// The agent reported a request done.
    Reported(RequestOutcome),
}

/// The part of the robot that the agent's environment and its embedder share: the world, the
/// requests and what happened.
#[derive(Debug)]
pub struct RobotState {
    pub world: World,
    pub strategies: Strategies,
    queued: VecDeque<(u64, Request)>,
    next_request: u64,
    outcomes: Vec<RequestOutcome>,
    events: Vec<Event>,
    /// Whether the instructor answers the robot's questions in person (`tern chat`): a
    /// question to the instructor then waits for the instructor's next message instead of
    /// taking the scenario's answer.
    pub live_instructor: bool,
    /// The instructor's messages not yet on the input link.
    incoming: Vec<Incoming>,
    /// The number of the instructor's newest message in the dialogue.
    last_instructor_message: u64,
    /// The number of the robot's newest `say`: the messages before it are answered.
    answered_through: u64,
    /// Whether a question to the instructor waits for an answer.
    awaiting_reply: bool,
}

impl RobotState {
    /// Queues a request; it goes on the input link when the one before it is done.
    pub fn request(&mut self, request: Request) -> u64 {
        self.next_request += 1;
        self.queued.push_back((self.next_request, request));
        self.next_request
    }

    /// The outcome the agent reported for a request, if it has.
    pub fn outcome(&self, request: u64) -> Option<&RequestOutcome> {
        self.outcomes.iter().find(|outcome| outcome.request == request)
    }

    /// Takes the events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// The instructor says `sentence` to the robot: it goes into the dialogue and, parsed into
    /// a frame, on the input link in the next input phase. A sentence that does not parse is
    /// answered at once with the parser's message, which names the word (this reply is the
    /// parser's, not the agent's) and goes into the dialogue too; the agent never sees it.
    pub fn tell(&mut self, sentence: &str) -> Result<u64, String> {
        let number = self.world.record_utterance(Party::Instructor, Party::Robot, sentence) as u64;
        match tern_language::parse(sentence) {
            Ok(frame) => {
                self.last_instructor_message = number;
                self.incoming.push(Incoming {
                    number,
                    text: frame.text.clone(),
                    frame: Some(frame),
                });
                Ok(number)
            }
            Err(error) => {
                let reply = error.to_string();
                self.world.record_utterance(Party::Robot, Party::Instructor, &reply);
                Err(reply)
            }
        }
    }

    /// Whether the robot asked the instructor something and waits for the answer (only with
    /// [`RobotState::live_instructor`]).
    pub fn awaiting_reply(&self) -> bool {
        self.awaiting_reply
    }

    /// Whether messages wait to go on the input link.
    pub fn has_incoming(&self) -> bool {
        !self.incoming.is_empty()
    }
}

/// A handle on the shared robot state, held by the embedder while the agent owns the bridge.
#[derive(Debug, Clone)]
pub struct RobotHandle(Arc<Mutex<RobotState>>);

impl RobotHandle {
    pub fn lock(&self) -> MutexGuard<'_, RobotState> {
        // A panic while the lock was held leaves the state as the panicking code left it;
        // it is still the best account of the world there is.
        self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// The environment: see the module's header.
#[derive(Debug)]
pub struct Bridge {
    robot: RobotHandle,
    steps_per_decision: u32,
    links: Option<Links>,
    commands: Vec<Tracked>,
}

/// A command seen on the output link.
#[derive(Debug)]
struct Tracked {
    /// The WME `(output-link ^name C)`, and its time tag: the agent may remove the command
    /// and put another in the same WME slot, which must be taken for a new command.
    wme: WmeId,
    timetag: u64,
    /// `^status` and friends, on the command's identifier.
    node: Node,
    state: CommandState,
    /// Whether the agent took the command off the output link.
    gone: bool,
}

#[derive(Debug, Clone, PartialEq)]
enum CommandState {
    /// An action of the world runs it.
    Action(ActionId),
    /// Done at once by the bridge.
    Complete,
    /// Malformed: nothing was done.
    Error(String),
    /// A question to the instructor in person (`question`, its number in the dialogue),
    /// waiting for the instructor's next message.
    Awaiting { question: u64 },
    /// The instructor's message `reply` answered the question `question`.
    Replied { question: u64, reply: u64, answer: String },
}

/// Everything the bridge put on the input link.
#[derive(Debug)]
struct Links {
    input: Node,
    robot: Node,
    objects: Node,
    object_nodes: BTreeMap<usize, Node>,
    people: Node,
    person_nodes: BTreeMap<usize, Node>,
    settings: Node,
    interaction: InteractionLink,
    /// The request on the input link: its number, its node and its description's node.
    request: Option<(u64, Node, Node)>,
}

impl Bridge {
    /// A bridge over `world`, advancing it `steps_per_decision` steps each decision cycle.
    pub fn new(
        world: World,
        strategies: Strategies,
        steps_per_decision: u32,
    ) -> (Bridge, RobotHandle) {
        let state = RobotState {
            world,
            strategies,
            queued: VecDeque::new(),
            next_request: 0,
            outcomes: Vec::new(),
            events: Vec::new(),
            live_instructor: false,
            incoming: Vec::new(),
            last_instructor_message: 0,
            answered_through: 0,
            awaiting_reply: false,
        };
        let robot = RobotHandle(Arc::new(Mutex::new(state)));
        let bridge = Bridge {
            robot: robot.clone(),
            steps_per_decision: steps_per_decision.max(1),
            links: None,
            commands: Vec::new(),
        };
        (bridge, robot)
    }
}

impl Environment for Bridge {
    fn input(&mut self, io: &mut InputLink<'_>) {
        let robot = self.robot.clone();
        let mut state = robot.lock();
        let links = match self.links.as_mut() {
            Some(links) => {
                for _ in 0..self.steps_per_decision {
                    state.world.step();
                }
                links
            }
            None => self.links.insert(Links::create(io, state.world.map())),
        };
        let percepts = state.world.percepts();
        links.update_robot(io, &percepts, state.world.map(), state.world.current().is_some());
        links.update_objects(io, &percepts, state.world.map());
        links.update_people(io, &percepts, state.world.map());
        links.update_settings(io, state.strategies);
        update_commands(&mut self.commands, io, &mut state);
        let incoming = std::mem::take(&mut state.incoming);
        links.interaction.update(io, incoming, state.answered_through);
        links.update_request(io, &mut state);
    }

    fn output(&mut self, io: &OutputLink<'_>) {
        let robot = self.robot.clone();
        let mut state = robot.lock();
        let root = io.root();
        let mut present = io.children(root);
        present.sort_by_key(|(wme, _, _)| *wme);
        // A command the agent took away while its action ran stops the action.
        for tracked in &mut self.commands {
            let here = |&(wme, _, _): &(WmeId, String, String)| {
                wme == tracked.wme && io.timetag(wme) == tracked.timetag
            };
            if !tracked.gone && !present.iter().any(here) {
                tracked.gone = true;
                if let CommandState::Action(action) = tracked.state
                    && state.world.current() == Some(action)
                {
                    state.world.stop();
                    let ended = ended(state.world.record(action), &state.world);
                    state.events.push(ended);
                }
            }
        }
        for (wme, name, _) in present {
            let timetag = io.timetag(wme);
            if self.commands.iter().any(|tracked| tracked.wme == wme && tracked.timetag == timetag)
            {
                continue;
            }
            let id = io.value(wme);
            let fields = io.children(id);
            let command = commands::parse(&name, &fields, state.world.map());
            let command_state = execute(&mut state, &name, command);
            self.commands.push(Tracked {
                wme,
                timetag,
                node: Node::existing(id),
                state: command_state,
                gone: false,
            });
        }
    }
}

/// Starts a command's action, or does it at once.
fn execute(state: &mut RobotState, name: &str, command: Result<Command, String>) -> CommandState {
    let (step, time) = (state.world.steps(), state.world.time());
    let command = match command {
        Ok(command) => command,
        Err(reason) => {
            state.events.push(Event::Refused {
                time,
                command: name.to_owned(),
                reason: reason.clone(),
            });
            return CommandState::Error(reason);
        }
    };
    match command {
        Command::Act(Action::Ask { to: Listener::Instructor, question })
            if state.live_instructor =>
        {
            let number =
                state.world.record_utterance(Party::Robot, Party::Instructor, &question) as u64;
            state.awaiting_reply = true;
            state.events.push(Event::Asked {
                time,
                to: "instructor".to_owned(),
                question,
                answer: None,
            });
            CommandState::Awaiting { question: number }
        }
        Command::Act(action) => {
            let text = tern_world::text::describe_action(state.world.map(), &action);
            let id = state.world.start(action);
            state.events.push(Event::Started { time, action: id, text });
            CommandState::Action(id)
        }
        Command::Stop => {
            state.world.stop();
            CommandState::Complete
        }
        Command::CompleteRequest { request, found, object } => {
            let outcome = RequestOutcome { request, found, object, step };
            state.outcomes.push(outcome.clone());
            state.events.push(Event::Reported(outcome));
            CommandState::Complete
        }
    }
}

/// Puts each command's status on its identifier, and takes the bridge's WMEs off commands the
/// agent removed.
fn update_commands(commands: &mut Vec<Tracked>, io: &mut InputLink<'_>, state: &mut RobotState) {
    commands.retain_mut(|tracked| {
        if tracked.gone {
            tracked.node.clear(io);
            if matches!(tracked.state, CommandState::Awaiting { .. }) {
                state.awaiting_reply = false;
            }
            return false;
        }
        if let CommandState::Awaiting { question } = tracked.state
            && state.last_instructor_message > question
        {
            let reply = state.last_instructor_message;
            let answer = state.world.dialogue()[reply as usize - 1].text.clone();
            tracked.state = CommandState::Replied { question, reply, answer };
            state.awaiting_reply = false;
        }
        let (status, reason) = match &tracked.state {
            CommandState::Awaiting { .. } => ("running", None),
            CommandState::Replied { question, reply, answer } => {
                tracked.node.set(io, "message", Some(Value::Int(*question as i64)));
                tracked.node.set(io, "reply", Some(Value::Int(*reply as i64)));
                tracked.node.set(io, "answer", Some(Value::symbol(answer.clone())));
                ("complete", None)
            }
            CommandState::Complete => ("complete", None),
            CommandState::Error(reason) => ("error", Some(reason.clone())),
            CommandState::Action(action) => match state.world.status(*action) {
                ActionStatus::Running => ("running", None),
                ActionStatus::Success => ("complete", None),
                ActionStatus::Failure(reason) => ("failed", Some(reason.to_string())),
            },
        };
        let first_report =
            tracked.node.get("status").is_none_or(|old| old != &Value::symbol(status));
        if first_report
            && status != "running"
            && let CommandState::Action(action) = tracked.state
        {
            report_end(state, action, &mut tracked.node, io);
        }
        tracked.node.set(io, "status", Some(Value::symbol(status)));
        tracked.node.set(io, "reason", reason.map(Value::Symbol));
        true
    });
}

/// Records how an action ended. A `say` or `ask` gets its number in the dialogue
/// (`^message`); the instructor's answer to an `ask` goes on the interaction link as a
/// message, and its number (`^reply`) and text (`^answer`) on the command.
fn report_end(state: &mut RobotState, action: ActionId, node: &mut Node, io: &mut InputLink<'_>) {
    let record = state.world.record(action).clone();
    let time = state.world.time();
    let map = state.world.map();
    match &record.action {
        Action::Say { to, text } if record.status == ActionStatus::Success => {
            let to = listener_name(map, *to);
            state.events.push(Event::Said { time, to, text: text.clone() });
            if let Some(number) = robot_utterance(&state.world, text) {
                node.set(io, "message", Some(Value::Int(number as i64)));
                state.answered_through = state.answered_through.max(number);
            }
        }
        Action::Ask { to: listener, question } => {
            let to = listener_name(map, *listener);
            if let Some(number) = robot_utterance(&state.world, question) {
                node.set(io, "message", Some(Value::Int(number as i64)));
            }
            if let Some(answer) = &record.answer {
                node.set(io, "answer", Some(Value::symbol(answer.clone())));
                // The answer was said right after the question.
                let number = state.world.dialogue().len() as u64;
                if *listener == Listener::Instructor {
                    let frame = tern_language::parse(answer).ok();
                    state.last_instructor_message = number;
                    state.incoming.push(Incoming { number, text: answer.clone(), frame });
                    node.set(io, "reply", Some(Value::Int(number as i64)));
                }
            }
            state.events.push(Event::Asked {
                time,
                to,
                question: question.clone(),
                answer: record.answer.clone(),
            });
        }
        _ => {}
    }
    let ended = ended(&record, &state.world);
    state.events.push(ended);
}

/// The event of an action's end, at the world's time now.
fn ended(record: &tern_world::ActionRecord, world: &World) -> Event {
    Event::Ended {
        time: world.time(),
        action: record.id,
        text: tern_world::text::describe_action(world.map(), &record.action),
        status: record.status.clone(),
    }
}

/// The number in the dialogue of the robot's newest utterance of `text`.
fn robot_utterance(world: &World, text: &str) -> Option<u64> {
    let text = text.trim();
    let index = world
        .dialogue()
        .iter()
        .rposition(|utterance| utterance.from == Party::Robot && utterance.text == text)?;
    Some(index as u64 + 1)
}

fn listener_name(map: &Map, listener: Listener) -> String {
    match listener {
        Listener::Instructor => "instructor".to_owned(),
        Listener::Person(person) => map.person(person).description.key.clone(),
    }
}

impl Links {
    fn create(io: &mut InputLink<'_>, map: &Map) -> Links {
        let mut input = Node::existing(io.root());
        let robot = Node::new(io, b'R');
        let objects = Node::new(io, b'O');
        let people = Node::new(io, b'P');
        let settings = Node::new(io, b'S');
        let interaction = InteractionLink::create(io);
        let map_node = write_map(io, map);
        input.set(io, "self", Some(Value::Identifier(robot.id())));
        input.set(io, "map", Some(Value::Identifier(map_node)));
        input.set(io, "objects", Some(Value::Identifier(objects.id())));
        input.set(io, "people", Some(Value::Identifier(people.id())));
        input.set(io, "settings", Some(Value::Identifier(settings.id())));
        input.set(io, "interaction", Some(Value::Identifier(interaction.id())));
        Links {
            input,
            robot,
            objects,
            object_nodes: BTreeMap::new(),
            people,
            person_nodes: BTreeMap::new(),
            settings,
            interaction,
            request: None,
        }
    }

    fn update_robot(&mut self, io: &mut InputLink<'_>, percepts: &Percepts, map: &Map, busy: bool) {
        let robot = &percepts.robot;
        let node = &mut self.robot;
        node.set(io, "x", Some(Value::rounded(robot.position.x, POSITION_STEP)));
        node.set(io, "y", Some(Value::rounded(robot.position.y, POSITION_STEP)));
        node.set(io, "heading", Some(Value::rounded(robot.heading.to_degrees(), HEADING_STEP)));
        node.set(io, "location", Some(Value::symbol(map.location(robot.location).key.clone())));
        let holding =
            robot.holding.map(|object| Value::symbol(map.object(object).description.key.clone()));
        node.set(io, "holding", holding);
        node.set(io, "moving", Some(Value::symbol(if busy { "yes" } else { "no" })));
    }

    fn update_objects(&mut self, io: &mut InputLink<'_>, percepts: &Percepts, map: &Map) {
        // Objects that left the view go first, with everything under them.
        let visible: Vec<usize> = percepts.objects.iter().map(|object| object.id.index()).collect();
        drop_gone(&mut self.object_nodes, &visible, io);
        for object in &percepts.objects {
            let node = self.object_nodes.entry(object.id.index()).or_insert_with(|| {
                let mut node = Node::new(io, b'O');
                let description = &object.description;
                node.set(io, "id", Some(Value::symbol(description.key.clone())));
                node.set(io, "category", Some(Value::symbol(description.category.clone())));
                node.set(io, "color", description.colour.clone().map(Value::Symbol));
                let properties: Vec<Value> =
                    description.predicates.iter().cloned().map(Value::Symbol).collect();
                node.set_all(io, "property", &properties);
                node
            });
            let place = Place { location: object.location, position: object.position };
            set_place(node, io, map, place, object.distance, object.bearing);
            let holder = object.held_by.map(|holder| match holder {
                Holder::Robot => Value::symbol("robot"),
                Holder::Person(person) => Value::symbol(map.person(person).description.key.clone()),
            });
            node.set(io, "held-by", holder);
        }
        let ids: Vec<Value> =
            self.object_nodes.values().map(|node| Value::Identifier(node.id())).collect();
        self.objects.set_all(io, "object", &ids);
    }

    fn update_people(&mut self, io: &mut InputLink<'_>, percepts: &Percepts, map: &Map) {
        let visible: Vec<usize> = percepts.people.iter().map(|person| person.id.index()).collect();
        drop_gone(&mut self.person_nodes, &visible, io);
        for person in &percepts.people {
            let node = self.person_nodes.entry(person.id.index()).or_insert_with(|| {
                let mut node = Node::new(io, b'P');
                node.set(io, "id", Some(Value::symbol(person.description.key.clone())));
                node.set(io, "name", Some(Value::symbol(person.description.name.clone())));
                node
            });
            let place = Place { location: person.location, position: person.position };
            set_place(node, io, map, place, person.distance, person.bearing);
            let holding: Vec<Value> = person
                .holding
                .iter()
                .map(|object| Value::symbol(map.object(*object).description.key.clone()))
                .collect();
            node.set_all(io, "holding", &holding);
        }
        let ids: Vec<Value> =
            self.person_nodes.values().map(|node| Value::Identifier(node.id())).collect();
        self.people.set_all(io, "person", &ids);
    }

    fn update_settings(&mut self, io: &mut InputLink<'_>, strategies: Strategies) {
        let on_off = |on: bool| Some(Value::symbol(if on { "on" } else { "off" }));
        self.settings.set(io, "short-term", on_off(strategies.short_term));
        self.settings.set(io, "long-term", on_off(strategies.long_term));
        self.settings.set(io, "interaction", on_off(strategies.interaction));
        self.settings.set(io, "external", on_off(strategies.external));
    }

    /// Takes a reported request off the input link and puts the next one on.
    fn update_request(&mut self, io: &mut InputLink<'_>, state: &mut RobotState) {
        if let Some((number, _, _)) = &self.request
            && state.outcome(*number).is_some()
            && let Some((_, mut node, mut description)) = self.request.take()
        {
            description.clear(io);
            node.clear(io);
            self.input.set(io, "request", None);
        }
        if self.request.is_some() {
            return;
        }
        let Some((number, request)) = state.queued.pop_front() else {
            return;
        };
        let map = state.world.map();
        let mut node = Node::new(io, b'R');
        let mut description = Node::new(io, b'D');
        let Request::Find(target) = request;
        match target {
            Entity::Object(object) => {
                let object = &map.object(object).description;
                description.set(io, "kind", Some(Value::symbol("object")));
                description.set(io, "id", Some(Value::symbol(object.key.clone())));
                description.set(io, "category", Some(Value::symbol(object.category.clone())));
                description.set(io, "color", object.colour.clone().map(Value::Symbol));
                let properties: Vec<Value> =
                    object.predicates.iter().cloned().map(Value::Symbol).collect();
                description.set_all(io, "property", &properties);
            }
            Entity::Person(person) => {
                let person = &map.person(person).description;
                description.set(io, "kind", Some(Value::symbol("person")));
                description.set(io, "id", Some(Value::symbol(person.key.clone())));
                description.set(io, "name", Some(Value::symbol(person.name.clone())));
            }
        }
        node.set(io, "id", Some(Value::Int(number as i64)));
        node.set(io, "task", Some(Value::symbol("find")));
        node.set(io, "object", Some(Value::Identifier(description.id())));
        self.input.set(io, "request", Some(Value::Identifier(node.id())));
        self.request = Some((number, node, description));
    }
}

/// Takes the nodes of things no longer visible off the input link.
fn drop_gone(nodes: &mut BTreeMap<usize, Node>, visible: &[usize], io: &mut InputLink<'_>) {
    nodes.retain(|id, node| {
        let keep = visible.contains(id);
        if !keep {
            node.clear(io);
        }
        keep
    });
}

/// Where a seen thing is.
struct Place {
    location: tern_world::LocationId,
    position: tern_world::Point,
}

/// The fields every percept has: its location, position, distance and bearing.
fn set_place(
    node: &mut Node,
    io: &mut InputLink<'_>,
    map: &Map,
    place: Place,
    distance: f64,
    bearing: f64,
) {
    node.set(io, "location", Some(Value::symbol(map.location(place.location).key.clone())));
    node.set(io, "x", Some(Value::rounded(place.position.x, POSITION_STEP)));
    node.set(io, "y", Some(Value::rounded(place.position.y, POSITION_STEP)));
    node.set(io, "distance", Some(Value::rounded(distance, DISTANCE_STEP)));
    node.set(io, "bearing", Some(Value::rounded(bearing.to_degrees(), BEARING_STEP)));
}

/// The topological map the agent starts with; it never changes.
fn write_map(io: &mut InputLink<'_>, map: &Map) -> tern_compiler::symbols::Symbol {
    let mut root = Node::new(io, b'M');
    let topology = map.topology();
    let graph = topology.graph();
    let waypoint_name = |index: usize| format!("wp{index}");
    let mut locations = Vec::new();
    for location in map.locations() {
        let mut node = Node::new(io, b'L');
        let centre = location.centre();
        node.set(io, "id", Some(Value::symbol(location.key.clone())));
        node.set(io, "name", Some(Value::symbol(location.name.clone())));
        node.set(io, "kind", Some(Value::symbol(location.kind.to_string())));
        node.set(io, "x", Some(Value::rounded(centre.x, POSITION_STEP)));
        node.set(io, "y", Some(Value::rounded(centre.y, POSITION_STEP)));
        node.set(
            io,
            "centre",
            Some(Value::symbol(waypoint_name(topology.centre(location.id).index()))),
        );
        let neighbours: Vec<Value> = map
            .neighbours(location.id)
            .into_iter()
            .map(|other| Value::symbol(map.location(other).key.clone()))
            .collect();
        node.set_all(io, "connects", &neighbours);
        locations.push(Value::Identifier(node.id()));
    }
    root.set_all(io, "location", &locations);
    let mut waypoints = Vec::new();
    for index in graph.node_indices() {
        let waypoint = &graph[index];
        let mut node = Node::new(io, b'W');
        node.set(io, "id", Some(Value::symbol(waypoint_name(index.index()))));
        let kind = match waypoint.kind {
            WaypointKind::Centre(_) => "centre",
            WaypointKind::Door(_) => "door",
            WaypointKind::Junction(..) => "junction",
            WaypointKind::Lane(_) => "lane",
        };
        node.set(io, "kind", Some(Value::symbol(kind)));
        node.set(io, "x", Some(Value::rounded(waypoint.position.x, POSITION_STEP)));
        node.set(io, "y", Some(Value::rounded(waypoint.position.y, POSITION_STEP)));
        let on: Vec<Value> = waypoint
            .locations
            .iter()
            .map(|location| Value::symbol(map.location(*location).key.clone()))
            .collect();
        node.set_all(io, "location", &on);
        let mut neighbours: Vec<usize> = graph.neighbors(index).map(|n| n.index()).collect();
        neighbours.sort_unstable();
        let to: Vec<Value> =
            neighbours.into_iter().map(|n| Value::symbol(waypoint_name(n))).collect();
        node.set_all(io, "to", &to);
        waypoints.push(Value::Identifier(node.id()));
    }
    root.set_all(io, "waypoint", &waypoints);
    root.id()
}

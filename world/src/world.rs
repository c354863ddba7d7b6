//! The world: the building's moving parts (the robot, the objects, the people), simulated time
//! in fixed steps, the robot's actions, seeded dynamics and the metrics.
//!
//! Nothing here reads a clock or an unseeded generator: a world built from one map with one
//! seed, given the same calls, goes through the same states.

use std::collections::VecDeque;
use std::f64::consts::TAU;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::action::{
    Action, ActionId, ActionRecord, ActionStatus, Entity, FaceTarget, FailureReason,
};
use crate::error::WorldError;
use crate::geometry::{EPSILON, Point, Vector, heading_of, normalize_angle, show_point};
use crate::map::{LocationId, Map, ObjectId, PersonId, Settings};
use crate::metrics::Metrics;
use crate::perception::{
    Holder, ObjectPercept, Percepts, PersonPercept, Pose, RobotPercept, relative, sees,
};
use crate::scenario::{Listener, Scenario, normalize};

/// How far from the walls of a room `shuffle` places things: one metre keeps every place in
/// the default building's rooms within the camera's range of the room's centre.
pub const SHUFFLE_MARGIN: f64 = 1.0;

/// How far in front of the robot `put-down` places an object.
pub const PUT_DOWN_DISTANCE: f64 = 0.5;

/// The robot's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub position: Point,
    /// Radians in `(-PI, PI]`, counter-clockwise from east.
    pub heading: f64,
    /// The location the robot is in. On the boundary between two locations (in a doorway) it
    /// stays in the one it came from.
    pub location: LocationId,
    pub holding: Option<ObjectId>,
}

impl Robot {
    pub fn pose(&self) -> Pose {
        Pose { position: self.position, heading: self.heading }
    }
}

/// An object's state.
#[derive(Debug, Clone, PartialEq)]
struct ObjectState {
    /// Where the object lies; while it is held, where it was last put.
    position: Point,
    location: LocationId,
    holder: Option<Holder>,
}

/// A person's state.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonState {
    pub position: Point,
    pub location: LocationId,
}

/// Who takes part in a conversation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Party {
    Robot,
    Instructor,
    Person(PersonId),
}

impl From<Listener> for Party {
    fn from(listener: Listener) -> Party {
        match listener {
            Listener::Instructor => Party::Instructor,
            Listener::Person(person) => Party::Person(person),
        }
    }
}

/// One thing said.
#[derive(Debug, Clone, PartialEq)]
pub struct Utterance {
    pub step: u64,
    pub from: Party,
    pub to: Party,
    pub text: String,
}

/// A move made by [`World::shuffle`].
#[derive(Debug, Clone, PartialEq)]
pub struct Relocation {
    pub entity: Entity,
    pub from: LocationId,
    pub to: LocationId,
    pub position: Point,
}

/// One part of a motion: turning and driving are done in order, each at its own speed.
#[derive(Debug, Clone, Copy)]
enum Motion {
    /// Turn by this many radians more.
    Rotate(f64),
    /// Turn the short way to face this point (worked out when the turn begins).
    FacePoint(Point),
    /// Drive straight to this point.
    MoveTo(Point),
}

#[derive(Debug, Clone)]
struct Running {
    id: ActionId,
    /// `None` until the action's first step, when its motion is planned.
    motions: Option<VecDeque<Motion>>,
}

/// The simulated building with everything in it.
#[derive(Debug, Clone)]
pub struct World {
    map: Arc<Map>,
    settings: Settings,
    scenario: Arc<Scenario>,
    seed: u64,
    rng: ChaCha8Rng,
    step: u64,
    robot: Robot,
    objects: Vec<ObjectState>,
    people: Vec<PersonState>,
    visible: Vec<Entity>,
    running: Option<Running>,
    records: Vec<ActionRecord>,
    metrics: Metrics,
    trail: Vec<Vec<Point>>,
    dialogue: Vec<Utterance>,
    /// How often each question has been put to each listener (normalised question).
    asked: Vec<(Listener, String, usize)>,
}

impl World {
    /// The building as its map file sets it up, with the map's settings, no scenario, and the
    /// dynamics drawing from a generator seeded with `seed`.
    pub fn new(map: Arc<Map>, seed: u64) -> World {
        let start = *map.robot_start();
        let robot = Robot {
            position: start.position,
            heading: start.heading,
            location: start.location,
            holding: None,
        };
        let objects = map
            .objects()
            .iter()
            .map(|object| ObjectState {
                position: object.start,
                location: map.location_at(object.start).unwrap_or(start.location),
                holder: None,
            })
            .collect();
        let people = map
            .people()
            .iter()
            .map(|person| PersonState {
                position: person.start,
                location: map.location_at(person.start).unwrap_or(start.location),
            })
            .collect();
        let start_room = map.location(start.location).is_room().then_some(start.location);
        let mut world = World {
            settings: *map.settings(),
            map,
            scenario: Arc::new(Scenario::empty()),
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            step: 0,
            robot,
            objects,
            people,
            visible: Vec::new(),
            running: None,
            records: Vec::new(),
            metrics: Metrics::starting_in(start_room),
            trail: vec![vec![start.position]],
            dialogue: Vec::new(),
            asked: Vec::new(),
        };
        world.update_perception();
        world
    }

    /// The same world with people answering from `scenario`.
    pub fn with_scenario(mut self, scenario: Scenario) -> World {
        self.scenario = Arc::new(scenario);
        self
    }

    /// The same world with other senses and motors.
    pub fn with_settings(mut self, settings: Settings) -> Result<World, WorldError> {
        settings.check()?;
        self.settings = settings;
        self.update_perception();
        Ok(self)
    }

    pub fn map(&self) -> &Map {
        &self.map
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Steps taken since the world began.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated seconds since the world began.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.settings.step
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Who holds an object, if anyone does.
    pub fn object_holder(&self, id: ObjectId) -> Option<Holder> {
        self.objects[id.0].holder
    }

    pub fn person(&self, id: PersonId) -> &PersonState {
        &self.people[id.0]
    }

    /// Where an object is now (in the hands of its holder, if it has one).
    pub fn object_position(&self, id: ObjectId) -> Point {
        let object = &self.objects[id.0];
        match object.holder {
            None => object.position,
            Some(Holder::Robot) => self.robot.position,
            Some(Holder::Person(person)) => self.people[person.0].position,
        }
    }

    /// The location an object is in now.
    pub fn object_location(&self, id: ObjectId) -> LocationId {
        let object = &self.objects[id.0];
        match object.holder {
            None => object.location,
            Some(Holder::Robot) => self.robot.location,
            Some(Holder::Person(person)) => self.people[person.0].location,
        }
    }

    pub fn position_of(&self, entity: Entity) -> Point {
        match entity {
            Entity::Object(id) => self.object_position(id),
            Entity::Person(id) => self.people[id.0].position,
        }
    }

    pub fn location_of(&self, entity: Entity) -> LocationId {
        match entity {
            Entity::Object(id) => self.object_location(id),
            Entity::Person(id) => self.people[id.0].location,
        }
    }

    /// What is visible now: objects, then people, each in id order.
    pub fn visible(&self) -> &[Entity] {
        &self.visible
    }

    pub fn is_visible(&self, entity: Entity) -> bool {
        self.visible.contains(&entity)
    }

    /// The map-file id of an object or person.
    pub fn key(&self, entity: Entity) -> &str {
        match entity {
            Entity::Object(id) => &self.map.object(id).description.key,
            Entity::Person(id) => &self.map.person(id).description.key,
        }
    }

    /// A snapshot of what the robot perceives now.
    pub fn percepts(&self) -> Percepts {
        let pose = self.robot.pose();
        let mut objects = Vec::new();
        let mut people = Vec::new();
        for &entity in &self.visible {
            match entity {
                Entity::Object(id) => {
                    let position = self.object_position(id);
                    let (distance, bearing) = relative(pose, position);
                    objects.push(ObjectPercept {
                        id,
                        description: Arc::clone(&self.map.object(id).description),
                        position,
                        location: self.object_location(id),
                        distance,
                        bearing,
                        held_by: self.objects[id.0].holder,
                    });
                }
                Entity::Person(id) => {
                    let person = &self.people[id.0];
                    let (distance, bearing) = relative(pose, person.position);
                    let holding = self.held_by(Holder::Person(id));
                    people.push(PersonPercept {
                        id,
                        description: Arc::clone(&self.map.person(id).description),
                        position: person.position,
                        location: person.location,
                        distance,
                        bearing,
                        holding,
                    });
                }
            }
        }
        Percepts {
            step: self.step,
            time: self.time(),
            robot: RobotPercept {
                position: self.robot.position,
                heading: self.robot.heading,
                location: self.robot.location,
                holding: self.robot.holding,
            },
            objects,
            people,
        }
    }

    /// The objects a holder has, in id order.
    pub fn held_by(&self, holder: Holder) -> Vec<ObjectId> {
        (0..self.objects.len())
            .filter(|&index| self.objects[index].holder == Some(holder))
            .map(ObjectId)
            .collect()
    }

    /// Works out again what is visible from the robot's pose. [`World::step`] does this after
    /// every step.
    pub fn update_perception(&mut self) {
        let mut visible = std::mem::take(&mut self.visible);
        self.perceive_from(self.robot.pose(), &mut visible);
        self.visible = visible;
    }

    /// What a robot at `pose` would see of the objects and people where they are now, into
    /// `visible` (cleared first): objects, then people, each in id order. This is the whole of
    /// a perception update; the benchmark times it.
    pub fn perceive_from(&self, pose: Pose, visible: &mut Vec<Entity>) {
        let walls = self.map.walls();
        visible.clear();
        for index in 0..self.objects.len() {
            let id = ObjectId(index);
            if sees(&self.settings, walls, pose, self.object_position(id)) {
                visible.push(Entity::Object(id));
            }
        }
        for (index, person) in self.people.iter().enumerate() {
            if sees(&self.settings, walls, pose, person.position) {
                visible.push(Entity::Person(PersonId(index)));
            }
        }
    }

    /// Puts the robot somewhere without driving there (to set up an experiment or a test).
    /// Counts no distance, time or action.
    pub fn teleport(&mut self, position: Point, heading: f64) -> Result<(), WorldError> {
        if !heading.is_finite() {
            return Err(WorldError::BadHeading(heading));
        }
        let at = show_point(position);
        let location = self
            .map
            .locations()
            .iter()
            .find(|location| location.rect.contains(position))
            .map(|location| location.id)
            .ok_or(WorldError::OutsideLocations { at: at.clone() })?;
        if self.map.walls().distance_to(position) < crate::map::WALL_CLEARANCE {
            return Err(WorldError::InsideWall { at });
        }
        self.robot.position = position;
        self.robot.heading = normalize_angle(heading);
        self.robot.location = location;
        if self.map.location(location).is_room() {
            self.metrics.enter(location);
        }
        self.trail.push(vec![position]);
        self.update_perception();
        Ok(())
    }

    /// Starts an action. An action still running is interrupted first. The action makes its
    /// first progress on the next [`World::step`].
    pub fn start(&mut self, action: Action) -> ActionId {
        self.stop();
        let id = ActionId(self.records.len());
        self.records.push(ActionRecord {
            id,
            action,
            status: ActionStatus::Running,
            started: self.step,
            ended: None,
            // What is in view as the action starts counts as seen along the way.
            seen: self.visible.clone(),
            answer: None,
            distance: 0.0,
        });
        self.running = Some(Running { id, motions: None });
        self.metrics.actions += 1;
        id
    }

    /// Interrupts the running action, if there is one: it fails as `interrupted`, and the
    /// robot stops where it is.
    pub fn stop(&mut self) {
        if let Some(running) = self.running.take() {
            self.finish(running.id, ActionStatus::Failure(FailureReason::Interrupted));
        }
    }

    /// The action running now.
    pub fn current(&self) -> Option<ActionId> {
        self.running.as_ref().map(|running| running.id)
    }

    pub fn status(&self, id: ActionId) -> &ActionStatus {
        &self.records[id.0].status
    }

    pub fn record(&self, id: ActionId) -> &ActionRecord {
        &self.records[id.0]
    }

    /// Every action started, in order.
    pub fn records(&self) -> &[ActionRecord] {
        &self.records
    }

    /// Starts an action and steps until it ends, or for at most `max_steps` steps, after
    /// which it is interrupted.
    pub fn run(&mut self, action: Action, max_steps: u64) -> &ActionRecord {
        let id = self.start(action);
        for _ in 0..max_steps {
            if !self.status(id).is_running() {
                break;
            }
            self.step();
        }
        if self.status(id).is_running() {
            self.stop();
        }
        self.record(id)
    }

    /// Advances simulated time by one step: the running action makes progress, the robot's
    /// location is updated, and perception is worked out again.
    pub fn step(&mut self) {
        self.step += 1;
        self.metrics.steps += 1;
        self.metrics.time = self.metrics.steps as f64 * self.settings.step;
        let outcome = self.running.take().map(|running| self.advance(running));
        self.update_location();
        self.update_perception();
        if let Some(outcome) = outcome {
            let id = match &outcome {
                Ok(running) => running.id,
                Err((id, _)) => *id,
            };
            let seen = &mut self.records[id.0].seen;
            for &entity in &self.visible {
                if !seen.contains(&entity) {
                    seen.push(entity);
                }
            }
            match outcome {
                Ok(running) => self.running = Some(running),
                Err((id, status)) => self.finish(id, status),
            }
        }
    }

    fn finish(&mut self, id: ActionId, status: ActionStatus) {
        let record = &mut self.records[id.0];
        record.status = status;
        record.ended = Some(self.step);
    }

    /// One step of the running action: `Ok` while it goes on, `Err` with how it ended.
    fn advance(&mut self, mut running: Running) -> Result<Running, (ActionId, ActionStatus)> {
        let id = running.id;
        let done = |result: Result<(), FailureReason>| {
            Err((id, result.map_or_else(ActionStatus::Failure, |()| ActionStatus::Success)))
        };
        if running.motions.is_none() {
            let action = self.records[id.0].action.clone();
            match self.begin(id, &action) {
                Ok(Some(motions)) => running.motions = Some(motions),
                Ok(None) => return done(Ok(())),
                Err(reason) => return done(Err(reason)),
            }
        }
        let Some(motions) = running.motions.as_mut() else {
            return done(Ok(()));
        };
        let start = self.robot.position;
        let distance = self.drive(motions);
        self.records[id.0].distance += distance;
        self.metrics.distance += distance;
        if (self.robot.position - start).norm() > 0.0 {
            match self.trail.last_mut() {
                Some(piece) => piece.push(self.robot.position),
                None => self.trail.push(vec![start, self.robot.position]),
            }
        }
        if motions.is_empty() { done(Ok(())) } else { Ok(running) }
    }

    /// The motions of a drive along the shortest route to a waypoint: turn towards each
    /// waypoint of the route, then drive to it. `name` names the goal when there is no route.
    fn drive_to(
        &self,
        goal: crate::topology::NodeIndex,
        name: impl FnOnce() -> String,
    ) -> Result<VecDeque<Motion>, FailureReason> {
        let route = self
            .map
            .topology()
            .route_to_waypoint(self.robot.position, self.robot.location, goal)
            .ok_or_else(|| FailureReason::NoRoute { location: name() })?;
        Ok(route
            .points
            .iter()
            .flat_map(|&point| [Motion::FacePoint(point), Motion::MoveTo(point)])
            .collect())
    }

    /// The first step of an action: either its motion (for driving and turning) or its whole
    /// effect (`Ok(None)`).
    fn begin(
        &mut self,
        id: ActionId,
        action: &Action,
    ) -> Result<Option<VecDeque<Motion>>, FailureReason> {
        let motions = match action {
            Action::DriveTo(target) => {
                let centre = self.map.topology().centre(*target);
                self.drive_to(centre, || self.map.location(*target).key.clone())?
            }
            Action::GoToWaypoint(goal) => {
                self.drive_to(*goal, || format!("waypoint {}", goal.index()))?
            }
            Action::Turn(angle) => {
                if !angle.is_finite() {
                    return Err(FailureReason::BadArgument(
                        "the angle is not a finite number".into(),
                    ));
                }
                VecDeque::from([Motion::Rotate(*angle)])
            }
            Action::Face(FaceTarget::Heading(heading)) => {
                if !heading.is_finite() {
                    return Err(FailureReason::BadArgument(
                        "the heading is not a finite number".into(),
                    ));
                }
                VecDeque::from([Motion::Rotate(normalize_angle(heading - self.robot.heading))])
            }
            Action::Face(FaceTarget::Position(point)) => {
                if !(point.x.is_finite() && point.y.is_finite()) {
                    return Err(FailureReason::BadArgument("the position is not finite".into()));
                }
                VecDeque::from([Motion::FacePoint(*point)])
            }
            Action::Scan => VecDeque::from([Motion::Rotate(TAU)]),
            Action::PickUp(object) => return self.pick_up(*object).map(|()| None),
            Action::PutDown => return self.put_down().map(|()| None),
            Action::Give { object, person } => return self.give(*object, *person).map(|()| None),
            Action::Say { to, text } => return self.say(*to, text).map(|()| None),
            Action::Ask { to, question } => return self.ask(id, *to, question).map(|()| None),
        };
        Ok(Some(motions))
    }

    /// Turns and drives through the motions for one step's worth of time; returns the metres
    /// driven.
    fn drive(&mut self, motions: &mut VecDeque<Motion>) -> f64 {
        let mut budget = self.settings.step;
        let mut driven = 0.0;
        while budget > EPSILON * self.settings.step {
            let Some(motion) = motions.front_mut() else {
                break;
            };
            match *motion {
                Motion::FacePoint(point) => {
                    let offset = point - self.robot.position;
                    *motion = if offset.norm() < EPSILON {
                        Motion::Rotate(0.0)
                    } else {
                        Motion::Rotate(normalize_angle(heading_of(offset) - self.robot.heading))
                    };
                }
                Motion::Rotate(remaining) => {
                    let most = self.settings.turn_rate * budget;
                    // The tolerance keeps rounding from adding a step to an exact turn.
                    if remaining.abs() <= most + 1e-9 {
                        self.robot.heading = normalize_angle(self.robot.heading + remaining);
                        budget = (budget - remaining.abs() / self.settings.turn_rate).max(0.0);
                        motions.pop_front();
                    } else {
                        let turned = most.copysign(remaining);
                        self.robot.heading = normalize_angle(self.robot.heading + turned);
                        *motion = Motion::Rotate(remaining - turned);
                        budget = 0.0;
                    }
                }
                Motion::MoveTo(point) => {
                    let offset = point - self.robot.position;
                    let distance = offset.norm();
                    let most = self.settings.speed * budget;
                    if distance <= most + 1e-9 {
                        self.robot.position = point;
                        budget = (budget - distance / self.settings.speed).max(0.0);
                        driven += distance;
                        motions.pop_front();
                    } else {
                        self.robot.position += offset * (most / distance);
                        driven += most;
                        budget = 0.0;
                    }
                    self.update_location();
                }
            }
        }
        driven
    }

    /// Keeps the robot's location while it is on that location's floor (so a doorway belongs
    /// to the side the robot came from), and counts the rooms it enters.
    fn update_location(&mut self) {
        let current = self.map.location(self.robot.location);
        if !current.rect.contains(self.robot.position)
            && let Some(location) = self.map.location_at(self.robot.position)
        {
            self.robot.location = location;
        }
        if self.map.location(self.robot.location).is_room() {
            self.metrics.enter(self.robot.location);
        }
    }

    fn object_name(&self, object: ObjectId) -> String {
        self.map.object(object).description.key.clone()
    }

    fn listener_name(&self, listener: Listener) -> String {
        match listener {
            Listener::Instructor => "the instructor".to_string(),
            Listener::Person(person) => self.map.person(person).description.key.clone(),
        }
    }

    fn require_visible(&self, entity: Entity) -> Result<(), FailureReason> {
        if self.is_visible(entity) {
            Ok(())
        } else {
            Err(FailureReason::NotVisible { entity, what: self.key(entity).to_string() })
        }
    }

    fn pick_up(&mut self, object: ObjectId) -> Result<(), FailureReason> {
        if let Some(holding) = self.robot.holding {
            return Err(FailureReason::HandsFull { holding: self.object_name(holding) });
        }
        self.require_visible(Entity::Object(object))?;
        if let Some(Holder::Person(person)) = self.objects[object.0].holder {
            return Err(FailureReason::HeldBy {
                what: self.object_name(object),
                who: self.map.person(person).description.key.clone(),
            });
        }
        let distance = (self.object_position(object) - self.robot.position).norm();
        if distance > self.settings.reach {
            return Err(FailureReason::OutOfReach {
                object,
                what: self.object_name(object),
                distance,
            });
        }
        self.objects[object.0].holder = Some(Holder::Robot);
        self.robot.holding = Some(object);
        Ok(())
    }

    fn put_down(&mut self) -> Result<(), FailureReason> {
        let Some(object) = self.robot.holding else {
            return Err(FailureReason::NotHolding { what: "anything".into() });
        };
        let ahead = self.robot.position
            + Vector::new(self.robot.heading.cos(), self.robot.heading.sin()) * PUT_DOWN_DISTANCE;
        let room = self.map.location(self.robot.location).rect;
        let clear = room.shrunk(crate::map::WALL_CLEARANCE).contains(ahead)
            && self.map.walls().distance_to(ahead) >= crate::map::WALL_CLEARANCE;
        let position = if clear { ahead } else { self.robot.position };
        let state = &mut self.objects[object.0];
        state.position = position;
        state.location = self.robot.location;
        state.holder = None;
        self.robot.holding = None;
        Ok(())
    }

    fn give(&mut self, object: ObjectId, person: PersonId) -> Result<(), FailureReason> {
        if self.robot.holding != Some(object) {
            return Err(FailureReason::NotHolding { what: self.object_name(object) });
        }
        self.require_visible(Entity::Person(person))?;
        self.objects[object.0].holder = Some(Holder::Person(person));
        self.robot.holding = None;
        Ok(())
    }

    fn say(&mut self, to: Listener, text: &str) -> Result<(), FailureReason> {
        if let Listener::Person(person) = to {
            self.require_visible(Entity::Person(person))?;
        }
        if text.trim().is_empty() {
            return Err(FailureReason::NothingToSay);
        }
        self.dialogue.push(Utterance {
            step: self.step,
            from: Party::Robot,
            to: to.into(),
            text: text.trim().to_string(),
        });
        Ok(())
    }

    fn ask(&mut self, id: ActionId, to: Listener, question: &str) -> Result<(), FailureReason> {
        self.say(to, question)?;
        let key = normalize(question);
        let times = match self.asked.iter_mut().find(|(who, asked, _)| *who == to && *asked == key)
        {
            Some((_, _, times)) => {
                *times += 1;
                *times - 1
            }
            None => {
                self.asked.push((to, key, 1));
                0
            }
        };
        let Some(answer) = self.scenario.answer(to, question, times).map(str::to_string) else {
            return Err(FailureReason::NoAnswer {
                who: self.listener_name(to),
                question: question.trim().to_string(),
            });
        };
        self.dialogue.push(Utterance {
            step: self.step,
            from: to.into(),
            to: Party::Robot,
            text: answer.clone(),
        });
        self.records[id.0].answer = Some(answer);
        Ok(())
    }

    /// Records something said outside the world's actions: the instructor typing to the
    /// robot in a chat, or the robot's question to an instructor who answers in person
    /// rather than from the scenario. Returns the utterance's number in the dialogue (from 1).
    pub fn record_utterance(&mut self, from: Party, to: Party, text: &str) -> usize {
        self.dialogue.push(Utterance { step: self.step, from, to, text: text.trim().to_string() });
        self.dialogue.len()
    }

    /// What has been said, in order.
    pub fn dialogue(&self) -> &[Utterance] {
        &self.dialogue
    }

    /// The path the robot drove: the positions it has been at, in order, in one piece from
    /// each place it was put down (its start, and each teleport).
    pub fn trail(&self) -> &[Vec<Point>] {
        &self.trail
    }

    /// Starts a new request (a find-object task in the experiments): the metrics start again
    /// from zero, with the robot's present room counted.
    pub fn begin_request(&mut self) {
        let location = self.robot.location;
        self.metrics =
            Metrics::starting_in(self.map.location(location).is_room().then_some(location));
    }

    /// The metrics since the world began or the last [`World::begin_request`].
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Moves each object and person not held by anyone, with probability `p`, to a random
    /// place in a random other room (an object held goes where its holder goes).
    ///
    /// The generator is drawn the same number of times whatever happens (four numbers per
    /// object, then four per person, in id order: whether it moves, which room, x, y), so two
    /// runs with one seed move things the same way even when their robots act differently.
    pub fn shuffle(&mut self, p: f64) -> Result<Vec<Relocation>, WorldError> {
        if !(0.0..=1.0).contains(&p) {
            return Err(WorldError::BadProbability(p));
        }
        let rooms: Vec<LocationId> = self.map.rooms().map(|room| room.id).collect();
        let entities: Vec<Entity> = (0..self.objects.len())
            .map(|index| Entity::Object(ObjectId(index)))
            .chain((0..self.people.len()).map(|index| Entity::Person(PersonId(index))))
            .collect();
        let mut moves = Vec::new();
        for entity in entities {
            let draws: [f64; 4] =
                [self.rng.random(), self.rng.random(), self.rng.random(), self.rng.random()];
            let held = matches!(entity, Entity::Object(id) if self.objects[id.0].holder.is_some());
            if held || draws[0] >= p || rooms.is_empty() {
                continue;
            }
            let from = self.location_of(entity);
            let choices: Vec<LocationId> = if rooms.len() > 1 {
                rooms.iter().copied().filter(|&room| room != from).collect()
            } else {
                rooms.clone()
            };
            let to = choices[((draws[1] * choices.len() as f64) as usize).min(choices.len() - 1)];
            let area = self.map.location(to).rect.shrunk(SHUFFLE_MARGIN);
            let position = Point::new(
                area.min.x + draws[2] * area.width(),
                area.min.y + draws[3] * area.depth(),
            );
            match entity {
                Entity::Object(id) => {
                    self.objects[id.0].position = position;
                    self.objects[id.0].location = to;
                }
                Entity::Person(id) => {
                    self.people[id.0].position = position;
                    self.people[id.0].location = to;
                }
            }
            moves.push(Relocation { entity, from, to, position });
        }
        self.update_perception();
        Ok(moves)
    }
}

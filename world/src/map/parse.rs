//! Reading a map file: TOML into entries (each with its span, so every problem names its line),
//! then checks, then the derived parts of a map: junctions, walls, the topological map.
//!
//! Checks go on after a problem wherever the rest still makes sense, so one run reports every
//! problem in the file.

use std::sync::Arc;

use parry2d_f64::shape::Segment;
use serde::Deserialize;
use toml::Spanned;

use super::{
    Door, DoorId, Junction, Location, LocationId, LocationKind, Map, ObjectDescription, ObjectId,
    ObjectInfo, PersonDescription, PersonId, PersonInfo, RobotStart, Settings,
};
use crate::error::{LineIndex, MapError, MapErrors};
use crate::geometry::{EPSILON, Edge, Point, Rect, Walls, show_number, show_point};
use crate::topology::Topology;

/// A thing closer than this to a wall is inside it.
pub const WALL_CLEARANCE: f64 = 0.2;

/// The longest side a building's floor may have: it keeps the text view and the pictures of
/// a map to a size a terminal and an image viewer can take.
pub const MAX_FLOOR_SIDE: f64 = 500.0;

/// A door's width when the file does not give one.
pub const DEFAULT_DOOR_WIDTH: f64 = 2.0;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    building: Spanned<BuildingEntry>,
    settings: Option<Spanned<SettingsEntry>>,
    robot: Spanned<RobotEntry>,
    #[serde(default)]
    room: Vec<Spanned<LocationEntry>>,
    #[serde(default)]
    hallway: Vec<Spanned<LocationEntry>>,
    #[serde(default)]
    door: Vec<Spanned<DoorEntry>>,
    #[serde(default)]
    object: Vec<Spanned<ObjectEntry>>,
    #[serde(default)]
    person: Vec<Spanned<PersonEntry>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BuildingEntry {
    name: String,
    #[serde(deserialize_with = "pair")]
    size: [f64; 2],
}

/// Angles in degrees, the rest in metres and seconds.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SettingsEntry {
    range: Option<Spanned<f64>>,
    field_of_view: Option<Spanned<f64>>,
    near: Option<Spanned<f64>>,
    step: Option<Spanned<f64>>,
    speed: Option<Spanned<f64>>,
    turn_rate: Option<Spanned<f64>>,
    reach: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotEntry {
    #[serde(deserialize_with = "spanned_pair")]
    at: Spanned<[f64; 2]>,
    /// Degrees counter-clockwise from east.
    heading: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LocationEntry {
    id: String,
    name: String,
    #[serde(deserialize_with = "spanned_pair")]
    centre: Spanned<[f64; 2]>,
    #[serde(deserialize_with = "spanned_pair")]
    size: Spanned<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DoorEntry {
    #[serde(deserialize_with = "spanned_pair")]
    at: Spanned<[f64; 2]>,
    width: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectEntry {
    id: String,
    category: String,
    colour: Option<String>,
    #[serde(default)]
    predicates: Vec<String>,
    #[serde(deserialize_with = "spanned_pair")]
    at: Spanned<[f64; 2]>,
    storage: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PersonEntry {
    id: String,
    name: String,
    #[serde(deserialize_with = "spanned_pair")]
    at: Spanned<[f64; 2]>,
    office: Option<String>,
}

/// Two numbers, `[x, y]` or `[width, depth]`. Serde reads a fixed array from the front of a
/// longer one and drops the rest; a map that says `size = [22, 10, 3]` means something else,
/// so any other length is refused.
fn pair<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    match Vec::<f64>::deserialize(deserializer)?.as_slice() {
        &[first, second] => Ok([first, second]),
        numbers => Err(serde::de::Error::invalid_length(numbers.len(), &"two numbers")),
    }
}

/// A [`pair`] with its span.
fn spanned_pair<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<Spanned<[f64; 2]>, D::Error> {
    let numbers = Spanned::<Vec<f64>>::deserialize(deserializer)?;
    let span = numbers.span();
    match numbers.into_inner().as_slice() {
        &[first, second] => Ok(Spanned::new(span, [first, second])),
        numbers => Err(serde::de::Error::invalid_length(numbers.len(), &"two numbers")),
    }
}

pub(super) fn parse(source: &str) -> Result<Map, MapErrors> {
    let lines = LineIndex::new(source);
    let file: MapFile = toml::from_str(source).map_err(|error| {
        let line = error.span().map_or(1, |span| lines.line(span.start));
        MapErrors(vec![MapError::Syntax { line, message: error.message().trim().to_string() }])
    })?;
    let mut checker = Checker { lines, errors: Vec::new() };
    let map = checker.build(file);
    if checker.errors.is_empty() {
        Ok(map)
    } else {
        let mut errors = checker.errors;
        errors.sort_by_key(MapError::line);
        Err(MapErrors(errors))
    }
}

struct Checker {
    lines: LineIndex,
    errors: Vec<MapError>,
}

impl Checker {
    fn line<T>(&self, entry: &Spanned<T>) -> usize {
        self.lines.line(entry.span().start)
    }

    fn bad_value(&mut self, line: usize, message: String) {
        self.errors.push(MapError::BadValue { line, message });
    }

    /// A point from the file, or `None` (with an error) when a coordinate is not finite.
    fn point(&mut self, line: usize, what: &str, [x, y]: [f64; 2]) -> Option<Point> {
        if x.is_finite() && y.is_finite() {
            Some(Point::new(x, y))
        } else {
            self.bad_value(line, format!("{what} has a coordinate that is not a finite number"));
            None
        }
    }

    fn build(&mut self, file: MapFile) -> Map {
        let building_line = self.line(&file.building);
        let building = file.building.into_inner();
        let [width, depth] = building.size;
        let fits = |side: f64| side.is_finite() && side > 0.0 && side <= MAX_FLOOR_SIDE;
        let floor = if fits(width) && fits(depth) {
            Rect { min: Point::origin(), max: Point::new(width, depth) }
        } else {
            self.bad_value(
                building_line,
                format!(
                    "the building's size must be two positive numbers of at most {} m, not {} x {}",
                    show_number(MAX_FLOOR_SIDE),
                    show_number(width),
                    show_number(depth)
                ),
            );
            let clamp = |side: f64| if fits(side) { side } else { MAX_FLOOR_SIDE };
            Rect { min: Point::origin(), max: Point::new(clamp(width), clamp(depth)) }
        };
        let settings = match file.settings {
            Some(entry) => self.settings(entry),
            None => Settings::default(),
        };
        let locations = self.locations(floor, file.room, file.hallway);
        let junctions = junctions(&locations);
        let doors = self.doors(&locations, file.door);
        let walls = Walls::new(build_walls(&locations, &doors, &junctions));
        let objects = self.objects(&locations, &walls, file.object);
        let people = self.people(&locations, &walls, &objects, file.person);
        let topology = Topology::build(&locations, &doors, &junctions);
        let robot = self.robot(&locations, &walls, file.robot);
        // Whether every location can be reached is asked of a map that is otherwise sound: a
        // door in the wrong place shuts off rooms, and that is the problem to report.
        if let (Some(robot), true) = (&robot, self.errors.is_empty()) {
            for location in &locations {
                // A location off the floor has been reported already; it cannot be reached.
                let on_floor = floor.encloses(&location.rect);
                if on_floor && !topology.connects(robot.location, location.id) {
                    self.errors.push(MapError::Unreachable {
                        line: location.line,
                        id: location.key.clone(),
                        name: location.name.clone(),
                        start: locations[robot.location.0].key.clone(),
                    });
                }
            }
        }
        let robot = robot.unwrap_or(RobotStart {
            position: Point::origin(),
            heading: 0.0,
            location: LocationId(0),
        });
        Map {
            name: building.name,
            floor,
            settings,
            robot,
            locations,
            doors,
            junctions,
            walls,
            objects,
            people,
            topology,
        }
    }

    fn settings(&mut self, entry: Spanned<SettingsEntry>) -> Settings {
        let line = self.line(&entry);
        let entry = entry.into_inner();
        let mut settings = Settings::default();
        let set =
            |checker: &mut Checker, name: &str, value: Option<Spanned<f64>>, field: &mut f64| {
                if let Some(value) = value {
                    let line = checker.line(&value);
                    let value = value.into_inner();
                    if value.is_finite() && value > 0.0 {
                        *field = value;
                    } else {
                        checker
                            .bad_value(line, format!("setting `{name}` must be a positive number"));
                    }
                }
            };
        set(self, "range", entry.range, &mut settings.range);
        set(self, "near", entry.near, &mut settings.near);
        set(self, "step", entry.step, &mut settings.step);
        set(self, "speed", entry.speed, &mut settings.speed);
        set(self, "reach", entry.reach, &mut settings.reach);
        let mut degrees = settings.field_of_view.to_degrees();
        let field_line = entry.field_of_view.as_ref().map_or(line, |value| self.line(value));
        set(self, "field_of_view", entry.field_of_view, &mut degrees);
        if degrees > 360.0 {
            self.bad_value(
                field_line,
                "setting `field_of_view` must be at most 360 degrees".into(),
            );
        } else {
            settings.field_of_view = degrees.to_radians();
        }
        let mut turn_rate = settings.turn_rate.to_degrees();
        set(self, "turn_rate", entry.turn_rate, &mut turn_rate);
        settings.turn_rate = turn_rate.to_radians();
        settings
    }

    fn locations(
        &mut self,
        floor: Rect,
        rooms: Vec<Spanned<LocationEntry>>,
        hallways: Vec<Spanned<LocationEntry>>,
    ) -> Vec<Location> {
        let entries = rooms
            .into_iter()
            .map(|entry| (LocationKind::Room, entry))
            .chain(hallways.into_iter().map(|entry| (LocationKind::Hallway, entry)));
        let mut locations: Vec<Location> = Vec::new();
        for (kind, entry) in entries {
            let line = self.line(&entry);
            let entry = entry.into_inner();
            let key = entry.id.trim().to_string();
            let name = entry.name.trim().to_string();
            if key.is_empty() || name.is_empty() {
                self.bad_value(line, format!("a {kind} needs a non-empty id and name"));
            }
            for other in &locations {
                for (what, mine, theirs) in [
                    ("location id", &key, &other.key),
                    ("location name", &name, &other.name),
                    ("location id", &key, &other.name),
                    ("location name", &name, &other.key),
                ] {
                    if !mine.is_empty() && mine.eq_ignore_ascii_case(theirs) {
                        self.errors.push(MapError::DuplicateId {
                            line,
                            what,
                            id: mine.clone(),
                            first_line: other.line,
                        });
                    }
                }
            }
            let what = format!("{kind} {key}");
            let centre_line = self.line(&entry.centre);
            let centre = self.point(centre_line, &what, entry.centre.into_inner());
            let size_line = self.line(&entry.size);
            let [width, depth] = entry.size.into_inner();
            let size_ok = width.is_finite() && depth.is_finite() && width > 0.0 && depth > 0.0;
            if !size_ok {
                self.bad_value(
                    size_line,
                    format!(
                        "{what} has size {} x {}; both must be positive numbers",
                        show_number(width),
                        show_number(depth)
                    ),
                );
            }
            let (Some(centre), true) = (centre, size_ok) else {
                // Keep the id so later entries can still name it, on a harmless tiny floor.
                locations.push(Location {
                    id: LocationId(locations.len()),
                    key,
                    name,
                    kind,
                    rect: Rect::from_centre(Point::new(-1e6, -1e6), EPSILON, EPSILON),
                    line,
                });
                continue;
            };
            let rect = Rect::from_centre(centre, width, depth);
            if !floor.encloses(&rect) {
                self.errors.push(MapError::OutsideFloor {
                    line,
                    id: key.clone(),
                    width: show_number(floor.width()),
                    depth: show_number(floor.depth()),
                });
            }
            for other in &locations {
                if rect.overlaps(&other.rect) {
                    self.errors.push(MapError::Overlap {
                        line,
                        id: key.clone(),
                        other: other.key.clone(),
                        other_line: other.line,
                    });
                }
            }
            locations.push(Location {
                id: LocationId(locations.len()),
                key,
                name,
                kind,
                rect,
                line,
            });
        }
        locations
    }

    fn doors(&mut self, locations: &[Location], entries: Vec<Spanned<DoorEntry>>) -> Vec<Door> {
        let mut doors: Vec<Door> = Vec::new();
        for entry in entries {
            let line = self.line(&entry);
            let entry = entry.into_inner();
            let Some(position) = self.point(line, "a door", *entry.at.get_ref()) else {
                continue;
            };
            let at = show_point(position);
            let width_line = entry.width.as_ref().map_or(line, |width| self.line(width));
            let width = entry.width.map_or(DEFAULT_DOOR_WIDTH, Spanned::into_inner);
            if !(width.is_finite() && width > 0.0) {
                self.bad_value(width_line, format!("door at {at} must have a positive width"));
                continue;
            }
            let touching: Vec<&Location> = locations
                .iter()
                .filter(|location| {
                    location.rect.edges().iter().any(|edge| edge.position_of(position).is_some())
                })
                .collect();
            let (first, second) = match touching.as_slice() {
                [first, second] => (*first, *second),
                [] | [_] => {
                    self.errors.push(MapError::DoorNotOnWall { line, at });
                    continue;
                }
                more => {
                    let names: Vec<&str> = more.iter().map(|l| l.key.as_str()).collect();
                    self.errors.push(MapError::DoorAmbiguous {
                        line,
                        at,
                        locations: names.join(", "),
                    });
                    continue;
                }
            };
            let Some(wall) = first
                .rect
                .shared_edge(&second.rect)
                .filter(|wall| wall.position_of(position).is_some())
            else {
                self.errors.push(MapError::DoorNotOnWall { line, at });
                continue;
            };
            let along = wall.position_of(position).unwrap_or(wall.from);
            let gap = Edge { from: along - width / 2.0, to: along + width / 2.0, ..wall };
            if gap.from < wall.from - EPSILON || gap.to > wall.to + EPSILON {
                self.errors.push(MapError::DoorTooWide {
                    line,
                    at,
                    width: show_number(width),
                    first: first.key.clone(),
                    second: second.key.clone(),
                    wall: show_number(wall.length()),
                });
                continue;
            }
            if let Some(other) = doors.iter().find(|other| edges_overlap(&other.gap, &gap)) {
                self.errors.push(MapError::DoorsOverlap {
                    line,
                    at,
                    other_at: show_point(other.position),
                    other_line: other.line,
                });
                continue;
            }
            doors.push(Door {
                id: DoorId(doors.len()),
                position,
                width,
                gap,
                between: [first.id, second.id],
                line,
            });
        }
        doors
    }

    /// Where a thing stands: its location, or `None` with an error when it stands in a wall
    /// or outside every location.
    fn placement(
        &mut self,
        line: usize,
        what: &str,
        at: [f64; 2],
        locations: &[Location],
        walls: &Walls,
    ) -> Option<(Point, LocationId)> {
        let position = self.point(line, what, at)?;
        let Some(location) = locations.iter().find(|l| l.rect.contains(position)) else {
            self.errors.push(MapError::OutsideLocations {
                line,
                what: what.to_string(),
                at: show_point(position),
            });
            return None;
        };
        if walls.distance_to(position) < WALL_CLEARANCE {
            self.errors.push(MapError::InsideWall {
                line,
                what: what.to_string(),
                at: show_point(position),
                clearance: show_number(WALL_CLEARANCE),
            });
            return None;
        }
        Some((position, location.id))
    }

    fn named_location(
        &mut self,
        line: usize,
        what: &str,
        name: Option<String>,
        locations: &[Location],
    ) -> Option<LocationId> {
        let name = name?;
        let found = locations.iter().find(|location| {
            location.key.eq_ignore_ascii_case(name.trim())
                || location.name.eq_ignore_ascii_case(name.trim())
        });
        if found.is_none() {
            self.errors.push(MapError::UnknownLocation { line, what: what.to_string(), name });
        }
        found.map(|location| location.id)
    }

    fn objects(
        &mut self,
        locations: &[Location],
        walls: &Walls,
        entries: Vec<Spanned<ObjectEntry>>,
    ) -> Vec<ObjectInfo> {
        let mut objects: Vec<ObjectInfo> = Vec::new();
        for entry in entries {
            let line = self.line(&entry);
            let entry = entry.into_inner();
            let key = entry.id.trim().to_string();
            let category = entry.category.trim().to_string();
            if key.is_empty() || category.is_empty() {
                self.bad_value(line, "an object needs a non-empty id and category".into());
            }
            if let Some(other) =
                objects.iter().find(|o| o.description.key.eq_ignore_ascii_case(&key))
            {
                self.errors.push(MapError::DuplicateId {
                    line,
                    what: "id",
                    id: key.clone(),
                    first_line: other.line,
                });
            }
            let what = format!("object {key}");
            let at_line = self.line(&entry.at);
            let at = entry.at.into_inner();
            let placed = self.placement(at_line, &what, at, locations, walls);
            let storage = self.named_location(line, &what, entry.storage, locations);
            let start = placed.map_or(Point::new(at[0], at[1]), |(p, _)| p);
            let description = ObjectDescription {
                key,
                category,
                colour: entry.colour.map(|c| c.trim().to_string()).filter(|c| !c.is_empty()),
                predicates: entry.predicates.into_iter().map(|p| p.trim().to_string()).collect(),
            };
            objects.push(ObjectInfo {
                id: ObjectId(objects.len()),
                description: Arc::new(description),
                start,
                storage,
                line,
            });
        }
        objects
    }

    fn people(
        &mut self,
        locations: &[Location],
        walls: &Walls,
        objects: &[ObjectInfo],
        entries: Vec<Spanned<PersonEntry>>,
    ) -> Vec<PersonInfo> {
        let mut people: Vec<PersonInfo> = Vec::new();
        for entry in entries {
            let line = self.line(&entry);
            let entry = entry.into_inner();
            let key = entry.id.trim().to_string();
            let name = entry.name.trim().to_string();
            if key.is_empty() || name.is_empty() {
                self.bad_value(line, "a person needs a non-empty id and name".into());
            }
            let first_line = objects
                .iter()
                .find(|o| o.description.key.eq_ignore_ascii_case(&key))
                .map(|o| o.line)
                .or_else(|| {
                    people
                        .iter()
                        .find(|p| p.description.key.eq_ignore_ascii_case(&key))
                        .map(|p| p.line)
                });
            if let Some(first_line) = first_line {
                self.errors.push(MapError::DuplicateId {
                    line,
                    what: "id",
                    id: key.clone(),
                    first_line,
                });
            }
            let what = format!("person {key}");
            let at_line = self.line(&entry.at);
            let at = entry.at.into_inner();
            let placed = self.placement(at_line, &what, at, locations, walls);
            let office = self.named_location(line, &what, entry.office, locations);
            let start = placed.map_or(Point::new(at[0], at[1]), |(p, _)| p);
            people.push(PersonInfo {
                id: PersonId(people.len()),
                description: Arc::new(PersonDescription { key, name }),
                start,
                office,
                line,
            });
        }
        people
    }

    fn robot(
        &mut self,
        locations: &[Location],
        walls: &Walls,
        entry: Spanned<RobotEntry>,
    ) -> Option<RobotStart> {
        let line = self.line(&entry);
        let entry = entry.into_inner();
        let at_line = self.line(&entry.at);
        let placed = self.placement(at_line, "the robot", entry.at.into_inner(), locations, walls);
        let heading_line = entry.heading.as_ref().map_or(line, |heading| self.line(heading));
        let heading = entry.heading.map_or(0.0, Spanned::into_inner);
        if !heading.is_finite() {
            self.bad_value(heading_line, "the robot's heading must be a finite number".into());
            return None;
        }
        let (position, location) = placed?;
        Some(RobotStart {
            position,
            heading: crate::geometry::normalize_angle(heading.to_radians()),
            location,
        })
    }
}

fn edges_overlap(a: &Edge, b: &Edge) -> bool {
    a.axis == b.axis
        && (a.at - b.at).abs() < EPSILON
        && a.to.min(b.to) - a.from.max(b.from) > EPSILON
}

/// Every pair of hallways that touch along an edge: the edge is open floor.
fn junctions(locations: &[Location]) -> Vec<Junction> {
    let hallways: Vec<&Location> =
        locations.iter().filter(|l| l.kind == LocationKind::Hallway).collect();
    let mut junctions = Vec::new();
    for (index, a) in hallways.iter().enumerate() {
        for b in &hallways[index + 1..] {
            if let Some(opening) = a.rect.shared_edge(&b.rect) {
                junctions.push(Junction { opening, between: [a.id, b.id] });
            }
        }
    }
    junctions
}

/// The walls: every edge of every location, merged line by line, less the door gaps and the
/// junctions between hallways. Sorted by line, so the same map gives the same walls.
fn build_walls(locations: &[Location], doors: &[Door], junctions: &[Junction]) -> Vec<Segment> {
    let mut edges: Vec<Edge> =
        locations.iter().flat_map(|location| location.rect.edges()).collect();
    edges.sort_by(|a, b| {
        a.axis.cmp(&b.axis).then(a.at.total_cmp(&b.at)).then(a.from.total_cmp(&b.from))
    });
    let openings: Vec<Edge> = doors
        .iter()
        .map(|door| door.gap)
        .chain(junctions.iter().map(|junction| junction.opening))
        .collect();
    let same_line = |a: &Edge, b: &Edge| a.axis == b.axis && (a.at - b.at).abs() < EPSILON;
    // Stretches of wall on one line, merged where they touch or overlap.
    let mut merged: Vec<Edge> = Vec::new();
    for edge in edges {
        match merged.last_mut() {
            Some(last) if same_line(last, &edge) && edge.from <= last.to + EPSILON => {
                last.to = last.to.max(edge.to);
            }
            _ => merged.push(edge),
        }
    }
    let mut segments = Vec::new();
    for stretch in merged {
        let mut gaps: Vec<&Edge> =
            openings.iter().filter(|opening| same_line(opening, &stretch)).collect();
        gaps.sort_by(|a, b| a.from.total_cmp(&b.from));
        let mut start = stretch.from;
        for gap in gaps {
            if gap.to <= start || gap.from >= stretch.to {
                continue;
            }
            if gap.from - start > EPSILON {
                segments.push(wall_segment(Edge { from: start, to: gap.from, ..stretch }));
            }
            start = start.max(gap.to);
        }
        if stretch.to - start > EPSILON {
            segments.push(wall_segment(Edge { from: start, ..stretch }));
        }
    }
    segments
}

fn wall_segment(edge: Edge) -> Segment {
    Segment::new(edge.start(), edge.end())
}

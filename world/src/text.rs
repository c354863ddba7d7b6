//! A compact text view of the building for terminals and snapshot tests: a plan drawn in
//! characters (two columns and one row per metre, so the plan keeps its proportions in a
//! terminal), then what is where, then the actions and the metrics.
//!
//! In the plan, walls are `|`, `-` and `+`, and door and junction gaps are blank. A location
//! shows its id at its centre; `o` is an object, a capital letter the initial of a person,
//! the robot is an arrow pointing its way (`>` `^` `<` `v`), and `.` the path it drove.

use std::fmt::Write;

use crate::action::{Action, FaceTarget};
use crate::geometry::{Point, distance_to_segment, show_number, show_point};
use crate::map::{LocationId, Map};
use crate::perception::Holder;
use crate::scenario::Listener;
use crate::world::World;

/// Columns per metre of the plan.
const COLUMNS_PER_METRE: f64 = 2.0;
/// Rows per metre of the plan.
const ROWS_PER_METRE: f64 = 1.0;

/// The plan and the list of what is where.
pub fn render(world: &World) -> String {
    let mut out = String::new();
    let map = world.map();
    let rooms = map.rooms().count();
    let hallways = map.locations().len() - rooms;
    let floor = map.floor();
    let _ = writeln!(
        out,
        "{}: {} x {} m, {rooms} rooms, {hallways} hallways, {} doors, {} objects, {} people",
        map.name(),
        show_number(floor.width()),
        show_number(floor.depth()),
        map.doors().len(),
        map.objects().len(),
        map.people().len(),
    );
    out.push('\n');
    out.push_str(&plan(world));
    out.push('\n');
    out.push_str(&contents(world));
    out
}

/// The plan alone.
pub fn plan(world: &World) -> String {
    let map = world.map();
    let floor = map.floor();
    let columns = (floor.width() * COLUMNS_PER_METRE).round() as usize + 1;
    let rows = (floor.depth() * ROWS_PER_METRE).round() as usize + 1;
    let mut grid = vec![vec![' '; columns]; rows];
    let point_of = |row: usize, column: usize| {
        Point::new(
            floor.min.x + column as f64 / COLUMNS_PER_METRE,
            floor.max.y - row as f64 / ROWS_PER_METRE,
        )
    };
    let cell_of = |point: Point| {
        let column = ((point.x - floor.min.x) * COLUMNS_PER_METRE).round();
        let row = ((floor.max.y - point.y) * ROWS_PER_METRE).round();
        let inside = column >= 0.0 && row >= 0.0;
        let (column, row) = (column as usize, row as usize);
        (inside && column < columns && row < rows).then_some((row, column))
    };
    for (row, line) in grid.iter_mut().enumerate() {
        for (column, cell) in line.iter_mut().enumerate() {
            let point = point_of(row, column);
            let mut horizontal = false;
            let mut vertical = false;
            for segment in map.walls().segments() {
                // A cell is a wall when the wall passes within a quarter of a metre of it.
                if distance_to_segment(point, segment.a, segment.b) <= 0.25 {
                    let is_horizontal = (segment.a.y - segment.b.y).abs() < 1e-9;
                    horizontal |= is_horizontal;
                    vertical |= !is_horizontal;
                }
            }
            *cell = match (horizontal, vertical) {
                (true, true) => '+',
                (true, false) => '-',
                (false, true) => '|',
                (false, false) => ' ',
            };
        }
    }
    for piece in world.trail() {
        for pair in piece.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let samples = ((b - a).norm() * 4.0).ceil().max(1.0) as usize;
            for index in 0..=samples {
                let point = a + (b - a) * (index as f64 / samples as f64);
                if let Some((row, column)) = cell_of(point)
                    && grid[row][column] == ' '
                {
                    grid[row][column] = '.';
                }
            }
        }
    }
    for object in map.objects() {
        if world.object_holder(object.id).is_none()
            && let Some((row, column)) = cell_of(world.object_position(object.id))
        {
            grid[row][column] = 'o';
        }
    }
    for person in map.people() {
        if let Some((row, column)) = cell_of(world.person(person.id).position) {
            let initial = person.description.name.chars().next().unwrap_or('P');
            grid[row][column] = initial.to_ascii_uppercase();
        }
    }
    let robot = world.robot();
    if let Some((row, column)) = cell_of(robot.position) {
        let quarter = (robot.heading / std::f64::consts::FRAC_PI_2).round() as i64;
        grid[row][column] = match quarter.rem_euclid(4) {
            0 => '>',
            1 => '^',
            2 => '<',
            _ => 'v',
        };
    }
    for location in map.locations() {
        let Some((row, column)) = cell_of(location.centre()) else {
            continue;
        };
        // The id goes across the centre, or a row above or below it, where it fits between
        // the walls and the things drawn already; else down the middle.
        let label: Vec<char> = location.key.chars().collect();
        let across = |row: usize| -> Vec<(usize, usize)> {
            (0..label.len())
                .map(|offset| (row, (column + offset).saturating_sub(label.len() / 2)))
                .collect()
        };
        let down: Vec<(usize, usize)> = (0..label.len())
            .map(|offset| ((row + offset).saturating_sub(label.len() / 2), column))
            .collect();
        let fits = |cells: &[(usize, usize)]| {
            cells.iter().all(|&(row, column)| {
                grid.get(row)
                    .and_then(|line| line.get(column))
                    .is_some_and(|&c| c == ' ' || c == '.')
            })
        };
        let choice = [across(row), across(row.saturating_sub(1)), across(row + 1), down]
            .into_iter()
            .find(|cells| fits(cells));
        if let Some(cells) = choice {
            for (&(row, column), &character) in cells.iter().zip(&label) {
                grid[row][column] = character;
            }
        }
    }
    let mut out = String::new();
    for line in grid {
        let text: String = line.into_iter().collect();
        out.push_str(text.trim_end());
        out.push('\n');
    }
    out
}

/// What is in each location, the doors and the robot.
pub fn contents(world: &World) -> String {
    let map = world.map();
    let mut out = String::new();
    for location in map.locations() {
        let _ = write!(
            out,
            "{} {} ({}, {} x {} m at {})",
            location.key,
            location.name,
            location.kind,
            show_number(location.rect.width()),
            show_number(location.rect.depth()),
            show_point(location.centre()),
        );
        let things = things_in(world, location.id);
        if things.is_empty() {
            out.push('\n');
        } else {
            let _ = writeln!(out, ": {}", things.join(", "));
        }
    }
    let doors: Vec<String> = map
        .doors()
        .iter()
        .map(|door| format!("{} {}", map.door_name(door.id), show_point(door.position)))
        .collect();
    let _ = writeln!(out, "doors: {}", doors.join(", "));
    let robot = world.robot();
    let location = map.location(robot.location);
    let holding = match robot.holding {
        Some(object) => map.object(object).description.key.clone(),
        None => "nothing".to_string(),
    };
    let _ = writeln!(
        out,
        "robot: at {} facing {} degrees, in {} ({}), holding {holding}",
        show_point(robot.position),
        show_number(robot.heading.to_degrees()),
        location.key,
        location.name,
    );
    let visible: Vec<&str> = world.visible().iter().map(|&entity| world.key(entity)).collect();
    let _ = writeln!(
        out,
        "visible: {}",
        if visible.is_empty() { "nothing".to_string() } else { visible.join(", ") }
    );
    out
}

/// The objects and people in a location: `red-soda (red soda)`, `Bob holding red-mug`.
fn things_in(world: &World, location: LocationId) -> Vec<String> {
    let map = world.map();
    let mut things = Vec::new();
    for object in map.objects() {
        if world.object_location(object.id) == location && world.object_holder(object.id).is_none()
        {
            things.push(object.description.key.clone());
        }
    }
    for person in map.people() {
        if world.person(person.id).location == location {
            let held: Vec<String> = world
                .held_by(Holder::Person(person.id))
                .into_iter()
                .map(|object| map.object(object).description.key.clone())
                .collect();
            if held.is_empty() {
                things.push(person.description.name.clone());
            } else {
                things.push(format!("{} holding {}", person.description.name, held.join(", ")));
            }
        }
    }
    things
}

/// The actions taken, one a line: what, when, how it ended, what was seen.
pub fn actions(world: &World) -> String {
    let mut out = String::new();
    let step = world.settings().step;
    for record in world.records() {
        let started = show_number(record.started as f64 * step);
        let ended = record.ended.map_or("-".to_string(), |ended| show_number(ended as f64 * step));
        let _ = write!(
            out,
            "{} {}: {} (from {started} s to {ended} s",
            record.id,
            describe_action(world.map(), &record.action),
            record.status,
        );
        if record.distance > 0.0 {
            let _ = write!(out, ", {} m", show_number(record.distance));
        }
        out.push(')');
        if let Some(answer) = &record.answer {
            let _ = write!(out, ", answer: {answer}");
        }
        if !record.seen.is_empty() {
            let seen: Vec<&str> = record.seen.iter().map(|&entity| world.key(entity)).collect();
            let _ = write!(out, ", saw {}", seen.join(", "));
        }
        out.push('\n');
    }
    out
}

/// An action as a line of text: `drive-to-location R6`, `pick-up red-soda`.
pub fn describe_action(map: &Map, action: &Action) -> String {
    let listener = |to: &Listener| match to {
        Listener::Instructor => "instructor".to_string(),
        Listener::Person(person) => map.person(*person).description.key.clone(),
    };
    let name = action.name();
    match action {
        Action::DriveTo(location) => format!("{name} {}", map.location(*location).key),
        Action::GoToWaypoint(node) => {
            format!("{name} {}", map.topology().waypoint_name(*node, map))
        }
        Action::Turn(angle) => format!("{name} {} degrees", show_number(angle.to_degrees())),
        Action::Face(FaceTarget::Heading(heading)) => {
            format!("{name} {} degrees", show_number(heading.to_degrees()))
        }
        Action::Face(FaceTarget::Position(point)) => format!("{name} {}", show_point(*point)),
        Action::Scan | Action::PutDown => name.to_string(),
        Action::PickUp(object) => format!("{name} {}", map.object(*object).description.key),
        Action::Give { object, person } => format!(
            "{name} {} to {}",
            map.object(*object).description.key,
            map.person(*person).description.key
        ),
        Action::Say { to, text } => format!("{name} to {}: {text}", listener(to)),
        Action::Ask { to, question } => format!("{name} {}: {question}", listener(to)),
    }
}

/// The metrics as one line.
pub fn metrics(world: &World) -> String {
    let metrics = world.metrics();
    let rooms: Vec<&str> =
        metrics.rooms.iter().map(|&room| world.map().location(room).key.as_str()).collect();
    format!(
        "rooms: {} ({}), distance: {} m, time: {} s, actions: {}\n",
        metrics.rooms_searched(),
        rooms.join(", "),
        show_number(metrics.distance),
        show_number(metrics.time),
        metrics.actions,
    )
}

//! A unit agent for `stdlib/world-model/` (with `common/`, which it builds on), sourced alone
//! over the bridge: what the robot sees in its location is kept with its position, what is
//! elsewhere is forgotten when it leaves, and a person met is stored in semantic memory.

use std::sync::{Arc, Mutex};

use tern_robot::{Bridge, RobotHandle, Strategies};
use tern_session::{MemoryOutput, Session, SharedOutput};
use tern_world::{Map, Point, Scenario, World};

fn world_model(
    position: Point,
    heading_degrees: f64,
) -> (Session, RobotHandle, Arc<Mutex<MemoryOutput>>) {
    let map = Arc::new(Map::default_building());
    let scenario = Scenario::default_building(&map).expect("the default scenario");
    let mut world = World::new(map, 1).with_scenario(scenario);
    world.teleport(position, heading_degrees.to_radians()).expect("a place in the building");
    let memory = MemoryOutput::shared();
    let output: SharedOutput = memory.clone();
    let mut session = Session::new(output.clone(), Default::default()).with_errors(output);
    assert!(session.execute_line("watch 0\nsmem --enable"));
    session.set_loader(tern_robot::stdlib::loader());
    for folder in ["common/load.soar", "world-model/load.soar"] {
        session.source_path(std::path::Path::new(folder)).expect("the folder loads");
    }
    assert!(!session.had_errors(), "{}", memory.lock().unwrap().errors());
    let (bridge, robot) = Bridge::new(world, Strategies::ALL, 1);
    session.agent_mut().set_environment(Some(Box::new(bridge)));
    memory.lock().unwrap().take_text();
    (session, robot, memory)
}

fn reply(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, line: &str) -> String {
    assert!(session.execute_line(line), "{}", memory.lock().unwrap().errors());
    memory.lock().unwrap().take_text()
}

/// The ids of the objects and people the world model holds, with their location's id.
fn known(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>) -> Vec<String> {
    let text = reply(session, memory, "print --depth 3 s1");
    let mut known: Vec<String> = text
        .lines()
        .filter(|line| line.contains("^anchored yes"))
        .map(|line| {
            line.split("^id ")
                .nth(1)
                .unwrap_or("")
                .split_whitespace()
                .next()
                .unwrap_or("")
                .to_owned()
        })
        .collect();
    known.sort();
    known
}

#[test]
fn the_start_location_is_looked_around_and_kept_and_other_rooms_are_forgotten() {
    // In the lobby, whose red box, orange soda, large package and Henry the look around at
    // the start shows.
    let (mut session, robot, memory) = world_model(Point::new(5.0, 5.0), 0.0);
    reply(&mut session, &memory, "run 60");
    assert_eq!(known(&mut session, &memory), ["henry", "large-package", "orange-soda", "red-box"]);
    // Henry has no office, so nothing in semantic memory knew him; now it does.
    let people = reply(&mut session, &memory, "smem --query {(<p> ^type person ^id henry)}");
    assert!(people.contains("^name Henry"), "{people}");
    // Put in the kitchen, the robot forgets the lobby and keeps what it sees there.
    robot.lock().world.teleport(Point::new(5.0, 25.0), 110f64.to_radians()).expect("the kitchen");
    reply(&mut session, &memory, "run 3");
    assert_eq!(known(&mut session, &memory), ["red-soda"]);
}

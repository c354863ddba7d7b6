//! A unit agent for `stdlib/world-model/` (with `common/`, which it builds on), sourced alone
//! over the bridge: what the robot sees in its location is kept with its position, what is
//! elsewhere is forgotten when it leaves, and a person met is stored in semantic memory.

mod support;

use support::BridgeAgent;
use tern_world::Point;

/// `common/` and `world-model/` sourced alone, over the bridge.
fn world_model(position: Point, heading_degrees: f64) -> BridgeAgent {
    BridgeAgent::new(position, heading_degrees, |session| {
        session.execute_line("smem --enable");
        session.set_loader(tern_robot::stdlib::loader());
        for folder in ["common/load.soar", "world-model/load.soar"] {
            session.source_path(std::path::Path::new(folder)).expect("the folder loads");
        }
    })
}

/// The ids of the objects and people the world model holds.
fn known(agent: &mut BridgeAgent) -> Vec<String> {
    let text = agent.reply("print --depth 3 s1");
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
    let mut agent = world_model(Point::new(5.0, 5.0), 0.0);
    agent.reply("run 60");
    assert_eq!(known(&mut agent), ["henry", "large-package", "orange-soda", "red-box"]);
    // Henry has no office, so nothing in semantic memory knew him; now it does.
    let people = agent.reply("smem --query {(<p> ^type person ^id henry)}");
    assert!(people.contains("^name Henry"), "{people}");
    // Put in the kitchen, the robot forgets the lobby and keeps what it sees there.
    agent
        .robot
        .lock()
        .world
        .teleport(Point::new(5.0, 25.0), 110f64.to_radians())
        .expect("the kitchen");
    agent.reply("run 3");
    assert_eq!(known(&mut agent), ["red-soda"]);
}

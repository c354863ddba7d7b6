//! What the bridge's tests share: a session with the bridge attached, in the default
//! building, with the robot placed where a test wants it, and its output kept in memory.

use std::sync::{Arc, Mutex};

use tern_robot::{Bridge, RobotHandle, Strategies};
use tern_session::{MemoryOutput, Session, SharedOutput};
use tern_world::{Map, Point, Scenario, World};

/// A session over the bridge, and what it printed.
pub struct BridgeAgent {
    pub session: Session,
    pub robot: RobotHandle,
    memory: Arc<Mutex<MemoryOutput>>,
}

impl BridgeAgent {
    /// The robot at `position` facing `heading_degrees`; `setup` loads the agent's rules
    /// (and must report no error) before the bridge is attached.
    pub fn new(position: Point, heading_degrees: f64, setup: impl FnOnce(&mut Session)) -> Self {
        let map = Arc::new(Map::default_building());
        let scenario = Scenario::default_building(&map).expect("the default scenario");
        let mut world = World::new(map, 1).with_scenario(scenario);
        world.teleport(position, heading_degrees.to_radians()).expect("a place in the building");
        let memory = MemoryOutput::shared();
        let output: SharedOutput = memory.clone();
        let mut session = Session::new(output.clone(), Default::default()).with_errors(output);
        assert!(session.execute_line("watch 0"), "{}", memory.lock().unwrap().errors());
        setup(&mut session);
        assert!(!session.had_errors(), "{}", memory.lock().unwrap().errors());
        let (bridge, robot) = Bridge::new(world, Strategies::ALL, 1);
        session.agent_mut().set_environment(Some(Box::new(bridge)));
        memory.lock().unwrap().take_text();
        BridgeAgent { session, robot, memory }
    }

    /// Runs a command line (it must succeed) and returns what it printed.
    pub fn reply(&mut self, line: &str) -> String {
        assert!(self.session.execute_line(line), "{}", self.memory.lock().unwrap().errors());
        self.memory.lock().unwrap().take_text()
    }
}

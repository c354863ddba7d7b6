//! The bridge's two links, seen from an agent: the input link for a known pose (a snapshot of
//! `print --depth 4` of it), the output-link protocol (commands, statuses, errors), and the
//! property that a world that does not change leaves the input link alone.

use std::collections::BTreeSet;

use proptest::prelude::*;
use tern_runtime::Agent;
use tern_world::{Map, Point};

mod support;

use support::BridgeAgent;

/// The bridge under an agent with no rules but `rules`.
fn agent(rules: &str, position: Point, heading_degrees: f64) -> BridgeAgent {
    BridgeAgent::new(position, heading_degrees, |session| {
        if !rules.is_empty() {
            session.execute_line(rules);
        }
    })
}

/// The time tags of every WME reachable from the input link.
fn input_link_wmes(agent: &Agent) -> BTreeSet<u64> {
    let root = agent.io_links().expect("io links").input_link;
    let memory = agent.memory();
    let mut seen = BTreeSet::new();
    let mut stack = vec![root];
    let mut visited = BTreeSet::new();
    while let Some(id) = stack.pop() {
        if !visited.insert(id) {
            continue;
        }
        for wme in memory.of_id(id) {
            let data = memory.wme(wme);
            seen.insert(data.timetag);
            if data.value.is_identifier() {
                stack.push(data.value);
            }
        }
    }
    seen
}

#[test]
fn the_input_link_in_the_kitchen() {
    // In the kitchen, facing north-north-west: the red soda is in view.
    let mut agent = agent("", Point::new(5.0, 25.0), 110.0);
    agent.reply("run 1");
    let text = agent.reply("print --depth 4 i2");
    insta::assert_snapshot!(text);
}

const COMMANDS: &str = r#"
sp {test*propose*command
   (state <s> ^superstate nil ^io.output-link <out> -^sent)
-->
   (<s> ^operator <o> + >)
   (<o> ^name command)
}
sp {test*apply*command
   (state <s> ^operator.name command ^io.output-link <out>)
-->
   (<out> ^face <f> ^drive-to-location <broken> ^fly <fly>)
   (<f> ^heading 90)
   (<s> ^sent yes)
}
sp {test*propose*speak
   (state <s> ^superstate nil ^io.output-link.face.status complete -^spoken)
-->
   (<s> ^operator <o> + >)
   (<o> ^name speak)
}
sp {test*apply*speak
   (state <s> ^operator.name speak ^io.output-link <out>)
-->
   (<out> ^say <say>)
   (<say> ^text |hello|)
   (<s> ^spoken yes)
}
"#;

#[test]
fn commands_get_a_status_and_malformed_ones_an_error() {
    let mut agent = agent(COMMANDS, Point::new(5.0, 5.0), 0.0);
    // Decision 2 puts the commands on the output link; the input phase of decision 3 reports.
    agent.reply("run 3");
    let running = agent.reply("print --depth 2 i3");
    // The quarter turn takes a second (ten steps); then the robot speaks.
    agent.reply("run 20");
    let finished = agent.reply("print --depth 2 i3");
    insta::assert_snapshot!(format!("after one step:\n{running}\nafter twenty more:\n{finished}"));
    let state = agent.robot.lock();
    let said: Vec<&str> = state.world.dialogue().iter().map(|u| u.text.as_str()).collect();
    assert_eq!(said, ["hello"]);
    assert!((state.world.robot().pose().heading - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Wherever the robot stands, a world in which nothing moves changes no WME of the input
    /// link: no value is removed and put back.
    #[test]
    fn an_unchanged_world_leaves_the_input_link_alone(
        room in 0usize..8,
        dx in -3.0f64..3.0,
        dy in -3.0f64..3.0,
        heading in -180.0f64..180.0,
        decisions in 1u64..6,
    ) {
        let map = Map::default_building();
        let centre = map.rooms().nth(room).expect("eight rooms").centre();
        let mut agent = agent("", Point::new(centre.x + dx, centre.y + dy), heading);
        agent.reply("run 1");
        let before = input_link_wmes(agent.session.agent());
        agent.reply(&format!("run {decisions}"));
        let after = input_link_wmes(agent.session.agent());
        prop_assert_eq!(before, after);
    }
}

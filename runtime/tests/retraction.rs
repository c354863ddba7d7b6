//! Many preferences of one slot retracted in one wave, through the runtime's API. A wave's
//! retractions take their preferences out of each slot's lists together, when the wave's
//! retractions end (`Agent::remove_together`); these tests check that exactly the retracted ones
//! leave, that the others stay, and that the slot takes new preferences afterwards. How
//! long a wide retraction takes is measured by `cargo bench -p tern-runtime --bench cycle --
//! wide-retract`.

use tern_compiler::ir::PreferenceKind;
use tern_runtime::{Agent, RunUnit};

#[path = "support/rules.rs"]
mod support;
use support::add_productions;

/// An agent with the productions of `rules`, its trace off.
fn agent(rules: &str) -> Agent {
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    add_productions(&mut agent, rules);
    agent
}

/// The values of the top state's `^val` WMEs, sorted.
fn values_in_memory(agent: &Agent) -> Vec<String> {
    let symbols = agent.symbols();
    let mut values: Vec<String> = agent
        .memory()
        .iter()
        .filter(|(_, wme)| symbols.display(wme.attr) == "val")
        .map(|(_, wme)| symbols.display(wme.value))
        .collect();
    values.sort();
    values
}

/// The values of the acceptable preferences of the top state's `^val` slot, sorted, each
/// as many times as the slot holds it.
fn values_preferred(agent: &Agent) -> Vec<String> {
    let symbols = agent.symbols();
    let Some(top) = agent.goal_stack().first().map(|goal| goal.id) else { return Vec::new() };
    let Some(val) =
        agent.memory().iter().map(|(_, wme)| wme.attr).find(|&attr| symbols.display(attr) == "val")
    else {
        return Vec::new();
    };
    let Some(slot) = agent.slot_preferences(top, val) else { return Vec::new() };
    let mut values: Vec<String> = slot
        .preferences
        .iter()
        .filter(|preference| preference.kind == PreferenceKind::Acceptable)
        .map(|preference| symbols.display(preference.value))
        .collect();
    values.sort();
    values
}

/// Eight values from eight instantiations and three from one; dropping `^keep` retracts the
/// odd values and the three in one wave, and bringing it back makes them again.
const RULES: &str = r#"
sp {propose*fill (state <s> ^superstate nil -^phase) --> (<s> ^operator <o> +) (<o> ^name fill)}
sp {apply*fill (state <s> ^operator.name fill)
--> (<s> ^phase fill ^keep yes ^odd 1 3 5 7 ^even 2 4 6 8)}
sp {copy*odd (state <s> ^keep yes ^odd <i>) --> (<s> ^val <i>)}
sp {copy*even (state <s> ^even <i>) --> (<s> ^val <i>)}
sp {three (state <s> ^keep yes) --> (<s> ^val a b c)}
sp {propose*drop (state <s> ^phase fill) --> (<s> ^operator <o> +) (<o> ^name drop)}
sp {apply*drop (state <s> ^operator.name drop ^phase fill ^keep yes)
--> (<s> ^phase fill - ^keep yes - ^phase dropped)}
sp {propose*restore (state <s> ^phase dropped) --> (<s> ^operator <o> +) (<o> ^name restore)}
sp {apply*restore (state <s> ^operator.name restore ^phase dropped)
--> (<s> ^phase dropped - ^phase restored ^keep yes)}
"#;

const ALL: [&str; 11] = ["1", "2", "3", "4", "5", "6", "7", "8", "a", "b", "c"];

#[test]
fn a_wave_that_retracts_part_of_a_slot_leaves_exactly_the_rest() {
    let mut agent = agent(RULES);
    agent.run(RunUnit::Decisions, Some(2));
    assert_eq!(values_in_memory(&agent), ALL);
    assert_eq!(values_preferred(&agent), ALL);

    // The drop operator's application removes ^keep: seven preferences of the slot, from
    // five instantiations, leave in one wave.
    agent.run(RunUnit::Decisions, Some(1));
    assert_eq!(values_in_memory(&agent), ["2", "4", "6", "8"]);
    assert_eq!(values_preferred(&agent), ["2", "4", "6", "8"]);
}

#[test]
fn a_slot_emptied_in_part_by_a_wave_takes_its_values_again() {
    let mut agent = agent(RULES);
    agent.run(RunUnit::Decisions, Some(4));
    assert_eq!(values_in_memory(&agent), ALL);
    assert_eq!(values_preferred(&agent), ALL, "each value is preferred once, none left over");
}

//! The symbol collector: an agent that makes a new identifier and a new number every decision
//! keeps its symbol tables at a constant size, and a rule that retracts and refires in every
//! wave leaves nothing behind; freed names are not found again and the counters go on.

use tern_runtime::{Agent, RunUnit, StopReason};

#[path = "support/rules.rs"]
mod support;
use support::add_productions;

/// Counts up by one each decision: a new operator identifier and a new integer each time.
const COUNTER: &str = include_str!("../../tests/fixtures/long_runs/counter.soar");

/// Retracts and refires in every wave, with a new identifier each time.
const REFIRE: &str = include_str!("../../tests/fixtures/long_runs/refire.soar");

/// The top state's `^count`.
fn count_of(agent: &Agent) -> Option<i64> {
    let top = *agent.goal_ids().first()?;
    let symbols = agent.symbols();
    agent.object_wmes(top).into_iter().find_map(|wme| {
        let data = agent.wme_data(wme)?;
        (symbols.str_of(data.attr) == Some("count"))
            .then(|| symbols.display(data.value))?
            .parse()
            .ok()
    })
}

#[test]
fn a_counter_runs_in_constant_symbol_tables() {
    let mut agent = Agent::new();
    add_productions(&mut agent, COUNTER);
    agent.run(RunUnit::Decisions, Some(6_000));
    let symbols = agent.symbols();
    assert!(agent.collector_stats().collections >= 2, "{:?}", agent.collector_stats());
    // Without the collector there would be 6,000 of each.
    assert!(
        symbols.identifiers.capacity() < 4_500,
        "{} identifier slots after 6,000 decisions",
        symbols.identifiers.capacity()
    );
    assert!(
        symbols.constants.capacity() < 4_500,
        "{} constant slots after 6,000 decisions",
        symbols.constants.capacity()
    );
    assert_eq!(count_of(&agent), Some(5_998));
    // Names are never reused: the newest operator has the number of all operators made.
    assert!(symbols.identifiers.find("O5999").is_some());
    assert!(symbols.identifiers.find("O12").is_none(), "a freed name is not found");
}

#[test]
fn collecting_every_decision_gives_the_same_run() {
    let run = |every: bool| {
        let mut agent = Agent::new();
        agent.set_collect_every_decision(every);
        add_productions(&mut agent, COUNTER);
        let outcome = agent.run(RunUnit::Decisions, Some(300));
        (outcome.decisions, outcome.firings, count_of(&agent), agent.collector_stats().clone())
    };
    let (decisions, firings, count, _) = run(false);
    let (every_decisions, every_firings, every_count, stats) = run(true);
    assert_eq!((decisions, firings, count), (every_decisions, every_firings, every_count));
    assert!(stats.collections >= 300 && stats.identifiers_freed >= 290, "{stats:?}");
}

#[test]
fn a_rule_that_retracts_and_refires_every_wave_leaves_nothing_behind() {
    let mut agent = Agent::new();
    agent.settings_mut().warnings = false;
    add_productions(&mut agent, REFIRE);
    agent.settings_mut().max_elaborations = 500;
    let outcome = agent.run(RunUnit::Decisions, Some(40));
    assert_eq!(outcome.stop, StopReason::Completed);
    assert!(outcome.firings > 19_000, "{} firings", outcome.firings);
    // A new identifier each firing; without the collector there would be one slot for each.
    assert!(
        agent.symbols().identifiers.capacity() < 10_000,
        "{} identifier slots after {} firings",
        agent.symbols().identifiers.capacity(),
        outcome.firings
    );
}

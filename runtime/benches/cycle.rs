//! `cargo bench -p tern-runtime --bench cycle`: whole decision cycles of two agents, from a
//! fresh agent to its `(halt)`.
//!
//! * `cycle/count`: rules/bench/count.soar counts to 100,000, one proposal and one application
//!   per decision (100,002 decisions). Target: at least 300,000 decisions per second (Soar
//!   9.6.3 does 70,000 to 180,000 on the machine the target was set on).
//! * `cycle/hanoi`: rules/bench/hanoi.soar moves a tower of 11 disks, 2,047 moves (2,060
//!   decisions).
//!
//! Each agent is parsed with `tern_grammar::parse` and loaded production by production into a
//! new `Agent` (its commands are ignored; the trace is off), outside the timing; a sample is
//! one run to the halt. Criterion reports the throughput in decisions per second. `tern bench`
//! runs the same two agents without criterion.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_runtime::{Agent, RunUnit, StopReason};

#[path = "support/mod.rs"]
mod support;
use support::add_rules;

const COUNT: &str = include_str!("../../rules/bench/count.soar");
const HANOI: &str = include_str!("../../rules/bench/hanoi.soar");

/// A quiet agent with every production of `source` loaded.
fn load(name: &str, source: &str) -> Agent {
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    add_rules(&mut agent, name, source);
    agent
}

/// Runs a loaded agent to its halt; the number of decisions it took.
fn run_to_halt(agent: &mut Agent) -> u64 {
    let outcome = agent.run(RunUnit::Decisions, None);
    assert_eq!(outcome.stop, StopReason::Halted);
    agent.stats().decisions
}

fn bench_agent(c: &mut Criterion, group_name: &str, source: &'static str, measurement: Duration) {
    let decisions = run_to_halt(&mut load(group_name, source));
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    group.measurement_time(measurement);
    group.throughput(Throughput::Elements(decisions));
    group.bench_function(group_name, |b| {
        b.iter_batched(
            || load(group_name, source),
            |mut agent| black_box(run_to_halt(&mut agent)),
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_agent(&mut criterion, "count", COUNT, Duration::from_secs(8));
    bench_agent(&mut criterion, "hanoi", HANOI, Duration::from_secs(4));
    criterion.final_summary();
}

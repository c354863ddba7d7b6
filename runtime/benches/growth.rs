//! `cargo bench -p tern-runtime --bench growth`: what a decision costs as a run gets long.
//!
//! * `growth/wm-grows/N`: tests/fixtures/long_runs/grow.soar, whose operator adds an object
//!   of five WMEs a decision to the top state, timed for 1,000 decisions once working memory
//!   holds about N WMEs (10,000, 100,000 and 500,000; the agent is run up to that size
//!   outside the timing). Each decision also takes the selected operator's WME away, so
//!   garbage collection looks at an identifier that is still linked (by its acceptable
//!   preference) every decision. The time per decision must stay flat as working memory
//!   grows: garbage collection walks up from what changed, not over all of working memory,
//!   and the growing slot adds its new value without being re-decided whole.
//! * `growth/counter/N`: tests/fixtures/long_runs/counter.soar (a new operator and a new
//!   integer every decision), timed for 10,000 decisions after N decisions (0 and 200,000):
//!   the symbol collector keeps the symbol tables at a constant size, so the time per
//!   decision does not grow either.
//!
//! Criterion reports decisions per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_runtime::{Agent, RunUnit};

#[path = "support/mod.rs"]
mod support;
use support::add_rules;

/// Adds `(<s> ^item <i>) (<i> ^number <n> ^a 1 ^b 2 ^c 3)` every decision.
const GROWING: &str = include_str!("../../tests/fixtures/long_runs/grow.soar");

/// A new operator and a new integer every decision.
const COUNTER: &str = include_str!("../../tests/fixtures/long_runs/counter.soar");

fn agent(name: &str, source: &str, decisions: u64) -> Agent {
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    agent.settings_mut().max_wm_size = u32::MAX;
    add_rules(&mut agent, name, source);
    agent.run(RunUnit::Decisions, Some(decisions));
    agent
}

fn wm_grows(c: &mut Criterion) {
    let mut group = c.benchmark_group("growth");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(1_000));
    for wmes in [10_000u64, 100_000, 500_000] {
        // Five WMEs a decision (the ^item link and four on the item).
        group.bench_function(format!("wm-grows/{wmes}"), |b| {
            b.iter_batched_ref(
                || agent("growing", GROWING, wmes / 5),
                |agent| black_box(agent.run(RunUnit::Decisions, Some(1_000))),
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

fn counter(c: &mut Criterion) {
    let mut group = c.benchmark_group("growth");
    group.sample_size(10);
    group.throughput(Throughput::Elements(10_000));
    for after in [0u64, 200_000] {
        group.bench_function(format!("counter/{after}"), |b| {
            b.iter_batched_ref(
                || agent("counter", COUNTER, after),
                |agent| black_box(agent.run(RunUnit::Decisions, Some(10_000))),
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    wm_grows(&mut criterion);
    counter(&mut criterion);
    criterion.final_summary();
}

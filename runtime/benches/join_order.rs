//! `cargo bench -p tern-runtime --bench join_order`: a rule that tests `n` values of one
//! attribute, each with conditions of its own, must cost microseconds a decision however many
//! values there are and whatever the written order of its conditions; joined as a cross
//! product it would make n^n partial matches (issue 19, conformance case 17).
//!
//! The agent keeps `n` disks (`^holds <h>`, `(<h> ^disk <d> ^on <p>)`, `(<d> ^name i)`) on
//! three pegs and moves disk 1 to the next peg every decision, so the rule that tests all `n`
//! values (`stack*all-on-one-peg`) is matched again each decision: it matches, retracts, and
//! matches again every third decision. Benchmarks, for n = 5, 8 and 12:
//!
//! * `join-order/declared/N`: after `multi-attributes holds N`, the rule as people write it
//!   (all `^holds` first, then the disks, then their names);
//! * `join-order/undeclared/N`: no declaration, and the rule's conditions after the state's
//!   written in the opposite order.
//!
//! `join-order/without-the-rule/12` is the agent of 12 disks without that rule: what the rest
//! of a decision costs.
//!
//! A sample is 300 decisions of an agent loaded and started (and later freed) outside the
//! timing; criterion reports decisions per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_runtime::{Agent, RunUnit};

#[path = "support/mod.rs"]
mod support;
use support::add_rules;

/// Decisions timed in one sample.
const DECISIONS: u64 = 300;

/// The agent for `n` disks; the big rule's conditions written as people write them, or
/// reversed.
fn agent_source(n: usize, reversed: bool) -> String {
    let disks = 1..=n;
    let holds: Vec<String> = disks.clone().map(|i| format!("<h{i}>")).collect();
    let made: Vec<String> = disks
        .clone()
        .map(|i| format!("(<h{i}> ^disk <d{i}> ^on <pc>) (<d{i}> ^name {i})"))
        .collect();
    let mut conditions = vec![format!("(state <s> ^name stack ^holds {})", holds.join(" "))];
    conditions.extend(disks.clone().map(|i| format!("(<h{i}> ^disk <d{i}> ^on <p>)")));
    conditions.extend(disks.map(|i| format!("(<d{i}> ^name {i})")));
    conditions.push("(<p> ^name <peg>)".to_owned());
    if reversed {
        // The state's condition stays first: Tern still asks for that (issue 19, part 2).
        conditions[1..].reverse();
    }
    format!(
        r#"
sp {{stack*init
   (state <s> ^superstate nil)
-->
   (<s> ^name stack ^count 0 ^peg <pa> <pb> <pc> ^holds {holds})
   (<pa> ^name A ^next <pb>) (<pb> ^name B ^next <pc>) (<pc> ^name C ^next <pa>)
   {made}}}

sp {{stack*all-on-one-peg
   {conditions}
-->
   (<s> ^held-on <peg>)}}

sp {{stack*propose*move
   (state <s> ^name stack ^count <c>)
-->
   (<s> ^operator <o> +)
   (<o> ^name move ^count <c>)}}

sp {{stack*apply*move
   (state <s> ^operator <o> ^holds <h>)
   (<o> ^name move ^count <c>)
   (<h> ^disk.name 1 ^on <p>)
   (<p> ^next <q>)
-->
   (<s> ^count <c> - (+ <c> 1))
   (<h> ^on <p> - <q>)}}
"#,
        holds = holds.join(" "),
        made = made.join("\n   "),
        conditions = conditions.join("\n   "),
    )
}

/// A quiet agent for `n` disks, loaded and run through its first decision; without the rule
/// that tests every disk when `with_rule` is false.
fn started(n: usize, declared: bool, with_rule: bool) -> Agent {
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    if declared {
        agent.declare_multi_attribute("holds", n as u32);
    }
    let mut source = agent_source(n, !declared);
    if !with_rule {
        let start = source.find("sp {stack*all-on-one-peg").expect("the rule is there");
        let end = source[start..].find(")}").map_or(source.len(), |end| start + end + 2);
        source.replace_range(start..end, "");
    }
    add_rules(&mut agent, "join-order", &source);
    agent.run(RunUnit::Decisions, Some(1));
    agent
}

fn firings_of(agent: &Agent, rule: &str) -> u64 {
    let production = agent.productions().by_name(rule).expect("the rule is loaded");
    agent.productions().info(production).map_or(0, |info| info.firing_count)
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    let mut group = criterion.benchmark_group("join-order");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(DECISIONS));
    for declared in [true, false] {
        for n in [5, 8, 12] {
            // The agent does what it should: the big rule matches every third decision.
            let mut probe = started(n, declared, true);
            probe.run(RunUnit::Decisions, Some(DECISIONS));
            let fired = firings_of(&probe, "stack*all-on-one-peg");
            assert!(fired >= DECISIONS / 3, "n = {n}: the rule fired {fired} times");
            let name = format!("{}/{n}", if declared { "declared" } else { "undeclared" });
            group.bench_function(name, |b| {
                b.iter_batched(
                    || started(n, declared, true),
                    |mut agent| {
                        black_box(agent.run(RunUnit::Decisions, Some(DECISIONS)));
                        // Handed back, so that freeing it is not timed.
                        agent
                    },
                    BatchSize::PerIteration,
                )
            });
        }
    }
    // The same agent without the rule, for what the rest of a decision costs.
    group.bench_function("without-the-rule/12", |b| {
        b.iter_batched(
            || started(12, true, false),
            |mut agent| {
                black_box(agent.run(RunUnit::Decisions, Some(DECISIONS)));
                agent
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
    criterion.final_summary();
}

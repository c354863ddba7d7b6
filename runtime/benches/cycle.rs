//! `cargo bench -p tern-runtime --bench cycle`: whole decision cycles of three agents, from a
//! fresh agent to its `(halt)`.
//!
//! * `cycle/count`: rules/bench/count.soar counts to 100,000, one proposal and one application
//!   per decision (100,002 decisions). Target: at least 300,000 decisions per second (Soar
//!   9.6.3 does 70,000 to 180,000 on the machine the target was set on).
//! * `cycle/count-step`: rules/bench/count-step.soar (the agent of ../shared/bench in the
//!   project's history): the same bare cycle with no limit and no halt, run for exactly
//!   100,000 decisions. Soar 9.6.3 runs it in 0.45 s as a whole process on the project
//!   machine; the target is twice that speed.
//! * `cycle/hanoi`: rules/bench/hanoi.soar moves a tower of 11 disks, 2,047 moves (2,060
//!   decisions).
//! * `cycle/wide-slot`: one slot that grows to 5,000 values, one a wave: an elaboration adds
//!   `^n (+ <n> 1)` for each value below the limit, all in the first phase (max-elaborations
//!   is raised for it). Each wave re-decides the slot, so this shows what a wide slot costs;
//!   criterion reports elaboration waves per second.
//! * `cycle/wide-retract`: one slot of 20,000 values, each from an instantiation of its own,
//!   retracted in one wave when the WME they all test goes; criterion reports values per
//!   second. It shows that taking n values out of a slot together costs O(n): the slot's
//!   lists are compacted once, when the wave's retractions end, not searched for each.
//!
//! Each agent is read with `tern_grammar::items` and loaded production by production into a
//! new `Agent` (its commands are ignored; the trace is off), outside the timing; a sample is
//! one run to the halt. Criterion reports the throughput in decisions per second. `tern bench`
//! runs the same three agents without criterion.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_runtime::{Agent, RunUnit, StopReason};

#[path = "support/mod.rs"]
mod support;
use support::add_rules;

const COUNT: &str = include_str!("../../rules/bench/count.soar");
const COUNT_STEP: &str = include_str!("../../rules/bench/count-step.soar");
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

/// Times runs of fresh agents from `make` to their halt, `elements` units of throughput a run
/// (decisions, waves or values), each made outside the timing.
fn time_runs(
    c: &mut Criterion,
    name: &str,
    elements: u64,
    measurement: Option<Duration>,
    make: impl Fn() -> Agent,
) {
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    if let Some(measurement) = measurement {
        group.measurement_time(measurement);
    }
    group.throughput(Throughput::Elements(elements));
    group.bench_function(name, |b| {
        b.iter_batched(
            &make,
            |mut agent| black_box(run_to_halt(&mut agent)),
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn bench_agent(c: &mut Criterion, name: &str, source: &'static str, measurement: Duration) {
    let decisions = run_to_halt(&mut load(name, source));
    time_runs(c, name, decisions, Some(measurement), || load(name, source));
}

/// count-step never halts: each sample runs a fresh agent for 100,000 decisions.
fn bench_count_step(c: &mut Criterion) {
    const DECISIONS: u64 = 100_000;
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(8));
    group.throughput(Throughput::Elements(DECISIONS));
    group.bench_function("count-step", |b| {
        b.iter_batched(
            || load("count-step", COUNT_STEP),
            |mut agent| {
                let outcome = agent.run(RunUnit::Decisions, Some(DECISIONS));
                assert_eq!(outcome.stop, StopReason::Completed);
                black_box(agent.stats().decisions)
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

/// The wide-slot agent: `^n` counts to 5,000 in one phase, one value a wave, and stays.
const WIDE_SLOT: &str = r#"
sp {wide*propose*start (state <s> ^superstate nil -^n) --> (<s> ^operator <o> +) (<o> ^name start)}
sp {wide*apply*start (state <s> ^operator.name start) --> (<s> ^n 1)}
sp {wide*elaborate*next (state <s> ^n { <n> < 5000 }) --> (<s> ^n (+ <n> 1))}
sp {wide*propose*stop (state <s> ^n 5000) --> (<s> ^operator <o> + !) (<o> ^name stop)}
sp {wide*apply*stop (state <s> ^operator.name stop) --> (halt)}
"#;

fn bench_wide_slot(c: &mut Criterion) {
    let load_wide = || {
        let mut agent = load("wide-slot", WIDE_SLOT);
        agent.settings_mut().max_elaborations = 10_000;
        agent
    };
    let mut probe = load_wide();
    run_to_halt(&mut probe);
    let waves = probe.stats().elaboration_cycles;
    assert!(waves >= 5_000, "the slot grows one value a wave");
    time_runs(c, "wide-slot", waves, None, load_wide);
}

/// The wide-retract agent for `values` values: an operator makes `^item 0 ... ^item N-1` and
/// `^keep yes`, one elaboration per item copies it to `^val`, and a second operator removes
/// `^keep`, so every `^val` preference leaves in one wave; the agent halts when they are gone.
fn wide_retract(values: usize) -> String {
    let items: Vec<String> = (0..values).map(|value| format!("^item {value}")).collect();
    format!(
        r#"
sp {{retract*propose*fill (state <s> ^superstate nil -^phase) --> (<s> ^operator <o> +) (<o> ^name fill)}}
sp {{retract*apply*fill (state <s> ^operator.name fill) --> (<s> ^phase fill ^keep yes {})}}
sp {{retract*copy (state <s> ^keep yes ^item <i>) --> (<s> ^val <i>)}}
sp {{retract*propose*drop (state <s> ^phase fill) --> (<s> ^operator <o> +) (<o> ^name drop)}}
sp {{retract*apply*drop (state <s> ^operator.name drop ^keep yes ^phase fill)
--> (<s> ^keep yes - ^phase fill - ^phase dropped)}}
sp {{retract*halt (state <s> ^phase dropped -^val) --> (halt)}}
"#,
        items.join(" ")
    )
}

fn bench_wide_retract(c: &mut Criterion) {
    let values = 20_000;
    let source = wide_retract(values);
    let load_agent = || load("wide-retract", &source);
    let mut probe = load_agent();
    run_to_halt(&mut probe);
    assert!(probe.stats().firings > values as u64, "every value was made by a firing");
    time_runs(c, "wide-retract", values as u64, None, load_agent);
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_agent(&mut criterion, "count", COUNT, Duration::from_secs(8));
    bench_count_step(&mut criterion);
    bench_agent(&mut criterion, "hanoi", HANOI, Duration::from_secs(4));
    bench_wide_slot(&mut criterion);
    bench_wide_retract(&mut criterion);
    criterion.final_summary();
}

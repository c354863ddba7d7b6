//! `cargo bench -p tern-runtime --bench chunking`: the cost of learning, and what learned rules
//! cost the decisions that come after.
//!
//! * `chunking/learn/N` (N = 1,000 and 10,000): rules/bench/learn.soar from a fresh agent with
//!   `chunk always` to its halt: N distinct situations, each an operator no-change resolved in
//!   the substate and learned as one chunk (3N + 1 decisions). The throughput is in chunks, so
//!   criterion's time per element is the time per situation learned: the impasse, the substate's
//!   firings, backtracing, building and compiling the chunk and adding it to the network.
//! * `chunking/justify/N`: the same run with `chunk never`: a justification per situation
//!   instead of a chunk, to set the chunk's own cost apart.
//! * `chunking/count-with-chunks/K` (K = 0, 1,000, 10,000): rules/bench/count.soar (counting
//!   to 10,000, one operator per decision) in an agent that holds the K chunks learn.soar
//!   learned (its own rules excised). Every decision selects an operator, which every chunk's
//!   first condition matches; the point of Rete/UL is that the time per decision stays flat
//!   (target: within 2x of K = 0).
//! * `chunking/answer-with-chunks/K` (K = 1,000, 10,000): learn.soar run again from `init` with
//!   its K chunks: each situation is answered by its chunk, without an impasse (2K + 1
//!   decisions); the throughput is in decisions.
//! * `chunking/eight-puzzle/{never,always}`: rules/examples/eight-puzzle.soar (moves chosen by
//!   evaluation in tie substates) to its halt with learning off and on, then
//!   `eight-puzzle/relearned`: the same agent run again after `init` with the chunks of the
//!   first run. Soar 9.6.3 takes 2.1 s on its own eight-puzzle agent with learning on because
//!   of chunks that match pairs of operators in combinatorially many ways; these measure what
//!   Tern's chunks cost on a comparable agent.
//!
//! Agents are parsed and loaded outside the timing, and dropped outside it; a sample is one
//! run to the halt.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_compiler::ir::RuleKind;
use tern_runtime::agent::LearningMode;
use tern_runtime::{Agent, RunUnit, StopReason};

#[path = "support/mod.rs"]
mod support;
use support::add_rules;

const LEARN: &str = include_str!("../../rules/bench/learn.soar");
const COUNT: &str = include_str!("../../rules/bench/count.soar");
const EIGHT_PUZZLE: &str = include_str!("../../rules/examples/eight-puzzle.soar");

/// A quiet agent with `source` loaded and the given learning mode.
fn agent_with(name: &str, source: &str, mode: LearningMode) -> Agent {
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    agent.learning_mut().mode = mode;
    agent.seed(1);
    add_rules(&mut agent, name, source);
    agent
}

/// learn.soar with another limit.
fn learn_source(limit: u32) -> String {
    assert!(LEARN.contains("^limit 1000\n"), "learn.soar keeps its limit in one place");
    LEARN.replace("^limit 1000\n", &format!("^limit {limit}\n"))
}

/// Runs an agent to its halt; the decisions of the run.
fn run_to_halt(agent: &mut Agent) -> u64 {
    let before = agent.stats().decisions;
    let outcome = agent.run(RunUnit::Decisions, None);
    assert_eq!(outcome.stop, StopReason::Halted);
    agent.stats().decisions - before
}

fn chunks(agent: &Agent) -> usize {
    agent.productions().count_of(RuleKind::Chunk)
}

/// The chunks learn.soar learns for `limit` situations, as source.
fn learned_chunks(limit: u32) -> String {
    let mut agent = agent_with("learn", &learn_source(limit), LearningMode::Always);
    run_to_halt(&mut agent);
    assert_eq!(chunks(&agent), limit as usize, "one chunk per situation");
    agent.learned_rules_source()
}

fn bench_learning(c: &mut Criterion) {
    let mut group = c.benchmark_group("chunking");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    for limit in [1_000u32, 10_000] {
        let source = learn_source(limit);
        group.throughput(Throughput::Elements(u64::from(limit)));
        for (label, mode) in [("learn", LearningMode::Always), ("justify", LearningMode::Never)] {
            group.bench_function(format!("{label}/{limit}"), |b| {
                b.iter_batched(
                    || agent_with("learn", &source, mode),
                    |mut agent| {
                        black_box(run_to_halt(&mut agent));
                        agent
                    },
                    BatchSize::PerIteration,
                )
            });
        }
    }
    group.finish();
}

fn bench_decisions_after_learning(c: &mut Criterion) {
    assert!(COUNT.contains("^limit 100000)"), "count.soar keeps its limit in one place");
    let count = COUNT.replace("^limit 100000)", "^limit 10000)");
    let learned: Vec<(u32, String)> = [0u32, 1_000, 10_000]
        .into_iter()
        .map(|k| (k, if k == 0 { String::new() } else { learned_chunks(k) }))
        .collect();
    let mut group = c.benchmark_group("chunking");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    // The count agent with the chunks in production memory.
    let with_chunks = |chunk_source: &str| {
        let mut agent = agent_with("chunks", chunk_source, LearningMode::Always);
        add_rules(&mut agent, "count", &count);
        agent
    };
    let decisions = run_to_halt(&mut with_chunks(""));
    group.throughput(Throughput::Elements(decisions));
    for (k, source) in &learned {
        group.bench_function(format!("count-with-chunks/{k}"), |b| {
            b.iter_batched(
                || with_chunks(source),
                |mut agent| {
                    black_box(run_to_halt(&mut agent));
                    agent
                },
                BatchSize::PerIteration,
            )
        });
    }
    // learn.soar again, every situation answered by its chunk.
    for (k, source) in learned.iter().filter(|(k, _)| *k > 0) {
        let rules = learn_source(*k);
        let answering = || {
            let mut agent = agent_with("chunks", source, LearningMode::Always);
            add_rules(&mut agent, "learn", &rules);
            agent
        };
        let mut probe = answering();
        let decisions = run_to_halt(&mut probe);
        assert_eq!(decisions, 2 * u64::from(*k) + 1, "no situation impasses");
        assert_eq!(chunks(&probe), *k as usize, "nothing more is learned");
        group.throughput(Throughput::Elements(decisions));
        group.bench_function(format!("answer-with-chunks/{k}"), |b| {
            b.iter_batched(
                answering,
                |mut agent| {
                    black_box(run_to_halt(&mut agent));
                    agent
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

fn bench_eight_puzzle(c: &mut Criterion) {
    let mut group = c.benchmark_group("chunking");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(5));
    for (label, mode) in [("never", LearningMode::Never), ("always", LearningMode::Always)] {
        group.bench_function(format!("eight-puzzle/{label}"), |b| {
            b.iter_batched(
                || agent_with("eight-puzzle", EIGHT_PUZZLE, mode),
                |mut agent| {
                    black_box(run_to_halt(&mut agent));
                    agent
                },
                BatchSize::PerIteration,
            )
        });
    }
    // The second run of the puzzle, with what the first one learned.
    let relearned = || {
        let mut agent = agent_with("eight-puzzle", EIGHT_PUZZLE, LearningMode::Always);
        run_to_halt(&mut agent);
        agent.init();
        agent.seed(1);
        agent
    };
    group.bench_function("eight-puzzle/relearned", |b| {
        b.iter_batched(
            relearned,
            |mut agent| {
                black_box(run_to_halt(&mut agent));
                agent
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_learning(&mut criterion);
    bench_decisions_after_learning(&mut criterion);
    bench_eight_puzzle(&mut criterion);
    criterion.final_summary();
}

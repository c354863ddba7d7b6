//! `cargo bench -p tern-runtime --bench load`: sourcing generated rule files into an agent,
//! which is what `source` and `tern run` do with a file of productions: parse each command in
//! turn and, for a production, lower it, check it against the rules already loaded (by name
//! and for duplicates) and add it to the agent's network and matcher.
//!
//! * `load/FAMILY/N`: the whole path, from text to a loaded agent, for N rules of one of the
//!   compiler benchmark's four families (`compiler/benches/families/mod.rs`), at 1,000, 10,000
//!   and 100,000 rules. Criterion reports rules per second. The agent is dropped outside the
//!   timing.
//! * `add/FAMILY/N`: the same with the text parsed beforehand (each sample's trees are a
//!   fresh copy, made outside the timing, since the agent keeps them), which leaves the
//!   agent's own work: the compiler's lowering and network, the duplicate check and the
//!   matcher's memories.
//!
//! There is no target here; the compiler's `network` benchmark holds the network's targets.
//! This one shows what a user waits for when a large file is sourced.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{BatchSize, BenchmarkGroup, Criterion, Throughput};
use tern_runtime::{Agent, Loaded};

#[path = "../../compiler/benches/support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[path = "support/mod.rs"]
mod agent_support;
use agent_support::add_rules;

#[path = "../../compiler/benches/families/mod.rs"]
#[allow(dead_code, reason = "the compiler's network builders are not used here")]
mod families;
use families::Family;

const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

/// Sources `text` into a new agent as `source` does, one command at a time.
fn load(text: &str) -> Agent {
    let mut agent = Agent::new();
    add_rules(&mut agent, "the generated rules", text);
    agent
}

/// A group of benchmarks named `GROUP/FAMILY/N`, one for each family and size the command
/// line's filter wants; `bench` sets one up and runs it.
fn each_family(
    criterion: &mut Criterion,
    group: &str,
    mut bench: impl FnMut(&mut BenchmarkGroup<'_, WallTime>, Family, usize, String),
) {
    let mut benchmarks = criterion.benchmark_group(group);
    benchmarks.sample_size(10);
    benchmarks.measurement_time(Duration::from_secs(5));
    for family in Family::ALL {
        for count in SIZES {
            if wanted(&format!("{group}/{}/{count}", family.name())) {
                benchmarks.throughput(Throughput::Elements(count as u64));
                bench(&mut benchmarks, family, count, format!("{}/{count}", family.name()));
            }
        }
    }
    benchmarks.finish();
}

fn bench_load(criterion: &mut Criterion) {
    each_family(criterion, "load", |group, family, count, id| {
        let text = family.source(0, count);
        group.bench_function(id, |bencher| {
            bencher.iter_batched(|| (), |()| load(black_box(&text)), BatchSize::PerIteration);
        });
    });
}

fn bench_add(criterion: &mut Criterion) {
    each_family(criterion, "add", |group, family, count, id| {
        let rules = parse_rules(&family.source(0, count));
        group.bench_function(id, |bencher| {
            bencher.iter_batched(
                || rules.clone(),
                |rules| {
                    let mut agent = Agent::new();
                    for production in rules {
                        let (loaded, _) = agent.add_production(black_box(production));
                        assert!(matches!(loaded, Loaded::Added { .. }), "the rule loads");
                    }
                    agent
                },
                BatchSize::PerIteration,
            );
        });
    });
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_load(&mut criterion);
    bench_add(&mut criterion);
    criterion.final_summary();
}

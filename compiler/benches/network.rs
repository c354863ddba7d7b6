//! `cargo bench -p tern-compiler --bench network`: building Rete networks of many generated
//! rules, in the four families of `families/mod.rs`, each at 1,000, 10,000, 50,000 and
//! 100,000 rules.
//!
//! `build/...` times lowering and adding every rule to a new network (the rules are parsed
//! beforehand; `parse/...` times the parse alone). `compile/...` times the whole way from the
//! text of the rules to their network, each rule lowered and added as soon as it is parsed,
//! as `tern compile` and `source` do. Criterion reports the throughput in rules per second,
//! so the time per rule at 100,000 rules can be compared with the time at 1,000 directly.
//!
//! The two differ in where the trees are when they are lowered. In `compile/`, a rule's tree
//! has just been made, and is in cache. In `build/`, all the trees were made before the
//! timing starts; at 100,000 rules they take 150 to 230 MB, so each is read back from
//! memory, while the 1,000-rule builds read theirs from cache, iteration after iteration.
//!
//! `add-one/...` times lowering and adding one more rule to a network of 100,000 rules of the
//! family (each sample's rule is excised again, outside the timing). Before the timings, the
//! benchmark prints the time per rule of the first and of the last 1,000 rules of one build
//! of 100,000 (`growth/...`), which shows whether adding a rule costs more as the network
//! grows. The memory the networks take is counted by the `network_memory` benchmark, which
//! runs under an instrumented allocator; this one runs under the system allocator, so the
//! counting costs nothing here.
//!
//! Targets: 50,000 rules compile in under a second; the time per rule at 100,000 rules is
//! within 1.5 times the time per rule at 1,000; adding one rule to 100,000 takes at most
//! 20 microseconds.

// The library prints nothing; its benchmark prints the growth figures criterion cannot.
#![allow(clippy::disallowed_macros, reason = "a benchmark prints its growth figures")]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, Criterion, Throughput};
use tern_compiler::{ConstantTable, FunctionSignatures, Network};

#[path = "support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[path = "families/mod.rs"]
mod families;
use families::{Built, Family, add_rule, build, compile};

const SIZES: [usize; 4] = [1_000, 10_000, 50_000, 100_000];

/// Prints, for one build of 100,000 rules of each family, the time per rule of its first
/// and of its last 1,000 rules (the best of five builds each). A term that grows with the
/// network's size shows as a last block slower than the first; the two are built in the
/// same run, from inputs of the same size, so caches favour neither.
fn report_growth(functions: &FunctionSignatures) {
    let (count, block) = (100_000, 1_000);
    for family in Family::ALL {
        let rules = parse_rules(&family.source(0, count));
        let (mut first, mut last) = (Duration::MAX, Duration::MAX);
        for _ in 0..5 {
            let mut built = Built { network: Network::new(), constants: ConstantTable::new() };
            for (index, production) in rules.iter().enumerate() {
                if index == 0 || index == count - block {
                    let start = Instant::now();
                    for production in &rules[index..index + block] {
                        add_rule(&mut built, black_box(production), functions);
                    }
                    let elapsed = start.elapsed();
                    if index == 0 {
                        first = first.min(elapsed);
                    } else {
                        last = last.min(elapsed);
                    }
                } else if index < block || index > count - block {
                    continue;
                } else {
                    add_rule(&mut built, production, functions);
                }
            }
            drop(black_box(built));
        }
        let per_rule = |time: Duration| time.as_secs_f64() * 1e9 / block as f64;
        println!(
            "growth/{}: rules 1-{block}: {:.0} ns per rule; rules {}-{count}: {:.0} ns per \
             rule ({:.2}x)",
            family.name(),
            per_rule(first),
            count - block + 1,
            per_rule(last),
            per_rule(last) / per_rule(first),
        );
    }
}

fn bench_parse(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("parse");
    group.sample_size(10);
    for family in Family::ALL {
        let count = 50_000;
        if !wanted(&format!("parse/{}/{count}", family.name())) {
            continue;
        }
        let source = family.source(0, count);
        group.throughput(Throughput::Elements(count as u64));
        group.bench_function(format!("{}/{count}", family.name()), |bencher| {
            bencher.iter(|| tern_grammar::parse(black_box(&source)));
        });
    }
    group.finish();
}

/// One group of whole-network timings, at every size of every family: `prepare` makes a
/// network's input outside the timing, and `make` is timed building the network from it.
fn bench_networks<Input>(
    criterion: &mut Criterion,
    name: &str,
    prepare: impl Fn(Family, usize) -> Input,
    make: impl Fn(&Input) -> Built,
) {
    let mut group = criterion.benchmark_group(name);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    for family in Family::ALL {
        for count in SIZES {
            if !wanted(&format!("{name}/{}/{count}", family.name())) {
                continue;
            }
            let input = prepare(family, count);
            group.throughput(Throughput::Elements(count as u64));
            group.bench_function(format!("{}/{count}", family.name()), |bencher| {
                bencher.iter_batched(|| (), |()| make(black_box(&input)), BatchSize::PerIteration);
            });
        }
    }
    group.finish();
}

fn bench_add_one(criterion: &mut Criterion, functions: &FunctionSignatures) {
    let mut group = criterion.benchmark_group("add-one");
    let count = 100_000;
    for family in Family::ALL {
        if !wanted(&format!("add-one/{}/{count}", family.name())) {
            continue;
        }
        let rules = parse_rules(&family.source(0, count));
        let mut built = build(&rules, functions);
        // Rules the network does not have yet, added and excised one at a time.
        let extra = parse_rules(&family.source(count, 1_000));
        let mut next = 0;
        group.bench_function(format!("{}/{count}", family.name()), |bencher| {
            bencher.iter_custom(|iterations| {
                let mut total = Duration::ZERO;
                for _ in 0..iterations {
                    let production = &extra[next % extra.len()];
                    next += 1;
                    let start = Instant::now();
                    let id = add_rule(&mut built, black_box(production), functions);
                    total += start.elapsed();
                    built.network.excise(id).expect("the rule was just added");
                }
                total
            });
        });
    }
    group.finish();
}

fn main() {
    let functions = FunctionSignatures::new();
    if wanted("growth") {
        report_growth(&functions);
    }
    let mut criterion = Criterion::default().configure_from_args();
    bench_parse(&mut criterion);
    bench_networks(
        &mut criterion,
        "build",
        |family, count| parse_rules(&family.source(0, count)),
        |rules| build(rules, &functions),
    );
    bench_networks(
        &mut criterion,
        "compile",
        |family, count| family.source(0, count),
        |source| compile(source, &functions),
    );
    bench_add_one(&mut criterion, &functions);
    criterion.final_summary();
}

//! `cargo bench -p tern-compiler`: building Rete networks of many generated rules.
//!
//! Three families of rules, each at 1,000, 10,000, 50,000 and 100,000 rules:
//!
//! * `shared-prefix`: every rule starts with the same three conditions and ends with a
//!   condition on a constant of its own, so all of them share one prefix of join nodes;
//! * `distinct-attribute`: every rule tests an attribute of its own, so each has its own alpha
//!   memory under a shared state join;
//! * `relational`: every rule tests `^count { > K }` with a K of its own;
//! * `same-conditions`: every rule has the same conditions and actions of its own, so all of
//!   their production nodes hang from one node (telling a new rule from a duplicate there is
//!   a hashed lookup, not a comparison with each of them).
//!
//! `build/...` times lowering and adding every rule to a new network (the rules are parsed
//! beforehand; `parse/...` times the parse alone). Criterion reports the throughput in rules
//! per second, so the time per rule at 100,000 rules can be compared with the time at 1,000
//! directly. `add-one/...` times lowering and adding one more rule to a network of 100,000
//! rules of the family (each sample's rule is excised again, outside the timing). Before the
//! timings, the benchmark prints the memory the network takes per rule, counted by an
//! instrumented global allocator, and the time per rule of the first and of the last 1,000
//! rules of one build of 100,000 (`growth/...`), which shows whether adding a rule costs more
//! as the network grows.
//!
//! Targets: 50,000 rules build in under a second; the time per rule at 100,000 rules is
//! within 1.5 times the time per rule at 1,000; adding one rule to 100,000 takes at most
//! 20 microseconds.

// The library prints nothing; its benchmark prints the memory figures criterion cannot.
#![allow(clippy::disallowed_macros, reason = "a benchmark prints its memory figures")]

use std::alloc::System;
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, Criterion, Throughput};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use tern_compiler::{ConstantTable, FunctionSignatures, LowerContext, Network, lower_production};
use tern_grammar::ast::Production;

#[path = "support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[global_allocator]
static ALLOCATOR: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

const SIZES: [usize; 4] = [1_000, 10_000, 50_000, 100_000];

#[derive(Debug, Clone, Copy)]
enum Family {
    SharedPrefix,
    DistinctAttribute,
    Relational,
    SameConditions,
}

impl Family {
    const ALL: [Family; 4] = [
        Family::SharedPrefix,
        Family::DistinctAttribute,
        Family::Relational,
        Family::SameConditions,
    ];

    fn name(self) -> &'static str {
        match self {
            Family::SharedPrefix => "shared-prefix",
            Family::DistinctAttribute => "distinct-attribute",
            Family::Relational => "relational",
            Family::SameConditions => "same-conditions",
        }
    }

    /// The text of rule number `index` of the family.
    fn rule(self, index: usize, out: &mut String) {
        let _ = match self {
            Family::SharedPrefix => writeln!(
                out,
                "sp {{prefix*{index}\n   (state <s> ^name bench ^item <i>)\n   (<i> ^part <p>)\n   (<p> ^kind k{index})\n-->\n   (<s> ^found k{index})\n}}"
            ),
            Family::DistinctAttribute => writeln!(
                out,
                "sp {{attribute*{index}\n   (state <s> ^name bench)\n   (<s> ^attr{index} <v>)\n-->\n   (<s> ^seen <v>)\n}}"
            ),
            Family::Relational => writeln!(
                out,
                "sp {{relational*{index}\n   (state <s> ^name bench)\n   (<s> ^count {{ > {index} }})\n-->\n   (<s> ^above {index})\n}}"
            ),
            Family::SameConditions => writeln!(
                out,
                "sp {{same*{index}\n   (state <s> ^name bench ^item <i>)\n-->\n   (<s> ^out v{index})\n}}"
            ),
        };
    }

    fn source(self, first: usize, count: usize) -> String {
        let mut source = String::with_capacity(count * 120);
        for index in first..first + count {
            self.rule(index, &mut source);
        }
        source
    }
}

/// A network and the constants its rules interned.
struct Built {
    network: Network,
    constants: ConstantTable,
}

fn build(rules: &[Production], functions: &FunctionSignatures) -> Built {
    let mut built = Built { network: Network::new(), constants: ConstantTable::new() };
    for production in rules {
        add_rule(&mut built, production, functions);
    }
    built
}

fn add_rule(
    built: &mut Built,
    production: &Production,
    functions: &FunctionSignatures,
) -> tern_compiler::ProductionId {
    let mut context =
        LowerContext { constants: &mut built.constants, functions, identifiers: None };
    let rule = lower_production(production, &mut context).rule.expect("the rule compiles");
    built.network.add(rule).expect("the rule is new").production
}

/// Prints what a network of 100,000 rules of each family takes, per rule.
fn report_memory(functions: &FunctionSignatures) {
    let count = 100_000;
    for family in Family::ALL {
        let rules = parse_rules(&family.source(0, count));
        let region = Region::new(ALLOCATOR);
        let built = build(&rules, functions);
        let change = region.change();
        // A reallocation counts its growth as allocated and its shrinking as deallocated.
        let live = change.bytes_allocated as isize - change.bytes_deallocated as isize;
        println!(
            "memory/{}: {count} rules, {} beta nodes, {} alpha memories: {} bytes per rule \
             (network, rule IR and constants), {:.1} allocations per rule",
            family.name(),
            built.network.node_count(),
            built.network.alpha_memory_count(),
            live / count as isize,
            change.allocations as f64 / count as f64,
        );
        drop(black_box(built));
    }
}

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

fn bench_build(criterion: &mut Criterion, functions: &FunctionSignatures) {
    let mut group = criterion.benchmark_group("build");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    for family in Family::ALL {
        for count in SIZES {
            if !wanted(&format!("build/{}/{count}", family.name())) {
                continue;
            }
            let rules = parse_rules(&family.source(0, count));
            group.throughput(Throughput::Elements(count as u64));
            group.bench_function(format!("{}/{count}", family.name()), |bencher| {
                bencher.iter_batched(
                    || (),
                    |()| build(black_box(&rules), functions),
                    BatchSize::PerIteration,
                );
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
    if wanted("memory") {
        report_memory(&functions);
    }
    if wanted("growth") {
        report_growth(&functions);
    }
    let mut criterion = Criterion::default().configure_from_args();
    bench_parse(&mut criterion);
    bench_build(&mut criterion, &functions);
    bench_add_one(&mut criterion, &functions);
    criterion.final_summary();
}

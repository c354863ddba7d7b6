//! `cargo bench -p tern-runtime`: the matcher driven directly (network, matcher, working memory
//! and symbols, as runtime/tests/matcher_oracle.rs drives them), not through the decision
//! cycle.
//!
//! The counting state is `S1` with `^superstate nil`, `^name count` and `^count C`, matched by
//! the three rules of a counting agent (propose, apply and an elaboration). One step of the
//! churn removes `(S1 ^count C)` and adds `(S1 ^count C+1)`: two WME changes, each followed by
//! what the decision cycle asks of the matcher (new matches taken and fired, cancellations and
//! retractions taken). The count runs through 0..100,000 and starts again.
//!
//! * `churn/FAMILY/N`: the churn with N extra rules of one family: `absent-attribute` (a
//!   condition on an attribute that never exists, joined below the shared `^count` join),
//!   `relational-never` (`^count { > K }` with K above every count), `constant-never`
//!   (`^count K` with a K the count never takes) and `constant-once` (`^count K` with K in
//!   0..N, so each rule matches once per run of the counter). Target: for every family the
//!   cost per WME change at 100,000 rules is within twice the cost at 0 rules.
//! * `throughput/counting-state`: the churn with no extra rules, in WME changes per second.
//!   Target: at least 2 million.
//! * `live-add/...`: adding one rule (lowering included) to a network of 100,000 rules with
//!   10,000 WMEs present; each sample's rule is excised again outside the timing. `no-match`
//!   finds nothing, `ten-matches` finds ten instantiations. Target: at most 20 microseconds
//!   plus the work of the matches found.
//!
//! The bytes per rule of the network and the matcher at 100,000 rules of each family are
//! counted by `matcher_memory`, under an instrumented allocator; this benchmark runs under the
//! system allocator, so the counting costs nothing here. Both drive the `World` of
//! `matcher_world/mod.rs`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput};
use tern_grammar::ast::Production;

#[path = "../../compiler/benches/support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[path = "matcher_world/mod.rs"]
mod matcher_world;
use matcher_world::{Family, World};

fn bench_churn(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("churn");
    group.throughput(Throughput::Elements(2));
    if wanted("churn/no-extra-rules/0") {
        let mut baseline = World::counting();
        group.bench_function("no-extra-rules/0", |bencher| bencher.iter(|| baseline.step()));
    }
    for family in Family::ALL {
        for count in [1_000, 10_000, 100_000] {
            if !wanted(&format!("churn/{}/{count}", family.name())) {
                continue;
            }
            let mut world = World::with_rules(family, count);
            group.bench_function(format!("{}/{count}", family.name()), |bencher| {
                bencher.iter(|| world.step());
            });
        }
    }
    group.finish();
}

fn bench_throughput(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("throughput");
    let steps = 10_000;
    group.throughput(Throughput::Elements(2 * steps));
    let mut world = World::counting();
    group.bench_function("counting-state", |bencher| {
        bencher.iter(|| {
            for _ in 0..steps {
                world.step();
            }
        });
    });
    group.finish();
}

fn bench_live_add(criterion: &mut Criterion) {
    if !wanted("live-add/no-match/100000") && !wanted("live-add/ten-matches/100000") {
        return;
    }
    let mut group = criterion.benchmark_group("live-add");
    let mut rules = Family::AbsentAttribute.source(25_000);
    rules.push_str(&Family::RelationalNever.source(25_000));
    rules.push_str(&Family::ConstantNever.source(25_000));
    rules.push_str(&Family::ConstantOnce.source(25_000));
    let mut world = World::counting();
    for production in parse_rules(&rules) {
        world.add_rule(&production);
    }
    world.add_items();
    assert!(world.memory.len() >= 10_000, "the network has 10,000 WMEs to match");
    // A rule that shares the `^item` join, so new rules add one join and a production node.
    for production in parse_rules(
        "sp {items*any (state <s> ^name count ^item <i>) (<i> ^a0 <v>) --> (<s> ^any <v>)}",
    ) {
        world.add_rule(&production);
    }
    world.settle();
    // For attribute a0, the values 0..100 occur ten times each (item * 1 % 100 over 1,000
    // items); no item has an a3 of 1,000 or more.
    /// The value the n-th added rule tests for.
    type ValueOf = fn(usize) -> usize;
    let kinds: [(&str, &str, ValueOf); 2] =
        [("no-match", "a3", |n| 1_000 + n), ("ten-matches", "a0", |n| n % 100)];
    for (name, attr, value_of) in kinds {
        let extra: Vec<Production> = (0..100)
            .flat_map(|n| {
                let value = value_of(n);
                parse_rules(&format!(
                    "sp {{items*new*{name}*{n} (state <s> ^name count ^item <i>) (<i> ^{attr} {value}) --> (<s> ^new <i>)}}"
                ))
            })
            .collect();
        let mut next = 0;
        group.bench_function(format!("{name}/100000"), |bencher| {
            bencher.iter_custom(|iterations| {
                let mut total = Duration::ZERO;
                for _ in 0..iterations {
                    let production = &extra[next % extra.len()];
                    next += 1;
                    let start = Instant::now();
                    let id = world.add_rule(black_box(production));
                    total += start.elapsed();
                    world.settle();
                    world.excise_rule(id);
                    world.settle();
                }
                total
            });
        });
    }
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_throughput(&mut criterion);
    bench_churn(&mut criterion);
    bench_live_add(&mut criterion);
    criterion.final_summary();
}

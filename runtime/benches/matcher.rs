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
//! * Before the timings, the bytes per rule of the network and the matcher at 100,000 rules of
//!   each family, counted by an instrumented global allocator.

// The runtime prints nothing; its benchmark prints the memory figures criterion cannot.
#![allow(clippy::disallowed_macros, reason = "a benchmark prints its memory figures")]

use std::alloc::System;
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use tern_compiler::symbols::Symbol;
use tern_compiler::{LowerContext, Network, ProductionId, lower_production};
use tern_grammar::ast::Production;
use tern_runtime::rete::{Context, Matcher};

#[path = "../../compiler/benches/support/mod.rs"]
mod support;
use support::{parse_rules, wanted};
use tern_runtime::rhs::RhsFunctions;
use tern_runtime::symbols::SymbolTable;
use tern_runtime::wm::{WmeId, WorkingMemory};

#[global_allocator]
static ALLOCATOR: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// How many values the count runs through before it starts again.
const COUNT_VALUES: usize = 100_000;

const COUNTING_RULES: &str = "
sp {count*propose
   (state <s> ^name count ^count <c>)
-->
   (<s> ^operator <o> +)
   (<o> ^name increment)
}
sp {count*apply
   (state <s> ^operator <o> ^count <c>)
   (<o> ^name increment)
-->
   (<s> ^count <c> - ^count (+ <c> 1))
}
sp {count*elaborate*big
   (state <s> ^name count ^count { > 10 <c> })
-->
   (<s> ^big <c>)
}
";

#[derive(Debug, Clone, Copy)]
enum Family {
    AbsentAttribute,
    RelationalNever,
    ConstantNever,
    ConstantOnce,
}

impl Family {
    const ALL: [Family; 4] = [
        Family::AbsentAttribute,
        Family::RelationalNever,
        Family::ConstantNever,
        Family::ConstantOnce,
    ];

    fn name(self) -> &'static str {
        match self {
            Family::AbsentAttribute => "absent-attribute",
            Family::RelationalNever => "relational-never",
            Family::ConstantNever => "constant-never",
            Family::ConstantOnce => "constant-once",
        }
    }

    fn source(self, count: usize) -> String {
        let mut source = String::with_capacity(count * 100);
        for index in 0..count {
            let _ = match self {
                Family::AbsentAttribute => writeln!(
                    source,
                    "sp {{absent*{index} (state <s> ^name count ^count <c>) (<s> ^absent{index} <c>) --> (<s> ^seen <c>)}}"
                ),
                Family::RelationalNever => writeln!(
                    source,
                    "sp {{relational*{index} (state <s> ^name count) (<s> ^count {{ > {} }}) --> (<s> ^above {index})}}",
                    COUNT_VALUES + index
                ),
                Family::ConstantNever => writeln!(
                    source,
                    "sp {{never*{index} (state <s> ^name count) (<s> ^count -{}) --> (<s> ^never {index})}}",
                    index + 1
                ),
                Family::ConstantOnce => writeln!(
                    source,
                    "sp {{once*{index} (state <s> ^name count) (<s> ^count {index}) --> (<s> ^once {index})}}"
                ),
            };
        }
        source
    }
}

/// The matcher and everything it reads.
struct World {
    network: Network,
    matcher: Matcher,
    memory: WorkingMemory,
    symbols: SymbolTable,
    functions: RhsFunctions,
    state: Symbol,
    count_attr: Symbol,
    counts: Vec<Symbol>,
    count: usize,
    count_wme: WmeId,
    fired: u32,
}

impl World {
    /// The counting state and its three rules.
    fn counting() -> World {
        let mut symbols = SymbolTable::new();
        let state = symbols.identifiers.make(b'S', 1);
        symbols.identifiers.get_mut(state).expect("the state exists").is_goal = true;
        let count_attr = symbols.constants.symbol("count");
        let counts = (0..COUNT_VALUES as i64).map(|v| symbols.constants.integer(v)).collect();
        let mut world = World {
            network: Network::new(),
            matcher: Matcher::new(),
            memory: WorkingMemory::new(),
            symbols,
            functions: RhsFunctions::new(),
            state,
            count_attr,
            counts,
            count: 0,
            count_wme: WmeId(0),
            fired: 0,
        };
        for production in parse_rules(COUNTING_RULES) {
            world.add_rule(&production);
        }
        let superstate = world.symbols.constants.symbol("superstate");
        let nil = world.symbols.constants.symbol("nil");
        let name = world.symbols.constants.symbol("name");
        let count_name = world.symbols.constants.symbol("count");
        world.add_wme(state, superstate, nil);
        world.add_wme(state, name, count_name);
        world.count_wme = world.add_wme(state, count_attr, world.counts[0]);
        world.settle();
        world
    }

    fn add_rule(&mut self, production: &Production) -> ProductionId {
        let mut context = LowerContext {
            constants: &mut self.symbols.constants,
            functions: self.functions.signatures(),
            identifiers: None,
        };
        let rule = lower_production(production, &mut context).rule.expect("the rule compiles");
        let added = self.network.add(rule).expect("the rule is new");
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_production(context, &added);
        added.production
    }

    fn excise_rule(&mut self, production: ProductionId) {
        let excised = self.network.excise(production).expect("a live rule");
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.excise_production(context, &excised);
    }

    fn add_wme(&mut self, id: Symbol, attr: Symbol, value: Symbol) -> WmeId {
        let wme = self.memory.add(id, attr, value, false);
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_wme(context, wme);
        wme
    }

    fn remove_wme(&mut self, wme: WmeId) {
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.remove_wme(context, wme);
        self.memory.remove(wme);
    }

    /// What the decision cycle asks of the matcher after a change.
    fn settle(&mut self) {
        for created in self.matcher.take_created() {
            self.fired = self.fired.wrapping_add(1);
            self.matcher.fire(created, self.fired);
        }
        black_box(self.matcher.take_cancelled());
        black_box(self.matcher.take_retractions());
    }

    /// One step of the churn: two WME changes.
    fn step(&mut self) {
        self.remove_wme(self.count_wme);
        self.settle();
        self.count = (self.count + 1) % COUNT_VALUES;
        self.count_wme = self.add_wme(self.state, self.count_attr, self.counts[self.count]);
        self.settle();
    }

    fn with_rules(family: Family, count: usize) -> World {
        let mut world = World::counting();
        for production in parse_rules(&family.source(count)) {
            world.add_rule(&production);
        }
        world.settle();
        world
    }

    /// Ten thousand WMEs beside the counting state: 1,000 items of 9 attributes each.
    fn add_items(&mut self) {
        let item_attr = self.symbols.constants.symbol("item");
        let attrs: Vec<Symbol> =
            (0..9).map(|k| self.symbols.constants.symbol(&format!("a{k}"))).collect();
        for item in 0..1_000 {
            let id = self.symbols.identifiers.make(b'I', 1);
            self.add_wme(self.state, item_attr, id);
            for (k, &attr) in attrs.iter().enumerate() {
                let value = self.symbols.constants.integer(((item * (k + 1)) % 100) as i64);
                self.add_wme(id, attr, value);
            }
        }
        self.settle();
    }
}

fn report_memory() {
    let count = 100_000;
    for family in Family::ALL {
        let rules = parse_rules(&family.source(count));
        let mut world = World::counting();
        let region = Region::new(ALLOCATOR);
        for production in &rules {
            world.add_rule(production);
        }
        world.settle();
        let change = region.change();
        // A reallocation counts its growth as allocated and its shrinking as deallocated.
        let live = change.bytes_allocated as isize - change.bytes_deallocated as isize;
        println!(
            "memory/{}: {count} rules: {} bytes per rule (network, rule IR, constants and the \
             matcher's state)",
            family.name(),
            live / count as isize,
        );
        drop(black_box(world));
    }
}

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
    if wanted("memory") {
        report_memory();
    }
    let mut criterion = Criterion::default().configure_from_args();
    bench_throughput(&mut criterion);
    bench_churn(&mut criterion);
    bench_live_add(&mut criterion);
    criterion.final_summary();
}

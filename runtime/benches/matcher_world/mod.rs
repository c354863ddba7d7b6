//! The matcher benchmarks' world (`matcher` times it, `matcher_memory` counts what it
//! takes): a counting state matched by the three rules of a counting agent, driven through
//! the network, the matcher and working memory directly, and the families of extra rules.

use std::fmt::Write as _;
use std::hint::black_box;

use tern_compiler::symbols::Symbol;
use tern_compiler::{LowerContext, Network, ProductionId, lower_production};
use tern_grammar::ast::Production;
use tern_runtime::rete::{Context, Matcher};
use tern_runtime::rhs::RhsFunctions;
use tern_runtime::symbols::SymbolTable;
use tern_runtime::wm::{WmeId, WorkingMemory};

use super::support::parse_rules;

/// How many values the count runs through before it starts again.
pub const COUNT_VALUES: usize = 100_000;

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
pub enum Family {
    AbsentAttribute,
    RelationalNever,
    ConstantNever,
    ConstantOnce,
}

impl Family {
    pub const ALL: [Family; 4] = [
        Family::AbsentAttribute,
        Family::RelationalNever,
        Family::ConstantNever,
        Family::ConstantOnce,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Family::AbsentAttribute => "absent-attribute",
            Family::RelationalNever => "relational-never",
            Family::ConstantNever => "constant-never",
            Family::ConstantOnce => "constant-once",
        }
    }

    pub fn source(self, count: usize) -> String {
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
pub struct World {
    network: Network,
    matcher: Matcher,
    pub memory: WorkingMemory,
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
    pub fn counting() -> World {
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

    pub fn add_rule(&mut self, production: &Production) -> ProductionId {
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

    pub fn excise_rule(&mut self, production: ProductionId) {
        let excised = self.network.excise(production).expect("a live rule");
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.excise_production(context, &excised);
    }

    pub fn add_wme(&mut self, id: Symbol, attr: Symbol, value: Symbol) -> WmeId {
        let wme = self.memory.add(id, attr, value, false);
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_wme(context, wme);
        wme
    }

    pub fn remove_wme(&mut self, wme: WmeId) {
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.remove_wme(context, wme);
        self.memory.remove(wme);
    }

    /// What the decision cycle asks of the matcher after a change.
    pub fn settle(&mut self) {
        for created in self.matcher.take_created() {
            self.fired = self.fired.wrapping_add(1);
            self.matcher.fire(created, self.fired);
        }
        black_box(self.matcher.take_cancelled());
        black_box(self.matcher.take_retractions());
    }

    /// One step of the churn: two WME changes.
    pub fn step(&mut self) {
        self.remove_wme(self.count_wme);
        self.settle();
        self.count = (self.count + 1) % COUNT_VALUES;
        self.count_wme = self.add_wme(self.state, self.count_attr, self.counts[self.count]);
        self.settle();
    }

    pub fn with_rules(family: Family, count: usize) -> World {
        let mut world = World::counting();
        for production in parse_rules(&family.source(count)) {
            world.add_rule(&production);
        }
        world.settle();
        world
    }

    /// Ten thousand WMEs beside the counting state: 1,000 items of 9 attributes each.
    pub fn add_items(&mut self) {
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

//! The incremental matcher against an obviously correct one.
//!
//! Random rules (joins, constants, relations, disjunctions, negations, conjunctive negations)
//! and random sequences of WME additions and removals, rule additions and excises. After every
//! step, the match set the Rete keeps must equal the one a nested-loop evaluation of the same
//! rules over the same WMEs finds.
//!
//! `TERN_ORACLE_CASES` sets the number of cases (default 1000).

use std::collections::BTreeMap;

use proptest::prelude::*;
use smallvec::smallvec;
use tern_compiler::ir::{Condition, Field, FieldTest, Rule, Triple, VarId};
use tern_compiler::network::ProductionId;
use tern_compiler::symbols::Symbol;
use tern_compiler::{
    Arity, FunctionSignatures, FunctionUse, LowerContext, Network, lower_production,
};
use tern_grammar::Span;
use tern_grammar::ast::{self, Relation};
use tern_runtime::rete::{Context, Matcher};
use tern_runtime::symbols::SymbolTable;
use tern_runtime::wm::{WmeId, WorkingMemory};

// ---------------------------------------------------------------------------------------------
// Random rules, built as syntax trees so that lowering is exercised too
// ---------------------------------------------------------------------------------------------

const ATTRS: [&str; 3] = ["a", "b", "c"];
const SYMBOLS: [&str; 3] = ["x", "y", "z"];

fn span() -> Span {
    Span::SYNTHETIC
}

fn var(name: &str) -> ast::Variable {
    ast::Variable { name: name.into(), span: span() }
}

fn constant_value(choice: u32) -> ast::ConstantValue {
    match choice % 6 {
        0..=2 => ast::ConstantValue::Symbol(SYMBOLS[(choice % 3) as usize].into()),
        3 => ast::ConstantValue::Integer(i64::from(choice % 4)),
        4 => ast::ConstantValue::Integer(i64::from(choice % 3) + 1),
        _ => ast::ConstantValue::Float(f64::from(choice % 4) + 0.5),
    }
}

fn constant(choice: u32) -> ast::Constant {
    ast::Constant { value: constant_value(choice), span: span() }
}

fn relation(choice: u32) -> Relation {
    [
        Relation::NotEqual,
        Relation::Less,
        Relation::Greater,
        Relation::LessOrEqual,
        Relation::GreaterOrEqual,
        Relation::SameType,
    ][(choice % 6) as usize]
}

/// A little deterministic generator fed by proptest's numbers.
struct Draw<'a> {
    numbers: &'a [u32],
    at: usize,
}

impl Draw<'_> {
    fn next(&mut self) -> u32 {
        let value = self.numbers.get(self.at % self.numbers.len().max(1)).copied().unwrap_or(0);
        self.at += 1;
        value.wrapping_mul(2_654_435_761).rotate_left((self.at % 31) as u32) ^ (self.at as u32)
    }

    fn below(&mut self, bound: u32) -> u32 {
        self.next() % bound.max(1)
    }
}

struct RuleBuilder {
    bound: Vec<String>,
    next_var: u32,
}

impl RuleBuilder {
    fn fresh(&mut self) -> String {
        self.next_var += 1;
        format!("v{}", self.next_var)
    }

    fn value_test(&mut self, draw: &mut Draw<'_>, allow_bind: bool) -> ast::Test {
        match draw.below(8) {
            0 | 1 => ast::Test::Constant(constant(draw.next())),
            2 if !self.bound.is_empty() => {
                let name = self.bound[draw.below(self.bound.len() as u32) as usize].clone();
                ast::Test::Variable(var(&name))
            }
            3 if !self.bound.is_empty() => {
                let name = self.bound[draw.below(self.bound.len() as u32) as usize].clone();
                ast::Test::Relation {
                    relation: relation(draw.next()),
                    operand: ast::Operand::Variable(var(&name)),
                    span: span(),
                }
            }
            4 => ast::Test::Relation {
                relation: relation(draw.next()),
                operand: ast::Operand::Constant(constant(draw.next())),
                span: span(),
            },
            5 => ast::Test::Disjunction {
                constants: vec![constant(draw.next()), constant(draw.next())],
                span: span(),
            },
            6 if allow_bind => {
                // A conjunction that binds a new variable and tests it.
                let name = self.fresh();
                let test = ast::Test::Relation {
                    relation: relation(draw.next()),
                    operand: ast::Operand::Constant(constant(draw.next())),
                    span: span(),
                };
                self.bound.push(name.clone());
                ast::Test::Conjunction {
                    tests: vec![ast::Test::Variable(var(&name)), test],
                    span: span(),
                }
            }
            _ if allow_bind => {
                let name = self.fresh();
                self.bound.push(name.clone());
                ast::Test::Variable(var(&name))
            }
            _ => ast::Test::Constant(constant(draw.next())),
        }
    }

    fn attr_test(&mut self, draw: &mut Draw<'_>) -> ast::Test {
        match draw.below(6) {
            0 => ast::Test::Disjunction {
                constants: vec![
                    ast::Constant { value: ast::ConstantValue::Symbol("a".into()), span: span() },
                    ast::Constant { value: ast::ConstantValue::Symbol("b".into()), span: span() },
                ],
                span: span(),
            },
            _ => ast::Test::Constant(ast::Constant {
                value: ast::ConstantValue::Symbol(ATTRS[draw.below(3) as usize].into()),
                span: span(),
            }),
        }
    }

    fn block(&mut self, draw: &mut Draw<'_>, id: &str, allow_bind: bool) -> ast::ConditionBlock {
        let attr = self.attr_test(draw);
        let value = self.value_test(draw, allow_bind);
        ast::ConditionBlock {
            goal_kind: None,
            id: ast::Test::Variable(var(id)),
            attributes: vec![ast::AttributeTest {
                negated: false,
                path: smallvec![attr],
                values: smallvec![ast::ValueTest {
                    value: ast::Value::Test(value),
                    acceptable: false,
                    span: span(),
                }],
                span: span(),
            }],
            span: span(),
        }
    }

    /// Variables bound so far that hold identifiers (those in identifier or value positions
    /// that can link further).
    fn pick_id(&self, draw: &mut Draw<'_>) -> String {
        self.bound[draw.below(self.bound.len() as u32) as usize].clone()
    }
}

fn random_rule(name: &str, draw: &mut Draw<'_>) -> ast::Production {
    let mut builder = RuleBuilder { bound: vec!["s".into()], next_var: 0 };
    let mut conditions = Vec::new();
    let first = builder.block(draw, "s", true);
    conditions.push(ast::Condition::Positive(ast::ConditionBlock {
        goal_kind: Some(ast::GoalKind::State),
        ..first
    }));
    let count = 1 + draw.below(4);
    for _ in 0..count {
        match draw.below(10) {
            0 | 1 => {
                let id = builder.pick_id(draw);
                let saved = builder.bound.clone();
                let block = builder.block(draw, &id, true);
                builder.bound = saved;
                conditions.push(ast::Condition::Negative { block, span: span() });
            }
            2 => {
                let id = builder.pick_id(draw);
                let saved = builder.bound.clone();
                let mut inner = Vec::new();
                let link = builder.fresh();
                builder.bound.push(link.clone());
                inner.push(ast::Condition::Positive(ast::ConditionBlock {
                    goal_kind: None,
                    id: ast::Test::Variable(var(&id)),
                    attributes: vec![ast::AttributeTest {
                        negated: false,
                        path: smallvec![builder.attr_test(draw)],
                        values: smallvec![ast::ValueTest {
                            value: ast::Value::Test(ast::Test::Variable(var(&link))),
                            acceptable: false,
                            span: span(),
                        }],
                        span: span(),
                    }],
                    span: span(),
                }));
                let second_id = if draw.below(2) == 0 { link.clone() } else { id.clone() };
                let block = builder.block(draw, &second_id, true);
                if draw.below(3) == 0 {
                    inner.push(ast::Condition::Negative { block, span: span() });
                } else {
                    inner.push(ast::Condition::Positive(block));
                }
                builder.bound = saved;
                conditions.push(ast::Condition::Group {
                    negated: true,
                    conditions: inner,
                    span: span(),
                });
            }
            _ => {
                let id = builder.pick_id(draw);
                let block = builder.block(draw, &id, true);
                conditions.push(ast::Condition::Positive(block));
            }
        }
    }
    ast::Production {
        name: ast::Name { text: name.into(), span: span() },
        doc: None,
        flags: Vec::new(),
        conditions,
        actions: vec![ast::Action::Make(ast::MakeAction {
            id: ast::RhsValue::Variable(var("s")),
            attributes: vec![ast::RhsAttribute {
                path: smallvec![ast::RhsValue::Constant(constant(0))],
                values: smallvec![ast::RhsValueItem {
                    value: ast::RhsValue::Constant(constant(1)),
                    preferences: Vec::new(),
                    span: span(),
                }],
                span: span(),
            }],
            span: span(),
        })],
        span: span(),
    }
}

// ---------------------------------------------------------------------------------------------
// The naive matcher
// ---------------------------------------------------------------------------------------------

type Bindings = BTreeMap<VarId, Symbol>;

struct Naive<'a> {
    symbols: &'a SymbolTable,
    wmes: Vec<(WmeId, tern_runtime::wm::Wme)>,
}

impl Naive<'_> {
    fn field_ok(&self, tests: &[FieldTest], value: Symbol, bindings: &mut Bindings) -> bool {
        // Equalities bind or check; relations need their variable bound (checked after).
        for test in tests {
            match test {
                FieldTest::Variable(var) => match bindings.get(var) {
                    Some(&bound) if bound != value => return false,
                    Some(_) => {}
                    None => {
                        bindings.insert(*var, value);
                    }
                },
                FieldTest::Constant(symbol) if *symbol != value => return false,
                FieldTest::Disjunction(choices) if !choices.contains(&value) => return false,
                FieldTest::RelationToConstant(relation, symbol)
                    if !holds(*relation, value, *symbol, self.symbols) =>
                {
                    return false;
                }
                FieldTest::Goal if !self.symbols.identifiers.is_goal(value) => return false,
                _ => {}
            }
        }
        true
    }

    fn relations_ok(
        &self,
        triple: &Triple,
        wme: &tern_runtime::wm::Wme,
        bindings: &Bindings,
    ) -> bool {
        Field::ALL.into_iter().all(|field| {
            triple.field(field).iter().all(|test| match test {
                FieldTest::RelationToVariable(relation, var) => match bindings.get(var) {
                    Some(&other) => holds(*relation, wme.field(field), other, self.symbols),
                    None => false,
                },
                _ => true,
            })
        })
    }

    fn triple_matches(
        &self,
        triple: &Triple,
        wme: &tern_runtime::wm::Wme,
        bindings: &mut Bindings,
    ) -> bool {
        wme.acceptable == triple.acceptable
            && self.field_ok(&triple.id, wme.id, bindings)
            && self.field_ok(&triple.attr, wme.attr, bindings)
            && self.field_ok(&triple.value, wme.value, bindings)
    }

    /// All ways the positive conditions match, with the WME of each (by condition index),
    /// keeping those for which every relation and negation holds.
    fn matches(&self, rule: &Rule) -> Vec<Vec<u64>> {
        let positives: Vec<(usize, &Triple)> = rule
            .conditions
            .iter()
            .enumerate()
            .filter_map(|(index, c)| match c {
                Condition::Positive(t) => Some((index, t)),
                _ => None,
            })
            .collect();
        let mut found = Vec::new();
        let mut chosen = Vec::new();
        self.enumerate(rule, &positives, 0, &mut Bindings::new(), &mut chosen, &mut found);
        found
    }

    fn enumerate(
        &self,
        rule: &Rule,
        positives: &[(usize, &Triple)],
        at: usize,
        bindings: &mut Bindings,
        chosen: &mut Vec<(WmeId, tern_runtime::wm::Wme)>,
        found: &mut Vec<Vec<u64>>,
    ) {
        if at == positives.len() {
            let relations = positives
                .iter()
                .zip(chosen.iter())
                .all(|((_, triple), (_, wme))| self.relations_ok(triple, wme, bindings));
            if !relations {
                return;
            }
            let negations_hold = rule.conditions.iter().all(|c| match c {
                Condition::Positive(_) => true,
                other => !self.negation_satisfied(std::slice::from_ref(other), bindings, true),
            });
            if negations_hold {
                found.push(chosen.iter().map(|(_, wme)| wme.timetag).collect());
            }
            return;
        }
        let (_, triple) = positives[at];
        for (wme_id, wme) in &self.wmes {
            let mut next = bindings.clone();
            if self.triple_matches(triple, wme, &mut next) {
                chosen.push((*wme_id, *wme));
                self.enumerate(rule, positives, at + 1, &mut next, chosen, found);
                chosen.pop();
            }
        }
    }

    /// Whether the conjunction of `conditions` can be satisfied (for a negation: whether it
    /// blocks). `top` marks the rule's own negations, each of which is one condition.
    fn negation_satisfied(&self, conditions: &[Condition], bindings: &Bindings, top: bool) -> bool {
        if top {
            return match &conditions[0] {
                Condition::Negative(triple) => {
                    self.satisfiable(&[Condition::Positive(triple.clone())], bindings)
                }
                Condition::Conjunctive { conditions, .. } => self.satisfiable(conditions, bindings),
                Condition::Positive(_) => unreachable!(),
            };
        }
        self.satisfiable(conditions, bindings)
    }

    /// Whether some assignment satisfies every condition of a conjunction.
    fn satisfiable(&self, conditions: &[Condition], bindings: &Bindings) -> bool {
        let positives: Vec<&Triple> = conditions
            .iter()
            .filter_map(|c| match c {
                Condition::Positive(t) => Some(t),
                _ => None,
            })
            .collect();
        self.satisfy(conditions, &positives, 0, bindings, &mut Vec::new())
    }

    fn satisfy(
        &self,
        conditions: &[Condition],
        positives: &[&Triple],
        at: usize,
        bindings: &Bindings,
        chosen: &mut Vec<tern_runtime::wm::Wme>,
    ) -> bool {
        if at == positives.len() {
            let relations = positives
                .iter()
                .zip(chosen.iter())
                .all(|(triple, wme)| self.relations_ok(triple, wme, bindings));
            if !relations {
                return false;
            }
            return conditions.iter().all(|c| match c {
                Condition::Positive(_) => true,
                other => !self.negation_satisfied(std::slice::from_ref(other), bindings, true),
            });
        }
        for (_, wme) in &self.wmes {
            let mut next = bindings.clone();
            if self.triple_matches(positives[at], wme, &mut next) {
                chosen.push(*wme);
                if self.satisfy(conditions, positives, at + 1, &next, chosen) {
                    return true;
                }
                chosen.pop();
            }
        }
        false
    }
}

fn holds(relation: Relation, a: Symbol, b: Symbol, symbols: &SymbolTable) -> bool {
    use std::cmp::Ordering;
    match relation {
        Relation::Equal => a == b,
        Relation::NotEqual => a != b,
        Relation::SameType => {
            let kind = |s: Symbol| symbols.constant(s).map(|c| c.kind());
            (a.is_identifier() && b.is_identifier()) || (kind(a).is_some() && kind(a) == kind(b))
        }
        _ => {
            let (Some(x), Some(y)) = (symbols.constant(a), symbols.constant(b)) else {
                return false;
            };
            let Some(order) = tern_compiler::symbols::compare_constants(x, y) else { return false };
            match relation {
                Relation::Less => order == Ordering::Less,
                Relation::Greater => order == Ordering::Greater,
                Relation::LessOrEqual => order != Ordering::Greater,
                Relation::GreaterOrEqual => order != Ordering::Less,
                _ => unreachable!(),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

struct World {
    symbols: SymbolTable,
    memory: WorkingMemory,
    network: Network,
    matcher: Matcher,
    functions: FunctionSignatures,
    ids: Vec<Symbol>,
    live: Vec<(String, ProductionId)>,
    next_rule: u32,
}

impl World {
    fn new() -> World {
        let mut symbols = SymbolTable::new();
        let mut ids = Vec::new();
        for letter in [b'S', b'O', b'O', b'P'] {
            ids.push(symbols.identifiers.make(letter, 1));
        }
        symbols.identifiers.get_mut(ids[0]).unwrap().is_goal = true;
        let mut functions = FunctionSignatures::new();
        functions.register("write", Arity::at_least(0), FunctionUse::ACTION);
        World {
            symbols,
            memory: WorkingMemory::new(),
            network: Network::new(),
            matcher: Matcher::new(),
            functions,
            ids,
            live: Vec::new(),
            next_rule: 0,
        }
    }

    fn add_wme(&mut self, draw: &mut Draw<'_>) {
        let id = self.ids[draw.below(self.ids.len() as u32) as usize];
        let attr = self.symbols.constants.symbol(ATTRS[draw.below(3) as usize]);
        let value = match draw.below(4) {
            0 => self.ids[draw.below(self.ids.len() as u32) as usize],
            _ => {
                let constant = constant_value(draw.next());
                match constant {
                    ast::ConstantValue::Symbol(text) => self.symbols.constants.symbol(&text),
                    ast::ConstantValue::Integer(v) => self.symbols.constants.integer(v),
                    ast::ConstantValue::Float(v) => self.symbols.constants.float(v),
                }
            }
        };
        let wme = self.memory.add(id, attr, value, false);
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_wme(context, wme);
    }

    fn remove_wme(&mut self, draw: &mut Draw<'_>) {
        let live: Vec<WmeId> = self.memory.iter().map(|(id, _)| id).collect();
        if live.is_empty() {
            return;
        }
        let wme = live[draw.below(live.len() as u32) as usize];
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.remove_wme(context, wme);
        self.memory.remove(wme);
    }

    fn add_rule(&mut self, draw: &mut Draw<'_>) {
        self.next_rule += 1;
        let name = format!("r{}", self.next_rule);
        let production = random_rule(&name, draw);
        let mut context = LowerContext {
            constants: &mut self.symbols.constants,
            functions: &self.functions,
            identifiers: None,
        };
        let lowered = lower_production(&production, &mut context);
        let Some(rule) = lowered.rule else { return };
        let Ok(added) = self.network.add(rule) else { return };
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_production(context, &added);
        self.live.push((name, added.production));
    }

    fn excise_rule(&mut self, draw: &mut Draw<'_>) {
        if self.live.is_empty() {
            return;
        }
        let index = draw.below(self.live.len() as u32) as usize;
        let (_, production) = self.live.swap_remove(index);
        let excised = self.network.excise(production).expect("a live production");
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.excise_production(context, &excised);
    }

    /// Every live rule's matches as the Rete has them: WME time tags by positive condition.
    fn rete_matches(&self) -> BTreeMap<String, Vec<Vec<u64>>> {
        let mut all = BTreeMap::new();
        let mut wmes = Vec::new();
        for (name, production) in &self.live {
            let compiled = self.network.production(*production);
            let mut list = Vec::new();
            for m in self.matcher.matches_of(&self.network, *production) {
                self.matcher.match_wmes(m, &mut wmes);
                // Levels are in match order; report by the condition's source index.
                let mut by_condition: BTreeMap<usize, u64> = BTreeMap::new();
                for placed in &compiled.order {
                    if let Condition::Positive(_) = compiled.rule.conditions[placed.index] {
                        let wme = wmes[usize::from(placed.level) - 1]
                            .expect("a positive level has a WME");
                        by_condition.insert(placed.index, self.memory.wme(wme).timetag);
                    }
                }
                list.push(by_condition.into_values().collect::<Vec<_>>());
            }
            list.sort();
            all.insert(name.clone(), list);
        }
        all
    }

    fn naive_matches(&self) -> BTreeMap<String, Vec<Vec<u64>>> {
        let naive = Naive {
            symbols: &self.symbols,
            wmes: self.memory.iter().map(|(id, wme)| (id, *wme)).collect(),
        };
        let mut all = BTreeMap::new();
        for (name, production) in &self.live {
            let mut list = naive.matches(&self.network.production(*production).rule);
            list.sort();
            all.insert(name.clone(), list);
        }
        all
    }

    /// Fires every new match and drops retractions, as a decision cycle would.
    fn settle(&mut self) {
        self.matcher.take_created();
        self.matcher.take_cancelled();
        let new: Vec<_> = self.matcher.new_matches().collect();
        for m in new {
            self.matcher.fire(m, m.0);
        }
        self.matcher.take_retractions();
    }
}

fn run_case(numbers: &[u32], steps: usize) -> Result<(), TestCaseError> {
    let mut draw = Draw { numbers, at: 0 };
    let mut world = World::new();
    for step in 0..steps {
        match draw.below(10) {
            0 | 1 => world.add_rule(&mut draw),
            2 => world.excise_rule(&mut draw),
            3..=5 => world.remove_wme(&mut draw),
            _ => world.add_wme(&mut draw),
        }
        world.settle();
        let rete = world.rete_matches();
        let naive = world.naive_matches();
        prop_assert_eq!(&rete, &naive, "after step {}", step);
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("TERN_ORACLE_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(1000)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn rete_agrees_with_nested_loops(numbers in prop::collection::vec(any::<u32>(), 1..64), steps in 5usize..40) {
        run_case(&numbers, steps)?;
    }
}

/// A long churn of additions and removals leaves no tokens behind.
#[test]
fn tokens_are_freed_under_churn() {
    let numbers: Vec<u32> = (0..200).map(|i| i * 7919 + 13).collect();
    let mut draw = Draw { numbers: &numbers, at: 0 };
    let mut world = World::new();
    for _ in 0..12 {
        world.add_rule(&mut draw);
    }
    let mut peak = 0;
    for round in 0..200 {
        for _ in 0..20 {
            world.add_wme(&mut draw);
        }
        world.settle();
        peak = peak.max(world.matcher.stats().tokens);
        while !world.memory.is_empty() {
            world.remove_wme(&mut draw);
        }
        world.settle();
        // Only the root token remains (and the NCC/negative tokens hanging from it, which
        // need no WME): nothing grows from round to round.
        let left = world.matcher.stats().tokens;
        assert_eq!(left, 1, "round {round}: tokens other than the root token are left");
        assert_eq!(world.matcher.stats().alpha_items, 0, "round {round}: alpha items left");
        assert_eq!(world.matcher.stats().join_results, 0, "round {round}: join results left");
    }
    assert!(peak > 0);
}

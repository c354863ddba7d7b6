//! The order in which the matcher joins a rule's conditions.
//!
//! A condition joined early multiplies the partial matches every later join has to look at,
//! so the order decides whether a rule costs microseconds or never finishes: a rule that
//! tests nine values of one attribute, each with conditions of its own, makes 9^9 partial
//! matches when the nine values are joined first. The ordering follows the idea of Soar's
//! reorderer, so that rules written for Soar match as cheaply as they do there:
//!
//! * Each step takes the condition that adds the fewest new matches given what is bound,
//!   estimated from the condition's shape. A condition whose identifier is not bound is not
//!   a candidate. Its attribute adds one match when it is a constant or a bound variable
//!   (a declared multi-valued attribute adds the number declared, `multi-attributes ATTR
//!   N`), and eight when it is unbound; an unbound value multiplies that by eight. So a
//!   condition that only tests (every variable bound) costs 1 and goes as early as it can,
//!   `(<h> ^disk <d>)` costs 8, and `(<s> ^holds <h2>)` with `holds` declared at 9 costs 72.
//! * It starts from the rule's roots, the variables that are identifiers of conditions but
//!   no condition's value (the state). Until every root is bound the roots count as bound,
//!   and declarations are not consulted, as in Soar.
//! * A negation (or conjunctive negation) costs 1 once every variable it shares with the
//!   rest of the rule is bound, and wins ties at that cost, so it prunes partial matches as
//!   soon as it can. Ready negations go in from the last written to the first, as Soar's do.
//! * Ties above cost 1 are broken by looking one step ahead: the candidate after which the
//!   cheapest next condition is cheapest. Remaining ties, and ties at cost 1, go to the
//!   condition whose attribute (then value) is the constant interned latest, conditions
//!   without a constant there last, and then to the condition written last. Soar breaks
//!   them the same way with its symbols' creation order; Tern's constant table interns in
//!   first-appearance order too, after Soar's built-in symbols ([`SOAR_PREDEFINED`], which
//!   the runtime's table interns first), so a tie between an attribute Soar predefines
//!   (`name`, `type`) and a user's goes the same way (`(<o> ^name compute ^step 1)` joins
//!   `^step` first).
//!
//! Relational tests, disjunctions and `state` do not count as binding anything: like Soar,
//! the estimate looks at equality tests only. The order depends only on the rule, the
//! declarations and the constant table, so it is deterministic; the network dump shows it.

use smallvec::SmallVec;

use crate::ir::{Condition, Field, FieldTest, Triple, VarId};
use crate::symbols::Symbol;

/// How many new matches an unbound value (or acceptable preference) is taken to add per
/// match of what is bound, and an unbound attribute; Soar's estimates.
const UNBOUND_VALUE_FACTOR: u64 = 8;
const UNBOUND_ATTRIBUTE_FACTOR: u64 = 8;
/// The cost of a condition that cannot be joined yet: its identifier (or a negation's
/// variable) is not bound.
const DISCONNECTED: u64 = u64::MAX - 1;
/// A look-ahead with no condition left after the candidate.
const NOTHING_LEFT: u64 = u64::MAX;

/// The symbolic constants Soar 9.6.3 creates when an agent is made, in the order it creates
/// them. Its reorderer breaks a tie between two conditions by their constants' creation
/// order, the newest first, so a condition on one of these (`^name`, `^goal`, `^value`,
/// `^yes`) goes after one on a constant of the agent's own. A constant table that interns
/// them first, in this order, ranks them as Soar does (the runtime's does).
pub const SOAR_PREDEFINED: &[&str] = &[
    "@",
    "problem-space",
    "state",
    "operator",
    "superstate",
    "io",
    "object",
    "attribute",
    "impasse",
    "choices",
    "none",
    "constraint-failure",
    "no-change",
    "multiple",
    "item-count",
    "non-numeric-count",
    "conflict",
    "tie",
    "item",
    "non-numeric",
    "quiescence",
    "t",
    "nil",
    "type",
    "goal",
    "name",
    "input-link",
    "output-link",
    "reward-link",
    "reward",
    "value",
    "epmem",
    "command",
    "result",
    "retrieved",
    "status",
    "match-score",
    "cue-size",
    "normalized-match-score",
    "match-cardinality",
    "memory-id",
    "present-id",
    "no-memory",
    "graph-match",
    "mapping",
    "node",
    "cue",
    "success",
    "failure",
    "bad-cmd",
    "retrieve",
    "next",
    "previous",
    "query",
    "neg-query",
    "before",
    "after",
    "prohibit",
    "yes",
    "no",
    "smem",
    "depth-retrieved",
    "depth",
    "store-new",
    "link-to-new-ltm",
    "link-to-ltm",
    "store",
    "math-query",
    "less",
    "greater",
    "less-or-equal",
    "greater-or-equal",
    "max",
    "min",
];

/// What the ordering is told from outside a rule: the multi-valued attributes declared with
/// `multi-attributes` (`production optimize-attribute`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OrderOptions {
    /// Declared attributes with the number of values each is expected to have, most recently
    /// declared first (the order Soar lists them in). Agents declare a handful, so a scan
    /// finds one faster than a hash map would.
    multi_attributes: Vec<(Symbol, u32)>,
}

impl OrderOptions {
    /// The number of values `multi-attributes ATTR` declares when no number is given.
    pub const DEFAULT_VALUES: u32 = 10;

    /// Declares an attribute to have about `values` values (at least 1). A second
    /// declaration of the same attribute changes its number and keeps its place.
    pub fn declare_multi_attribute(&mut self, attribute: Symbol, values: u32) {
        let values = values.max(1);
        match self.multi_attributes.iter_mut().find(|(declared, _)| *declared == attribute) {
            Some(entry) => entry.1 = values,
            None => self.multi_attributes.insert(0, (attribute, values)),
        }
    }

    /// Every declaration, most recent first.
    pub fn multi_attributes(&self) -> &[(Symbol, u32)] {
        &self.multi_attributes
    }

    /// How many values an attribute is expected to have: 1 unless declared.
    pub fn expected_values(&self, attribute: Symbol) -> u32 {
        self.multi_attributes
            .iter()
            .find(|(declared, _)| *declared == attribute)
            .map_or(1, |&(_, values)| values)
    }
}

/// Where one condition goes in match order; a conjunctive negation orders its own conditions.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placement {
    /// The index of the condition in its list (the rule's, or the enclosing negation's).
    pub index: usize,
    pub inner: Vec<Placement>,
}

/// A set of a rule's variables, one bit per variable number: ordering runs once per rule
/// added, and a rule has few variables, so a hash set's allocations would cost more than the
/// ordering itself.
#[derive(Debug, Clone, Default)]
pub struct VarSet {
    words: SmallVec<[u64; 2]>,
}

impl VarSet {
    pub fn contains(&self, var: VarId) -> bool {
        let index = var.index();
        self.words.get(index / 64).is_some_and(|word| word & (1 << (index % 64)) != 0)
    }

    pub fn insert(&mut self, var: VarId) {
        let index = var.index();
        if self.words.len() <= index / 64 {
            self.words.resize(index / 64 + 1, 0);
        }
        self.words[index / 64] |= 1 << (index % 64);
    }

    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&word| word == 0)
    }

    /// Whether every variable of `other` is in this set.
    pub fn contains_all(&self, other: &VarSet) -> bool {
        other
            .words
            .iter()
            .enumerate()
            .all(|(index, &word)| word & !self.words.get(index).copied().unwrap_or(0) == 0)
    }
}

impl Extend<VarId> for VarSet {
    fn extend<I: IntoIterator<Item = VarId>>(&mut self, vars: I) {
        for var in vars {
            self.insert(var);
        }
    }
}

/// A list of conditions in match order. It lives only while a rule is added, and a rule
/// has few conditions: kept inline, it costs no allocation.
pub type Order = SmallVec<[Placement; 8]>;

/// Orders a list of conditions, given the variables bound before it and the declarations.
pub fn order_conditions(
    conditions: &[Condition],
    bound_before: &VarSet,
    options: &OrderOptions,
) -> Order {
    Orderer::new(conditions, bound_before, options).order(bound_before.clone())
}

/// The ordering of one list of conditions.
struct Orderer<'a> {
    conditions: &'a [Condition],
    options: &'a OrderOptions,
    /// For each negation, the variables it shares with the rest of the list (or that were
    /// bound before it): it may go in once those are bound. Empty for positive conditions.
    needed: SmallVec<[VarSet; 8]>,
    /// The list's roots: identifiers of positive conditions that are no positive
    /// condition's value and were not bound before the list.
    roots: VarSet,
}

impl<'a> Orderer<'a> {
    fn new(conditions: &'a [Condition], bound_before: &VarSet, options: &'a OrderOptions) -> Self {
        let mut in_values = VarSet::default();
        for condition in conditions {
            if let Condition::Positive(triple) = condition {
                in_values.extend(equality_variables(&triple.value));
            }
        }
        let roots_where = |state_only: bool| {
            let mut roots = VarSet::default();
            for condition in conditions {
                let Condition::Positive(triple) = condition else { continue };
                if state_only
                    && !triple.id.iter().any(|t| matches!(t, FieldTest::Goal | FieldTest::Impasse))
                {
                    continue;
                }
                for var in equality_variables(&triple.id) {
                    if !in_values.contains(var) && !bound_before.contains(var) {
                        roots.insert(var);
                    }
                }
            }
            roots
        };
        let mut roots = roots_where(false);
        if roots.is_empty() && bound_before.is_empty() {
            // Every identifier is some value (`(state <s> ^self <s>)`): start from the states.
            roots = roots_where(true);
        }
        let needed = conditions
            .iter()
            .enumerate()
            .map(|(index, condition)| {
                let mut needed = VarSet::default();
                if matches!(condition, Condition::Positive(_)) {
                    return needed;
                }
                let mut vars = Vec::new();
                condition.variables(&mut vars);
                for var in vars {
                    let bound_elsewhere = conditions.iter().enumerate().any(|(other, c)| {
                        other != index
                            && matches!(c, Condition::Positive(t) if t.equality_variables().any(|v| v == var))
                    });
                    if bound_before.contains(var) || bound_elsewhere {
                        needed.insert(var);
                    }
                }
                needed
            })
            .collect();
        Orderer { conditions, options, needed, roots }
    }

    fn order(&self, mut bound: VarSet) -> Order {
        let mut remaining: SmallVec<[usize; 8]> = (0..self.conditions.len()).collect();
        let mut order = Order::new();
        let mut roots_pending = !bound.contains_all(&self.roots);
        while !remaining.is_empty() {
            let costs: SmallVec<[u64; 8]> =
                remaining.iter().map(|&index| self.cost(index, &bound, roots_pending)).collect();
            let min_cost = costs.iter().copied().min().unwrap_or(DISCONNECTED);
            let chosen = if min_cost >= DISCONNECTED {
                // Nothing left is linked to what is bound (the checks report such rules):
                // take the first positive condition left so the order is still total, and
                // put negations whose variables are never bound last.
                remaining
                    .iter()
                    .position(|&index| matches!(self.conditions[index], Condition::Positive(_)))
                    .unwrap_or_default()
            } else {
                // The tied candidates, last written first (the order Soar considers them in).
                let ties: SmallVec<[usize; 8]> =
                    (0..remaining.len()).rev().filter(|&at| costs[at] == min_cost).collect();
                self.break_tie(&ties, &remaining, min_cost, &bound, roots_pending)
            };
            let index = remaining.remove(chosen);
            let condition = &self.conditions[index];
            order.push(match condition {
                Condition::Conjunctive { conditions, .. } => Placement {
                    index,
                    inner: order_conditions(conditions, &bound, self.options).into_vec(),
                },
                _ => Placement { index, inner: Vec::new() },
            });
            if let Condition::Positive(triple) = condition {
                bound.extend(triple.equality_variables());
            }
            roots_pending = roots_pending && !bound.contains_all(&self.roots);
        }
        order
    }

    /// Picks one of several conditions of equal cost (`ties`: positions in `remaining`, last
    /// written first) and returns its position.
    fn break_tie(
        &self,
        ties: &[usize],
        remaining: &[usize],
        cost: u64,
        bound: &VarSet,
        roots_pending: bool,
    ) -> usize {
        let first = ties[0];
        if ties.len() == 1 {
            return first;
        }
        let is_positive =
            |at: usize| matches!(self.conditions[remaining[at]], Condition::Positive(_));
        if cost <= 1 {
            // A negation wins; among positive conditions the canonical order decides.
            let mut chosen = first;
            for &at in ties {
                if !is_positive(chosen) {
                    break;
                }
                if !is_positive(at) || self.canonically_before(remaining[at], remaining[chosen]) {
                    chosen = at;
                }
            }
            return chosen;
        }
        let mut chosen = first;
        let mut chosen_next = NOTHING_LEFT;
        for (n, &at) in ties.iter().enumerate() {
            let next = self.look_ahead(remaining[at], remaining, bound, roots_pending);
            if n == 0
                || next < chosen_next
                || (next == chosen_next
                    && is_positive(at)
                    && self.canonically_before(remaining[at], remaining[chosen]))
            {
                chosen = at;
                chosen_next = next;
            }
        }
        chosen
    }

    /// The cost of the cheapest condition that could follow `candidate`.
    fn look_ahead(
        &self,
        candidate: usize,
        remaining: &[usize],
        bound: &VarSet,
        roots_pending: bool,
    ) -> u64 {
        let mut after = bound.clone();
        if let Condition::Positive(triple) = &self.conditions[candidate] {
            after.extend(triple.equality_variables());
        }
        remaining
            .iter()
            .filter(|&&index| index != candidate)
            .map(|&index| self.cost(index, &after, roots_pending))
            .min()
            .unwrap_or(NOTHING_LEFT)
    }

    /// Whether positive condition `a` goes before positive condition `b` when their costs
    /// tie: the later-interned constant attribute first, then the later-interned constant
    /// value; a field without a single constant ranks below every constant.
    fn canonically_before(&self, a: usize, b: usize) -> bool {
        let (Condition::Positive(a), Condition::Positive(b)) =
            (&self.conditions[a], &self.conditions[b])
        else {
            return false;
        };
        let rank = |tests: &[FieldTest]| canonical_rank(tests);
        let key = |triple: &Triple| (rank(&triple.attr), rank(&triple.value));
        key(a) > key(b)
    }

    /// How many new matches the condition at `index` is estimated to add, given `bound`.
    fn cost(&self, index: usize, bound: &VarSet, roots_pending: bool) -> u64 {
        let triple = match &self.conditions[index] {
            Condition::Positive(triple) => triple,
            _ => {
                return if bound.contains_all(&self.needed[index]) { 1 } else { DISCONNECTED };
            }
        };
        let roots = roots_pending.then_some(&self.roots);
        if !covered(&triple.id, bound, roots) {
            return DISCONNECTED;
        }
        // Declarations count only for a condition whose fields are single equality tests,
        // once the roots are bound, as in Soar.
        let simple = !roots_pending && Field::ALL.into_iter().all(|f| is_simple(triple.field(f)));
        let attribute = if !covered(&triple.attr, bound, roots) {
            UNBOUND_ATTRIBUTE_FACTOR
        } else if simple {
            match triple.attr.iter().find_map(|test| match test {
                FieldTest::Constant(symbol) => Some(*symbol),
                _ => None,
            }) {
                Some(attribute) => u64::from(self.options.expected_values(attribute)),
                None => 1,
            }
        } else {
            1
        };
        let value = if covered(&triple.value, bound, roots) { 1 } else { UNBOUND_VALUE_FACTOR };
        attribute.saturating_mul(value).min(DISCONNECTED - 1)
    }
}

/// Whether a field's tests pin it down given what is bound: an equality with a constant or
/// with a bound variable (or a root, while the roots are pending).
fn covered(tests: &[FieldTest], bound: &VarSet, roots: Option<&VarSet>) -> bool {
    tests.iter().any(|test| match test {
        FieldTest::Constant(_) => true,
        FieldTest::Variable(var) => {
            bound.contains(*var) || roots.is_some_and(|roots| roots.contains(*var))
        }
        _ => false,
    })
}

/// The tests that stay on a field when relational tests are set aside: equalities and the
/// long-term-identifier tests.
fn kept_tests(tests: &[FieldTest]) -> impl Iterator<Item = &FieldTest> {
    tests.iter().filter(|test| {
        matches!(
            test,
            FieldTest::Constant(_)
                | FieldTest::Variable(_)
                | FieldTest::IsLti
                | FieldTest::IsNotLti
        )
    })
}

/// A field that is one equality test once relational tests are set aside; a field with no
/// equality stands for a fresh variable, so it is one too. Two equalities, or a
/// long-term-identifier test beside one, make a conjunction.
fn is_simple(tests: &[FieldTest]) -> bool {
    kept_tests(tests).count() <= 1
        && !tests.iter().any(|test| matches!(test, FieldTest::IsLti | FieldTest::IsNotLti))
}

/// A field's place in the canonical order when the field is a single constant: its position
/// in the constant table plus one (Soar's constants first, when the table interned them
/// first: see [`SOAR_PREDEFINED`]); 0 for a field that is not a single constant.
fn canonical_rank(tests: &[FieldTest]) -> u64 {
    let mut kept = kept_tests(tests);
    match (kept.next(), kept.next()) {
        (Some(FieldTest::Constant(symbol)), None) => {
            symbol.constant_index().map_or(0, |index| u64::from(index) + 1)
        }
        _ => 0,
    }
}

/// The variables a field tests for equality.
fn equality_variables(tests: &[FieldTest]) -> impl Iterator<Item = VarId> + '_ {
    tests.iter().filter_map(|test| match test {
        FieldTest::Variable(var) => Some(*var),
        _ => None,
    })
}
#[cfg(test)]
mod tests {
    use super::{OrderOptions, VarSet, order_conditions};
    use crate::ir::{Condition, Rule, VarId};
    use crate::{ConstantTable, FunctionSignatures, LowerContext, lower_production};

    /// A rule's conditions in match order, each as `id ^attr value` with the variables' names
    /// (`-` before a negation), with `multi` declared first.
    fn ordered(text: &str, multi: &[(&str, u32)]) -> Vec<String> {
        let (production, diagnostics) = tern_grammar::parse_production(text);
        let production = production.unwrap_or_else(|| panic!("parses: {diagnostics:?}"));
        let mut constants = ConstantTable::new();
        let mut options = OrderOptions::default();
        for &(attribute, values) in multi {
            options.declare_multi_attribute(constants.symbol(attribute), values);
        }
        let functions = FunctionSignatures::new();
        let mut context =
            LowerContext { constants: &mut constants, functions: &functions, identifiers: None };
        let lowered = lower_production(&production, &mut context);
        let rule = lowered.rule.unwrap_or_else(|| panic!("checks: {:?}", lowered.diagnostics));
        order_conditions(&rule.conditions, &VarSet::default(), &options)
            .iter()
            .map(|placement| describe(&rule, &rule.conditions[placement.index], &constants))
            .collect()
    }

    fn describe(rule: &Rule, condition: &Condition, constants: &ConstantTable) -> String {
        let field = |tests: &[crate::ir::FieldTest]| {
            tests
                .iter()
                .find_map(|test| match test {
                    crate::ir::FieldTest::Variable(var) => {
                        Some(format!("<{}>", rule.variable(*var).name))
                    }
                    crate::ir::FieldTest::Constant(symbol) => {
                        constants.get(*symbol).map(|constant| match constant {
                            crate::Constant::Str(text) => text.to_string(),
                            crate::Constant::Int(value) => value.to_string(),
                            crate::Constant::Float(value) => value.to_string(),
                        })
                    }
                    _ => None,
                })
                .unwrap_or_else(|| "*".to_owned())
        };
        match condition {
            Condition::Positive(t) => {
                format!("{} ^{} {}", field(&t.id), field(&t.attr), field(&t.value))
            }
            Condition::Negative(t) => {
                format!("-{} ^{} {}", field(&t.id), field(&t.attr), field(&t.value))
            }
            Condition::Conjunctive { .. } => "-{...}".to_owned(),
        }
    }

    #[test]
    fn each_value_of_a_declared_attribute_is_joined_with_its_own_conditions_first() {
        let order = ordered(
            "sp {r (state <s> ^name stack ^holds <h1> <h2> <h3>)
                (<h1> ^disk <d1> ^on <p>) (<h2> ^disk <d2> ^on <p>) (<h3> ^disk <d3> ^on <p>)
                (<d1> ^name 1) (<d2> ^name 2) (<d3> ^name 3)
              --> (<s> ^done yes)}",
            &[("holds", 3)],
        );
        // After the state, one ^holds value and everything that hangs from it, then the
        // next; never two ^holds in a row.
        for pair in order.windows(2) {
            assert!(
                !(pair[0].contains("^holds") && pair[1].contains("^holds")),
                "two ^holds joined in a row: {order:#?}"
            );
        }
        assert_eq!(
            order,
            [
                "<s> ^name stack",
                "<s> ^holds <h3>",
                "<h3> ^disk <d3>",
                "<d3> ^name 3",
                "<h3> ^on <p>",
                "<s> ^holds <h2>",
                "<h2> ^on <p>",
                "<h2> ^disk <d2>",
                "<d2> ^name 2",
                "<s> ^holds <h1>",
                "<h1> ^on <p>",
                "<h1> ^disk <d1>",
                "<d1> ^name 1",
            ]
        );
    }

    #[test]
    fn an_undeclared_attribute_counts_as_single_valued() {
        // ^disk and ^holds cost the same without the declaration: the one whose look-ahead
        // is cheaper wins (after ^disk <d>, the test (<d> ^size 9) costs 1).
        let order = ordered(
            "sp {r (state <s> ^holds <h> ^disk <d>) (<h> ^on <p>) (<d> ^size 9)
              --> (<s> ^done yes)}",
            &[],
        );
        assert_eq!(order, ["<s> ^disk <d>", "<d> ^size 9", "<s> ^holds <h>", "<h> ^on <p>"]);
    }

    #[test]
    fn tests_go_as_early_as_they_can_and_negations_as_soon_as_they_are_bound() {
        let order = ordered(
            "sp {r (state <s> ^object <o>) (<o> ^any <a>) -(<a> ^broken yes) (<o> ^kind box)
              --> (<s> ^box <o>)}",
            &[],
        );
        assert_eq!(order, ["<s> ^object <o>", "<o> ^kind box", "<o> ^any <a>", "-<a> ^broken yes"]);
    }

    #[test]
    fn ready_negations_go_in_from_the_last_written() {
        let order =
            ordered("sp {r (state <s> ^c <c>) -(<c> ^x 1) -(<c> ^y 2) --> (<s> ^done yes)}", &[]);
        assert_eq!(order, ["<s> ^c <c>", "-<c> ^y 2", "-<c> ^x 1"]);
    }

    #[test]
    fn the_state_goes_first_by_its_cheapest_condition_whatever_the_written_order() {
        let order = ordered(
            "sp {r (state <s> ^object <o> ^mode slow) (<x> ^value <v>) (<o> ^thing <x>)
              --> (<s> ^seen <v>)}",
            &[],
        );
        assert_eq!(
            order,
            ["<s> ^mode slow", "<s> ^object <o>", "<o> ^thing <x>", "<x> ^value <v>"]
        );
    }

    #[test]
    fn a_redeclared_attribute_keeps_its_place_and_takes_the_new_number() {
        let mut constants = ConstantTable::new();
        let (a, b) = (constants.symbol("a"), constants.symbol("b"));
        let mut options = OrderOptions::default();
        options.declare_multi_attribute(a, 3);
        options.declare_multi_attribute(b, OrderOptions::DEFAULT_VALUES);
        options.declare_multi_attribute(a, 0);
        assert_eq!(options.multi_attributes(), [(b, 10), (a, 1)]);
        assert_eq!(options.expected_values(a), 1);
        assert_eq!(options.expected_values(constants.symbol("c")), 1);
    }

    #[test]
    fn a_variable_set_holds_variables_past_the_first_words() {
        let mut set = VarSet::default();
        assert!(set.is_empty());
        assert!(!set.contains(VarId(1_000)), "a number past the words is not in the set");
        set.extend([VarId(3), VarId(64), VarId(130)]);
        assert!(!set.is_empty());
        for present in [3, 64, 130] {
            assert!(set.contains(VarId(present)), "{present} was inserted");
        }
        for absent in [0, 2, 4, 63, 65, 129, 131, 1_000] {
            assert!(!set.contains(VarId(absent)), "{absent} was not inserted");
        }
    }
}

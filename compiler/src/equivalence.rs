//! Whether two rules are the same rule: equal up to the names of their variables and the
//! order of their conditions (and of the tests within a field).
//!
//! This is what keeps chunking from learning a rule twice, what tells a user that a rule they
//! sourced duplicates one already loaded, and what tests use to compare learned rules with the
//! rules Soar learned. The search matches conditions one by one, extending a one-to-one map
//! between the two rules' variables, and backtracks on a dead end; a [`shape`] that ignores
//! variables lets callers skip most candidates without searching at all.

use std::hash::{Hash, Hasher};

use rustc_hash::{FxHashMap, FxHasher};
use smallvec::SmallVec;

use crate::ir::{
    Action, Condition, DeclaredSupport, FieldTest, FunctionCall, RhsValue, Rule, Triple, VarId,
};
use crate::symbols::Symbol;

/// A summary of a rule that equal rules share: a hash of its conditions and actions with
/// variables blanked out, each list taken as a multiset (its element hashes sorted).
/// Different shapes mean different rules; equal shapes are checked with [`equivalent`].
///
/// It is computed for every rule an agent loads or learns, so it builds no text and clones
/// no conditions: each part is hashed where it lies.
pub fn shape(rule: &Rule) -> u64 {
    let mut conditions: Vec<u64> = Vec::with_capacity(rule.conditions.len());
    let mut pooled: Vec<(VarId, u64)> = Vec::new();
    for condition in &rule.conditions {
        conditions.push(match condition {
            Condition::Positive(triple) => {
                hash_of(&(b'+', triple_shape(triple, Some(&mut pooled))))
            }
            other => condition_shape(other),
        });
    }
    conditions.sort_unstable();
    // A variable's pooled tests are a set, as `normalize` keeps them.
    pooled.sort_unstable();
    pooled.dedup();
    let mut pooled: Vec<u64> = pooled.into_iter().map(|(_, test)| test).collect();
    pooled.sort_unstable();
    let mut actions: Vec<u64> = rule.actions.iter().map(action_shape).collect();
    actions.sort_unstable();
    hash_of(&(conditions, pooled, actions, support_code(rule.declared_support)))
}

fn hash_of(value: &impl Hash) -> u64 {
    let mut hasher = FxHasher::default();
    value.hash(&mut hasher);
    hasher.finish()
}

fn support_code(support: DeclaredSupport) -> u8 {
    match support {
        DeclaredSupport::None => 0,
        DeclaredSupport::OSupport => 1,
        DeclaredSupport::ISupport => 2,
    }
}

/// A negation's or conjunctive negation's shape; their tests stay with their conditions.
fn condition_shape(condition: &Condition) -> u64 {
    match condition {
        Condition::Positive(triple) => hash_of(&(b'+', triple_shape(triple, None))),
        Condition::Negative(triple) => hash_of(&(b'-', triple_shape(triple, None))),
        Condition::Conjunctive { conditions, .. } => {
            let mut inner: Vec<u64> = conditions.iter().map(condition_shape).collect();
            inner.sort_unstable();
            hash_of(&(b'{', inner))
        }
    }
}

/// A triple's shape. With `pooled`, the tests other than equality on an identifier or value
/// field that holds a variable are left out and filed under the variable instead (see
/// [`normalize`]).
fn triple_shape(triple: &Triple, mut pooled: Option<&mut Vec<(VarId, u64)>>) -> u64 {
    let mut field = |tests: &[FieldTest], poolable: bool| {
        let bound = |test: &FieldTest| match test {
            FieldTest::Variable(var) => Some(*var),
            _ => None,
        };
        let var = if poolable { tests.iter().find_map(bound) } else { None };
        let mut parts: SmallVec<[u64; 4]> = SmallVec::new();
        for test in tests {
            match (&mut pooled, var) {
                (Some(pooled), Some(var)) if is_pooled(test) => {
                    pooled.push((var, test_shape(test)))
                }
                _ => parts.push(test_shape(test)),
            }
        }
        parts.sort_unstable();
        hash_of(&parts.as_slice())
    };
    let id = field(&triple.id, true);
    let attr = field(&triple.attr, false);
    let value = field(&triple.value, true);
    hash_of(&(id, attr, value, triple.acceptable))
}

/// The tests `normalize` pools by variable.
fn is_pooled(test: &FieldTest) -> bool {
    matches!(
        test,
        FieldTest::RelationToVariable(..)
            | FieldTest::RelationToConstant(..)
            | FieldTest::Disjunction(_)
            | FieldTest::Goal
            | FieldTest::Impasse
            | FieldTest::IsLti
            | FieldTest::IsNotLti
    )
}

/// A test's shape: what it is, with any variable blanked out.
fn test_shape(test: &FieldTest) -> u64 {
    match test {
        FieldTest::Variable(_) => hash_of(&0u8),
        FieldTest::Constant(symbol) => hash_of(&(1u8, symbol.bits())),
        FieldTest::RelationToVariable(relation, _) => hash_of(&(2u8, relation)),
        FieldTest::RelationToConstant(relation, symbol) => hash_of(&(3u8, relation, symbol.bits())),
        FieldTest::Disjunction(choices) => {
            let mut bits: SmallVec<[u32; 8]> = choices.iter().map(|s| s.bits()).collect();
            bits.sort_unstable();
            hash_of(&(4u8, bits.as_slice()))
        }
        FieldTest::IsLti => hash_of(&5u8),
        FieldTest::IsNotLti => hash_of(&6u8),
        FieldTest::Goal => hash_of(&7u8),
        FieldTest::Impasse => hash_of(&8u8),
    }
}

fn value_shape(value: &RhsValue) -> u64 {
    match value {
        RhsValue::Variable(_) => hash_of(&0u8),
        RhsValue::Constant(symbol) => hash_of(&(1u8, symbol.bits())),
        RhsValue::Call(call) => call_shape(call),
    }
}

fn call_shape(call: &FunctionCall) -> u64 {
    let args: SmallVec<[u64; 4]> = call.args.iter().map(value_shape).collect();
    hash_of(&(2u8, call.function.0, args.as_slice()))
}

fn action_shape(action: &Action) -> u64 {
    match action {
        Action::Make(make) => hash_of(&(
            value_shape(&make.id),
            value_shape(&make.attr),
            value_shape(&make.value),
            make.preference.symbol(),
            make.referent.as_ref().map(value_shape),
        )),
        Action::Call(call) => call_shape(call),
    }
}

/// How many steps the search may take before it gives up and calls the rules different.
const SEARCH_LIMIT: usize = 200_000;

/// A one-to-one map between the variables of two rules.
#[derive(Clone, Default)]
struct Mapping {
    forward: FxHashMap<VarId, VarId>,
    backward: FxHashMap<VarId, VarId>,
}

impl Mapping {
    /// Maps `a` to `b`, or checks that it already is; false if that breaks the map.
    fn bind(&mut self, a: VarId, b: VarId) -> bool {
        match (self.forward.get(&a), self.backward.get(&b)) {
            (Some(&x), _) if x != b => false,
            (_, Some(&y)) if y != a => false,
            (Some(_), Some(_)) => true,
            _ => {
                self.forward.insert(a, b);
                self.backward.insert(b, a);
                true
            }
        }
    }
}

/// Tests other than equality on a variable belong to the variable, not to the condition
/// they are written in: `(<s> ^a 1 ^b 2)` with `{ <s> <> nil }` on either attribute is one
/// rule. So the tests of the positive conditions' fields that hold a variable are pooled by
/// variable, and the conditions are compared without them.
type Constraints = FxHashMap<VarId, Vec<FieldTest>>;

fn normalize(rule: &Rule) -> (Vec<Condition>, Constraints) {
    let mut constraints: Constraints = FxHashMap::default();
    let conditions = rule
        .conditions
        .iter()
        .map(|condition| match condition {
            Condition::Positive(triple) => {
                let mut triple = triple.clone();
                for field in [&mut triple.id, &mut triple.value] {
                    let Some(var) = field.iter().find_map(|test| match test {
                        FieldTest::Variable(var) => Some(*var),
                        _ => None,
                    }) else {
                        continue;
                    };
                    field.retain(|test| {
                        let pooled = is_pooled(test);
                        if pooled {
                            let entry = constraints.entry(var).or_default();
                            if !entry.contains(test) {
                                entry.push(test.clone());
                            }
                        }
                        !pooled
                    });
                }
                Condition::Positive(triple)
            }
            other => other.clone(),
        })
        .collect();
    (conditions, constraints)
}

/// Whether two rules are equal up to variable names and the order of conditions.
pub fn equivalent(a: &Rule, b: &Rule) -> bool {
    if a.declared_support != b.declared_support
        || a.conditions.len() != b.conditions.len()
        || a.actions.len() != b.actions.len()
        || shape(a) != shape(b)
    {
        return false;
    }
    let (a_conditions, a_constraints) = normalize(a);
    let (b_conditions, b_constraints) = normalize(b);
    let mut budget = SEARCH_LIMIT;
    let mut accept = |mapping: &Mapping| {
        constraints_match(&a_constraints, &b_constraints, mapping)
            && actions_match(&a.actions, &b.actions, mapping)
    };
    match_conditions(&a_conditions, &b_conditions, Mapping::default(), &mut budget, &mut accept)
}

/// Every variable's pooled tests match its image's.
fn constraints_match(a: &Constraints, b: &Constraints, mapping: &Mapping) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().all(|(var, tests)| {
        let Some(image) = mapping.forward.get(var) else { return false };
        let Some(other) = b.get(image) else { return false };
        let mut trial = mapping.clone();
        fields_match(tests, other, &mut trial) && trial.forward.len() == mapping.forward.len()
    })
}

/// Matches every condition of `a` with a distinct condition of `b`, calling `accept` with
/// each complete mapping found until it accepts one.
fn match_conditions(
    a: &[Condition],
    b: &[Condition],
    mapping: Mapping,
    budget: &mut usize,
    accept: &mut dyn FnMut(&Mapping) -> bool,
) -> bool {
    let mut used = vec![false; b.len()];
    search(a, b, &mut used, 0, mapping, budget, accept)
}

fn search(
    a: &[Condition],
    b: &[Condition],
    used: &mut [bool],
    index: usize,
    mapping: Mapping,
    budget: &mut usize,
    accept: &mut dyn FnMut(&Mapping) -> bool,
) -> bool {
    if index == a.len() {
        return accept(&mapping);
    }
    for candidate in 0..b.len() {
        if used[candidate] {
            continue;
        }
        if *budget == 0 {
            return false;
        }
        *budget -= 1;
        for extended in condition_matches(&a[index], &b[candidate], &mapping, budget) {
            used[candidate] = true;
            let found = search(a, b, used, index + 1, extended, budget, accept);
            used[candidate] = false;
            if found {
                return true;
            }
        }
    }
    false
}

/// The ways one condition matches another, as extended mappings.
fn condition_matches(
    a: &Condition,
    b: &Condition,
    mapping: &Mapping,
    budget: &mut usize,
) -> Vec<Mapping> {
    match (a, b) {
        (Condition::Positive(x), Condition::Positive(y))
        | (Condition::Negative(x), Condition::Negative(y)) => {
            let mut extended = mapping.clone();
            if triple_match(x, y, &mut extended) { vec![extended] } else { Vec::new() }
        }
        (
            Condition::Conjunctive { conditions: x, .. },
            Condition::Conjunctive { conditions: y, .. },
        ) => {
            if x.len() != y.len() {
                return Vec::new();
            }
            let mut found = Vec::new();
            let mut collect = |complete: &Mapping| {
                found.push(complete.clone());
                // Keep looking: the outer conditions may need another of these mappings.
                found.len() >= 16
            };
            match_conditions(x, y, mapping.clone(), budget, &mut collect);
            found
        }
        _ => Vec::new(),
    }
}

fn triple_match(a: &Triple, b: &Triple, mapping: &mut Mapping) -> bool {
    a.acceptable == b.acceptable
        && fields_match(&a.id, &b.id, mapping)
        && fields_match(&a.attr, &b.attr, mapping)
        && fields_match(&a.value, &b.value, mapping)
}

/// The tests of one field, in any order.
fn fields_match(a: &[FieldTest], b: &[FieldTest], mapping: &mut Mapping) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut used = vec![false; b.len()];
    // Equalities first: they bind variables the relations refer to.
    let mut order: Vec<usize> = (0..a.len()).collect();
    order.sort_by_key(|&i| !matches!(a[i], FieldTest::Variable(_)));
    for i in order {
        let position = (0..b.len()).find(|&j| {
            if used[j] {
                return false;
            }
            let mut trial = mapping.clone();
            if test_match(&a[i], &b[j], &mut trial) {
                *mapping = trial;
                true
            } else {
                false
            }
        });
        match position {
            Some(j) => used[j] = true,
            None => return false,
        }
    }
    true
}

fn test_match(a: &FieldTest, b: &FieldTest, mapping: &mut Mapping) -> bool {
    match (a, b) {
        (FieldTest::Variable(x), FieldTest::Variable(y)) => mapping.bind(*x, *y),
        (FieldTest::Constant(x), FieldTest::Constant(y)) => x == y,
        (FieldTest::RelationToVariable(r, x), FieldTest::RelationToVariable(s, y)) => {
            r == s && mapping.bind(*x, *y)
        }
        (FieldTest::RelationToConstant(r, x), FieldTest::RelationToConstant(s, y)) => {
            r == s && x == y
        }
        (FieldTest::Disjunction(x), FieldTest::Disjunction(y)) => {
            let mut x: Vec<Symbol> = x.to_vec();
            let mut y: Vec<Symbol> = y.to_vec();
            x.sort();
            y.sort();
            x == y
        }
        (FieldTest::IsLti, FieldTest::IsLti)
        | (FieldTest::IsNotLti, FieldTest::IsNotLti)
        | (FieldTest::Goal, FieldTest::Goal)
        | (FieldTest::Impasse, FieldTest::Impasse) => true,
        _ => false,
    }
}

/// The actions, in any order, under the conditions' mapping (extended for new identifiers).
fn actions_match(a: &[Action], b: &[Action], mapping: &Mapping) -> bool {
    fn search(
        a: &[Action],
        b: &[Action],
        used: &mut Vec<bool>,
        index: usize,
        mapping: &Mapping,
    ) -> bool {
        if index == a.len() {
            return true;
        }
        for candidate in 0..b.len() {
            if used[candidate] {
                continue;
            }
            let mut extended = mapping.clone();
            if action_match(&a[index], &b[candidate], &mut extended) {
                used[candidate] = true;
                if search(a, b, used, index + 1, &extended) {
                    return true;
                }
                used[candidate] = false;
            }
        }
        false
    }
    let mut used = vec![false; b.len()];
    search(a, b, &mut used, 0, mapping)
}

fn action_match(a: &Action, b: &Action, mapping: &mut Mapping) -> bool {
    match (a, b) {
        (Action::Make(x), Action::Make(y)) => {
            x.preference == y.preference
                && value_match(&x.id, &y.id, mapping)
                && value_match(&x.attr, &y.attr, mapping)
                && value_match(&x.value, &y.value, mapping)
                && match (&x.referent, &y.referent) {
                    (Some(p), Some(q)) => value_match(p, q, mapping),
                    (None, None) => true,
                    _ => false,
                }
        }
        (Action::Call(x), Action::Call(y)) => {
            x.function == y.function
                && x.args.len() == y.args.len()
                && x.args.iter().zip(&y.args).all(|(p, q)| value_match(p, q, mapping))
        }
        _ => false,
    }
}

fn value_match(a: &RhsValue, b: &RhsValue, mapping: &mut Mapping) -> bool {
    match (a, b) {
        (RhsValue::Variable(x), RhsValue::Variable(y)) => mapping.bind(*x, *y),
        (RhsValue::Constant(x), RhsValue::Constant(y)) => x == y,
        (RhsValue::Call(x), RhsValue::Call(y)) => {
            x.function == y.function
                && x.args.len() == y.args.len()
                && x.args.iter().zip(&y.args).all(|(p, q)| value_match(p, q, mapping))
        }
        _ => false,
    }
}

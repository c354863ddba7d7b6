//! The order in which the matcher joins a rule's conditions.
//!
//! A cheap greedy heuristic, deterministic and dependent only on the rule's structure: start
//! from a state condition, then repeatedly take the cheapest condition whose identifier is
//! already bound, where conditions that bind fewer new variables (constants, bound variables)
//! are cheaper; ties go to source order. A negated condition goes in as soon as every variable
//! it shares with the rest of the rule is bound, so it prunes partial matches early. The
//! chosen order is shown in the network dump.

use smallvec::SmallVec;

use crate::ir::{Condition, Field, FieldTest, Triple, VarId};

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

/// Orders a list of conditions, given the variables bound before it.
pub fn order_conditions(conditions: &[Condition], bound_before: &VarSet) -> Order {
    let mut bound = bound_before.clone();
    let mut placed: SmallVec<[bool; 8]> = SmallVec::from_elem(false, conditions.len());
    let mut order = Order::new();
    // For each negation, the variables it shares with the rest of the list: it may go in
    // once those are bound. Positive conditions need nothing here.
    let needed: SmallVec<[Vec<VarId>; 8]> = conditions
        .iter()
        .enumerate()
        .map(|(index, condition)| match condition {
            Condition::Positive(_) => Vec::new(),
            _ => {
                let mut vars = Vec::new();
                condition.variables(&mut vars);
                vars.retain(|var| {
                    bound_before.contains(*var)
                        || conditions.iter().enumerate().any(|(other, c)| {
                            other != index
                                && matches!(c, Condition::Positive(t) if t.equality_variables().any(|v| v == *var))
                        })
                });
                vars
            }
        })
        .collect();

    let place_ready_negations =
        |bound: &VarSet, placed: &mut SmallVec<[bool; 8]>, order: &mut Order| {
            for (index, condition) in conditions.iter().enumerate() {
                if placed[index] || matches!(condition, Condition::Positive(_)) {
                    continue;
                }
                if needed[index].iter().all(|&var| bound.contains(var)) {
                    placed[index] = true;
                    order.push(placement_of(condition, index, bound));
                }
            }
        };

    place_ready_negations(&bound, &mut placed, &mut order);
    loop {
        let mut best: Option<(u32, usize)> = None;
        for (index, condition) in conditions.iter().enumerate() {
            let Condition::Positive(triple) = condition else { continue };
            if placed[index] {
                continue;
            }
            let Some(cost) = cost(triple, &bound) else { continue };
            if best.is_none_or(|(best_cost, _)| cost < best_cost) {
                best = Some((cost, index));
            }
        }
        let Some((_, index)) = best.or_else(|| {
            // Nothing is linked to what is bound (the checks report such rules); take the
            // first positive condition left so the order is still total.
            conditions
                .iter()
                .enumerate()
                .find(|(index, c)| !placed[*index] && matches!(c, Condition::Positive(_)))
                .map(|(index, _)| (u32::MAX, index))
        }) else {
            break;
        };
        placed[index] = true;
        if let Condition::Positive(triple) = &conditions[index] {
            bound.extend(triple.equality_variables());
        }
        order.push(Placement { index, inner: Vec::new() });
        place_ready_negations(&bound, &mut placed, &mut order);
    }
    // Negations whose variables are never bound (reported by the checks) go last.
    for (index, condition) in conditions.iter().enumerate() {
        if !placed[index] {
            order.push(placement_of(condition, index, &bound));
        }
    }
    order
}

fn placement_of(condition: &Condition, index: usize, bound: &VarSet) -> Placement {
    match condition {
        Condition::Conjunctive { conditions, .. } => {
            Placement { index, inner: order_conditions(conditions, bound).into_vec() }
        }
        _ => Placement { index, inner: Vec::new() },
    }
}

/// The cost of joining a triple next, or `None` when its identifier is not yet bound and it
/// is not a state condition.
fn cost(triple: &Triple, bound: &VarSet) -> Option<u32> {
    let is_goal = triple.id.iter().any(|test| matches!(test, FieldTest::Goal | FieldTest::Impasse));
    let id_bound = triple.variable_in(Field::Id).is_some_and(|var| bound.contains(var))
        || triple.id.iter().any(|test| matches!(test, FieldTest::Constant(_)));
    if !id_bound && !is_goal {
        return None;
    }
    let mut cost = 0;
    if !id_bound {
        // A new state: cheap only when nothing else is bound yet.
        cost += if bound.is_empty() { 0 } else { 3 };
    }
    cost += field_cost(&triple.attr, bound, 2);
    cost += field_cost(&triple.value, bound, 1);
    for field in Field::ALL {
        for test in triple.field(field) {
            if let FieldTest::RelationToVariable(_, var) = test
                && !bound.contains(*var)
            {
                cost += 1;
            }
        }
    }
    Some(cost)
}

fn field_cost(tests: &[FieldTest], bound: &VarSet, unbound_cost: u32) -> u32 {
    let constrained = tests.iter().any(|test| match test {
        FieldTest::Constant(_) | FieldTest::Disjunction(_) => true,
        FieldTest::Variable(var) => bound.contains(*var),
        _ => false,
    });
    if constrained { 0 } else { unbound_cost }
}

#[cfg(test)]
mod tests {
    use super::VarSet;
    use crate::ir::VarId;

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

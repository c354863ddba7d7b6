//! Backtracing: from a substate's results back to the superstate WMEs they depend on.
//!
//! Starting from the instantiations that made the results, every positive condition is
//! either *operational* (its identifier belongs to the superstate or higher: a ground, which
//! becomes a condition of the learned rule) or *local* (a substate WME, traced in turn through
//! the preference that put it in working memory). A selected operator is traced through the
//! preference that won it the decision, so the rule that proposed it counts too; a tie's
//! `^item` is traced to the superstate's acceptable preference for the item. Negated
//! conditions are kept when they test objects the grounds reach.
//!
//! Backtracing also records the explanation chunking variablizes (explanation-based
//! chunking, as Soar 9.6 does it): every field of every condition and action on the way has
//! an *identity*; tracing a condition through the action that made its WME joins their
//! identities, and an identity that met a literal constant on the other side (or the output
//! of an RHS function) is *literal*. The relational, disjunctive and LTI tests of every
//! condition on the way are kept as constraints on their identities, to be attached to the
//! chunk's variables of those identities (see `chunking`).

use rustc_hash::{FxHashMap, FxHashSet};
use smallvec::smallvec;
use tern_compiler::ir::{Action, Condition, Field, FieldTest, RhsValue, Rule, Triple, VarId};
use tern_compiler::symbols::Symbol;
use tern_grammar::Span;
use tern_grammar::ast;
use tern_grammar::ast::Relation;

use super::Agent;
use super::state::{
    ARCHITECTURAL, Inherited, InstId, MatchedWme, NO_ACTION, PrefId, Trace, WmeOrigin,
};
use crate::wm::WmeId;

mod bt_trace;

/// The identity of one field of a condition or action in the explanation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum IdentityKey {
    /// A variable of an instantiation's rule.
    Variable(InstId, VarId),
    /// A field a condition tests with no variable (only relations, or nothing).
    Field(InstId, u16, Field),
}

/// Identity sets: a union-find over identity keys, each set possibly literal.
#[derive(Debug, Clone, Default)]
pub(crate) struct Identities {
    index: FxHashMap<IdentityKey, u32>,
    parent: Vec<u32>,
    literal: Vec<bool>,
}

impl Identities {
    pub fn node(&mut self, key: IdentityKey) -> u32 {
        if let Some(&node) = self.index.get(&key) {
            return node;
        }
        let node = self.parent.len() as u32;
        self.parent.push(node);
        self.literal.push(false);
        self.index.insert(key, node);
        node
    }

    pub fn find(&mut self, node: u32) -> u32 {
        let mut root = node;
        while self.parent[root as usize] != root {
            root = self.parent[root as usize];
        }
        let mut current = node;
        while self.parent[current as usize] != root {
            let next = self.parent[current as usize];
            self.parent[current as usize] = root;
            current = next;
        }
        root
    }

    pub fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            let literal = self.literal[a as usize] || self.literal[b as usize];
            self.parent[b as usize] = a;
            self.literal[a as usize] = literal;
        }
    }

    pub fn literalize(&mut self, node: u32) {
        let root = self.find(node);
        self.literal[root as usize] = true;
    }

    pub fn is_literal(&mut self, node: u32) -> bool {
        let root = self.find(node);
        self.literal[root as usize]
    }

    /// Every key seen and its node, in the order the nodes were made.
    pub fn keys(&self) -> Vec<(IdentityKey, u32)> {
        let mut keys: Vec<(IdentityKey, u32)> =
            self.index.iter().map(|(&key, &node)| (key, node)).collect();
        keys.sort_by_key(|&(_, node)| node);
        keys
    }

    /// The set a key is in, if the key was ever seen.
    pub fn root_of(&mut self, key: IdentityKey) -> Option<u32> {
        let node = *self.index.get(&key)?;
        Some(self.find(node))
    }
}

/// What the other side of a traced field is.
enum Side {
    Identity(u32),
    Literal,
    /// The output of an RHS function.
    Output,
}

/// A ground and where it came from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GroundSource {
    pub instantiation: InstId,
    /// The token level of the condition in that instantiation's rule.
    pub level: u16,
}

/// A relational test found on a local condition, kept for the ground that carries its
/// identity.
#[derive(Debug, Clone)]
pub(crate) struct Constraint {
    /// The identity of the tested field.
    pub identity: u32,
    /// What the field held when it was tested.
    pub value: Symbol,
    pub test: ConstraintTest,
    /// The firing whose condition made the test, and the condition's token level.
    pub instantiation: InstId,
    pub level: u16,
}

#[derive(Debug, Clone)]
pub(crate) enum ConstraintTest {
    /// A relation with another identity, whose value at learning time was `value`.
    Relation {
        relation: Relation,
        identity: u32,
        value: Option<Symbol>,
    },
    RelationToConstant(Relation, Symbol),
    Disjunction(Box<[Symbol]>),
    /// `@+` (true) or `@-` (false).
    Lti(bool),
}

/// What backtracing found.
#[derive(Debug, Clone, Default)]
pub(crate) struct Backtrace {
    /// The superstate WMEs the results depend on, in Soar's order (newest found first).
    pub grounds: Vec<MatchedWme>,
    /// For each ground, the identity of each of its fields (`None`: literal by nature).
    pub ground_identities: Vec<[Option<u32>; 3]>,
    /// For each ground, the condition it matched (none for an item's acceptable preference).
    pub sources: Vec<Option<GroundSource>>,
    /// The negated conditions that test what the grounds reach, with the bound values
    /// written in (for justifications).
    pub negations: Vec<ast::Condition>,
    /// The same negated conditions, as (instantiation, condition index), for chunking.
    pub connected_negations: Vec<(InstId, usize)>,
    /// The instantiations backtraced through, in the order they were visited.
    pub visited: Vec<InstId>,
    /// Some backtraced rule tested `^quiescence t`.
    pub tested_quiescence: bool,
    /// Some negated condition tested only the substate.
    pub local_negation: bool,
    /// Some backtraced firing tested what semantic or episodic memory retrieved into the
    /// substate (its architectural instantiation was traced; Soar's `tested_LTM`).
    pub tested_ltm_recall: bool,
    pub identities: Identities,
    pub constraints: Vec<Constraint>,
    /// The instantiations of operator selection knowledge that were backtraced, in order.
    pub selection_knowledge: Vec<InstId>,
}

impl Inherited {
    /// What an explanation tested, for the first instantiation of the rule learned from it.
    pub(crate) fn of(backtrace: &Backtrace) -> Inherited {
        Inherited {
            ltm_recall: backtrace.tested_ltm_recall,
            local_negation: backtrace.local_negation,
            quiescence: backtrace.tested_quiescence,
        }
    }
}

/// A WME to trace, or a ground, as found in an instantiation.
#[derive(Debug, Clone, Copy)]
struct Found {
    wme: MatchedWme,
    source: Option<GroundSource>,
    trace: Trace,
    /// The identities of its fields.
    identities: [Option<u32>; 3],
}

/// The walk's accumulators.
#[derive(Default)]
struct Walk {
    grounds: Vec<Found>,
    ground_index: FxHashMap<u64, usize>,
    locals: Vec<Found>,
    negated: Vec<(InstId, usize)>,
    visited: Vec<InstId>,
    quiescence: bool,
    tested_ltm_recall: bool,
    /// A learned rule's instantiation backtraced through passed on a local negation.
    inherited_local_negation: bool,
    identities: Identities,
    constraints: Vec<Constraint>,
    /// Instantiations of a selected operator's selection knowledge, still to backtrace.
    selection_knowledge: Vec<InstId>,
    /// Those already taken from `selection_knowledge`, in order.
    selection_backtraced: Vec<InstId>,
    /// For a ground's WME (by time tag), the positions of the other grounds on it: the
    /// conditions that tested it with value identities of their own.
    twins: FxHashMap<u64, Vec<usize>>,
    /// How many value identities singletons joined.
    singleton_joins: u32,
}

impl Agent {
    /// Backtraces from results made by instantiations at `grounds_level + 1`.
    pub(crate) fn backtrace(&mut self, results: &[PrefId], grounds_level: u32) -> Backtrace {
        self.backtrace_number += 1;
        let mark = self.backtrace_number;
        let mut walk = Walk::default();
        for &result in results {
            let instantiation = self.pref(result).instantiation;
            self.trace_bt_result(result);
            self.backtrace_through(instantiation, mark, grounds_level, &mut walk);
        }
        self.trace_bt_locals_header();
        loop {
            let Some(local) = walk.locals.pop() else {
                // The selection knowledge of the substate's operators that were tested.
                match walk.selection_knowledge.pop() {
                    Some(instantiation) => {
                        if !walk.selection_backtraced.contains(&instantiation) {
                            walk.selection_backtraced.push(instantiation);
                        }
                        self.backtrace_through(instantiation, mark, grounds_level, &mut walk);
                        continue;
                    }
                    None => break,
                }
            };
            self.trace_bt_local(&local);
            match local.trace {
                Trace::Item(acceptable) => {
                    // The architecture's item instantiation: its condition is the
                    // superstate's acceptable preference, its action the item.
                    let found = Found {
                        wme: acceptable,
                        source: None,
                        trace: self.live_trace(acceptable, grounds_level + 1),
                        identities: [None, None, local.identities[Field::Value as usize]],
                    };
                    self.place(found, grounds_level, &mut walk);
                }
                Trace::Instantiation { instantiation, serial, action } => {
                    let live = self
                        .instantiations
                        .get(instantiation.0)
                        .is_some_and(|inst| inst.serial == serial);
                    if !live {
                        self.trace_bt_no_trace();
                        continue;
                    }
                    self.unify_with_action(&local, instantiation, action, &mut walk);
                    self.backtrace_through(instantiation, mark, grounds_level, &mut walk);
                }
                Trace::None => {
                    self.trace_bt_no_trace();
                    let quiescence_attr = self.symbols.constants.find_symbol("quiescence");
                    let data = local.wme.data;
                    if self.symbols.identifiers.is_goal(data.id)
                        && Some(data.attr) == quiescence_attr
                    {
                        walk.quiescence = true;
                    }
                }
            }
        }
        self.literalize_intermediate_functions(results, &mut walk);
        // Soar pushes grounds on the front of its list.
        walk.grounds.reverse();
        let reach = self.identifiers_reached(&walk.grounds);
        let mut negations = Vec::new();
        let mut connected_negations = Vec::new();
        let mut local_negation = walk.inherited_local_negation;
        for &(instantiation, index) in walk.negated.iter().rev() {
            match self.connected_negation(instantiation, index, &reach) {
                Some(condition) => {
                    negations.push(super::chunking::single_negation(condition));
                    connected_negations.push((instantiation, index));
                }
                None => local_negation = true,
            }
        }
        Backtrace {
            ground_identities: walk.grounds.iter().map(|found| found.identities).collect(),
            sources: walk.grounds.iter().map(|found| found.source).collect(),
            grounds: walk.grounds.iter().map(|found| found.wme).collect(),
            negations,
            connected_negations,
            visited: walk.visited,
            tested_quiescence: walk.quiescence,
            local_negation,
            tested_ltm_recall: walk.tested_ltm_recall,
            identities: walk.identities,
            constraints: walk.constraints,
            selection_knowledge: walk.selection_backtraced,
        }
    }

    /// Soar's rule repair: an identifier that a ground or a result is about but that no
    /// ground links to a state (a substate reached it through a WME of its own, such as an
    /// earlier result it kept a link to) gets the shortest path of superstate WMEs from a
    /// linked identifier to it, as grounds, so that the rule learned is connected.
    pub(crate) fn repair_links(
        &self,
        backtrace: &mut Backtrace,
        results: &[PrefId],
        grounds_level: u32,
    ) {
        let identifiers = &self.symbols.identifiers;
        let mut linked: Vec<Symbol> = Vec::new();
        let close = |linked: &mut Vec<Symbol>, grounds: &[MatchedWme]| loop {
            let before = linked.len();
            for ground in grounds {
                let data = ground.data;
                if identifiers.is_goal(data.id) && !linked.contains(&data.id) {
                    linked.push(data.id);
                }
                if linked.contains(&data.id)
                    && data.value.is_identifier()
                    && !linked.contains(&data.value)
                {
                    linked.push(data.value);
                }
            }
            if linked.len() == before {
                break;
            }
        };
        close(&mut linked, &backtrace.grounds);
        let mut targets: Vec<Symbol> = Vec::new();
        for id in backtrace
            .grounds
            .iter()
            .map(|ground| ground.data.id)
            .chain(results.iter().map(|&result| self.pref(result).id))
        {
            if !linked.contains(&id) && !targets.contains(&id) {
                targets.push(id);
            }
        }
        if targets.is_empty() {
            return;
        }
        if linked.is_empty()
            && let Some(goal) = self.goals.get(grounds_level as usize - 1)
        {
            linked.push(goal.id);
        }
        for target in targets {
            if linked.contains(&target) {
                continue;
            }
            let Some(path) = self.path_to(&linked, target, grounds_level) else { continue };
            for wme in path {
                backtrace.grounds.push(MatchedWme { wme, data: *self.memory.wme(wme) });
                backtrace.ground_identities.push([None; 3]);
                backtrace.sources.push(None);
            }
            close(&mut linked, &backtrace.grounds);
        }
    }

    /// The shortest chain of superstate WMEs (not acceptable preferences) from one of `from`
    /// to `target`, breadth first in working memory's order.
    fn path_to(&self, from: &[Symbol], target: Symbol, grounds_level: u32) -> Option<Vec<WmeId>> {
        let mut reached_by: FxHashMap<Symbol, Option<WmeId>> =
            from.iter().map(|&id| (id, None)).collect();
        let mut queue: std::collections::VecDeque<Symbol> = from.iter().copied().collect();
        while let Some(id) = queue.pop_front() {
            for wme in self.memory.of_id(id) {
                let data = self.memory.wme(wme);
                if data.acceptable
                    || !data.value.is_identifier()
                    || self.symbols.identifiers.level(data.value) > grounds_level
                    || reached_by.contains_key(&data.value)
                {
                    continue;
                }
                reached_by.insert(data.value, Some(wme));
                if data.value == target {
                    let mut path = Vec::new();
                    let mut at = target;
                    while let Some(&Some(wme)) = reached_by.get(&at) {
                        path.push(wme);
                        at = self.memory.wme(wme).id;
                    }
                    path.reverse();
                    return Some(path);
                }
                queue.push_back(data.value);
            }
        }
        None
    }

    fn is_live(&self, wme: MatchedWme) -> bool {
        self.memory.get(wme.wme).is_some_and(|live| live.timetag == wme.data.timetag)
    }

    /// A ground goes on the grounds once a WME and value identity; a local goes on the stack
    /// to be traced.
    ///
    /// A second condition on a ground's WME joins its identifier and attribute identities with
    /// the first's. Its value identity joins the first's when the WME is a singleton (see
    /// `singletons`) or its value an identifier (the chunk names identifiers by what they
    /// are); otherwise the condition is a ground of its own (Soar's manual: EBC keeps both
    /// conditions), unless its value identity is already one of the WME's, and the chunk
    /// merges the conditions that come out the same.
    fn place(&mut self, found: Found, grounds_level: u32, walk: &mut Walk) {
        if self.symbols.identifiers.level(found.wme.data.id) > grounds_level {
            walk.locals.push(found);
            return;
        }
        let timetag = found.wme.data.timetag;
        let Some(&position) = walk.ground_index.get(&timetag) else {
            walk.ground_index.insert(timetag, walk.grounds.len());
            walk.grounds.push(found);
            return;
        };
        let existing = walk.grounds[position].identities;
        for field in [Field::Id, Field::Attr] {
            match (existing[field as usize], found.identities[field as usize]) {
                (Some(a), Some(b)) => walk.identities.union(a, b),
                (None, theirs) => walk.grounds[position].identities[field as usize] = theirs,
                (Some(_), None) => {}
            }
        }
        let value = Field::Value as usize;
        match (existing[value], found.identities[value]) {
            (None, theirs) => walk.grounds[position].identities[value] = theirs,
            (Some(_), None) => {}
            (Some(a), Some(b)) => {
                let data = found.wme.data;
                if data.value.is_identifier() || self.is_singleton(&data) {
                    if walk.identities.find(a) != walk.identities.find(b) {
                        walk.singleton_joins += 1;
                    }
                    walk.identities.union(a, b);
                    return;
                }
                let root = walk.identities.find(b);
                let twins = walk.twins.entry(timetag).or_default();
                let mut seen = walk.grounds[position].identities[value]
                    .into_iter()
                    .chain(twins.iter().filter_map(|&twin| walk.grounds[twin].identities[value]));
                if seen.any(|node| walk.identities.find(node) == root) {
                    return;
                }
                let mut twin = found;
                twin.identities[Field::Id as usize] = walk.grounds[position].identities[0];
                twin.identities[Field::Attr as usize] = walk.grounds[position].identities[1];
                twins.push(walk.grounds.len());
                walk.grounds.push(twin);
            }
        }
    }

    /// Sorts an instantiation's conditions into grounds, locals and negations.
    fn backtrace_through(
        &mut self,
        instantiation: InstId,
        mark: u64,
        grounds_level: u32,
        walk: &mut Walk,
    ) {
        let Some(inst) = self.instantiations.get_mut(instantiation.0) else { return };
        if inst.backtrace_mark == mark {
            self.trace_bt_instantiation(instantiation, true);
            return;
        }
        inst.backtrace_mark = mark;
        if inst.production == ARCHITECTURAL {
            walk.tested_ltm_recall = true;
        }
        let inherited = inst.inherited;
        walk.tested_ltm_recall |= inherited.ltm_recall;
        walk.inherited_local_negation |= inherited.local_negation;
        walk.quiescence |= inherited.quiescence;
        walk.visited.push(instantiation);
        self.trace_bt_instantiation(instantiation, false);
        let inst = self.instantiations.get(instantiation.0).expect("just marked").clone();
        let production = self.network.get_production(inst.production).cloned();
        // The conditions are visited in the order the network matches them in, as Soar visits
        // an instantiation's conditions in its rule's reordered order: which of two equal
        // conditions of a chunk comes first (and so which variable is which) follows it.
        for position in 0..inst.wmes.len() {
            let matched = &inst.wmes[position];
            let level = position as u16 + 1;
            let placed = production.as_ref().and_then(|p| p.order.get(position));
            match matched {
                Some(matched) => {
                    let triple = placed.and_then(|placed| {
                        match production.as_ref().map(|p| &p.rule.conditions[placed.index]) {
                            Some(Condition::Positive(triple)) => Some(triple.clone()),
                            _ => None,
                        }
                    });
                    let mut identities = [None; 3];
                    if inst.production == ARCHITECTURAL {
                        // A memory's cue is read as it is: every field literal, so a chunk
                        // keeps the constants the retrieval depended on.
                        for field in Field::ALL {
                            let node = walk.identities.node(IdentityKey::Field(
                                instantiation,
                                level,
                                field,
                            ));
                            walk.identities.literalize(node);
                            identities[field as usize] = Some(node);
                        }
                    }
                    if let Some(triple) = &triple {
                        for field in Field::ALL {
                            let node = walk.identities.node(field_key(
                                instantiation,
                                level,
                                triple,
                                field,
                            ));
                            // A field the rule wrote as a constant is literal.
                            if triple
                                .field(field)
                                .iter()
                                .any(|test| matches!(test, FieldTest::Constant(_)))
                            {
                                walk.identities.literalize(node);
                            }
                            identities[field as usize] = Some(node);
                        }
                    }
                    let found = Found {
                        wme: *matched,
                        source: Some(GroundSource { instantiation, level }),
                        trace: inst.traces.get(position).copied().unwrap_or(Trace::None),
                        identities,
                    };
                    // Every condition's tests are constraints on its identities, a ground's as
                    // well as a local one's: a second condition on a ground's WME may carry
                    // tests the first did not, and each belongs on the chunk's variable.
                    if let Some(triple) = &triple {
                        self.record_constraints(
                            instantiation,
                            level,
                            triple,
                            &inst.bindings,
                            matched,
                            walk,
                        );
                    }
                    self.note_selection_knowledge(matched, grounds_level, walk);
                    self.place(found, grounds_level, walk);
                }
                None => {
                    if let Some(placed) = placed {
                        walk.negated.push((instantiation, placed.index));
                    }
                }
            }
        }
        self.trace_bt_lists(walk);
    }

    /// A condition that tested the selected operator of a substate: the instantiations of the
    /// operator's selection knowledge are backtraced too (see `osk`).
    fn note_selection_knowledge(&self, matched: &MatchedWme, grounds_level: u32, walk: &mut Walk) {
        let data = matched.data;
        if data.acceptable
            || self.symbols.identifiers.level(data.id) <= grounds_level
            || data.attr != self.operator
        {
            return;
        }
        let Some(goal) = self.goals.iter().find(|goal| goal.id == data.id) else { return };
        if goal.selected != Some((data.value, matched.wme)) {
            return;
        }
        for knowledge in &goal.selected_knowledge {
            let live = self
                .instantiations
                .get(knowledge.instantiation.0)
                .is_some_and(|inst| inst.serial == knowledge.serial);
            if live && !walk.selection_knowledge.contains(&knowledge.instantiation) {
                walk.selection_knowledge.push(knowledge.instantiation);
            }
        }
    }

    /// Joins the identities of a traced condition with those of the action that made its WME.
    fn unify_with_action(
        &self,
        local: &Found,
        instantiation: InstId,
        action: u16,
        walk: &mut Walk,
    ) {
        let Some(inst) = self.instantiations.get(instantiation.0) else { return };
        if inst.production == ARCHITECTURAL {
            // What a memory retrieved is literal: a chunk that tests it tests its values.
            for node in local.identities.into_iter().flatten() {
                walk.identities.literalize(node);
            }
            return;
        }
        let Some(production) = self.network.get_production(inst.production) else { return };
        let Some(Action::Make(make)) = production.rule.actions.get(usize::from(action)) else {
            return;
        };
        for (field, value) in
            [(Field::Id, &make.id), (Field::Attr, &make.attr), (Field::Value, &make.value)]
        {
            let side = match value {
                RhsValue::Variable(var) => {
                    Side::Identity(walk.identities.node(IdentityKey::Variable(instantiation, *var)))
                }
                RhsValue::Constant(_) => Side::Literal,
                RhsValue::Call(_) => Side::Output,
            };
            let mine = local.identities[field as usize];
            let Some(mine) = mine else { continue };
            match side {
                Side::Identity(theirs) => {
                    // A literal on either side makes both literal.
                    walk.identities.union(mine, theirs);
                }
                Side::Literal | Side::Output => walk.identities.literalize(mine),
            }
        }
    }

    /// Keeps the relational, disjunctive and LTI tests of a condition as constraints on its
    /// identities (Soar's manual, "Constraint Tracking").
    fn record_constraints(
        &self,
        instantiation: InstId,
        level: u16,
        triple: &Triple,
        bindings: &[Option<Symbol>],
        matched: &MatchedWme,
        walk: &mut Walk,
    ) {
        for field in Field::ALL {
            for test in triple.field(field) {
                let test = match test {
                    FieldTest::RelationToVariable(relation, var) => ConstraintTest::Relation {
                        relation: *relation,
                        identity: walk.identities.node(IdentityKey::Variable(instantiation, *var)),
                        value: bindings.get(var.index()).copied().flatten(),
                    },
                    FieldTest::RelationToConstant(relation, symbol) => {
                        ConstraintTest::RelationToConstant(*relation, *symbol)
                    }
                    FieldTest::Disjunction(choices) => ConstraintTest::Disjunction(choices.clone()),
                    FieldTest::IsLti => ConstraintTest::Lti(true),
                    FieldTest::IsNotLti => ConstraintTest::Lti(false),
                    _ => continue,
                };
                let identity = walk.identities.node(field_key(instantiation, level, triple, field));
                walk.constraints.push(Constraint {
                    identity,
                    value: matched.data.field(field),
                    test,
                    instantiation,
                    level,
                });
            }
        }
    }

    /// RHS functions in intermediate firings: their arguments are literal (the rule learned
    /// cannot compute the same value from variables it does not have).
    fn literalize_intermediate_functions(&self, results: &[PrefId], walk: &mut Walk) {
        let result_actions: FxHashSet<(InstId, u16)> = results
            .iter()
            .map(|&result| {
                let record = self.pref(result);
                (record.instantiation, record.action)
            })
            .collect();
        for &instantiation in &walk.visited {
            let Some(inst) = self.instantiations.get(instantiation.0) else { continue };
            let Some(production) = self.network.get_production(inst.production) else { continue };
            for (index, action) in production.rule.actions.iter().enumerate() {
                let Action::Make(make) = action else { continue };
                if result_actions.contains(&(instantiation, index as u16)) {
                    continue;
                }
                for value in [&make.attr, &make.value].into_iter().chain(make.referent.iter()) {
                    if let RhsValue::Call(call) = value {
                        let mut stack: Vec<&RhsValue> = call.args.iter().collect();
                        while let Some(arg) = stack.pop() {
                            match arg {
                                RhsValue::Variable(var) => {
                                    let node = walk
                                        .identities
                                        .node(IdentityKey::Variable(instantiation, *var));
                                    walk.identities.literalize(node);
                                }
                                RhsValue::Call(inner) => stack.extend(inner.args.iter()),
                                RhsValue::Constant(_) => {}
                            }
                        }
                    }
                }
            }
        }
    }

    /// How each local WME of a new instantiation at `match_level` came to be, taking a
    /// reference on every instantiation named, so it stays for backtracing.
    pub(crate) fn compute_traces(
        &mut self,
        wmes: &[Option<MatchedWme>],
        match_level: u32,
    ) -> Vec<Trace> {
        let traces: Vec<Trace> = wmes
            .iter()
            .map(|matched| match matched {
                Some(matched) => self.live_trace(*matched, match_level),
                None => Trace::None,
            })
            .collect();
        for trace in &traces {
            if let Trace::Instantiation { instantiation, .. } = trace
                && let Some(inst) = self.instantiations.get_mut(instantiation.0)
            {
                inst.references += 1;
            }
        }
        traces
    }

    /// The trace of a WME in working memory now, if it is local to `match_level`.
    fn live_trace(&self, matched: MatchedWme, match_level: u32) -> Trace {
        if self.symbols.identifiers.level(matched.data.id) < match_level || !self.is_live(matched) {
            return Trace::None;
        }
        if let Some(acceptable) = self.item_support(matched.wme) {
            return Trace::Item(MatchedWme { wme: acceptable, data: *self.memory.wme(acceptable) });
        }
        if let Some(WmeOrigin::Retrieval(instantiation)) =
            self.wme_info.get(matched.wme.index()).copied().flatten().map(|info| info.origin)
            && let Some(inst) = self.instantiations.get(instantiation.0)
        {
            return Trace::Instantiation { instantiation, serial: inst.serial, action: NO_ACTION };
        }
        match self.trace_of(matched.wme) {
            Some(preference) => {
                let instantiation = self.pref(preference).instantiation;
                match self.instantiations.get(instantiation.0) {
                    Some(inst) => Trace::Instantiation {
                        instantiation,
                        serial: inst.serial,
                        action: self.pref(preference).action,
                    },
                    None => Trace::None,
                }
            }
            None => Trace::None,
        }
    }

    /// The preference that put a local WME in working memory.
    fn trace_of(&self, wme: WmeId) -> Option<PrefId> {
        let info = self.wme_info.get(wme.index()).copied().flatten()?;
        let data = self.memory.wme(wme);
        match info.origin {
            WmeOrigin::Slot(_, preference) => {
                let record = self.preferences.get(preference.0)?;
                (record.in_memory || self.instantiations.get(record.instantiation.0).is_some())
                    .then_some(preference)
            }
            WmeOrigin::Acceptable(slot) => {
                let slot = self.slots.get(slot.0)?;
                [
                    tern_compiler::ir::PreferenceKind::Require,
                    tern_compiler::ir::PreferenceKind::Acceptable,
                ]
                .into_iter()
                .flat_map(|kind| slot.of_kind(kind).iter().copied())
                .find(|&p| self.pref(p).value == data.value)
            }
            WmeOrigin::Architecture => {
                // A selected operator is traced to the preference that won it the decision.
                let goal = self.goals.iter().find(|goal| goal.id == data.id)?;
                match goal.selected {
                    Some((operator, selected_wme))
                        if selected_wme == wme && operator == data.value =>
                    {
                        goal.selected_support.filter(|&p| {
                            self.preferences
                                .get(p.0)
                                .is_some_and(|record| record.value == operator && record.in_memory)
                        })
                    }
                    _ => None,
                }
            }
            WmeOrigin::Input | WmeOrigin::Retrieval(_) => None,
        }
    }

    /// Identifiers the grounds mention.
    fn identifiers_reached(&self, grounds: &[Found]) -> FxHashSet<Symbol> {
        let mut reach = FxHashSet::default();
        for found in grounds {
            let data = found.wme.data;
            for symbol in [data.id, data.attr, data.value] {
                if symbol.is_identifier() {
                    reach.insert(symbol);
                }
            }
        }
        reach
    }

    /// A negated condition of an instantiation, with its bound values written in, when it
    /// tests an object the grounds reach.
    fn connected_negation(
        &self,
        instantiation: InstId,
        index: usize,
        reach: &FxHashSet<Symbol>,
    ) -> Option<ast::Condition> {
        let inst = self.instantiations.get(instantiation.0)?;
        let production = self.network.get_production(inst.production)?;
        let rule = &production.rule;
        let condition = rule.conditions.get(index)?;
        let bound = |var: VarId| inst.bindings.get(var.index()).copied().flatten();
        let tests_reached = match condition {
            Condition::Negative(triple) => {
                triple.variable_in(Field::Id).and_then(bound).is_some_and(|id| reach.contains(&id))
            }
            Condition::Conjunctive { conditions, .. } => {
                conditions.iter().any(|inner| match inner {
                    Condition::Positive(triple) | Condition::Negative(triple) => triple
                        .variable_in(Field::Id)
                        .and_then(bound)
                        .is_some_and(|id| reach.contains(&id)),
                    Condition::Conjunctive { .. } => false,
                })
            }
            Condition::Positive(_) => false,
        };
        if !tests_reached {
            return None;
        }
        Some(self.condition_source(rule, condition, &|var| bound(var)))
    }

    /// An IR condition as syntax, with the variables `value_of` knows written as symbols.
    pub(crate) fn condition_source(
        &self,
        rule: &Rule,
        condition: &Condition,
        value_of: &dyn Fn(VarId) -> Option<Symbol>,
    ) -> ast::Condition {
        let name_of = |var: VarId| rule.variable(var).name.to_string();
        self.condition_syntax(condition, &|var| match value_of(var) {
            Some(symbol) => Term::Symbol(symbol),
            None => Term::Variable(name_of(var)),
        })
    }

    /// An IR condition as syntax, each variable written as `term_of` says.
    pub(crate) fn condition_syntax(
        &self,
        condition: &Condition,
        term_of: &dyn Fn(VarId) -> Term,
    ) -> ast::Condition {
        match condition {
            Condition::Positive(triple) => {
                ast::Condition::Positive(self.triple_syntax(triple, term_of))
            }
            Condition::Negative(triple) => ast::Condition::Negative {
                block: self.triple_syntax(triple, term_of),
                span: Span::SYNTHETIC,
            },
            Condition::Conjunctive { conditions, .. } => ast::Condition::Group {
                negated: true,
                conditions: conditions
                    .iter()
                    .map(|inner| self.condition_syntax(inner, term_of))
                    .collect(),
                span: Span::SYNTHETIC,
            },
        }
    }

    fn triple_syntax(
        &self,
        triple: &Triple,
        term_of: &dyn Fn(VarId) -> Term,
    ) -> ast::ConditionBlock {
        let goal_kind = triple.id.iter().find_map(|test| match test {
            FieldTest::Goal => Some(ast::GoalKind::State),
            FieldTest::Impasse => Some(ast::GoalKind::Impasse),
            _ => None,
        });
        let value = ast::ValueTest {
            value: ast::Value::Test(self.field_syntax(&triple.value, term_of)),
            acceptable: triple.acceptable,
            span: Span::SYNTHETIC,
        };
        ast::ConditionBlock {
            goal_kind,
            id: self.field_syntax(&triple.id, term_of),
            attributes: vec![ast::AttributeTest {
                negated: false,
                path: smallvec![self.field_syntax(&triple.attr, term_of)],
                values: smallvec![value],
                span: Span::SYNTHETIC,
            }],
            span: Span::SYNTHETIC,
        }
    }

    fn field_syntax(&self, tests: &[FieldTest], term_of: &dyn Fn(VarId) -> Term) -> ast::Test {
        let mut parts: Vec<ast::Test> = Vec::new();
        for test in tests {
            let part = match test {
                FieldTest::Variable(var) => self.term_test(term_of(*var)),
                FieldTest::Constant(symbol) => self.symbol_test(*symbol),
                FieldTest::RelationToVariable(relation, var) => ast::Test::Relation {
                    relation: *relation,
                    operand: self.term_operand(term_of(*var)),
                    span: Span::SYNTHETIC,
                },
                FieldTest::RelationToConstant(relation, symbol) => ast::Test::Relation {
                    relation: *relation,
                    operand: self.term_operand(Term::Symbol(*symbol)),
                    span: Span::SYNTHETIC,
                },
                FieldTest::Disjunction(choices) => ast::Test::Disjunction {
                    constants: choices.iter().map(|&choice| self.ast_constant(choice)).collect(),
                    span: Span::SYNTHETIC,
                },
                FieldTest::IsLti => {
                    ast::Test::Unary { test: ast::UnaryTest::IsLti, span: Span::SYNTHETIC }
                }
                FieldTest::IsNotLti => {
                    ast::Test::Unary { test: ast::UnaryTest::IsNotLti, span: Span::SYNTHETIC }
                }
                FieldTest::Goal | FieldTest::Impasse => continue,
            };
            parts.push(part);
        }
        match parts.len() {
            1 => parts.pop().expect("one part"),
            _ => ast::Test::Conjunction { tests: parts, span: Span::SYNTHETIC },
        }
    }

    pub(crate) fn term_test(&self, term: Term) -> ast::Test {
        match term {
            Term::Symbol(symbol) => self.symbol_test(symbol),
            Term::Variable(name) => {
                ast::Test::Variable(ast::Variable { name: name.into(), span: Span::SYNTHETIC })
            }
        }
    }

    pub(crate) fn term_operand(&self, term: Term) -> ast::Operand {
        match term {
            Term::Variable(name) => {
                ast::Operand::Variable(ast::Variable { name: name.into(), span: Span::SYNTHETIC })
            }
            Term::Symbol(symbol) => match self.symbol_test(symbol) {
                ast::Test::Identifier(identifier) => ast::Operand::Identifier(identifier),
                _ => ast::Operand::Constant(self.ast_constant(symbol)),
            },
        }
    }
}

/// What a variable of a learned rule's condition is written as.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum Term {
    Symbol(Symbol),
    Variable(String),
}

/// The identity key of one field of a condition.
pub(crate) fn field_key(
    instantiation: InstId,
    level: u16,
    triple: &Triple,
    field: Field,
) -> IdentityKey {
    match triple.variable_in(field) {
        Some(var) => IdentityKey::Variable(instantiation, var),
        None => IdentityKey::Field(instantiation, level, field),
    }
}

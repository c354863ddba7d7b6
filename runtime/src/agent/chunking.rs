//! Chunking: learning a rule from a substate's results.
//!
//! With learning on, the backtrace of a result (see `backtrace`) is turned into a rule that
//! would have made the result directly in the superstate: its grounds become conditions, its
//! identity sets become variables (every identifier is a variable; a constant is a variable
//! when every rule on the way matched it with a variable and none wrote it literally or
//! computed it with a function), relational tests travel with the identities they test, and
//! the results become actions. The rule is a syntax tree of the grammar crate, so it is
//! checked, compiled and printed like any rule: a learned rule is always reloadable source.
//!
//! The chunk is added to the live network at once. Its match on the WMEs it was learned
//! from is refracted: it does not fire again, but the instantiation made for it holds a copy
//! of each result and gives the result the chunk's support. Other matches fire as usual.

use compact_str::CompactString;
use rustc_hash::FxHashMap;
use smallvec::{SmallVec, smallvec};
use tern_compiler::ProductionId;
use tern_compiler::ir::{Action, Field, RhsValue, RuleKind, VarId};
use tern_compiler::symbols::{Constant, Symbol};
use tern_grammar::Span;
use tern_grammar::ast;

use super::backtrace::{Backtrace, Constraint, ConstraintTest, IdentityKey, Term};
use super::state::{InstId, Instantiation, MatchedWme, NO_ACTION, PrefId, Preference};
use super::{Agent, Loaded};
use crate::trace::TraceEvent;

mod formation;

/// `chunk always|never|only|except`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearningMode {
    Never,
    Always,
    /// Only in states a rule marked with `(force-learn <s>)`.
    Only,
    /// Everywhere except states a rule marked with `(dont-learn <s>)`.
    Except,
}

impl LearningMode {
    pub fn name(self) -> &'static str {
        match self {
            LearningMode::Never => "never",
            LearningMode::Always => "always",
            LearningMode::Only => "only",
            LearningMode::Except => "except",
        }
    }
}

/// The settings of `chunk`.
#[derive(Debug, Clone)]
pub struct LearningSettings {
    pub mode: LearningMode,
    /// Learn only in the lowest state that makes a result (no chunks built from chunks'
    /// firings higher up).
    pub bottom_only: bool,
    /// At most this many rules learned per decision cycle.
    pub max_chunks: u32,
    /// Keep chunks whose explanation saw a negation of the substate alone.
    pub allow_local_negations: bool,
    /// `chunk add-osk`: backtrace through every preference that selected a substate's
    /// operator, not only its require and prohibit preferences (see `osk`).
    pub add_osk: bool,
    /// `chunk automatically-create-singletons`: a WME made with a string attribute that has
    /// no singleton pattern gives it `(<any> ^ATTR <any>)` (see `singletons`).
    pub automatically_create_singletons: bool,
    /// `chunk user-singletons`: the singleton patterns join identities (off: only a selected
    /// operator does).
    pub user_singletons: bool,
    /// `chunk allow-opaque`: keep chunks whose explanation used what semantic or episodic
    /// memory retrieved in the substate (off: a justification is learned instead).
    pub allow_opaque: bool,
    /// The singleton patterns (`chunk singleton`).
    pub(crate) singletons: super::singletons::Singletons,
}

impl Default for LearningSettings {
    fn default() -> Self {
        LearningSettings {
            mode: LearningMode::Never,
            bottom_only: false,
            max_chunks: 50,
            allow_local_negations: true,
            add_osk: true,
            automatically_create_singletons: true,
            user_singletons: true,
            allow_opaque: true,
            singletons: Default::default(),
        }
    }
}

/// What became of an attempt to learn a chunk.
pub(crate) enum ChunkOutcome {
    Learned(InstId),
    /// Identical to a rule already loaded: nothing is added.
    Duplicate,
    /// The rule could not be built; a justification is made instead.
    Failed,
}

/// Names a chunk's variables as Soar prints them: `s` for an identifier field, `a` for an
/// attribute, the first letter of the attribute for a value; one counter per letter.
#[derive(Default)]
pub(crate) struct Namer {
    counters: [u32; 27],
    by_symbol: FxHashMap<Symbol, String>,
    by_identity: FxHashMap<u32, String>,
}

impl Namer {
    /// Gives every name its new name (see `formation::Renaming`).
    fn rename(&mut self, renaming: &formation::Renaming) {
        for name in self.by_symbol.values_mut().chain(self.by_identity.values_mut()) {
            *name = renaming.name(name);
        }
    }

    fn fresh(&mut self, hint: char) -> String {
        let letter = if hint.is_ascii_alphabetic() { hint.to_ascii_lowercase() } else { 'v' };
        let slot = (letter as u8 - b'a') as usize;
        self.counters[slot] += 1;
        format!("{letter}{}", self.counters[slot])
    }
}

impl Agent {
    pub fn learning(&self) -> &LearningSettings {
        &self.learning
    }

    pub fn learning_mut(&mut self) -> &mut LearningSettings {
        &mut self.learning
    }

    /// Whether a firing at `match_goal` learns chunks (rather than justifications).
    pub(crate) fn learns_in(&self, match_goal: Symbol) -> bool {
        match self.learning.mode {
            LearningMode::Never => false,
            LearningMode::Always => true,
            LearningMode::Only => self.effects.force_learn.contains(&match_goal),
            LearningMode::Except => !self.effects.dont_learn.contains(&match_goal),
        }
    }

    /// Learns a chunk for a firing's results.
    pub(crate) fn build_chunk(
        &mut self,
        firing: InstId,
        results: &[PrefId],
        backtrace: &mut Backtrace,
    ) -> ChunkOutcome {
        let Some(source) = self.chunk_source(firing, results, backtrace) else {
            return ChunkOutcome::Failed;
        };
        let ChunkSource {
            production,
            depth,
            original,
            ground_conditions,
            negation_conditions,
            namer,
        } = source;
        let name = production.name.text.clone();
        // Soar refuses a rule whose function calls are given a variable no condition binds
        // (a new identifier made in the substate), and says so; it then makes a
        // justification, and says so again when the justification is formed.
        let ungrounded = formation::ungrounded_calls(&production);
        if !ungrounded.is_empty() {
            let mut message = String::from(
                "Attempted to add rule with ungrounded action(s).\nThe following RHS actions \
                 contain variables that are not tested\nin a positive condition on the LHS: \n",
            );
            for action in &ungrounded {
                message.push_str("\n        ");
                message.push_str(action);
            }
            for _ in 0..2 {
                self.emit(TraceEvent::LearningMessage { message: message.clone() });
            }
            return ChunkOutcome::Failed;
        }
        // Watch level 2 shows a rejected rule as it was built, as Soar's does; the agent keeps
        // the tree it adds, so a copy is kept for that, and only when it may be shown.
        let kept = self.watching(2).then(|| production.clone());
        let (loaded, diagnostics) = self.add_production_as(production, Some(RuleKind::Chunk));
        let production = match loaded {
            Loaded::Added { production, .. } => production,
            Loaded::Duplicate { .. } => {
                self.stats.chunk_duplicates += 1;
                self.chunk_was_duplicate(firing);
                return ChunkOutcome::Duplicate;
            }
            Loaded::Rejected => {
                if let Some(kept) = kept {
                    let reasons: Vec<String> = diagnostics
                        .iter()
                        .filter(|d| d.is_error())
                        .map(|d| d.message.clone())
                        .collect();
                    self.emit(TraceEvent::Warning {
                        message: format!(
                            "could not learn {name} ({}); a justification is made instead:\n{}",
                            reasons.join("; "),
                            tern_grammar::print_production(&kept)
                        ),
                    });
                }
                return ChunkOutcome::Failed;
            }
        };
        let explanation =
            self.explanation_of(backtrace, &ground_conditions, &negation_conditions, Some(&namer));
        if let Some(info) = self.productions.info_mut(production) {
            info.naming_depth = depth;
            info.original_name = Some(original);
            info.explanation = Some(Box::new(explanation));
        }
        self.stats.chunks_made += 1;
        self.trace_learned(production);
        self.chunk_learned(firing, production);
        ChunkOutcome::Learned(self.learned_instantiation(production, firing, results, backtrace))
    }

    /// What `explain` shows of a learned rule: the firings backtraced through, for each
    /// ground (and each negation kept) the learned rule's condition it became, the identities
    /// and identity sets with what each set became (`names`: the chunk's variables; none for a
    /// justification, which tests every value as it is), the constraints, and the selection
    /// knowledge included.
    pub(crate) fn explanation_of(
        &self,
        backtrace: &Backtrace,
        conditions: &[String],
        negations: &[String],
        names: Option<&Namer>,
    ) -> super::Explanation {
        let firings = backtrace
            .visited
            .iter()
            .filter_map(|&instantiation| {
                let inst = self.instantiations.get(instantiation.0)?;
                Some(super::FiringExplanation {
                    rule: inst.rule.to_string(),
                    wmes: inst
                        .wmes
                        .iter()
                        .flatten()
                        .map(|matched| self.wme_data_text(&matched.data, true))
                        .collect(),
                })
            })
            .collect();
        let grounds = backtrace
            .grounds
            .iter()
            .zip(&backtrace.sources)
            .zip(conditions)
            .map(|((ground, source), condition)| {
                let matched = source.and_then(|source| {
                    let inst = self.instantiations.get(source.instantiation.0)?;
                    let production = self.network.get_production(inst.production)?;
                    let placed = production.order.get(usize::from(source.level).checked_sub(1)?)?;
                    let tern_compiler::ir::Condition::Positive(triple) =
                        production.rule.conditions.get(placed.index)?
                    else {
                        return None;
                    };
                    let text =
                        tern_compiler::dump::triple_text(&production.rule, triple, &|symbol| {
                            self.symbol_text(symbol)
                        });
                    Some((inst.rule.to_string(), text))
                });
                super::GroundExplanation {
                    wme: self.wme_data_text(&ground.data, true),
                    matched,
                    condition: condition.clone(),
                }
            })
            .collect();
        let negations = backtrace
            .connected_negations
            .iter()
            .zip(negations)
            .filter_map(|(&(instantiation, _), condition)| {
                let inst = self.instantiations.get(instantiation.0)?;
                Some(super::NegationExplanation {
                    rule: inst.rule.to_string(),
                    condition: condition.clone(),
                })
            })
            .collect();
        let analysis = self.identity_analysis(backtrace, names);
        super::Explanation {
            decision: self.cycle.d_cycle_count,
            firings,
            grounds,
            negations,
            identities: analysis.identities,
            identity_sets: analysis.sets,
            constraints: analysis.constraints,
            selection_knowledge: analysis.selection_knowledge,
        }
    }

    /// The identities of an explanation, their sets and what each set became, and the
    /// constraints on them (`explain identity`, `explain constraints`).
    fn identity_analysis(&self, backtrace: &Backtrace, names: Option<&Namer>) -> IdentityAnalysis {
        let mut identities = backtrace.identities.clone();
        let keys = identities.keys();
        let number_of = |instantiation: InstId| {
            backtrace
                .visited
                .iter()
                .position(|&visited| visited == instantiation)
                .map_or(0, |p| p + 1)
        };
        let rule_of = |instantiation: InstId| {
            self.instantiations
                .get(instantiation.0)
                .map_or_else(|| "(gone)".to_owned(), |inst| inst.rule.to_string())
        };
        // The value a key held when its firing matched.
        let value_of = |key: IdentityKey| -> Option<Symbol> {
            match key {
                IdentityKey::Variable(instantiation, var) => self
                    .instantiations
                    .get(instantiation.0)?
                    .bindings
                    .get(var.index())
                    .copied()
                    .flatten(),
                IdentityKey::Field(instantiation, level, field) => self
                    .instantiations
                    .get(instantiation.0)?
                    .wmes
                    .get(usize::from(level).checked_sub(1)?)?
                    .as_ref()
                    .map(|matched| matched.data.field(field)),
            }
        };
        let key_name = |key: IdentityKey| -> String {
            let production = |instantiation: InstId| {
                let inst = self.instantiations.get(instantiation.0)?;
                self.network.get_production(inst.production)
            };
            match key {
                IdentityKey::Variable(instantiation, var) => match production(instantiation) {
                    Some(production) if var.index() < production.rule.variables.len() => {
                        format!("<{}>", production.rule.variable(var).name)
                    }
                    _ => format!("<v{}>", var.index()),
                },
                IdentityKey::Field(instantiation, level, field) => {
                    let field_name = match field {
                        Field::Id => "identifier",
                        Field::Attr => "attribute",
                        Field::Value => "value",
                    };
                    let condition = production(instantiation)
                        .and_then(|p| p.order.get(usize::from(level).checked_sub(1)?))
                        .map_or(usize::from(level), |placed| placed.index + 1);
                    format!("{field_name} of condition {condition}")
                }
            }
        };
        // The sets, in the order their first identity was met.
        let mut members: Vec<(u32, Vec<IdentityKey>)> = Vec::new();
        let mut identity_rows = Vec::with_capacity(keys.len());
        for &(key, node) in &keys {
            let set = identities.find(node);
            match members.iter_mut().find(|(root, _)| *root == set) {
                Some((_, keys)) => keys.push(key),
                None => members.push((set, vec![key])),
            }
            let instantiation = match key {
                IdentityKey::Variable(instantiation, _) | IdentityKey::Field(instantiation, ..) => {
                    instantiation
                }
            };
            identity_rows.push(super::IdentityExplanation {
                identity: node,
                instantiation: number_of(instantiation),
                rule: rule_of(instantiation),
                name: key_name(key),
                set,
            });
        }
        let in_rule: rustc_hash::FxHashSet<u32> = backtrace
            .ground_identities
            .iter()
            .flatten()
            .flatten()
            .map(|&node| identities.find(node))
            .collect();
        let mut mappings: FxHashMap<u32, super::IdentityMapping> = FxHashMap::default();
        let mut sets = Vec::with_capacity(members.len());
        for (set, keys) in &members {
            let values: Vec<Symbol> = keys.iter().filter_map(|&key| value_of(key)).collect();
            let variable = names.and_then(|names| {
                names.by_identity.get(set).or_else(|| {
                    values
                        .iter()
                        .filter(|value| value.is_identifier())
                        .find_map(|value| names.by_symbol.get(value))
                })
            });
            let mapping = match (variable, values.first()) {
                (Some(name), _) => super::IdentityMapping::Variable(name.clone()),
                (None, Some(&value)) if names.is_none() || identities.is_literal(*set) => {
                    super::IdentityMapping::Literal(self.symbol_text(value))
                }
                _ => super::IdentityMapping::Unmapped,
            };
            mappings.insert(*set, mapping.clone());
            sets.push(super::IdentitySetExplanation {
                set: *set,
                mapping,
                // An identifier's set is carried by the chunk's variable for the identifier.
                in_rule: in_rule.contains(set)
                    || matches!(mappings.get(set), Some(super::IdentityMapping::Variable(_))),
            });
        }
        let mapping_of = |identities: &mut super::backtrace::Identities, node: u32| {
            let set = identities.find(node);
            (set, mappings.get(&set).cloned().unwrap_or(super::IdentityMapping::Unmapped))
        };
        let node_names: FxHashMap<u32, String> =
            keys.iter().map(|&(key, node)| (node, key_name(key))).collect();
        let mut constraints = Vec::with_capacity(backtrace.constraints.len());
        for constraint in &backtrace.constraints {
            let (set, on) = mapping_of(&mut identities, constraint.identity);
            let (test, written) = match &constraint.test {
                ConstraintTest::Relation { relation, identity, value } => {
                    let (_, other) = mapping_of(&mut identities, *identity);
                    let other = match other {
                        super::IdentityMapping::Variable(name) => format!("<{name}>"),
                        super::IdentityMapping::Literal(text) => text,
                        super::IdentityMapping::Unmapped => match value {
                            Some(value) => format!("{} (ungrounded)", self.symbol_text(*value)),
                            None => "(ungrounded)".to_owned(),
                        },
                    };
                    let written =
                        node_names.get(identity).cloned().unwrap_or_else(|| "?".to_owned());
                    (
                        format!("{} {other}", relation.as_str()),
                        format!("{} {written}", relation.as_str()),
                    )
                }
                ConstraintTest::RelationToConstant(relation, symbol) => {
                    let text = format!("{} {}", relation.as_str(), self.symbol_text(*symbol));
                    (text.clone(), text)
                }
                ConstraintTest::Disjunction(choices) => {
                    let choices: Vec<String> =
                        choices.iter().map(|&choice| self.symbol_text(choice)).collect();
                    let text = format!("<< {} >>", choices.join(" "));
                    (text.clone(), text)
                }
                ConstraintTest::Lti(linked) => {
                    let text = if *linked { "@+" } else { "@-" }.to_owned();
                    (text.clone(), text)
                }
            };
            let condition = self
                .instantiations
                .get(constraint.instantiation.0)
                .and_then(|inst| self.network.get_production(inst.production))
                .and_then(|production| {
                    let placed =
                        production.order.get(usize::from(constraint.level).checked_sub(1)?)?;
                    let tern_compiler::ir::Condition::Positive(triple) =
                        production.rule.conditions.get(placed.index)?
                    else {
                        return None;
                    };
                    Some(tern_compiler::dump::triple_text(&production.rule, triple, &|symbol| {
                        self.symbol_text(symbol)
                    }))
                })
                .unwrap_or_default();
            constraints.push(super::ConstraintExplanation {
                set,
                on,
                test,
                written,
                instantiation: number_of(constraint.instantiation),
                rule: rule_of(constraint.instantiation),
                condition,
            });
        }
        let selection_knowledge = backtrace
            .selection_knowledge
            .iter()
            .map(|&instantiation| (number_of(instantiation), rule_of(instantiation)))
            .collect();
        IdentityAnalysis { identities: identity_rows, sets, constraints, selection_knowledge }
    }

    fn symbol_text(&self, symbol: Symbol) -> String {
        let mut text = String::new();
        self.symbols.write_symbol(&mut text, symbol);
        text
    }

    /// The chunk as a syntax tree, with its name.
    fn chunk_source(
        &mut self,
        firing: InstId,
        results: &[PrefId],
        backtrace: &mut Backtrace,
    ) -> Option<ChunkSource> {
        let mut namer = Namer::default();
        let identities = &mut backtrace.identities;
        // An identifier is named after the attribute that first leads to it, `s` if none does.
        for ground in &backtrace.grounds {
            let data = ground.data;
            if data.value.is_identifier() && !namer.by_symbol.contains_key(&data.value) {
                let name = namer.fresh(self.hint_of(data.attr));
                namer.by_symbol.insert(data.value, name);
            }
        }
        // The grounds' fields as terms.
        let mut rows: Vec<[Term; 3]> = Vec::with_capacity(backtrace.grounds.len());
        for (ground, fields) in backtrace.grounds.iter().zip(&backtrace.ground_identities) {
            let data = ground.data;
            let attr_hint = self.hint_of(data.attr);
            let mut row: [Term; 3] =
                [Term::Symbol(data.id), Term::Symbol(data.attr), Term::Symbol(data.value)];
            for field in Field::ALL {
                let symbol = data.field(field);
                let hint = match field {
                    Field::Id => 's',
                    Field::Attr => 'a',
                    Field::Value => attr_hint,
                };
                if symbol.is_identifier() {
                    let name = namer.by_symbol.get(&symbol).cloned().unwrap_or_else(|| {
                        let name = namer.fresh(hint);
                        namer.by_symbol.insert(symbol, name.clone());
                        name
                    });
                    row[field as usize] = Term::Variable(name);
                    continue;
                }
                let Some(node) = fields[field as usize] else { continue };
                if identities.is_literal(node) {
                    continue;
                }
                let root = identities.find(node);
                let name = namer.by_identity.get(&root).cloned().unwrap_or_else(|| {
                    let name = namer.fresh(hint);
                    namer.by_identity.insert(root, name.clone());
                    name
                });
                row[field as usize] = Term::Variable(name);
            }
            rows.push(row);
        }
        // The constraints of the explanation, each on the chunk's variable of its identity.
        let extra = self.enforce_constraints(
            Grounds {
                wmes: &backtrace.grounds,
                identities: &backtrace.ground_identities,
                sources: &backtrace.sources,
            },
            &backtrace.constraints,
            &rows,
            &namer,
            identities,
        );

        // Conditions, one a ground (and one a negation kept), to be ordered as Soar orders
        // the learned rule and then grouped per identifier (see `formation`). The deepest
        // state tested is the chunk's root and tests `state`; so does any other state it
        // does not reach through the conditions.
        let roots = self.chunk_roots(&backtrace.grounds);
        let mut pieces: Vec<ast::Condition> = Vec::new();
        // What `explain` shows: the condition each ground became (named as the chunk's
        // variables are named once the rule has its form).
        let mut ground_pieces: Vec<ast::Condition> = Vec::with_capacity(rows.len());
        // Soar's "Merging Redundant Conditions": conditions whose three elements came out the
        // same (the same identity sets or constants) are one condition.
        let mut placed: rustc_hash::FxHashSet<(&[Term; 3], bool)> = Default::default();
        for (index, row) in rows.iter().enumerate() {
            let ground = backtrace.grounds[index].data;
            let merged = !placed.insert((row, ground.acceptable));
            let with_extra = |term: &Term, tests: &[ast::Test]| -> ast::Test {
                let base = self.term_test(term.clone());
                if tests.is_empty() {
                    return base;
                }
                let mut all = vec![base];
                all.extend(tests.iter().cloned());
                ast::Test::Conjunction { tests: all, span: Span::SYNTHETIC }
            };
            let attribute = ast::AttributeTest {
                negated: false,
                path: smallvec![with_extra(&row[1], &extra[index][1])],
                values: smallvec![ast::ValueTest {
                    value: ast::Value::Test(with_extra(&row[2], &extra[index][2])),
                    acceptable: ground.acceptable,
                    span: Span::SYNTHETIC,
                }],
                span: Span::SYNTHETIC,
            };
            let goal_kind = roots.contains(&ground.id).then_some(ast::GoalKind::State);
            let piece =
                formation::single(goal_kind, with_extra(&row[0], &extra[index][0]), attribute);
            ground_pieces.push(piece.clone());
            if !merged {
                pieces.push(piece);
            }
        }
        let mut negation_pieces: Vec<ast::Condition> = Vec::new();
        for (negation_index, &(instantiation, index)) in
            backtrace.connected_negations.iter().enumerate()
        {
            let Some(inst) = self.instantiations.get(instantiation.0) else { continue };
            let Some(production) = self.network.get_production(inst.production) else { continue };
            let Some(condition) = production.rule.conditions.get(index) else { continue };
            let rule = &production.rule;
            let bindings = &inst.bindings;
            let mut local_names: FxHashMap<VarId, String> = FxHashMap::default();
            let mut terms: FxHashMap<VarId, Term> = FxHashMap::default();
            let mut variables = Vec::new();
            condition.variables(&mut variables);
            for var in variables {
                if terms.contains_key(&var) {
                    continue;
                }
                let term = match bindings.get(var.index()).copied().flatten() {
                    Some(value) if value.is_identifier() => match namer.by_symbol.get(&value) {
                        Some(name) => Term::Variable(name.clone()),
                        None => {
                            Term::Variable(format!("{}*n{negation_index}", rule.variable(var).name))
                        }
                    },
                    Some(value) => {
                        let node = identities.root_of(IdentityKey::Variable(instantiation, var));
                        match node.and_then(|root| namer.by_identity.get(&root)) {
                            Some(name) => Term::Variable(name.clone()),
                            None => Term::Symbol(value),
                        }
                    }
                    None => {
                        // A variable of the negation alone is named, as every variable of a
                        // chunk, after the attribute that leads to it.
                        let letter = local_hint(condition, var)
                            .map(|attr| self.hint_of(attr))
                            .or_else(|| rule.variable(var).name.chars().next())
                            .unwrap_or('v');
                        let name = local_names
                            .entry(var)
                            .or_insert_with(|| format!("{letter}*n{negation_index}"))
                            .clone();
                        Term::Variable(name)
                    }
                };
                terms.insert(var, term);
            }
            let negation = single_negation(self.condition_syntax(condition, &|var| {
                terms.get(&var).cloned().unwrap_or(Term::Variable("v*".into()))
            }));
            negation_pieces.push(negation);
        }
        pieces.extend(negation_pieces.iter().cloned());

        // Actions: the results, variablized the same way; new objects get new variables.
        let mut new_names: FxHashMap<Symbol, String> = FxHashMap::default();
        let mut actions: Vec<ast::Action> = Vec::new();
        for &result in results {
            let record = self.pref(result).clone();
            let action =
                self.result_action(firing, &record, &mut namer, &mut new_names, identities);
            actions.push(ast::Action::Make(action));
        }

        // The form Soar gives the rule: its conditions in the order the matcher joins them,
        // grouped per identifier, the actions on one identifier together, and the variables
        // named in the order they are printed.
        let ordered = self.learned_order(pieces);
        let mut conditions = formation::group_by_identifier(ordered);
        let mut actions = formation::merge_actions(actions);
        let renaming = formation::Renaming::of(&conditions, &actions);
        for condition in conditions.iter_mut().chain(&mut ground_pieces).chain(&mut negation_pieces)
        {
            renaming.condition(condition);
        }
        for action in &mut actions {
            renaming.action(action);
        }
        namer.rename(&renaming);
        let ground_conditions: Vec<String> = ground_pieces.iter().map(condition_text).collect();
        let negation_conditions: Vec<String> = negation_pieces.iter().map(condition_text).collect();

        let super::learning_controls::LearnedName { name, depth, original } =
            self.learned_rule_name(firing, super::learning_controls::LearnedKind::Chunk, true);
        Some(ChunkSource {
            production: ast::Production {
                name: ast::Name { text: name.into(), span: Span::SYNTHETIC },
                doc: None,
                flags: vec![ast::FlagItem { flag: ast::Flag::Chunk, span: Span::SYNTHETIC }],
                conditions,
                actions,
                span: Span::SYNTHETIC,
            },
            depth,
            original,
            ground_conditions,
            negation_conditions,
            namer,
        })
    }

    /// The conditions of a learned rule, one a WME or a negation, in the order the matcher
    /// would join them: Soar reorders a learned rule before adding it, and prints it in that
    /// order. Conditions that do not lower one to one (never the case for what chunking
    /// builds) keep the order given.
    fn learned_order(&mut self, pieces: Vec<ast::Condition>) -> Vec<ast::Condition> {
        let probe = ast::Production {
            name: ast::Name { text: "chunk*order".into(), span: Span::SYNTHETIC },
            doc: None,
            flags: Vec::new(),
            conditions: pieces,
            actions: Vec::new(),
            span: Span::SYNTHETIC,
        };
        let (rule, _) = self.lower(&probe);
        let mut pieces = probe.conditions;
        let Some(rule) = rule else { return pieces };
        if rule.conditions.len() != pieces.len() {
            return pieces;
        }
        // The constant table ranks Soar's own constants first, as Soar's reorderer does.
        let order = tern_compiler::order::order_conditions(
            &rule.conditions,
            &tern_compiler::order::VarSet::default(),
            self.network.ordering(),
        );
        let mut slots: Vec<Option<ast::Condition>> = pieces.drain(..).map(Some).collect();
        let mut ordered: Vec<ast::Condition> = order
            .iter()
            .filter_map(|placement| slots.get_mut(placement.index).and_then(Option::take))
            .collect();
        // Anything the order left out keeps its place at the end.
        ordered.extend(slots.into_iter().flatten());
        ordered
    }

    /// Soar's "Enforcement of constraints" and "Polishing conditions": each constraint the
    /// explanation placed on an identity becomes a test on the field of the chunk's
    /// conditions that carries the identity, whichever rule and condition it came from.
    ///
    /// * A constraint on a literal identity is met by the constant the chunk tests and is
    ///   dropped (`^word { object <> ungrounded }` is `^word object`), unless it relates the
    ///   identity to a variable of the chunk: then it is turned around and goes on that
    ///   variable (`3 < <limit>` becomes `^limit { <l1> > 3 }`).
    /// * A constraint on an identity no condition carries, or one that refers to such an
    ///   identity (ungrounded: it has no variable and no constant in the chunk), is left out.
    /// * Disjunctions on one field become one disjunction of the values they share.
    fn enforce_constraints(
        &self,
        Grounds { wmes: grounds, identities: ground_identities, sources }: Grounds<'_>,
        constraints: &[Constraint],
        rows: &[[Term; 3]],
        namer: &Namer,
        identities: &mut super::backtrace::Identities,
    ) -> Vec<[Vec<ast::Test>; 3]> {
        // Each field's tests in two lists: those of the ground's own condition, in the order
        // written, and those the rest of the explanation placed on its identity.
        let mut own: Vec<[Vec<ast::Test>; 3]> = vec![Default::default(); rows.len()];
        let mut added: Vec<[Vec<ast::Test>; 3]> = vec![Default::default(); rows.len()];
        let mut push = |constraint: &Constraint, (index, field): (usize, Field), test| {
            let from_ground = sources.get(index).copied().flatten().is_some_and(|source| {
                source.instantiation == constraint.instantiation && source.level == constraint.level
            });
            let list = if from_ground { &mut own } else { &mut added };
            let tests = &mut list[index][field as usize];
            if !tests.contains(&test) {
                tests.push(test);
            }
        };
        for constraint in constraints {
            let target = constraint_target(
                grounds,
                ground_identities,
                identities,
                constraint.identity,
                constraint.value,
            );
            let literal = match target {
                Some((index, field)) => matches!(rows[index][field as usize], Term::Symbol(_)),
                None => {
                    !constraint.value.is_identifier() && identities.is_literal(constraint.identity)
                }
            };
            if literal {
                // Met by the constant, unless it relates the constant to a variable.
                if let ConstraintTest::Relation { relation, identity, value: Some(value) } =
                    constraint.test
                    && let Some((index, field)) =
                        constraint_target(grounds, ground_identities, identities, identity, value)
                    && matches!(rows[index][field as usize], Term::Variable(_))
                {
                    let test = ast::Test::Relation {
                        relation: tern_compiler::network::converse(relation),
                        operand: self.term_operand(Term::Symbol(constraint.value)),
                        span: Span::SYNTHETIC,
                    };
                    push(constraint, (index, field), test);
                }
                continue;
            }
            let Some(target) = target else { continue };
            let test = match &constraint.test {
                ConstraintTest::Relation { relation, identity, value } => {
                    let node = Some(identities.find(*identity));
                    // A referent the chunk has no variable for (ungrounded) is tested as the
                    // value it had, as Soar does (`^size { <s2> > 2 }`); an ungrounded
                    // identifier cannot be, and the test is left out.
                    let term = match self.referent_term(node, *value, namer, identities) {
                        Some(term) => term,
                        None => match value {
                            Some(value) if !value.is_identifier() => Term::Symbol(*value),
                            _ => continue,
                        },
                    };
                    ast::Test::Relation {
                        relation: *relation,
                        operand: self.term_operand(term),
                        span: Span::SYNTHETIC,
                    }
                }
                ConstraintTest::RelationToConstant(relation, symbol) => ast::Test::Relation {
                    relation: *relation,
                    operand: self.term_operand(Term::Symbol(*symbol)),
                    span: Span::SYNTHETIC,
                },
                ConstraintTest::Disjunction(choices) => ast::Test::Disjunction {
                    constants: choices.iter().map(|&choice| self.ast_constant(choice)).collect(),
                    span: Span::SYNTHETIC,
                },
                ConstraintTest::Lti(linked) => ast::Test::Unary {
                    test: if *linked { ast::UnaryTest::IsLti } else { ast::UnaryTest::IsNotLti },
                    span: Span::SYNTHETIC,
                },
            };
            push(constraint, target, test);
        }
        // Soar adds each constraint in front of the tests already there, after the equality
        // test: the last one found comes first, and the ground's own tests last
        // (`{ <d1> > <f1> > 5 >= 23 }`, `{ <w1> <> object <> nothing }`).
        let mut extra = own;
        for (tests, added) in extra.iter_mut().flatten().zip(added.into_iter().flatten()) {
            let mut all: Vec<ast::Test> = added.into_iter().rev().collect();
            all.append(tests);
            *tests = all;
            merge_disjunctions(tests);
        }
        extra
    }

    /// The states a chunk's conditions start from: the deepest state among the grounds, and
    /// every other state the grounds do not link it to.
    fn chunk_roots(&self, grounds: &[MatchedWme]) -> Vec<Symbol> {
        let mut states: Vec<Symbol> = Vec::new();
        for ground in grounds {
            if self.symbols.identifiers.is_goal(ground.data.id) && !states.contains(&ground.data.id)
            {
                states.push(ground.data.id);
            }
        }
        states.sort_by_key(|&state| std::cmp::Reverse(self.symbols.identifiers.level(state)));
        let mut reached: Vec<Symbol> = Vec::new();
        let mut roots = Vec::new();
        for state in states {
            if reached.contains(&state) {
                continue;
            }
            roots.push(state);
            let mut stack = vec![state];
            while let Some(id) = stack.pop() {
                if reached.contains(&id) {
                    continue;
                }
                reached.push(id);
                for ground in grounds {
                    if ground.data.id == id && ground.data.value.is_identifier() {
                        stack.push(ground.data.value);
                    }
                }
            }
        }
        roots
    }

    /// The first letter of an attribute, for naming the variable of its value.
    fn hint_of(&self, attr: Symbol) -> char {
        match self.symbols.constant(attr) {
            Some(Constant::Str(text)) => text.chars().next().unwrap_or('v'),
            Some(Constant::Int(_)) => 'i',
            Some(Constant::Float(_)) => 'f',
            None => self.symbols.identifiers.get(attr).map_or('v', |data| data.letter as char),
        }
    }

    /// The referent of a relational test (or an argument of a function call) in a chunk: the
    /// variable of its identity when the chunk has one, its value when the identity is
    /// literal or unknown, and none when the identity is ungrounded (an identifier the chunk
    /// does not test, or a value whose identity no condition of the chunk carries).
    fn referent_term(
        &self,
        node: Option<u32>,
        value: Option<Symbol>,
        namer: &Namer,
        identities: &mut super::backtrace::Identities,
    ) -> Option<Term> {
        if let Some(value) = value
            && value.is_identifier()
        {
            return namer.by_symbol.get(&value).map(|name| Term::Variable(name.clone()));
        }
        if let Some(node) = node {
            let root = identities.find(node);
            if let Some(name) = namer.by_identity.get(&root) {
                return Some(Term::Variable(name.clone()));
            }
            if !identities.is_literal(root) {
                return None;
            }
        }
        value.map(Term::Symbol)
    }

    /// One result as an action of the chunk.
    fn result_action(
        &self,
        firing: InstId,
        record: &Preference,
        namer: &mut Namer,
        new_names: &mut FxHashMap<Symbol, String>,
        identities: &mut super::backtrace::Identities,
    ) -> ast::MakeAction {
        let action = self
            .instantiations
            .get(record.instantiation.0)
            .and_then(|inst| self.network.get_production(inst.production))
            .and_then(|production| production.rule.actions.get(usize::from(record.action)))
            .and_then(|action| match action {
                Action::Make(make) if record.action != NO_ACTION => Some(make.clone()),
                _ => None,
            });
        let from_firing = record.instantiation == firing;
        let mut value_of = |value: Option<&RhsValue>,
                            symbol: Symbol,
                            hint: char,
                            namer: &mut Namer|
         -> ast::RhsValue {
            if let (true, Some(RhsValue::Call(call))) = (from_firing, value) {
                return ast::RhsValue::Call(self.chunk_call(
                    record.instantiation,
                    call,
                    namer,
                    new_names,
                    identities,
                ));
            }
            self.chunk_rhs_symbol(
                record.instantiation,
                value,
                symbol,
                hint,
                namer,
                new_names,
                identities,
            )
        };
        let attr_hint = self.hint_of(record.attr);
        let id = value_of(action.as_ref().map(|a| &a.id), record.id, 's', namer);
        let attr = value_of(action.as_ref().map(|a| &a.attr), record.attr, 'a', namer);
        let value = value_of(action.as_ref().map(|a| &a.value), record.value, attr_hint, namer);
        let referent = record.referent.map(|referent| {
            value_of(action.as_ref().and_then(|a| a.referent.as_ref()), referent, attr_hint, namer)
        });
        let preference = super::results::preference_syntax(record.kind, referent);
        // `+` is implied; Soar writes it only for operators.
        let preferences =
            if preference == ast::Preference::Acceptable && record.attr != self.operator {
                Vec::new()
            } else {
                vec![ast::PreferenceItem { preference, span: Span::SYNTHETIC }]
            };
        ast::MakeAction {
            id,
            attributes: vec![ast::RhsAttribute {
                path: smallvec![attr],
                values: smallvec![ast::RhsValueItem { value, preferences, span: Span::SYNTHETIC }],
                span: Span::SYNTHETIC,
            }],
            span: Span::SYNTHETIC,
        }
    }

    /// A value of a result in a chunk's action.
    #[allow(clippy::too_many_arguments)] // The variablization state, passed apart for clarity.
    fn chunk_rhs_symbol(
        &self,
        instantiation: InstId,
        value: Option<&RhsValue>,
        symbol: Symbol,
        hint: char,
        namer: &mut Namer,
        new_names: &mut FxHashMap<Symbol, String>,
        identities: &mut super::backtrace::Identities,
    ) -> ast::RhsValue {
        let variable = |name: String| {
            ast::RhsValue::Variable(ast::Variable { name: name.into(), span: Span::SYNTHETIC })
        };
        if symbol.is_identifier() {
            if let Some(name) = namer.by_symbol.get(&symbol) {
                return variable(name.clone());
            }
            let name = new_names.entry(symbol).or_insert_with(|| namer.fresh(hint)).clone();
            return variable(name);
        }
        if let Some(RhsValue::Variable(var)) = value
            && let Some(root) = identities.root_of(IdentityKey::Variable(instantiation, *var))
            && let Some(name) = namer.by_identity.get(&root)
        {
            return variable(name.clone());
        }
        ast::RhsValue::Constant(self.ast_constant(symbol))
    }

    /// A function call of the result-making action, its arguments variablized.
    fn chunk_call(
        &self,
        instantiation: InstId,
        call: &tern_compiler::ir::FunctionCall,
        namer: &mut Namer,
        new_names: &mut FxHashMap<Symbol, String>,
        identities: &mut super::backtrace::Identities,
    ) -> ast::FunctionCall {
        let bindings: Vec<Option<Symbol>> = self
            .instantiations
            .get(instantiation.0)
            .map(|inst| inst.bindings.clone())
            .unwrap_or_default();
        let args = call
            .args
            .iter()
            .map(|arg| match arg {
                RhsValue::Call(inner) => ast::RhsValue::Call(self.chunk_call(
                    instantiation,
                    inner,
                    namer,
                    new_names,
                    identities,
                )),
                RhsValue::Constant(symbol) => ast::RhsValue::Constant(self.ast_constant(*symbol)),
                RhsValue::Variable(var) => {
                    let value = bindings.get(var.index()).copied().flatten();
                    let node = identities.root_of(IdentityKey::Variable(instantiation, *var));
                    match self.referent_term(node, value, namer, identities) {
                        Some(Term::Variable(name)) => ast::RhsValue::Variable(ast::Variable {
                            name: name.into(),
                            span: Span::SYNTHETIC,
                        }),
                        Some(Term::Symbol(symbol)) => self.symbol_rhs(symbol),
                        // An identifier the chunk does not test (one the firing made for an
                        // unbound variable, say) is made anew by each firing, as Soar's
                        // unbound RHS variables are; a literal one would not outlive `init`.
                        None => match value {
                            Some(symbol) => self.chunk_rhs_symbol(
                                instantiation,
                                None,
                                symbol,
                                self.hint_of(symbol),
                                namer,
                                new_names,
                                identities,
                            ),
                            None => ast::RhsValue::Constant(ast::Constant {
                                value: ast::ConstantValue::Symbol(CompactString::default()),
                                span: Span::SYNTHETIC,
                            }),
                        },
                    }
                }
            })
            .collect();
        ast::FunctionCall {
            name: ast::Name { text: call.name.as_ref().into(), span: Span::SYNTHETIC },
            args,
            span: Span::SYNTHETIC,
        }
    }

    /// The instantiation of a learned rule for the match it was learned from: it holds a copy
    /// of each result, with the rule's support.
    pub(crate) fn learned_instantiation(
        &mut self,
        production: ProductionId,
        firing: InstId,
        results: &[PrefId],
        backtrace: &Backtrace,
    ) -> InstId {
        let grounds: Vec<u64> = {
            let mut timetags: Vec<u64> =
                backtrace.grounds.iter().map(|ground| ground.data.timetag).collect();
            timetags.sort_unstable();
            timetags.dedup();
            timetags
        };
        let match_id =
            self.matcher.matches_of(&self.network, production).into_iter().find(|&match_id| {
                let mut levels = Vec::new();
                self.matcher.match_wmes(match_id, &mut levels);
                let mut timetags: Vec<u64> =
                    levels.iter().flatten().map(|&wme| self.memory.wme(wme).timetag).collect();
                timetags.sort_unstable();
                timetags.dedup();
                timetags == grounds
            });
        let (wmes, match_goal, match_level) = match match_id {
            Some(match_id) => {
                self.drop_pending(match_id);
                self.match_contents(match_id)
            }
            None => {
                self.learned_rule_did_not_match(production);
                let mut wmes: Vec<Option<MatchedWme>> = Vec::new();
                for ground in &backtrace.grounds {
                    if !wmes.iter().flatten().any(|seen| seen.data.timetag == ground.data.timetag) {
                        wmes.push(Some(*ground));
                    }
                }
                let level = wmes
                    .iter()
                    .flatten()
                    .map(|matched| self.symbols.identifiers.level(matched.data.id))
                    .max()
                    .unwrap_or(1)
                    .clamp(1, self.goals.len() as u32);
                (wmes, self.goals[level as usize - 1].id, level)
            }
        };
        let bindings = match self.network.get_production(production) {
            Some(compiled) => (0..compiled.rule.variables.len())
                .map(|index| {
                    compiled.bindings[index].and_then(|location| {
                        wmes.get(usize::from(location.level) - 1)
                            .copied()
                            .flatten()
                            .map(|matched| matched.data.field(location.field))
                    })
                })
                .collect(),
            None => Vec::new(),
        };
        let o_supported = self.learned_support(firing, results, &wmes, match_goal);
        let traces =
            if match_level >= 2 { self.compute_traces(&wmes, match_level) } else { Vec::new() };
        self.instantiation_serial += 1;
        let serial = self.instantiation_serial;
        let rule: std::sync::Arc<str> = self
            .productions
            .info(production)
            .map(|info| info.name.as_str())
            .unwrap_or("learned")
            .into();
        let instantiation = InstId(self.instantiations.insert(Instantiation {
            production,
            rule,
            match_id,
            match_goal,
            match_level,
            wmes,
            bindings,
            preferences: SmallVec::new(),
            live_preferences: 0,
            o_supported,
            learned: true,
            backtrace_mark: 0,
            serial,
            traces,
            references: 0,
            inherited: super::state::Inherited::of(backtrace),
        }));
        let mut clones: SmallVec<[PrefId; 4]> = SmallVec::new();
        for (index, &result) in results.iter().enumerate() {
            let record = self.pref(result);
            let clone = Preference {
                action: u16::try_from(index).unwrap_or(NO_ACTION),
                kind: record.kind,
                id: record.id,
                attr: record.attr,
                value: record.value,
                referent: record.referent,
                o_supported,
                instantiation,
                slot: None,
                level: match_level,
                sequence: 0,
                in_memory: false,
                goal_position: 0,
            };
            clones.push(PrefId(self.preferences.insert(clone)));
        }
        if let Some(inst) = self.instantiations.get_mut(instantiation.0) {
            inst.preferences = clones;
        }
        if let Some(match_id) = match_id {
            self.matcher.fire(match_id, instantiation.0);
        }
        instantiation
    }
}

/// A backtrace's grounds: the WMEs, the identities of their fields, and the conditions they
/// matched.
#[derive(Clone, Copy)]
struct Grounds<'a> {
    wmes: &'a [MatchedWme],
    identities: &'a [[Option<u32>; 3]],
    sources: &'a [Option<super::backtrace::GroundSource>],
}

/// The constant attribute of a condition (or of a condition inside it) whose value is `var`.
fn local_hint(condition: &tern_compiler::ir::Condition, var: VarId) -> Option<Symbol> {
    use tern_compiler::ir::{Condition, FieldTest};
    match condition {
        Condition::Positive(triple) | Condition::Negative(triple) => {
            let leads = triple.value.contains(&FieldTest::Variable(var));
            match triple.attr.first() {
                Some(FieldTest::Constant(attr)) if leads => Some(*attr),
                _ => None,
            }
        }
        Condition::Conjunctive { conditions, .. } => {
            conditions.iter().find_map(|inner| local_hint(inner, var))
        }
    }
}

/// The ground and field a constraint on an identity goes on: the first ground whose value
/// (else attribute, else identifier) carries it. An identifier is one variable wherever it
/// appears, so it is found by its symbol; a constant is found through its identity.
fn constraint_target(
    grounds: &[MatchedWme],
    ground_identities: &[[Option<u32>; 3]],
    identities: &mut super::backtrace::Identities,
    identity: u32,
    value: Symbol,
) -> Option<(usize, Field)> {
    let root = identities.find(identity);
    for field in [Field::Value, Field::Attr, Field::Id] {
        for (index, fields) in ground_identities.iter().enumerate() {
            let same = if value.is_identifier() {
                grounds[index].data.field(field) == value
            } else {
                fields[field as usize].is_some_and(|node| identities.find(node) == root)
            };
            if same {
                return Some((index, field));
            }
        }
    }
    None
}

/// A negated conjunction of one positive condition is that condition negated:
/// `-{ (<s1> ^test-item 20) }` is `-(<s1> ^test-item 20)`, as Soar forms a learned rule.
pub(crate) fn single_negation(condition: ast::Condition) -> ast::Condition {
    match condition {
        ast::Condition::Group { negated: true, mut conditions, span }
            if conditions.len() == 1 && matches!(conditions[0], ast::Condition::Positive(_)) =>
        {
            match conditions.pop() {
                Some(ast::Condition::Positive(block)) => ast::Condition::Negative { block, span },
                Some(other) => {
                    ast::Condition::Group { negated: true, conditions: vec![other], span }
                }
                None => ast::Condition::Group { negated: true, conditions, span },
            }
        }
        other => other,
    }
}

/// Soar's polishing of disjunctions: several disjunctions on one field become the first,
/// holding only the values every one of them allows (`{ << a b c >> << b c d >> }` is
/// `<< b c >>`).
fn merge_disjunctions(tests: &mut Vec<ast::Test>) {
    let mut first: Option<usize> = None;
    let mut index = 0;
    while index < tests.len() {
        let ast::Test::Disjunction { constants, .. } = &tests[index] else {
            index += 1;
            continue;
        };
        let Some(kept) = first else {
            first = Some(index);
            index += 1;
            continue;
        };
        let other = constants.clone();
        tests.remove(index);
        if let ast::Test::Disjunction { constants, .. } = &mut tests[kept] {
            constants.retain(|constant| other.contains(constant));
        }
    }
}

/// A condition of a learned rule on one line, as `explain` shows it: `(<s1> ^operator <o1> +)`,
/// `-(<b1> ^painted yes)`, `-{ (<p1> ^block <b2>) (<b2> ^on <b1>) }`.
pub(crate) fn condition_text(condition: &ast::Condition) -> String {
    use tern_grammar::printer::format_test;
    let block_text = |block: &ast::ConditionBlock| {
        let mut text = String::from("(");
        match block.goal_kind {
            Some(ast::GoalKind::State) => text.push_str("state "),
            Some(ast::GoalKind::Impasse) => text.push_str("impasse "),
            None => {}
        }
        text.push_str(&format_test(&block.id));
        for attribute in &block.attributes {
            text.push_str(if attribute.negated { " -^" } else { " ^" });
            let path: Vec<String> = attribute.path.iter().map(format_test).collect();
            text.push_str(&path.join("."));
            for value in &attribute.values {
                text.push(' ');
                match &value.value {
                    ast::Value::Test(test) => text.push_str(&format_test(test)),
                    ast::Value::Structured { .. } => text.push_str("(...)"),
                }
                if value.acceptable {
                    text.push_str(" +");
                }
            }
        }
        text.push(')');
        text
    };
    match condition {
        ast::Condition::Positive(block) => block_text(block),
        ast::Condition::Negative { block, .. } => format!("-{}", block_text(block)),
        ast::Condition::Group { negated, conditions, .. } => {
            let inner: Vec<String> = conditions.iter().map(condition_text).collect();
            format!("{}{{ {} }}", if *negated { "-" } else { "" }, inner.join(" "))
        }
    }
}

/// A chunk about to be added.
struct ChunkSource {
    production: ast::Production,
    depth: u32,
    original: String,
    /// For each ground, the condition it became (for `explain`).
    ground_conditions: Vec<String>,
    /// For each connected negation, the condition the chunk tests.
    negation_conditions: Vec<String>,
    /// The chunk's variable names, by identity set and by identifier (for `explain`).
    namer: Namer,
}

/// What `identity_analysis` finds.
struct IdentityAnalysis {
    identities: Vec<super::IdentityExplanation>,
    sets: Vec<super::IdentitySetExplanation>,
    constraints: Vec<super::ConstraintExplanation>,
    selection_knowledge: Vec<(usize, String)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn symbol(text: &str) -> ast::Constant {
        ast::Constant { value: ast::ConstantValue::Symbol(text.into()), span: Span::SYNTHETIC }
    }

    fn disjunction(values: &[&str]) -> ast::Test {
        ast::Test::Disjunction {
            constants: values.iter().map(|value| symbol(value)).collect(),
            span: Span::SYNTHETIC,
        }
    }

    fn variable(name: &str) -> ast::Test {
        ast::Test::Variable(ast::Variable { name: name.into(), span: Span::SYNTHETIC })
    }

    #[test]
    fn disjunctions_on_one_field_become_one_of_the_values_they_share() {
        let mut tests =
            vec![disjunction(&["a", "b", "c"]), variable("x"), disjunction(&["b", "c", "d"])];
        merge_disjunctions(&mut tests);
        assert_eq!(tests, vec![disjunction(&["b", "c"]), variable("x")]);
        let mut one = vec![disjunction(&["a"])];
        merge_disjunctions(&mut one);
        assert_eq!(one, vec![disjunction(&["a"])]);
    }

    fn block(id: &str, attribute: &str, value: &str) -> ast::ConditionBlock {
        ast::ConditionBlock {
            goal_kind: None,
            id: variable(id),
            attributes: vec![ast::AttributeTest {
                negated: false,
                path: smallvec![ast::Test::Constant(symbol(attribute))],
                values: smallvec![ast::ValueTest {
                    value: ast::Value::Test(ast::Test::Constant(symbol(value))),
                    acceptable: false,
                    span: Span::SYNTHETIC,
                }],
                span: Span::SYNTHETIC,
            }],
            span: Span::SYNTHETIC,
        }
    }

    #[test]
    fn a_negated_conjunction_of_one_condition_is_a_negated_condition() {
        let group =
            |conditions| ast::Condition::Group { negated: true, conditions, span: Span::SYNTHETIC };
        let one = group(vec![ast::Condition::Positive(block("s1", "test-item", "twenty"))]);
        assert_eq!(
            condition_text(&single_negation(one)),
            "-(<s1> ^test-item twenty)",
            "one positive condition"
        );
        let two = group(vec![
            ast::Condition::Positive(block("s1", "a", "b")),
            ast::Condition::Positive(block("s1", "c", "d")),
        ]);
        assert_eq!(condition_text(&single_negation(two)), "-{ (<s1> ^a b) (<s1> ^c d) }");
        // A negated negation inside is a positive test, not a negated condition.
        let inner = group(vec![ast::Condition::Negative {
            block: block("s1", "a", "b"),
            span: Span::SYNTHETIC,
        }]);
        assert_eq!(condition_text(&single_negation(inner)), "-{ -(<s1> ^a b) }");
    }
}

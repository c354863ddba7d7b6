//! What substates give their superstates: results, the justifications that support them, and
//! the goal dependency set.
//!
//! When a rule that matched in a substate makes a preference for an object of a higher state
//! (or for an object linked to one), that preference is a *result*. Soar backtraces from the
//! result through the instantiations of the substate to the superstate WMEs it depends on
//! (see `backtrace`), and builds a rule from them: a justification when learning is off (a
//! chunk when it is on). The rule's own instantiation holds a copy of each result, whose
//! support is the rule's: o-support when the rule tests the superstate's selected operator,
//! i-support otherwise. So a result outlives its substate exactly as long as its reasons do.
//!
//! The goal dependency set of a substate collects the superstate WMEs its persistent WMEs
//! were derived from; when one of them leaves working memory, the substate is removed.

use smallvec::smallvec;
use tern_compiler::ProductionId;
use tern_compiler::ir::{PreferenceKind, RuleKind};
use tern_compiler::symbols::{Constant, Symbol};
use tern_grammar::Span;
use tern_grammar::ast;

use super::backtrace::Backtrace;
use super::state::{InstId, MatchedWme, PrefId, WmeOrigin};
use super::{Agent, Loaded};
use crate::trace::TraceEvent;
use crate::wm::WmeId;

impl Agent {
    /// Called when an instantiation has fired, before its preferences are asserted: if it
    /// matched in a substate and made results, a justification is built for them; its
    /// instantiation joins the wave's new instantiations (and may itself have results higher
    /// up, which are learned in turn).
    #[inline]
    pub(crate) fn learn_from(&mut self, instantiation: InstId, newly: &mut Vec<InstId>) {
        // Most firings match at the top state, which has no superstate to give results to.
        if self.instantiations.get(instantiation.0).is_some_and(|inst| inst.match_level > 1) {
            self.learn_from_substate(instantiation, newly);
        }
    }

    /// `learn_from` for an instantiation that matched in a substate.
    fn learn_from_substate(&mut self, instantiation: InstId, newly: &mut Vec<InstId>) {
        let Some(inst) = self.instantiations.get(instantiation.0) else { return };
        let (match_level, match_goal) = (inst.match_level, inst.match_goal);
        let results = self.collect_results(instantiation);
        if results.is_empty() {
            return;
        }
        if self.rules_this_decision >= self.learning.max_chunks {
            return;
        }
        if self.reached_max_dupes(instantiation) {
            return;
        }
        let mut learn = self.learns_in(match_goal);
        let goal_allows =
            self.goals.get(match_level as usize - 1).is_none_or(|goal| goal.allow_bottom_up);
        if learn && self.learning.bottom_only && !goal_allows {
            learn = false;
        }
        if learn {
            // Learning here: the states above may not learn from it bottom-up.
            for goal in self.goals.iter_mut().take(match_level as usize - 1) {
                goal.allow_bottom_up = false;
            }
        }
        let mut backtrace = self.backtrace(&results, match_level - 1);
        self.repair_links(&mut backtrace, &results, match_level - 1);
        if backtrace.grounds.is_empty() {
            // Nothing in the superstate supports the results: they live and die with the
            // substate, and no rule is learned.
            if self.watching(2)
                && let Some(inst) = self.instantiations.get(instantiation.0)
            {
                let rule = inst.rule.to_string();
                self.emit(TraceEvent::NoConditionsLearned { rule });
            }
            self.learning_warning("Chunking failure:  Rule learned had no conditions.");
            return;
        }
        // Soar's correctness filters: a chunk that may be wrong is learned as a
        // justification instead (Soar prints nothing; `chunk stats` counts it). Soar 9.6.3
        // accepts `chunk allow-opaque off` but learns the same chunk as with it on (the
        // recalled values are constants of the chunk either way), so the setting does not
        // filter here; `chunk stats` counts the chunk as having tested a retrieval.
        let correctness_risk = backtrace.tested_quiescence
            || (backtrace.local_negation && !self.learning.allow_local_negations);
        let as_chunk = learn && !correctness_risk;
        if learn && backtrace.local_negation && !self.learning.allow_local_negations {
            self.learning_warning("Chunking failure:  Problem-solving contained negated reasoning about sub-state structures.");
        }
        if backtrace.local_negation {
            if as_chunk {
                self.stats.chunks_local_negation += 1;
            } else {
                self.stats.justifications_local_negation += 1;
            }
        }
        if backtrace.tested_ltm_recall {
            if as_chunk {
                self.stats.chunks_ltm_recall += 1;
            } else {
                self.stats.justifications_ltm_recall += 1;
            }
        }
        if learn && backtrace.tested_quiescence {
            self.stats.skipped_quiescence += 1;
        }
        // A chunk that could not be built is learned as a justification.
        let mut reverted = false;
        if as_chunk {
            match self.build_chunk(instantiation, &results, &mut backtrace) {
                super::chunking::ChunkOutcome::Learned(chunk) => {
                    newly.push(chunk);
                    self.learn_from(chunk, newly);
                    return;
                }
                super::chunking::ChunkOutcome::Duplicate => return,
                super::chunking::ChunkOutcome::Failed => reverted = true,
            }
        }
        if let Some(justification) =
            self.build_justification(instantiation, &results, &backtrace, reverted)
        {
            newly.push(justification);
            self.learn_from(justification, newly);
        }
    }

    /// The results of a firing: its preferences for objects of higher states, and the
    /// preferences on local objects that those link into the superstate.
    fn collect_results(&self, instantiation: InstId) -> Vec<PrefId> {
        let inst = self.instantiations.get(instantiation.0).expect("checked by the caller");
        let match_level = inst.match_level;
        let mut results: Vec<PrefId> = Vec::new();
        let mut followed: Vec<Symbol> = Vec::new();
        // Soar walks the preferences newest action first.
        for &preference in inst.preferences.iter().rev() {
            let record = self.pref(preference);
            if self.symbols.identifiers.level(record.id) < match_level {
                self.add_result(
                    preference,
                    match_level,
                    &mut results,
                    &mut followed,
                    instantiation,
                );
            }
        }
        results
    }

    fn add_result(
        &self,
        preference: PrefId,
        match_level: u32,
        results: &mut Vec<PrefId>,
        followed: &mut Vec<Symbol>,
        firing: InstId,
    ) {
        let record = self.pref(preference);
        let duplicate = results.iter().any(|&other| {
            let other = self.pref(other);
            other.id == record.id
                && other.attr == record.attr
                && other.value == record.value
                && other.kind == record.kind
                && other.referent == record.referent
        });
        if duplicate {
            return;
        }
        if self.instantiations.get(record.instantiation.0).map(|i| i.match_level)
            != Some(match_level)
        {
            return;
        }
        results.insert(0, preference);
        let (value, referent) = (record.value, record.referent);
        self.follow(value, match_level, results, followed, firing);
        if let Some(referent) = referent {
            self.follow(referent, match_level, results, followed, firing);
        }
    }

    /// Takes the preferences on a local object linked from a result along as results too.
    fn follow(
        &self,
        symbol: Symbol,
        match_level: u32,
        results: &mut Vec<PrefId>,
        followed: &mut Vec<Symbol>,
        firing: InstId,
    ) {
        if !symbol.is_identifier()
            || self.symbols.identifiers.level(symbol) < match_level
            || followed.contains(&symbol)
        {
            return;
        }
        followed.push(symbol);
        let slots: Vec<_> =
            self.slots_of_id.get(&symbol).map(|list| list.to_vec()).unwrap_or_default();
        for slot in slots {
            let preferences: Vec<PrefId> =
                self.slot_ref(slot).preferences.iter().flatten().copied().collect();
            for preference in preferences {
                self.add_result(preference, match_level, results, followed, firing);
            }
            let values: Vec<Symbol> = self
                .slot_ref(slot)
                .wmes
                .iter()
                .map(|&(wme, _)| self.memory.wme(wme).value)
                .collect();
            for value in values {
                self.follow(value, match_level, results, followed, firing);
            }
        }
        let own: Vec<PrefId> = self
            .instantiations
            .get(firing.0)
            .map(|inst| {
                inst.preferences.iter().copied().filter(|&p| self.pref(p).id == symbol).collect()
            })
            .unwrap_or_default();
        for preference in own {
            self.add_result(preference, match_level, results, followed, firing);
        }
    }

    /// Makes the justification for a firing's results and its instantiation. `reverted`: a
    /// chunk was named for them but could not be built, so the justification takes no number
    /// of its own in the decision (see [`Agent::learned_rule_name`]).
    fn build_justification(
        &mut self,
        firing: InstId,
        results: &[PrefId],
        backtrace: &Backtrace,
        reverted: bool,
    ) -> Option<InstId> {
        let super::learning_controls::LearnedName { name, depth, original } = self
            .learned_rule_name(
                firing,
                super::learning_controls::LearnedKind::Justification,
                !reverted,
            );
        let production = self.justification_source(&name, results, backtrace);
        let (loaded, diagnostics) =
            self.add_production_as(production, Some(RuleKind::Justification));
        let production_id = match loaded {
            Loaded::Added { production, .. } => production,
            Loaded::Duplicate { .. } | Loaded::Rejected => {
                for diagnostic in diagnostics.iter().filter(|d| d.is_error()) {
                    self.emit(TraceEvent::Error {
                        rule: Some(name.clone()),
                        message: format!("could not build a justification: {}", diagnostic.message),
                    });
                }
                return None;
            }
        };
        self.stats.justifications_made += 1;
        // A justification tests each ground as it is, and its negations with their values.
        let conditions: Vec<String> = backtrace
            .grounds
            .iter()
            .map(|ground| self.wme_data_text(&ground.data, false))
            .collect();
        let negations: Vec<String> =
            backtrace.negations.iter().map(super::chunking::condition_text).collect();
        let explanation = self.explanation_of(backtrace, &conditions, &negations, None);
        if let Some(info) = self.productions.info_mut(production_id) {
            // A rule learned from the justification's firing is named after the same user
            // rule, one level deeper.
            info.naming_depth = depth;
            info.original_name = Some(original);
            info.explanation = Some(Box::new(explanation));
        }
        Some(self.learned_instantiation(production_id, firing, results, backtrace))
    }

    /// The justification as a syntax tree: the grounds as conditions with their literal
    /// identifiers and constants (grouped per identifier), the connected negations, and the
    /// results as actions.
    fn justification_source(
        &self,
        name: &str,
        results: &[PrefId],
        backtrace: &Backtrace,
    ) -> ast::Production {
        let mut blocks: Vec<ast::ConditionBlock> = Vec::new();
        let mut goal_marked: Vec<Symbol> = Vec::new();
        let mut tested: rustc_hash::FxHashSet<u64> = Default::default();
        for ground in &backtrace.grounds {
            let data = ground.data;
            // Conditions on one WME are one condition of a justification, which tests every
            // value as it is.
            if !tested.insert(data.timetag) {
                continue;
            }
            let value_test = ast::ValueTest {
                value: ast::Value::Test(self.symbol_test(data.value)),
                acceptable: data.acceptable,
                span: Span::SYNTHETIC,
            };
            let attribute = ast::AttributeTest {
                negated: false,
                path: smallvec![self.symbol_test(data.attr)],
                values: smallvec![value_test],
                span: Span::SYNTHETIC,
            };
            if let Some(block) =
                blocks.iter_mut().find(|block| block.id == self.symbol_test(data.id))
            {
                block.attributes.push(attribute);
                continue;
            }
            let goal_kind = (self.symbols.identifiers.is_goal(data.id)
                && !goal_marked.contains(&data.id))
            .then(|| {
                goal_marked.push(data.id);
                ast::GoalKind::State
            });
            blocks.push(ast::ConditionBlock {
                goal_kind,
                id: self.symbol_test(data.id),
                attributes: vec![attribute],
                span: Span::SYNTHETIC,
            });
        }
        // The first condition must test a state; put the first state block first.
        if let Some(position) = blocks.iter().position(|block| block.goal_kind.is_some())
            && position > 0
        {
            let block = blocks.remove(position);
            blocks.insert(0, block);
        }
        let mut conditions: Vec<ast::Condition> =
            blocks.into_iter().map(ast::Condition::Positive).collect();
        conditions.extend(backtrace.negations.iter().cloned());

        let mut actions: Vec<ast::MakeAction> = Vec::new();
        for &result in results {
            let record = self.pref(result);
            // `+` is implied; Soar writes it only for operators.
            let preference = self.ast_preference(record.kind, record.referent);
            let preferences =
                if preference == ast::Preference::Acceptable && record.attr != self.operator {
                    Vec::new()
                } else {
                    vec![ast::PreferenceItem { preference, span: Span::SYNTHETIC }]
                };
            let item = ast::RhsValueItem {
                value: self.symbol_rhs(record.value),
                preferences,
                span: Span::SYNTHETIC,
            };
            let attribute = ast::RhsAttribute {
                path: smallvec![self.symbol_rhs(record.attr)],
                values: smallvec![item],
                span: Span::SYNTHETIC,
            };
            let id = self.symbol_rhs(record.id);
            match actions.iter_mut().find(|action| action.id == id) {
                Some(action) => action.attributes.push(attribute),
                None => actions.push(ast::MakeAction {
                    id,
                    attributes: vec![attribute],
                    span: Span::SYNTHETIC,
                }),
            }
        }
        ast::Production {
            name: ast::Name { text: name.into(), span: Span::SYNTHETIC },
            doc: None,
            flags: vec![ast::FlagItem { flag: ast::Flag::Justification, span: Span::SYNTHETIC }],
            conditions,
            actions: actions.into_iter().map(ast::Action::Make).collect(),
            span: Span::SYNTHETIC,
        }
    }

    pub(crate) fn ast_preference(
        &self,
        kind: PreferenceKind,
        referent: Option<Symbol>,
    ) -> ast::Preference {
        preference_syntax(kind, referent.map(|referent| self.symbol_rhs(referent)))
    }

    /// A symbol as a test of a program-made rule: identifiers literally, constants as
    /// themselves.
    pub(crate) fn symbol_test(&self, symbol: Symbol) -> ast::Test {
        match self.symbols.identifiers.get(symbol) {
            Some(data) => ast::Test::Identifier(ast::IdentifierRef {
                letter: data.letter as char,
                number: data.number,
                span: Span::SYNTHETIC,
            }),
            None => ast::Test::Constant(self.ast_constant(symbol)),
        }
    }

    pub(crate) fn symbol_rhs(&self, symbol: Symbol) -> ast::RhsValue {
        match self.symbols.identifiers.get(symbol) {
            Some(data) => ast::RhsValue::Identifier(ast::IdentifierRef {
                letter: data.letter as char,
                number: data.number,
                span: Span::SYNTHETIC,
            }),
            None => ast::RhsValue::Constant(self.ast_constant(symbol)),
        }
    }

    pub(crate) fn ast_constant(&self, symbol: Symbol) -> ast::Constant {
        let value = match self.symbols.constant(symbol) {
            Some(Constant::Str(text)) => ast::ConstantValue::Symbol(text.as_ref().into()),
            Some(Constant::Int(value)) => ast::ConstantValue::Integer(*value),
            Some(Constant::Float(value)) => ast::ConstantValue::Float(*value),
            None => ast::ConstantValue::Symbol(Default::default()),
        };
        ast::Constant { value, span: Span::SYNTHETIC }
    }

    /// The support of a learned rule's instantiation (Soar 9.6's run-time rule): an operator
    /// proposal is i-supported; one that tests the selected operator of its deepest state and
    /// changes something else is o-supported.
    pub(crate) fn learned_support(
        &self,
        firing: InstId,
        results: &[PrefId],
        wmes: &[Option<MatchedWme>],
        match_goal: Symbol,
    ) -> bool {
        let operator = self.operator;
        let original_proposes = self.instantiations.get(firing.0).is_some_and(|inst| {
            inst.preferences.iter().any(|&p| {
                let record = self.pref(p);
                record.kind == PreferenceKind::Acceptable
                    && record.attr == operator
                    && self.symbols.identifiers.is_goal(record.id)
            })
        });
        if original_proposes {
            return false;
        }
        let selected = wmes.iter().flatten().find_map(|matched| {
            let data = matched.data;
            (data.id == match_goal && data.attr == operator && !data.acceptable)
                .then_some(data.value)
        });
        let Some(selected) = selected else { return false };
        let mut applies = false;
        let mut elaborates = false;
        for &result in results {
            if self.pref(result).id == selected {
                elaborates = true;
            } else {
                applies = true;
            }
        }
        applies && !elaborates
    }

    /// A justification goes when its instantiation is freed.
    pub(crate) fn on_instantiation_freed(&mut self, production: ProductionId) {
        if self
            .productions
            .info(production)
            .is_some_and(|info| info.kind == RuleKind::Justification)
        {
            self.excise(production);
        }
    }

    // -----------------------------------------------------------------------------------------
    // The goal dependency set
    // -----------------------------------------------------------------------------------------

    /// A WME made in an ordinary slot from a persistent preference of a substate: the
    /// superstate WMEs its reasons go back to join the substate's dependency set.
    #[inline]
    pub(crate) fn note_persistent_wme(&mut self, wme: WmeId, support: PrefId) {
        // Most WMEs are i-supported or made at the top state, which has no dependency set.
        if let Some(record) = self.preferences.get(support.0)
            && record.o_supported
            && record.level > 1
            && record.level as usize <= self.goals.len()
        {
            self.note_substate_persistent_wme(wme, support);
        }
    }

    /// `note_persistent_wme` for an o-supported preference of a substate.
    fn note_substate_persistent_wme(&mut self, wme: WmeId, support: PrefId) {
        let Some(record) = self.preferences.get(support.0) else { return };
        let level = record.level;
        let id_level = self.symbols.identifiers.level(self.memory.wme(wme).id);
        let goal = &mut self.goals[level as usize - 1];
        if !goal.has_dependency_set {
            if id_level != level {
                return;
            }
            goal.has_dependency_set = true;
        }
        let mut seen: Vec<InstId> = Vec::new();
        let mut stack: Vec<InstId> = vec![record.instantiation];
        let mut found: Vec<WmeId> = Vec::new();
        while let Some(instantiation) = stack.pop() {
            if seen.contains(&instantiation) {
                continue;
            }
            seen.push(instantiation);
            let Some(inst) = self.instantiations.get(instantiation.0) else { continue };
            if inst.match_level > level {
                continue;
            }
            for matched in inst.wmes.iter().flatten() {
                let data = matched.data;
                if self.memory.get(matched.wme).is_none_or(|live| live.timetag != data.timetag) {
                    continue;
                }
                let wme_level = self.symbols.identifiers.level(data.id);
                let origin = self
                    .wme_info
                    .get(matched.wme.index())
                    .copied()
                    .flatten()
                    .map(|info| info.origin);
                match origin {
                    _ if wme_level < level => found.push(matched.wme),
                    Some(WmeOrigin::Architecture | WmeOrigin::Input | WmeOrigin::Retrieval(_))
                    | None => {
                        if let Some(acceptable) = self.item_support(matched.wme) {
                            found.push(acceptable);
                        } else {
                            found.push(matched.wme);
                        }
                    }
                    Some(WmeOrigin::Slot(_, preference)) => {
                        if let Some(preference) = self.preferences.get(preference.0)
                            && !preference.o_supported
                        {
                            stack.push(preference.instantiation);
                        }
                    }
                    Some(WmeOrigin::Acceptable(slot)) => {
                        let value = data.value;
                        for kind in [PreferenceKind::Acceptable, PreferenceKind::Require] {
                            for &p in self.slot_ref(slot).of_kind(kind) {
                                if self.pref(p).value == value {
                                    stack.push(self.pref(p).instantiation);
                                }
                            }
                        }
                    }
                }
            }
        }
        for found_wme in found {
            let level_of_found = self.symbols.identifiers.level(self.memory.wme(found_wme).id);
            if level_of_found >= level {
                // Soar puts the substate's own architecture WMEs in the set too; they go only
                // with the goal, so Tern leaves them out, but traces them as Soar does.
                if self.settings.trace.gds_wmes {
                    self.trace_own_dependency(found_wme, level);
                }
                continue;
            }
            if let Some(Some(info)) = self.wme_info.get_mut(found_wme.index()) {
                match info.dependency_of {
                    Some(other) if other > level => info.dependency_of = Some(level),
                    Some(_) => continue,
                    None => info.dependency_of = Some(level),
                }
            }
            let goal = &mut self.goals[level as usize - 1];
            if !goal.dependencies.contains(&found_wme) {
                goal.dependencies.push(found_wme);
                if self.settings.trace.gds_wmes {
                    let state = self.symbols.display(self.goals[level as usize - 1].id);
                    let wme = self.wme_text(found_wme);
                    self.emit(TraceEvent::GdsWmeAdded { state, wme });
                }
            }
        }
    }

    /// `trace --gds-wmes` for a WME of the goal at `level` itself, once a goal.
    #[cold]
    fn trace_own_dependency(&mut self, wme: WmeId, level: u32) {
        let is_architecture = matches!(
            self.wme_info.get(wme.index()).copied().flatten().map(|info| info.origin),
            Some(WmeOrigin::Architecture)
        );
        let data = *self.memory.wme(wme);
        let goal = &mut self.goals[level as usize - 1];
        // The selected operator's WME is the architecture's too, but Soar leaves it out.
        let selected = goal.selected.is_some_and(|(_, selected)| selected == wme);
        if !is_architecture
            || selected
            || data.id != goal.id
            || goal.traced_own_dependencies.contains(&data.timetag)
        {
            return;
        }
        goal.traced_own_dependencies.push(data.timetag);
        let state = self.symbols.display(goal.id);
        let wme = self.wme_text(wme);
        self.emit(TraceEvent::GdsWmeAdded { state, wme });
    }

    /// The superstate's acceptable-preference WME behind a substate's `^item` WME.
    pub(crate) fn item_support(&self, wme: WmeId) -> Option<WmeId> {
        let data = self.memory.get(wme)?;
        let level = self.symbols.identifiers.level(data.id) as usize;
        let goal = self.goals.get(level.checked_sub(1)?)?;
        if goal.id != data.id {
            return None;
        }
        let impasse = goal.impasse.as_ref()?;
        let is_item =
            impasse.items.iter().chain(impasse.non_numeric.iter()).any(|&(_, w)| w == wme);
        if !is_item {
            return None;
        }
        let superstate = self.goals.get(level.checked_sub(2)?)?;
        self.slot_ref(superstate.operator_slot)
            .acceptable_wmes
            .iter()
            .find(|&&(value, _)| value == data.value)
            .map(|&(_, w)| w)
    }

    /// A WME of a dependency set left its slot: the state it supported, and every state
    /// below it, go at once.
    #[inline]
    pub(crate) fn check_dependency_set(&mut self, wme: WmeId) {
        // Most WMEs are in no dependency set.
        if let Some(Some(info)) = self.wme_info.get(wme.index())
            && let Some(level) = info.dependency_of
        {
            self.dependency_set_changed(wme, level);
        }
    }

    /// `check_dependency_set` for a WME of the dependency set of the goal at `level`.
    fn dependency_set_changed(&mut self, wme: WmeId, level: u32) {
        if level as usize > self.goals.len() || level <= 1 {
            return;
        }
        if self.settings.trace.gds || self.watching(2) {
            let state = self.symbols.display(self.goals[level as usize - 1].id);
            let wme = self.wme_text(wme);
            self.emit(TraceEvent::GdsViolation { state, wme });
        }
        let above = level - 1;
        self.remove_goals_below(above, crate::trace::GDS_REMOVAL_REASON);
        if let Some(goal) = self.goals.get_mut(above as usize - 1) {
            goal.context_changed = true;
        }
    }
}

/// The syntax of a preference of `kind`; a binary one is given its referent (a binary
/// preference always has one).
pub(crate) fn preference_syntax(
    kind: PreferenceKind,
    referent: Option<ast::RhsValue>,
) -> ast::Preference {
    let referent = || referent.expect("a binary preference has a referent");
    match kind {
        PreferenceKind::Acceptable => ast::Preference::Acceptable,
        PreferenceKind::Reject => ast::Preference::Reject,
        PreferenceKind::Require => ast::Preference::Require,
        PreferenceKind::Prohibit => ast::Preference::Prohibit,
        PreferenceKind::Best => ast::Preference::Best,
        PreferenceKind::Worst => ast::Preference::Worst,
        PreferenceKind::UnaryIndifferent => ast::Preference::UnaryIndifferent,
        PreferenceKind::Better => ast::Preference::Better(referent()),
        PreferenceKind::Worse => ast::Preference::Worse(referent()),
        PreferenceKind::BinaryIndifferent | PreferenceKind::NumericIndifferent => {
            ast::Preference::BinaryIndifferent(referent())
        }
    }
}

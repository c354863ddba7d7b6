//! The symbol collector: frees identifiers and collectable constants nothing refers to.
//!
//! An agent that runs for hours makes a new identifier for every operator it proposes and a
//! new number for every value it computes or reads from its input link. Soar frees them by
//! reference counts; Tern marks and sweeps instead, so that holding a symbol costs nothing on
//! the hot paths. Once enough symbols have been made since the last collection (at least as
//! many as the last collection visited, so a collection costs a constant amount per symbol
//! made), the next input phase starts by marking every symbol that the agent's records hold:
//! working memory, preference memory, instantiations (their bindings and matched WMEs),
//! goals, slots, the RHS functions' pending effects, episodic memory, and the literal
//! identifiers of loaded rules. Identifiers that are not marked and are not states, and
//! collectable constants that are not marked, are freed, and their slots are reused.
//!
//! The input phase is the one point in a decision where nothing outside those records holds
//! a symbol: the previous phase has ended and its buffered changes have reached the matcher,
//! and the environment has not yet been called. An environment keeps identifiers only while
//! they are on the input link (or are commands on the output link), so they are marked.
//!
//! Constants that rules, commands and memories intern are pinned and never collected (see
//! `ConstantTable`); only the values an agent computes as it runs are collectable.

use tern_compiler::ir::{Action, Condition, FieldTest, RhsValue, Triple};
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::Trace;

/// The fewest symbols made between two collections.
const MIN_INTERVAL: u64 = 4096;

/// When the collector last ran and what it found.
#[derive(Debug, Clone, Default)]
pub struct CollectorStats {
    /// Collections run.
    pub collections: u64,
    /// Identifiers and constants freed, in total.
    pub identifiers_freed: u64,
    pub constants_freed: u64,
}

/// The collector's state.
#[derive(Debug, Clone)]
pub(crate) struct Collector {
    /// Symbols made (identifiers and collectable constants) when the last collection ended.
    made_at_last: u64,
    /// Symbols to make before the next collection.
    interval: u64,
    /// Collect at every input phase (tests set this to catch a handle kept past its life).
    every_decision: bool,
    pub stats: CollectorStats,
}

impl Default for Collector {
    fn default() -> Self {
        Collector {
            made_at_last: 0,
            interval: MIN_INTERVAL,
            every_decision: false,
            stats: CollectorStats::default(),
        }
    }
}

/// One bit per slot of the identifier and constant tables.
#[derive(Debug, Default)]
struct Marks {
    identifiers: Vec<u64>,
    constants: Vec<u64>,
    /// Symbols marked, counting repeats: the work the collection did.
    visits: u64,
}

impl Marks {
    fn new(identifiers: usize, constants: usize) -> Marks {
        Marks {
            identifiers: vec![0; identifiers.div_ceil(64)],
            constants: vec![0; constants.div_ceil(64)],
            visits: 0,
        }
    }

    fn mark(&mut self, symbol: Symbol) {
        self.visits += 1;
        let (bits, index) = match symbol.identifier_index() {
            Some(index) => (&mut self.identifiers, index),
            // A constant's bits are its index.
            None => (&mut self.constants, symbol.bits()),
        };
        if let Some(word) = bits.get_mut(index as usize / 64) {
            *word |= 1 << (index % 64);
        }
    }

    fn mark_option(&mut self, symbol: Option<Symbol>) {
        if let Some(symbol) = symbol {
            self.mark(symbol);
        }
    }

    fn is_marked(bits: &[u64], index: u32) -> bool {
        bits.get(index as usize / 64).is_some_and(|word| word & (1 << (index % 64)) != 0)
    }
}

impl Agent {
    /// Symbols made so far that a collection may free: identifiers, and collectable
    /// constants.
    fn symbols_made(&self) -> u64 {
        self.symbols.identifiers.made() + self.symbols.constants.collectable_made()
    }

    /// Runs a collection if enough symbols were made since the last one. Called at the start
    /// of the input phase.
    pub(crate) fn maybe_collect_symbols(&mut self) {
        let made = self.symbols_made().saturating_sub(self.collector.made_at_last);
        if self.collector.every_decision || made >= self.collector.interval {
            self.collect_symbols();
        }
    }

    /// Counts symbols afresh after `init-soar` restarted the identifier counters.
    pub(crate) fn restart_collector(&mut self) {
        self.collector.made_at_last = self.symbols_made();
    }

    /// Makes every decision's input phase collect (for tests of the collector and of what
    /// keeps symbols).
    pub fn set_collect_every_decision(&mut self, every: bool) {
        self.collector.every_decision = every;
    }

    /// What the collector has done.
    pub fn collector_stats(&self) -> &CollectorStats {
        &self.collector.stats
    }

    /// Frees the identifiers and collectable constants nothing refers to. Must run where no
    /// symbol is held outside the agent's records (the start of the input phase, or between
    /// runs).
    pub fn collect_symbols(&mut self) {
        let mut marks =
            Marks::new(self.symbols.identifiers.capacity(), self.symbols.constants.capacity());
        self.mark_roots(&mut marks);
        let Marks { identifiers, constants, visits } = marks;
        let freed_ids =
            self.symbols.identifiers.sweep(|index| Marks::is_marked(&identifiers, index));
        let freed_constants =
            self.symbols.constants.sweep(|index| Marks::is_marked(&constants, index));
        // No WME links to an unmarked identifier, so its slot's link count is 0 for the next.
        debug_assert!(
            freed_ids.iter().all(|&id| self.link_count(id) == 0),
            "a freed identifier still has links"
        );
        self.long_term.forget_identifiers(&freed_ids);
        let stats = &mut self.collector.stats;
        stats.collections += 1;
        stats.identifiers_freed += freed_ids.len() as u64;
        stats.constants_freed += freed_constants as u64;
        self.collector.made_at_last = self.symbols_made();
        self.collector.interval = MIN_INTERVAL.max(visits);
    }

    /// Marks every symbol the agent's records hold.
    fn mark_roots(&self, marks: &mut Marks) {
        for (_, wme) in self.memory.iter() {
            marks.mark(wme.id);
            marks.mark(wme.attr);
            marks.mark(wme.value);
        }
        for (_, preference) in self.preferences.iter() {
            marks.mark(preference.id);
            marks.mark(preference.attr);
            marks.mark(preference.value);
            marks.mark_option(preference.referent);
        }
        for (_, instantiation) in self.instantiations.iter() {
            marks.mark(instantiation.match_goal);
            for &binding in &instantiation.bindings {
                marks.mark_option(binding);
            }
            for matched in instantiation.wmes.iter().flatten() {
                marks.mark(matched.data.id);
                marks.mark(matched.data.attr);
                marks.mark(matched.data.value);
            }
            for trace in &instantiation.traces {
                if let Trace::Item(matched) = trace {
                    marks.mark(matched.data.id);
                    marks.mark(matched.data.attr);
                    marks.mark(matched.data.value);
                }
            }
        }
        for goal in &self.goals {
            marks.mark(goal.id);
            marks.mark_option(goal.selected.map(|(operator, _)| operator));
            let links = &goal.links;
            for link in [
                links.reward_link,
                links.epmem,
                links.epmem_command,
                links.epmem_result,
                links.smem,
                links.smem_command,
                links.smem_result,
            ] {
                marks.mark(link);
            }
            if let Some(impasse) = &goal.impasse {
                for &(item, _) in impasse.items.iter().chain(&impasse.non_numeric) {
                    marks.mark(item);
                }
            }
        }
        for (_, slot) in self.slots.iter() {
            marks.mark(slot.id);
            marks.mark(slot.attr);
            for &(value, _) in &slot.acceptable_wmes {
                marks.mark(value);
            }
        }
        if let Some(io) = self.io {
            marks.mark(io.io);
            marks.mark(io.input_link);
            marks.mark(io.output_link);
        }
        let effects = &self.effects;
        for &state in effects.dont_learn.iter().chain(&effects.force_learn) {
            marks.mark(state);
        }
        for &(id, attr, value) in &effects.extra_wmes {
            marks.mark(id);
            marks.mark(attr);
            marks.mark(value);
        }
        for &(id, _) in &effects.lti_links {
            marks.mark(id);
        }
        for &id in &self.buffer.unlinked {
            marks.mark(id);
        }
        for production in self.rules_with_identifiers.iter() {
            if let Some(rule) = self.rule(*production) {
                visit_rule_identifiers(&rule.conditions, &rule.actions, &mut |id| marks.mark(id));
            }
        }
        self.long_term.mark_symbols(&mut |symbol| marks.mark(symbol));
    }
}

/// Whether a rule names an identifier literally (a justification's text, or a rule a user
/// wrote with `S1` in it): the collector keeps such identifiers while the rule is loaded.
pub(crate) fn names_identifiers(conditions: &[Condition], actions: &[Action]) -> bool {
    let mut found = false;
    visit_rule_identifiers(conditions, actions, &mut |_| found = true);
    found
}

/// Calls `visit` with every identifier a rule's conditions and actions name.
fn visit_rule_identifiers(
    conditions: &[Condition],
    actions: &[Action],
    visit: &mut impl FnMut(Symbol),
) {
    let mut pending: Vec<&Condition> = conditions.iter().collect();
    while let Some(condition) = pending.pop() {
        match condition {
            Condition::Positive(triple) | Condition::Negative(triple) => {
                visit_triple(triple, visit)
            }
            Condition::Conjunctive { conditions, .. } => pending.extend(conditions),
        }
    }
    let mut values: Vec<&RhsValue> = Vec::new();
    for action in actions {
        match action {
            Action::Make(make) => {
                values.extend([&make.id, &make.attr, &make.value]);
                values.extend(make.referent.as_ref());
            }
            Action::Call(call) => values.extend(&call.args),
        }
    }
    while let Some(value) = values.pop() {
        match value {
            RhsValue::Constant(symbol) if symbol.is_identifier() => visit(*symbol),
            RhsValue::Call(call) => values.extend(&call.args),
            _ => {}
        }
    }
}

fn visit_triple(triple: &Triple, visit: &mut impl FnMut(Symbol)) {
    for test in triple.id.iter().chain(&triple.attr).chain(&triple.value) {
        match test {
            FieldTest::Constant(symbol) | FieldTest::RelationToConstant(_, symbol)
                if symbol.is_identifier() =>
            {
                visit(*symbol)
            }
            FieldTest::Disjunction(symbols) => {
                for symbol in symbols.iter().filter(|symbol| symbol.is_identifier()) {
                    visit(*symbol);
                }
            }
            _ => {}
        }
    }
}

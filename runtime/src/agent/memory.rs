//! Working-memory changes and what follows from them.
//!
//! Changes are buffered and handed to the matcher in one batch at the end of each wave (and of
//! the decision, input and output phases), additions first and each list newest first, as
//! Soar does; so a match that appears and disappears within one batch never fires. After the
//! matcher has seen a batch, its new matches are sorted onto the pending lists of their goals
//! and its retractions onto the retraction lists.
//!
//! Identifiers carry levels (the goal depth they hang from). A WME that links an identifier
//! made deep in the goal stack to a higher object promotes it and what hangs from it. An
//! identifier that nothing links to any more (directly, or through a cycle of links that no
//! state reaches) is garbage: its WMEs and the preferences for them go.

use smallvec::SmallVec;
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{WmeInfo, WmeOrigin};
use crate::rete::Context;
use crate::trace::TraceEvent;
use crate::wm::WmeId;

/// WME changes waiting for the matcher, and scratch space the decision cycle reuses so that
/// a decision allocates as little as it can.
#[derive(Debug, Default)]
pub(crate) struct Buffer {
    pub adds: Vec<WmeId>,
    pub removes: Vec<WmeId>,
    /// By WME index: whether the WME is already on `removes` (cleared as `removes` is
    /// handed to the matcher, so it is all false between batches).
    pub removing: Vec<bool>,
    /// Identifiers that lost a link in this batch.
    pub unlinked: Vec<Symbol>,
    /// Garbage collection: which identifiers (by index) a walk has visited.
    reached: Vec<bool>,
    /// Garbage collection: identifiers still to visit.
    to_visit: Vec<Symbol>,
    /// Garbage collection: the identifiers marked in `reached`, to clear them.
    visited: Vec<Symbol>,
    /// The WMEs of a match by level, as the matcher reports them (see `match_contents`).
    pub match_levels: std::cell::RefCell<Vec<Option<WmeId>>>,
    /// The instantiations of a wave (see `preference_phase`).
    pub newly: Vec<super::state::InstId>,
    /// The lists of matched WMEs and bindings of freed instantiations, for the next firings
    /// (at most `SPARE_LISTS` of each, so that they hold little memory).
    pub spare_wmes: Vec<Vec<Option<super::state::MatchedWme>>>,
    pub spare_bindings: Vec<Vec<Option<Symbol>>>,
    /// The matcher's news, in lists that keep their room from one batch to the next.
    created: Vec<crate::rete::MatchId>,
    cancelled: Vec<crate::rete::MatchId>,
    retractions: Vec<crate::rete::Retraction>,
}

/// The most lists of each kind `Buffer` keeps for reuse.
const SPARE_LISTS: usize = 16;

impl Buffer {
    /// Keeps a freed instantiation's lists for a later firing, while there are few kept.
    pub(crate) fn recycle_instantiation_lists(
        &mut self,
        wmes: Vec<Option<super::state::MatchedWme>>,
        bindings: Vec<Option<Symbol>>,
    ) {
        if self.spare_wmes.len() < SPARE_LISTS && wmes.capacity() > 0 {
            self.spare_wmes.push(wmes);
        }
        if self.spare_bindings.len() < SPARE_LISTS && bindings.capacity() > 0 {
            self.spare_bindings.push(bindings);
        }
    }
}

impl Agent {
    /// Adds a WME to working memory; the matcher sees it with the next batch.
    pub(crate) fn add_wme(
        &mut self,
        id: Symbol,
        attr: Symbol,
        value: Symbol,
        acceptable: bool,
        origin: WmeOrigin,
    ) -> WmeId {
        let wme = self.memory.add(id, attr, value, acceptable);
        self.long_term.note_wm_change(id);
        self.note_singleton_attribute(attr);
        if self.wme_info.len() <= wme.index() {
            self.wme_info.resize(wme.index() + 1, None);
        }
        self.wme_info[wme.index()] = Some(WmeInfo { origin, dependency_of: None });
        if let Some(index) = value.identifier_index() {
            let index = index as usize;
            if self.links.len() <= index {
                self.links.resize(index + 1, 0);
            }
            self.links[index] += 1;
            let level = self.symbols.identifiers.level(id);
            if level > 0 && self.symbols.identifiers.level(value) > level {
                self.promote(value, level);
            }
        }
        self.buffer.adds.push(wme);
        wme
    }

    /// Takes a WME out of working memory with the next batch.
    pub(crate) fn remove_wme(&mut self, wme: WmeId) {
        let index = wme.index();
        if self.buffer.removing.len() <= index {
            self.buffer.removing.resize(index + 1, false);
        }
        if std::mem::replace(&mut self.buffer.removing[index], true) {
            return;
        }
        let crate::wm::Wme { id, value, .. } = *self.memory.wme(wme);
        self.long_term.note_wm_change(id);
        if let Some(index) = value.identifier_index() {
            self.links[index as usize] -= 1;
            self.buffer.unlinked.push(value);
        }
        self.buffer.removes.push(wme);
    }

    pub(crate) fn is_being_removed(&self, wme: WmeId) -> bool {
        self.buffer.removing.get(wme.index()).copied().unwrap_or(false)
    }

    pub(crate) fn link_count(&self, id: Symbol) -> u32 {
        id.identifier_index().and_then(|index| self.links.get(index as usize).copied()).unwrap_or(0)
    }

    /// Moves an identifier, and everything below it that is deeper, up to `level`.
    fn promote(&mut self, id: Symbol, level: u32) {
        let mut stack = vec![id];
        while let Some(current) = stack.pop() {
            let Some(data) = self.symbols.identifiers.get_mut(current) else { continue };
            if data.is_goal || data.level <= level {
                continue;
            }
            data.level = level;
            for wme in self.memory.of_id(current) {
                let value = self.memory.wme(wme).value;
                if value.is_identifier() {
                    stack.push(value);
                }
            }
        }
    }

    /// Hands the buffered changes to the matcher, after updating the acceptable-preference
    /// WMEs of operator slots and collecting garbage, and files the matcher's news.
    pub(crate) fn do_buffered_changes(&mut self) {
        self.update_acceptable_wmes();
        self.collect_garbage();
        let mut adds = std::mem::take(&mut self.buffer.adds);
        let mut removes = std::mem::take(&mut self.buffer.removes);
        for &wme in &removes {
            self.buffer.removing[wme.index()] = false;
        }
        // Additions first, then removals, each newest first.
        for &wme in adds.iter().rev() {
            let context =
                Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
            self.matcher.add_wme(context, wme);
        }
        for &wme in removes.iter().rev() {
            let context =
                Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
            self.matcher.remove_wme(context, wme);
        }
        self.stats.wme_additions += adds.len() as u64;
        self.stats.wme_removals += removes.len() as u64;
        // The WME trace comes after what the matcher says of the changes (new matches'
        // warnings, `trace --assertions`), as Soar prints it after the rete has them all.
        let traced: Option<Vec<TraceEvent>> = self.watching(4).then(|| {
            let added =
                adds.iter().rev().map(|&wme| TraceEvent::WmeAdded { wme: self.wme_text(wme) });
            let removed =
                removes.iter().rev().map(|&wme| TraceEvent::WmeRemoved { wme: self.wme_text(wme) });
            added.chain(removed).collect()
        });
        for &wme in removes.iter().rev() {
            self.forget_wme(wme);
        }
        // Hand the lists back empty, keeping their room for the next batch (nothing above
        // buffers a change, but if something did, its list is kept as it is).
        adds.clear();
        removes.clear();
        if self.buffer.adds.is_empty() {
            self.buffer.adds = adds;
        }
        if self.buffer.removes.is_empty() {
            self.buffer.removes = removes;
        }
        self.sync_matcher();
        if let Some(traced) = traced {
            for event in traced {
                self.emit(event);
            }
        }
    }

    /// Drops a removed WME from memory and from every record that names it.
    fn forget_wme(&mut self, wme: WmeId) {
        if let Some(info) = self.wme_info.get_mut(wme.index()).and_then(Option::take)
            && let Some(level) = info.dependency_of
            && let Some(goal) = self.goals.get_mut(level as usize - 1)
        {
            goal.dependencies.retain(|&w| w != wme);
        }
        self.memory.remove(wme);
    }

    /// `(timetag: id ^attr value)`, as the WME trace prints it.
    pub(crate) fn wme_text(&self, wme: WmeId) -> String {
        self.wme_data_text(self.memory.wme(wme), true)
    }

    /// A WME as text: `(12: S1 ^operator O2 +)`, or without the time tag `(S1 ^operator O2 +)`.
    pub(crate) fn wme_data_text(&self, data: &crate::wm::Wme, timetag: bool) -> String {
        let mut text = String::from("(");
        if timetag {
            text.push_str(&format!("{}: ", data.timetag));
        }
        self.symbols.write_symbol(&mut text, data.id);
        text.push_str(" ^");
        self.symbols.write_symbol(&mut text, data.attr);
        text.push(' ');
        self.symbols.write_symbol(&mut text, data.value);
        if data.acceptable {
            text.push_str(" +");
        }
        text.push(')');
        text
    }

    /// Files the matcher's new matches and retractions.
    pub(crate) fn sync_matcher(&mut self) {
        let mut cancelled = std::mem::take(&mut self.buffer.cancelled);
        self.matcher.swap_cancelled(&mut cancelled);
        for &match_id in &cancelled {
            self.drop_pending(match_id);
        }
        self.buffer.cancelled = cancelled;
        let mut created = std::mem::take(&mut self.buffer.created);
        created.clear();
        self.matcher.take_created_into(&mut created);
        for &match_id in &created {
            self.file_new_match(match_id);
        }
        self.buffer.created = created;
        let mut retractions = std::mem::take(&mut self.buffer.retractions);
        self.matcher.swap_retractions(&mut retractions);
        for retraction in &retractions {
            self.file_retraction(super::state::InstId(retraction.payload));
        }
        self.buffer.retractions = retractions;
    }

    // -----------------------------------------------------------------------------------------
    // Garbage collection
    // -----------------------------------------------------------------------------------------

    /// Removes the WMEs (and the preferences for them) of identifiers nothing reaches.
    ///
    /// Only identifiers that lost a link in this batch can have become unreachable. One with
    /// no link left is garbage; one still linked is reachable exactly when a walk up its
    /// parents (the WMEs whose value it is) finds a state, so the work is what lies above
    /// the identifiers that changed, not the whole of working memory. Removing a garbage
    /// object unlinks its children, which the next round looks at.
    fn collect_garbage(&mut self) {
        // Soar's order: the identifiers in the order they lost links, each garbage one
        // removed with, depth first, the garbage it leaves (the last unlinked first). The
        // list is turned into a stack, the next on top; removing an object pushes what it
        // unlinked on top.
        if self.buffer.unlinked.is_empty() {
            return;
        }
        self.buffer.unlinked.reverse();
        while let Some(id) = self.buffer.unlinked.pop() {
            if self.symbols.identifiers.is_goal(id) || self.is_io_link(id) {
                continue;
            }
            if self.link_count(id) == 0 || !self.reaches_a_state(id) {
                // An identifier met a second time, with no WME left and no slot, is skipped.
                if self.memory.of_id(id).all(|wme| self.is_being_removed(wme))
                    && self.slots_of_id.get(&id).is_none()
                {
                    continue;
                }
                self.remove_object(id);
            }
        }
    }

    fn is_io_link(&self, id: Symbol) -> bool {
        self.io.is_some_and(|io| id == io.io || id == io.input_link || id == io.output_link)
    }

    /// Whether some state reaches `id` through WMEs that stay: a walk up its parents.
    ///
    /// Visited identifiers are marked in a table indexed by identifier number, kept all false
    /// between calls (only the marks made are cleared), so a walk allocates nothing once the
    /// table has grown.
    fn reaches_a_state(&mut self, id: Symbol) -> bool {
        let mut reached = std::mem::take(&mut self.buffer.reached);
        let mut stack = std::mem::take(&mut self.buffer.to_visit);
        let mut visited = std::mem::take(&mut self.buffer.visited);
        let mark = |reached: &mut Vec<bool>, visited: &mut Vec<Symbol>, id: Symbol| -> bool {
            let Some(index) = id.identifier_index().map(|index| index as usize) else {
                return false;
            };
            if reached.len() <= index {
                reached.resize(index + 1, false);
            }
            if reached[index] {
                return false;
            }
            reached[index] = true;
            visited.push(id);
            true
        };
        stack.clear();
        mark(&mut reached, &mut visited, id);
        stack.push(id);
        let mut found = false;
        'walk: while let Some(current) = stack.pop() {
            for wme in self.memory.with_value(current) {
                if self.is_being_removed(wme) {
                    continue;
                }
                let parent = self.memory.wme(wme).id;
                if self.symbols.identifiers.is_goal(parent) || self.is_io_link(parent) {
                    found = true;
                    break 'walk;
                }
                if mark(&mut reached, &mut visited, parent) {
                    stack.push(parent);
                }
            }
        }
        for id in visited.drain(..) {
            if let Some(index) = id.identifier_index() {
                reached[index as usize] = false;
            }
        }
        stack.clear();
        self.buffer.reached = reached;
        self.buffer.to_visit = stack;
        self.buffer.visited = visited;
        found
    }

    /// Removes every WME of an object and the preferences of its slots, in Soar's order: slot
    /// by slot, the newest slot first, its preferences and then its WMEs (the newest first);
    /// then the object's other WMEs.
    fn remove_object(&mut self, id: Symbol) {
        let slots: SmallVec<[super::state::SlotId; 4]> = self
            .slots_of_id
            .get(&id)
            .map(|list| list.iter().rev().copied().collect())
            .unwrap_or_default();
        for slot in slots {
            let preferences: SmallVec<[super::state::PrefId; 4]> = self
                .slots
                .get(slot.0)
                .map(|s| s.preferences.iter().flatten().copied().collect())
                .unwrap_or_default();
            self.remove_together(|agent| {
                for preference in preferences {
                    agent.remove_preference(preference);
                }
            });
            let wmes: SmallVec<[WmeId; 8]> = self
                .slots
                .get(slot.0)
                .map(|s| {
                    let held = s.wmes.iter().rev().map(|&(wme, _)| wme);
                    held.chain(s.acceptable_wmes.iter().rev().map(|&(_, wme)| wme)).collect()
                })
                .unwrap_or_default();
            for wme in wmes {
                if !self.is_being_removed(wme) {
                    self.remove_wme(wme);
                }
            }
            if let Some(record) = self.slots.get_mut(slot.0) {
                record.wmes.clear();
                record.values = None;
                record.acceptable_wmes.clear();
            }
        }
        // Most objects are small: the list is inline.
        let wmes: SmallVec<[WmeId; 8]> = self.memory.of_id(id).collect();
        for wme in wmes {
            if !self.is_being_removed(wme) {
                self.remove_wme(wme);
            }
        }
    }
}

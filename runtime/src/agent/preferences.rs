//! Preference memory: slots, adding and removing preferences, retracting instantiations.
//!
//! A slot's preferences are kept by kind in arrival order; the orders Soar's decision
//! procedure depends on (higher goals first, and within a goal newest first) are derived
//! from each preference's level and arrival number when a decision needs them.

use smallvec::SmallVec;
use tern_compiler::ir::PreferenceKind;
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{InstId, PrefId, Preference, Slot, SlotId, kind_index};
use crate::trace::TraceEvent;

/// Past this many slots an identifier's slots are also found by hash (`Agent::slot_index`);
/// up to it, by a scan of the identifier's list, which costs less than hashing.
const WIDE_IDENTIFIER: usize = 8;

impl Agent {
    /// The slot of (id, attr), made if it does not exist.
    pub(crate) fn slot(&mut self, id: Symbol, attr: Symbol) -> SlotId {
        if let Some(slot) = self.find_slot(id, attr) {
            return slot;
        }
        let context = self.symbols.identifiers.is_goal(id) && attr == self.operator;
        let slot = SlotId(self.slots.insert(Slot::new(id, attr, context)));
        self.slots_of_id.push(id, slot);
        // An identifier that has just become wide has all its slots indexed; a wide one, the
        // new slot.
        let list = self.slots_of_id.get(&id).map_or(&[][..], |list| list.as_slice());
        if list.len() == WIDE_IDENTIFIER + 1 {
            for &other in list {
                self.slot_index.insert((id, self.slots.get(other.0).expect("listed").attr), other);
            }
        } else if list.len() > WIDE_IDENTIFIER + 1 {
            self.slot_index.insert((id, attr), slot);
        }
        slot
    }

    pub(crate) fn find_slot(&self, id: Symbol, attr: Symbol) -> Option<SlotId> {
        let list = self.slots_of_id.get(&id)?;
        if list.len() > WIDE_IDENTIFIER {
            return self.slot_index.get(&(id, attr)).copied();
        }
        list.iter().copied().find(|slot| self.slots.get(slot.0).is_some_and(|r| r.attr == attr))
    }

    /// Takes a slot out of the lists that find it (its record stays for the caller to free).
    pub(crate) fn unlist_slot(&mut self, slot: SlotId) {
        let (id, attr) = {
            let record = self.slot_ref(slot);
            (record.id, record.attr)
        };
        let Some(list) = self.slots_of_id.get_mut(&id) else { return };
        let wide = list.len() > WIDE_IDENTIFIER;
        list.retain(|s| *s != slot);
        let narrow_now = list.len() <= WIDE_IDENTIFIER;
        let empty = list.is_empty();
        if wide {
            self.slot_index.remove(&(id, attr));
            if narrow_now {
                let list = self.slots_of_id.get(&id).map_or(&[][..], |list| list.as_slice());
                for &other in list {
                    let other_attr = self.slots.get(other.0).expect("listed").attr;
                    self.slot_index.remove(&(id, other_attr));
                }
            }
        }
        if empty {
            self.slots_of_id.remove(&id);
        }
    }

    pub(crate) fn slot_ref(&self, slot: SlotId) -> &Slot {
        self.slots.get(slot.0).expect("a removed slot was used")
    }

    pub(crate) fn slot_mut(&mut self, slot: SlotId) -> &mut Slot {
        self.slots.get_mut(slot.0).expect("a removed slot was used")
    }

    pub(crate) fn pref(&self, preference: PrefId) -> &Preference {
        self.preferences.get(preference.0).expect("a freed preference was used")
    }

    /// Puts a preference into preference memory and marks its slot for a decision.
    pub(crate) fn add_preference(&mut self, preference: PrefId) {
        // A slot's stale entries are told from live ones by their records.
        debug_assert!(!self.removing_together, "a preference was added during removals");
        let (id, attr, kind) = {
            let record = self.pref(preference);
            (record.id, record.attr, record.kind)
        };
        let slot = self.slot(id, attr);
        self.sequence += 1;
        let sequence = self.sequence;
        let record = self.preferences.get_mut(preference.0).expect("a freed preference was used");
        record.slot = Some(slot);
        record.sequence = sequence;
        record.in_memory = true;
        let instantiation = record.instantiation;
        let level = record.level;
        self.slot_mut(slot).preferences.push(kind_index(kind), preference);
        if let Some(inst) = self.instantiations.get_mut(instantiation.0) {
            inst.live_preferences += 1;
        }
        if let Some(goal) = self.goals.get_mut(level as usize - 1) {
            let position = u32::try_from(goal.preferences.len()).unwrap_or(u32::MAX);
            goal.preferences.push(preference);
            self.preferences.get_mut(preference.0).expect("just used").goal_position = position;
        }
        self.mark_slot_changed(slot, kind, Some(preference));
        if self.watching(5) {
            let text = self.preference_trace_text(preference);
            self.emit(TraceEvent::Preference { preference: text, retracted: false });
        }
    }

    /// Puts a slot on the list to decide (a context slot: marks its goal's context changed).
    /// `added` is the preference the change added, if adding it was all the change did: a
    /// non-context slot that only gains acceptable preferences is decided by adding their
    /// values (`Agent::add_new_values`).
    pub(crate) fn mark_slot_changed(
        &mut self,
        slot: SlotId,
        kind: PreferenceKind,
        added: Option<PrefId>,
    ) {
        let record = self.slots.get_mut(slot.0).expect("a removed slot was used");
        if record.context {
            if matches!(kind, PreferenceKind::Acceptable | PreferenceKind::Require) {
                record.acceptables_changed = true;
            }
            let id = record.id;
            if let Some(goal) = self.goals.iter_mut().find(|goal| goal.id == id) {
                goal.context_changed = true;
            }
            return;
        }
        match added {
            Some(preference) if kind == PreferenceKind::Acceptable && record.only_added => {
                record.added.push(preference);
            }
            _ => {
                record.only_added = false;
                record.added.clear();
            }
        }
        if !record.changed {
            record.changed = true;
            self.changed_slots.push(slot);
        }
    }

    /// Takes a preference out of preference memory, inside `remove_together`, which takes it
    /// out of its slot's list. Its instantiation is freed once it has neither a match nor
    /// preferences left, and its preferences with it.
    pub(crate) fn remove_preference(&mut self, preference: PrefId) {
        debug_assert!(self.removing_together, "preferences leave memory in remove_together");
        let Some(record) = self.preferences.get(preference.0) else { return };
        if !record.in_memory {
            return;
        }
        if self.watching(5) {
            let text = self.preference_trace_text(preference);
            self.emit(TraceEvent::Preference { preference: text, retracted: true });
        }
        let record = self.preferences.get_mut(preference.0).expect("checked above");
        record.in_memory = false;
        let (slot, kind, instantiation, level, goal_position) =
            (record.slot, record.kind, record.instantiation, record.level, record.goal_position);
        if let Some(slot) = slot {
            // The slot's list is compacted when the removals end.
            let record = self.slots.get_mut(slot.0).expect("a removed slot was used");
            if record.stale == 0 {
                self.stale_slots.push(slot);
            }
            record.stale |= 1 << kind_index(kind);
            self.mark_slot_changed(slot, kind, None);
        }
        if let Some(goal) = self.goals.get_mut(level as usize - 1) {
            // The list is empty while its goal is being removed (it took the list).
            let position = goal_position as usize;
            if goal.preferences.get(position) == Some(&preference) {
                goal.preferences.swap_remove(position);
                if let Some(&moved) = goal.preferences.get(position)
                    && let Some(record) = self.preferences.get_mut(moved.0)
                {
                    record.goal_position = goal_position;
                }
            }
        }
        // The preference itself is freed with its instantiation, which lists it.
        match self.instantiations.get_mut(instantiation.0) {
            Some(inst) => {
                inst.live_preferences -= 1;
                self.free_if_unused(instantiation);
            }
            None => {
                self.preferences.remove(preference.0);
            }
        }
    }

    /// Runs `remove`, which may take any number of preferences out of memory, and takes them
    /// out of their slots' lists together when it ends, in one pass over each list they were
    /// in: emptying a slot of n values costs O(n), not a search of its list for each. Meanwhile
    /// a list may still hold preferences that have left memory, which their records tell
    /// (a caller that reads a list there skips them by `in_memory`), and nothing may be added
    /// to preference memory. Inside another `remove_together`, it leaves the lists to that one.
    pub(crate) fn remove_together<R>(&mut self, remove: impl FnOnce(&mut Agent) -> R) -> R {
        if self.removing_together {
            return remove(self);
        }
        self.removing_together = true;
        let result = remove(self);
        self.removing_together = false;
        let preferences = &self.preferences;
        for &slot in &self.stale_slots {
            let Some(record) = self.slots.get_mut(slot.0) else { continue };
            let kinds = std::mem::take(&mut record.stale);
            for index in 0..super::state::PREFERENCE_KINDS {
                if kinds & (1 << index) != 0 {
                    record.preferences.retain(index, |p| {
                        preferences.get(p.0).is_some_and(|record| record.in_memory)
                    });
                }
            }
        }
        self.stale_slots.clear();
        result
    }

    /// Retracts a wave's instantiations, in the order given, their preferences leaving their
    /// slots together.
    pub(crate) fn retract_all(&mut self, instantiations: impl IntoIterator<Item = InstId>) {
        self.remove_together(|agent| {
            for instantiation in instantiations {
                agent.retract_instantiation(instantiation);
            }
        });
    }

    /// An instantiation's match went away: its i-supported preferences leave preference
    /// memory; o-supported ones stay.
    pub(crate) fn retract_instantiation(&mut self, instantiation: InstId) {
        let Some(inst) = self.instantiations.get_mut(instantiation.0) else { return };
        inst.match_id = None;
        let count = inst.preferences.len();
        let mut retracted_any = false;
        // The instantiation stays while its preferences leave (`free_if_unused` below frees
        // it), so its list is read in place: the last made first, as Soar lists them.
        for index in (0..count).rev() {
            let Some(inst) = self.instantiations.get(instantiation.0) else { break };
            let Some(&preference) = inst.preferences.get(index) else { break };
            let Some(record) = self.preferences.get(preference.0) else { continue };
            if record.in_memory && !record.o_supported {
                // As in Soar, the line comes before the first preference it takes away, and
                // only when it takes one away.
                if !retracted_any && self.watching(3) {
                    let rule = inst.rule.to_string();
                    self.emit(TraceEvent::Retraction { rule });
                }
                retracted_any = true;
                self.remove_preference(preference);
            }
        }
        self.free_if_unused(instantiation);
    }

    /// Frees an instantiation that no longer matches, has no preference in memory, and is
    /// not a step of another's explanation; then the ones it explained by, if they are now
    /// unused too. A justification goes with its only instantiation.
    pub(crate) fn free_if_unused(&mut self, instantiation: InstId) {
        let unused = |agent: &Agent, instantiation: InstId| {
            agent.instantiations.get(instantiation.0).is_some_and(|inst| {
                inst.live_preferences == 0 && inst.match_id.is_none() && inst.references == 0
            })
        };
        // Most calls find the instantiation still in use.
        if !unused(self, instantiation) {
            return;
        }
        let mut queue: SmallVec<[InstId; 4]> = SmallVec::new();
        queue.push(instantiation);
        while let Some(instantiation) = queue.pop() {
            if !unused(self, instantiation) {
                continue;
            }
            let Some(inst) = self.instantiations.remove(instantiation.0) else { continue };
            for preference in &inst.preferences {
                debug_assert!(
                    self.preferences.get(preference.0).is_none_or(|record| !record.in_memory),
                    "an instantiation was freed with a preference in memory"
                );
                self.preferences.remove(preference.0);
            }
            for trace in &inst.traces {
                if let super::state::Trace::Instantiation { instantiation: target, serial, .. } =
                    *trace
                    && let Some(record) = self.instantiations.get_mut(target.0)
                    && record.serial == serial
                {
                    record.references -= 1;
                    queue.push(target);
                }
            }
            self.on_instantiation_freed(inst.production);
            self.buffer.recycle_instantiation_lists(inst.wmes, inst.bindings);
        }
    }

    /// `(S1 ^operator O2 +)  :O `, as the backtracing trace prints a result preference.
    pub(crate) fn preference_text(&self, preference: PrefId) -> String {
        let mut text = self.preference_body(preference);
        text.push(')');
        if self.pref(preference).o_supported {
            text.push_str("  :O ");
        }
        text
    }

    /// A preference as Soar 9.6.3's preference trace shows it: `(S1 ^count 3 +  :O )`, then
    /// ` [level 2]` when its instantiation matched in a substate, then the rule in
    /// parentheses.
    pub(crate) fn preference_trace_text(&self, preference: PrefId) -> String {
        let record = self.pref(preference);
        let mut text = self.preference_body(preference);
        if record.o_supported {
            text.push_str("  :O ");
        }
        text.push(')');
        if record.level > 1 {
            text.push_str(&format!(" [level {}]", record.level));
        }
        if let Some(inst) = self.instantiations.get(record.instantiation.0) {
            text.push_str(&format!(" ({})", inst.rule));
        }
        text
    }

    /// `(S1 ^operator O2 > O3`: a preference up to its closing parenthesis.
    fn preference_body(&self, preference: PrefId) -> String {
        let record = self.pref(preference);
        let mut text = String::from("(");
        self.symbols.write_symbol(&mut text, record.id);
        text.push_str(" ^");
        self.symbols.write_symbol(&mut text, record.attr);
        text.push(' ');
        self.symbols.write_symbol(&mut text, record.value);
        text.push(' ');
        text.push_str(record.kind.symbol());
        if let Some(referent) = record.referent {
            text.push(' ');
            self.symbols.write_symbol(&mut text, referent);
        }
        text
    }
}

//! Deciding: preference semantics, the decision phase, impasses and substates, and the
//! consistency check that removes a decision its preferences no longer support.
//!
//! The order of everything here is Soar's, because it is observable: candidates are ordered
//! oldest preference first (which `--first` and the order of `^item` WMEs show), a substate's
//! WMEs and identifiers are made in Soar's order (which identifier numbers show), and a
//! re-decided impasse of the same kind keeps its substate and updates its items in place.

use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use tern_compiler::ir::PreferenceKind;
use tern_compiler::symbols::Symbol;

use super::state::{Goal, Impasse, ImpasseKind, PrefId, SlotId, StateLinks, WmeOrigin};
use super::{Agent, IoLinks, SelectionPolicy};
use crate::trace::{Decision, TraceEvent};
use crate::wm::WmeId;

/// What preference semantics says about a slot.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Semantics {
    pub impasse: Option<ImpasseKind>,
    /// The candidate values, in Soar's candidate order.
    pub candidates: Candidates,
}

/// Candidate values: few, so they live inline.
pub(crate) type Candidates = SmallVec<[Symbol; 8]>;

/// Past this many values a [`ValueMap`] finds its keys by hash instead of scanning them.
const WIDE_SLOT: usize = 16;

/// Values of a slot, each once, in the order they were first inserted, each with a datum.
/// Boltzmann's weight of each value at `temperature`, shifted by the best value so that none
/// overflows.
fn boltzmann_weights(values: &[f64], temperature: f64) -> Vec<f64> {
    let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    values.iter().map(|&v| ((v - best) / temperature).exp()).collect()
}

/// A slot usually holds one or two values, but it can hold thousands (an elaboration that
/// counts, an operator proposed per item), so past [`WIDE_SLOT`] keys an index by hash
/// joins the list, and no operation costs a scan of a wide slot.
struct ValueMap<T> {
    entries: SmallVec<[(Symbol, T); 8]>,
    index: FxHashMap<Symbol, u32>,
}

/// Values only.
type ValueSet = ValueMap<()>;

/// A slot's WMEs with the preference behind each, as `Slot::wmes` holds them.
type SlotWmes = SmallVec<[(WmeId, PrefId); 2]>;

/// A context slot's acceptable-preference WMEs, as `Slot::acceptable_wmes` holds them.
type AcceptableWmes = SmallVec<[(Symbol, WmeId); 2]>;

impl<T: Copy> ValueMap<T> {
    /// An empty map with room for `count` keys.
    fn with_capacity(count: usize) -> Self {
        let mut index = FxHashMap::default();
        if count > WIDE_SLOT {
            index.reserve(count);
        }
        ValueMap { entries: SmallVec::with_capacity(count), index }
    }

    fn position(&self, key: Symbol) -> Option<usize> {
        if self.entries.len() <= WIDE_SLOT {
            self.entries.iter().position(|&(k, _)| k == key)
        } else {
            self.index.get(&key).map(|&position| position as usize)
        }
    }

    fn get(&self, key: Symbol) -> Option<T> {
        self.position(key).map(|position| self.entries[position].1)
    }

    fn contains(&self, key: Symbol) -> bool {
        self.position(key).is_some()
    }

    /// Sets the datum of `key`, which keeps its place if it is there; says whether it is new.
    fn insert(&mut self, key: Symbol, datum: T) -> bool {
        if let Some(position) = self.position(key) {
            self.entries[position].1 = datum;
            return false;
        }
        self.entries.push((key, datum));
        let count = self.entries.len();
        let position = |index: usize| u32::try_from(index).expect("a slot holds fewer values");
        if count == WIDE_SLOT + 1 {
            let entries = self.entries.iter().enumerate();
            self.index.extend(entries.map(|(index, &(key, _))| (key, position(index))));
        } else if count > WIDE_SLOT {
            self.index.insert(key, position(count - 1));
        }
        true
    }

    fn keys(&self) -> impl DoubleEndedIterator<Item = Symbol> + '_ {
        self.entries.iter().map(|&(key, _)| key)
    }
}

impl FromIterator<Symbol> for ValueSet {
    fn from_iter<I: IntoIterator<Item = Symbol>>(values: I) -> Self {
        let values = values.into_iter();
        let mut set = ValueSet::with_capacity(values.size_hint().1.unwrap_or(0));
        for value in values {
            set.insert(value, ());
        }
        set
    }
}

impl Agent {
    // -----------------------------------------------------------------------------------------
    // Preference semantics
    // -----------------------------------------------------------------------------------------

    /// A slot's preferences of one kind in the order Soar keeps them: higher goals first, and
    /// within a goal newest first.
    fn walk(&self, slot: SlotId, kind: PreferenceKind) -> SmallVec<[PrefId; 8]> {
        let mut list: SmallVec<[PrefId; 8]> =
            SmallVec::from_slice(self.slot_ref(slot).of_kind(kind));
        if list.len() < 2 {
            return list;
        }
        list.sort_by(|&a, &b| {
            let (a, b) = (self.pref(a), self.pref(b));
            a.level.cmp(&b.level).then(b.sequence.cmp(&a.sequence))
        });
        list
    }

    /// Values in candidate order: the walk's order reversed, each value once, placed where
    /// it is first met in the walk.
    fn candidate_order(&self, walk: &[PrefId], keep: impl Fn(Symbol) -> bool) -> Candidates {
        let seen: ValueSet = walk
            .iter()
            .map(|&preference| self.pref(preference).value)
            .filter(|&v| keep(v))
            .collect();
        seen.keys().rev().collect()
    }

    /// The (value, referent) pairs of a slot's binary preferences of one kind.
    fn pairs_of(&self, slot: SlotId, kind: PreferenceKind) -> SmallVec<[(Symbol, Symbol); 8]> {
        let list = self.slot_ref(slot).of_kind(kind);
        list.iter()
            .filter_map(|&p| {
                let record = self.pref(p);
                Some((record.value, record.referent?))
            })
            .collect()
    }

    fn values_of(&self, slot: SlotId, kind: PreferenceKind) -> SmallVec<[Symbol; 8]> {
        let list = self.slot_ref(slot).of_kind(kind);
        if list.is_empty() {
            return SmallVec::new();
        }
        list.iter().map(|&p| self.pref(p).value).collect()
    }

    /// Soar's preference semantics for a slot. `consistency` asks without side effects: an
    /// all-indifferent set is returned whole instead of one being chosen.
    pub(crate) fn preference_semantics(&mut self, slot: SlotId, consistency: bool) -> Semantics {
        let context = self.slot_ref(slot).context;
        if !self.slot_ref(slot).has_preferences() {
            return Semantics { impasse: None, candidates: Candidates::new() };
        }
        // The common case, one acceptable preference and nothing against it, needs none of
        // the steps below: they would find that value as the only candidate.
        {
            let record = self.slot_ref(slot);
            let acceptables = record.of_kind(PreferenceKind::Acceptable);
            if acceptables.len() == 1
                && record.of_kind(PreferenceKind::Require).is_empty()
                && record.of_kind(PreferenceKind::Prohibit).is_empty()
                && record.of_kind(PreferenceKind::Reject).is_empty()
            {
                let value = self.pref(acceptables[0]).value;
                return Semantics { impasse: None, candidates: smallvec::smallvec![value] };
            }
        }
        // Require.
        let requires = self.walk(slot, PreferenceKind::Require);
        if !requires.is_empty() {
            let candidates = self.candidate_order(&requires, |_| true);
            let prohibited = self.values_of(slot, PreferenceKind::Prohibit);
            let failure = candidates.len() > 1 || prohibited.contains(&candidates[0]);
            return Semantics {
                impasse: failure.then_some(ImpasseKind::ConstraintFailure),
                candidates,
            };
        }
        // Acceptable, minus prohibited and rejected.
        let mut excluded = self.values_of(slot, PreferenceKind::Prohibit);
        excluded.extend(self.values_of(slot, PreferenceKind::Reject));
        let acceptables = self.walk(slot, PreferenceKind::Acceptable);
        let mut candidates = self.candidate_order(&acceptables, |value| !excluded.contains(&value));
        if !context || candidates.len() <= 1 {
            return Semantics { impasse: None, candidates };
        }
        // Better and worse.
        let better = self.pairs_of(slot, PreferenceKind::Better);
        let worse = self.pairs_of(slot, PreferenceKind::Worse);
        if !better.is_empty() || !worse.is_empty() {
            let mut conflicted: SmallVec<[Symbol; 8]> = SmallVec::new();
            let in_running = |value: Symbol, conflicted: &SmallVec<[Symbol; 8]>| {
                candidates.contains(&value) || conflicted.contains(&value)
            };
            let is_candidate = |value: Symbol, conflicted: &SmallVec<[Symbol; 8]>| {
                candidates.contains(&value) && !conflicted.contains(&value)
            };
            // `A > B` and `B < A` say the same: B loses to A.
            let losses =
                better.iter().copied().chain(worse.iter().map(|&(loser, winner)| (winner, loser)));
            for (winner, loser) in losses {
                if winner != loser
                    && in_running(winner, &conflicted)
                    && in_running(loser, &conflicted)
                    && (is_candidate(winner, &conflicted) || is_candidate(loser, &conflicted))
                    && !conflicted.contains(&loser)
                {
                    conflicted.push(loser);
                }
            }
            if candidates.iter().all(|value| conflicted.contains(value)) {
                let items = candidates.iter().copied().filter(|v| conflicted.contains(v)).collect();
                return Semantics { impasse: Some(ImpasseKind::Conflict), candidates: items };
            }
            candidates.retain(|value| !conflicted.contains(value));
        }
        if candidates.len() <= 1 {
            return Semantics { impasse: None, candidates };
        }
        // Best.
        let best = self.values_of(slot, PreferenceKind::Best);
        if candidates.iter().any(|value| best.contains(value)) {
            candidates.retain(|value| best.contains(value));
        }
        if candidates.len() <= 1 {
            return Semantics { impasse: None, candidates };
        }
        // Worst.
        let worst = self.values_of(slot, PreferenceKind::Worst);
        if !worst.is_empty() && !candidates.iter().all(|value| worst.contains(value)) {
            candidates.retain(|value| !worst.contains(value));
        }
        if candidates.len() <= 1 {
            return Semantics { impasse: None, candidates };
        }
        // Indifferent.
        let unary = self.values_of(slot, PreferenceKind::UnaryIndifferent);
        let numeric = self.values_of(slot, PreferenceKind::NumericIndifferent);
        let binary = self.pairs_of(slot, PreferenceKind::BinaryIndifferent);
        let all_indifferent = candidates.iter().all(|&c| {
            unary.contains(&c)
                || numeric.contains(&c)
                || candidates
                    .iter()
                    .all(|&d| d == c || binary.contains(&(c, d)) || binary.contains(&(d, c)))
        });
        if !all_indifferent {
            return Semantics { impasse: Some(ImpasseKind::Tie), candidates };
        }
        if consistency {
            return Semantics { impasse: None, candidates };
        }
        let chosen = self.select_indifferent(slot, &candidates);
        Semantics { impasse: None, candidates: smallvec::smallvec![chosen] }
    }

    /// The numeric value of a candidate: the sum (or mean) of its numeric-indifferent
    /// preferences and of the referents of its binary-indifferent ones; 0 when it has none.
    fn candidate_value(&self, slot: SlotId, candidate: Symbol) -> f64 {
        let mut total = 0.0;
        let mut count = 0u32;
        let kinds = [PreferenceKind::NumericIndifferent, PreferenceKind::BinaryIndifferent];
        for &p in kinds.iter().flat_map(|&kind| self.slot_ref(slot).of_kind(kind)) {
            let record = self.pref(p);
            if record.value == candidate {
                total += record
                    .referent
                    .and_then(|r| self.symbols.number(r))
                    .map_or(0.0, |n| n.as_f64());
                count += 1;
            }
        }
        if count == 0 {
            return 0.0;
        }
        if self.settings.numeric_average { total / f64::from(count) } else { total }
    }

    /// Chooses among mutually indifferent candidates by the selection policy.
    fn select_indifferent(&mut self, slot: SlotId, candidates: &[Symbol]) -> Symbol {
        let values: Vec<f64> = candidates.iter().map(|&c| self.candidate_value(slot, c)).collect();
        let count = candidates.len() as u32;
        let random = &mut self.effects.random;
        let index = match self.settings.selection {
            SelectionPolicy::First => 0,
            SelectionPolicy::Last => candidates.len() - 1,
            SelectionPolicy::RandomUniform => random.next_up_to(count - 1) as usize,
            SelectionPolicy::Softmax => {
                let total: f64 = values.iter().filter(|&&v| v > 0.0).sum();
                if total == 0.0 {
                    random.next_up_to(count - 1) as usize
                } else {
                    let target = total * random.next_f64();
                    let mut sum = 0.0;
                    let mut chosen = candidates.len() - 1;
                    for (index, &value) in values.iter().enumerate() {
                        if value > 0.0 {
                            sum += value;
                            if sum >= target {
                                chosen = index;
                                break;
                            }
                        }
                    }
                    chosen
                }
            }
            SelectionPolicy::EpsilonGreedy => {
                if random.next_f64() < self.settings.epsilon {
                    random.next_up_to(count - 1) as usize
                } else {
                    let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    let top: Vec<usize> =
                        (0..values.len()).filter(|&i| values[i] == best).collect();
                    if top.len() == 1 {
                        top[0]
                    } else {
                        top[random.next_up_to(top.len() as u32 - 1) as usize]
                    }
                }
            }
            SelectionPolicy::Boltzmann => {
                let weights = boltzmann_weights(&values, self.settings.temperature);
                let total: f64 = weights.iter().sum();
                let target = total * random.next_f64();
                let mut sum = 0.0;
                let mut chosen = candidates.len() - 1;
                for (index, &weight) in weights.iter().enumerate() {
                    sum += weight;
                    if sum >= target {
                        chosen = index;
                        break;
                    }
                }
                chosen
            }
        };
        if self.settings.trace.indifferent_selection {
            let probabilities = self.selection_probabilities(&values);
            let policy = self.settings.selection;
            if matches!(
                policy,
                SelectionPolicy::Softmax
                    | SelectionPolicy::EpsilonGreedy
                    | SelectionPolicy::Boltzmann
            ) {
                let chosen = candidates[index];
                self.trace_indifferent_selection(
                    candidates,
                    &values,
                    probabilities.as_deref(),
                    chosen,
                );
            }
        }
        candidates[index]
    }

    /// The chance the selection policy gives each value, for the policies that draw by weight
    /// (softmax, Boltzmann); none for the others.
    fn selection_probabilities(&self, values: &[f64]) -> Option<Vec<f64>> {
        match self.settings.selection {
            SelectionPolicy::Softmax => {
                let total: f64 = values.iter().filter(|&&v| v > 0.0).sum();
                let uniform = 1.0 / values.len() as f64;
                Some(
                    values
                        .iter()
                        .map(|&v| {
                            if total == 0.0 {
                                uniform
                            } else if v > 0.0 {
                                v / total
                            } else {
                                0.0
                            }
                        })
                        .collect(),
                )
            }
            SelectionPolicy::Boltzmann => {
                let weights = boltzmann_weights(values, self.settings.temperature);
                let total: f64 = weights.iter().sum();
                Some(weights.iter().map(|w| w / total).collect())
            }
            _ => None,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Ordinary slots
    // -----------------------------------------------------------------------------------------

    /// Decides every changed ordinary slot: each acceptable value that is not rejected is a
    /// WME, and WMEs of values that lost are removed.
    pub(crate) fn decide_changed_slots(&mut self) {
        while let Some(slot) = self.changed_slots.pop() {
            if self.slots.get(slot.0).is_none() {
                continue;
            }
            self.slot_mut(slot).changed = false;
            self.decide_slot(slot);
        }
    }

    fn decide_slot(&mut self, slot: SlotId) {
        let only_added = self.add_new_values(slot);
        if !only_added && !self.clear_unpreferred_slot(slot) {
            self.decide_whole_slot(slot);
        }
        // The slot is gone if it was left empty.
        let Some(record) = self.slots.get_mut(slot.0) else { return };
        record.added.clear();
        if !only_added {
            // The whole decision may have taken any WME away.
            record.only_added = true;
            record.values = None;
        }
        if record.values.is_none() && record.wmes.len() > WIDE_SLOT {
            let values = self.slot_values(slot);
            self.slot_mut(slot).values = Some(Box::new(values));
        }
    }

    fn slot_values(&self, slot: SlotId) -> rustc_hash::FxHashSet<Symbol> {
        self.slot_ref(slot).wmes.iter().map(|&(wme, _)| self.memory.wme(wme).value).collect()
    }

    /// Decides a (non-context) slot that has only gained acceptable preferences for values it
    /// did not hold, and holds only acceptable preferences: every value of such a slot wins,
    /// so the new values become WMEs, each supported by its one preference, and the rest is
    /// as it was. This keeps a slot that grows by a value a decision (an agent's list of what
    /// it has seen) from costing its whole width every time. Returns false, deciding nothing,
    /// when the change was anything else.
    fn add_new_values(&mut self, slot: SlotId) -> bool {
        let record = self.slot_ref(slot);
        if !record.only_added || record.added.is_empty() || record.added.len() > WIDE_SLOT {
            return false;
        }
        if !record.preferences.only_acceptable() {
            return false;
        }
        let mut added = record.added.clone();
        // In the order the whole decision would add them: deeper goals first, then oldest.
        added.sort_by(|&a, &b| {
            let (a, b) = (self.pref(a), self.pref(b));
            b.level.cmp(&a.level).then(a.sequence.cmp(&b.sequence))
        });
        for (n, &preference) in added.iter().enumerate() {
            let value = self.pref(preference).value;
            let again = added[..n].iter().any(|&other| self.pref(other).value == value);
            if again || self.slot_has_value(slot, value) {
                return false;
            }
        }
        let (id, attr) = (record.id, record.attr);
        for preference in added {
            let value = self.pref(preference).value;
            let wme = self.add_wme(id, attr, value, false, WmeOrigin::Slot(slot, preference));
            let record = self.slot_mut(slot);
            record.wmes.push((wme, preference));
            if let Some(values) = record.values.as_mut() {
                values.insert(value);
            }
            self.note_persistent_wme(wme, preference);
        }
        true
    }

    /// Decides a (non-context) slot left with no preferences at all, as an object's slots are
    /// when the rule that made the object retracts: every WME loses, in the order the whole
    /// decision would take them away, and the slot goes. Returns false, deciding nothing, when
    /// the slot has a preference.
    fn clear_unpreferred_slot(&mut self, slot: SlotId) -> bool {
        let record = self.slot_ref(slot);
        if record.context || record.has_preferences() {
            return false;
        }
        let losers = std::mem::take(&mut self.slot_mut(slot).wmes);
        self.remove_losers(&losers);
        self.drop_slot_if_empty(slot);
        true
    }

    /// Takes the WMEs of values that lost their place in a slot out of working memory, the
    /// newest first, as Soar walks a slot's WMEs.
    fn remove_losers(&mut self, losers: &[(WmeId, PrefId)]) {
        for &(wme, _) in losers.iter().rev() {
            self.remove_wme(wme);
            self.check_dependency_set(wme);
        }
    }

    /// Whether the slot holds a WME of `value`.
    fn slot_has_value(&self, slot: SlotId, value: Symbol) -> bool {
        let record = self.slot_ref(slot);
        match &record.values {
            Some(values) => values.contains(&value),
            None => record.wmes.iter().any(|&(wme, _)| self.memory.wme(wme).value == value),
        }
    }

    fn decide_whole_slot(&mut self, slot: SlotId) {
        let semantics = self.preference_semantics(slot, false);
        let winners = semantics.candidates;
        let (id, attr) = (self.slot_ref(slot).id, self.slot_ref(slot).attr);
        let winner_set: ValueSet = winners.iter().copied().collect();
        // Values that lost their place.
        let (kept, losers): (SlotWmes, SlotWmes) = self
            .slot_ref(slot)
            .wmes
            .iter()
            .copied()
            .partition(|&(wme, _)| winner_set.contains(self.memory.wme(wme).value));
        if !losers.is_empty() {
            self.slot_mut(slot).wmes = kept;
            self.remove_losers(&losers);
        }
        // New winners become WMEs; existing ones get their supporting preference refreshed.
        let (supports, fallback) = self.winning_preferences(slot);
        let mut positions = ValueMap::with_capacity(self.slot_ref(slot).wmes.len());
        for (position, &(wme, _)) in self.slot_ref(slot).wmes.iter().enumerate() {
            positions.insert(self.memory.wme(wme).value, position);
        }
        for &value in &winners {
            // A winner has an acceptable or a require preference, so there is a support.
            let Some(support) = supports.get(value).or(fallback) else { continue };
            match positions.get(value) {
                Some(position) => {
                    let wme = self.slot_ref(slot).wmes[position].0;
                    self.slot_mut(slot).wmes[position].1 = support;
                    if let Some(Some(info)) = self.wme_info.get_mut(wme.index()) {
                        info.origin = WmeOrigin::Slot(slot, support);
                    }
                }
                None => {
                    let wme = self.add_wme(id, attr, value, false, WmeOrigin::Slot(slot, support));
                    self.slot_mut(slot).wmes.push((wme, support));
                    self.note_persistent_wme(wme, support);
                }
            }
        }
        self.drop_slot_if_empty(slot);
    }

    /// The acceptable preference that puts each value in the slot, the last of its value in
    /// the walk (the oldest of the highest goal), and the one for a value none has (the
    /// walk's first, or a require preference when the slot has no acceptable one).
    fn winning_preferences(&self, slot: SlotId) -> (ValueMap<PrefId>, Option<PrefId>) {
        let record = self.slot_ref(slot);
        // With one acceptable preference, the walk below would find it whatever the value.
        if let [only] = record.of_kind(PreferenceKind::Acceptable) {
            return (ValueMap::with_capacity(0), Some(*only));
        }
        let walk = self.walk(slot, PreferenceKind::Acceptable);
        let mut last = ValueMap::with_capacity(walk.len());
        for &preference in &walk {
            last.insert(self.pref(preference).value, preference);
        }
        let fallback = walk.first().or(record.of_kind(PreferenceKind::Require).first());
        (last, fallback.copied())
    }

    pub(crate) fn drop_slot_if_empty(&mut self, slot: SlotId) {
        let record = self.slot_ref(slot);
        if record.context || record.has_preferences() || !record.wmes.is_empty() || record.changed {
            return;
        }
        self.unlist_slot(slot);
        self.slots.remove(slot.0);
    }

    // -----------------------------------------------------------------------------------------
    // Operator slots: acceptable-preference WMEs
    // -----------------------------------------------------------------------------------------

    /// Mirrors each changed operator slot's acceptable and require preferences as
    /// `(S ^operator X +)` WMEs. A selected operator whose acceptable WME goes is deselected at
    /// once, and the substates below it go too.
    pub(crate) fn update_acceptable_wmes(&mut self) {
        for level in 1..=self.goals.len() {
            let Some(goal) = self.goals.get(level - 1) else { break };
            let slot = goal.operator_slot;
            if !self.slot_ref(slot).acceptables_changed {
                continue;
            }
            self.slot_mut(slot).acceptables_changed = false;
            let wanted: ValueSet = [PreferenceKind::Require, PreferenceKind::Acceptable]
                .into_iter()
                .flat_map(|kind| self.walk(slot, kind))
                .map(|p| self.pref(p).value)
                .collect();
            let (kept, gone): (AcceptableWmes, AcceptableWmes) = self
                .slot_ref(slot)
                .acceptable_wmes
                .iter()
                .copied()
                .partition(|&(value, _)| wanted.contains(value));
            let had: ValueSet = kept.iter().map(|&(value, _)| value).collect();
            if !gone.is_empty() {
                self.slot_mut(slot).acceptable_wmes = kept;
                // The newest first, as Soar walks a slot's acceptable preference WMEs.
                for &(value, wme) in gone.iter().rev() {
                    let selected = self.goals[level - 1].selected;
                    if selected.is_some_and(|(selected, _)| selected == value) {
                        // Soar's order: the operator goes, then its substates, then the
                        // acceptable preference's WME.
                        let substate = self.goals.get(level).map(|goal| goal.id);
                        if self.watching(2) {
                            let wme = self.wme_text(wme);
                            let substate = substate.map(|id| self.symbols.display(id).to_string());
                            self.emit(TraceEvent::OperatorRemoved { wme, substate });
                        }
                        self.deselect_operator(level as u32);
                        self.remove_goals_below(
                            level as u32,
                            "its superstate's operator was removed",
                        );
                    }
                    self.remove_wme(wme);
                }
            }
            let (id, attr) = (self.slot_ref(slot).id, self.slot_ref(slot).attr);
            for value in wanted.keys() {
                if !had.contains(value) {
                    let wme = self.add_wme(id, attr, value, true, WmeOrigin::Acceptable(slot));
                    self.slot_mut(slot).acceptable_wmes.push((value, wme));
                }
            }
        }
    }

    fn deselect_operator(&mut self, level: u32) {
        let goal = &mut self.goals[level as usize - 1];
        goal.selected_support = None;
        goal.selected_knowledge.clear();
        if let Some((_, wme)) = goal.selected.take() {
            self.remove_wme(wme);
        }
    }

    /// The preference that makes a value a candidate: its require preference if it has one,
    /// else its acceptable preference first met in Soar's order.
    fn candidate_preference(&self, slot: SlotId, value: Symbol) -> Option<PrefId> {
        let record = self.slot_ref(slot);
        // One acceptable preference and no require: the walks below would find only it.
        if record.of_kind(PreferenceKind::Require).is_empty()
            && let [only] = record.of_kind(PreferenceKind::Acceptable)
        {
            return (self.pref(*only).value == value).then_some(*only);
        }
        [PreferenceKind::Require, PreferenceKind::Acceptable].into_iter().find_map(|kind| {
            self.walk(slot, kind).into_iter().find(|&p| self.pref(p).value == value)
        })
    }

    // -----------------------------------------------------------------------------------------
    // The decision phase
    // -----------------------------------------------------------------------------------------

    /// Decides the operator slots from the highest changed goal down; exactly one new thing
    /// comes of it at the bottom: a selected operator or a new substate.
    pub(crate) fn decide_context_slots(&mut self) {
        let mut level = self
            .goals
            .iter()
            .find(|goal| goal.context_changed)
            .map_or(self.goals.len(), |goal| goal.level as usize);
        loop {
            while !self.decidable(level) && level < self.goals.len() {
                level += 1;
            }
            if self.decide_context_slot(level as u32) {
                break;
            }
            if level >= self.goals.len() {
                break;
            }
            level += 1;
        }
        for goal in &mut self.goals {
            goal.context_changed = false;
        }
        // A forced operator that no decided slot proposed: selection went by the preferences.
        if let Some(forced) = self.forced_selection.take() {
            let message = format!(
                "decide select: {} is not a proposed operator; the operator was chosen by its preferences",
                self.symbols.display(forced)
            );
            self.emit(TraceEvent::Error { rule: None, message });
        }
    }

    /// `decide predict`: what the next decision would choose for the bottom state's operator,
    /// as Soar's predicts it: `tie`, `conflict`, `constraint` or `none` for an impasse, else
    /// the operator. Nothing changes: an indifferent choice draws from a copy of the random
    /// generator, so the decision draws the same number and makes the same choice unless the
    /// preferences or the generator change first (Soar's prediction holds the same way); an
    /// operator forced with `decide select` is the prediction when it is proposed.
    pub fn predict_decision(&mut self) -> String {
        let Some(goal) = self.goals.last() else { return "none".into() };
        let slot = goal.operator_slot;
        if let Some(forced) = self.forced_selection
            && self.candidate_preference(slot, forced).is_some()
        {
            return self.symbols.display(forced).to_string();
        }
        let random = self.effects.random.clone();
        let traced = self.settings.trace.indifferent_selection;
        self.settings.trace.indifferent_selection = false;
        let semantics = self.preference_semantics(slot, false);
        self.settings.trace.indifferent_selection = traced;
        self.effects.random = random;
        match semantics.impasse {
            Some(ImpasseKind::Tie) => "tie".into(),
            Some(ImpasseKind::Conflict) => "conflict".into(),
            Some(ImpasseKind::ConstraintFailure) => "constraint".into(),
            Some(ImpasseKind::NoChange) => "none".into(),
            None => match semantics.candidates.first() {
                Some(&winner) => self.symbols.display(winner).to_string(),
                None => "none".into(),
            },
        }
    }

    fn decidable(&self, level: usize) -> bool {
        let goal = &self.goals[level - 1];
        goal.selected.is_none() && goal.context_changed
    }

    /// Decides one goal's operator slot; false when only the items of its existing impasse
    /// changed, so the goal below must be decided too.
    fn decide_context_slot(&mut self, level: u32) -> bool {
        let index = level as usize - 1;
        let slot = self.goals[index].operator_slot;
        let (mut impasse, candidates) = if self.decidable(level as usize) {
            let semantics = self.preference_semantics(slot, false);
            self.deselect_operator(level);
            let impasse = match semantics.impasse {
                None if semantics.candidates.is_empty() => Some(ImpasseKind::NoChange),
                other => other,
            };
            match self.forced_selection {
                // `decide select`: a proposed operator wins whatever the preferences say.
                Some(forced) if self.candidate_preference(slot, forced).is_some() => {
                    self.forced_selection = None;
                    let mut candidates = Candidates::new();
                    candidates.push(forced);
                    (None, candidates)
                }
                _ => (impasse, semantics.candidates),
            }
        } else {
            (Some(ImpasseKind::NoChange), Candidates::new())
        };
        self.goals[index].context_changed = false;
        let attribute_is_state =
            impasse == Some(ImpasseKind::NoChange) && self.goals[index].selected.is_none();
        let Some(kind) = impasse.take() else {
            let winner = candidates[0];
            self.remove_goals_below(level, "an operator was selected above it");
            let (id, operator) = (self.goals[index].id, self.operator);
            let wme = self.add_wme(id, operator, winner, false, WmeOrigin::Architecture);
            let support = self.candidate_preference(slot, winner);
            self.goals[index].selected = Some((winner, wme));
            self.goals[index].selected_support = support;
            if level > 1 {
                let knowledge = self.selection_knowledge(slot, winner);
                self.goals[index].selected_knowledge = knowledge;
            }
            return true;
        };
        if let Some(substate) = self.goals.get(index + 1)
            && let Some(existing) = &substate.impasse
            && existing.kind == kind
            && existing.attribute_is_state == attribute_is_state
        {
            self.update_impasse_items(level + 1, &candidates, slot);
            return false;
        }
        self.remove_goals_below(level, "the impasse above it changed");
        self.create_substate(kind, attribute_is_state, &candidates, slot);
        true
    }

    // -----------------------------------------------------------------------------------------
    // States
    // -----------------------------------------------------------------------------------------

    /// Makes a state with its architectural links, in Soar's order: `S`, `^type`,
    /// `^superstate`, `^reward-link R`, `^epmem E` (`C`, `R`, `^present-id`), `^smem L`
    /// (`C`, `R`).
    fn make_state(&mut self, superstate: Option<Symbol>) -> Goal {
        let level = self.goals.len() as u32 + 1;
        let id = self.symbols.identifiers.make(b'S', level);
        if let Some(data) = self.symbols.identifiers.get_mut(id) {
            data.is_goal = true;
        }
        let constants = &mut self.symbols.constants;
        let names = [
            "type",
            "state",
            "superstate",
            "nil",
            "reward-link",
            "epmem",
            "command",
            "result",
            "present-id",
            "smem",
            "operator",
        ]
        .map(|name| constants.symbol(name));
        let [
            type_,
            state,
            superstate_attr,
            nil,
            reward,
            epmem,
            command,
            result,
            present,
            smem,
            operator,
        ] = names;
        let present_id = self.symbols.constants.integer(1);
        let mut wmes = Vec::new();
        let arch = WmeOrigin::Architecture;
        wmes.push(self.add_wme(id, type_, state, false, arch));
        wmes.push(self.add_wme(id, superstate_attr, superstate.unwrap_or(nil), false, arch));
        let reward_link = self.symbols.identifiers.make(b'R', level);
        wmes.push(self.add_wme(id, reward, reward_link, false, arch));
        let epmem_id = self.symbols.identifiers.make(b'E', level);
        wmes.push(self.add_wme(id, epmem, epmem_id, false, arch));
        let epmem_command = self.symbols.identifiers.make(b'C', level);
        wmes.push(self.add_wme(epmem_id, command, epmem_command, false, arch));
        let epmem_result = self.symbols.identifiers.make(b'R', level);
        wmes.push(self.add_wme(epmem_id, result, epmem_result, false, arch));
        wmes.push(self.add_wme(epmem_id, present, present_id, false, arch));
        let smem_id = self.symbols.identifiers.make(b'L', level);
        wmes.push(self.add_wme(id, smem, smem_id, false, arch));
        let smem_command = self.symbols.identifiers.make(b'C', level);
        wmes.push(self.add_wme(smem_id, command, smem_command, false, arch));
        let smem_result = self.symbols.identifiers.make(b'R', level);
        wmes.push(self.add_wme(smem_id, result, smem_result, false, arch));
        let operator_slot = self.slot(id, operator);
        Goal {
            id,
            level,
            operator_slot,
            selected: None,
            selected_support: None,
            selected_knowledge: Vec::new(),
            impasse: None,
            links: StateLinks {
                reward_link,
                epmem: epmem_id,
                epmem_command,
                epmem_result,
                smem: smem_id,
                smem_command,
                smem_result,
            },
            architecture_wmes: wmes,
            pending: Default::default(),
            saved_firing_type: None,
            preferences: Vec::new(),
            dependencies: Vec::new(),
            traced_own_dependencies: Vec::new(),
            has_dependency_set: false,
            context_changed: false,
            allow_bottom_up: true,
        }
    }

    /// The top state `S1` with `^io I1` (`^input-link I2`, `^output-link I3`).
    pub(crate) fn create_top_state(&mut self) {
        let io = self.symbols.identifiers.make(b'I', 1);
        let input_link = self.symbols.identifiers.make(b'I', 1);
        let output_link = self.symbols.identifiers.make(b'I', 1);
        let goal = self.make_state(None);
        let id = goal.id;
        self.goals.push(goal);
        let constants = &mut self.symbols.constants;
        let (io_attr, input_attr, output_attr) = (
            constants.symbol("io"),
            constants.symbol("input-link"),
            constants.symbol("output-link"),
        );
        let arch = WmeOrigin::Architecture;
        let a = self.add_wme(id, io_attr, io, false, arch);
        let b = self.add_wme(io, input_attr, input_link, false, arch);
        let c = self.add_wme(io, output_attr, output_link, false, arch);
        self.goals[0].architecture_wmes.extend([a, b, c]);
        self.io = Some(IoLinks { io, input_link, output_link });
        self.do_buffered_changes();
    }

    /// A new substate below the bottom goal for an impasse.
    fn create_substate(
        &mut self,
        kind: ImpasseKind,
        attribute_is_state: bool,
        candidates: &[Symbol],
        slot: SlotId,
    ) {
        let superstate = self.goals.last().expect("there is always a top state").id;
        let mut goal = self.make_state(Some(superstate));
        let id = goal.id;
        let constants = &mut self.symbols.constants;
        let attribute_attr = constants.symbol("attribute");
        let attribute = constants.symbol(if attribute_is_state { "state" } else { "operator" });
        let impasse_attr = constants.symbol("impasse");
        let impasse = constants.symbol(kind.name());
        let choices_attr = constants.symbol("choices");
        let choices = constants.symbol(match kind {
            ImpasseKind::Tie | ImpasseKind::Conflict => "multiple",
            ImpasseKind::ConstraintFailure | ImpasseKind::NoChange => "none",
        });
        let (quiescence, t) = (constants.symbol("quiescence"), constants.symbol("t"));
        let arch = WmeOrigin::Architecture;
        let wmes = [
            self.add_wme(id, attribute_attr, attribute, false, arch),
            self.add_wme(id, impasse_attr, impasse, false, arch),
            self.add_wme(id, choices_attr, choices, false, arch),
            self.add_wme(id, quiescence, t, false, arch),
        ];
        goal.architecture_wmes.extend(wmes);
        goal.impasse = Some(Impasse {
            kind,
            attribute_is_state,
            items: Vec::new(),
            item_count: None,
            non_numeric: Vec::new(),
            non_numeric_count: None,
        });
        let level = goal.level;
        self.goals.push(goal);
        self.update_impasse_items(level, candidates, slot);
        if kind == ImpasseKind::NoChange && level > self.settings.max_goal_depth {
            self.emit(TraceEvent::GoalDepthExceeded { depth: self.settings.max_goal_depth });
            self.stop_requested = true;
            self.cycle.stop_reason = Some(super::StopReason::GoalDepth);
        }
    }

    /// Brings a substate's `^item`, `^item-count`, `^non-numeric`, `^non-numeric-count` up to
    /// date with the candidates: items that stay keep their WMEs; the counts are made anew.
    fn update_impasse_items(&mut self, level: u32, candidates: &[Symbol], slot: SlotId) {
        let index = level as usize - 1;
        let id = self.goals[index].id;
        let numeric: SmallVec<[Symbol; 8]> =
            self.values_of(slot, PreferenceKind::NumericIndifferent);
        let constants = &mut self.symbols.constants;
        let (item_attr, count_attr) = (constants.symbol("item"), constants.symbol("item-count"));
        let (non_numeric_attr, non_numeric_count_attr) =
            (constants.symbol("non-numeric"), constants.symbol("non-numeric-count"));
        let wanted_items: Vec<Symbol> = candidates.to_vec();
        let wanted_non_numeric: Vec<Symbol> =
            candidates.iter().copied().filter(|c| !numeric.contains(c)).collect();
        for (non_numeric, wanted, attr, count) in [
            (false, wanted_items, item_attr, count_attr),
            (true, wanted_non_numeric, non_numeric_attr, non_numeric_count_attr),
        ] {
            let Some(impasse) = self.goals[index].impasse.as_mut() else { return };
            let (list, count_wme) = if non_numeric {
                (std::mem::take(&mut impasse.non_numeric), impasse.non_numeric_count.take())
            } else {
                (std::mem::take(&mut impasse.items), impasse.item_count.take())
            };
            // Soar's order: the count, then the items that go, the newest first.
            if let Some(wme) = count_wme {
                self.remove_wme(wme);
            }
            let mut kept = Vec::new();
            for &(value, wme) in list.iter().rev() {
                if !wanted.contains(&value) {
                    self.remove_wme(wme);
                }
            }
            for (value, wme) in list {
                if wanted.contains(&value) {
                    kept.push((value, wme));
                }
            }
            for &value in &wanted {
                if !kept.iter().any(|&(v, _)| v == value) {
                    let wme = self.add_wme(id, attr, value, false, WmeOrigin::Architecture);
                    kept.push((value, wme));
                }
            }
            let count_wme = if wanted.is_empty() {
                None
            } else {
                let number = self.symbols.constants.integer(wanted.len() as i64);
                Some(self.add_wme(id, count, number, false, WmeOrigin::Architecture))
            };
            let impasse = self.goals[index].impasse.as_mut().expect("checked above");
            if non_numeric {
                impasse.non_numeric = kept;
                impasse.non_numeric_count = count_wme;
            } else {
                impasse.items = kept;
                impasse.item_count = count_wme;
            }
        }
    }

    /// Removes every goal below `level`, the lowest first, with what they made, in Soar's
    /// order: for each goal its preferences, its operator, its impasse's items and its
    /// impasse WMEs (the newest first); then the acceptable preference WMEs of their operator
    /// slots; the states themselves, their links to the memories and what the goals' rules
    /// made are left to garbage collection, which takes the states in the order they went.
    pub(crate) fn remove_goals_below(&mut self, level: u32, reason: &str) {
        if self.goals.len() <= level as usize {
            return;
        }
        let mut acceptables: Vec<WmeId> = Vec::new();
        while self.goals.len() > level as usize {
            let goal = self.goals.pop().expect("checked above");
            if self.watching(2) {
                let state = self.symbols.display(goal.id);
                self.emit(TraceEvent::StateRemoved { state, reason: reason.to_owned() });
            }
            // Put it back for a moment so preference removal finds its lists.
            self.goals.push(goal);
            let preferences =
                std::mem::take(&mut self.goals.last_mut().expect("pushed").preferences);
            self.remove_together(|agent| {
                for preference in preferences {
                    agent.remove_preference(preference);
                }
            });
            let goal = self.goals.pop().expect("pushed");
            if let Some((_, wme)) = goal.selected {
                self.remove_wme(wme);
            }
            if let Some(impasse) = &goal.impasse {
                // Each kind's count, then its items, the newest first, as Soar's.
                for (count, items) in [
                    (impasse.item_count, &impasse.items),
                    (impasse.non_numeric_count, &impasse.non_numeric),
                ] {
                    if let Some(wme) = count {
                        self.remove_wme(wme);
                    }
                    for &(_, wme) in items.iter().rev() {
                        self.remove_wme(wme);
                    }
                }
            }
            // The impasse WMEs (those of the state's own whose value is a constant or the
            // superstate), the newest first; the state's links to the reward and the memories
            // stay for garbage collection. The superstate is not a candidate for it: it is a
            // goal that stays, or one removed in its turn.
            let is_goal = |symbol: Symbol| self.symbols.identifiers.is_goal(symbol);
            let mut impasse_wmes: Vec<WmeId> = goal
                .architecture_wmes
                .iter()
                .copied()
                .filter(|&wme| {
                    let data = self.memory.wme(wme);
                    data.id == goal.id && (!data.value.is_identifier() || is_goal(data.value))
                })
                .collect();
            impasse_wmes.sort_by_key(|&wme| std::cmp::Reverse(self.memory.wme(wme).timetag));
            for wme in impasse_wmes {
                let (value, unlinked) = (self.memory.wme(wme).value, self.buffer.unlinked.len());
                self.remove_wme(wme);
                if self.symbols.identifiers.is_goal(value) {
                    self.buffer.unlinked.truncate(unlinked);
                }
            }
            for &wme in &goal.dependencies {
                if let Some(Some(info)) = self.wme_info.get_mut(wme.index()) {
                    info.dependency_of = None;
                }
            }
            self.nil_goal_retractions.extend(goal.pending.retractions.iter().copied());
            for match_id in goal.pending.i_assertions.iter().chain(goal.pending.o_assertions.iter())
            {
                self.pending_index.remove(&match_id.0);
            }
            // The operator slot goes with the state; its acceptable preference WMEs go after
            // every goal's impasse.
            let slot = goal.operator_slot;
            acceptables.extend(self.slot_ref(slot).acceptable_wmes.iter().rev().map(|&(_, w)| w));
            let preferences: Vec<PrefId> =
                self.slot_ref(slot).preferences.iter().flatten().copied().collect();
            self.remove_together(|agent| {
                for preference in preferences {
                    agent.remove_preference(preference);
                }
            });
            let id = goal.id;
            self.unlist_slot(slot);
            self.slots.remove(slot.0);
            if let Some(data) = self.symbols.identifiers.get_mut(id) {
                data.is_goal = false;
            }
            self.buffer.unlinked.push(id);
        }
        for wme in acceptables {
            self.remove_wme(wme);
        }
    }

    // -----------------------------------------------------------------------------------------
    // Consistency
    // -----------------------------------------------------------------------------------------

    /// Checks the decisions of the goals from the highest changed one down to `level`
    /// against their current preferences; an inconsistent one loses its operator and
    /// substates. Returns false when something was inconsistent.
    pub(crate) fn check_consistency(&mut self, level: u32) -> bool {
        let Some(start) = self.goals.iter().position(|goal| goal.context_changed) else {
            return true;
        };
        let last = (level as usize).min(self.goals.len());
        for index in start..last {
            let goal = &self.goals[index];
            let has_substate = index + 1 < self.goals.len();
            if !goal.context_changed || (!has_substate && goal.selected.is_none()) {
                continue;
            }
            let current = match self.goals.get(index + 1).and_then(|g| g.impasse.as_ref()) {
                Some(impasse)
                    if impasse.kind == ImpasseKind::NoChange
                        && !impasse.attribute_is_state
                        && goal.selected.is_some() =>
                {
                    None
                }
                Some(impasse) => Some(impasse.kind),
                None => None,
            };
            let slot = goal.operator_slot;
            let selected = goal.selected.map(|(operator, _)| operator);
            let semantics = self.preference_semantics(slot, true);
            let new = match semantics.impasse {
                None if semantics.candidates.is_empty() => Some(ImpasseKind::NoChange),
                other => other,
            };
            let consistent = if current != new {
                false
            } else {
                match (current, selected) {
                    (None, Some(operator)) => semantics.candidates.contains(&operator),
                    _ => true,
                }
            };
            if !consistent {
                let level = index as u32 + 1;
                if self.watching(2) {
                    let goal = self.symbols.display(self.goals[index].id).to_string();
                    let had_operator = selected.is_some();
                    self.emit(TraceEvent::InconsistentDecision { goal, had_operator });
                }
                self.deselect_operator(level);
                self.remove_goals_below(level, "its superstate's decision is no longer supported");
                self.do_buffered_changes();
                return false;
            }
        }
        true
    }

    /// The trace line for the bottom of the stack after a decision.
    pub(crate) fn trace_decision(&mut self) {
        let bottom = self.goals.last().expect("there is always a top state");
        let depth = bottom.level - 1;
        let decision = match bottom.selected {
            Some((operator, _)) => Decision::Operator {
                operator: self.symbols.display(operator),
                name: self.attribute_text(operator, "name"),
            },
            None => {
                let state = bottom.id;
                Decision::State {
                    state: self.symbols.display(state),
                    attribute: self.attribute_text(state, "attribute"),
                    impasse: self.attribute_text(state, "impasse"),
                }
            }
        };
        let cycle = self.cycle.d_cycle_count;
        self.emit(TraceEvent::Decision { cycle, depth, decision });
    }

    /// The value of `(id ^attr value)` as text, if there is such a WME.
    fn attribute_text(&self, id: Symbol, attr: &str) -> Option<String> {
        let attr = self.symbols.constants.find_symbol(attr)?;
        let wme = self.memory.of_id(id).find(|&w| {
            let data = self.memory.wme(w);
            data.attr == attr && !data.acceptable && !self.is_being_removed(w)
        })?;
        Some(self.symbols.display(self.memory.wme(wme).value))
    }
}

//! The decision cycle's data: instantiations, preferences, slots, goals.
//!
//! All four live in slabs addressed by small ids, so they can point at one another without
//! reference counting: an instantiation lists the preferences it made, a preference names its
//! instantiation and slot, a slot lists its preferences by type. An instantiation lives as
//! long as it matches or any of its preferences is still in preference memory (o-supported
//! preferences outlive their matches), so backtracing can always read the conditions behind a
//! preference.

use smallvec::SmallVec;
use tern_compiler::ProductionId;
use tern_compiler::ir::PreferenceKind;
use tern_compiler::symbols::Symbol;

use crate::rete::MatchId;
use crate::wm::{Wme, WmeId};

macro_rules! id_type {
    ($name:ident, $doc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);

        impl $name {
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

id_type!(InstId, "An instantiation: one firing of one rule on one match.");
id_type!(PrefId, "A preference in preference memory.");
id_type!(SlotId, "A slot: the preferences and WMEs of one (identifier, attribute).");

/// A slab with a free list.
#[derive(Debug)]
pub struct Slab<T> {
    entries: Vec<Option<T>>,
    free: Vec<u32>,
    live: usize,
}

impl<T> Default for Slab<T> {
    fn default() -> Self {
        Slab { entries: Vec::new(), free: Vec::new(), live: 0 }
    }
}

impl<T> Slab<T> {
    pub fn insert(&mut self, value: T) -> u32 {
        self.live += 1;
        match self.free.pop() {
            Some(index) => {
                self.entries[index as usize] = Some(value);
                index
            }
            None => {
                self.entries.push(Some(value));
                (self.entries.len() - 1) as u32
            }
        }
    }

    pub fn remove(&mut self, index: u32) -> Option<T> {
        let value = self.entries.get_mut(index as usize)?.take()?;
        self.free.push(index);
        self.live -= 1;
        Some(value)
    }

    pub fn get(&self, index: u32) -> Option<&T> {
        self.entries.get(index as usize).and_then(Option::as_ref)
    }

    pub fn get_mut(&mut self, index: u32) -> Option<&mut T> {
        self.entries.get_mut(index as usize).and_then(Option::as_mut)
    }

    pub fn len(&self) -> usize {
        self.live
    }

    pub fn is_empty(&self) -> bool {
        self.live == 0
    }

    pub fn iter(&self) -> impl Iterator<Item = (u32, &T)> {
        self.entries
            .iter()
            .enumerate()
            .filter_map(|(index, entry)| Some((index as u32, entry.as_ref()?)))
    }

    pub fn clear(&mut self) {
        self.entries.clear();
        self.free.clear();
        self.live = 0;
    }
}

/// A WME an instantiation matched, kept by value: the WME may leave working memory while the
/// instantiation is still needed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatchedWme {
    pub wme: WmeId,
    pub data: Wme,
}

/// How a local WME an instantiation matched came to be: the instantiation that made it
/// (kept alive for backtracing), or, for a substate's `^item`, the superstate's
/// acceptable-preference WME it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trace {
    /// Not local, or made by the architecture.
    None,
    /// Made by the `action`-th action of `instantiation`.
    Instantiation {
        instantiation: InstId,
        serial: u64,
        action: u16,
    },
    Item(MatchedWme),
}

/// One firing of one rule on one match.
#[derive(Debug, Clone)]
pub struct Instantiation {
    pub production: ProductionId,
    pub rule: std::sync::Arc<str>,
    /// The match while it lasts; `None` once retracted.
    pub match_id: Option<MatchId>,
    /// The deepest state among the identifiers of the matched WMEs, and its level.
    pub match_goal: Symbol,
    pub match_level: u32,
    /// The matched WMEs by token level (`None` for negated conditions).
    pub wmes: Vec<Option<MatchedWme>>,
    /// The values of the rule's variables (bound ones and the identifiers it made).
    pub bindings: Vec<Option<Symbol>>,
    /// The preferences it made, in action order.
    pub preferences: SmallVec<[PrefId; 4]>,
    /// How many of them are still in preference memory.
    pub live_preferences: u32,
    /// Fired in a persistent wave (or declared `:o-support`).
    pub o_supported: bool,
    /// Made by the architecture for a justification's or chunk's first firing.
    pub learned: bool,
    /// The number of the last backtrace that went through it.
    pub backtrace_mark: u64,
    /// Unique for the run, so a trace can tell it from a later one in the same slot.
    pub serial: u64,
    /// For instantiations in substates: by level, how each local WME came to be.
    pub traces: Vec<Trace>,
    /// How many traces of other live instantiations name this one.
    pub references: u32,
    /// For the first instantiation of a learned rule: what its explanation tested.
    pub inherited: Inherited,
}

/// What a learned rule's explanation tested, kept on the rule's first instantiation (the one
/// made for the match it was learned from): a state above that backtraces through that
/// instantiation learns as if its own explanation had tested it. Soar keeps these on the
/// instantiation (`tested_LTM`, `tested_local_negation`, `tested_quiescence`); every other
/// instantiation, later firings of the learned rule included, passes nothing on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Inherited {
    /// Went through what semantic or episodic memory retrieved into a substate.
    pub ltm_recall: bool,
    /// Tested a negation of a substate alone.
    pub local_negation: bool,
    /// Tested `^quiescence t`.
    pub quiescence: bool,
}

/// A preference made by no action of its rule (a WME `deep-copy` made).
pub const NO_ACTION: u16 = u16::MAX;

/// The production of an architectural instantiation: the one that supports what a memory
/// retrieval put into a substate. No production has this id.
pub const ARCHITECTURAL: ProductionId = ProductionId(u32::MAX);

/// A preference of preference memory.
#[derive(Debug, Clone)]
pub struct Preference {
    /// The index of the action of its instantiation's rule that made it (`NO_ACTION` if
    /// none), so backtracing can match the action's variables with the conditions that
    /// tested the WME.
    pub action: u16,
    pub kind: PreferenceKind,
    pub id: Symbol,
    pub attr: Symbol,
    pub value: Symbol,
    pub referent: Option<Symbol>,
    pub o_supported: bool,
    pub instantiation: InstId,
    pub slot: Option<SlotId>,
    /// The instantiation's match-goal level: higher goals come first in a slot's lists.
    pub level: u32,
    /// Order of arrival in its slot: larger is newer.
    pub sequence: u64,
    pub in_memory: bool,
    /// Where it is in its goal's `preferences` while in memory, so that removing it is a
    /// swap, not a search of every preference the goal holds.
    pub goal_position: u32,
}

/// The number of preference kinds, for per-kind lists.
pub const PREFERENCE_KINDS: usize = 11;

// A slot's stale kinds are bits of a `u16`.
const _: () = assert!(PREFERENCE_KINDS <= 16);

pub fn kind_index(kind: PreferenceKind) -> usize {
    match kind {
        PreferenceKind::Acceptable => 0,
        PreferenceKind::Reject => 1,
        PreferenceKind::Require => 2,
        PreferenceKind::Prohibit => 3,
        PreferenceKind::Best => 4,
        PreferenceKind::Worst => 5,
        PreferenceKind::UnaryIndifferent => 6,
        PreferenceKind::Better => 7,
        PreferenceKind::Worse => 8,
        PreferenceKind::BinaryIndifferent => 9,
        PreferenceKind::NumericIndifferent => 10,
    }
}

/// A slot's preferences by kind, oldest first within a kind. Most slots hold only acceptable
/// preferences, so that list is inline and the other ten kinds share one allocation, made when
/// the slot first gets one of them: a slot is small to make, move and drop.
#[derive(Debug, Clone, Default)]
pub struct KindLists {
    acceptable: SmallVec<[PrefId; 2]>,
    others: Option<Box<[SmallVec<[PrefId; 2]>; PREFERENCE_KINDS - 1]>>,
}

impl KindLists {
    /// The list of the kind at `index` (see `kind_index`).
    pub fn get(&self, index: usize) -> &[PrefId] {
        match index {
            0 => &self.acceptable,
            _ => self.others.as_ref().map_or(&[], |others| others[index - 1].as_slice()),
        }
    }

    fn get_mut(&mut self, index: usize) -> &mut SmallVec<[PrefId; 2]> {
        match index {
            0 => &mut self.acceptable,
            _ => &mut self.others.get_or_insert_with(Box::default)[index - 1],
        }
    }

    pub fn push(&mut self, index: usize, preference: PrefId) {
        self.get_mut(index).push(preference);
    }

    /// Keeps the preferences of the kind at `index` that `keep` says to keep.
    pub fn retain(&mut self, index: usize, keep: impl FnMut(&mut PrefId) -> bool) {
        if index == 0 || self.others.is_some() {
            self.get_mut(index).retain(keep);
        }
    }

    /// Every kind's list, in kind order.
    pub fn iter(&self) -> impl Iterator<Item = &[PrefId]> + '_ {
        std::iter::once(self.acceptable.as_slice())
            .chain(self.others.iter().flat_map(|others| others.iter().map(|list| list.as_slice())))
    }

    pub fn is_empty(&self) -> bool {
        self.acceptable.is_empty() && self.only_acceptable()
    }

    /// Whether every preference is an acceptable one.
    pub fn only_acceptable(&self) -> bool {
        self.others.as_ref().is_none_or(|others| others.iter().all(|list| list.is_empty()))
    }
}

/// The preferences and WMEs of one (identifier, attribute).
#[derive(Debug, Clone)]
pub struct Slot {
    pub id: Symbol,
    pub attr: Symbol,
    /// `(state ^operator ...)`: decided only in the decision phase.
    pub context: bool,
    /// Preferences by kind, oldest first.
    pub preferences: KindLists,
    /// The slot's WMEs (values that won), oldest first, with the preference behind each.
    pub wmes: SmallVec<[(WmeId, PrefId); 2]>,
    /// Context slots: the acceptable-preference WMEs `(S ^operator X +)`.
    pub acceptable_wmes: SmallVec<[(Symbol, WmeId); 2]>,
    /// On the list of slots to decide in the next working-memory phase.
    pub changed: bool,
    /// Context slots: the acceptable-preference WMEs need updating.
    pub acceptables_changed: bool,
    /// The kinds (one bit each, by `kind_index`) whose lists hold preferences that left
    /// memory during the current removals (see `Agent::remove_together`).
    pub stale: u16,
    /// Since the slot was last decided, it has only gained acceptable preferences, these
    /// (non-context slots): the decision can add their values without re-deciding the rest.
    pub only_added: bool,
    pub added: SmallVec<[PrefId; 2]>,
    /// The values of `wmes`, kept once the slot is wide (see `Agent::slot_has_value`).
    pub values: Option<Box<rustc_hash::FxHashSet<Symbol>>>,
}

impl Slot {
    pub fn new(id: Symbol, attr: Symbol, context: bool) -> Slot {
        Slot {
            id,
            attr,
            context,
            preferences: KindLists::default(),
            wmes: SmallVec::new(),
            acceptable_wmes: SmallVec::new(),
            changed: false,
            acceptables_changed: false,
            stale: 0,
            only_added: true,
            added: SmallVec::new(),
            values: None,
        }
    }

    pub fn of_kind(&self, kind: PreferenceKind) -> &[PrefId] {
        self.preferences.get(kind_index(kind))
    }

    pub fn has_preferences(&self) -> bool {
        !self.preferences.is_empty()
    }
}

/// The slots of each identifier, in the order they were made: a list per identifier, found by
/// the identifier's index rather than by hashing it (every preference's slot is an
/// identifier's; a constant's, which no rule can make, would go in `by_constant`).
#[derive(Debug, Default)]
pub struct SlotsOfId {
    by_identifier: Vec<SmallVec<[SlotId; 4]>>,
    by_constant: rustc_hash::FxHashMap<Symbol, SmallVec<[SlotId; 4]>>,
}

impl SlotsOfId {
    /// The slots of `id`, `None` when it has none.
    pub fn get(&self, id: &Symbol) -> Option<&SmallVec<[SlotId; 4]>> {
        let list = match id.identifier_index() {
            Some(index) => self.by_identifier.get(index as usize)?,
            None => self.by_constant.get(id)?,
        };
        (!list.is_empty()).then_some(list)
    }

    pub fn get_mut(&mut self, id: &Symbol) -> Option<&mut SmallVec<[SlotId; 4]>> {
        match id.identifier_index() {
            Some(index) => self.by_identifier.get_mut(index as usize),
            None => self.by_constant.get_mut(id),
        }
    }

    pub fn push(&mut self, id: Symbol, slot: SlotId) {
        match id.identifier_index() {
            Some(index) => {
                let index = index as usize;
                if self.by_identifier.len() <= index {
                    self.by_identifier.resize_with(index + 1, SmallVec::new);
                }
                self.by_identifier[index].push(slot);
            }
            None => self.by_constant.entry(id).or_default().push(slot),
        }
    }

    /// Forgets the slots of `id`.
    pub fn remove(&mut self, id: &Symbol) {
        match id.identifier_index() {
            Some(index) => {
                if let Some(list) = self.by_identifier.get_mut(index as usize) {
                    *list = SmallVec::new();
                }
            }
            None => {
                self.by_constant.remove(id);
            }
        }
    }

    pub fn clear(&mut self) {
        self.by_identifier.clear();
        self.by_constant.clear();
    }
}

/// Where each new match waits for its firing: (goal level, persistent), by match id (the
/// matcher's ids are small and reused, so a list indexed by them stays as long as the most
/// matches there have been at once).
#[derive(Debug, Default)]
pub struct PendingIndex {
    entries: Vec<Option<(u32, bool)>>,
}

impl PendingIndex {
    pub fn insert(&mut self, match_id: u32, entry: (u32, bool)) {
        let index = match_id as usize;
        if self.entries.len() <= index {
            self.entries.resize(index + 1, None);
        }
        self.entries[index] = Some(entry);
    }

    pub fn remove(&mut self, match_id: &u32) -> Option<(u32, bool)> {
        self.entries.get_mut(*match_id as usize).and_then(Option::take)
    }

    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

/// The kinds of impasses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImpasseKind {
    Tie,
    Conflict,
    ConstraintFailure,
    NoChange,
}

impl ImpasseKind {
    pub fn name(self) -> &'static str {
        match self {
            ImpasseKind::Tie => "tie",
            ImpasseKind::Conflict => "conflict",
            ImpasseKind::ConstraintFailure => "constraint-failure",
            ImpasseKind::NoChange => "no-change",
        }
    }

    /// The impasse part of a chunk's name.
    pub fn chunk_label(self, attribute_is_state: bool) -> &'static str {
        match self {
            ImpasseKind::Tie => "Tie",
            ImpasseKind::Conflict => "Conflict",
            ImpasseKind::ConstraintFailure => "Failure",
            ImpasseKind::NoChange if attribute_is_state => "StateNoChange",
            ImpasseKind::NoChange => "OpNoChange",
        }
    }
}

/// Work waiting at one goal.
#[derive(Debug, Clone, Default)]
pub struct Pending {
    /// New matches to fire in elaboration (IE) waves, oldest first (fired newest first).
    pub i_assertions: Vec<MatchId>,
    /// New matches to fire in persistent (PE) waves.
    pub o_assertions: Vec<MatchId>,
    /// Instantiations whose matches went away, oldest first.
    pub retractions: Vec<InstId>,
}

impl Pending {
    pub fn has_i_activity(&self) -> bool {
        !self.i_assertions.is_empty() || !self.retractions.is_empty()
    }

    pub fn has_any(&self) -> bool {
        self.has_i_activity() || !self.o_assertions.is_empty()
    }
}

/// The identifiers hanging from every state: reward link, episodic and semantic memory links.
#[derive(Debug, Clone, Copy)]
pub struct StateLinks {
    pub reward_link: Symbol,
    pub epmem: Symbol,
    pub epmem_command: Symbol,
    pub epmem_result: Symbol,
    pub smem: Symbol,
    pub smem_command: Symbol,
    pub smem_result: Symbol,
}

/// What makes a substate: its impasse and the items it is about.
#[derive(Debug, Clone)]
pub struct Impasse {
    pub kind: ImpasseKind,
    /// `operator` or `state`.
    pub attribute_is_state: bool,
    pub items: Vec<(Symbol, WmeId)>,
    pub item_count: Option<WmeId>,
    pub non_numeric: Vec<(Symbol, WmeId)>,
    pub non_numeric_count: Option<WmeId>,
}

/// A state on the goal stack.
#[derive(Debug, Clone)]
pub struct Goal {
    pub id: Symbol,
    pub level: u32,
    pub operator_slot: SlotId,
    /// The selected operator and its WME.
    pub selected: Option<(Symbol, WmeId)>,
    /// The preference that won the selected operator its decision (backtracing follows it).
    pub selected_support: Option<PrefId>,
    /// The selected operator's relevant selection knowledge (substates only; see `osk`).
    pub selected_knowledge: Vec<super::osk::SelectionKnowledge>,
    /// `None` for the top state.
    pub impasse: Option<Impasse>,
    pub links: StateLinks,
    /// WMEs the architecture made for the state (removed with it).
    pub architecture_wmes: Vec<WmeId>,
    pub pending: Pending,
    /// The firing type a higher level interrupted, restored when work returns here.
    pub saved_firing_type: Option<crate::trace::FiringType>,
    /// Preferences made by instantiations that matched in this goal.
    pub preferences: Vec<PrefId>,
    /// The goal dependency set: superstate WMEs the substate's persistent results depend on.
    pub dependencies: Vec<WmeId>,
    /// The time tags of the goal's own WMEs that Soar also counts in the set (its
    /// architecture WMEs, which go only with the goal), kept for `trace --gds-wmes` alone.
    pub traced_own_dependencies: Vec<u64>,
    pub has_dependency_set: bool,
    /// The operator slot changed since it was last decided.
    pub context_changed: bool,
    /// Rules may be learned here from results of the states below (cleared when a state
    /// below learns, for `chunk --set bottom-only on`).
    pub allow_bottom_up: bool,
}

/// Why a WME is in working memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WmeOrigin {
    /// Made by the architecture (state links, impasse WMEs, the selected operator).
    Architecture,
    /// A slot's winning value, supported by a preference.
    Slot(SlotId, PrefId),
    /// An acceptable-preference WME of a context slot.
    Acceptable(SlotId),
    /// Made by the environment on the input link.
    Input,
    /// A semantic or episodic memory result in a substate, supported by an architectural
    /// instantiation whose conditions are the command it answers.
    Retrieval(InstId),
}

/// What the runtime knows about each live WME.
#[derive(Debug, Clone, Copy)]
pub struct WmeInfo {
    pub origin: WmeOrigin,
    /// The goal whose dependency set holds this WME.
    pub dependency_of: Option<u32>,
}

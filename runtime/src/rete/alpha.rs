//! Finding the alpha memories a WME belongs in.
//!
//! Alpha memories are grouped by their equality key (which of identifier, attribute and value
//! they fix, and to what). A WME looks up only the key shapes that some memory uses, so a WME
//! costs at most sixteen hash lookups however many rules there are. Within a group, memories
//! whose filters include a numeric threshold on the value (`> K`, `<= K`, ...) are kept in
//! ordered maps by threshold: a WME is added only to the memories whose threshold it passes,
//! not to one memory per rule. Every candidate that has filters still checks all of them. A key
//! with one memory and no threshold (the common case) keeps that memory in the hash map's
//! slot, so a WME reaches it with one lookup and no further reads.
//!
//! Each key is also a *class*: what Soar calls an alpha memory, which tests only the equality
//! key (Soar's other constant tests are tests of the join nodes). The matcher keeps, per
//! class, how many WMEs match the key and the list of nodes a WME of the class activates, in
//! Soar's order, whatever the filters of the key's memories (see the matcher's header).

use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::ops::Bound;

use rustc_hash::FxHashMap;
use tern_compiler::network::{AlphaFilter, AlphaKey, AlphaMemory, ConstantTest};
use tern_compiler::symbols::{Constant, Number, Symbol, compare_constants};
use tern_compiler::{AlphaMemId, ir::Field};
use tern_grammar::ast::Relation;

use crate::symbols::SymbolTable;
use crate::wm::Wme;

/// A number as an ordered-map key: integers and floats in one numeric order (NaN last).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NumberKey(pub Number);

impl PartialEq for NumberKey {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for NumberKey {}

impl PartialOrd for NumberKey {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for NumberKey {
    fn cmp(&self, other: &Self) -> Ordering {
        match self.0.compare(other.0) {
            Some(ordering) => ordering,
            None => {
                let self_nan = matches!(self.0, Number::Float(f) if f.is_nan());
                let other_nan = matches!(other.0, Number::Float(f) if f.is_nan());
                self_nan.cmp(&other_nan)
            }
        }
    }
}

/// Which ordered map a thresholded memory is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Threshold {
    /// `value > K`.
    Greater,
    GreaterOrEqual,
    Less,
    LessOrEqual,
}

/// The memories of one equality key that need more than one slot: several memories, or
/// memories with a threshold.
#[derive(Debug, Default)]
struct Group {
    /// The key's class.
    class: u32,
    /// Memories checked one by one, each with whether it has filters to check.
    linear: Vec<(AlphaMemId, bool)>,
    greater: BTreeMap<(NumberKey, u32), ()>,
    greater_or_equal: BTreeMap<(NumberKey, u32), ()>,
    less: BTreeMap<(NumberKey, u32), ()>,
    less_or_equal: BTreeMap<(NumberKey, u32), ()>,
}

impl Group {
    fn has_thresholds(&self) -> bool {
        !(self.greater.is_empty()
            && self.greater_or_equal.is_empty()
            && self.less.is_empty()
            && self.less_or_equal.is_empty())
    }

    fn is_empty(&self) -> bool {
        self.linear.is_empty() && !self.has_thresholds()
    }

    fn map(&mut self, threshold: Threshold) -> &mut BTreeMap<(NumberKey, u32), ()> {
        match threshold {
            Threshold::Greater => &mut self.greater,
            Threshold::GreaterOrEqual => &mut self.greater_or_equal,
            Threshold::Less => &mut self.less,
            Threshold::LessOrEqual => &mut self.less_or_equal,
        }
    }
}

/// What an equality key leads to. Most keys have one memory without a threshold, which is
/// kept in the hash map's own slot, so that dispatching a WME to it reads no other memory.
#[derive(Debug, Clone, Copy)]
pub(crate) enum KeyEntry {
    /// The key's only memory, whether it has filters to check, and the key's class.
    One(AlphaMemId, bool, u32),
    /// An index into the groups.
    Group(u32),
}

/// Where a registered memory sits, so it can be taken out again.
#[derive(Debug, Clone, Copy)]
enum Placement {
    Linear,
    Threshold(Threshold, NumberKey),
}

/// The alpha network's dispatch index.
#[derive(Debug, Default)]
pub(crate) struct AlphaDispatch {
    /// How many memories use each (shape, acceptable) combination; index `shape * 2 + acc`.
    shape_counts: [u32; 16],
    /// For WMEs without and with `acceptable`, the shapes whose count is not zero, a bit each.
    shape_masks: [u8; 2],
    keys: KeyTable,
    groups: Vec<Group>,
    free_groups: Vec<u32>,
    placements: FxHashMap<AlphaMemId, Placement>,
    /// How many class numbers were given out; freed ones are reused.
    classes: u32,
    free_classes: Vec<u32>,
}

/// A candidate memory for a WME, with whether its filters must still be checked.
pub(crate) type Candidate = (AlphaMemId, bool);

/// What registering a memory did to its key's class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Registered {
    pub class: u32,
    /// The key had no memory before: the class is new.
    pub new_class: bool,
}

impl AlphaDispatch {
    pub(crate) fn register(
        &mut self,
        id: AlphaMemId,
        memory: &AlphaMemory,
        symbols: &SymbolTable,
    ) -> Registered {
        let filtered = !memory.filters.is_empty();
        let threshold = threshold_of(memory, symbols);
        let placement = match threshold {
            Some((threshold, key)) => Placement::Threshold(threshold, key),
            None => Placement::Linear,
        };
        self.placements.insert(id, placement);
        self.count_shape(&memory.key, 1);
        let existing = self.keys.get(&memory.key);
        let registered = match existing {
            Some(KeyEntry::One(_, _, class)) => Registered { class, new_class: false },
            Some(KeyEntry::Group(group)) => {
                Registered { class: self.groups[group as usize].class, new_class: false }
            }
            None => Registered { class: self.new_class(), new_class: true },
        };
        if threshold.is_none() && existing.is_none() {
            self.keys.insert(memory.key, KeyEntry::One(id, filtered, registered.class));
            return registered;
        }
        let group = self.group_of(memory.key, registered.class);
        let group = &mut self.groups[group as usize];
        match threshold {
            Some((threshold, key)) => {
                group.map(threshold).insert((key, id.0), ());
            }
            None => group.linear.push((id, filtered)),
        }
        registered
    }

    fn new_class(&mut self) -> u32 {
        self.free_classes.pop().unwrap_or_else(|| {
            self.classes += 1;
            self.classes - 1
        })
    }

    /// The group of a key, made from its single memory (or from nothing) if need be.
    fn group_of(&mut self, key: AlphaKey, class: u32) -> u32 {
        let single = match self.keys.get(&key).as_ref() {
            Some(KeyEntry::Group(group)) => return *group,
            Some(KeyEntry::One(id, filtered, _)) => Some((*id, *filtered)),
            None => None,
        };
        let group = match self.free_groups.pop() {
            Some(group) => group,
            None => {
                self.groups.push(Group::default());
                u32::try_from(self.groups.len() - 1).expect("too many alpha groups")
            }
        };
        self.groups[group as usize].class = class;
        self.groups[group as usize].linear.extend(single);
        self.keys.insert(key, KeyEntry::Group(group));
        group
    }

    /// Takes a memory out; returns its class when it was the key's last memory (the class is
    /// free from then on).
    pub(crate) fn unregister(&mut self, id: AlphaMemId, memory: &AlphaMemory) -> Option<u32> {
        let placement = self.placements.remove(&id)?;
        self.count_shape(&memory.key, -1);
        let group = match self.keys.get(&memory.key).as_ref() {
            Some(KeyEntry::One(_, _, class)) => {
                self.keys.remove(&memory.key);
                self.free_classes.push(*class);
                return Some(*class);
            }
            Some(KeyEntry::Group(group)) => *group,
            None => return None,
        };
        let entry = &mut self.groups[group as usize];
        match placement {
            Placement::Linear => {
                if let Some(position) = entry.linear.iter().position(|&(m, _)| m == id) {
                    entry.linear.swap_remove(position);
                }
            }
            Placement::Threshold(threshold, key) => {
                entry.map(threshold).remove(&(key, id.0));
            }
        }
        let class = entry.class;
        if entry.is_empty() {
            self.keys.remove(&memory.key);
            self.free_groups.push(group);
            self.free_classes.push(class);
            return Some(class);
        }
        if entry.linear.len() == 1 && !entry.has_thresholds() {
            // Back to the fast path.
            let (single, filtered) = entry.linear[0];
            entry.linear.clear();
            self.keys.insert(memory.key, KeyEntry::One(single, filtered, class));
            self.free_groups.push(group);
        }
        None
    }

    /// The shapes (the fields a key fixes: id = 1, attr = 2, value = 4) some memory of WMEs
    /// with this `acceptable` uses, one bit each: bit `shape` is set. Soar visits a WME's alpha
    /// memories by shape in increasing order: none fixed first, then identifier, attribute,
    /// both, value, ...
    #[inline]
    pub(crate) fn shapes_in_use(&self, acceptable: bool) -> u8 {
        self.shape_masks[usize::from(acceptable)]
    }

    fn count_shape(&mut self, key: &AlphaKey, delta: i32) {
        let slot = shape_slot(key);
        self.shape_counts[slot] = self.shape_counts[slot].wrapping_add_signed(delta);
        let bit = 1u8 << key.shape();
        let mask = &mut self.shape_masks[usize::from(key.acceptable)];
        if self.shape_counts[slot] > 0 { *mask |= bit } else { *mask &= !bit }
    }

    /// The entry of the key of one shape that a WME matches, if a memory has that key.
    #[inline]
    pub(crate) fn key_entry(&self, wme: &Wme, shape: u8) -> Option<KeyEntry> {
        let key = AlphaKey {
            id: (shape & 1 != 0).then_some(wme.id),
            attr: (shape & 2 != 0).then_some(wme.attr),
            value: (shape & 4 != 0).then_some(wme.value),
            acceptable: wme.acceptable,
        };
        self.keys.get(&key)
    }

    /// The memories whose equality key matches the WME and whose threshold (if any) it
    /// passes, each with whether the caller must check its filters.
    #[cfg(test)]
    pub(crate) fn candidates(&self, wme: &Wme, symbols: &SymbolTable, into: &mut Vec<Candidate>) {
        for shape in 0..8u8 {
            if self.shapes_in_use(wme.acceptable) & (1 << shape) == 0 {
                continue;
            }
            match self.key_entry(wme, shape) {
                None => {}
                Some(KeyEntry::One(id, filtered, _)) => into.push((id, filtered)),
                Some(KeyEntry::Group(group)) => {
                    self.group_candidates(group, wme, symbols, into);
                }
            }
        }
    }

    /// The memories of a key's group that a WME may go to (all but those whose threshold it
    /// fails), appended to `into`; returns the key's class.
    pub(crate) fn group_candidates(
        &self,
        group: u32,
        wme: &Wme,
        symbols: &SymbolTable,
        into: &mut Vec<Candidate>,
    ) -> u32 {
        let group = &self.groups[group as usize];
        into.extend(group.linear.iter().copied());
        if group.has_thresholds() {
            self.passed_thresholds(group, wme, symbols, into);
        }
        group.class
    }

    fn passed_thresholds(
        &self,
        group: &Group,
        wme: &Wme,
        symbols: &SymbolTable,
        into: &mut Vec<Candidate>,
    ) {
        let Some(v) = symbols.number(wme.value).map(NumberKey) else { return };
        // Thresholded memories have their threshold among their filters, and may have more:
        // the caller checks them all.
        let found = |((_, id), _): (&(NumberKey, u32), &())| (AlphaMemId(*id), true);
        if !group.greater.is_empty() {
            let below = (Bound::Unbounded, Bound::Excluded((v, 0)));
            into.extend(group.greater.range(below).map(found));
        }
        if !group.greater_or_equal.is_empty() {
            let up_to = (Bound::Unbounded, Bound::Included((v, u32::MAX)));
            into.extend(group.greater_or_equal.range(up_to).map(found));
        }
        if !group.less.is_empty() {
            let above = (Bound::Excluded((v, u32::MAX)), Bound::Unbounded);
            into.extend(group.less.range(above).map(found));
        }
        if !group.less_or_equal.is_empty() {
            let from = (Bound::Included((v, 0)), Bound::Unbounded);
            into.extend(group.less_or_equal.range(from).map(found));
        }
    }
}

/// The equality keys of alpha memories: an open-addressing table with linear probing, one
/// cache line holding two slots, so that finding a key that has no other memory takes one
/// cache miss where a general hash map takes two (its control bytes and its bucket). With a
/// hundred thousand rules that each test their own constant, this is the one random memory
/// access of the alpha network per WME.
#[derive(Debug, Default)]
struct KeyTable {
    slots: Vec<KeySlot>,
    len: usize,
}

#[derive(Debug, Clone, Copy)]
#[repr(align(32))]
struct KeySlot {
    /// The packed key, or [`EMPTY_KEY`].
    key: u128,
    entry: KeyEntry,
}

/// No packed key sets all 128 bits (the top 28 are never set).
const EMPTY_KEY: u128 = u128::MAX;

const EMPTY_SLOT: KeySlot = KeySlot { key: EMPTY_KEY, entry: KeyEntry::Group(u32::MAX) };

impl KeyTable {
    /// The key as 100 bits: three symbols, which of them are present, and `acceptable`.
    fn pack(key: &AlphaKey) -> u128 {
        let field = |symbol: Option<Symbol>| u128::from(symbol.map_or(0, Symbol::bits));
        field(key.id)
            | field(key.attr) << 32
            | field(key.value) << 64
            | u128::from(key.id.is_some()) << 96
            | u128::from(key.attr.is_some()) << 97
            | u128::from(key.value.is_some()) << 98
            | u128::from(key.acceptable) << 99
    }

    /// The first slot to probe for a packed key.
    fn home(&self, packed: u128) -> usize {
        let folded = (packed as u64) ^ ((packed >> 64) as u64).rotate_left(29);
        let mixed = folded.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        (mixed >> 32) as usize & (self.slots.len() - 1)
    }

    /// The slot holding a packed key, or the empty slot where it would go.
    fn find(&self, packed: u128) -> usize {
        let mask = self.slots.len() - 1;
        let mut index = self.home(packed);
        loop {
            let key = self.slots[index].key;
            if key == packed || key == EMPTY_KEY {
                return index;
            }
            index = (index + 1) & mask;
        }
    }

    fn get(&self, key: &AlphaKey) -> Option<KeyEntry> {
        if self.slots.is_empty() {
            return None;
        }
        let slot = self.slots[self.find(Self::pack(key))];
        (slot.key != EMPTY_KEY).then_some(slot.entry)
    }

    fn insert(&mut self, key: AlphaKey, entry: KeyEntry) {
        // At most half full, so probes stay short and an empty slot always ends them.
        if (self.len + 1) * 2 > self.slots.len() {
            self.grow();
        }
        let packed = Self::pack(&key);
        let index = self.find(packed);
        if self.slots[index].key == EMPTY_KEY {
            self.len += 1;
        }
        self.slots[index] = KeySlot { key: packed, entry };
    }

    fn grow(&mut self) {
        let capacity = (self.slots.len() * 2).max(16);
        let old = std::mem::replace(&mut self.slots, vec![EMPTY_SLOT; capacity]);
        for slot in old {
            if slot.key != EMPTY_KEY {
                let index = self.find(slot.key);
                self.slots[index] = slot;
            }
        }
    }

    fn remove(&mut self, key: &AlphaKey) {
        if self.slots.is_empty() {
            return;
        }
        let mask = self.slots.len() - 1;
        let mut hole = self.find(Self::pack(key));
        if self.slots[hole].key == EMPTY_KEY {
            return;
        }
        self.len -= 1;
        // Backward-shift deletion: move later slots of the same probe run into the hole,
        // so no tombstones are needed.
        let mut next = (hole + 1) & mask;
        loop {
            let slot = self.slots[next];
            if slot.key == EMPTY_KEY {
                break;
            }
            let home = self.home(slot.key);
            // The slot may fill the hole when its home is not in (hole, next].
            let distance_to_next = next.wrapping_sub(home) & mask;
            let distance_to_hole = hole.wrapping_sub(home) & mask;
            if distance_to_hole < distance_to_next {
                self.slots[hole] = slot;
                hole = next;
            }
            next = (next + 1) & mask;
        }
        self.slots[hole] = EMPTY_SLOT;
    }
}

fn shape_slot(key: &AlphaKey) -> usize {
    usize::from(key.shape()) * 2 + usize::from(key.acceptable)
}

/// The first numeric threshold on the value field among a memory's filters.
fn threshold_of(memory: &AlphaMemory, symbols: &SymbolTable) -> Option<(Threshold, NumberKey)> {
    memory.filters.iter().find_map(|filter| {
        if filter.field != Field::Value {
            return None;
        }
        let ConstantTest::Relation(relation, constant) = &filter.test else { return None };
        let threshold = match relation {
            Relation::Greater => Threshold::Greater,
            Relation::GreaterOrEqual => Threshold::GreaterOrEqual,
            Relation::Less => Threshold::Less,
            Relation::LessOrEqual => Threshold::LessOrEqual,
            _ => return None,
        };
        let number = symbols.number(*constant)?;
        if matches!(number, Number::Float(f) if f.is_nan()) {
            return None;
        }
        Some((threshold, NumberKey(number)))
    })
}

/// Whether a WME passes every filter of a memory.
pub(crate) fn passes_filters(filters: &[AlphaFilter], wme: &Wme, symbols: &SymbolTable) -> bool {
    filters.iter().all(|filter| {
        let value = wme.field(filter.field);
        match &filter.test {
            ConstantTest::Relation(relation, constant) => {
                relation_holds(*relation, value, *constant, symbols)
            }
            ConstantTest::Disjunction(choices) => choices.contains(&value),
            ConstantTest::Goal => symbols.identifiers.is_goal(value),
            ConstantTest::Impasse => symbols.identifiers.is_impasse(value),
            ConstantTest::IsLti => symbols.identifiers.lti(value).is_some(),
            ConstantTest::IsNotLti => symbols.identifiers.lti(value).is_none(),
        }
    })
}

/// Soar's relational tests between two symbols: equality is identity; order compares numbers
/// numerically and symbolic constants by their text, and fails for anything else; `<=>` asks
/// for the same type; `@` and `!@` compare the long-term identifiers identifiers are linked to.
pub(crate) fn relation_holds(
    relation: Relation,
    a: Symbol,
    b: Symbol,
    symbols: &SymbolTable,
) -> bool {
    match relation {
        Relation::Equal => a == b,
        Relation::NotEqual => a != b,
        Relation::Less | Relation::Greater | Relation::LessOrEqual | Relation::GreaterOrEqual => {
            let (Some(x), Some(y)) = (symbols.constant(a), symbols.constant(b)) else {
                return false;
            };
            let Some(ordering) = compare_constants(x, y) else { return false };
            match relation {
                Relation::Less => ordering == Ordering::Less,
                Relation::Greater => ordering == Ordering::Greater,
                Relation::LessOrEqual => ordering != Ordering::Greater,
                _ => ordering != Ordering::Less,
            }
        }
        Relation::SameType => symbol_type(a, symbols) == symbol_type(b, symbols),
        Relation::SameLti => {
            let lti = |s| symbols.identifiers.lti(s);
            lti(a).is_some() && lti(a) == lti(b)
        }
        Relation::NotSameLti => {
            let lti = |s| symbols.identifiers.lti(s);
            !(lti(a).is_some() && lti(a) == lti(b))
        }
    }
}

fn symbol_type(symbol: Symbol, symbols: &SymbolTable) -> u8 {
    match symbols.constant(symbol) {
        None => 0,
        Some(Constant::Str(_)) => 1,
        Some(Constant::Int(_)) => 2,
        Some(Constant::Float(_)) => 3,
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    /// Many keys that collide in their home slots, added and removed in a scrambled order:
    /// the table always agrees with a hash map, so backward-shift deletion keeps every probe
    /// run intact.
    #[test]
    fn key_table_agrees_with_a_hash_map() {
        let mut table = KeyTable::default();
        let mut reference: HashMap<u128, u32> = HashMap::new();
        let key_of = |n: u32| AlphaKey {
            id: n.is_multiple_of(3).then(|| Symbol::identifier(n % 7)),
            attr: Some(Symbol::identifier(n % 11)),
            value: n.is_multiple_of(2).then(|| Symbol::identifier(n)),
            acceptable: n.is_multiple_of(5),
        };
        let mut state = 12_345u32;
        for step in 0..20_000u32 {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let n = (state >> 8) % 700;
            let key = key_of(n);
            if state.is_multiple_of(3) {
                table.remove(&key);
                reference.remove(&KeyTable::pack(&key));
            } else {
                table.insert(key, KeyEntry::Group(step));
                reference.insert(KeyTable::pack(&key), step);
            }
            if step % 97 == 0 {
                for m in 0..700 {
                    let key = key_of(m);
                    let found = match table.get(&key) {
                        Some(KeyEntry::Group(value)) => Some(value),
                        Some(KeyEntry::One(..)) => panic!("only groups were inserted"),
                        None => None,
                    };
                    assert_eq!(found, reference.get(&KeyTable::pack(&key)).copied(), "key {m}");
                }
                assert_eq!(table.len, reference.len());
            }
        }
    }
}

//! Working memory: the WMEs, their time tags, and the indexes the rest of the runtime needs
//! (the WMEs of an identifier, the WMEs with an attribute, the WMEs whose value is an
//! identifier: its parents).
//!
//! WMEs live in a slab; a [`WmeId`] is reused after its WME is removed, so whoever keeps a
//! WME past its removal (instantiations, for backtracing) keeps a copy of its fields and its
//! time tag, which is never reused.

use tern_compiler::ir::Field;
use tern_compiler::symbols::Symbol;

/// A WME slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WmeId(pub u32);

impl WmeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A working memory element: `(id ^attr value)`, or `(id ^operator value +)` when it is an
/// acceptable preference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wme {
    pub id: Symbol,
    pub attr: Symbol,
    pub value: Symbol,
    pub acceptable: bool,
    pub timetag: u64,
}

impl Wme {
    pub fn field(&self, field: Field) -> Symbol {
        match field {
            Field::Id => self.id,
            Field::Attr => self.attr,
            Field::Value => self.value,
        }
    }
}

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Slot {
    wme: Option<Wme>,
    next_of_id: u32,
    prev_of_id: u32,
    next_of_attr: u32,
    prev_of_attr: u32,
    /// Only for WMEs whose value is an identifier.
    next_of_value: u32,
    prev_of_value: u32,
}

/// Which of a slot's index lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum List {
    Id,
    Attr,
    Value,
}

impl Slot {
    #[inline(always)]
    fn links(&mut self, list: List) -> (&mut u32, &mut u32) {
        match list {
            List::Id => (&mut self.next_of_id, &mut self.prev_of_id),
            List::Attr => (&mut self.next_of_attr, &mut self.prev_of_attr),
            List::Value => (&mut self.next_of_value, &mut self.prev_of_value),
        }
    }

    fn next(&self, list: List) -> u32 {
        match list {
            List::Id => self.next_of_id,
            List::Attr => self.next_of_attr,
            List::Value => self.next_of_value,
        }
    }
}

/// The heads of one index's lists, by key. Identifiers and constants both have dense
/// indexes (into the identifier and the constant table), so a key's head is found by index,
/// with no hashing: the two vectors grow to the highest index used as a key.
#[derive(Debug, Default)]
struct Heads {
    by_identifier: Vec<u32>,
    by_constant: Vec<u32>,
}

impl Heads {
    fn get(&self, key: Symbol) -> u32 {
        let (list, index) = match key.identifier_index() {
            Some(index) => (&self.by_identifier, index as usize),
            None => (&self.by_constant, key.bits() as usize),
        };
        list.get(index).copied().unwrap_or(NONE)
    }

    /// Makes `head` the head of `key`'s list (`NONE`: the list is empty) and returns the old.
    #[inline(always)]
    fn replace(&mut self, key: Symbol, head: u32) -> u32 {
        let (list, index) = match key.identifier_index() {
            Some(index) => (&mut self.by_identifier, index as usize),
            None => (&mut self.by_constant, key.bits() as usize),
        };
        if list.len() <= index {
            if head == NONE {
                return NONE;
            }
            list.resize(index + 1, NONE);
        }
        std::mem::replace(&mut list[index], head)
    }
}

/// The WMEs and their indexes.
#[derive(Debug, Default)]
pub struct WorkingMemory {
    slots: Vec<Slot>,
    free: Vec<WmeId>,
    by_id: Heads,
    by_attr: Heads,
    by_value: Heads,
    next_timetag: u64,
    len: usize,
}

impl WorkingMemory {
    pub fn new() -> WorkingMemory {
        WorkingMemory { next_timetag: 1, ..WorkingMemory::default() }
    }

    /// Adds a WME with the next time tag.
    pub fn add(&mut self, id: Symbol, attr: Symbol, value: Symbol, acceptable: bool) -> WmeId {
        let timetag = self.next_timetag;
        self.next_timetag += 1;
        let wme = Wme { id, attr, value, acceptable, timetag };
        let slot = Slot {
            wme: Some(wme),
            next_of_id: NONE,
            prev_of_id: NONE,
            next_of_attr: NONE,
            prev_of_attr: NONE,
            next_of_value: NONE,
            prev_of_value: NONE,
        };
        let wme_id = match self.free.pop() {
            Some(wme_id) => {
                self.slots[wme_id.index()] = slot;
                wme_id
            }
            None => {
                let wme_id = WmeId(u32::try_from(self.slots.len()).expect("too many WMEs"));
                self.slots.push(slot);
                wme_id
            }
        };
        self.push_front(List::Id, id, wme_id.0);
        self.push_front(List::Attr, attr, wme_id.0);
        if value.is_identifier() {
            self.push_front(List::Value, value, wme_id.0);
        }
        self.len += 1;
        wme_id
    }

    #[inline(always)]
    fn heads(&mut self, list: List) -> &mut Heads {
        match list {
            List::Id => &mut self.by_id,
            List::Attr => &mut self.by_attr,
            List::Value => &mut self.by_value,
        }
    }

    /// Puts a slot at the front of the list of `key`.
    #[inline(always)]
    fn push_front(&mut self, list: List, key: Symbol, slot: u32) {
        let head = self.heads(list).replace(key, slot);
        *self.slots[slot as usize].links(list).0 = head;
        if head != NONE {
            *self.slots[head as usize].links(list).1 = slot;
        }
    }

    /// Takes a slot out of the list of `key`.
    #[inline(always)]
    fn unlink(&mut self, list: List, key: Symbol, slot: u32) {
        let (next, prev) = {
            let (next, prev) = self.slots[slot as usize].links(list);
            (*next, *prev)
        };
        if prev == NONE {
            self.heads(list).replace(key, next);
        } else {
            *self.slots[prev as usize].links(list).0 = next;
        }
        if next != NONE {
            *self.slots[next as usize].links(list).1 = prev;
        }
    }

    /// Removes a WME; its slot may be reused by the next addition.
    pub fn remove(&mut self, wme_id: WmeId) -> Wme {
        let wme = self.slots[wme_id.index()].wme.take().expect("a WME was removed twice");
        self.unlink(List::Id, wme.id, wme_id.0);
        self.unlink(List::Attr, wme.attr, wme_id.0);
        if wme.value.is_identifier() {
            self.unlink(List::Value, wme.value, wme_id.0);
        }
        self.free.push(wme_id);
        self.len -= 1;
        wme
    }

    pub fn get(&self, wme_id: WmeId) -> Option<&Wme> {
        self.slots.get(wme_id.index()).and_then(|slot| slot.wme.as_ref())
    }

    /// The WME in a slot that is known to be live.
    pub fn wme(&self, wme_id: WmeId) -> &Wme {
        self.slots[wme_id.index()].wme.as_ref().expect("a removed WME was used")
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// One more than the highest slot in use: the size of per-WME arrays.
    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    /// The next time tag to be given out.
    pub fn next_timetag(&self) -> u64 {
        self.next_timetag
    }

    /// Every live WME, by slot.
    pub fn iter(&self) -> impl Iterator<Item = (WmeId, &Wme)> {
        self.slots
            .iter()
            .enumerate()
            .filter_map(|(index, slot)| Some((WmeId(index as u32), slot.wme.as_ref()?)))
    }

    /// The WMEs whose identifier is `id`, newest first.
    pub fn of_id(&self, id: Symbol) -> ListIter<'_> {
        ListIter { memory: self, next: self.by_id.get(id), list: List::Id }
    }

    /// The WMEs whose attribute is `attr`, newest first.
    pub fn with_attr(&self, attr: Symbol) -> ListIter<'_> {
        ListIter { memory: self, next: self.by_attr.get(attr), list: List::Attr }
    }

    /// The WMEs whose value is the identifier `id` (its parents' links to it), newest first.
    pub fn with_value(&self, id: Symbol) -> ListIter<'_> {
        ListIter { memory: self, next: self.by_value.get(id), list: List::Value }
    }

    /// Forgets everything and restarts the time tags.
    pub fn clear(&mut self) {
        *self = WorkingMemory::new();
    }
}

/// Walks one of the index lists.
#[derive(Debug)]
pub struct ListIter<'a> {
    memory: &'a WorkingMemory,
    next: u32,
    list: List,
}

impl Iterator for ListIter<'_> {
    type Item = WmeId;

    fn next(&mut self) -> Option<WmeId> {
        if self.next == NONE {
            return None;
        }
        let current = self.next;
        let slot = &self.memory.slots[current as usize];
        self.next = slot.next(self.list);
        Some(WmeId(current))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tern_compiler::symbols::ConstantTable;

    #[test]
    fn indexes_follow_additions_and_removals() {
        let mut constants = ConstantTable::new();
        let (a, b, x) = (constants.symbol("a"), constants.symbol("b"), constants.symbol("x"));
        let s1 = Symbol::identifier(0);
        let s2 = Symbol::identifier(1);
        let mut memory = WorkingMemory::new();
        let w1 = memory.add(s1, a, x, false);
        let w2 = memory.add(s1, b, x, false);
        let w3 = memory.add(s2, a, x, false);
        assert_eq!(memory.of_id(s1).collect::<Vec<_>>(), vec![w2, w1]);
        assert_eq!(memory.with_attr(a).collect::<Vec<_>>(), vec![w3, w1]);
        memory.remove(w1);
        assert_eq!(memory.of_id(s1).collect::<Vec<_>>(), vec![w2]);
        assert_eq!(memory.with_attr(a).collect::<Vec<_>>(), vec![w3]);
        let w4 = memory.add(s2, b, x, true);
        assert_eq!(w4, w1, "the freed slot is reused");
        assert_eq!(memory.wme(w4).timetag, 4, "time tags are never reused");
        assert_eq!(memory.of_id(s2).collect::<Vec<_>>(), vec![w4, w3]);
        assert_eq!(memory.len(), 3);
        // Parents: the WMEs whose value is an identifier.
        let w5 = memory.add(s1, a, s2, false);
        let w6 = memory.add(s2, b, s2, false);
        assert_eq!(memory.with_value(s2).collect::<Vec<_>>(), vec![w6, w5]);
        memory.remove(w5);
        assert_eq!(memory.with_value(s2).collect::<Vec<_>>(), vec![w6]);
        assert_eq!(memory.with_value(s1).count(), 0);
    }
}

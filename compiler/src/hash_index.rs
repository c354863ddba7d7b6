//! A compact hash index over values stored elsewhere, for the compiler's sharing and
//! interning tables.

use hashbrown::HashTable;

/// A hash index over things stored elsewhere (nodes, alpha memories, productions): each entry
/// is 32 bits of a content hash and an id, 8 bytes, and the caller checks which of the ids with
/// a matching hash is equal. It stores no copy of what it indexes, and a table of 100,000
/// entries stays under a megabyte, so lookups in a large network stay in cache.
#[derive(Debug)]
pub(crate) struct HashIndex<Id: Copy + PartialEq + Into<u32> + From<u32>> {
    entries: HashTable<u64>,
    id: std::marker::PhantomData<Id>,
}

impl<Id: Copy + PartialEq + Into<u32> + From<u32>> Default for HashIndex<Id> {
    fn default() -> Self {
        HashIndex { entries: HashTable::new(), id: std::marker::PhantomData }
    }
}

/// An entry: the high 32 bits of the content hash above the id.
fn index_entry(hash: u64, id: u32) -> u64 {
    (hash & 0xffff_ffff_0000_0000) | u64::from(id)
}

/// The hash the table files an entry under, from the entry alone (so the table can grow
/// without reading what it indexes): the stored 32 bits, in both halves, so that the table's
/// bucket (low bits) and tag (high bits) both come from them.
fn entry_hash(entry: u64) -> u64 {
    let high = entry >> 32;
    (high << 32) | high
}

impl<Id: Copy + PartialEq + Into<u32> + From<u32>> HashIndex<Id> {
    pub(crate) fn find(&self, hash: u64, mut is_equal: impl FnMut(Id) -> bool) -> Option<Id> {
        let key = hash & 0xffff_ffff_0000_0000;
        let mut found = None;
        // Several entries may share the 32 bits; `find` stops at the first that is equal.
        self.entries.find(entry_hash(key), |&entry| {
            if entry & 0xffff_ffff_0000_0000 != key {
                return false;
            }
            let id = Id::from(entry as u32);
            let equal = is_equal(id);
            if equal {
                found = Some(id);
            }
            equal
        });
        found
    }

    pub(crate) fn insert(&mut self, hash: u64, id: Id) {
        let entry = index_entry(hash, id.into());
        self.entries.insert_unique(entry_hash(entry), entry, |&entry| entry_hash(entry));
    }

    pub(crate) fn remove(&mut self, hash: u64, id: Id) {
        let entry = index_entry(hash, id.into());
        if let Ok(occupied) = self.entries.find_entry(entry_hash(entry), |&other| other == entry) {
            occupied.remove();
        }
    }
}

//! A compact hash index over values stored elsewhere, for the compiler's sharing and
//! interning tables.

use hashbrown::HashTable;

/// A hash index over things stored elsewhere (nodes, alpha memories, productions): each entry
/// is 32 bits of a content hash and an id, 8 bytes, and the caller checks which of the ids with
/// a matching hash is equal. It stores no copy of what it indexes, and a table of 100,000
/// entries takes about a megabyte, so lookups in a large network mostly stay in cache.
#[derive(Debug)]
pub(crate) struct HashIndex<Id: Copy + Into<u32> + From<u32>> {
    entries: HashTable<u64>,
    id: std::marker::PhantomData<Id>,
}

impl<Id: Copy + Into<u32> + From<u32>> Default for HashIndex<Id> {
    fn default() -> Self {
        HashIndex { entries: HashTable::new(), id: std::marker::PhantomData }
    }
}

/// The part of an entry that comes from the hash: its high 32 bits.
const HASH_BITS: u64 = 0xffff_ffff_0000_0000;

/// The 32 bits of a content hash an entry keeps, in the entry's high half. They are the top of
/// a multiplication of the whole hash, so they depend on all of its bits: `FxHasher` leaves
/// inputs that differ only in their high bits (the floats `1.0`, `2.0`, ...) differing in few
/// bits of its output, and keeping any 32 of them as they are would file such keys together.
fn hash_key(hash: u64) -> u64 {
    hash.wrapping_mul(0x9e37_79b9_7f4a_7c15) & HASH_BITS
}

/// An entry: the kept bits of the content hash above the id.
fn index_entry(hash: u64, id: u32) -> u64 {
    hash_key(hash) | u64::from(id)
}

/// The id an entry holds.
fn entry_id<Id: From<u32>>(entry: u64) -> Id {
    Id::from((entry & !HASH_BITS) as u32)
}

/// The hash the table files an entry under, from the entry alone (so the table can grow
/// without reading what it indexes): the stored 32 bits, in both halves, so that the table's
/// bucket (low bits) and tag (high bits) both come from them.
fn entry_hash(entry: u64) -> u64 {
    let high = entry >> 32;
    (high << 32) | high
}

impl<Id: Copy + Into<u32> + From<u32>> HashIndex<Id> {
    /// The first id filed under `hash` whose contents `is_equal`: several may share the 32
    /// bits kept, so each candidate is checked.
    pub(crate) fn find(&self, hash: u64, mut is_equal: impl FnMut(Id) -> bool) -> Option<Id> {
        let key = hash_key(hash);
        self.entries
            .find(entry_hash(key), |&entry| entry & HASH_BITS == key && is_equal(entry_id(entry)))
            .map(|&entry| entry_id(entry))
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

#[cfg(test)]
mod tests {
    use super::HashIndex;

    #[test]
    fn ids_with_the_same_hash_are_told_apart_by_their_contents() {
        let contents = ["alpha", "beta", "gamma"];
        let mut index: HashIndex<u32> = HashIndex::default();
        // The same hash for all three.
        let hash = 0xdead_beef_0000_0000;
        for id in 0..3 {
            index.insert(hash, id);
        }
        let find = |index: &HashIndex<u32>, text: &str| {
            index.find(hash, |id| contents[id as usize] == text)
        };
        assert_eq!(find(&index, "beta"), Some(1));
        assert_eq!(find(&index, "gamma"), Some(2));
        assert_eq!(find(&index, "delta"), None);
        index.remove(hash, 1);
        assert_eq!(find(&index, "beta"), None);
        assert_eq!(find(&index, "alpha"), Some(0));
        assert_eq!(find(&index, "gamma"), Some(2));
        // Another hash finds nothing, even when the contents would match.
        assert_eq!(index.find(0x1234_5678_0000_0000, |id| contents[id as usize] == "alpha"), None);
    }

    #[test]
    fn fx_hashes_of_whole_floats_are_kept_apart() {
        use std::hash::{Hash, Hasher};
        // The bits of 1.0, 2.0, ... differ only high up, and so do FxHasher's outputs for
        // them in all but their low bits.
        let kept: std::collections::HashSet<u64> = (0..1_000u32)
            .map(|n| {
                let mut hasher = rustc_hash::FxHasher::default();
                f64::from(n).to_bits().hash(&mut hasher);
                super::hash_key(hasher.finish())
            })
            .collect();
        assert!(kept.len() > 990, "only {} of 1,000 kept hashes differ", kept.len());
    }

    #[test]
    fn an_index_grows_past_many_entries_and_keeps_finding_them() {
        let mut index: HashIndex<u32> = HashIndex::default();
        let hash_of = |id: u32| u64::from(id).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        for id in 0..50_000 {
            index.insert(hash_of(id), id);
        }
        for id in (0..50_000).step_by(7) {
            assert_eq!(index.find(hash_of(id), |other| other == id), Some(id));
        }
        for id in (0..50_000).step_by(2) {
            index.remove(hash_of(id), id);
        }
        assert_eq!(index.find(hash_of(10), |other| other == 10), None);
        assert_eq!(index.find(hash_of(11), |other| other == 11), Some(11));
    }
}

//! Symbols: interned constants and the handles the matcher compares.
//!
//! A [`Symbol`] is 32 bits. Constants (symbolic strings, integers, floats) are interned in a
//! [`ConstantTable`], so two equal constants are the same handle and the alpha network can
//! hash them. Identifiers are created by the runtime as it runs; they share the handle type
//! (one bit tells them apart) but their data lives in the runtime's identifier table.
//!
//! The table lives here, below the runtime, because the network's alpha tests are keyed by
//! interned constants: compiling a rule interns its constants, and the runtime interns the
//! constants its rules and RHS functions make in the same table.
//!
//! Equality is type-strict, as in Soar: the integer `3` and the float `3.0` are different
//! symbols. Relational tests compare numbers numerically across the two types
//! ([`compare_constants`]).

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

use rustc_hash::FxHasher;
use serde::Serialize;

use crate::hash_index::HashIndex;

/// A symbol handle: a constant in a [`ConstantTable`] or an identifier of the runtime.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Symbol(u32);

const IDENTIFIER_BIT: u32 = 1 << 31;

impl Symbol {
    /// The handle of the `index`-th identifier of the runtime's identifier table.
    pub fn identifier(index: u32) -> Symbol {
        assert!(index < IDENTIFIER_BIT, "identifier index {index} is out of range");
        Symbol(index | IDENTIFIER_BIT)
    }

    pub fn is_identifier(self) -> bool {
        self.0 & IDENTIFIER_BIT != 0
    }

    pub fn is_constant(self) -> bool {
        !self.is_identifier()
    }

    /// The index into the runtime's identifier table, if this is an identifier.
    pub fn identifier_index(self) -> Option<u32> {
        self.is_identifier().then_some(self.0 & !IDENTIFIER_BIT)
    }

    /// The index into the constant table, if this is a constant.
    pub fn constant_index(self) -> Option<u32> {
        self.is_constant().then_some(self.0)
    }

    /// The raw 32 bits, for hashing and dumps.
    pub fn bits(self) -> u32 {
        self.0
    }
}

impl fmt::Debug for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.identifier_index() {
            Some(index) => write!(f, "id#{index}"),
            None => write!(f, "const#{}", self.0),
        }
    }
}

/// The value of a constant symbol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Constant {
    Str(Box<str>),
    Int(i64),
    Float(f64),
}

impl Constant {
    pub fn as_number(&self) -> Option<Number> {
        match *self {
            Constant::Int(value) => Some(Number::Int(value)),
            Constant::Float(value) => Some(Number::Float(value)),
            Constant::Str(_) => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match self {
            Constant::Str(text) => Some(text),
            _ => None,
        }
    }

    /// The kind of constant, for `<=>` (same type) tests.
    pub fn kind(&self) -> ConstantKind {
        match self {
            Constant::Str(_) => ConstantKind::Str,
            Constant::Int(_) => ConstantKind::Int,
            Constant::Float(_) => ConstantKind::Float,
        }
    }
}

/// The kinds of constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstantKind {
    Str,
    Int,
    Float,
}

/// A number, integer or float, compared numerically across the two kinds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Number {
    Int(i64),
    Float(f64),
}

impl Number {
    pub fn as_f64(self) -> f64 {
        match self {
            Number::Int(value) => value as f64,
            Number::Float(value) => value,
        }
    }

    /// Numeric comparison; `None` only when a float is NaN. An integer and a float compare
    /// exactly, without rounding the integer to a float first.
    pub fn compare(self, other: Number) -> Option<Ordering> {
        match (self, other) {
            (Number::Int(a), Number::Int(b)) => Some(a.cmp(&b)),
            (Number::Float(a), Number::Float(b)) => a.partial_cmp(&b),
            (Number::Int(a), Number::Float(b)) => compare_int_float(a, b),
            (Number::Float(a), Number::Int(b)) => compare_int_float(b, a).map(Ordering::reverse),
        }
    }
}

fn compare_int_float(int: i64, float: f64) -> Option<Ordering> {
    if float.is_nan() {
        return None;
    }
    // Every i64 lies in [-2^63, 2^63); outside that range the float decides alone.
    const TWO_63: f64 = 9_223_372_036_854_775_808.0;
    if float >= TWO_63 {
        return Some(Ordering::Less);
    }
    if float < -TWO_63 {
        return Some(Ordering::Greater);
    }
    let truncated = float.trunc();
    let whole = truncated as i64;
    match int.cmp(&whole) {
        Ordering::Equal => {
            let fraction = float - truncated;
            Some(if fraction > 0.0 {
                Ordering::Less
            } else if fraction < 0.0 {
                Ordering::Greater
            } else {
                Ordering::Equal
            })
        }
        other => Some(other),
    }
}

/// Interned constants.
///
/// Each constant is stored once, in `values`; the index finds it by a hash of its value (the
/// kind included, so `3` and `"3"` differ) and checks equality against `values`.
///
/// A constant is *pinned* or *collectable*. Everything interned through the plain methods
/// ([`symbol`](Self::symbol), [`integer`](Self::integer), ...) is pinned and lives as long as
/// the table: rules, commands and the memories name constants that way and may keep the
/// handle. Values an agent computes as it runs (RHS function results, input-link numbers) are
/// interned through [`transient`](Self::transient) and are collectable: the runtime's symbol
/// collector frees those nothing refers to any more ([`sweep`](Self::sweep)), and their slots
/// are reused, so a run that makes a new number every decision stays in constant memory.
/// Interning a collectable constant through a plain method pins it.
#[derive(Debug, Default)]
pub struct ConstantTable {
    values: Vec<Constant>,
    lifetimes: Vec<Lifetime>,
    /// Freed slots, reused before the table grows.
    free: Vec<u32>,
    /// Collectable constants made since the table was made.
    collectable_made: u64,
    index: HashIndex<u32>,
}

/// What becomes of a constant's slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lifetime {
    Pinned,
    Collectable,
    Free,
}

/// The hash a constant is found by: its kind, then its bytes, integer or float bits.
fn constant_hash(kind: ConstantKind, bits: impl Hash) -> u64 {
    let mut hasher = FxHasher::default();
    kind.hash(&mut hasher);
    bits.hash(&mut hasher);
    hasher.finish()
}

/// The hash of a stored constant, as it was filed.
fn hash_of(constant: &Constant) -> u64 {
    match constant {
        Constant::Str(text) => constant_hash(ConstantKind::Str, &**text),
        Constant::Int(value) => constant_hash(ConstantKind::Int, value),
        Constant::Float(value) => constant_hash(ConstantKind::Float, value.to_bits()),
    }
}

impl ConstantTable {
    pub fn new() -> ConstantTable {
        ConstantTable::default()
    }

    fn push(&mut self, constant: Constant, lifetime: Lifetime) -> u32 {
        if lifetime == Lifetime::Collectable {
            self.collectable_made += 1;
        }
        if let Some(index) = self.free.pop() {
            self.values[index as usize] = constant;
            self.lifetimes[index as usize] = lifetime;
            return index;
        }
        let index = u32::try_from(self.values.len()).expect("more than 2^31 constants");
        assert!(index < IDENTIFIER_BIT, "more than 2^31 constants");
        self.values.push(constant);
        self.lifetimes.push(lifetime);
        index
    }

    /// Finds the constant whose hash is `hash` and which `is_it`, or adds `make()`. A
    /// collectable constant asked for as pinned becomes pinned.
    fn intern_with(
        &mut self,
        hash: u64,
        lifetime: Lifetime,
        is_it: impl Fn(&Constant) -> bool,
        make: impl FnOnce() -> Constant,
    ) -> Symbol {
        let values = &self.values;
        if let Some(index) = self.index.find(hash, |index| is_it(&values[index as usize])) {
            if lifetime == Lifetime::Pinned {
                self.pin_index(index);
            }
            return Symbol(index);
        }
        let index = self.push(make(), lifetime);
        self.index.insert(hash, index);
        Symbol(index)
    }

    fn pin_index(&mut self, index: u32) {
        let slot = &mut self.lifetimes[index as usize];
        if *slot == Lifetime::Collectable {
            *slot = Lifetime::Pinned;
        }
    }

    fn intern_str(&mut self, text: &str, lifetime: Lifetime) -> Symbol {
        self.intern_with(
            constant_hash(ConstantKind::Str, text),
            lifetime,
            |constant| constant.as_str() == Some(text),
            || Constant::Str(text.into()),
        )
    }

    fn intern_integer(&mut self, value: i64, lifetime: Lifetime) -> Symbol {
        self.intern_with(
            constant_hash(ConstantKind::Int, value),
            lifetime,
            |constant| matches!(constant, Constant::Int(other) if *other == value),
            || Constant::Int(value),
        )
    }

    fn intern_float(&mut self, value: f64, lifetime: Lifetime) -> Symbol {
        // Minus zero is zero, so that `0.0` written either way is one symbol.
        let value = if value == 0.0 { 0.0 } else { value };
        let bits = value.to_bits();
        self.intern_with(
            constant_hash(ConstantKind::Float, bits),
            lifetime,
            |constant| matches!(constant, Constant::Float(other) if other.to_bits() == bits),
            || Constant::Float(value),
        )
    }

    pub fn symbol(&mut self, text: &str) -> Symbol {
        self.intern_str(text, Lifetime::Pinned)
    }

    pub fn integer(&mut self, value: i64) -> Symbol {
        self.intern_integer(value, Lifetime::Pinned)
    }

    pub fn float(&mut self, value: f64) -> Symbol {
        self.intern_float(value, Lifetime::Pinned)
    }

    pub fn number(&mut self, number: Number) -> Symbol {
        match number {
            Number::Int(value) => self.integer(value),
            Number::Float(value) => self.float(value),
        }
    }

    pub fn intern(&mut self, constant: &Constant) -> Symbol {
        match constant {
            Constant::Str(text) => self.symbol(text),
            Constant::Int(value) => self.integer(*value),
            Constant::Float(value) => self.float(*value),
        }
    }

    /// Interning for values made as an agent runs: what it interns is collectable unless it
    /// is pinned already.
    pub fn transient(&mut self) -> Transient<'_> {
        Transient { table: self }
    }

    /// Makes a constant live as long as the table (a memory that keeps it, say).
    pub fn pin(&mut self, symbol: Symbol) {
        if let Some(index) = symbol.constant_index()
            && (index as usize) < self.lifetimes.len()
        {
            self.pin_index(index);
        }
    }

    /// Whether the constant can be collected.
    pub fn is_collectable(&self, symbol: Symbol) -> bool {
        symbol
            .constant_index()
            .is_some_and(|index| self.lifetimes.get(index as usize) == Some(&Lifetime::Collectable))
    }

    /// How many collectable constants have been made since the table was made.
    pub fn collectable_made(&self) -> u64 {
        self.collectable_made
    }

    /// How many live constants are collectable (a walk of the table).
    pub fn collectable_count(&self) -> usize {
        self.lifetimes.iter().filter(|&&lifetime| lifetime == Lifetime::Collectable).count()
    }

    /// Frees every collectable constant that `is_live` does not keep (it is asked with each
    /// one's index); their handles must no longer be used, and their slots are reused.
    /// Returns how many were freed.
    pub fn sweep(&mut self, mut is_live: impl FnMut(u32) -> bool) -> usize {
        let mut freed = 0;
        for index in 0..self.values.len() {
            if self.lifetimes[index] != Lifetime::Collectable || is_live(index as u32) {
                continue;
            }
            let constant = std::mem::replace(&mut self.values[index], Constant::Int(0));
            self.index.remove(hash_of(&constant), index as u32);
            self.lifetimes[index] = Lifetime::Free;
            self.free.push(index as u32);
            freed += 1;
        }
        // Reuse low slots first, so that a table that stops growing keeps its slots dense.
        self.free.sort_unstable_by(|a, b| b.cmp(a));
        freed
    }

    /// Looks a string constant up without interning it.
    pub fn find_symbol(&self, text: &str) -> Option<Symbol> {
        let hash = constant_hash(ConstantKind::Str, text);
        self.index
            .find(hash, |index| self.values[index as usize].as_str() == Some(text))
            .map(Symbol)
    }

    /// The value of a constant symbol; `None` for identifiers.
    pub fn get(&self, symbol: Symbol) -> Option<&Constant> {
        let index = symbol.constant_index()? as usize;
        debug_assert!(
            self.lifetimes.get(index) != Some(&Lifetime::Free),
            "constant #{index} was used after it was collected"
        );
        self.values.get(index)
    }

    pub fn number_of(&self, symbol: Symbol) -> Option<Number> {
        self.get(symbol).and_then(Constant::as_number)
    }

    pub fn str_of(&self, symbol: Symbol) -> Option<&str> {
        self.get(symbol).and_then(Constant::as_str)
    }

    /// How many constants are live.
    pub fn len(&self) -> usize {
        self.values.len() - self.free.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// One more than the highest slot: the size of a table indexed by constant.
    pub fn capacity(&self) -> usize {
        self.values.len()
    }
}

/// Interns collectable constants (see [`ConstantTable::transient`]).
#[derive(Debug)]
pub struct Transient<'a> {
    table: &'a mut ConstantTable,
}

impl Transient<'_> {
    pub fn symbol(&mut self, text: &str) -> Symbol {
        self.table.intern_str(text, Lifetime::Collectable)
    }

    pub fn integer(&mut self, value: i64) -> Symbol {
        self.table.intern_integer(value, Lifetime::Collectable)
    }

    pub fn float(&mut self, value: f64) -> Symbol {
        self.table.intern_float(value, Lifetime::Collectable)
    }

    pub fn number(&mut self, number: Number) -> Symbol {
        match number {
            Number::Int(value) => self.integer(value),
            Number::Float(value) => self.float(value),
        }
    }
}

/// Orders two constants for relational tests as Soar does: numbers numerically (integers and
/// floats together), symbolic constants by their bytes; `None` when the two cannot be compared
/// (a number against a string).
pub fn compare_constants(a: &Constant, b: &Constant) -> Option<Ordering> {
    match (a, b) {
        (Constant::Str(x), Constant::Str(y)) => Some(x.as_bytes().cmp(y.as_bytes())),
        _ => a.as_number()?.compare(b.as_number()?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_constants_are_one_symbol() {
        let mut table = ConstantTable::new();
        let a = table.symbol("apple");
        assert_eq!(a, table.symbol("apple"));
        assert_ne!(a, table.symbol("pear"));
        assert_eq!(table.integer(3), table.integer(3));
        assert_ne!(table.integer(3), table.float(3.0));
        assert_eq!(table.float(0.0), table.float(-0.0));
        assert_eq!(table.str_of(a), Some("apple"));
    }

    #[test]
    fn many_constants_of_every_kind_stay_distinct_and_found() {
        let mut table = ConstantTable::new();
        let count = 20_000;
        let strings: Vec<Symbol> = (0..count).map(|n| table.symbol(&n.to_string())).collect();
        let integers: Vec<Symbol> = (0..count).map(|n| table.integer(n)).collect();
        let floats: Vec<Symbol> = (0..count).map(|n| table.float(n as f64)).collect();
        assert_eq!(table.len(), 3 * count as usize, "`7`, 7 and 7.0 are three constants");
        for n in (0..count).step_by(13) {
            let index = n as usize;
            assert_eq!(table.symbol(&n.to_string()), strings[index]);
            assert_eq!(table.integer(n), integers[index]);
            assert_eq!(table.float(n as f64), floats[index]);
            assert_eq!(table.find_symbol(&n.to_string()), Some(strings[index]));
            assert_eq!(table.get(integers[index]), Some(&Constant::Int(n)));
        }
        assert_eq!(table.find_symbol("absent"), None);
        assert_eq!(table.len(), 3 * count as usize, "looking up adds nothing");
    }

    #[test]
    fn collectable_constants_are_freed_and_their_slots_reused() {
        let mut table = ConstantTable::new();
        let pinned = table.integer(1);
        let kept = table.transient().integer(2);
        let dropped = table.transient().float(2.5);
        let upgraded = table.transient().symbol("word");
        assert_eq!(table.symbol("word"), upgraded, "a plain intern finds it and pins it");
        assert_eq!(table.transient().integer(1), pinned, "a pinned constant stays pinned");
        assert!(table.is_collectable(kept) && !table.is_collectable(upgraded));
        assert_eq!(table.collectable_count(), 2);
        let freed = table.sweep(|index| Some(index) == kept.constant_index());
        assert_eq!(freed, 1);
        assert_eq!(table.len(), 3);
        assert_eq!(table.collectable_count(), 1);
        assert_eq!(table.get(kept), Some(&Constant::Int(2)));
        // The freed slot is reused, and the freed value is not found any more.
        let again = table.transient().integer(7);
        assert_eq!(again, dropped);
        assert_eq!(table.get(again), Some(&Constant::Int(7)));
        assert_ne!(table.transient().float(2.5), dropped);
        assert_eq!(table.capacity(), 5);
    }

    #[test]
    fn identifiers_and_constants_are_told_apart() {
        let id = Symbol::identifier(7);
        assert!(id.is_identifier());
        assert_eq!(id.identifier_index(), Some(7));
        let mut table = ConstantTable::new();
        let constant = table.integer(7);
        assert!(constant.is_constant());
        assert_eq!(table.get(id), None);
    }

    #[test]
    fn numbers_compare_across_kinds() {
        use Ordering::*;
        assert_eq!(Number::Int(3).compare(Number::Float(3.0)), Some(Equal));
        assert_eq!(Number::Int(3).compare(Number::Float(3.5)), Some(Less));
        assert_eq!(Number::Float(-2.5).compare(Number::Int(-3)), Some(Greater));
        assert_eq!(Number::Int(i64::MAX).compare(Number::Float(9.3e18)), Some(Less));
        assert_eq!(Number::Int(i64::MIN).compare(Number::Float(-1e300)), Some(Greater));
        assert_eq!(Number::Int(1).compare(Number::Float(f64::NAN)), None);
        let a = Constant::Str("abc".into());
        let b = Constant::Str("abd".into());
        assert_eq!(compare_constants(&a, &b), Some(Less));
        assert_eq!(compare_constants(&a, &Constant::Int(1)), None);
    }
}

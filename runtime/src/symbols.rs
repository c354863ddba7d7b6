//! The runtime's symbol table: the compiler's interned constants plus identifiers.
//!
//! Identifiers are named as Soar names them: a letter and a number, one counter per letter
//! (`O1`, `O2`, `E1`). `S` is kept for states; an identifier made for a variable or attribute
//! whose name starts with `s` or with something other than a letter gets `I`.
//!
//! An identifier's slot is freed when the symbol collector finds that nothing refers to it any
//! more (`Agent::collect_symbols`), and reused by a later identifier; its name is never
//! reused within a run, since names come from the counters. So a handle may be kept only by
//! what the collector looks at: working memory, preferences, instantiations, goals, slots and
//! the memories. Trace events and replies keep names as text.

use std::fmt::Write;

use tern_compiler::symbols::{Constant, ConstantTable, Number, Symbol};
use tern_grammar::printer::format_symbol;

use crate::rhs::format_float_fixed;

/// What the runtime knows about one identifier.
#[derive(Debug, Clone)]
pub struct IdentifierData {
    /// `b'A'..=b'Z'`.
    pub letter: u8,
    pub number: u64,
    /// Set while the identifier is a state (a goal in Soar's kernel).
    pub is_goal: bool,
    /// Soar 9.6 never makes impasse identifiers; kept so `(impasse <i> ...)` tests something.
    pub is_impasse: bool,
    /// The goal depth the identifier belongs to (1 for the top state and what hangs from it);
    /// 0 until it is linked.
    pub level: u32,
    /// The long-term identifier this one is linked to, if any.
    pub lti: Option<u64>,
}

/// Identifiers, with one name counter per letter.
#[derive(Debug, Clone)]
pub struct IdentifierTable {
    /// By slot; `None` for a freed slot.
    data: Vec<Option<IdentifierData>>,
    /// Freed slots, highest first, so the lowest is reused first.
    free: Vec<u32>,
    counters: [u64; 26],
    by_name: rustc_hash::FxHashMap<(u8, u64), u32>,
}

impl Default for IdentifierTable {
    fn default() -> Self {
        IdentifierTable::new()
    }
}

impl IdentifierTable {
    pub fn new() -> IdentifierTable {
        IdentifierTable {
            data: Vec::new(),
            free: Vec::new(),
            counters: [0; 26],
            by_name: Default::default(),
        }
    }

    /// Makes a new identifier with the next number of `letter` (an ASCII letter; lower case is
    /// raised).
    pub fn make(&mut self, letter: u8, level: u32) -> Symbol {
        let letter = letter.to_ascii_uppercase();
        debug_assert!(letter.is_ascii_uppercase(), "identifier letter {letter} is not a letter");
        let counter = &mut self.counters[usize::from(letter - b'A')];
        *counter += 1;
        let number = *counter;
        let data =
            IdentifierData { letter, number, is_goal: false, is_impasse: false, level, lti: None };
        let index = match self.free.pop() {
            Some(index) => {
                self.data[index as usize] = Some(data);
                index
            }
            None => {
                let index = u32::try_from(self.data.len()).expect("too many identifiers");
                self.data.push(Some(data));
                index
            }
        };
        self.by_name.insert((letter, number), index);
        Symbol::identifier(index)
    }

    /// Makes an identifier named after a variable or attribute, as Soar does.
    pub fn make_for_name(&mut self, name: &str, level: u32) -> Symbol {
        self.make(letter_for_name(name), level)
    }

    /// The identifier's record. `None` for a constant, and for an identifier from before the
    /// last `init` (a literal identifier a user's rule wrote, say), which no longer exists.
    pub fn get(&self, symbol: Symbol) -> Option<&IdentifierData> {
        symbol.identifier_index().and_then(|index| self.data.get(index as usize)?.as_ref())
    }

    pub fn get_mut(&mut self, symbol: Symbol) -> Option<&mut IdentifierData> {
        symbol.identifier_index().and_then(move |index| self.data.get_mut(index as usize)?.as_mut())
    }

    pub fn is_goal(&self, symbol: Symbol) -> bool {
        self.get(symbol).is_some_and(|data| data.is_goal)
    }

    pub fn is_impasse(&self, symbol: Symbol) -> bool {
        self.get(symbol).is_some_and(|data| data.is_impasse)
    }

    pub fn lti(&self, symbol: Symbol) -> Option<u64> {
        self.get(symbol).and_then(|data| data.lti)
    }

    pub fn level(&self, symbol: Symbol) -> u32 {
        self.get(symbol).map_or(0, |data| data.level)
    }

    /// Finds an identifier by its name (`s1`, `O12`; case does not matter), as the command
    /// line lets people write them.
    pub fn find(&self, name: &str) -> Option<Symbol> {
        let mut chars = name.chars();
        let letter = chars.next()?.to_ascii_uppercase();
        if !letter.is_ascii_uppercase() {
            return None;
        }
        let digits = chars.as_str();
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let number: u64 = digits.parse().ok()?;
        self.by_name.get(&(letter as u8, number)).map(|&index| Symbol::identifier(index))
    }

    /// How many identifiers exist.
    pub fn len(&self) -> usize {
        self.data.len() - self.free.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many identifiers have been made since the last reset.
    pub fn made(&self) -> u64 {
        self.counters.iter().sum()
    }

    /// One more than the highest slot: the size of a table indexed by identifier.
    pub fn capacity(&self) -> usize {
        self.data.len()
    }

    /// Frees every identifier that is not a state and that `is_live` does not keep (it is
    /// asked with each one's index), and returns them: their handles must no longer be used.
    pub fn sweep(&mut self, mut is_live: impl FnMut(u32) -> bool) -> Vec<Symbol> {
        let mut freed = Vec::new();
        for (index, slot) in self.data.iter_mut().enumerate() {
            let Some(data) = slot else { continue };
            if data.is_goal || is_live(index as u32) {
                continue;
            }
            self.by_name.remove(&(data.letter, data.number));
            *slot = None;
            self.free.push(index as u32);
            freed.push(Symbol::identifier(index as u32));
        }
        self.free.sort_unstable_by(|a, b| b.cmp(a));
        freed
    }

    /// Forgets every identifier and restarts the counters, as `init-soar` does.
    pub fn reset(&mut self) {
        self.data.clear();
        self.free.clear();
        self.counters = [0; 26];
        self.by_name.clear();
    }
}

/// The letter Soar gives an identifier made for `name` (a variable without its brackets, or an
/// attribute): its first letter upper-cased, except that `S` is kept for states and anything
/// that does not start with a letter gets `I`.
pub fn letter_for_name(name: &str) -> u8 {
    match name.bytes().next() {
        Some(byte) if byte.is_ascii_alphabetic() => {
            let letter = byte.to_ascii_uppercase();
            if letter == b'S' { b'I' } else { letter }
        }
        _ => b'I',
    }
}

/// Constants and identifiers together: everything needed to read or print a symbol.
#[derive(Debug, Default)]
pub struct SymbolTable {
    pub constants: ConstantTable,
    pub identifiers: IdentifierTable,
}

impl SymbolTable {
    /// A table whose first constants are the ones Soar 9.6.3 creates with an agent, in its
    /// order, so that a tie in the order of a rule's conditions goes as in Soar (see
    /// `tern_compiler::order::SOAR_PREDEFINED`).
    pub fn new() -> SymbolTable {
        let mut table = SymbolTable::default();
        for name in tern_compiler::order::SOAR_PREDEFINED {
            table.constants.symbol(name);
        }
        table
    }

    pub fn constant(&self, symbol: Symbol) -> Option<&Constant> {
        self.constants.get(symbol)
    }

    pub fn number(&self, symbol: Symbol) -> Option<Number> {
        self.constants.number_of(symbol)
    }

    pub fn str_of(&self, symbol: Symbol) -> Option<&str> {
        self.constants.str_of(symbol)
    }

    /// The symbol as Soar prints it in traces and working memory: identifiers bare (`S1`),
    /// floats as C's `%f` (six decimals, as Soar prints them everywhere), symbolic constants
    /// between bars when they could be read as something else.
    pub fn display(&self, symbol: Symbol) -> String {
        let mut out = String::new();
        self.write_symbol(&mut out, symbol);
        out
    }

    pub fn write_symbol(&self, out: &mut String, symbol: Symbol) {
        if let Some(data) = self.identifiers.get(symbol) {
            let _ = write!(out, "{}{}", data.letter as char, data.number);
            return;
        }
        match self.constants.get(symbol) {
            Some(Constant::Str(text)) => out.push_str(&format_symbol(text)),
            Some(Constant::Int(value)) => {
                let _ = write!(out, "{value}");
            }
            Some(Constant::Float(value)) => out.push_str(&format_float_fixed(*value)),
            None => out.push_str("<unknown symbol>"),
        }
    }

    /// The symbol as `write` prints it: like [`display`](Self::display) but symbolic
    /// constants without bars.
    pub fn write_text(&self, out: &mut String, symbol: Symbol) {
        match self.constants.get(symbol) {
            Some(Constant::Str(text)) => out.push_str(text),
            _ => self.write_symbol(out, symbol),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_numbered_per_letter() {
        let mut table = IdentifierTable::new();
        let o1 = table.make(b'O', 1);
        let o2 = table.make(b'o', 1);
        let e1 = table.make_for_name("e", 1);
        let i1 = table.make_for_name("sub", 1);
        let i2 = table.make_for_name("1x", 1);
        let names: Vec<(char, u64)> = [o1, o2, e1, i1, i2]
            .iter()
            .map(|&s| {
                let data = table.get(s).unwrap();
                (data.letter as char, data.number)
            })
            .collect();
        assert_eq!(names, vec![('O', 1), ('O', 2), ('E', 1), ('I', 1), ('I', 2)]);
        assert_eq!(table.find("o2"), Some(o2));
        assert_eq!(table.find("O3"), None);
        assert_eq!(table.find("x"), None);
    }

    #[test]
    fn freed_slots_are_reused_under_new_names() {
        let mut table = IdentifierTable::new();
        let s1 = table.make(b'S', 1);
        table.get_mut(s1).unwrap().is_goal = true;
        let o1 = table.make(b'O', 1);
        let o2 = table.make(b'O', 1);
        let freed = table.sweep(|index| Some(index) == o2.identifier_index());
        assert_eq!(freed, vec![o1], "states and live identifiers stay");
        assert_eq!(table.len(), 2);
        assert!(table.get(o1).is_none());
        assert_eq!(table.find("O1"), None);
        let o3 = table.make(b'O', 1);
        assert_eq!(o3, o1, "the slot is reused");
        assert_eq!(table.get(o3).map(|data| data.number), Some(3), "the name is not");
        assert_eq!(table.find("O3"), Some(o3));
        assert_eq!(table.capacity(), 3);
    }
}

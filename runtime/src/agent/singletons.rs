//! Singletons: the superstate WMEs that can have only one value, so that two conditions of an
//! explanation that matched one of them must have tested the same value.
//!
//! Soar's manual ("Identity Assignment and Propagation", "Using Singletons to Simplify a Rule's
//! Conditions") says that each condition that matched a superstate WME becomes a condition of
//! the learned rule of its own, unless the WME is a singleton: then the value identities of
//! the conditions that tested it are joined, and the conditions merge into one. A WME is a
//! singleton when it is a selected operator (`(<s> ^operator <o>)`, not its acceptable
//! preference), or when its attribute has a singleton pattern (`chunk singleton TYPE ATTR
//! TYPE`, one pattern an attribute) whose identifier and value types it fits, and
//! `user-singletons` is on. Soar 9.6.3 keeps a few architectural patterns no command changes
//! (`^superstate`, `^operator`, `^type`, `^impasse`, `^smem`, `^epmem`); with
//! `automatically-create-singletons` on (its default), every WME made with a string attribute
//! that has no pattern yet adds the pattern `(<any> ^ATTR <any>)`, which is why a new agent
//! lists the attributes of its top state's architectural WMEs as user-defined patterns.

use rustc_hash::FxHashMap;
use tern_compiler::symbols::Symbol;

use super::Agent;
use crate::wm::Wme;

/// The kind of an identifier or a value a singleton pattern accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingletonType {
    Any,
    Constant,
    /// An identifier that is neither a state nor an operator.
    Identifier,
    Operator,
    State,
}

impl SingletonType {
    pub const NAMES: [&'static str; 5] = ["any", "constant", "identifier", "operator", "state"];

    pub fn parse(text: &str) -> Option<SingletonType> {
        Some(match text {
            "any" => SingletonType::Any,
            "constant" => SingletonType::Constant,
            "identifier" => SingletonType::Identifier,
            "operator" => SingletonType::Operator,
            "state" => SingletonType::State,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            SingletonType::Any => "any",
            SingletonType::Constant => "constant",
            SingletonType::Identifier => "identifier",
            SingletonType::Operator => "operator",
            SingletonType::State => "state",
        }
    }
}

/// The attributes whose singletons are the architecture's: no command adds or removes them.
const ARCHITECTURAL: [&str; 6] = ["operator", "superstate", "smem", "type", "impasse", "epmem"];

/// The patterns a new agent has, in the order Soar 9.6.3 lists them (the attributes of the
/// WMEs it makes for the top state, added automatically).
const INITIAL: [&str; 11] = [
    "superstate",
    "io",
    "type",
    "input-link",
    "output-link",
    "reward-link",
    "epmem",
    "command",
    "result",
    "present-id",
    "smem",
];

/// One singleton pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SingletonPattern {
    pub id: SingletonType,
    pub attr: Symbol,
    pub value: SingletonType,
}

/// The singleton patterns of `chunk singleton`, one an attribute, in the order they were
/// added.
#[derive(Debug, Clone, Default)]
pub struct Singletons {
    patterns: Vec<SingletonPattern>,
    by_attr: FxHashMap<Symbol, usize>,
}

impl Singletons {
    pub fn patterns(&self) -> &[SingletonPattern] {
        &self.patterns
    }

    pub fn of_attr(&self, attr: Symbol) -> Option<SingletonPattern> {
        self.by_attr.get(&attr).map(|&index| self.patterns[index])
    }

    /// Adds or replaces the pattern of an attribute; true when one was replaced.
    fn set(&mut self, pattern: SingletonPattern) -> bool {
        match self.by_attr.get(&pattern.attr) {
            Some(&index) => {
                self.patterns[index] = pattern;
                true
            }
            None => {
                self.by_attr.insert(pattern.attr, self.patterns.len());
                self.patterns.push(pattern);
                false
            }
        }
    }

    fn remove(&mut self, attr: Symbol) -> bool {
        let Some(index) = self.by_attr.remove(&attr) else { return false };
        self.patterns.remove(index);
        for position in self.by_attr.values_mut() {
            if *position > index {
                *position -= 1;
            }
        }
        true
    }
}

/// What `chunk singleton TYPE ATTR TYPE` (or `-r`) did, as Soar words it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SingletonChange {
    Added {
        replaced: bool,
    },
    Removed,
    /// The attribute's singleton is the architecture's.
    Architectural,
    /// `-r` of a pattern there is none of.
    NotFound,
}

impl Agent {
    /// Seeds a new agent's patterns (before its top state is made).
    pub(crate) fn initial_singletons(&mut self) {
        for name in INITIAL {
            let attr = self.symbols.constants.symbol(name);
            self.learning.singletons.set(SingletonPattern {
                id: SingletonType::Any,
                attr,
                value: SingletonType::Any,
            });
        }
    }

    /// `automatically-create-singletons`: a WME made with a string attribute that has no
    /// pattern gives it `(<any> ^ATTR <any>)`. The attribute is pinned, as the pattern keeps
    /// it (Soar keeps a reference to it too).
    pub(crate) fn note_singleton_attribute(&mut self, attr: Symbol) {
        if !self.learning.automatically_create_singletons
            || self.learning.singletons.by_attr.contains_key(&attr)
        {
            return;
        }
        let Some(text) = self.symbols.constants.str_of(attr) else { return };
        if ARCHITECTURAL.contains(&text) {
            return;
        }
        self.symbols.constants.pin(attr);
        self.learning.singletons.set(SingletonPattern {
            id: SingletonType::Any,
            attr,
            value: SingletonType::Any,
        });
    }

    /// The singleton patterns, with each attribute's name.
    pub fn singleton_patterns(&self) -> Vec<(SingletonType, String, SingletonType)> {
        self.learning
            .singletons
            .patterns()
            .iter()
            .map(|pattern| {
                let mut name = String::new();
                self.symbols.write_symbol(&mut name, pattern.attr);
                (pattern.id, name, pattern.value)
            })
            .collect()
    }

    /// `chunk singleton ID ATTR VALUE`: the attribute's pattern becomes this one.
    pub fn add_singleton(
        &mut self,
        id: SingletonType,
        attr: &str,
        value: SingletonType,
    ) -> SingletonChange {
        if ARCHITECTURAL.contains(&attr) {
            return SingletonChange::Architectural;
        }
        let attr = self.symbols.constants.symbol(attr);
        let replaced = self.learning.singletons.set(SingletonPattern { id, attr, value });
        SingletonChange::Added { replaced }
    }

    /// `chunk singleton -r ID ATTR VALUE`: the attribute has no pattern any more (whatever
    /// its types, as in Soar).
    pub fn remove_singleton(&mut self, attr: &str) -> SingletonChange {
        if ARCHITECTURAL.contains(&attr) {
            return SingletonChange::Architectural;
        }
        let Some(attr) = self.symbols.constants.find_symbol(attr) else {
            return SingletonChange::NotFound;
        };
        if self.learning.singletons.remove(attr) {
            SingletonChange::Removed
        } else {
            SingletonChange::NotFound
        }
    }

    /// Whether two conditions that matched this superstate WME must have tested one value.
    pub(crate) fn is_singleton(&self, wme: &Wme) -> bool {
        let identifiers = &self.symbols.identifiers;
        // A selected operator: a state has one (its acceptable preferences are many).
        if wme.attr == self.operator
            && !wme.acceptable
            && identifiers.is_goal(wme.id)
            && wme.value.is_identifier()
        {
            return true;
        }
        if !self.learning.user_singletons {
            return false;
        }
        let text = self.symbols.constants.str_of(wme.attr);
        let pattern = match text {
            Some("superstate") => Some((SingletonType::State, SingletonType::Any)),
            Some("type") | Some("impasse") => Some((SingletonType::State, SingletonType::Constant)),
            Some("smem") | Some("epmem") => Some((SingletonType::State, SingletonType::Identifier)),
            Some("operator") => None,
            Some(_) => self.learning.singletons.of_attr(wme.attr).map(|p| (p.id, p.value)),
            // Only string attributes have patterns.
            None => None,
        };
        let Some((id_type, value_type)) = pattern else { return false };
        self.fits(wme.id, id_type) && self.fits(wme.value, value_type)
    }

    fn fits(&self, symbol: Symbol, kind: SingletonType) -> bool {
        let identifiers = &self.symbols.identifiers;
        match kind {
            SingletonType::Any => true,
            SingletonType::Constant => !symbol.is_identifier(),
            SingletonType::State => identifiers.is_goal(symbol),
            SingletonType::Operator => self.is_operator(symbol),
            SingletonType::Identifier => {
                symbol.is_identifier() && !identifiers.is_goal(symbol) && !self.is_operator(symbol)
            }
        }
    }

    /// An identifier some state has as an operator (proposed or selected).
    fn is_operator(&self, symbol: Symbol) -> bool {
        symbol.is_identifier()
            && self.memory.with_value(symbol).any(|wme| {
                let data = self.memory.wme(wme);
                data.attr == self.operator && self.symbols.identifiers.is_goal(data.id)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(attr: Symbol) -> SingletonPattern {
        SingletonPattern { id: SingletonType::Any, attr, value: SingletonType::Constant }
    }

    #[test]
    fn removing_a_pattern_keeps_the_others_found_by_their_attribute() {
        let (a, b, c) = (Symbol::identifier(1), Symbol::identifier(2), Symbol::identifier(3));
        let mut singletons = Singletons::default();
        for attr in [a, b, c] {
            assert!(!singletons.set(pattern(attr)), "a new attribute adds a pattern");
        }
        assert!(singletons.set(SingletonPattern { id: SingletonType::State, ..pattern(b) }));
        assert_eq!(singletons.of_attr(b).map(|p| p.id), Some(SingletonType::State));
        assert!(singletons.remove(b));
        assert!(!singletons.remove(b), "a pattern is removed once");
        assert_eq!(singletons.of_attr(c), Some(pattern(c)));
        assert_eq!(singletons.of_attr(a), Some(pattern(a)));
        assert_eq!(singletons.of_attr(b), None);
        assert_eq!(singletons.patterns(), &[pattern(a), pattern(c)]);
    }
}

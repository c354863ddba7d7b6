//! Strategy families and the sets of them an experiment compares.
//!
//! The paper groups the find-object strategies by the knowledge they use: short-term memory
//! (S: face, go to a known location), long-term memory (L: think, recall), interaction (I: ask
//! someone) and external search (E: scan, explore). A condition of an experiment is a set of
//! families, written as on the command line, `S+L+E`. The order as written is kept for the
//! label, since the paper's two panels add the same families in opposite orders (S+L+E on the
//! left, E+L+S on the right). A set's label names the condition: `S+L+E` and `E+L+S` are two
//! conditions (a runner may read the order as a priority; the paper's agent gives them the
//! same results), and `same_families` tells when two labels allow the same strategies, as
//! when the paper's figure for `E+L` is looked up for `L+E`.

use std::fmt;
use std::str::FromStr;

use serde::{Serialize, Serializer};
use thiserror::Error;

/// A family of find-object strategies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Short-term memory: face an object in view, or drive to where working memory says it is.
    ShortTerm,
    /// Long-term memory: think (semantic memory) or recall (episodic memory).
    LongTerm,
    /// Interaction: ask a person where the object is.
    Interaction,
    /// External search: scan the room, explore the building.
    External,
}

impl Family {
    /// Every family, in the order the paper lists them.
    pub const ALL: [Family; 4] =
        [Family::ShortTerm, Family::LongTerm, Family::Interaction, Family::External];

    /// The letter that stands for the family on the command line.
    pub fn letter(self) -> char {
        match self {
            Family::ShortTerm => 'S',
            Family::LongTerm => 'L',
            Family::Interaction => 'I',
            Family::External => 'E',
        }
    }

    /// The family a letter stands for (upper case only, as the paper writes them).
    pub fn from_letter(letter: &str) -> Option<Family> {
        Family::ALL
            .into_iter()
            .find(|family| letter.len() == 1 && letter.starts_with(family.letter()))
    }

    /// A short description, for help texts.
    pub fn description(self) -> &'static str {
        match self {
            Family::ShortTerm => "short-term memory (face, go to a known location)",
            Family::LongTerm => "long-term memory (think, recall)",
            Family::Interaction => "interaction (ask someone)",
            Family::External => "external search (scan, explore)",
        }
    }

    fn bit(self) -> u8 {
        match self {
            Family::ShortTerm => 1,
            Family::LongTerm => 2,
            Family::Interaction => 4,
            Family::External => 8,
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(formatter, "{}", self.letter())
    }
}

/// A set of strategy families, in the order it was written.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct StrategySet {
    families: Vec<Family>,
}

/// A strategy set, or a list of them, could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum StrategySetError {
    #[error("empty strategy set: write families joined by `+`, such as `S+L+E`")]
    Empty,
    #[error(
        "unknown strategy family `{family}` in `{set}`: the families are S (short-term \
         memory), L (long-term memory), I (interaction) and E (external search)"
    )]
    UnknownFamily { set: String, family: String },
    #[error("strategy family `{family}` appears twice in `{set}`")]
    DuplicateFamily { set: String, family: Family },
    #[error("set `{0}` is given twice")]
    DuplicateSet(String),
}

impl StrategySet {
    /// A set of the given families, in this order; `None` if it is empty or repeats one.
    pub fn new(families: &[Family]) -> Option<StrategySet> {
        let mut seen = 0u8;
        for family in families {
            if seen & family.bit() != 0 {
                return None;
            }
            seen |= family.bit();
        }
        (!families.is_empty()).then(|| StrategySet { families: families.to_vec() })
    }

    /// The families in the order they were written.
    pub fn families(&self) -> &[Family] {
        &self.families
    }

    /// Whether the set allows the strategies of `family`.
    pub fn contains(&self, family: Family) -> bool {
        self.families.contains(&family)
    }

    /// Whether two sets have the same families, whatever the order they were written in
    /// (`E+L` and `L+E` are one condition).
    pub fn same_families(&self, other: &StrategySet) -> bool {
        self.mask() == other.mask()
    }

    /// The label as on the command line: `S+L+E`.
    pub fn label(&self) -> String {
        self.to_string()
    }

    /// Reads a comma-separated list of sets, such as `S,S+L,S+L+E`, refusing a set given
    /// twice (the same families in another order are another condition, and allowed).
    pub fn parse_list(text: &str) -> Result<Vec<StrategySet>, StrategySetError> {
        let mut sets: Vec<StrategySet> = Vec::new();
        for piece in text.split(',') {
            let set: StrategySet = piece.parse()?;
            if sets.contains(&set) {
                return Err(StrategySetError::DuplicateSet(set.label()));
            }
            sets.push(set);
        }
        Ok(sets)
    }

    fn mask(&self) -> u8 {
        self.families.iter().fold(0, |mask, family| mask | family.bit())
    }
}

impl FromStr for StrategySet {
    type Err = StrategySetError;

    fn from_str(text: &str) -> Result<StrategySet, StrategySetError> {
        let text = text.trim();
        if text.is_empty() {
            return Err(StrategySetError::Empty);
        }
        let mut families = Vec::new();
        for piece in text.split('+') {
            let piece = piece.trim();
            let family = Family::from_letter(piece).ok_or_else(|| {
                StrategySetError::UnknownFamily { set: text.to_string(), family: piece.to_string() }
            })?;
            if families.contains(&family) {
                return Err(StrategySetError::DuplicateFamily { set: text.to_string(), family });
            }
            families.push(family);
        }
        Ok(StrategySet { families })
    }
}

impl fmt::Display for StrategySet {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (index, family) in self.families.iter().enumerate() {
            if index > 0 {
                formatter.write_str("+")?;
            }
            write!(formatter, "{family}")?;
        }
        Ok(())
    }
}

impl Serialize for StrategySet {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_prints_as_written() {
        for text in ["S", "S+L", "S+L+E", "E+L+S", "L+E", "S+I+L+E"] {
            let set: StrategySet = text.parse().expect("a valid set");
            assert_eq!(set.to_string(), text);
        }
        let spaced: StrategySet = " S + L ".parse().expect("spaces around letters are allowed");
        assert_eq!(spaced.label(), "S+L");
    }

    #[test]
    fn order_does_not_change_the_families() {
        let left: StrategySet = "E+L".parse().unwrap();
        let right: StrategySet = "L+E".parse().unwrap();
        assert!(left.same_families(&right));
        assert_ne!(left, right, "the label keeps the order as written");
        assert!(left.contains(Family::External) && !left.contains(Family::ShortTerm));
    }

    #[test]
    fn bad_sets_are_refused_with_a_reason() {
        assert_eq!("".parse::<StrategySet>(), Err(StrategySetError::Empty));
        assert_eq!(
            "S+X".parse::<StrategySet>(),
            Err(StrategySetError::UnknownFamily { set: "S+X".into(), family: "X".into() })
        );
        assert_eq!(
            "s".parse::<StrategySet>(),
            Err(StrategySetError::UnknownFamily { set: "s".into(), family: "s".into() })
        );
        assert_eq!(
            "SL".parse::<StrategySet>(),
            Err(StrategySetError::UnknownFamily { set: "SL".into(), family: "SL".into() })
        );
        assert_eq!(
            "S++L".parse::<StrategySet>(),
            Err(StrategySetError::UnknownFamily { set: "S++L".into(), family: "".into() })
        );
        assert_eq!(
            "S+L+S".parse::<StrategySet>(),
            Err(StrategySetError::DuplicateFamily {
                set: "S+L+S".into(),
                family: Family::ShortTerm
            })
        );
        let message = "S+Q".parse::<StrategySet>().unwrap_err().to_string();
        assert!(message.starts_with("unknown strategy family `Q` in `S+Q`"), "{message}");
    }

    #[test]
    fn a_list_refuses_the_same_set_twice() {
        let sets = StrategySet::parse_list("S,S+L,S+L+E,E+L+S").unwrap();
        assert_eq!(
            sets.iter().map(StrategySet::label).collect::<Vec<_>>(),
            ["S", "S+L", "S+L+E", "E+L+S"]
        );
        assert_eq!(
            StrategySet::parse_list("E+L,S, E+L"),
            Err(StrategySetError::DuplicateSet("E+L".into()))
        );
        assert_eq!(StrategySet::parse_list("S,"), Err(StrategySetError::Empty));
    }

    #[test]
    fn new_checks_like_parse() {
        assert_eq!(StrategySet::new(&[]), None);
        assert_eq!(StrategySet::new(&[Family::LongTerm, Family::LongTerm]), None);
        let set = StrategySet::new(&[Family::External, Family::Interaction]).unwrap();
        assert_eq!(set.label(), "E+I");
    }
}

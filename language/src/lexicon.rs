//! The lexicon: the open-class words the parser knows, read from a TOML file.
//!
//! The grammar's own words (determiners, pronouns, `be`, `do`, `not`, `until`, ...) are fixed
//! in the parser; everything else a sentence may use comes from here: nouns with their
//! plurals, adjectives, verbs with their forms and the prepositions that attach to them,
//! prepositions, adverbs and names. The crate ships one lexicon (`lexicon.toml`, embedded);
//! [`Lexicon::from_toml`] reads another from its text, so the caller does the file IO.
//!
//! Verb forms are derived by the regular rules of English spelling (`holds`, `scanned`,
//! `holding`) unless the entry gives them (`past = "heard"`); every form of every verb is
//! put in one table keyed by its first word, so finding the verb at a place in a sentence is
//! one lookup and a comparison of the following words, longest phrase first.

use std::collections::{BTreeMap, BTreeSet};

use serde::Deserialize;

use crate::frame::VerbForm;

/// The lexicon shipped with the crate.
const STANDARD: &str = include_str!("../lexicon.toml");

/// The words that belong to the grammar. A lexicon may not list them, since the parser gives
/// them a meaning of their own before it looks at the lexicon.
pub(crate) const GRAMMAR_WORDS: &[&str] = &[
    "the", "a", "an", "this", "that", "these", "those", "i", "me", "you", "it", "he", "him", "she",
    "her", "we", "us", "they", "them", "one", "ones", "my", "your", "his", "its", "our", "their",
    "am", "is", "are", "was", "were", "be", "been", "being", "do", "does", "did", "not", "which",
    "who", "until", "here", "there", "yes", "no", "and", "or", "but", "if", "then", "what",
    "where", "when", "why", "how", "can", "will", "would", "should", "could", "may", "might",
    "must", "please",
];

/// Why a lexicon's text was refused.
#[derive(Debug, thiserror::Error)]
pub enum LexiconError {
    /// The text is not TOML of the lexicon's shape (the message names the line).
    #[error("the lexicon is not valid: {0}")]
    Toml(#[from] toml::de::Error),
    /// An entry breaks a rule of the lexicon.
    #[error("the lexicon's {section} entry \"{entry}\" is refused: {reason}")]
    Entry { section: &'static str, entry: String, reason: String },
}

/// The file's shape.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LexiconFile {
    #[serde(default)]
    nouns: Vec<String>,
    #[serde(default)]
    plurals: BTreeMap<String, String>,
    #[serde(default)]
    adjectives: Vec<String>,
    #[serde(default)]
    prepositions: Vec<String>,
    #[serde(default)]
    adverbs: Vec<String>,
    #[serde(default)]
    names: Vec<String>,
    #[serde(default)]
    verbs: BTreeMap<String, VerbEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VerbEntry {
    /// The verb's words when they are not its name: `pick up` for `pick-up`.
    words: Option<String>,
    #[serde(default)]
    prepositions: Vec<String>,
    /// Irregular forms of the first word.
    present: Option<String>,
    past: Option<String>,
    progressive: Option<String>,
}

/// A verb of the lexicon.
#[derive(Debug, Clone)]
pub(crate) struct Verb {
    /// Its name, as frames give it: `pick-up`.
    pub name: String,
    /// The prepositions (joined by `-`) whose phrases attach to the verb.
    pub prepositions: Vec<String>,
}

/// One way to write a verb: its first word is the key of [`Lexicon::verb_forms`].
#[derive(Debug, Clone)]
struct VerbSpelling {
    /// The words after the first: `up` in `picked up`.
    rest: Vec<String>,
    verb: usize,
    form: VerbForm,
}

/// A verb found in a sentence.
#[derive(Debug, Clone, Copy)]
pub(crate) struct VerbMatch {
    /// Index into [`Lexicon::verb`].
    pub verb: usize,
    pub form: VerbForm,
    /// How many words it took.
    pub length: usize,
}

/// The words the parser knows.
#[derive(Debug, Clone)]
pub struct Lexicon {
    nouns: BTreeSet<String>,
    /// Irregular plural to singular.
    plurals: BTreeMap<String, String>,
    adjectives: BTreeSet<String>,
    adverbs: BTreeSet<String>,
    /// Lower case.
    names: BTreeSet<String>,
    /// Each preposition's words, longest first.
    prepositions: Vec<Vec<String>>,
    verbs: Vec<Verb>,
    /// Every spelling of every verb by its first word, longest first, then in the order
    /// base, present, past, progressive.
    verb_forms: BTreeMap<String, Vec<VerbSpelling>>,
}

impl Lexicon {
    /// The lexicon shipped with the crate (`language/lexicon.toml`).
    pub fn standard() -> &'static Lexicon {
        static STANDARD_LEXICON: std::sync::OnceLock<Lexicon> = std::sync::OnceLock::new();
        STANDARD_LEXICON.get_or_init(|| {
            // A test reads the shipped file, so this cannot fail in a build that passed them.
            Lexicon::from_toml(STANDARD).unwrap_or_else(|error| {
                unreachable!("the shipped lexicon is valid (a test checks it): {error}")
            })
        })
    }

    /// The text of the lexicon shipped with the crate, for a user to copy and extend.
    pub fn standard_text() -> &'static str {
        STANDARD
    }

    /// Reads a lexicon from the text of a TOML file (the format is in
    /// docs/LANGUAGE-ENGLISH.md).
    pub fn from_toml(text: &str) -> Result<Lexicon, LexiconError> {
        let file: LexiconFile = toml::from_str(text)?;
        let mut lexicon = Lexicon {
            nouns: BTreeSet::new(),
            plurals: BTreeMap::new(),
            adjectives: BTreeSet::new(),
            adverbs: BTreeSet::new(),
            names: BTreeSet::new(),
            prepositions: Vec::new(),
            verbs: Vec::new(),
            verb_forms: BTreeMap::new(),
        };
        for noun in &file.nouns {
            lexicon.nouns.insert(single_word("nouns", noun)?);
        }
        for (plural, singular) in &file.plurals {
            let plural = single_word("plurals", plural)?;
            let singular = single_word("plurals", singular)?;
            if !lexicon.nouns.contains(&singular) {
                return Err(refused("plurals", &plural, format!("\"{singular}\" is not a noun")));
            }
            lexicon.plurals.insert(plural, singular);
        }
        for adjective in &file.adjectives {
            lexicon.adjectives.insert(single_word("adjectives", adjective)?);
        }
        for adverb in &file.adverbs {
            lexicon.adverbs.insert(single_word("adverbs", adverb)?);
        }
        for name in &file.names {
            lexicon.names.insert(single_word("names", name)?);
        }
        for preposition in &file.prepositions {
            lexicon.prepositions.push(phrase("prepositions", preposition)?);
        }
        lexicon.prepositions.sort_by(|a, b| b.len().cmp(&a.len()).then_with(|| a.cmp(b)));
        lexicon.prepositions.dedup();
        let known_prepositions: BTreeSet<String> =
            lexicon.prepositions.iter().map(|words| words.join("-")).collect();
        for (name, entry) in &file.verbs {
            lexicon.add_verb(name, entry, &known_prepositions)?;
        }
        for spellings in lexicon.verb_forms.values_mut() {
            // Stable: among spellings of one length the order of insertion (base first) stays.
            spellings.sort_by_key(|spelling| std::cmp::Reverse(spelling.rest.len()));
        }
        Ok(lexicon)
    }

    fn add_verb(
        &mut self,
        name: &str,
        entry: &VerbEntry,
        known_prepositions: &BTreeSet<String>,
    ) -> Result<(), LexiconError> {
        let words = phrase("verbs", entry.words.as_deref().unwrap_or(name))?;
        if name.is_empty() || name.chars().any(|c| !(c.is_alphanumeric() || c == '-')) {
            return Err(refused("verbs", name, "a verb's name is one word (`pick-up`)".into()));
        }
        let mut prepositions = Vec::new();
        for preposition in &entry.prepositions {
            let joined = phrase("verbs", preposition)?.join("-");
            if !known_prepositions.contains(&joined) {
                return Err(refused(
                    "verbs",
                    name,
                    format!("\"{preposition}\" is not among the prepositions"),
                ));
            }
            prepositions.push(joined);
        }
        let index = self.verbs.len();
        self.verbs.push(Verb { name: name.to_lowercase(), prepositions });
        let (first, rest) = match words.split_first() {
            Some((first, rest)) => (first.clone(), rest.to_vec()),
            None => return Err(refused("verbs", name, "a verb has a word".into())),
        };
        let irregular = |form: &Option<String>| -> Result<Option<String>, LexiconError> {
            form.as_deref().map(|word| single_word("verbs", word)).transpose()
        };
        let forms = [
            (VerbForm::Base, first.clone()),
            (VerbForm::Present, irregular(&entry.present)?.unwrap_or_else(|| present(&first))),
            (VerbForm::Past, irregular(&entry.past)?.unwrap_or_else(|| past(&first))),
            (
                VerbForm::Progressive,
                irregular(&entry.progressive)?.unwrap_or_else(|| progressive(&first)),
            ),
        ];
        for (form, word) in forms {
            self.verb_forms.entry(word).or_default().push(VerbSpelling {
                rest: rest.clone(),
                verb: index,
                form,
            });
        }
        Ok(())
    }

    /// The noun `word` (lower case) is, singular, and whether it was plural.
    pub(crate) fn noun(&self, word: &str) -> Option<(String, bool)> {
        if self.nouns.contains(word) {
            return Some((word.to_owned(), false));
        }
        if let Some(singular) = self.plurals.get(word) {
            return Some((singular.clone(), true));
        }
        let candidates = [
            word.strip_suffix("ies").map(|stem| format!("{stem}y")),
            word.strip_suffix("es").map(str::to_owned),
            word.strip_suffix('s').map(str::to_owned),
        ];
        candidates
            .into_iter()
            .flatten()
            .find(|singular| !singular.is_empty() && self.nouns.contains(singular))
            .map(|singular| (singular, true))
    }

    pub(crate) fn is_adjective(&self, word: &str) -> bool {
        self.adjectives.contains(word)
    }

    pub(crate) fn is_adverb(&self, word: &str) -> bool {
        self.adverbs.contains(word)
    }

    pub(crate) fn is_name(&self, word: &str) -> bool {
        self.names.contains(word)
    }

    /// The preposition the words start with (lower case), joined by `-`, and how many words
    /// it takes: the longest that fits.
    pub(crate) fn preposition(&self, words: &[&str]) -> Option<(String, usize)> {
        self.prepositions
            .iter()
            .find(|preposition| starts_with(words, preposition))
            .map(|preposition| (preposition.join("-"), preposition.len()))
    }

    /// The verb the words start with (lower case), in a form `wanted` accepts: the longest
    /// spelling that fits.
    pub(crate) fn verb(
        &self,
        words: &[&str],
        wanted: impl Fn(VerbForm) -> bool,
    ) -> Option<VerbMatch> {
        let (first, following) = words.split_first()?;
        self.verb_forms.get(*first)?.iter().find_map(|spelling| {
            let fits = wanted(spelling.form) && starts_with(following, &spelling.rest);
            fits.then_some(VerbMatch {
                verb: spelling.verb,
                form: spelling.form,
                length: 1 + spelling.rest.len(),
            })
        })
    }

    /// The verb a [`VerbMatch`] found.
    pub(crate) fn verb_entry(&self, index: usize) -> &Verb {
        &self.verbs[index]
    }

    /// Whether `word` (lower case) is any word of the lexicon, of any class or form.
    pub(crate) fn knows(&self, word: &str) -> bool {
        self.noun(word).is_some()
            || self.is_adjective(word)
            || self.is_adverb(word)
            || self.is_name(word)
            || self.verb_forms.contains_key(word)
            || self.prepositions.iter().any(|preposition| preposition[0] == word)
    }

    /// Every word of the lexicon, each once, in sorted order: nouns and their irregular
    /// plurals, adjectives, adverbs, names, the words of prepositions and every form of
    /// every verb. For tests and tools that make sentences.
    pub fn words(&self) -> Vec<String> {
        let mut words: BTreeSet<String> = BTreeSet::new();
        words.extend(self.nouns.iter().cloned());
        words.extend(self.plurals.keys().cloned());
        words.extend(self.adjectives.iter().cloned());
        words.extend(self.adverbs.iter().cloned());
        words.extend(self.names.iter().cloned());
        words.extend(self.prepositions.iter().flatten().cloned());
        for (first, spellings) in &self.verb_forms {
            words.insert(first.clone());
            words.extend(spellings.iter().flat_map(|spelling| spelling.rest.iter().cloned()));
        }
        words.into_iter().collect()
    }
}

fn starts_with(words: &[&str], phrase: &[String]) -> bool {
    phrase.len() <= words.len() && phrase.iter().zip(words).all(|(expected, word)| expected == word)
}

fn refused(section: &'static str, entry: &str, reason: String) -> LexiconError {
    LexiconError::Entry { section, entry: entry.to_owned(), reason }
}

/// One word of letters, digits and inner hyphens, not a word of the grammar, lower-cased.
fn single_word(section: &'static str, text: &str) -> Result<String, LexiconError> {
    let words = phrase(section, text)?;
    match words.as_slice() {
        [word] => Ok(word.clone()),
        _ => Err(refused(section, text, "only one word is allowed here".into())),
    }
}

/// Words separated by spaces, each of letters, digits and inner hyphens, the first not a word
/// of the grammar, lower-cased.
fn phrase(section: &'static str, text: &str) -> Result<Vec<String>, LexiconError> {
    let words: Vec<String> = text.split_whitespace().map(str::to_lowercase).collect();
    let Some(first) = words.first() else {
        return Err(refused(section, text, "an entry has a word".into()));
    };
    for word in &words {
        let well_formed = word.chars().all(|c| c.is_alphanumeric() || c == '-')
            && !word.starts_with('-')
            && !word.ends_with('-');
        if !well_formed {
            return Err(refused(
                section,
                text,
                format!("\"{word}\" is not a word (letters, digits and inner hyphens)"),
            ));
        }
    }
    if GRAMMAR_WORDS.contains(&first.as_str()) {
        return Err(refused(
            section,
            text,
            format!("\"{first}\" is a word of the grammar, not of the lexicon"),
        ));
    }
    Ok(words)
}

fn is_vowel(c: char) -> bool {
    matches!(c, 'a' | 'e' | 'i' | 'o' | 'u')
}

/// Whether `word` ends in a consonant and `y`: `carry`, not `play`.
fn ends_in_consonant_y(word: &str) -> bool {
    let mut letters = word.chars().rev();
    letters.next() == Some('y') && letters.next().is_some_and(|c| !is_vowel(c))
}

/// The third person singular: `holds`, `goes`, `carries`.
fn present(word: &str) -> String {
    if ends_in_consonant_y(word) {
        format!("{}ies", &word[..word.len() - 1])
    } else if ["s", "x", "z", "ch", "sh", "o"].iter().any(|end| word.ends_with(end)) {
        format!("{word}es")
    } else {
        format!("{word}s")
    }
}

/// The regular past: `recalled`, `explored`, `carried` (no doubled consonants: an entry
/// gives `scanned` itself).
fn past(word: &str) -> String {
    if ends_in_consonant_y(word) {
        format!("{}ied", &word[..word.len() - 1])
    } else if word.ends_with('e') {
        format!("{word}d")
    } else {
        format!("{word}ed")
    }
}

/// The present participle: `holding`, `exploring`, `seeing`, `lying`.
fn progressive(word: &str) -> String {
    if let Some(stem) = word.strip_suffix("ie") {
        format!("{stem}ying")
    } else if word.ends_with('e') && !["ee", "ye", "oe"].iter().any(|end| word.ends_with(end)) {
        format!("{}ing", &word[..word.len() - 1])
    } else {
        format!("{word}ing")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_forms_follow_english_spelling() {
        assert_eq!(present("hold"), "holds");
        assert_eq!(present("go"), "goes");
        assert_eq!(present("carry"), "carries");
        assert_eq!(present("play"), "plays");
        assert_eq!(past("explore"), "explored");
        assert_eq!(past("recall"), "recalled");
        assert_eq!(past("carry"), "carried");
        assert_eq!(progressive("explore"), "exploring");
        assert_eq!(progressive("see"), "seeing");
        assert_eq!(progressive("lie"), "lying");
        assert_eq!(progressive("hold"), "holding");
    }

    #[test]
    fn the_shipped_lexicon_is_valid() {
        let lexicon = Lexicon::from_toml(STANDARD).expect("the shipped lexicon parses");
        assert_eq!(lexicon.noun("sodas"), Some(("soda".to_owned(), true)));
        assert_eq!(lexicon.noun("boxes"), Some(("box".to_owned(), true)));
        assert_eq!(lexicon.noun("people"), Some(("person".to_owned(), true)));
        assert_eq!(lexicon.preposition(&["next", "to", "the"]), Some(("next-to".to_owned(), 2)));
        let holding = lexicon.verb(&["holding"], |_| true).expect("holding is a form of hold");
        assert_eq!(lexicon.verb_entry(holding.verb).name, "hold");
        assert_eq!(holding.form, VerbForm::Progressive);
        let pick_up = lexicon.verb(&["pick", "up", "the"], |_| true).expect("pick up is a verb");
        assert_eq!(
            (lexicon.verb_entry(pick_up.verb).name.as_str(), pick_up.length),
            ("pick-up", 2)
        );
    }
}

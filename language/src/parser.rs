//! The parser: a hand-written recursive descent over the tokens of one sentence.
//!
//! The sentence type is decided first, from its opening words: `yes` or `no` alone; `here`
//! (`Here it is`); `the goal is that`; a verb of the lexicon in its base form, or a word the
//! lexicon does not know followed by something that is not a verb (a command, the second a
//! new verb); anything else starts with a noun phrase, which is an answer when nothing
//! follows it and the subject of a statement otherwise.
//!
//! Prepositional phrases are attached by the lexicon: a phrase whose preposition the verb
//! takes (`to` for `give`) belongs to the verb, any other to the noun before it (`the box on
//! the desk`). Every preposition but `of` belongs to a new verb, since nothing is known of
//! it. `of` after a noun names its possessor (`the office of Bob`). A noun phrase therefore
//! stops at a preposition that the verbs around it take, which is what [`Attachment`] says.
//!
//! Words the lexicon lacks are kept where the grammar can tell what they are: a new verb at
//! the start of a command, a new name where a noun phrase starts with a capital letter, a new
//! noun as the last word of a noun phrase, a new adjective before the noun when it looks like
//! one (it ends in `-ed`, `-ing`, `-ite`, ...). Anywhere else an unknown word is an error.

use std::collections::BTreeSet;

use crate::error::ParseError;
use crate::frame::{
    Answer, Clause, Determiner, Frame, Message, Modifier, Polarity, Reference, VerbForm, YesNo,
};
use crate::lexicon::{GRAMMAR_WORDS, Lexicon};
use crate::token::{Token, TokenKind, tokenize};

/// How deeply phrases may nest (`the box of the box of ...`) before the parser gives up,
/// so that no input can exhaust the stack.
const MAX_DEPTH: usize = 48;

/// Endings that make an unknown word before a noun a new adjective rather than an error.
const ADJECTIVE_ENDINGS: &[&str] = &[
    "ed", "ing", "ite", "ive", "ful", "ous", "al", "ic", "ish", "less", "able", "ible", "ary",
    "ent", "ant", "est",
];

/// Whether an unknown word looks like an adjective: `desired`, `starting`, `favorite`.
pub(crate) fn looks_like_an_adjective(word: &str) -> bool {
    ADJECTIVE_ENDINGS.iter().any(|ending| {
        word.len() >= ending.len() + 2
            && word.ends_with(ending)
            && word.chars().all(char::is_alphabetic)
    })
}

/// Which prepositions belong to a verb rather than to the noun before them.
#[derive(Debug, Clone, Default)]
struct Attachment {
    /// Every preposition but `of`: a new verb's, and `be`'s.
    every: bool,
    /// The prepositions named for the verb in the lexicon.
    named: BTreeSet<String>,
}

impl Attachment {
    fn none() -> Attachment {
        Attachment::default()
    }

    fn every() -> Attachment {
        Attachment { every: true, named: BTreeSet::new() }
    }

    fn named(prepositions: &[String]) -> Attachment {
        Attachment { every: false, named: prepositions.iter().cloned().collect() }
    }

    fn takes(&self, preposition: &str) -> bool {
        self.named.contains(preposition) || (self.every && preposition != "of")
    }

    fn union(&self, other: &Attachment) -> Attachment {
        Attachment {
            every: self.every || other.every,
            named: self.named.union(&other.named).cloned().collect(),
        }
    }
}

/// A verb found at the start of a command or after a subject.
struct FoundVerb {
    name: String,
    new: bool,
    length: usize,
    attachment: Attachment,
}

pub(crate) struct Parser<'a> {
    lexicon: &'a Lexicon,
    sentence: &'a str,
    tokens: Vec<Token>,
    /// Each token's word, lower case; empty for a token that is not a word.
    words: Vec<String>,
    position: usize,
    /// One past the last token that matters: final punctuation and a closing `please` are
    /// left out.
    end: usize,
    depth: usize,
}

impl<'a> Parser<'a> {
    pub(crate) fn new(lexicon: &'a Lexicon, sentence: &'a str) -> Parser<'a> {
        let tokens = tokenize(sentence);
        let words =
            tokens.iter().map(|token| token.word().unwrap_or_default().to_owned()).collect();
        Parser { lexicon, sentence, tokens, words, position: 0, end: 0, depth: 0 }
    }

    pub(crate) fn parse(mut self) -> Result<Frame, ParseError> {
        if self.tokens.is_empty() {
            return Err(ParseError::Empty);
        }
        self.end = self.tokens.len();
        while self.end > 0
            && matches!(self.tokens[self.end - 1].kind, TokenKind::Punctuation('.' | '?' | '!'))
        {
            self.end -= 1;
        }
        if self.end > 0 && self.words[self.end - 1] == "please" {
            self.end -= 1;
            if self.end > 0 && self.tokens[self.end - 1].kind == TokenKind::Punctuation(',') {
                self.end -= 1;
            }
        }
        if self.end > 1 && self.words[0] == "please" {
            self.position = 1;
        }
        if self.position >= self.end {
            return Err(self.error_at(0, "a sentence: a command, a statement or an answer"));
        }
        let message = self.sentence_message()?;
        Ok(Frame { text: self.sentence.trim().to_owned(), message })
    }

    fn sentence_message(&mut self) -> Result<Message, ParseError> {
        let first = self.words[self.position].clone();
        if self.end - self.position == 1 {
            let answer = match first.as_str() {
                "yes" | "yeah" | "yep" => Some(Polarity::Yes),
                "no" | "nope" => Some(Polarity::No),
                _ => None,
            };
            if let Some(answer) = answer {
                return Ok(Message::YesNo(YesNo { answer }));
            }
        }
        if first == "here" {
            return self.here();
        }
        if self.words_are(self.position, &["the", "goal", "is", "that"]) {
            self.position += 4;
            let clause = self.clause_with_subject()?;
            self.finish()?;
            return Ok(Message::GoalStatement(clause));
        }
        if let Some(verb) = self.command_verb() {
            self.position += verb.length;
            let mut clause = Clause::new(verb.name, VerbForm::Base);
            clause.new_verb = verb.new;
            self.complements(&mut clause, &verb.attachment, &Attachment::none(), true)?;
            self.finish()?;
            return Ok(Message::Command(clause));
        }
        let subject = self.reference(&Attachment::none())?;
        if self.at_end() {
            return Ok(Message::Answer(Answer { object: subject }));
        }
        let clause = self.predicate(Some(subject), &Attachment::none())?;
        self.finish()?;
        Ok(Message::Statement(clause))
    }

    /// `Here it is`, `Here they are`, `Here is the box`, `Here's the soda`.
    fn here(&mut self) -> Result<Message, ParseError> {
        self.position += 1;
        let (form, subject) = if let Some(form) = self.be_form(self.position) {
            self.position += 1;
            (form, self.reference(&Attachment::none())?)
        } else {
            let subject = self.reference(&Attachment::none())?;
            let Some(form) = self.be_form(self.position) else {
                return Err(self.error_here("`is` or `are`, as in `Here it is`"));
            };
            self.position += 1;
            (form, subject)
        };
        self.finish()?;
        let mut clause = Clause::new("be", form);
        clause.subject = Some(subject);
        clause.adverb = Some("here".to_owned());
        Ok(Message::Statement(clause))
    }

    /// The verb a command starts with, if the sentence is a command.
    fn command_verb(&self) -> Option<FoundVerb> {
        let first = &self.words[self.position];
        if first.is_empty() || GRAMMAR_WORDS.contains(&first.as_str()) {
            return None;
        }
        let following = self.words_from(self.position);
        if let Some(found) = self.lexicon.verb(&following, |form| form == VerbForm::Base) {
            let verb = self.lexicon.verb_entry(found.verb);
            return Some(FoundVerb {
                name: verb.name.clone(),
                new: false,
                length: found.length,
                attachment: Attachment::named(&verb.prepositions),
            });
        }
        // A word the lexicon does not know, not followed by a verb, is a new verb; so is a
        // noun or an adjective followed by a determiner (`Water the plant`), since a subject
        // is never followed by one.
        let next = self.position + 1;
        let verb_follows = next < self.end
            && (self.tokens[next].kind == TokenKind::ApostropheS || self.starts_verb_phrase(next));
        let unknown = !self.lexicon.knows(first) && first.chars().all(char::is_alphanumeric);
        let determiner_follows = next < self.end
            && ["the", "a", "an", "my", "your", "his", "her", "its", "our", "their"]
                .contains(&self.words[next].as_str());
        let known_but_no_verb = (self.lexicon.noun(first).is_some()
            || self.lexicon.is_adjective(first))
            && !self.lexicon.is_name(first);
        let new_verb = (unknown && !verb_follows) || (known_but_no_verb && determiner_follows);
        new_verb.then(|| FoundVerb {
            name: first.clone(),
            new: true,
            length: 1,
            attachment: Attachment::every(),
        })
    }

    /// A subject and what it does: the clause of a goal or of `until`.
    fn clause_with_subject(&mut self) -> Result<Clause, ParseError> {
        let subject = self.reference(&Attachment::none())?;
        self.predicate(Some(subject), &Attachment::none())
    }

    /// The verb after a subject (or after `that` in a relative clause), and what follows it.
    fn predicate(
        &mut self,
        subject: Option<Reference>,
        outer: &Attachment,
    ) -> Result<Clause, ParseError> {
        let expected_verb = "a verb, such as `is`, `holds` or `heard`";
        let (mut clause, attachment) = if let Some(form) = self.be_form(self.position) {
            self.position += 1;
            let negated = self.accept("not");
            let following = self.words_from(self.position);
            let progressive = self.lexicon.verb(&following, |form| form == VerbForm::Progressive);
            let (mut clause, attachment) = match progressive {
                Some(found) => {
                    self.position += found.length;
                    let verb = self.lexicon.verb_entry(found.verb);
                    let clause = Clause::new(verb.name.clone(), VerbForm::Progressive);
                    (clause, Attachment::named(&verb.prepositions))
                }
                None => {
                    let mut clause = Clause::new("be", form);
                    clause.adjectives = self.predicate_adjectives();
                    (clause, Attachment::every())
                }
            };
            clause.negated = negated;
            (clause, attachment)
        } else if let Some(form) = self.do_form(self.position) {
            self.position += 1;
            let negated = self.accept("not");
            let following = self.words_from(self.position);
            let Some(found) = self.lexicon.verb(&following, |form| form == VerbForm::Base) else {
                return Err(self.error_here("a verb, as in `I don't know`"));
            };
            self.position += found.length;
            let verb = self.lexicon.verb_entry(found.verb);
            let mut clause = Clause::new(verb.name.clone(), form);
            clause.negated = negated;
            (clause, Attachment::named(&verb.prepositions))
        } else {
            let following = self.words_from(self.position);
            let Some(found) = self.lexicon.verb(&following, |form| form != VerbForm::Progressive)
            else {
                return Err(self.error_here(expected_verb));
            };
            self.position += found.length;
            let verb = self.lexicon.verb_entry(found.verb);
            // After a subject the base form is the present: `you see the soda`.
            let form = if found.form == VerbForm::Base { VerbForm::Present } else { found.form };
            (Clause::new(verb.name.clone(), form), Attachment::named(&verb.prepositions))
        };
        clause.subject = subject;
        self.complements(&mut clause, &attachment, outer, false)?;
        if clause.verb == "be" && !has_complement(&clause) {
            return Err(self.error_here("what it is, where it is or what it is like"));
        }
        Ok(clause)
    }

    /// Known adjectives right after `is`, not followed by a noun: `the soda is visible`.
    fn predicate_adjectives(&mut self) -> Vec<String> {
        let mut index = self.position;
        while index < self.end && self.lexicon.is_adjective(&self.words[index]) {
            index += 1;
        }
        let ends_there = index == self.end || !self.is_content(index);
        let none_is_a_noun =
            (self.position..index).all(|i| self.lexicon.noun(&self.words[i]).is_none());
        if index == self.position || !ends_there || !none_is_a_noun {
            return Vec::new();
        }
        let adjectives = self.words[self.position..index].to_vec();
        self.position = index;
        adjectives
    }

    /// The verb's objects, prepositional phrases, adverb, quote and (in a command) `until`
    /// clause, in any order, objects first. `attachment` is the verb's; `outer` says which
    /// prepositions belong to a verb further out (the relative clause of `the box that is in
    /// the kitchen` stops before `to Alice` in `Deliver the box that is in the kitchen to
    /// Alice`).
    fn complements(
        &mut self,
        clause: &mut Clause,
        attachment: &Attachment,
        outer: &Attachment,
        allow_until: bool,
    ) -> Result<(), ParseError> {
        let inner = outer.union(attachment);
        while !self.at_end() {
            match &self.tokens[self.position].kind {
                TokenKind::Quote(text) if clause.quote.is_none() => {
                    clause.quote = Some(text.clone());
                    self.position += 1;
                    continue;
                }
                TokenKind::UnclosedQuote => {
                    return Err(self.error_here("a closing quotation mark"));
                }
                TokenKind::Word(_) => {}
                _ => break,
            }
            let word = self.words[self.position].clone();
            if word == "until" && allow_until {
                self.position += 1;
                let until = self.clause_with_subject()?;
                clause.until = Some(Box::new(until));
                break;
            }
            if let Some((preposition, length)) = self.preposition_at(self.position) {
                let belongs_outside = outer.takes(&preposition)
                    && !attachment.named.contains(&preposition)
                    && has_complement(clause);
                if belongs_outside {
                    break;
                }
                self.position += length;
                let object = self.reference(&inner)?;
                clause.modifiers.push(Modifier { preposition, object });
                continue;
            }
            let is_adverb = self.lexicon.is_adverb(&word) || word == "here" || word == "there";
            if is_adverb && clause.adverb.is_none() {
                clause.adverb = Some(word);
                self.position += 1;
                continue;
            }
            let objects_may_follow = clause.modifiers.is_empty() && clause.quote.is_none();
            if objects_may_follow && self.starts_reference(self.position) {
                if clause.object.is_none() {
                    clause.object = Some(self.reference(&inner)?);
                    continue;
                }
                if clause.recipient.is_none() {
                    // Two objects: the first is the recipient, `Tell Charlie a message`.
                    let second = self.reference(&inner)?;
                    clause.recipient = clause.object.replace(second);
                    continue;
                }
            }
            break;
        }
        Ok(())
    }

    /// A referring expression, with its possessives, prepositional phrases and relative
    /// clause. `stop` holds the prepositions that belong to a verb, not to this phrase.
    fn reference(&mut self, stop: &Attachment) -> Result<Reference, ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error_here("a shorter sentence: its phrases nest too deeply"));
        }
        let mut reference = self.base_reference()?;
        // `Bob's office`, `the robot's box`; after a pronoun `'s` is `is` (`it's here`).
        while reference.pronoun.is_none()
            && self.token_kind_is(self.position, &TokenKind::ApostropheS)
            && self.is_content(self.position + 1)
        {
            self.position += 1;
            let mut owned = Reference::new(Determiner::None);
            self.noun_body(&mut owned)?;
            owned.possessor = Some(Box::new(reference));
            reference = owned;
        }
        let takes_modifiers = reference.noun.is_some()
            || matches!(reference.pronoun.as_deref(), Some("one" | "ones"));
        if takes_modifiers {
            self.noun_modifiers(&mut reference, stop)?;
        }
        self.depth -= 1;
        Ok(reference)
    }

    /// The determiner or pronoun or name a reference starts with, and its noun.
    fn base_reference(&mut self) -> Result<Reference, ParseError> {
        let expected = "a noun phrase, such as `the box`, `Alice` or `it`";
        if self.at_end() || self.tokens[self.position].word().is_none() {
            return Err(self.error_here(expected));
        }
        let word = self.words[self.position].clone();
        let next_is_content = self.is_content(self.position + 1);
        let pronoun = |determiner: Determiner, pronoun: &str| {
            let mut reference = Reference::new(determiner);
            reference.pronoun = Some(pronoun.to_owned());
            reference
        };
        let reference = match word.as_str() {
            "it" => {
                self.position += 1;
                pronoun(Determiner::It, "it")
            }
            "i" | "me" | "you" | "he" | "him" | "she" | "we" | "us" | "they" | "them" => {
                self.position += 1;
                pronoun(Determiner::None, &word)
            }
            "her" if !next_is_content => {
                self.position += 1;
                pronoun(Determiner::None, "her")
            }
            "my" | "your" | "his" | "her" | "its" | "our" | "their" => {
                self.position += 1;
                let owner = match word.as_str() {
                    "my" => "me",
                    "your" => "you",
                    "his" => "him",
                    "its" => "it",
                    "our" => "us",
                    "their" => "them",
                    _ => "her",
                };
                let owner_determiner =
                    if owner == "it" { Determiner::It } else { Determiner::None };
                let mut reference = Reference::new(Determiner::None);
                self.noun_body(&mut reference)?;
                reference.possessor = Some(Box::new(pronoun(owner_determiner, owner)));
                reference
            }
            "this" | "that" | "these" | "those" => {
                self.position += 1;
                let determiner = if matches!(word.as_str(), "this" | "these") {
                    Determiner::This
                } else {
                    Determiner::That
                };
                let mut reference = if next_is_content {
                    let mut reference = Reference::new(determiner);
                    self.noun_body(&mut reference)?;
                    reference
                } else {
                    pronoun(determiner, &word)
                };
                reference.plural |= matches!(word.as_str(), "these" | "those");
                reference
            }
            "the" | "a" | "an" => {
                self.position += 1;
                let determiner = if word == "the" { Determiner::The } else { Determiner::A };
                let mut reference = Reference::new(determiner);
                self.noun_body(&mut reference)?;
                reference
            }
            _ if self.lexicon.is_name(&word) && self.lexicon.noun(&word).is_none() => {
                self.position += 1;
                let mut reference = Reference::new(Determiner::None);
                reference.name = Some(word);
                reference
            }
            _ if self.is_new_name(self.position) => {
                self.position += 1;
                let mut reference = Reference::new(Determiner::None);
                reference.new_words.push(word.clone());
                reference.name = Some(word);
                reference
            }
            _ if self.is_content(self.position) => {
                let mut reference = Reference::new(Determiner::None);
                self.noun_body(&mut reference)?;
                reference
            }
            _ => return Err(self.error_here(expected)),
        };
        Ok(reference)
    }

    /// The words from here to the noun: adjectives and nouns as modifiers, then the noun
    /// (or `one`). The last of them is the noun.
    fn noun_body(&mut self, reference: &mut Reference) -> Result<(), ParseError> {
        let start = self.position;
        while self.is_content(self.position) {
            let word = &self.words[self.position];
            self.position += 1;
            if word == "one" || word == "ones" {
                break;
            }
        }
        if self.position == start {
            return Err(self.error_here("a noun"));
        }
        let head_index = self.position - 1;
        let head = self.words[head_index].clone();
        for index in start..head_index {
            let word = self.words[index].clone();
            if self.lexicon.is_adjective(&word) || self.lexicon.noun(&word).is_some() {
                reference.adjectives.push(word);
            } else if looks_like_an_adjective(&word) {
                reference.new_words.push(word.clone());
                reference.adjectives.push(word);
            } else {
                let expected = format!(
                    "a word I know before \"{}\"; a new word there must look like an adjective \
                     (desired, favorite)",
                    self.text(head_index)
                );
                return Err(self.error_at(index, &expected));
            }
        }
        if head == "one" || head == "ones" {
            reference.plural = head == "ones";
            reference.pronoun = Some("one".to_owned());
        } else if let Some((singular, plural)) = self.lexicon.noun(&head) {
            reference.noun = Some(singular);
            reference.plural = plural;
        } else if self.lexicon.is_adjective(&head) {
            let expected = format!("a noun after \"{}\"", self.text(head_index));
            return Err(self.error_here(&expected));
        } else {
            reference.new_words.push(head.clone());
            reference.noun = Some(head);
        }
        Ok(())
    }

    /// Prepositional phrases and a relative clause after a noun.
    fn noun_modifiers(
        &mut self,
        reference: &mut Reference,
        stop: &Attachment,
    ) -> Result<(), ParseError> {
        while !self.at_end() {
            if let Some((preposition, length)) = self.preposition_at(self.position) {
                if stop.takes(&preposition) {
                    break;
                }
                self.position += length;
                let object = self.reference(stop)?;
                if preposition == "of" && reference.possessor.is_none() {
                    reference.possessor = Some(Box::new(object));
                } else {
                    reference.modifiers.push(Modifier { preposition, object });
                }
                continue;
            }
            let word = self.words[self.position].as_str();
            if matches!(word, "that" | "which" | "who")
                && self.starts_verb_phrase(self.position + 1)
            {
                self.position += 1;
                let clause = self.predicate(None, stop)?;
                reference.relative = Some(Box::new(clause));
            }
            break;
        }
        Ok(())
    }

    /// Whether the token at `index` is a word that can be part of a noun phrase's body: an
    /// adjective, a noun, `one`, or a word the lexicon does not know.
    fn is_content(&self, index: usize) -> bool {
        if index >= self.end || self.tokens[index].word().is_none() {
            return false;
        }
        let word = self.words[index].as_str();
        if word == "one" || word == "ones" {
            return true;
        }
        if GRAMMAR_WORDS.contains(&word) || self.preposition_at(index).is_some() {
            return false;
        }
        if self.lexicon.is_adjective(word) || self.lexicon.noun(word).is_some() {
            return true;
        }
        !self.lexicon.knows(word)
    }

    /// Whether a capitalised unknown word at `index` is a new name: `Dave` in `Give the box
    /// to Dave`.
    fn is_new_name(&self, index: usize) -> bool {
        let word = &self.words[index];
        let capitalised = self.text(index).chars().next().is_some_and(char::is_uppercase);
        capitalised
            && !self.lexicon.knows(word)
            && !GRAMMAR_WORDS.contains(&word.as_str())
            && word.chars().all(char::is_alphabetic)
    }

    /// Whether a reference can start at `index`.
    fn starts_reference(&self, index: usize) -> bool {
        if index >= self.end || self.tokens[index].word().is_none() {
            return false;
        }
        let word = self.words[index].as_str();
        let opens = [
            "it", "i", "me", "you", "he", "him", "she", "her", "we", "us", "they", "them", "my",
            "your", "his", "its", "our", "their", "this", "that", "these", "those", "the", "a",
            "an",
        ];
        opens.contains(&word)
            || self.lexicon.is_name(word)
            || self.is_new_name(index)
            || self.is_content(index)
    }

    /// Whether a verb phrase starts at `index`: a form of `be` or `do`, or a verb.
    fn starts_verb_phrase(&self, index: usize) -> bool {
        if index >= self.end {
            return false;
        }
        self.be_form(index).is_some()
            || self.do_form(index).is_some()
            || self
                .lexicon
                .verb(&self.words_from(index), |form| form != VerbForm::Progressive)
                .is_some()
    }

    fn be_form(&self, index: usize) -> Option<VerbForm> {
        if self.token_kind_is(index, &TokenKind::ApostropheS) {
            return Some(VerbForm::Present);
        }
        match self.words.get(index).filter(|_| index < self.end)?.as_str() {
            "am" | "is" | "are" => Some(VerbForm::Present),
            "was" | "were" => Some(VerbForm::Past),
            _ => None,
        }
    }

    fn do_form(&self, index: usize) -> Option<VerbForm> {
        match self.words.get(index).filter(|_| index < self.end)?.as_str() {
            "do" | "does" => Some(VerbForm::Present),
            "did" => Some(VerbForm::Past),
            _ => None,
        }
    }

    fn preposition_at(&self, index: usize) -> Option<(String, usize)> {
        if index >= self.end {
            return None;
        }
        self.lexicon.preposition(&self.words_from(index))
    }

    /// The lower-case words from `index` to the end (empty strings for other tokens).
    fn words_from(&self, index: usize) -> Vec<&str> {
        self.words.get(index..self.end).unwrap_or_default().iter().map(String::as_str).collect()
    }

    fn words_are(&self, index: usize, expected: &[&str]) -> bool {
        let words = self.words_from(index);
        words.len() >= expected.len() && words.iter().zip(expected).all(|(word, e)| word == e)
    }

    fn token_kind_is(&self, index: usize, kind: &TokenKind) -> bool {
        index < self.end && &self.tokens[index].kind == kind
    }

    /// Takes `word` if it is next.
    fn accept(&mut self, word: &str) -> bool {
        let found = !self.at_end() && self.words[self.position] == word;
        if found {
            self.position += 1;
        }
        found
    }

    fn at_end(&self) -> bool {
        self.position >= self.end
    }

    /// Nothing may follow.
    fn finish(&self) -> Result<(), ParseError> {
        if self.at_end() { Ok(()) } else { Err(self.error_here("the end of the sentence")) }
    }

    /// The token at `index` as written.
    fn text(&self, index: usize) -> &str {
        let span = self.tokens[index].span;
        self.sentence.get(span.start..span.end).unwrap_or_default()
    }

    fn error_here(&self, expected: &str) -> ParseError {
        if self.at_end() {
            let last = self.end.max(1) - 1;
            ParseError::End {
                sentence: self.sentence.to_owned(),
                word: self.text(last).to_owned(),
                span: self.tokens[last].span,
                expected: expected.to_owned(),
            }
        } else {
            self.error_at(self.position, expected)
        }
    }

    fn error_at(&self, index: usize, expected: &str) -> ParseError {
        ParseError::Word {
            sentence: self.sentence.to_owned(),
            word: self.text(index).to_owned(),
            span: self.tokens[index].span,
            expected: expected.to_owned(),
        }
    }
}

/// Whether a clause has anything after its verb.
fn has_complement(clause: &Clause) -> bool {
    clause.object.is_some()
        || !clause.modifiers.is_empty()
        || !clause.adjectives.is_empty()
        || clause.adverb.is_some()
        || clause.quote.is_some()
}

#[cfg(test)]
mod tests {
    use super::looks_like_an_adjective;

    #[test]
    fn new_adjectives_are_told_by_their_endings() {
        for word in ["desired", "starting", "favorite", "expensive", "useful"] {
            assert!(looks_like_an_adjective(word), "{word}");
        }
        for word in ["flurb", "package", "bed", "al", "kitchen", "odd-looking", "red5ed"] {
            assert!(!looks_like_an_adjective(word), "{word}");
        }
    }
}

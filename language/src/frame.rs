//! The frames a sentence is parsed into: plain values, serialisable with serde, and small
//! enough that each field becomes one attribute on the agent's input link (see the crate's
//! documentation for the layout).
//!
//! Every type is a tree: a frame owns its clauses, a clause its references, a reference its
//! possessor, modifiers and relative clause. Nothing is shared and nothing points back, so a
//! frame maps onto working memory as a tree of identifiers.

use serde::{Deserialize, Serialize};

/// What one sentence says: the sentence as typed and its meaning.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Frame {
    /// The sentence as it was given, without surrounding white space.
    pub text: String,
    /// The meaning, by sentence type.
    #[serde(flatten)]
    pub message: Message,
}

/// A sentence's meaning, one variant a sentence type. In JSON the type is the `type` field.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum Message {
    /// An imperative: `Deliver the package to Alice`. The clause has no subject.
    Command(Clause),
    /// A statement of fact: `The red box is in the conference room`, `I don't know`.
    Statement(Clause),
    /// `The goal is that Alice is holding the package`: the clause is the goal.
    GoalStatement(Clause),
    /// A noun phrase on its own, the answer to a question: `The kitchen.`, `The large one`.
    Answer(Answer),
    /// `Yes` or `No`.
    YesNo(YesNo),
}

impl Message {
    /// The sentence type as the frame's `type` names it: `command`, `statement`,
    /// `goal-statement`, `answer` or `yes-no`.
    pub fn kind(&self) -> &'static str {
        match self {
            Message::Command(_) => "command",
            Message::Statement(_) => "statement",
            Message::GoalStatement(_) => "goal-statement",
            Message::Answer(_) => "answer",
            Message::YesNo(_) => "yes-no",
        }
    }
}

/// A verb with its subject and complements: a command, a statement, a goal, a relative clause
/// (whose subject is the noun it describes, so it has none of its own) or an `until` clause.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct Clause {
    /// Who or what does it; none in a command and in a relative clause.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subject: Option<Reference>,
    /// The verb's name in the lexicon (`deliver`, `pick-up`, `hold`), or `be` for `is`,
    /// `are`, `was`: always the base form, lower case.
    pub verb: String,
    /// The form the verb was used in.
    pub verb_form: VerbForm,
    /// The lexicon does not know the verb: a new task, when the sentence is a command.
    #[serde(default, skip_serializing_if = "is_false")]
    pub new_verb: bool,
    /// `I don't know`, `The box is not in the kitchen`.
    #[serde(default, skip_serializing_if = "is_false")]
    pub negated: bool,
    /// A word qualifying the verb: `around` in `Turn around`, `here` in `Here it is`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adverb: Option<String>,
    /// The first of two objects: `Charlie` in `Tell Charlie a message`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recipient: Option<Reference>,
    /// The direct object, or with `be` what the subject is: `the main office` in `The office
    /// of Alice is the main office`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<Reference>,
    /// With `be`, what the subject is like: `visible` in `until the soda is visible`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub adjectives: Vec<String>,
    /// Prepositional phrases that belong to the verb: `to Alice`, `in a location`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub modifiers: Vec<Modifier>,
    /// Quoted text: `Where do you want to go?` in `Ask 'Where do you want to go?'`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quote: Option<String>,
    /// The condition that ends the action: `you see the soda` in `Explore until you see the
    /// soda`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<Box<Clause>>,
}

impl Clause {
    /// A clause of `verb` in `verb_form` and nothing else yet.
    pub fn new(verb: impl Into<String>, verb_form: VerbForm) -> Clause {
        Clause {
            subject: None,
            verb: verb.into(),
            verb_form,
            new_verb: false,
            negated: false,
            adverb: None,
            recipient: None,
            object: None,
            adjectives: Vec::new(),
            modifiers: Vec::new(),
            quote: None,
            until: None,
        }
    }
}

/// The form a verb was used in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VerbForm {
    /// The imperative of a command: `Deliver`, `Turn`.
    Base,
    /// `is`, `are`, `holds`, `see` after a subject, `don't know`.
    Present,
    /// `heard`, `was`, `didn't see`.
    Past,
    /// `is holding`.
    Progressive,
}

impl VerbForm {
    /// The form's name, as in a frame.
    pub fn name(self) -> &'static str {
        match self {
            VerbForm::Base => "base",
            VerbForm::Present => "present",
            VerbForm::Past => "past",
            VerbForm::Progressive => "progressive",
        }
    }
}

/// A referring expression: what the agent resolves to an object (section 3.1 of the paper).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct Reference {
    /// The determiner as written, which gives the reference its cognitive status.
    pub determiner: Determiner,
    /// A pronoun standing for the whole phrase (`it`, `you`, `I`, `this`), or `one` standing
    /// for the noun (`the large one`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pronoun: Option<String>,
    /// A person's name, lower case: `alice`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The words before the noun, in order: adjectives (`red`, `desired`) and nouns used as
    /// modifiers (`conference` in `the conference room`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub adjectives: Vec<String>,
    /// The noun, singular: `package`, `soda` for `sodas`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noun: Option<String>,
    /// The noun (or `ones`, `these`, `those`) was plural.
    #[serde(default, skip_serializing_if = "is_false")]
    pub plural: bool,
    /// The words of this phrase (not of its parts) that the lexicon does not know: new
    /// adjectives, a new noun, a new name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub new_words: Vec<String>,
    /// Whose it is: `Bob` in `Bob's office` and in `the office of Bob`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub possessor: Option<Box<Reference>>,
    /// Prepositional phrases that describe it: `on the desk` in `the box on the desk`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub modifiers: Vec<Modifier>,
    /// A relative clause that describes it: `that is in the kitchen`. Its subject is this
    /// reference, so the clause has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<Box<Clause>>,
}

impl Reference {
    /// A reference with `determiner` and nothing else yet.
    pub fn new(determiner: Determiner) -> Reference {
        Reference {
            determiner,
            pronoun: None,
            name: None,
            adjectives: Vec::new(),
            noun: None,
            plural: false,
            new_words: Vec::new(),
            possessor: None,
            modifiers: Vec::new(),
            relative: None,
        }
    }
}

/// The determiner of a reference, kept as written: reference resolution reads the cognitive
/// status from it (Figure 2 of the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Determiner {
    /// The pronoun `it`: in focus, looked for in the dialogue.
    It,
    /// `this`, `this box`, `these`: activated.
    This,
    /// `that`, `that box`, `those`.
    That,
    /// `the box`: uniquely identifiable.
    The,
    /// `a box`, `an office`: type identifiable, a new representation.
    A,
    /// No determiner: a name (`Alice`), a bare plural (`sodas`), a possessive (`Bob's
    /// office`), or a pronoun other than `it`, `this` and `that`.
    None,
}

impl Determiner {
    /// The determiner's name, as in a frame.
    pub fn name(self) -> &'static str {
        match self {
            Determiner::It => "it",
            Determiner::This => "this",
            Determiner::That => "that",
            Determiner::The => "the",
            Determiner::A => "a",
            Determiner::None => "none",
        }
    }
}

/// A prepositional phrase: `to Alice`, `in the kitchen`, `next to the desk`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct Modifier {
    /// The preposition, its words joined by `-`: `to`, `next-to`, `in-front-of`.
    pub preposition: String,
    /// What it relates to.
    pub object: Reference,
}

/// The answer to a question: a noun phrase on its own.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct Answer {
    /// `the kitchen` in `The kitchen.`, `the large one` in `The large one`.
    pub object: Reference,
}

/// `Yes` or `No`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct YesNo {
    pub answer: Polarity,
}

/// The answer of a `yes-no` frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Polarity {
    Yes,
    No,
}

impl Polarity {
    /// `yes` or `no`.
    pub fn name(self) -> &'static str {
        match self {
            Polarity::Yes => "yes",
            Polarity::No => "no",
        }
    }
}

// serde's `skip_serializing_if` passes the field by reference.
fn is_false(value: &bool) -> bool {
    !*value
}

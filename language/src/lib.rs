//! The instructor's language: the controlled English of the paper, parsed into one semantic
//! frame per sentence.
//!
//! The robot's instructor types sentences (`Deliver the package to Alice`, `The goal is that
//! Alice is holding the package`, `Think of an office of Alice`, `The kitchen.`). This crate
//! turns each into a [`Frame`]: the sentence type, the verb and every referring expression
//! with its determiner kept, since reference resolution reads the cognitive status from it
//! (`it`, `this`, `that`, `the`, `a`, none). It knows no agent: a bridge puts frames on the
//! input link. It does no IO and prints nothing (`language/clippy.toml` enforces it), and a
//! sentence it cannot parse is an error value naming the word it stopped at, never a panic.
//!
//! ```
//! use tern_language::{Determiner, Message, parse};
//!
//! let frame = parse("Deliver the package to Alice").expect("the sentence parses");
//! let Message::Command(command) = &frame.message else { panic!("a command") };
//! assert_eq!(command.verb, "deliver");
//! assert!(command.new_verb);
//! let package = command.object.as_ref().expect("an object");
//! assert_eq!((package.determiner, package.noun.as_deref()), (Determiner::The, Some("package")));
//!
//! let error = parse("Deliver the flurb package").expect_err("flurb is no word");
//! assert_eq!(error.to_string(), r#"I don't understand "flurb" in "Deliver the flurb package""#);
//! ```
//!
//! Words come from a [`Lexicon`]: the one shipped with the crate (`language/lexicon.toml`,
//! embedded) or one read from another file's text. docs/LANGUAGE-ENGLISH.md lists the
//! grammar, the lexicon's format and the rule for words the lexicon lacks.
//!
//! # The frame on the input link
//!
//! A frame is a tree of small named fields, and [`Frame::attributes`] gives it as the tree
//! of attributes and values a bridge puts under the input link, one identifier a tree:
//!
//! ```text
//! ^io.input-link.interaction.message M1
//!   M1 ^type command            # command, statement, goal-statement, answer, yes-no
//!      ^verb deliver            # the lexicon's name of the verb, base form (`be` for is)
//!      ^verb-form base          # base, present, past, progressive
//!      ^new-verb true           # only when the lexicon does not know the verb
//!      ^negated true            # only for `don't`, `not`
//!      ^adverb around           # `Turn around`, `Here it is`
//!      ^subject R0              # statements and goals
//!      ^recipient R3            # `Tell Charlie a message`
//!      ^object R1               # the direct object, or what `be` says the subject is
//!      ^adjective visible       # `until the soda is visible`, one WME each
//!      ^modifier P1             # prepositional phrases of the verb, one WME each
//!      ^quote |Where do you want to go?|
//!      ^until C1                # a clause: ^subject ^verb ^verb-form ^object ...
//!   R1 ^determiner the          # it, this, that, the, a, none
//!      ^pronoun it              # it, you, i, this, that, one (`the large one`), ...
//!      ^name alice
//!      ^adjective red           # in order, one WME each
//!      ^noun package            # singular
//!      ^plural true
//!      ^new-word desired        # words of this phrase the lexicon lacks, one WME each
//!      ^possessor R4            # `Bob's office`, `the office of Bob`
//!      ^modifier P2             # `the box on the desk`
//!      ^relative C2             # `the box that is in the kitchen`: a clause without subject
//!   P1 ^preposition to          # multi-word prepositions joined by `-`: next-to
//!      ^object R2
//! ```
//!
//! An answer is `^type answer ^object R1`, and `Yes` is `^type yes-no ^answer yes`. The
//! JSON form (serde) has the same fields, with lists as arrays under the plural names
//! (`adjectives`, `modifiers`, `new-words`) and the sentence under `text`.

mod error;
mod frame;
mod lexicon;
mod parser;
mod token;
mod tree;

pub use error::ParseError;
pub use frame::{
    Answer, Clause, Determiner, Frame, Message, Modifier, Polarity, Reference, VerbForm, YesNo,
};
pub use lexicon::{Lexicon, LexiconError};
pub use token::Span;
pub use tree::{Attribute, Value};

/// Parses one sentence with the shipped lexicon.
pub fn parse(sentence: &str) -> Result<Frame, ParseError> {
    Lexicon::standard().parse(sentence)
}

impl Lexicon {
    /// Parses one sentence with this lexicon.
    pub fn parse(&self, sentence: &str) -> Result<Frame, ParseError> {
        parser::Parser::new(self, sentence).parse()
    }
}

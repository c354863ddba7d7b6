//! What the parser says when it cannot understand a sentence.
//!
//! The message is the robot's own reply, so it reads as one (`I don't understand "flurb" in
//! "Deliver the flurb package"`) and starts with a capital `I` where other Tern messages
//! start lower case. Every error but [`ParseError::Empty`] names a word of the sentence as
//! written and its byte span, and says what the parser expected there.

use serde::Serialize;

use crate::token::Span;

/// Why a sentence did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ParseError {
    /// The parser stopped at a word (or a mark) it could not fit into the sentence.
    #[error("I don't understand \"{word}\" in \"{sentence}\"")]
    Word {
        sentence: String,
        /// The word as written.
        word: String,
        span: Span,
        /// What the parser expected there, or why the word does not fit.
        expected: String,
    },
    /// The sentence ended where more was needed.
    #[error("I don't understand \"{sentence}\": it stops after \"{word}\"")]
    End {
        sentence: String,
        /// The sentence's last word as written.
        word: String,
        span: Span,
        /// What was needed after it.
        expected: String,
    },
    /// The sentence has nothing in it.
    #[error("there is no sentence to understand")]
    Empty,
}

impl ParseError {
    /// The word the parser stopped at (or after), as written; none for an empty sentence.
    pub fn word(&self) -> Option<&str> {
        match self {
            ParseError::Word { word, .. } | ParseError::End { word, .. } => Some(word),
            ParseError::Empty => None,
        }
    }

    /// The byte span of that word in the sentence.
    pub fn span(&self) -> Option<Span> {
        match self {
            ParseError::Word { span, .. } | ParseError::End { span, .. } => Some(*span),
            ParseError::Empty => None,
        }
    }

    /// What the parser expected at that place, as a phrase (`a noun`).
    pub fn expected(&self) -> Option<&str> {
        match self {
            ParseError::Word { expected, .. } | ParseError::End { expected, .. } => Some(expected),
            ParseError::Empty => None,
        }
    }

    /// The sentence, with a line under the word the parser stopped at and what it expected:
    /// the form the command shows under the message.
    pub fn pointer(&self) -> Option<String> {
        let (sentence, span, expected) = match self {
            ParseError::Word { sentence, span, expected, .. }
            | ParseError::End { sentence, span, expected, .. } => (sentence, span, expected),
            ParseError::Empty => return None,
        };
        let before = sentence.get(..span.start)?.chars().count();
        let width = sentence.get(span.start..span.end)?.chars().count().max(1);
        let (pad, marks) = match self {
            // The sentence ended: point just past its last word.
            ParseError::End { .. } => (before + width, 1),
            _ => (before, width),
        };
        // One line: tabs and line breaks shown as spaces, one for one, so the marks line up.
        let line: String =
            sentence.chars().map(|c| if c.is_whitespace() { ' ' } else { c }).collect();
        Some(format!("{line}\n{}{} {expected}", " ".repeat(pad), "^".repeat(marks)))
    }
}

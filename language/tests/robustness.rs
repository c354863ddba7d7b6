//! Random input never panics the parser, and every error names a word of its input.
//!
//! Three sources: sequences of the lexicon's words mixed with the grammar's words, quotes and
//! punctuation (which reach deep into the grammar), any Unicode text, and any bytes read as
//! UTF-8 with replacement characters. A frame that comes out renders as text and goes
//! through JSON and back unchanged.

use proptest::prelude::*;
use tern_language::{Frame, Lexicon, ParseError};

/// Words of the grammar and marks, beside the lexicon's own.
const GRAMMAR: &[&str] = &[
    "the",
    "a",
    "an",
    "this",
    "that",
    "these",
    "it",
    "you",
    "I",
    "her",
    "his",
    "one",
    "is",
    "are",
    "was",
    "not",
    "don't",
    "does",
    "did",
    "which",
    "who",
    "until",
    "here",
    "yes",
    "no",
    "and",
    "Bob's",
    "it's",
    "'hello there'",
    "'unclosed",
    ".",
    "?",
    ",",
    "!",
    "Dave",
    "flurb",
    "desired",
    "please",
];

fn vocabulary() -> Vec<String> {
    let mut words = Lexicon::standard().words();
    words.extend(GRAMMAR.iter().map(|word| (*word).to_owned()));
    words
}

fn sentence_of_words() -> impl Strategy<Value = String> {
    let words = vocabulary();
    proptest::collection::vec(proptest::sample::select(words), 0..14)
        .prop_map(|words| words.join(" "))
}

/// Parses `sentence` and checks what comes out.
fn check(sentence: &str) -> Result<(), TestCaseError> {
    let first = tern_language::parse(sentence);
    // Deterministic: the same sentence gives the same result.
    prop_assert_eq!(&first, &tern_language::parse(sentence));
    match first {
        Ok(frame) => check_frame(&frame)?,
        Err(ParseError::Empty) => prop_assert!(sentence.trim().is_empty(), "{:?}", sentence),
        Err(error) => {
            let word = error.word().unwrap_or_default();
            let span = error.span().expect("a word's error has a span");
            prop_assert!(!word.is_empty(), "{error} for {sentence:?}");
            prop_assert_eq!(sentence.get(span.start..span.end), Some(word));
            prop_assert!(error.to_string().contains(word), "{error}");
            prop_assert!(error.pointer().is_some(), "{error}");
        }
    }
    Ok(())
}

fn check_frame(frame: &Frame) -> Result<(), TestCaseError> {
    prop_assert!(!frame.to_text().is_empty());
    let json = serde_json::to_string(frame).expect("a frame serialises");
    let back: Frame = serde_json::from_str(&json).expect("a frame's JSON reads back");
    prop_assert_eq!(&back, frame);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn sequences_of_known_words(sentence in sentence_of_words()) {
        check(&sentence)?;
    }

    #[test]
    fn any_text(sentence in any::<String>()) {
        check(&sentence)?;
    }

    #[test]
    fn any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
        check(&String::from_utf8_lossy(&bytes))?;
    }
}

#[test]
fn a_very_deep_sentence_is_an_error_not_a_stack_overflow() {
    let sentence = format!("Find the box{}", " of the box".repeat(5_000));
    let error = tern_language::parse(&sentence).expect_err("too deep");
    assert_eq!(error.word(), Some("the"));
    assert_eq!(error.expected(), Some("a shorter sentence: its phrases nest too deeply"));
}

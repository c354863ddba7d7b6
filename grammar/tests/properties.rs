//! Property tests: the front end never panics, whatever it is given, and whatever it parses
//! without errors prints to text that parses back to the same tree.
//!
//! Two generators: arbitrary bytes (read as UTF-8 with replacement characters), and "token
//! soups", sequences of fragments of the rule language (operators, variables, symbols,
//! strings, comments, braces, commands) glued with random white space, optionally wrapped in
//! `sp {name ...}` so that most of them reach deep into the production grammar. The case
//! counts keep the whole file to a few seconds in a debug build.

use proptest::prelude::*;

#[path = "support/fragments.rs"]
mod fragments;
use fragments::FRAGMENTS;

fn token_soup() -> impl Strategy<Value = String> {
    let fragment = prop::sample::select(FRAGMENTS);
    let separator = prop::sample::select(&[" ", " ", " ", "", "\n"][..]);
    (prop::collection::vec((fragment, separator), 0..60), any::<bool>()).prop_map(
        |(parts, wrap)| {
            let mut text = String::new();
            if wrap {
                text.push_str("sp {soup ");
            }
            for (fragment, separator) in parts {
                text.push_str(fragment);
                text.push_str(separator);
            }
            if wrap {
                text.push_str("\n}\n");
            }
            text
        },
    )
}

/// Parses and renders, which must not panic; and when there is no error, checks the round
/// trip through the printer.
fn check(source: &str) -> Result<(), TestCaseError> {
    let (file, diagnostics) = tern_grammar::parse(source);
    let rendered = tern_grammar::render(&diagnostics, "<soup>", source, false);
    prop_assert_eq!(rendered.is_empty(), diagnostics.is_empty());
    for diagnostic in &diagnostics {
        prop_assert!(!diagnostic.message.is_empty());
        prop_assert!(
            !diagnostic.message.ends_with('.'),
            "message ends with a period: {}",
            diagnostic.message
        );
        for label in &diagnostic.labels {
            prop_assert!(label.span.start <= label.span.end && label.span.end <= source.len());
        }
    }
    // Read one command at a time (`parse` collects these steps), every step gives an item or
    // a problem.
    for (item, diagnostics) in tern_grammar::items(source) {
        prop_assert!(item.is_some() || !diagnostics.is_empty(), "a step gives something");
    }
    let printed = tern_grammar::print_source_file(&file);
    let (reparsed, reparse_diagnostics) = tern_grammar::parse(&printed);
    prop_assert!(
        !reparse_diagnostics.iter().any(|diagnostic| diagnostic.is_error()),
        "the print has errors:\n{}\n{}",
        printed,
        tern_grammar::render(&reparse_diagnostics, "<printed>", &printed, false)
    );
    prop_assert_eq!(file.without_spans(), reparsed.without_spans(), "printed:\n{}", printed);
    Ok(())
}

proptest! {
    // PROPTEST_CASES raises the count for a longer run.
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|cases| cases.parse().ok()).unwrap_or(1000)
    ))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let source = String::from_utf8_lossy(&bytes);
        check(&source)?;
    }

    #[test]
    fn arbitrary_text_never_panics(source in "\\PC{0,200}") {
        check(&source)?;
    }

    #[test]
    fn token_soups_never_panic_and_round_trip(source in token_soup()) {
        check(&source)?;
    }
}

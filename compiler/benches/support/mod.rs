//! What the compiler's and the runtime's network benchmarks share (through `#[path]`): the
//! name filter a `cargo bench -- FILTER` run was given, read before criterion runs so that
//! the setup of large networks is skipped for benchmarks that will not run, and the parsing
//! of generated rules.

use tern_grammar::ast::{Item, Production};

/// Criterion's options that take a value, which is not a filter.
const WITH_VALUE: [&str; 15] = [
    "--warm-up-time",
    "--measurement-time",
    "--sample-size",
    "--profile-time",
    "--save-baseline",
    "--baseline",
    "--baseline-lenient",
    "--load-baseline",
    "--output-format",
    "--color",
    "--plotting-backend",
    "--noise-threshold",
    "--confidence-level",
    "--significance-level",
    "--nresamples",
];

/// The filter given on the command line, if any (criterion's own options and their values
/// skipped).
fn name_filter() -> Option<String> {
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if WITH_VALUE.contains(&arg.as_str()) {
            args.next();
        } else if !arg.starts_with('-') {
            return Some(arg);
        }
    }
    None
}

/// Whether a benchmark id passes the command line's filter. Criterion reads the filter as a
/// regular expression; this reads it as alternatives separated by `|`, each a substring with
/// any `^` and `$` anchors dropped, which agrees for the filters people write (`churn`,
/// `live-add|throughput`, `build/relational/1000$`) and at worst sets up a benchmark
/// criterion then skips.
pub fn wanted(id: &str) -> bool {
    name_filter().is_none_or(|filter| {
        filter
            .split('|')
            .any(|part| id.contains(part.trim_start_matches('^').trim_end_matches('$')))
    })
}

/// The productions of generated rule text, which must parse cleanly and hold nothing else.
pub fn parse_rules(source: &str) -> Vec<Production> {
    let (file, diagnostics) = tern_grammar::parse(source);
    assert!(diagnostics.is_empty(), "the generated rules must parse cleanly");
    file.items
        .into_iter()
        .map(|item| match item {
            Item::Production(production) => production,
            other => panic!("the generated text holds only productions, not {other:?}"),
        })
        .collect()
}

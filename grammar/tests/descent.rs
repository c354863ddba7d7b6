//! The two readings of a production body agree: the recursive-descent reader that goes first
//! (grammar/src/fast.rs) and lalrpop's parser, which reports the syntax errors. For every
//! body, both must give the same tree, spans included, and the same diagnostics.
//!
//! The bodies are every production of every `.soar` file in the repository, each also broken
//! in small ways (a token left out, doubled, or replaced), since the readings must agree most
//! of all where a body stops being well formed; and random token soups.

// The library does no IO; its tests read their data from disk.
#![allow(clippy::disallowed_methods, reason = "tests read the repository's rule files")]

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use tern_grammar::ast::Item;

#[path = "support/fragments.rs"]
mod fragments;
use fragments::FRAGMENTS;

/// Both readings of `body`, which starts at byte `base` of its file, as text.
fn readings(body: &str, base: usize) -> (String, String) {
    let descent = tern_grammar::parse_production_body(body, base);
    let tables = tern_grammar::parse_production_body_by_tables(body, base);
    (format!("{descent:#?}"), format!("{tables:#?}"))
}

/// Fails with the first lines where the two readings differ, not both whole trees.
fn assert_same(body: &str, base: usize, place: &Path) {
    let (descent, tables) = readings(body, base);
    if descent == tables {
        return;
    }
    let (descent, tables): (Vec<&str>, Vec<&str>) =
        (descent.lines().collect(), tables.lines().collect());
    let first = descent
        .iter()
        .zip(&tables)
        .position(|(a, b)| a != b)
        .unwrap_or(descent.len().min(tables.len()));
    let from = first.saturating_sub(12);
    panic!(
        "{}: the readings of {body:?} differ at line {first}\n--- descent:\n{}\n--- tables:\n{}",
        place.display(),
        descent[from..(first + 6).min(descent.len())].join("\n"),
        tables[from..(first + 6).min(tables.len())].join("\n"),
    );
}

fn rule_files(directory: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(directory) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if path.is_dir() {
            if name != "target" && name != ".git" && name != "node_modules" {
                rule_files(&path, found);
            }
        } else if path.extension().is_some_and(|extension| extension == "soar") {
            found.push(path);
        }
    }
}

/// Every production body of the repository's rule files, with where it starts in its file.
fn corpus() -> Vec<(PathBuf, usize, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    rule_files(&root, &mut files);
    files.sort();
    let mut bodies = Vec::new();
    for path in files {
        let Ok(source) = std::fs::read_to_string(&path) else { continue };
        for (item, _) in tern_grammar::items(&source) {
            let Some(Item::Production(production)) = item else { continue };
            let text = &source[production.span.start..production.span.end];
            let (Some(open), Some(close)) = (text.find('{'), text.rfind('}')) else { continue };
            let base = production.span.start + open + 1;
            bodies.push((
                path.clone(),
                base,
                source[base..production.span.start + close].to_string(),
            ));
        }
    }
    bodies
}

#[test]
fn every_production_of_the_repository_reads_the_same_both_ways() {
    let bodies = corpus();
    assert!(bodies.len() > 500, "the corpus has {} bodies", bodies.len());
    for (path, base, body) in &bodies {
        assert_same(body, *base, path);
    }
}

/// What a broken token is replaced with.
const REPLACEMENTS: &[&str] = &[
    "(", ")", "{", "}", "^", "-", "+", "-->", "<x>", "state", "5", "<<", ">>", ".", "=", ",", "@",
    "\"doc\"",
];

#[test]
fn broken_productions_read_the_same_both_ways() {
    let bodies = corpus();
    let mut cases = 0;
    // Every tenth body: enough for each shape of rule the repository has.
    for (path, base, body) in bodies.iter().step_by(10) {
        let tokens = tern_grammar::lexer::lex(body, *base).tokens;
        // About a dozen places in each, spread over the body: a broken body costs lalrpop's
        // error recovery, which is slow in a debug build.
        let step = (tokens.len() / 12).max(1);
        for (index, (start, _, end)) in tokens.iter().enumerate().step_by(step) {
            let (start, end) = (start - base, end - base);
            let mut variants = vec![
                format!("{} {}", &body[..start], &body[end..]),
                format!("{} {}", &body[..end], &body[start..]),
            ];
            let replacement = REPLACEMENTS[index % REPLACEMENTS.len()];
            variants.push(format!("{} {replacement} {}", &body[..start], &body[end..]));
            for variant in variants {
                assert_same(&variant, *base, path);
                cases += 1;
            }
        }
    }
    assert!(cases > 1000, "{cases} broken bodies");
}

fn body_soup() -> impl Strategy<Value = String> {
    // The fragments of the other property tests, with more of the shapes a rule is made of.
    let shapes = &["(state <s>", "(<s>", "^name", "^operator <o> +", "(+", "(<s> ^a <x>)", "-->"];
    let fragment = prop::sample::select([FRAGMENTS, &shapes[..]].concat());
    let name = prop::sample::select(&["soup", "soup \"doc\"", "soup :o-support", "<v>", "7"][..]);
    (name, prop::collection::vec(fragment, 0..40))
        .prop_map(|(name, parts)| format!("{name} {}", parts.join(" ")))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|cases| cases.parse().ok()).unwrap_or(1000)
    ))]

    #[test]
    fn token_soups_read_the_same_both_ways(body in body_soup()) {
        let (descent, tables) = readings(&body, 3);
        prop_assert_eq!(descent, tables);
    }
}

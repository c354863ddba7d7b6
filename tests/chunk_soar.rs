//! Tern's learned rules against Soar 9.6.3's, as printed text.
//!
//! For every chunking fixture (`tests/fixtures/ebc/NAME.soar`, `tests/fixtures/chunks/NAME.soar`)
//! the chunks Soar learns from it were recorded, with `print --full --chunks`, into
//! `tests/fixtures/FOLDER/soar/NAME.txt` by tests/fixtures/record_soar_chunks.py (which needs
//! Soar; this test does not). Tern runs each fixture and prints its chunks the same way; the
//! text must be Soar's exactly. The fixtures where it is not yet are listed in `NOT_EXACT`,
//! with the reason: for those the chunks must still be Soar's up to variable names, condition
//! order and the numbers in their names, and the test fails when one of them becomes exact,
//! so that the list stays true. The chunks of conformance cases 07, 08 and 14 (recorded in
//! their `expected.txt`) are checked exactly too.

#[path = "support/fixtures.rs"]
#[allow(dead_code, reason = "only the fixture list is used here")]
mod fixture_files;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

/// Fixtures whose chunks are Soar's only up to renaming and order, with why.
const NOT_EXACT: &[(&str, &str)] = &[];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The `.soar` fixtures of `tests/fixtures/FOLDER`, sorted by name.
fn fixtures(folder: &str) -> Vec<PathBuf> {
    fixture_files::fixtures(root(), folder).into_iter().map(|(_, path, _)| path).collect()
}

/// The `sp {chunk...}` blocks of a printout, each with its closing brace.
fn chunk_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if current.is_none() && (line.starts_with("sp {chunk")) {
            current = Some(String::new());
        }
        if let Some(block) = current.as_mut() {
            block.push_str(line);
            block.push('\n');
            if line == "}" {
                blocks.push(current.take().expect("a block is being read"));
            }
        }
    }
    blocks
}

/// Sources a file in a fresh session and returns the session and the chunks it prints.
fn learned(path: &Path) -> (Session, Vec<String>) {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    session.source_path(path).expect("the file sources");
    buffer.lock().unwrap().clear();
    session.source_text(&SourceText {
        name: "<chunks>".into(),
        text: "print --full --chunks\n".into(),
    });
    let printed = String::from_utf8(std::mem::take(&mut *buffer.lock().unwrap()))
        .expect("the output is UTF-8");
    (session, chunk_blocks(&printed))
}

/// A chunk's name without its numbers (`chunk*tie*evaluate*left*t1-2` is
/// `chunk*tie*evaluate*left`).
fn stem(name: &str) -> &str {
    match name.rfind("*t") {
        Some(at) if name[at + 2..].chars().all(|c| c.is_ascii_digit() || c == '-') => &name[..at],
        _ => name,
    }
}

/// Soar's chunks and Tern's are the same rules up to variable names, condition order and the
/// numbers in their names: each of Soar's is equivalent to one of Tern's with the same stem.
fn check_equivalent(label: &str, session: &mut Session, soar: &[String], tern: &[String]) {
    assert_eq!(soar.len(), tern.len(), "{label}: as many chunks as Soar learns");
    let mut lowered = |text: &str| {
        let (production, diagnostics) = tern_grammar::parse_production(text);
        let production =
            production.unwrap_or_else(|| panic!("{label}: the chunk parses: {diagnostics:?}"));
        let name = production.name.text.to_string();
        let (rule, diagnostics) = session.agent_mut().lower(&production);
        let rule = rule.unwrap_or_else(|| panic!("{label}: the chunk checks: {diagnostics:?}"));
        (name, rule)
    };
    let mut ours: Vec<(String, tern_compiler::ir::Rule)> =
        tern.iter().map(|text| lowered(text)).collect();
    for text in soar {
        let (name, rule) = lowered(text);
        let found = ours.iter().position(|(our_name, our_rule)| {
            stem(our_name) == stem(&name) && tern_compiler::equivalence::equivalent(our_rule, &rule)
        });
        let Some(found) = found else {
            panic!(
                "{label}: Tern learned no rule like Soar's\n{text}\nTern learned:\n{}",
                tern.join("\n")
            )
        };
        ours.remove(found);
    }
}

#[test]
fn the_chunking_fixtures_learn_soars_chunks_as_soar_prints_them() {
    let mut exact = 0;
    for folder in ["ebc", "chunks"] {
        let paths = fixtures(folder);
        assert!(paths.len() >= 10, "{folder}: the fixtures are there");
        for path in paths {
            let name = path.file_stem().and_then(|stem| stem.to_str()).expect("a UTF-8 name");
            let label = format!("{folder}/{name}");
            let recorded = root().join(format!("tests/fixtures/{folder}/soar/{name}.txt"));
            let soar_text = std::fs::read_to_string(&recorded).unwrap_or_else(|_| {
                panic!("{label}: Soar's chunks are recorded (tests/fixtures/record_soar_chunks.py)")
            });
            let soar = chunk_blocks(&soar_text);
            let (mut session, tern) = learned(&path);
            let not_exact = NOT_EXACT.iter().find(|(listed, _)| *listed == label);
            match not_exact {
                None => {
                    assert_eq!(
                        tern.join("\n"),
                        soar.join("\n"),
                        "{label}: Tern's chunks (left) print as Soar's (right)"
                    );
                    exact += 1;
                }
                Some((_, reason)) => {
                    assert_ne!(
                        tern, soar,
                        "{label} now prints Soar's chunks exactly: take it off NOT_EXACT ({reason})"
                    );
                    check_equivalent(&label, &mut session, &soar, &tern);
                }
            }
        }
    }
    assert!(exact >= 30, "most fixtures print Soar's chunks exactly ({exact})");
}

#[test]
fn the_chunking_conformance_cases_print_soars_chunks() {
    for case in ["07-tie-chunking", "08-opnochange-result", "14-lookahead"] {
        let dir = root().join("tests/conformance").join(case);
        let expected =
            std::fs::read_to_string(dir.join("expected.txt")).expect("the case has expected.txt");
        let soar = chunk_blocks(&expected);
        assert!(!soar.is_empty(), "{case}: Soar learned chunks");
        // The driver prints the chunks itself; the printout after it is the same.
        let (_, tern) = learned(&dir.join("run.soar"));
        assert_eq!(tern.join("\n"), soar.join("\n"), "{case}: Tern's chunks (left) as Soar's");
    }
}

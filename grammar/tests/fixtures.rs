//! The data-driven tests: one snapshot per fixture under `tests/fixtures/`.
//!
//! * `tests/fixtures/parse/*.soar` must parse without errors; the snapshot is the canonical
//!   print of the syntax tree.
//! * `tests/fixtures/errors/*.soar` must report at least one diagnostic; the snapshot is the
//!   rendered diagnostics (colour off) and the items that still loaded.
//!
//! Every snapshot has a `----- SOURCE` and a `----- OUTPUT` section. Every fixture also
//! survives the round trip parse, print, parse (equal up to spans). See tests/README.md for
//! how to add a case.

// The library does no IO; its tests read their data from disk.
#![allow(clippy::disallowed_methods, reason = "tests read fixtures from disk")]

use std::path::{Path, PathBuf};

use tern_grammar::ast::{Item, SourceFile};

#[path = "../../tests/support/fixtures.rs"]
mod support;

use support::snapshot_text;

fn assert_fixture_snapshot(area: &str, name: &str, path: &Path, text: &str) {
    let snapshots = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    support::assert_fixture_snapshot(&snapshots, area, name, path, text);
}

fn fixtures(area: &str) -> Vec<(String, PathBuf, String)> {
    support::fixtures(&Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), area)
}

fn item_label(item: &Item) -> String {
    match item {
        Item::Production(production) => format!("sp {}", production.name.text),
        Item::SmemAdd(smem) => format!("smem --add ({} objects)", smem.objects.len()),
        Item::Command(command) => format!("command {}", command.name.text),
    }
}

fn assert_round_trip(name: &str, file: &SourceFile) {
    let printed = tern_grammar::print_source_file(file);
    let (reparsed, diagnostics) = tern_grammar::parse(&printed);
    assert!(
        !diagnostics.iter().any(|diagnostic| diagnostic.is_error()),
        "the print of {name} has errors:\n{}\n{printed}",
        tern_grammar::render(&diagnostics, "<printed>", &printed, false)
    );
    assert_eq!(file.without_spans(), reparsed.without_spans(), "round trip of {name}:\n{printed}");
    assert_eq!(
        tern_grammar::print_source_file(&reparsed),
        printed,
        "the print of {name} is not stable"
    );
}

#[test]
fn parse_fixtures() {
    let fixtures = fixtures("parse");
    assert!(fixtures.len() >= 10, "found only {} parse fixtures", fixtures.len());
    for (name, path, source) in fixtures {
        let (file, diagnostics) = tern_grammar::parse(&source);
        assert!(
            !diagnostics.iter().any(|diagnostic| diagnostic.is_error()),
            "{name} has errors:\n{}",
            tern_grammar::render(&diagnostics, &path.display().to_string(), &source, false)
        );
        let mut output = tern_grammar::print_source_file(&file);
        if !diagnostics.is_empty() {
            output.push_str("----- WARNINGS\n");
            output.push_str(&tern_grammar::render(
                &diagnostics,
                &format!("{name}.soar"),
                &source,
                false,
            ));
        }
        assert_fixture_snapshot("parse", &name, &path, &snapshot_text(&source, &output));
        assert_round_trip(&name, &file);
    }
}

#[test]
fn error_fixtures() {
    let fixtures = fixtures("errors");
    assert!(fixtures.len() >= 25, "found only {} error fixtures", fixtures.len());
    for (name, path, source) in fixtures {
        let (file, diagnostics) = tern_grammar::parse(&source);
        assert!(!diagnostics.is_empty(), "{name} reports nothing");
        let mut output =
            tern_grammar::render(&diagnostics, &format!("{name}.soar"), &source, false);
        output.push_str("----- LOADED\n");
        for item in &file.items {
            output.push_str(&item_label(item));
            output.push('\n');
        }
        assert_fixture_snapshot("errors", &name, &path, &snapshot_text(&source, &output));
        assert_round_trip(&name, &file);
    }
}

#[test]
fn a_file_read_one_command_at_a_time_gives_each_item_with_its_own_problems() {
    let source = "echo first\nsp {broken (state <s>) --> (<s> ^a }\nsp {good (state <s>) --> (<s> ^b 1)}\n}\necho last\n";
    let steps: Vec<(Option<String>, Vec<String>)> = tern_grammar::items(source)
        .map(|(item, diagnostics)| {
            let messages = diagnostics.into_iter().map(|d| d.message).collect();
            (item.as_ref().map(item_label), messages)
        })
        .collect();
    let labels: Vec<Option<&str>> = steps.iter().map(|(label, _)| label.as_deref()).collect();
    assert_eq!(
        labels,
        [Some("command echo"), None, Some("sp good"), Some("command echo")],
        "steps: {steps:?}"
    );
    assert!(steps[0].1.is_empty() && steps[2].1.is_empty(), "steps: {steps:?}");
    assert!(!steps[1].1.is_empty(), "the broken rule brings its errors: {steps:?}");
    // The stray `}` is found on the way to the last command, and comes with it.
    assert_eq!(steps[3].1, ["unmatched `}`"], "steps: {steps:?}");
}

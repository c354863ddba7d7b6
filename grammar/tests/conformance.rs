//! The conformance suite's rule files, read by the front end: every `agent.soar` and
//! `run.soar` parses without a single diagnostic, every `agent.soar` survives a round trip
//! through the printer, and the suite is still the copy of `../shared/conformance` it was
//! made from.

// The library does no IO; its tests read their data from disk.
#![allow(clippy::disallowed_methods, reason = "tests read fixtures from disk")]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn repository_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("grammar/ is inside the repository")
        .to_path_buf()
}

fn conformance_files(name: &str) -> Vec<PathBuf> {
    let suite = repository_root().join("tests/conformance");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&suite)
        .expect("tests/conformance exists")
        .map(|entry| entry.expect("readable directory entry").path().join(name))
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    files
}

#[test]
fn every_agent_and_driver_parses_without_diagnostics() {
    let files: Vec<PathBuf> =
        conformance_files("agent.soar").into_iter().chain(conformance_files("run.soar")).collect();
    assert!(files.len() >= 32, "expected 16 agents and 16 drivers, found {} files", files.len());
    for path in files {
        let source = std::fs::read_to_string(&path).expect("conformance files are UTF-8");
        let (file, diagnostics) = tern_grammar::parse(&source);
        let name = path.display().to_string();
        assert!(
            diagnostics.is_empty(),
            "{name} has diagnostics:\n{}",
            tern_grammar::render(&diagnostics, &name, &source, false)
        );
        assert!(!file.items.is_empty(), "{name} has no items");
    }
}

#[test]
fn every_agent_survives_a_round_trip_through_the_printer() {
    for path in conformance_files("agent.soar") {
        let source = std::fs::read_to_string(&path).expect("conformance files are UTF-8");
        let (file, _) = tern_grammar::parse(&source);
        let printed = tern_grammar::print_source_file(&file);
        let (reparsed, diagnostics) = tern_grammar::parse(&printed);
        let name = path.display().to_string();
        assert!(
            diagnostics.is_empty(),
            "the print of {name} has diagnostics:\n{}\n{printed}",
            tern_grammar::render(&diagnostics, "<printed>", &printed, false)
        );
        assert_eq!(
            file.without_spans(),
            reparsed.without_spans(),
            "round trip of {name}:\n{printed}"
        );
        // Printing is stable: the print of the print is the print.
        assert_eq!(tern_grammar::print_source_file(&reparsed), printed, "second print of {name}");
    }
}

/// Every file under `root`, by relative path, with its bytes.
fn file_tree(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut pending = vec![root.to_path_buf()];
    while let Some(directory) = pending.pop() {
        for entry in std::fs::read_dir(&directory).expect("readable directory") {
            let path = entry.expect("readable directory entry").path();
            if path.is_dir() {
                pending.push(path);
            } else {
                let relative = path.strip_prefix(root).expect("under the root").to_path_buf();
                files.insert(relative, std::fs::read(&path).expect("readable file"));
            }
        }
    }
    files
}

#[test]
fn the_suite_is_an_unchanged_copy_of_the_shared_one() {
    let shared = repository_root().join("../shared/conformance");
    if !shared.is_dir() {
        // A clone without the shared folder beside it has only the copy to test with.
        return;
    }
    let copy = file_tree(&repository_root().join("tests/conformance"));
    let original = file_tree(&shared);
    let copy_names: Vec<&PathBuf> = copy.keys().collect();
    let original_names: Vec<&PathBuf> = original.keys().collect();
    assert_eq!(
        copy_names, original_names,
        "tests/conformance and ../shared/conformance hold different files"
    );
    for (name, bytes) in &original {
        assert!(
            copy[name] == *bytes,
            "tests/conformance/{} differs from the shared copy",
            name.display()
        );
    }
}

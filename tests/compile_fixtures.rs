//! The compiler's data-driven tests: one snapshot per fixture, built with the code `tern
//! compile` runs.
//!
//! * `tests/fixtures/rete/*.soar` must compile without errors; the snapshot is the network's
//!   text dump (and any warnings or notes). An `excise NAME` command in the file takes the rule
//!   out at that point: the snapshot then shows the network before it, the nodes the excise
//!   removed, and the network after it.
//! * `tests/fixtures/semantic/*.soar` must report at least one diagnostic; the snapshot is the
//!   rendered diagnostics (colour off) and the rules that still loaded.
//!
//! Every conformance agent must compile with no error as well. See tests/README.md for how to
//! add a case.

use std::path::{Path, PathBuf};

use tern::compile_cmd::{Compilation, ItemOutcome, describe_excised};
use tern_compiler::network::NodeKind;
use tern_grammar::Diagnostic;
use tern_grammar::ast::Item;
use tern_session::SourceText;

#[path = "support/fixtures.rs"]
mod support;

use support::snapshot_text;

fn assert_fixture_snapshot(area: &str, name: &str, path: &Path, text: &str) {
    let snapshots = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    support::assert_fixture_snapshot(&snapshots, area, name, path, text);
}

fn fixtures(area: &str) -> Vec<(String, PathBuf, String)> {
    support::fixtures(Path::new(env!("CARGO_MANIFEST_DIR")), area)
}

/// Loads a fixture item by item. Without excises the output is the final network's dump; with
/// them, the network before the first excise, each excise with what it removed and the network
/// after it, and the network at the end of the file if rules came after the last excise.
fn compile_fixture(name: &str, text: &str, out: &mut String) -> (Compilation, Vec<Diagnostic>) {
    let source = SourceText { name: format!("{name}.soar"), text: text.to_owned() };
    let (file, mut diagnostics) = tern_grammar::parse(text);
    let mut compilation = Compilation::new();
    let mut sections: Vec<(String, String)> = Vec::new();
    let mut changed_since_dump = false;
    for item in &file.items {
        let is_excise = matches!(item, Item::Command(command) if command.name.text == "excise");
        if is_excise && changed_since_dump {
            let heading =
                if sections.is_empty() { "before the first excise" } else { "after more rules" };
            sections.push((heading.to_owned(), compilation.dump()));
        }
        match compilation.load_item(item, &source, &mut diagnostics) {
            ItemOutcome::Excised(excised) => {
                let removed: Vec<String> = excised
                    .iter()
                    .map(|removed| {
                        format!("excise {}: {}", removed.rule.name, describe_excised(removed))
                    })
                    .collect();
                sections.push((removed.join("\n=== "), compilation.dump()));
                changed_since_dump = false;
            }
            _ => changed_since_dump = true,
        }
    }
    if changed_since_dump || sections.is_empty() {
        sections.push(("at the end of the file".to_owned(), compilation.dump()));
    }
    diagnostics
        .sort_by_key(|diagnostic| diagnostic.primary_span().map_or(usize::MAX, |span| span.start));
    out.push_str(&tern_grammar::render(&diagnostics, &source.name, text, false));
    if let [(_, dump)] = sections.as_slice() {
        out.push_str(dump);
    } else {
        for (heading, dump) in &sections {
            out.push_str(&format!("=== {heading}\n{dump}"));
        }
    }
    (compilation, diagnostics)
}

#[test]
fn rete_fixtures() {
    let fixtures = fixtures("rete");
    assert!(fixtures.len() >= 10, "the rete fixtures are missing");
    for (name, path, source) in fixtures {
        let mut output = String::new();
        let (compilation, diagnostics) = compile_fixture(&name, &source, &mut output);
        let errors: Vec<&Diagnostic> = diagnostics.iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "rete/{name}.soar has errors:\n{output}");
        assert!(
            compilation.network().production_count() > 0,
            "rete/{name}.soar leaves no production in the network"
        );
        assert_fixture_snapshot("rete", &name, &path, &snapshot_text(&source, &output));
    }
}

#[test]
fn semantic_fixtures() {
    let fixtures = fixtures("semantic");
    assert!(fixtures.len() >= 15, "the semantic fixtures are missing");
    for (name, path, source) in fixtures {
        let mut output = String::new();
        let source_text = SourceText { name: format!("{name}.soar"), text: source.clone() };
        let mut compilation = Compilation::new();
        let summary = compilation.load(&source_text);
        assert!(!summary.diagnostics.is_empty(), "semantic/{name}.soar reports nothing");
        output.push_str(&tern_grammar::render(
            &summary.diagnostics,
            &source_text.name,
            &source,
            false,
        ));
        output.push_str("----- LOADED\n");
        let network = compilation.network();
        let mut loaded: Vec<(u32, &str)> = network
            .productions()
            .map(|(_, production)| {
                (network.node(production.node).serial, production.rule.name.as_str())
            })
            .collect();
        loaded.sort();
        for (_, rule) in loaded {
            output.push_str(&format!("sp {rule}\n"));
        }
        assert_fixture_snapshot("semantic", &name, &path, &snapshot_text(&source, &output));
    }
}

/// Every agent of the conformance suite compiles into one network with no error, and every
/// rule in it ends at a production node.
#[test]
fn conformance_agents_compile() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance");
    let mut agents: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("the conformance suite is there")
        .map(|entry| entry.expect("readable directory entry").path().join("agent.soar"))
        .filter(|path| path.is_file())
        .collect();
    agents.sort();
    assert!(agents.len() >= 16, "conformance agents are missing: {agents:?}");
    for path in agents {
        let text = std::fs::read_to_string(&path).expect("agents are UTF-8");
        let source = SourceText { name: path.display().to_string(), text };
        let mut compilation = Compilation::new();
        let summary = compilation.load(&source);
        let errors: Vec<&Diagnostic> =
            summary.diagnostics.iter().filter(|diagnostic| diagnostic.is_error()).collect();
        assert!(
            errors.is_empty(),
            "{} does not compile:\n{}",
            source.name,
            tern_grammar::render(&summary.diagnostics, &source.name, &source.text, false)
        );
        assert!(summary.added > 0, "{} has no rules", source.name);
        let network = compilation.network();
        for (_, production) in network.productions() {
            assert!(
                matches!(network.node(production.node).kind, NodeKind::Production(_)),
                "{}: {} does not end at a production node",
                source.name,
                production.rule.name
            );
        }
    }
}

/// The command itself: exit codes, the dump and DOT on stdout, diagnostics on stderr.
#[test]
fn tern_compile_reports_and_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = |args: &[&str]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_tern"))
            .args(["--color", "never", "compile"])
            .args(args)
            .current_dir(root)
            .output()
            .expect("tern runs");
        let stdout = String::from_utf8(output.stdout).expect("UTF-8 output");
        let stderr = String::from_utf8(output.stderr).expect("UTF-8 diagnostics");
        (output.status.code(), stdout, stderr)
    };
    let (code, stdout, stderr) = run(&["--dot", "tests/fixtures/rete/negations.soar"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.starts_with("digraph rete {"), "{stdout}");
    assert!(stderr.contains("4 rules compiled into 4 productions"), "{stderr}");
    let (code, stdout, _) = run(&["--network", "tests/fixtures/rete/negations.soar"]);
    assert_eq!(code, Some(0));
    assert!(stdout.starts_with("network: 4 productions, 12 beta nodes"), "{stdout}");
    let (code, stdout, stderr) = run(&["tests/fixtures/semantic/unknown-function.soar"]);
    assert_eq!(code, Some(1), "an error fails the run");
    assert!(stdout.is_empty(), "nothing is printed without --network or --dot");
    assert!(stderr.contains("[E1006] Error: no RHS function is named `wirte`"), "{stderr}");
    let (code, _, stderr) = run(&["tests/fixtures/rete/no-such-file.soar"]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("no such file"), "{stderr}");
    let (code, _, stderr) = run(&["--network", "--dot", "tests/fixtures/rete/negations.soar"]);
    assert_eq!(code, Some(2), "the two outputs exclude each other: {stderr}");
}

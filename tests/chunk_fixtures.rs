//! Learned chunks as snapshots: each `tests/fixtures/chunks/NAME.soar` is an agent with its own
//! `chunk` settings and `run` commands, sourced as `tern run` sources it. The snapshot
//! `tests/snapshots/chunks-NAME.snap` holds the fixture, what the run printed (the watch-1
//! trace, the agent's writes, the `Learned` lines and the replies) and the learned chunks as
//! `print --full --chunks` prints them. Each fixture's header says what its chunks must show;
//! tests/chunk_round_trip.rs reloads the same chunks. See tests/README.md for how to add a case.
//!
//! The unit agents of explanation-based chunking, one a component of Soar's manual (chapter 4:
//! literalization, constraints, rule formation, ...), live in `tests/fixtures/ebc/` and are
//! snapshotted the same way as `tests/snapshots/ebc-NAME.snap`.

#[path = "support/fixtures.rs"]
#[allow(dead_code, reason = "only the fixture list is used here")]
mod fixture_files;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{OutputFormat, Session, SessionOptions, SharedOutput, SourceText};

/// The `.soar` fixtures of `tests/fixtures/FOLDER`, sorted by name.
fn fixtures(folder: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    fixture_files::fixtures(root, folder).into_iter().map(|(_, path, _)| path).collect()
}

/// Takes what was written to the buffer so far.
fn take(buffer: &Arc<Mutex<Vec<u8>>>) -> String {
    let bytes = std::mem::take(&mut *buffer.lock().unwrap());
    String::from_utf8(bytes).expect("the output is UTF-8")
}

#[test]
fn learned_chunks_match_their_snapshots() {
    let paths = fixtures("chunks");
    assert!(paths.len() >= 10, "there are at least ten chunking fixtures");
    check_snapshots(paths, "chunks");
}

#[test]
fn the_unit_agents_of_explanation_based_chunking_learn_soars_chunks() {
    let paths = fixtures("ebc");
    assert!(paths.len() >= 5, "there is a unit agent a component");
    check_snapshots(paths, "ebc");
}

/// Runs each fixture and checks its snapshot, `PREFIX-NAME`.
fn check_snapshots(paths: Vec<PathBuf>, prefix: &str) {
    for path in paths {
        let name = path.file_stem().and_then(|stem| stem.to_str()).expect("a UTF-8 name");
        let source = std::fs::read_to_string(&path).expect("the fixture is readable");
        let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
        let output: SharedOutput = buffer.clone();
        let mut session =
            Session::new(output.clone(), SessionOptions::default()).with_errors(output);
        session.source_path(&path).expect("the fixture sources");
        assert!(!session.had_errors(), "{name}: the fixture loads and runs without an error");
        assert!(session.agent().is_halted(), "{name}: the agent halts by itself");
        let run = take(&buffer);
        session.source_text(&SourceText {
            name: "<chunks>".into(),
            text: "print --full --chunks\n".into(),
        });
        let chunks = take(&buffer);
        let mut text = String::from("----- SOURCE\n");
        text.push_str(&source);
        if !source.ends_with('\n') {
            text.push('\n');
        }
        text.push_str("----- OUTPUT\n");
        text.push_str(run.trim_start_matches('\n'));
        text.push_str("----- CHUNKS\n");
        text.push_str(if chunks.trim().is_empty() { "(none)\n" } else { &chunks });
        let mut settings = insta::Settings::clone_current();
        settings.set_snapshot_path("snapshots");
        settings.set_prepend_module_to_snapshot(false);
        settings.set_omit_expression(true);
        settings.set_input_file(&path);
        settings.bind(|| insta::assert_snapshot!(format!("{prefix}-{name}"), text));
    }
}

/// Runs a fixture and returns the session, its replies taken.
fn run_fixture(name: &str, format: OutputFormat) -> (Session, Arc<Mutex<Vec<u8>>>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/fixtures/chunks/{name}.soar"));
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session =
        Session::new(output.clone(), SessionOptions { format, ..SessionOptions::default() })
            .with_errors(output);
    session.source_path(&path).expect("the fixture sources");
    take(&buffer);
    (session, buffer)
}

#[test]
fn explain_shows_how_a_chunk_and_a_justification_were_learned() {
    let mut text = String::new();
    // A chunk learned through the tie's items and through another chunk's firings; then a
    // justification, which is kept because its result is o-supported.
    for (fixture, rule) in [
        ("tie-evaluation", "chunk*tie*compare*t5-1"),
        ("local-negation-off", "justify*pick*apply*choose*t4-1"),
    ] {
        let (mut session, buffer) = run_fixture(fixture, OutputFormat::Text);
        for command in [format!("explain {rule}"), "explain".to_owned()] {
            session.source_text(&SourceText { name: "<explain>".into(), text: command.clone() });
            text.push_str(&format!("----- {fixture}: {command}\n{}", take(&buffer)));
        }
        let (mut json, buffer) = run_fixture(fixture, OutputFormat::Json);
        json.source_text(&SourceText { name: "<explain>".into(), text: format!("explain {rule}") });
        let reply: serde_json::Value =
            serde_json::from_str(&take(&buffer)).expect("the reply is one JSON object");
        text.push_str(&format!(
            "----- {fixture}: --format json explain {rule}\n{}\n",
            serde_json::to_string_pretty(&reply).expect("JSON prints")
        ));
    }
    insta::with_settings!({ snapshot_path => "snapshots", prepend_module_to_snapshot => false, omit_expression => true }, {
        insta::assert_snapshot!("chunks-explain", text);
    });
}

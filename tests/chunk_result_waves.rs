//! How many chunks a substate gives: one for each firing that makes results, with all of that
//! firing's results as its actions, learned as soon as the firing makes them (Soar's manual,
//! chapter 4: "The results produced by a single production firing are the basis for creating
//! the actions of a chunk"; "Soar builds the chunk as soon as the result is created, rather
//! than waiting until the impasse is resolved"). tests/fixtures/ebc/result-waves.soar returns
//! results in three waves, from four firings; its snapshot holds the chunks as source.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

#[test]
fn a_substate_that_returns_results_in_waves_learns_one_chunk_a_firing() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ebc/result-waves.soar");
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    session.source_path(&path).expect("the fixture sources");
    assert!(session.agent().is_halted(), "the agent halts by itself");
    assert_eq!(session.agent().stats().chunks_made, 4, "one chunk for each of the four firings");
    buffer.lock().unwrap().clear();
    session
        .source_text(&SourceText { name: "<test>".into(), text: "print --full --chunks".into() });
    let chunks = String::from_utf8(std::mem::take(&mut *buffer.lock().unwrap())).unwrap();
    // The firing that made two results gives one chunk with both as actions.
    let second = chunks
        .split("sp {")
        .find(|rule| rule.starts_with("chunk*waves*second"))
        .expect("a chunk from waves*second");
    assert!(second.contains("^second yes") && second.contains("^third yes"), "{second}");
    for rule in ["chunk*waves*first", "chunk*waves*size", "chunk*waves*done"] {
        let chunk = chunks.split("sp {").find(|text| text.starts_with(rule)).expect(rule);
        assert_eq!(chunk.matches("-->").count(), 1);
        let actions = chunk.split("-->").nth(1).unwrap_or_default();
        assert_eq!(actions.matches('^').count(), 1, "{rule} has one action:\n{chunk}");
    }
}

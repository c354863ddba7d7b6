//! Operator selection knowledge, on and off (`LearningSettings::add_osk`; Soar 9.6.3's
//! `chunk add-osk`, on by default). tests/fixtures/ebc/operator-selection-knowledge.soar
//! chooses a side in a substate by a best preference that tests the superstate; with the
//! knowledge its chunks test the preferred side, without it they do not, and the chunk
//! learned for the first pair then takes the wrong side for the third.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_compiler::ir::RuleKind;
use tern_session::{Session, SessionOptions, SharedOutput};

/// Runs the fixture with `add_osk` as given: what it wrote, and its chunks as source.
fn run(add_osk: bool) -> (String, Vec<String>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/ebc/operator-selection-knowledge.soar");
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    session.agent_mut().learning_mut().add_osk = add_osk;
    session.source_path(&path).expect("the fixture sources");
    assert!(!session.had_errors(), "the fixture runs without an error");
    assert!(session.agent().is_halted(), "the agent halts");
    let chunks = session
        .agent()
        .productions()
        .in_load_order()
        .into_iter()
        .filter(|(_, info)| info.kind == RuleKind::Chunk)
        .map(|(_, info)| tern_grammar::print_production(&info.source))
        .collect();
    let printed = String::from_utf8(buffer.lock().unwrap().clone()).expect("UTF-8 output");
    (printed, chunks)
}

#[test]
fn with_selection_knowledge_the_chunk_tests_what_the_preference_tested() {
    let (printed, chunks) = run(true);
    assert_eq!(chunks.len(), 2, "one chunk for the left, one for the right:\n{chunks:?}");
    assert!(
        chunks[0].contains("^prefer left") && chunks[0].contains("^taken left"),
        "{}",
        chunks[0]
    );
    assert!(
        chunks[1].contains("^prefer right") && chunks[1].contains("^taken right"),
        "{}",
        chunks[1]
    );
    assert!(printed.contains("pair 3: take right"), "{printed}");
}

#[test]
fn without_selection_knowledge_the_chunk_is_over_general() {
    let (printed, chunks) = run(false);
    assert_eq!(chunks.len(), 1, "the first chunk answers every pair:\n{chunks:?}");
    assert!(!chunks[0].contains("^prefer"), "{}", chunks[0]);
    assert!(printed.contains("pair 3: take left"), "{printed}");
}

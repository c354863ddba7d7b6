//! Singleton patterns decide how many conditions a chunk has on one superstate WME
//! (tests/fixtures/ebc/singleton-*.soar, whose snapshots hold the chunks as source): here one
//! session learns the chunk with the pattern, removes the pattern with `chunk singleton -r`,
//! and learns it again without.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

fn take(buffer: &Arc<Mutex<Vec<u8>>>) -> String {
    let bytes = std::mem::take(&mut *buffer.lock().unwrap());
    String::from_utf8(bytes).expect("the output is UTF-8")
}

fn execute(session: &mut Session, buffer: &Arc<Mutex<Vec<u8>>>, text: &str) -> String {
    session.source_text(&SourceText { name: "<test>".into(), text: text.into() });
    assert!(!session.had_errors(), "`{text}` runs without an error: {}", take(buffer));
    take(buffer)
}

/// How many times the learned chunks test `^colour`.
fn colour_tests(chunks: &str) -> usize {
    chunks.matches("^colour").count()
}

#[test]
fn removing_a_singleton_pattern_gives_the_chunk_its_second_condition_back() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/ebc/singleton-user-pattern.soar");
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    session.source_path(&path).expect("the fixture sources");
    assert!(session.agent().is_halted(), "the agent halts by itself");
    take(&buffer);
    let with_pattern = execute(&mut session, &buffer, "print --full --chunks");
    assert_eq!(colour_tests(&with_pattern), 1, "one condition with the pattern:\n{with_pattern}");
    // The actions on one identifier print together, as Soar prints them.
    assert!(with_pattern.contains("(<s1> ^painted <c1> ^also <c1>)"), "{with_pattern}");

    let removed = execute(&mut session, &buffer, "chunk singleton -r state colour constant");
    assert!(removed.starts_with("Removed."), "{removed}");
    execute(&mut session, &buffer, "excise --chunks\ninit-soar\nrun 10");
    assert!(session.agent().is_halted(), "the agent halts again");
    let without = execute(&mut session, &buffer, "print --full --chunks");
    assert_eq!(colour_tests(&without), 2, "two conditions without the pattern:\n{without}");
    // Soar's chunk for the same agent without a pattern (tests/fixtures/ebc/soar/
    // singleton-off.txt): `^painted` comes from the first `^colour` condition printed.
    assert!(without.contains("(<s1> ^painted <c1> ^also <c2>)"), "{without}");
}

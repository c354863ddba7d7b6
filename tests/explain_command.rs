//! `explain` on chunks learned by the unit agents of explanation-based chunking
//! (`tests/fixtures/ebc/`): the identities of the explanation and the identity set each joined,
//! the constraints on each set with the rule condition each came from, the formation with the
//! operator selection knowledge included, and the statistics. Each snapshot
//! `snapshots/explain-NAME.snap` holds the replies as text, then the identity and constraint
//! replies as the session's JSON output mode writes them.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_session::{OutputFormat, Session, SessionOptions, SharedOutput, SourceText};

/// Takes what was written to the buffer so far.
fn take(buffer: &Arc<Mutex<Vec<u8>>>) -> String {
    let bytes = std::mem::take(&mut *buffer.lock().unwrap());
    String::from_utf8(bytes).expect("the output is UTF-8")
}

/// Runs a unit agent in a session of `format`, its run's output taken.
fn run_unit_agent(name: &str, format: OutputFormat) -> (Session, Arc<Mutex<Vec<u8>>>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/fixtures/ebc/{name}.soar"));
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session =
        Session::new(output.clone(), SessionOptions { format, ..SessionOptions::default() })
            .with_errors(output);
    session.source_path(&path).expect("the unit agent sources");
    assert!(!session.had_errors(), "{name}: the unit agent runs without an error");
    take(&buffer);
    (session, buffer)
}

fn command(session: &mut Session, buffer: &Arc<Mutex<Vec<u8>>>, text: &str) -> String {
    session.source_text(&SourceText { name: "<explain>".into(), text: text.to_owned() });
    take(buffer)
}

/// The replies of `commands` after `explain chunk 1`, as text; then those of `json_commands`
/// in JSON mode, pretty-printed.
fn explain_transcript(agent: &str, commands: &[&str], json_commands: &[&str]) -> String {
    let mut text = String::new();
    let (mut session, buffer) = run_unit_agent(agent, OutputFormat::Text);
    for line in ["explain list-chunks", "explain chunk 1"].iter().chain(commands) {
        let reply = command(&mut session, &buffer, line);
        assert!(!session.had_errors(), "{agent}: `{line}` is answered without an error");
        text.push_str(&format!("----- {line}\n{reply}"));
    }
    let (mut json, buffer) = run_unit_agent(agent, OutputFormat::Json);
    command(&mut json, &buffer, "explain chunk 1");
    for line in json_commands {
        let reply: serde_json::Value = serde_json::from_str(&command(&mut json, &buffer, line))
            .expect("the reply is one JSON object");
        text.push_str(&format!(
            "----- --format json {line}\n{}\n",
            serde_json::to_string_pretty(&reply).expect("JSON prints")
        ));
    }
    text
}

fn check(name: &str, text: &str) {
    insta::with_settings!({ snapshot_path => "snapshots", prepend_module_to_snapshot => false, omit_expression => true }, {
        insta::assert_snapshot!(format!("explain-{name}"), text);
    });
}

/// The chunk of the first thing: `^d { <d1> > 5 > <f1> < 23 }`, each constraint from the rule
/// condition that made it, on the set of `<d>`, `<x>` and `<y>`.
#[test]
fn explain_shows_the_identity_sets_and_constraints_of_a_chunk() {
    let text = explain_transcript(
        "constraint-propagation",
        &[
            "explain identity",
            "explain constraints",
            "explain formation",
            "explain stats",
            "explain only-chunk-identities off",
            "explain identity",
        ],
        &["explain identity", "explain constraints", "explain stats"],
    );
    check("constraint-propagation", &text);
}

/// The chunk of a selection decided by a preference rule: its formation lists the
/// preference rule as operator selection knowledge.
#[test]
fn explain_formation_lists_the_operator_selection_knowledge_included() {
    let text = explain_transcript(
        "operator-selection-knowledge",
        &["explain formation", "explain identity", "explain constraints"],
        &["explain formation"],
    );
    check("operator-selection-knowledge", &text);
}

/// A constant that a rule wrote literally is literalized: its identities map to the null
/// identity set, shown with the constant.
#[test]
fn explain_identity_shows_literalized_identities() {
    let text = explain_transcript("literalize-condition-constant", &["explain identity"], &[]);
    check("literalize-condition-constant", &text);
}

/// Without a chunk being discussed, the subcommands that need one say so, and nothing
/// panics.
#[test]
fn explain_subcommands_need_a_chunk_being_discussed() {
    let (mut session, buffer) = run_unit_agent("constraint-propagation", OutputFormat::Text);
    for line in ["explain identity", "explain constraints", "explain stats", "explain formation"] {
        command(&mut session, &buffer, line);
    }
    assert!(session.had_errors(), "each is an error without a chunk");
    let (mut session, buffer) = run_unit_agent("constraint-propagation", OutputFormat::Text);
    command(&mut session, &buffer, "explain chunk 99");
    command(&mut session, &buffer, "explain chunk no-such-rule");
    assert!(session.had_errors());
}

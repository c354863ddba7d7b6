//! `tern chat --script`: scripted dialogues between the instructor and the robot, run as a
//! user runs them. Each fixture under `tests/fixtures/chat/` is one dialogue; its transcript
//! (`I: ...` / `R: ...` and the robot's actions) is the snapshot `snapshots/chat-NAME.snap`.

#[path = "support/cli.rs"]
mod cli;

use cli::{stderr, stdout, tern};

fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/chat/{name}.txt", env!("CARGO_MANIFEST_DIR"))
}

/// Runs a fixture's dialogue; it must end with exit code 0. Returns the transcript.
fn dialogue(name: &str, extra: &[&str]) -> String {
    let script = fixture(name);
    let mut args = vec!["chat", "--script", script.as_str()];
    args.extend_from_slice(extra);
    let output = tern(&args);
    let text = stdout(&output);
    let errors = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{text}{errors}");
    assert!(errors.is_empty(), "{errors}");
    text
}

#[test]
fn the_robot_asks_for_help_is_told_where_the_stapler_is_and_finds_it() {
    let text = dialogue("find-stapler", &["--strategies", "S,L,I"]);
    insta::assert_snapshot!("chat-find-stapler", text);
    assert!(text.contains("start  drive-to-location R6"), "{text}");
}

#[test]
fn the_transcript_is_the_same_for_the_same_seed() {
    let first = dialogue("find-stapler", &["--strategies", "S,L,I", "--seed", "3"]);
    let second = dialogue("find-stapler", &["--strategies", "S,L,I", "--seed", "3"]);
    assert_eq!(first, second);
}

#[test]
fn a_sentence_that_does_not_parse_is_answered_with_its_word() {
    let text = dialogue("not-understood", &[]);
    insta::assert_snapshot!("chat-not-understood", text);
}

#[test]
fn a_robot_that_says_something_else_than_the_script_expects_exits_1() {
    let script = std::env::temp_dir().join(format!("tern-chat-{}.txt", std::process::id()));
    std::fs::write(&script, "You are in the kitchen\nR: I am in the kitchen.\n").expect("written");
    let output = tern(&["chat", "--script", script.to_str().expect("a path")]);
    std::fs::remove_file(&script).ok();
    assert_eq!(output.status.code(), Some(1));
    let errors = stderr(&output);
    assert!(
        errors.contains(
            ":2: the robot was to say `I am in the kitchen.`, and said `I am in the lobby.`"
        ),
        "{errors}"
    );
}

#[test]
fn repl_commands_are_reachable_with_a_colon() {
    let script = std::env::temp_dir().join(format!("tern-chat-repl-{}.txt", std::process::id()));
    std::fs::write(&script, ":print --depth 1 s1\n").expect("written");
    let output = tern(&["chat", "--script", script.to_str().expect("a path")]);
    std::fs::remove_file(&script).ok();
    let text = stdout(&output);
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert!(text.contains("^dialogue") && text.contains("^world"), "{text}");
}

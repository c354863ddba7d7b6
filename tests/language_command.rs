//! `tern language parse` and `tern language lexicon`, run as a user runs them: the frames as
//! text and as JSON lines, errors on stderr naming the word, another lexicon, and the exit
//! codes (0 every sentence parsed, 1 one did not, 2 a lexicon that cannot be used).

use std::process::{Command, Stdio};

#[path = "support/cli.rs"]
mod cli;

use cli::{scratch, stderr, stdout, tern};

#[test]
fn parse_prints_each_frame_as_text() {
    let output = tern(&["language", "parse", "Deliver the package to Alice.", "Turn around"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(stderr(&output), "");
    let expected = "\
Deliver the package to Alice.
  ^type command
  ^verb deliver
  ^verb-form base
  ^new-verb true
  ^object
    ^determiner the
    ^noun package
  ^modifier
    ^preposition to
    ^object
      ^determiner none
      ^name alice

Turn around
  ^type command
  ^verb turn
  ^verb-form base
  ^adverb around
";
    assert_eq!(stdout(&output), expected);
}

#[test]
fn parse_prints_one_json_object_a_sentence_with_format_json() {
    let output = tern(&[
        "language",
        "parse",
        "--format",
        "json",
        "The goal is that Alice is holding the package",
        "The large one",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|line| serde_json::from_str(line).expect("each line is a JSON object"))
        .collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert_eq!(lines[0]["type"], "goal-statement");
    assert_eq!(lines[0]["subject"]["name"], "alice");
    assert_eq!(lines[0]["verb"], "hold");
    assert_eq!(lines[0]["verb-form"], "progressive");
    assert_eq!(lines[0]["object"]["determiner"], "the");
    assert_eq!(lines[0]["object"]["noun"], "package");
    assert_eq!(lines[1]["type"], "answer");
    assert_eq!(lines[1]["object"]["pronoun"], "one");
    assert_eq!(lines[1]["object"]["adjectives"], serde_json::json!(["large"]));
}

#[test]
fn a_sentence_that_does_not_parse_is_named_on_stderr_and_exits_1() {
    let output = tern(&["language", "parse", "Fetch a stapler", "Deliver the flurb package"]);
    assert_eq!(output.status.code(), Some(1));
    // The sentence that parsed is still printed.
    assert!(
        stdout(&output).starts_with("Fetch a stapler\n  ^type command\n"),
        "{}",
        stdout(&output)
    );
    let errors = stderr(&output);
    assert!(
        errors.starts_with(
            "error: I don't understand \"flurb\" in \"Deliver the flurb package\"\n  Deliver the \
             flurb package\n              ^^^^^ "
        ),
        "{errors}"
    );

    let output = tern(&["--error-format", "json", "language", "parse", "Deliver the package to"]);
    assert_eq!(output.status.code(), Some(1));
    let error: serde_json::Value =
        serde_json::from_str(stderr(&output).trim()).expect("the error is one JSON object");
    assert_eq!(error["kind"], "end");
    assert_eq!(error["word"], "to");
    assert_eq!(error["span"], serde_json::json!({ "start": 20, "end": 22 }));
    assert_eq!(
        error["message"],
        "I don't understand \"Deliver the package to\": it stops after \"to\""
    );
}

#[test]
fn another_lexicon_is_loaded_with_a_path() {
    let lexicon = scratch(
        "flurb.toml",
        "nouns = [\"flurb\", \"package\"]\nprepositions = [\"to\"]\n[verbs]\ndeliver = { prepositions = [\"to\"] }\n",
    );
    let path = lexicon.to_str().expect("a UTF-8 path");
    let output = tern(&["language", "parse", "--lexicon", path, "Deliver the flurb package"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.contains("^adjective flurb\n    ^noun package\n"), "{text}");
    assert!(!text.contains("new-verb"), "{text}");

    let broken = scratch("broken.toml", "nouns = [\"the\"]\n");
    let output = tern(&["language", "parse", "--lexicon", broken.to_str().unwrap_or(""), "Go"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("\"the\" is a word of the grammar"), "{}", stderr(&output));

    let output = tern(&["language", "parse", "--lexicon", "/no/such/lexicon.toml", "Go"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("cannot read the lexicon"), "{}", stderr(&output));
}

#[test]
fn lexicon_prints_the_shipped_lexicon() {
    let output = tern(&["language", "lexicon"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    assert!(text.contains("[verbs]") && text.contains("names = ["), "{text}");
}

#[test]
fn a_closed_stdout_ends_the_command_quietly_and_a_full_one_is_reported() {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let output = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["language", "parse", "Fetch a stapler", "Turn around"])
        .stdout(Stdio::from(writer))
        .output()
        .expect("the tern binary runs");
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(stderr(&output), "");

    let full = std::fs::File::create("/dev/full").expect("/dev/full opens for writing");
    let output = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["language", "parse", "Fetch a stapler"])
        .stdout(Stdio::from(full))
        .output()
        .expect("the tern binary runs");
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("cannot write to stdout"), "{}", stderr(&output));
}

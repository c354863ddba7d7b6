//! `tern robot find` and `tern robot requests`, run as a user runs them: what they print and
//! their exit codes (0 found, 1 not found, 2 a bad target, map, scenario or file).

use std::process::Command;

#[path = "support/cli.rs"]
mod cli;

use cli::{scratch, stderr, stdout, tern};

#[test]
fn find_prints_the_actions_and_where_it_found_the_target() {
    let output = tern(&["robot", "find", "red-soda", "--strategies", "S,L,E"]);
    let text = stdout(&output);
    assert_eq!(output.status.code(), Some(0), "{text}{}", stderr(&output));
    // The robot looks around where it starts, then acts on the soda's storage location.
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].ends_with("start  scan"), "{text}");
    assert!(text.contains("start  drive-to-location R1"), "{text}");
    let last = lines.last().expect("a last line");
    assert!(last.starts_with("found red-soda in R1: 2 rooms searched, "), "{text}");
    assert!(last.ends_with(" s"), "{text}");
}

#[test]
fn with_too_few_strategies_the_robot_asks_for_help_and_exits_1() {
    let output = tern(&["robot", "find", "green-box", "--strategies", "S"]);
    let text = stdout(&output);
    assert_eq!(output.status.code(), Some(1), "{text}{}", stderr(&output));
    assert!(
        text.contains("robot to instructor: I can't find the green box. Can you help?"),
        "{text}"
    );
    assert!(text.lines().last().is_some_and(|line| line.starts_with("not found")), "{text}");
}

#[test]
fn the_watch_option_shows_the_decision_trace() {
    let output = tern(&["robot", "find", "orange-soda", "--strategies", "S", "--watch", "1"]);
    let text = stdout(&output);
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert!(text.contains("(orient)"), "{text}");
    assert!(text.contains("(find-object)") && text.contains("(face)"), "{text}");
}

#[test]
fn requests_runs_a_sequence_with_the_world_changing_in_between() {
    let file =
        scratch("requests.txt", "# two requests\nred-box\n\norange-soda  # in the lobby too\n");
    let output = tern(&["robot", "requests", file.to_str().unwrap(), "--strategies", "S,L,E"]);
    let text = stdout(&output);
    assert_eq!(output.status.code(), Some(0), "{text}{}", stderr(&output));
    assert!(text.contains("request 1: find red-box"), "{text}");
    assert!(text.contains("request 2: find orange-soda"), "{text}");
    assert!(text.ends_with("2 of 2 found\n"), "{text}");
}

#[test]
fn a_picture_of_the_path_is_written_when_asked() {
    let picture = scratch("path.svg", "");
    let output = tern(&["robot", "find", "red-soda", "--picture", picture.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let svg = std::fs::read_to_string(&picture).expect("the picture is written");
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
}

#[test]
fn bad_targets_maps_scenarios_and_files_exit_2_with_a_message() {
    let output = tern(&["robot", "find", "flurb"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("`flurb` is neither an object nor a person of the map"),
        "{}",
        stderr(&output)
    );

    let broken =
        scratch("broken.toml", "[building]\nname = \"x\"\nsize = [10.0, 10.0]\nfloor = 3\n");
    let output = tern(&["robot", "find", "red-soda", "--map", broken.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("the map has problems"), "{}", stderr(&output));

    let scenario = scratch(
        "scenario.toml",
        "[[answer]]\nwho = \"zed\"\nquestion = \"Hi?\"\nanswer = \"Hello\"\n",
    );
    let output = tern(&["robot", "find", "red-soda", "--scenario", scenario.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("the scenario does not fit the map"), "{}", stderr(&output));

    let requests = scratch("bad-requests.txt", "red-box\nflurb\n");
    let output = tern(&["robot", "requests", requests.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("bad-requests.txt:2"), "{}", stderr(&output));

    let output = tern(&["robot", "find", "red-soda", "--strategies", "S,X"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("unknown strategy family `X`"), "{}", stderr(&output));
}

#[test]
fn a_closed_stdout_ends_the_robot_quietly_and_a_full_one_is_reported() {
    use std::process::Stdio;
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let output = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["robot", "find", "green-box", "--watch", "1"])
        .stdout(Stdio::from(writer))
        .output()
        .expect("the tern binary runs");
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(stderr(&output), "");

    let full = std::fs::File::create("/dev/full").expect("/dev/full opens for writing");
    let output = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["robot", "find", "red-soda"])
        .stdout(Stdio::from(full))
        .output()
        .expect("the tern binary runs");
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("cannot write to stdout"), "{}", stderr(&output));
}

//! `tern run` as a newcomer meets it: a file that only loads rules says that no decision ran
//! and how to ask for a run; `--decisions N` and `--forever` run the agent after sourcing; a
//! reply after trace text (`init-soar` at `watch 5`) starts on a line of its own.

#[path = "support/cli.rs"]
mod cli;

use cli::{scratch, stderr, stdout, tern};

/// Counts up one decision at a time, and halts at 5.
const COUNTER: &str = "
sp {count*propose*init (state <s> ^superstate nil -^count) --> (<s> ^operator <o> +) (<o> ^name init)}
sp {count*apply*init (state <s> ^operator.name init) --> (<s> ^count 1)}
sp {count*propose*up (state <s> ^count <n> < 5) --> (<s> ^operator <o> +) (<o> ^name up)}
sp {count*apply*up (state <s> ^operator.name up ^count <n>) --> (<s> ^count <n> - (+ <n> 1))}
sp {count*halt (state <s> ^count 5) --> (halt)}
";

#[test]
fn a_file_without_run_says_that_no_decision_ran() {
    let file = scratch("rules-only.soar", COUNTER);
    let output = tern(&["--color", "never", "run", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    let note = stderr(&output);
    assert!(note.contains("note: no decision ran"), "stderr: {note}");
    assert!(note.contains("rules-only.soar` has no `run` command"), "stderr: {note}");
    assert!(note.contains("--decisions N") && note.contains("--forever"), "stderr: {note}");
    assert!(stdout(&output).contains("Total: 5 productions sourced."), "{}", stdout(&output));
    assert!(!stdout(&output).contains("O: O1"), "no decision ran: {}", stdout(&output));
}

#[test]
fn a_file_that_runs_says_nothing_more() {
    let file = scratch("runs.soar", &format!("{COUNTER}\nrun 2\n"));
    let output = tern(&["--color", "never", "run", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    assert_eq!(stderr(&output), "");
    assert!(stdout(&output).contains("O: O2 (up)"), "{}", stdout(&output));
}

#[test]
fn decisions_runs_that_many_after_sourcing() {
    let file = scratch("decisions.soar", COUNTER);
    let output = tern(&["--color", "never", "run", file.to_str().unwrap(), "--decisions", "3"]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    assert_eq!(stderr(&output), "");
    let text = stdout(&output);
    assert!(text.contains("O: O3 (up)"), "{text}");
    assert!(!text.contains("O: O4"), "three decisions, not more: {text}");
}

#[test]
fn forever_runs_until_the_agent_halts() {
    let file = scratch("forever.soar", COUNTER);
    let output = tern(&["--color", "never", "run", "--forever", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    assert_eq!(stderr(&output), "");
    let text = stdout(&output);
    assert!(text.contains("O: O4 (up)") && text.contains("System halted."), "{text}");
}

#[test]
fn decisions_and_forever_together_are_refused() {
    let file = scratch("both.soar", COUNTER);
    let output = tern(&["run", file.to_str().unwrap(), "--decisions", "3", "--forever"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("cannot be used with"), "{}", stderr(&output));
}

#[test]
fn init_soar_at_watch_5_replies_on_a_line_of_its_own() {
    let file = scratch("init.soar", &format!("{COUNTER}\nwatch 5\nrun 1\ninit-soar\n"));
    let output = tern(&["--color", "never", "run", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", stderr(&output));
    let text = stdout(&output);
    // init-soar at watch 5 traces the top state's WMEs made anew, a line each as Soar
    // prints them, and the new top state as decision 0 (Soar's line, with its trailing
    // space); the reply comes after them, on a line of its own.
    assert!(
        text.contains("=>WM: (1: S1 ^type state)\n\n     0: ==>S: S1 \nAgent reinitialized.\n"),
        "the reply is on a line of its own:\n{text}"
    );
}

//! `tern bench` end to end through the binary, on small agents under tests/fixtures/bench/ (the
//! built-in benchmarks take too long in a debug build; tests/example_agents.rs runs them
//! small). The figures themselves are timings and are not checked; what is checked is that
//! the right agent ran to its halt and the exit code.

use std::path::Path;
use std::process::{Command, Output};

fn tern(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tern"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .args(args)
        .output()
        .expect("the tern binary runs")
}

/// The table row of an agent, split into its columns.
fn row<'a>(stdout: &'a str, agent: &str) -> Vec<&'a str> {
    let line = stdout
        .lines()
        .find(|line| line.starts_with(agent))
        .unwrap_or_else(|| panic!("no row for {agent} in:\n{stdout}"));
    line.split_whitespace().collect()
}

#[test]
fn a_halting_agent_is_run_to_its_halt_and_timed() {
    let agent = "tests/fixtures/bench/count-to-50.soar";
    let output = tern(&["bench", agent, "--runs", "2"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    // agent, decisions, firings, time, "s", decisions per second; its `run 1` is ignored.
    let columns = row(&stdout, agent);
    assert_eq!(columns[1..3], ["52", "104"], "{stdout}");
    assert_eq!(columns.len(), 6, "no `(did not halt)`: {stdout}");
    assert!(stdout.contains("best of 2 runs"), "{stdout}");
}

#[test]
fn an_agent_that_does_not_halt_is_stopped_and_reported() {
    let agent = "tests/fixtures/bench/never-halts.soar";
    let output = tern(&["bench", agent, "--runs", "1", "--max-decisions", "40"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains(&format!("{agent} did not halt within 40 decisions")), "{stderr}");
    let columns = row(&stdout, agent);
    assert_eq!(columns[1], "40", "{stdout}");
    assert!(stdout.contains("(did not halt)"), "{stdout}");
}

/// count-step never halts: it is run for a fixed number of decisions (100,000, here capped
/// by `--max-decisions` to keep a debug build quick), and having run them is its success.
#[test]
fn the_count_step_agent_runs_its_fixed_decisions() {
    let output = tern(&["bench", "count-step", "--runs", "1", "--max-decisions", "500"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    // One proposal and one application a decision, less the first decision's application.
    let columns = row(&stdout, "count-step");
    assert_eq!(columns[1..3], ["500", "999"], "{stdout}");
    assert!(stdout.contains("(fixed count, no halt)"), "{stdout}");
}

#[test]
fn an_unknown_agent_is_named() {
    let output = tern(&["bench", "no-such-agent"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        stderr.contains("`no-such-agent` is neither a built-in benchmark (count, count-step, hanoi) nor a readable rule file"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

//! The example agents in rules/examples/ and the benchmark agents in rules/bench/ run to the
//! answer their header comments promise: each is sourced through Tern's command interpreter
//! (as `tern run` does), must halt by itself, must load and run without an error, and must
//! write its answer. The decision trace is checked for what each example is there to show
//! (substates of the right kind at the right depth).
//!
//! The benchmarks are run small: drivers under tests/fixtures/example_agents/ source the
//! benchmark file and replace the one rule that holds its size (500 instead of 100,000 counts,
//! 4 or 5 disks instead of 11), so a debug build runs them quickly; the full sizes are left to
//! `cargo bench` and `tern bench`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

#[path = "support/recorder.rs"]
mod recorder;

use recorder::{Recorded, Recorder};
use tern_session::{Session, SharedOutput};

/// What a run of an agent file showed.
struct Run {
    /// The watch-1 decision lines.
    decisions: Vec<String>,
    /// The agent's writes, one entry per line, without empty lines.
    lines: Vec<String>,
    halted: bool,
    decision_count: u64,
}

fn path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Sources a file as `tern run` does and checks that it loaded and ran without an error.
fn run_file(relative: &str) -> Run {
    let recorded = Arc::new(Mutex::new(Recorded::default()));
    let output: SharedOutput = Arc::new(Mutex::new(Vec::<u8>::new()));
    let mut session =
        Session::builder(output).trace_sink(Box::new(Recorder(recorded.clone()))).build();
    session.source_path(&path(relative)).unwrap_or_else(|error| panic!("{relative}: {error}"));
    assert!(!session.had_errors(), "{relative}: a rule or command had an error");
    let recorded = recorded.lock().unwrap();
    Run {
        decisions: recorded.decisions.clone(),
        lines: recorded
            .written
            .split('\n')
            .filter(|line| !line.is_empty())
            .map(str::to_owned)
            .collect(),
        halted: session.agent().is_halted(),
        decision_count: session.agent().stats().decisions,
    }
}

/// The decision lines that end with `suffix`.
fn decisions_ending(run: &Run, suffix: &str) -> Vec<String> {
    run.decisions.iter().filter(|line| line.ends_with(suffix)).cloned().collect()
}

#[test]
fn blocks_world_builds_the_tower_through_operator_subgoals() {
    let run = run_file("rules/examples/blocks-world.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(
        run.lines,
        [
            "move F onto table",
            "move C onto table",
            "move E onto table",
            "move B onto D",
            "move A onto B",
            "move C onto A",
            "move E onto C",
            "move F onto E",
            "solved in 8 moves: D B A C E F",
        ]
    );
    // The first move is made two substates down: putting B on D needs C off B, and that
    // needs F off C.
    assert_eq!(
        decisions_ending(&run, "(operator no-change)"),
        ["     3:    ==>S: S2 (operator no-change)", "     5:       ==>S: S3 (operator no-change)"]
    );
    assert!(
        run.decisions.contains(&"     6:          O: O6 (move)".to_owned()),
        "a move is selected in the substate at depth 3: {:#?}",
        run.decisions
    );
    assert!(decisions_ending(&run, "(state no-change)").is_empty(), "{:#?}", run.decisions);
}

#[test]
fn eight_puzzle_resolves_every_tie_by_evaluation() {
    let run = run_file("rules/examples/eight-puzzle.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(
        run.lines.last().map(String::as_str),
        Some("solved in 10 moves: 1 6 5 4 3 1 2 8 1 2")
    );
    let moves: Vec<&str> =
        run.lines.iter().filter_map(|line| line.strip_prefix("move tile ")).collect();
    assert_eq!(moves, ["1", "6", "5", "4", "3", "1", "2", "8", "1", "2"]);
    // A tie substate for every decision with two or more moves; evaluation is all that
    // happens in them, and each is resolved by the preferences it returns (no deeper impasse).
    let ties = decisions_ending(&run, "(operator tie)");
    assert_eq!(ties.len(), 7, "{:#?}", run.decisions);
    assert!(ties.iter().all(|line| line.contains("    ==>S: S")), "at depth 1: {ties:#?}");
    let substate_operators: Vec<&String> =
        run.decisions.iter().filter(|line| line.contains("       O: ")).collect();
    assert!(!substate_operators.is_empty());
    assert!(
        substate_operators.iter().all(|line| line.ends_with("(evaluate)")),
        "{substate_operators:#?}"
    );
    assert!(decisions_ending(&run, "no-change)").is_empty(), "{:#?}", run.decisions);
}

#[test]
fn water_jug_measures_through_a_task_hierarchy() {
    let run = run_file("rules/examples/water-jug.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(
        run.lines,
        [
            "fill the 3-gallon jug",
            "pour the 3-gallon jug into the 5-gallon jug: the 5-gallon jug holds 3, the 3-gallon jug 0",
            "fill the 3-gallon jug",
            "pour the 3-gallon jug into the 5-gallon jug: the 5-gallon jug holds 5, the 3-gallon jug 1",
            "empty the 5-gallon jug",
            "pour the 3-gallon jug into the 5-gallon jug: the 5-gallon jug holds 1, the 3-gallon jug 0",
            "fill the 3-gallon jug",
            "pour the 3-gallon jug into the 5-gallon jug: the 5-gallon jug holds 4, the 3-gallon jug 0",
            "measured 4 gallons in the 5-gallon jug in 8 steps",
        ]
    );
    // measure at the top, transfer and empty one level down, fill and pour two levels down.
    let at_depth = |depth: usize, name: &str| {
        let prefix = format!("{}   O: ", "   ".repeat(depth));
        run.decisions
            .iter()
            .filter(|line| line[8..].starts_with(&prefix) && line.ends_with(&format!("({name})")))
            .count()
    };
    assert_eq!(at_depth(0, "measure"), 1, "{:#?}", run.decisions);
    assert_eq!(at_depth(1, "transfer"), 2, "{:#?}", run.decisions);
    assert_eq!(at_depth(1, "empty"), 1, "{:#?}", run.decisions);
    assert_eq!(at_depth(2, "fill"), 3, "{:#?}", run.decisions);
    assert_eq!(at_depth(2, "pour"), 4, "{:#?}", run.decisions);
}

#[test]
fn the_counting_benchmark_counts_to_its_limit() {
    let run = run_file("tests/fixtures/example_agents/count-500.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(run.lines, ["counted to 500"]);
    // initialize, 500 count-ups, finish: one operator per decision, no impasse.
    assert_eq!(run.decision_count, 502);
    assert!(decisions_ending(&run, ")").iter().all(|line| line.contains("   O: O")));
}

#[test]
fn the_hanoi_benchmark_moves_an_odd_tower_in_the_fewest_moves() {
    let run = run_file("tests/fixtures/example_agents/hanoi-5.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(run.lines, ["moved 5 disks from peg a to peg c in 31 moves"]);
    // initialize, 5 build-disk, 31 moves, finish.
    assert_eq!(run.decision_count, 38);
    assert!(decisions_ending(&run, ")").iter().all(|line| line.contains("   O: O")));
}

#[test]
fn the_hanoi_benchmark_moves_an_even_tower_in_the_fewest_moves() {
    let run = run_file("tests/fixtures/example_agents/hanoi-4.soar");
    assert!(run.halted, "the agent halts by itself");
    assert_eq!(run.lines, ["moved 4 disks from peg a to peg c in 15 moves"]);
    assert_eq!(run.decision_count, 21);
}

//! Bad input to `tern run`, end to end through the binary: each case gives a clear message, a
//! defined exit code (cli/run_cmd.rs: 0 ran, 1 an error, 2 a bad command line, 3 a run stopped
//! at max-goal-depth or max-wm-size), and never a panic. The agents are under tests/fixtures/bad_input/.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `tern run` on the given files (relative to the crate) with colour off.
fn tern_run(files: &[&str]) -> Output {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Command::new(env!("CARGO_BIN_EXE_tern"))
        .current_dir(root)
        .args(["--color", "never", "run"])
        .args(files)
        .output()
        .expect("the tern binary runs")
}

fn fixture(name: &str) -> String {
    format!("tests/fixtures/bad_input/{name}")
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Outcome {
    /// Asserts that stdout holds each of the texts.
    fn assert_says(&self, texts: &[&str]) {
        for text in texts {
            assert!(self.stdout.contains(text), "stdout lacks {text:?}:\n{}", self.stdout);
        }
    }
}

fn outcome(output: Output) -> Outcome {
    let outcome = Outcome {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    };
    assert!(
        !outcome.stderr.contains("panicked") && !outcome.stdout.contains("panicked"),
        "tern panicked:\n{}",
        outcome.stderr
    );
    outcome
}

#[test]
fn an_unknown_command_is_named_and_the_file_goes_on() {
    let run = outcome(tern_run(&[&fixture("unknown-command.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(run.stderr.contains("unknown command `frobnicate`"), "stderr: {}", run.stderr);
    assert!(run.stdout.contains("still here"), "the echo after it ran: {}", run.stdout);
    assert!(run.stdout.contains("Total: 1 production sourced."), "stdout: {}", run.stdout);
}

#[test]
fn a_missing_sourced_file_is_named_and_the_file_stops_there() {
    let run = outcome(tern_run(&[&fixture("missing-source.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr
            .contains("cannot read `tests/fixtures/bad_input/no-such-rules.soar`: no such file"),
        "the path is resolved from the sourcing file: {}",
        run.stderr
    );
    assert!(
        run.stderr.contains(
            "missing-source.soar` stopped at line 3: the file it sources could not be sourced"
        ),
        "stderr: {}",
        run.stderr
    );
    assert!(!run.stdout.contains("still here"), "the file stopped: {}", run.stdout);
}

#[test]
fn a_missing_file_on_the_command_line_is_named_and_the_next_file_still_runs() {
    let missing = fixture("does-not-exist.soar");
    let run = outcome(tern_run(&[&missing, &fixture("parse-error.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr.contains(&format!("cannot read `{missing}`: no such file")),
        "stderr: {}",
        run.stderr
    );
    assert!(run.stdout.contains("the good rule fired"), "stdout: {}", run.stdout);
}

#[test]
fn a_syntax_error_is_shown_in_place_and_the_good_rules_still_run() {
    let run = outcome(tern_run(&[&fixture("parse-error.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(run.stderr.contains("missing `)` before `-->`"), "stderr: {}", run.stderr);
    assert!(run.stderr.contains("parse-error.soar:6:1"), "with its place: {}", run.stderr);
    assert!(run.stdout.contains("the good rule fired"), "stdout: {}", run.stdout);
    assert!(run.stdout.contains("An agent halted during the run."), "stdout: {}", run.stdout);
}

#[test]
fn no_file_at_all_is_a_usage_error() {
    let run = outcome(tern_run(&[]));
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    assert!(run.stderr.contains("Usage: tern run <FILES>..."), "stderr: {}", run.stderr);
}

#[test]
fn endless_elaboration_is_cut_at_max_elaborations_in_every_phase_and_the_run_ends() {
    let run = outcome(tern_run(&[&fixture("endless-elaboration.soar")]));
    // max-elaborations is a warning, as in Soar: the run is not an error.
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    let to_decision = run
        .stdout
        .matches("Warning: reached max-elaborations; proceeding to decide phase.")
        .count();
    let to_output = run
        .stdout
        .matches("Warning: reached max-elaborations; proceeding to output phase.")
        .count();
    // Three decisions: the proposal phase of each, and the application phase of the first two
    // (`run 3` stops before the third's).
    assert_eq!((to_decision, to_output), (3, 2), "stdout: {}", run.stdout);
    assert!(run.stdout.contains("--> 3 decision cycles executed."), "stdout: {}", run.stdout);
    assert!(run.stdout.contains("still here"), "stdout: {}", run.stdout);
}

#[test]
fn endless_substates_stop_at_max_goal_depth_with_a_message() {
    let run = outcome(tern_run(&[&fixture("endless-substates.soar")]));
    assert_eq!(run.code, Some(3), "stderr: {}", run.stderr);
    // Two decisions per level (dive is selected, then it impasses), so the eleventh state
    // appears at decision 20, and the run stops there instead of going on to 100.
    run.assert_says(&[
        "Goal stack depth exceeded 10 on a no-change impasse.\nSoar appears to be in an infinite loop.",
        "The run stopped: the goal stack is too deep.",
        "--> 20 decision cycles executed.",
        "still here",
    ]);
}

#[test]
fn doubling_working_memory_stops_at_max_wm_size_with_a_message() {
    let run = outcome(tern_run(&[&fixture("doubling-memory.soar")]));
    assert_eq!(run.code, Some(3), "stderr: {}", run.stderr);
    // 1 + 2 + 4 + ... items: the wave that passes 2,000 leaves 2,047 of them, beside the
    // WMEs the architecture makes for the state; all of it in the first decision.
    run.assert_says(&[
        "Warning: working memory holds ",
        " elements, more than max-wm-size (2000); the run stops.",
        "The run stopped: working memory is larger than max-wm-size.",
        "--> 1 decision cycle executed.",
        "still here",
    ]);
}

#[test]
fn a_file_that_sources_itself_is_refused_with_the_cycle_named() {
    let run = outcome(tern_run(&[&fixture("source-self.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    let file = fixture("source-self.soar");
    let message = format!("`source` would loop: `{file}` sources `{file}`; the file is not");
    assert!(run.stderr.contains(&message), "stderr: {}", run.stderr);
    // Both the inner and the outer file stop at their `source`, as in Soar.
    assert_eq!(run.stdout.matches("still here").count(), 0, "stdout: {}", run.stdout);
}

#[test]
fn two_files_that_source_each_other_are_refused_with_the_cycle_named() {
    let run = outcome(tern_run(&[&fixture("source-a.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    let (a, b) = (fixture("source-a.soar"), fixture("source-b.soar"));
    let message = format!("`source` would loop: `{a}` sources `{b}` sources `{a}`");
    assert!(run.stderr.contains(&message), "stderr: {}", run.stderr);
    assert!(!run.stdout.contains("still here"), "stdout: {}", run.stdout);
}

#[test]
fn a_cycle_under_ever_longer_paths_stops_at_the_nesting_limit() {
    let run = outcome(tern_run(&[&fixture("source-respelled.soar")]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr.contains("`source` nests deeper than 100 files: `tests/fixtures/bad_input/source-respelled.soar` sources ... "),
        "stderr: {}",
        run.stderr
    );
    // Each of the hundred files stops at its `source`, the failure going up to the top.
    assert_eq!(run.stdout.matches("still here").count(), 0, "stdout: {}", run.stdout);
    assert_eq!(run.stderr.matches("stopped at line 3").count(), 100, "stderr: {}", run.stderr);
}

#[test]
fn a_rule_flagged_interrupt_stops_the_run_after_it_fires() {
    let run = outcome(tern_run(&[&fixture("interrupt-rule.soar")]));
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    run.assert_says(&[
        "interrupted here",
        "The run was interrupted.",
        "--> 1 decision cycle executed.",
        "still here",
    ]);
}

#[test]
fn a_device_is_refused_unread() {
    let run = outcome(tern_run(&["/dev/zero"]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr.contains("cannot read `/dev/zero`: it is a character device, not a file"),
        "stderr: {}",
        run.stderr
    );
}

#[test]
fn a_file_of_nul_bytes_is_reported_as_binary() {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input");
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let path = directory.join("nul-bytes.soar");
    std::fs::write(&path, [0u8; 4096]).expect("a scratch file");
    let run = outcome(tern_run(&[&path.display().to_string()]));
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr.contains("it is binary, not text (a NUL byte at offset 0)"),
        "stderr: {}",
        run.stderr
    );
    assert!(!run.stderr.contains("unknown command"), "stderr: {}", run.stderr);
}

#[test]
fn a_pipe_that_gives_more_than_the_limit_is_refused() {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["--color", "never", "run", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the tern binary runs");
    let mut stdin = child.stdin.take().expect("stdin is piped");
    // Comment lines without end; the writer stops when tern closes the pipe.
    let writer = std::thread::spawn(move || {
        let chunk = "# a comment\n".repeat(4096);
        while stdin.write_all(chunk.as_bytes()).is_ok() {}
    });
    let run = outcome(child.wait_with_output().expect("tern ends"));
    writer.join().expect("the writer ends");
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr.contains("cannot read `/dev/stdin`: it is larger than 64 MiB"),
        "stderr: {}",
        run.stderr
    );
}

//! Long runs, end to end through the binary: `soar max-memory` stops a run that grows past it
//! (exit 3, as the other runaway limits), and a bad size is refused.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the counter with a driver of tests/fixtures/long_runs/.
fn tern_run(driver: &str) -> Output {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Command::new(env!("CARGO_BIN_EXE_tern"))
        .current_dir(root)
        .args(["--color", "never", "run", "tests/fixtures/long_runs/counter.soar"])
        .arg(format!("tests/fixtures/long_runs/{driver}"))
        .output()
        .expect("the tern binary runs")
}

#[test]
fn a_run_past_max_memory_stops_with_exit_3() {
    let output = tern_run("past-max-memory.soar");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(3), "{stdout}");
    assert!(stdout.contains("1M\n"), "the setting is shown: {stdout}");
    assert!(stdout.contains("more than max-memory (1 MiB); the run stops."), "{stdout}");
    assert!(stdout.contains("The run stopped: the process uses more memory than max-memory."));
    assert!(stdout.contains("1 decision cycle executed"), "it stopped at once: {stdout}");
}

#[test]
fn a_run_within_max_memory_goes_on_and_off_turns_it_off() {
    let output = tern_run("within-max-memory.soar");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("100 decision cycles executed"), "{stdout}");
    assert!(stdout.contains("\noff\n"), "{stdout}");
}

#[test]
fn a_bad_memory_size_is_refused() {
    let output = tern_run("bad-max-memory.soar");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("max-memory: `lots` is not a size"), "{stderr}");
}

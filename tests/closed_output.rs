//! Output that cannot be delivered, end to end through the binary: a stdout whose reader went
//! away (a broken pipe) ends `tern` quietly with exit 0, as Unix tools end; a stdout that
//! fails otherwise (`/dev/full`) is reported and exits 2 (cli/stdout.rs). Never a panic.

use std::fs::File;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Starts `tern ARGS` with colour off, in the crate's directory, its stdout `stdout` and its
/// stderr kept.
fn spawn(args: &[&str], stdout: Stdio) -> Child {
    Command::new(env!("CARGO_BIN_EXE_tern"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .args(["--color", "never"])
        .args(args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .expect("the tern binary starts")
}

/// A pipe whose reading end is already closed: the first write into it fails.
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    Stdio::from(writer)
}

fn full_device() -> Stdio {
    Stdio::from(File::create("/dev/full").expect("/dev/full opens for writing"))
}

/// Waits for `child` for at most a minute (a hang is a failure, not a stuck test suite), and
/// gives its exit status and stderr.
fn finish(mut child: Child) -> (ExitStatus, String) {
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            break status;
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("tern did not end within a minute");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        std::io::Read::read_to_string(&mut pipe, &mut stderr).expect("stderr is UTF-8");
    }
    (status, stderr)
}

#[test]
fn world_show_into_a_closed_pipe_ends_quietly() {
    let (status, stderr) = finish(spawn(&["world", "show"], closed_pipe()));
    assert_eq!(status.code(), Some(0), "stderr: {stderr}");
    assert_eq!(stderr, "", "nothing is said about the pipe");
}

#[test]
fn compile_into_a_closed_pipe_ends_quietly() {
    let file = "tests/fixtures/bad_input/parse-error.soar";
    let (status, stderr) = finish(spawn(&["compile", "--network", file], closed_pipe()));
    assert_eq!(status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("Broken pipe"), "stderr: {stderr}");
}

#[test]
fn check_with_json_diagnostics_into_a_closed_pipe_ends_quietly() {
    let file = "tests/fixtures/bad_input/parse-error.soar";
    let (status, stderr) =
        finish(spawn(&["--error-format", "json", "check", file, file], closed_pipe()));
    assert_eq!(status.code(), Some(0), "stderr: {stderr}");
    assert_eq!(stderr, "", "nothing is said about the pipe");
}

#[test]
fn an_endless_run_into_a_closed_pipe_stops() {
    let file = "tests/fixtures/bad_input/endless-writing.soar";
    let (status, stderr) = finish(spawn(&["run", file], closed_pipe()));
    assert_eq!(status.code(), Some(0), "stderr: {stderr}");
    assert_eq!(stderr, "", "nothing is said about the pipe");
}

#[test]
fn world_show_into_a_full_device_is_an_error() {
    let (status, stderr) = finish(spawn(&["world", "show"], full_device()));
    assert_eq!(status.code(), Some(2), "stderr: {stderr}");
    assert!(
        stderr.contains("error: cannot write to stdout: No space left on device"),
        "stderr: {stderr}"
    );
}

#[test]
fn a_run_into_a_full_device_is_an_error() {
    let file = "tests/fixtures/bad_input/endless-writing.soar";
    let (status, stderr) = finish(spawn(&["run", file], full_device()));
    assert_eq!(status.code(), Some(2), "stderr: {stderr}");
    assert!(
        stderr.contains("error: cannot write to stdout: No space left on device"),
        "stderr: {stderr}"
    );
}

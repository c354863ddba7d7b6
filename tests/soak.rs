//! The soak suite: long runs whose point is that nothing grows. Too slow for the normal test
//! run in a debug build, so the test target needs the `soak` feature (Cargo.toml) and
//! `.ci/run` runs it on its own: `cargo test --features soak --test soak -- --test-threads=1`.
//! Resident memory is read from `/proc/self/status`; this binary holds only these tests, run
//! one at a time, so what grows is the agent's.

use std::sync::{Arc, Mutex};

use tern_session::{Session, SharedOutput};

/// The process's resident memory in KiB.
fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux has /proc");
    let line = status.lines().find(|line| line.starts_with("VmRSS:")).expect("VmRSS");
    line.split_whitespace().nth(1).and_then(|n| n.parse().ok()).expect("a number")
}

/// A session with `rules` sourced and the trace off.
fn session(rules: &str) -> Session {
    let output: SharedOutput = Arc::new(Mutex::new(Vec::<u8>::new()));
    let mut session = Session::builder(output.clone()).errors(output).build();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rules);
    session.source_path(&path).expect("the rules source");
    assert!(session.execute_line("watch 0"));
    session
}

/// Runs `decisions` more and returns the resident memory after.
fn run(session: &mut Session, decisions: u64) -> u64 {
    assert!(session.execute_line(&format!("run {decisions}")));
    resident_kib()
}

#[test]
fn a_counter_stays_in_constant_memory() {
    let mut session = session("tests/fixtures/long_runs/counter.soar");
    let early = run(&mut session, 20_000);
    let late = run(&mut session, 100_000);
    assert!(
        late <= early + 5 * 1024,
        "resident memory grew from {early} KiB after 20,000 decisions to {late} KiB after 120,000"
    );
    assert!(session.agent().collector_stats().identifiers_freed > 100_000);
}

#[test]
fn a_rule_that_refires_every_wave_stays_in_constant_memory() {
    let mut session = session("tests/fixtures/long_runs/refire.soar");
    // Each decision's state no-change impasse adds a substate (a few WMEs); the refiring
    // makes 2,000 identifiers a decision.
    assert!(session.execute_line("soar max-elaborations 1000"));
    assert!(session.execute_line("soar max-goal-depth 100000"));
    let early = run(&mut session, 50);
    let late = run(&mut session, 250);
    assert_eq!(session.agent().stats().decisions, 300, "the run went on");
    assert!(
        late <= early + 5 * 1024,
        "resident memory grew from {early} KiB after 50 decisions to {late} KiB after 300"
    );
}

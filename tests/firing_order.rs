//! The order in which rules fire is Soar 9.6.3's.
//!
//! Soar fires a wave's new matches newest first, so the order in which its Rete makes them is
//! the order they fire in, and the order chunks are numbered in. Each agent of
//! `tests/fixtures/firing-order/` shows one thing that order comes from (its header says
//! which): the order of an alpha memory's successors, lazy unlinking, beta memories below a
//! join, the `state` test's place, the order a WME visits its alpha memories, negations, rules
//! added or excised while running, a tie impasse, persistent rejects applied first, the order
//! matches retract in when a WME goes (the tokens Soar keeps per child of a join). Each
//! agent's `Firing` and `Retracting` lines at `watch 3` must be the ones Soar printed, which
//! `tests/fixtures/firing-order/record.sh` recorded in `soar/NAME.txt` with Soar 9.6.3's
//! command line.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{Session, SessionOptions, SharedOutput};

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/firing-order")
}

/// The `Firing` and `Retracting` lines of a trace.
fn firings(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|line| line.starts_with("Firing ") || line.starts_with("Retracting "))
        .collect()
}

/// Sources an agent in a fresh session and returns what it printed.
fn run(path: &Path) -> String {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let mut session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    session.source_path(path).expect("the file sources");
    String::from_utf8(std::mem::take(&mut *buffer.lock().unwrap())).expect("the output is UTF-8")
}

#[test]
fn rules_fire_in_soars_order() {
    let mut agents: Vec<PathBuf> = std::fs::read_dir(folder())
        .expect("the fixture folder exists")
        .map(|entry| entry.expect("a readable directory entry").path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "soar"))
        .collect();
    agents.sort();
    assert!(agents.len() >= 11, "the agents are there");
    for path in agents {
        let name = path.file_stem().and_then(|stem| stem.to_str()).expect("a UTF-8 name");
        let recorded = folder().join(format!("soar/{name}.txt"));
        let soar = std::fs::read_to_string(&recorded)
            .unwrap_or_else(|_| panic!("{name}: Soar's firings are recorded (record.sh)"));
        let printed = run(&path);
        let tern = firings(&printed);
        assert!(tern.len() > 5, "{name}: the agent fires rules:\n{printed}");
        assert_eq!(
            tern.join("\n"),
            firings(&soar).join("\n"),
            "{name}: Tern's firings (left) in Soar's order (right)"
        );
    }
}

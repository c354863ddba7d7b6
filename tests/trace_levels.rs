//! The trace at watch levels 2 to 5, against Soar 9.6.3's: each recording in
//! tests/trace-levels/ (`NN-name.LEVEL.txt`, made by
//! tests/differential/tools/soar_record_trace.py) holds the first lines Soar printed while it
//! sourced case NN-name's driver (of tests/conformance or tests/differential) with its
//! `watch 1` turned into `watch LEVEL`: the trace and the agent's writes, without the
//! replies of the driver's commands. Tern runs the same driver, and what it printed besides
//! replies must be the same text, line for line.
//!
//! With `TERN_TRACE_LEVELS_DUMP=DIR` set, Tern's text for each recording is written to DIR,
//! to compare with `diff`.
//!
//! `KNOWN_DIFFERENCES` names the recordings that still differ and why; each must still
//! differ, so the list stays true as fixes land.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{Output, OutputFormat, Reply, Session, SharedOutput};

/// How many lines each recording keeps (the recorder's `LINES`).
const LINES: usize = 400;

const KNOWN_DIFFERENCES: &[(&str, &str)] = &[
    (
        "07-tie-chunking.5",
        "a chunk that fires twice in one wave lists its preferences in the other order; a removed goal's preferences are listed in another order than Soar's (Soar takes them from its goal's list, oldest first; the cause of the difference is not found yet)",
    ),
    (
        "09-substates.5",
        "a removed goal's preferences are listed in another order than Soar's (Soar takes them from its goal's list, oldest first; the cause of the difference is not found yet)",
    ),
    (
        "12-smem.5",
        "Soar traces the preferences semantic memory makes for a retrieval (`(|Memory System Recall|)`) and their WMEs in the order it makes them; Tern adds the retrieved WMEs without architectural preferences",
    ),
    (
        "16-parse-corner-cases.5",
        "the empty symbol: the recording's Python bindings print it as nothing, Soar's CLI and Tern as `||` (tests/differential/README.md)",
    ),
    (
        "18-older-forms.5",
        "Tern reports the forms Soar only warns about as its own diagnostics (W1020 and others, with the rule's source), not in Soar's words",
    ),
    ("19-commands.5", "as 07-tie-chunking: the same agent"),
    (
        "20-gds-removal.5",
        "a removed goal's preferences are listed in another order than Soar's (Soar takes them from its goal's list, oldest first; the cause of the difference is not found yet); its WMEs leave in another order too",
    ),
    (
        "31-result-support.5",
        "a justification keeps the substate rule's persistent reject among its results, where Soar's leaves it out, and a removed goal's preferences leave in another order",
    ),
];

/// What a driver printed besides its commands' replies: the trace, the agent's writes, and
/// the messages of the run, in order.
#[derive(Default)]
struct Live(String);

impl Output for Live {
    fn reply(&mut self, _reply: Reply, _format: OutputFormat) {}

    fn write_text(&mut self, text: &str) {
        self.0.push_str(text);
    }

    fn write_error(&mut self, text: &str) {
        self.0.push_str(text);
    }
}

fn tests_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("the scratch folder is made");
    for entry in std::fs::read_dir(from).expect("the case folder reads") {
        let entry = entry.expect("an entry reads");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("its type reads").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("the file copies");
        }
    }
}

/// Tern's live text for case `name` at `level`, from a scratch copy of the case.
fn tern_live(name: &str, level: u32) -> String {
    let case = ["conformance", "differential"]
        .iter()
        .map(|suite| tests_dir().join(suite).join(name))
        .find(|dir| dir.join("run.soar").is_file())
        .expect("the case has a driver");
    let scratch =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("trace-levels").join(format!("{name}.{level}"));
    let _ = std::fs::remove_dir_all(&scratch);
    copy_dir(&case, &scratch);
    let driver = std::fs::read_to_string(case.join("run.soar")).expect("the driver reads");
    let driver: String = driver
        .lines()
        .map(
            |line| if line == "watch 1" { format!("watch {level}\n") } else { format!("{line}\n") },
        )
        .collect();
    std::fs::write(scratch.join("run.soar"), driver).expect("the driver is written");
    let live = Arc::new(Mutex::new(Live::default()));
    let output: SharedOutput = live.clone();
    let mut session = Session::builder(output.clone()).errors(output).build();
    let _ = session.source_path(&scratch.join("run.soar"));
    drop(session);
    std::mem::take(&mut live.lock().unwrap().0)
}

fn first_lines(text: &str, count: usize) -> String {
    text.split_inclusive('\n').take(count).collect()
}

#[test]
fn traces_at_each_level_are_soars() {
    let mut recordings: Vec<PathBuf> = std::fs::read_dir(tests_dir().join("trace-levels"))
        .expect("tests/trace-levels reads")
        .map(|entry| entry.expect("an entry reads").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "txt"))
        .collect();
    recordings.sort();
    assert!(!recordings.is_empty());
    let mut failures = Vec::new();
    let mut differing = Vec::new();
    for path in &recordings {
        let stem = path.file_stem().unwrap().to_str().unwrap();
        let (name, level) = stem.rsplit_once('.').expect("NN-name.LEVEL.txt");
        let level: u32 = level.parse().expect("the level is a number");
        // The CLI's notices that a run stopped (`Interrupt received.`, `This Agent halted.`)
        // are not the trace; Tern says so in the run's reply.
        let soar = std::fs::read_to_string(path)
            .expect("the recording reads")
            .replace("Interrupt received.", "")
            .replace("This Agent halted.", "");
        // Tern names each learned rule at level 1 and up (`\nLearned chunk*...`), where
        // Soar's default is `--learning noprint` (docs/LANGUAGE.md): those lines are left out,
        // with the empty line their newline made after a line that had ended.
        let mut kept: Vec<&str> = Vec::new();
        let live = tern_live(name, level);
        for line in live.split_inclusive('\n') {
            if line.starts_with("Learned ") {
                if kept.last() == Some(&"\n") {
                    kept.pop();
                }
                continue;
            }
            kept.push(line);
        }
        let tern: String = kept.concat();
        let tern = first_lines(&tern, LINES);
        // TERN_TRACE_LEVELS_DUMP=DIR keeps Tern's text of each recording in DIR, to diff.
        if let Some(dir) = std::env::var_os("TERN_TRACE_LEVELS_DUMP") {
            std::fs::create_dir_all(&dir).expect("the dump folder is made");
            std::fs::write(Path::new(&dir).join(format!("{stem}.txt")), &tern).expect("dumped");
        }
        let known = KNOWN_DIFFERENCES.iter().find(|(listed, _)| *listed == stem);
        if tern != soar {
            differing.push(stem.to_owned());
            if known.is_none() {
                let first = soar
                    .lines()
                    .zip(tern.lines())
                    .position(|(a, b)| a != b)
                    .unwrap_or(soar.lines().count().min(tern.lines().count()));
                let context = |text: &str| -> String {
                    text.lines()
                        .skip(first.saturating_sub(3))
                        .take(8)
                        .collect::<Vec<_>>()
                        .join("\n")
                };
                failures.push(format!(
                    "{stem}: differs from Soar at line {}\n--- Soar\n{}\n--- Tern\n{}",
                    first + 1,
                    context(&soar),
                    context(&tern)
                ));
            }
        } else if let Some((_, reason)) = known {
            failures.push(format!(
                "{stem} now matches Soar; remove it from KNOWN_DIFFERENCES ({reason})"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} recordings differ ({}):\n\n{}",
        differing.len(),
        recordings.len(),
        differing.join(" "),
        failures.join("\n\n")
    );
}

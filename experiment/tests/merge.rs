//! Merging output directories: two slices make what one run of both makes, byte for byte,
//! and whatever would make a wrong table is refused with the file and line to blame.

mod common;

use std::path::{Path, PathBuf};

use common::{FakeRobot, scratch};
use tern_experiment::{Experiment, NoProgress, Plan, Seeds, files, run};

fn run_into(seeds: &str, directory: &Path) {
    let plan = Plan::new(Experiment::strategies(), Seeds::parse_range(seeds).unwrap());
    let results = run(&plan, &FakeRobot::default(), 2, &NoProgress).unwrap();
    files::write(&results, directory).unwrap();
}

#[allow(clippy::disallowed_methods, reason = "the tests read and change what the crate wrote")]
mod io {
    use std::path::Path;

    pub fn read(path: &Path) -> Vec<u8> {
        std::fs::read(path).unwrap()
    }

    pub fn read_text(path: &Path) -> String {
        std::fs::read_to_string(path).unwrap()
    }

    pub fn write(path: &Path, text: &str) {
        std::fs::write(path, text).unwrap()
    }
}

/// Two slices, 0..3 and 3..6, in `directory/a` and `directory/b`.
fn two_slices(directory: &Path) -> (PathBuf, PathBuf) {
    let (a, b) = (directory.join("a"), directory.join("b"));
    run_into("0..3", &a);
    run_into("3..=5", &b);
    (a, b)
}

#[test]
fn two_slices_merge_into_one_run() {
    let directory = scratch("merge-two-slices");
    let (a, b) = two_slices(&directory);
    let whole = directory.join("whole");
    run_into("0..6", &whole);
    // Either order of the slices gives the same files.
    for (name, inputs) in
        [("merged", vec![a.clone(), b.clone()]), ("reversed", vec![b.clone(), a.clone()])]
    {
        let merged = directory.join(name);
        let results = files::read_and_merge(&inputs).unwrap();
        files::write(&results, &merged).unwrap();
        for file in ["results.csv", "summary.json", "table.txt", "figure.svg", "figure.png"] {
            assert!(
                io::read(&merged.join(file)) == io::read(&whole.join(file)),
                "{name}: {file} differs"
            );
        }
    }
}

#[test]
fn one_directory_merged_alone_is_written_again_unchanged() {
    let directory = scratch("merge-alone");
    let (a, _) = two_slices(&directory);
    let again = directory.join("again");
    files::write(&files::read_and_merge(std::slice::from_ref(&a)).unwrap(), &again).unwrap();
    assert_eq!(io::read(&again.join("results.csv")), io::read(&a.join("results.csv")));
    assert_eq!(io::read(&again.join("summary.json")), io::read(&a.join("summary.json")));
}

fn merge_error(inputs: &[PathBuf]) -> String {
    files::read_and_merge(inputs).unwrap_err().to_string()
}

#[test]
fn a_request_twice_is_refused() {
    let directory = scratch("merge-duplicate");
    let (a, _) = two_slices(&directory);
    let message = merge_error(&[a.clone(), a.clone()]);
    let file = a.join("results.csv");
    assert_eq!(
        message,
        format!(
            "seed 0, set S, request 1 appears twice: {}, line 2, and {}, line 2",
            file.display(),
            file.display()
        )
    );
}

#[test]
fn slices_of_different_runs_are_refused() {
    let directory = scratch("merge-settings");
    let (a, b) = two_slices(&directory);
    let summary = b.join("summary.json");
    let text =
        io::read_text(&summary).replace("\"move_probability\": 0.2", "\"move_probability\": 0.5");
    io::write(&summary, &text);
    assert_eq!(
        merge_error(&[a.clone(), b]),
        format!(
            "{} and {} were run with different settings: move probability 0.2 and 0.5; merge only \
             slices of one run",
            a.join("summary.json").display(),
            summary.display()
        )
    );
}

#[test]
fn a_missing_request_is_refused() {
    let directory = scratch("merge-incomplete");
    let (a, b) = two_slices(&directory);
    let results = b.join("results.csv");
    let text = io::read_text(&results);
    // Drop seed 3's seventh request of set S (the file's eighth line).
    let kept: Vec<&str> =
        text.lines().enumerate().filter(|(index, _)| *index != 7).map(|(_, line)| line).collect();
    io::write(&results, &format!("{}\n", kept.join("\n")));
    assert_eq!(
        merge_error(&[a, b]),
        format!(
            "seed 3, set S has 19 of its 20 requests (request 7 is missing; first seen in {})",
            results.display()
        )
    );
}

#[test]
fn bad_files_are_named_with_their_line() {
    let directory = scratch("merge-bad-files");
    let (a, b) = two_slices(&directory);
    let results = b.join("results.csv");
    let text = io::read_text(&results);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[4] = lines[4].replacen(",S,", ",S+X,", 1);
    io::write(&results, &format!("{}\n", lines.join("\n")));
    assert_eq!(
        merge_error(&[a.clone(), b.clone()]),
        format!(
            "{}, line 5: set: unknown strategy family `X` in `S+X`: the families are S (short-term \
             memory), L (long-term memory), I (interaction) and E (external search)",
            results.display()
        )
    );

    io::write(&results, &text.replacen("seed,set", "seed,strategies", 1));
    let message = merge_error(&[a.clone(), b.clone()]);
    assert!(
        message.starts_with(&format!("{}, line 1: expected the header", results.display())),
        "{message}"
    );

    io::write(&results, &text.replace("3,S+L,20,", "3,S+L,21,"));
    assert_eq!(
        merge_error(&[a.clone(), b.clone()]),
        format!("{}, line 41: request 21 is past the run's 20 requests", results.display())
    );

    let missing = directory.join("nowhere");
    let message = merge_error(&[a.clone(), missing.clone()]);
    assert!(
        message.starts_with(&format!("cannot read {}: ", missing.join("summary.json").display())),
        "{message}"
    );

    io::write(&b.join("summary.json"), "{\"experiment\": \"strategies\"}");
    let message = merge_error(&[a.clone(), b.clone()]);
    assert!(
        message.contains("not the summary.json of an experiment: missing field `requests`"),
        "{message}"
    );

    io::write(
        &b.join("summary.json"),
        "{\"experiment\": \"taught\", \"requests\": 20, \"move_probability\": 0.2}",
    );
    assert_eq!(
        merge_error(std::slice::from_ref(&b)),
        format!(
            "{}: unknown experiment `taught` (known: strategies)",
            b.join("summary.json").display()
        )
    );
}

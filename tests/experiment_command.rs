//! `tern experiment strategies` and `tern experiment merge` end to end through the binary,
//! with the real robot (docs/EXPERIMENTS.md). The runs are small (five requests, one or two
//! seeds, two sets where the six default ones are not needed), since the robot is slow in a
//! debug build: the file takes about half a minute. What is checked is the shape of the
//! table and of the output directory, that slices merged give the same bytes as one run, that
//! the number of threads changes nothing, and the exit code and message of bad input. The
//! figures themselves are the robot's and are not checked here (the Results section of
//! docs/EXPERIMENTS.md reports a run over 100 seeds).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The default sets, in the order the command runs and reports them.
const DEFAULT_SETS: [&str; 6] = ["S", "S+L", "S+L+E", "E", "E+L", "E+L+S"];

/// The paper's figures for the default sets as the table shows them: successes, rooms when
/// successful, and the marker of a note.
const PAPER: [(&str, &str, &str, Option<&str>); 6] = [
    ("S", "2/20", "1.50", None),
    ("S+L", "14/20", "2.28", None),
    ("S+L+E", "20/20", "3.75", None),
    ("E", "20/20", "6.30", None),
    ("E+L", "20/20", "4.15", Some("[1]")),
    ("E+L+S", "20/20", "3.75", Some("[2]")),
];

/// The columns results.csv starts with (docs/EXPERIMENTS.md gives the whole header).
const HEADER_START: &str = "seed,set,request,target,success,rooms";

/// A directory under the system's temporary directory, unique to this process and name,
/// removed when dropped (also when a test fails).
struct Scratch {
    path: PathBuf,
}

impl Scratch {
    fn new(name: &str) -> Scratch {
        let path = std::env::temp_dir()
            .join(format!("tern-experiment-command-{}-{name}", std::process::id()));
        // A directory left by an earlier run with the same process id would mix old files in.
        let _ = fs::remove_dir_all(&path);
        Scratch { path }
    }

    fn join(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// The path as a command-line argument.
    fn arg(&self) -> &str {
        self.path.to_str().expect("the temporary directory's path is UTF-8")
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.path);
    }
}

struct Outcome {
    command: String,
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// A `tern experiment` command that has been started.
struct Running {
    command: String,
    child: Child,
}

/// Starts `tern experiment ARGS` with colour off, its output captured.
fn spawn(args: &[&str]) -> Running {
    let child = Command::new(env!("CARGO_BIN_EXE_tern"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .args(["--color", "never", "experiment"])
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the tern binary starts");
    Running { command: format!("tern experiment {}", args.join(" ")), child }
}

impl Running {
    /// Waits for the command to end and asserts that it did not panic.
    fn wait(self) -> Outcome {
        let output = self.child.wait_with_output().expect("the tern binary runs");
        let outcome = Outcome {
            command: self.command,
            code: output.status.code(),
            stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        };
        assert!(
            !outcome.stderr.contains("panicked") && !outcome.stdout.contains("panicked"),
            "{} panicked:\n{}",
            outcome.command,
            outcome.stderr
        );
        outcome
    }
}

impl Outcome {
    /// Asserts that the command succeeded.
    fn succeeded(self) -> Outcome {
        assert_eq!(
            self.code,
            Some(0),
            "{}\nstdout:\n{}\nstderr:\n{}",
            self.command,
            self.stdout,
            self.stderr
        );
        self
    }
}

fn tern(args: &[&str]) -> Outcome {
    spawn(args).wait()
}

fn tern_ok(args: &[&str]) -> Outcome {
    tern(args).succeeded()
}

fn read(path: &Path) -> String {
    fs::read_to_string(path)
        .unwrap_or_else(|error| panic!("cannot read {}: {error}", path.display()))
}

/// The fields of a CSV line, with `"..."` quoting and `""` for a quote inside it.
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut characters = line.chars().peekable();
    while let Some(character) = characters.next() {
        let field = fields.last_mut().expect("there is always a field");
        match (character, quoted) {
            ('"', true) if characters.peek() == Some(&'"') => {
                field.push('"');
                characters.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            _ => field.push(character),
        }
    }
    fields
}

/// One row of results.csv: the columns this test checks.
#[derive(Debug)]
struct Row {
    seed: u64,
    set: String,
    request: u32,
    target: String,
    success: bool,
}

/// The rows of results.csv, after checking the header and the columns every row must have.
fn results_rows(text: &str) -> Vec<Row> {
    let mut lines = text.lines();
    let header = lines.next().expect("results.csv has a header");
    assert!(header.starts_with(HEADER_START), "header: {header}");
    let columns = header.split(',').count();
    lines
        .map(|line| {
            let fields = csv_fields(line);
            assert_eq!(fields.len(), columns, "row {line:?} has not {columns} fields");
            let success = match fields[4].as_str() {
                "0" => false,
                "1" => true,
                other => panic!("success is {other:?}, not 0 or 1, in {line:?}"),
            };
            fields[5].parse::<u32>().unwrap_or_else(|_| panic!("rooms is not a count in {line:?}"));
            Row {
                seed: fields[0].parse().unwrap_or_else(|_| panic!("seed in {line:?}")),
                set: fields[1].clone(),
                request: fields[2].parse().unwrap_or_else(|_| panic!("request in {line:?}")),
                target: fields[3].clone(),
                success,
            }
        })
        .collect()
}

/// The table's row of a set, split into its columns.
fn table_row<'a>(table: &'a str, set: &str) -> Vec<&'a str> {
    let rows: Vec<Vec<&str>> = table
        .lines()
        .map(|line| line.split_whitespace().collect::<Vec<_>>())
        .filter(|columns| columns.first() == Some(&set))
        .collect();
    assert_eq!(rows.len(), 1, "not one row for {set} in:\n{table}");
    rows.into_iter().next().expect("one row")
}

#[test]
fn two_seeds_of_the_default_sets_give_the_table_and_every_file() {
    let out = Scratch::new("two-seeds");
    let run = tern_ok(&["strategies", "--seeds", "2", "--requests", "5", "--out", out.arg()]);

    // The table: its header, then one row per default set in order, with the paper's columns.
    let table = read(&out.join("table.txt"));
    assert!(
        run.stdout.starts_with(&table),
        "stdout does not start with table.txt:\n{}",
        run.stdout
    );
    assert!(table.contains("5 requests a seed, move probability 0.2, 2 seeds (0..2)"), "{table}");
    assert!(table.contains("successes (of 5)"), "{table}");
    assert!(table.contains("rooms when successful"), "{table}");
    let header: Vec<&str> = table
        .lines()
        .find(|line| line.starts_with("set "))
        .unwrap_or_else(|| panic!("no column header in:\n{table}"))
        .split_whitespace()
        .collect();
    assert_eq!(
        header,
        ["set", "seeds", "mean", "sd", "min-max", "seeds", "mean", "sd", "successes", "rooms"],
        "{table}"
    );
    let labels: Vec<&str> = table
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .filter(|first| DEFAULT_SETS.contains(first))
        .collect();
    assert_eq!(labels, DEFAULT_SETS, "{table}");
    for (set, successes, rooms, marker) in PAPER {
        let columns = table_row(&table, set);
        assert_eq!(columns[1], "2", "seeds of {set}: {table}");
        let mean: f64 = columns[2].parse().unwrap_or_else(|_| panic!("mean of {set}: {table}"));
        assert!((0.0..=5.0).contains(&mean), "{set} found {mean} of 5 on average: {table}");
        assert_eq!(columns[8..10], [successes, rooms], "the paper's figures for {set}: {table}");
        assert_eq!(columns.get(10).copied(), marker, "the note of {set}: {table}");
    }
    assert!(table.contains("[1] E+L: Figure 7 labels this set L+E"), "{table}");
    assert!(table.contains("[2] E+L+S: the paper gives S+L+E's numbers"), "{table}");

    // results.csv: 2 seeds x 6 sets x 5 requests, sorted by seed, set as given, request.
    let rows = results_rows(&read(&out.join("results.csv")));
    assert_eq!(rows.len(), 2 * 6 * 5);
    let mut expected = Vec::new();
    for seed in 0..2 {
        for set in DEFAULT_SETS {
            for request in 1..=5 {
                expected.push((seed, set.to_string(), request));
            }
        }
    }
    let keys: Vec<(u64, String, u32)> =
        rows.iter().map(|row| (row.seed, row.set.clone(), row.request)).collect();
    assert_eq!(keys, expected);
    // The seed alone decides the targets: every set of a seed is asked for the same things.
    for seed in 0..2 {
        let targets = |set: &str| -> Vec<&str> {
            rows.iter()
                .filter(|row| row.seed == seed && row.set == set)
                .map(|row| row.target.as_str())
                .collect()
        };
        for set in DEFAULT_SETS {
            assert_eq!(targets(set), targets("S"), "the targets of seed {seed}, set {set}");
        }
    }

    // summary.json parses and agrees with the rows.
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).expect("summary.json is JSON");
    assert_eq!(summary["experiment"], "strategies");
    assert_eq!(summary["requests"], 5);
    assert_eq!(summary["seeds"]["count"], 2);
    let sets = summary["sets"].as_array().expect("summary.json has a list of sets");
    let set_labels: Vec<&str> =
        sets.iter().map(|set| set["set"].as_str().expect("a set's label")).collect();
    assert_eq!(set_labels, DEFAULT_SETS);
    for set in sets {
        let label = set["set"].as_str().expect("a set's label");
        let found = rows.iter().filter(|row| row.set == label && row.success).count();
        assert_eq!(set["successful_requests"], found, "successful requests of {label}");
        assert_eq!(set["requests"], 10, "requests of {label}");
    }

    // The figure, in both formats.
    assert!(read(&out.join("figure.svg")).contains("<svg"), "figure.svg is not an SVG");
    let png = fs::read(out.join("figure.png")).expect("figure.png is written");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "figure.png is not a PNG");
    for file in ["results.csv", "summary.json", "table.txt", "figure.svg", "figure.png"] {
        assert!(run.stdout.contains(&format!("wrote {}", out.join(file).display())), "{file}");
    }
}

#[test]
fn two_slices_merged_are_the_bytes_of_one_run() {
    let whole = Scratch::new("whole");
    let first = Scratch::new("slice-0");
    let second = Scratch::new("slice-1");
    let merged = Scratch::new("merged");
    let common = ["strategies", "--requests", "5", "--sets", "S,E", "--jobs", "1"];
    // The three runs are independent; running them side by side keeps the test short.
    let runs = [
        spawn(&[&common[..], &["--seeds", "2", "--out", whole.arg()]].concat()),
        spawn(&[&common[..], &["--seed-range", "0..1", "--out", first.arg()]].concat()),
        spawn(&[&common[..], &["--seed-range", "1..2", "--out", second.arg()]].concat()),
    ];
    for run in runs {
        run.wait().succeeded();
    }
    // The slices are given in the other order: the merge sorts the rows as one run does.
    let merge = tern_ok(&["merge", second.arg(), first.arg(), "--out", merged.arg()]);
    let table = read(&whole.join("table.txt"));
    assert!(
        merge.stdout.starts_with(&table),
        "merge prints the whole run's table:\n{}",
        merge.stdout
    );
    for file in ["results.csv", "summary.json", "table.txt"] {
        assert_eq!(read(&merged.join(file)), read(&whole.join(file)), "merged {file} differs");
    }
    assert_eq!(results_rows(&read(&merged.join("results.csv"))).len(), 2 * 2 * 5);
}

#[test]
fn the_number_of_threads_changes_nothing() {
    let one = Scratch::new("jobs-1");
    let two = Scratch::new("jobs-2");
    // One seed and two sets: with --jobs 2 its two jobs run on two threads at once.
    let common = ["strategies", "--seed-range", "2..3", "--requests", "5", "--sets", "S,E"];
    tern_ok(&[&common[..], &["--jobs", "1", "--out", one.arg()]].concat());
    tern_ok(&[&common[..], &["--jobs", "2", "--out", two.arg()]].concat());
    let results = read(&one.join("results.csv"));
    assert_eq!(results_rows(&results).len(), 2 * 5);
    assert_eq!(results, read(&two.join("results.csv")), "results.csv differs with --jobs 2");
    assert_eq!(
        read(&one.join("summary.json")),
        read(&two.join("summary.json")),
        "summary.json differs with --jobs 2"
    );
}

#[test]
fn an_unknown_family_is_named_and_nothing_is_written() {
    let out = Scratch::new("unknown-family");
    let quick = ["strategies", "--seeds", "1", "--requests", "1"];
    let run = tern(&[&quick[..], &["--sets", "S+X", "--out", out.arg()]].concat());
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    assert!(run.stderr.contains("unknown strategy family `X` in `S+X`"), "{}", run.stderr);
    assert!(!out.path.exists(), "the output directory was made for a refused command line");
}

#[test]
fn merge_refuses_a_directory_without_results() {
    let whole = Scratch::new("merge-source");
    let partial = Scratch::new("merge-no-results");
    let empty = Scratch::new("merge-empty");
    let merged = Scratch::new("merge-out");
    let quick = ["strategies", "--seeds", "1", "--requests", "1", "--sets", "S"];
    tern_ok(&[&quick[..], &["--out", whole.arg()]].concat());

    // summary.json without results.csv: the missing file is named.
    fs::create_dir_all(&partial.path).expect("make a directory");
    fs::copy(whole.join("summary.json"), partial.join("summary.json")).expect("copy summary.json");
    let run = tern(&["merge", whole.arg(), partial.arg(), "--out", merged.arg()]);
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    let missing = partial.join("results.csv");
    assert!(run.stderr.contains(&format!("cannot read {}", missing.display())), "{}", run.stderr);
    assert!(!merged.path.exists(), "a refused merge made its output directory");

    // An empty directory: its summary.json, read first, is named.
    fs::create_dir_all(&empty.path).expect("make a directory");
    let run = tern(&["merge", empty.arg(), "--out", merged.arg()]);
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    let missing = empty.join("summary.json");
    assert!(run.stderr.contains(&format!("cannot read {}", missing.display())), "{}", run.stderr);
}

//! Running an experiment with the fake robot: the rows, their order, the table, the files,
//! progress, and what happens when the runner fails.

mod common;

use std::sync::Mutex;

use common::{FakeRobot, scratch};
use tern_experiment::{
    Experiment, Job, NoProgress, Plan, ProgressEvent, RequestOutcome, RunError, RunExperimentError,
    Runner, Seeds, StrategySet, files, run,
};

fn plan(seeds: Seeds) -> Plan {
    Plan::new(Experiment::strategies(), seeds)
}

#[test]
fn rows_are_sorted_by_seed_set_and_request() {
    let mut plan = plan(Seeds::parse_range("5..8").unwrap());
    plan.sets = StrategySet::parse_list("E+L,S").unwrap();
    plan.requests = 3;
    let results = run(&plan, &FakeRobot::default(), 2, &NoProgress).unwrap();
    let keys: Vec<(u64, String, u32)> =
        results.rows.iter().map(|row| (row.seed, row.set.label(), row.outcome.request)).collect();
    let mut expected = Vec::new();
    for seed in 5..8 {
        for set in ["E+L", "S"] {
            for request in 1..=3 {
                expected.push((seed, set.to_string(), request));
            }
        }
    }
    assert_eq!(keys, expected);
}

#[test]
fn the_same_seeds_give_the_same_rows_on_any_number_of_threads() {
    let plan = plan(Seeds::first(12).unwrap());
    let one = run(&plan, &FakeRobot::default(), 1, &NoProgress).unwrap();
    for threads in [2, 3, 8, 0] {
        let other = run(&plan, &FakeRobot::default(), threads, &NoProgress).unwrap();
        assert_eq!(other, one, "{threads} threads");
        assert_eq!(
            files::render(&other).unwrap(),
            files::render(&one).unwrap(),
            "{threads} threads"
        );
    }
}

#[test]
fn every_set_of_a_seed_is_asked_for_the_same_targets() {
    let results =
        run(&plan(Seeds::first(3).unwrap()), &FakeRobot::default(), 2, &NoProgress).unwrap();
    for seed in 0..3 {
        let targets_of = |set: &str| -> Vec<String> {
            results
                .rows
                .iter()
                .filter(|row| row.seed == seed && row.set.label() == set)
                .map(|row| row.outcome.target.clone())
                .collect()
        };
        assert_eq!(targets_of("S"), targets_of("E+L+S"), "seed {seed}");
        assert_eq!(targets_of("S").len(), 20);
    }
}

#[test]
fn the_table_has_a_line_a_set_beside_the_paper() {
    let results =
        run(&plan(Seeds::first(4).unwrap()), &FakeRobot::default(), 2, &NoProgress).unwrap();
    let summary = results.summary();
    let table = tern_experiment::table::render(&summary);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[0], "Comparing finding strategies (section 5.1, Figure 7)");
    assert_eq!(lines[1], "20 requests a seed, move probability 0.2, 4 seeds (0..4)");
    let set_lines: Vec<&str> = lines[5..11].to_vec();
    let labels: Vec<&str> =
        set_lines.iter().map(|line| line.split_whitespace().next().unwrap()).collect();
    assert_eq!(labels, ["S", "S+L", "S+L+E", "E", "E+L", "E+L+S"]);
    // Every set line has the same columns: label, seeds, mean, sd, min-max, seeds, mean, sd,
    // the paper's successes and rooms (and a note's mark).
    for line in &set_lines {
        let columns: Vec<&str> = line.split_whitespace().collect();
        assert!(columns.len() == 10 || columns.len() == 11, "{line}");
        assert_eq!(columns[1], "4", "{line}");
    }
    assert!(set_lines[0].ends_with("2/20   1.50"), "{}", set_lines[0]);
    assert!(set_lines[1].ends_with("14/20   2.28"), "{}", set_lines[1]);
    assert!(set_lines[3].ends_with("20/20   6.30"), "{}", set_lines[3]);
    assert!(set_lines[4].ends_with("20/20   4.15 [1]"), "{}", set_lines[4]);
    assert!(set_lines[5].ends_with("20/20   3.75 [2]"), "{}", set_lines[5]);
    assert!(table.contains("[1] E+L: Figure 7 labels this set L+E\n"), "{table}");
    assert!(table.contains("[2] E+L+S: the paper gives S+L+E's numbers"), "{table}");
    insta::assert_snapshot!("table-fake-robot-4-seeds", table);
}

#[test]
fn a_set_the_paper_does_not_have_shows_dashes_and_an_other_panel() {
    let mut plan = plan(Seeds::first(1).unwrap());
    plan.sets = StrategySet::parse_list("L+E,S+I").unwrap();
    let results = run(&plan, &FakeRobot::default(), 1, &NoProgress).unwrap();
    let summary = results.summary();
    let table = tern_experiment::table::render(&summary);
    let line = table.lines().find(|line| line.starts_with("S+I")).unwrap();
    assert!(line.ends_with("-      -"), "{line}");
    // One seed: no standard deviation.
    let columns: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(columns[3], "-", "{line}");
    let l_e = table.lines().find(|line| line.starts_with("L+E")).unwrap();
    assert!(l_e.ends_with("20/20   4.15 [1]"), "{l_e}");
    let panels = tern_experiment::figure::panels(&results.experiment, &summary);
    let titles: Vec<&str> = panels.iter().map(|panel| panel.title.as_str()).collect();
    assert_eq!(titles, ["Most general first", "Other sets"]);
    assert_eq!(panels[0].sets, [0]);
    assert_eq!(panels[1].sets, [1]);
}

#[test]
fn the_files_are_written() {
    let directory = scratch("files-written");
    let results =
        run(&plan(Seeds::first(2).unwrap()), &FakeRobot::default(), 2, &NoProgress).unwrap();
    let written = files::write(&results, &directory.join("out")).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|path| path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["results.csv", "summary.json", "table.txt", "figure.svg", "figure.png"]);
    #[allow(clippy::disallowed_methods, reason = "the test reads what the crate wrote")]
    let read = |name: &str| std::fs::read(directory.join("out").join(name)).unwrap();
    let csv = String::from_utf8(read("results.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("seed,set,request,target,success,rooms,decisions,actions,distance,time")
    );
    assert_eq!(csv.lines().count(), 1 + 2 * 6 * 20);
    for line in lines {
        assert!(line.starts_with("0,") || line.starts_with("1,"), "{line}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&read("summary.json")).unwrap();
    assert_eq!(summary["experiment"], "strategies");
    assert_eq!(summary["requests"], 20);
    assert_eq!(summary["move_probability"], 0.2);
    assert_eq!(summary["seeds"]["ranges"], serde_json::json!([[0, 2]]));
    assert_eq!(summary["sets"][2]["set"], "S+L+E");
    assert_eq!(summary["sets"][2]["paper"]["rooms"], 3.75);
    assert_eq!(summary["sets"][0]["successes"]["count"], 2);
    let svg = String::from_utf8(read("figure.svg")).unwrap();
    for text in ["Most specific first", "Most general first", "S+L+E", "E+L+S", "the paper"] {
        assert!(svg.contains(text), "the SVG lacks {text}");
    }
    let png = read("figure.png");
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let reader = decoder.read_info().unwrap();
    let (width, height) = (reader.info().width, reader.info().height);
    assert_eq!((width, height), (880, 440));
    assert_eq!(
        String::from_utf8(read("table.txt")).unwrap(),
        tern_experiment::table::render(&results.summary())
    );
}

#[test]
fn progress_hears_of_every_job() {
    let events = Mutex::new(Vec::new());
    let progress = |event: &ProgressEvent<'_>| events.lock().unwrap().push(event.to_string());
    let mut plan = plan(Seeds::first(3).unwrap());
    plan.sets = StrategySet::parse_list("S,E").unwrap();
    run(&plan, &FakeRobot::default(), 2, &progress).unwrap();
    let events = events.into_inner().unwrap();
    assert_eq!(events.first().map(String::as_str), Some("strategies: 6 jobs"));
    assert_eq!(events.last().map(String::as_str), Some("strategies: 6 of 6 jobs done"));
    let jobs: Vec<&String> = events.iter().filter(|event| event.starts_with('[')).collect();
    assert_eq!(jobs.len(), 6);
    assert!(
        events.iter().any(|event| event.ends_with("seed 2 set E: 20 of 20 found")),
        "{events:?}"
    );
}

#[test]
fn a_failing_job_stops_the_experiment_with_its_seed_and_set() {
    let robot = FakeRobot { fail_seed: Some(1), drop_last: false };
    let failures = Mutex::new(Vec::new());
    let progress = |event: &ProgressEvent<'_>| {
        if let ProgressEvent::JobFailed { job, .. } = event {
            failures.lock().unwrap().push(job.seed);
        }
    };
    let error = run(&plan(Seeds::first(3).unwrap()), &robot, 1, &progress).unwrap_err();
    assert_eq!(error.to_string(), "seed 1, set S: the robot got stuck on seed 1");
    // One thread: the first job of seed 1 fails and no job starts after it.
    assert_eq!(failures.into_inner().unwrap(), [1]);
}

#[test]
fn wrong_outcomes_are_refused() {
    let robot = FakeRobot { fail_seed: None, drop_last: true };
    let error = run(&plan(Seeds::first(1).unwrap()), &robot, 1, &NoProgress).unwrap_err();
    assert_eq!(
        error.to_string(),
        "seed 0, set S: the runner's outcomes are wrong: 19 outcomes for 20 requests"
    );

    struct Misnumbered;
    impl Runner for Misnumbered {
        fn run(&self, job: &Job) -> Result<Vec<RequestOutcome>, RunError> {
            Ok((0..job.requests).map(|index| RequestOutcome::new(index, "cup", true, 1)).collect())
        }
    }
    let error = run(&plan(Seeds::first(1).unwrap()), &Misnumbered, 1, &NoProgress).unwrap_err();
    assert_eq!(
        error.to_string(),
        "seed 0, set S: the runner's outcomes are wrong: outcome 1 is numbered 0, expected 1"
    );
}

#[test]
fn a_plan_is_checked_before_anything_runs() {
    let mut bad = plan(Seeds::first(1).unwrap());
    bad.sets.clear();
    assert_eq!(run(&bad, &FakeRobot::default(), 1, &NoProgress), Err(RunExperimentError::NoSets));
    let mut bad = plan(Seeds::first(1).unwrap());
    bad.sets.push("L+S".parse().unwrap());
    assert_eq!(bad.check(), Ok(()), "the same families in another order are another condition");
    bad.sets.push("S+L".parse().unwrap());
    assert_eq!(bad.check(), Err(RunExperimentError::DuplicateSet("S+L".into())));
    let mut bad = plan(Seeds::first(1).unwrap());
    bad.requests = 0;
    assert_eq!(bad.check(), Err(RunExperimentError::NoRequests));
    let mut bad = plan(Seeds::first(1).unwrap());
    bad.move_probability = 1.5;
    assert_eq!(
        bad.check().unwrap_err().to_string(),
        "the move probability must be between 0 and 1, not 1.5"
    );
    assert_eq!(plan(Seeds::default()).check(), Err(RunExperimentError::NoSeeds));
}

/// A runner whose numbers are known: seed `k` succeeds on its first `k + 1` requests, each
/// after searching `request` rooms.
struct Staircase;

impl Runner for Staircase {
    fn run(&self, job: &Job) -> Result<Vec<RequestOutcome>, RunError> {
        Ok((1..=job.requests)
            .map(|request| {
                RequestOutcome::new(request, "cup", u64::from(request) <= job.seed + 1, request)
            })
            .collect())
    }
}

#[test]
fn the_summary_is_over_seeds() {
    let mut plan = plan(Seeds::first(3).unwrap());
    plan.sets = StrategySet::parse_list("S").unwrap();
    plan.requests = 4;
    let summary = run(&plan, &Staircase, 2, &NoProgress).unwrap().summary();
    let set = &summary.sets[0];
    assert_eq!((set.seeds, set.requests, set.successful_requests), (3, 12, 6));
    // Successes 1, 2 and 3.
    assert_eq!(set.successes.mean, Some(2.0));
    assert_eq!(set.successes.sd, Some(1.0));
    assert_eq!((set.successes.min, set.successes.max), (Some(1.0), Some(3.0)));
    // Rooms when successful: seed 0 (1) = 1, seed 1 (1, 2) = 1.5, seed 2 (1, 2, 3) = 2.
    assert_eq!(set.rooms_when_successful.count, 3);
    assert_eq!(set.rooms_when_successful.mean, Some(1.5));
    assert_eq!(set.rooms_when_successful.sd, Some(0.5));
}

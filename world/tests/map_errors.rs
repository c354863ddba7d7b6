//! Every kind of problem in a map file is rejected with a message that names its line. One
//! fixture per case under tests/fixtures/maps/, one snapshot per fixture with the source and
//! the messages; the table below says which line each fixture's first problem must be on.

#![allow(clippy::disallowed_methods, reason = "the tests read their fixtures from disk")]

use std::fs;
use std::path::Path;

use tern_world::Map;

/// Each fixture, the line its first problem is on, and words its message must contain.
const CASES: &[(&str, usize, &str)] = &[
    ("bad-numbers", 8, "the robot's heading must be a finite number"),
    ("bad-settings", 7, "setting `range` must be a positive number"),
    ("door-not-on-wall", 30, "door at (13, 5) is not on a wall between two locations"),
    ("door-too-wide", 30, "is 12 m wide but the wall between B and H is only 10 m long"),
    ("doors-overlap", 33, "overlaps the door at (10, 5) (line 27)"),
    ("duplicate-ids", 33, "location id `a` is already used on line 9"),
    ("missing-field", 21, "missing field `name`"),
    ("object-inside-wall", 36, "object mug at (10.1, 8) is inside a wall"),
    ("outside-floor", 15, "location B reaches outside the floor of 22 x 10 m"),
    ("overlapping-rooms", 15, "location B overlaps location A (line 9)"),
    ("person-outside", 36, "person ann at (25, 5) is in no location"),
    ("robot-inside-wall", 7, "the robot at (10.05, 9) is inside a wall"),
    ("syntax-error", 17, "invalid basic string"),
    ("unknown-field", 18, "unknown field `floor`"),
    ("unknown-location", 33, "object mug names location `attic`, which is not in the map"),
    ("unreachable-room", 15, "location B (room b) cannot be reached from the robot's start in A"),
];

fn fixtures() -> Vec<(String, String)> {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/maps");
    let mut fixtures: Vec<(String, String)> = fs::read_dir(&folder)
        .expect("the fixtures folder")
        .map(|entry| entry.expect("a fixture").path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "toml"))
        .map(|path| {
            let name = path.file_stem().expect("a name").to_string_lossy().into_owned();
            (name, fs::read_to_string(&path).expect("a readable fixture"))
        })
        .collect();
    fixtures.sort();
    fixtures
}

#[test]
fn every_fixture_is_rejected_with_messages_naming_lines() {
    let fixtures = fixtures();
    let names: Vec<&str> = fixtures.iter().map(|(name, _)| name.as_str()).collect();
    let cases: Vec<&str> = CASES.iter().map(|(name, _, _)| *name).collect();
    assert_eq!(names, cases, "every fixture has a case and every case a fixture");
    for ((name, source), &(_, line, words)) in fixtures.iter().zip(CASES) {
        let errors = Map::from_toml(source).expect_err(name).0;
        let first = &errors[0];
        assert_eq!(first.line(), line, "{name}: {first}");
        assert!(first.to_string().contains(words), "{name}: {first}");
        let lines = source.lines().count();
        for error in &errors {
            assert!(error.line() >= 1 && error.line() <= lines, "{name}: {error}");
            assert!(error.to_string().starts_with(&format!("line {}: ", error.line())));
            let message = error.message();
            assert!(!message.ends_with('.'), "{name}: no full stop: {message}");
            assert!(message.chars().next().is_some_and(|c| !c.is_uppercase()), "{name}: {message}");
        }
        let output: Vec<String> = errors.iter().map(ToString::to_string).collect();
        let snapshot = format!("----- SOURCE\n{source}----- OUTPUT\n{}\n", output.join("\n"));
        insta::assert_snapshot!(format!("map_error_{}", name.replace('-', "_")), snapshot);
    }
}

#[test]
fn the_fixtures_only_differ_from_a_valid_map_in_their_problem() {
    // The fixtures are built on one small building; without their problem it is valid.
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/maps");
    let base = fs::read_to_string(folder.join("unreachable-room.toml")).expect("a fixture");
    let fixed = format!("{base}\n[[door]]\nat = [12.0, 5.0]\n");
    let map = Map::from_toml(&fixed).expect("the fixed building is valid");
    assert_eq!(map.locations().len(), 3);
}

#[test]
fn bad_input_never_panics() {
    // Every prefix of a valid map, cut at any line, gives a map or errors, never a panic.
    let source = tern_world::map::DEFAULT_BUILDING;
    let lines: Vec<&str> = source.lines().collect();
    for end in 0..lines.len() {
        let _ = Map::from_toml(&lines[..end].join("\n"));
    }
    let huge = "[building]\nname = \"x\"\nsize = [1e9, 10]\n[robot]\nat = [1, 1]\n";
    let errors = Map::from_toml(huge).expect_err("too big").to_string();
    assert!(
        errors.starts_with(
            "line 1: the building's size must be two positive numbers of at most 500 m"
        )
    );
    for garbage in [
        "",
        "[[room]]",
        "room = 3",
        "[building]\nsize = [1e308, 1e308]\nname = \"x\"\n[robot]\nat = [0.5, 0.5]\n[[room]]\nid = \"a\"\nname = \"b\"\ncentre = [inf, 1]\nsize = [1, 1]\n",
    ] {
        assert!(Map::from_toml(garbage).is_err());
    }
}

#[test]
fn a_pair_of_more_or_fewer_than_two_numbers_is_refused() {
    // Serde would read the first two numbers of `[22, 10, 3]` and drop the third.
    for (source, line) in [
        ("[building]\nname = \"x\"\nsize = [22, 10, 3]\n[robot]\nat = [1, 1]\n", 3),
        ("[building]\nname = \"x\"\nsize = [22, 10]\n[robot]\nat = [1]\n", 5),
    ] {
        let errors = Map::from_toml(source).expect_err(source).0;
        assert_eq!(errors[0].line(), line, "{source}: {}", errors[0]);
        assert!(errors[0].message().contains("expected two numbers"), "{}", errors[0]);
    }
}

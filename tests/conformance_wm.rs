//! Working memory printed as Soar 9.6.3 prints it: after the conformance driver of 02 and 06
//! has run, `print --depth 3 s1` must give their `expected-wm.txt` byte for byte, and so
//! must 08's (chunking) and 18's (the older forms). Conformance 11, 15 and 16 print working memory inside their
//! drivers; their prints are checked against the matching part of `expected.txt`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

fn case_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance").join(name)
}

/// Runs a case's driver with the trace off, then `command`, and returns what the command
/// printed.
fn print_after_driver(name: &str, command: &str) -> String {
    let output = Arc::new(Mutex::new(Vec::<u8>::new()));
    let shared: SharedOutput = output.clone();
    let errors: SharedOutput = Arc::new(Mutex::new(Vec::<u8>::new()));
    let mut session = Session::new(shared, SessionOptions::default()).with_errors(errors);
    session.source_path(&case_dir(name).join("run.soar")).expect("the driver sources");
    output.lock().unwrap().clear();
    let source = SourceText { name: "<test>".into(), text: command.into() };
    session.source_text(&source);
    String::from_utf8(output.lock().unwrap().clone()).expect("the print is UTF-8")
}

fn check_expected_wm(name: &str) {
    let expected = std::fs::read_to_string(case_dir(name).join("expected-wm.txt"))
        .expect("the case has expected-wm.txt");
    let printed = print_after_driver(name, "print --depth 3 s1");
    assert_eq!(printed, expected, "{name}: print --depth 3 s1");
}

#[test]
fn elaboration_working_memory() {
    check_expected_wm("02-elaboration");
}

#[test]
fn tie_justification_working_memory() {
    check_expected_wm("06-tie-justification");
}

#[test]
fn opnochange_result_working_memory() {
    check_expected_wm("08-opnochange-result");
}

/// 18's older forms: the chain named in a structured value, the identifier made for a
/// variable bound only in a negation, and the acceptables kept where `<` was ignored.
#[test]
fn older_forms_working_memory() {
    check_expected_wm("18-older-forms");
}

/// The text Soar printed for a `print` inside a driver: from `start` (the object's first
/// line, which the CLI glues to the text before it) up to the line that starts with `end`.
fn recorded_print(name: &str, start: &str, end: &str) -> String {
    let expected = std::fs::read_to_string(case_dir(name).join("expected.txt"))
        .expect("the case has expected.txt");
    let from = expected.find(start).expect("the print is recorded");
    let rest = &expected[from..];
    let to = rest.find(end).expect("the print ends");
    rest[..to].to_owned()
}

#[test]
fn rhs_functions_working_memory() {
    let expected = recorded_print("11-rhs-functions", "(S1 ^epmem", "Soar 9.6.3 on");
    assert_eq!(print_after_driver("11-rhs-functions", "print --depth 2 s1"), expected);
}

#[test]
fn io_links_working_memory() {
    let expected = recorded_print("15-io-links", "(I1 ^input-link", "Soar 9.6.3 on");
    assert_eq!(print_after_driver("15-io-links", "print --depth 3 i1"), expected);
}

#[test]
fn parse_corner_cases_working_memory() {
    let expected = recorded_print("16-parse-corner-cases", "(S1 ^computed", "Soar 9.6.3 on");
    assert_eq!(print_after_driver("16-parse-corner-cases", "print --depth 3 s1"), expected);
}

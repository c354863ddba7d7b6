//! `tern check` end to end: exit codes, rendered and JSON diagnostics, and files that cannot
//! be read.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tern(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tern")).args(args).output().expect("the tern binary runs")
}

fn repository_file(relative: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative).display().to_string()
}

fn scratch_file(name: &str, bytes: &[u8]) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("check_command");
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let path = directory.join(name);
    std::fs::write(&path, bytes).expect("a scratch file");
    path
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("tern writes UTF-8")
}

#[test]
fn a_clean_file_exits_zero() {
    let output = tern(&["check", &repository_file("tests/conformance/02-elaboration/agent.soar")]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("25 productions loaded, 0 other commands; no problems"), "{stderr}");
}

#[test]
fn warnings_and_notes_alone_exit_zero() {
    // 16 redefines a rule (W1015) and repeats one under another name (N1018), as Soar allows.
    let output =
        tern(&["check", &repository_file("tests/conformance/16-parse-corner-cases/agent.soar")]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("[W1015] Warning") && stderr.contains("[N1018] Advice"), "{stderr}");
    assert!(
        stderr.contains("20 productions loaded, 1 other command; 1 warning, 1 note"),
        "{stderr}"
    );
}

#[test]
fn errors_are_rendered_without_colour_and_exit_one() {
    let output = tern(&["check", &repository_file("tests/fixtures/errors/five-broken-rules.soar")]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(!stderr.contains('\u{1b}'), "no colour when stderr is not a terminal");
    assert_eq!(stderr.matches("Error:").count(), 5, "{stderr}");
    assert!(stderr.contains("five-broken-rules.soar:4:54"), "file, line and column: {stderr}");
    assert!(stderr.contains("4 productions loaded, 0 other commands; 5 errors"), "{stderr}");
}

#[test]
fn colour_can_be_forced() {
    let output = tern(&[
        "--color",
        "always",
        "check",
        &repository_file("tests/fixtures/errors/missing-arrow.soar"),
    ]);
    assert!(text(&output.stderr).contains('\u{1b}'));
}

#[test]
fn warnings_alone_exit_zero() {
    let output = tern(&["check", &repository_file("tests/fixtures/errors/suspicious-symbol.soar")]);
    assert!(output.status.success());
    assert!(text(&output.stderr).contains("W0001"));
}

#[test]
fn json_prints_one_object_per_diagnostic_per_line() {
    let output = tern(&[
        "--error-format",
        "json",
        "check",
        &repository_file("tests/fixtures/errors/five-broken-rules.soar"),
        &repository_file("tests/fixtures/errors/unclosed-brace.soar"),
    ]);
    assert_eq!(output.status.code(), Some(1));
    let stdout = text(&output.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 6, "{stdout}");
    for line in &lines {
        let value: serde_json::Value = serde_json::from_str(line).expect("each line is JSON");
        assert_eq!(value["severity"], "error");
        assert!(value["code"].as_str().is_some_and(|code| code.starts_with('E')));
        let label = &value["labels"][0];
        assert!(label["line"].as_u64().is_some() && label["column"].as_u64().is_some());
    }
    let first: serde_json::Value = serde_json::from_str(lines[0]).expect("JSON");
    assert_eq!(first["code"], "E0202");
    assert_eq!(first["labels"][0]["line"], 4);
    assert!(first["file"].as_str().is_some_and(|file| file.ends_with("five-broken-rules.soar")));
    assert!(text(&output.stderr).is_empty(), "JSON mode keeps stderr quiet");
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let output = tern(&["check", "no/such/file.soar"]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(text(&output.stderr), "error: cannot read `no/such/file.soar`: no such file\n");
}

#[test]
fn a_directory_is_an_error() {
    let directory = repository_file("tests/fixtures");
    let output = tern(&["check", &directory]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        text(&output.stderr),
        format!("error: cannot read `{directory}`: it is a directory\n")
    );
}

#[test]
fn a_file_that_is_not_utf8_is_an_error() {
    let path = scratch_file("latin1.soar", b"sp {caf\xe9 (state <s>) --> (<s> ^a b)}\n");
    let output = tern(&["check", &path.display().to_string()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("is not UTF-8 text (invalid byte at offset 7)"), "{stderr}");
}

#[test]
fn every_file_is_checked_even_after_a_bad_one() {
    let good = scratch_file("good.soar", b"sp {good (state <s>) --> (<s> ^a b)}\n");
    let output = tern(&["check", "missing.soar", &good.display().to_string()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("missing.soar") && stderr.contains("1 production loaded"), "{stderr}");
}

#[test]
fn unreadable_files_are_json_too() {
    let output = tern(&["--error-format", "json", "check", "missing.soar"]);
    assert_eq!(output.status.code(), Some(1));
    let value: serde_json::Value = serde_json::from_str(text(&output.stdout).trim()).expect("JSON");
    assert_eq!(value["code"], "io");
    assert_eq!(value["file"], "missing.soar");
}

/// A file whose rules parse but that the compiler refuses or warns about: no condition tests a
/// state, an action's object is bound nowhere, an RHS function does not exist, a rule replaces
/// one of the same name, and a rule repeats another under a new name.
const COMPILER_PROBLEMS: &str = "\
sp {no*state (<s> ^name count) --> (<s> ^seen yes)}
sp {unbound*action (state <s>) --> (<x> ^color red)}
sp {unknown*function (state <s>) --> (<s> ^v (frobnicate 1))}
sp {twice (state <s> ^a b) --> (<s> ^c d)}
sp {twice (state <s> ^a b) --> (<s> ^c e)}
sp {copy (state <s> ^a b) --> (<s> ^c e)}
";

#[test]
fn the_compilers_checks_are_reported_with_file_line_and_caret() {
    let path = scratch_file("compiler-problems.soar", COMPILER_PROBLEMS.as_bytes());
    let name = path.display().to_string();
    let output = tern(&["check", &name]);
    assert_eq!(output.status.code(), Some(1), "an error in the file is a failure");
    let stderr = text(&output.stderr);
    // Each error is an ariadne report: its code, a header with file, line and column, the
    // line of source and a caret under the place.
    for (code, line, column, caret_under) in [
        ("[E1002] Error: no condition tests a state", 1, 14, "(<s> ^name count)"),
        ("[E1011] Error: <x> is not bound on the left", 2, 37, "<x>"),
        ("[E1006] Error: no RHS function is named `frobnicate`", 3, 47, "frobnicate"),
    ] {
        let at = stderr.find(code).unwrap_or_else(|| panic!("{code} is reported: {stderr}"));
        let report = &stderr[at..];
        let header = format!("╭─[ {name}:{line}:{column} ]");
        let report = &report[..report.find("───╯").expect("the report ends")];
        assert!(report.contains(&header), "{code} has the header {header}: {report}");
        let source_line = COMPILER_PROBLEMS.lines().nth(line - 1).unwrap();
        assert!(report.contains(&format!(" {line} │ {source_line}")), "{report}");
        // The underline, on the line after the source, starts under the place's first
        // character (the source is ASCII, so characters are columns).
        let start = source_line.find(caret_under).unwrap();
        assert_eq!(start + 1, column, "{code}: the column is the place's");
        let lines: Vec<&str> = report.lines().collect();
        let shown = lines.iter().position(|text| text.ends_with(source_line)).unwrap();
        let margin = lines[shown].chars().count() - source_line.len();
        let underline = lines[shown + 1];
        let caret = underline.chars().position(|c| c == '─' || c == '┬').unwrap();
        assert_eq!(caret - margin, start, "{code}: the caret is under `{caret_under}`");
    }
    assert!(stderr.contains("[W1015] Warning: a rule named `twice` is already loaded"), "{stderr}");
    assert!(stderr.contains("[N1018] Advice: `copy` is not added"), "{stderr}");
    assert!(
        stderr.contains("2 productions loaded, 0 other commands; 3 errors, 1 warning, 1 note"),
        "{stderr}"
    );
}

#[test]
fn the_compilers_checks_are_json_lines_too() {
    let path = scratch_file("compiler-problems-json.soar", COMPILER_PROBLEMS.as_bytes());
    let output = tern(&["--error-format", "json", "check", &path.display().to_string()]);
    assert_eq!(output.status.code(), Some(1));
    let codes: Vec<String> = text(&output.stdout)
        .lines()
        .map(|line| {
            let value: serde_json::Value = serde_json::from_str(line).expect("each line is JSON");
            value["code"].as_str().expect("a code").to_owned()
        })
        .collect();
    assert_eq!(codes, ["E1002", "E1011", "E1006", "W1015", "N1018"]);
}

#[test]
fn the_older_forms_soar_loads_check_with_warnings_only() {
    let output = tern(&["check", &repository_file("tests/conformance/18-older-forms/agent.soar")]);
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    // `<` on ^problem-space and on ^desired, in Soar's words; the negation's <t> on the right.
    assert_eq!(stderr.matches("[W1020] Warning").count(), 2, "{stderr}");
    assert!(
        stderr.contains("The only allowable non-operator preference is REJECT - ."),
        "{stderr}"
    );
    assert_eq!(stderr.matches("[W1004] Warning").count(), 1, "{stderr}");
    assert!(stderr.contains("10 productions loaded, 0 other commands; 3 warnings"), "{stderr}");
}

/// The snippets of a report with two places each name their own place in their header.
#[test]
fn each_snippet_of_a_report_names_its_own_place() {
    let source = "\
sp {twice (state <s> ^a b) --> (<s> ^c d)}
sp {negated (state <s>)
   -(<s> ^block <b>)
-->
   (<s> ^missing <b>)}
sp {twice (state <s> ^a b) --> (<s> ^c e)}
";
    let path = scratch_file("two-places.soar", source.as_bytes());
    let name = path.display().to_string();
    let output = tern(&["check", &name]);
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let headers = |code: &str| -> Vec<String> {
        let at = stderr.find(code).unwrap_or_else(|| panic!("{code} is reported: {stderr}"));
        let report = &stderr[at..];
        let report = &report[..report.find("───╯").expect("the report ends")];
        report
            .lines()
            .filter_map(|line| {
                let start = line.find("─[ ")? + "─[ ".len();
                let end = line.rfind(" ]")?;
                Some(line[start..end].to_owned())
            })
            .collect()
    };
    // The replacing rule's name, then the rule it replaces.
    assert_eq!(headers("[W1015]"), [format!("{name}:6:5"), format!("{name}:1:5")]);
    // The use on the right, then the binding in the negation.
    assert_eq!(headers("[W1004]"), [format!("{name}:5:18"), format!("{name}:3:17")]);
}

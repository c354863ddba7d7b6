//! Deeply nested rules, end to end: `(` and `{` nest at most `MAX_NESTING_DEPTH` deep in a
//! body (docs/LANGUAGE.md, "Limits on input"). Deeper nesting is error E0218, reported alike
//! by `tern check`, `tern compile` and `tern run`, never a stack overflow; nesting up to the
//! limit loads, runs, prints and is excised on a test thread's 2 MiB stack.
//!
//! The rules are generated: nested RHS calls, nested negated conjunctions `-{ ... }`,
//! nested structured values `^a (^b ...)` and bare parentheses `^a ((( ... )))`. The too-deep
//! cases run the binary, since a stack overflow there would abort the test process.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};

use tern_grammar::MAX_NESTING_DEPTH;
use tern_grammar::codes::NESTING_TOO_DEEP;
use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

/// Writes a rule that nests a construct the given number of levels.
type Generator = fn(usize) -> String;

/// A rule whose action nests `levels` calls of `+`, `(+ 1 (+ 1 ... 1))`, under the action's
/// own parenthesis: its brackets nest `levels + 1` deep and its action writes `^v levels + 1`.
fn nested_calls(levels: usize) -> String {
    format!(
        "sp {{deep\n   (state <s> ^superstate nil)\n-->\n   (<s> ^v {}1{})\n}}\n",
        "(+ 1 ".repeat(levels),
        ")".repeat(levels)
    )
}

/// A rule with `levels` negated conjunctions, each inside the one before it, each with a
/// condition of its own; the innermost condition's parenthesis makes `levels + 1` levels.
fn nested_negations(levels: usize) -> String {
    let mut text = String::from("sp {deep\n   (state <s> ^superstate nil)\n");
    for level in 0..levels {
        text.push_str(&format!("   -{{ (<s> ^a{level} <x{level}>)\n"));
    }
    text.push_str(&"   }".repeat(levels));
    text.push_str("\n-->\n   (<s> ^v 1)\n}\n");
    text
}

/// A rule whose condition tests a structured value `levels` deep, `^a (^b (^b ... 1))`,
/// inside the condition's own parenthesis.
fn nested_structured_values(levels: usize) -> String {
    format!(
        "sp {{deep\n   (state <s> ^superstate nil ^a {}1{})\n-->\n   (<s> ^v 1)\n}}\n",
        "(^b ".repeat(levels),
        ")".repeat(levels)
    )
}

/// A condition whose value is `levels` bare parentheses: not the rule language at any depth.
fn nested_parentheses(levels: usize) -> String {
    format!(
        "sp {{deep\n   (state <s> ^superstate nil ^a {}1{})\n-->\n   (<s> ^v 1)\n}}\n",
        "(".repeat(levels),
        ")".repeat(levels)
    )
}

fn write_rule(name: &str, text: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("deep_nesting");
    std::fs::create_dir_all(&directory).expect("the test directory can be made");
    let path = directory.join(name);
    std::fs::write(&path, text).expect("the rule file can be written");
    path
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn tern(command: &str, path: &Path) -> Outcome {
    let output = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["--color", "never", command])
        .arg(path)
        .output()
        .expect("the tern binary runs");
    Outcome {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// `check`, `compile` and `run` each report the one nesting error, with its code, exit 1 and
/// do not crash.
fn assert_refused_alike(name: &str, text: &str) {
    let path = write_rule(name, text);
    let code = format!("[{NESTING_TOO_DEEP}]");
    for command in ["check", "compile", "run"] {
        let outcome = tern(command, &path);
        assert_eq!(
            outcome.code,
            Some(1),
            "`tern {command}` on {name} exits 1 (stderr: {})",
            outcome.stderr
        );
        assert!(
            !outcome.stderr.contains("panicked") && !outcome.stdout.contains("panicked"),
            "tern {command} panicked: {}",
            outcome.stderr
        );
        assert_eq!(
            outcome.stderr.matches(&code).count(),
            1,
            "`tern {command}` reports one nesting error:\n{}",
            outcome.stderr
        );
        assert_eq!(
            outcome.stderr.matches("Error:").count(),
            1,
            "and no other error:\n{}",
            outcome.stderr
        );
        assert!(
            outcome.stderr.contains(&format!("brackets nest more than {MAX_NESTING_DEPTH} deep")),
            "stderr: {}",
            outcome.stderr
        );
    }
}

#[test]
fn ten_thousand_nested_rhs_calls_are_refused_by_check_compile_and_run() {
    assert_refused_alike("calls-10000.soar", &nested_calls(10_000));
}

#[test]
fn five_thousand_nested_negated_conjunctions_are_refused_by_check_compile_and_run() {
    assert_refused_alike("negations-5000.soar", &nested_negations(5_000));
}

#[test]
fn ten_thousand_nested_structured_values_are_refused_by_check_compile_and_run() {
    assert_refused_alike("structured-10000.soar", &nested_structured_values(10_000));
}

/// The check is one pass over the tokens, and a body past the limit is not parsed, so a
/// hundred thousand levels give one error, not one a bracket (which, each rendered with the
/// long line, made the cost grow with the square of the depth).
#[test]
fn a_hundred_thousand_nested_parentheses_give_one_error() {
    assert_refused_alike("parentheses-100000.soar", &nested_parentheses(100_000));
}

#[test]
fn one_level_past_the_limit_is_refused_and_the_limit_itself_is_not() {
    let code = format!("[{NESTING_TOO_DEEP}]");
    let cases: [(&str, Generator); 3] = [
        ("calls", nested_calls),
        ("negations", nested_negations),
        ("structured", nested_structured_values),
    ];
    for (name, generate) in cases {
        let deepest = write_rule(&format!("{name}-limit.soar"), &generate(MAX_NESTING_DEPTH - 1));
        let too_deep = write_rule(&format!("{name}-past.soar"), &generate(MAX_NESTING_DEPTH));
        for command in ["check", "compile"] {
            let outcome = tern(command, &deepest);
            assert_eq!(outcome.code, Some(0), "`tern {command}` on {name}: {}", outcome.stderr);
            let outcome = tern(command, &too_deep);
            assert_eq!(outcome.code, Some(1), "`tern {command}` on {name}: {}", outcome.stderr);
            assert!(outcome.stderr.contains(&code), "stderr: {}", outcome.stderr);
        }
    }
}

fn session() -> (Session, Arc<Mutex<Vec<u8>>>) {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    (session, buffer)
}

/// Loads a rule at the limit, runs it, prints it and excises it, on this test's thread (2 MiB
/// of stack, a debug build): every walk over the rule, its network and its RHS fits.
fn load_run_print_and_excise(text: &str) -> String {
    let (mut session, buffer) = session();
    session.source_text(&SourceText { name: "<deep>".into(), text: text.into() });
    session.source_text(&SourceText {
        name: "<commands>".into(),
        text: "run 1\nprint s1\nprint deep\nexcise deep\n".into(),
    });
    let text =
        String::from_utf8(buffer.lock().expect("no test panicked").clone()).expect("UTF-8 output");
    assert!(!session.had_errors(), "the rule loads and runs:\n{text}");
    text
}

#[test]
fn rhs_calls_at_the_limit_load_run_and_print() {
    let output = load_run_print_and_excise(&nested_calls(MAX_NESTING_DEPTH - 1));
    assert!(
        output.contains(&format!("^v {MAX_NESTING_DEPTH}")),
        "the calls add up to {MAX_NESTING_DEPTH}:\n{output}"
    );
    assert!(output.contains("sp {deep"), "the rule is printed:\n{output}");
}

#[test]
fn negated_conjunctions_at_the_limit_load_run_and_print() {
    let output = load_run_print_and_excise(&nested_negations(MAX_NESTING_DEPTH - 1));
    assert!(output.contains("^v 1"), "nothing matches inside the negations:\n{output}");
    assert!(output.contains("sp {deep"), "the rule is printed:\n{output}");
}

#[test]
fn structured_values_at_the_limit_load_run_and_print() {
    let output = load_run_print_and_excise(&nested_structured_values(MAX_NESTING_DEPTH - 1));
    let (working_memory, _) = output.split_once("sp {deep").expect("the rule is printed");
    assert!(!working_memory.contains("^v 1"), "no working memory has that structure:\n{output}");
    assert!(output.contains("sp {deep"), "the rule is printed:\n{output}");
}

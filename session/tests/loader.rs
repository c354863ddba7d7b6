//! Sourcing through a session's loader: an embedded tree of rule files (as the standard
//! library is carried in a binary), relative `source` commands inside it, diagnostics that name
//! its files, and command lines executed from Rust.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_session::{EmbeddedLoader, Session, SessionOptions, SharedOutput};

/// A small tree: `load.soar` sources its neighbours, one of which sources a file of another
/// folder; `broken.soar` has a rule with an error between two good ones.
static TREE: &[(&str, &str)] = &[
    ("greet/load.soar", "source propose.soar\nsource apply.soar\n"),
    (
        "greet/propose.soar",
        "sp {greet*propose (state <s> ^superstate nil -^greeted) --> (<s> ^operator <o> +) (<o> ^name greet)}\n",
    ),
    ("greet/apply.soar", "source ../common/write.soar\n"),
    (
        "common/write.soar",
        "sp {greet*apply (state <s> ^operator.name greet) --> (<s> ^greeted yes) (write |hello|) (halt)}\n",
    ),
    (
        "broken.soar",
        "sp {good*one (state <s>) --> (<s> ^a 1)}\nsp {bad (state <s>) --> (<x> ^a 1)}\nsp {good*two (state <s>) --> (<s> ^b 1)}\n",
    ),
];

/// Bytes written to a session's output, shared with the test.
type Buffer = Arc<Mutex<Vec<u8>>>;

/// A session over the tree whose output and errors each go to a buffer of their own.
fn session() -> (Session, Buffer, Buffer) {
    let output = Arc::new(Mutex::new(Vec::<u8>::new()));
    let errors = Arc::new(Mutex::new(Vec::<u8>::new()));
    let (shared_output, shared_errors): (SharedOutput, SharedOutput) =
        (output.clone(), errors.clone());
    let mut session =
        Session::new(shared_output, SessionOptions::default()).with_errors(shared_errors);
    session.set_loader(EmbeddedLoader::new("stdlib", TREE));
    (session, output, errors)
}

fn text(buffer: &Buffer) -> String {
    String::from_utf8(buffer.lock().unwrap().clone()).expect("UTF-8 output")
}

#[test]
fn an_embedded_file_sources_its_neighbours_and_runs() {
    let (mut session, output, errors) = session();
    session.source_path(Path::new("greet/load.soar")).expect("the tree has the file");
    assert_eq!(text(&errors), "");
    assert!(!session.had_errors());
    assert_eq!(session.agent().productions().count(), 2, "both rules loaded");
    assert!(session.execute_line("run 5"), "run is a good command");
    let output = text(&output);
    assert!(output.contains("Total: 2 productions sourced."), "{output}");
    assert!(output.contains("hello"), "the agent ran: {output}");
}

#[test]
fn diagnostics_name_the_embedded_file() {
    let (mut session, _, errors) = session();
    session.source_path(Path::new("broken.soar")).expect("the tree has the file");
    assert!(session.had_errors());
    let errors = text(&errors);
    assert!(errors.contains("<stdlib/broken.soar>:2:"), "{errors}");
    assert_eq!(session.agent().productions().count(), 2, "the good rules still loaded");
}

#[test]
fn a_missing_embedded_file_is_a_command_error() {
    let (mut session, _, errors) = session();
    assert!(!session.execute_line("source greet/nope.soar\necho after"));
    assert!(session.had_errors());
    assert_eq!(text(&errors), "error: cannot read `greet/nope.soar`: stdlib has no such file\n");
}

#[test]
fn executed_lines_are_named_in_diagnostics_and_errors_do_not_stick() {
    let (mut session, output, errors) = session();
    assert!(session.execute_line("watch 0"));
    assert!(!session.execute_line("sp {bad (state <s>) --> (<x> ^a 1)}"));
    assert!(session.execute_line("echo fine"), "a later good line reports no error");
    assert!(session.had_errors(), "the session remembers that something failed");
    assert!(text(&errors).contains("<line 2>:1:"), "{}", text(&errors));
    assert!(text(&output).ends_with("fine\n"));
}

/// The directory commands work inside an embedded tree: its folders are the directories.
#[test]
fn the_directory_stack_walks_an_embedded_tree() {
    let (mut session, output, errors) = session();
    assert!(session.execute_line("pushd greet\npwd\nls\nsource load.soar\npopd\ndirs\nls"));
    let text = String::from_utf8(output.lock().unwrap().clone()).unwrap();
    assert!(text.contains("<stdlib/greet>\napply.soar\nload.soar\npropose.soar\n"), "{text}");
    assert!(text.contains("Total: 2 productions sourced."), "{text}");
    assert!(text.contains("<stdlib>\nbroken.soar\ncommon/\ngreet/\n"), "{text}");
    assert!(!session.execute_line("cd nowhere"));
    let errors = String::from_utf8(errors.lock().unwrap().clone()).unwrap();
    assert!(errors.contains("cd: stdlib has no directory `nowhere`"), "{errors}");
}

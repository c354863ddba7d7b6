//! Scripted REPL sessions: each `tests/fixtures/repl/NAME.txt` is fed to the REPL core line
//! by line, and the transcript (prompts, the lines typed, replies, the trace and errors, in
//! the order they happened) is the snapshot `tests/snapshots/repl-NAME.snap`. A fixture whose
//! first line is `# format: json` runs with `--format json`.

#[path = "support/pty.rs"]
mod pty;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern::repl::{LineOutcome, Repl};
use tern::{ColorChoice, ErrorFormat, GlobalOptions, OutputFormat};
use tern_session::{SharedOutput, SourceText};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/repl")
}

/// A REPL whose output and errors go to one buffer.
fn scripted_repl(format: OutputFormat) -> (Repl, Arc<Mutex<Vec<u8>>>) {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let global = GlobalOptions { color: ColorChoice::Never, error_format: ErrorFormat::Human };
    (Repl::new(output.clone(), output, format, global), buffer)
}

/// Runs a script through the REPL core and returns the transcript.
fn transcript(script: &str) -> String {
    let format =
        if script.starts_with("# format: json") { OutputFormat::Json } else { OutputFormat::Text };
    let (mut repl, buffer) = scripted_repl(format);
    repl.run_reader(script.as_bytes(), true);
    let text = String::from_utf8(buffer.lock().unwrap().clone()).expect("the transcript is UTF-8");
    // Run times differ from run to run; the rest of each line does not.
    text.lines().map(mask_times).collect::<Vec<_>>().join("\n") + "\n"
}

/// Replaces the timing fields of `stats` output with `<time>`.
fn mask_times(line: &str) -> String {
    if let Some(start) = line.find("\"kernel_seconds\":") {
        let rest = &line[start..];
        let end = rest.find([',', '}']).map_or(line.len(), |end| start + end);
        return format!("{}\"kernel_seconds\":\"<time>\"{}", &line[..start], &line[end..]);
    }
    line.to_owned()
}

#[test]
fn scripted_sessions() {
    let mut names: Vec<PathBuf> = std::fs::read_dir(fixtures())
        .expect("the fixture folder exists")
        .map(|entry| entry.expect("a readable entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "txt"))
        .collect();
    names.sort();
    assert!(!names.is_empty(), "there are REPL fixtures");
    for path in names {
        let name = path.file_stem().and_then(|s| s.to_str()).expect("a UTF-8 name").to_owned();
        let script = std::fs::read_to_string(&path).expect("the fixture is readable");
        let snapshot = format!("----- SESSION\n{}", transcript(&script));
        insta::with_settings!({ snapshot_path => "snapshots", prepend_module_to_snapshot => false, omit_expression => true }, {
            insta::assert_snapshot!(format!("repl-{name}"), snapshot);
        });
    }
}

#[test]
fn productions_may_span_lines_and_exit_ends_the_session() {
    let (mut repl, buffer) = scripted_repl(OutputFormat::Text);
    assert_eq!(repl.feed_line("sp {two*lines"), LineOutcome::Continue);
    assert_eq!(repl.prompt(), tern::repl::CONTINUATION_PROMPT);
    assert_eq!(
        repl.feed_line("   (state <s> ^superstate nil) --> (<s> ^seen yes)}"),
        LineOutcome::Done
    );
    assert_eq!(repl.prompt(), tern::repl::PROMPT);
    assert_eq!(repl.feed_line("print --all"), LineOutcome::Done);
    assert_eq!(repl.feed_line("exit"), LineOutcome::Quit);
    let text = String::from_utf8(buffer.lock().unwrap().clone()).unwrap();
    assert_eq!(text, "two*lines \n");
}

#[test]
fn an_interrupt_stops_a_run_and_keeps_the_agent() {
    let (mut repl, buffer) = scripted_repl(OutputFormat::Text);
    repl.feed_line("sp {loop*propose (state <s> ^superstate nil) --> (<s> ^operator <o> + =) (<o> ^name spin)}");
    repl.feed_line("watch 0");
    // The flag as Ctrl-C leaves it: raised while the run goes on. Raised beforehand it would
    // be cleared when the line is taken, so raise it from the trace sink's side: here the
    // run is asked for forever and the flag is set before the agent starts.
    // Ctrl-C raises the flag while the run goes on. `feed_line` lowers a flag raised while
    // nothing ran, so this run goes through the session with the flag already raised.
    let flag = repl.interrupt_flag();
    flag.store(true, std::sync::atomic::Ordering::SeqCst);
    let source = SourceText { name: "<test>".into(), text: "run\n".into() };
    repl.session.source_text(&source);
    let text = String::from_utf8(buffer.lock().unwrap().clone()).unwrap();
    assert!(text.contains("The run was interrupted."), "{text}");
    buffer.lock().unwrap().clear();
    repl.feed_line("print --stack");
    let text = String::from_utf8(buffer.lock().unwrap().clone()).unwrap();
    assert!(text.contains("==>S: S1"), "the agent is still there: {text}");
}

#[test]
fn visualize_writes_graphviz_files() {
    let (mut repl, buffer) = scripted_repl(OutputFormat::Text);
    repl.feed_line(
        "sp {v*elaborate (state <s> ^superstate nil) --> (<s> ^thing <t>) (<t> ^name |a b|)}",
    );
    repl.feed_line("run -e 2");
    let directory = std::env::temp_dir();
    let wm = directory.join(format!("tern-visualize-wm-{}.dot", std::process::id()));
    let rete = directory.join(format!("tern-visualize-rete-{}.dot", std::process::id()));
    repl.feed_line(&format!("visualize wm {}", wm.display()));
    repl.feed_line(&format!("visualize rete {}", rete.display()));
    let wm_text = std::fs::read_to_string(&wm).expect("the WM drawing was written");
    let rete_text = std::fs::read_to_string(&rete).expect("the network drawing was written");
    let _ = std::fs::remove_file(&wm);
    let _ = std::fs::remove_file(&rete);
    assert!(wm_text.starts_with("digraph wm {"), "{wm_text}");
    assert!(wm_text.contains("\"S1\" -> \"T1\" [label=\"thing\"];"), "{wm_text}");
    assert!(wm_text.contains("label=\"|a b|\""), "{wm_text}");
    assert!(rete_text.starts_with("digraph rete {"), "{rete_text}");
    assert!(rete_text.contains("v*elaborate"), "{rete_text}");
    let text = String::from_utf8(buffer.lock().unwrap().clone()).unwrap();
    assert_eq!(text.matches("Wrote ").count(), 2, "{text}");
}

#[test]
fn per_cycle_statistics_are_recorded_after_track_and_maxima_always() {
    let bench = Path::new(env!("CARGO_MANIFEST_DIR")).join("rules/bench/count.soar");
    let script = format!(
        "source {}\nwatch 0\nrun 4\nstats --cycle-csv\nstats --max\nstats --track\nrun 3\nstats --cycle-csv\nstats --reset\nstats --max\n",
        bench.display()
    );
    let text = transcript(&script);
    assert!(text.contains("Per-cycle statistics are not being tracked"), "{text}");
    // Every count-up decision fires one proposal and one application and changes 8 WMEs.
    let maxima = text.split("Single decision cycle maximums:").nth(1).expect("stats --max replied");
    assert!(maxima.lines().any(|l| l.starts_with("Firing count") && l.contains(" 2 ")), "{maxima}");
    let csv: Vec<&str> = text
        .lines()
        .filter(|line| line.split(',').count() == 5 && !line.starts_with("dc"))
        .collect();
    assert_eq!(csv.len(), 3, "only the cycles run while tracking are rows: {text}");
    for row in csv {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(&fields[2..], ["8", "2", "18"], "{row}");
    }
    let after_reset =
        text.rsplit("Single decision cycle maximums:").next().expect("a second --max");
    assert!(
        after_reset.lines().any(|l| l.starts_with("Firing count") && l.trim_end().ends_with('0')),
        "{after_reset}"
    );
}

/// The REPL on a pseudo-terminal (the real line editor, tests/support/pty.rs): lines pasted at
/// once, or typed while a run is busy, are each executed in turn, none dropped.
mod on_a_terminal {
    use std::io::Write;
    use std::path::{Path, PathBuf};

    use super::pty::repl_on_terminal;

    /// A scratch directory of this test, emptied first (the history file goes there).
    fn scratch(name: &str) -> PathBuf {
        let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("repl-pty").join(name);
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).expect("a scratch directory");
        directory
    }

    /// Whether the screen shows `line` as a whole line (a reply; the lines typed follow a
    /// prompt).
    fn has_line(screen: &str, line: &str) -> bool {
        screen.split('\n').any(|shown| shown.trim_end_matches('\r') == line)
    }

    #[test]
    fn lines_pasted_at_once_each_run() {
        let dir = scratch("paste");
        let (mut child, mut keyboard, screen) = repl_on_terminal(&[], &dir);
        // The editor asks the terminal where the cursor is before its first prompt, and would
        // take keys typed meanwhile for the answer: paste once the prompt is there.
        let prompt = screen.wait_for("tern % ", 0);
        // A paste without bracketed paste: the terminal sends every line at once.
        keyboard.write_all(b"echo pasted-1\recho pasted-2\recho pasted-3\r").unwrap();
        screen.wait_for("pasted-3\r\n", prompt);
        let shown = screen.wait_for("tern % ", screen.wait_for("echo pasted-3", prompt));
        let text = screen.text();
        for reply in ["pasted-1", "pasted-2", "pasted-3"] {
            assert!(has_line(&text[..shown], reply), "no reply {reply:?}:\n{text}");
        }
        keyboard.write_all(b"exit\r").unwrap();
        let status = child.wait();
        assert!(status.success(), "{status}; the output:\n{}", screen.text());
    }

    #[test]
    fn a_production_pasted_over_several_lines_is_read_until_its_braces_close() {
        let dir = scratch("production");
        let (mut child, mut keyboard, screen) = repl_on_terminal(&[], &dir);
        let prompt = screen.wait_for("tern % ", 0);
        keyboard
            .write_all(
                b"sp {pasted*elaborate\r   (state <s> ^superstate nil)\r-->\r   (<s> ^pasted yes)\r}\rrun 1\rprint s1\r",
            )
            .unwrap();
        // The rule was read whole and fired: the top state shows what it made.
        let printed = screen.wait_for("^pasted yes", screen.wait_for("(S1 ", prompt));
        screen.wait_for("tern % ", printed);
        let text = screen.text();
        assert!(!text.contains("error"), "the production loaded:\n{text}");
        keyboard.write_all(b"exit\r").unwrap();
        let status = child.wait();
        assert!(status.success(), "{status}; the output:\n{}", screen.text());
    }

    #[test]
    fn lines_typed_while_a_run_is_busy_run_after_it() {
        let dir = scratch("typed-ahead");
        let count = Path::new(env!("CARGO_MANIFEST_DIR")).join("rules/bench/count.soar");
        let (mut child, mut keyboard, screen) = repl_on_terminal(&[&count], &dir);
        let prompt = screen.wait_for("tern % ", 0);
        keyboard.write_all(b"watch 0\r").unwrap();
        let prompt = screen.wait_for("tern % ", prompt);
        keyboard.write_all(b"run 2000\r").unwrap();
        let started = screen.wait_for("run 2000", prompt);
        // Typed ahead: the run is busy (or just ended), and the editor is not reading.
        std::thread::sleep(std::time::Duration::from_millis(50));
        keyboard.write_all(b"echo typed-1\r").unwrap();
        keyboard.write_all(b"echo typed-2\r").unwrap();
        let summary = screen.wait_for("decision cycles executed", started);
        screen.wait_for("typed-2\r\n", summary);
        let shown = screen.wait_for("tern % ", screen.wait_for("echo typed-2", summary));
        let text = screen.text();
        for reply in ["typed-1", "typed-2"] {
            assert!(has_line(&text[..shown], reply), "no reply {reply:?}:\n{text}");
        }
        keyboard.write_all(b"exit\r").unwrap();
        let status = child.wait();
        assert!(status.success(), "{status}; the output:\n{}", screen.text());
    }
}

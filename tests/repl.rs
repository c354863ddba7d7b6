//! Scripted REPL sessions: each `tests/fixtures/repl/NAME.txt` is fed to the REPL core line
//! by line, and the transcript (prompts, the lines typed, replies, the trace and errors, in
//! the order they happened) is the snapshot `tests/snapshots/repl-NAME.snap`. A fixture whose
//! first line is `# format: json` runs with `--format json`.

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
    assert_eq!(text, "two*lines\n");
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

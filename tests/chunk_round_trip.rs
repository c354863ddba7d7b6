//! Learned chunks are reloadable source. For every chunk learned by the agents of
//! tests/fixtures/chunks/ and tests/fixtures/ebc/ and by conformance cases 07, 08 and 14:
//!
//! * printed, parsed again and compiled, it is the same rule: a network holding only the
//!   reloaded rule dumps exactly as one holding only the live chunk, the two are equivalent,
//!   and the agent refuses the reloaded rule, under another name, as a duplicate;
//! * saved (`learned_rules_source`) and loaded into a fresh agent with the same rules, it makes
//!   that agent repeat the task exactly as the agent that learned it repeats it after `init`:
//!   the same decisions, writes and learned rules, so no impasse where the learned agent had
//!   none.
//!
//! The tests of duplicates are here too: a learned rule equal to a loaded one up to variable
//! names and condition order is not added, and sourcing one reports it and counts it.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_compiler::ir::RuleKind;
use tern_compiler::network::Network;
use tern_runtime::Agent;
use tern_runtime::Loaded;
use tern_runtime::trace::{TraceEvent, TraceSink, format_decision};
use tern_session::{Session, SharedOutput, SourceText};

/// The decisions, writes and learned rules of a run, in the order they happened.
struct Recorder(Arc<Mutex<Vec<String>>>);

impl TraceSink for Recorder {
    fn event(&mut self, event: TraceEvent) {
        let mut lines = self.0.lock().unwrap();
        match event {
            TraceEvent::Decision { cycle, depth, decision } => {
                lines.push(format_decision(cycle, depth, &decision))
            }
            TraceEvent::Write { text } => lines.push(format!("write {text:?}")),
            TraceEvent::Learned { rule } => lines.push(format!("learned {rule}")),
            TraceEvent::Halted => lines.push("halted".into()),
            _ => {}
        }
    }
}

/// A session whose trace is recorded and whose replies and errors go to a buffer.
struct Recorded {
    session: Session,
    trace: Arc<Mutex<Vec<String>>>,
    output: Arc<Mutex<Vec<u8>>>,
}

impl Recorded {
    fn new() -> Recorded {
        let trace = Arc::new(Mutex::new(Vec::new()));
        let output = Arc::new(Mutex::new(Vec::<u8>::new()));
        let shared: SharedOutput = output.clone();
        let session = Session::builder(shared.clone())
            .trace_sink(Box::new(Recorder(trace.clone())))
            .errors(shared)
            .build();
        Recorded { session, trace, output }
    }

    fn source(&mut self, name: &str, text: &str) {
        self.session.source_text(&SourceText { name: name.into(), text: text.into() });
        assert!(
            !self.session.had_errors(),
            "{name} runs without an error:\n{}",
            self.take_output()
        );
    }

    fn take_trace(&self) -> Vec<String> {
        std::mem::take(&mut *self.trace.lock().unwrap())
    }

    fn take_output(&self) -> String {
        String::from_utf8(std::mem::take(&mut *self.output.lock().unwrap())).expect("UTF-8 output")
    }
}

/// An agent that learns: the file that drives it, the rules and settings it starts from, and
/// the commands that run its task.
struct Case {
    name: String,
    driver: PathBuf,
    rules: String,
    task: String,
}

fn is_task_command(line: &str) -> bool {
    line == "init" || line.starts_with("run ") || line == "run"
}

fn cases() -> Vec<Case> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cases = Vec::new();
    let mut fixtures: Vec<PathBuf> = Vec::new();
    for folder in ["tests/fixtures/chunks", "tests/fixtures/ebc"] {
        let mut found: Vec<PathBuf> = std::fs::read_dir(root.join(folder))
            .expect("the fixture directory exists")
            .map(|entry| entry.expect("a readable entry").path())
            .filter(|path| path.extension().is_some_and(|extension| extension == "soar"))
            .collect();
        found.sort();
        fixtures.extend(found);
    }
    for path in fixtures {
        let text = std::fs::read_to_string(&path).expect("the fixture is readable");
        let (task, rules): (Vec<&str>, Vec<&str>) =
            text.lines().partition(|line| is_task_command(line.trim_end()));
        cases.push(Case {
            name: path.file_stem().and_then(|s| s.to_str()).expect("a UTF-8 name").to_owned(),
            driver: path.clone(),
            rules: rules.join("\n") + "\n",
            task: task.join("\n") + "\n",
        });
    }
    for case in ["07-tie-chunking", "08-opnochange-result", "14-lookahead"] {
        let directory = root.join("tests/conformance").join(case);
        let driver = std::fs::read_to_string(directory.join("run.soar")).expect("a driver");
        let agent = std::fs::read_to_string(directory.join("agent.soar")).expect("an agent");
        let task: Vec<&str> = driver.lines().filter(|line| is_task_command(line)).collect();
        cases.push(Case {
            name: case.to_owned(),
            driver: directory.join("run.soar"),
            rules: format!("chunk always\n{agent}"),
            task: task.join("\n") + "\n",
        });
    }
    cases
}

/// Runs a case's driver: the agent has learned what the case learns.
fn learn(case: &Case) -> Recorded {
    let mut recorded = Recorded::new();
    recorded.session.source_path(&case.driver).expect("the driver sources");
    assert!(!recorded.session.had_errors(), "{}: the driver runs without an error", case.name);
    recorded.take_trace();
    recorded.take_output();
    recorded
}

fn symbol_text(agent: &Agent) -> impl Fn(tern_compiler::symbols::Symbol) -> String + '_ {
    |symbol| {
        let mut text = String::new();
        agent.symbols().write_symbol(&mut text, symbol);
        text
    }
}

/// The network of one rule alone, as text.
fn dump_alone(agent: &Agent, rule: tern_compiler::ir::Rule) -> String {
    let mut network = Network::new();
    assert!(network.add(rule).is_ok(), "a rule alone in a network is no duplicate");
    network.dump(&symbol_text(agent))
}

#[test]
fn every_learned_chunk_printed_and_reloaded_is_the_same_rule() {
    let mut checked = 0;
    for case in cases() {
        let mut recorded = learn(&case);
        let agent = recorded.session.agent_mut();
        let chunks: Vec<(String, String)> = agent
            .productions()
            .in_load_order()
            .into_iter()
            .filter(|(_, info)| info.kind == RuleKind::Chunk)
            .map(|(_, info)| (info.name.clone(), tern_grammar::print_production(&info.source)))
            .collect();
        for (name, printed) in chunks {
            let (parsed, diagnostics) = tern_grammar::parse_production(&printed);
            let mut parsed = parsed.unwrap_or_else(|| {
                panic!("{}: {name} parses again: {diagnostics:?}\n{printed}", case.name)
            });
            let (reloaded, diagnostics) = agent.lower(&parsed);
            let reloaded = reloaded.unwrap_or_else(|| {
                panic!("{}: {name} compiles again: {diagnostics:?}\n{printed}", case.name)
            });
            let id = agent.productions().by_name(&name).expect("the chunk is loaded");
            let live = agent.rule(id).expect("a loaded chunk has a rule").clone();
            assert!(
                tern_compiler::equivalence::equivalent(&live, &reloaded),
                "{}: {name} reloaded is equivalent to the live chunk",
                case.name
            );
            assert_eq!(
                dump_alone(agent, reloaded),
                dump_alone(agent, live),
                "{}: {name} reloaded compiles to the live chunk's network:\n{printed}",
                case.name
            );
            parsed.name.text = format!("reloaded*{name}").into();
            let count = agent.productions().count();
            let (loaded, _) = agent.add_production(parsed);
            assert_eq!(
                loaded,
                Loaded::Duplicate { of: name.clone() },
                "{}: {name} reloaded under another name is a duplicate of it",
                case.name
            );
            assert_eq!(agent.productions().count(), count, "{}: nothing is added", case.name);
            checked += 1;
        }
    }
    assert!(checked >= 20, "the cases learn at least 20 chunks between them ({checked})");
}

#[test]
fn saved_chunks_make_a_fresh_agent_repeat_the_task_as_the_learned_agent_does() {
    for case in cases() {
        let mut learned = learn(&case);
        let saved = learned.session.agent().learned_rules_source();
        let n_chunks = learned.session.agent().productions().count_of(RuleKind::Chunk);
        learned.source("<init>", "init");
        // `init-soar` traces the new top state as decision 0, as Soar does; the fresh agent
        // has no such line.
        learned.take_trace();
        learned.source("<repeat>", &format!("srand 1\n{}", case.task));
        let learned_trace = learned.take_trace();

        let mut fresh = Recorded::new();
        fresh.source("<rules>", &case.rules);
        fresh.source("<saved chunks>", &saved);
        assert_eq!(
            fresh.session.agent().productions().count_of(RuleKind::Chunk),
            n_chunks,
            "{}: every saved chunk loads",
            case.name
        );
        fresh.take_trace();
        fresh.source("<repeat>", &format!("srand 1\n{}", case.task));
        let fresh_trace = fresh.take_trace();
        assert!(
            learned_trace.iter().any(|line| line == "halted"),
            "{}: the repeated task ends",
            case.name
        );
        assert_eq!(
            fresh_trace, learned_trace,
            "{}: the fresh agent with the saved chunks repeats the task as the learned agent does",
            case.name
        );
    }
}

/// The case with this name, learned.
fn learned(name: &str) -> Recorded {
    let case = cases().into_iter().find(|case| case.name == name).expect("the case exists");
    learn(&case)
}

#[test]
fn a_rule_equal_to_a_chunk_up_to_names_and_condition_order_is_not_added() {
    let mut recorded = learned("relational-tests");
    let agent = recorded.session.agent_mut();
    let (name, source) = agent
        .productions()
        .in_load_order()
        .into_iter()
        .find(|(_, info)| info.kind == RuleKind::Chunk)
        .map(|(_, info)| (info.name.clone(), info.source.clone()))
        .expect("the agent learned a chunk");
    // Other variable names (`<s1>` becomes `<v_s1>`), the conditions after the first in the
    // opposite order, another rule name.
    let printed = tern_grammar::print_production(&source);
    let renamed: String = {
        let mut out = String::new();
        let mut chars = printed.chars().peekable();
        while let Some(c) = chars.next() {
            out.push(c);
            if c == '<' && chars.peek().is_some_and(|next| next.is_ascii_alphabetic()) {
                out.push_str("v_");
            }
        }
        out
    };
    let (parsed, diagnostics) = tern_grammar::parse_production(&renamed);
    let mut copy = parsed.unwrap_or_else(|| panic!("the renamed chunk parses: {diagnostics:?}"));
    assert_ne!(copy.conditions, source.conditions, "the variables were renamed");
    copy.conditions[1..].reverse();
    copy.name.text = "copy*of*a*chunk".into();
    let chunks = agent.productions().count_of(RuleKind::Chunk);
    let (loaded, _) = agent.add_production_as(copy, Some(RuleKind::Chunk));
    assert_eq!(loaded, Loaded::Duplicate { of: name });
    assert_eq!(agent.productions().count_of(RuleKind::Chunk), chunks, "the count stays");
}

#[test]
fn a_chunk_learned_twice_in_one_wave_is_added_once() {
    // Both clear blocks of pile 1 are marked by one rule in one wave of decision 3; each firing
    // learns a chunk, and the second is a duplicate of the first.
    let recorded = learned("negation-and-ncc");
    let agent = &recorded.session.agent();
    let chunks: Vec<&str> = agent
        .productions()
        .in_load_order()
        .into_iter()
        .filter(|(_, info)| info.kind == RuleKind::Chunk)
        .map(|(_, info)| info.name.as_str())
        .collect();
    assert_eq!(chunks, ["chunk*examine*mark*clear*t3-1", "chunk*examine*apply*done*t4-1"]);
    assert_eq!(agent.stats().chunk_duplicates, 1, "the second is counted as a duplicate");
    let mark = agent.productions().by_name("examine*mark*clear").expect("the rule is loaded");
    let firings = agent.productions().info(mark).expect("loaded").firing_count;
    assert_eq!(firings, 2, "the rule that made the marks fired twice");
}

#[test]
fn rerunning_a_task_after_init_adds_no_chunk() {
    // earlier-result.soar runs its task, calls `init` and runs it again.
    for name in ["earlier-result", "07-tie-chunking", "08-opnochange-result", "rhs-math"] {
        let mut recorded = learned(name);
        let case = cases().into_iter().find(|case| case.name == name).expect("the case exists");
        let chunks = recorded.session.agent().productions().count_of(RuleKind::Chunk);
        assert!(chunks > 0, "{name}: the first run learns");
        recorded.source("<repeat>", &format!("init\nchunk always\n{}", case.task));
        assert_eq!(
            recorded.session.agent().productions().count_of(RuleKind::Chunk),
            chunks,
            "{name}: the chunk count stays"
        );
        assert!(
            !recorded.take_trace().iter().any(|line| line.starts_with("learned")),
            "{name}: nothing is learned again"
        );
    }
}

#[test]
fn sourcing_a_rule_that_duplicates_a_loaded_one_says_so_and_counts_it() {
    let mut recorded = learned("rhs-math");
    let saved = recorded.session.agent().learned_rules_source();
    // The saved chunks under other names, and a user rule written differently.
    let copies = saved.replace("sp {chunk*", "sp {copy*");
    let user = "sp {orders*propose*finish*again\n   (state <state> ^current 4)\n-->\n   (<state> ^operator <op> +)\n   (<op> ^name finish)\n}\n";
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("chunk-duplicates.soar");
    std::fs::write(&path, format!("{copies}\n{user}")).expect("the temporary file is written");
    recorded.session.source_path(&path).expect("the file sources");
    let _ = std::fs::remove_file(&path);
    let output = recorded.take_output();
    let chunk_names: Vec<String> = recorded
        .session
        .agent()
        .productions()
        .in_load_order()
        .into_iter()
        .filter(|(_, info)| info.kind == RuleKind::Chunk)
        .map(|(_, info)| info.name.clone())
        .collect();
    assert_eq!(chunk_names.len(), 2, "the agent learned two chunks");
    let mut expected = String::new();
    for name in &chunk_names {
        let copy = name.replacen("chunk*", "copy*", 1);
        expected.push_str(&format!("Ignoring {copy} because it is a duplicate of {name}\n"));
    }
    expected.push_str(
        "Ignoring orders*propose*finish*again because it is a duplicate of orders*propose*finish\n",
    );
    expected.push_str("\nTotal: 0 productions sourced. 3 productions ignored.\n");
    assert_eq!(output, expected);
}

#[test]
fn tern_run_save_chunks_writes_the_learned_chunks() {
    let case = cases().into_iter().find(|case| case.name == "bottom-up").expect("the case exists");
    let expected = learn(&case).session.agent().learned_rules_source();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bottom-up-chunks.soar");
    let _ = std::fs::remove_file(&path);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_tern"))
        .arg("run")
        .arg(&case.driver)
        .arg("--save-chunks")
        .arg(&path)
        .output()
        .expect("the tern binary runs");
    assert!(run.status.success(), "tern run succeeds: {}", String::from_utf8_lossy(&run.stderr));
    let saved = std::fs::read_to_string(&path).expect("the chunks were saved");
    let _ = std::fs::remove_file(&path);
    assert!(saved.contains("sp {chunkx2*deep*answer*t5-2"), "the file holds the chunks:\n{saved}");
    assert_eq!(saved, expected);

    let unwritable = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-directory/chunks.soar");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_tern"))
        .arg("run")
        .arg(&case.driver)
        .arg("--save-chunks")
        .arg(&unwritable)
        .output()
        .expect("the tern binary runs");
    assert_eq!(run.status.code(), Some(1), "a file that cannot be written is an error");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.starts_with("error: --save-chunks: cannot write"), "{stderr}");
}

#[test]
fn the_learning_benchmark_learns_one_chunk_per_situation() {
    // rules/bench/learn.soar with 20 situations instead of 1,000.
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("rules/bench/learn.soar"),
    )
    .expect("the benchmark agent is readable");
    assert!(source.contains("^limit 1000\n"), "the limit is where the benchmark replaces it");
    let source = source.replace("^limit 1000\n", "^limit 20\n");
    let mut recorded = Recorded::new();
    recorded.source("learn.soar", &format!("chunk always\n{source}\nrun\n"));
    let first = recorded.take_trace();
    let chunks = recorded.session.agent().productions().count_of(RuleKind::Chunk);
    assert_eq!(chunks, 20, "one chunk per situation");
    assert_eq!(first.iter().filter(|line| line.contains("no-change")).count(), 20);
    assert_eq!(first.len(), 3 * 20 + 1 + 20 + 2, "decisions, learned rules, the write, the halt");
    recorded.source("<again>", "init\nrun\n");
    let second = recorded.take_trace();
    assert!(!second.iter().any(|line| line.contains("no-change")), "no impasse the second time");
    assert_eq!(second.iter().filter(|line| line.contains("   O: ")).count(), 2 * 20 + 1);
    assert_eq!(recorded.session.agent().productions().count_of(RuleKind::Chunk), 20);
}

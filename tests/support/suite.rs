//! What the two suites recorded from Soar 9.6.3 share (included by tests/conformance.rs and
//! tests/differential.rs with `#[path]`): a case's driver runs through Tern's command
//! interpreter, and what tests/conformance/README.md says must match is compared with the
//! recorded `expected.json`: the decision trace, the agent's writes, the decision and firing
//! counts, each run's reply, the per-rule firing counts, whether the agent halted, and the
//! number of live chunks and justifications; every chunk and justification Soar printed must
//! equal, up to variable names and condition order, the one Tern learned or printed. A case
//! with an `after.txt` also has each of those commands' replies, recorded after the driver in
//! `expected-after.txt`, compared as text.
//!
//! Every item is compared and the differences are collected, so one failing case shows them
//! all. A suite may name items it knows to differ, each with its reason ([`Exception`]): such
//! an item must still differ, so the list stays true when a fix makes it match.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::Deserialize;
use tern_session::{Session, SharedOutput};

use crate::recorder::{Recorded, Recorder};

#[derive(Debug, Deserialize)]
struct Expected {
    decisions: u64,
    firings: u64,
    chunks: Option<u64>,
    justifications: Option<u64>,
    halted: bool,
    runs: Vec<ExpectedRun>,
    rule_firings: BTreeMap<String, u64>,
    output: Vec<String>,
    trace: Vec<String>,
}

#[derive(Debug, Deserialize, PartialEq)]
struct ExpectedRun {
    decisions: u64,
    firings: u64,
}

/// An item of a case known to differ from Soar: `item` is the name the comparison gives it
/// (`trace`, `output`, `runs`, `after: print --depth 2 s1`, ...), `reason` says why.
pub struct Exception {
    pub case: &'static str,
    pub item: &'static str,
    pub reason: &'static str,
}

/// The items compared so far and the differences found.
struct Comparison {
    case: String,
    differences: Vec<(String, String)>,
}

impl Comparison {
    fn item<T: PartialEq + std::fmt::Debug>(&mut self, item: &str, ours: T, soar: T) {
        if ours != soar {
            self.differences.push((item.to_owned(), format!("Soar:\n{soar:#?}\nTern:\n{ours:#?}")));
        }
    }

    fn text(&mut self, item: &str, ours: &str, soar: &str) {
        if ours != soar {
            // The first line that differs, then both texts whole.
            let first = soar.lines().zip(ours.lines()).position(|(a, b)| a != b);
            let first = first.unwrap_or(soar.lines().count().min(ours.lines().count())) + 1;
            let detail =
                format!("first difference at line {first}\n--- Soar\n{soar}--- Tern\n{ours}");
            self.differences.push((item.to_owned(), detail));
        }
    }

    /// Fails on every difference not excepted, and on every exception of this case whose item
    /// now matches.
    fn finish(self, exceptions: &[Exception]) {
        let excepted: Vec<&Exception> =
            exceptions.iter().filter(|exception| exception.case == self.case).collect();
        let mut failures = Vec::new();
        for (item, detail) in &self.differences {
            if !excepted.iter().any(|exception| exception.item == item) {
                failures.push(format!("{}: {item} differs from Soar:\n{detail}", self.case));
            }
        }
        for exception in &excepted {
            if !self.differences.iter().any(|(item, _)| item == exception.item) {
                failures.push(format!(
                    "{}: {} now matches Soar; remove its exception ({})",
                    self.case, exception.item, exception.reason
                ));
            }
        }
        assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    }
}

/// A suite's folder under tests/.
pub fn case_dir(suite: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join(suite).join(name)
}

/// Runs a case's driver and compares everything the suite's README says must match, and
/// gives the session back for more checks. With `collect_every_decision` the symbol collector
/// runs at every input phase, so a symbol kept anywhere the collector does not look is freed
/// (and its slot reused) at once, and the case shows it. With `messages` the errors and
/// warnings Soar printed while the driver ran (`Error: ...`, `Warning: ...`, in order) are
/// compared with the ones Tern reported (item `messages`).
pub fn check_case(
    suite: &str,
    name: &str,
    collect_every_decision: bool,
    messages: bool,
    exceptions: &[Exception],
) -> Session {
    let dir = case_dir(suite, name);
    let expected: Expected = serde_json::from_str(
        &std::fs::read_to_string(dir.join("expected.json")).expect("the case has expected.json"),
    )
    .expect("expected.json parses");
    let mut comparison = Comparison { case: name.to_owned(), differences: Vec::new() };
    let recorded = Arc::new(Mutex::new(Recorded::default()));
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    // Errors go to a buffer of their own: they are shown when a case fails, and an
    // after-command's errors are part of its reply, as in Soar's.
    let error_buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let errors: SharedOutput = error_buffer.clone();
    let mut session = Session::builder(output.clone())
        .trace_sink(Box::new(Recorder(recorded.clone())))
        .errors(errors)
        .build();
    session.agent_mut().set_collect_every_decision(collect_every_decision);
    session.source_path(&dir.join("run.soar")).expect("the driver sources");
    eprint!("{}", printed(&error_buffer));
    if messages {
        let soar_text =
            std::fs::read_to_string(dir.join("expected.txt")).expect("the case has expected.txt");
        let reported = recorded.lock().unwrap().messages.join("\n");
        comparison.item("messages", message_lines(&reported), message_lines(live_part(&soar_text)));
    }
    check_printed_justifications(name, &dir, &printed(&buffer), &mut session);

    {
        let recorded = recorded.lock().unwrap();
        comparison.item("trace", &recorded.decisions, &expected.trace);
        let mut lines: Vec<String> = recorded.written.split('\n').map(str::to_owned).collect();
        if lines.first().is_some_and(String::is_empty) {
            lines.remove(0);
        }
        while lines.last().is_some_and(String::is_empty) {
            lines.pop();
        }
        comparison.item("output", &lines, &expected.output);
    }
    let stats = session.agent().stats();
    comparison.item("decisions", stats.decisions, expected.decisions);
    comparison.item("firings", stats.firings, expected.firings);
    let runs: Vec<ExpectedRun> = session
        .runs()
        .iter()
        .map(|run| ExpectedRun { decisions: run.decisions, firings: run.firings })
        .collect();
    comparison.item("runs", &runs, &expected.runs);
    let driver = std::fs::read_to_string(dir.join("run.soar")).expect("the case has run.soar");
    let listed_kinds = driver
        .lines()
        .any(|line| line.starts_with("production firing-counts") && line.contains(" --"));
    let firing_counts: BTreeMap<String, u64> = if listed_kinds {
        // The driver listed some kinds of rules (19: `--chunks`): Soar's counts are those
        // lines, so Tern's reply to the same command is compared.
        firing_count_lines(&printed(&buffer))
    } else {
        session
            .agent()
            .productions()
            .in_load_order()
            .into_iter()
            .map(|(_, info)| (info.name.clone(), info.firing_count))
            .collect()
    };
    comparison.item("rule_firings", &firing_counts, &expected.rule_firings);
    comparison.item("halted", session.agent().is_halted(), expected.halted);
    check_learned_rules(name, &dir, &mut session);
    use tern_compiler::ir::RuleKind;
    let productions = session.agent().productions();
    if let Some(chunks) = expected.chunks {
        comparison.item("chunks", productions.count_of(RuleKind::Chunk) as u64, chunks);
    }
    if let Some(justifications) = expected.justifications {
        comparison.item(
            "justifications",
            productions.count_of(RuleKind::Justification) as u64,
            justifications,
        );
    }
    check_after_commands(&dir, &mut session, &buffer, &error_buffer, &mut comparison);
    comparison.finish(exceptions);
    session
}

/// The commands of `after.txt`, run after the driver, each reply compared with the one Soar
/// gave (recorded in `expected-after.txt` under a `----- COMMAND` line).
fn check_after_commands(
    dir: &Path,
    session: &mut Session,
    output: &Arc<Mutex<Vec<u8>>>,
    errors: &Arc<Mutex<Vec<u8>>>,
    comparison: &mut Comparison,
) {
    let Ok(recorded) = std::fs::read_to_string(dir.join("expected-after.txt")) else {
        return;
    };
    for (command, soar) in after_sections(&recorded) {
        output.lock().unwrap().clear();
        errors.lock().unwrap().clear();
        session.execute_line(&command);
        let ours = format!("{}{}", printed(output), printed(errors));
        comparison.text(&format!("after: {command}"), &ours, &soar);
    }
}

/// The `(command, reply)` sections of an `expected-after.txt`.
fn after_sections(text: &str) -> Vec<(String, String)> {
    let mut sections: Vec<(String, String)> = Vec::new();
    for line in text.split_inclusive('\n') {
        if let Some(command) = line.strip_prefix("----- ") {
            sections.push((command.trim_end().to_owned(), String::new()));
        } else if let Some((_, reply)) = sections.last_mut() {
            reply.push_str(line);
        }
    }
    sections
}

/// The part of a recorded `expected.txt` printed while the driver ran: after the line
/// `Sourcing input file run.soar...`, before the first accumulated reply (`srand`'s).
fn live_part(text: &str) -> &str {
    let start = text.find("Sourcing input file run.soar...\n").map_or(0, |at| at + 32);
    let end = text[start..]
        .find("Random number generator seed set to")
        .map_or(text.len(), |at| start + at);
    &text[start..end]
}

/// The errors and warnings in `text`, from their `Error:`/`Warning:`/`WARNING:` (or `Goal
/// stack depth exceeded`) to the end of their line (Soar glues a message to the trace line
/// before it).
fn message_lines(text: &str) -> Vec<String> {
    let mut messages = Vec::new();
    for line in text.lines() {
        let starts = ["Error:", "Warning:", "WARNING:", "Goal stack depth exceeded"]
            .iter()
            .filter_map(|prefix| line.find(prefix));
        if let Some(start) = starts.min() {
            messages.push(line[start..].trim_end().to_owned());
        }
    }
    messages
}

/// The `%6d:  NAME` lines of `production firing-counts` replies, as a map.
fn firing_count_lines(text: &str) -> BTreeMap<String, u64> {
    text.lines()
        .filter_map(|line| {
            let (count, name) = line.split_once(":  ")?;
            let count = count.trim_start().parse().ok()?;
            (!name.is_empty() && !name.contains(' ')).then(|| (name.to_owned(), count))
        })
        .collect()
}

/// What the session has written to `output` (a byte buffer).
fn printed(output: &Arc<Mutex<Vec<u8>>>) -> String {
    String::from_utf8_lossy(&output.lock().unwrap()).into_owned()
}

/// The rules printed in `text` whose names start with `prefix`, as source; Soar's replies may
/// begin on the line of the reply before.
fn printed_rules(text: &str, prefix: &str) -> Vec<String> {
    let mut rules = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find(&format!("sp {{{prefix}")) {
        let body = &rest[start..];
        let end = body.find("\n}\n").map_or(body.len(), |end| end + 3);
        rules.push(body[..end].to_owned());
        rest = &body[end..];
    }
    rules
}

/// A printed justification as a rule that loads: without its `:justification` flag, and
/// with each identifier (`S1`, `O3`) turned into a variable of the same name.
fn as_loadable(text: &str) -> String {
    let text = text.replace(":justification ;# not reloadable", "");
    let is_word = |c: char| c.is_ascii_alphanumeric() || "*-_<>".contains(c);
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut index = 0;
    while index < chars.len() {
        let starts_word = index == 0 || !is_word(chars[index - 1]);
        let digits = chars[index + 1..].iter().take_while(|c| c.is_ascii_digit()).count();
        let end = index + 1 + digits;
        if starts_word
            && chars[index].is_ascii_uppercase()
            && digits > 0
            && chars.get(end).is_none_or(|&c| !is_word(c))
        {
            out.push('<');
            out.extend(&chars[index..end]);
            out.push('>');
            index = end;
        } else {
            out.push(chars[index]);
            index += 1;
        }
    }
    out
}

/// Every justification Soar printed in the driver was printed by Tern under the same name,
/// and is the same rule up to condition order (its identifiers are literal in both).
fn check_printed_justifications(name: &str, dir: &Path, ours: &str, session: &mut Session) {
    let expected =
        std::fs::read_to_string(dir.join("expected.txt")).expect("the case has expected.txt");
    let lower = |session: &mut Session, text: &str, whose: &str| {
        let text = as_loadable(text);
        let (production, diagnostics) = tern_grammar::parse_production(&text);
        let production = production
            .unwrap_or_else(|| panic!("{name}: {whose} justification parses: {diagnostics:?}"));
        let (rule, diagnostics) = session.agent_mut().lower(&production);
        let rule =
            rule.unwrap_or_else(|| panic!("{name}: {whose} justification checks: {diagnostics:?}"));
        (production.name.text.to_string(), rule)
    };
    let ours: Vec<(String, tern_compiler::ir::Rule, String)> = printed_rules(ours, "justify")
        .into_iter()
        .map(|text| {
            let (name, rule) = lower(session, &text, "Tern's");
            (name, rule, text)
        })
        .collect();
    for text in printed_rules(&expected, "justify") {
        let (justification, soar_rule) = lower(session, &text, "Soar's");
        let (_, our_rule, our_text) = ours
            .iter()
            .find(|(ours, _, _)| *ours == justification)
            .unwrap_or_else(|| panic!("{name}: Tern printed no justification {justification}"));
        assert!(
            tern_compiler::equivalence::equivalent(our_rule, &soar_rule),
            "{name}: {justification} differs from Soar's:\n{text}\nTern printed:\n{our_text}"
        );
    }
}

/// Every chunk Soar printed (`print --full --chunks` in the driver) was learned by Tern under
/// the same name, and is the same rule up to variable names and condition order.
fn check_learned_rules(name: &str, dir: &Path, session: &mut Session) {
    let expected =
        std::fs::read_to_string(dir.join("expected.txt")).expect("the case has expected.txt");
    let mut texts = Vec::new();
    let mut current: Option<String> = None;
    for line in expected.lines() {
        if current.is_none() && line.starts_with("sp {chunk") {
            current = Some(String::new());
        }
        if let Some(text) = current.as_mut() {
            text.push_str(line);
            text.push('\n');
            if line == "}" {
                texts.push(current.take().expect("a chunk is being read"));
            }
        }
    }
    for text in texts {
        let (production, diagnostics) = tern_grammar::parse_production(&text);
        let production =
            production.unwrap_or_else(|| panic!("{name}: Soar's chunk parses: {diagnostics:?}"));
        let chunk_name = production.name.text.clone();
        let (soar_rule, diagnostics) = session.agent_mut().lower(&production);
        let soar_rule =
            soar_rule.unwrap_or_else(|| panic!("{name}: Soar's chunk checks: {diagnostics:?}"));
        let ours = session
            .agent()
            .productions()
            .by_name(&chunk_name)
            .unwrap_or_else(|| panic!("{name}: Tern learned no rule named {chunk_name}"));
        let our_rule = session.agent().rule(ours).expect("a loaded production has a rule");
        assert!(
            tern_compiler::equivalence::equivalent(our_rule, &soar_rule),
            "{name}: {chunk_name} differs from Soar's:\n{}\nTern learned:\n{}",
            text,
            tern_grammar::print_production(
                &session.agent().productions().info(ours).expect("loaded").source
            )
        );
    }
}

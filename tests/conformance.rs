//! The Soar 9.6.3 conformance suite: each case's driver runs through Tern's command
//! interpreter, and what tests/conformance/README.md says must match is compared with the
//! recorded `expected.json`: the decision trace, the agent's writes, the decision and firing
//! counts, each run's reply, the per-rule firing counts, whether the agent halted, and the
//! number of live chunks and justifications; every chunk and justification Soar printed must
//! equal, up to variable names and condition order, the one Tern learned or printed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::Deserialize;
use tern_session::{Session, SharedOutput};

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

#[path = "support/recorder.rs"]
mod recorder;

use recorder::{Recorded, Recorder};

fn case_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance").join(name)
}

/// Runs a case's driver and compares everything the suite's README says must match, and
/// gives the session back for more checks. With `collect_every_decision` the symbol collector
/// runs at every input phase, so a symbol kept anywhere the collector does not look is freed
/// (and its slot reused) at once, and the case shows it.
fn check_case(name: &str, collect_every_decision: bool) -> Session {
    let dir = case_dir(name);
    let expected: Expected = serde_json::from_str(
        &std::fs::read_to_string(dir.join("expected.json")).expect("the case has expected.json"),
    )
    .expect("expected.json parses");
    let recorded = Arc::new(Mutex::new(Recorded::default()));
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    // Errors are not compared; they go to stderr, where a failing case shows them.
    let errors: SharedOutput = Arc::new(Mutex::new(std::io::stderr()));
    let mut session = Session::builder(output.clone())
        .trace_sink(Box::new(Recorder(recorded.clone())))
        .errors(errors)
        .build();
    session.agent_mut().set_collect_every_decision(collect_every_decision);
    session.source_path(&dir.join("run.soar")).expect("the driver sources");
    check_printed_justifications(name, &dir, &printed(&buffer), &mut session);

    let recorded = recorded.lock().unwrap();
    assert_eq!(recorded.decisions, expected.trace, "{name}: the decision trace");
    let mut lines: Vec<String> = recorded.written.split('\n').map(str::to_owned).collect();
    if lines.first().is_some_and(String::is_empty) {
        lines.remove(0);
    }
    while lines.last().is_some_and(String::is_empty) {
        lines.pop();
    }
    assert_eq!(lines, expected.output, "{name}: the agent's writes");
    let stats = session.agent().stats();
    assert_eq!(stats.decisions, expected.decisions, "{name}: decisions");
    assert_eq!(stats.firings, expected.firings, "{name}: production firings");
    let runs: Vec<ExpectedRun> = session
        .runs()
        .iter()
        .map(|run| ExpectedRun { decisions: run.decisions, firings: run.firings })
        .collect();
    assert_eq!(runs, expected.runs, "{name}: the run replies");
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
    assert_eq!(firing_counts, expected.rule_firings, "{name}: production firing-counts");
    assert_eq!(session.agent().is_halted(), expected.halted, "{name}: halted");
    check_learned_rules(name, &dir, &mut session);
    use tern_compiler::ir::RuleKind;
    let productions = session.agent().productions();
    if let Some(chunks) = expected.chunks {
        assert_eq!(productions.count_of(RuleKind::Chunk) as u64, chunks, "{name}: chunks");
    }
    if let Some(justifications) = expected.justifications {
        assert_eq!(
            productions.count_of(RuleKind::Justification) as u64,
            justifications,
            "{name}: live justifications"
        );
    }
    session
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

macro_rules! conformance {
    ($($test:ident => $case:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                check_case($case, false);
            }
        )*

        /// Every case again, with the symbol collector running at every input phase.
        mod collecting_every_decision {
            $(
                #[test]
                fn $test() {
                    super::check_case($case, true);
                }
            )*
        }
    };
}

conformance! {
    count => "01-count",
    elaboration => "02-elaboration",
    negation => "03-negation",
    tests => "04-tests",
    preferences => "05-preferences",
    tie_justification => "06-tie-justification",
    tie_chunking => "07-tie-chunking",
    opnochange_result => "08-opnochange-result",
    substates => "09-substates",
    conflict_constraint => "10-conflict-constraint",
    rhs_functions => "11-rhs-functions",
    smem => "12-smem",
    epmem => "13-epmem",
    io_links => "15-io-links",
    parse_corner_cases => "16-parse-corner-cases",
    lookahead => "14-lookahead",
    older_forms => "18-older-forms",
    commands => "19-commands",
}

/// 17-join-order: the rules join nine values of one multi-valued attribute; in Soar's
/// condition order they are cheap (the whole case takes milliseconds), joined as a cross
/// product they would never finish. Beyond what every case checks, no rule may hold more
/// than a few hundred partial matches at the end: a count, not a time, so the guard is the
/// same on any machine (the cross product would hold 9^9).
#[test]
fn join_order() {
    let session = check_case("17-join-order", false);
    let agent = session.agent();
    for (production, info) in agent.productions().in_load_order() {
        let matches = agent.partial_matches(production).expect("a loaded production");
        let tokens: usize = matches.conditions.iter().filter_map(|condition| condition.count).sum();
        assert!(tokens <= 500, "{} holds {tokens} partial matches", info.name);
    }
}

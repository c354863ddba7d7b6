//! Random command lines never panic.
//!
//! Each case loads an agent that ties, evaluates in substates and learns (so there are
//! substates, chunks, justifications, preferences and memories to inspect), then gives the
//! session a sequence of command lines built from every command's own words (its options,
//! subcommands and setting names) mixed with identifiers, numbers, patterns and junk. Whatever
//! the words, each command either does its work or reports an error; the session goes on.
//! Commands that touch the file system (`source`, `visualize`, `chunk --save`, memory
//! `path` settings) are left out, and every `run` is bounded, so a case ends.
//!
//! `TERN_COMMAND_CASES` sets the number of cases (default 200).

use std::sync::{Arc, Mutex};

use proptest::prelude::*;
use tern_session::{Session, SessionOptions, SharedOutput, SourceText};

#[path = "support/panics.rs"]
mod panics;
use panics::with_input_on_panic;

/// Two operators tie; the tie substate evaluates each, prefers the better one, and learns.
const AGENT: &str = r#"
chunk always
smem --add { (<p> ^name bob ^office <o>) (<o> ^name |main office|) }
sp {propose*move
   (state <s> ^superstate nil -^done)
-->
   (<s> ^operator <a> + ^operator <b> +)
   (<a> ^name move ^cost 3)
   (<b> ^name move ^cost 5)
}
sp {tie*prefer-cheaper
   (state <t> ^impasse tie ^superstate <s> ^item <x> { <> <x> <y> })
   (<x> ^cost <cx>)
   (<y> ^cost { > <cx> })
-->
   (<s> ^operator <x> > <y>)
}
sp {tie*query
   (state <t> ^impasse tie ^smem.command <c>)
-->
   (<c> ^query <q>)
   (<q> ^name bob)
}
sp {apply*move
   (state <s> ^operator <o>)
   (<o> ^name move ^cost <c>)
-->
   (<s> ^done <c>)
   (write |moved at cost | <c> (crlf))
}
"#;

/// Words every command may get.
const COMMON: &[&str] = &[
    "s1",
    "S1",
    "S2",
    "O1",
    "O2",
    "I1",
    "L1",
    "Z9",
    "0",
    "1",
    "3",
    "-1",
    "99999999999999999999",
    "2.5",
    "*",
    "^operator",
    "^name",
    "(*",
    "^operator",
    "*)",
    "(S1",
    "^done",
    "*)",
    "propose*move",
    "apply*move",
    "tie*prefer-cheaper",
    "chunk*tie*prefer-cheaper*t1-1",
    "justify1",
    "--format",
    "json",
    "--depth",
    "--bogus",
    "-",
    "--",
    "|x y|",
    "{",
    "}",
    "@",
    "@L1",
];

/// Each command and the words of its own.
const COMMANDS: &[(&str, &[&str])] = &[
    ("run", &["-d", "-e", "-p", "2", "1"]),
    ("step", &[]),
    ("init", &[]),
    (
        "print",
        &[
            "--depth",
            "--tree",
            "--internal",
            "--all",
            "--chunks",
            "--justifications",
            "--defaults",
            "--stack",
            "--full",
            "--user",
            "-d",
            "-t",
            "-i",
            "-a",
            "-c",
            "-j",
            "-s",
            "-f",
        ],
    ),
    ("p", &["-d", "2", "--tree"]),
    ("pc", &[]),
    ("ps", &[]),
    ("wmes", &[]),
    ("matches", &["--assertions", "--retractions", "--names", "--timetags", "--wmes", "-a"]),
    ("preferences", &["--names", "--wmes", "operator", "^operator", "done", "-n", "-w"]),
    ("production", &["firing-counts", "excise", "break", "matches", "-c"]),
    ("fc", &["5", "0"]),
    ("excise", &["--all", "--chunks", "--default", "--user", "--rl", "--never-fired"]),
    ("watch", &["0", "1", "2", "3", "4", "5", "6", "--level", "--wmes", "--productions"]),
    (
        "stats",
        &[
            "--rete",
            "--memory",
            "--max",
            "--cycle",
            "--cycle-csv",
            "--track",
            "--stop-track",
            "--reset",
        ],
    ),
    (
        "soar",
        &["max-elaborations", "max-goal-depth", "stop-phase", "stop", "init", "apply", "decide"],
    ),
    (
        "decide",
        &[
            "indifferent-selection",
            "--first",
            "--last",
            "--softmax",
            "--epsilon-greedy",
            "--boltzmann",
            "--epsilon",
            "--temperature",
            "numeric-indifferent-mode",
            "--sum",
            "--avg",
            "set-random-seed",
            "0.5",
        ],
    ),
    ("srand", &["7", "0"]),
    ("echo", &["hello", "|x|"]),
    (
        "chunk",
        &[
            "always",
            "never",
            "only",
            "except",
            "--set",
            "bottom-only",
            "max-chunks",
            "allow-local-negations",
            "on",
            "off",
            "true",
            "yes",
        ],
    ),
    ("multi-attributes", &["name", "3"]),
    ("help", &["run", "print", "nope"]),
    (
        "smem",
        &[
            "--enable",
            "--disable",
            "--add",
            "--query",
            "--remove",
            "--init",
            "--stats",
            "--set",
            "--get",
            "learning",
            "activation-mode",
            "recency",
            "base-level",
            "frequency",
            "on",
            "off",
            "{",
            "(<x>",
            "^name",
            "bob)",
            "}",
            "(@1",
            "^name",
            "*)",
        ],
    ),
    (
        "epmem",
        &[
            "--enable",
            "--disable",
            "--init",
            "--stats",
            "--print",
            "--set",
            "--get",
            "learning",
            "trigger",
            "dc",
            "output",
            "exclusions",
            "balance",
            "graph-match",
            "on",
            "off",
            "1",
            "0",
        ],
    ),
    (
        "explain",
        &[
            "chunk",
            "chunk*tie*prefer-cheaper*t1-1",
            "justify1",
            "propose*move",
            "all",
            "on",
            "list-chunks",
            "list-justifications",
            "formation",
            "instantiation",
            "wm-trace",
            "explanation-trace",
            "stats",
            "identity",
            "?",
            "1",
        ],
    ),
    (
        "trace",
        &[
            "--learning",
            "print",
            "--epmem",
            "--smem",
            "--wma",
            "--rl",
            "--gds",
            "remove",
            "?",
            "-L",
            "2",
        ],
    ),
    (
        "wm",
        &[
            "add",
            "remove",
            "activation",
            "s1",
            "foo",
            "*",
            "^bar",
            "+",
            "3",
            "--set",
            "decay-rate",
            "--stats",
        ],
    ),
    ("rl", &["--set", "--get", "learning", "on", "--stats", "discount-rate", "0.5"]),
    (
        "soar",
        &["?", "version", "max-gp", "timers", "wait-snc", "on", "tcl", "max-nil-output-cycles"],
    ),
    ("output", &["agent-writes", "warnings", "print-depth", "on", "off", "3"]),
    ("gp", &["{a (state <s>) --> (<s> ^x [1 2])}", "{b [}", "{}"]),
    ("alias", &["zz", "print", "-r", "s1", "p"]),
    ("time", &["print", "s1", "stats"]),
    (
        "production",
        &["find", "(<s> ^name *)", "--rhs", "firing-counts", "--chunks", "--fired", "0"],
    ),
    ("pf", &["(<s> ^name *)", "^name", "--chunks"]),
    ("dirs", &[]),
    ("pwd", &[]),
    ("popd", &[]),
    ("stats", &["-d", "-l", "-t", "-T", "-c", "-C", "--sort", "-2"]),
    ("svs", &["--enable", "x"]),
    ("p", &["<s>", "<o>", "<ss>", "<ts>", "@", "@1"]),
];

fn word<'a>(command: &[&'a str], choice: u16) -> &'a str {
    let choice = usize::from(choice);
    if !command.is_empty() && choice % 3 != 0 {
        command[(choice / 3) % command.len()]
    } else {
        COMMON[(choice / 3) % COMMON.len()]
    }
}

/// A command line from a command and the choices of its words.
fn line(command: u8, words: &[u16]) -> String {
    let (name, own) = COMMANDS[usize::from(command) % COMMANDS.len()];
    let mut text = String::from(name);
    for &choice in words {
        text.push(' ');
        text.push_str(word(own, choice));
    }
    // A run is always bounded: at most a few units, whatever its other words say.
    if name == "run" {
        text.push_str(" 3");
    }
    text.push('\n');
    text
}

fn session() -> (Session, Arc<Mutex<Vec<u8>>>) {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: SharedOutput = buffer.clone();
    let session = Session::new(output.clone(), SessionOptions::default()).with_errors(output);
    (session, buffer)
}

fn cases() -> u32 {
    std::env::var("TERN_COMMAND_CASES").ok().and_then(|text| text.parse().ok()).unwrap_or(200)
}

#[test]
fn the_agent_loads_and_learns() {
    let (mut session, buffer) = session();
    session.source_text(&SourceText { name: "<agent>".into(), text: AGENT.into() });
    session.source_text(&SourceText { name: "<run>".into(), text: "run 5\npc\n".into() });
    assert!(!session.had_errors(), "the agent loads and runs");
    let text = String::from_utf8(buffer.lock().unwrap().clone()).expect("UTF-8 output");
    assert!(text.contains("moved at cost 3"), "the cheaper operator wins the tie:\n{text}");
    assert!(text.contains("Learned chunk*tie*prefer-cheaper"), "the tie substate learns:\n{text}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn random_command_lines_never_panic(
        lines in prop::collection::vec(
            (any::<u8>(), prop::collection::vec(any::<u16>(), 0..5)),
            1..12,
        ),
        first_run in 0u8..4,
    ) {
        // Most cases start from a run, so that there are substates, chunks and memories.
        let mut script = format!("run {first_run}\n");
        script.extend(lines.iter().map(|(command, words)| line(*command, words)));
        let input = format!("the commands that failed:\n{script}");
        with_input_on_panic(&input, || {
            let (mut session, _buffer) = session();
            session.source_text(&SourceText { name: "<agent>".into(), text: AGENT.into() });
            for (index, text) in script.lines().enumerate() {
                session.source_text(&SourceText {
                    name: format!("<line {}>", index + 1),
                    text: format!("{text}\n"),
                });
            }
        });
    }
}

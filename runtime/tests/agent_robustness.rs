//! Whole agents from random rules never panic.
//!
//! Each case writes a handful of productions from a small vocabulary: proposals with every
//! kind of preference, applications that add and remove WMEs and make new objects, rules in
//! substates that return results to the superstate (so justifications and chunks are built
//! from random reasoning), negations, conjunctive negations, relational tests, RHS math and
//! text functions, `halt`, `interrupt`, and semantic and episodic memory commands. The agent
//! runs with learning on or off, then is reinitialized and run again. Whatever the rules do
//! (tie, conflict, constraint failure, endless substates, endless elaboration), the run must
//! end at its bound with no panic, every learned rule must print as source that parses
//! back without an error, and every chunk loaded again from its printed source must be
//! refused as a duplicate of itself.
//!
//! `TERN_AGENT_CASES` sets the number of cases (default 200).

use proptest::prelude::*;

#[path = "../../tests/support/panics.rs"]
mod panics;
use panics::with_input_on_panic;
use tern_compiler::ir::RuleKind;
use tern_grammar::ast::Item;
use tern_runtime::agent::LearningMode;
use tern_runtime::{Agent, Loaded, RunUnit};

const ATTRS: [&str; 4] = ["a", "b", "c", "d"];
const VALUES: [&str; 4] = ["x", "y", "1", "2.5"];
const PREFERENCES: [&str; 9] = ["+", "+ !", "+ ~", "+ >", "+ <", "+ =", "+ = 0.5", "-", "+ > <o2>"];

/// One attribute, value or preference, by number.
fn pick<'a>(list: &[&'a str], choice: u8) -> &'a str {
    list[usize::from(choice) % list.len()]
}

/// A value test or action value: a constant, a bound variable, or a function of one.
fn value(choice: u8) -> String {
    match choice % 7 {
        0..=3 => pick(&VALUES, choice / 7).to_owned(),
        4 => "<v>".to_owned(),
        5 => "(+ <v> 1)".to_owned(),
        _ => "(concat <v> |-|)".to_owned(),
    }
}

/// A condition on the state (or, for a substate rule, its superstate) beyond the first.
fn condition(choice: u8, on: &str) -> String {
    let attr = pick(&ATTRS, choice);
    match (choice / 4) % 6 {
        0 => format!("({on} ^{attr} <v>)"),
        1 => format!("({on} ^{attr} {{ <v> > 1 }})"),
        2 => format!("-({on} ^{attr} {})", pick(&VALUES, choice / 3)),
        3 => format!("-{{({on} ^{attr} <w>) (<w> ^{} <v>)}}", pick(&ATTRS, choice / 5)),
        4 => format!("({on} ^{attr} << x y 1 >>)"),
        _ => format!("({on} ^operator <op>) (<op> ^name {})", pick(&ATTRS, choice / 3)),
    }
}

/// The text of one production, shaped by `seed`.
fn production(index: usize, seed: &[u8; 8]) -> String {
    let [kind, c1, c2, a1, a2, p1, v1, extra] = *seed;
    let attr = pick(&ATTRS, a1);
    let other = pick(&ATTRS, a2);
    match kind % 8 {
        // A proposal with a preference (binary ones refer to another proposal's operator).
        0 | 1 => format!(
            "sp {{r{index}*propose\n  (state <s> ^superstate nil)\n  {}\n-->\n  (<s> ^operator <o> {})\n  (<o> ^name {attr})\n}}\n",
            condition(c1, "<s>"),
            pick(&PREFERENCES, p1).replace("<o2>", "<o>")
        ),
        // An application: changes the state, sometimes makes an object, sometimes stops.
        2 | 3 => {
            let stop = match extra % 6 {
                0 => "(halt)",
                1 => "(interrupt)",
                2 => "(write |v=| <v> (crlf))",
                _ => "",
            };
            format!(
                "sp {{r{index}*apply\n  (state <s> ^operator <o>)\n  (<o> ^name {attr})\n  {}\n-->\n  (<s> ^{other} {} ^{attr} <n>)\n  (<n> ^{} {})\n  (<s> ^{other} <v> -)\n  {stop}\n}}\n",
                condition(c1, "<s>"),
                value(v1),
                pick(&ATTRS, c2),
                value(extra),
            )
        }
        // An elaboration that can feed itself.
        4 => format!(
            "sp {{r{index}*elaborate\n  (state <s> ^{attr} <v>)\n  {}\n-->\n  (<s> ^{other} {})\n}}\n",
            condition(c1, "<s>"),
            value(v1)
        ),
        // A substate rule that returns a result (or a preference) to the superstate.
        5 | 6 => format!(
            "sp {{r{index}*substate\n  (state <ss> ^superstate <s>)\n  {}\n  {}\n-->\n  (<s> ^{other} {})\n  (<ss> ^{attr} {})\n}}\n",
            condition(c1, "<s>"),
            condition(c2, "<ss>"),
            value(v1),
            value(extra)
        ),
        // A memory command in a substate, from what the superstate holds.
        _ => {
            let command = match extra % 3 {
                0 => format!("(<ss> ^smem.command <c>) --> (<c> ^query <q>) (<q> ^{attr} <v>)"),
                1 => format!("(<ss> ^epmem.command <c>) --> (<c> ^query <q>) (<q> ^{attr} <v>)"),
                _ => "(<ss> ^smem.result.retrieved <r>) (<r> ^name <v>) --> (<s> ^found <v>)"
                    .to_owned(),
            };
            format!(
                "sp {{r{index}*memory\n  (state <ss> ^superstate <s>)\n  (<s> ^{attr} <v>)\n  {}\n}}\n",
                command.replacen("-->", "-->\n ", 1)
            )
        }
    }
}

fn agent_source(seeds: &[[u8; 8]], setup: u8) -> String {
    let mut text = String::from(
        "sp {init*propose (state <s> ^superstate nil -^a) --> (<s> ^operator <o> + ^d 1) (<o> ^name init)}\n\
         sp {init*apply (state <s> ^operator.name init) --> (<s> ^a x ^b 1 ^c <c>) (<c> ^name y)}\n",
    );
    if setup.is_multiple_of(2) {
        text.push_str("smem --add { (<p> ^name x ^a 1) (<q> ^name y ^b x) }\n");
    }
    for (index, seed) in seeds.iter().enumerate() {
        text.push_str(&production(index, seed));
    }
    text
}

fn run_agent(source: &str, setup: u8) {
    let mut agent = Agent::new();
    // Lower limits than Soar's defaults keep a runaway case short; they are still reached.
    agent.settings_mut().max_goal_depth = 12;
    agent.settings_mut().max_elaborations = 30;
    // Rules that multiply their own matches (an application that makes, for each `^b`, a new
    // `^b` that it matches again) double working memory each wave; stopped only by
    // max-elaborations, such a case ran until memory ran out.
    agent.settings_mut().max_wm_size = 5_000;
    let learning = match setup % 3 {
        0 => LearningMode::Always,
        1 => LearningMode::Never,
        _ => LearningMode::Except,
    };
    agent.learning_mut().mode = learning;
    agent.memories_mut().smem.settings.learning = true;
    agent.memories_mut().epmem.settings.learning = setup.is_multiple_of(4);
    let (file, _diagnostics) = tern_grammar::parse(source);
    for item in file.items {
        match item {
            Item::Production(production) => {
                let _ = agent.add_production(production);
            }
            Item::SmemAdd(add) => {
                let _ = agent.smem_add(&add);
            }
            _ => {}
        }
    }
    agent.run(RunUnit::Decisions, Some(25));
    let learned = agent.learned_rules_source();
    let (_reparsed, diagnostics) = tern_grammar::parse(&learned);
    assert!(
        diagnostics.iter().all(|d| !d.is_error()),
        "learned rules print as source that parses:\n{learned}\n{diagnostics:?}"
    );
    // Every chunk, printed and loaded again under another name, is a duplicate of itself
    // (Soar's chunking tests check their chunks the same way).
    let chunks: Vec<(String, String)> = agent
        .productions()
        .in_load_order()
        .into_iter()
        .filter(|(_, info)| info.kind == RuleKind::Chunk)
        .map(|(_, info)| (info.name.clone(), tern_grammar::print_production(&info.source)))
        .collect();
    for (name, printed) in chunks {
        let (parsed, diagnostics) = tern_grammar::parse_production(&printed);
        let Some(mut parsed) = parsed else {
            panic!("{name} parses again: {diagnostics:?}\n{printed}");
        };
        parsed.name.text = format!("reloaded*{name}").into();
        let (loaded, _) = agent.add_production(parsed);
        assert_eq!(
            loaded,
            Loaded::Duplicate { of: name.clone() },
            "{name} reloaded is a duplicate of itself:\n{printed}"
        );
    }
    agent.init();
    agent.run(RunUnit::Decisions, Some(10));
}

fn cases() -> u32 {
    std::env::var("TERN_AGENT_CASES").ok().and_then(|text| text.parse().ok()).unwrap_or(200)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn random_agents_run_without_panicking(
        seeds in prop::collection::vec(any::<[u8; 8]>(), 1..8),
        setup in any::<u8>(),
    ) {
        let source = agent_source(&seeds, setup);
        let input = format!("the agent that failed (setup {setup}):\n{source}");
        with_input_on_panic(&input, || run_agent(&source, setup));
    }
}

/// A case the random agents once generated that never finished: `r3*apply` and `r4*apply`
/// each make, for every `^b`, a new `^b` that both match again, so the application phase
/// doubled working memory every wave (and its persistent rejects scanned the growing `^c`
/// slot each time). max-wm-size now ends it.
#[test]
fn an_application_that_doubles_working_memory_every_wave_stops_at_the_limit() {
    let source = r#"
sp {init*propose (state <s> ^superstate nil -^a) --> (<s> ^operator <o> + ^d 1) (<o> ^name init)}
sp {init*apply (state <s> ^operator.name init) --> (<s> ^a x ^b 1 ^c <c>) (<c> ^name y)}
sp {r0*propose (state <s> ^superstate nil) -{(<s> ^a <w>) (<w> ^a <v>)} --> (<s> ^operator <o> + <) (<o> ^name c)}
sp {r1*elaborate (state <s> ^d <v>) -{(<s> ^c <w>) (<w> ^a <v>)} --> (<s> ^b (concat <v> |-|))}
sp {r2*propose (state <s> ^superstate nil) -{(<s> ^a <w>) (<w> ^d <v>)} --> (<s> ^operator <o> + !) (<o> ^name b)}
sp {r3*apply (state <s> ^operator <o>) (<o> ^name b) (<s> ^b <v>) --> (<s> ^c <v> ^b <n>) (<n> ^c x) (<s> ^c <v> -)}
sp {r4*apply (state <s> ^operator <o>) (<o> ^name b) (<s> ^b <v>) --> (<s> ^c x ^b <n>) (<n> ^a 2.5) (<s> ^c <v> -) (write |v=| <v> (crlf))}
sp {r5*substate (state <ss> ^superstate <s>) (<s> ^b { <v> > 1 }) (<ss> ^operator <op>) (<op> ^name d) --> (<s> ^a y) (<ss> ^a x)}
sp {r6*memory (state <ss> ^superstate <s>) (<s> ^d <v>) (<ss> ^epmem.command <c>) --> (<c> ^query <q>) (<q> ^d <v>)}
"#;
    run_agent(source, 51);
}

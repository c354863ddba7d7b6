//! Whatever a production says, checking, compiling and adding it never panics.
//!
//! Each case writes productions from pieces of the rule language (tests of every kind,
//! negations, conjunctive negations, dot paths, long-term identifier tests, function calls,
//! preferences, flags), so most of them parse and many are wrong in a way only the
//! compiler's checks see: a first condition on no state, an unconnected condition, a
//! variable bound only in a negation, an unknown function, a preference where none may be.
//! Every production that parses is given to a live agent, which reports it or adds it; the
//! agent then runs a few decisions, excises every rule and runs again.
//!
//! `TERN_RULE_CASES` sets the number of cases (default 300).

use proptest::prelude::*;
use tern_grammar::ast::Item;
use tern_runtime::{Agent, RunUnit};

#[path = "../../tests/support/panics.rs"]
mod panics;
use panics::with_input_on_panic;

/// Identifiers a condition or action can be about.
const IDS: &[&str] = &["<s>", "<o>", "<v>", "<x>", "<n>", "<unbound>"];

/// Attribute tests.
const ATTRS: &[&str] = &[
    "^a",
    "^b.c",
    "^operator",
    "^<attr>",
    "^name",
    "^superstate",
    "^{ <> a <attr> }",
    "^<< a b >>",
];

/// Value tests of a condition.
const TESTS: &[&str] = &[
    "<v>",
    "<o>",
    "<x>",
    "<s>",
    "<n>",
    "x",
    "1",
    "2.5",
    "|a b|",
    "nil",
    "state",
    "+",
    "<o> +",
    "{ <v> > 1 }",
    "{ <> <x> <v> }",
    "<< x y 1 >>",
    "< 3",
    ">= <v>",
    "<=> <x>",
    "@",
    "!@",
    "@+",
    "@-",
    "{ @ <v> }",
    "{ }",
    "<< >>",
    "{ <v> <x> }",
];

/// Action values.
const VALUES: &[&str] = &[
    "<v>",
    "<n>",
    "<o>",
    "<x>",
    "<unbound>",
    "x",
    "1",
    "(+ <v> 1)",
    "(/ 1 0)",
    "(concat <v> <n>)",
    "(nosuch 1)",
    "(+ a 1)",
    "(int |2.5x|)",
    "(@ <v>)",
    "(deep-copy <s>)",
    "(cmd print <s>)",
    "(cmd run)",
    "(exec nosuch)",
    "(rand-int 0)",
];

/// Preferences of an action.
const PREFERENCES: &[&str] =
    &["", "+", "-", "!", "~", ">", "<", "=", "= 0.5", "> <o>", "< <x>", "= <v>", "& <o>", "@"];

/// Actions that are function calls alone.
const CALLS: &[&str] = &[
    "(write |v=| <v> (crlf))",
    "(halt)",
    "(interrupt)",
    "(dont-learn <s>)",
    "(force-learn <s>)",
    "(nosuch <v>)",
    "(crlf)",
    "(link-stm-to-ltm <v> <x>)",
];

const FLAGS: &[&str] = &["", ":o-support", ":i-support", ":chunk", ":default", ":interrupt"];

fn part<'a>(parts: &[&'a str], choice: u8) -> &'a str {
    parts[usize::from(choice) % parts.len()]
}

/// One condition from four choices: its kind, identifier, attribute and value tests.
fn condition(choices: [u8; 4]) -> String {
    let [kind, id, attr, test] = choices;
    let negate = if attr % 5 == 0 { "-" } else { "" };
    let positive =
        format!("({} {negate}{} {})", part(IDS, id), part(ATTRS, attr), part(TESTS, test));
    match kind % 8 {
        0 => format!("-{positive}"),
        1 => format!("-{{{positive} ({} ^a {})}}", part(IDS, test), part(TESTS, id)),
        2 => format!("{{{positive}}}"),
        3 => format!("(state {} {})", part(IDS, id), part(TESTS, test)),
        _ => positive,
    }
}

/// One action from four choices.
fn action(choices: [u8; 4]) -> String {
    let [kind, id, attr, value] = choices;
    if kind % 6 == 0 {
        return part(CALLS, value).to_owned();
    }
    let remove = if kind % 6 == 1 { " -" } else { "" };
    let attr = match part(ATTRS, attr) {
        "^{ <> a <attr> }" | "^<< a b >>" => "^<attr>",
        other => other,
    };
    format!(
        "({} {attr} {} {}{remove})",
        part(IDS, id),
        part(VALUES, value),
        part(PREFERENCES, kind / 6)
    )
}

fn production(index: usize, flag: u8, conditions: &[[u8; 4]], actions: &[[u8; 4]]) -> String {
    let first = match flag % 7 {
        0 => "(<s> ^a <v>)",
        1 => "(impasse <s> ^a <v>)",
        _ => "(state <s> ^a <v>)",
    };
    let mut text = format!("sp {{rule{index} {}\n  {first}\n", part(FLAGS, flag / 7));
    for &choices in conditions {
        text.push_str("  ");
        text.push_str(&condition(choices));
        text.push('\n');
    }
    text.push_str("-->\n");
    for &choices in actions {
        text.push_str("  ");
        text.push_str(&action(choices));
        text.push('\n');
    }
    text.push_str("}\n");
    text
}

fn cases() -> u32 {
    std::env::var("TERN_RULE_CASES").ok().and_then(|text| text.parse().ok()).unwrap_or(300)
}

fn load_and_run(source: &str) {
    let mut agent = Agent::new();
    agent.settings_mut().max_elaborations = 20;
    agent.settings_mut().max_goal_depth = 8;
    let (file, _diagnostics) = tern_grammar::parse(source);
    for item in file.items {
        if let Item::Production(production) = item {
            let _ = agent.add_production(production);
        }
    }
    agent.run(RunUnit::Decisions, Some(5));
    agent.excise_all();
    agent.run(RunUnit::Decisions, Some(2));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn any_production_is_checked_without_panicking(
        rules in prop::collection::vec(
            (
                any::<u8>(),
                prop::collection::vec(any::<[u8; 4]>(), 0..6),
                prop::collection::vec(any::<[u8; 4]>(), 0..5),
            ),
            1..6,
        ),
    ) {
        let source: String = rules
            .iter()
            .enumerate()
            .map(|(index, (flag, conditions, actions))| production(index, *flag, conditions, actions))
            .collect();
        let input = format!("the rules that failed:\n{source}");
        with_input_on_panic(&input, || load_and_run(&source));
    }
}

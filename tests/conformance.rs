//! The Soar 9.6.3 conformance suite: each case's driver runs through Tern's command
//! interpreter, and what tests/conformance/README.md says must match is compared with the
//! recorded `expected.json`: the decision trace, the agent's writes, the decision and firing
//! counts, each run's reply, the per-rule firing counts, whether the agent halted, and the
//! number of live chunks and justifications; every chunk and justification Soar printed must
//! equal, up to variable names and condition order, the one Tern learned or printed.

#[path = "support/recorder.rs"]
mod recorder;
#[path = "support/suite.rs"]
mod suite;

fn check_case(name: &str, collect_every_decision: bool) -> tern_session::Session {
    suite::check_case("conformance", name, collect_every_decision, false, &[])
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

//! Substates and what they give their superstates, through the runtime's API: results
//! through several levels, results that are preferences, the support of results and their
//! retraction, removal by the goal dependency set, a result that undoes its own reasons, and
//! what conformance does not show of impasses, substate WMEs, identifier numbering and the
//! limits. Each test asserts what an agent shows: its decision trace, its working memory,
//! its counters, its production memory.

use std::sync::{Arc, Mutex};

use tern_compiler::ir::RuleKind;
use tern_runtime::io::{InputLink, InputValue, OutputLink};
use tern_runtime::trace::{Phase, TraceEvent, format_decision};
use tern_runtime::wm::WmeId;
use tern_runtime::{Agent, RunUnit, StopReason};

#[path = "support/rules.rs"]
mod support;
use support::add_productions;

/// An agent with the productions of `rules`, whose trace events are kept.
struct Harness {
    agent: Agent,
    events: Arc<Mutex<Vec<TraceEvent>>>,
}

fn harness(rules: &str) -> Harness {
    let mut agent = Agent::new();
    let events = Arc::new(Mutex::new(Vec::new()));
    let sink = events.clone();
    agent.set_trace_sink(Box::new(move |event| sink.lock().unwrap().push(event)));
    add_productions(&mut agent, rules);
    Harness { agent, events }
}

impl Harness {
    fn run(&mut self, decisions: u64) -> tern_runtime::RunOutcome {
        self.agent.run(RunUnit::Decisions, Some(decisions))
    }

    /// The watch-1 decision lines so far, without their leading spaces.
    fn decisions(&self) -> Vec<String> {
        self.events
            .lock()
            .unwrap()
            .iter()
            .filter_map(|event| match event {
                TraceEvent::Decision { cycle, depth, decision } => {
                    Some(format_decision(*cycle, *depth, decision).trim_start().to_owned())
                }
                _ => None,
            })
            .collect()
    }

    fn warnings(&self) -> Vec<String> {
        self.events
            .lock()
            .unwrap()
            .iter()
            .filter_map(|event| match event {
                TraceEvent::Warning { message } => Some(message.clone()),
                TraceEvent::GoalDepthExceeded { depth } => {
                    Some(format!("Goal stack depth exceeded {depth} on a no-change impasse."))
                }
                _ => None,
            })
            .collect()
    }

    /// `(state, reason)` of every state removal traced so far (watch 2); a removal by the goal
    /// dependency set comes first with the WME that changed.
    fn removals(&self) -> Vec<(String, String)> {
        self.events
            .lock()
            .unwrap()
            .iter()
            .filter_map(|event| match event {
                TraceEvent::StateRemoved { state, reason } => Some((state.clone(), reason.clone())),
                TraceEvent::GdsViolation { state, wme } => {
                    Some((state.clone(), format!("its goal dependency set changed: {wme}")))
                }
                _ => None,
            })
            .collect()
    }

    /// Every WME as `(id ^attr value)`, with ` +` for acceptable preferences.
    fn wmes(&self) -> Vec<String> {
        let symbols = self.agent.symbols();
        self.agent
            .memory()
            .iter()
            .map(|(_, wme)| {
                format!(
                    "({} ^{} {}{})",
                    symbols.display(wme.id),
                    symbols.display(wme.attr),
                    symbols.display(wme.value),
                    if wme.acceptable { " +" } else { "" }
                )
            })
            .collect()
    }

    fn has(&self, wme: &str) -> bool {
        self.wmes().iter().any(|text| text == wme)
    }

    /// The WMEs of one identifier, sorted.
    fn object(&self, id: &str) -> Vec<String> {
        let prefix = format!("({id} ^");
        let mut wmes: Vec<String> =
            self.wmes().into_iter().filter(|wme| wme.starts_with(&prefix)).collect();
        wmes.sort();
        wmes
    }

    fn wme_id(&self, wme: &str) -> WmeId {
        let symbols = self.agent.symbols();
        self.agent
            .memory()
            .iter()
            .find(|(_, data)| {
                format!(
                    "({} ^{} {})",
                    symbols.display(data.id),
                    symbols.display(data.attr),
                    symbols.display(data.value)
                ) == wme
            })
            .map(|(id, _)| id)
            .unwrap_or_else(|| panic!("{wme} is not in working memory: {:#?}", self.wmes()))
    }

    /// Whether the WME is o-supported (`None` when no preference supports it).
    fn o_supported(&self, wme: &str) -> Option<bool> {
        self.agent.wme_support(self.wme_id(wme)).map(|support| support.o_supported)
    }

    fn states(&self) -> Vec<String> {
        self.agent.goal_ids().into_iter().map(|id| self.agent.symbols().display(id)).collect()
    }

    fn live_justifications(&self) -> usize {
        self.agent.productions().count_of(RuleKind::Justification)
    }
}

// =============================================================================================
// Results through several levels
// =============================================================================================

/// Three state no-changes; the rule at depth 4 puts a WME on the top state: a result three
/// levels up, with a justification at each level it passes.
const THREE_LEVELS: &str = r#"
sp {deep*elaborate*depth*top
   (state <s> ^superstate nil)
-->
   (<s> ^depth 1)
}
sp {deep*elaborate*depth
   (state <s> ^superstate.depth <d>)
-->
   (<s> ^depth (+ <d> 1))
}
sp {deep*signal
   (state <s> ^depth 4
              ^superstate.superstate.superstate <top>)
   (<top> ^phase go)
-->
   (<top> ^signal yes)
}
sp {deep*propose*initialize
   (state <s> ^superstate nil -^phase)
-->
   (<s> ^operator <o> +)
   (<o> ^name initialize)
}
sp {deep*apply*initialize
   (state <s> ^operator.name initialize)
-->
   (<s> ^phase go)
}
sp {deep*propose*stop
   (state <s> ^superstate nil ^signal yes ^phase go)
-->
   (<s> ^operator <o> +)
   (<o> ^name stop)
}
sp {deep*apply*stop
   (state <s> ^operator.name stop)
-->
   (<s> ^phase go - ^phase stopped)
}
"#;

#[test]
fn a_result_three_levels_up_makes_a_justification_at_each_level() {
    let mut h = harness(THREE_LEVELS);
    // Stop after the application phase of decision 4, when the rules of S4 have fired.
    h.agent.settings_mut().stop_phase = Phase::Output;
    h.run(4);
    assert_eq!(
        h.decisions(),
        [
            "1:    O: O1 (initialize)",
            "2:    ==>S: S2 (state no-change)",
            "3:       ==>S: S3 (state no-change)",
            "4:          ==>S: S4 (state no-change)",
        ]
    );
    // The rule fired in S4 and its result went to S1: one justification for each of the
    // levels 3, 2 and 1, each made from the instantiation of the one below.
    assert!(h.has("(S1 ^signal yes)"), "{:#?}", h.wmes());
    assert_eq!(h.agent.stats().justifications_made, 3);
    assert_eq!(h.live_justifications(), 3);
    assert_eq!(h.o_supported("(S1 ^signal yes)"), Some(false), "no operator was tested");
}

#[test]
fn when_the_substates_go_only_the_top_justification_stays_and_keeps_its_result() {
    let mut h = harness(THREE_LEVELS);
    h.run(5);
    // The result made the top state propose stop, whose selection removed the substates.
    assert_eq!(h.decisions().last().map(String::as_str), Some("5:    O: O2 (stop)"));
    assert_eq!(h.states(), ["S1"]);
    // The justifications of levels 3 and 2 tested WMEs of the states that went; the one of
    // level 1 tests only the top state, so it still matches and still supports the result.
    assert_eq!(h.live_justifications(), 1);
    assert!(h.has("(S1 ^signal yes)"), "{:#?}", h.wmes());
    assert_eq!(h.agent.stats().justifications_made, 3);
}

#[test]
fn an_i_supported_result_retracts_when_its_justification_stops_matching() {
    let mut h = harness(THREE_LEVELS);
    h.run(6);
    // stop changed (S1 ^phase go), which the top justification tests: it no longer matches,
    // so its instantiation retracts, the result goes, and the justification is excised.
    assert!(h.has("(S1 ^phase stopped)"), "{:#?}", h.wmes());
    assert!(!h.has("(S1 ^signal yes)"), "{:#?}", h.wmes());
    assert_eq!(h.live_justifications(), 0);
    assert_eq!(h.agent.stats().justifications_made, 3);
    // With nothing proposed, a new state no-change takes the place of the old ones; the
    // signal rule needs ^phase go, so no new result and no new justification.
    assert_eq!(h.decisions().last().map(String::as_str), Some("6:    ==>S: S5 (state no-change)"));
}

// =============================================================================================
// Results that are preferences
// =============================================================================================

const TIE_RESOLVED: &str = r#"
sp {tie*propose
   (state <s> ^superstate nil -^done)
-->
   (<s> ^operator <a> + ^operator <b> +)
   (<a> ^name alpha)
   (<b> ^name beta)
}
sp {tie*prefer*beta
   (state <s> ^impasse tie ^superstate <ss> ^item <o>)
   (<o> ^name beta)
-->
   (<ss> ^operator <o> >)
}
sp {tie*apply
   (state <s> ^operator.name <n>)
-->
   (<s> ^done <n>)
}
"#;

#[test]
fn a_tie_is_resolved_by_a_preference_its_substate_returns() {
    let mut h = harness(TIE_RESOLVED);
    h.events.lock().unwrap().clear();
    h.agent.settings_mut().watch_level = 2;
    h.run(2);
    // Identifiers take the first letter of the variable that makes them: <a> A1, <b> B1.
    assert_eq!(h.decisions(), ["1:    ==>S: S2 (operator tie)", "2:    O: B1 (beta)"]);
    // The best preference is the only result; its justification tests the superstate's
    // acceptable preference for B1 and B1's name, which still hold.
    assert_eq!(h.agent.stats().justifications_made, 1);
    assert_eq!(h.live_justifications(), 1);
    assert_eq!(h.states(), ["S1"]);
    // The substate went when the result made the tie inconsistent with the preferences,
    // before the next decision.
    let events = h.events.lock().unwrap();
    let removed = events
        .iter()
        .position(|event| matches!(event, TraceEvent::StateRemoved { state, .. } if state == "S2"));
    let second =
        events.iter().position(|event| matches!(event, TraceEvent::Decision { cycle: 2, .. }));
    assert!(removed.is_some() && removed < second, "{events:#?}");
    drop(events);
    h.run(1);
    assert!(h.has("(S1 ^done beta)"), "{:#?}", h.wmes());
    // The proposal retracts once ^done is there, and the justification with it.
    assert_eq!(h.live_justifications(), 0);
}

// =============================================================================================
// O-supported results
// =============================================================================================

const OPERATOR_NO_CHANGE: &str = r#"
sp {onc*propose*work
   (state <s> ^superstate nil -^done -^finished)
-->
   (<s> ^operator <o> +)
   (<o> ^name work)
}
sp {onc*propose*step
   (state <s> ^impasse no-change ^attribute operator ^superstate.operator.name work)
-->
   (<s> ^operator <o> +)
   (<o> ^name step)
}
sp {onc*apply*step
   (state <s> ^operator.name step ^superstate <ss>)
-->
   (<ss> ^done yes)
   (<s> ^local yes)
}
sp {onc*propose*finish
   (state <s> ^superstate nil ^done yes)
-->
   (<s> ^operator <o> +)
   (<o> ^name finish)
}
sp {onc*apply*finish
   (state <s> ^operator.name finish)
-->
   (<s> ^done yes - ^finished yes)
}
"#;

#[test]
fn an_o_supported_result_outlives_its_substate() {
    let mut h = harness(OPERATOR_NO_CHANGE);
    h.run(3);
    assert_eq!(
        h.decisions(),
        ["1:    O: O1 (work)", "2:    ==>S: S2 (operator no-change)", "3:       O: O2 (step)"]
    );
    h.run(1);
    assert_eq!(h.decisions().last().map(String::as_str), Some("4:    O: O3 (finish)"));
    // The result's justification tests the superstate's selected operator (through step's
    // proposal), so the result is o-supported; work's proposal retracted, work was
    // deselected and the substate removed, with its local WME.
    assert!(h.has("(S1 ^done yes)"), "{:#?}", h.wmes());
    assert_eq!(h.o_supported("(S1 ^done yes)"), Some(true));
    assert!(!h.has("(S2 ^local yes)"), "{:#?}", h.wmes());
    assert_eq!(h.states(), ["S1"]);
    assert_eq!(h.agent.stats().justifications_made, 1);
    // The justification no longer matches (work is gone), but the preference of its
    // o-supported result is still in preference memory, and the justification stays with
    // it, as in Soar (conformance 09 ends with such a justification, justify11).
    assert_eq!(h.live_justifications(), 1);
    // finish removes the result: the justification goes with its last preference.
    h.run(1);
    assert!(!h.has("(S1 ^done yes)") && h.has("(S1 ^finished yes)"), "{:#?}", h.wmes());
    assert_eq!(h.live_justifications(), 0);
    assert_eq!(h.decisions().last().map(String::as_str), Some("5:    ==>S: S3 (state no-change)"));
}

// =============================================================================================
// The goal dependency set
// =============================================================================================

/// Puts `(input-link ^sensor V)` on the input link: 1 until the input phase numbered
/// `change_at`, 2 from then on.
struct Sensor {
    change_at: u64,
    inputs: u64,
    current: Option<(i64, tern_runtime::io::InputWme)>,
}

impl tern_runtime::agent::Environment for Sensor {
    fn input(&mut self, io: &mut InputLink<'_>) {
        self.inputs += 1;
        let value = if self.inputs < self.change_at { 1 } else { 2 };
        if self.current.is_some_and(|(current, _)| current == value) {
            return;
        }
        if let Some((_, wme)) = self.current.take() {
            io.remove(wme);
        }
        let root = io.root();
        let wme = io.add(root, "sensor", InputValue::Int(value));
        self.current = Some((value, wme));
    }

    fn output(&mut self, _io: &OutputLink<'_>) {}
}

const NOTE_THE_SENSOR: &str = r#"
sp {gds*propose*note
   (state <s> ^impasse no-change ^attribute state ^superstate <ss> -^noted)
   (<ss> ^superstate nil ^io.input-link.sensor <v>)
-->
   (<s> ^operator <o> +)
   (<o> ^name note ^value <v>)
}
sp {gds*apply*note
   (state <s> ^operator <o>)
   (<o> ^name note ^value <v>)
-->
   (<s> ^noted <v>)
}
"#;

#[test]
fn a_substate_whose_persistent_wme_came_from_a_changed_input_is_replaced() {
    let mut h = harness(NOTE_THE_SENSOR);
    h.agent.set_environment(Some(Box::new(Sensor { change_at: 5, inputs: 0, current: None })));
    h.agent.settings_mut().watch_level = 2;
    h.run(4);
    // Nothing to do at the top: a state no-change, where the sensor is noted in an
    // o-supported local WME; the substate's dependency set now holds the sensor's WME.
    assert!(h.has("(S2 ^noted 1)"), "{:#?}", h.wmes());
    assert_eq!(h.o_supported("(S2 ^noted 1)"), Some(true));
    assert_eq!(h.states()[..2], ["S1", "S2"]);
    assert!(h.removals().is_empty(), "{:?}", h.removals());
    h.run(3);
    // The sensor changed in the input phase of decision 5: S2, and S3 and S4 below it, went
    // at once, and a new state no-change notes the new value.
    let removals = h.removals();
    assert_eq!(removals.first().map(|(state, _)| state.as_str()), Some("S2"), "{removals:#?}");
    assert!(removals[0].1.contains("I2 ^sensor 1)"), "the changed WME is named: {removals:#?}");
    assert_eq!(
        h.decisions()[4..],
        [
            "5:    ==>S: S5 (state no-change)",
            "6:       O: O2 (note)",
            "7:       ==>S: S6 (state no-change)"
        ],
        "{:#?}",
        h.decisions()
    );
    assert!(!h.has("(S2 ^noted 1)"), "{:#?}", h.wmes());
    assert!(h.has("(S5 ^noted 2)"), "{:#?}", h.wmes());
}

// =============================================================================================
// A result that undoes its own reasons
// =============================================================================================

/// The substate's operator is proposed while the top state has no ^signal, and its
/// application returns ^signal: the result's justification tests the absence of ^signal, so
/// it stops matching as soon as the result is there. The top state reacts to ^signal with
/// `proceed`, whose selection removes the substate and with it the last support of the
/// result; then ^signal is gone and it all starts again.
const SIGNAL_LOOP: &str = r#"
sp {loop*propose*signal
   (state <s> ^impasse no-change ^attribute state ^superstate <ss>)
   (<ss> ^superstate nil -^signal)
-->
   (<s> ^operator <o> +)
   (<o> ^name signal)
}
sp {loop*apply*signal
   (state <s> ^operator.name signal ^superstate <ss>)
-->
   (<ss> ^signal yes)
}
sp {loop*propose*proceed
   (state <s> ^superstate nil ^signal yes)
-->
   (<s> ^operator <o> +)
   (<o> ^name proceed)
}
"#;

#[test]
fn a_result_that_undoes_its_own_support_loops_across_decisions_until_the_run_ends() {
    let mut h = harness(SIGNAL_LOOP);
    let outcome = h.run(12);
    assert_eq!(outcome.stop, StopReason::Completed);
    assert_eq!(outcome.decisions, 12);
    // Each round takes two decisions: the state no-change, then signal in it. Its result
    // makes the top state propose proceed, which makes the state no-change inconsistent, so
    // the substate goes before proceed can even be selected, and the result with it.
    let expected: Vec<String> = (0..6)
        .flat_map(|round| {
            [
                format!("{}:    ==>S: S{} (state no-change)", 2 * round + 1, round + 2),
                format!("{}:       O: O{} (signal)", 2 * round + 2, 2 * round + 1),
            ]
        })
        .collect();
    assert_eq!(h.decisions(), expected);
    // A justification for each result (the sixth signal is selected but not yet applied);
    // each stopped matching when its own result appeared, and is gone.
    assert_eq!(h.agent.stats().justifications_made, 5);
    assert_eq!(h.live_justifications(), 0);
    assert!(!h.has("(S1 ^signal yes)"), "{:#?}", h.wmes());
    // The loop is between decisions, not within a phase: no limit was reached.
    assert!(h.warnings().is_empty(), "{:?}", h.warnings());
}

// =============================================================================================
// Impasses, substate WMEs and identifier numbering
// =============================================================================================

const THREE_WAY_TIE: &str = r#"
sp {tie3*propose
   (state <s> ^superstate nil)
-->
   (<s> ^operator <a> + ^operator <b> + ^operator <c> + ^operator <c> = 0.5)
   (<a> ^name a)
   (<b> ^name b)
   (<c> ^name c)
}
sp {tie3*propose*one-more
   (state <s> ^impasse tie ^superstate <ss> ^item-count 3)
-->
   (<ss> ^operator <d> +)
   (<d> ^name d)
}
"#;

#[test]
fn a_tie_substate_has_every_wme_soar_gives_it_numbered_as_soar_numbers_them() {
    let mut h = harness(THREE_WAY_TIE);
    h.run(1);
    assert_eq!(h.decisions(), ["1:    ==>S: S2 (operator tie)"]);
    // The top state took C1 and C2 for its epmem and smem commands, so <c> makes C3; the
    // substate's links continue each letter's count.
    assert_eq!(
        h.object("S2"),
        [
            "(S2 ^attribute operator)",
            "(S2 ^choices multiple)",
            "(S2 ^epmem E2)",
            "(S2 ^impasse tie)",
            "(S2 ^item A1)",
            "(S2 ^item B1)",
            "(S2 ^item C3)",
            "(S2 ^item-count 3)",
            "(S2 ^non-numeric A1)",
            "(S2 ^non-numeric B1)",
            "(S2 ^non-numeric-count 2)",
            "(S2 ^quiescence t)",
            "(S2 ^reward-link R4)",
            "(S2 ^smem L2)",
            "(S2 ^superstate S1)",
            "(S2 ^type state)",
        ]
    );
    assert_eq!(h.object("E2"), ["(E2 ^command C4)", "(E2 ^present-id 1)", "(E2 ^result R5)"]);
    assert_eq!(h.object("L2"), ["(L2 ^command C5)", "(L2 ^result R6)"]);
    // The substate's result adds a fourth candidate: the tie is decided again, keeps its
    // substate, and its items are brought up to date in place.
    // (S2 has no operator of its own, so the same decision makes a state no-change below it.)
    h.run(1);
    assert_eq!(h.states(), ["S1", "S2", "S3"]);
    assert_eq!(
        h.decisions(),
        ["1:    ==>S: S2 (operator tie)", "2:       ==>S: S3 (state no-change)"],
        "S2 stays"
    );
    let items: Vec<String> = h
        .object("S2")
        .into_iter()
        .filter(|wme| wme.contains("^item") || wme.contains("^non-numeric"))
        .collect();
    assert_eq!(
        items,
        [
            "(S2 ^item A1)",
            "(S2 ^item B1)",
            "(S2 ^item C3)",
            "(S2 ^item D1)",
            "(S2 ^item-count 4)",
            "(S2 ^non-numeric A1)",
            "(S2 ^non-numeric B1)",
            "(S2 ^non-numeric D1)",
            "(S2 ^non-numeric-count 3)",
        ]
    );
}

/// One agent per impasse kind, and the WMEs that say which impasse a substate is for.
#[test]
fn each_impasse_kind_makes_a_substate_that_says_what_it_is() {
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            // a > b and b > a: neither is undominated.
            r#"sp {conflict (state <s> ^superstate nil)
                 --> (<s> ^operator <a> + ^operator <b> + ^operator <a> > <b> ^operator <b> > <a>)
                     (<a> ^name a) (<b> ^name b)}"#,
            "1:    ==>S: S2 (operator conflict)",
            &[
                "(S2 ^attribute operator)",
                "(S2 ^choices multiple)",
                "(S2 ^impasse conflict)",
                "(S2 ^item A1)",
                "(S2 ^item B1)",
                "(S2 ^item-count 2)",
            ],
        ),
        (
            // Two required operators.
            r#"sp {two-requires (state <s> ^superstate nil)
                 --> (<s> ^operator <a> ! ^operator <b> !) (<a> ^name a) (<b> ^name b)}"#,
            "1:    ==>S: S2 (operator constraint-failure)",
            &[
                "(S2 ^attribute operator)",
                "(S2 ^choices none)",
                "(S2 ^impasse constraint-failure)",
                "(S2 ^item A1)",
                "(S2 ^item B1)",
                "(S2 ^item-count 2)",
            ],
        ),
        (
            // An operator with nothing to apply it.
            r#"sp {idle (state <s> ^superstate nil) --> (<s> ^operator <o> +) (<o> ^name idle)}"#,
            "2:    ==>S: S2 (operator no-change)",
            &[
                "(S2 ^attribute operator)",
                "(S2 ^choices none)",
                "(S2 ^impasse no-change)",
                "(S2 ^quiescence t)",
            ],
        ),
        (
            // Nothing proposed at all.
            r#"sp {nothing (state <s> ^superstate nil) --> (<s> ^idle yes)}"#,
            "1:    ==>S: S2 (state no-change)",
            &[
                "(S2 ^attribute state)",
                "(S2 ^choices none)",
                "(S2 ^impasse no-change)",
                "(S2 ^quiescence t)",
            ],
        ),
    ];
    for (rules, decision, wmes) in cases {
        let mut h = harness(rules);
        h.run(2);
        assert!(h.decisions().iter().any(|line| line == decision), "{rules}: {:#?}", h.decisions());
        let object = h.object("S2");
        for wme in wmes {
            assert!(object.iter().any(|have| have == wme), "{rules}: {wme} in {object:#?}");
        }
        // A no-change impasse has no items; the others have one per candidate.
        let items = object.iter().filter(|wme| wme.starts_with("(S2 ^item ")).count();
        let expected = wmes.iter().filter(|wme| wme.starts_with("(S2 ^item ")).count();
        assert_eq!(items, expected, "{rules}: {object:#?}");
    }
}

// =============================================================================================
// The limits
// =============================================================================================

#[test]
fn a_phase_that_reaches_max_elaborations_is_cut_there_with_a_warning() {
    // Adds ^flip when there is none, so its own result retracts it: every wave has work.
    let mut h = harness(r#"sp {flip (state <s> ^superstate nil -^flip) --> (<s> ^flip yes)}"#);
    h.agent.settings_mut().max_elaborations = 7;
    h.run(1);
    assert_eq!(h.warnings(), ["reached max-elaborations; proceeding to decide phase."]);
    assert_eq!(h.agent.stats().elaboration_cycles, 7, "the proposal phase ran 7 waves");
    h.run(1);
    assert_eq!(
        h.warnings()[1..],
        [
            "reached max-elaborations; proceeding to output phase.",
            "reached max-elaborations; proceeding to decide phase."
        ]
    );
    assert_eq!(h.agent.stats().elaboration_cycles, 21, "then 7 in apply and 7 in propose");
    assert_eq!(h.agent.stats().decisions, 2, "the decision cycle goes on");
}

#[test]
fn a_no_change_deeper_than_max_goal_depth_stops_the_run() {
    let mut h =
        harness(r#"sp {dive (state <s> ^superstate) --> (<s> ^operator <o> +) (<o> ^name dive)}"#);
    h.agent.settings_mut().max_goal_depth = 3;
    let outcome = h.run(100);
    assert_eq!(outcome.stop, StopReason::GoalDepth);
    // dive is selected, then impasses, at each level: the fourth state is made in decision
    // 6, and the run stops there.
    assert_eq!(outcome.decisions, 6);
    assert_eq!(h.states(), ["S1", "S2", "S3", "S4"]);
    assert_eq!(h.warnings(), ["Goal stack depth exceeded 3 on a no-change impasse."]);
}

#[test]
fn working_memory_that_grows_past_max_wm_size_stops_the_run() {
    // Each ^item fires the rule once and makes two more: working memory doubles every wave
    // of the first proposal phase, which max-elaborations alone would let run 100 waves.
    let mut h = harness(
        r#"sp {seed (state <s> ^superstate nil) --> (<s> ^item <i>)}
           sp {double (state <s> ^item <i>) --> (<s> ^item <a> <b>)}"#,
    );
    h.agent.settings_mut().max_wm_size = 1_000;
    let outcome = h.run(10);
    assert_eq!(outcome.stop, StopReason::WorkingMemory);
    let size = h.agent.memory().len();
    assert!((1_000..4_000).contains(&size), "stopped one wave past the limit, at {size}");
    assert!(h.agent.stats().elaboration_cycles < 15, "the phase ended at the limit");
    assert_eq!(h.warnings().len(), 1);
    assert!(
        h.warnings()[0].starts_with(&format!("working memory holds {size} elements")),
        "{:?}",
        h.warnings()
    );
    // A later run stops again at its first wave, until the limit is raised.
    assert_eq!(h.run(2).stop, StopReason::WorkingMemory);
    h.agent.settings_mut().max_wm_size = 100_000;
    let outcome = h.run(2);
    assert_eq!(outcome.stop, StopReason::WorkingMemory, "and then at the new limit");
    assert!(h.agent.memory().len() > 100_000);
}

// =============================================================================================
// Preferences for ordinary attributes, and the selection policies
// =============================================================================================

const COLOURS: &str = r#"
sp {colour*elaborate
   (state <s> ^superstate nil)
-->
   (<s> ^colour red ^colour blue ^colour green ^mood calm ^other-attribute shade)
}
sp {colour*reject*blue
   (state <s> ^superstate nil ^mood calm)
-->
   (<s> ^colour blue -)
}
# The attribute is known only when the rule fires, so only the run can tell.
sp {colour*not-an-operator
   (state <s> ^superstate nil ^other-attribute <a>)
-->
   (<s> ^<a> dark >)
}
sp {size*propose*initialize
   (state <s> ^superstate nil -^size)
-->
   (<s> ^operator <o> +)
   (<o> ^name initialize)
}
sp {size*apply*initialize
   (state <s> ^operator.name initialize)
-->
   (<s> ^size big ^size small ^shrunk no)
}
sp {size*propose*shrink
   (state <s> ^superstate nil ^size big)
-->
   (<s> ^operator <o> +)
   (<o> ^name shrink)
}
sp {size*apply*shrink
   (state <s> ^operator.name shrink ^shrunk no)
-->
   (<s> ^size big - ^shrunk no - ^shrunk yes)
}
"#;

#[test]
fn ordinary_attributes_take_acceptable_and_reject_preferences_only() {
    let mut h = harness(COLOURS);
    h.run(1);
    // An i-supported reject keeps its value out while it holds; the other values are all
    // in working memory at once.
    let colours: Vec<String> =
        h.object("S1").into_iter().filter(|wme| wme.contains("^colour")).collect();
    assert_eq!(colours, ["(S1 ^colour green)", "(S1 ^colour red)"]);
    // Any other preference for an ordinary attribute is an error, reported with the rule
    // (the compiler refuses it when the attribute is a constant).
    let errors: Vec<(Option<String>, String)> = h
        .events
        .lock()
        .unwrap()
        .iter()
        .filter_map(|event| match event {
            TraceEvent::Error { rule, message } => Some((rule.clone(), message.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(
        errors,
        [(
            Some("colour*not-an-operator".to_owned()),
            "Error: attribute preference other than +/- for S1 ^shade -- ignoring it.".to_owned()
        )]
    );
    assert!(!h.object("S1").iter().any(|wme| wme.contains("^shade")));
    // An o-supported reject removes an o-supported value for good.
    h.run(3);
    assert_eq!(h.decisions()[..2], ["1:    O: O1 (initialize)", "2:    O: O2 (shrink)"]);
    let sizes: Vec<String> =
        h.object("S1").into_iter().filter(|wme| wme.contains("^size")).collect();
    assert_eq!(sizes, ["(S1 ^size small)"]);
    // A reject and a new value for one slot in one wave: the reject removes only its value.
    let shrunk: Vec<String> =
        h.object("S1").into_iter().filter(|wme| wme.contains("^shrunk")).collect();
    assert_eq!(shrunk, ["(S1 ^shrunk yes)"]);
    assert_eq!(h.o_supported("(S1 ^size small)"), Some(true));
    assert_eq!(h.o_supported("(S1 ^colour red)"), Some(false));
}

#[test]
fn persistent_rejects_of_several_values_of_one_slot_remove_exactly_those_values() {
    let mut h = harness(
        r#"sp {fill*propose (state <s> ^superstate nil -^v) --> (<s> ^operator <o> +) (<o> ^name fill)}
           sp {fill*apply (state <s> ^operator.name fill) --> (<s> ^v 1 ^v 2 ^v 3 ^v 4)}
           sp {thin*propose (state <s> ^superstate nil ^v 4) --> (<s> ^operator <o> +) (<o> ^name thin)}
           sp {thin*apply*odd (state <s> ^operator.name thin) --> (<s> ^v 1 - ^v 3 -)}
           sp {thin*apply*four (state <s> ^operator.name thin) --> (<s> ^v 4 - ^v 5 -)}"#,
    );
    // Decision 2 selects thin; the third decision's run applies it.
    h.run(3);
    let values: Vec<String> =
        h.object("S1").into_iter().filter(|wme| wme.contains("^v ")).collect();
    assert_eq!(values, ["(S1 ^v 2)"], "four rejects in one wave, one for a value never there");
}

/// Three mutually indifferent operators, proposed anew every decision.
const PICK: &str = r#"
sp {pick*propose*initialize
   (state <s> ^superstate nil -^round)
-->
   (<s> ^operator <o> +)
   (<o> ^name initialize)
}
sp {pick*apply*initialize
   (state <s> ^operator.name initialize)
-->
   (<s> ^round 1)
}
sp {pick*propose
   (state <s> ^round <r>)
-->
   (<s> ^operator <a> + = ^operator <b> + = ^operator <c> + =)
   (<a> ^name a)
   (<b> ^name b)
   (<c> ^name c)
}
sp {pick*apply
   (state <s> ^operator.name << a b c >> ^round <r>)
-->
   (<s> ^round <r> - ^round (+ <r> 1))
}
"#;

/// The names of the operators chosen in decisions 2 to 13 under a policy and seed.
fn picks(policy: tern_runtime::agent::SelectionPolicy, seed: u32) -> Vec<String> {
    let mut h = harness(PICK);
    h.agent.settings_mut().selection = policy;
    h.agent.seed(seed);
    h.run(13);
    h.decisions()
        .iter()
        .skip(1)
        .map(|line| line.rsplit('(').next().unwrap_or_default().trim_end_matches(')').to_owned())
        .collect()
}

#[test]
fn indifferent_candidates_are_chosen_by_the_policy_and_a_seeded_run_repeats() {
    use tern_runtime::agent::SelectionPolicy;
    let first = picks(SelectionPolicy::First, 1);
    let last = picks(SelectionPolicy::Last, 1);
    assert_eq!(first.len(), 12);
    // First and last always take the two ends of the same candidate order.
    assert!(first.iter().all(|name| *name == first[0]), "{first:?}");
    assert!(last.iter().all(|name| *name == last[0]), "{last:?}");
    assert_ne!(first[0], last[0]);
    // A random policy repeats exactly under the same seed, and does choose among all three.
    let random = picks(SelectionPolicy::RandomUniform, 7);
    assert_eq!(random, picks(SelectionPolicy::RandomUniform, 7));
    let mut seen = random.clone();
    seen.sort();
    seen.dedup();
    assert_eq!(seen, ["a", "b", "c"], "{random:?}");
    let softmax = picks(SelectionPolicy::Softmax, 7);
    assert_eq!(softmax, picks(SelectionPolicy::Softmax, 7));
}

//! Differential tests against Soar 9.6.3: small agents, each on an area of Soar's decision
//! cycle and language that the conformance suite leaves out (tests/differential/README.md
//! lists them), recorded from Soar itself and compared the way the conformance suite is
//! (tests/support/suite.rs), with the replies of each case's `after.txt` commands as well.
//!
//! `KNOWN_DIFFERENCES` names what still differs and why; each entry must still differ, so
//! the list is kept true as fixes land.

#[path = "support/recorder.rs"]
mod recorder;
#[path = "support/suite.rs"]
mod suite;

use suite::Exception;

const KNOWN_DIFFERENCES: &[Exception] = &[
    Exception {
        case: "26-structure-printing",
        item: "after: preferences s1 operator --names",
        reason: "`preferences` has Tern's layout (docs/LANGUAGE.md): no trailing spaces, one \
                 blank line between sections, no `selection probabilities` section",
    },
    Exception {
        case: "26-structure-printing",
        item: "after: preferences s1 operator",
        reason: "`preferences` has Tern's layout, as above",
    },
    Exception {
        case: "26-structure-printing",
        item: "after: preferences o3",
        reason: "Soar takes `preferences ID` of an operator to mean the support of the WMEs \
                 whose value it is; Tern looks for ID's own ^operator slot and refuses",
    },
    Exception {
        case: "31-result-support",
        item: "after: print --depth 3 s1",
        reason: "Soar's printer counts columns from where the kernel's last output left its \
                 line (here the last decision's trace line), so a `print` right after a run \
                 wraps its first line early; Tern's printer starts each reply at column 1",
    },
    Exception {
        case: "31-result-support",
        item: "after: print --depth 1 s2",
        reason: "Soar says `There is no identifier S2.` for a removed state; Tern prints \
                 nothing for an identifier that is no longer in working memory",
    },
    Exception {
        case: "24-nested-removal",
        item: "after: run 2",
        reason: "a run of a halted agent: Soar's reply ends `fired. ` with a space and says \
                 `An agent halted during the run.`; Tern's has no trailing space and says \
                 `The agent has halted; use `init` before running it again.` (docs/LANGUAGE.md)",
    },
    Exception {
        case: "28-halt-interrupt-limits",
        item: "after: run 2",
        reason: "a run of a halted agent, as in 24",
    },
];

macro_rules! differential {
    ($($test:ident => $case:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                suite::check_case("differential", $case, false, true, KNOWN_DIFFERENCES);
            }
        )*

        /// Every exception names a case of the suite.
        #[test]
        fn exceptions_name_cases() {
            let cases = [$($case),*];
            for exception in KNOWN_DIFFERENCES {
                assert!(cases.contains(&exception.case), "no case {}", exception.case);
            }
        }
    };
}

differential! {
    gds_removal => "20-gds-removal",
    support_flags => "21-support-flags",
    numeric_modes => "22-numeric-modes",
    binary_preferences => "23-binary-preferences",
    nested_removal => "24-nested-removal",
    rhs_math => "25-rhs-math",
    structure_printing => "26-structure-printing",
    excise_and_source => "27-excise-and-source",
    halt_interrupt_limits => "28-halt-interrupt-limits",
    reject_and_requeue => "29-reject-and-requeue",
    wm_commands => "30-wm-commands",
    result_support => "31-result-support",
    goal_depth => "32-goal-depth",
    rhs_errors => "33-rhs-errors",
}

/// 34-init-soar: `init-soar` between runs, with the commands given one by one (see the
/// case's README): the decision trace (with Soar's `0: ==>S: S1` line for the new top
/// state), the writes, each run's reply, the decision count after `init-soar` and the firing
/// counts (which `init-soar` resets) are Soar's.
#[test]
fn init_soar() {
    use std::sync::{Arc, Mutex};
    let dir = suite::case_dir("differential", "34-init-soar");
    let soar =
        std::fs::read_to_string(dir.join("expected.txt")).expect("the case has expected.txt");
    let recorded = Arc::new(Mutex::new(recorder::Recorded::default()));
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let output: tern_session::SharedOutput = buffer.clone();
    let mut session = tern_session::Session::builder(output)
        .trace_sink(Box::new(recorder::Recorder(recorded.clone())))
        .build();
    let commands =
        std::fs::read_to_string(dir.join("commands.txt")).expect("the case has commands.txt");
    let agent = dir.join("agent.soar").display().to_string();
    let mut replies = Vec::new();
    for command in commands.lines() {
        buffer.lock().unwrap().clear();
        let command = command.replace("source agent.soar", &format!("source {agent}"));
        assert!(session.execute_line(&command), "{command} runs");
        replies.push(String::from_utf8_lossy(&buffer.lock().unwrap()).into_owned());
    }
    let is_trace = |line: &str| {
        let rest = line.trim_start();
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        digits > 0
            && rest[digits..].starts_with(':')
            && (line.contains("O: ") || line.contains("==>S: "))
    };
    let soar_trace: Vec<&str> = soar.lines().filter(|line| is_trace(line)).collect();
    let recorded = recorded.lock().unwrap();
    assert_eq!(recorded.decisions, soar_trace, "the decision trace");
    let soar_writes: Vec<&str> = soar.lines().filter(|line| line.starts_with("value ")).collect();
    let ours: Vec<&str> = recorded.written.lines().filter(|line| !line.is_empty()).collect();
    assert_eq!(ours, soar_writes, "the writes");
    let runs: Vec<(u64, u64)> =
        session.runs().iter().map(|run| (run.decisions, run.firings)).collect();
    assert_eq!(runs, vec![(3, 7), (5, 7)], "the run replies: {soar}");
    assert!(soar.contains("--> 3 decision cycles executed. 7 rules fired."), "{soar}");
    assert!(soar.contains("--> 5 decision cycles executed. 7 rules fired."), "{soar}");
    // `stats -d` and `production firing-counts` are the last two commands.
    let soar_tail: Vec<&str> =
        soar.lines().rev().take(5).collect::<Vec<_>>().into_iter().rev().collect();
    assert_eq!(replies[replies.len() - 2].trim_end(), soar_tail[0], "stats -d");
    let mut ours: Vec<String> = replies[replies.len() - 1].lines().map(str::to_owned).collect();
    let mut theirs: Vec<String> = soar_tail[1..].iter().map(|line| line.to_string()).collect();
    ours.sort();
    theirs.sort();
    assert_eq!(ours, theirs, "production firing-counts");
}

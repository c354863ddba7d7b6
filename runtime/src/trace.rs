//! The agent trace: a typed stream of events for the command to render as text or JSON lines.
//!
//! Events carry their symbols already rendered (`S1`, `|two words|`), so a sink needs nothing
//! but the event. Which events are produced is decided by the agent's watch settings before
//! anything is built, so a quiet agent pays nothing for tracing.

use serde::Serialize;

/// The five phases of a decision cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    Input,
    Propose,
    Decide,
    Apply,
    Output,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Input => "input",
            Phase::Propose => "propose",
            Phase::Decide => "decide",
            Phase::Apply => "apply",
            Phase::Output => "output",
        }
    }

    /// The banner Soar prints for the phase at watch level 2.
    pub fn banner(self) -> &'static str {
        match self {
            Phase::Input => "Input Phase",
            Phase::Propose => "Propose Phase",
            Phase::Decide => "Decision Phase",
            Phase::Apply => "Application Phase",
            Phase::Output => "Output Phase",
        }
    }
}

/// What a decision produced at the bottom of the goal stack.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Decision {
    /// An operator was selected: `O: O1 (initialize)`.
    Operator { operator: String, name: Option<String> },
    /// A substate was created: `==>S: S2 (operator tie)`.
    State { state: String, attribute: Option<String>, impasse: Option<String> },
}

/// A firing type: persistent (o-supported, apply phase) or elaboration (i-supported).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum FiringType {
    #[serde(rename = "PE")]
    Persistent,
    #[serde(rename = "IE")]
    Elaboration,
}

impl FiringType {
    pub fn label(self) -> &'static str {
        match self {
            FiringType::Persistent => "PE",
            FiringType::Elaboration => "IE",
        }
    }
}

/// The reason a [`TraceEvent::StateRemoved`] gives when a state's goal dependency set changed
/// (a [`TraceEvent::GdsViolation`] comes first and says which WME).
pub const GDS_REMOVAL_REASON: &str = "an element of its dependency set changed";

/// One event of the trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum TraceEvent {
    /// The result of a decision phase (watch 1).
    Decision { cycle: u64, depth: u32, decision: Decision },
    /// Text written by the agent (`write`), always shown.
    Write { text: String },
    /// The agent stopped itself with `(halt)`, or a no-change impasse passed max-goal-depth
    /// (Soar says `System halted.` then too, though the agent may run again).
    Halted,
    /// A phase begins or ends (watch 2).
    Phase { phase: Phase, end: bool },
    /// One elaboration wave of the apply phase begins: its rules fire (watch 2).
    Wave { firing: FiringType, depth: u32 },
    /// The wave's changes go into working memory (watch 2).
    WaveChanges { firing: FiringType },
    /// A substate was removed (watch 2; the text trace says why with the events below).
    StateRemoved { state: String, reason: String },
    /// The selected operator lost its acceptable preference, so it leaves its slot, with the
    /// substate below it if there is one (watch 2): `wme` is the acceptable preference's WME.
    OperatorRemoved { wme: String, substate: Option<String> },
    /// The consistency check found a goal's decision no longer supported by its preferences:
    /// its operator, if it had one, and its substates go (watch 2).
    InconsistentDecision { goal: String, had_operator: bool },
    /// A WME joined a substate's goal dependency set (`trace --gds-wmes`): `wme` as
    /// `(18: S1 ^fuel 3)`.
    GdsWmeAdded { state: String, wme: String },
    /// A WME of a substate's goal dependency set changed, so the substate goes (`trace
    /// --gds`, and level 2).
    GdsViolation { state: String, wme: String },
    /// A new match joined its goal's match set (`trace --assertions`): `persistent` when it
    /// will fire as an o-supported assertion.
    MatchAsserted { rule: String, persistent: bool },
    /// A match is being fired: its instantiation is made and asserted (`trace --assertions`).
    InstantiationAsserted { rule: String, state: String, level: u32 },
    /// A rule that tests the selected operator changed both the operator and something else,
    /// so the firing is i-supported (Soar 9.6.3 warns in its own words).
    MixedSupport { rule: String },
    /// A no-change impasse took the goal stack past `max-goal-depth`: the run stops.
    GoalDepthExceeded { depth: u32 },
    /// A rule fired (watch 3).
    Firing { rule: String, wmes: Vec<String> },
    /// An instantiation was retracted (watch 3).
    Retraction { rule: String },
    /// A WME entered working memory (watch 4).
    WmeAdded { wme: String },
    /// A WME left working memory (watch 4).
    WmeRemoved { wme: String },
    /// A preference was made or retracted (watch 5).
    Preference { preference: String, retracted: bool },
    /// A rule was learned (`watch --learning print`, Tern's default at level 1 and up).
    Learned { rule: String },
    /// The whole rule just learned, as source (`watch --learning fullprint`), after its
    /// [`TraceEvent::Learned`].
    LearnedSource { rule: String, source: String },
    /// Episodic memory recorded an episode (`watch --epmem`).
    EpmemRecorded { episode: u64 },
    /// Episodic memory answered a state's command (`watch --epmem`): `command` is `query`,
    /// `retrieve`, `next`, `previous` or `bad-cmd`; `episode` is the episode put into working
    /// memory, none when none was.
    EpmemAnswered {
        state: String,
        command: String,
        episode: Option<u64>,
        /// For a query that found an episode: how it matched.
        matched: Option<EpmemMatchTrace>,
    },
    /// Semantic memory stored an object (`watch --smem`): its old augmentations went, these
    /// came, each `(attribute, value)` as text.
    SmemStored { lti: u64, augmentations: Vec<(String, String)> },
    /// Semantic memory answered a state's retrieval (`watch --smem`): `command` is
    /// `retrieve`, `query` or `bad-cmd`; `retrieved` the long-term identifier and the
    /// identifier it was put into working memory as, none when nothing was retrieved.
    SmemRetrieved { state: String, command: String, retrieved: Option<(u64, String)> },
    /// An indifferent choice by a numeric policy (`watch --indifferent-selection`): each
    /// candidate with its value and, for the policies that draw by weight, its probability.
    IndifferentSelection { candidates: Vec<CandidateTrace>, chosen: String },
    /// One pass of a wave's inner loop begins, at the goal whose matches it fires
    /// (`watch --waterfall`).
    InnerElaboration { level: u32, goal: String },
    /// The waterfall rule held a match back: below the wave's first level, its rule would
    /// change `identifier`, whose level is at or above the level that already changed
    /// (`watch --waterfall`).
    WaterfallHeld { identifier: String, level: u32, change_level: u32 },
    /// A problem while running, such as a bad RHS call; the run goes on.
    Error { rule: Option<String>, message: String },
    /// A warning, such as reaching max-elaborations.
    Warning { message: String },
    /// A message of the chunker's, printed as Soar prints it, on lines of its own and
    /// without `Warning:` (a learned rule whose actions would use unbound variables).
    LearningMessage { message: String },
    /// A substate's results depend on nothing in the superstate, so no chunk or
    /// justification is made for them (Soar's chunking warning, shown from level 2): `rule`
    /// is the rule whose firing made them.
    NoConditionsLearned { rule: String },
    /// One step of chunking's dependency analysis (`trace --backtracing`), as Soar prints it.
    Backtrace { text: String },
}

/// How an episodic memory query matched the episode it retrieved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpmemMatchTrace {
    pub cue_size: u64,
    pub cardinality: i64,
    pub score: f64,
    /// Every positive leaf of the cue matched and no negative one.
    pub perfect: bool,
    /// Whether the cue's structure mapped onto the episode; none when graph match is off.
    pub graph_match: Option<bool>,
}

/// One candidate of an indifferent choice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateTrace {
    pub candidate: String,
    pub value: f64,
    pub probability: Option<f64>,
}

/// Where trace events go.
pub trait TraceSink {
    fn event(&mut self, event: TraceEvent);
}

/// Keeps every event, for tests and for callers that render later.
#[derive(Debug, Default)]
pub struct CollectingSink {
    pub events: Vec<TraceEvent>,
}

impl TraceSink for CollectingSink {
    fn event(&mut self, event: TraceEvent) {
        self.events.push(event);
    }
}

impl<F: FnMut(TraceEvent)> TraceSink for F {
    fn event(&mut self, event: TraceEvent) {
        self(event)
    }
}

/// Formats a decision the way Soar's watch-1 trace does, without the leading newline:
/// `     1:    O: O1 (initialize)`.
pub fn format_decision(cycle: u64, depth: u32, decision: &Decision) -> String {
    let indent = "   ".repeat(depth as usize);
    match decision {
        Decision::Operator { operator, name } => match name {
            Some(name) => format!("{cycle:>6}: {indent}   O: {operator} ({name})"),
            // Soar 9.6.3 leaves the space before the name when there is none.
            None => format!("{cycle:>6}: {indent}   O: {operator} "),
        },
        Decision::State { state, attribute, impasse } => match (attribute, impasse) {
            (Some(attribute), Some(impasse)) => {
                format!("{cycle:>6}: {indent}==>S: {state} ({attribute} {impasse})")
            }
            // Soar 9.6.3 leaves the space before the missing impasse, as for an operator.
            _ => format!("{cycle:>6}: {indent}==>S: {state} "),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decisions_print_as_soar_prints_them() {
        let operator =
            Decision::Operator { operator: "O1".into(), name: Some("initialize".into()) };
        assert_eq!(format_decision(1, 0, &operator), "     1:    O: O1 (initialize)");
        let state = Decision::State {
            state: "S2".into(),
            attribute: Some("operator".into()),
            impasse: Some("tie".into()),
        };
        assert_eq!(format_decision(2, 1, &state), "     2:    ==>S: S2 (operator tie)");
        let deep = Decision::Operator { operator: "E3".into(), name: Some("evaluate".into()) };
        assert_eq!(format_decision(3, 1, &deep), "     3:       O: E3 (evaluate)");
        let unnamed = Decision::Operator { operator: "G1".into(), name: None };
        assert_eq!(format_decision(2, 0, &unnamed), "     2:    O: G1 ", "as Soar prints it");
        assert_eq!(
            format_decision(1006, 0, &operator),
            "  1006:    O: O1 (initialize)",
            "numbers right-justified in six columns"
        );
    }
}

//! Rendering the agent's trace events as Soar-style text or as JSON lines.
//!
//! Text follows Soar's layout: each trace line starts on a fresh line (it is printed as a
//! newline and the line), while text the agent writes is printed exactly as written, so a
//! `(write (crlf) ...)` lands on its own line as it does in Soar.
//!
//! `watch` chooses categories (decisions, phases, rule firings, WME changes, preferences, and
//! learning, the memories and indifferent selection, which the agent also builds only when on);
//! the agent produces events up to the deepest level a shown category needs, and the sink
//! drops the categories that are off.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU16, Ordering};

use tern_runtime::trace::{TraceEvent, TraceSink, format_decision};

use crate::output::{SharedOutput, lock_output};

/// How the trace and the commands' replies are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// Soar's text.
    #[default]
    Text,
    /// One JSON object per event or reply, one per line.
    Json,
}

impl std::str::FromStr for OutputFormat {
    type Err = String;

    /// `text` or `json`, as a host's options spell them.
    fn from_str(text: &str) -> Result<OutputFormat, String> {
        match text {
            "text" => Ok(OutputFormat::Text),
            "json" => Ok(OutputFormat::Json),
            other => Err(format!("`{other}` is not an output format; valid: text, json")),
        }
    }
}

impl std::fmt::Display for OutputFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            OutputFormat::Text => "text",
            OutputFormat::Json => "json",
        })
    }
}

/// Which categories of trace events are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WatchCategories {
    pub decisions: bool,
    pub phases: bool,
    pub productions: bool,
    pub wmes: bool,
    pub preferences: bool,
    /// The names of learned rules (`watch --learning print`), and at `fullprint` the rules.
    pub learning: bool,
    /// Episodes recorded and episodic memory's answers (`watch --epmem`).
    pub epmem: bool,
    /// Semantic memory's stores and retrievals (`watch --smem`).
    pub smem: bool,
    /// The candidates of indifferent choices (`watch --indifferent-selection`).
    pub indifferent_selection: bool,
    /// Each pass of a wave's inner loop and the firings the waterfall rule holds back
    /// (`watch --waterfall`).
    pub waterfall: bool,
    /// States removed because their goal dependency set changed (`watch --gds`, on from
    /// level 2 as in Soar).
    pub gds: bool,
    /// WMEs joining a goal dependency set (`watch --gds-wmes`).
    pub gds_wmes: bool,
    /// New matches and their instantiations (`watch --assertions`).
    pub assertions: bool,
    /// Warnings when learning a rule goes wrong (`watch --chunk-warnings`, on from level 2
    /// as in Soar).
    pub chunk_warnings: bool,
    /// Operator proposal consistency messages and the states they remove (`watch
    /// --consistency`, on from level 2 as in Soar).
    pub consistency: bool,
}

impl WatchCategories {
    /// What Soar's `watch LEVEL` shows: every category up to the level.
    pub fn up_to(level: u8) -> WatchCategories {
        WatchCategories {
            decisions: level >= 1,
            phases: level >= 2,
            productions: level >= 3,
            wmes: level >= 4,
            preferences: level >= 5,
            learning: level >= 1,
            epmem: false,
            smem: false,
            indifferent_selection: false,
            waterfall: level >= 3,
            gds: level >= 2,
            gds_wmes: false,
            assertions: false,
            chunk_warnings: level >= 2,
            consistency: level >= 2,
        }
    }

    /// The agent's watch level that produces every category shown (the chunking warnings
    /// and the consistency messages are made from level 2).
    pub fn deepest_level(self) -> u8 {
        let level = [self.decisions, self.phases, self.productions, self.wmes, self.preferences]
            .iter()
            .rposition(|&on| on)
            .map_or(0, |index| index as u8 + 1);
        if self.chunk_warnings || self.consistency { level.max(2) } else { level }
    }

    fn shows(self, event: &TraceEvent) -> bool {
        match event {
            TraceEvent::Decision { .. } => self.decisions,
            TraceEvent::Phase { .. }
            | TraceEvent::Wave { .. }
            | TraceEvent::WaveChanges { .. }
            | TraceEvent::StateRemoved { .. } => self.phases,
            TraceEvent::OperatorRemoved { .. } | TraceEvent::InconsistentDecision { .. } => {
                self.consistency
            }
            TraceEvent::NoConditionsLearned { .. } => self.chunk_warnings,
            TraceEvent::GdsViolation { .. } => self.gds,
            TraceEvent::GdsWmeAdded { .. } => self.gds_wmes,
            TraceEvent::MatchAsserted { .. } | TraceEvent::InstantiationAsserted { .. } => {
                self.assertions
            }
            TraceEvent::Firing { .. } | TraceEvent::Retraction { .. } => self.productions,
            TraceEvent::WmeAdded { .. } | TraceEvent::WmeRemoved { .. } => self.wmes,
            TraceEvent::Preference { .. } => self.preferences,
            TraceEvent::Learned { .. } | TraceEvent::LearnedSource { .. } => self.learning,
            TraceEvent::EpmemRecorded { .. } | TraceEvent::EpmemAnswered { .. } => self.epmem,
            TraceEvent::SmemStored { .. } | TraceEvent::SmemRetrieved { .. } => self.smem,
            TraceEvent::IndifferentSelection { .. } => self.indifferent_selection,
            TraceEvent::InnerElaboration { .. } | TraceEvent::WaterfallHeld { .. } => {
                self.waterfall
            }
            _ => true,
        }
    }
}

impl Default for WatchCategories {
    /// Soar's default, `watch 1`.
    fn default() -> Self {
        WatchCategories::up_to(1)
    }
}

impl WatchCategories {
    /// The categories as one bit each, decisions lowest.
    fn bits(self) -> u16 {
        [
            self.decisions,
            self.phases,
            self.productions,
            self.wmes,
            self.preferences,
            self.learning,
            self.epmem,
            self.smem,
            self.indifferent_selection,
            self.waterfall,
            self.gds,
            self.gds_wmes,
            self.assertions,
            self.chunk_warnings,
            self.consistency,
        ]
        .iter()
        .enumerate()
        .fold(0, |bits, (index, &on)| bits | (u16::from(on) << index))
    }

    fn from_bits(bits: u16) -> WatchCategories {
        let on = |index: u16| bits & (1 << index) != 0;
        WatchCategories {
            decisions: on(0),
            phases: on(1),
            productions: on(2),
            wmes: on(3),
            preferences: on(4),
            learning: on(5),
            epmem: on(6),
            smem: on(7),
            indifferent_selection: on(8),
            waterfall: on(9),
            gds: on(10),
            gds_wmes: on(11),
            assertions: on(12),
            chunk_warnings: on(13),
            consistency: on(14),
        }
    }
}

/// The watch categories, shared by the session (which changes them) and the sink, which reads
/// them for every event: one atomic word, so the sink may run on the agent's thread.
#[derive(Debug, Clone)]
pub struct WatchFilter(Arc<AtomicU16>);

impl WatchFilter {
    pub fn get(&self) -> WatchCategories {
        WatchCategories::from_bits(self.0.load(Ordering::Relaxed))
    }

    pub fn set(&self, categories: WatchCategories) {
        self.0.store(categories.bits(), Ordering::Relaxed);
    }
}

impl Default for WatchFilter {
    /// Soar's default, `watch 1`.
    fn default() -> Self {
        WatchFilter(Arc::new(AtomicU16::new(WatchCategories::default().bits())))
    }
}

/// Whether the text last written to an output left its line open: trace text such as
/// `Firing ...` or `<=WM: ...` ends without a newline, as Soar's does. The rendering sink,
/// which writes the trace, and the session, which writes replies, share it, so that a wave
/// banner or a reply written after an open line (`init-soar` at `watch 5`) starts a new one.
#[derive(Debug, Clone, Default)]
pub struct OpenLine(Arc<AtomicBool>);

impl OpenLine {
    pub fn is_open(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Notes that `text` was written: the line is open unless it ended with a newline (an
    /// empty text changes nothing).
    pub fn wrote(&self, text: &str) {
        if !text.is_empty() {
            self.0.store(!text.ends_with('\n'), Ordering::Relaxed);
        }
    }
}

/// A sink that renders events to a shared output.
pub struct RenderingSink {
    output: SharedOutput,
    format: OutputFormat,
    watch: WatchFilter,
    /// Whether the output's last line is open, so that a wave banner starts a fresh one.
    open_line: OpenLine,
    /// Whether the last text written was a decision's line.
    after_decision: bool,
}

impl std::fmt::Debug for RenderingSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderingSink").field("format", &self.format).finish()
    }
}

impl RenderingSink {
    pub fn new(output: SharedOutput, format: OutputFormat, watch: WatchFilter) -> RenderingSink {
        RenderingSink {
            output,
            format,
            watch,
            open_line: OpenLine::default(),
            after_decision: false,
        }
    }

    /// Shares the state of the output's last line with whatever else writes to the output.
    pub fn with_open_line(mut self, open_line: OpenLine) -> RenderingSink {
        self.open_line = open_line;
        self
    }
}

impl TraceSink for RenderingSink {
    fn event(&mut self, event: TraceEvent) {
        if !self.watch.get().shows(&event) {
            return;
        }
        let text = match self.format {
            OutputFormat::Json => match serde_json::to_string(&event) {
                Ok(json) => format!("{json}\n"),
                Err(error) => format!("{{\"event\":\"error\",\"message\":\"{error}\"}}\n"),
            },
            OutputFormat::Text => {
                let mut text = render_text(&event);
                // The lines Soar starts on a fresh line (a newline only if the last one is
                // open): preference lines, the assertion messages, the chunker's messages, and
                // a rule's error, except after a decision's line, whose text Soar's output
                // does not count, so that the error is glued to it.
                let fresh_line = match event {
                    TraceEvent::MatchAsserted { .. }
                    | TraceEvent::InstantiationAsserted { .. }
                    | TraceEvent::Preference { .. }
                    | TraceEvent::LearningMessage { .. } => true,
                    TraceEvent::Error { rule: Some(_), .. } => !self.after_decision,
                    _ => false,
                };
                if fresh_line && self.open_line.is_open() {
                    text.insert(0, '\n');
                }
                self.after_decision = matches!(event, TraceEvent::Decision { .. });
                self.open_line.wrote(&text);
                text
            }
        };
        lock_output(&self.output).write_text(&text);
    }
}

/// One event as Soar-style trace text.
pub fn render_text(event: &TraceEvent) -> String {
    match event {
        TraceEvent::Decision { cycle, depth, decision } => {
            format!("\n{}", format_decision(*cycle, *depth, decision))
        }
        TraceEvent::Write { text } => text.clone(),
        TraceEvent::Halted => "\nSystem halted.\n".to_owned(),
        TraceEvent::Phase { phase, end } => {
            let end = if *end { "END " } else { "" };
            // Soar's input banners end with a space before the newline.
            let space = if *phase == tern_runtime::trace::Phase::Input { " " } else { "" };
            format!("\n--- {end}{} ---{space}\n", phase.banner())
        }
        TraceEvent::Wave { firing, depth } => {
            format!(
                "\t--- Firing Productions ({}) For State At Depth {depth} ---\n",
                firing.label()
            )
        }
        TraceEvent::WaveChanges { firing } => {
            format!("\t--- Change Working Memory ({}) ---\n", firing.label())
        }
        // Soar says why states go with the messages of the events that remove them
        // (`OperatorRemoved`, `InconsistentDecision`, `GdsViolation`), and nothing for each.
        TraceEvent::StateRemoved { .. } => String::new(),
        // Soar 9.6.3's words (consistency.cpp).
        TraceEvent::OperatorRemoved { wme, substate } => {
            let mut text = format!(
                "\n        REMOVING: Operator from context slot (proposal no longer matches): {wme}\n"
            );
            if let Some(substate) = substate {
                text.push_str(&format!(
                    "Removing state {substate} because of an operator removal.\n"
                ));
            }
            text
        }
        TraceEvent::InconsistentDecision { goal, had_operator } => {
            let mut text = format!(
                "Removing substates of {goal} because the operator last selected in {goal} is not\n\
                 consistent with the current preferences.\n"
            );
            if !had_operator {
                text.push_str(&format!(
                    "\n       REMOVING CONTEXT SLOT: Slot Identifier [{goal}] and attribute [operator]\n"
                ));
            }
            text.push_str(&format!(
                "\n          Decision for goal [{goal}] is inconsistent.  Replacing it with....\n"
            ));
            text
        }
        // Soar 9.6.3's two messages, the first glued to the line before.
        TraceEvent::GdsViolation { state, wme } => format!(
            "Removing state {state} because element in GDS changed. WME: {wme}\n\n    \
             REMOVING GOAL [{state}] due to change in GDS WME {wme}\n"
        ),
        TraceEvent::GdsWmeAdded { state, wme } => format!("Adding to GDS for {state}: {wme}\n"),
        TraceEvent::MatchAsserted { rule, persistent } => {
            let list = if *persistent { "ms_o_assertions" } else { "ms_i_assertions" };
            format!("   RETE: putting [{rule}] into {list}\n")
        }
        TraceEvent::InstantiationAsserted { rule, state, level } => format!(
            "New match of {rule} in state {state} (level {level}).  Creating instantiation.\n\n      \
             asserting instantiation: {rule}\n"
        ),
        TraceEvent::Firing { rule, wmes } => {
            if wmes.is_empty() {
                format!("\nFiring {rule}\n")
            } else {
                format!("\nFiring {rule} {}\n", wmes.join(" "))
            }
        }
        TraceEvent::Retraction { rule } => format!("\nRetracting {rule}\n"),
        TraceEvent::WmeAdded { wme } => format!("=>WM: {wme}\n"),
        TraceEvent::WmeRemoved { wme } => format!("<=WM: {wme}\n"),
        TraceEvent::Preference { preference, retracted } => {
            let sign = if *retracted { '-' } else { '+' };
            format!("{sign} {preference}\n")
        }
        TraceEvent::Learned { rule } => format!("\nLearned {rule}"),
        TraceEvent::LearnedSource { source, .. } => format!("\n{}\n", source.trim_end()),
        TraceEvent::EpmemRecorded { episode } => {
            format!("\nNew episodic memory recorded for time {episode}.")
        }
        TraceEvent::EpmemAnswered { state, command, episode, matched } => {
            render_epmem_answer(state, command, *episode, matched.as_ref())
        }
        TraceEvent::SmemStored { lti, augmentations } => {
            let mut text = format!("\n<=SMEM: (@{lti} ^* *)");
            for (attr, value) in augmentations {
                text.push_str(&format!("\n=>SMEM: (@{lti} ^{attr} {value})"));
            }
            text
        }
        TraceEvent::SmemRetrieved { state, command, retrieved } => {
            match (command.as_str(), retrieved) {
                ("bad-cmd", _) => {
                    format!("\nSemantic memory command of {state} is malformed (bad-cmd).")
                }
                (command, Some((lti, id))) => {
                    format!("\nSemantic memory {command} for {state}: @{lti} retrieved as {id}.")
                }
                (command, None) => {
                    format!("\nSemantic memory {command} for {state}: nothing retrieved.")
                }
            }
        }
        TraceEvent::IndifferentSelection { candidates, .. } => {
            let mut text = String::new();
            for candidate in candidates {
                text.push_str(&format!(
                    "\n Candidate {}:  Value (Sum) = {:.6}",
                    candidate.candidate, candidate.value
                ));
                if let Some(probability) = candidate.probability {
                    text.push_str(&format!(", (Prob) = {probability:.6}"));
                }
            }
            text
        }
        // Soar's text (its `do_preference_phase` and `shouldCreateInstantiation`); the held
        // firing's line follows whatever the trace printed last, as Soar's does.
        TraceEvent::InnerElaboration { level, goal } => {
            format!("\n--- Inner Elaboration Phase, active level {level} goal {goal} ---\n")
        }
        TraceEvent::WaterfallHeld { identifier, level, change_level } => format!(
            "*** Waterfall: aborting firing because ({identifier} * *) level {level} is on or higher (lower int) than change level {change_level}\n"
        ),
        // As Soar prints a rule's error: the message alone (the JSON event names the rule),
        // where the trace left off, as the action runs; other errors on a line of their own.
        TraceEvent::Error { rule: Some(_), message } => format!("{message}\n"),
        TraceEvent::Error { rule: None, message } => format!("\n{message}\n"),
        // Soar prints its warnings as `\nWarning: ...`, the line left open.
        TraceEvent::Warning { message } => format!("\nWarning: {message}"),
        TraceEvent::LearningMessage { message } => format!("{message}\n\n"),
        // Soar 9.6.3's words.
        TraceEvent::NoConditionsLearned { rule } => format!(
            "\nWarning: Soar has created a chunk or justification with no conditions.  \
             Ignoring.\n\n         Any results created will lose support when the sub-state \
             disappears.\n         To avoid this issue, the problem-solving in the sub-state \
             must\n         positively test at least one item in the super-state.\n\nRule \
             firing that led to invalid chunk: {rule}\n"
        ),
        // Soar 9.6.3's words (with its trailing spaces).
        TraceEvent::GoalDepthExceeded { depth } => format!(
            "\nGoal stack depth exceeded {depth} on a no-change impasse.\nSoar appears to be in \
             an infinite loop.  \nContinuing to subgoal may cause Soar to \nexceed the program \
             stack of your system.\n"
        ),
        // Soar 9.6.3's words, glued to the line before, its line left open.
        TraceEvent::MixedSupport { rule } => format!(
            "WARNING:  Operator elaborations mixed with operator applications\nAssigning \
             i_support to prod {rule}"
        ),
        TraceEvent::Backtrace { text } => text.clone(),
    }
}

/// Episodic memory's answer to a command, as one trace line.
fn render_epmem_answer(
    state: &str,
    command: &str,
    episode: Option<u64>,
    matched: Option<&tern_runtime::trace::EpmemMatchTrace>,
) -> String {
    match (command, episode, matched) {
        ("bad-cmd", _, _) => {
            format!("\nEpisodic memory command of {state} is malformed (bad-cmd).")
        }
        ("query", Some(episode), Some(matched)) => {
            let mut text = format!(
                "\nEpisodic memory query for {state}: episode {episode} (cue size {}, match cardinality {}, match score {:.6}, perfect {}",
                matched.cue_size, matched.cardinality, matched.score, matched.perfect
            );
            if let Some(graph_match) = matched.graph_match {
                text.push_str(&format!(", graph-match {graph_match}"));
            }
            text.push_str(").");
            text
        }
        ("query", _, _) => format!("\nEpisodic memory query for {state}: no episode matches."),
        (command, Some(episode), _) => {
            format!("\nEpisodic memory {command} for {state}: episode {episode}.")
        }
        (command, None, _) => format!("\nEpisodic memory {command} for {state}: no memory."),
    }
}

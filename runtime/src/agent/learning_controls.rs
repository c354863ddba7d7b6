//! The `chunk` settings that act around learning a rule rather than on what is learned: how a
//! chunk or a justification is named (`naming-style`), how many duplicates one rule may make in a decision
//! before chunking stops trying it (`max-dupes`), and when a run stops because of learning
//! (`interrupt`, `explain-interrupt`, `warning-interrupt`).
//!
//! They live apart from [`super::chunking`], which builds the rule, so that the rule's
//! construction and these controls can change independently: chunking and the results module
//! call in here at four points (naming a chunk or a justification, a duplicate, a rule
//! learned, a learned rule that did not match), and the results module asks
//! [`Agent::reached_max_dupes`] before it backtraces.

use rustc_hash::{FxHashMap, FxHashSet};
use tern_compiler::ProductionId;
use tern_compiler::ir::RuleKind;

use super::Agent;
use super::state::InstId;
use crate::trace::TraceEvent;

/// `chunk naming-style`: how a chunk's name is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NamingStyle {
    /// `chunk*<rule>*<impasse>*t<decision>-<n>` (Soar's default): the rule whose firing made
    /// the result, the impasse the substate was made for, the decision and the rule's number
    /// in it.
    #[default]
    Rule,
    /// `chunk<N>`: a counter, which goes up in twos as Soar's does (`chunk1`, `chunk3`, ...).
    Numbered,
}

impl NamingStyle {
    pub fn name(self) -> &'static str {
        match self {
            NamingStyle::Rule => "rule",
            NamingStyle::Numbered => "numbered",
        }
    }
}

/// The settings of this module, with Soar 9.6.3's defaults.
#[derive(Debug, Clone)]
pub struct LearningControls {
    pub naming_style: NamingStyle,
    /// A rule whose firings made this many duplicate chunks in one decision cycle is not
    /// learned from again in that decision (chunks and justifications alike).
    pub max_dupes: u32,
    /// Stop the run after a chunk is learned.
    pub interrupt: bool,
    /// Stop the run after a chunk is learned from a rule `explain record` watches.
    pub explain_interrupt: bool,
    /// Stop the run when chunking meets a problem: no conditions, a learned rule that does
    /// not match working memory, or (with `allow-local-negations off`) a chunk refused for a
    /// local negation.
    pub warning_interrupt: bool,
    /// The rules the explainer watches (`explain record NAME`); a chunk learned from one is
    /// watched too.
    watched: FxHashSet<String>,
}

impl Default for LearningControls {
    fn default() -> Self {
        LearningControls {
            naming_style: NamingStyle::Rule,
            max_dupes: 3,
            interrupt: false,
            explain_interrupt: false,
            warning_interrupt: false,
            watched: FxHashSet::default(),
        }
    }
}

impl LearningControls {
    /// Watches the chunks learned from `rule` (`explain record`).
    pub fn watch(&mut self, rule: &str) {
        self.watched.insert(rule.to_owned());
    }

    pub fn is_watched(&self, rule: &str) -> bool {
        self.watched.contains(rule)
    }
}

/// Which kind of learned rule a name is for: Soar names chunks `chunk...` and justifications
/// `justify...`, each kind with counters of its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LearnedKind {
    Chunk,
    Justification,
}

impl LearnedKind {
    fn prefix(self) -> &'static str {
        match self {
            LearnedKind::Chunk => "chunk",
            LearnedKind::Justification => "justify",
        }
    }
}

/// A learned rule's name, with what the rule passes on to the rules learned from its firings.
pub(crate) struct LearnedName {
    pub name: String,
    /// The rule's naming depth (`chunkx2` and up for rules learned from learned rules' firings).
    pub depth: u32,
    /// The user rule the learning started from.
    pub original: String,
}

/// What the controls count as the agent runs.
#[derive(Debug, Clone)]
pub(crate) struct LearningCounters {
    /// The next numbered chunk's number.
    next_chunk_number: u64,
    /// The next numbered justification's number.
    next_justification_number: u64,
    /// The decision of the justifications counted in `justifications_this_decision`.
    justification_decision: u64,
    /// Justifications named in that decision, for rule-style names.
    justifications_this_decision: u32,
    /// How many times `init-soar` ran: after the first, rule-style names carry the run's
    /// number (`*t2-5-1`: the second run, decision 5, first rule), as Soar's do. It outlives
    /// the other counters, which `init-soar` starts again.
    inits: u32,
    /// For each rule that made a duplicate chunk: the decision of its last duplicate and
    /// how many it made in that decision.
    duplicates: FxHashMap<ProductionId, (u64, u32)>,
    /// Why learning stopped the run, once it has.
    stop_message: Option<String>,
}

impl Default for LearningCounters {
    fn default() -> Self {
        LearningCounters {
            next_chunk_number: 1,
            next_justification_number: 1,
            justification_decision: 0,
            justifications_this_decision: 0,
            inits: 0,
            duplicates: FxHashMap::default(),
            stop_message: None,
        }
    }
}

impl Agent {
    pub fn learning_controls(&self) -> &LearningControls {
        &self.learning_controls
    }

    pub fn learning_controls_mut(&mut self) -> &mut LearningControls {
        &mut self.learning_controls
    }

    /// Why learning stopped the last run (Soar's message), taken once.
    pub fn take_learning_stop(&mut self) -> Option<String> {
        self.learning_counters.stop_message.take()
    }

    /// `init-soar`: the counters start again (the settings stay), and the runs are one more.
    pub(crate) fn reset_learning_counters(&mut self) {
        let inits = self.learning_counters.inits + 1;
        self.learning_counters = LearningCounters { inits, ..LearningCounters::default() };
    }

    /// Names the rule learned now from `firing`'s results, as Soar 9.6.3 names it.
    ///
    /// * In the numbered style, and for every justification while learning is off (`chunk
    ///   never`), `chunkN` or `justifyN`, from a counter of each kind that goes up in twos
    ///   (`justify1`, `justify3`, ...), skipping names in use.
    /// * Otherwise `PREFIX*RULE*IMPASSE*tD-N`: `chunk` or `justify` (`chunkx2`, `justifyx3`,
    ///   ... for a rule learned from a learned rule's firing), the user rule the learning
    ///   started from, the impasse of the substate (`Tie`, `Conflict`, `Failure`,
    ///   `StateNoChange`, `OpNoChange`), the decision (`t2-D` after one `init-soar`, `t3-D`
    ///   after two, ...) and the rule's number among those of its kind named in the
    ///   decision; a name in use gets `2`, `3`, ... after it.
    ///
    /// `counted`: the rule takes a number of its kind in this decision. A chunk that could
    /// not be built and is learned as a justification instead does not (Soar names it again
    /// with the justifications' count as it is).
    pub(crate) fn learned_rule_name(
        &mut self,
        firing: InstId,
        kind: LearnedKind,
        counted: bool,
    ) -> LearnedName {
        let decision = self.cycle.d_cycle_count;
        let number = match kind {
            LearnedKind::Chunk => {
                if counted {
                    self.rules_this_decision += 1;
                }
                self.rules_this_decision
            }
            LearnedKind::Justification => {
                let counters = &mut self.learning_counters;
                if counters.justification_decision != decision {
                    counters.justification_decision = decision;
                    counters.justifications_this_decision = 0;
                }
                if counted {
                    counters.justifications_this_decision += 1;
                }
                counters.justifications_this_decision
            }
        };
        let (rule, depth, original) = match self.instantiations.get(firing.0) {
            Some(inst) => {
                let info = self.productions.info(inst.production);
                let original = info
                    .and_then(|info| info.original_name.clone())
                    .unwrap_or_else(|| inst.rule.to_string());
                (Some(inst), info.map_or(0, |info| info.naming_depth), original)
            }
            None => (None, 0, String::new()),
        };
        let numbered = self.learning_controls.naming_style == NamingStyle::Numbered
            || self.learning.mode == super::chunking::LearningMode::Never;
        if numbered {
            let counter = match kind {
                LearnedKind::Chunk => &mut self.learning_counters.next_chunk_number,
                LearnedKind::Justification => &mut self.learning_counters.next_justification_number,
            };
            let mut candidate = *counter;
            let name = loop {
                let name = format!("{}{candidate}", kind.prefix());
                if self.productions.by_name(&name).is_none() {
                    break name;
                }
                candidate += 1;
            };
            // Soar's counter is bumped before the name is made and after: up in twos. A
            // numbered rule starts no depth, as in Soar.
            *counter = candidate + 2;
            return LearnedName { name, depth: 0, original };
        }
        let mut name = String::from(kind.prefix());
        if depth > 0 {
            name.push_str(&format!("x{}", depth + 1));
        }
        name.push('*');
        name.push_str(&original);
        let level = rule.map_or(0, |inst| inst.match_level) as usize;
        if level >= 2
            && let Some(receiver) = self.goals.get(level - 2)
            && let Some(impasse) = &receiver.impasse
        {
            name.push('*');
            name.push_str(impasse.kind.chunk_label(impasse.attribute_is_state));
        }
        name.push_str("*t");
        let inits = self.learning_counters.inits;
        if inits > 0 {
            name.push_str(&format!("{}-", inits + 1));
        }
        name.push_str(&format!("{decision}-{number}"));
        let mut candidate = name.clone();
        let mut suffix = 2;
        while self.productions.by_name(&candidate).is_some() {
            candidate = format!("{name}{suffix}");
            suffix += 1;
        }
        LearnedName { name: candidate, depth: depth + 1, original }
    }

    /// Whether the rule behind `firing` made `max-dupes` duplicate chunks in this decision
    /// already; if so chunking skips it, with Soar's warning.
    pub(crate) fn reached_max_dupes(&mut self, firing: InstId) -> bool {
        let Some(inst) = self.instantiations.get(firing.0) else { return false };
        let production = inst.production;
        let decision = self.cycle.d_cycle_count;
        let reached =
            self.learning_counters.duplicates.get(&production).is_some_and(|&(last, count)| {
                last == decision && count >= self.learning_controls.max_dupes
            });
        if reached && self.settings.warnings {
            let rule = inst.rule.to_string();
            self.emit(TraceEvent::Warning {
                message: format!(
                    "Rule has produced maximum number of duplicate chunks this decision cycle.  Skipping opportunity to learn new rule.\n         Rule that has reached the max-dupes limit: {rule}"
                ),
            });
        }
        reached
    }

    /// The chunk learned from `firing` duplicated a rule already loaded.
    pub(crate) fn chunk_was_duplicate(&mut self, firing: InstId) {
        let Some(inst) = self.instantiations.get(firing.0) else { return };
        let decision = self.cycle.d_cycle_count;
        let entry = self.learning_counters.duplicates.entry(inst.production).or_insert((0, 0));
        if entry.0 == decision {
            entry.1 += 1;
        } else {
            *entry = (decision, 1);
        }
    }

    /// A chunk was learned from `firing`: a chunk of a watched rule is watched, and the run
    /// stops if `interrupt` (or, for a watched rule, `explain-interrupt`) is on.
    pub(crate) fn chunk_learned(&mut self, firing: InstId, chunk: ProductionId) {
        let source_rule = self.instantiations.get(firing.0).map(|inst| inst.rule.to_string());
        let chunk_name = self.productions.info(chunk).map(|info| info.name.to_string());
        let watched =
            source_rule.as_deref().is_some_and(|rule| self.learning_controls.is_watched(rule));
        if watched && let Some(name) = &chunk_name {
            self.learning_controls.watch(name);
        }
        if self.learning_controls.interrupt {
            self.stop_for_learning("Soar learned a new rule.");
        }
        if self.learning_controls.explain_interrupt && watched {
            self.stop_for_learning("Soar learned a new rule from a watched production.");
        }
    }

    /// A learned rule's conditions did not match the WMEs it was learned from.
    pub(crate) fn learned_rule_did_not_match(&mut self, rule: ProductionId) {
        if !self.learning_controls.warning_interrupt {
            return;
        }
        let justification =
            self.productions.info(rule).is_some_and(|info| info.kind == RuleKind::Justification);
        self.stop_for_learning(if justification {
            "Warning:  Justification did not match working memory.  Potential issue."
        } else {
            "Warning:  Chunk did not match working memory.  Potential issue."
        });
    }

    /// Chunking met a problem `warning-interrupt` stops for (Soar's message).
    pub(crate) fn learning_warning(&mut self, message: &str) {
        if self.learning_controls.warning_interrupt {
            self.stop_for_learning(message);
        }
    }

    /// Stops the run at the end of the phase, as an interrupt does, and keeps the reason.
    fn stop_for_learning(&mut self, message: &str) {
        self.effects.interrupt = true;
        self.learning_counters.stop_message = Some(message.to_owned());
    }
}

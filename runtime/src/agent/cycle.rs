//! The decision cycle's phases and waves, and the run loop.
//!
//! Propose and apply phases run elaboration waves until quiescence. A wave fires, at the
//! highest goal with work, every pending match of the wave's firing type at once (and, by the
//! "waterfall" rule, matches at lower goals that change only lower objects), then asserts their
//! preferences, applies persistent rejects, retracts what no longer matches, decides the
//! changed slots, and hands the changes to the matcher. The propose phase fires only
//! elaborations (IE); the apply phase fires elaborations before persistent (PE) matches at
//! each goal. A match is classified IE or PE once, when it appears, by Soar 9.6's rule; what a
//! PE firing makes is o-supported.

use smallvec::SmallVec;
use tern_compiler::ir::{Action, DeclaredSupport, PreferenceKind, RhsValue, RuleKind};
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{InstId, PrefId, SlotId};
use crate::rete::MatchId;
use crate::trace::{FiringType, Phase, TraceEvent};

/// The decision cycle's counters and the state of the current phase.
#[derive(Debug, Clone)]
pub(crate) struct CycleState {
    /// The number of the current decision cycle (the trace's numbers); starts at 1.
    pub d_cycle_count: u64,
    pub e_cycles_this_d_cycle: u32,
    pub firing_type: FiringType,
    /// The level of the goal the current wave works at; 0 when only retractions of removed
    /// goals are left.
    pub active_level: u32,
    pub previous_active_level: u32,
    /// Phases and elaborations completed, for `run -p` and `run -e`.
    pub phase_count: u64,
    pub elaboration_count: u64,
    pub stop_reason: Option<StopReason>,
    /// Run one wave per phase call (`run -e`).
    pub by_elaborations: bool,
}

impl Default for CycleState {
    fn default() -> Self {
        CycleState {
            d_cycle_count: 1,
            e_cycles_this_d_cycle: 0,
            firing_type: FiringType::Elaboration,
            active_level: 0,
            previous_active_level: 0,
            phase_count: 0,
            elaboration_count: 0,
            stop_reason: None,
            by_elaborations: false,
        }
    }
}

/// What `run` counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunUnit {
    /// Decision cycles, stopping before the stop phase (`run N`, `run -d N`).
    Decisions,
    /// Top-level phases (`run -p N`).
    Phases,
    /// Elaboration waves and other phases (`run -e N`).
    Elaborations,
    /// Output phases that changed the output link (`run -o N`).
    Outputs,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// It ran as far as it was asked.
    Completed,
    /// The agent executed `(halt)`.
    Halted,
    /// An `(interrupt)`, an interrupt from outside, or a `:interrupt` rule.
    Interrupted,
    /// A no-change impasse went deeper than max-goal-depth.
    GoalDepth,
    /// Working memory grew past max-wm-size.
    WorkingMemory,
    /// The process's memory grew past max-memory.
    ProcessMemory,
    /// The agent had halted before the run began.
    AlreadyHalted,
    /// A long-term memory's database failed (a write or a commit) at the end of a decision:
    /// that decision's writes to it were undone; [`Agent::take_store_failures`] says which.
    MemoryStore,
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOutcome {
    /// Decision cycles as Soar's run reply counts them.
    pub decisions: u64,
    pub firings: u64,
    pub chunks: u64,
    pub stop: StopReason,
}

impl Agent {
    // =========================================================================================
    // Running
    // =========================================================================================

    /// Runs `count` units, or until the agent stops itself. `None` runs until it stops.
    pub fn run(&mut self, unit: RunUnit, count: Option<u64>) -> RunOutcome {
        let start_cycle = if self.cycle.d_cycle_count > 1 { self.cycle.d_cycle_count } else { 0 };
        let start_firings = self.stats.firings;
        let start_chunks = self.stats.chunks_made;
        self.stop_requested = false;
        self.cycle.stop_reason = None;
        let stop = if self.halted {
            StopReason::AlreadyHalted
        } else {
            match (unit, count) {
                (_, None) => {
                    while !self.should_stop() {
                        self.do_one_phase();
                    }
                    self.final_stop_reason()
                }
                (RunUnit::Decisions, Some(count)) => self.run_decisions(count),
                (RunUnit::Phases, Some(count)) => {
                    for _ in 0..count {
                        if self.should_stop() {
                            break;
                        }
                        self.do_one_phase();
                    }
                    self.final_stop_reason()
                }
                (RunUnit::Elaborations, Some(count)) => {
                    self.cycle.by_elaborations = true;
                    for _ in 0..count {
                        if self.should_stop() {
                            break;
                        }
                        self.do_one_phase();
                    }
                    self.cycle.by_elaborations = false;
                    self.final_stop_reason()
                }
                (RunUnit::Outputs, Some(count)) => {
                    for _ in 0..count {
                        let cycle = self.cycle.d_cycle_count;
                        while !self.should_stop() && self.cycle.d_cycle_count == cycle {
                            self.do_one_phase();
                        }
                        if self.should_stop() {
                            break;
                        }
                    }
                    self.final_stop_reason()
                }
            }
        };
        RunOutcome {
            decisions: self.cycle.d_cycle_count - start_cycle,
            firings: self.stats.firings - start_firings,
            chunks: self.stats.chunks_made - start_chunks,
            stop,
        }
    }

    fn should_stop(&self) -> bool {
        self.halted || self.stop_requested
    }

    fn final_stop_reason(&self) -> StopReason {
        if self.halted {
            StopReason::Halted
        } else if let Some(reason) = self.cycle.stop_reason {
            reason
        } else if self.stop_requested {
            StopReason::Interrupted
        } else {
            StopReason::Completed
        }
    }

    /// `run N`: N decision phases from a fresh agent, stopping right before the stop phase.
    fn run_decisions(&mut self, count: u64) -> StopReason {
        let mut count = count;
        if self.phase != self.settings.stop_phase && count > 0 {
            count -= 1;
        }
        for _ in 0..count {
            let cycle = self.cycle.d_cycle_count;
            while !self.should_stop() && self.cycle.d_cycle_count == cycle {
                self.do_one_phase();
            }
            if self.should_stop() {
                return self.final_stop_reason();
            }
        }
        while !self.should_stop() && self.phase != self.settings.stop_phase {
            self.do_one_phase();
        }
        self.final_stop_reason()
    }

    /// Asks a run in progress to stop at the end of the current phase.
    pub fn request_stop(&mut self) {
        self.stop_requested = true;
    }

    /// Runs the current phase.
    pub fn do_one_phase(&mut self) {
        let phase = self.phase;
        match phase {
            Phase::Input => self.input_phase(),
            Phase::Propose => self.propose_phase(),
            Phase::Decide => self.decision_phase(),
            Phase::Apply => self.apply_phase(),
            Phase::Output => self.output_phase(),
        }
        let outside = self
            .interrupt
            .as_ref()
            .is_some_and(|flag| flag.swap(false, std::sync::atomic::Ordering::SeqCst));
        if self.effects.interrupt || outside {
            self.effects.interrupt = false;
            self.stop_requested = true;
            self.cycle.stop_reason = Some(StopReason::Interrupted);
        }
        if self.effects.halt && !self.halted {
            self.halted = true;
        }
        let size = self.memory.len() as u64;
        self.stats.wm_size_samples += 1;
        self.stats.wm_size_total += size;
        self.stats.wm_size_max = self.stats.wm_size_max.max(size);
        if self.halted {
            self.emit(TraceEvent::Halted);
        }
    }

    fn phase_banner(&mut self, phase: Phase, end: bool) {
        if self.watching(2) {
            self.emit(TraceEvent::Phase { phase, end });
        }
    }

    // =========================================================================================
    // The phases
    // =========================================================================================

    fn input_phase(&mut self) {
        self.phase_banner(Phase::Input, false);
        self.maybe_collect_symbols();
        self.process_memory_overflowed();
        self.cycle.e_cycles_this_d_cycle = 0;
        self.rules_this_decision = 0;
        if let Some(mut environment) = self.environment.take() {
            {
                let mut link = crate::io::InputLink::new(self);
                environment.input(&mut link);
            }
            self.environment = Some(environment);
        }
        self.do_buffered_changes();
        self.cycle.phase_count += 1;
        self.cycle.elaboration_count += 1;
        self.phase_banner(Phase::Input, true);
        self.phase = Phase::Propose;
    }

    fn propose_phase(&mut self) {
        if self.cycle.e_cycles_this_d_cycle == 0 {
            self.phase_banner(Phase::Propose, false);
            self.cycle.active_level = 0;
            for goal in &mut self.goals {
                goal.saved_firing_type = None;
            }
            self.cycle.firing_type = FiringType::Elaboration;
            self.decide_level_propose();
            if self.phase == Phase::Decide {
                self.cycle.elaboration_count += 1;
            }
        }
        while self.phase == Phase::Propose {
            self.elaboration_wave();
            self.stats.elaboration_cycles += 1;
            self.cycle.e_cycles_this_d_cycle += 1;
            self.cycle.elaboration_count += 1;
            self.decide_level_propose();
            if self.effects.halt || self.cycle.by_elaborations {
                break;
            }
        }
        if self.phase == Phase::Decide {
            self.phase_banner(Phase::Propose, true);
            self.cycle.phase_count += 1;
        }
    }

    fn decision_phase(&mut self) {
        self.phase_banner(Phase::Decide, false);
        self.stats.decisions += 1;
        let past_goal_depth = self.cycle.stop_reason == Some(StopReason::GoalDepth);
        self.decide_context_slots();
        self.do_buffered_changes();
        self.decide_changed_slots();
        self.do_buffered_changes();
        self.cycle.phase_count += 1;
        self.cycle.elaboration_count += 1;
        if self.watching(1) {
            self.trace_decision();
        }
        self.cycle.e_cycles_this_d_cycle = 0;
        self.phase_banner(Phase::Decide, true);
        // Soar halts the agent when a no-change impasse passes max-goal-depth and says
        // `System halted.`; its command interface lets the agent run again, and so does Tern
        // (the agent is not halted: the run stops).
        if !past_goal_depth && self.cycle.stop_reason == Some(StopReason::GoalDepth) {
            self.emit(TraceEvent::Halted);
        }
        // With `epmem --set phase selection`, episodic memory records and answers here, after
        // the selection, as Soar's does; otherwise at the end of the output phase.
        self.process_episodic_memory_in_selection();
        self.cycle.firing_type = FiringType::Persistent;
        self.phase = Phase::Apply;
    }

    fn apply_phase(&mut self) {
        if self.cycle.e_cycles_this_d_cycle == 0 {
            self.phase_banner(Phase::Apply, false);
            self.cycle.active_level = 0;
            for goal in &mut self.goals {
                goal.saved_firing_type = None;
            }
            self.cycle.firing_type = FiringType::Persistent;
            self.decide_level_apply();
            if self.phase == Phase::Output {
                self.cycle.elaboration_count += 1;
            }
        }
        while self.phase == Phase::Apply {
            if self.watching(2) {
                let depth = self.cycle.active_level;
                self.emit(TraceEvent::Wave { firing: self.cycle.firing_type, depth });
            }
            let persistent = self.cycle.firing_type == FiringType::Persistent;
            self.elaboration_wave();
            self.stats.elaboration_cycles += 1;
            self.cycle.e_cycles_this_d_cycle += 1;
            self.cycle.elaboration_count += 1;
            if persistent {
                self.stats.pe_cycles += 1;
            }
            // As Soar's loop: the next level is decided after every wave, and a halt stops
            // the loop after that (so the phase ends, with its banner, only when nothing
            // more was pending).
            self.decide_level_apply();
            if self.effects.halt {
                break;
            }
            if self.cycle.by_elaborations {
                break;
            }
        }
        if self.phase == Phase::Output {
            self.phase_banner(Phase::Apply, true);
            self.cycle.phase_count += 1;
        }
    }

    fn output_phase(&mut self) {
        self.phase_banner(Phase::Output, false);
        if let Some(mut environment) = self.environment.take() {
            {
                let link = crate::io::OutputLink::new(self);
                environment.output(&link);
            }
            self.environment = Some(environment);
        }
        self.process_long_term_memories();
        self.cycle.phase_count += 1;
        self.cycle.elaboration_count += 1;
        self.phase_banner(Phase::Output, true);
        self.cycle.d_cycle_count += 1;
        self.phase = Phase::Input;
    }

    // =========================================================================================
    // Which goal works, and how
    // =========================================================================================

    fn highest_level_with(&self, activity: impl Fn(&super::state::Pending) -> bool) -> u32 {
        self.goals.iter().find(|goal| activity(&goal.pending)).map_or(0, |goal| goal.level)
    }

    fn minor_quiescence_at(&self, level: u32) -> bool {
        self.cycle.firing_type == FiringType::Elaboration
            && self.goals.get(level as usize - 1).is_none_or(|goal| !goal.pending.has_i_activity())
    }

    fn warn_max_elaborations(&mut self, next: &str) {
        if self.settings.warnings {
            self.emit(TraceEvent::Warning {
                message: format!("reached max-elaborations; proceeding to {next} phase."),
            });
        }
    }

    /// Whether working memory has grown past max-wm-size, checked before each wave of the
    /// propose and apply phases. When it has, the phase ends there, as at max-elaborations,
    /// and the run stops at the end of the phase with a warning.
    fn working_memory_overflowed(&mut self) -> bool {
        let size = self.memory.len();
        let limit = self.settings.max_wm_size;
        if size <= limit as usize {
            return false;
        }
        // The phase ends here and the run with it, so this is said once per run.
        self.emit(TraceEvent::Warning {
            message: format!(
                "working memory holds {size} elements, more than max-wm-size ({limit}); the run stops."
            ),
        });
        self.stop_requested = true;
        self.cycle.stop_reason = Some(StopReason::WorkingMemory);
        true
    }

    /// Whether the process's resident memory has grown past max-memory (when it is set),
    /// checked at the start of each input phase. When it has, the run stops at the end of
    /// the phase with a warning.
    fn process_memory_overflowed(&mut self) -> bool {
        let Some(limit) = self.settings.max_memory else { return false };
        let Some(resident) = self.memory_probe.and_then(|probe| probe()) else { return false };
        if resident <= limit {
            return false;
        }
        self.emit(TraceEvent::Warning {
            message: format!(
                "the process uses {} MiB of memory, more than max-memory ({} MiB); the run stops.",
                resident >> 20,
                limit >> 20
            ),
        });
        self.stop_requested = true;
        self.cycle.stop_reason = Some(StopReason::ProcessMemory);
        true
    }

    fn decide_level_propose(&mut self) {
        let any = self.goals.iter().any(|goal| goal.pending.has_i_activity())
            || !self.nil_goal_retractions.is_empty();
        if !any {
            let bottom = self.goals.len() as u32;
            self.check_consistency(bottom);
            self.phase = Phase::Decide;
            return;
        }
        if self.cycle.e_cycles_this_d_cycle >= self.settings.max_elaborations {
            self.warn_max_elaborations("decide");
            self.phase = Phase::Decide;
            return;
        }
        if self.working_memory_overflowed() {
            self.phase = Phase::Decide;
            return;
        }
        let previous = self.cycle.active_level;
        let active = self.highest_level_with(|pending| pending.has_i_activity());
        self.cycle.previous_active_level = previous;
        self.cycle.active_level = active;
        if active == 0 || previous == 0 || active == previous {
            self.cycle.firing_type = FiringType::Elaboration;
        } else if active > previous {
            if !self.check_consistency(previous) {
                self.phase = Phase::Decide;
            }
        } else {
            let firing = self.cycle.firing_type;
            if let Some(goal) = self.goals.get_mut(previous as usize - 1) {
                goal.saved_firing_type = Some(firing);
            }
            if !self.check_consistency(active) {
                self.phase = Phase::Decide;
            } else {
                self.cycle.firing_type = FiringType::Elaboration;
            }
        }
    }

    fn firing_type_at(&self, level: u32) -> FiringType {
        match self.goals.get(level as usize - 1) {
            Some(goal) if goal.pending.has_i_activity() => FiringType::Elaboration,
            Some(_) => FiringType::Persistent,
            None => FiringType::Elaboration,
        }
    }

    fn decide_level_apply(&mut self) {
        let any = self.goals.iter().any(|goal| goal.pending.has_any())
            || !self.nil_goal_retractions.is_empty();
        if !any {
            if self.cycle.firing_type == FiringType::Elaboration {
                let bottom = self.goals.len() as u32;
                self.check_consistency(bottom);
            }
            self.phase = Phase::Output;
            return;
        }
        if self.cycle.e_cycles_this_d_cycle >= self.settings.max_elaborations {
            self.warn_max_elaborations("output");
            self.phase = Phase::Output;
            return;
        }
        if self.working_memory_overflowed() {
            self.phase = Phase::Output;
            return;
        }
        let previous = self.cycle.active_level;
        let active = self.highest_level_with(|pending| pending.has_any());
        self.cycle.previous_active_level = previous;
        self.cycle.active_level = active;
        if active == 0 {
            self.cycle.firing_type = FiringType::Elaboration;
        } else if previous == 0 {
            self.cycle.firing_type = self.firing_type_at(active);
        } else if active == previous {
            if self.minor_quiescence_at(active) && !self.check_consistency(active) {
                self.phase = Phase::Output;
                return;
            }
            self.cycle.firing_type = self.firing_type_at(active);
        } else if active > previous {
            if self.minor_quiescence_at(previous) && !self.check_consistency(previous) {
                self.phase = Phase::Output;
                return;
            }
            // Back at a level that was interrupted: Soar restores the firing type it had there
            // and decides again, now at the same level (its recursive call): the saved type
            // only chooses whether the level is at minor quiescence, and the wave's type comes
            // from what is pending there. The saved type stays with the goal.
            let saved = self.goals.get(active as usize - 1).and_then(|goal| goal.saved_firing_type);
            if let Some(saved) = saved {
                self.cycle.firing_type = saved;
                self.cycle.previous_active_level = active;
                if self.minor_quiescence_at(active) && !self.check_consistency(active) {
                    self.phase = Phase::Output;
                    return;
                }
            }
            self.cycle.firing_type = self.firing_type_at(active);
        } else {
            let firing = self.cycle.firing_type;
            if let Some(goal) = self.goals.get_mut(previous as usize - 1) {
                goal.saved_firing_type = Some(firing);
            }
            if !self.check_consistency(active) {
                self.phase = Phase::Output;
                return;
            }
            self.cycle.firing_type = self.firing_type_at(active);
        }
    }

    // =========================================================================================
    // One wave
    // =========================================================================================

    fn elaboration_wave(&mut self) {
        self.preference_phase();
        if self.phase == Phase::Apply && self.watching(2) {
            self.emit(TraceEvent::WaveChanges { firing: self.cycle.firing_type });
        }
        self.decide_changed_slots();
        self.do_buffered_changes();
    }

    fn preference_phase(&mut self) {
        let highest = self.cycle.active_level;
        let persistent = self.cycle.firing_type == FiringType::Persistent;
        let mut next_change_level = highest;
        let mut level = highest;
        loop {
            let change_level = next_change_level;
            // The wave's lists reuse the room of the previous wave's (see `recycle`).
            let mut newly: Vec<InstId> = std::mem::take(&mut self.buffer.newly);
            let mut assertions_existed = false;
            if self.settings.trace.waterfall {
                // With no active goal (only retractions left to do), Soar names the goal `#`.
                let goal = match level {
                    0 => "#".to_owned(),
                    _ => self.symbols.display(self.goals[level as usize - 1].id).to_string(),
                };
                self.emit(TraceEvent::InnerElaboration { level, goal });
            }
            if level > 0 {
                let pending = &mut self.goals[level as usize - 1].pending;
                let list = std::mem::take(if persistent {
                    &mut pending.o_assertions
                } else {
                    &mut pending.i_assertions
                });
                let mut kept: Vec<MatchId> = Vec::new();
                for &match_id in list.iter().rev() {
                    assertions_existed = true;
                    let production = self.matcher.match_production(match_id);
                    let kind = self.productions.info(production).map(|info| info.kind);
                    if kind == Some(RuleKind::Justification) {
                        self.pending_index.remove(&match_id.0);
                        continue;
                    }
                    let held = if level == highest {
                        None
                    } else {
                        self.held_back_by(match_id, change_level)
                    };
                    match held {
                        None => {
                            self.pending_index.remove(&match_id.0);
                            let instantiation = self.fire(match_id, persistent);
                            newly.push(instantiation);
                            self.learn_from(instantiation, &mut newly);
                        }
                        Some(held) => {
                            if self.settings.trace.waterfall {
                                let identifier = self.symbols.display(held);
                                let level = self.symbols.identifiers.level(held);
                                self.emit(TraceEvent::WaterfallHeld {
                                    identifier,
                                    level,
                                    change_level,
                                });
                            }
                            kept.push(match_id);
                        }
                    }
                }
                let pending = &mut self.goals[level as usize - 1].pending;
                let pending_list =
                    if persistent { &mut pending.o_assertions } else { &mut pending.i_assertions };
                if !kept.is_empty() {
                    kept.reverse();
                    let mut restored = kept;
                    restored.append(pending_list);
                    *pending_list = restored;
                } else {
                    recycle(pending_list, list);
                }
            }
            if assertions_existed && level > next_change_level {
                next_change_level = level;
            }
            self.assert_new_preferences(&newly);
            recycle(&mut self.buffer.newly, newly);
            self.stats.inner_elaboration_cycles += 1;
            if level == 0 || level as usize >= self.goals.len() {
                break;
            }
            let next = self.goals[level as usize..]
                .iter()
                .find(|goal| {
                    if self.phase == Phase::Apply {
                        goal.pending.has_any()
                    } else {
                        goal.pending.has_i_activity()
                    }
                })
                .map(|goal| goal.level);
            let Some(next) = next else { break };
            level = next;
            self.cycle.active_level = next;
        }
        self.cycle.active_level = highest;
        if highest > 0 && (highest as usize) <= self.goals.len() {
            let retractions =
                std::mem::take(&mut self.goals[highest as usize - 1].pending.retractions);
            self.retract_all(retractions.iter().rev().copied());
            if let Some(goal) = self.goals.get_mut(highest as usize - 1) {
                recycle(&mut goal.pending.retractions, retractions);
            }
        }
        let retractions = std::mem::take(&mut self.nil_goal_retractions);
        self.retract_all(retractions.into_iter().rev());
    }

    /// The waterfall rule: below the wave's first level, a match fires only if every object
    /// it changes (by a bound identifier) is deeper than the levels that already fired. The
    /// first object that is not, which holds the match back to a later wave; `None` when it
    /// fires.
    fn held_back_by(&self, match_id: MatchId, change_level: u32) -> Option<Symbol> {
        let production = self.matcher.match_production(match_id);
        let compiled = self.network.production(production);
        self.with_match_contents(match_id, |wmes, _, _| {
            compiled.rule.actions.iter().find_map(|action| {
                let Action::Make(make) = action else { return None };
                let RhsValue::Variable(var) = &make.id else { return None };
                let location = compiled.binding(*var)?;
                let Some(Some(matched)) = wmes.get(usize::from(location.level) - 1) else {
                    return None;
                };
                let id = matched.data.field(location.field);
                (self.symbols.identifiers.level(id) <= change_level).then_some(id)
            })
        })
    }

    /// Applies the wave's persistent rejects, which remove every preference already in
    /// preference memory for their value (first fired first, each in its rule's action
    /// order), then puts the wave's other new preferences into preference memory (the last
    /// fired first), as Soar 9.6.3 does (its rejects go first): a reject does not take away a
    /// preference made in its own wave.
    fn assert_new_preferences(&mut self, newly: &[InstId]) {
        let mut rejects: SmallVec<[PrefId; 4]> = SmallVec::new();
        for &instantiation in newly {
            let Some(inst) = self.instantiations.get(instantiation.0) else { continue };
            for &preference in &inst.preferences {
                let record = self.pref(preference);
                if record.o_supported && record.kind == PreferenceKind::Reject {
                    rejects.push(preference);
                }
            }
        }
        if !rejects.is_empty() {
            self.apply_persistent_rejects(&rejects);
        }
        for &instantiation in newly.iter().rev() {
            let Some(inst) = self.instantiations.get(instantiation.0) else { continue };
            let preferences: SmallVec<[PrefId; 4]> = SmallVec::from_slice(&inst.preferences);
            for &preference in preferences.iter().rev() {
                let record = self.pref(preference);
                if !(record.o_supported && record.kind == PreferenceKind::Reject) {
                    self.add_preference(preference);
                }
            }
        }
    }

    /// Removes, for each persistent reject in `rejects`, every preference in its slot for its
    /// value.
    fn apply_persistent_rejects(&mut self, rejects: &[PrefId]) {
        // Each reject removes its slot's preferences for its value, of every kind; a value
        // rejected twice goes with the first reject. A slot is read once for all the rejects on
        // it, not once per reject (a wave that rejects many values of one wide slot was
        // quadratic), and the removals keep the order one scan per reject would give: by
        // reject, then in the slot's order.
        let mut targets: SmallVec<[(SlotId, Symbol, usize); 4]> = rejects
            .iter()
            .enumerate()
            .filter_map(|(order, &reject)| {
                let record = self.pref(reject);
                Some((self.find_slot(record.id, record.attr)?, record.value, order))
            })
            .collect();
        targets.sort_unstable();
        let mut victims: SmallVec<[(usize, PrefId); 4]> = SmallVec::new();
        for (index, &(slot, ..)) in targets.iter().enumerate() {
            if index > 0 && targets[index - 1].0 == slot {
                continue;
            }
            for &preference in self.slot_ref(slot).preferences.iter().flatten() {
                let value = self.pref(preference).value;
                let first = targets.partition_point(|&(s, v, _)| (s, v) < (slot, value));
                if let Some(&(s, v, order)) = targets.get(first)
                    && (s, v) == (slot, value)
                {
                    victims.push((order, preference));
                }
            }
        }
        // Stable, so one reject's victims stay in the slot's order.
        victims.sort_by_key(|&(order, _)| order);
        self.remove_together(|agent| {
            for (_, victim) in victims {
                agent.remove_preference(victim);
            }
        });
    }

    // =========================================================================================
    // Filing the matcher's news
    // =========================================================================================

    /// Sorts a new match onto its goal's list, as an elaboration or a persistent match.
    pub(crate) fn file_new_match(&mut self, match_id: MatchId) {
        let (persistent, level) = self.classify(match_id);
        if self.settings.trace.assertions {
            self.trace_match_asserted(match_id, persistent);
        }
        let Some(goal) = self.goals.get_mut(level as usize - 1) else { return };
        if persistent {
            goal.pending.o_assertions.push(match_id);
        } else {
            goal.pending.i_assertions.push(match_id);
        }
        self.pending_index.insert(match_id.0, (level, persistent));
    }

    pub(crate) fn drop_pending(&mut self, match_id: MatchId) {
        let Some((level, persistent)) = self.pending_index.remove(&match_id.0) else { return };
        let Some(goal) = self.goals.get_mut(level as usize - 1) else { return };
        let list = if persistent {
            &mut goal.pending.o_assertions
        } else {
            &mut goal.pending.i_assertions
        };
        if let Some(position) = list.iter().rposition(|&m| m == match_id) {
            list.remove(position);
        }
    }

    pub(crate) fn file_retraction(&mut self, instantiation: InstId) {
        let Some(inst) = self.instantiations.get(instantiation.0) else { return };
        let (goal, level) = (inst.match_goal, inst.match_level);
        match self.goals.get_mut(level as usize - 1) {
            Some(record) if record.id == goal => record.pending.retractions.push(instantiation),
            _ => self.nil_goal_retractions.push(instantiation),
        }
    }

    /// Soar 9.6's support rule, decided when a match appears: declared support wins; an
    /// operator proposal is an elaboration; a match that tests the selected operator of its
    /// deepest state and changes something other than that operator is persistent; a rule
    /// that does both is an elaboration (with a warning); everything else is an elaboration.
    fn classify(&mut self, match_id: MatchId) -> (bool, u32) {
        let (persistent, level, mixed) = self.with_match_contents(match_id, |wmes, goal, level| {
            self.support_of(match_id, wmes, goal, level)
        });
        if let Some(name) = mixed {
            self.emit(TraceEvent::MixedSupport { rule: name.to_string() });
        }
        (persistent, level)
    }

    /// `classify` on the match's contents: whether it is persistent, its level, and the
    /// rule's name when it mixes operator elaborations with applications.
    fn support_of(
        &self,
        match_id: MatchId,
        wmes: &[Option<super::state::MatchedWme>],
        goal: Symbol,
        level: u32,
    ) -> (bool, u32, Option<String>) {
        let production = self.matcher.match_production(match_id);
        let compiled = self.network.production(production);
        let rule = &compiled.rule;
        match rule.declared_support {
            DeclaredSupport::OSupport => return (true, level, None),
            DeclaredSupport::ISupport => return (false, level, None),
            DeclaredSupport::None => {}
        }
        let operator = self.operator;
        let target_of = |value: &RhsValue| -> Option<Symbol> {
            match value {
                RhsValue::Variable(var) => compiled.binding(*var).and_then(|location| {
                    wmes.get(usize::from(location.level) - 1)
                        .copied()
                        .flatten()
                        .map(|matched| matched.data.field(location.field))
                }),
                RhsValue::Constant(symbol) => Some(*symbol),
                RhsValue::Call(_) => None,
            }
        };
        let proposes = rule.actions.iter().any(|action| match action {
            Action::Make(make) => {
                make.preference == PreferenceKind::Acceptable
                    && Self::constant_of(&make.attr) == Some(operator)
                    && target_of(&make.id).is_some_and(|id| self.symbols.identifiers.is_goal(id))
            }
            Action::Call(_) => false,
        });
        if proposes {
            return (false, level, None);
        }
        let selected = wmes.iter().flatten().find_map(|matched| {
            let data = matched.data;
            (data.id == goal && data.attr == operator && !data.acceptable).then_some(data.value)
        });
        let Some(selected) = selected else { return (false, level, None) };
        let mut applies = false;
        let mut elaborates = false;
        for action in &rule.actions {
            if let Action::Make(make) = action {
                if target_of(&make.id) == Some(selected) {
                    elaborates = true;
                } else {
                    applies = true;
                }
            }
        }
        if applies && elaborates {
            return (false, level, Some(rule.name.to_string()));
        }
        (applies, level, None)
    }

    fn constant_of(value: &RhsValue) -> Option<Symbol> {
        match value {
            RhsValue::Constant(symbol) => Some(*symbol),
            _ => None,
        }
    }
}

/// Gives a list that has been worked through back to where it came from, emptied but with its
/// room, unless new entries arrived there meanwhile (they are kept as they are).
fn recycle<T>(home: &mut Vec<T>, mut list: Vec<T>) {
    if home.is_empty() {
        list.clear();
        *home = list;
    }
}

//! The agent's side of semantic and episodic memory: commands read off each state's `^smem`
//! and `^epmem` links, results put back into working memory, episodes recorded from the top
//! state, and the API the command line uses.
//!
//! Everything happens in the output phase, after the environment has seen the output link,
//! as in Soar (episodic memory's part at the end of the decision phase instead with `epmem
//! --set phase selection`): episodic memory records an episode (when its trigger says so) and
//! updates every
//! state's `^present-id`, then answers the `^epmem.command`s of all states from the bottom up;
//! semantic memory then handles each state's `^store` commands and its retrievals. A command is
//! handled when it changed (a WME under it is newer than the newest seen, or their number
//! changed): the state's old results go first, then the new command runs. The results are in
//! working memory for the next decision. Both databases commit at the end of the phase, so
//! nothing recorded in a decision waits longer than that decision to be durable. A database
//! that fails instead undoes the decision's writes to it whole and stops the run
//! ([`StoreFailure`]); the failure is a value for the embedder to report, never a trace line.

use std::collections::VecDeque;

use rustc_hash::{FxHashMap, FxHashSet};
use tern_compiler::symbols::{Constant, ConstantTable, Symbol};
use tern_grammar::ast;

use super::Agent;
use super::state::{ARCHITECTURAL, InstId, Instantiation, MatchedWme, WmeOrigin};
use crate::memory::epmem::{
    Bounds, Cue, CueLiteral, CueTarget, EpisodeContents, EpisodeWme, EpisodicMemory, Force,
    Trigger, WalkGroup, WmValue,
};
use crate::memory::smem::{CueElement, CueValue, MathTest, Query, SemanticMemory, SmemValue};
use crate::memory::store::{MemoryKind, StoreError, same_file};
use crate::symbols::letter_for_name;
use crate::trace::{EpmemMatchTrace, TraceEvent};
use crate::wm::WmeId;

/// What a state's memories remember between decisions.
#[derive(Debug, Clone, Default)]
struct StateRecord {
    /// (newest time tag, number of WMEs) of the command as last handled, per pass.
    smem_store_seen: (u64, usize),
    smem_retrieval_seen: (u64, usize),
    epmem_seen: (u64, usize),
    /// Result WMEs with their time tags (a WME id can be reused once its WME is gone).
    smem_results: Vec<(WmeId, u64)>,
    epmem_results: Vec<(WmeId, u64)>,
    /// The episode last put into working memory, for `^next` and `^previous`.
    epmem_last_memory: Option<u64>,
    /// In a substate, the architectural instantiations that support the current results:
    /// their conditions are the command's WMEs, so chunking traces a result through them.
    smem_support: Option<InstId>,
    epmem_support: Option<InstId>,
}

/// The symbols the memories use, interned once.
#[derive(Debug, Clone, Copy)]
struct Names {
    retrieve: Symbol,
    query: Symbol,
    neg_query: Symbol,
    math_query: Symbol,
    prohibit: Symbol,
    store: Symbol,
    depth: Symbol,
    success: Symbol,
    failure: Symbol,
    bad_cmd: Symbol,
    retrieved: Symbol,
    next: Symbol,
    previous: Symbol,
    before: Symbol,
    after: Symbol,
    status: Symbol,
    memory_id: Symbol,
    present_id: Symbol,
    cue_size: Symbol,
    match_cardinality: Symbol,
    match_score: Symbol,
    normalized_match_score: Symbol,
    graph_match: Symbol,
    mapping: Symbol,
    node: Symbol,
    cue: Symbol,
    no_memory: Symbol,
    operator_star: Symbol,
    io: Symbol,
    input_link: Symbol,
    output_link: Symbol,
    reward_link: Symbol,
    epmem: Symbol,
    smem: Symbol,
    less: Symbol,
    greater: Symbol,
    less_or_equal: Symbol,
    greater_or_equal: Symbol,
    max: Symbol,
    min: Symbol,
}

impl Names {
    fn new(constants: &mut ConstantTable) -> Names {
        let mut s = |text: &str| constants.symbol(text);
        Names {
            retrieve: s("retrieve"),
            query: s("query"),
            neg_query: s("neg-query"),
            math_query: s("math-query"),
            prohibit: s("prohibit"),
            store: s("store"),
            depth: s("depth"),
            success: s("success"),
            failure: s("failure"),
            bad_cmd: s("bad-cmd"),
            retrieved: s("retrieved"),
            next: s("next"),
            previous: s("previous"),
            before: s("before"),
            after: s("after"),
            status: s("status"),
            memory_id: s("memory-id"),
            present_id: s("present-id"),
            cue_size: s("cue-size"),
            match_cardinality: s("match-cardinality"),
            match_score: s("match-score"),
            normalized_match_score: s("normalized-match-score"),
            graph_match: s("graph-match"),
            mapping: s("mapping"),
            node: s("node"),
            cue: s("cue"),
            no_memory: s("no-memory"),
            operator_star: s("operator*"),
            io: s("io"),
            input_link: s("input-link"),
            output_link: s("output-link"),
            reward_link: s("reward-link"),
            epmem: s("epmem"),
            smem: s("smem"),
            less: s("less"),
            greater: s("greater"),
            less_or_equal: s("less-or-equal"),
            greater_or_equal: s("greater-or-equal"),
            max: s("max"),
            min: s("min"),
        }
    }
}

/// Semantic and episodic memory, and what the agent keeps for them.
#[derive(Debug, Default)]
pub struct LongTermMemories {
    pub smem: SemanticMemory,
    pub epmem: EpisodicMemory,
    states: FxHashMap<Symbol, StateRecord>,
    names: Option<Names>,
    /// Reused by each episode's walk.
    episode_buffer: Vec<EpisodeWme>,
    /// What the last episode's walk found, and which identifiers changed since.
    walk: EpisodeWalkCache,
    /// While a substate's command is answered, the instantiation its results hang from.
    support: Option<InstId>,
    /// Store failures of this run not yet taken by the embedder ([`Agent::take_store_failures`]).
    failures: Vec<StoreFailure>,
}

/// What each identifier held in the last episode's walk, so that the next walk takes the WMEs
/// of an identifier that did not change from here (in the order it found them) instead of
/// ordering them anew, and tells episodic memory they did not change.
///
/// Working memory marks the identifiers whose WMEs it adds or removes ([`Agent::add_wme`],
/// [`Agent::remove_wme`] call [`LongTermMemories::note_wm_change`]). An identifier's place in
/// the walk's order depends only on its WMEs and its slots (which are compared), and on the
/// operator selected, which is a WME of its own; so an identifier that is not marked, whose
/// slots are as they were and that the last walk reached, has the WMEs it had then.
#[derive(Debug, Default)]
struct EpisodeWalkCache {
    /// By identifier index: whether the identifier's WMEs changed since the last walk.
    changed: Vec<bool>,
    /// The indexes marked in `changed`.
    marked: Vec<u32>,
    /// Each identifier's WMEs in the walk that found them, its slots then, and that walk.
    found: FxHashMap<Symbol, FoundWmes>,
    /// The walks made so far.
    walks: u64,
    /// The episode the next walk records, if the last one was recorded (else nothing found
    /// is used).
    valid_for: Option<u64>,
    /// The exclusions the walks were made with.
    exclusions: Vec<Symbol>,
    /// Reused by each walk.
    groups: Vec<WalkGroup>,
    /// Whether changes are being marked: from the first walk until episodic memory is found
    /// disabled, when the marks and what the walks found are dropped. So an agent without
    /// episodic memory pays nothing for them, and one that turns it off and on again does not
    /// reuse a walk from before.
    tracking: bool,
}

/// The WMEs a walk found under one identifier.
#[derive(Debug, Default)]
struct FoundWmes {
    wmes: Vec<EpisodeWme>,
    slots: smallvec::SmallVec<[super::state::SlotId; 4]>,
    walk: u64,
}

/// A memory's database failed during a decision: a write or the commit. The decision's writes
/// to that database were undone (SQLite keeps a decision whole or drops it), but the agent's
/// memory still holds them, so the run stops ([`crate::StopReason::MemoryStore`]) and the
/// database refuses writes until the memory is opened anew (`smem --init`, `epmem --init`),
/// which reloads what was committed.
#[derive(Debug, Clone, PartialEq)]
pub struct StoreFailure {
    pub error: StoreError,
    /// The decision cycle whose memory phase failed (or was refused, with `earlier`).
    pub decision: u64,
    /// How many decisions' writes the database undid: this one's, and those of earlier
    /// decisions when SQLite rolled back a transaction that gathered them (an in-memory or
    /// lazy database commits several at once).
    pub undone: u32,
    /// The database had failed in an earlier run and was not reopened since, so this
    /// decision's memory phase did not run at all.
    pub earlier: bool,
}

impl std::fmt::Display for StoreFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let memory = self.error.memory();
        let command = match memory {
            MemoryKind::Semantic => "smem --init",
            MemoryKind::Episodic => "epmem --init",
        };
        if self.earlier {
            return write!(
                f,
                "decision {}: {} (it failed earlier and was not reopened); the agent's {} \
                 holds changes the database does not; `{command}` reloads the database; \
                 the run stops",
                self.decision,
                self.error,
                memory.name()
            );
        }
        let undone = match self.undone {
            0 | 1 => "the decision's changes to it were undone".to_owned(),
            n => format!("the changes to it of this decision and the {} before were undone", n - 1),
        };
        write!(
            f,
            "decision {}: {}; {undone} in the database but the agent's {} still holds them; \
             `{command}` reloads the database; the run stops",
            self.decision,
            self.error,
            memory.name()
        )
    }
}

impl LongTermMemories {
    /// Calls `visit` with every symbol the memories hold (for the symbol collector): episodic
    /// memory's elements. Semantic memory keeps its contents in its database as text, and
    /// interns (pinned) what a retrieval reads. The records of states are not among them: a
    /// state is kept by the goal stack, and a record of a state that is gone is dropped when
    /// its identifier is freed.
    pub(crate) fn mark_symbols(&self, visit: &mut dyn FnMut(Symbol)) {
        self.epmem.visit_symbols(visit);
    }

    /// Notes that working memory added or removed a WME of `id`, for the next episode's walk.
    #[inline]
    pub(crate) fn note_wm_change(&mut self, id: Symbol) {
        let walk = &mut self.walk;
        if !walk.tracking {
            return;
        }
        let Some(index) = id.identifier_index() else { return };
        let at = index as usize;
        if walk.changed.len() <= at {
            walk.changed.resize(at + 1, false);
        }
        if !std::mem::replace(&mut walk.changed[at], true) {
            walk.marked.push(index);
        }
    }

    /// Forgets freed identifiers.
    pub(crate) fn forget_identifiers(&mut self, freed: &[Symbol]) {
        for id in freed {
            self.states.remove(id);
            self.walk.found.remove(id);
        }
        self.epmem.forget_identifiers(freed);
    }
}

/// Mutable access to the memories and the constants their symbols live in, for the command.
#[derive(Debug)]
pub struct MemoriesMut<'a> {
    pub smem: &'a mut SemanticMemory,
    pub epmem: &'a mut EpisodicMemory,
    pub constants: &'a mut ConstantTable,
}

/// A smem command read off a command link.
enum SmemCommand {
    Bad,
    Retrieve {
        id: Symbol,
        depth: u32,
    },
    Query {
        query: Symbol,
        neg: Option<Symbol>,
        math: Option<Symbol>,
        prohibit: Vec<Symbol>,
        depth: u32,
    },
    ProhibitOnly,
}

/// An epmem command read off a command link.
enum EpmemCommand {
    Bad,
    Retrieve(u64),
    Next(Symbol),
    Previous(Symbol),
    Query { query: Symbol, neg: Option<Symbol>, bounds: Bounds },
}

impl Agent {
    // =========================================================================================
    // The command line's view
    // =========================================================================================

    pub fn smem(&self) -> &SemanticMemory {
        &self.long_term.smem
    }

    pub fn epmem(&self) -> &EpisodicMemory {
        &self.long_term.epmem
    }

    /// The memories with the constant table, for commands that change them.
    pub fn memories_mut(&mut self) -> MemoriesMut<'_> {
        MemoriesMut {
            smem: &mut self.long_term.smem,
            epmem: &mut self.long_term.epmem,
            constants: &mut self.symbols.constants,
        }
    }

    /// The store failures since they were last taken, each reported once. A run that stops
    /// with [`crate::StopReason::MemoryStore`] has at least one.
    pub fn take_store_failures(&mut self) -> Vec<StoreFailure> {
        std::mem::take(&mut self.long_term.failures)
    }

    /// Records a failure of a memory's database in this decision (the first of each memory
    /// only) and stops the run at the end of the phase.
    fn store_failed(&mut self, error: StoreError, earlier: bool) {
        let memory = error.memory();
        let undone = match memory {
            MemoryKind::Semantic => self.long_term.smem.store_failure(),
            MemoryKind::Episodic => self.long_term.epmem.store_failure(),
        }
        .map_or(0, |(_, undone)| undone);
        let decision = self.cycle.d_cycle_count;
        let failures = &mut self.long_term.failures;
        if !failures.iter().any(|f| f.decision == decision && f.error.memory() == memory) {
            failures.push(StoreFailure { error, decision, undone, earlier });
        }
        self.stop_requested = true;
        self.cycle.stop_reason = Some(super::StopReason::MemoryStore);
    }

    /// Opens semantic memory's database if it is not open.
    pub fn smem_connect(&mut self) -> Result<(), StoreError> {
        let long_term = &mut self.long_term;
        if !long_term.smem.is_connected()
            && let Some(other) = long_term.epmem.location()
            && same_file(other, &long_term.smem.wanted_location())
        {
            return Err(shared_file_error(&long_term.smem.wanted_location()));
        }
        long_term.smem.connect()
    }

    /// Opens episodic memory's database if it is not open.
    pub fn epmem_connect(&mut self) -> Result<(), StoreError> {
        let long_term = &mut self.long_term;
        if !long_term.epmem.is_connected()
            && let Some(other) = long_term.smem.location()
            && same_file(other, &long_term.epmem.wanted_location())
        {
            return Err(shared_file_error(&long_term.epmem.wanted_location()));
        }
        long_term.epmem.connect()
    }

    /// `smem --add {...}`.
    pub fn smem_add(&mut self, add: &ast::SmemAdd) -> Result<(), String> {
        self.smem_connect().map_err(|error| error.to_string())?;
        let long_term = &mut self.long_term;
        long_term.smem.add(add, &mut self.symbols.constants)
    }

    /// Drops what the memories know of working memory, as `init-soar` does: identifiers are
    /// made anew, so no identifier is a node of episodic memory any more, and no command has
    /// been seen. The memories themselves stay.
    pub(crate) fn long_term_reinit(&mut self) {
        self.long_term.states.clear();
        self.long_term.walk.found.clear();
        self.long_term.walk.valid_for = None;
        self.long_term.epmem.last_output_timetag = 0;
        if let Err(error) = self.long_term.epmem.forget_bindings() {
            self.emit(TraceEvent::Error { rule: None, message: error.to_string() });
        }
    }

    // =========================================================================================
    // The output phase
    // =========================================================================================

    fn names(&mut self) -> Names {
        match self.long_term.names {
            Some(names) => names,
            None => {
                let names = Names::new(&mut self.symbols.constants);
                self.long_term.names = Some(names);
                names
            }
        }
    }

    /// Runs the memories for this decision at the end of the output phase: semantic memory,
    /// and episodic memory unless it works in the selection phase (`epmem --set phase
    /// selection`).
    pub(crate) fn process_long_term_memories(&mut self) {
        let epmem_here = !self.long_term.epmem.settings.in_selection_phase;
        self.run_long_term_memories(epmem_here, true);
    }

    /// Runs episodic memory at the end of the decision phase, after the operator is selected,
    /// when it works in the selection phase, as Soar's `epmem --set phase selection` does.
    pub(crate) fn process_episodic_memory_in_selection(&mut self) {
        if self.long_term.epmem.settings.in_selection_phase {
            self.run_long_term_memories(true, false);
        }
    }

    /// Records an episode and answers every state's epmem commands (with `epmem`), handles
    /// every state's smem commands and the `link-stm-to-ltm` requests (with `smem`), and
    /// commits what ran.
    fn run_long_term_memories(&mut self, epmem: bool, smem: bool) {
        let smem_on = smem && self.long_term.smem.settings.learning;
        let epmem_on = epmem && self.long_term.epmem.settings.learning;
        if epmem && !epmem_on && self.long_term.walk.tracking {
            let walk = &mut self.long_term.walk;
            walk.tracking = false;
            for index in walk.marked.drain(..) {
                walk.changed[index as usize] = false;
            }
            walk.found.clear();
            walk.valid_for = None;
        }
        if !smem_on && !epmem_on && (!smem || self.effects.lti_links.is_empty()) {
            return;
        }
        // A database that failed in an earlier run refuses to go on: the agent's memory and the
        // database differ until it is reopened.
        let latched: Vec<StoreError> = [
            self.long_term.epmem.store_failure().filter(|_| epmem_on),
            self.long_term.smem.store_failure().filter(|_| smem_on),
        ]
        .into_iter()
        .flatten()
        .map(|(error, _)| error.clone())
        .collect();
        if !latched.is_empty() {
            for error in latched {
                self.store_failed(error, true);
            }
            return;
        }
        let names = self.names();
        let live: FxHashSet<Symbol> = self.goals.iter().map(|goal| goal.id).collect();
        let mut released = Vec::new();
        self.long_term.states.retain(|state, record| {
            let keep = live.contains(state);
            if !keep {
                released.extend(record.smem_support.take());
                released.extend(record.epmem_support.take());
            }
            keep
        });
        for support in released {
            self.release_memory_support(support);
        }
        let mut changed = false;
        if epmem_on {
            changed |= self.epmem_phase(names);
        }
        if smem_on {
            changed |= self.smem_phase(names);
        }
        if smem {
            changed |= self.apply_lti_links();
        }
        let commits = [
            epmem.then(|| self.long_term.epmem.commit()),
            smem.then(|| self.long_term.smem.commit()),
        ];
        for result in commits.into_iter().flatten() {
            if let Err(error) = result {
                self.store_failed(error, false);
            }
        }
        if changed {
            self.do_buffered_changes();
        }
    }

    /// `link-stm-to-ltm` requests of this decision's firings.
    fn apply_lti_links(&mut self) -> bool {
        let requests = std::mem::take(&mut self.effects.lti_links);
        for (id, lti) in requests {
            if self.long_term.smem.contains(lti) {
                if let Some(data) = self.symbols.identifiers.get_mut(id) {
                    data.lti = Some(lti);
                }
            } else {
                let name = self.symbols.display(id);
                self.emit(TraceEvent::Error {
                    rule: None,
                    message: format!(
                        "Error: cannot link {name} to @{lti}: no such long-term identifier"
                    ),
                });
            }
        }
        false
    }

    // -----------------------------------------------------------------------------------------
    // Result WMEs
    // -----------------------------------------------------------------------------------------

    fn add_memory_result(
        &mut self,
        state: Symbol,
        smem: bool,
        id: Symbol,
        attr: Symbol,
        value: Symbol,
    ) {
        let wme = self.add_wme(id, attr, value, false, self.memory_result_origin());
        let timetag = self.memory.wme(wme).timetag;
        let record = self.long_term.states.entry(state).or_default();
        if smem {
            record.smem_results.push((wme, timetag));
        } else {
            record.epmem_results.push((wme, timetag));
        }
    }

    /// A WME under a result (not tracked: it goes with the result WME that reaches it).
    fn add_memory_structure(&mut self, id: Symbol, attr: Symbol, value: Symbol) {
        self.add_wme(id, attr, value, false, self.memory_result_origin());
    }

    fn memory_result_origin(&self) -> WmeOrigin {
        self.long_term.support.map_or(WmeOrigin::Architecture, WmeOrigin::Retrieval)
    }

    /// In a substate, makes the architectural instantiation that supports the results of
    /// answering `cue` (the command's WMEs), and has the results made from now on hang from
    /// it (Soar's architectural instantiation for a memory's results). Nothing at the top
    /// state, where nothing is learned.
    fn begin_memory_results(&mut self, state: Symbol, level: u32, smem: bool, cue: &[WmeId]) {
        self.long_term.support = None;
        if level < 2 {
            return;
        }
        let wmes: Vec<Option<MatchedWme>> =
            cue.iter().map(|&wme| Some(MatchedWme { wme, data: *self.memory.wme(wme) })).collect();
        let traces = self.compute_traces(&wmes, level);
        self.instantiation_serial += 1;
        let instantiation = InstId(self.instantiations.insert(Instantiation {
            production: ARCHITECTURAL,
            rule: if smem { "smem" } else { "epmem" }.into(),
            match_id: None,
            match_goal: state,
            match_level: level,
            wmes,
            bindings: Vec::new(),
            preferences: smallvec::SmallVec::new(),
            // Held while its results last (released by `clear_memory_results`).
            live_preferences: 1,
            o_supported: false,
            learned: false,
            backtrace_mark: 0,
            serial: self.instantiation_serial,
            traces,
            references: 0,
            inherited: Default::default(),
        }));
        let record = self.long_term.states.entry(state).or_default();
        let held = if smem { &mut record.smem_support } else { &mut record.epmem_support };
        let previous = held.replace(instantiation);
        self.long_term.support = Some(instantiation);
        if let Some(previous) = previous {
            self.release_memory_support(previous);
        }
    }

    /// The results are made: what follows is not theirs.
    fn end_memory_results(&mut self) {
        self.long_term.support = None;
    }

    fn release_memory_support(&mut self, instantiation: InstId) {
        if let Some(inst) = self.instantiations.get_mut(instantiation.0) {
            inst.live_preferences = inst.live_preferences.saturating_sub(1);
            self.free_if_unused(instantiation);
        }
    }

    fn clear_memory_results(&mut self, state: Symbol, smem: bool) -> bool {
        let Some(record) = self.long_term.states.get_mut(&state) else { return false };
        let support = if smem { record.smem_support.take() } else { record.epmem_support.take() };
        let list =
            std::mem::take(if smem { &mut record.smem_results } else { &mut record.epmem_results });
        if let Some(support) = support {
            self.release_memory_support(support);
        }
        let any = !list.is_empty();
        for (wme, timetag) in list {
            if self.memory.get(wme).is_some_and(|data| data.timetag == timetag)
                && !self.is_being_removed(wme)
            {
                self.remove_wme(wme);
            }
        }
        any
    }

    /// The WMEs of an identifier that are live and not on their way out, newest first.
    fn live_wmes(&self, id: Symbol) -> Vec<WmeId> {
        self.memory.of_id(id).filter(|&wme| !self.is_being_removed(wme)).collect()
    }

    /// (newest time tag, count) of a command's WMEs (as [`Agent::command_wmes`] finds them):
    /// what tells a new command from one already answered.
    fn command_signature(&self, wmes: &[WmeId]) -> (u64, usize) {
        let newest = wmes.iter().map(|&wme| self.memory.wme(wme).timetag).max().unwrap_or(0);
        (newest, wmes.len())
    }

    /// The WMEs under a command: its own WMEs (those `include` keeps), then, breadth first,
    /// what hangs from the values `descend` names.
    fn command_wmes(
        &self,
        command: Symbol,
        include: impl Fn(Symbol) -> bool,
        descend: impl Fn(Symbol) -> bool,
    ) -> Vec<WmeId> {
        let mut wmes = Vec::new();
        let mut visited: FxHashSet<Symbol> = FxHashSet::default();
        visited.insert(command);
        let mut queue: VecDeque<(Symbol, bool)> = VecDeque::from([(command, true)]);
        while let Some((id, top)) = queue.pop_front() {
            for wme in self.live_wmes(id) {
                let data = *self.memory.wme(wme);
                if top && !include(data.attr) {
                    continue;
                }
                wmes.push(wme);
                if data.value.is_identifier()
                    && (!top || descend(data.attr))
                    && visited.insert(data.value)
                {
                    queue.push_back((data.value, false));
                }
            }
        }
        wmes
    }

    // -----------------------------------------------------------------------------------------
    // Episodic memory
    // -----------------------------------------------------------------------------------------

    fn epmem_phase(&mut self, names: Names) -> bool {
        if let Err(error) = self.epmem_connect() {
            self.store_failed(error, false);
            return false;
        }
        let mut changed = false;
        if self.epmem_should_record() {
            match self.record_episode(names) {
                // The states' new `^present-id`s stay buffered until working memory next
                // changes (the next input phase, or this phase if a command is answered), as
                // Soar 9.6.3's do.
                Ok(episode) => {
                    if self.settings.trace.epmem {
                        self.emit(TraceEvent::EpmemRecorded { episode });
                    }
                }
                Err(error) => {
                    self.store_failed(error, false);
                    return changed;
                }
            }
        }
        let states: Vec<(Symbol, Symbol, Symbol, u32)> = self
            .goals
            .iter()
            .rev()
            .map(|goal| (goal.id, goal.links.epmem_command, goal.links.epmem_result, goal.level))
            .collect();
        for (state, command, result, level) in states {
            let seen = self.long_term.states.get(&state).map_or((0, 0), |r| r.epmem_seen);
            if seen.1 == 0 && self.memory.of_id(command).next().is_none() {
                continue;
            }
            let cue = self.command_wmes(command, |_| true, |_| true);
            let signature = self.command_signature(&cue);
            let record = self.long_term.states.entry(state).or_default();
            if signature.0 <= record.epmem_seen.0 && signature.1 == record.epmem_seen.1 {
                continue;
            }
            record.epmem_seen = signature;
            changed |= self.clear_memory_results(state, false);
            if signature.1 > 0 {
                self.begin_memory_results(state, level, false, &cue);
                self.epmem_command(names, state, command, result, level);
                self.end_memory_results();
                changed = true;
            }
        }
        changed
    }

    fn epmem_should_record(&mut self) -> bool {
        let epmem = &mut self.long_term.epmem;
        match std::mem::replace(&mut epmem.settings.force, Force::Off) {
            Force::Remember => return true,
            Force::Ignore => return false,
            Force::Off => {}
        }
        match epmem.settings.trigger {
            Trigger::Dc => true,
            Trigger::None => false,
            Trigger::Output => {
                let Some(io) = self.io else { return false };
                let mut newest = 0;
                let mut visited: FxHashSet<Symbol> = FxHashSet::default();
                let mut stack = vec![io.output_link];
                while let Some(id) = stack.pop() {
                    if !visited.insert(id) {
                        continue;
                    }
                    for wme in self.memory.of_id(id) {
                        let data = self.memory.wme(wme);
                        newest = newest.max(data.timetag);
                        if data.value.is_identifier() {
                            stack.push(data.value);
                        }
                    }
                }
                let epmem = &mut self.long_term.epmem;
                if newest > epmem.last_output_timetag {
                    epmem.last_output_timetag = newest;
                    true
                } else {
                    false
                }
            }
        }
    }

    /// The WMEs of an identifier in the order Soar's episodic memory walks them: input WMEs
    /// (and the io links) newest first, the architecture's own WMEs, then the slots newest
    /// first (each slot's WMEs newest first, an operator slot's selected operator first and its
    /// acceptable preferences after), then the memory and reward links.
    fn episode_order(
        &self,
        id: Symbol,
        names: &Names,
        keyed: &mut Vec<((u8, usize, usize), WmeId)>,
        out: &mut Vec<WmeId>,
    ) {
        out.clear();
        keyed.clear();
        let slots = self.slots_of_id.get(&id);
        let selected = self
            .goals
            .iter()
            .find(|goal| goal.id == id)
            .and_then(|goal| goal.selected.map(|(_, wme)| (goal.operator_slot, wme)));
        let io = self.io;
        for (position, wme) in self.memory.of_id(id).enumerate() {
            if self.is_being_removed(wme) {
                continue;
            }
            let data = self.memory.wme(wme);
            let origin = self.wme_info.get(wme.index()).copied().flatten().map(|info| info.origin);
            let io_link = io.is_some_and(|io| {
                (data.attr == names.io && data.value == io.io)
                    || (id == io.io
                        && (data.attr == names.input_link || data.attr == names.output_link))
            });
            let slot_rank = |slot| -> usize {
                slots.map_or(usize::MAX, |list| {
                    list.iter().rev().position(|&s| s == slot).unwrap_or(usize::MAX)
                })
            };
            let key = match origin {
                Some(WmeOrigin::Input) => (0, 0, position),
                _ if io_link => (0, 0, position),
                Some(WmeOrigin::Slot(slot, _)) => {
                    let within = self
                        .slots
                        .get(slot.0)
                        .and_then(|s| s.wmes.iter().rev().position(|&(w, _)| w == wme))
                        .unwrap_or(position);
                    (2, slot_rank(slot), 1 + within)
                }
                Some(WmeOrigin::Acceptable(slot)) => {
                    let within = self
                        .slots
                        .get(slot.0)
                        .and_then(|s| s.acceptable_wmes.iter().rev().position(|&(_, w)| w == wme))
                        .unwrap_or(position);
                    (2, slot_rank(slot), 1_000_000 + within)
                }
                _ if selected.is_some_and(|(_, w)| w == wme) => {
                    let slot = selected.map(|(slot, _)| slot).expect("checked above");
                    (2, slot_rank(slot), 0)
                }
                _ if data.attr == names.reward_link
                    || data.attr == names.epmem
                    || data.attr == names.smem =>
                {
                    (3, 0, position)
                }
                _ => (1, 0, position),
            };
            keyed.push((key, wme));
        }
        keyed.sort_by_key(|&(key, _)| key);
        out.extend(keyed.iter().map(|&(_, wme)| wme));
    }

    fn record_episode(&mut self, names: Names) -> Result<u64, StoreError> {
        let root = self.goals[0].id;
        let exclusions: Vec<Symbol> = self
            .long_term
            .epmem
            .settings
            .exclusions
            .iter()
            .filter_map(|text| self.symbols.constants.find_symbol(text))
            .collect();
        let mut wmes = std::mem::take(&mut self.long_term.episode_buffer);
        wmes.clear();
        let mut walk = std::mem::take(&mut self.long_term.walk);
        // What the last walk found is used only if that walk's episode was the last one
        // recorded, with the same exclusions.
        let time = self.long_term.epmem.time();
        if walk.valid_for != Some(time) || walk.exclusions != exclusions {
            walk.found.clear();
            walk.exclusions.clone_from(&exclusions);
        }
        walk.walks += 1;
        walk.tracking = true;
        let this_walk = walk.walks;
        let mut groups = std::mem::take(&mut walk.groups);
        groups.clear();
        let mut visited: FxHashSet<Symbol> = FxHashSet::default();
        visited.insert(root);
        let mut queue = VecDeque::from([root]);
        let mut children = Vec::new();
        let mut keyed = Vec::new();
        while let Some(id) = queue.pop_front() {
            let start = wmes.len();
            let changed = id
                .identifier_index()
                .is_none_or(|index| walk.changed.get(index as usize).copied().unwrap_or(false));
            let slots = self.slots_of_id.get(&id).map_or(&[][..], |list| list.as_slice());
            let found = walk.found.get_mut(&id).filter(|found| {
                !changed && found.walk + 1 == this_walk && found.slots[..] == *slots
            });
            let unchanged = found.is_some();
            if let Some(found) = found {
                found.walk = this_walk;
                for &wme in &found.wmes {
                    let value = match wme.value {
                        WmValue::Identifier { id: value, .. } => {
                            if visited.insert(value) {
                                queue.push_back(value);
                            }
                            WmValue::Identifier {
                                id: value,
                                lti: self.symbols.identifiers.lti(value),
                            }
                        }
                        constant => constant,
                    };
                    wmes.push(EpisodeWme { value, ..wme });
                }
            } else {
                self.episode_order(id, &names, &mut keyed, &mut children);
                for &wme in &children {
                    let data = *self.memory.wme(wme);
                    if exclusions.contains(&data.attr) {
                        continue;
                    }
                    let attr = if data.acceptable { names.operator_star } else { data.attr };
                    let value = if data.value.is_identifier() {
                        if visited.insert(data.value) {
                            queue.push_back(data.value);
                        }
                        WmValue::Identifier {
                            id: data.value,
                            lti: self.symbols.identifiers.lti(data.value),
                        }
                    } else {
                        WmValue::Constant(data.value)
                    };
                    wmes.push(EpisodeWme { parent: id, attr, value });
                }
                let found = walk.found.entry(id).or_default();
                found.wmes.clear();
                found.wmes.extend_from_slice(&wmes[start..]);
                found.slots = slots.iter().copied().collect();
                found.walk = this_walk;
            }
            groups.push(WalkGroup { parent: id, start, end: wmes.len(), unchanged });
        }
        // The marks are for the next walk; so is what this one found (and nothing older).
        for index in walk.marked.drain(..) {
            walk.changed[index as usize] = false;
        }
        if walk.found.len() > 2 * groups.len() + 16 {
            walk.found.retain(|_, found| found.walk == this_walk);
        }
        let result =
            self.long_term.epmem.record_walk(root, &wmes, &groups, &self.symbols.constants);
        walk.valid_for = result.is_ok().then(|| self.long_term.epmem.time());
        walk.groups = groups;
        self.long_term.walk = walk;
        self.long_term.episode_buffer = wmes;
        let episode = result?;
        // Every state's ^present-id moves on.
        let time = self.long_term.epmem.time();
        let value =
            self.symbols.constants.transient().integer(i64::try_from(time).unwrap_or(i64::MAX));
        for index in 0..self.goals.len() {
            let link = self.goals[index].links.epmem;
            let old: Vec<WmeId> = self
                .live_wmes(link)
                .into_iter()
                .filter(|&wme| self.memory.wme(wme).attr == names.present_id)
                .collect();
            for &wme in &old {
                self.remove_wme(wme);
            }
            let new = self.add_wme(link, names.present_id, value, false, WmeOrigin::Architecture);
            let list = &mut self.goals[index].architecture_wmes;
            list.retain(|wme| !old.contains(wme));
            list.push(new);
        }
        Ok(episode)
    }

    fn int_value(&self, symbol: Symbol) -> Option<i64> {
        match self.symbols.constant(symbol) {
            Some(Constant::Int(value)) => Some(*value),
            _ => None,
        }
    }

    fn parse_epmem_command(&self, names: &Names, command: Symbol) -> EpmemCommand {
        let mut retrieve = None;
        let mut next = None;
        let mut previous = None;
        let mut query = None;
        let mut neg = None;
        let mut bounds = Bounds::default();
        let mut query_modifiers = false;
        for wme in self.live_wmes(command).into_iter().rev() {
            let data = *self.memory.wme(wme);
            let attr = data.attr;
            if attr == names.retrieve {
                match self.int_value(data.value) {
                    Some(n) if n > 0 && retrieve.is_none() => retrieve = Some(n as u64),
                    _ => return EpmemCommand::Bad,
                }
            } else if attr == names.next || attr == names.previous {
                if !data.value.is_identifier() || next.is_some() || previous.is_some() {
                    return EpmemCommand::Bad;
                }
                if attr == names.next {
                    next = Some(data.value);
                } else {
                    previous = Some(data.value);
                }
            } else if attr == names.query {
                if !data.value.is_identifier() || query.is_some() {
                    return EpmemCommand::Bad;
                }
                query = Some(data.value);
            } else if attr == names.neg_query {
                if !data.value.is_identifier() || neg.is_some() {
                    return EpmemCommand::Bad;
                }
                neg = Some(data.value);
                query_modifiers = true;
            } else if attr == names.before || attr == names.after || attr == names.prohibit {
                let Some(n) = self.int_value(data.value) else { return EpmemCommand::Bad };
                let n = n.max(0) as u64;
                if attr == names.before {
                    bounds.before = Some(bounds.before.map_or(n, |b| b.min(n)));
                } else if attr == names.after {
                    bounds.after = Some(bounds.after.map_or(n, |a| a.max(n)));
                } else {
                    bounds.prohibit.push(n);
                }
                query_modifiers = true;
            } else {
                return EpmemCommand::Bad;
            }
        }
        let paths = [
            retrieve.is_some(),
            next.is_some(),
            previous.is_some(),
            query.is_some() || query_modifiers,
        ];
        if paths.iter().filter(|&&p| p).count() != 1 {
            return EpmemCommand::Bad;
        }
        if let Some(n) = retrieve {
            return EpmemCommand::Retrieve(n);
        }
        if let Some(id) = next {
            return EpmemCommand::Next(id);
        }
        if let Some(id) = previous {
            return EpmemCommand::Previous(id);
        }
        match query {
            Some(query) => EpmemCommand::Query { query, neg, bounds },
            None => EpmemCommand::Bad,
        }
    }

    fn epmem_command(
        &mut self,
        names: Names,
        state: Symbol,
        command: Symbol,
        result: Symbol,
        level: u32,
    ) {
        let mut matched = None;
        let kind = match self.parse_epmem_command(&names, command) {
            EpmemCommand::Bad => {
                self.add_memory_result(state, false, result, names.status, names.bad_cmd);
                "bad-cmd"
            }
            EpmemCommand::Retrieve(episode) => {
                self.epmem_install(names, state, result, episode, level);
                "retrieve"
            }
            EpmemCommand::Next(id) => {
                self.epmem_step(names, state, result, level, id, true);
                "next"
            }
            EpmemCommand::Previous(id) => {
                self.epmem_step(names, state, result, level, id, false);
                "previous"
            }
            EpmemCommand::Query { query, neg, bounds } => {
                matched = self.epmem_query(names, state, result, level, query, neg, &bounds);
                "query"
            }
        };
        if self.settings.trace.epmem {
            let episode = match kind {
                "bad-cmd" => None,
                _ => self.long_term.states.get(&state).and_then(|r| r.epmem_last_memory),
            };
            let episode = if kind == "query" && matched.is_none() { None } else { episode };
            self.emit(TraceEvent::EpmemAnswered {
                state: self.symbols.display(state),
                command: kind.to_owned(),
                episode,
                matched,
            });
        }
    }

    /// `^next` and `^previous`: the episode after or before the last one retrieved.
    fn epmem_step(
        &mut self,
        names: Names,
        state: Symbol,
        result: Symbol,
        level: u32,
        id: Symbol,
        forward: bool,
    ) {
        let epmem = &mut self.long_term.epmem;
        if forward {
            epmem.stats.nexts += 1;
        } else {
            epmem.stats.prevs += 1;
        }
        let last = self.long_term.states.get(&state).and_then(|r| r.epmem_last_memory);
        let target = last.and_then(|last| {
            let candidate = if forward { last.checked_add(1) } else { last.checked_sub(1) };
            candidate.filter(|&c| self.long_term.epmem.is_valid_episode(c))
        });
        match target {
            Some(episode) => {
                self.add_memory_result(state, false, result, names.success, id);
                self.epmem_install(names, state, result, episode, level);
            }
            None => {
                self.add_memory_result(state, false, result, names.failure, id);
                self.add_memory_result(state, false, result, names.retrieved, names.no_memory);
                if let Some(record) = self.long_term.states.get_mut(&state) {
                    record.epmem_last_memory = None;
                }
            }
        }
    }

    /// Reads a cue off working memory: every WME reached from the roots.
    fn read_epmem_cue(&self, roots: &[(Symbol, bool)]) -> (Cue, Vec<Symbol>) {
        let mut cue = Cue::default();
        let mut ids: Vec<Symbol> = Vec::new();
        let mut index_of: FxHashMap<Symbol, usize> = FxHashMap::default();
        let mut queue: VecDeque<(Symbol, bool)> = VecDeque::new();
        for &(root, negative) in roots {
            let index = ids.len();
            ids.push(root);
            index_of.insert(root, index);
            cue.roots.push(index);
            queue.push_back((root, negative));
        }
        while let Some((id, negative)) = queue.pop_front() {
            let parent = index_of[&id];
            for wme in self.live_wmes(id).into_iter().rev() {
                let data = *self.memory.wme(wme);
                let target = if data.value.is_identifier() {
                    match self.symbols.identifiers.lti(data.value) {
                        Some(lti) => CueTarget::Lti(lti),
                        None => {
                            let index = match index_of.get(&data.value) {
                                Some(&index) => index,
                                None => {
                                    let index = ids.len();
                                    ids.push(data.value);
                                    index_of.insert(data.value, index);
                                    queue.push_back((data.value, negative));
                                    index
                                }
                            };
                            CueTarget::Id(index)
                        }
                    }
                } else {
                    CueTarget::Constant(data.value)
                };
                cue.literals.push(CueLiteral { parent, attr: data.attr, target, negative });
            }
        }
        cue.id_count = ids.len();
        (cue, ids)
    }

    #[allow(clippy::too_many_arguments, reason = "one query's parts, read once by the caller")]
    fn epmem_query(
        &mut self,
        names: Names,
        state: Symbol,
        result: Symbol,
        level: u32,
        query: Symbol,
        neg: Option<Symbol>,
        bounds: &Bounds,
    ) -> Option<EpmemMatchTrace> {
        let mut roots = vec![(query, false)];
        if let Some(neg) = neg {
            roots.push((neg, true));
        }
        let (cue, ids) = self.read_epmem_cue(&roots);
        let found = match self.long_term.epmem.query(&cue, bounds, &self.symbols.constants) {
            Ok(found) => found,
            Err(error) => {
                self.store_failed(error, false);
                None
            }
        };
        let epmem = &mut self.long_term.epmem;
        epmem.stats.queries += 1;
        epmem.stats.last_query_literals = cue.literals.len() as u64;
        epmem.stats.last_query_positive =
            cue.literals.iter().filter(|l| !l.negative).count() as u64;
        epmem.stats.last_query_negative = cue.literals.iter().filter(|l| l.negative).count() as u64;
        let Some(found) = found else {
            epmem.stats.last_query_retrieved = 0;
            self.add_memory_result(state, false, result, names.failure, query);
            if let Some(neg) = neg {
                self.add_memory_result(state, false, result, names.failure, neg);
            }
            return None;
        };
        let traced = EpmemMatchTrace {
            cue_size: found.cue_size as u64,
            cardinality: found.cardinality,
            score: found.score,
            // The score is the positive leaves matched less the negative ones (every
            // activation is 1), so a perfect match scores as many as the cue has.
            perfect: found.normalized_score >= 1.0,
            graph_match: found.graph_match,
        };
        epmem.stats.last_query_retrieved = found.episode;
        epmem.stats.last_query_cardinality = found.cardinality.max(0) as u64;
        let constants = &mut self.symbols.constants;
        let cue_size = constants.transient().integer(found.cue_size as i64);
        let cardinality = constants.transient().integer(found.cardinality);
        let score = constants.transient().float(found.score);
        let normalized = constants.transient().float(found.normalized_score);
        self.add_memory_result(state, false, result, names.cue_size, cue_size);
        self.add_memory_result(state, false, result, names.match_cardinality, cardinality);
        self.add_memory_result(state, false, result, names.match_score, score);
        self.add_memory_result(state, false, result, names.normalized_match_score, normalized);
        self.add_memory_result(state, false, result, names.success, query);
        if let Some(neg) = neg {
            self.add_memory_result(state, false, result, names.success, neg);
        }
        let mut mapping_nodes: Vec<(Symbol, u64)> = Vec::new();
        if let Some(matched) = found.graph_match {
            let value = self.symbols.constants.transient().integer(i64::from(matched));
            self.add_memory_result(state, false, result, names.graph_match, value);
            if matched {
                let mapping = self.symbols.identifiers.make(b'M', level);
                self.add_memory_result(state, false, result, names.mapping, mapping);
                for &(cue_id, node) in &found.mapping {
                    let map_node = self.symbols.identifiers.make(b'N', level);
                    self.add_memory_structure(mapping, names.node, map_node);
                    self.add_memory_structure(map_node, names.cue, ids[cue_id]);
                    mapping_nodes.push((map_node, node));
                }
            }
        }
        let rebuilt = self.epmem_install(names, state, result, found.episode, level);
        for (map_node, node) in mapping_nodes {
            if let Some(&symbol) = rebuilt.get(&node) {
                self.add_memory_structure(map_node, names.retrieved, symbol);
            }
        }
        Some(traced)
    }

    /// Puts an episode into working memory under `^retrieved`, with its `^memory-id` and the
    /// `^present-id`; returns the identifier made for each node.
    fn epmem_install(
        &mut self,
        names: Names,
        state: Symbol,
        result: Symbol,
        episode: u64,
        level: u32,
    ) -> FxHashMap<u64, Symbol> {
        let mut made: FxHashMap<u64, Symbol> = FxHashMap::default();
        if !self.long_term.epmem.is_valid_episode(episode) {
            self.add_memory_result(state, false, result, names.retrieved, names.no_memory);
            if let Some(record) = self.long_term.states.get_mut(&state) {
                record.epmem_last_memory = None;
            }
            return made;
        }
        if let Some(record) = self.long_term.states.get_mut(&state) {
            record.epmem_last_memory = Some(episode);
        }
        let root = self.symbols.identifiers.make(b'R', level);
        made.insert(0, root);
        self.add_memory_result(state, false, result, names.retrieved, root);
        let memory_id = self.symbols.constants.transient().integer(episode as i64);
        self.add_memory_result(state, false, result, names.memory_id, memory_id);
        let time = self.long_term.epmem.time();
        let present = self.symbols.constants.transient().integer(time as i64);
        self.add_memory_result(state, false, result, names.present_id, present);
        let contents = match self.long_term.epmem.episode(episode, &mut self.symbols.constants) {
            Ok(contents) => contents,
            Err(error) => {
                self.store_failed(error, false);
                EpisodeContents::default()
            }
        };
        let mut count = 0u64;
        let mut pending = contents.edges.clone();
        loop {
            let mut progress = false;
            let mut deferred = Vec::new();
            for (parent, attr, child) in pending {
                let Some(&parent_id) = made.get(&parent) else {
                    deferred.push((parent, attr, child));
                    continue;
                };
                progress = true;
                let child_id = match made.get(&child) {
                    Some(&id) => id,
                    None => {
                        let letter = match self.symbols.constant(attr) {
                            Some(Constant::Str(text)) => letter_for_name(text),
                            _ => b'E',
                        };
                        let id = self.symbols.identifiers.make(letter, level);
                        if let Some(&lti) = contents.ltis.get(&child)
                            && let Some(data) = self.symbols.identifiers.get_mut(id)
                        {
                            data.lti = Some(lti);
                        }
                        made.insert(child, id);
                        id
                    }
                };
                self.add_memory_structure(parent_id, attr, child_id);
                count += 1;
            }
            if deferred.is_empty() || !progress {
                break;
            }
            pending = deferred;
        }
        for &(parent, attr, value) in &contents.constants {
            if let Some(&parent_id) = made.get(&parent) {
                self.add_memory_structure(parent_id, attr, value);
                count += 1;
            }
        }
        self.long_term.epmem.stats.last_retrieval_wmes = count;
        made
    }

    // -----------------------------------------------------------------------------------------
    // Semantic memory
    // -----------------------------------------------------------------------------------------

    fn smem_phase(&mut self, names: Names) -> bool {
        if let Err(error) = self.smem_connect() {
            self.store_failed(error, false);
            return false;
        }
        let mut changed = false;
        let states: Vec<(Symbol, Symbol, Symbol, u32)> = self
            .goals
            .iter()
            .rev()
            .map(|goal| (goal.id, goal.links.smem_command, goal.links.smem_result, goal.level))
            .collect();
        for (state, command, result, level) in states {
            let record = self.long_term.states.get(&state);
            let idle =
                record.is_none_or(|r| r.smem_store_seen.1 == 0 && r.smem_retrieval_seen.1 == 0);
            if idle && self.memory.of_id(command).next().is_none() {
                continue;
            }
            // The store pass: only ^store, and what hangs from it.
            let store = self.command_wmes(command, |a| a == names.store, |a| a == names.store);
            let signature = self.command_signature(&store);
            let record = self.long_term.states.entry(state).or_default();
            if signature.0 > record.smem_store_seen.0 || signature.1 != record.smem_store_seen.1 {
                record.smem_store_seen = signature;
                changed |= self.clear_memory_results(state, true);
                if signature.1 > 0 {
                    self.smem_store_command(names, state, command, result);
                    changed = true;
                }
            }
            // The retrieval pass: everything but ^store.
            let descend =
                |a: Symbol| a == names.query || a == names.neg_query || a == names.math_query;
            let cue = self.command_wmes(command, |a| a != names.store, descend);
            let signature = self.command_signature(&cue);
            let record = self.long_term.states.entry(state).or_default();
            if signature.0 > record.smem_retrieval_seen.0
                || signature.1 != record.smem_retrieval_seen.1
            {
                record.smem_retrieval_seen = signature;
                changed |= self.clear_memory_results(state, true);
                if signature.1 > 0 {
                    self.begin_memory_results(state, level, true, &cue);
                    self.smem_retrieval_command(names, state, command, result, level);
                    self.end_memory_results();
                    changed = true;
                }
            }
        }
        changed
    }

    fn smem_store_error(&mut self, error: StoreError) {
        self.store_failed(error, false);
    }

    fn smem_store_command(&mut self, names: Names, state: Symbol, command: Symbol, result: Symbol) {
        let mut targets = Vec::new();
        for wme in self.live_wmes(command).into_iter().rev() {
            let data = *self.memory.wme(wme);
            if data.attr != names.store {
                continue;
            }
            if !data.value.is_identifier() {
                self.add_memory_result(state, true, result, names.bad_cmd, command);
                return;
            }
            targets.push(data.value);
        }
        for target in targets {
            if let Err(error) = self.smem_store(names, target) {
                self.smem_store_error(error);
            }
            self.long_term.smem.stats.stores += 1;
            self.add_memory_result(state, true, result, names.success, target);
        }
    }

    /// The LTI of an identifier, linking it to a new one if it has none.
    fn lti_of_or_new(&mut self, id: Symbol) -> Result<u64, StoreError> {
        if let Some(lti) = self.symbols.identifiers.lti(id)
            && self.long_term.smem.contains(lti)
        {
            return Ok(lti);
        }
        let lti = self.long_term.smem.new_lti()?;
        if let Some(data) = self.symbols.identifiers.get_mut(id) {
            data.lti = Some(lti);
        }
        Ok(lti)
    }

    /// `^store <x>`: x's WMEs become its LTI's augmentations (one level deep).
    fn smem_store(&mut self, names: Names, target: Symbol) -> Result<(), StoreError> {
        let lti = self.lti_of_or_new(target)?;
        let mut order = Vec::new();
        self.episode_order(target, &names, &mut Vec::new(), &mut order);
        let mut augmentations = Vec::new();
        for wme in order {
            let data = *self.memory.wme(wme);
            if data.acceptable {
                continue;
            }
            let value = if data.value.is_identifier() {
                SmemValue::Lti(self.lti_of_or_new(data.value)?)
            } else {
                SmemValue::Constant(data.value)
            };
            augmentations.push((data.attr, value));
        }
        let traced = self.settings.trace.smem.then(|| {
            augmentations
                .iter()
                .map(|(attr, value)| {
                    let value = match value {
                        SmemValue::Constant(symbol) => self.symbols.display(*symbol),
                        SmemValue::Lti(lti) => format!("@{lti}"),
                    };
                    (self.symbols.display(*attr), value)
                })
                .collect()
        });
        self.long_term.smem.replace(lti, augmentations, &self.symbols.constants)?;
        if let Some(augmentations) = traced {
            self.emit(TraceEvent::SmemStored { lti, augmentations });
        }
        Ok(())
    }

    fn parse_smem_command(&self, names: &Names, command: Symbol) -> SmemCommand {
        let mut retrieve = None;
        let mut query = None;
        let mut neg = None;
        let mut math = None;
        let mut prohibit = Vec::new();
        let mut depth = None;
        for wme in self.live_wmes(command).into_iter().rev() {
            let data = *self.memory.wme(wme);
            let (attr, value) = (data.attr, data.value);
            if attr == names.store {
                continue;
            }
            let identifier = value.is_identifier();
            if attr == names.retrieve && identifier && retrieve.is_none() {
                retrieve = Some(value);
            } else if attr == names.query && identifier && query.is_none() {
                query = Some(value);
            } else if attr == names.neg_query && identifier && neg.is_none() {
                neg = Some(value);
            } else if attr == names.math_query && identifier && math.is_none() {
                math = Some(value);
            } else if attr == names.prohibit
                && identifier
                && self.symbols.identifiers.lti(value).is_some()
            {
                prohibit.push(value);
            } else if attr == names.depth
                && depth.is_none()
                && let Some(n) = self.int_value(value)
            {
                depth = Some(n.clamp(1, i64::from(u32::MAX)) as u32);
            } else {
                return SmemCommand::Bad;
            }
        }
        let depth_value = depth.unwrap_or(1);
        if let Some(id) = retrieve {
            if query.is_some() || neg.is_some() || math.is_some() || !prohibit.is_empty() {
                return SmemCommand::Bad;
            }
            return SmemCommand::Retrieve { id, depth: depth_value };
        }
        match query {
            Some(query) => SmemCommand::Query { query, neg, math, prohibit, depth: depth_value },
            None if neg.is_none() && math.is_none() && depth.is_none() && !prohibit.is_empty() => {
                SmemCommand::ProhibitOnly
            }
            None => SmemCommand::Bad,
        }
    }

    fn smem_retrieval_command(
        &mut self,
        names: Names,
        state: Symbol,
        command: Symbol,
        result: Symbol,
        level: u32,
    ) {
        let mut retrieved = None;
        let kind = match self.parse_smem_command(&names, command) {
            SmemCommand::Bad => {
                self.add_memory_result(state, true, result, names.bad_cmd, command);
                "bad-cmd"
            }
            SmemCommand::ProhibitOnly => return,
            SmemCommand::Retrieve { id, depth } => {
                let lti = self
                    .symbols
                    .identifiers
                    .lti(id)
                    .filter(|&lti| self.long_term.smem.contains(lti));
                match lti {
                    None => self.add_memory_result(state, true, result, names.failure, id),
                    Some(lti) => {
                        self.add_memory_result(state, true, result, names.success, id);
                        let sti = self.smem_install(names, state, result, lti, depth, level);
                        retrieved = Some((lti, sti));
                        if let Err(error) = self.long_term.smem.access(lti) {
                            self.smem_store_error(error);
                        }
                        self.long_term.smem.stats.retrieves += 1;
                    }
                }
                "retrieve"
            }
            SmemCommand::Query { query, neg, math, prohibit, depth } => {
                self.long_term.smem.stats.queries += 1;
                let cue = self.read_smem_query(&names, query, neg, math, &prohibit);
                let found = cue.map_or(Ok(Vec::new()), |cue| {
                    self.long_term.smem.query(&cue, &self.symbols.constants, 1)
                });
                let winner = match found {
                    Ok(found) => found.first().copied(),
                    Err(error) => {
                        self.smem_store_error(error);
                        None
                    }
                };
                match winner {
                    Some(lti) => {
                        self.add_memory_result(state, true, result, names.success, query);
                        if let Some(neg) = neg {
                            self.add_memory_result(state, true, result, names.success, neg);
                        }
                        let sti = self.smem_install(names, state, result, lti, depth, level);
                        retrieved = Some((lti, sti));
                        if self.long_term.smem.settings.activate_on_query
                            && let Err(error) = self.long_term.smem.access(lti)
                        {
                            self.smem_store_error(error);
                        }
                    }
                    None => {
                        self.add_memory_result(state, true, result, names.failure, query);
                        if let Some(neg) = neg {
                            self.add_memory_result(state, true, result, names.failure, neg);
                        }
                    }
                }
                "query"
            }
        };
        if self.settings.trace.smem {
            let retrieved = retrieved.map(|(lti, sti)| (lti, self.symbols.display(sti)));
            self.emit(TraceEvent::SmemRetrieved {
                state: self.symbols.display(state),
                command: kind.to_owned(),
                retrieved,
            });
        }
    }

    /// One cue WME's element: a constant, an LTI, or (an identifier with no LTI) anything.
    fn smem_element(&self, attr: Symbol, value: Symbol) -> Option<CueElement> {
        if attr.is_identifier() {
            return None;
        }
        let value = if value.is_identifier() {
            match self.symbols.identifiers.lti(value) {
                Some(lti) => CueValue::Lti(lti),
                None => CueValue::Any,
            }
        } else {
            CueValue::Constant(value)
        };
        Some(CueElement { attr, value })
    }

    /// A query from working memory; `None` when the cue cannot match anything.
    fn read_smem_query(
        &self,
        names: &Names,
        query: Symbol,
        neg: Option<Symbol>,
        math: Option<Symbol>,
        prohibit: &[Symbol],
    ) -> Option<Query> {
        let mut cue = Query::default();
        for wme in self.live_wmes(query).into_iter().rev() {
            let data = self.memory.wme(wme);
            cue.positive.push(self.smem_element(data.attr, data.value)?);
        }
        if let Some(neg) = neg {
            for wme in self.live_wmes(neg).into_iter().rev() {
                let data = self.memory.wme(wme);
                cue.negative.push(self.smem_element(data.attr, data.value)?);
            }
        }
        if let Some(math) = math {
            for wme in self.live_wmes(math).into_iter().rev() {
                let data = *self.memory.wme(wme);
                if !data.value.is_identifier() {
                    return None;
                }
                for inner in self.live_wmes(data.value).into_iter().rev() {
                    let condition = self.memory.wme(inner);
                    let number = self.symbols.number(condition.value).map(|n| n.as_f64());
                    let op = condition.attr;
                    let test = if op == names.max {
                        MathTest::Max
                    } else if op == names.min {
                        MathTest::Min
                    } else {
                        let number = number?;
                        if op == names.less {
                            MathTest::Less(number)
                        } else if op == names.greater {
                            MathTest::Greater(number)
                        } else if op == names.less_or_equal {
                            MathTest::LessOrEqual(number)
                        } else if op == names.greater_or_equal {
                            MathTest::GreaterOrEqual(number)
                        } else {
                            return None;
                        }
                    };
                    cue.math.push((data.attr, test));
                }
            }
        }
        cue.prohibit = prohibit.iter().filter_map(|&id| self.symbols.identifiers.lti(id)).collect();
        Some(cue)
    }

    /// Puts LTI `lti` into working memory as a new STI under `^retrieved`, with its
    /// augmentations, and `depth - 1` levels of the LTIs they reach.
    fn smem_install(
        &mut self,
        names: Names,
        state: Symbol,
        result: Symbol,
        lti: u64,
        depth: u32,
        level: u32,
    ) -> Symbol {
        let mut made: FxHashMap<u64, Symbol> = FxHashMap::default();
        let top = self.make_sti(lti, level);
        made.insert(lti, top);
        self.add_memory_result(state, true, result, names.retrieved, top);
        let mut expanded: FxHashSet<u64> = FxHashSet::default();
        let mut queue: VecDeque<(u64, u32)> = VecDeque::from([(lti, depth.max(1))]);
        while let Some((current, depth_left)) = queue.pop_front() {
            if !expanded.insert(current) {
                continue;
            }
            let sti = made[&current];
            let record = self.long_term.smem.get(current, &mut self.symbols.constants);
            let augmentations = match record {
                Ok(record) => record.map(|r| r.augmentations).unwrap_or_default(),
                Err(error) => {
                    self.smem_store_error(error);
                    Vec::new()
                }
            };
            for (attr, value) in augmentations {
                let value = match value {
                    SmemValue::Constant(symbol) => symbol,
                    SmemValue::Lti(child) => {
                        let id = match made.get(&child) {
                            Some(&id) => id,
                            None => {
                                let id = self.make_sti(child, level);
                                made.insert(child, id);
                                id
                            }
                        };
                        if depth_left > 1 {
                            queue.push_back((child, depth_left - 1));
                        }
                        id
                    }
                };
                self.add_memory_structure(sti, attr, value);
            }
        }
        top
    }

    fn make_sti(&mut self, lti: u64, level: u32) -> Symbol {
        let id = self.symbols.identifiers.make(b'L', level);
        if let Some(data) = self.symbols.identifiers.get_mut(id) {
            data.lti = Some(lti);
        }
        id
    }
}

fn shared_file_error(location: &crate::memory::store::Location) -> StoreError {
    StoreError::Sqlite {
        memory: crate::memory::store::MemoryKind::Semantic,
        path: location.describe(),
        message:
            "semantic and episodic memory cannot share one database file; give each its own path"
                .into(),
    }
}

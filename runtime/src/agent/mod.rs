//! An agent: working memory, the matcher, production memory and Soar's decision cycle.
//!
//! The decision cycle follows Soar 9.6.3 closely, because agents written for Soar must run
//! unchanged and give the same decisions: the five phases, elaboration waves that fire every
//! new match of a level together, i-support and o-support decided by the wave a rule fires in,
//! preference semantics in Soar's order, impasses and substates with every WME Soar gives
//! them, identifiers numbered as Soar numbers them. The submodules split the work:
//!
//! * `memory`: working-memory changes, buffered and handed to the matcher in batches,
//!   identifier levels and garbage collection of disconnected objects;
//! * `preferences`: preference memory, slots, instantiations and their retraction;
//! * `fire`: instantiating a rule's right-hand side;
//! * `decide`: preference semantics, the decision phase, impasses and substates;
//! * `cycle`: phases, waves, the run loop and its limits.

mod backtrace;
mod chunking;
mod collect;
mod cycle;
mod decide;
mod fire;
pub mod inspect;
mod learning_controls;
pub mod long_term;
mod memory;
mod osk;
mod preferences;
mod productions;
mod results;
mod singletons;
pub mod state;
mod watch;

use rustc_hash::FxHashMap;
use tern_compiler::ir::RuleKind;
use tern_compiler::symbols::Symbol;
use tern_compiler::{IdentifierResolver, LowerContext, Network, ProductionId, lower_production};
use tern_grammar::Diagnostic;
use tern_grammar::ast;

use crate::rete::{Context, Matcher};
use crate::rhs::{Effects, RhsFunctions, SoarRandom};
use crate::symbols::SymbolTable;
use crate::trace::{Phase, TraceEvent, TraceSink};
use crate::wm::WorkingMemory;

pub use chunking::{LearningMode, LearningSettings};
pub use collect::CollectorStats;
pub use cycle::{RunOutcome, RunUnit, StopReason};
pub use learning_controls::{LearningControls, NamingStyle};
pub use productions::{
    ConstraintExplanation, Explanation, FiringExplanation, GroundExplanation, IdentityExplanation,
    IdentityMapping, IdentitySetExplanation, NegationExplanation, ProductionInfo, Productions,
};
pub use singletons::{SingletonChange, SingletonPattern, SingletonType};
use state::{Goal, InstId, Instantiation, Preference, Slab, Slot, SlotId, WmeInfo};

/// How indifferent candidates are chosen (`decide indifferent-selection`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SelectionPolicy {
    First,
    Last,
    Softmax,
    EpsilonGreedy,
    Boltzmann,
    RandomUniform,
}

impl SelectionPolicy {
    pub fn name(self) -> &'static str {
        match self {
            SelectionPolicy::First => "first",
            SelectionPolicy::Last => "last",
            SelectionPolicy::Softmax => "softmax",
            SelectionPolicy::EpsilonGreedy => "epsilon-greedy",
            SelectionPolicy::Boltzmann => "boltzmann",
            SelectionPolicy::RandomUniform => "random-uniform",
        }
    }
}

/// How learned rules are traced (`watch --learning noprint|print|fullprint`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearningTrace {
    NoPrint,
    /// The name of each chunk learned.
    Print,
    /// The name and the whole rule, as source.
    FullPrint,
}

/// The trace categories beyond the levels (`watch --learning`, `--epmem`, `--smem`,
/// `--indifferent-selection`, `--waterfall`): the agent builds their events only when they
/// are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TraceCategories {
    pub learning: LearningTrace,
    pub epmem: bool,
    pub smem: bool,
    pub indifferent_selection: bool,
    /// Chunking's dependency analysis (`trace --backtracing`).
    pub backtracing: bool,
    /// The levels of each wave and the firings the waterfall rule holds back
    /// (`trace --waterfall`).
    pub waterfall: bool,
    /// States removed because their goal dependency set changed (`trace --gds`; level 2
    /// turns it on too).
    pub gds: bool,
    /// WMEs joining a goal dependency set (`trace --gds-wmes`).
    pub gds_wmes: bool,
    /// New matches and the instantiations made of them (`trace --assertions`).
    pub assertions: bool,
}

impl Default for TraceCategories {
    /// Learned rules by name (Tern's trace has always shown them); the rest off, as in Soar.
    fn default() -> Self {
        TraceCategories {
            learning: LearningTrace::Print,
            epmem: false,
            smem: false,
            indifferent_selection: false,
            backtracing: false,
            waterfall: false,
            gds: false,
            gds_wmes: false,
            assertions: false,
        }
    }
}

/// Settings a Soar user changes with `soar`, `decide` and `watch`.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Waves per phase before the phase is cut short (Soar: 100).
    pub max_elaborations: u32,
    /// Deepest goal level before a no-change impasse stops the run (Soar: 100).
    pub max_goal_depth: u32,
    /// Working-memory elements past which a run stops (Tern only; Soar has no such limit).
    /// Rules that multiply their own matches grow working memory exponentially within one
    /// phase, which max-elaborations does not bound: this limit ends such a run with a
    /// message instead of exhausting memory.
    pub max_wm_size: u32,
    /// Bytes of resident memory past which a run stops (Tern only, off by default): checked
    /// at the start of every input phase with the agent's memory probe (see
    /// [`Agent::set_memory_probe`]; without one the limit does nothing).
    pub max_memory: Option<u64>,
    /// Decisions that `run N` stop before.
    pub stop_phase: Phase,
    pub selection: SelectionPolicy,
    pub epsilon: f64,
    pub temperature: f64,
    /// `decide numeric-indifferent-mode --avg` instead of the default sum.
    pub numeric_average: bool,
    /// The watch (trace) level, 0 to 5.
    pub watch_level: u8,
    /// The categories the levels do not cover.
    pub trace: TraceCategories,
    /// Print warnings (max-elaborations and the like).
    pub warnings: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_elaborations: 100,
            max_goal_depth: 100,
            max_wm_size: 1_000_000,
            max_memory: None,
            stop_phase: Phase::Apply,
            selection: SelectionPolicy::Softmax,
            epsilon: 0.1,
            temperature: 25.0,
            numeric_average: false,
            watch_level: 1,
            trace: TraceCategories::default(),
            warnings: true,
        }
    }
}

/// The counters `stats` shows.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub decisions: u64,
    pub elaboration_cycles: u64,
    pub inner_elaboration_cycles: u64,
    pub pe_cycles: u64,
    pub firings: u64,
    pub wme_additions: u64,
    pub wme_removals: u64,
    pub wm_size_samples: u64,
    pub wm_size_total: u64,
    pub wm_size_max: u64,
    pub justifications_made: u64,
    pub chunks_made: u64,
    /// Learned rules not added because they were duplicates of loaded ones (Soar's `chunk
    /// stats`: "Ignored duplicate of existing rule").
    pub chunk_duplicates: u64,
    /// Learned rules whose explanation tested a negation of the substate alone, and those
    /// that tested what a memory retrieved into the substate (`chunk stats`' "Potential
    /// Correctness Issues Detected"), by the kind of rule learned.
    pub chunks_local_negation: u64,
    pub justifications_local_negation: u64,
    pub chunks_ltm_recall: u64,
    pub justifications_ltm_recall: u64,
    /// Results learned from as justifications because the explanation tested `^quiescence t`.
    pub skipped_quiescence: u64,
    /// Productions removed: excised, replaced by a rule of the same name, or (justifications)
    /// gone with their instantiations.
    pub productions_excised: u64,
}

/// What the environment sees of the agent in the input and output phases. The agent holds it
/// as `Box<dyn Environment + Send>`, like its other hooks, so that it can run on any thread.
pub trait Environment {
    /// Called at the start of every input phase: add and remove WMEs under the input link.
    fn input(&mut self, io: &mut crate::io::InputLink<'_>);
    /// Called in every output phase: read commands on the output link.
    fn output(&mut self, io: &crate::io::OutputLink<'_>);
}

/// Runs a command line for the RHS function `cmd` and returns its reply. It sees the agent as
/// it is when the rule fires and may not change it. `Send`, like the agent's other hooks.
pub type CommandInterpreter = Box<dyn Fn(&Agent, &str) -> Result<String, String> + Send>;

/// Measures the process's resident memory in bytes, for `max-memory`. The runtime does no IO
/// of its own, so whoever embeds the agent supplies it.
pub type MemoryProbe = fn() -> Option<u64>;

/// The outcome of adding a production.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Loaded {
    /// Added; `replaced` says whether it replaced a production of the same name.
    Added { production: ProductionId, replaced: bool },
    /// Identical to a loaded production under another name, so not added.
    Duplicate { of: String },
    /// It has errors (the diagnostics say which).
    Rejected,
}

/// A Soar agent.
///
/// An agent is `Send`: its trace sink, environment, command interpreter and RHS functions are
/// all `Send`, and names it shares among its records are `Arc<str>`, so an experiment can run
/// one agent a thread. It is not `Sync`; one thread runs it at a time.
pub struct Agent {
    pub(crate) symbols: SymbolTable,
    pub(crate) memory: WorkingMemory,
    pub(crate) network: Network,
    pub(crate) matcher: Matcher,
    pub(crate) functions: RhsFunctions,
    pub(crate) effects: Effects,
    pub(crate) productions: Productions,
    pub(crate) settings: Settings,
    pub(crate) learning: LearningSettings,
    /// `chunk naming-style`, `max-dupes` and the interrupts, and what they count.
    pub(crate) learning_controls: LearningControls,
    pub(crate) learning_counters: learning_controls::LearningCounters,
    pub(crate) stats: Stats,

    pub(crate) goals: Vec<Goal>,
    pub(crate) slots: Slab<Slot>,
    /// The slots of wide identifiers (more than a few slots) by (id, attr); the others are
    /// found in `slots_of_id` (see `Agent::find_slot`).
    pub(crate) slot_index: FxHashMap<(Symbol, Symbol), SlotId>,
    pub(crate) slots_of_id: state::SlotsOfId,
    /// Loaded productions by `equivalence::shape`, to find duplicates.
    pub(crate) shapes: FxHashMap<u64, smallvec::SmallVec<[ProductionId; 1]>>,
    pub(crate) changed_slots: Vec<SlotId>,
    /// Set while preferences leave memory together (`remove_together`).
    pub(crate) removing_together: bool,
    /// Meanwhile: the slots whose preference lists still hold preferences that have left
    /// memory. Each is compacted once, when the removals end.
    pub(crate) stale_slots: Vec<SlotId>,
    pub(crate) preferences: Slab<Preference>,
    pub(crate) instantiations: Slab<Instantiation>,
    pub(crate) wme_info: Vec<Option<WmeInfo>>,
    /// Instantiations whose goal is gone; retracted in the next wave.
    pub(crate) nil_goal_retractions: Vec<InstId>,
    /// Where each new match waits: (goal level, persistent).
    pub(crate) pending_index: state::PendingIndex,
    pub(crate) buffer: memory::Buffer,
    pub(crate) sequence: u64,
    /// Chunks named in the current decision cycle (duplicates too, as in Soar), for chunk
    /// names and `max-chunks`.
    pub(crate) rules_this_decision: u32,
    pub(crate) backtrace_number: u64,
    pub(crate) instantiation_serial: u64,
    /// How many WMEs link to each identifier (by identifier index), for garbage collection.
    pub(crate) links: Vec<u32>,

    pub(crate) io: Option<IoLinks>,
    pub(crate) phase: Phase,
    pub(crate) cycle: cycle::CycleState,
    pub(crate) halted: bool,
    pub(crate) stop_requested: bool,
    pub(crate) sink: Box<dyn TraceSink + Send>,
    pub(crate) environment: Option<Box<dyn Environment + Send>>,
    /// Set from outside (Ctrl-C in the REPL) to stop a run at the end of the current phase.
    pub(crate) interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Runs the commands of the RHS function `cmd`, reading the agent as it is when the rule
    /// fires.
    pub(crate) command_interpreter: Option<CommandInterpreter>,
    /// Semantic and episodic memory.
    pub(crate) long_term: long_term::LongTermMemories,
    /// Frees the symbols nothing refers to any more.
    pub(crate) collector: collect::Collector,
    /// Loaded productions that name identifiers literally (their identifiers are kept).
    pub(crate) rules_with_identifiers: Vec<ProductionId>,
    /// Reads the process's memory for `max-memory`.
    pub(crate) memory_probe: Option<MemoryProbe>,
    /// The symbol `operator`, interned (and pinned) when the agent is made, so that the
    /// decision cycle compares handles instead of looking the text up.
    pub(crate) operator: Symbol,
    /// The RHS function `cmd`, whose calls run before a firing (`run_rhs_commands`).
    pub(crate) cmd_function: Option<tern_compiler::FunctionId>,
    /// The operator `decide select` forces in the next decision phase.
    pub(crate) forced_selection: Option<Symbol>,
}

/// The top state's input/output link identifiers.
#[derive(Debug, Clone, Copy)]
pub struct IoLinks {
    pub io: Symbol,
    pub input_link: Symbol,
    pub output_link: Symbol,
}

impl std::fmt::Debug for Agent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Agent")
            .field("wmes", &self.memory.len())
            .field("productions", &self.network.production_count())
            .field("goals", &self.goals.len())
            .finish_non_exhaustive()
    }
}

/// Discards every event.
struct NullSink;

impl TraceSink for NullSink {
    fn event(&mut self, _event: TraceEvent) {}
}

impl Default for Agent {
    fn default() -> Self {
        Agent::new()
    }
}

impl Agent {
    /// A new agent with its top state, as Soar creates one.
    pub fn new() -> Agent {
        let mut symbols = SymbolTable::new();
        let operator = symbols.constants.symbol("operator");
        let functions = RhsFunctions::new();
        let cmd_function = functions.lookup("cmd");
        let mut agent = Agent {
            symbols,
            memory: WorkingMemory::new(),
            network: Network::new(),
            matcher: Matcher::new(),
            functions,
            effects: Effects::new(),
            productions: Productions::default(),
            settings: Settings::default(),
            learning: LearningSettings::default(),
            learning_controls: LearningControls::default(),
            learning_counters: learning_controls::LearningCounters::default(),
            stats: Stats::default(),
            goals: Vec::new(),
            slots: Slab::default(),
            slot_index: FxHashMap::default(),
            slots_of_id: state::SlotsOfId::default(),
            shapes: FxHashMap::default(),
            changed_slots: Vec::new(),
            removing_together: false,
            stale_slots: Vec::new(),
            preferences: Slab::default(),
            instantiations: Slab::default(),
            wme_info: Vec::new(),
            nil_goal_retractions: Vec::new(),
            pending_index: state::PendingIndex::default(),
            buffer: memory::Buffer::default(),
            sequence: 0,
            rules_this_decision: 0,
            backtrace_number: 0,
            instantiation_serial: 0,
            links: Vec::new(),
            io: None,
            phase: Phase::Input,
            cycle: cycle::CycleState::default(),
            halted: false,
            stop_requested: false,
            sink: Box::new(NullSink),
            environment: None,
            interrupt: None,
            command_interpreter: None,
            long_term: long_term::LongTermMemories::default(),
            collector: collect::Collector::default(),
            rules_with_identifiers: Vec::new(),
            memory_probe: None,
            operator,
            cmd_function,
            forced_selection: None,
        };
        agent.initial_singletons();
        agent.create_top_state();
        agent
    }

    pub fn set_trace_sink(&mut self, sink: Box<dyn TraceSink + Send>) {
        self.sink = sink;
    }

    /// What runs the command lines of `(cmd ...)`.
    pub fn set_command_interpreter(&mut self, interpreter: Option<CommandInterpreter>) {
        self.command_interpreter = interpreter;
    }

    /// `decide select ID`: in the next decision phase, the operator `id` is selected in the
    /// first operator slot that proposes it (has an acceptable or require preference for
    /// it), whatever the other preferences say. If no slot decided then proposes it, an
    /// error says so and the operators are chosen as if nothing had been forced. `None`
    /// withdraws a forced operator.
    pub fn force_selection(&mut self, id: Option<Symbol>) {
        self.forced_selection = id;
    }

    /// The operator `decide select` forces in the next decision phase.
    pub fn forced_selection(&self) -> Option<Symbol> {
        self.forced_selection
    }

    /// A flag that, once set, stops a run at the end of the current phase (and is cleared).
    pub fn set_interrupt_flag(
        &mut self,
        flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ) {
        self.interrupt = flag;
    }

    /// What measures the process's memory for `max-memory`.
    pub fn set_memory_probe(&mut self, probe: Option<MemoryProbe>) {
        self.memory_probe = probe;
    }

    pub fn set_environment(&mut self, environment: Option<Box<dyn Environment + Send>>) {
        self.environment = environment;
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    pub fn symbols(&self) -> &SymbolTable {
        &self.symbols
    }

    pub fn memory(&self) -> &WorkingMemory {
        &self.memory
    }

    pub fn network(&self) -> &Network {
        &self.network
    }

    pub fn matcher(&self) -> &Matcher {
        &self.matcher
    }

    pub fn productions(&self) -> &Productions {
        &self.productions
    }

    pub fn functions_mut(&mut self) -> &mut RhsFunctions {
        &mut self.functions
    }

    pub fn effects_mut(&mut self) -> &mut Effects {
        &mut self.effects
    }

    pub fn io_links(&self) -> Option<IoLinks> {
        self.io
    }

    /// The states from the top down.
    pub fn goal_ids(&self) -> Vec<Symbol> {
        self.goals.iter().map(|goal| goal.id).collect()
    }

    /// The current decision cycle's number, as the trace shows it.
    pub fn decision_cycle(&self) -> u64 {
        self.cycle.d_cycle_count
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn is_halted(&self) -> bool {
        self.halted
    }

    /// Seeds the random numbers (`srand`).
    pub fn seed(&mut self, seed: u32) {
        self.effects.random = SoarRandom::seeded(seed);
    }

    pub(crate) fn emit(&mut self, event: TraceEvent) {
        self.sink.event(event);
    }

    pub(crate) fn watching(&self, level: u8) -> bool {
        self.settings.watch_level >= level
    }

    /// Reinitializes the agent as `init-soar` does: working memory, the goal stack and the
    /// counters start afresh; production memory stays (justifications go with their
    /// instantiations).
    pub fn init(&mut self) {
        let wmes: Vec<crate::wm::WmeId> = self.memory.iter().map(|(wme, _)| wme).collect();
        for wme in wmes {
            let context =
                Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
            self.matcher.remove_wme(context, wme);
        }
        self.matcher.take_created();
        self.matcher.take_cancelled();
        self.matcher.take_retractions();
        let justifications: Vec<ProductionId> = self
            .productions
            .ids()
            .filter(|&id| {
                self.productions.info(id).is_some_and(|info| info.kind == RuleKind::Justification)
            })
            .collect();
        for production in justifications {
            self.excise(production);
        }
        self.memory.clear();
        self.goals.clear();
        self.slots.clear();
        self.slot_index.clear();
        self.slots_of_id.clear();
        self.changed_slots.clear();
        self.removing_together = false;
        self.stale_slots.clear();
        self.preferences.clear();
        self.instantiations.clear();
        self.wme_info.clear();
        self.nil_goal_retractions.clear();
        self.pending_index.clear();
        self.buffer = memory::Buffer::default();
        self.links.clear();
        self.symbols.identifiers.reset();
        let excised = self.stats.productions_excised;
        self.stats = Stats { productions_excised: excised, ..Stats::default() };
        self.productions.reset_counts();
        self.reset_learning_counters();
        self.cycle = cycle::CycleState::default();
        self.phase = Phase::Input;
        self.halted = false;
        self.stop_requested = false;
        self.effects.halt = false;
        self.effects.interrupt = false;
        self.effects.output.clear();
        self.long_term_reinit();
        self.create_top_state();
        // Soar 9.6.3 traces the new top state as decision 0 (`     0: ==>S: S1 `).
        if self.watching(1)
            && let Some(top) = self.goals.first()
        {
            let state = self.symbols.display(top.id);
            let decision = crate::trace::Decision::State { state, attribute: None, impasse: None };
            self.emit(TraceEvent::Decision { cycle: 0, depth: 0, decision });
        }
        self.restart_collector();
    }

    // -----------------------------------------------------------------------------------------
    // Production memory
    // -----------------------------------------------------------------------------------------

    /// Declares an attribute to have about `values` values, so that rules loaded from now on
    /// join its conditions late (`multi-attributes ATTR N`). Rules already loaded, chunks
    /// learned before, keep their order, as in Soar.
    pub fn declare_multi_attribute(&mut self, attribute: &str, values: u32) {
        let attribute = self.symbols.constants.symbol(attribute);
        self.network.declare_multi_attribute(attribute, values);
    }

    /// The declared multi-valued attributes with their numbers of values, most recent first.
    pub fn multi_attributes(&self) -> Vec<(Symbol, u32)> {
        self.network.ordering().multi_attributes().to_vec()
    }

    /// Checks a production and adds it, as `sp` does. A production with the name of a loaded
    /// one replaces it; one identical to a loaded one under another name is not added. The
    /// agent keeps the tree (to print the rule), so it takes it rather than a copy.
    pub fn add_production(&mut self, production: ast::Production) -> (Loaded, Vec<Diagnostic>) {
        self.add_production_as(production, None)
    }

    /// Adds a production whose kind the caller decides (chunks, justifications).
    pub fn add_production_as(
        &mut self,
        production: ast::Production,
        kind: Option<RuleKind>,
    ) -> (Loaded, Vec<Diagnostic>) {
        let (rule, diagnostics) = self.lower(&production);
        let Some(mut rule) = rule else { return (Loaded::Rejected, diagnostics) };
        if let Some(kind) = kind {
            rule.kind = kind;
        }
        let name = rule.name.to_string();
        let replaced = match self.productions.by_name(&name) {
            Some(existing) => {
                self.excise(existing);
                true
            }
            None => false,
        };
        // A rule equal to a loaded one up to variable names and condition order is not added.
        let shape = tern_compiler::equivalence::shape(&rule);
        let same = self.shapes.get(&shape).and_then(|candidates| {
            candidates.iter().copied().find(|&candidate| {
                tern_compiler::equivalence::equivalent(
                    &rule,
                    &self.network.production(candidate).rule,
                )
            })
        });
        if let Some(existing) = same {
            let of =
                self.productions.info(existing).map(|info| info.name.clone()).unwrap_or_default();
            return (Loaded::Duplicate { of }, diagnostics);
        }
        let kind = rule.kind;
        let names_identifiers = collect::names_identifiers(&rule.conditions, &rule.actions);
        match self.network.add(rule) {
            Ok(added) => {
                let context = Context {
                    network: &self.network,
                    memory: &self.memory,
                    symbols: &self.symbols,
                };
                self.matcher.add_production(context, &added);
                self.productions.insert(added.production, name, kind, production);
                if let Some(info) = self.productions.info_mut(added.production) {
                    info.shape = shape;
                }
                self.shapes.entry(shape).or_default().push(added.production);
                if names_identifiers {
                    self.rules_with_identifiers.push(added.production);
                }
                self.sync_matcher();
                (Loaded::Added { production: added.production, replaced }, diagnostics)
            }
            Err(existing) => {
                let of = self
                    .productions
                    .info(existing)
                    .map(|info| info.name.clone())
                    .unwrap_or_default();
                (Loaded::Duplicate { of }, diagnostics)
            }
        }
    }

    /// Checks a production and lowers it to the rule IR with this agent's symbols and
    /// functions, without adding it.
    pub fn lower(
        &mut self,
        production: &ast::Production,
    ) -> (Option<tern_compiler::ir::Rule>, Vec<Diagnostic>) {
        let resolver = LiteralIdentifiers { identifiers: &self.symbols.identifiers };
        let identifiers: &dyn IdentifierResolver = &resolver;
        let mut constants = std::mem::take(&mut self.symbols.constants);
        let mut context = LowerContext {
            constants: &mut constants,
            functions: self.functions.signatures(),
            identifiers: Some(identifiers),
        };
        let lowered = lower_production(production, &mut context);
        self.symbols.constants = constants;
        (lowered.rule, lowered.diagnostics)
    }

    /// The checked rule of a loaded production.
    pub fn rule(&self, production: ProductionId) -> Option<&tern_compiler::ir::Rule> {
        self.network.get_production(production).map(|compiled| &compiled.rule)
    }

    /// Removes a production; its instantiations retract (their o-supported results stay).
    pub fn excise(&mut self, production: ProductionId) -> bool {
        let Some(excised) = self.network.excise(production) else { return false };
        self.stats.productions_excised += 1;
        if let Some(info) = self.productions.info(production)
            && let Some(list) = self.shapes.get_mut(&info.shape)
        {
            list.retain(|id| *id != production);
        }
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.excise_production(context, &excised);
        self.productions.remove(production);
        self.rules_with_identifiers.retain(|&id| id != production);
        self.sync_matcher();
        true
    }

    /// Every learned chunk as source, oldest first: loading the text into another agent gives
    /// it the same chunks.
    pub fn learned_rules_source(&self) -> String {
        let mut text = String::new();
        for (_, info) in self.productions.in_load_order() {
            if info.kind == RuleKind::Chunk {
                text.push_str(&tern_grammar::print_production(&info.source));
                text.push('\n');
            }
        }
        text
    }

    /// Removes every production.
    pub fn excise_all(&mut self) -> usize {
        let all: Vec<ProductionId> = self.productions.ids().collect();
        let count = all.len();
        for production in all {
            self.excise(production);
        }
        count
    }
}

/// Resolves identifiers written in a justification's text.
struct LiteralIdentifiers<'a> {
    identifiers: &'a crate::symbols::IdentifierTable,
}

impl IdentifierResolver for LiteralIdentifiers<'_> {
    fn resolve(&self, identifier: ast::IdentifierRef) -> Option<Symbol> {
        self.identifiers.find(&format!("{}{}", identifier.letter, identifier.number))
    }
}

#[cfg(test)]
mod tests {
    use super::Agent;

    fn assert_send<T: Send>() {}

    /// An experiment runs agents on several threads, so an agent moves to another thread with
    /// every hook it holds (trace sink, environment, command interpreter, RHS functions).
    #[test]
    fn an_agent_is_send() {
        assert_send::<Agent>();
        let agent = Agent::new();
        let decisions = std::thread::spawn(move || {
            let mut agent = agent;
            agent.run(crate::RunUnit::Decisions, Some(3));
            agent.decision_cycle()
        });
        assert!(decisions.join().is_ok_and(|cycle| cycle > 1), "the agent ran on its thread");
    }
}

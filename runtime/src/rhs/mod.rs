//! RHS functions: the registry, the context a call runs in, and the functions themselves.
//!
//! Every function is registered with its name, arity and where it may be used; the compiler
//! reads those signatures to check calls when a rule loads (so firing never looks a name
//! up), and the runtime calls the implementation by [`FunctionId`].
//!
//! A call returns `Ok(Some(symbol))` for a value, `Ok(None)` when it has none (an action such as
//! `write`), or `Err(message)` for a bad call. A bad call is reported with the rule's name and
//! the run goes on: the value is "nothing", so the action that needed it is dropped, as Soar
//! drops it. A few functions change [`Effects`] and still return an error, because Soar prints
//! a message and carries on (`dont-learn` of an identifier that is not a state).
//!
//! The functions live in one module per family: [`text`] (output and strings), [`control`]
//! (halting, waiting, the clock, input, commands), [`math`], [`sets`] (sizes and set
//! statistics over working memory), [`geometry`], [`random`] and [`memory`] (deep copies,
//! long-term identifiers, learning flags). `exec` is handled here, because it calls other
//! registered functions.

mod control;
mod geometry;
mod math;
mod memory;
mod random;
mod sets;
mod text;

#[cfg(test)]
mod tests;

use std::time::SystemTime;

use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use tern_compiler::symbols::Symbol;
use tern_compiler::{Arity, FunctionId, FunctionSignatures, FunctionUse};

use crate::symbols::SymbolTable;
use crate::wm::{Wme, WorkingMemory};

pub use random::SoarRandom;

/// What a call returns: a value, nothing, or an error message.
pub type Outcome = Result<Option<Symbol>, String>;

/// A function implemented in Rust by the engine.
pub type Builtin = fn(&mut RhsCall<'_>, &[Symbol]) -> Outcome;

/// A function registered by a program embedding Tern, called by `(exec name args...)` or
/// directly by name.
pub type UserFunction = Box<dyn FnMut(&mut SymbolTable, &[Symbol]) -> Outcome + Send>;

/// Runs one command line of the command interpreter for `(cmd ...)`: its reply, or its error.
pub type CommandHook = Box<dyn FnMut(&str) -> Result<String, String> + Send>;

/// Gives `(accept)` its next line of input, or `None` at the end of the input.
pub type LineSource = Box<dyn FnMut() -> Option<String> + Send>;

/// Tells `(timestamp)` the time.
pub type Clock = Box<dyn FnMut() -> SystemTime + Send>;

/// The number of `log` channels, Soar's `maxAgentTraces`.
pub const LOG_CHANNELS: usize = 100;

/// The number of trace settings `(trace level ...)` can test: levels 0 to 5.
pub const TRACE_SETTINGS: usize = 6;

/// Side effects of RHS functions that outlive the call, for the agent to act on.
pub struct Effects {
    /// Text written by `write` (and `trace`/`log` when enabled), not yet passed on.
    pub output: String,
    pub halt: bool,
    pub interrupt: bool,
    pub random: SoarRandom,
    /// `make-constant-symbol`'s counter: one for all prefixes, as in Soar.
    pub constant_counter: u64,
    /// States passed to `dont-learn` and `force-learn`, each once, newest last.
    pub dont_learn: Vec<Symbol>,
    pub force_learn: Vec<Symbol>,
    /// Counters of `(count name ...)`.
    pub counters: FxHashMap<String, u64>,
    /// WMEs made by `deep-copy`, to be added as preferences of the firing instantiation, with
    /// its support. The decision cycle drains the list after each firing.
    pub extra_wmes: Vec<(Symbol, Symbol, Symbol)>,
    /// Whether `write`, `trace` and `log` print at all (Soar's `output --agent-writes`).
    pub agent_writes: bool,
    /// The kernel trace settings `(trace level ...)` tests, by level: 1 decisions, 2 phases,
    /// 3 firings of user rules, 4 firings of default rules, 5 firings of chunks. Level 0 is
    /// never set. By default only decisions are traced, as at `watch 1`.
    pub trace_settings: [bool; TRACE_SETTINGS],
    /// The `log` channels 1 to [`LOG_CHANNELS`] (index 0 is channel 1); all off by default.
    pub log_channels: [bool; LOG_CHANNELS],
    /// The milliseconds `wait` asked for, summed. Tern never sleeps in an RHS function; whoever
    /// runs the agent may sleep this long and reset it.
    pub wait_milliseconds: u64,
    /// Where `(accept)` reads its lines; with none, `accept` returns nothing.
    pub accept_input: Option<LineSource>,
    /// The time `(timestamp)` shows; the system clock when unset.
    pub clock: Option<Clock>,
    /// The local time zone's offset from UTC in seconds, for `(timestamp)`. The runtime does
    /// not read the system's time zone; the command sets this.
    pub utc_offset_seconds: i64,
    /// Requests of `link-stm-to-ltm`: the identifier and the long-term identifier it is to be
    /// linked to, for semantic memory to check and carry out.
    pub lti_links: Vec<(Symbol, u64)>,
    /// The command interpreter `(cmd ...)` runs commands in; without one `cmd` fails.
    pub command_hook: Option<CommandHook>,
}

impl Default for Effects {
    fn default() -> Self {
        Effects::new()
    }
}

impl Effects {
    pub fn new() -> Effects {
        let mut trace_settings = [false; TRACE_SETTINGS];
        trace_settings[1] = true;
        Effects {
            output: String::new(),
            halt: false,
            interrupt: false,
            random: SoarRandom::default(),
            constant_counter: 1,
            dont_learn: Vec::new(),
            force_learn: Vec::new(),
            counters: FxHashMap::default(),
            extra_wmes: Vec::new(),
            agent_writes: true,
            trace_settings,
            log_channels: [false; LOG_CHANNELS],
            wait_milliseconds: 0,
            accept_input: None,
            clock: None,
            utc_offset_seconds: 0,
            lti_links: Vec::new(),
            command_hook: None,
        }
    }
}

impl std::fmt::Debug for Effects {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let enabled_channels: Vec<usize> =
            (1..=LOG_CHANNELS).filter(|&channel| self.log_channels[channel - 1]).collect();
        f.debug_struct("Effects")
            .field("output", &self.output)
            .field("halt", &self.halt)
            .field("interrupt", &self.interrupt)
            .field("random", &self.random)
            .field("constant_counter", &self.constant_counter)
            .field("dont_learn", &self.dont_learn)
            .field("force_learn", &self.force_learn)
            .field("counters", &self.counters)
            .field("extra_wmes", &self.extra_wmes)
            .field("agent_writes", &self.agent_writes)
            .field("trace_settings", &self.trace_settings)
            .field("log_channels_enabled", &enabled_channels)
            .field("wait_milliseconds", &self.wait_milliseconds)
            .field("accept_input", &self.accept_input.as_ref().map(|_| "set"))
            .field("clock", &self.clock.as_ref().map(|_| "set"))
            .field("utc_offset_seconds", &self.utc_offset_seconds)
            .field("lti_links", &self.lti_links)
            .field("command_hook", &self.command_hook.as_ref().map(|_| "set"))
            .finish()
    }
}

/// What a call can see and change.
pub struct RhsCall<'a> {
    pub symbols: &'a mut SymbolTable,
    pub memory: &'a WorkingMemory,
    pub effects: &'a mut Effects,
    /// The number of decision phases run so far, for `(dc)`.
    pub decisions: u64,
    /// The goal level new identifiers are made at (the firing's match goal).
    pub level: u32,
    /// The attributes of an identifier's slots in the order its slots were made, when the
    /// caller keeps slots (the agent does): `deep-copy` walks them newest first, as Soar does.
    pub slot_order: Option<&'a dyn Fn(Symbol) -> SmallVec<[Symbol; 8]>>,
}

impl std::fmt::Debug for RhsCall<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RhsCall").field("decisions", &self.decisions).finish_non_exhaustive()
    }
}

/// The attributes of the WMEs Soar keeps on a state outside its slots: the impasse structure
/// and `^io`. `size` does not count them and `deep-copy` does not copy the impasse ones.
const STATE_ARCHITECTURE_ATTRIBUTES: [&str; 10] = [
    "superstate",
    "type",
    "impasse",
    "attribute",
    "choices",
    "item",
    "item-count",
    "non-numeric",
    "non-numeric-count",
    "quiescence",
];

/// Which WMEs of an identifier [`RhsCall::slots`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SlotWmes {
    /// What Soar keeps in slots: not `^io` on a state.
    SlotsOnly,
    /// Slots and then input WMEs, as `deep-copy` walks them: `^io` comes last.
    WithInput,
}

/// The WMEs of one identifier and attribute, newest first, as a Soar slot holds them.
#[derive(Debug, Clone)]
pub(crate) struct Slot {
    pub attr: Symbol,
    pub wmes: Vec<Wme>,
}

impl RhsCall<'_> {
    /// The symbol's text as `write` and `concat` use it: no bars, floats as C's `%f`.
    pub fn text(&self, symbol: Symbol) -> String {
        let mut out = String::new();
        self.write_text(&mut out, symbol);
        out
    }

    /// Appends [`text`](Self::text) to `out`.
    pub fn write_text(&self, out: &mut String, symbol: Symbol) {
        self.symbols.write_text(out, symbol);
    }

    /// The symbol as messages show it (with bars where needed, floats as `%f`).
    pub fn display(&self, symbol: Symbol) -> String {
        self.symbols.display(symbol)
    }

    /// A string constant with this text: collectable, like every value a function makes.
    pub fn string(&mut self, text: &str) -> Symbol {
        self.symbols.constants.transient().symbol(text)
    }

    /// The WMEs of `id` grouped by attribute, newest slot first and newest WME first in each
    /// slot, as Soar walks an identifier's slots. Acceptable preferences are not in slots.
    ///
    /// Working memory does not record when a slot was made, so a slot's age is the time tag
    /// of its oldest WME. Nor does it tell input WMEs apart; on a state the WMEs Soar keeps
    /// outside slots are recognised by their attributes.
    pub(crate) fn slots(&self, id: Symbol, which: SlotWmes) -> Vec<Slot> {
        let is_goal = self.symbols.identifiers.is_goal(id);
        let mut slots: Vec<Slot> = Vec::new();
        let mut slot_of_attr: FxHashMap<Symbol, usize> = FxHashMap::default();
        let mut io = Vec::new();
        for wme_id in self.memory.of_id(id) {
            let wme = *self.memory.wme(wme_id);
            if wme.acceptable {
                continue;
            }
            if is_goal {
                match self.symbols.str_of(wme.attr) {
                    Some(name) if STATE_ARCHITECTURE_ATTRIBUTES.contains(&name) => continue,
                    Some("io") => {
                        io.push(wme);
                        continue;
                    }
                    _ => {}
                }
            }
            let index = *slot_of_attr.entry(wme.attr).or_insert_with(|| {
                slots.push(Slot { attr: wme.attr, wmes: Vec::new() });
                slots.len() - 1
            });
            slots[index].wmes.push(wme);
        }
        for slot in &mut slots {
            slot.wmes.sort_by_key(|wme| std::cmp::Reverse(wme.timetag));
        }
        // Newest slot first: by when the slot was made where that is known (WMEs outside
        // slots count as the oldest), else by the time tag of its oldest WME.
        let made: SmallVec<[Symbol; 8]> =
            self.slot_order.map(|order| order(id)).unwrap_or_default();
        slots.sort_by_key(|slot| {
            let rank = made.iter().position(|&attr| attr == slot.attr).map_or(0, |at| at + 1);
            let oldest = slot.wmes.iter().map(|wme| wme.timetag).min().unwrap_or(0);
            std::cmp::Reverse((rank, oldest))
        });
        if which == SlotWmes::WithInput && !io.is_empty() {
            io.sort_by_key(|wme| std::cmp::Reverse(wme.timetag));
            let attr = io[0].attr;
            slots.push(Slot { attr, wmes: io });
        }
        slots
    }

    /// The values of `id ^attr`, newest first, as Soar's `get_wmes_for_named_slot` finds
    /// them; none when `id` is not an identifier.
    pub(crate) fn values_of(&self, id: Symbol, attr: Symbol) -> Vec<Symbol> {
        if !id.is_identifier() {
            return Vec::new();
        }
        self.slots(id, SlotWmes::SlotsOnly)
            .into_iter()
            .find(|slot| slot.attr == attr)
            .map(|slot| slot.wmes.iter().map(|wme| wme.value).collect())
            .unwrap_or_default()
    }
}

/// A float as C's `%f` prints it: six decimals, `nan`, `-nan`, `inf` or `-inf`.
pub fn format_float_fixed(value: f64) -> String {
    if value.is_nan() {
        return if value.is_sign_negative() { "-nan".to_owned() } else { "nan".to_owned() };
    }
    if value.is_infinite() {
        return if value > 0.0 { "inf".to_owned() } else { "-inf".to_owned() };
    }
    format!("{value:.6}")
}

/// A float with 17 significant digits, as C's `%.17g` prints it (trailing zeros dropped, an
/// exponent below -4 or from 17 on), so that it reads back as the same float.
pub fn format_float_round_trip(value: f64) -> String {
    const PRECISION: i32 = 17;
    if !value.is_finite() {
        return format_float_fixed(value);
    }
    if value == 0.0 {
        return if value.is_sign_negative() { "-0".to_owned() } else { "0".to_owned() };
    }
    let scientific = format!("{:.*e}", (PRECISION - 1) as usize, value);
    let (mantissa, exponent) = scientific.split_once('e').unwrap_or((&scientific, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..PRECISION).contains(&exponent) {
        let decimals = (PRECISION - 1 - exponent) as usize;
        strip_trailing_zeros(&format!("{value:.decimals$}"))
    } else {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", strip_trailing_zeros(mantissa), exponent.abs())
    }
}

fn strip_trailing_zeros(number: &str) -> String {
    if !number.contains('.') {
        return number.to_owned();
    }
    number.trim_end_matches('0').trim_end_matches('.').to_owned()
}

enum Implementation {
    Builtin(Builtin),
    User(UserFunction),
    /// `exec`, which calls a user function by name.
    Exec,
}

/// The registered functions.
pub struct RhsFunctions {
    signatures: FunctionSignatures,
    implementations: Vec<Implementation>,
    by_name: FxHashMap<String, FunctionId>,
}

impl std::fmt::Debug for RhsFunctions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RhsFunctions").field("count", &self.implementations.len()).finish()
    }
}

impl Default for RhsFunctions {
    fn default() -> Self {
        RhsFunctions::new()
    }
}

impl RhsFunctions {
    /// The functions of Soar 9.6.3.
    pub fn new() -> RhsFunctions {
        let mut functions = RhsFunctions {
            signatures: FunctionSignatures::new(),
            implementations: Vec::new(),
            by_name: FxHashMap::default(),
        };
        text::register(&mut functions);
        control::register(&mut functions);
        math::register(&mut functions);
        sets::register(&mut functions);
        geometry::register(&mut functions);
        random::register(&mut functions);
        memory::register(&mut functions);
        functions.insert("exec", Arity::at_least(0), FunctionUse::EITHER, Implementation::Exec);
        // Soar's parser reads these as `(halt)` when nothing else is registered under them;
        // agents in the wild rely on it.
        functions.signatures.add_fallback("succeeded", "halt");
        functions.signatures.add_fallback("failed", "halt");
        functions
    }

    /// Registers an engine function.
    pub fn register_builtin(
        &mut self,
        name: &str,
        arity: Arity,
        usage: FunctionUse,
        function: Builtin,
    ) {
        self.insert(name, arity, usage, Implementation::Builtin(function));
    }

    /// Registers a function of the embedding program. It may be used as a value or an action.
    pub fn register_user(&mut self, name: &str, arity: Arity, function: UserFunction) {
        self.insert(name, arity, FunctionUse::EITHER, Implementation::User(function));
    }

    fn insert(
        &mut self,
        name: &str,
        arity: Arity,
        usage: FunctionUse,
        implementation: Implementation,
    ) {
        let id = self.signatures.register(name, arity, usage);
        if id.0 as usize == self.implementations.len() {
            self.implementations.push(implementation);
        } else {
            self.implementations[id.0 as usize] = implementation;
        }
        self.by_name.insert(name.to_owned(), id);
    }

    /// The signatures, for the compiler.
    pub fn signatures(&self) -> &FunctionSignatures {
        &self.signatures
    }

    pub fn lookup(&self, name: &str) -> Option<FunctionId> {
        self.signatures.lookup(name)
    }

    pub fn name(&self, id: FunctionId) -> &str {
        &self.signatures.signature(id).name
    }

    /// Calls a function. The compiler has checked the number of arguments when the rule
    /// loaded; a call that gets it wrong all the same is refused here rather than trusted.
    pub fn call(&mut self, id: FunctionId, call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
        let signature = self.signatures.signature(id);
        if !signature.arity.accepts(args.len()) {
            return Err(format!(
                "Error: function {} called with {} arguments (expected {})",
                signature.name,
                args.len(),
                signature.arity.describe()
            ));
        }
        match &mut self.implementations[id.0 as usize] {
            Implementation::Builtin(function) => function(call, args),
            Implementation::User(function) => function(call.symbols, args),
            Implementation::Exec => self.exec(call, args),
        }
    }

    /// Calls a user function by name, for `exec`.
    pub fn call_user(
        &mut self,
        name: &str,
        call: &mut RhsCall<'_>,
        args: &[Symbol],
    ) -> Option<Outcome> {
        let id = *self.by_name.get(name)?;
        match &mut self.implementations[id.0 as usize] {
            Implementation::User(function) => Some(function(call.symbols, args)),
            Implementation::Builtin(_) | Implementation::Exec => None,
        }
    }

    /// `(exec name args...)`: calls the user function `name` with one string argument, the
    /// plain text of the other arguments joined without spaces, as Soar's SML layer does. An
    /// unknown name gives Soar's error text as the value.
    fn exec(&mut self, call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
        let Some((&name, rest)) = args.split_first() else {
            return Err("exec should be followed by a function name".to_owned());
        };
        let name = call.text(name);
        let mut argument = String::new();
        for &arg in rest {
            call.write_text(&mut argument, arg);
        }
        let argument = call.string(&argument);
        match self.call_user(&name, call, &[argument]) {
            Some(outcome) => outcome,
            None => {
                let message =
                    format!("Error: Nobody was registered to implement rhs function {name}");
                Ok(Some(call.string(&message)))
            }
        }
    }
}

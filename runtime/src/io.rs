//! The input and output links as an environment sees them.
//!
//! In the input phase the environment adds and removes WMEs under `^io.input-link`; in the
//! output phase it reads what the agent put under `^io.output-link`. Everything goes through
//! these two views, so an environment never touches the rest of working memory.

use tern_compiler::symbols::Symbol;

use crate::agent::Agent;
use crate::agent::state::WmeOrigin;
use crate::wm::WmeId;

/// A value an environment puts on the input link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputValue<'a> {
    Symbol(&'a str),
    Int(i64),
    Float(f64),
    Identifier(Symbol),
}

/// A WME the environment added: its slot and its time tag. Slots are reused once a WME is
/// gone (and the agent's garbage collection removes the WMEs of an identifier nothing links
/// to, input WMEs included), time tags never are, so [`InputLink::remove`] removes only the
/// WME that was added.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct InputWme {
    pub wme: WmeId,
    pub timetag: u64,
}

/// What the environment may do in the input phase.
pub struct InputLink<'a> {
    agent: &'a mut Agent,
}

impl std::fmt::Debug for InputLink<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InputLink").finish_non_exhaustive()
    }
}

impl<'a> InputLink<'a> {
    pub(crate) fn new(agent: &'a mut Agent) -> InputLink<'a> {
        InputLink { agent }
    }

    /// The `^input-link` identifier.
    pub fn root(&self) -> Symbol {
        self.agent.io_links().expect("the top state has io links").input_link
    }

    /// A new identifier for an input object, named by `letter`.
    pub fn new_identifier(&mut self, letter: u8) -> Symbol {
        let letter = if letter.is_ascii_alphabetic() { letter } else { b'I' };
        self.agent.symbols.identifiers.make(letter, 1)
    }

    /// The symbol of a value. A constant made here is collectable: it lives while working
    /// memory (or a memory, or a rule) refers to it, so keep the value, not the symbol, from
    /// one input phase to the next.
    pub fn symbol(&mut self, value: InputValue<'_>) -> Symbol {
        let mut constants = self.agent.symbols.constants.transient();
        match value {
            InputValue::Symbol(text) => constants.symbol(text),
            InputValue::Int(value) => constants.integer(value),
            InputValue::Float(value) => constants.float(value),
            InputValue::Identifier(id) => id,
        }
    }

    /// Adds `(id ^attr value)`; `id` must be the input link or an identifier made with
    /// [`new_identifier`](Self::new_identifier).
    pub fn add(&mut self, id: Symbol, attr: &str, value: InputValue<'_>) -> InputWme {
        let attr = self.agent.symbols.constants.symbol(attr);
        let value = self.symbol(value);
        let wme = self.agent.add_wme(id, attr, value, false, WmeOrigin::Input);
        InputWme { wme, timetag: self.agent.memory.wme(wme).timetag }
    }

    /// Removes a WME the environment added, if it is still in working memory (the agent
    /// removes an input WME itself when its identifier becomes unreachable). A substate whose
    /// dependency set holds it (its persistent WMEs were derived from it) is removed with it,
    /// as Soar removes it.
    pub fn remove(&mut self, added: InputWme) {
        let wme = added.wme;
        let is_same = self.agent.memory.get(wme).is_some_and(|data| data.timetag == added.timetag);
        let is_input = self
            .agent
            .wme_info
            .get(wme.index())
            .copied()
            .flatten()
            .is_some_and(|info| info.origin == WmeOrigin::Input);
        if is_same && is_input {
            self.agent.remove_wme(wme);
            self.agent.check_dependency_set(wme);
        }
    }

    /// The WMEs of an identifier: (attribute, value) as text, for environments that diff.
    pub fn children(&self, id: Symbol) -> Vec<(WmeId, String, String)> {
        children(self.agent, id)
    }
}

/// What the environment may read in the output phase.
pub struct OutputLink<'a> {
    agent: &'a Agent,
}

impl std::fmt::Debug for OutputLink<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputLink").finish_non_exhaustive()
    }
}

impl<'a> OutputLink<'a> {
    pub(crate) fn new(agent: &'a Agent) -> OutputLink<'a> {
        OutputLink { agent }
    }

    /// The `^output-link` identifier.
    pub fn root(&self) -> Symbol {
        self.agent.io_links().expect("the top state has io links").output_link
    }

    /// The WMEs of an identifier as (WME, attribute text, value text).
    pub fn children(&self, id: Symbol) -> Vec<(WmeId, String, String)> {
        children(self.agent, id)
    }

    /// The value of a WME.
    pub fn value(&self, wme: WmeId) -> Symbol {
        self.agent.memory.wme(wme).value
    }

    /// The time tag of a WME: what tells it from a later WME in the same slot (slots are
    /// reused once a WME is gone, time tags never are).
    pub fn timetag(&self, wme: WmeId) -> u64 {
        self.agent.memory.wme(wme).timetag
    }
}

fn children(agent: &Agent, id: Symbol) -> Vec<(WmeId, String, String)> {
    let mut list: Vec<(WmeId, String, String)> = agent
        .memory
        .of_id(id)
        .filter(|&wme| !agent.is_being_removed(wme))
        .map(|wme| {
            let data = agent.memory.wme(wme);
            let mut attr = String::new();
            agent.symbols.write_text(&mut attr, data.attr);
            let mut value = String::new();
            agent.symbols.write_text(&mut value, data.value);
            (wme, attr, value)
        })
        .collect();
    list.reverse();
    list
}

impl Agent {
    /// The input link's operations for a command between runs (`wm add`, `wm remove`): what
    /// they add is input, as an environment's WMEs are, and goes when its identifier is no
    /// longer linked to a state.
    pub fn command_input(&mut self) -> InputLink<'_> {
        InputLink::new(self)
    }

    /// Whether a WME was made as input (by an environment or a command), so that a command
    /// may remove it.
    pub fn is_input_wme(&self, wme: WmeId) -> bool {
        self.wme_info
            .get(wme.index())
            .copied()
            .flatten()
            .is_some_and(|info| info.origin == WmeOrigin::Input)
    }

    /// Hands the changes commands made to working memory to the matcher now, as Soar's `wm
    /// add` and `wm remove` do, rather than at the next elaboration wave.
    pub fn apply_command_changes(&mut self) {
        // Soar's `wm add` and `wm remove` change working memory without tracing it.
        let level = self.settings.watch_level;
        self.settings.watch_level = level.min(3);
        self.do_buffered_changes();
        self.settings.watch_level = level;
    }
}

//! Long-term memories: semantic memory ([`smem`]), episodic memory ([`epmem`]), the SQLite
//! databases they are kept in ([`store`]), and the journal that keeps their writes whole when
//! a database fails ([`journal`]).
//!
//! The memories know nothing of the decision cycle: they take plain descriptions (a cue, an
//! episode's WMEs) and give plain answers (an LTI number, an episode's contents). The agent's
//! side (reading commands off working memory, putting results into it, recording episodes)
//! is `agent/long_term.rs`.
//!
//! Architecture invariant: [`store`] is the runtime's only file IO and its only user of
//! SQLite; `runtime/clippy.toml` forbids opening files or databases anywhere else.

pub mod epmem;
mod journal;
pub mod smem;
pub mod store;

use tern_compiler::symbols::{Constant, ConstantTable, Symbol};

use store::Stored;

/// A constant as the database stores it.
pub(crate) fn to_stored(constants: &ConstantTable, symbol: Symbol) -> Stored {
    match constants.get(symbol) {
        Some(Constant::Str(text)) => Stored::Str(text.to_string()),
        Some(Constant::Int(value)) => Stored::Int(*value),
        Some(Constant::Float(value)) => Stored::Float(*value),
        None => Stored::Str(String::new()),
    }
}

/// A stored constant as a symbol of this agent (an LTI reads as its number).
pub(crate) fn from_stored(constants: &mut ConstantTable, stored: &Stored) -> Symbol {
    match stored {
        Stored::Str(text) => constants.symbol(text),
        Stored::Int(value) => constants.integer(*value),
        Stored::Float(value) => constants.float(*value),
        Stored::Lti(number) => constants.integer(i64::try_from(*number).unwrap_or(i64::MAX)),
    }
}

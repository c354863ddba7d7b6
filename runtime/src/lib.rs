//! tern-runtime: working memory, the incremental Rete matcher, Soar's decision cycle,
//! chunking, and semantic and episodic memory.
//!
//! The runtime prints nothing: what happens is reported as values (match-set changes, trace
//! events) for the command to render. Its only file IO is the memory stores, behind one
//! module (`memory::store`).

pub mod agent;
pub mod io;
pub mod memory;
pub mod rete;
pub mod rhs;
pub mod symbols;
pub mod trace;
pub mod wm;

pub use agent::{Agent, Loaded, MemoryProbe, RunOutcome, RunUnit, Settings, StopReason};
pub use rete::{Context, MatchId, Matcher, Retraction, TokenId};
pub use symbols::{IdentifierTable, SymbolTable};
pub use wm::{Wme, WmeId, WorkingMemory};

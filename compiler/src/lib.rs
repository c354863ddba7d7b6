//! tern-compiler: from a production's syntax tree to checked rule IR, and from rule IR to the
//! structure of a shared Rete network.
//!
//! The compiler owns what a network *is* (nodes, tests, sharing, reference counts); the
//! runtime owns what a network *holds* (tokens, the contents of alpha memories) and runs it.
//! Like the grammar, this crate does no IO and prints nothing.
//!
//! The road of a rule: [`lower_production`] checks a `tern_grammar::ast::Production` and
//! lowers it to an [`ir::Rule`]; [`Network::add`] orders its conditions and adds its nodes,
//! sharing what other rules already built, and reports the new nodes so the runtime can fill
//! them from working memory; [`Network::excise`] takes a rule out again.

pub mod codes;
pub mod dump;
pub mod equivalence;
pub mod functions;
mod hash_index;
pub mod ir;
pub mod lower;
pub mod network;
pub mod order;
pub mod symbols;

pub use functions::{Arity, FunctionId, FunctionSignatures, FunctionUse};
pub use lower::{IdentifierResolver, LowerContext, Lowered, lower_production};
pub use network::{
    Added, AlphaMemId, CompiledProduction, Excised, Location, Network, NodeId, ProductionId, ROOT,
};
pub use symbols::{Constant, ConstantTable, Number, Symbol};

//! A Tern agent with its command interpreter, for every host that runs one.
//!
//! A [`Session`] owns an agent, sources rule files one item at a time, runs Soar's commands
//! with their names, aliases and prefixes, and reports what happens: replies and the rendered
//! trace to an output, diagnostics and failed commands to an error output. The `tern` command
//! (its `run` and its REPL) is one front end over it; the robot, which runs agents in the
//! simulated building, is another.
//!
//! The crate knows no command line and no terminal: which format to write, whether to colour
//! diagnostics and where the outputs go are the embedder's to say ([`SessionOptions`]).

mod commands;
mod loader;
mod session;
mod source;
mod trace_render;

pub use commands::{COMMANDS, CommandSpec, EXPANDING_ALIASES, Resolved, resolve};
pub use loader::{EmbeddedLoader, FileLoader, LoadedFile, Loader};
pub use session::{CommandError, Session};
pub use source::{SourceError, SourceText, diagnostic_json, read_source};
pub use trace_render::{
    OutputFormat, RenderingSink, SharedOutput, WatchCategories, WatchFilter, render_text,
};

/// How diagnostics are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorFormat {
    /// Rendered by ariadne, to the error output.
    #[default]
    Human,
    /// One JSON object per diagnostic and line, to the output.
    Json,
}

/// What a session's embedder decides about its reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SessionOptions {
    /// How the trace and the replies of commands are written.
    pub format: OutputFormat,
    /// How diagnostics are written.
    pub error_format: ErrorFormat,
    /// Whether rendered diagnostics are coloured (the embedder knows whether its error output
    /// is a terminal; the session does not ask).
    pub color: bool,
}

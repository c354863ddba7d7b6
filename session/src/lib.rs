//! A Tern agent with its command interpreter, for every host that runs one.
//!
//! A [`Session`] owns an agent, sources rule files one item at a time, runs Soar's commands
//! with their names, aliases and prefixes, and reports what happens: replies and the rendered
//! trace to an output, diagnostics and failed commands to an error output. The `tern` command
//! (its `run` and its REPL) is one front end over it; the robot, which runs agents in the
//! simulated building, is another.
//!
//! The crate knows no command line and no terminal: which format to write, whether to colour
//! diagnostics and where the outputs go are the embedder's to say ([`SessionOptions`],
//! [`Output`]). A session is `Send`, so that an experiment can run one a thread.
//!
//! A program that carries its rule files and reads the replies as values:
//!
//! ```
//! use std::path::Path;
//! use tern_session::{EmbeddedLoader, MemoryOutput, Session};
//!
//! static TREE: &[(&str, &str)] = &[
//!     ("hello/load.soar", "source rules.soar\n"),
//!     ("hello/rules.soar", "sp {hello (state <s> ^superstate nil) --> (write |hello|) (halt)}\n"),
//! ];
//! let memory = MemoryOutput::shared();
//! let mut session =
//!     Session::builder(memory.clone()).loader(EmbeddedLoader::new("stdlib", TREE)).build();
//! session.source_path(Path::new("hello/load.soar")).expect("the tree has the file");
//! assert!(session.execute_line("watch 0\nrun 1"));
//! assert!(session.agent().is_halted() && !session.had_errors());
//! let memory = memory.lock().unwrap();
//! let commands: Vec<&str> = memory.replies().iter().map(|reply| reply.command).collect();
//! assert_eq!(commands, ["source", "watch", "run"]);
//! ```

mod commands;
mod loader;
mod output;
mod process;
mod session;
mod source;
mod trace_render;

pub use commands::{
    Alias, Argument, Arity, COMMANDS, CommandSpec, OptionSpec, Resolved, Subcommand, command_spec,
    complete, resolve,
};
pub use loader::{EmbeddedLoader, FileLoader, LoadedFile, Loader};
pub use output::{
    MemoryOutput, Output, Reply, ReplyBody, SharedOutput, lock_output, shared_output,
};
pub use session::{CommandError, MAX_SOURCE_DEPTH, Session, SessionBuilder};
pub use source::{MAX_SOURCE_BYTES, SourceError, SourceText, diagnostic_json, read_source};
pub use trace_render::{
    OpenLine, OutputFormat, RenderingSink, WatchCategories, WatchFilter, render_text,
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

//! `tern run FILE...`: source rule files into one agent and execute their commands in order.
//!
//! Each file is sourced as Soar's `source` does (paths inside it are relative to it). The
//! trace and command replies go to stdout as they happen; diagnostics and command errors go to
//! stderr. With `--format json` both are JSON lines. With `--save-chunks FILE`, the chunks
//! learned by the end are written to FILE as source.
//!
//! Exit code: 0 when everything loaded and ran; 1 when a file or command had an error (the
//! good parts still ran); 3 when there was no error but a run was stopped by the goal stack
//! growing past `max-goal-depth`, or working memory past `max-wm-size` (a runaway agent). A
//! phase cut short at `max-elaborations` is a warning, as in Soar: the run goes on and the
//! exit code is not changed. (2 is `tern`'s own: a bad command line or an internal error.)
//!
//! At the end the long-term memories are closed, committing what they wrote, and the session
//! is handed back to the caller, which may leave it unfreed when the process exits.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use tern_runtime::StopReason;
use tern_session::{CommandError, Session, shared_output};

use crate::{GlobalOptions, OutputFormat};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Rule files to source, in order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// At the end, write every chunk learned to FILE as source (as `chunk --save` does), for
    /// another agent to load.
    #[arg(long, value_name = "FILE")]
    pub save_chunks: Option<PathBuf>,
}

/// Runs the files; the global `--format` decides how the trace and the replies are written.
/// The session is handed back with the exit code, its long-term memories closed (see
/// [`crate::Finished`]).
pub fn run(
    args: &RunArgs,
    format: OutputFormat,
    global: GlobalOptions,
) -> anyhow::Result<(ExitCode, Session)> {
    let output = shared_output(std::io::stdout());
    let errors = shared_output(std::io::stderr());
    let options = global.session_options(format, global.color.for_stderr());
    let mut session = Session::builder(output).options(options).errors(errors).build();
    for path in &args.files {
        if let Err(error) = session.source_path(path) {
            session.error(&error);
        }
    }
    let _ = std::io::stdout().flush();
    if let Some(path) = &args.save_chunks
        && let Err(error) = std::fs::write(path, session.agent().learned_rules_source())
    {
        let message = format!("--save-chunks: cannot write `{}`: {error}", path.display());
        session.error(&CommandError::Usage(message));
    }
    // Closing smem and epmem here commits what they wrote and reports a commit that fails,
    // which dropping them could not.
    if let Err(message) = session.close_long_term_memories() {
        session.error(&CommandError::Usage(message));
    }
    let runaway = session
        .runs()
        .iter()
        .any(|run| matches!(run.stop, StopReason::GoalDepth | StopReason::WorkingMemory));
    let code = if session.had_errors() {
        ExitCode::FAILURE
    } else if runaway {
        ExitCode::from(RUNAWAY)
    } else {
        ExitCode::SUCCESS
    };
    Ok((code, session))
}

/// The exit code of a run stopped at `max-goal-depth` or `max-wm-size`.
pub const RUNAWAY: u8 = 3;

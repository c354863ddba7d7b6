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
//! exit code is not changed. (2 is `tern`'s own: a bad command line, stdout that cannot be
//! written, or an internal error.) When stdout's reader goes away (a broken pipe), the run
//! stops and no more files are sourced (see [`crate::stdout`]).
//!
//! Ctrl-C (SIGINT) stops the run at the end of the current phase, which prints its summary
//! ("The run was interrupted."); nothing more is sourced, neither the rest of the file nor
//! the files after it, and `tern` exits 130 (128 + SIGINT, as a shell reports a command
//! ended by Ctrl-C), after closing the memories as at any other end.
//!
//! A file of rules that runs nothing (no `run`, `step` or other command that runs decisions)
//! only loads them: `tern` then says on stderr that no decision ran and how to ask for a run.
//! `--decisions N` runs N decisions after the files are sourced, and `--forever` runs until
//! the agent halts or is interrupted, as `run N` and `run --forever` at the end of the last
//! file would.
//!
//! At the end the long-term memories are closed, committing what they wrote, and the session
//! is handed back to the caller, which may leave it unfreed when the process exits.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use tern_runtime::StopReason;
use tern_session::{CommandError, Session, shared_output};

use crate::stdout::{OutputError, SessionStdout};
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
    /// After sourcing the files, run N decisions (as `run N` at the end of the last file).
    #[arg(long, value_name = "N", conflicts_with = "forever")]
    pub decisions: Option<u64>,
    /// After sourcing the files, run until the agent halts or Ctrl-C (as `run --forever`).
    #[arg(long)]
    pub forever: bool,
}

impl RunArgs {
    /// The `run` command the options ask for after the files, if any.
    fn run_after_sourcing(&self) -> Option<String> {
        match (self.decisions, self.forever) {
            (_, true) => Some("run --forever".to_owned()),
            (Some(decisions), false) => Some(format!("run {decisions}")),
            (None, false) => None,
        }
    }
}

/// Runs the files; the global `--format` decides how the trace and the replies are written.
/// The session is handed back with the exit code, its long-term memories closed (see
/// [`crate::Finished`]).
pub fn run(
    args: &RunArgs,
    format: OutputFormat,
    global: GlobalOptions,
) -> anyhow::Result<(ExitCode, Session)> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let mut stdout = SessionStdout::new(interrupt.clone());
    let output = shared_output(stdout.clone());
    let errors = shared_output(std::io::stderr());
    let options = global.session_options(format, global.color.for_stderr());
    let mut session = Session::builder(output).options(options).errors(errors).build();
    // A failed write to stdout raises the flag, which stops the run in progress; so does
    // Ctrl-C, which also raises the session's cancel flag, the one sign that it was pressed.
    session.agent_mut().set_interrupt_flag(Some(interrupt.clone()));
    let cancel = Arc::new(AtomicBool::new(false));
    session.set_cancel_flag(Some(cancel.clone()));
    crate::interrupt::raise_on_ctrl_c(vec![interrupt, cancel])?;
    for path in &args.files {
        if stdout.failed() || session.cancelled() {
            break;
        }
        if let Err(error) = session.source_path(path) {
            session.error(&error);
        }
    }
    let run_after = args.run_after_sourcing();
    if let Some(command) = &run_after
        && !stdout.failed()
        && !session.cancelled()
    {
        session.execute_line(command);
    }
    // Rules that were loaded and never run are what a newcomer meets; a file of commands
    // alone (`print`, `smem --add`) said what it did.
    let loaded_rules = session.agent().productions().count() > 0;
    if run_after.is_none()
        && loaded_rules
        && session.runs().is_empty()
        && !session.cancelled()
        && !stdout.failed()
    {
        eprintln!("{}", no_decision_note(&args.files));
    }
    let written = stdout.result();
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
    // A reader that went away ends the run quietly; any other failure to write is an error.
    if let Err(error @ OutputError::Failed(_)) = written {
        return Err(error.into());
    }
    let runaway = session.runs().iter().any(|run| {
        matches!(
            run.stop,
            StopReason::GoalDepth | StopReason::WorkingMemory | StopReason::ProcessMemory
        )
    });
    let code = if session.cancelled() {
        ExitCode::from(INTERRUPTED)
    } else if session.had_errors() {
        ExitCode::FAILURE
    } else if runaway {
        ExitCode::from(RUNAWAY)
    } else {
        ExitCode::SUCCESS
    };
    Ok((code, session))
}

/// What `tern run` says on stderr when the files ran no decision: they only loaded.
fn no_decision_note(files: &[PathBuf]) -> String {
    let named = match files {
        [file] => format!("`{}` has", file.display()),
        _ => "the files have".to_owned(),
    };
    format!(
        "note: no decision ran: {named} no `run` command; add `--decisions N` or `--forever` \
         to run the agent after sourcing"
    )
}

/// The exit code of a run stopped at `max-goal-depth` or `max-wm-size`.
pub const RUNAWAY: u8 = 3;

/// The exit code after Ctrl-C: 128 + SIGINT's number, as shells report it.
pub const INTERRUPTED: u8 = 130;

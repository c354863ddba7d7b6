//! The REPL: `tern` with no file, or `tern repl FILE...`.
//!
//! The core ([`Repl`]) takes lines and writes everything through the session's generic
//! outputs, so tests drive it with scripts and `tern repl < script` works the same way. A
//! line is executed as a piece of a rule file: commands with Soar's names, aliases and
//! prefixes, and `sp {...}` productions, which may run over several lines (the REPL waits
//! until the braces close). The line editor (rustyline, with history) is only the front end
//! in [`run_interactive`]; it completes a word with what the session's `complete` reads from
//! the command declarations. Ctrl-C during a run sets the agent's interrupt flag, which stops
//! the run at the end of the current phase and leaves the agent as it was, and the rest of
//! the line (or the file it sources) is skipped; Ctrl-C at the prompt drops the line being
//! typed.

use std::io::BufRead;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tern_session::{CommandError, Session, SharedOutput, SourceText, lock_output, shared_output};

use crate::stdout::{OutputError, SessionStdout};
use crate::{ColorChoice, GlobalOptions, OutputFormat};

/// The prompt, and the one shown while a production is still open.
pub const PROMPT: &str = "tern % ";
pub const CONTINUATION_PROMPT: &str = "  ... ";

#[derive(Debug, clap::Args)]
pub struct ReplArgs {
    /// Rule files to source before the first prompt.
    pub files: Vec<PathBuf>,
}

/// What a line did to the REPL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineOutcome {
    /// Executed (or an error was reported); ready for the next command.
    Done,
    /// Part of a production whose braces are still open.
    Continue,
    /// `exit` or `quit`.
    Quit,
}

/// The REPL core: a session and the input it is still collecting.
pub struct Repl {
    pub session: Session,
    /// Lines of an unfinished production.
    pending: String,
    interrupt: Arc<AtomicBool>,
    /// Raised by Ctrl-C with `interrupt`: the session sources no more of the line.
    cancel: Arc<AtomicBool>,
    lines_read: usize,
}

impl std::fmt::Debug for Repl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Repl").field("pending", &self.pending).finish_non_exhaustive()
    }
}

impl Repl {
    /// A REPL whose replies and trace go to `output` and whose errors go to `errors`.
    pub fn new(
        output: SharedOutput,
        errors: SharedOutput,
        format: OutputFormat,
        global: GlobalOptions,
    ) -> Repl {
        Repl::with_interrupt(output, errors, format, global, Arc::new(AtomicBool::new(false)))
    }

    /// A REPL whose runs stop when `interrupt` is raised, by Ctrl-C or by the caller.
    pub fn with_interrupt(
        output: SharedOutput,
        errors: SharedOutput,
        format: OutputFormat,
        global: GlobalOptions,
        interrupt: Arc<AtomicBool>,
    ) -> Repl {
        // The errors go to an output of the caller's, which may not be a terminal: only
        // `--color always` colours them.
        let options = global.session_options(format, global.color == ColorChoice::Always);
        let mut session = Session::new(output, options).with_errors(errors);
        session.agent_mut().set_interrupt_flag(Some(interrupt.clone()));
        let cancel = Arc::new(AtomicBool::new(false));
        session.set_cancel_flag(Some(cancel.clone()));
        Repl { session, pending: String::new(), interrupt, cancel, lines_read: 0 }
    }

    /// The flag Ctrl-C sets to interrupt a run.
    pub fn interrupt_flag(&self) -> Arc<AtomicBool> {
        self.interrupt.clone()
    }

    /// The prompt for the next line.
    pub fn prompt(&self) -> &'static str {
        if self.pending.is_empty() { PROMPT } else { CONTINUATION_PROMPT }
    }

    /// Drops a half-typed production (Ctrl-C at the prompt).
    pub fn cancel_pending(&mut self) {
        self.pending.clear();
    }

    /// Takes one line of input.
    pub fn feed_line(&mut self, line: &str) -> LineOutcome {
        self.lines_read += 1;
        if self.pending.is_empty() && matches!(line.trim(), "exit" | "quit") {
            return LineOutcome::Quit;
        }
        self.pending.push_str(line);
        self.pending.push('\n');
        if braces_open(&self.pending) {
            return LineOutcome::Continue;
        }
        let text = std::mem::take(&mut self.pending);
        // A Ctrl-C pressed while nothing ran must not stop the next run.
        self.interrupt.store(false, Ordering::SeqCst);
        self.cancel.store(false, Ordering::SeqCst);
        let source = SourceText { name: format!("<repl line {}>", self.lines_read), text };
        self.session.source_text(&source);
        LineOutcome::Done
    }

    /// Feeds every line of `input`; with `echo`, writes each prompt and line to the output
    /// first, so the output reads as a transcript of the session.
    pub fn run_reader<R: BufRead>(&mut self, input: R, echo: bool) {
        for line in input.lines() {
            let Ok(line) = line else { break };
            if echo {
                let prompt = self.prompt();
                lock_output(self.session.output()).write_text(&format!("{prompt}{line}\n"));
            }
            if self.feed_line(&line) == LineOutcome::Quit {
                return;
            }
        }
        if !self.pending.is_empty() {
            let text = std::mem::take(&mut self.pending);
            let source = SourceText { name: "<repl>".into(), text };
            self.session.source_text(&source);
        }
    }
}

/// Whether `text` has a `{` that is not closed yet, outside `|symbols|`, `"strings"` and
/// `#` comments (the rules the command splitter reads by).
fn braces_open(text: &str) -> bool {
    let mut depth: i64 = 0;
    let mut bar = false;
    let mut quote = false;
    let mut comment = false;
    let mut escaped = false;
    for byte in text.bytes() {
        if comment {
            comment = byte != b'\n';
            continue;
        }
        if escaped {
            escaped = false;
            continue;
        }
        match byte {
            b'\\' => escaped = true,
            b'|' if !quote => bar = !bar,
            b'"' if !bar => quote = !quote,
            b'#' if !bar && !quote && depth == 0 => comment = true,
            b'{' if !bar && !quote => depth += 1,
            b'}' if !bar && !quote => depth -= 1,
            _ => {}
        }
    }
    depth > 0
}

/// `tern` with no file and `tern repl FILE...`: sources the files, then reads commands from
/// the terminal with line editing and history, or from standard input when it is not a
/// terminal. At the end the long-term memories are closed and the session is handed back, as
/// `tern run` does.
pub fn run(
    args: &ReplArgs,
    format: OutputFormat,
    global: GlobalOptions,
) -> anyhow::Result<(ExitCode, Session)> {
    use std::io::IsTerminal;
    // A failed write to stdout raises the interrupt flag, which stops the run in progress.
    let interrupt = Arc::new(AtomicBool::new(false));
    let mut stdout = SessionStdout::new(interrupt.clone());
    let errors = shared_output(std::io::stderr());
    let mut repl =
        Repl::with_interrupt(shared_output(stdout.clone()), errors, format, global, interrupt);
    for path in &args.files {
        if let Err(error) = repl.session.source_path(path) {
            repl.session.error(&error);
        }
    }
    let editor = if std::io::stdin().is_terminal() {
        Some(run_interactive(&mut repl)?)
    } else {
        repl.run_reader(std::io::stdin().lock(), false);
        None
    };
    let written = stdout.result();
    if let Err(message) = repl.session.close_long_term_memories() {
        repl.session.error(&CommandError::Usage(message));
    }
    // The editor goes only now: dropping it puts back the SIGINT handler it found, and
    // Ctrl-C would have ended Tern in the middle of the memories' last commit.
    drop(editor);
    // A reader that went away ends the REPL quietly; any other failure to write is an error.
    if let Err(error @ OutputError::Failed(_)) = written {
        return Err(error.into());
    }
    let code = if repl.session.had_errors() && !std::io::stdin().is_terminal() {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    };
    Ok((code, repl.session))
}

type Editor = rustyline::Editor<Completion, rustyline::history::DefaultHistory>;

/// Tab completion: the session completes from its command declarations.
struct Completion;

impl rustyline::completion::Completer for Completion {
    type Candidate = String;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _: &rustyline::Context<'_>,
    ) -> rustyline::Result<(usize, Vec<String>)> {
        Ok(tern_session::complete(line.get(..pos).unwrap_or(line)))
    }
}

impl rustyline::hint::Hinter for Completion {
    type Hint = String;
}
impl rustyline::highlight::Highlighter for Completion {}
impl rustyline::validate::Validator for Completion {}
impl rustyline::Helper for Completion {}

/// The line editor in front of the core: prompts, editing, history in `~/.tern_history`,
/// Ctrl-C and Ctrl-D. The editor is handed back for the caller to drop last.
///
/// Input is queued, not dropped: the editor reads what the terminal has (a paste of several
/// lines, or lines typed while a run was busy, which waited in the terminal) and keeps what
/// lies past the line it returns for the next `readline` (rustyline's `buffer-redux`
/// feature, see the workspace manifest), so each line is executed in turn, and the lines of a
/// production pasted without bracketed paste are gathered by the core until its braces close.
fn run_interactive(repl: &mut Repl) -> anyhow::Result<Editor> {
    use rustyline::error::ReadlineError;
    let mut editor = Editor::new()?;
    editor.set_helper(Some(Completion));
    // While a run goes on the terminal is not in raw mode, so Ctrl-C arrives as a signal:
    // it only raises the agent's interrupt flag. At the prompt the editor reads it as a key.
    // The handler must be installed after the editor is made, which installs its own
    // (see crate::interrupt).
    crate::interrupt::raise_on_ctrl_c(vec![repl.interrupt_flag(), repl.cancel.clone()])?;
    let history = std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".tern_history"));
    if let Some(history) = &history {
        // No history yet is fine.
        let _ = editor.load_history(history);
    }
    println!(
        "Tern {}: `help` lists the commands, `exit` or Ctrl-D leaves.",
        env!("CARGO_PKG_VERSION")
    );
    loop {
        match editor.readline(repl.prompt()) {
            Ok(line) => {
                if !line.trim().is_empty() {
                    let _ = editor.add_history_entry(line.as_str());
                }
                if repl.feed_line(&line) == LineOutcome::Quit {
                    break;
                }
            }
            Err(ReadlineError::Interrupted) => repl.cancel_pending(),
            Err(ReadlineError::Eof) => break,
            Err(error) => return Err(error.into()),
        }
    }
    if let Some(history) = &history {
        // A history that cannot be saved is not worth failing the session for.
        let _ = editor.save_history(history);
    }
    Ok(editor)
}

#[cfg(test)]
mod tests {
    use super::braces_open;

    #[test]
    fn open_braces_wait_for_more_lines() {
        assert!(braces_open("sp {a\n"));
        assert!(!braces_open("sp {a (state <s>) --> (<s> ^x 1)}\n"));
        assert!(braces_open("sp {a (<s> ^x |}|)\n"));
        assert!(!braces_open("echo # {\n"));
        assert!(!braces_open("print s1\n"));
    }
}

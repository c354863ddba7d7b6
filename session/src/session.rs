//! The command interpreter: an agent and the Soar commands that drive it.
//!
//! `tern run` and the REPL both execute items through a [`Session`]: productions are added,
//! commands are run with Soar's names, aliases and options (see [`crate::commands`], one
//! method per command). Replies and the agent's trace go to one shared output as they happen
//! (Soar's command-line tool holds replies back until a sourced file is done; Tern does not);
//! diagnostics and command errors go to the error output, one line per error. A command that
//! fails is reported and the next one runs.
//!
//! With `--format json` every reply is one JSON object per line, like the trace: inspection
//! commands give their data (`{"command":"print","objects":[...]}`), the others their text
//! (`{"command":"srand","text":"..."}`).

use std::path::{Path, PathBuf};
use std::time::Duration;

use tern_grammar::ast::{Command, Item, Production};
use tern_runtime::{Agent, Loaded, RunOutcome};

use crate::commands::{CycleMaxima, CycleSample};
use crate::loader::{FileLoader, LoadedFile, Loader};
use crate::source::SourceText;
use crate::trace_render::{OutputFormat, RenderingSink, SharedOutput, WatchFilter, lock};
use crate::{ErrorFormat, SessionOptions};

/// Why a command failed. The message names what was wrong and what would be valid.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error("unknown command `{0}`; `help` lists the commands")]
    Unknown(String),
    #[error("`{word}` is ambiguous: it could be {candidates}")]
    Ambiguous { word: String, candidates: String },
    #[error("{0}")]
    Usage(String),
    #[error("{0}")]
    Source(#[from] crate::source::SourceError),
}

/// Counts kept while a top-level `source` runs, for its summary line.
#[derive(Debug, Default, Clone, Copy)]
struct SourceCounts {
    sourced: usize,
    excised: usize,
    ignored: usize,
}

/// An agent with its command interpreter.
pub struct Session {
    pub agent: Agent,
    pub(crate) output: SharedOutput,
    /// Where command errors and diagnostics go (stderr unless a caller says otherwise).
    pub(crate) errors: SharedOutput,
    /// The formats and colour the embedder chose.
    options: SessionOptions,
    /// Which trace categories are shown, shared with the rendering sink.
    pub(crate) watch: WatchFilter,
    /// Where `source` finds its files.
    loader: Box<dyn Loader>,
    /// The directories of the files being sourced, innermost last (as the loader gave them).
    directories: Vec<PathBuf>,
    counts: SourceCounts,
    /// How many texts `execute_line` has run, to name the next one.
    lines_executed: usize,
    /// Time spent running the agent, for `stats`.
    pub(crate) kernel_time: Duration,
    /// Per-decision-cycle samples for `stats --cycle` and `--cycle-csv`, while tracking
    /// (`stats --track`; off at the start, as in Soar).
    pub(crate) cycles: Vec<CycleSample>,
    pub(crate) tracking_cycles: bool,
    /// The largest cycles, for `stats --max`, always kept.
    pub(crate) maxima: CycleMaxima,
    /// The command being run, for JSON replies.
    pub(crate) current_command: &'static str,
    /// Whether any error (diagnostic or failed command) was reported.
    pub had_errors: bool,
    /// Every run's outcome, in order.
    pub runs: Vec<RunOutcome>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session").field("agent", &self.agent).finish_non_exhaustive()
    }
}

impl Session {
    /// A session whose trace is rendered to `output` in the options' format.
    pub fn new(output: SharedOutput, options: SessionOptions) -> Session {
        let watch = WatchFilter::default();
        let sink = Box::new(RenderingSink::new(output.clone(), options.format, watch.clone()));
        let mut session = Session::with_sink(output, sink, options);
        session.watch = watch;
        session
    }

    /// A session whose trace goes to `sink` instead of being rendered to the output.
    pub fn with_sink(
        output: SharedOutput,
        sink: Box<dyn tern_runtime::trace::TraceSink + Send>,
        options: SessionOptions,
    ) -> Session {
        let mut agent = Agent::new();
        agent.set_trace_sink(sink);
        agent.set_command_interpreter(Some(Box::new(crate::commands::rule_command)));
        Session {
            agent,
            output,
            errors: std::sync::Arc::new(std::sync::Mutex::new(std::io::stderr())),
            options,
            watch: WatchFilter::default(),
            loader: Box::new(FileLoader),
            directories: Vec::new(),
            counts: SourceCounts::default(),
            lines_executed: 0,
            kernel_time: Duration::ZERO,
            cycles: Vec::new(),
            tracking_cycles: false,
            maxima: CycleMaxima::default(),
            current_command: "source",
            had_errors: false,
            runs: Vec::new(),
        }
    }

    /// Sends command errors and diagnostics to `errors` instead of stderr.
    pub fn with_errors(mut self, errors: SharedOutput) -> Session {
        self.errors = errors;
        self
    }

    /// The output replies and the rendered trace go to.
    pub fn output(&self) -> &SharedOutput {
        &self.output
    }

    /// Writes a reply: the text itself, or with `--format json` a JSON line holding it.
    pub(crate) fn reply(&mut self, text: &str) {
        if self.options.format == OutputFormat::Json {
            if !text.is_empty() {
                let value = serde_json::json!({ "command": self.current_command, "text": text });
                self.write_output(&format!("{value}\n"));
            }
            return;
        }
        self.write_output(text);
    }

    /// Writes a reply that is data: its JSON line with `--format json`, else its text.
    pub(crate) fn reply_data(&mut self, json: serde_json::Value, text: impl FnOnce() -> String) {
        if self.options.format == OutputFormat::Json {
            let mut json = json;
            if let Some(object) = json.as_object_mut() {
                object.insert("command".into(), self.current_command.into());
            }
            self.write_output(&format!("{json}\n"));
        } else {
            let text = text();
            self.write_output(&text);
        }
    }

    fn write_output(&mut self, text: &str) {
        let mut output = lock(&self.output);
        // A closed output (a broken pipe) leaves nowhere to write to; carry on.
        let _ = output.write_all(text.as_bytes());
        let _ = output.flush();
    }

    /// Reports a failed command on one line of the error output.
    pub fn error(&mut self, error: &CommandError) {
        self.had_errors = true;
        let mut errors = lock(&self.errors);
        let _ = writeln!(errors, "error: {error}");
        let _ = errors.flush();
    }

    /// Reports diagnostics: rendered to the error output, or as JSON lines on the output with
    /// `--error-format json`.
    fn report(
        &mut self,
        diagnostics: &[tern_grammar::Diagnostic],
        source: &SourceText,
        renderer: &mut tern_grammar::Renderer<'_>,
    ) {
        if diagnostics.is_empty() {
            return;
        }
        match self.options.error_format {
            ErrorFormat::Human => {
                let text = renderer.render(diagnostics, self.options.color);
                let mut errors = lock(&self.errors);
                let _ = errors.write_all(text.as_bytes());
            }
            ErrorFormat::Json => {
                let lines: String = diagnostics
                    .iter()
                    .map(|d| format!("{}\n", crate::source::diagnostic_json(d, source)))
                    .collect();
                self.write_output(&lines);
            }
        }
    }

    /// Closes semantic and episodic memory's databases, committing what they wrote; they
    /// open again if the agent uses them after this. The error names each memory that failed.
    pub fn close_long_term_memories(&mut self) -> Result<(), String> {
        let memories = self.agent.memories_mut();
        let smem = memories.smem.disconnect();
        let epmem = memories.epmem.disconnect();
        let failures: Vec<String> =
            [smem, epmem].into_iter().filter_map(Result::err).map(|e| e.to_string()).collect();
        if failures.is_empty() { Ok(()) } else { Err(failures.join("; ")) }
    }

    // -----------------------------------------------------------------------------------------
    // Sourcing
    // -----------------------------------------------------------------------------------------

    /// Where `source` finds its files from now on (a [`FileLoader`] unless changed).
    pub fn set_loader(&mut self, loader: impl Loader + 'static) {
        self.loader = Box::new(loader);
    }

    /// Sources a file as Soar's `source` does: found by the session's loader, relative to the
    /// file sourcing it (at the top, as the loader takes it: for the [`FileLoader`], the
    /// working directory; for an [`crate::EmbeddedLoader`], the tree's root).
    pub fn source_path(&mut self, path: &Path) -> Result<(), CommandError> {
        let LoadedFile { source, directory } =
            self.loader.load(path, self.directories.last().map(PathBuf::as_path))?;
        let top_level = self.directories.is_empty();
        let excised_before = self.agent.stats().productions_excised;
        if top_level {
            self.counts = SourceCounts::default();
        }
        self.directories.push(directory);
        self.source_text(&source);
        self.directories.pop();
        if top_level {
            // Every production removed while the file was sourced: rules replaced by name and
            // justifications gone with their instantiations, as Soar counts them.
            self.counts.excised =
                (self.agent.stats().productions_excised - excised_before) as usize;
            let SourceCounts { sourced, excised, ignored } = self.counts;
            let mut summary =
                format!("Total: {sourced} {} sourced.", plural(sourced, "production"));
            if excised > 0 {
                summary.push_str(&format!(" {excised} {} excised.", plural(excised, "production")));
            }
            if ignored > 0 {
                summary.push_str(&format!(" {ignored} {} ignored.", plural(ignored, "production")));
            }
            self.current_command = "source";
            self.reply(&format!("\n{summary}\n"));
        }
        Ok(())
    }

    /// Executes a command line, or several items given as text (`watch 0`, `smem --add {...}`,
    /// `sp {...}`), as the items of a sourced file are executed: diagnostics and failed
    /// commands are reported, and the items after a failing one still run. Diagnostics name
    /// the text `<line N>`, N counting the texts executed this way. Returns whether it ran
    /// without an error.
    pub fn execute_line(&mut self, line: &str) -> bool {
        self.lines_executed += 1;
        let source =
            SourceText { name: format!("<line {}>", self.lines_executed), text: line.to_owned() };
        let errors_before = std::mem::replace(&mut self.had_errors, false);
        self.source_text(&source);
        let clean = !self.had_errors;
        self.had_errors |= errors_before;
        clean
    }

    /// Parses text and executes its items one at a time, as they are read (as Soar's `source`
    /// does); each item's diagnostics are reported before it runs, and good items still run
    /// when others have errors.
    pub fn source_text(&mut self, source: &SourceText) {
        let mut renderer = tern_grammar::Renderer::new(&source.name, &source.text);
        for (item, diagnostics) in tern_grammar::items(&source.text) {
            if diagnostics.iter().any(|d| d.is_error()) {
                self.had_errors = true;
            }
            self.report(&diagnostics, source, &mut renderer);
            if let Some(item) = item {
                self.execute_item(item, source, &mut renderer);
            }
        }
    }

    fn execute_item(
        &mut self,
        item: Item,
        source: &SourceText,
        renderer: &mut tern_grammar::Renderer<'_>,
    ) {
        match item {
            Item::Production(production) => {
                self.load_production(production, source, renderer);
            }
            Item::SmemAdd(add) => match crate::commands::memory::smem_add(&mut self.agent, &add) {
                Ok(reply) => self.reply(&reply),
                Err(error) => self.error(&error),
            },
            Item::Command(command) => {
                if let Err(error) = self.execute_command(&command) {
                    self.error(&error);
                }
            }
        }
    }

    fn load_production(
        &mut self,
        production: Production,
        source: &SourceText,
        renderer: &mut tern_grammar::Renderer<'_>,
    ) {
        let name = production.name.text.clone();
        let (loaded, diagnostics) = self.agent.add_production(production);
        if diagnostics.iter().any(|d| d.is_error()) {
            self.had_errors = true;
        }
        self.report(&diagnostics, source, renderer);
        match loaded {
            Loaded::Added { .. } => self.counts.sourced += 1,
            Loaded::Duplicate { of } => {
                self.counts.ignored += 1;
                self.reply(&format!("Ignoring {name} because it is a duplicate of {of}\n"));
            }
            Loaded::Rejected => {}
        }
    }

    // -----------------------------------------------------------------------------------------
    // Commands
    // -----------------------------------------------------------------------------------------

    /// Runs one command, by its name, one of Soar's aliases, or an unambiguous prefix.
    pub fn execute_command(&mut self, command: &Command) -> Result<(), CommandError> {
        let args: Vec<&str> = command.args.iter().map(|word| word.text.as_str()).collect();
        self.dispatch(&command.name.text, &args)
    }
}

fn plural(count: usize, noun: &str) -> String {
    if count == 1 { noun.to_owned() } else { format!("{noun}s") }
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::Session;
    use crate::{SessionOptions, SharedOutput, SourceText};

    fn assert_send<T: Send>() {}

    /// An experiment runs sessions on several threads: a session, its agent and its outputs
    /// move to another thread and run there.
    #[test]
    fn a_session_is_send() {
        assert_send::<Session>();
        let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
        let output: SharedOutput = buffer.clone();
        let mut session =
            Session::new(output.clone(), SessionOptions::default()).with_errors(output);
        let thread = std::thread::spawn(move || {
            let text = "sp {hello (state <s> ^superstate nil) --> (write |hello|) (halt)}\nrun\n";
            session.source_text(&SourceText { name: "<thread>".into(), text: text.into() });
            session.had_errors
        });
        assert!(matches!(thread.join(), Ok(false)), "the session ran without an error");
        let text = String::from_utf8(buffer.lock().expect("not poisoned").clone());
        assert!(text.is_ok_and(|text| text.contains("hello")), "the agent wrote on its thread");
    }
}

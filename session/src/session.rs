//! The command interpreter: an agent and the Soar commands that drive it.
//!
//! `tern run`, the REPL and the robot all execute items through a [`Session`]: productions
//! are added, commands are run with Soar's names, aliases and options (see
//! [`crate::commands`], one method per command), files are found by the session's
//! [`Loader`]. Each reply is a [`Reply`] handed to the session's output as it happens, in
//! order with the rendered trace (Soar's command-line tool holds replies back until a sourced
//! file is done; Tern does not); diagnostics and command errors go to the error output. A
//! command that fails is reported and the next one runs.
//!
//! In JSON format every reply is one JSON object per line, like the trace: inspection
//! commands give their data (`{"command":"print","objects":[...]}`), the others their text
//! (`{"command":"srand","text":"..."}`).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tern_grammar::ast::{Command, Item, Production};
use tern_runtime::trace::TraceSink;
use tern_runtime::{Agent, Loaded, RunOutcome};

use crate::commands::{CycleMaxima, CycleSample};
use crate::loader::{FileLoader, LoadedFile, Loader};
use crate::output::{Reply, SharedOutput, lock_output};
use crate::source::SourceText;
use crate::trace_render::{OpenLine, OutputFormat, RenderingSink, WatchFilter};
use crate::{ErrorFormat, SessionOptions};

/// Why a command failed. The message names what was wrong and what would be valid.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error(
        "unknown command `{name}`; {}`help` lists the commands",
        nearest.map(|near| format!("did you mean `{near}`? ")).unwrap_or_default()
    )]
    Unknown { name: String, nearest: Option<&'static str> },
    /// A Soar 9.6.3 command that Tern does not have.
    #[error("`{name}` is a Soar command that Tern does not provide ({instead})")]
    NotProvided { name: String, instead: String },
    #[error("`{word}` is ambiguous: it could be {candidates}")]
    Ambiguous { word: String, candidates: String },
    #[error("{0}")]
    Usage(String),
    #[error("{0}")]
    Source(#[from] crate::source::SourceError),
    /// A file sourced while it is already being sourced: the chain from its first `source`.
    #[error("`source` would loop: {chain}; the file is not sourced again")]
    SourceCycle { chain: String },
    /// Sources nested deeper than [`MAX_SOURCE_DEPTH`], which only a cycle whose paths are
    /// spelled differently each time (`../dir/a.soar`) reaches.
    #[error("`source` nests deeper than {MAX_SOURCE_DEPTH} files: {chain}; is there a cycle?")]
    SourceTooDeep { chain: String },
    /// A file stopped at a `source` that failed, as Soar stops it; the failure itself was
    /// reported first.
    #[error("`{file}` stopped at line {line}: the file it sources could not be sourced")]
    SourceStopped { file: String, line: usize },
}

/// How deep `source` may nest: a file sourcing one that sources another, and so on. A cycle
/// is refused as soon as a file comes round again; the limit stops those whose paths are
/// spelled differently each time, before the stack runs out. Real agents nest a few deep.
pub const MAX_SOURCE_DEPTH: usize = 100;

/// Counts kept while a top-level `source` runs, for its summary line.
#[derive(Debug, Default, Clone, Copy)]
struct SourceCounts {
    sourced: usize,
    excised: usize,
    ignored: usize,
}

/// An agent with its command interpreter. See the module's header.
pub struct Session {
    pub(crate) agent: Agent,
    /// Where replies and the rendered trace go, and errors unless `errors` is set.
    output: SharedOutput,
    /// Where command errors and diagnostics go, when not to the output's error side.
    errors: Option<SharedOutput>,
    /// The formats and colour the embedder chose.
    options: SessionOptions,
    /// Which trace categories are shown, shared with the rendering sink.
    pub(crate) watch: WatchFilter,
    /// Whether the rendered trace left the output's last line open, shared with the sink.
    open_line: OpenLine,
    /// Where `source` finds its files.
    loader: Box<dyn Loader>,
    /// The working directory of each file being sourced, innermost last: the file's own
    /// directory (as the loader gave it) until `cd` or `pushd` moves it.
    pub(crate) directories: Vec<PathBuf>,
    /// The working directory at the top, outside any file (`None`: where the loader starts).
    pub(crate) top_directory: Option<PathBuf>,
    /// The directories `pushd` left, most recent last.
    pub(crate) directory_stack: Vec<PathBuf>,
    /// The line of the `source` that failed in the text being sourced: the text stops there.
    failed_source: Option<usize>,
    /// The user's aliases (`alias NAME WORDS...`).
    pub(crate) aliases: std::collections::BTreeMap<String, Vec<String>>,
    /// Settings Soar has that Tern records without acting on them, by command and name.
    pub(crate) recorded: std::collections::BTreeMap<(&'static str, String), String>,
    /// The chunk `explain` is discussing (`explain chunk NAME`).
    pub(crate) explain_focus: Option<String>,
    /// The names of the files being sourced, innermost last, to refuse a cycle.
    sourcing: Vec<String>,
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
    /// The command being run, which its replies name.
    pub(crate) current_command: &'static str,
    /// Whether any error (diagnostic or failed command) was reported.
    had_errors: bool,
    /// Every run's outcome, in order.
    pub(crate) runs: Vec<RunOutcome>,
    /// Once raised, sourcing stops before the next item (see [`Session::set_cancel_flag`]).
    cancel: Option<Arc<AtomicBool>>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session").field("agent", &self.agent).finish_non_exhaustive()
    }
}

/// Builds a [`Session`] whose parts differ from [`Session::new`]'s: an error output of its
/// own, a trace sink instead of the rendered trace, a loader other than the disk.
pub struct SessionBuilder {
    output: SharedOutput,
    errors: Option<SharedOutput>,
    options: SessionOptions,
    sink: Option<Box<dyn TraceSink + Send>>,
    loader: Box<dyn Loader>,
}

impl std::fmt::Debug for SessionBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SessionBuilder").field("options", &self.options).finish_non_exhaustive()
    }
}

impl SessionBuilder {
    /// The formats and colour (the default: Soar's text, ariadne's reports, no colour).
    pub fn options(mut self, options: SessionOptions) -> SessionBuilder {
        self.options = options;
        self
    }

    /// Where command errors and diagnostics go (the default: the output's error side).
    pub fn errors(mut self, errors: SharedOutput) -> SessionBuilder {
        self.errors = Some(errors);
        self
    }

    /// Where the agent's trace events go, instead of being rendered to the output. `watch`
    /// still sets the agent's trace level; the categories it turns off are the sink's to drop.
    pub fn trace_sink(mut self, sink: Box<dyn TraceSink + Send>) -> SessionBuilder {
        self.sink = Some(sink);
        self
    }

    /// Where `source` finds its files (the default: a [`FileLoader`]).
    pub fn loader(mut self, loader: impl Loader + 'static) -> SessionBuilder {
        self.loader = Box::new(loader);
        self
    }

    pub fn build(self) -> Session {
        let SessionBuilder { output, errors, options, sink, loader } = self;
        let watch = WatchFilter::default();
        let open_line = OpenLine::default();
        let sink = sink.unwrap_or_else(|| {
            Box::new(
                RenderingSink::new(output.clone(), options.format, watch.clone())
                    .with_open_line(open_line.clone()),
            )
        });
        let mut agent = Agent::new();
        agent.set_trace_sink(sink);
        agent.set_command_interpreter(Some(Box::new(crate::commands::rule_command)));
        Session {
            agent,
            output,
            errors,
            options,
            watch,
            open_line,
            loader,
            directories: Vec::new(),
            top_directory: None,
            directory_stack: Vec::new(),
            failed_source: None,
            aliases: std::collections::BTreeMap::new(),
            recorded: std::collections::BTreeMap::new(),
            explain_focus: None,
            sourcing: Vec::new(),
            counts: SourceCounts::default(),
            lines_executed: 0,
            kernel_time: Duration::ZERO,
            cycles: Vec::new(),
            tracking_cycles: false,
            maxima: CycleMaxima::default(),
            current_command: "source",
            had_errors: false,
            runs: Vec::new(),
            cancel: None,
        }
    }
}

impl Session {
    /// A session that writes everything to `output`: replies, the trace rendered in the
    /// options' format, and errors; files are read from disk.
    pub fn new(output: SharedOutput, options: SessionOptions) -> Session {
        Session::builder(output).options(options).build()
    }

    /// A builder for a session that writes to `output`.
    pub fn builder(output: SharedOutput) -> SessionBuilder {
        SessionBuilder {
            output,
            errors: None,
            options: SessionOptions::default(),
            sink: None,
            loader: Box::new(FileLoader),
        }
    }

    /// Sends command errors and diagnostics to `errors` from now on.
    pub fn with_errors(mut self, errors: SharedOutput) -> Session {
        self.errors = Some(errors);
        self
    }

    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    pub fn agent_mut(&mut self) -> &mut Agent {
        &mut self.agent
    }

    /// A flag that, once raised, stops sourcing: the items after the one executing are
    /// skipped, in every file being sourced. The session never takes it down; `tern run`
    /// raises it on Ctrl-C, beside the agent's interrupt flag, so that the commands after an
    /// interrupted `run` do not start another.
    pub fn set_cancel_flag(&mut self, flag: Option<Arc<AtomicBool>>) {
        self.cancel = flag;
    }

    /// Whether the cancel flag is raised.
    pub fn cancelled(&self) -> bool {
        self.cancel.as_ref().is_some_and(|flag| flag.load(Ordering::SeqCst))
    }

    /// Whether any error (a diagnostic or a failed command) has been reported.
    pub fn had_errors(&self) -> bool {
        self.had_errors
    }

    /// What every run so far (`run`, `step`, ...) did, in order.
    pub fn runs(&self) -> &[RunOutcome] {
        &self.runs
    }

    pub fn options(&self) -> SessionOptions {
        self.options
    }

    /// The output replies and the rendered trace go to.
    pub fn output(&self) -> &SharedOutput {
        &self.output
    }

    /// Replies with text, for the command being run.
    pub(crate) fn reply(&mut self, text: &str) {
        self.reply_as(self.current_command, text);
    }

    /// Replies with text for `command`; an empty text is no reply.
    pub(crate) fn reply_as(&mut self, command: &'static str, text: &str) {
        if !text.is_empty() {
            self.deliver(Reply::text(command, text));
        }
    }

    /// Replies with data and the text that shows it, for the command being run.
    pub(crate) fn reply_data(&mut self, json: serde_json::Value, text: String) {
        self.deliver(Reply::data(self.current_command, json, text));
    }

    /// Hands a reply to the output. In Soar's text, a reply written after trace text that left
    /// its line open (`<=WM: ...` from `init-soar` at `watch 5`) starts on a line of its own.
    fn deliver(&mut self, reply: Reply) {
        let mut output = lock_output(&self.output);
        if self.options.format == OutputFormat::Text {
            let text = reply.as_text();
            if self.open_line.is_open() && !text.is_empty() && !text.starts_with('\n') {
                output.write_text("\n");
            }
            self.open_line.wrote(text);
        }
        output.reply(reply, self.options.format);
    }

    /// Writes to the error output.
    fn write_error(&self, text: &str) {
        lock_output(self.errors.as_ref().unwrap_or(&self.output)).write_error(text);
    }

    /// Reports a failed command on one line of the error output.
    pub fn error(&mut self, error: &CommandError) {
        self.had_errors = true;
        self.write_error(&format!("error: {error}\n"));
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
                self.write_error(&renderer.render(diagnostics, self.options.color))
            }
            ErrorFormat::Json => {
                let lines: String = diagnostics
                    .iter()
                    .map(|d| format!("{}\n", crate::source::diagnostic_json(d, source)))
                    .collect();
                lock_output(&self.output).write_text(&lines);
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
            self.loader.load(path, self.working_directory().as_deref())?;
        self.check_nesting(&source.name)?;
        let top_level = self.directories.is_empty();
        let excised_before = self.agent.stats().productions_excised;
        if top_level {
            self.counts = SourceCounts::default();
        }
        self.directories.push(directory);
        self.sourcing.push(source.name.clone());
        self.source_text(&source);
        let stopped = self.failed_source.take();
        self.sourcing.pop();
        self.directories.pop();
        if let Some(line) = stopped {
            return Err(CommandError::SourceStopped { file: source.name, line });
        }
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
            self.reply_as("source", &format!("\n{summary}\n"));
        }
        Ok(())
    }

    /// The working directory: the current file's (or where `cd` and `pushd` moved it), or the
    /// one at the top outside any file (`None` when nothing moved it: where the loader starts).
    pub(crate) fn working_directory(&self) -> Option<PathBuf> {
        self.directories.last().cloned().or_else(|| self.top_directory.clone())
    }

    /// Moves the working directory.
    pub(crate) fn set_working_directory(&mut self, directory: Option<PathBuf>) {
        match self.directories.last_mut() {
            Some(current) => *current = directory.unwrap_or_default(),
            None => self.top_directory = directory,
        }
    }

    pub(crate) fn loader(&self) -> &dyn Loader {
        self.loader.as_ref()
    }

    /// Refuses to source `name` when it is already being sourced (compared as paths, so
    /// `dir/./a.soar` is `dir/a.soar`), or when sources already nest [`MAX_SOURCE_DEPTH`] deep.
    fn check_nesting(&self, name: &str) -> Result<(), CommandError> {
        let quoted = |names: &[String]| {
            names.iter().map(|name| format!("`{name}`")).collect::<Vec<_>>().join(" sources ")
        };
        if let Some(first) =
            self.sourcing.iter().position(|open| Path::new(open) == Path::new(name))
        {
            let chain = quoted(&self.sourcing[first..]);
            return Err(CommandError::SourceCycle { chain: format!("{chain} sources `{name}`") });
        }
        if self.sourcing.len() >= MAX_SOURCE_DEPTH {
            // The outermost file and the innermost two are enough to find the loop.
            let innermost = &self.sourcing[self.sourcing.len() - 2..];
            let chain = format!(
                "`{}` sources ... {} sources `{name}`",
                self.sourcing[0],
                quoted(innermost)
            );
            return Err(CommandError::SourceTooDeep { chain });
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
            if self.cancelled() {
                break;
            }
            if diagnostics.iter().any(|d| d.is_error()) {
                self.had_errors = true;
            }
            self.report(&diagnostics, source, &mut renderer);
            if let Some(item) = item {
                self.execute_item(item, source, &mut renderer);
            }
            if self.failed_source.is_some() {
                // A failed `source` stops the text that ran it, as in Soar.
                break;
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
                Ok(reply) => self.reply_as("smem", &reply),
                Err(error) => self.error(&error),
            },
            Item::Command(command) => {
                if let Err(error) = self.execute_command(&command) {
                    self.error(&error);
                    let sources = self.resolve_word(&command.name.text).is_ok_and(|resolved| {
                        resolved.spec.name == "source" || resolved.spec.name == "load"
                    });
                    if sources && !self.sourcing.is_empty() {
                        let (line, _) =
                            tern_grammar::line_and_column(&source.text, command.span.start);
                        self.failed_source = Some(line);
                    }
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
                self.reply_as(
                    "sp",
                    &format!("Ignoring {name} because it is a duplicate of {of}\n"),
                );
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

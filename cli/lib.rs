//! The `tern` command as a library, so that the end-to-end tests under `tests/` can drive the
//! same code the binary runs.
//!
//! Each subcommand lives in its own module; this file holds the argument types shared by all
//! of them and the dispatch.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use tern_session::{Session, SessionOptions};

pub mod bench_cmd;
pub mod chat_cmd;
pub mod check;
pub mod compile_cmd;
pub mod experiment_cmd;
pub mod interrupt;
pub mod language_cmd;
pub mod repl;
pub mod robot_cmd;
pub mod run_cmd;
pub mod source_files;
pub mod stdout;
pub mod world_cmd;

/// Tern: a Soar-compatible cognitive architecture.
#[derive(Debug, Parser)]
#[command(name = "tern", version, about)]
pub struct Cli {
    /// When to colour diagnostics and output.
    #[arg(long, global = true, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
    /// How diagnostics are written: rendered text or one JSON object per line.
    #[arg(long, global = true, value_enum, default_value_t = ErrorFormat::Human)]
    pub error_format: ErrorFormat,
    /// How the agent trace and the replies of commands are written: Soar's text, or one
    /// JSON object per event or reply and line.
    #[arg(long, global = true, value_enum, default_value_t = OutputFormat::Text)]
    pub format: OutputFormat,
    /// Without a subcommand, `tern` starts the REPL.
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Time the decision cycle on benchmark agents and print decisions per second.
    Bench(bench_cmd::BenchArgs),
    /// Parse rule files and report every problem found.
    Check(check::CheckArgs),
    /// Check rule files, build their Rete network, and print it as text or DOT.
    Compile(compile_cmd::CompileArgs),
    /// Source rule files into an agent and run their commands.
    Run(run_cmd::RunArgs),
    /// Source rule files, then read commands at a prompt (also from a pipe).
    Repl(repl::ReplArgs),
    /// The simulated building: show a map, validate a map file.
    #[command(subcommand)]
    World(world_cmd::WorldCommand),
    /// The robot agent: find objects and people in the building by the standard library.
    #[command(subcommand)]
    Robot(robot_cmd::RobotCommand),
    /// Talk to the robot: the instructor's sentences in, the robot's answers and actions out.
    Chat(chat_cmd::ChatArgs),
    /// The paper's experiments, over many seeds, with tables and figures.
    #[command(subcommand)]
    Experiment(experiment_cmd::ExperimentCommand),
    /// The instructor's English: parse sentences into the frames the robot receives.
    #[command(subcommand)]
    Language(language_cmd::LanguageCommand),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

impl ColorChoice {
    /// Whether to colour text written to stderr.
    pub fn for_stderr(self) -> bool {
        use std::io::IsTerminal;
        match self {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => std::io::stderr().is_terminal(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ErrorFormat {
    Human,
    Json,
}

impl From<ErrorFormat> for tern_session::ErrorFormat {
    fn from(format: ErrorFormat) -> tern_session::ErrorFormat {
        match format {
            ErrorFormat::Human => tern_session::ErrorFormat::Human,
            ErrorFormat::Json => tern_session::ErrorFormat::Json,
        }
    }
}

/// `--format`: how the trace and the replies of commands are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OutputFormat {
    /// Soar's text.
    Text,
    /// One JSON object per event or reply, one per line.
    Json,
}

impl From<OutputFormat> for tern_session::OutputFormat {
    fn from(format: OutputFormat) -> tern_session::OutputFormat {
        match format {
            OutputFormat::Text => tern_session::OutputFormat::Text,
            OutputFormat::Json => tern_session::OutputFormat::Json,
        }
    }
}

/// Global options every subcommand sees.
#[derive(Debug, Clone, Copy)]
pub struct GlobalOptions {
    pub color: ColorChoice,
    pub error_format: ErrorFormat,
}

impl GlobalOptions {
    /// What a session writing in `format` is told, its diagnostics coloured if `color` says
    /// so for where they go.
    pub fn session_options(self, format: OutputFormat, color: bool) -> SessionOptions {
        SessionOptions { format: format.into(), error_format: self.error_format.into(), color }
    }
}

/// What an invocation leaves: its exit code and, for `tern run` and the REPL, the session with
/// its agent.
///
/// Every file the session wrote is complete and its long-term memories are closed, so a
/// caller about to exit may leave the session to the operating system instead of freeing
/// it: for an agent of 100,000 rules, freeing takes a fifth of the whole run.
#[derive(Debug)]
pub struct Finished {
    pub code: ExitCode,
    pub session: Option<Session>,
}

/// Runs one invocation of the command, handing back what it leaves.
pub fn finish(cli: Cli) -> anyhow::Result<Finished> {
    let global = GlobalOptions { color: cli.color, error_format: cli.error_format };
    let format = cli.format;
    let with_session = |(code, session)| Finished { code, session: Some(session) };
    let code = match cli.command {
        None => {
            return repl::run(&repl::ReplArgs { files: Vec::new() }, format, global)
                .map(with_session);
        }
        Some(Command::Repl(args)) => return repl::run(&args, format, global).map(with_session),
        Some(Command::Run(args)) => return run_cmd::run(&args, format, global).map(with_session),
        Some(Command::Bench(args)) => bench_cmd::run(&args, global)?,
        Some(Command::Check(args)) => check::run(&args, global)?,
        Some(Command::Compile(args)) => compile_cmd::run(&args, global)?,
        Some(Command::World(command)) => world_cmd::run(command, global)?,
        Some(Command::Robot(command)) => robot_cmd::run(command, global)?,
        Some(Command::Chat(args)) => chat_cmd::run(&args, global)?,
        Some(Command::Experiment(command)) => experiment_cmd::run(command, global)?,
        Some(Command::Language(command)) => language_cmd::run(command, format, global)?,
    };
    Ok(Finished { code, session: None })
}

//! `tern chat`: the instructor talks to the robot in typed English.
//!
//! The robot starts as for `tern robot` (the standard library, the default building or
//! `--map`) and looks around; then each line the instructor types goes to the robot as a
//! message (`RobotState::tell`: parsed by tern-language into a frame on the input link), and
//! the agent runs until it waits for the instructor again: it is idle, or it asked a question,
//! or the decision limit (`--max-decisions`) stopped a runaway. What the robot says is printed
//! as `R: ...`, each action as it starts and ends, with the simulated time. A sentence that
//! does not parse is answered at once with the parser's message, which names the word. A line
//! that starts with `:` is a command of the REPL for the agent (`:print s1`, `:matches NAME`,
//! `:run 10`).
//!
//! `--script FILE` reads the instructor's lines from a file instead, one a line (`I: ` before
//! one is optional; `#` starts a comment line), echoes each as `I: ...`, and checks the lines
//! `R: TEXT`: the robot's next utterance must be TEXT. The transcript is deterministic for a
//! seed. Exit codes: 0, 1 when the robot did not say what the script expects, 2 for a bad
//! map, scenario or file.

use std::collections::VecDeque;
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use tern_robot::{Event, Pause, RobotSession};

use crate::GlobalOptions;
use crate::robot_cmd::{self, Printer, WorldArgs};
use crate::stdout::OutputError;

#[derive(Debug, clap::Args)]
pub struct ChatArgs {
    /// A scripted dialogue: one instructor line a line, `R: TEXT` for what the robot must say.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    #[command(flatten)]
    pub world: WorldArgs,
}

pub fn run(args: &ChatArgs, _global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let result = chat(args);
    result.or_else(|error| {
        if error.downcast_ref::<OutputError>().is_some() {
            return Err(error);
        }
        eprintln!("error: {error:#}");
        Ok(ExitCode::from(2))
    })
}

fn chat(args: &ChatArgs) -> anyhow::Result<ExitCode> {
    let options = robot_cmd::options(&args.world)?;
    let script = match &args.script {
        Some(path) => Some(
            std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?,
        ),
        None => None,
    };
    let (robot, printer) = robot_cmd::start(&options)?;
    robot.robot().lock().live_instructor = true;
    let mut chat = Chat { robot, printer, heard: VecDeque::new(), halted: false };
    // The robot looks around before the instructor says anything.
    chat.run();
    let code = match script {
        Some(text) => chat.script(&text, args.script.as_deref().unwrap_or("script".as_ref()))?,
        None => chat.interactive()?,
    };
    chat.printer.result()?;
    robot_cmd::picture(&chat.robot, args.world.picture.as_deref())?;
    Ok(code)
}

/// A robot in conversation, and what it said that a script has not checked yet.
struct Chat {
    robot: RobotSession,
    printer: Printer,
    heard: VecDeque<String>,
    halted: bool,
}

impl Chat {
    /// Runs the agent until it waits for the instructor, printing what it does.
    fn run(&mut self) {
        if self.halted {
            return;
        }
        let limit = self.robot.max_decisions();
        let printer = &mut self.printer;
        let heard = &mut self.heard;
        let (pause, decisions) = self.robot.run_until_waiting(limit, |events| {
            for event in events {
                print_event(printer, heard, event);
            }
        });
        match pause {
            Pause::Quiescent | Pause::Question => {}
            Pause::Limit => self.printer.line(&format!(
                "(the robot was stopped after {decisions} decisions without waiting for you)"
            )),
            Pause::Halted => {
                self.printer.line("(the agent halted)");
                self.halted = true;
            }
        }
    }

    /// One line of the instructor's: a sentence for the robot, or a `:` command.
    fn instructor(&mut self, line: &str, echo: bool) {
        let line = line.trim();
        if line.is_empty() {
            return;
        }
        if let Some(command) = line.strip_prefix(':') {
            self.robot.session.execute_line(command);
            return;
        }
        if echo {
            self.printer.line(&format!("I: {line}"));
        }
        let told = self.robot.robot().lock().tell(line);
        match told {
            Ok(_) => self.run(),
            Err(reply) => {
                self.printer.line(&format!("R: {reply}"));
                self.heard.push_back(reply);
            }
        }
    }

    fn script(&mut self, text: &str, path: &std::path::Path) -> anyhow::Result<ExitCode> {
        for (index, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if let Some(expected) = line.strip_prefix("R:") {
                let expected = expected.trim();
                match self.heard.pop_front() {
                    Some(said) if said == expected => continue,
                    said => {
                        self.printer.result()?;
                        let said = said.map_or("nothing".to_owned(), |said| format!("`{said}`"));
                        eprintln!(
                            "error: {}:{}: the robot was to say `{expected}`, and said {said}",
                            path.display(),
                            index + 1
                        );
                        return Ok(ExitCode::from(1));
                    }
                }
            }
            let line = line.strip_prefix("I:").unwrap_or(line);
            self.heard.clear();
            self.instructor(line, true);
            self.printer.result()?;
        }
        Ok(ExitCode::SUCCESS)
    }

    fn interactive(&mut self) -> anyhow::Result<ExitCode> {
        let stdin = std::io::stdin();
        let prompt = stdin.is_terminal();
        loop {
            if prompt {
                crate::stdout::write("I: ")?;
            }
            let mut line = String::new();
            if stdin.lock().read_line(&mut line)? == 0 {
                break;
            }
            let line = line.trim();
            if matches!(line, ":quit" | ":exit") {
                break;
            }
            self.instructor(line, !prompt);
            self.heard.clear();
            self.printer.result()?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// Prints one event: what the robot says as `R: ...` (to someone else than the instructor as
/// `R to bob: ...`, with their answer), its actions with the time.
fn print_event(printer: &mut Printer, heard: &mut VecDeque<String>, event: &Event) {
    match event {
        Event::Said { to, text, .. } | Event::Asked { to, question: text, .. } => {
            if to == "instructor" {
                printer.line(&format!("R: {text}"));
                heard.push_back(text.clone());
            } else {
                printer.line(&format!("R to {to}: {text}"));
            }
            if let Event::Asked { to, answer: Some(answer), .. } = event {
                printer.line(&format!("{to}: {answer}"));
            }
        }
        // Saying something is shown as the `R:` line alone (a say that fails is shown).
        Event::Started { text, .. }
        | Event::Ended { text, status: tern_world::ActionStatus::Success, .. }
            if text.starts_with("say ") => {}
        other => {
            if let Some(line) = robot_cmd::action_line(other) {
                printer.line(&line);
            }
        }
    }
}

//! Running the agent and changing its settings: `run`, `step`, `init`, `watch`, `soar`,
//! `decide`, `srand`, `source`, `echo`, `chunk`.

use std::path::Path;
use std::time::Instant;

use tern_runtime::agent::SelectionPolicy;
use tern_runtime::trace::Phase;
use tern_runtime::{RunOutcome, RunUnit, Settings, StopReason};

use super::stats::CycleSample;
use super::{flag, parse_options, valued};
use crate::session::{CommandError, Session};
use crate::trace_render::WatchCategories;

/// What `watch LEVEL` replies, level by level (Soar's texts).
const LEVEL_TEXTS: [&str; 6] = [
    "Trace level 0 enabled:  All trace messages disabled.",
    "Trace level 1 enabled:  Decision cycles, state creation and operator selection",
    "Trace level 2 enabled:  All phases, state removals caused by operator selection\n                        or a GDS violation, and any learning issues detected",
    "Trace level 3 enabled:  All rule firings",
    "Trace level 4 enabled:  Working memory element additions and removals",
    "Trace level 5 enabled: Preferences",
];

impl Session {
    pub(crate) fn run_command(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let mut unit = RunUnit::Decisions;
        let mut count: Option<u64> = None;
        let mut forever = false;
        for &arg in args {
            match arg {
                "-d" | "--decision" | "--decisions" => unit = RunUnit::Decisions,
                "-e" | "--elaboration" | "--elaborations" => unit = RunUnit::Elaborations,
                "-p" | "--phase" | "--phases" => unit = RunUnit::Phases,
                "-o" | "--output" => unit = RunUnit::Outputs,
                "-f" | "--forever" => forever = true,
                number => {
                    let value: u64 = number.parse().map_err(|_| {
                        CommandError::Usage(format!(
                            "run: `{number}` is not a count or an option; valid: N -d -e -p -o -f"
                        ))
                    })?;
                    count = Some(value);
                }
            }
        }
        if count.is_none() && !forever && unit != RunUnit::Decisions {
            count = Some(1);
        }
        let outcome = self.run_agent(unit, if forever { None } else { count });
        self.reply_run(outcome);
        Ok(())
    }

    /// `step`: one decision cycle, as `run -d 1`.
    pub(crate) fn step(&mut self, args: &[&str]) -> Result<(), CommandError> {
        if !args.is_empty() {
            return Err(CommandError::Usage(
                "usage: step (one decision cycle; use `run N` for more)".into(),
            ));
        }
        let outcome = self.run_agent(RunUnit::Decisions, Some(1));
        self.reply_run(outcome);
        Ok(())
    }

    /// Runs the agent and records what `stats` needs: a run of N decisions is run as N runs of
    /// one decision, which ends exactly where the single run would (each stops before the stop
    /// phase), with a sample after each for the maxima and, while tracking, the cycle table.
    pub(crate) fn run_agent(&mut self, unit: RunUnit, count: Option<u64>) -> RunOutcome {
        let started = Instant::now();
        let outcome = match (unit, count) {
            (RunUnit::Decisions, Some(count)) if count > 0 => self.run_sampled(Some(count)),
            (_, None) => self.run_sampled(None),
            _ => self.agent.run(unit, count),
        };
        self.kernel_time += started.elapsed();
        self.runs.push(outcome);
        // A memory's database failed: said once, on the error output, and the run is an error.
        for failure in self.agent.take_store_failures() {
            self.error(&CommandError::Usage(failure.to_string()));
        }
        outcome
    }

    fn run_sampled(&mut self, count: Option<u64>) -> RunOutcome {
        let cycle_before = self.agent.decision_cycle();
        let start_cycle = if cycle_before > 1 { cycle_before } else { 0 };
        let stats = self.agent.stats().clone();
        let mut stop = StopReason::Completed;
        let mut done = 0;
        while count.is_none_or(|count| done < count) {
            let before = self.agent.stats().clone();
            let cycle = self.agent.decision_cycle();
            let started = Instant::now();
            let outcome = self.agent.run(RunUnit::Decisions, Some(1));
            let elapsed = started.elapsed();
            let after = self.agent.stats();
            let sample = CycleSample {
                cycle,
                seconds: elapsed.as_secs_f64(),
                firings: after.firings - before.firings,
                wme_changes: (after.wme_additions + after.wme_removals)
                    - (before.wme_additions + before.wme_removals),
                wm_size: self.agent.memory().len() as u64,
            };
            self.maxima.record(sample);
            if self.tracking_cycles {
                self.cycles.push(sample);
            }
            done += 1;
            if outcome.stop != StopReason::Completed {
                stop = outcome.stop;
                break;
            }
        }
        let after = self.agent.stats();
        RunOutcome {
            decisions: self.agent.decision_cycle() - start_cycle,
            firings: after.firings - stats.firings,
            chunks: after.chunks_made - stats.chunks_made,
            stop,
        }
    }

    fn reply_run(&mut self, outcome: RunOutcome) {
        let mut text = format!(
            "\n--> {} decision {} executed. ",
            outcome.decisions,
            // Soar's singular covers 0 too ("0 decision cycle executed.").
            if outcome.decisions > 1 { "cycles" } else { "cycle" }
        );
        match outcome.firings {
            0 => text.push_str("No rules fired."),
            1 => text.push_str("1 rule fired."),
            n => text.push_str(&format!("{n} rules fired.")),
        }
        match outcome.chunks {
            0 => {}
            1 => text.push_str(" 1 new rule learned."),
            n => text.push_str(&format!(" {n} new rules learned.")),
        }
        let stop = match outcome.stop {
            StopReason::Halted => {
                text.push_str("\nAn agent halted during the run.");
                "halted"
            }
            StopReason::AlreadyHalted => {
                text.push_str("\nThe agent has halted; use `init` before running it again.");
                "already-halted"
            }
            StopReason::Interrupted => {
                text.push_str("\nThe run was interrupted.");
                "interrupted"
            }
            StopReason::GoalDepth => {
                text.push_str("\nThe run stopped: the goal stack is too deep.");
                "goal-depth"
            }
            StopReason::WorkingMemory => {
                text.push_str("\nThe run stopped: working memory is larger than max-wm-size.");
                "working-memory"
            }
            StopReason::ProcessMemory => {
                text.push_str("\nThe run stopped: the process uses more memory than max-memory.");
                "process-memory"
            }
            StopReason::MemoryStore => {
                text.push_str("\nThe run stopped: a long-term memory's database failed.");
                "memory-store"
            }
            StopReason::Completed => "completed",
        };
        text.push('\n');
        let json = serde_json::json!({
            "decisions": outcome.decisions,
            "firings": outcome.firings,
            "learned": outcome.chunks,
            "stop": stop,
        });
        self.reply_data(json, text);
    }

    pub(crate) fn init(&mut self, args: &[&str]) -> Result<(), CommandError> {
        if !args.is_empty() {
            return Err(CommandError::Usage("usage: init (it takes no arguments)".into()));
        }
        self.agent.init();
        self.cycles.clear();
        self.reply("Agent reinitialized.\n");
        Ok(())
    }

    pub(crate) fn source_command(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let [path] = args else {
            return Err(CommandError::Usage("usage: source FILE".into()));
        };
        let previous = self.current_command;
        let result = self.source_path(Path::new(path));
        self.current_command = previous;
        result
    }

    pub(crate) fn echo(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let text = args.join(" ");
        self.reply(&format!("{text}\n"));
        Ok(())
    }

    pub(crate) fn srand(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let seed = match args {
            [] => std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos()),
            [seed] => {
                seed.parse::<u64>().map(|s| s.min(u64::from(u32::MAX)) as u32).map_err(|_| {
                    CommandError::Usage(format!(
                        "srand: `{seed}` is not a seed; give a whole number"
                    ))
                })?
            }
            _ => return Err(CommandError::Usage("usage: srand [SEED]".into())),
        };
        self.agent.seed(seed);
        self.reply(&format!("Random number generator seed set to {seed}\n"));
        Ok(())
    }

    /// `watch LEVEL`, `watch -l LEVEL`, or category options (`watch --wmes`, `watch -p off`).
    /// The agent traces up to the deepest level a shown category needs; the rendering sink
    /// drops the categories that are off.
    pub(crate) fn watch(&mut self, args: &[&str]) -> Result<(), CommandError> {
        if args.is_empty() {
            let categories = self.watch.get();
            let on_off = |on: bool| if on { "on" } else { "off" };
            let text = format!(
                "Trace level {}\n  decisions:   {}\n  phases:      {}\n  productions: {}\n  wmes:        {}\n  preferences: {}\n",
                self.agent.settings().watch_level,
                on_off(categories.decisions),
                on_off(categories.phases),
                on_off(categories.productions),
                on_off(categories.wmes),
                on_off(categories.preferences),
            );
            self.reply(&text);
            return Ok(());
        }
        let level = match args {
            [level] if level.parse::<i64>().is_ok() => Some(*level),
            ["-l" | "--level", level] => Some(*level),
            _ => None,
        };
        if let Some(level) = level {
            let level: u8 = level.parse().ok().filter(|&level| level <= 5).ok_or_else(|| {
                CommandError::Usage(format!("watch: expected a level from 0 to 5, not `{level}`"))
            })?;
            self.agent.settings_mut().watch_level = level;
            self.watch.set(WatchCategories::up_to(level));
            let mut reply = String::new();
            if level == 0 {
                reply.push_str(LEVEL_TEXTS[0]);
                reply.push('\n');
            } else {
                for index in (1..=usize::from(level)).rev() {
                    reply.push_str(LEVEL_TEXTS[index]);
                    reply.push('\n');
                }
            }
            reply.push_str("\nFor a full list of trace options, use 'trace' (no arguments)\n");
            self.reply(&reply);
            return Ok(());
        }
        let mut categories = self.watch.get();
        let mut index = 0;
        while index < args.len() {
            let option = args[index];
            index += 1;
            let on = match args.get(index).copied() {
                Some("0" | "off" | "remove") => {
                    index += 1;
                    false
                }
                Some("1" | "on") => {
                    index += 1;
                    true
                }
                _ => true,
            };
            match option {
                "-d" | "--decisions" => categories.decisions = on,
                "-p" | "--phases" => categories.phases = on,
                "-r" | "--productions" | "-u" | "--user" | "-D" | "--default" | "-c"
                | "--chunks" | "-j" | "--justifications" => categories.productions = on,
                "-w" | "--wmes" => categories.wmes = on,
                "-P" | "--preferences" => categories.preferences = on,
                "-n" | "--none" => categories = WatchCategories::up_to(0),
                "-a" | "--all" => categories = WatchCategories::up_to(5),
                other => {
                    return Err(CommandError::Usage(format!(
                        "watch: unknown option `{other}`; valid: LEVEL (0-5), -l N, -d/--decisions -p/--phases -r/--productions -w/--wmes -P/--preferences -n/--none -a/--all, each optionally followed by on/off"
                    )));
                }
            }
        }
        self.watch.set(categories);
        self.agent.settings_mut().watch_level = categories.deepest_level();
        Ok(())
    }

    pub(crate) fn decide(&mut self, args: &[&str]) -> Result<(), CommandError> {
        match args {
            ["indifferent-selection"] => {
                let policy = self.agent.settings().selection.name();
                self.reply(&format!("{policy}\n"));
                Ok(())
            }
            ["indifferent-selection", options @ ..] => self.indifferent_selection(options),
            ["numeric-indifferent-mode", mode] => {
                let average = match *mode {
                    "--avg" | "-a" => true,
                    "--sum" | "-s" => false,
                    other => {
                        return Err(CommandError::Usage(format!(
                            "decide numeric-indifferent-mode: `{other}` is not --sum or --avg"
                        )));
                    }
                };
                self.agent.settings_mut().numeric_average = average;
                Ok(())
            }
            ["set-random-seed", seed] => self.srand(&[seed]),
            _ => Err(CommandError::Usage(
                "usage: decide indifferent-selection [POLICY] [--epsilon X] [--temperature X] | decide numeric-indifferent-mode --sum|--avg | decide set-random-seed N".into(),
            )),
        }
    }

    fn indifferent_selection(&mut self, options: &[&str]) -> Result<(), CommandError> {
        let specs = [
            flag("first", 'f'),
            flag("last", 'l'),
            flag("softmax", 'x'),
            flag("epsilon-greedy", 'g'),
            flag("boltzmann", 'b'),
            flag("random-uniform", 'u'),
            valued("epsilon", 'e'),
            valued("temperature", 't'),
        ];
        // `--epsilon` or `--temperature` alone asks for the current value.
        if let [option] = options {
            let settings = self.agent.settings();
            let current = match *option {
                "--epsilon" | "-e" => Some(settings.epsilon),
                "--temperature" | "-t" => Some(settings.temperature),
                _ => None,
            };
            if let Some(current) = current {
                self.reply(&format!("{current}\n"));
                return Ok(());
            }
        }
        let parsed = parse_options("decide indifferent-selection", options, &specs)?;
        if let Some(extra) = parsed.positional.first() {
            return Err(CommandError::Usage(format!(
                "decide indifferent-selection: unexpected `{extra}`; give a policy option such as --first"
            )));
        }
        for (option, value) in parsed.options {
            let settings = self.agent.settings_mut();
            match option {
                "first" => settings.selection = SelectionPolicy::First,
                "last" => settings.selection = SelectionPolicy::Last,
                "softmax" => settings.selection = SelectionPolicy::Softmax,
                "epsilon-greedy" => settings.selection = SelectionPolicy::EpsilonGreedy,
                "boltzmann" => settings.selection = SelectionPolicy::Boltzmann,
                "random-uniform" => settings.selection = SelectionPolicy::RandomUniform,
                _ => {
                    let text = value.unwrap_or_default();
                    let number: f64 = text.parse().map_err(|_| {
                        CommandError::Usage(format!("decide: `{text}` is not a number"))
                    })?;
                    if option == "epsilon" {
                        if !(0.0..=1.0).contains(&number) {
                            return Err(CommandError::Usage(
                                "decide: the epsilon must be between 0 and 1".into(),
                            ));
                        }
                        settings.epsilon = number;
                    } else {
                        if number <= 0.0 {
                            return Err(CommandError::Usage(
                                "decide: the temperature must be above 0".into(),
                            ));
                        }
                        settings.temperature = number;
                    }
                }
            }
        }
        Ok(())
    }

    pub(crate) fn soar(&mut self, args: &[&str]) -> Result<(), CommandError> {
        match args {
            ["init" | "init-soar"] => self.init(&[]),
            ["stop" | "stop-soar"] => {
                self.agent.request_stop();
                Ok(())
            }
            [name @ ("max-elaborations" | "max-goal-depth" | "max-wm-size")] => {
                let value = *limit(self.agent.settings_mut(), name);
                self.reply(&format!("{value}\n"));
                Ok(())
            }
            [name @ ("max-elaborations" | "max-goal-depth" | "max-wm-size"), value] => {
                let value = parse_count(value, name)?;
                *limit(self.agent.settings_mut(), name) = value;
                Ok(())
            }
            ["max-memory"] => {
                let reply = match self.agent.settings().max_memory {
                    Some(bytes) => format!("{}M\n", bytes >> 20),
                    None => "off\n".to_owned(),
                };
                self.reply(&reply);
                Ok(())
            }
            ["max-memory", value] => {
                let limit = parse_memory(value)?;
                self.agent.settings_mut().max_memory = limit;
                self.agent.set_memory_probe(limit.map(|_| crate::process::resident_bytes as _));
                Ok(())
            }
            ["stop-phase"] => {
                let phase = self.agent.settings().stop_phase.name();
                self.reply(&format!("{phase}\n"));
                Ok(())
            }
            ["stop-phase", phase] => {
                let phase = match *phase {
                    "input" => Phase::Input,
                    "propose" | "proposal" => Phase::Propose,
                    "decide" | "decision" => Phase::Decide,
                    "apply" => Phase::Apply,
                    "output" => Phase::Output,
                    other => {
                        return Err(CommandError::Usage(format!(
                            "soar stop-phase: `{other}` is not a phase; valid: input propose decide apply output"
                        )));
                    }
                };
                self.agent.settings_mut().stop_phase = phase;
                Ok(())
            }
            _ => Err(CommandError::Usage(
                "usage: soar init | stop | max-elaborations [N] | max-goal-depth [N] | max-wm-size [N] | max-memory [SIZE|off] | stop-phase [PHASE]".into(),
            )),
        }
    }

    pub(crate) fn chunk(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let reply =
            super::chunk::chunk_command(&mut self.agent, args).map_err(CommandError::Usage)?;
        self.reply(&reply);
        Ok(())
    }
}

/// The setting behind one of `soar`'s limits, by its name.
fn limit<'a>(settings: &'a mut Settings, name: &str) -> &'a mut u32 {
    match name {
        "max-elaborations" => &mut settings.max_elaborations,
        "max-goal-depth" => &mut settings.max_goal_depth,
        // "max-wm-size": the callers match the three names.
        _ => &mut settings.max_wm_size,
    }
}

/// `max-memory`'s value: a size in mebibytes (`512`, `512M`), gibibytes (`2G`) or kibibytes
/// (`4096K`), or `off` (also `0`).
fn parse_memory(value: &str) -> Result<Option<u64>, CommandError> {
    if value == "off" || value == "0" {
        return Ok(None);
    }
    let (digits, shift) = match value.as_bytes().last() {
        Some(b'K' | b'k') => (&value[..value.len() - 1], 10),
        Some(b'M' | b'm') => (&value[..value.len() - 1], 20),
        Some(b'G' | b'g') => (&value[..value.len() - 1], 30),
        _ => (value, 20),
    };
    digits
        .parse::<u64>()
        .ok()
        .filter(|&n| n > 0)
        .and_then(|n| n.checked_mul(1 << shift))
        .map(Some)
        .ok_or_else(|| {
            CommandError::Usage(format!(
                "max-memory: `{value}` is not a size (a whole number of mebibytes, or with K, M or G after it) or `off`"
            ))
        })
}

fn parse_count(value: &str, what: &str) -> Result<u32, CommandError> {
    value.parse::<u32>().ok().filter(|&v| v > 0).ok_or_else(|| {
        CommandError::Usage(format!("{what}: `{value}` is not a positive whole number"))
    })
}

//! Running the agent and changing its settings: `run`, `step`, `init`, `watch`, `soar`,
//! `decide`, `srand`, `source`, `echo`, `chunk`.

use std::path::Path;
use std::time::Instant;

use tern_runtime::agent::{LearningTrace, SelectionPolicy, TraceCategories};
use tern_runtime::trace::Phase;
use tern_runtime::{RunOutcome, RunUnit, Settings, StopReason};

use super::spec::Parsed;
use super::stats::CycleSample;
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
    pub(crate) fn run_command(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let mut unit = RunUnit::Decisions;
        for (option, _) in &parsed.options {
            match *option {
                "decision" => unit = RunUnit::Decisions,
                "elaboration" => unit = RunUnit::Elaborations,
                "phase" => unit = RunUnit::Phases,
                "output" => unit = RunUnit::Outputs,
                _ => {}
            }
        }
        let forever = parsed.has("forever");
        let mut count: Option<u64> = match parsed.positional.first() {
            Some(number) => Some(
                number.parse().map_err(|_| parsed.error(format!("`{number}` is not a count")))?,
            ),
            None => None,
        };
        if count.is_none() && !forever && unit != RunUnit::Decisions {
            count = Some(1);
        }
        let outcome = self.run_agent(unit, if forever { None } else { count });
        self.reply_run(outcome);
        Ok(())
    }

    /// `step`: one decision cycle, as `run -d 1`.
    pub(crate) fn step(&mut self) -> Result<(), CommandError> {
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
        let mut reason: Option<String> = None;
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
                // A `chunk` interrupt says why, in Soar's words.
                reason = self.agent.take_learning_stop();
                match &reason {
                    Some(reason) => text.push_str(&format!("\n{reason}")),
                    None => text.push_str("\nThe run was interrupted."),
                }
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
        // A learning interrupt's reason, in Soar's words (`chunk interrupt` and the others).
        let json = match (json, reason) {
            (serde_json::Value::Object(mut fields), Some(reason)) => {
                fields.insert("reason".into(), reason.into());
                serde_json::Value::Object(fields)
            }
            (json, _) => json,
        };
        self.reply_data(json, text);
    }

    pub(crate) fn init(&mut self) -> Result<(), CommandError> {
        self.agent.init();
        self.cycles.clear();
        self.reply("Agent reinitialized.\n");
        Ok(())
    }

    pub(crate) fn source_command(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let path = parsed.positional[0];
        let previous = self.current_command;
        let result = self.source_path(Path::new(path));
        self.current_command = previous;
        result
    }

    pub(crate) fn echo(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let text = parsed.positional.join(" ");
        let end = if parsed.has("nonewline") { "" } else { "\n" };
        self.reply(&format!("{text}{end}"));
        Ok(())
    }

    pub(crate) fn srand(&mut self, seed: Option<&str>) -> Result<(), CommandError> {
        let seed = match seed {
            None => std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos()),
            Some(seed) => {
                seed.parse::<u64>().map(|s| s.min(u64::from(u32::MAX)) as u32).map_err(|_| {
                    CommandError::Usage(format!(
                        "srand: `{seed}` is not a seed; give a whole number"
                    ))
                })?
            }
        };
        self.agent.seed(seed);
        self.reply(&format!("Random number generator seed set to {seed}\n"));
        Ok(())
    }

    /// `watch LEVEL`, `watch -l LEVEL`, or category options (`watch --wmes`, `watch -p
    /// remove`). The agent traces up to the deepest level a shown category needs; the
    /// rendering sink drops the categories that are off. Learning, the memories and indifferent
    /// selection are set in the agent too, which builds their events only when they are on.
    /// Categories the runtime does not trace are recorded and shown, and the reply says that
    /// they are not traced.
    pub(crate) fn watch(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if parsed.options.is_empty() && parsed.positional.is_empty() {
            self.reply(&self.trace_table());
            return Ok(());
        }
        if let Some(word) = parsed.positional.first() {
            if *word == "?" {
                self.reply(&self.trace_table());
                return Ok(());
            }
            self.set_watch_level(parsed, word)?;
        }
        let mut categories = self.watch.get();
        let mut untraced = Vec::new();
        for (option, values) in &parsed.options {
            let on = !matches!(values.first(), Some(&("0" | "off" | "remove")));
            match *option {
                "level" => self.set_watch_level(parsed, values[0])?,
                "none" => {
                    self.set_watch_level(parsed, "0")?;
                }
                "all" => self.set_watch_level(parsed, "5")?,
                "decisions" => categories.decisions = on,
                "phases" => categories.phases = on,
                "chunk-warnings" => categories.chunk_warnings = on,
                "consistency" => categories.consistency = on,
                "gds" => {
                    categories.gds = on;
                    self.agent.settings_mut().trace.gds = on;
                }
                "assertions" => {
                    categories.assertions = on;
                    self.agent.settings_mut().trace.assertions = on;
                }
                "gds-wmes" => {
                    categories.gds_wmes = on;
                    self.agent.settings_mut().trace.gds_wmes = on;
                }
                "productions" | "default" | "user" | "chunks" | "justifications" | "template" => {
                    categories.productions = on
                }
                "wmes" => categories.wmes = on,
                "preferences" => categories.preferences = on,
                "learning" => {
                    let level = values.first().copied().unwrap_or("print");
                    let learning = match level {
                        "noprint" | "0" => LearningTrace::NoPrint,
                        "fullprint" | "2" => LearningTrace::FullPrint,
                        _ => LearningTrace::Print,
                    };
                    categories.learning = learning != LearningTrace::NoPrint;
                    self.agent.settings_mut().trace.learning = learning;
                }
                "epmem" => {
                    categories.epmem = on;
                    self.agent.settings_mut().trace.epmem = on;
                }
                "smem" => {
                    categories.smem = on;
                    self.agent.settings_mut().trace.smem = on;
                }
                "indifferent-selection" => {
                    categories.indifferent_selection = on;
                    self.agent.settings_mut().trace.indifferent_selection = on;
                }
                "waterfall" => {
                    categories.waterfall = on;
                    self.agent.settings_mut().trace.waterfall = on;
                }
                "backtracing" => self.agent.settings_mut().trace.backtracing = on,
                "nowmes" => {}
                other => {
                    let value = if on { "on" } else { "off" };
                    self.recorded.insert(("watch", other.to_owned()), value.to_owned());
                    if on {
                        untraced.push(format!("--{other}"));
                    }
                }
            }
            if let Some(reply) = category_reply(option, on, values.first().copied()) {
                self.reply(&reply);
            }
            if matches!(*option, "level" | "none" | "all") {
                categories = self.watch.get();
            }
        }
        self.watch.set(categories);
        self.agent.settings_mut().watch_level = categories.deepest_level();
        if !untraced.is_empty() {
            self.reply(&format!(
                "Note: Tern's runtime emits no trace for {}; the setting is recorded.\n",
                untraced.join(", ")
            ));
        }
        Ok(())
    }

    fn set_watch_level(&mut self, parsed: &Parsed, level: &str) -> Result<(), CommandError> {
        let level: u8 =
            level.parse().ok().filter(|&level| level <= 5).ok_or_else(|| {
                parsed.error(format!("expected a level from 0 to 5, not `{level}`"))
            })?;
        self.agent.settings_mut().watch_level = level;
        // A level leaves the categories beyond the levels (learning, the memories, indifferent
        // selection) as they were, except level 0, which turns all off, as in Soar.
        let was = self.watch.get();
        let kept = |on: bool| level > 0 && on;
        self.watch.set(WatchCategories {
            learning: kept(was.learning),
            epmem: kept(was.epmem),
            smem: kept(was.smem),
            indifferent_selection: kept(was.indifferent_selection),
            gds_wmes: kept(was.gds_wmes),
            assertions: kept(was.assertions),
            ..WatchCategories::up_to(level)
        });
        // Level 2 and above trace the goal dependency set's removals, and level 3 and above
        // each pass of a wave's inner loop (`--waterfall`), as in Soar.
        self.agent.settings_mut().trace.gds = level >= 2;
        self.agent.settings_mut().trace.waterfall = level >= 3;
        if level == 0 {
            self.agent.settings_mut().trace.gds_wmes = false;
            self.agent.settings_mut().trace.assertions = false;
        }
        if level == 0 {
            self.recorded.retain(|(command, _), _| *command != "watch");
            self.agent.settings_mut().trace = TraceCategories {
                learning: LearningTrace::NoPrint,
                epmem: false,
                smem: false,
                indifferent_selection: false,
                backtracing: false,
                waterfall: false,
                gds: false,
                gds_wmes: false,
                assertions: false,
            };
        }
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
        Ok(())
    }

    /// `trace` alone and `trace ?`: every category, whether it is on, and its options, in
    /// Soar 9.6.3's table. Tern traces neither reinforcement learning nor working memory
    /// activation: their rows show what was set, and a note after the table says so.
    fn trace_table(&self) -> String {
        let categories = self.watch.get();
        let on_off = |on: bool| if on { "on" } else { "off" };
        let recorded = |name: &str| {
            self.recorded.get(&("watch", name.to_owned())).map_or("off", String::as_str).to_owned()
        };
        let mut text = String::new();
        let row = |text: &mut String, what: &str, value: &str, options: &str| {
            let width = 60usize.saturating_sub(value.len());
            text.push_str(&format!("{what:<width$}{value}     {options}\n"));
        };
        let heading = |text: &mut String, title: &str| {
            text.push_str(&format!("{:-^60}\n", format!(" {title} ")));
        };
        let bar = "=".repeat(60);
        text.push_str(&format!("{bar}\n{:^60}\n{bar}\n", "Soar Trace Messages"));
        heading(&mut text, "Level 1");
        row(
            &mut text,
            "Operator decisions and states",
            on_off(categories.decisions),
            "-d, --decisions",
        );
        heading(&mut text, "Level 2");
        row(&mut text, "Phases", on_off(categories.phases), "-p, --phases");
        row(
            &mut text,
            "Chunking warnings",
            on_off(categories.chunk_warnings),
            "-C, --chunk-warnings",
        );
        row(
            &mut text,
            "State removals caused by GDS violation",
            on_off(categories.gds),
            "-g, --gds",
        );
        row(
            &mut text,
            "State removals caused by operator consistency checks",
            on_off(categories.consistency),
            "-o, --consistency",
        );
        heading(&mut text, "Level 3: Rule firings");
        for (what, options) in [
            ("Default rules", "-D, --default"),
            ("User rules", "-u, --user"),
            ("Chunks", "-c, --chunks"),
            ("Justifications", "-j, --justifications"),
            ("Templates", "-T, --template"),
        ] {
            row(&mut text, what, on_off(categories.productions), options);
        }
        row(
            &mut text,
            "Firings inhibited by higher-level firings",
            on_off(categories.waterfall),
            "-W, --waterfall",
        );
        heading(&mut text, "Level 4");
        row(&mut text, "WME additions and removals", on_off(categories.wmes), "-w, --wmes");
        heading(&mut text, "Level 5");
        row(&mut text, "Preferences", on_off(categories.preferences), "-r, --preferences");
        text.push_str(" \n");
        heading(&mut text, "Additional General Trace Messages");
        row(
            &mut text,
            "Assertions of rules and preferences",
            on_off(categories.assertions),
            "-A, --assertions",
        );
        row(
            &mut text,
            "Goal dependency set changes",
            on_off(categories.gds_wmes),
            "-G, --gds-wmes",
        );
        row(
            &mut text,
            "Numeric preference calculations",
            on_off(categories.indifferent_selection),
            "-i, --indifferent-selection",
        );
        row(&mut text, "Reinforcement learning value updates", &recorded("rl"), "-R, --rl");
        row(&mut text, "WME Detail Level", "none", "--nowmes, --timetags, --fullwmes");
        text.push_str(" \n");
        heading(&mut text, "Additional Chunking Trace Messages");
        let backtracing = self.agent.settings().trace.backtracing;
        row(&mut text, "Dependency analysis", on_off(backtracing), "-b, --backtracing");
        let learning = match (categories.learning, self.agent.settings().trace.learning) {
            (false, _) | (_, LearningTrace::NoPrint) => "none (0)",
            (true, LearningTrace::Print) => "rule name (1)",
            (true, LearningTrace::FullPrint) => "full rules (2)",
        };
        row(&mut text, "Rules learned (verbosity level)", learning, "-L, --learning [0-2]");
        text.push_str(" \n");
        heading(&mut text, "Additional Memory System Trace Messages");
        row(
            &mut text,
            "Episodic memory recording and queries",
            on_off(categories.epmem),
            "-e, --epmem",
        );
        row(&mut text, "Semantic memory additions", on_off(categories.smem), "-s, --smem");
        row(&mut text, "Working memory activation and forgetting", &recorded("wma"), "-a, --wma");
        let untraced: Vec<&str> = [("rl", "--rl"), ("wma", "--wma")]
            .into_iter()
            .filter(|(name, _)| recorded(name) == "on")
            .map(|(_, option)| option)
            .collect();
        if !untraced.is_empty() {
            text.push_str(&format!(
                "Note: Tern's runtime emits no trace for {}; the setting is recorded.\n",
                untraced.join(", ")
            ));
        }
        text
    }

    pub(crate) fn decide(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("indifferent-selection") => self.indifferent_selection(parsed),
            Some("numeric-indifferent-mode") => {
                if parsed.has("avg") || parsed.has("sum") {
                    self.agent.settings_mut().numeric_average = parsed.has("avg");
                } else {
                    let mode = if self.agent.settings().numeric_average {
                        "average numeric preferences"
                    } else {
                        "use the sum of numeric preferences"
                    };
                    self.reply(&format!("Current numeric indifferent mode: Soar will {mode}.\n"));
                }
                Ok(())
            }
            Some("set-random-seed") => self.srand(parsed.positional.first().copied()),
            Some("select") => self.select(parsed.positional.first().copied()),
            Some("predict") => {
                let prediction = self.agent.predict_decision();
                self.reply_data(serde_json::json!({ "prediction": prediction }), format!("{prediction}\n"));
                Ok(())
            }
            Some(other) => Err(CommandError::NotProvided {
                name: format!("decide {other}"),
                instead: "the decision procedure chooses from preferences; write a rule that prefers the operator".into(),
            }),
            None => {
                self.reply(&self.decide_summary());
                Ok(())
            }
        }
    }

    /// `decide` alone: Soar 9.6.3's summary of the decision settings. Tern never reduces the
    /// policy parameters, so automatic reduction is off and the reduction policies are the
    /// ones Soar shows while it is off.
    fn decide_summary(&self) -> String {
        let settings = self.agent.settings();
        let bar = "=".repeat(55);
        let rule = "-".repeat(55);
        let row = |what: &str, value: &str| format!("{what:<40}{value:>15}\n");
        let mode = if settings.numeric_average { "avg" } else { "sum" };
        let mut text = format!("{bar}\n{:>35}\n{bar}\n", "Decide Summary");
        text.push_str(&row("Numeric indifference mode:", mode));
        text.push_str(&format!("{rule}\n"));
        text.push_str(&row("Exploration Policy:", settings.selection.name()));
        text.push_str(&row("Automatic Policy Parameter Reduction:", "off"));
        text.push_str(&row("Epsilon:", &format!("{:.6}", settings.epsilon)));
        text.push_str(&row("Epsilon Reduction Policy:", "exponential"));
        text.push_str(&row("Temperature:", &format!("{:.6}", settings.temperature)));
        text.push_str(&row("Temperature Reduction Policy:", "exponential"));
        text.push_str(&format!("{rule}\n\n"));
        text.push_str(
            "Use 'decide ?' for a command overview or 'help decide' for the manual page.\n",
        );
        text
    }

    /// `decide select [ID]` (`select`): forces operator ID in the next decision phase; alone,
    /// the operator forced now, as Soar replies.
    fn select(&mut self, id: Option<&str>) -> Result<(), CommandError> {
        let Some(text) = id else {
            let reply = match self.agent.forced_selection() {
                Some(forced) => format!("{}\n", self.agent.symbols().display(forced)),
                None => "No operator selected.\n".to_owned(),
            };
            self.reply(&reply);
            return Ok(());
        };
        let Some(operator) = self.agent.symbols().identifiers.find(text) else {
            return Err(CommandError::Usage(format!(
                "decide select: there is no identifier `{text}`; give the identifier of a proposed operator"
            )));
        };
        self.agent.force_selection(Some(operator));
        Ok(())
    }

    fn indifferent_selection(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if parsed.options.is_empty() {
            let policy = self.agent.settings().selection.name();
            self.reply(&format!("{policy}\n"));
            return Ok(());
        }
        for (option, values) in &parsed.options {
            let settings = self.agent.settings_mut();
            match *option {
                "first" => settings.selection = SelectionPolicy::First,
                "last" => settings.selection = SelectionPolicy::Last,
                "softmax" => settings.selection = SelectionPolicy::Softmax,
                "epsilon-greedy" => settings.selection = SelectionPolicy::EpsilonGreedy,
                "boltzmann" => settings.selection = SelectionPolicy::Boltzmann,
                "random-uniform" => settings.selection = SelectionPolicy::RandomUniform,
                _ => {
                    let Some(text) = values.first() else {
                        // `--epsilon` or `--temperature` alone asks for the current value.
                        let current = if *option == "epsilon" {
                            settings.epsilon
                        } else {
                            settings.temperature
                        };
                        self.reply(&format!("{current}\n"));
                        continue;
                    };
                    let number: f64 = text
                        .parse()
                        .map_err(|_| parsed.error(format!("`{text}` is not a number")))?;
                    if *option == "epsilon" {
                        if !(0.0..=1.0).contains(&number) {
                            return Err(parsed.error("the epsilon must be between 0 and 1"));
                        }
                        settings.epsilon = number;
                    } else {
                        if number <= 0.0 || number.is_nan() {
                            return Err(parsed.error("the temperature must be above 0"));
                        }
                        settings.temperature = number;
                    }
                }
            }
        }
        Ok(())
    }

    pub(crate) fn soar(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let value = parsed.positional.first().copied();
        let Some(name) = parsed.subcommand_name() else {
            self.reply(&self.soar_summary());
            return Ok(());
        };
        match (name, value) {
            ("init", _) => self.init(),
            ("stop", _) => {
                self.agent.request_stop();
                Ok(())
            }
            ("version", _) => {
                self.reply(&format!(
                    "Tern {} (Soar 9.6.3's language and commands)\n",
                    env!("CARGO_PKG_VERSION")
                ));
                Ok(())
            }
            ("?", _) => {
                self.reply(&self.soar_settings());
                Ok(())
            }
            // Soar 9.6.3's replies: `max-elaborations is 100`, and on a change of
            // max-elaborations, `The maximum number of elaborations in a phase is now N.`
            ("max-elaborations" | "max-goal-depth" | "max-wm-size", None) => {
                let value = *limit(self.agent.settings_mut(), name);
                self.reply(&format!("{name} is {value}\n"));
                Ok(())
            }
            ("max-elaborations" | "max-goal-depth" | "max-wm-size", Some(value)) => {
                let value = parse_count(value, name)?;
                *limit(self.agent.settings_mut(), name) = value;
                if name == "max-elaborations" {
                    self.reply(&format!(
                        "The maximum number of elaborations in a phase is now {value}.\n"
                    ));
                }
                Ok(())
            }
            ("max-memory", None) => {
                let reply = match self.agent.settings().max_memory {
                    Some(bytes) => format!("{}M\n", bytes >> 20),
                    None => "off\n".to_owned(),
                };
                self.reply(&reply);
                Ok(())
            }
            ("max-memory", Some(value)) => {
                let limit = parse_memory(value)?;
                self.agent.settings_mut().max_memory = limit;
                self.agent.set_memory_probe(limit.map(|_| crate::process::resident_bytes as _));
                Ok(())
            }
            ("stop-phase", None) => {
                let phase = self.agent.settings().stop_phase.name();
                self.reply(&format!("{phase}\n"));
                Ok(())
            }
            ("stop-phase", Some(phase)) => {
                let phase = match phase {
                    "input" => Phase::Input,
                    "propose" | "proposal" => Phase::Propose,
                    "decide" | "decision" => Phase::Decide,
                    "apply" => Phase::Apply,
                    _ => Phase::Output,
                };
                self.agent.settings_mut().stop_phase = phase;
                Ok(())
            }
            ("tcl", Some("on")) => Err(CommandError::NotProvided {
                name: "soar tcl on".into(),
                instead: "there is no Tcl in Tern".into(),
            }),
            (name, value) => {
                let default = soar_default(name);
                self.recorded_setting(parsed, "soar", name, value, default, numeric_setting(name))
            }
        }
    }

    /// Shows or sets a setting Tern records without acting on it (or acts on elsewhere), and
    /// replies as Soar does (`NAME is now VALUE`).
    pub(crate) fn recorded_setting(
        &mut self,
        parsed: &Parsed,
        command: &'static str,
        name: &str,
        value: Option<&str>,
        default: &str,
        numeric: bool,
    ) -> Result<(), CommandError> {
        let key = (command, name.to_owned());
        match value {
            None => {
                let current = self.recorded.get(&key).map_or(default, String::as_str).to_owned();
                self.reply(&format!("{name} is {current}\n"));
            }
            Some(value) => {
                if numeric && value.parse::<f64>().is_err() {
                    return Err(parsed.error(format!("`{value}` is not a number")));
                }
                self.recorded.insert(key, value.to_owned());
                self.reply(&format!("{name} is now {value}\n"));
            }
        }
        Ok(())
    }

    /// `soar` alone: what is on, and where the agent is.
    fn soar_summary(&self) -> String {
        let bar = "=".repeat(55);
        let stats = self.agent.stats();
        let learning = self.agent.learning().mode != tern_runtime::agent::LearningMode::Never;
        let smem = self.agent.smem().settings.learning;
        let epmem = self.agent.epmem().settings.learning;
        let (mut enabled, mut disabled) = (vec!["Core"], Vec::new());
        for (on, name) in [(learning, "EBC"), (smem, "SMem"), (epmem, "EpMem")] {
            if on { enabled.push(name) } else { disabled.push(name) }
        }
        let states = self.agent.goal_ids();
        let symbols = self.agent.symbols();
        let names: Vec<String> = states.iter().map(|&id| symbols.display(id)).collect();
        let mut text = format!("{bar}\n{:^55}\n{bar}\n", "Tern Summary");
        text.push_str(&item_line("Enabled:", &enabled.join(", ")));
        text.push_str(&item_line("Disabled:", &disabled.join(", ")));
        text.push_str(&item_line("Not provided:", "SVS, RL, WMA"));
        text.push_str(&format!("{}\n", "-".repeat(55)));
        text.push_str(&item_line(
            "Number of rules:",
            &self.agent.productions().count().to_string(),
        ));
        text.push_str(&item_line("Decisions", &stats.decisions.to_string()));
        text.push_str(&item_line("Elaborations", &stats.elaboration_cycles.to_string()));
        text.push_str(&format!("{}\n", "-".repeat(55)));
        text.push_str(&item_line("State stack", &names.join(", ")));
        text.push_str(&item_line("Current number of states", &states.len().to_string()));
        text.push_str(&format!("{}\n", "-".repeat(55)));
        text
    }

    /// `soar ?`: each setting and its value.
    fn soar_settings(&self) -> String {
        let settings = self.agent.settings();
        let recorded = |name: &str| {
            self.recorded
                .get(&("soar", name.to_owned()))
                .cloned()
                .unwrap_or_else(|| soar_default(name).to_owned())
        };
        let max_memory =
            settings.max_memory.map_or_else(|| "off".to_owned(), |b| format!("{}M", b >> 20));
        let rows = [
            ("keep-all-top-oprefs", recorded("keep-all-top-oprefs")),
            ("max-elaborations", settings.max_elaborations.to_string()),
            ("max-goal-depth", settings.max_goal_depth.to_string()),
            ("max-wm-size", settings.max_wm_size.to_string()),
            ("max-memory", max_memory),
            ("max-nil-output-cycles", recorded("max-nil-output-cycles")),
            ("max-dc-time", recorded("max-dc-time")),
            ("max-memory-usage", recorded("max-memory-usage")),
            ("max-gp", recorded("max-gp")),
            ("stop-phase", settings.stop_phase.name().to_owned()),
            ("tcl", "off".to_owned()),
            ("timers", recorded("timers")),
            ("wait-snc", recorded("wait-snc")),
        ];
        let mut text = format!("{:=^50}\n", " Soar General Commands and Settings ");
        for (name, value) in rows {
            text.push_str(&format!("{name:<38}{value:>12}\n"));
        }
        text.push_str("To change a setting:   soar <setting> [<value>]\n");
        text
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

/// `NAME<spaces>VALUE` in 55 columns, as Soar's summaries are laid out.
fn item_line(name: &str, value: &str) -> String {
    let pad = 55usize.saturating_sub(name.len() + value.len()).max(1);
    format!("{name}{}{value}\n", " ".repeat(pad))
}

/// Soar 9.6.3's default of a `soar` setting Tern records.
fn soar_default(name: &str) -> &'static str {
    match name {
        "max-nil-output-cycles" => "15",
        "max-dc-time" => "0",
        "max-memory-usage" => "100000000",
        "max-gp" => "20000",
        "timers" => "on",
        _ => "off",
    }
}

fn numeric_setting(name: &str) -> bool {
    name.starts_with("max-")
}

fn parse_count(value: &str, what: &str) -> Result<u32, CommandError> {
    value.parse::<u32>().ok().filter(|&v| v > 0).ok_or_else(|| {
        CommandError::Usage(format!("{what}: `{value}` is not a positive whole number"))
    })
}

/// Soar 9.6.3's reply to turning a trace category on or off (`trace --wmes`, `trace -p
/// remove`, `trace -L 2`); none for the levels and for Tern's own `--productions`.
fn category_reply(option: &str, on: bool, value: Option<&str>) -> Option<String> {
    let what = match option {
        "decisions" => "states created and operators selected",
        "phases" => "each individual phase",
        "chunk-warnings" => "warnings when issues detected while learning rules",
        "gds" => "when a state is removed because of a GDS violation",
        "consistency" => {
            "operator proposal consistency messages and any states removed as a result"
        }
        "default" => "when rules marked as :default fire",
        "user" => "when user rules fire",
        "chunks" => "when chunks fire",
        "justifications" => "when justifications fire",
        "template" => "when templates match",
        "waterfall" => {
            "when rules do not fire because a higher level rule matches and needs to fire first"
        }
        "wmes" => "when working memory elements are added to or removed from memory",
        "preferences" => "preferences as they are created",
        "assertions" => "assertions of rule instantiations and the preferences they generate",
        "gds-wmes" => "all WMEs added or removed from the Goal Dependency Set",
        "indifferent-selection" => "how Soar calculates and resolves numeric preferences",
        "rl" => "reinforcement learning value updates and gap intervals",
        "backtracing" => "chunking's dependency analysis trace messages",
        "epmem" => "when episodic memory records a new episode or considers an episode in a query",
        "smem" => "additions to semantic memory",
        "wma" => {
            "working memory activations, changed values, and removals caused by forgetting (if \
             enabled)"
        }
        "learning" => {
            return Some(
                match value.unwrap_or("print") {
                    "noprint" | "0" => {
                        "Will not print any information about chunks or justifications learned."
                    }
                    "fullprint" | "2" => {
                        "Now printing the full chunks and justifications that are learned and any \
                         chunking issues detected."
                    }
                    _ => {
                        "Now printing the names of chunks and justifications that are learned and \
                         any chunking issues detected."
                    }
                }
                .to_owned()
                    + "\n",
            );
        }
        "nowmes" => return Some("Will not print working memory element details.\n".to_owned()),
        "timetags" => return Some("Will only print working memory element timetags.\n".to_owned()),
        "fullwmes" => return Some("Will print the full working memory element.\n".to_owned()),
        _ => return None,
    };
    let will = if on { "Now printing" } else { "Will not print" };
    Some(format!("{will} {what}.\n"))
}

//! `chunk`: learning settings (`chunk always|never|only|except`, `chunk SETTING [VALUE]`, Soar
//! 9.6.3's list, with `chunk --set NAME VALUE` as another spelling), the singleton patterns,
//! `chunk stats`, `chunk ?` (every setting with its value), and `chunk --save FILE` to write
//! the learned rules as source.
//!
//! The runtime's chunking acts on the learning mode, `bottom-only`, `max-chunks`,
//! `allow-local-negations`, `add-osk`, `naming-style`, `max-dupes`, the three interrupts
//! (`interrupt`, `explain-interrupt`, `warning-interrupt`), `allow-opaque`, the singleton
//! patterns, `automatically-create-singletons` and `user-singletons`; the other settings are
//! Soar's switches for mechanisms Tern always (or never) uses, and are recorded and shown,
//! with a note saying so when one is set.

use tern_compiler::ir::RuleKind;
use tern_runtime::agent::{LearningMode, NamingStyle, SingletonChange, SingletonType};

use super::spec::Parsed;
use crate::session::{CommandError, Session};

/// The settings Tern records without its chunking acting on them, and Soar's defaults.
const RECORDED: &[(&str, &str)] = &[
    ("timers", "off"),
    ("add-ltm-links", "off"),
    ("merge", "on"),
    ("lhs-repair", "on"),
    ("rhs-repair", "on"),
    ("allow-missing-osk", "on"),
    ("allow-uncertain-operators", "on"),
];

/// The on/off settings chunking acts on, each a flag of the learning settings or controls.
const SWITCHES: &[&str] = &[
    "bottom-only",
    "add-osk",
    "allow-local-negations",
    "interrupt",
    "explain-interrupt",
    "warning-interrupt",
];

/// A setting's value that must be a whole number above 0 (`max-chunks`, `max-dupes`).
fn whole_above_zero(parsed: &Parsed, value: &str) -> Result<u32, CommandError> {
    value
        .parse()
        .ok()
        .filter(|&n: &u32| n > 0)
        .ok_or_else(|| parsed.error(format!("`{value}` is not a whole number above 0")))
}

fn on_off(value: bool) -> &'static str {
    if value { "on" } else { "off" }
}

impl Session {
    pub(crate) fn chunk(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if let Some(path) = parsed.value("save") {
            let text = self.agent.learned_rules_source();
            std::fs::write(path, &text).map_err(|error| {
                CommandError::Usage(format!("chunk --save: cannot write `{path}`: {error}"))
            })?;
            return Ok(());
        }
        if let Some(values) = parsed.values("set") {
            let (name, value) = (values[0], values[1]);
            let spec = parsed.spec;
            let Some(sub) = super::spec::find_subcommand(spec, name) else {
                return Err(parsed.error(format!("unknown setting `{name}`")));
            };
            let reparsed = super::spec::parse(spec, &[sub.name, value])?;
            return self.chunk(&reparsed);
        }
        let value = parsed.positional.first().copied();
        let Some(name) = parsed.subcommand_name() else {
            self.reply(&self.chunk_summary());
            return Ok(());
        };
        let mode = match name {
            "never" => Some(LearningMode::Never),
            "always" => Some(LearningMode::Always),
            "only" | "flagged" => Some(LearningMode::Only),
            "except" | "unflagged" => Some(LearningMode::Except),
            _ => None,
        };
        if let Some(mode) = mode {
            self.agent.learning_mut().mode = mode;
            self.reply(&format!("Learns rules in states: {}\n", mode.name()));
            return Ok(());
        }
        match (name, value) {
            ("?", _) => self.reply(&self.chunk_table()),
            ("stats", _) => self.reply(&self.chunk_stats()),
            ("singleton", _) => self.singleton(parsed)?,
            (name, None) if SWITCHES.contains(&name) => {
                let on = self.chunk_switch(name);
                self.reply(&format!("{name} is {}\n", on_off(on)));
            }
            (name, Some(value)) if SWITCHES.contains(&name) => {
                let on = value == "on";
                match name {
                    "bottom-only" => self.agent.learning_mut().bottom_only = on,
                    "add-osk" => self.agent.learning_mut().add_osk = on,
                    "allow-local-negations" => self.agent.learning_mut().allow_local_negations = on,
                    "interrupt" => self.agent.learning_controls_mut().interrupt = on,
                    "explain-interrupt" => {
                        self.agent.learning_controls_mut().explain_interrupt = on
                    }
                    _ => self.agent.learning_controls_mut().warning_interrupt = on,
                }
                self.reply(&format!("{name} is now {value}\n"));
            }
            ("naming-style", None) => {
                let style = self.agent.learning_controls().naming_style;
                self.reply(&format!("naming-style is {}\n", style.name()));
            }
            ("naming-style", Some(value)) => {
                self.agent.learning_controls_mut().naming_style = match value {
                    "numbered" => NamingStyle::Numbered,
                    _ => NamingStyle::Rule,
                };
                self.reply(&format!("naming-style is now {value}\n"));
            }
            ("max-dupes", None) => {
                let max = self.agent.learning_controls().max_dupes;
                self.reply(&format!("max-dupes is {max}\n"));
            }
            ("max-dupes", Some(value)) => {
                let max = whole_above_zero(parsed, value)?;
                self.agent.learning_controls_mut().max_dupes = max;
                self.reply(&format!("max-dupes is now {max}\n"));
            }
            ("automatically-create-singletons" | "user-singletons" | "allow-opaque", value) => {
                self.singleton_setting(name, value)
            }
            ("max-chunks", None) => {
                let max = self.agent.learning().max_chunks;
                self.reply(&format!("max-chunks is {max}\n"));
            }
            ("max-chunks", Some(value)) => {
                let max = whole_above_zero(parsed, value)?;
                self.agent.learning_mut().max_chunks = max;
                self.reply(&format!("max-chunks is now {max}\n"));
            }
            (name, value) => match value {
                None => {
                    let current = self.recorded_chunk(name);
                    self.reply(&format!("{name} is {current}\n"));
                }
                Some(value) => {
                    self.recorded.insert(("chunk", name.to_owned()), value.to_owned());
                    self.reply(&format!(
                            "{name} is now {value}\nNote: Tern records {name}; its chunking does not act on it (docs/LANGUAGE.md, Chunking).\n"
                        ));
                }
            },
        }
        Ok(())
    }

    /// Whether one of the on/off settings of [`SWITCHES`] is on.
    fn chunk_switch(&self, name: &str) -> bool {
        let (settings, controls) = (self.agent.learning(), self.agent.learning_controls());
        match name {
            "bottom-only" => settings.bottom_only,
            "add-osk" => settings.add_osk,
            "allow-local-negations" => settings.allow_local_negations,
            "interrupt" => controls.interrupt,
            "explain-interrupt" => controls.explain_interrupt,
            _ => controls.warning_interrupt,
        }
    }

    fn recorded_chunk(&self, name: &str) -> String {
        let default = RECORDED.iter().find(|(n, _)| *n == name).map_or("off", |(_, d)| *d);
        self.recorded.get(&("chunk", name.to_owned())).map_or(default, String::as_str).to_owned()
    }

    /// `chunk` alone: the mode and the main settings, and how many rules were learned.
    fn chunk_summary(&self) -> String {
        let settings = self.agent.learning();
        let productions = self.agent.productions();
        format!(
            "Learns rules in states: {}\nbottom-only: {}\nmax-chunks: {}\nallow-local-negations: {}\nChunks learned: {}\nJustifications: {}\n",
            settings.mode.name(),
            on_off(settings.bottom_only),
            settings.max_chunks,
            on_off(settings.allow_local_negations),
            productions.count_of(RuleKind::Chunk),
            productions.count_of(RuleKind::Justification),
        )
    }

    /// `chunk ?`: every setting with its current value, in Soar's groups.
    fn chunk_table(&self) -> String {
        let settings = self.agent.learning();
        let bar = "=".repeat(51);
        let mut text = format!("{bar}\n{:^51}\n{bar}\n", "Chunk Commands and Settings");
        let row = |text: &mut String, name: &str, value: &str, help: &str| {
            text.push_str(&format!("{name:<36}{value:>12}   {help}\n"));
        };
        row(&mut text, "? | help", "", "Print this help listing");
        row(&mut text, "timers", &self.recorded_chunk("timers"), "Timing statistics (recorded)");
        row(&mut text, "stats", "", "Print statistics on learning");
        text.push_str(&format!("{:-^51}\n", " Settings "));
        row(
            &mut text,
            "always | never | only | except",
            settings.mode.name(),
            "When Tern will learn new rules",
        );
        row(
            &mut text,
            "bottom-only",
            on_off(settings.bottom_only),
            "Learn only from bottom sub-state",
        );
        row(
            &mut text,
            "naming-style",
            self.agent.learning_controls().naming_style.name(),
            "Numeric names or rule-based names",
        );
        row(
            &mut text,
            "max-chunks",
            &settings.max_chunks.to_string(),
            "Max chunks learned per phase",
        );
        row(
            &mut text,
            "max-dupes",
            &self.agent.learning_controls().max_dupes.to_string(),
            "Max duplicate chunks (per rule, per phase)",
        );
        text.push_str(&format!("{:-^51}\n", " Debugging "));
        for (name, help) in [
            ("interrupt", "Stop after learning from any rule"),
            ("explain-interrupt", "Stop after learning rule watched by explainer"),
            ("warning-interrupt", "Stop after detecting learning issue"),
        ] {
            row(&mut text, name, on_off(self.chunk_switch(name)), help);
        }
        text.push_str(&format!("{:-^51}\n", " Fine Tune "));
        row(&mut text, "singleton", "", "Print all WME singletons");
        row(&mut text, "singleton <type> <attribute> <type>", "", "Add a WME singleton pattern");
        row(
            &mut text,
            "singleton -r <type> <attribute> <type>",
            "",
            "Remove a WME singleton pattern",
        );
        row(
            &mut text,
            "automatically-create-singletons",
            on_off(settings.automatically_create_singletons),
            "Make singletons of string attributes",
        );
        text.push_str(&format!("{:-^51}\n", " EBC Mechanisms "));
        row(&mut text, "add-ltm-links", &self.recorded_chunk("add-ltm-links"), "(recorded)");
        row(&mut text, "add-osk", on_off(settings.add_osk), "Include operator selection knowledge");
        for name in ["merge", "lhs-repair", "rhs-repair"] {
            row(&mut text, name, &self.recorded_chunk(name), "(recorded)");
        }
        row(
            &mut text,
            "user-singletons",
            on_off(settings.user_singletons),
            "Use domain-specific singletons",
        );
        text.push_str(&format!("{:-^51}\n", " Correctness Guarantee Filters "));
        row(
            &mut text,
            "allow-local-negations",
            on_off(settings.allow_local_negations),
            "...used local negative reasoning",
        );
        row(
            &mut text,
            "allow-opaque",
            on_off(settings.allow_opaque),
            "...used knowledge from a LTM recall",
        );
        for name in ["allow-missing-osk", "allow-uncertain-operators"] {
            row(&mut text, name, &self.recorded_chunk(name), "(recorded)");
        }
        text.push_str(&format!("{}\n", "-".repeat(51)));
        text.push_str("To change a setting:   chunk <setting> [<value>]\n");
        text.push_str("(recorded): Tern shows the setting; its chunking does not act on it.\n");
        text
    }

    /// `chunk stats` (`stats --learning`): what was learned.
    pub(crate) fn chunk_stats(&self) -> String {
        let productions = self.agent.productions();
        let stats = self.agent.stats();
        let bar = "=".repeat(55);
        let mut text = format!("{bar}\n{:^55}\n{bar}\n", "Explanation-Based Chunking Statistics");
        let row = |text: &mut String, name: &str, value: String| {
            let pad = 55usize.saturating_sub(name.len() + value.len()).max(1);
            text.push_str(&format!("{name}{}{value}\n", " ".repeat(pad)));
        };
        row(&mut text, "Chunks learned", stats.chunks_made.to_string());
        row(&mut text, "Duplicates ignored", stats.chunk_duplicates.to_string());
        row(
            &mut text,
            "Chunks in production memory",
            productions.count_of(RuleKind::Chunk).to_string(),
        );
        row(
            &mut text,
            "Justifications in production memory",
            productions.count_of(RuleKind::Justification).to_string(),
        );
        // The correctness filters' counts, in the words of Soar's manual ("Chunking
        // Statistics").
        text.push_str(&format!("{:-^55}\n", " Potential Correctness Issues Detected "));
        for (name, count) in [
            ("Chunk used negated reasoning about substate", stats.chunks_local_negation),
            ("Chunk tested knowledge retrieved from long-term memory", stats.chunks_ltm_recall),
            (
                "Justification used negated reasoning about substate",
                stats.justifications_local_negation,
            ),
            (
                "Justification tested knowledge retrieved from long-term memory",
                stats.justifications_ltm_recall,
            ),
            ("Skipped because problem-solving tested ^quiescence true", stats.skipped_quiescence),
        ] {
            row(&mut text, name, count.to_string());
        }
        text
    }

    /// `automatically-create-singletons`, `user-singletons` and `allow-opaque`: shown, or set.
    fn singleton_setting(&mut self, name: &str, value: Option<&str>) {
        let settings = self.agent.learning_mut();
        let setting = match name {
            "automatically-create-singletons" => &mut settings.automatically_create_singletons,
            "user-singletons" => &mut settings.user_singletons,
            _ => &mut settings.allow_opaque,
        };
        match value {
            None => {
                let on = *setting;
                self.reply(&format!("{name} is {}\n", on_off(on)));
            }
            Some(value) => {
                *setting = value == "on";
                self.reply(&format!("{name} is now {value}\n"));
            }
        }
    }

    /// `chunk singleton`: the patterns; with `TYPE ATTR TYPE`, the attribute's pattern becomes
    /// that one (`-r`: it has none), as Soar words it.
    fn singleton(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.positional.as_slice() {
            [] => {
                let mut text = String::from("==== Singleton WME Unification Patterns ====\n");
                text.push_str("----------------- Local --------------------\n");
                text.push_str("   (<state> ^superstate <state>)\n\n");
                text.push_str("-------------- Super-state -----------------\n");
                for (attr, value, note) in [
                    ("superstate", "<any>", ""),
                    ("operator", "<operator>", "(unless condition only tests operator proposal)"),
                    ("type", "<constant>", ""),
                    ("impasse", "<constant>", ""),
                    ("smem", "<identifier>", ""),
                    ("epmem", "<identifier>", ""),
                ] {
                    let pattern = format!("   (<state> ^{attr:<10} {value})");
                    text.push_str(format!("{pattern:<54}{note}").trim_end());
                    text.push('\n');
                }
                text.push_str("   ---------- user-defined ----------\n");
                for (id, attr, value) in self.agent.singleton_patterns() {
                    text.push_str(&format!("   (<{}> ^{attr} <{}>)\n", id.name(), value.name()));
                }
                text.push_str(
                    "\n\nTo add a new pattern:    chunk singleton    <type> attribute <type>\n",
                );
                text.push_str(
                    "To remove a pattern:     chunk singleton -r <type> attribute <type>\n\n",
                );
                text.push_str(
                    "   Valid types:          [ any | constant | identifier | operator | state ]\n",
                );
                self.reply(&text);
                Ok(())
            }
            [id, attr, value] => {
                let kind = |text: &str| {
                    SingletonType::parse(text).ok_or_else(|| {
                        parsed.error(format!(
                            "`{text}` is not a type; valid: {}",
                            SingletonType::NAMES.join(", ")
                        ))
                    })
                };
                let (id_type, value_type) = (kind(id)?, kind(value)?);
                let pattern = format!("(<{}> ^{attr} <{}>)", id_type.name(), value_type.name());
                let change = if parsed.has("remove") {
                    self.agent.remove_singleton(attr)
                } else {
                    self.agent.add_singleton(id_type, attr, value_type)
                };
                let reply = match change {
                    SingletonChange::Added { replaced } => format!(
                        "{}Will unify conditions in super-states that match a WME that fits the pattern:  {pattern}\n",
                        if replaced {
                            format!("Clearing previous singleton for {attr}.\n")
                        } else {
                            String::new()
                        }
                    ),
                    SingletonChange::Removed => format!(
                        "Removed. Will no longer unify conditions in super-states that match a WME\n         that fits the pattern:  {pattern}\n"
                    ),
                    SingletonChange::NotFound => {
                        format!("Could not find pattern {pattern}.  Did not remove.\n")
                    }
                    SingletonChange::Architectural => format!(
                        "Tern cannot {} the architectural singleton for {attr}.  Ignoring.\n",
                        if parsed.has("remove") { "remove" } else { "override" }
                    ),
                };
                self.reply(&reply);
                Ok(())
            }
            _ => Err(parsed.error("give no pattern, or TYPE ATTR TYPE")),
        }
    }
}

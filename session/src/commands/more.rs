//! Soar 9.6.3's smaller commands: `wm add|remove|activation`, `rl`, `gp`, `output`, `load`,
//! `save`, `debug`, `time`, `svs` and `alias`.
//!
//! Working-memory activation, reinforcement learning and the spatial visual system are not in
//! Tern's runtime: their settings are accepted, recorded and shown, and each reply says that
//! the behaviour is not provided, so that a driver written for Soar runs and its user knows.

use std::time::Instant;

use tern_compiler::ir::RuleKind;
use tern_runtime::io::{InputValue, InputWme};

use super::spec::Parsed;
use super::table::{RL_PARAMETERS, WMA_PARAMETERS};
use crate::session::{CommandError, Session};
use crate::source::SourceText;

/// Soar 9.6.3's defaults of `wm activation` parameters.
fn wma_default(name: &str) -> &'static str {
    match name {
        "forget-wme" => "all",
        "decay-rate" => "-0.5",
        "decay-thresh" => "-2",
        "max-pow-cache" => "10",
        _ => "off",
    }
}

/// Soar 9.6.3's defaults of `rl` parameters.
fn rl_default(name: &str) -> &'static str {
    match name {
        "temporal-extension" | "chunk-stop" => "on",
        "discount-rate" => "0.9",
        "learning-policy" => "sarsa",
        "learning-rate" => "0.3",
        "hrl-discount" | "temporal-discount" => "on",
        "eligibility-trace-decay-rate" => "0",
        "eligibility-trace-tolerance" => "0.001",
        "decay-mode" => "normal",
        "meta-learning-rate" => "0.1",
        "update-log-path" => "",
        "apoptosis" => "none",
        "apoptosis-decay" => "0.5",
        "apoptosis-thresh" => "-2",
        _ => "off",
    }
}

impl Session {
    fn recorded_value(&self, command: &'static str, name: &str, default: &str) -> String {
        self.recorded.get(&(command, name.to_owned())).map_or(default, String::as_str).to_owned()
    }

    /// A settings table of recorded parameters, `NAME  VALUE` in 40 columns.
    fn recorded_table(
        &self,
        title: &str,
        command: &'static str,
        names: &[&str],
        default: fn(&str) -> &'static str,
        note: &str,
    ) -> String {
        let bar = "=".repeat(40);
        let mut text = format!("{bar}\n{title:^40}\n{bar}\n");
        for name in names {
            let value = self.recorded_value(command, name, default(name));
            let pad = 40usize.saturating_sub(name.len() + value.len() + 1).max(1);
            text.push_str(&format!("{name}:{}{value}\n", " ".repeat(pad)));
        }
        text.push_str(note);
        text
    }

    pub(crate) fn wm(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("add") => self.wm_add(parsed),
            Some("remove") => self.wm_remove(parsed),
            Some("activation") => self.wma(parsed),
            Some(other) => Err(CommandError::NotProvided {
                name: format!("wm {other}"),
                instead: "`watch --wmes` traces every WME".into(),
            }),
            None => {
                self.reply(&super::spec::help_text(parsed.spec));
                Ok(())
            }
        }
    }

    /// `wm add ID [^]ATTR VALUE`: a WME added as input is, which stays until it is removed
    /// (`wm remove`) or its identifier is no longer linked to a state.
    fn wm_add(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let [id, attr, value, rest @ ..] = parsed.positional.as_slice() else {
            return Err(parsed.error("give ID ATTR VALUE"));
        };
        if !rest.is_empty() {
            return Err(CommandError::NotProvided {
                name: "wm add ... +".into(),
                instead: "a WME added by a command is not an acceptable preference".into(),
            });
        }
        let attr = attr.strip_prefix('^').unwrap_or(attr);
        if attr == "*" {
            return Err(parsed.error("the attribute must be a symbol; `*` is only for the value"));
        }
        let symbols = self.agent.symbols();
        let Some(object) = symbols.identifiers.find(id) else {
            return Err(parsed.error(format!("there is no identifier `{id}`")));
        };
        if self.agent.memory().of_id(object).next().is_none()
            && !self.agent.goal_ids().contains(&object)
        {
            return Err(parsed.error(format!("`{id}` is not in working memory")));
        }
        let existing = symbols.identifiers.find(value);
        let mut input = self.agent.command_input();
        let value = if *value == "*" {
            InputValue::Identifier(input.new_identifier(
                attr.as_bytes().first().copied().unwrap_or(b'I').to_ascii_uppercase(),
            ))
        } else if let Some(identifier) = existing {
            InputValue::Identifier(identifier)
        } else if let Ok(number) = value.parse::<i64>() {
            InputValue::Int(number)
        } else if let Some(number) = value.parse::<f64>().ok().filter(|_| value.contains('.')) {
            InputValue::Float(number)
        } else {
            InputValue::Symbol(value.trim_matches('|'))
        };
        let added = input.add(object, attr, value);
        self.agent.apply_command_changes();
        let text = format!("Timetag: {}\n", added.timetag);
        self.reply_data(serde_json::json!({ "timetag": added.timetag }), text);
        Ok(())
    }

    /// `wm remove TIMETAG`: removes a WME that input (or `wm add`) made; the WMEs rules make go
    /// when their support goes.
    fn wm_remove(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let text = parsed.positional[0];
        let timetag: u64 =
            text.parse().map_err(|_| parsed.error(format!("`{text}` is not a time tag")))?;
        let wme = self
            .agent
            .wme_by_timetag(timetag)
            .ok_or_else(|| parsed.error(format!("no WME has the time tag {timetag}")))?;
        if !self.agent.is_input_wme(wme) {
            return Err(parsed.error(format!(
                "the WME {timetag} was made by a rule or the architecture; only WMEs added by `wm add` or input can be removed"
            )));
        }
        self.agent.command_input().remove(InputWme { wme, timetag });
        self.agent.apply_command_changes();
        Ok(())
    }

    /// `wm activation` (`wma`): the settings are recorded; Tern has no activation.
    fn wma(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        const NOTE: &str = "Working-memory activation is not provided: Tern records these settings, and no WME is activated or forgotten.\n";
        let text = match parsed.options.first() {
            None => self.recorded_table("WMA Activation", "wma", WMA_PARAMETERS, wma_default, NOTE),
            Some((option, values)) => match (*option, values.as_slice()) {
                ("get", [name]) => {
                    format!("{}\n", self.recorded_value("wma", name, wma_default(name)))
                }
                ("set", [name, value]) => {
                    self.recorded.insert(("wma", (*name).to_owned()), (*value).to_owned());
                    format!("{name} is now {value}\n{NOTE}")
                }
                ("stats", _) => format!("Forgotten WMEs: 0\n{NOTE}"),
                ("timers", _) => "Tern keeps no working-memory activation timers.\n".to_owned(),
                ("history", [timetag]) => format!("history of {timetag}: none ({NOTE})\n"),
                _ => return Err(parsed.error("wrong arguments")),
            },
        };
        self.reply(&text);
        Ok(())
    }

    /// `rl`: the settings are recorded; Tern does not learn numeric preferences.
    pub(crate) fn rl(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        const NOTE: &str = "Reinforcement learning is not provided: Tern records these settings; numeric preferences keep the values rules give them.\n";
        let text = match parsed.options.first() {
            None => self.recorded_table("Soar-RL Settings", "rl", RL_PARAMETERS, rl_default, NOTE),
            Some((option, values)) => match (*option, values.as_slice()) {
                ("get", [name]) => {
                    format!("{}\n", self.recorded_value("rl", name, rl_default(name)))
                }
                ("set", [name, value]) => {
                    self.recorded.insert(("rl", (*name).to_owned()), (*value).to_owned());
                    format!("{name} is now {value}\n{NOTE}")
                }
                ("stats", _) => {
                    let rules = self
                        .agent
                        .productions()
                        .in_load_order()
                        .into_iter()
                        .filter(|(id, _)| {
                            self.agent.rule_of(*id).is_some_and(|rule| rule.is_rl_rule())
                        })
                        .count();
                    format!(
                        "Error from last update: 0\nTotal reward: 0\nGlobal reward: 0\nRL rules: {rules}\n{NOTE}"
                    )
                }
                ("timers", _) => "Tern keeps no reinforcement learning timers.\n".to_owned(),
                _ => return Err(parsed.error("wrong arguments")),
            },
        };
        self.reply(&text);
        Ok(())
    }

    /// `gp {RULE}`: every combination of the rule's `[bracketed values]` is loaded as a
    /// production of its own, `NAME*1`, `NAME*2`, ..., at most `soar max-gp` of them.
    pub(crate) fn gp(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let body = parsed.positional[0];
        let pieces = gp_pieces(body).map_err(|problem| parsed.error(problem))?;
        let total = pieces.iter().try_fold(1usize, |total, piece| match piece {
            GpPiece::Choice(values) => total.checked_mul(values.len()),
            GpPiece::Text(_) => Some(total),
        });
        let max_gp: usize =
            self.recorded_value("soar", "max-gp", "20000").parse().unwrap_or(20_000);
        let total = total.filter(|&n| n <= max_gp).ok_or_else(|| {
            parsed
                .error(format!("the rule would make more than {max_gp} productions (soar max-gp)"))
        })?;
        let mut indices = vec![0usize; pieces.len()];
        for number in 1..=total {
            let mut text = String::new();
            for (piece, &index) in pieces.iter().zip(&indices) {
                match piece {
                    GpPiece::Text(part) => text.push_str(part),
                    GpPiece::Choice(values) => text.push_str(&values[index]),
                }
            }
            let text = text.trim_start();
            let (name, rest) = text.split_once(char::is_whitespace).unwrap_or((text, ""));
            let source = SourceText {
                name: "<gp>".into(),
                text: format!("sp {{{name}*{number} {rest}}}\n"),
            };
            self.source_text(&source);
            // The next combination: the last list turns fastest.
            for (piece, index) in pieces.iter().zip(indices.iter_mut()).rev() {
                if let GpPiece::Choice(values) = piece {
                    *index += 1;
                    if *index < values.len() {
                        break;
                    }
                    *index = 0;
                }
            }
        }
        Ok(())
    }

    /// `output`: the agent's writes and warnings act; the other settings are recorded.
    pub(crate) fn output_command(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let value = parsed.positional.first().copied();
        let Some(name) = parsed.subcommand_name() else {
            let writes = self.agent.effects_mut().agent_writes;
            let warnings = self.agent.settings().warnings;
            let on_off = |on: bool| if on { "on" } else { "off" };
            let mut text =
                format!("agent-writes: {}\nwarnings: {}\n", on_off(writes), on_off(warnings));
            for (name, default) in [
                ("enabled", "on"),
                ("echo-commands", "off"),
                ("print-depth", "1"),
                ("console", "off"),
                ("callbacks", "on"),
            ] {
                text.push_str(&format!(
                    "{name}: {}\n",
                    self.recorded_value("output", name, default)
                ));
            }
            self.reply(&text);
            return Ok(());
        };
        match (name, value) {
            ("agent-writes", Some(value)) => self.agent.effects_mut().agent_writes = value == "on",
            ("warnings", Some(value)) => self.agent.settings_mut().warnings = value == "on",
            ("agent-writes", None) => {
                let on = self.agent.effects_mut().agent_writes;
                self.reply(if on { "agent-writes is on\n" } else { "agent-writes is off\n" });
            }
            ("warnings", None) => {
                let on = self.agent.settings().warnings;
                self.reply(if on { "warnings is on\n" } else { "warnings is off\n" });
            }
            ("log" | "command-to-file", _) => {
                return Err(CommandError::NotProvided {
                    name: format!("output {name}"),
                    instead: "redirect Tern's output to a file instead".into(),
                });
            }
            (name, value) => {
                let default = match name {
                    "enabled" | "callbacks" => "on",
                    "print-depth" => "1",
                    _ => "off",
                };
                self.recorded_setting(
                    parsed,
                    "output",
                    name,
                    value,
                    default,
                    name == "print-depth",
                )?;
                if value.is_some() && name != "print-depth" {
                    self.reply(&format!(
                        "Note: Tern records output {name}; it does not act on it.\n"
                    ));
                }
            }
        }
        Ok(())
    }

    pub(crate) fn load(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("file") => {
                let previous = self.current_command;
                let result = self.source_path(std::path::Path::new(parsed.positional[0]));
                self.current_command = previous;
                result
            }
            Some(other) => Err(CommandError::NotProvided {
                name: format!("load {other}"),
                instead: "`source FILE` loads rule files".into(),
            }),
            None => Err(parsed.error("give a subcommand")),
        }
    }

    /// `save agent FILE`: every production but justifications (which name working-memory
    /// identifiers), as source that loads back.
    pub(crate) fn save(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("agent") => {
                let path = parsed.positional[0];
                let mut text = String::new();
                let mut count = 0;
                for (_, info) in self.agent.productions().in_load_order() {
                    if info.kind == RuleKind::Justification {
                        continue;
                    }
                    text.push_str(&tern_grammar::print_production(&info.source));
                    text.push_str("\n\n");
                    count += 1;
                }
                std::fs::write(path, &text).map_err(|error| {
                    CommandError::Usage(format!("save agent: cannot write `{path}`: {error}"))
                })?;
                self.reply(&format!("{count} productions saved to {path}.\n"));
                Ok(())
            }
            Some(other) => Err(CommandError::NotProvided {
                name: format!("save {other}"),
                instead: "`save agent FILE` saves the rules as source".into(),
            }),
            None => Err(parsed.error("give a subcommand")),
        }
    }

    pub(crate) fn debug(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("time") => self.time(&parsed.positional),
            Some(other) => Err(parsed.not_provided(other)),
            None => {
                self.reply(&super::spec::help_text(parsed.spec));
                Ok(())
            }
        }
    }

    /// `time COMMAND...`: runs the command, then says how long it took.
    pub(crate) fn time(&mut self, words: &[&str]) -> Result<(), CommandError> {
        let Some((name, args)) = words.split_first() else {
            return Err(CommandError::Usage("time: give a command to time".into()));
        };
        let started = Instant::now();
        let result = self.dispatch(name, args);
        let seconds = started.elapsed().as_secs_f64();
        self.current_command = "time";
        self.reply(&format!("({seconds:.3}s) real\n"));
        result
    }

    pub(crate) fn svs(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if parsed.has("enable") || parsed.has("disable") {
            let value = if parsed.has("enable") { "on" } else { "off" };
            self.recorded.insert(("svs", "enabled".into()), value.into());
        }
        let enabled = self.recorded_value("svs", "enabled", "off");
        self.reply(&format!(
            "SVS enabled: {enabled}\nSpatial reasoning (SVS) is not provided by Tern: the setting is recorded, and no state gets ^svs.\n"
        ));
        Ok(())
    }

    /// `alias` lists the user's aliases; `alias NAME WORDS...` defines one; `alias NAME`
    /// shows it; `alias -r NAME` removes it. A command's own name cannot be an alias.
    pub(crate) fn alias(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if let Some(name) = parsed.value("remove") {
            if self.aliases.remove(name).is_none() {
                return Err(parsed.error(format!("there is no alias `{name}`")));
            }
            return Ok(());
        }
        match parsed.positional.as_slice() {
            [] => {
                let mut text = String::new();
                for (name, words) in &self.aliases {
                    text.push_str(&format!("{name} = {}\n", words.join(" ")));
                }
                if text.is_empty() {
                    text.push_str("No aliases defined; Soar's own aliases are in `help`.\n");
                }
                self.reply(&text);
            }
            [name] => {
                let text = match self.aliases.get(*name) {
                    Some(words) => format!("{name} = {}\n", words.join(" ")),
                    None => match super::resolve(name) {
                        Ok(resolved) if !resolved.prefix_args.is_empty() => {
                            format!(
                                "{name} = {} {}\n",
                                resolved.spec.name,
                                resolved.prefix_args.join(" ")
                            )
                        }
                        _ => return Err(parsed.error(format!("there is no alias `{name}`"))),
                    },
                };
                self.reply(&text);
            }
            [name, words @ ..] => {
                if super::command_spec(name).is_some() {
                    return Err(
                        parsed.error(format!("`{name}` is a command and cannot be an alias"))
                    );
                }
                super::resolve(words[0])?;
                self.aliases
                    .insert((*name).to_owned(), words.iter().map(|w| (*w).to_owned()).collect());
            }
        }
        Ok(())
    }
}

/// A piece of a `gp` rule: text, or a list of values to choose from.
enum GpPiece {
    Text(String),
    Choice(Vec<String>),
}

/// Splits a `gp` body at its `[...]` lists (outside `|...|` symbols).
fn gp_pieces(body: &str) -> Result<Vec<GpPiece>, String> {
    let mut pieces = Vec::new();
    let mut text = String::new();
    let mut chars = body.chars();
    let mut bar = false;
    while let Some(c) = chars.next() {
        match c {
            '|' => {
                bar = !bar;
                text.push(c);
            }
            '[' if !bar => {
                pieces.push(GpPiece::Text(std::mem::take(&mut text)));
                let mut list = String::new();
                let mut closed = false;
                for c in chars.by_ref() {
                    if c == ']' {
                        closed = true;
                        break;
                    }
                    list.push(c);
                }
                if !closed {
                    return Err("a `[` is never closed".into());
                }
                let values: Vec<String> = list.split_whitespace().map(str::to_owned).collect();
                if values.is_empty() {
                    return Err("a `[ ]` list is empty".into());
                }
                pieces.push(GpPiece::Choice(values));
            }
            _ => text.push(c),
        }
    }
    pieces.push(GpPiece::Text(text));
    Ok(pieces)
}

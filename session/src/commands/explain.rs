//! `explain`: how a chunk or justification was learned. The runtime records, when it learns a
//! rule, the firings of the substate it backtraced through and, for each superstate WME it
//! found, the rule condition that matched it and the learned rule's condition it became
//! ([`tern_runtime::agent::Explanation`]); this command shows that record.
//!
//! Soar 9.6 records explanations only for rules it was told to watch (`explain all on`) and
//! spreads them over several subcommands; Tern records every learned rule's explanation, shows
//! all of it at once with `explain NAME`, and answers Soar's subcommands from the same record
//! (`explain chunk NAME|ID`, then `formation`, `instantiation N`, `explanation-trace`,
//! `wm-trace`, `stats`). What the record does not hold (identity sets, transitive
//! constraints) is said so in the reply.

use serde_json::json;
use tern_compiler::ir::RuleKind;
use tern_runtime::agent::Explanation;

use super::print::kind_name;
use super::spec::Parsed;
use crate::session::{CommandError, Session};

impl Session {
    pub(crate) fn explain(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let value = parsed.positional.first().copied();
        let Some(subcommand) = parsed.subcommand_name() else {
            return match value {
                Some(name) => self.explain_rule(name),
                None => {
                    self.explain_summary();
                    Ok(())
                }
            };
        };
        match (subcommand, value) {
            ("?", _) => {
                let text = self.explain_settings();
                self.reply(&text);
            }
            ("all", Some(on)) => {
                self.recorded.insert(("explain", "all".into()), on.to_owned());
                self.reply(if on == "on" {
                    "Will monitor all chunks created.\n"
                } else {
                    "Will monitor only chunks from rules recorded with `explain record`; Tern records every learned rule's explanation either way.\n"
                });
            }
            ("justifications", Some(on)) => {
                self.recorded.insert(("explain", "justifications".into()), on.to_owned());
                self.reply(if on == "on" {
                    "Will record justifications created.\n"
                } else {
                    "Will not record justifications; Tern records them either way.\n"
                });
            }
            ("all" | "justifications" | "only-chunk-identities" | "after-action-report", None) => {
                let on = self.explain_setting(subcommand);
                self.reply(&format!("{subcommand} is {on}\n"));
            }
            ("only-chunk-identities" | "after-action-report", Some(on)) => {
                self.recorded.insert(("explain", subcommand.into()), on.to_owned());
                self.reply(&format!("{subcommand} is now {on}\nNote: Tern records {subcommand}; it keeps no identity sets and writes no report.\n"));
            }
            ("record", Some(name)) => {
                self.recorded.insert(("explain-record", name.to_owned()), "on".into());
                self.reply(&format!(
                    "Will monitor rules learned from {name}; Tern records every learned rule's explanation either way.\n"
                ));
            }
            ("list-chunks", _) => self.list_explained(RuleKind::Chunk),
            ("list-justifications", _) => self.list_explained(RuleKind::Justification),
            ("chunk", Some(name)) => {
                let name = self.explained_name(name)?;
                self.reply(&format!(
                    "Now explaining {name}.\n- Note that future explain commands are now relative\n  to the problem-solving that led to that chunk.\n\n"
                ));
                self.explain_focus = Some(name.clone());
                self.explain_rule(&name)?;
            }
            ("formation", _) => {
                let (name, explanation) = self.focused()?;
                let mut text = format!(
                    "The formation of '{name}', learned in decision {}\n\nThis rule summarizes the problem-solving involved in the following {} rule firings:\n",
                    explanation.decision,
                    explanation.firings.len()
                );
                for (index, firing) in explanation.firings.iter().enumerate() {
                    text.push_str(&format!("   i {} ({})\n", index + 1, firing.rule));
                }
                self.reply(&text);
            }
            ("instantiation", Some(id)) => {
                let (name, explanation) = self.focused()?;
                let firing = id
                    .parse::<usize>()
                    .ok()
                    .and_then(|index| index.checked_sub(1))
                    .and_then(|index| explanation.firings.get(index))
                    .ok_or_else(|| {
                        parsed.error(format!(
                            "{name}'s explanation has instantiations 1 to {}",
                            explanation.firings.len()
                        ))
                    })?;
                let mut text = format!(
                    "Working memory trace of instantiation # {id} (match of rule {})\n",
                    firing.rule
                );
                for (index, wme) in firing.wmes.iter().enumerate() {
                    text.push_str(&format!("{:<6}{wme}\n", format!("{}:", index + 1)));
                }
                self.reply(&text);
            }
            ("explanation-trace" | "wm-trace", _) => {
                let (name, explanation) = self.focused()?;
                let mut text = format!(
                    "{} of {name}:\n",
                    if subcommand == "wm-trace" {
                        "Working memory trace"
                    } else {
                        "Explanation trace"
                    }
                );
                for (index, ground) in explanation.grounds.iter().enumerate() {
                    let from = if subcommand == "wm-trace" {
                        ground.wme.clone()
                    } else {
                        match &ground.matched {
                            Some((rule, condition)) => format!("{condition} of {rule}"),
                            None => "the tie's ^item (made by the architecture)".to_owned(),
                        }
                    };
                    text.push_str(&format!(
                        "{:<6}{:<46}{from}\n",
                        format!("{}:", index + 1),
                        ground.condition
                    ));
                }
                for negation in &explanation.negations {
                    text.push_str(&format!(
                        "      {:<46}from {}\n",
                        negation.condition, negation.rule
                    ));
                }
                self.reply(&text);
            }
            ("constraints" | "identity", _) => {
                let (name, _) = self.focused()?;
                self.reply(&format!(
                    "Tern's chunking records no {} for {name}: it keeps, for each condition, the working-memory element and the rule condition it came from (`explain wm-trace`, `explain explanation-trace`).\n",
                    if subcommand == "identity" { "identity sets" } else { "transitive constraints" }
                ));
            }
            ("stats", _) => {
                let (name, explanation) = self.focused()?;
                let text = format!(
                    "Statistics for '{name}':\nLearned in decision      {}\nRule firings backtraced  {}\nConditions               {}\nNegated conditions       {}\n",
                    explanation.decision,
                    explanation.firings.len(),
                    explanation.grounds.len(),
                    explanation.negations.len()
                );
                self.reply(&text);
            }
            (other, None) => return Err(parsed.error(format!("{other} needs an argument"))),
            (other, Some(_)) => return Err(parsed.error(format!("{other} takes no argument"))),
        }
        Ok(())
    }

    fn explain_setting(&self, name: &str) -> String {
        let default = if name == "only-chunk-identities" { "on" } else { "off" };
        self.recorded.get(&("explain", name.to_owned())).map_or(default, String::as_str).to_owned()
    }

    fn explain_settings(&self) -> String {
        let mut text = format!("{:=^47}\n", " Explainer Commands and Settings ");
        for name in ["all", "justifications", "only-chunk-identities", "after-action-report"] {
            text.push_str(&format!("{name:<38}{:>9}\n", self.explain_setting(name)));
        }
        text.push_str("Subcommands: record NAME, list-chunks, list-justifications, chunk NAME|ID, formation,\n  instantiation ID, explanation-trace, wm-trace, constraints, identity, stats\n");
        text.push_str("Tern records every learned rule's explanation, whatever the settings.\n");
        text
    }

    /// `explain` alone: the settings, the rules that can be explained, and the one being
    /// discussed.
    fn explain_summary(&mut self) {
        let yes = |on: String| if on == "on" { "Yes" } else { "No" };
        let chunks = self.explained(RuleKind::Chunk);
        let justifications = self.explained(RuleKind::Justification);
        let mut text = format!("{:=^55}\n{:^55}\n{:=^55}\n", "", "Explainer Summary", "");
        text.push_str(&format!(
            "{:<54}{}\n",
            "Watch all chunk formations",
            yes(self.explain_setting("all"))
        ));
        text.push_str(&format!(
            "{:<54}{}\n",
            "Explain justifications",
            yes(self.explain_setting("justifications"))
        ));
        let watched =
            self.recorded.keys().filter(|(command, _)| *command == "explain-record").count();
        text.push_str(&format!("{:<54}{watched}\n", "Number of specific rules watched"));
        text.push('\n');
        if chunks.is_empty() && justifications.is_empty() {
            text.push_str("No learned rules to explain.\n");
        }
        if !chunks.is_empty() {
            text.push_str("Chunks available for discussion:\n");
            for (number, name) in &chunks {
                text.push_str(&format!("   {name} (c {number})\n"));
            }
        }
        if !justifications.is_empty() {
            text.push_str("Justifications available for discussion:\n");
            for (number, name) in &justifications {
                text.push_str(&format!("   {name} (j {number})\n"));
            }
        }
        if let Some(focus) = &self.explain_focus {
            text.push_str(&format!("\nCurrent chunk being discussed: {focus}\n"));
        }
        text.push_str(
            "\nUse 'explain chunk [ <chunk-name> | id ]' to discuss the formation of that chunk.\n",
        );
        let names: Vec<&String> =
            chunks.iter().chain(&justifications).map(|(_, name)| name).collect();
        self.reply_data(json!({ "rules": names }), text);
    }

    /// The learned rules of one kind that have an explanation, numbered in learning order.
    fn explained(&self, kind: RuleKind) -> Vec<(usize, String)> {
        self.agent
            .productions()
            .in_load_order()
            .into_iter()
            .filter(|(_, info)| info.kind == kind && info.explanation.is_some())
            .enumerate()
            .map(|(index, (_, info))| (index + 1, info.name.clone()))
            .collect()
    }

    /// `explain list-chunks`, `explain list-justifications`.
    fn list_explained(&mut self, kind: RuleKind) {
        let rules = self.explained(kind);
        let (title, letter) = match kind {
            RuleKind::Justification => ("Justifications", 'j'),
            _ => ("Chunks", 'c'),
        };
        let text = if rules.is_empty() {
            format!("No {} to explain.\n", title.to_ascii_lowercase())
        } else {
            let mut text = format!("{title} available for explanation:\n");
            for (number, name) in &rules {
                text.push_str(&format!("   {name} ({letter} {number})\n"));
            }
            text
        };
        let names: Vec<&String> = rules.iter().map(|(_, name)| name).collect();
        self.reply_data(json!({ "rules": names }), text);
    }

    /// The name of a learned rule given by name or by its number in `explain list-chunks`.
    fn explained_name(&self, word: &str) -> Result<String, CommandError> {
        if let Ok(number) = word.parse::<usize>() {
            return self
                .explained(RuleKind::Chunk)
                .into_iter()
                .find(|(n, _)| *n == number)
                .map(|(_, name)| name)
                .ok_or_else(|| CommandError::Usage(format!("explain chunk: there is no chunk {number}; `explain list-chunks` numbers them")));
        }
        Ok(word.to_owned())
    }

    /// The chunk being discussed and its explanation.
    fn focused(&self) -> Result<(String, Explanation), CommandError> {
        let name = self.explain_focus.clone().ok_or_else(|| {
            CommandError::Usage(
                "explain: no chunk is being discussed; start with `explain chunk NAME`".into(),
            )
        })?;
        let productions = self.agent.productions();
        let explanation = productions
            .by_name(&name)
            .and_then(|id| productions.info(id))
            .and_then(|info| info.explanation.clone())
            .ok_or_else(|| CommandError::Usage(format!("explain: `{name}` is no longer loaded")))?;
        Ok((name, explanation))
    }

    fn explain_rule(&mut self, name: &str) -> Result<(), CommandError> {
        let productions = self.agent.productions();
        let info = productions
            .by_name(name)
            .and_then(|id| productions.info(id))
            .ok_or_else(|| CommandError::Usage(format!("explain: no production named `{name}`")))?;
        let Some(explanation) = &info.explanation else {
            return Err(CommandError::Usage(format!(
                "explain: `{name}` is a {} rule; only chunks and justifications are explained",
                kind_name(info.kind)
            )));
        };
        let kind = kind_name(info.kind);
        let json = explanation_json(name, kind, explanation);
        let text = explanation_text(name, kind, explanation);
        self.reply_data(json, text);
        Ok(())
    }
}

fn explanation_json(name: &str, kind: &str, explanation: &Explanation) -> serde_json::Value {
    let firings: Vec<serde_json::Value> = explanation
        .firings
        .iter()
        .map(|firing| json!({ "rule": firing.rule, "wmes": firing.wmes }))
        .collect();
    let conditions: Vec<serde_json::Value> = explanation
        .grounds
        .iter()
        .map(|ground| {
            let (rule, rule_condition) = match &ground.matched {
                Some((rule, condition)) => (Some(rule), Some(condition)),
                None => (None, None),
            };
            json!({
                "condition": ground.condition,
                "wme": ground.wme,
                "rule": rule,
                "rule_condition": rule_condition,
            })
        })
        .collect();
    let negations: Vec<serde_json::Value> = explanation
        .negations
        .iter()
        .map(|negation| json!({ "condition": negation.condition, "rule": negation.rule }))
        .collect();
    json!({
        "name": name,
        "kind": kind,
        "decision": explanation.decision,
        "firings": firings,
        "conditions": conditions,
        "negations": negations,
    })
}

fn explanation_text(name: &str, kind: &str, explanation: &Explanation) -> String {
    let mut text = format!("{name}: a {kind} learned in decision {}.\n", explanation.decision);
    text.push_str("\nRule firings in the substate, in the order they were backtraced:\n");
    for (index, firing) in explanation.firings.iter().enumerate() {
        text.push_str(&format!("  {}. {}\n", index + 1, firing.rule));
        for wme in &firing.wmes {
            text.push_str(&format!("       {wme}\n"));
        }
    }
    text.push_str("\nConditions, and the working-memory elements they were made from:\n");
    for ground in &explanation.grounds {
        text.push_str(&format!("  {}\n", ground.condition));
        match &ground.matched {
            Some((rule, condition)) => text
                .push_str(&format!("      from {}, matched by {rule}'s {condition}\n", ground.wme)),
            None => text.push_str(&format!(
                "      from {}, an acceptable preference the tie's ^item stands for\n",
                ground.wme
            )),
        }
    }
    if !explanation.negations.is_empty() {
        text.push_str("\nNegated conditions, from the rules that tested them:\n");
        for negation in &explanation.negations {
            text.push_str(&format!("  {}\n      from {}\n", negation.condition, negation.rule));
        }
    }
    text
}

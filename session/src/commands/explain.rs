//! `explain`: how a chunk or justification was learned. The runtime records, when it learns a
//! rule, the firings of the substate it backtraced through and, for each superstate WME it
//! found, the rule condition that matched it and the learned rule's condition it became
//! ([`tern_runtime::agent::Explanation`]); this command shows that record.
//!
//! Soar 9.6 records explanations only for rules it was told to watch (`explain all on`) and
//! spreads them over several subcommands; Tern records every learned rule's explanation, shows
//! all of it at once with `explain NAME`, and answers Soar's subcommands from the same record
//! (`explain chunk NAME|ID`, then `formation`, `instantiation N`, `explanation-trace`,
//! `wm-trace`, `identity`, `constraints`, `stats`). The record also holds the identities of
//! the explanation with the identity set each joined and what the set became (a variable of
//! the chunk, or the constant it was literalized to), the constraints placed on each identity
//! set with the rule condition each came from, and the operator selection knowledge included.
//!
//! Every reply carries its data too, so in the session's JSON output mode (`--format json`)
//! each subcommand answers with one JSON object.

use serde_json::json;
use tern_compiler::ir::RuleKind;
use tern_runtime::agent::{Explanation, IdentityMapping};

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
                let settings: serde_json::Map<String, serde_json::Value> = EXPLAIN_SETTINGS
                    .iter()
                    .map(|&name| (name.to_owned(), self.explain_setting(name).into()))
                    .collect();
                self.reply_data(json!({ "settings": settings }), text);
            }
            ("all" | "justifications" | "only-chunk-identities" | "after-action-report", None) => {
                let on = self.explain_setting(subcommand);
                let text = format!("{subcommand} is {on}\n");
                self.reply_data(json!({ "setting": subcommand, "value": on }), text);
            }
            (
                "all" | "justifications" | "only-chunk-identities" | "after-action-report",
                Some(on),
            ) => {
                self.recorded.insert(("explain", subcommand.into()), on.to_owned());
                let text = explain_setting_changed(subcommand, on == "on");
                self.reply_data(json!({ "setting": subcommand, "value": on }), text);
            }
            ("record", Some(name)) => {
                self.recorded.insert(("explain-record", name.to_owned()), "on".into());
                // `chunk explain-interrupt` stops after a chunk learned from a watched rule.
                self.agent.learning_controls_mut().watch(name);
                let text = format!(
                    "Will monitor rules learned from {name}; Tern records every learned rule's explanation either way.\n"
                );
                self.reply_data(json!({ "recorded": name }), text);
            }
            ("list-chunks", _) => self.list_explained(RuleKind::Chunk),
            ("list-justifications", _) => self.list_explained(RuleKind::Justification),
            ("chunk", Some(name)) => {
                let name = self.explained_name(name)?;
                // The rule must exist before it becomes the focus.
                self.rule_explanation(&name)?;
                let text = format!(
                    "Now explaining {name}.\n- Note that future explain commands are now relative\n  to the problem-solving that led to that chunk.\n\n"
                );
                self.reply_data(json!({ "explaining": name }), text);
                self.explain_focus = Some(name.clone());
                self.explain_rule(&name)?;
            }
            ("formation", _) => {
                let (name, explanation) = self.focused()?;
                let text = formation_text(&name, &self.rule_label(&name), &explanation);
                let firings: Vec<serde_json::Value> = explanation
                    .firings
                    .iter()
                    .enumerate()
                    .map(|(index, firing)| json!({ "instantiation": index + 1, "rule": firing.rule }))
                    .collect();
                let knowledge = knowledge_json(&explanation);
                self.reply_data(
                    json!({
                        "name": name,
                        "decision": explanation.decision,
                        "base_instantiation": firings.first(),
                        "firings": firings,
                        "selection_knowledge": knowledge,
                    }),
                    text,
                );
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
                self.reply_data(
                    json!({ "instantiation": id, "rule": firing.rule, "wmes": firing.wmes }),
                    text,
                );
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
                let json = explanation_json(&name, "", &explanation);
                self.reply_data(
                    json!({
                        "name": name,
                        "trace": subcommand,
                        "conditions": json["conditions"],
                        "negations": json["negations"],
                    }),
                    text,
                );
            }
            ("identity", _) => {
                let (name, explanation) = self.focused()?;
                let only_chunk = self.explain_setting("only-chunk-identities") == "on";
                let text = identity_text(&explanation, only_chunk);
                let json = identity_json(&name, &explanation, only_chunk);
                self.reply_data(json, text);
            }
            ("constraints", _) => {
                let (name, explanation) = self.focused()?;
                let text = constraints_text(&name, &explanation);
                let json = json!({ "name": name, "constraints": constraints_json(&explanation) });
                self.reply_data(json, text);
            }
            ("stats", _) => {
                let (name, explanation) = self.focused()?;
                let actions = self
                    .agent
                    .productions()
                    .by_name(&name)
                    .and_then(|id| self.agent.productions().info(id))
                    .map_or(0, |info| info.source.actions.len());
                let label = self.rule_label(&name);
                let (text, json) = stats(&name, &label, actions, &explanation);
                self.reply_data(json, text);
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
        for name in EXPLAIN_SETTINGS {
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

    /// How `explain list-chunks` names a learned rule: `(c 2)`, `(j 1)`; empty if it has no
    /// number there.
    fn rule_label(&self, name: &str) -> String {
        for (kind, letter) in [(RuleKind::Chunk, 'c'), (RuleKind::Justification, 'j')] {
            if let Some((number, _)) =
                self.explained(kind).into_iter().find(|(_, rule)| rule == name)
            {
                return format!(" ({letter} {number})");
            }
        }
        String::new()
    }

    /// The explanation of a learned rule, or why there is none.
    fn rule_explanation(&self, name: &str) -> Result<Explanation, CommandError> {
        let productions = self.agent.productions();
        let info = productions
            .by_name(name)
            .and_then(|id| productions.info(id))
            .ok_or_else(|| CommandError::Usage(format!("explain: no production named `{name}`")))?;
        info.explanation.as_deref().cloned().ok_or_else(|| {
            CommandError::Usage(format!(
                "explain: `{name}` is a {} rule; only chunks and justifications are explained",
                kind_name(info.kind)
            ))
        })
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
            .and_then(|info| info.explanation.as_deref().cloned())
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
    let sets: Vec<serde_json::Value> = explanation
        .identity_sets
        .iter()
        .map(|set| json!({ "set": set.set, "mapping": mapping_json(&set.mapping), "in_rule": set.in_rule }))
        .collect();
    let knowledge = knowledge_json(explanation);
    json!({
        "name": name,
        "kind": kind,
        "decision": explanation.decision,
        "firings": firings,
        "conditions": conditions,
        "negations": negations,
        "identity_sets": sets,
        "constraints": constraints_json(explanation),
        "selection_knowledge": knowledge,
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

/// `1 constraint`, `3 constraints`.
fn counted(count: usize, noun: &str) -> String {
    format!("{count} {noun}{}", if count == 1 { "" } else { "s" })
}

/// The settings `explain ?` lists.
const EXPLAIN_SETTINGS: [&str; 4] =
    ["all", "justifications", "only-chunk-identities", "after-action-report"];

/// A rule of `=` with a title between two of them, as Soar's explainer heads its screens.
fn banner(title: &str) -> String {
    let rule = "=".repeat(73);
    format!("{rule}\n-{title:^71}-\n{rule}\n")
}

/// What an identity set became, as a column of `explain identity`.
fn mapping_text(mapping: &IdentityMapping) -> String {
    match mapping {
        IdentityMapping::Variable(name) => format!("<{name}>"),
        IdentityMapping::Literal(value) => format!("literal {value}"),
        IdentityMapping::Unmapped => "(none)".to_owned(),
    }
}

fn mapping_json(mapping: &IdentityMapping) -> serde_json::Value {
    match mapping {
        IdentityMapping::Variable(name) => json!({ "variable": format!("<{name}>") }),
        IdentityMapping::Literal(value) => json!({ "literal": value }),
        IdentityMapping::Unmapped => serde_json::Value::Null,
    }
}

/// Whether `explain identity` shows an identity set: every set, or with
/// `only-chunk-identities on` only those a condition of the learned rule carries.
fn shown_sets(explanation: &Explanation, only_chunk: bool) -> Vec<u32> {
    explanation
        .identity_sets
        .iter()
        .filter(|set| !only_chunk || set.in_rule)
        .map(|set| set.set)
        .collect()
}

fn mapping_of(explanation: &Explanation, set: u32) -> IdentityMapping {
    explanation
        .identity_sets
        .iter()
        .find(|entry| entry.set == set)
        .map_or(IdentityMapping::Unmapped, |entry| entry.mapping.clone())
}

/// `explain identity`, laid out as Soar's: the identities that map to the null identity set
/// (literalized), then each firing's identities with the set each joined and what the set
/// became in the learned rule.
fn identity_text(explanation: &Explanation, only_chunk: bool) -> String {
    let shown = shown_sets(explanation, only_chunk);
    let mut text = banner("Variablization Identity to Identity Set Mappings");
    text.push_str("\n-== NULL Identity Set ==-\n\n");
    let literal: Vec<String> = explanation
        .identities
        .iter()
        .filter(|identity| shown.contains(&identity.set))
        .filter(|identity| {
            matches!(mapping_of(explanation, identity.set), IdentityMapping::Literal(_))
        })
        .map(|identity| identity.identity.to_string())
        .collect();
    if literal.is_empty() {
        text.push_str("No variable identities map to the null identity set.\n");
    } else {
        text.push_str("The following variable identities map to the null identity set and will\n");
        let mut line = String::from("not be generalized:");
        for number in &literal {
            if line.len() + number.len() + 1 > 72 {
                text.push_str(&line);
                text.push('\n');
                line.clear();
            }
            line.push(' ');
            line.push_str(number);
        }
        text.push_str(&line);
        text.push('\n');
    }
    text.push_str("\n-== How variable identities map to identity sets ==-\n\n");
    text.push_str(&format!(
        "{:<20}{:<11}{:<22}{:<24}Rule's variable\n\n",
        "Variablization IDs", "Identity", "CVar", "Mapping Type"
    ));
    let mut met: Vec<u32> = Vec::new();
    let mut current: Option<usize> = None;
    for identity in &explanation.identities {
        if current != Some(identity.instantiation) {
            current = Some(identity.instantiation);
            text.push_str(&format!(
                "Instantiation {} ({}):\n",
                identity.instantiation, identity.rule
            ));
        }
        if !shown.contains(&identity.set) {
            continue;
        }
        let kind = if met.contains(&identity.set) {
            "Added to identity set"
        } else {
            met.push(identity.set);
            "New identity set"
        };
        text.push_str(&format!(
            "  {:<18}| {:<9}| {:<20}| {kind:<22}| {}\n",
            format!("{} -> {}", identity.identity, identity.set),
            format!("IdSet {}", identity.set),
            mapping_text(&mapping_of(explanation, identity.set)),
            identity.name,
        ));
    }
    if explanation.identities.is_empty() {
        text.push_str("The explanation has no identities.\n");
    }
    if only_chunk && shown.len() < explanation.identity_sets.len() {
        text.push_str(&format!(
            "\n{} the learned rule does not carry not shown; `explain only-chunk-identities off` shows them.\n",
            counted(explanation.identity_sets.len() - shown.len(), "identity set")
        ));
    }
    text
}

fn identity_json(name: &str, explanation: &Explanation, only_chunk: bool) -> serde_json::Value {
    let shown = shown_sets(explanation, only_chunk);
    let identities: Vec<serde_json::Value> = explanation
        .identities
        .iter()
        .filter(|identity| shown.contains(&identity.set))
        .map(|identity| {
            json!({
                "identity": identity.identity,
                "instantiation": identity.instantiation,
                "rule": identity.rule,
                "name": identity.name,
                "set": identity.set,
            })
        })
        .collect();
    let sets: Vec<serde_json::Value> = explanation
        .identity_sets
        .iter()
        .filter(|set| shown.contains(&set.set))
        .map(|set| json!({ "set": set.set, "mapping": mapping_json(&set.mapping), "in_rule": set.in_rule }))
        .collect();
    json!({ "name": name, "only_chunk_identities": only_chunk, "identities": identities, "identity_sets": sets })
}

/// `explain constraints`: for each identity set the explanation constrained, what the set
/// became and each constraint with the firing and the condition it came from.
fn constraints_text(name: &str, explanation: &Explanation) -> String {
    let mut text = banner("Constraints Placed on Identity Sets by Problem-Solving");
    text.push('\n');
    if explanation.constraints.is_empty() {
        text.push_str(&format!("The problem-solving behind {name} placed no constraints.\n"));
        return text;
    }
    let mut sets: Vec<u32> = Vec::new();
    for constraint in &explanation.constraints {
        if !sets.contains(&constraint.set) {
            sets.push(constraint.set);
        }
    }
    let mut on_variables = 0;
    for set in &sets {
        let mapping = mapping_of(explanation, *set);
        let fate = match &mapping {
            IdentityMapping::Variable(_) => "tested on that variable".to_owned(),
            IdentityMapping::Literal(_) => {
                "met by the constant; kept only where it relates the constant to a variable"
                    .to_owned()
            }
            IdentityMapping::Unmapped => {
                "no condition of the rule carries the set: left out".to_owned()
            }
        };
        text.push_str(&format!("IdSet {set} ({}): {fate}\n", mapping_text(&mapping)));
        for constraint in explanation.constraints.iter().filter(|c| c.set == *set) {
            if matches!(mapping, IdentityMapping::Variable(_)) {
                on_variables += 1;
            }
            let written = if constraint.written == constraint.test {
                String::new()
            } else {
                format!(", written {}", constraint.written)
            };
            text.push_str(&format!(
                "   {:<16}from i {} ({}): {}{written}\n",
                constraint.test, constraint.instantiation, constraint.rule, constraint.condition,
            ));
        }
    }
    text.push_str(&format!(
        "\n{} on {}; {on_variables} on variables of the rule.\n",
        counted(explanation.constraints.len(), "constraint"),
        counted(sets.len(), "identity set")
    ));
    text
}

fn constraints_json(explanation: &Explanation) -> Vec<serde_json::Value> {
    explanation
        .constraints
        .iter()
        .map(|constraint| {
            json!({
                "set": constraint.set,
                "on": mapping_json(&constraint.on),
                "test": constraint.test,
                "written": constraint.written,
                "instantiation": constraint.instantiation,
                "rule": constraint.rule,
                "condition": constraint.condition,
            })
        })
        .collect()
}

/// `explain formation`: the base instantiation, the firings the rule summarizes and the
/// operator selection knowledge among them.
fn formation_text(name: &str, label: &str, explanation: &Explanation) -> String {
    let kind = if label.starts_with(" (j") { "justification" } else { "chunk" };
    let rule = "-".repeat(84);
    let mut text = format!("{rule}\nThe formation of {kind} '{name}'{label}\n{rule}\n\n");
    match explanation.firings.first() {
        Some(base) => text.push_str(&format!(
            "Initial base instantiation (i 1) that fired when {} matched, in decision {}, and made the {kind}'s result.\n\n",
            base.rule, explanation.decision
        )),
        None => text.push_str(&format!("Learned in decision {}.\n\n", explanation.decision)),
    }
    text.push_str(&format!(
        "This {kind} summarizes the problem-solving involved in the following {} rule firings:\n",
        explanation.firings.len()
    ));
    for (index, firing) in explanation.firings.iter().enumerate() {
        text.push_str(&format!("   i {} ({})\n", index + 1, firing.rule));
    }
    if explanation.selection_knowledge.is_empty() {
        text.push_str("\nNo operator selection knowledge was included.\n");
    } else {
        text.push_str("\nOperator selection knowledge included (the preferences that selected a substate operator the explanation tested):\n");
        for (number, rule) in &explanation.selection_knowledge {
            text.push_str(&format!("   i {number} ({rule})\n"));
        }
    }
    text
}

/// `explain stats`, laid out as Soar's.
fn stats(
    name: &str,
    label: &str,
    actions: usize,
    explanation: &Explanation,
) -> (String, serde_json::Value) {
    let rule = "=".repeat(59);
    let literal = explanation
        .identity_sets
        .iter()
        .filter(|set| matches!(set.mapping, IdentityMapping::Literal(_)))
        .count();
    let on_variables = explanation
        .constraints
        .iter()
        .filter(|constraint| matches!(constraint.on, IdentityMapping::Variable(_)))
        .count();
    let base = explanation
        .firings
        .first()
        .map_or_else(|| "none".to_owned(), |firing| format!("i 1 ({})", firing.rule));
    let line = |label: &str, value: String| format!("{label:<59}{value}\n");
    let mut text = format!("{rule}\nStatistics for '{name}'{label}:\n{rule}\n");
    text.push_str(&line("Number of conditions", explanation.grounds.len().to_string()));
    text.push_str(&line("Number of negated conditions", explanation.negations.len().to_string()));
    text.push_str(&line("Number of actions", actions.to_string()));
    text.push_str(&line("Base instantiation", base));
    text.push_str(&line("Learned in decision", explanation.decision.to_string()));
    text.push_str(&format!("\n{rule}\n{:>37}\n{rule}\n", "Work Performed"));
    text.push_str(&line(
        "Instantiations backtraced through",
        explanation.firings.len().to_string(),
    ));
    text.push_str(&line(
        "Operator selection knowledge included",
        explanation.selection_knowledge.len().to_string(),
    ));
    text.push_str(&line("Identities", explanation.identities.len().to_string()));
    text.push_str(&line("Identity sets", explanation.identity_sets.len().to_string()));
    text.push_str(&line("Identity sets literalized", literal.to_string()));
    text.push_str(&line("Constraints collected", explanation.constraints.len().to_string()));
    text.push_str(&line("Constraints on variables of the rule", on_variables.to_string()));
    let json = json!({
        "name": name,
        "conditions": explanation.grounds.len(),
        "negated_conditions": explanation.negations.len(),
        "actions": actions,
        "base_instantiation": explanation.firings.first().map(|firing| &firing.rule),
        "decision": explanation.decision,
        "instantiations_backtraced": explanation.firings.len(),
        "selection_knowledge": explanation.selection_knowledge.len(),
        "identities": explanation.identities.len(),
        "identity_sets": explanation.identity_sets.len(),
        "identity_sets_literalized": literal,
        "constraints": explanation.constraints.len(),
        "constraints_on_variables": on_variables,
    });
    (text, json)
}

/// What `explain SETTING on|off` replies.
fn explain_setting_changed(setting: &str, on: bool) -> String {
    let state = if on { "on" } else { "off" };
    match (setting, on) {
        ("all", true) => "Will monitor all chunks created.\n".to_owned(),
        ("all", false) => "Will monitor only chunks from rules recorded with `explain record`; Tern records every learned rule's explanation either way.\n".to_owned(),
        ("justifications", true) => "Will record justifications created.\n".to_owned(),
        ("justifications", false) => {
            "Will not record justifications; Tern records them either way.\n".to_owned()
        }
        ("only-chunk-identities", _) => format!(
            "{setting} is now {state}\n`explain identity` shows {}.\n",
            if on {
                "only the identity sets the chunk's conditions carry"
            } else {
                "every identity set of the explanation"
            }
        ),
        _ => format!(
            "{setting} is now {state}\nNote: Tern records {setting}; it writes no report.\n"
        ),
    }
}

/// The operator selection knowledge of an explanation, as JSON: each firing's number and rule.
fn knowledge_json(explanation: &Explanation) -> Vec<serde_json::Value> {
    explanation
        .selection_knowledge
        .iter()
        .map(|(number, rule)| json!({ "instantiation": number, "rule": rule }))
        .collect()
}

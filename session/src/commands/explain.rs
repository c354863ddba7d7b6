//! `explain`: how a chunk or justification was learned. The runtime records, when it learns a
//! rule, the firings of the substate it backtraced through and, for each superstate WME it
//! found, the rule condition that matched it and the learned rule's condition it became
//! ([`tern_runtime::agent::Explanation`]); this command shows that record.
//!
//! Soar 9.6 records explanations only for rules it was told to watch (`explain all on`) and
//! spreads them over several subcommands; Tern records every learned rule's explanation and
//! shows all of it at once: `explain NAME` (or Soar's `explain chunk NAME`).

use serde_json::json;
use tern_runtime::agent::Explanation;

use super::print::kind_name;
use crate::session::{CommandError, Session};

impl Session {
    pub(crate) fn explain(&mut self, args: &[&str]) -> Result<(), CommandError> {
        match args {
            [] => {
                self.list_explained();
                Ok(())
            }
            [name] | ["chunk" | "c", name] if !name.starts_with('-') => self.explain_rule(name),
            _ => Err(CommandError::Usage("usage: explain [NAME] | explain chunk NAME".into())),
        }
    }

    /// The learned rules that have an explanation, newest first.
    fn list_explained(&mut self) {
        let mut names: Vec<String> = self
            .agent
            .productions()
            .in_load_order()
            .into_iter()
            .filter(|(_, info)| info.explanation.is_some())
            .map(|(_, info)| info.name.clone())
            .collect();
        names.reverse();
        let text = if names.is_empty() {
            "No learned rules to explain.\n".to_owned()
        } else {
            let mut text = String::from("Learned rules that can be explained:\n");
            for name in &names {
                text.push_str(&format!("  {name}\n"));
            }
            text
        };
        self.reply_data(json!({ "rules": names }), text);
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

//! `preferences [ID] [ATTR] [--names|--timetags|--wmes] [--object]`: the preferences for a
//! slot by kind, each with its support (`:O` or `:I`) and, on request, the rule and the WMEs
//! behind it.

use serde_json::json;
use tern_compiler::ir::PreferenceKind;
use tern_compiler::symbols::Symbol;
use tern_runtime::agent::inspect::{PreferenceView, SlotView};

use super::spec::Parsed;
use crate::session::{CommandError, Session};

/// How much of each preference's source to show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    None,
    Names,
    Timetags,
    Wmes,
}

impl Session {
    pub(crate) fn preferences(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let source = if parsed.has("wmes") {
            Source::Wmes
        } else if parsed.has("timetags") {
            Source::Timetags
        } else if parsed.has("names") {
            Source::Names
        } else {
            Source::None
        };
        let (id, attr) = match parsed.positional.as_slice() {
            [] => (None, None),
            [id] => (Some(*id), None),
            [id, attr, ..] => (Some(*id), Some(attr.trim_start_matches('^'))),
        };
        let id = match id {
            None => self
                .agent
                .bottom_state()
                .ok_or_else(|| CommandError::Usage("preferences: the agent has no state".into()))?,
            Some(name) => self.agent.symbols().identifiers.find(name).ok_or_else(|| {
                CommandError::Usage(format!(
                    "preferences: there is no identifier `{name}`; the states are {}",
                    self.state_names()
                ))
            })?,
        };
        let slots: Vec<SlotView> = if parsed.has("object") {
            self.agent
                .slot_attributes(id)
                .into_iter()
                .filter_map(|attr| self.agent.slot_preferences(id, attr))
                .collect()
        } else {
            let attr_name = attr.unwrap_or("operator");
            let slot = self
                .agent
                .slot_attributes(id)
                .into_iter()
                .find(|&a| {
                    self.agent.symbols().display(a) == attr_name
                        || self.agent.symbols().str_of(a) == Some(attr_name)
                })
                .and_then(|attr| self.agent.slot_preferences(id, attr));
            match slot {
                Some(slot) => vec![slot],
                None => {
                    let symbols = self.agent.symbols();
                    let attributes: Vec<String> = self
                        .agent
                        .slot_attributes(id)
                        .into_iter()
                        .map(|attr| symbols.display(attr))
                        .collect();
                    return Err(CommandError::Usage(format!(
                        "preferences: {} has no preferences for ^{attr_name}; {}",
                        symbols.display(id),
                        if attributes.is_empty() {
                            "it has none at all".to_owned()
                        } else {
                            format!("it has some for ^{}", attributes.join(" ^"))
                        }
                    )));
                }
            }
        };
        let mut text = String::new();
        for slot in &slots {
            text.push_str(&self.format_slot(slot, source));
        }
        let json = json!({
            "slots": slots.iter().map(|slot| self.slot_json(slot)).collect::<Vec<_>>(),
        });
        self.reply_data(json, text);
        Ok(())
    }

    fn format_slot(&self, slot: &SlotView, source: Source) -> String {
        let symbols = self.agent.symbols();
        let mut text = format!(
            "\nPreferences for {} ^{}:\n",
            symbols.display(slot.id),
            symbols.display(slot.attr)
        );
        let mut kind: Option<PreferenceKind> = None;
        for preference in &slot.preferences {
            if kind != Some(preference.kind) {
                kind = Some(preference.kind);
                text.push_str(&format!("\n{}s:\n", kind_title(preference.kind)));
            }
            text.push_str(&self.format_preference(preference, slot.context));
            match source {
                Source::None => {}
                Source::Names => text.push_str(&format!("    From {}\n", preference.rule)),
                Source::Timetags => {
                    let tags: Vec<String> =
                        preference.wmes.iter().map(|w| w.data.timetag.to_string()).collect();
                    text.push_str(&format!("    From {} {}\n", preference.rule, tags.join(" ")));
                }
                Source::Wmes => {
                    text.push_str(&format!("    From {}\n", preference.rule));
                    for wme in &preference.wmes {
                        text.push_str(&format!("      {}\n", self.matched_wme_text(&wme.data)));
                    }
                }
            }
        }
        text
    }

    /// `  O2 (apple) + :I` for an operator, `  (S1 ^count 3) + :O` for anything else.
    fn format_preference(&self, preference: &PreferenceView, context: bool) -> String {
        let symbols = self.agent.symbols();
        let mut line = String::from("  ");
        if context {
            line.push_str(&self.object_trace(preference.value));
        } else {
            line.push_str(&format!(
                "({} ^{} {})",
                symbols.display(preference.id),
                symbols.display(preference.attr),
                symbols.display(preference.value)
            ));
        }
        line.push(' ');
        line.push_str(preference.kind.symbol());
        if let Some(referent) = preference.referent {
            line.push(' ');
            if context && referent.is_identifier() {
                line.push_str(&self.object_trace(referent));
            } else {
                line.push_str(&symbols.display(referent));
            }
        }
        line.push_str(if preference.o_supported { " :O" } else { " :I" });
        line.push('\n');
        line
    }

    /// `O2 (apple)`: an identifier with its `^name`, as the decision trace shows operators.
    fn object_trace(&self, id: Symbol) -> String {
        let shown = self.agent.symbols().display(id);
        match self.object_name(id) {
            Some(name) => format!("{shown} ({name})"),
            None => shown,
        }
    }

    fn matched_wme_text(&self, data: &tern_runtime::Wme) -> String {
        let symbols = self.agent.symbols();
        format!(
            "({}: {} ^{} {}{})",
            data.timetag,
            symbols.display(data.id),
            symbols.display(data.attr),
            symbols.display(data.value),
            if data.acceptable { " +" } else { "" }
        )
    }

    fn slot_json(&self, slot: &SlotView) -> serde_json::Value {
        let symbols = self.agent.symbols();
        json!({
            "id": symbols.display(slot.id),
            "attr": symbols.display(slot.attr),
            "preferences": slot.preferences.iter().map(|p| json!({
                "kind": kind_title(p.kind),
                "value": symbols.display(p.value),
                "referent": p.referent.map(|r| symbols.display(r)),
                "support": if p.o_supported { "o" } else { "i" },
                "rule": p.rule,
                "wmes": p.wmes.iter().map(|w| self.matched_wme_text(&w.data)).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })
    }
}

/// The kind's name as Soar's `preferences` heads its list (`acceptables:`).
fn kind_title(kind: PreferenceKind) -> &'static str {
    match kind {
        PreferenceKind::Acceptable => "acceptable",
        PreferenceKind::Require => "require",
        PreferenceKind::Reject => "reject",
        PreferenceKind::Prohibit => "prohibit",
        PreferenceKind::UnaryIndifferent => "unary indifferent",
        PreferenceKind::Best => "best",
        PreferenceKind::Worst => "worst",
        PreferenceKind::BinaryIndifferent => "binary indifferent",
        PreferenceKind::Better => "better",
        PreferenceKind::Worse => "worse",
        PreferenceKind::NumericIndifferent => "numeric indifferent",
    }
}

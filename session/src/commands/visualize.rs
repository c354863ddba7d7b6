//! `visualize wm|rete FILE`: working memory or the Rete network as a Graphviz file
//! (`dot -Tsvg FILE` draws it).

use std::fmt::Write as _;

use super::parse_number;
use super::spec::Parsed;
use crate::session::{CommandError, Session};

impl Session {
    pub(crate) fn visualize(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let (what, path) = (parsed.positional[0], parsed.positional[1]);
        let dot = match what {
            "wm" | "wmes" | "working-memory" => {
                let depth: u32 = match parsed.value("depth") {
                    Some(text) => parse_number("visualize", "depth", text)?,
                    None => 100,
                };
                let root = match parsed.value("id") {
                    Some(name) => self.agent.symbols().identifiers.find(name).ok_or_else(|| {
                        CommandError::Usage(format!(
                            "visualize: there is no identifier `{name}`; the states are {}",
                            self.state_names()
                        ))
                    })?,
                    None => *self.agent.goal_ids().first().ok_or_else(|| {
                        CommandError::Usage("visualize: the agent has no state".into())
                    })?,
                };
                self.working_memory_dot(root, depth)
            }
            "rete" | "network" => {
                let symbols = self.agent.symbols();
                self.agent.network().to_dot(&|symbol| symbols.display(symbol))
            }
            other => {
                return Err(CommandError::Usage(format!(
                    "visualize: `{other}` is not something to draw; valid: wm rete"
                )));
            }
        };
        std::fs::write(path, &dot).map_err(|error| {
            CommandError::Usage(format!("visualize: cannot write `{path}`: {error}"))
        })?;
        self.reply(&format!("Wrote {path}\n"));
        Ok(())
    }

    /// Working memory from `root` as a digraph: identifiers as ellipses, constants as boxes
    /// (one per WME, so the drawing stays a tree where working memory is one), attributes
    /// as edge labels, acceptable preferences dashed.
    pub(crate) fn working_memory_dot(
        &self,
        root: tern_compiler::symbols::Symbol,
        depth: u32,
    ) -> String {
        let symbols = self.agent.symbols();
        let escape = |text: String| text.replace('\\', "\\\\").replace('"', "\\\"");
        let mut out =
            String::from("digraph wm {\n  rankdir=LR;\n  node [fontname=\"monospace\"];\n");
        let objects = self.agent.print_objects(root, depth);
        let mut constants = 0;
        for object in &objects {
            let id = symbols.display(object.id);
            let _ = writeln!(out, "  \"{id}\" [shape=ellipse];");
            for &wme in &object.wmes {
                let Some(data) = self.agent.wme_data(wme) else { continue };
                let attr = escape(symbols.display(data.attr));
                let target = if data.value.is_identifier() {
                    format!("\"{}\"", symbols.display(data.value))
                } else {
                    constants += 1;
                    let name = format!("c{constants}");
                    let _ = writeln!(
                        out,
                        "  {name} [shape=box, label=\"{}\"];",
                        escape(symbols.display(data.value))
                    );
                    name
                };
                let style = if data.acceptable { ", style=dashed" } else { "" };
                let plus = if data.acceptable { " +" } else { "" };
                let _ = writeln!(out, "  \"{id}\" -> {target} [label=\"{attr}{plus}\"{style}];");
            }
        }
        out.push_str("}\n");
        out
    }
}

//! The `smem` and `epmem` commands, `smem --add {...}` items and `print @`.
//!
//! Each handler takes the agent and the command's words and returns the reply text, or a
//! one-line error naming what was wrong and what would be valid; the session writes either.
//! Replies use Soar 9.6.3's wording where it is known (`Semantic memory enabled.`,
//! `trigger is now dc`, the `epmem --print` layout).

use std::fmt::Write;

use tern_compiler::symbols::{ConstantTable, Symbol};
use tern_grammar::ast;
use tern_runtime::Agent;
use tern_runtime::memory::epmem::{Force, Trigger};
use tern_runtime::memory::smem::{
    ActivationMode, CueElement, CueValue, DatabaseChoice, Query, SmemValue,
};
use tern_runtime::memory::store::Database;

use super::spec::Parsed;
use super::table::{EPMEM_PARAMETERS, SMEM_PARAMETERS};
use crate::session::CommandError;

fn usage(message: impl Into<String>) -> CommandError {
    CommandError::Usage(message.into())
}

/// `smem --add {...}` read as an item of a file.
pub fn smem_add(agent: &mut Agent, add: &ast::SmemAdd) -> Result<String, CommandError> {
    if let Err(message) = agent.smem_add(add) {
        return Err(smem_store_error(agent, usage(message)));
    }
    Ok("Knowledge added to semantic memory.\n".into())
}

/// The error of a command that writes to semantic memory; when the database failed (it then
/// refuses writes), it also says that the agent's memory holds changes the database does not,
/// and how to make them agree, as a failure during a run does.
fn smem_store_error(agent: &Agent, error: CommandError) -> CommandError {
    match error {
        CommandError::Usage(message) if agent.smem().store_failure().is_some() => usage(format!(
            "{message}; the agent's semantic memory holds changes the database does not; \
             `smem --init` reloads the database"
        )),
        other => other,
    }
}

fn on_off(command: &str, name: &str, value: &str) -> Result<bool, CommandError> {
    match value {
        "on" => Ok(true),
        "off" => Ok(false),
        other => Err(usage(format!(
            "{command} --set {name}: `{other}` is not a valid value; valid: on, off"
        ))),
    }
}

fn on_off_text(value: bool) -> &'static str {
    if value { "on" } else { "off" }
}

fn database_choice(command: &str, value: &str) -> Result<DatabaseChoice, CommandError> {
    match value {
        "memory" => Ok(DatabaseChoice::Memory),
        "file" => Ok(DatabaseChoice::File),
        other => Err(usage(format!(
            "{command} --set database: `{other}` is not a valid value; valid: memory, file"
        ))),
    }
}

/// `NAME<spaces>VALUE` in 40 columns, as Soar's statistics are laid out.
fn item(name: &str, value: impl std::fmt::Display) -> String {
    let value = value.to_string();
    let pad = 40usize.saturating_sub(name.len() + value.len() + 1).max(1);
    format!("{name}:{}{value}\n", " ".repeat(pad))
}

fn header(title: &str) -> String {
    let bar = "=".repeat(40);
    let left = 40usize.saturating_sub(title.len()) / 2;
    let right = 40usize.saturating_sub(title.len() + left);
    format!("{bar}\n{}{title}{}\n{bar}\n", " ".repeat(left), " ".repeat(right))
}

// =============================================================================================
// smem
// =============================================================================================

/// `smem ...`, parsed against its declaration.
pub fn smem(agent: &mut Agent, parsed: &Parsed) -> Result<String, CommandError> {
    let Some((option, values)) = parsed.options.first() else {
        return Ok(smem_settings(agent));
    };
    if parsed.options.len() > 1 || !parsed.positional.is_empty() {
        return Err(parsed.error("give one option"));
    }
    match (*option, values.as_slice()) {
        ("enable" | "on", _) => {
            agent.memories_mut().smem.settings.learning = true;
            if let Err(error) = agent.smem_connect() {
                agent.memories_mut().smem.settings.learning = false;
                return Err(usage(error.to_string()));
            }
            Ok("Semantic memory enabled.\n".into())
        }
        ("disable" | "off", _) => {
            agent.memories_mut().smem.settings.learning = false;
            Ok("Semantic memory disabled.\n".into())
        }
        ("add", [body]) => {
            let (objects, diagnostics) = tern_grammar::parse_smem_add_body(body, 0);
            if let Some(diagnostic) = diagnostics.iter().find(|d| d.is_error()) {
                return Err(usage(format!("smem --add: {}", diagnostic.message)));
            }
            let add = ast::SmemAdd { objects, span: tern_grammar::span::Span::SYNTHETIC };
            smem_add(agent, &add)
        }
        ("get", [name]) => smem_get(agent, name),
        ("set", [name, value]) => smem_set(agent, name, value),
        ("init", _) => {
            let memories = agent.memories_mut();
            memories.smem.disconnect().map_err(|e| usage(e.to_string()))?;
            if memories.smem.settings.database == DatabaseChoice::Memory {
                // An in-memory database is the memory itself: it starts empty again.
                memories.smem.clear().map_err(|e| usage(e.to_string()))?;
            }
            agent.smem_connect().map_err(|e| usage(e.to_string()))?;
            Ok("Semantic memory system re-initialized.\n".into())
        }
        ("clear", _) => {
            agent.smem_connect().map_err(|e| usage(e.to_string()))?;
            let memories = agent.memories_mut();
            let cleared = memories.smem.clear().and_then(|()| memories.smem.commit());
            if let Err(error) = cleared {
                return Err(smem_store_error(agent, usage(error.to_string())));
            }
            Ok("Semantic memory system cleared.\n".into())
        }
        ("stats", []) => Ok(smem_stats(agent, None)),
        ("stats", [name]) => smem_stats_item(agent, name),
        ("query", [cue]) => smem_query(agent, cue, 1),
        ("query", [cue, count]) => {
            let count: usize = count.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                usage(format!(
                    "smem --query: `{count}` is not a count; give a whole number above 0"
                ))
            })?;
            smem_query(agent, cue, count)
        }
        ("remove", [clause, ..]) => {
            smem_remove(agent, clause).map_err(|error| smem_store_error(agent, error))
        }
        ("backup", [path]) => {
            agent.smem_connect().map_err(|e| usage(e.to_string()))?;
            agent
                .memories_mut()
                .smem
                .backup(std::path::Path::new(path))
                .map_err(|error| usage(format!("smem --backup: {error}")))?;
            Ok(format!("SMem| Database backed up to {path}\n"))
        }
        ("timers", _) => Ok("Tern keeps no semantic memory timers.\n".into()),
        _ => Err(parsed.error("wrong arguments")),
    }
}

fn smem_value(agent: &Agent, name: &str) -> Option<String> {
    let settings = &agent.smem().settings;
    Some(match name {
        "learning" => on_off_text(settings.learning).into(),
        "database" => settings.database.name().into(),
        "path" => settings.path.clone(),
        "append" => on_off_text(settings.append).into(),
        "lazy-commit" => on_off_text(settings.lazy_commit).into(),
        "activation-mode" => match settings.activation_mode {
            ActivationMode::Recency => "recency",
            ActivationMode::Frequency => "frequency",
            ActivationMode::BaseLevel => "base-level",
        }
        .into(),
        "activate-on-query" => on_off_text(settings.activate_on_query).into(),
        other => match settings.passive.iter().find(|(n, _)| *n == other) {
            Some((_, value)) => value.clone(),
            None => smem_default(other)?.to_owned(),
        },
    })
}

fn smem_settings(agent: &Agent) -> String {
    let mut out = header("Semantic Memory Settings");
    for name in SMEM_PARAMETERS.iter().copied() {
        if let Some(value) = smem_value(agent, name) {
            out.push_str(&item(name, value));
        }
    }
    out
}

fn smem_get(agent: &Agent, name: &str) -> Result<String, CommandError> {
    smem_value(agent, name).map(|value| format!("{value}\n")).ok_or_else(|| {
        usage(format!(
            "smem --get: unknown parameter `{name}`; valid: {}",
            SMEM_PARAMETERS.join(", ")
        ))
    })
}

fn smem_set(agent: &mut Agent, name: &str, value: &str) -> Result<String, CommandError> {
    let connected = agent.smem().is_connected();
    let protected = ["append", "lazy-commit", "page-size", "cache-size", "optimization"];
    if connected && protected.contains(&name) {
        return Err(usage(format!(
            "smem --set {name}: this parameter is protected while the semantic memory database \
             is open"
        )));
    }
    let mut note = String::new();
    {
        let memories = agent.memories_mut();
        let settings = &mut memories.smem.settings;
        match name {
            "learning" => settings.learning = on_off("smem", name, value)?,
            "database" => {
                settings.database = database_choice("smem", value)?;
                if connected {
                    note = "To finalize database switch, issue an smem --init command.\n".into();
                }
            }
            "path" => {
                settings.path = value.to_owned();
                if connected {
                    note = "To finalize database switch, issue an smem --init command.\n".into();
                }
            }
            "append" => settings.append = on_off("smem", name, value)?,
            "lazy-commit" => settings.lazy_commit = on_off("smem", name, value)?,
            "activation-mode" => {
                settings.activation_mode = match value {
                    "recency" => ActivationMode::Recency,
                    "frequency" => ActivationMode::Frequency,
                    "base-level" => ActivationMode::BaseLevel,
                    other => {
                        return Err(usage(format!(
                            "smem --set activation-mode: `{other}` is not a valid value; valid: \
                             recency, frequency, base-level"
                        )));
                    }
                }
            }
            "activate-on-query" => settings.activate_on_query = on_off("smem", name, value)?,
            other => match settings.passive.iter_mut().find(|(n, _)| *n == other) {
                Some(entry) => {
                    entry.1 = value.to_owned();
                    note = not_implemented(other);
                }
                None => {
                    // Parameters of Soar 9.6.3 the runtime does not keep: stored here.
                    settings.passive.push((unstored(other), value.to_owned()));
                    note = not_implemented(other);
                }
            },
        }
    }
    if name == "learning"
        && value == "on"
        && let Err(error) = agent.smem_connect()
    {
        agent.memories_mut().smem.settings.learning = false;
        return Err(usage(error.to_string()));
    }
    Ok(format!("{name} = {value}\n{note}"))
}

/// Soar 9.6.3's default of an smem parameter the runtime does not list.
fn smem_default(name: &str) -> Option<&'static str> {
    Some(match name {
        "spreading-baseline" => "0.0001",
        "spreading-continue-probability" => "0.9",
        "spreading-loop-avoidance" => "off",
        "spreading-edge-updating" => "off",
        "spreading-wma-source" => "off",
        "spreading-edge-update-factor" => "0.99",
        "spreading-depth-limit" => "10",
        "spreading-limit" => "300",
        "spreading-traversal" => "deterministic",
        "spreading-direction" => "forwards",
        "spreading-time" => "query",
        "spreading-crawl-time" => "commit",
        "base-unused-age-offset" => "0",
        "mirroring" => "off",
        "merge" => "add",
        _ => return None,
    })
}

/// The warning after setting a parameter whose behaviour Tern does not have.
fn not_implemented(name: &str) -> String {
    let what = if name.starts_with("spreading") {
        "spreading activation is not provided"
    } else if name.starts_with("base-") || name == "thresh" {
        "base-level activation is taken as recency"
    } else if ["page-size", "cache-size", "optimization", "timers"].contains(&name) {
        "SQLite's settings are Tern's own"
    } else {
        "the behaviour is not implemented"
    };
    format!("Warning: {name} is stored; {what} (docs/LANGUAGE.md, Semantic and episodic memory).\n")
}

/// A parameter name the runtime's settings do not list yet, as the `&'static str` they keep:
/// one of the declared names (the parser accepts no other).
fn unstored(name: &str) -> &'static str {
    SMEM_PARAMETERS.iter().copied().find(|known| *known == name).unwrap_or("spreading")
}

fn smem_stats_rows(agent: &Agent) -> Vec<(&'static str, String)> {
    let smem = agent.smem();
    vec![
        ("SQLite Version", Database::sqlite_version().to_owned()),
        ("Retrieves", smem.stats.retrieves.to_string()),
        ("Queries", smem.stats.queries.to_string()),
        ("Stores", smem.stats.stores.to_string()),
        ("Activation Updates", smem.stats.activation_updates.to_string()),
        ("Nodes", smem.lti_count().to_string()),
        ("Edges", smem.augmentation_count().to_string()),
    ]
}

fn smem_stats(agent: &Agent, _name: Option<&str>) -> String {
    let mut out = header("Semantic Memory Statistics");
    for (name, value) in smem_stats_rows(agent) {
        out.push_str(&item(name, value));
    }
    out
}

fn smem_stats_item(agent: &Agent, name: &str) -> Result<String, CommandError> {
    let rows = smem_stats_rows(agent);
    let wanted = name.to_ascii_lowercase().replace('-', " ");
    rows.iter()
        .find(|(row, _)| row.to_ascii_lowercase() == wanted)
        .map(|(_, value)| format!("{value}\n"))
        .ok_or_else(|| {
            let names: Vec<String> =
                rows.iter().map(|(row, _)| row.to_ascii_lowercase().replace(' ', "-")).collect();
            usage(format!("smem --stats: unknown statistic `{name}`; valid: {}", names.join(", ")))
        })
}

// ---------------------------------------------------------------------------------------------
// Cues written on the command line, read by the grammar's `smem --add` parser
// ---------------------------------------------------------------------------------------------

/// The objects of a cue or clause, or the first error the grammar found.
fn parse_cue(text: &str) -> Result<Vec<ast::SmemCueObject>, String> {
    let (objects, diagnostics) = tern_grammar::parse_smem_cue(text, 0);
    if let Some(diagnostic) = diagnostics.iter().find(|d| d.is_error()) {
        return Err(format!("Error: {}", diagnostic.message));
    }
    if objects.is_empty() {
        return Err("Error: give a clause such as {(<q> ^name bob)}".into());
    }
    Ok(objects)
}

fn constant_symbol(constants: &mut ConstantTable, constant: &ast::Constant) -> Symbol {
    match &constant.value {
        ast::ConstantValue::Symbol(text) => constants.symbol(text),
        ast::ConstantValue::Integer(value) => constants.integer(*value),
        ast::ConstantValue::Float(value) => constants.float(*value),
    }
}

fn smem_query(agent: &mut Agent, text: &str, count: usize) -> Result<String, CommandError> {
    let parse_error = |detail: String| usage(format!("Error while parsing query\n{detail}"));
    let objects = parse_cue(text).map_err(parse_error)?;
    let ast::SmemNode::Variable(root) = &objects[0].id else {
        return Err(parse_error("Error: The cue must be a variable.".into()));
    };
    let root = root.name.clone();
    agent.smem_connect().map_err(|e| usage(e.to_string()))?;
    let memories = agent.memories_mut();
    let mut query = Query::default();
    let is_root =
        |node: &ast::SmemNode| matches!(node, ast::SmemNode::Variable(v) if v.name == root);
    for object in objects.iter().filter(|object| is_root(&object.id)) {
        for attribute in &object.attributes {
            let attr = constant_symbol(memories.constants, &attribute.attr);
            let list = if attribute.negated { &mut query.negative } else { &mut query.positive };
            if attribute.values.is_empty() {
                list.push(CueElement { attr, value: CueValue::Any });
            }
            for value in &attribute.values {
                let value = match value {
                    ast::SmemValue::Node(ast::SmemNode::Variable(_)) => CueValue::Any,
                    ast::SmemValue::Node(ast::SmemNode::Lti { number, .. }) => {
                        CueValue::Lti(*number)
                    }
                    ast::SmemValue::Constant(constant) => {
                        CueValue::Constant(constant_symbol(memories.constants, constant))
                    }
                };
                list.push(CueElement { attr, value });
            }
        }
    }
    let found =
        memories.smem.query(&query, memories.constants, count).map_err(|e| usage(e.to_string()))?;
    let mut out = String::new();
    if found.is_empty() {
        out.push_str("SMem| No results for query.\n");
    }
    for lti in found {
        let _ = writeln!(out, "{}", memories.smem.format_lti(lti, memories.constants));
    }
    out.push_str("SMem| Query complete.\n");
    Ok(out)
}

fn smem_remove(agent: &mut Agent, text: &str) -> Result<String, CommandError> {
    let failed = |detail: String| usage(format!("Error while attempting removal.\n{detail}"));
    let objects = parse_cue(text).map_err(failed)?;
    agent.smem_connect().map_err(|e| usage(e.to_string()))?;
    for object in &objects {
        let ast::SmemNode::Lti { number: lti, .. } = object.id else {
            return Err(failed(
                "Error: the identifier of a removal must be an LTI such as @3".into(),
            ));
        };
        let memories = agent.memories_mut();
        if !memories.smem.contains(lti) {
            return Err(failed("Error: No LTI found for that id.".into()));
        }
        if object.attributes.is_empty() {
            memories.smem.remove(lti, None, &[], memories.constants).map_err(failed)?;
        }
        for attribute in &object.attributes {
            let attr = constant_symbol(memories.constants, &attribute.attr);
            let values: Vec<SmemValue> = attribute
                .values
                .iter()
                .filter_map(|value| match value {
                    ast::SmemValue::Node(ast::SmemNode::Lti { number, .. }) => {
                        Some(SmemValue::Lti(*number))
                    }
                    // `*` (or a variable) stands for every value of the attribute.
                    ast::SmemValue::Constant(ast::Constant {
                        value: ast::ConstantValue::Symbol(text),
                        ..
                    }) if text == "*" => None,
                    ast::SmemValue::Constant(constant) => {
                        Some(SmemValue::Constant(constant_symbol(memories.constants, constant)))
                    }
                    ast::SmemValue::Node(ast::SmemNode::Variable(_)) => None,
                })
                .collect();
            memories.smem.remove(lti, Some(attr), &values, memories.constants).map_err(failed)?;
        }
        memories.smem.commit().map_err(|e| usage(e.to_string()))?;
    }
    Ok("SMem| Removal complete.\n".into())
}

// =============================================================================================
// print @
// =============================================================================================

/// `print @`, `print @N`, `print @N --depth D`.
pub fn print_lti(agent: &mut Agent, words: &[&str], depth: u32) -> Result<String, CommandError> {
    let target = match words {
        [word] => Some(*word),
        [] => None,
        _ => {
            return Err(usage(format!(
                "print: `{}` is more than one long-term identifier; use print @, print @N [--depth D]",
                words.join(" ")
            )));
        }
    };
    agent.smem_connect().map_err(|e| usage(e.to_string()))?;
    let memories = agent.memories_mut();
    match target.unwrap_or("@") {
        "@" => memories.smem.print_all(memories.constants).map_err(|e| usage(e.to_string())),
        word => {
            let number: u64 = word[1..].parse().map_err(|_| {
                usage(format!(
                    "print: `{word}` is not a long-term identifier; write @ and a number"
                ))
            })?;
            if !memories.smem.contains(number) {
                return Err(usage(format!("print: there is no long-term identifier @{number}")));
            }
            memories
                .smem
                .print_from(number, depth.max(1), memories.constants)
                .map_err(|e| usage(e.to_string()))
        }
    }
}

// =============================================================================================
// epmem
// =============================================================================================

/// `epmem ...`, parsed against its declaration.
pub fn epmem(agent: &mut Agent, parsed: &Parsed) -> Result<String, CommandError> {
    let Some((option, values)) = parsed.options.first() else {
        return Ok(epmem_settings(agent));
    };
    if parsed.options.len() > 1 || !parsed.positional.is_empty() {
        return Err(parsed.error("give one option"));
    }
    match (*option, values.as_slice()) {
        ("enable" | "on", _) => {
            epmem_set(agent, "learning", "on")?;
            Ok("Episodic memory enabled.\n".into())
        }
        ("disable" | "off", _) => {
            epmem_set(agent, "learning", "off")?;
            Ok("Episodic memory disabled.\n".into())
        }
        ("get", [name]) => epmem_value(agent, name).map(|v| format!("{v}\n")).ok_or_else(|| {
            usage(format!(
                "epmem --get: unknown parameter `{name}`; valid: {}",
                EPMEM_PARAMETERS.join(", ")
            ))
        }),
        ("set", [name, value]) => epmem_set(agent, name, value),
        ("init", _) => {
            let memories = agent.memories_mut();
            if memories.epmem.settings.database == DatabaseChoice::Memory {
                memories.epmem.reset();
            } else {
                memories.epmem.disconnect().map_err(|e| usage(e.to_string()))?;
            }
            agent.epmem_connect().map_err(|e| usage(e.to_string()))?;
            Ok("EpMem| Episodic memory system re-initialized.\n".into())
        }
        ("print", [episode]) => {
            let episode: u64 = episode.parse().map_err(|_| {
                usage(format!("epmem --print: `{episode}` is not an episode number"))
            })?;
            agent.epmem_connect().map_err(|e| usage(e.to_string()))?;
            if !agent.epmem().is_valid_episode(episode) {
                return Err(usage(format!(
                    "epmem --print: there is no episode {episode}; episodes run from 1 to {}",
                    agent.epmem().episode_count()
                )));
            }
            let memories = agent.memories_mut();
            Ok(format!("{}\n", memories.epmem.print_episode(episode, memories.constants)))
        }
        ("stats", []) => {
            let mut out = header("Episodic Memory Statistics");
            for (name, value) in epmem_stats_rows(agent) {
                out.push_str(&item(name, value));
            }
            Ok(out)
        }
        ("stats", [name]) => {
            let rows = epmem_stats_rows(agent);
            let wanted = name.to_ascii_lowercase().replace('-', " ");
            rows.iter()
                .find(|(row, _)| row.to_ascii_lowercase() == wanted)
                .map(|(_, value)| format!("{value}\n"))
                .ok_or_else(|| {
                    let names: Vec<String> = rows
                        .iter()
                        .map(|(row, _)| row.to_ascii_lowercase().replace(' ', "-"))
                        .collect();
                    usage(format!(
                        "epmem --stats: unknown statistic `{name}`; valid: {}",
                        names.join(", ")
                    ))
                })
        }
        ("backup", [_]) => Err(CommandError::NotProvided {
            name: "epmem --backup".into(),
            instead: "set `epmem --set database file` and `--set path FILE`: the episodes are then in that file".into(),
        }),
        ("timers", _) => Ok("Tern keeps no episodic memory timers.\n".into()),
        _ => Err(parsed.error("wrong arguments")),
    }
}

fn epmem_value(agent: &Agent, name: &str) -> Option<String> {
    let settings = &agent.epmem().settings;
    Some(match name {
        "learning" => on_off_text(settings.learning).into(),
        "trigger" => settings.trigger.name().into(),
        "phase" => if settings.in_selection_phase { "selection" } else { "output" }.into(),
        "force" => settings.force.name().into(),
        "exclusions" => settings.exclusions.join(", "),
        "balance" => settings.balance.to_string(),
        "graph-match" => on_off_text(settings.graph_match).into(),
        "graph-match-ordering" => settings.graph_match_ordering.clone(),
        "database" => settings.database.name().into(),
        "path" => settings.path.clone(),
        "append" => on_off_text(settings.append).into(),
        "lazy-commit" => on_off_text(settings.lazy_commit).into(),
        "merge" => if settings.merge_add { "add" } else { "none" }.into(),
        other => settings.passive.iter().find(|(n, _)| *n == other)?.1.clone(),
    })
}

fn epmem_settings(agent: &Agent) -> String {
    let mut out = header("Episodic Memory Settings");
    for name in EPMEM_PARAMETERS.iter().copied() {
        if let Some(value) = epmem_value(agent, name) {
            out.push_str(&item(name, value));
        }
    }
    out
}

fn epmem_set(agent: &mut Agent, name: &str, value: &str) -> Result<String, CommandError> {
    let connected = agent.epmem().is_connected();
    let protected = ["append", "lazy-commit", "page-size", "cache-size", "optimization"];
    if connected && protected.contains(&name) {
        return Err(usage(format!(
            "epmem --set {name}: this parameter is protected while the episodic memory database \
             is open"
        )));
    }
    let note = if connected && (name == "database" || name == "path") {
        "To finalize database switch, issue an epmem --init command.\n"
    } else {
        ""
    };
    let reply_value;
    {
        let memories = agent.memories_mut();
        let settings = &mut memories.epmem.settings;
        reply_value = value.to_owned();
        match name {
            "learning" => settings.learning = on_off("epmem", name, value)?,
            "trigger" => {
                settings.trigger = match value {
                    "dc" => Trigger::Dc,
                    "output" => Trigger::Output,
                    "none" => Trigger::None,
                    other => {
                        return Err(usage(format!(
                            "epmem --set trigger: `{other}` is not a valid value; valid: dc, output, none"
                        )));
                    }
                }
            }
            "phase" => match value {
                "output" => settings.in_selection_phase = false,
                "selection" => settings.in_selection_phase = true,
                other => {
                    return Err(usage(format!(
                        "epmem --set phase: `{other}` is not a valid value; valid: output, selection"
                    )));
                }
            },
            "force" => {
                settings.force = match value {
                    "remember" => Force::Remember,
                    "ignore" => Force::Ignore,
                    "off" => Force::Off,
                    other => {
                        return Err(usage(format!(
                            "epmem --set force: `{other}` is not a valid value; valid: remember, ignore, off"
                        )));
                    }
                }
            }
            "exclusions" => match settings.exclusions.iter().position(|e| e == value) {
                Some(position) => {
                    settings.exclusions.remove(position);
                }
                None => settings.exclusions.push(value.to_owned()),
            },
            "balance" => {
                let balance: f64 =
                    value.parse().ok().filter(|b| (0.0..=1.0).contains(b)).ok_or_else(|| {
                        usage(format!("epmem --set balance: `{value}` is not a number from 0 to 1"))
                    })?;
                settings.balance = balance;
            }
            "graph-match" => settings.graph_match = on_off("epmem", name, value)?,
            "graph-match-ordering" => {
                if !["undefined", "dfs", "mcv"].contains(&value) {
                    return Err(usage(format!(
                        "epmem --set graph-match-ordering: `{value}` is not a valid value; valid: undefined, dfs, mcv"
                    )));
                }
                settings.graph_match_ordering = value.to_owned();
            }
            "database" => settings.database = database_choice("epmem", value)?,
            "path" => settings.path = value.to_owned(),
            "append" => settings.append = on_off("epmem", name, value)?,
            "lazy-commit" => settings.lazy_commit = on_off("epmem", name, value)?,
            "merge" => {
                settings.merge_add = match value {
                    "none" => false,
                    "add" => true,
                    other => {
                        return Err(usage(format!(
                            "epmem --set merge: `{other}` is not a valid value; valid: none, add"
                        )));
                    }
                }
            }
            other => match settings.passive.iter_mut().find(|(n, _)| *n == other) {
                Some(entry) => entry.1 = value.to_owned(),
                None => {
                    return Err(usage(format!(
                        "epmem --set: unknown parameter `{other}`; valid: {}",
                        EPMEM_PARAMETERS.join(", ")
                    )));
                }
            },
        }
    }
    if name == "learning"
        && value == "on"
        && let Err(error) = agent.epmem_connect()
    {
        agent.memories_mut().epmem.settings.learning = false;
        return Err(usage(error.to_string()));
    }
    Ok(format!("{name} is now {reply_value}\n{note}"))
}

fn epmem_stats_rows(agent: &Agent) -> Vec<(&'static str, String)> {
    let epmem = agent.epmem();
    let stats = epmem.stats;
    vec![
        ("Time", epmem.time().to_string()),
        ("SQLite Version", Database::sqlite_version().to_owned()),
        ("Queries", stats.queries.to_string()),
        ("Nexts", stats.nexts.to_string()),
        ("Prevs", stats.prevs.to_string()),
        ("Last Retrieval WMEs", stats.last_retrieval_wmes.to_string()),
        ("Last Query Positive", stats.last_query_positive.to_string()),
        ("Last Query Negative", stats.last_query_negative.to_string()),
        ("Last Query Retrieved", stats.last_query_retrieved.to_string()),
        ("Last Query Cardinality", stats.last_query_cardinality.to_string()),
        ("Last Query Literals", stats.last_query_literals.to_string()),
    ]
}

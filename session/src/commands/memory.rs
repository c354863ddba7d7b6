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

const SMEM_PARAMETERS: &str = "learning, database, path, append, lazy-commit, activation-mode, \
activate-on-query, base-decay, base-update-policy, base-incremental-threshes, thresh, \
base-inhibition, spreading, page-size, cache-size, optimization, timers";

/// `smem ...`.
pub fn smem(agent: &mut Agent, args: &[&str]) -> Result<String, CommandError> {
    match args {
        [] => Ok(smem_settings(agent)),
        ["--enable" | "-e" | "--on"] => {
            agent.memories_mut().smem.settings.learning = true;
            if let Err(error) = agent.smem_connect() {
                agent.memories_mut().smem.settings.learning = false;
                return Err(usage(error.to_string()));
            }
            Ok("Semantic memory enabled.\n".into())
        }
        ["--disable" | "-d" | "--off"] => {
            agent.memories_mut().smem.settings.learning = false;
            Ok("Semantic memory disabled.\n".into())
        }
        ["--add" | "-a", body] => {
            let (objects, diagnostics) = tern_grammar::parse_smem_add_body(body, 0);
            if let Some(diagnostic) = diagnostics.iter().find(|d| d.is_error()) {
                return Err(usage(format!("smem --add: {}", diagnostic.message)));
            }
            let add = ast::SmemAdd { objects, span: tern_grammar::span::Span::SYNTHETIC };
            smem_add(agent, &add)
        }
        ["--get" | "-g", name] => smem_get(agent, name),
        ["--set" | "-s", name, value] => smem_set(agent, name, value),
        ["--init" | "-i"] => {
            let memories = agent.memories_mut();
            memories.smem.disconnect().map_err(|e| usage(e.to_string()))?;
            if memories.smem.settings.database == DatabaseChoice::Memory {
                // An in-memory database is the memory itself: it starts empty again.
                memories.smem.clear().map_err(|e| usage(e.to_string()))?;
            }
            agent.smem_connect().map_err(|e| usage(e.to_string()))?;
            Ok("Semantic memory system re-initialized.\n".into())
        }
        ["--clear"] => {
            agent.smem_connect().map_err(|e| usage(e.to_string()))?;
            let memories = agent.memories_mut();
            let cleared = memories.smem.clear().and_then(|()| memories.smem.commit());
            if let Err(error) = cleared {
                return Err(smem_store_error(agent, usage(error.to_string())));
            }
            Ok("Semantic memory system cleared.\n".into())
        }
        ["--stats" | "-S"] => Ok(smem_stats(agent, None)),
        ["--stats" | "-S", name] => smem_stats_item(agent, name),
        ["--query" | "-q", cue] => smem_query(agent, cue, 1),
        ["--query" | "-q", cue, count] => {
            let count: usize = count.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                usage(format!(
                    "smem --query: `{count}` is not a count; give a whole number above 0"
                ))
            })?;
            smem_query(agent, cue, count)
        }
        ["--remove" | "-r", clause] | ["--remove" | "-r", clause, "force"] => {
            smem_remove(agent, clause).map_err(|error| smem_store_error(agent, error))
        }
        [option, ..] => Err(usage(format!(
            "smem: unknown option or wrong arguments at `{option}`; valid: --enable, --disable, \
             --add {{...}}, --get NAME, --set NAME VALUE, --query {{...}} [N], --remove {{...}}, \
             --init, --clear, --stats [NAME]"
        ))),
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
        other => settings.passive.iter().find(|(n, _)| *n == other)?.1.clone(),
    })
}

fn smem_settings(agent: &Agent) -> String {
    let mut out = header("Semantic Memory Settings");
    for name in SMEM_PARAMETERS.split(", ") {
        if let Some(value) = smem_value(agent, name) {
            out.push_str(&item(name, value));
        }
    }
    out
}

fn smem_get(agent: &Agent, name: &str) -> Result<String, CommandError> {
    smem_value(agent, name).map(|value| format!("{value}\n")).ok_or_else(|| {
        usage(format!("smem --get: unknown parameter `{name}`; valid: {SMEM_PARAMETERS}"))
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
                Some(entry) => entry.1 = value.to_owned(),
                None => {
                    return Err(usage(format!(
                        "smem --set: unknown parameter `{other}`; valid: {SMEM_PARAMETERS}"
                    )));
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
// Cues written on the command line
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Open,
    Close,
    Attr { negated: bool, name: String },
    Variable(String),
    Lti(u64),
    Constant(Written),
}

#[derive(Debug, Clone, PartialEq)]
enum Written {
    Str(String),
    Int(i64),
    Float(f64),
}

fn tokenize(text: &str) -> Result<Vec<Token>, String> {
    let mut tokens = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(&c) = chars.peek() {
        match c {
            c if c.is_whitespace() => {
                chars.next();
            }
            '(' => {
                chars.next();
                tokens.push(Token::Open);
            }
            ')' => {
                chars.next();
                tokens.push(Token::Close);
            }
            _ => {
                let mut word = String::new();
                let mut quoted = false;
                while let Some(&c) = chars.peek() {
                    if c == '|' {
                        chars.next();
                        quoted = true;
                        loop {
                            match chars.next() {
                                Some('|') => break,
                                Some('\\') => {
                                    if let Some(escaped) = chars.next() {
                                        word.push(escaped);
                                    }
                                }
                                Some(other) => word.push(other),
                                None => return Err("a `|` string is not closed".into()),
                            }
                        }
                        continue;
                    }
                    if c.is_whitespace() || c == '(' || c == ')' {
                        break;
                    }
                    word.push(c);
                    chars.next();
                }
                tokens.push(word_token(word, quoted)?);
            }
        }
    }
    Ok(tokens)
}

fn word_token(word: String, quoted: bool) -> Result<Token, String> {
    if quoted {
        return Ok(Token::Constant(Written::Str(word)));
    }
    if let Some(name) = word.strip_prefix("-^") {
        return Ok(Token::Attr { negated: true, name: name.to_owned() });
    }
    if let Some(name) = word.strip_prefix('^') {
        return Ok(Token::Attr { negated: false, name: name.to_owned() });
    }
    if word.starts_with('<') && word.ends_with('>') && word.len() > 2 {
        return Ok(Token::Variable(word[1..word.len() - 1].to_owned()));
    }
    if let Some(number) = word.strip_prefix('@') {
        return number
            .parse()
            .map(Token::Lti)
            .map_err(|_| format!("`{word}` is not a long-term identifier; write @ and a number"));
    }
    if let Ok(value) = word.parse::<i64>() {
        return Ok(Token::Constant(Written::Int(value)));
    }
    if word.contains(['.', 'e', 'E'])
        && word
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit() || c == '-' || c == '+' || c == '.')
        && let Ok(value) = word.parse::<f64>()
    {
        return Ok(Token::Constant(Written::Float(value)));
    }
    Ok(Token::Constant(Written::Str(word)))
}

/// One `(id ^attr value ... -^attr ...)`.
struct Clause {
    id: Token,
    /// (negated, attribute, values).
    attributes: Vec<(bool, String, Vec<Token>)>,
}

fn parse_clauses(text: &str) -> Result<Vec<Clause>, String> {
    let tokens = tokenize(text)?;
    let mut clauses = Vec::new();
    let mut position = 0;
    while position < tokens.len() {
        let number = clauses.len() + 1;
        if tokens[position] != Token::Open {
            return Err(format!("Error parsing clause #{number}: expected `(`"));
        }
        position += 1;
        let Some(id) = tokens.get(position).cloned() else {
            return Err(format!("Error parsing clause #{number}: it is empty"));
        };
        position += 1;
        let mut attributes: Vec<(bool, String, Vec<Token>)> = Vec::new();
        loop {
            match tokens.get(position) {
                Some(Token::Close) => {
                    position += 1;
                    break;
                }
                Some(Token::Attr { negated, name }) => {
                    attributes.push((*negated, name.clone(), Vec::new()));
                    position += 1;
                }
                Some(value @ (Token::Variable(_) | Token::Lti(_) | Token::Constant(_))) => {
                    let Some(last) = attributes.last_mut() else {
                        return Err(format!(
                            "Error parsing clause #{number}: a value comes before any ^attribute"
                        ));
                    };
                    last.2.push(value.clone());
                    position += 1;
                }
                Some(Token::Open) | None => {
                    return Err(format!("Error parsing clause #{number}: expected `)`"));
                }
            }
        }
        clauses.push(Clause { id, attributes });
    }
    if clauses.is_empty() {
        return Err("Error parsing clause #1: give a clause such as {(<q> ^name bob)}".into());
    }
    Ok(clauses)
}

fn written_symbol(constants: &mut ConstantTable, written: &Written) -> Symbol {
    match written {
        Written::Str(text) => constants.symbol(text),
        Written::Int(value) => constants.integer(*value),
        Written::Float(value) => constants.float(*value),
    }
}

fn attribute_symbol(constants: &mut ConstantTable, name: &str) -> Symbol {
    match word_token(name.to_owned(), false) {
        Ok(Token::Constant(written)) => written_symbol(constants, &written),
        _ => constants.symbol(name),
    }
}

fn smem_query(agent: &mut Agent, text: &str, count: usize) -> Result<String, CommandError> {
    let parse_error = |detail: String| usage(format!("Error while parsing query\n{detail}"));
    let clauses = parse_clauses(text).map_err(parse_error)?;
    let Token::Variable(root) = &clauses[0].id else {
        return Err(parse_error("Error: The cue must be a variable.".into()));
    };
    let root = root.clone();
    agent.smem_connect().map_err(|e| usage(e.to_string()))?;
    let memories = agent.memories_mut();
    let mut query = Query::default();
    for clause in clauses.iter().filter(|c| c.id == Token::Variable(root.clone())) {
        for (negated, name, values) in &clause.attributes {
            let attr = attribute_symbol(memories.constants, name);
            let list = if *negated { &mut query.negative } else { &mut query.positive };
            if values.is_empty() {
                list.push(CueElement { attr, value: CueValue::Any });
            }
            for value in values {
                let value = match value {
                    Token::Variable(_) => CueValue::Any,
                    Token::Lti(number) => CueValue::Lti(*number),
                    Token::Constant(written) => {
                        CueValue::Constant(written_symbol(memories.constants, written))
                    }
                    _ => CueValue::Any,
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
    let clauses = parse_clauses(text).map_err(failed)?;
    agent.smem_connect().map_err(|e| usage(e.to_string()))?;
    for clause in &clauses {
        let Token::Lti(lti) = clause.id else {
            return Err(failed(
                "Error: the identifier of a removal must be an LTI such as @3".into(),
            ));
        };
        let memories = agent.memories_mut();
        if !memories.smem.contains(lti) {
            return Err(failed("Error: No LTI found for that id.".into()));
        }
        if clause.attributes.is_empty() {
            memories.smem.remove(lti, None, &[], memories.constants).map_err(failed)?;
        }
        for (_, name, values) in &clause.attributes {
            let attr = attribute_symbol(memories.constants, name);
            let values: Vec<SmemValue> = values
                .iter()
                .filter_map(|value| match value {
                    Token::Lti(number) => Some(SmemValue::Lti(*number)),
                    Token::Constant(written) => {
                        Some(SmemValue::Constant(written_symbol(memories.constants, written)))
                    }
                    _ => None,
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
pub fn print_lti(agent: &mut Agent, args: &[&str]) -> Result<String, CommandError> {
    let mut depth = 1u32;
    let mut target: Option<&str> = None;
    let mut index = 0;
    while index < args.len() {
        match args[index] {
            "-d" | "--depth" => {
                let Some(value) = args.get(index + 1) else {
                    return Err(usage("print: --depth needs a number"));
                };
                depth = value.parse().map_err(|_| {
                    usage(format!("print: `{value}` is not a valid depth; give a whole number"))
                })?;
                index += 1;
            }
            word if word.starts_with('@') && target.is_none() => target = Some(word),
            other => {
                return Err(usage(format!(
                    "print: `{other}` is not valid with @; use print @, print @N [--depth D]"
                )));
            }
        }
        index += 1;
    }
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

const EPMEM_PARAMETERS: &str = "learning, trigger, phase, force, exclusions, balance, \
graph-match, graph-match-ordering, database, path, append, lazy-commit, merge, page-size, \
cache-size, optimization, timers";

/// `epmem ...`.
pub fn epmem(agent: &mut Agent, args: &[&str]) -> Result<String, CommandError> {
    match args {
        [] => Ok(epmem_settings(agent)),
        ["--enable" | "-e" | "--on"] => {
            epmem_set(agent, "learning", "on")?;
            Ok("Episodic memory enabled.\n".into())
        }
        ["--disable" | "-d" | "--off"] => {
            epmem_set(agent, "learning", "off")?;
            Ok("Episodic memory disabled.\n".into())
        }
        ["--get" | "-g", name] => {
            epmem_value(agent, name).map(|v| format!("{v}\n")).ok_or_else(|| {
                usage(format!("epmem --get: unknown parameter `{name}`; valid: {EPMEM_PARAMETERS}"))
            })
        }
        ["--set" | "-s", name, value] => epmem_set(agent, name, value),
        ["--init" | "-i"] => {
            let memories = agent.memories_mut();
            if memories.epmem.settings.database == DatabaseChoice::Memory {
                memories.epmem.reset();
            } else {
                memories.epmem.disconnect().map_err(|e| usage(e.to_string()))?;
            }
            agent.epmem_connect().map_err(|e| usage(e.to_string()))?;
            Ok("EpMem| Episodic memory system re-initialized.\n".into())
        }
        ["--print" | "-p", episode] => {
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
        ["--stats" | "-S"] => {
            let mut out = header("Episodic Memory Statistics");
            for (name, value) in epmem_stats_rows(agent) {
                out.push_str(&item(name, value));
            }
            Ok(out)
        }
        ["--stats" | "-S", name] => {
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
        [option, ..] => Err(usage(format!(
            "epmem: unknown option or wrong arguments at `{option}`; valid: --enable, --disable, \
             --get NAME, --set NAME VALUE, --init, --print N, --stats [NAME]"
        ))),
    }
}

fn epmem_value(agent: &Agent, name: &str) -> Option<String> {
    let settings = &agent.epmem().settings;
    Some(match name {
        "learning" => on_off_text(settings.learning).into(),
        "trigger" => settings.trigger.name().into(),
        "phase" => "output".into(),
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
    for name in EPMEM_PARAMETERS.split(", ") {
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
            "phase" => {
                if value != "output" {
                    return Err(usage(format!(
                        "epmem --set phase: `{value}` is not supported; Tern records and answers \
                         episodic memory in the output phase (valid: output)"
                    )));
                }
            }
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
                        "epmem --set: unknown parameter `{other}`; valid: {EPMEM_PARAMETERS}"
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

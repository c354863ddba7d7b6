//! `print` and `wmes`: working memory in Soar's layout, productions as canonical source, the
//! goal stack.
//!
//! Working memory is printed exactly as Soar 9.6.3 prints it (the conformance cases compare
//! `print --depth 3 s1` byte for byte): objects in the walk order the runtime gives, WMEs
//! sorted by attribute, an item that would reach column 80 moved to a new line indented six
//! more than its object. Productions are printed from their source with Tern's canonical
//! printer, not rebuilt from the network as Soar does.

use serde_json::{Value, json};
use tern_compiler::ir::{Action, RhsValue, RuleKind};
use tern_compiler::symbols::Symbol;
use tern_runtime::agent::inspect::PrintedObject;
use tern_runtime::{Agent, WmeId};

use super::parse_number;
use super::spec::Parsed;
use crate::session::{CommandError, Session};

/// A line of a printed object is wrapped before an item that would make it this long.
const WRAP_COLUMN: usize = 80;

/// What a `print` argument names.
enum Target {
    Object(Symbol),
    Pattern(Pattern),
    Production(tern_compiler::ProductionId),
}

/// `(ID ^ATTR VALUE [+])` with `*` for any field.
struct Pattern {
    id: Option<String>,
    attr: Option<String>,
    value: Option<String>,
    acceptable: bool,
}

impl Session {
    pub(crate) fn print(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if parsed.positional.iter().any(|arg| arg.starts_with('@')) {
            let depth = match parsed.value("depth") {
                Some(text) => parse_number("print", "depth", text)?,
                None => 1,
            };
            let reply = super::memory::print_lti(&mut self.agent, &parsed.positional, depth)?;
            self.reply(&reply);
            return Ok(());
        }
        if parsed.has("gds") {
            let mut text =
                String::from("********************* Current GDS **************************\n");
            let mut sets = Vec::new();
            for (goal, wmes) in self.agent.goal_dependency_sets() {
                let name = self.agent.symbols().display(goal);
                text.push_str(&format!("  For Goal  {name}\n"));
                for &wme in &wmes {
                    text.push_str(&format!("    {}\n", self.agent.format_wme_with_timetag(wme)));
                }
                let json_wmes: Vec<Value> = wmes.iter().map(|&wme| self.wme_json(wme)).collect();
                sets.push(json!({ "state": name, "wmes": json_wmes }));
            }
            text.push_str("************************************************************\n");
            self.reply_data(json!({ "gds": sets }), text);
            return Ok(());
        }
        // `output print-depth N` is the depth when none is given.
        let default_depth = self.recorded.get(&("output", "print-depth".to_owned())).cloned();
        let mut parsed = parsed.clone();
        if let Some(depth) = &default_depth
            && !parsed.has("depth")
        {
            parsed.options.push(("depth", vec![depth.as_str()]));
        }
        let Printed { json, text } = View::new(&self.agent).print(&parsed)?;
        self.reply_data(json, text);
        Ok(())
    }

    /// `wmes [ID | PATTERN]`: Soar's alias for `print --depth 0 --internal`.
    pub(crate) fn print_wmes(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let print = super::command_spec("print").expect("print is declared");
        let mut words = vec!["--depth", "0", "--internal"];
        if parsed.positional.is_empty() {
            words.push("s1");
        }
        words.extend_from_slice(&parsed.positional);
        self.print(&super::spec::parse(print, &words)?)
    }

    pub(crate) fn state_names(&self) -> String {
        View::new(&self.agent).state_names()
    }

    pub(crate) fn wme_json(&self, wme: WmeId) -> Value {
        View::new(&self.agent).wme_json(wme)
    }

    pub(crate) fn object_name(&self, id: Symbol) -> Option<String> {
        View::new(&self.agent).object_name(id)
    }
}

/// Working memory and productions as `print` shows them, read from an agent without changing
/// it: the session's `print`, and `(cmd print ...)` from a rule, both use it.
pub(crate) struct View<'a> {
    agent: &'a Agent,
}

/// A reply of `print`: its data for `--format json`, and its text.
pub(crate) struct Printed {
    pub json: Value,
    pub text: String,
}

impl<'a> View<'a> {
    pub(crate) fn new(agent: &'a Agent) -> View<'a> {
        View { agent }
    }

    /// `print ARGS` (without `@`, which needs semantic memory): its JSON data and its text.
    pub(crate) fn print(&self, parsed: &Parsed) -> Result<Printed, CommandError> {
        if parsed.positional.iter().any(|arg| arg.starts_with('@')) {
            return Err(CommandError::Usage(
                "print @: long-term memory is printed by the print command itself, not from a rule"
                    .into(),
            ));
        }
        let depth: u32 = match parsed.value("depth") {
            Some(text) => parse_number("print", "depth", text)?,
            None => 1,
        };
        let internal = parsed.has("internal");
        let tree = parsed.has("tree");
        if parsed.has("stack") || parsed.has("states") || parsed.has("operators") {
            let states = parsed.has("stack") || parsed.has("states");
            let operators = parsed.has("stack") || parsed.has("operators");
            return Ok(self.print_stack(states, operators));
        }
        // Rule kinds are a union: `print --chunks --rl` names every chunk and every RL rule.
        let kinds: Vec<RuleKind> = [
            ("defaults", RuleKind::Default),
            ("user", RuleKind::User),
            ("chunks", RuleKind::Chunk),
            ("justifications", RuleKind::Justification),
            ("template", RuleKind::Template),
        ]
        .into_iter()
        .filter(|(option, _)| parsed.has("all") || parsed.has(option))
        .map(|(_, kind)| kind)
        .collect();
        let text = parsed.positional.join(" ");
        let rl = parsed.has("rl");
        if !kinds.is_empty() || rl || text.is_empty() {
            let all = [RuleKind::Default, RuleKind::User, RuleKind::Chunk, RuleKind::Justification];
            let kinds: &[RuleKind] = if kinds.is_empty() && !rl { &all } else { &kinds };
            let mut printed = self.print_productions(kinds, parsed.has("full"));
            if rl {
                let rl_rules = self.print_rl_rules(parsed.has("full"));
                printed.text.push_str(&rl_rules.text);
                if let (Some(listed), Some(more)) = (
                    printed.json.get_mut("productions").and_then(Value::as_array_mut),
                    rl_rules.json.get("productions").and_then(Value::as_array),
                ) {
                    listed.extend(more.iter().cloned());
                }
            }
            return Ok(printed);
        }
        if parsed.positional.len() > 1 && !text.starts_with('(') {
            return Err(CommandError::Usage(format!(
                "print: `{text}` is more than one thing; give one identifier, time tag, production or (ID ^ATTR VALUE) pattern"
            )));
        }
        Ok(match self.print_target(&text)? {
            Target::Object(id) => {
                if tree {
                    self.print_tree(id, depth, internal)
                } else {
                    let objects = self.agent.print_objects(id, depth);
                    self.reply_objects(&objects, internal)
                }
            }
            Target::Pattern(pattern) => {
                let wmes = self.matching_wmes(&pattern);
                if parsed.has("exact") || (internal && depth == 0) {
                    let objects: Vec<PrintedObject> = wmes
                        .into_iter()
                        .map(|wme| PrintedObject {
                            id: self.agent.wme_data(wme).map_or(Symbol::identifier(0), |w| w.id),
                            depth: 0,
                            wmes: vec![wme],
                        })
                        .collect();
                    self.reply_objects(&objects, internal)
                } else {
                    let mut objects = Vec::new();
                    for wme in wmes {
                        if let Some(data) = self.agent.wme_data(wme) {
                            objects.extend(self.agent.print_objects(data.id, depth));
                        }
                    }
                    self.reply_objects(&objects, internal)
                }
            }
            Target::Production(production) => self.print_production(production, internal),
        })
    }

    fn print_target(&self, text: &str) -> Result<Target, CommandError> {
        if let Some(id) = self.context_variable(text)? {
            return Ok(Target::Object(id));
        }
        if text.starts_with('(') {
            return parse_pattern(text).map(Target::Pattern);
        }
        if let Ok(timetag) = text.parse::<u64>() {
            let wme = self.agent.wme_by_timetag(timetag).ok_or_else(|| {
                CommandError::Usage(format!("print: no WME has the time tag {timetag}"))
            })?;
            let id = self.agent.wme_data(wme).map(|data| data.id);
            return id.map(Target::Object).ok_or_else(|| {
                CommandError::Usage(format!("print: no WME has the time tag {timetag}"))
            });
        }
        if let Some(id) = self.agent.symbols().identifiers.find(text) {
            return Ok(Target::Object(id));
        }
        if let Some(production) = self.agent.productions().by_name(text) {
            return Ok(Target::Production(production));
        }
        let looks_like_identifier = text.len() > 1
            && text.as_bytes()[0].is_ascii_alphabetic()
            && text[1..].bytes().all(|b| b.is_ascii_digit());
        Err(CommandError::Usage(if looks_like_identifier {
            format!("print: there is no identifier `{text}`; the states are {}", self.state_names())
        } else {
            format!(
                "print: `{text}` is neither an identifier, a time tag, a pattern nor a production; `print --all` lists the productions"
            )
        }))
    }

    /// Soar's context variables: `<s>` the bottom state, `<o>` its operator, `<ss>` and `<so>`
    /// the superstate and its operator, `<ts>` the top state.
    fn context_variable(&self, text: &str) -> Result<Option<Symbol>, CommandError> {
        let stack = self.agent.goal_stack();
        let from_bottom = |n: usize| stack.len().checked_sub(n + 1).and_then(|i| stack.get(i));
        let (goal, operator) = match text {
            "<s>" => (from_bottom(0), false),
            "<o>" => (from_bottom(0), true),
            "<ss>" => (from_bottom(1), false),
            "<so>" => (from_bottom(1), true),
            "<ts>" => (stack.first(), false),
            _ => return Ok(None),
        };
        let found = goal.and_then(|goal| if operator { goal.operator } else { Some(goal.id) });
        found.map(Some).ok_or_else(|| {
            CommandError::Usage(format!(
                "print: `{text}` names nothing now (the states are {})",
                self.state_names()
            ))
        })
    }

    pub(crate) fn state_names(&self) -> String {
        let symbols = self.agent.symbols();
        self.agent
            .goal_ids()
            .into_iter()
            .map(|id| symbols.display(id))
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn matching_wmes(&self, pattern: &Pattern) -> Vec<WmeId> {
        let symbols = self.agent.symbols();
        let matches_field = |want: &Option<String>, symbol: Symbol| match want {
            None => true,
            Some(want) => {
                let shown = symbols.display(symbol);
                if symbol.is_identifier() {
                    shown.eq_ignore_ascii_case(want)
                } else {
                    shown == *want || symbols.str_of(symbol) == Some(want.as_str())
                }
            }
        };
        let mut found: Vec<(u64, WmeId)> = self
            .agent
            .memory()
            .iter()
            .filter(|(_, wme)| {
                matches_field(&pattern.id, wme.id)
                    && matches_field(&pattern.attr, wme.attr)
                    && matches_field(&pattern.value, wme.value)
                    && (!pattern.acceptable || wme.acceptable)
            })
            .map(|(id, wme)| (wme.timetag, id))
            .collect();
        found.sort();
        found.into_iter().map(|(_, id)| id).collect()
    }

    fn reply_objects(&self, objects: &[PrintedObject], internal: bool) -> Printed {
        let json = json!({
            "objects": objects.iter().map(|object| json!({
                "id": self.agent.symbols().display(object.id),
                "depth": object.depth,
                "wmes": object.wmes.iter().map(|&wme| self.wme_json(wme)).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        });
        let text = || {
            let mut text = String::new();
            for object in objects {
                if internal {
                    for &wme in &object.wmes {
                        text.push_str(&" ".repeat(object.depth as usize * 2));
                        text.push_str(&self.agent.format_wme_with_timetag(wme));
                        text.push('\n');
                    }
                } else {
                    text.push_str(&self.format_object(object));
                }
            }
            text
        };
        Printed { json, text: text() }
    }

    /// One object as Soar prints it, wrapped at column 80.
    pub(crate) fn format_object(&self, object: &PrintedObject) -> String {
        let indent = object.depth as usize * 2;
        let mut text = " ".repeat(indent);
        text.push('(');
        text.push_str(&self.agent.symbols().display(object.id));
        let mut column = text.len();
        for &wme in &object.wmes {
            let item = self.agent.format_wme_item(wme);
            // Soar's printer counts columns from 1, so a line holds at most 78 characters
            // before its `)` (differential 27, 28 and 29 show it).
            if 1 + column + item.len() >= WRAP_COLUMN {
                text.push('\n');
                text.push_str(&" ".repeat(indent + 6));
                column = indent + 6;
            }
            column += item.len();
            text.push_str(&item);
        }
        text.push_str(")\n");
        text
    }

    pub(crate) fn wme_json(&self, wme: WmeId) -> Value {
        let symbols = self.agent.symbols();
        match self.agent.wme_data(wme) {
            Some(data) => json!({
                "timetag": data.timetag,
                "id": symbols.display(data.id),
                "attr": symbols.display(data.attr),
                "value": symbols.display(data.value),
                "acceptable": data.acceptable,
            }),
            None => Value::Null,
        }
    }

    fn print_tree(&self, id: Symbol, depth: u32, internal: bool) -> Printed {
        let lines = self.agent.print_tree(id, depth);
        let json = json!({
            "wmes": lines.iter().map(|line| {
                let mut value = self.wme_json(line.wme);
                if let Some(object) = value.as_object_mut() {
                    object.insert("depth".into(), line.depth.into());
                }
                value
            }).collect::<Vec<_>>(),
        });
        let mut text = String::new();
        for line in &lines {
            text.push_str(&" ".repeat(line.depth as usize * 2));
            if internal {
                text.push_str(&self.agent.format_wme_with_timetag(line.wme));
            } else if let Some(data) = self.agent.wme_data(line.wme) {
                text.push('(');
                text.push_str(&self.agent.symbols().display(data.id));
                text.push_str(&self.agent.format_wme_item(line.wme));
                text.push(')');
            }
            text.push('\n');
        }
        Printed { json, text }
    }

    /// `print --stack`: each state, and the operator selected in it, as the decision trace
    /// shows them.
    fn print_stack(&self, states: bool, operators: bool) -> Printed {
        let symbols = self.agent.symbols();
        let mut text = String::new();
        let mut entries = Vec::new();
        for goal in self.agent.goal_stack() {
            let depth = goal.level as usize - 1;
            let id = symbols.display(goal.id);
            if states {
                text.push_str(&format!("      : {}==>S: {id}", "   ".repeat(depth)));
                if let Some((kind, about_state)) = goal.impasse {
                    let attribute = if about_state { "state" } else { "operator" };
                    text.push_str(&format!(" ({attribute} {})", kind.name()));
                }
                text.push('\n');
            }
            let operator = goal.operator.map(|operator| {
                let name = self.object_name(operator);
                (symbols.display(operator), name)
            });
            if operators && let Some((operator, name)) = &operator {
                text.push_str(&format!("      : {}   O: {operator}", "   ".repeat(depth)));
                if let Some(name) = name {
                    text.push_str(&format!(" ({name})"));
                }
                text.push('\n');
            }
            entries.push(json!({
                "state": id,
                "level": goal.level,
                "impasse": goal.impasse.map(|(kind, _)| kind.name()),
                "attribute": goal.impasse.map(|(_, s)| if s { "state" } else { "operator" }),
                "operator": operator.map(|(operator, _)| operator),
            }));
        }
        Printed { json: json!({ "stack": entries }), text }
    }

    /// The value of an object's `^name`, as traces show operators.
    pub(crate) fn object_name(&self, id: Symbol) -> Option<String> {
        let symbols = self.agent.symbols();
        self.agent.memory().of_id(id).find_map(|wme| {
            let data = self.agent.memory().wme(wme);
            (symbols.str_of(data.attr) == Some("name")).then(|| symbols.display(data.value))
        })
    }

    /// Productions of the given kinds, newest first within each kind.
    fn print_productions(&self, kinds: &[RuleKind], full: bool) -> Printed {
        let productions = self.agent.productions();
        let mut listed = Vec::new();
        for &kind in kinds {
            let mut of_kind: Vec<_> = productions
                .in_load_order()
                .into_iter()
                .filter(|(_, info)| info.kind == kind)
                .collect();
            of_kind.reverse();
            listed.extend(of_kind);
        }
        let mut text = String::new();
        let mut entries = Vec::new();
        for (_, info) in &listed {
            let source = tern_grammar::print_production(&info.source);
            if full {
                text.push_str(&source);
                text.push_str("\n\n");
            } else {
                // Soar 9.6.3 ends each name with a space.
                text.push_str(&info.name);
                text.push_str(" \n");
            }
            entries.push(json!({
                "name": info.name,
                "kind": kind_name(info.kind),
                "source": full.then_some(source),
            }));
        }
        Printed { json: json!({ "productions": entries }), text }
    }

    /// `print --rl`: rules whose one action is a numeric preference, with their value.
    fn print_rl_rules(&self, full: bool) -> Printed {
        let productions = self.agent.productions();
        let mut rules: Vec<_> = productions.in_load_order();
        rules.reverse();
        let mut text = String::new();
        let mut entries = Vec::new();
        for (id, info) in rules {
            let Some(rule) = self.agent.rule_of(id) else { continue };
            if !rule.is_rl_rule() {
                continue;
            }
            let value = match rule.actions.as_slice() {
                [Action::Make(make)] => match &make.referent {
                    Some(RhsValue::Constant(symbol)) => {
                        self.agent.symbols().number(*symbol).map(|n| n.as_f64())
                    }
                    _ => None,
                },
                _ => None,
            };
            if full {
                text.push_str(&tern_grammar::print_production(&info.source));
                text.push_str("\n\n");
            } else {
                text.push_str(&format!("{}  0.000000 {:.6}\n", info.name, value.unwrap_or(0.0)));
            }
            entries.push(json!({ "name": info.name, "updates": 0, "value": value }));
        }
        Printed { json: json!({ "productions": entries }), text }
    }

    /// `print RULE`: the production as canonical source; with `--internal`, its conditions
    /// in the order the network matches them.
    fn print_production(&self, production: tern_compiler::ProductionId, internal: bool) -> Printed {
        let Some(info) = self.agent.productions().info(production) else {
            return Printed { json: Value::Null, text: String::new() };
        };
        let source = tern_grammar::print_production(&info.source);
        let text = if internal {
            let mut text = format!("sp {{{}\n", tern_grammar::format_symbol(&info.name));
            for (_, line) in super::production::condition_lines(self.agent, production) {
                text.push_str(&format!("    {line}\n"));
            }
            let actions = source.split_once("\n    -->\n").map_or("}", |(_, actions)| actions);
            text.push_str("    -->\n");
            text.push_str(actions);
            text.push_str("\n\n");
            text
        } else {
            format!("{source}\n\n")
        };
        let json = json!({
            "name": info.name,
            "kind": kind_name(info.kind),
            "source": source,
        });
        Printed { json, text }
    }
}

/// Runs a command from a rule's `(cmd ...)`: the commands that only read the agent (`print`
/// and its `wmes` alias, `echo`), resolved by name, alias or prefix as the command line does.
/// The reply is the command's text; any other command is refused, since a rule fires in the
/// middle of a phase where running, excising or reinitializing the agent cannot happen.
pub(crate) fn rule_command(agent: &Agent, line: &str) -> Result<String, String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let Some((&word, args)) = words.split_first() else {
        return Err("(cmd) needs a command".to_owned());
    };
    let resolved = super::resolve(word).map_err(|error| format!("(cmd {line}): {error}"))?;
    let mut all: Vec<&str> = resolved.prefix_args.iter().map(String::as_str).collect();
    all.extend_from_slice(args);
    let view = View::new(agent);
    let print = super::command_spec("print").expect("print is declared");
    let failed = |error: CommandError| format!("(cmd {line}): {error}");
    let printed = match resolved.spec.name {
        "print" => view.print(&super::spec::parse(print, &all).map_err(failed)?),
        "wmes" => {
            let mut words = vec!["--depth", "0", "--internal"];
            if all.is_empty() {
                words.push("s1");
            }
            words.extend_from_slice(&all);
            view.print(&super::spec::parse(print, &words).map_err(failed)?)
        }
        "echo" => return Ok(format!("{}\n", all.join(" "))),
        other => {
            return Err(format!(
                "(cmd {line}): `{other}` cannot run from a rule; print, wmes and echo can"
            ));
        }
    };
    printed.map(|printed| printed.text).map_err(failed)
}

pub(crate) fn kind_name(kind: RuleKind) -> &'static str {
    match kind {
        RuleKind::User => "user",
        RuleKind::Default => "default",
        RuleKind::Chunk => "chunk",
        RuleKind::Justification => "justification",
        RuleKind::Template => "template",
    }
}

/// Reads `(ID ^ATTR VALUE [+])`; each field may be `*`.
fn parse_pattern(text: &str) -> Result<Pattern, CommandError> {
    let usage = || {
        CommandError::Usage(format!(
            "print: `{text}` is not a WME pattern; write (ID ^ATTR VALUE), with * for any field and a final + for acceptable preferences"
        ))
    };
    let inner = text.strip_prefix('(').and_then(|t| t.strip_suffix(')')).ok_or_else(usage)?;
    let words: Vec<&str> = inner.split_whitespace().collect();
    let field = |word: &str| (word != "*").then(|| word.trim_matches('|').to_owned());
    let (id, attr, value, acceptable) = match words.as_slice() {
        [id] => (field(id), None, None, false),
        [id, attr] => (field(id), field(attr.trim_start_matches('^')), None, false),
        [id, attr, value] => (field(id), field(attr.trim_start_matches('^')), field(value), false),
        [id, attr, value, "+"] => {
            (field(id), field(attr.trim_start_matches('^')), field(value), true)
        }
        _ => return Err(usage()),
    };
    Ok(Pattern { id, attr, value, acceptable })
}

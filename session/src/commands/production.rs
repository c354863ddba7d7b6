//! Production memory: `production firing-counts` (`fc`), `excise`, `matches` (the match
//! set, or one rule's partial matches condition by condition), and `multi-attributes`
//! (`production optimize-attribute`), the declarations that order rules' conditions.

use serde_json::json;
use tern_compiler::ProductionId;
use tern_compiler::ir::{Condition, FieldTest, Rule, RuleKind, Triple};
use tern_compiler::order::OrderOptions;
use tern_runtime::agent::inspect::MatchSetEntry;

use super::spec::Parsed;
use crate::session::{CommandError, Session};
use tern_runtime::Agent;

impl Session {
    /// `production SUBCOMMAND ...`, Soar 9.6's spelling of `fc`, `excise` and `matches`.
    pub(crate) fn production(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        match parsed.subcommand_name() {
            Some("firing-counts") => self.firing_counts(parsed),
            Some("excise") => self.excise(parsed),
            Some("matches") => self.matches(parsed),
            Some("optimize-attribute") => self.multi_attributes(&parsed.positional),
            Some("find") => self.find_productions(parsed),
            Some(other) => Err(parsed.not_provided(other)),
            None => {
                let productions = self.agent.productions();
                let count = |kind| productions.count_of(kind);
                let rows = [
                    ("User rules", count(RuleKind::User)),
                    ("Default rules", count(RuleKind::Default)),
                    ("Chunks", count(RuleKind::Chunk)),
                    ("Justifications", count(RuleKind::Justification)),
                ];
                let bar = "=".repeat(55);
                let mut text = format!("{bar}\n-{:^53}-\n{bar}\n", "Productions");
                for (name, count) in rows {
                    text.push_str(&format!("{name:<50}{count:>5}\n"));
                }
                text.push_str(&format!(
                    "{}\n{:<50}{:>5}\n{}\n",
                    "-".repeat(55),
                    "Total",
                    productions.count(),
                    "-".repeat(55)
                ));
                text.push_str("Use 'production ?' to learn more about the command\n");
                self.reply(&text);
                Ok(())
            }
        }
    }

    /// `multi-attributes [ATTR [N]]` (`production optimize-attribute`): declares that ATTR
    /// has about N values (10 without N), so rules loaded from now on join its conditions
    /// late; with no arguments, lists the declarations as Soar does, most recent first.
    pub(crate) fn multi_attributes(&mut self, args: &[&str]) -> Result<(), CommandError> {
        let usage = || CommandError::Usage("usage: multi-attributes [ATTR [N]]".into());
        match args {
            [] => {
                let declared = self.agent.multi_attributes();
                let symbols = self.agent.symbols();
                let rows: Vec<(String, u32)> = declared
                    .iter()
                    .map(|&(attribute, values)| {
                        let name = symbols
                            .constant(attribute)
                            .and_then(|constant| constant.as_str())
                            .map_or_else(|| format!("{attribute:?}"), tern_grammar::format_symbol);
                        (name, values)
                    })
                    .collect();
                let text = if rows.is_empty() {
                    "No multi-attributes found.\n".to_owned()
                } else {
                    let mut text = String::from("Value\tSymbol\n");
                    for (name, values) in &rows {
                        text.push_str(&format!("{values}\t{name}\n"));
                    }
                    text
                };
                let json = serde_json::json!({
                    "multi_attributes": rows
                        .iter()
                        .map(|(name, values)| serde_json::json!({ "attribute": name, "values": values }))
                        .collect::<Vec<_>>(),
                });
                self.reply_data(json, text);
                Ok(())
            }
            [attribute] => {
                self.agent.declare_multi_attribute(attribute, OrderOptions::DEFAULT_VALUES);
                Ok(())
            }
            [attribute, values] => {
                let values = values.parse::<u32>().ok().filter(|&n| n > 0).ok_or_else(|| {
                    CommandError::Usage(format!(
                        "multi-attributes: `{values}` is not a number of values; give a whole \
                         number greater than 0"
                    ))
                })?;
                self.agent.declare_multi_attribute(attribute, values);
                Ok(())
            }
            _ => Err(usage()),
        }
    }

    /// `production firing-counts [N | NAME]`: how often each rule fired, most first, in the
    /// order Soar 9.6.3 gives equal counts.
    pub(crate) fn firing_counts(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let kinds = selected_kinds(parsed);
        let rl_only = parsed.has("rl");
        let mut rows = self.firing_count_rows();
        if !kinds.is_empty() || rl_only {
            let productions = self.agent.productions();
            rows.retain(|(_, name)| {
                productions.by_name(name).is_some_and(|id| {
                    let kind = productions.info(id).map(|info| info.kind);
                    kind.is_some_and(|kind| kinds.contains(&kind))
                        || (rl_only && self.agent.rule_of(id).is_some_and(Rule::is_rl_rule))
                })
            });
        }
        if parsed.has("fired") {
            rows.retain(|(count, _)| *count > 0);
        }
        let rows: Vec<(u64, String)> = match parsed.positional.first() {
            None => rows,
            Some(limit) if limit.parse::<usize>().is_ok() => {
                let limit: usize = limit.parse().unwrap_or(usize::MAX);
                if limit == 0 {
                    rows.into_iter().filter(|(count, _)| *count == 0).collect()
                } else {
                    rows.into_iter().take(limit).collect()
                }
            }
            Some(name) => {
                if self.agent.productions().by_name(name).is_none() {
                    return Err(self.unknown_rule("production firing-counts", name));
                }
                rows.into_iter().filter(|(_, rule)| rule == name).collect()
            }
        };
        let json = json!({
            "firing_counts": rows.iter().map(|(count, name)| json!({"name": name, "count": count})).collect::<Vec<_>>(),
        });
        let mut text = String::new();
        for (count, name) in &rows {
            text.push_str(&format!("{count:>6}:  {name}\n"));
        }
        self.reply_data(json, text);
        Ok(())
    }

    /// Soar's order: the productions listed non-user kinds first (templates, justifications,
    /// chunks, defaults), then user rules, each kind newest first; sorted ascending by count
    /// with the C++ library's introsort (which is not stable) and read from the back.
    fn firing_count_rows(&self) -> Vec<(u64, String)> {
        let all = self.agent.productions().in_load_order();
        let mut rows: Vec<(u64, String)> = Vec::new();
        for kind in [
            RuleKind::Template,
            RuleKind::Justification,
            RuleKind::Chunk,
            RuleKind::Default,
            RuleKind::User,
        ] {
            rows.extend(
                all.iter()
                    .rev()
                    .filter(|(_, info)| info.kind == kind)
                    .map(|(_, info)| (info.firing_count, info.name.clone())),
            );
        }
        introsort(&mut rows);
        rows.reverse();
        rows
    }

    pub(crate) fn unknown_rule(&self, command: &str, name: &str) -> CommandError {
        CommandError::Usage(format!(
            "{command}: there is no production `{name}`; `print --all` lists the {} that are loaded",
            self.agent.productions().count()
        ))
    }

    /// `excise NAME... | --all | --chunks | --default | --user | --task | --rl | --never-fired
    /// | --templates`.
    pub(crate) fn excise(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        if parsed.options.is_empty() && parsed.positional.is_empty() {
            return Err(parsed.error("give rule names or an option"));
        }
        let mut chosen: Vec<ProductionId> = Vec::new();
        for name in &parsed.positional {
            let id = self
                .agent
                .productions()
                .by_name(name)
                .ok_or_else(|| self.unknown_rule("excise", name))?;
            chosen.push(id);
        }
        let productions = self.agent.productions();
        for (id, info) in productions.in_load_order() {
            let kind = info.kind;
            let rl = self.agent.rule_of(id).is_some_and(Rule::is_rl_rule);
            let wanted = parsed.has("all")
                || (parsed.has("chunks")
                    && matches!(kind, RuleKind::Chunk | RuleKind::Justification))
                || (parsed.has("default") && kind == RuleKind::Default)
                || (parsed.has("user") && kind == RuleKind::User)
                || (parsed.has("task")
                    && matches!(kind, RuleKind::User | RuleKind::Chunk | RuleKind::Justification))
                || (parsed.has("templates") && kind == RuleKind::Template)
                || (parsed.has("rl") && rl)
                || (parsed.has("never-fired") && info.firing_count == 0);
            if wanted && !chosen.contains(&id) {
                chosen.push(id);
            }
        }
        let mut names = Vec::new();
        for id in chosen {
            if let Some(info) = self.agent.productions().info(id) {
                names.push(info.name.clone());
            }
            self.agent.excise(id);
        }
        let count = names.len();
        let text =
            format!("{count} {} excised.\n", if count == 1 { "production" } else { "productions" });
        self.reply_data(json!({ "excised": names }), text);
        Ok(())
    }

    /// `matches [RULE] [--assertions|--retractions] [--names|--timetags|--wmes]`.
    pub(crate) fn matches(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let detail = if parsed.has("wmes") {
            Detail::Wmes
        } else if parsed.has("timetags") {
            Detail::Timetags
        } else {
            Detail::Names
        };
        match parsed.positional.as_slice() {
            [] => {
                let assertions = !parsed.has("retractions") || parsed.has("assertions");
                let retractions = !parsed.has("assertions") || parsed.has("retractions");
                self.match_set(assertions, retractions, detail);
                Ok(())
            }
            [name] => {
                let production = self
                    .agent
                    .productions()
                    .by_name(name)
                    .ok_or_else(|| self.unknown_rule("matches", name))?;
                self.partial_matches(production, detail);
                Ok(())
            }
            _ => Err(parsed.error("give at most one rule")),
        }
    }

    fn match_set(&mut self, assertions: bool, retractions: bool, detail: Detail) {
        let set = self.agent.match_set();
        let mut text = String::new();
        let mut sections = Vec::new();
        if assertions {
            sections.push(("O Assertions:", "o_assertions", &set.o_assertions));
            sections.push(("I Assertions:", "i_assertions", &set.i_assertions));
        }
        if retractions {
            sections.push(("Retractions:", "retractions", &set.retractions));
        }
        let mut json = serde_json::Map::new();
        for (title, key, entries) in sections {
            text.push_str(title);
            text.push('\n');
            for entry in entries.iter() {
                text.push_str(&self.match_set_line(entry, detail));
            }
            json.insert(
                key.into(),
                entries.iter().map(|entry| self.match_set_json(entry)).collect::<Vec<_>>().into(),
            );
        }
        self.reply_data(json.into(), text);
    }

    fn match_set_line(&self, entry: &MatchSetEntry, detail: Detail) -> String {
        let symbols = self.agent.symbols();
        let mut line = format!("  {}", entry.rule);
        if let Some(goal) = entry.goal {
            line.push_str(&format!(" [{}]", symbols.display(goal)));
        }
        if entry.matches.len() > 1 {
            line.push_str(&format!(" ({})", entry.matches.len()));
        }
        line.push('\n');
        for wmes in &entry.matches {
            match detail {
                Detail::Names => {}
                Detail::Timetags => {
                    let tags: Vec<String> = wmes
                        .iter()
                        .filter_map(|&wme| self.agent.wme_data(wme))
                        .map(|data| data.timetag.to_string())
                        .collect();
                    line.push_str(&format!("    {}\n", tags.join(" ")));
                }
                Detail::Wmes => {
                    for &wme in wmes {
                        line.push_str(&format!(
                            "    {}\n",
                            self.agent.format_wme_with_timetag(wme)
                        ));
                    }
                }
            }
        }
        line
    }

    fn match_set_json(&self, entry: &MatchSetEntry) -> serde_json::Value {
        json!({
            "rule": entry.rule,
            "state": entry.goal.map(|goal| self.agent.symbols().display(goal)),
            "matches": entry.matches.iter().map(|wmes| {
                wmes.iter().map(|&wme| self.wme_json(wme)).collect::<Vec<_>>()
            }).collect::<Vec<_>>(),
        })
    }

    /// `matches RULE`: per condition in match order, how many partial matches reach it;
    /// `>>>>` marks the first condition nothing matches, and the conditions after it get no
    /// count.
    fn partial_matches(&mut self, production: ProductionId, detail: Detail) {
        let Some(partial) = self.agent.partial_matches(production) else { return };
        let lines = self.condition_lines(production);
        let mut text = String::new();
        let mut conditions = Vec::new();
        let mut failed = false;
        for (index, line) in &lines {
            let Some(index) = *index else {
                // The end of a conjunctive negation.
                text.push_str(&format!("     {line}\n"));
                continue;
            };
            let condition = &partial.conditions[index];
            let marker = if partial.first_failing == Some(index) {
                failed = true;
                ">>>>".to_owned()
            } else if failed || condition.count.is_none() {
                "    ".to_owned()
            } else {
                format!("{:>4}", condition.count.unwrap_or(0))
            };
            text.push_str(&format!("{marker} {line}\n"));
            conditions.push(json!({
                "condition": line.trim_start(),
                "nesting": condition.nesting,
                "count": condition.count,
                "first_failing": partial.first_failing == Some(index),
            }));
        }
        let complete = partial.complete;
        text.push_str(&format!(
            "\n{complete} complete {}.\n",
            if complete == 1 { "match" } else { "matches" }
        ));
        let matches = self.agent.complete_matches(production);
        if detail != Detail::Names && !matches.is_empty() {
            text.push_str("*** Complete Matches ***\n");
            for wmes in &matches {
                match detail {
                    Detail::Timetags => {
                        let tags: Vec<String> = wmes
                            .iter()
                            .flatten()
                            .filter_map(|&wme| self.agent.wme_data(wme))
                            .map(|data| data.timetag.to_string())
                            .collect();
                        text.push_str(&format!("{}\n", tags.join(" ")));
                    }
                    _ => {
                        for &wme in wmes.iter().flatten() {
                            text.push_str(&self.agent.format_wme_with_timetag(wme));
                            text.push('\n');
                        }
                        text.push('\n');
                    }
                }
            }
        }
        let json = json!({
            "rule": self.agent.productions().info(production).map(|info| info.name.clone()),
            "conditions": conditions,
            "complete": complete,
            "matches": matches.iter().map(|wmes| {
                wmes.iter().flatten().map(|&wme| self.wme_json(wme)).collect::<Vec<_>>()
            }).collect::<Vec<_>>(),
        });
        self.reply_data(json, text);
    }

    /// A rule's conditions in match order; see [`condition_lines`].
    pub(crate) fn condition_lines(&self, production: ProductionId) -> Vec<(Option<usize>, String)> {
        condition_lines(&self.agent, production)
    }
}

/// A rule's conditions in match order, one line each, as `matches RULE` and
/// `print --internal RULE` show them, each with its index in the rule's partial matches;
/// a conjunctive negation is `-{`, its conditions indented, and `}` (with no index).
pub(crate) fn condition_lines(
    agent: &Agent,
    production: ProductionId,
) -> Vec<(Option<usize>, String)> {
    let Some(partial) = agent.partial_matches(production) else { return Vec::new() };
    let Some(rule) = agent.rule_of(production) else { return Vec::new() };
    let mut lines = Vec::new();
    let mut open: u32 = 0;
    // Soar marks the state (or impasse) test on the first condition of the match order that
    // tests that variable, wherever it was written.
    let marked_variables: Vec<(tern_compiler::ir::VarId, FieldTest)> = rule
        .conditions
        .iter()
        .filter_map(|condition| match condition {
            Condition::Positive(triple) => match triple.id.as_slice() {
                [FieldTest::Variable(var), mark @ (FieldTest::Goal | FieldTest::Impasse)]
                | [mark @ (FieldTest::Goal | FieldTest::Impasse), FieldTest::Variable(var)] => {
                    Some((*var, mark.clone()))
                }
                _ => None,
            },
            _ => None,
        })
        .collect();
    let mut marks_left = marked_variables.clone();
    for (index, condition) in partial.conditions.iter().enumerate() {
        while open > condition.nesting {
            open -= 1;
            lines.push((None, format!("{}}}", "  ".repeat(open as usize))));
        }
        let mut list = &rule.conditions;
        let mut found: Option<&Condition> = None;
        for &index in &condition.path {
            let Some(current) = list.get(index) else { break };
            found = Some(current);
            if let Condition::Conjunctive { conditions, .. } = current {
                list = conditions;
            }
        }
        let indent = "  ".repeat(condition.nesting as usize);
        let text = match found {
            Some(Condition::Positive(triple)) => {
                let var = match triple.id.as_slice() {
                    [FieldTest::Variable(var)]
                    | [FieldTest::Variable(var), FieldTest::Goal | FieldTest::Impasse]
                    | [FieldTest::Goal | FieldTest::Impasse, FieldTest::Variable(var)] => {
                        Some(*var)
                    }
                    _ => None,
                };
                match var.filter(|var| marked_variables.iter().any(|(v, _)| v == var)) {
                    Some(var) => {
                        let at = marks_left.iter().position(|(v, _)| *v == var);
                        let mark = at.map(|at| marks_left.remove(at).1);
                        let unmarked = Triple {
                            id: std::iter::once(FieldTest::Variable(var)).collect(),
                            ..triple.clone()
                        };
                        let text = triple_text(agent, rule, &unmarked);
                        match (mark, condition.nesting) {
                            (Some(FieldTest::Goal), 0) => text.replacen('(', "(state ", 1),
                            (Some(_), 0) => text.replacen('(', "(impasse ", 1),
                            (Some(mark), _) => {
                                // Inside a negation: keep the mark for a later condition.
                                marks_left.push((var, mark));
                                text
                            }
                            (None, _) => text,
                        }
                    }
                    None => triple_text(agent, rule, triple),
                }
            }
            Some(Condition::Negative(triple)) => format!("-{}", triple_text(agent, rule, triple)),
            Some(Condition::Conjunctive { .. }) => {
                open += 1;
                "-{".to_owned()
            }
            None => "?".to_owned(),
        };
        lines.push((Some(index), format!("{indent}{text}")));
    }
    while open > 0 {
        open -= 1;
        lines.push((None, format!("{}}}", "  ".repeat(open as usize))));
    }
    lines
}

fn triple_text(agent: &Agent, rule: &Rule, triple: &Triple) -> String {
    let symbols = agent.symbols();
    let display = |symbol| symbols.display(symbol);
    let variable = |var: tern_compiler::ir::VarId| format!("<{}>", rule.variable(var).name);
    let field = |tests: &[FieldTest]| tern_compiler::dump::field_text(rule, tests, &display);
    // `(state <s> ...)` reads better than `({ <s> state } ...)`, and is what was written.
    let id = match triple.id.as_slice() {
        [FieldTest::Variable(var), FieldTest::Goal]
        | [FieldTest::Goal, FieldTest::Variable(var)] => {
            format!("state {}", variable(*var))
        }
        [FieldTest::Variable(var), FieldTest::Impasse]
        | [FieldTest::Impasse, FieldTest::Variable(var)] => {
            format!("impasse {}", variable(*var))
        }
        tests => field(tests),
    };
    format!(
        "({id} ^{} {}{})",
        field(&triple.attr),
        field(&triple.value),
        if triple.acceptable { " +" } else { "" }
    )
}

/// How much of each match to show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Detail {
    Names,
    Timetags,
    Wmes,
}

/// Sorts ascending by count exactly as libstdc++'s `std::sort` does (introsort, then
/// insertion sort), so that equal counts come out in the order Soar prints them.
fn introsort(rows: &mut [(u64, String)]) {
    let n = rows.len();
    if n < 2 {
        return;
    }
    let depth = 2 * (usize::BITS - 1 - n.leading_zeros()) as usize;
    introsort_loop(rows, 0, n, depth);
    if n > THRESHOLD {
        insertion_sort(rows, 0, THRESHOLD);
        for index in THRESHOLD..n {
            unguarded_linear_insert(rows, index);
        }
    } else {
        insertion_sort(rows, 0, n);
    }
}

const THRESHOLD: usize = 16;

fn introsort_loop(rows: &mut [(u64, String)], low: usize, high: usize, depth: usize) {
    let mut high = high;
    let mut depth = depth;
    while high - low > THRESHOLD {
        if depth == 0 {
            heap_sort(&mut rows[low..high]);
            return;
        }
        depth -= 1;
        let middle = low + (high - low) / 2;
        move_median_to_first(rows, low, low + 1, middle, high - 1);
        let cut = unguarded_partition(rows, low + 1, high, low);
        introsort_loop(rows, cut, high, depth);
        high = cut;
    }
}

fn move_median_to_first(rows: &mut [(u64, String)], result: usize, a: usize, b: usize, c: usize) {
    let less = |x: usize, y: usize| rows[x].0 < rows[y].0;
    let pick = if less(a, b) {
        if less(b, c) {
            b
        } else if less(a, c) {
            c
        } else {
            a
        }
    } else if less(a, c) {
        a
    } else if less(b, c) {
        c
    } else {
        b
    };
    rows.swap(result, pick);
}

fn unguarded_partition(
    rows: &mut [(u64, String)],
    first: usize,
    last: usize,
    pivot: usize,
) -> usize {
    let (mut first, mut last) = (first, last);
    loop {
        while rows[first].0 < rows[pivot].0 {
            first += 1;
        }
        last -= 1;
        while rows[pivot].0 < rows[last].0 {
            last -= 1;
        }
        if first >= last {
            return first;
        }
        rows.swap(first, last);
        first += 1;
    }
}

fn insertion_sort(rows: &mut [(u64, String)], first: usize, last: usize) {
    for index in first + 1..last {
        if rows[index].0 < rows[first].0 {
            rows[first..=index].rotate_right(1);
        } else {
            unguarded_linear_insert(rows, index);
        }
    }
}

fn unguarded_linear_insert(rows: &mut [(u64, String)], index: usize) {
    let mut index = index;
    while rows[index].0 < rows[index - 1].0 {
        rows.swap(index, index - 1);
        index -= 1;
    }
}

/// libstdc++'s heap sort (`make_heap` then `sort_heap`), reached only after many bad
/// partitions.
fn heap_sort(rows: &mut [(u64, String)]) {
    let len = rows.len();
    if len < 2 {
        return;
    }
    let mut parent = (len - 2) / 2;
    loop {
        adjust_heap(rows, parent, len);
        if parent == 0 {
            break;
        }
        parent -= 1;
    }
    let mut end = len;
    while end > 1 {
        end -= 1;
        rows.swap(0, end);
        adjust_heap(rows, 0, end);
    }
}

fn adjust_heap(rows: &mut [(u64, String)], hole: usize, len: usize) {
    // Move the hole down to a leaf, always towards the larger child, then push the value up.
    let top = hole;
    let mut hole = hole;
    let mut child = hole;
    while child < (len.saturating_sub(1)) / 2 {
        child = 2 * (child + 1);
        if rows[child].0 < rows[child - 1].0 {
            child -= 1;
        }
        rows.swap(hole, child);
        hole = child;
    }
    if len.is_multiple_of(2) && child == (len - 2) / 2 {
        child = 2 * (child + 1);
        rows.swap(hole, child - 1);
        hole = child - 1;
    }
    while hole > top {
        let parent = (hole - 1) / 2;
        if rows[parent].0 < rows[hole].0 {
            rows.swap(parent, hole);
            hole = parent;
        } else {
            break;
        }
    }
}

/// The rule kinds `production firing-counts` options select (none: every kind).
fn selected_kinds(parsed: &Parsed) -> Vec<RuleKind> {
    let mut kinds = Vec::new();
    for (option, selected) in [
        ("chunks", &[RuleKind::Chunk][..]),
        ("default", &[RuleKind::Default]),
        ("justifications", &[RuleKind::Justification]),
        ("templates", &[RuleKind::Template]),
        ("user", &[RuleKind::User]),
        ("task", &[RuleKind::User, RuleKind::Chunk, RuleKind::Justification]),
        (
            "all",
            &[
                RuleKind::User,
                RuleKind::Default,
                RuleKind::Chunk,
                RuleKind::Justification,
                RuleKind::Template,
            ],
        ),
    ] {
        if parsed.has(option) {
            kinds.extend_from_slice(selected);
        }
    }
    kinds
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(counts: &[u64]) -> Vec<String> {
        let mut rows: Vec<(u64, String)> =
            counts.iter().enumerate().map(|(i, &c)| (c, format!("r{i}"))).collect();
        introsort(&mut rows);
        rows.into_iter().map(|(_, name)| name).collect()
    }

    #[test]
    fn small_lists_sort_stably() {
        assert_eq!(sorted(&[2, 1, 2, 1]), vec!["r1", "r3", "r0", "r2"]);
    }

    #[test]
    fn large_lists_sort_by_count() {
        let counts: Vec<u64> = (0..200).map(|i| (i * 7919) % 13).collect();
        let mut rows: Vec<(u64, String)> =
            counts.iter().enumerate().map(|(i, &c)| (c, format!("r{i}"))).collect();
        introsort(&mut rows);
        assert!(rows.windows(2).all(|pair| pair[0].0 <= pair[1].0));
        let mut heap: Vec<(u64, String)> = counts.iter().map(|&c| (c, String::new())).collect();
        heap_sort(&mut heap);
        assert!(heap.windows(2).all(|pair| pair[0].0 <= pair[1].0));
    }
}

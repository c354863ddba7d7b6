//! The last steps of forming a learned rule: the form Soar gives it before adding it.
//!
//! Soar reorders a learned rule's conditions as it reorders any rule (the join order is the
//! order it keeps and prints), prints together the conditions on one identifier (a negated
//! one among them as `-^attr`), and prints together the actions on one identifier. Its
//! variables are named in the order the printed rule shows them, each from the letter of the
//! attribute that led to it (`<s1>` for the state, `<o1>` for its operator). Tern's user rules
//! keep the order they were written in; only learned rules are given this form, so that they
//! print as Soar prints the same chunk.

use rustc_hash::FxHashMap;
use tern_grammar::{Span, ast};

/// Groups conditions, given one condition a WME (or a negation) in match order, into
/// blocks, one an identifier in the order the identifiers first appear: each later condition
/// on an identifier already shown joins its block, and a negated one is written `-^attr` in
/// its identifier's block. Conjunctive negations stay where they are.
pub(super) fn group_by_identifier(ordered: Vec<ast::Condition>) -> Vec<ast::Condition> {
    let mut grouped: Vec<ast::Condition> = Vec::with_capacity(ordered.len());
    // For each block so far, the variable of its identifier and its place in `grouped`.
    let mut blocks: Vec<(String, usize)> = Vec::new();
    for condition in ordered {
        let (block, negated) = match condition {
            ast::Condition::Positive(block) => (block, false),
            ast::Condition::Negative { block, span } => {
                if identifier_variable(&block.id).is_none() {
                    grouped.push(ast::Condition::Negative { block, span });
                    continue;
                }
                (block, true)
            }
            group @ ast::Condition::Group { .. } => {
                grouped.push(group);
                continue;
            }
        };
        let name = identifier_variable(&block.id);
        let known = name
            .as_ref()
            .and_then(|name| blocks.iter().find(|(known, _)| known == name))
            .map(|&(_, at)| at);
        match known {
            Some(at) => {
                let ast::Condition::Positive(target) = &mut grouped[at] else { continue };
                if matches!(block.id, ast::Test::Conjunction { .. }) {
                    target.id = block.id;
                }
                if block.goal_kind.is_some() {
                    target.goal_kind = block.goal_kind;
                }
                target.attributes.extend(block.attributes.into_iter().map(|attribute| {
                    ast::AttributeTest { negated: negated || attribute.negated, ..attribute }
                }));
            }
            None => {
                if let Some(name) = name {
                    blocks.push((name, grouped.len()));
                }
                let mut block = block;
                if negated {
                    // Soar prints a negated condition as `(<b1> -^painted yes)`.
                    for attribute in &mut block.attributes {
                        attribute.negated = true;
                    }
                }
                grouped.push(ast::Condition::Positive(block));
            }
        }
    }
    grouped
}

/// The variable a condition's identifier test binds: `<x>` or `{ <x> ... }`.
fn identifier_variable(test: &ast::Test) -> Option<String> {
    match test {
        ast::Test::Variable(variable) => Some(variable.name.to_string()),
        ast::Test::Conjunction { tests, .. } => tests.iter().find_map(|test| match test {
            ast::Test::Variable(variable) => Some(variable.name.to_string()),
            _ => None,
        }),
        _ => None,
    }
}

/// Makes one action of the actions on one identifier (`(<t1> ^second yes ^third yes)`), in
/// the order the identifiers first appear.
pub(super) fn merge_actions(actions: Vec<ast::Action>) -> Vec<ast::Action> {
    let mut merged: Vec<ast::Action> = Vec::with_capacity(actions.len());
    for action in actions {
        match action {
            ast::Action::Make(make) => {
                let same = merged.iter_mut().find_map(|earlier| match earlier {
                    ast::Action::Make(earlier) if earlier.id == make.id => Some(earlier),
                    _ => None,
                });
                match same {
                    Some(earlier) => earlier.attributes.extend(make.attributes),
                    None => merged.push(ast::Action::Make(make)),
                }
            }
            call @ ast::Action::Call(_) => merged.push(call),
        }
    }
    merged
}

/// New names for a rule's variables, in the order they first appear in the printed rule:
/// conditions, then actions. Each keeps its letter and is numbered by that letter.
#[derive(Debug, Default)]
pub(super) struct Renaming {
    names: FxHashMap<String, String>,
    counters: FxHashMap<char, u32>,
}

impl Renaming {
    /// Renames in the order the rule's conditions and actions show their variables.
    pub(super) fn of(conditions: &[ast::Condition], actions: &[ast::Action]) -> Renaming {
        let mut renaming = Renaming::default();
        for condition in conditions {
            renaming.see_condition(condition);
        }
        for action in actions {
            renaming.see_action(action);
        }
        renaming
    }

    /// The new name of a variable (unchanged if the rule does not show it).
    pub(super) fn name(&self, old: &str) -> String {
        self.names.get(old).cloned().unwrap_or_else(|| old.to_string())
    }

    fn see(&mut self, name: &str) {
        if self.names.contains_key(name) {
            return;
        }
        let letter = name.chars().next().filter(char::is_ascii_alphabetic).unwrap_or('v');
        let letter = letter.to_ascii_lowercase();
        let counter = self.counters.entry(letter).or_default();
        *counter += 1;
        self.names.insert(name.to_string(), format!("{letter}{counter}"));
    }

    fn see_condition(&mut self, condition: &ast::Condition) {
        match condition {
            ast::Condition::Positive(block) | ast::Condition::Negative { block, .. } => {
                self.see_test(&block.id);
                for attribute in &block.attributes {
                    self.see_attribute(attribute);
                }
            }
            ast::Condition::Group { conditions, .. } => {
                for condition in conditions {
                    self.see_condition(condition);
                }
            }
        }
    }

    fn see_attribute(&mut self, attribute: &ast::AttributeTest) {
        for test in &attribute.path {
            self.see_test(test);
        }
        for value in &attribute.values {
            match &value.value {
                ast::Value::Test(test) => self.see_test(test),
                ast::Value::Structured { id, attributes, .. } => {
                    if let Some(id) = id {
                        self.see_test(id);
                    }
                    for attribute in attributes {
                        self.see_attribute(attribute);
                    }
                }
            }
        }
    }

    fn see_test(&mut self, test: &ast::Test) {
        match test {
            ast::Test::Variable(variable) => self.see(&variable.name),
            ast::Test::Relation { operand: ast::Operand::Variable(variable), .. } => {
                self.see(&variable.name)
            }
            ast::Test::Conjunction { tests, .. } => {
                for test in tests {
                    self.see_test(test);
                }
            }
            _ => {}
        }
    }

    fn see_action(&mut self, action: &ast::Action) {
        match action {
            ast::Action::Make(make) => {
                self.see_rhs(&make.id);
                for attribute in &make.attributes {
                    for value in &attribute.path {
                        self.see_rhs(value);
                    }
                    for item in &attribute.values {
                        self.see_rhs(&item.value);
                        for preference in &item.preferences {
                            if let Some(referent) = referent(&preference.preference) {
                                self.see_rhs(referent);
                            }
                        }
                    }
                }
            }
            ast::Action::Call(call) => {
                for arg in &call.args {
                    self.see_rhs(arg);
                }
            }
        }
    }

    fn see_rhs(&mut self, value: &ast::RhsValue) {
        match value {
            ast::RhsValue::Variable(variable) => self.see(&variable.name),
            ast::RhsValue::Call(call) => {
                for arg in &call.args {
                    self.see_rhs(arg);
                }
            }
            _ => {}
        }
    }

    pub(super) fn condition(&self, condition: &mut ast::Condition) {
        match condition {
            ast::Condition::Positive(block) | ast::Condition::Negative { block, .. } => {
                self.test(&mut block.id);
                for attribute in &mut block.attributes {
                    self.attribute(attribute);
                }
            }
            ast::Condition::Group { conditions, .. } => {
                for condition in conditions {
                    self.condition(condition);
                }
            }
        }
    }

    fn attribute(&self, attribute: &mut ast::AttributeTest) {
        for test in &mut attribute.path {
            self.test(test);
        }
        for value in &mut attribute.values {
            match &mut value.value {
                ast::Value::Test(test) => self.test(test),
                ast::Value::Structured { id, attributes, .. } => {
                    if let Some(id) = id {
                        self.test(id);
                    }
                    for attribute in attributes {
                        self.attribute(attribute);
                    }
                }
            }
        }
    }

    fn variable(&self, variable: &mut ast::Variable) {
        variable.name = self.name(&variable.name).into();
    }

    fn test(&self, test: &mut ast::Test) {
        match test {
            ast::Test::Variable(variable) => self.variable(variable),
            ast::Test::Relation { operand: ast::Operand::Variable(variable), .. } => {
                self.variable(variable)
            }
            ast::Test::Conjunction { tests, .. } => {
                for test in tests {
                    self.test(test);
                }
            }
            _ => {}
        }
    }

    pub(super) fn action(&self, action: &mut ast::Action) {
        match action {
            ast::Action::Make(make) => {
                self.rhs(&mut make.id);
                for attribute in &mut make.attributes {
                    for value in &mut attribute.path {
                        self.rhs(value);
                    }
                    for item in &mut attribute.values {
                        self.rhs(&mut item.value);
                        for preference in &mut item.preferences {
                            if let Some(referent) = referent_mut(&mut preference.preference) {
                                self.rhs(referent);
                            }
                        }
                    }
                }
            }
            ast::Action::Call(call) => {
                for arg in &mut call.args {
                    self.rhs(arg);
                }
            }
        }
    }

    fn rhs(&self, value: &mut ast::RhsValue) {
        match value {
            ast::RhsValue::Variable(variable) => self.variable(variable),
            ast::RhsValue::Call(call) => {
                for arg in &mut call.args {
                    self.rhs(arg);
                }
            }
            _ => {}
        }
    }
}

fn referent(preference: &ast::Preference) -> Option<&ast::RhsValue> {
    match preference {
        ast::Preference::Better(value)
        | ast::Preference::Worse(value)
        | ast::Preference::BinaryIndifferent(value) => Some(value),
        _ => None,
    }
}

fn referent_mut(preference: &mut ast::Preference) -> Option<&mut ast::RhsValue> {
    match preference {
        ast::Preference::Better(value)
        | ast::Preference::Worse(value)
        | ast::Preference::BinaryIndifferent(value) => Some(value),
        _ => None,
    }
}

/// A condition of one attribute test: `(<id> ^attr value)`, `state` when `goal_kind` says so.
pub(super) fn single(
    goal_kind: Option<ast::GoalKind>,
    id: ast::Test,
    attribute: ast::AttributeTest,
) -> ast::Condition {
    ast::Condition::Positive(ast::ConditionBlock {
        goal_kind,
        id,
        attributes: vec![attribute],
        span: Span::SYNTHETIC,
    })
}

/// The actions of a learned rule that pass a function a variable no positive condition
/// tests (`(<s1> ^label (concat <n1> -tag) +)`), as Soar lists them when it refuses such a
/// rule: an unbound variable may stand for a new identifier as an action's value, but a
/// function cannot be given one.
pub(super) fn ungrounded_calls(production: &ast::Production) -> Vec<String> {
    let mut tested = Renaming::default();
    for condition in &production.conditions {
        if let ast::Condition::Positive(block) = condition {
            tested.see_test(&block.id);
            for attribute in block.attributes.iter().filter(|attribute| !attribute.negated) {
                tested.see_attribute(attribute);
            }
        }
    }
    let mut found = Vec::new();
    for action in &production.actions {
        let ast::Action::Make(make) = action else { continue };
        for attribute in &make.attributes {
            for item in &attribute.values {
                let ast::RhsValue::Call(call) = &item.value else { continue };
                let mut used = Renaming::default();
                for arg in &call.args {
                    used.see_rhs(arg);
                }
                if used.names.keys().any(|name| !tested.names.contains_key(name)) {
                    let path: Vec<String> = attribute
                        .path
                        .iter()
                        .map(tern_grammar::printer::format_rhs_value)
                        .collect();
                    found.push(format!(
                        "({} ^{} {} +)",
                        tern_grammar::printer::format_rhs_value(&make.id),
                        path.join("."),
                        tern_grammar::printer::format_function_call(call)
                    ));
                }
            }
        }
    }
    found
}

//! `production find PATTERN` (`pf`): the rules whose conditions (with `--rhs`, actions)
//! contain the pattern, as Soar's finds them: the pattern is read as conditions (or actions)
//! of a rule, and a rule matches when each of the pattern's conditions is one of the rule's
//! under one consistent binding of the pattern's variables to the rule's variables and
//! constants. So variables shared between conditions must be shared in the rule too
//! (`(<s> ^gumby <g>) (<g> ^alive t)` finds only rules that test `alive` on the object that
//! `gumby` leads to), dot paths and structured values are followed, and `*` matches any
//! attribute or value. The pattern's variable names need not be the rule's.
//!
//! The pattern is read by the grammar and lowered by the compiler like any rule, inside a
//! probe rule whose state condition links every variable the pattern names, so that a
//! pattern need not test a state or be connected to one (Soar's patterns need neither).

use serde_json::json;
use tern_compiler::ir::{Action, Condition, FieldTest, PreferenceKind, RhsValue, Rule, Triple};
use tern_compiler::ir::{RuleKind, VarId};
use tern_compiler::symbols::Symbol;

use super::spec::Parsed;
use crate::session::{CommandError, Session};

/// The variable of the probe rule's state condition.
const PROBE_STATE: &str = "tern-pf-state";
/// The probe's attribute that links the pattern's variables to the state.
const PROBE_LINK: &str = "tern-pf-link";

/// What a field of the rule holds for the pattern to match: a variable, a constant, or
/// nothing to compare (only relational tests, or a function call on the right).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Term {
    Variable(VarId),
    Constant(Symbol),
}

/// What a field of the pattern asks for.
#[derive(Debug, Clone, Copy)]
enum Wanted {
    /// `*`, or a field with no equality test.
    Anything,
    Constant(Symbol),
    Variable(VarId),
}

/// One element of a pattern or a rule: a condition (negated or not) or an action.
#[derive(Debug, Clone)]
enum Element<T> {
    Condition { negated: bool, acceptable: bool, fields: [T; 3] },
    Action { preference: PreferenceKind, fields: [T; 3], referent: Option<T> },
}

impl Session {
    pub(crate) fn find_productions(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let text = parsed.positional.join(" ");
        let rhs = parsed.has("rhs");
        let pattern_rule =
            self.pattern_rule(&text, rhs).map_err(|problem| parsed.error(problem))?;
        let wildcard = self.agent.symbols().constants.find_symbol("*");
        let pattern = pattern_elements(&pattern_rule, rhs, wildcard);
        if pattern.is_empty() {
            return Err(parsed.error("give a pattern such as (<s> ^name *)"));
        }
        let show_bindings = parsed.has("show-bindings");
        let mut names = Vec::new();
        let mut text = String::new();
        for (production, info) in self.agent.productions().in_load_order() {
            let chunk = matches!(info.kind, RuleKind::Chunk | RuleKind::Justification);
            if (parsed.has("chunks") && !chunk) || (parsed.has("nochunks") && chunk) {
                continue;
            }
            let Some(rule) = self.agent.rule(production) else { continue };
            let elements = rule_elements(rule, rhs);
            let mut bindings = vec![None; pattern_rule.variables.len()];
            if !find(&pattern, &elements, 0, &mut bindings) {
                continue;
            }
            names.push(info.name.to_string());
            text.push_str(&info.name);
            text.push('\n');
            if show_bindings {
                for (index, bound) in bindings.iter().enumerate() {
                    let name = &pattern_rule.variables[index].name;
                    if name.contains('*') || name == PROBE_STATE {
                        continue;
                    }
                    if let Some(term) = bound {
                        let shown = match term {
                            Term::Variable(var) => format!("<{}>", rule.variable(*var).name),
                            Term::Constant(symbol) => {
                                self.agent.symbols().display(*symbol).to_string()
                            }
                        };
                        text.push_str(&format!("   <{name}> : {shown}\n"));
                    }
                }
            }
        }
        if names.is_empty() {
            text.push_str("No productions match.\n");
        }
        self.reply_data(json!({ "productions": names }), text);
        Ok(())
    }

    /// The pattern lowered as the conditions (or actions) of a probe rule.
    fn pattern_rule(&mut self, pattern: &str, rhs: bool) -> Result<Rule, String> {
        // Soar's documentation writes the pattern in braces: `pf {(<s> ^name *)}`.
        let pattern = pattern.trim();
        let pattern = match pattern.strip_prefix('{').and_then(|p| p.strip_suffix('}')) {
            Some(inner) => inner.trim(),
            None => pattern,
        };
        if pattern.is_empty() {
            return Err("give a pattern such as (<s> ^name *)".into());
        }
        let mut links = String::new();
        for variable in pattern_variables(pattern) {
            links.push_str(&format!(" ^{PROBE_LINK} {variable}"));
        }
        let state = format!("(state <{PROBE_STATE}>{links})");
        let source = if rhs {
            format!("sp {{tern*pf*probe {state} --> {pattern}}}")
        } else {
            format!("sp {{tern*pf*probe {state} {pattern} --> }}")
        };
        let (file, diagnostics) = tern_grammar::parse(&source);
        if let Some(problem) = diagnostics.iter().find(|d| d.is_error()) {
            return Err(format!("cannot read the pattern: {}", problem.message));
        }
        let Some(tern_grammar::ast::Item::Production(production)) = file.items.first() else {
            return Err("cannot read the pattern".into());
        };
        let (rule, diagnostics) = self.agent.lower(production);
        match rule {
            Some(rule) => Ok(rule),
            None => {
                let problem = diagnostics.iter().find(|d| d.is_error());
                Err(format!(
                    "cannot read the pattern: {}",
                    problem.map_or("it is not a rule's conditions", |d| d.message.as_str())
                ))
            }
        }
    }
}

/// The variables a pattern names (`<x>`), each once, in order.
fn pattern_variables(pattern: &str) -> Vec<&str> {
    let mut variables: Vec<&str> = Vec::new();
    let mut rest = pattern;
    while let Some(start) = rest.find('<') {
        let after = &rest[start + 1..];
        let Some(end) = after.find(|c: char| c == '>' || c.is_whitespace() || "()^{}<".contains(c))
        else {
            break;
        };
        if after[end..].starts_with('>') && end > 0 {
            let variable = &rest[start..start + end + 2];
            if !variables.contains(&variable) {
                variables.push(variable);
            }
            rest = &after[end + 1..];
        } else {
            rest = &after[end..];
        }
    }
    variables
}

/// The pattern's elements: the probe's conditions but its state's links (or its actions).
fn pattern_elements(rule: &Rule, rhs: bool, wildcard: Option<Symbol>) -> Vec<Element<Wanted>> {
    let is_probe =
        |var: Option<VarId>| var.is_some_and(|var| rule.variable(var).name == PROBE_STATE);
    let wanted = |tests: &[FieldTest]| -> Wanted {
        let mut found = Wanted::Anything;
        for test in tests {
            match test {
                FieldTest::Variable(var) => return Wanted::Variable(*var),
                FieldTest::Constant(symbol) if Some(*symbol) == wildcard => {}
                FieldTest::Constant(symbol) => found = Wanted::Constant(*symbol),
                _ => {}
            }
        }
        found
    };
    let wanted_rhs = |value: &RhsValue| -> Wanted {
        match value {
            RhsValue::Variable(var) => Wanted::Variable(*var),
            RhsValue::Constant(symbol) if Some(*symbol) == wildcard => Wanted::Anything,
            RhsValue::Constant(symbol) => Wanted::Constant(*symbol),
            RhsValue::Call(_) => Wanted::Anything,
        }
    };
    let keep = |triple: &Triple| !is_probe(triple.variable_in(tern_compiler::ir::Field::Id));
    elements(rule, rhs, wanted, wanted_rhs, keep)
}

/// A rule's elements: its conditions, those of conjunctive negations as negated ones (or its
/// actions).
fn rule_elements(rule: &Rule, rhs: bool) -> Vec<Element<Option<Term>>> {
    let term = |tests: &[FieldTest]| -> Option<Term> {
        tests
            .iter()
            .find_map(|test| match test {
                FieldTest::Variable(var) => Some(Term::Variable(*var)),
                _ => None,
            })
            .or_else(|| {
                tests.iter().find_map(|test| match test {
                    FieldTest::Constant(symbol) => Some(Term::Constant(*symbol)),
                    _ => None,
                })
            })
    };
    let term_rhs = |value: &RhsValue| match value {
        RhsValue::Variable(var) => Some(Term::Variable(*var)),
        RhsValue::Constant(symbol) => Some(Term::Constant(*symbol)),
        RhsValue::Call(_) => None,
    };
    elements(rule, rhs, term, term_rhs, |_| true)
}

/// A rule's conditions that `keep` takes, those of conjunctive negations as negated ones (or
/// its actions), each field read by `of_tests` (or `of_value`).
fn elements<T>(
    rule: &Rule,
    rhs: bool,
    of_tests: impl Fn(&[FieldTest]) -> T,
    of_value: impl Fn(&RhsValue) -> T,
    keep: impl Fn(&Triple) -> bool,
) -> Vec<Element<T>> {
    if rhs {
        return rule
            .actions
            .iter()
            .filter_map(|action| match action {
                Action::Make(make) => Some(Element::Action {
                    preference: make.preference,
                    fields: [of_value(&make.id), of_value(&make.attr), of_value(&make.value)],
                    referent: make.referent.as_ref().map(&of_value),
                }),
                Action::Call(_) => None,
            })
            .collect();
    }
    let mut triples = Vec::new();
    flatten(&rule.conditions, false, &mut triples);
    triples
        .into_iter()
        .filter(|(triple, _)| keep(triple))
        .map(|(triple, negated)| Element::Condition {
            negated,
            acceptable: triple.acceptable,
            fields: [of_tests(&triple.id), of_tests(&triple.attr), of_tests(&triple.value)],
        })
        .collect()
}

fn flatten<'a>(conditions: &'a [Condition], negated: bool, out: &mut Vec<(&'a Triple, bool)>) {
    for condition in conditions {
        match condition {
            Condition::Positive(triple) => out.push((triple, negated)),
            Condition::Negative(triple) => out.push((triple, true)),
            Condition::Conjunctive { conditions, .. } => flatten(conditions, true, out),
        }
    }
}

/// Whether the pattern's elements from `index` on each match one of the rule's, extending
/// `bindings` (pattern variable to rule term) consistently; on success the bindings are
/// those of the match found.
fn find(
    pattern: &[Element<Wanted>],
    elements: &[Element<Option<Term>>],
    index: usize,
    bindings: &mut Vec<Option<Term>>,
) -> bool {
    let Some(wanted) = pattern.get(index) else { return true };
    for element in elements {
        let mut bound = Vec::new();
        if element_matches(wanted, element, bindings, &mut bound)
            && find(pattern, elements, index + 1, bindings)
        {
            return true;
        }
        for var in bound {
            bindings[var.index()] = None;
        }
    }
    false
}

fn element_matches(
    wanted: &Element<Wanted>,
    element: &Element<Option<Term>>,
    bindings: &mut [Option<Term>],
    bound: &mut Vec<VarId>,
) -> bool {
    let pairs: Vec<(Wanted, Option<Term>)> = match (wanted, element) {
        (
            Element::Condition { negated, acceptable, fields },
            Element::Condition { negated: rule_negated, acceptable: rule_acceptable, fields: rule },
        ) => {
            if negated != rule_negated || (*acceptable && !rule_acceptable) {
                return false;
            }
            fields.iter().copied().zip(rule.iter().copied()).collect()
        }
        (
            Element::Action { preference, fields, referent },
            Element::Action { preference: rule_preference, fields: rule, referent: rule_referent },
        ) => {
            if preference != rule_preference {
                return false;
            }
            let mut pairs: Vec<_> = fields.iter().copied().zip(rule.iter().copied()).collect();
            if let Some(referent) = referent {
                pairs.push((*referent, rule_referent.flatten()));
            }
            pairs
        }
        _ => return false,
    };
    for (wanted, term) in pairs {
        let matched = match wanted {
            Wanted::Anything => true,
            Wanted::Constant(symbol) => term == Some(Term::Constant(symbol)),
            Wanted::Variable(var) => match (bindings[var.index()], term) {
                (Some(already), term) => term == Some(already),
                (None, Some(term)) => {
                    bindings[var.index()] = Some(term);
                    bound.push(var);
                    true
                }
                (None, None) => false,
            },
        };
        if !matched {
            for var in bound.drain(..) {
                bindings[var.index()] = None;
            }
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::pattern_variables;

    #[test]
    fn the_variables_of_a_pattern_are_found_once_each() {
        assert_eq!(
            pattern_variables("(<s> ^gumby <gv> ^operator.name foo)(<gv> ^alive t) (<a> ^x < 3)"),
            vec!["<s>", "<gv>", "<a>"]
        );
        assert_eq!(pattern_variables("(<x> ^operator <op> +)"), vec!["<x>", "<op>"]);
    }
}

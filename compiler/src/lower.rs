//! From a production's syntax tree to its checked IR.
//!
//! Lowering expands what the syntax abbreviates (dot paths, structured values, several values
//! for one attribute, several attribute tests in one negated block), numbers the variables,
//! interns constants, resolves RHS function names, and checks the rule. Every problem is
//! reported in one pass: the caller gets all diagnostics of a rule at once, and a rule with an
//! error yields no IR.

use compact_str::{CompactString, format_compact};
use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use tern_grammar::ast::{self, Flag, GoalKind, Relation};
use tern_grammar::{Diagnostic, Span};

use crate::codes;
use crate::functions::FunctionSignatures;
use crate::ir::{
    Action, Condition, DeclaredSupport, Field, FieldTest, FunctionCall, MakeAction, PreferenceKind,
    RhsValue, Rule, RuleKind, Triple, VarId, VariableInfo, VariableRole,
};
use crate::symbols::{ConstantTable, Symbol};

/// Resolves identifiers written by the program (in justifications) to symbols.
pub trait IdentifierResolver {
    fn resolve(&self, identifier: ast::IdentifierRef) -> Option<Symbol>;
}

/// What lowering needs from its caller.
pub struct LowerContext<'a> {
    pub constants: &'a mut ConstantTable,
    pub functions: &'a FunctionSignatures,
    /// Present when the tree may hold literal identifiers (justifications).
    pub identifiers: Option<&'a dyn IdentifierResolver>,
}

impl std::fmt::Debug for LowerContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LowerContext").finish_non_exhaustive()
    }
}

/// The result of lowering one production: the IR when there was no error, and every
/// diagnostic (warnings may come with a rule).
#[derive(Debug)]
pub struct Lowered {
    pub rule: Option<Rule>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Checks a production and lowers it to IR.
pub fn lower_production(production: &ast::Production, context: &mut LowerContext<'_>) -> Lowered {
    let mut lowerer = Lowerer::new(context);
    let rule = lowerer.production(production);
    let has_error = lowerer.diagnostics.iter().any(Diagnostic::is_error);
    Lowered { rule: if has_error { None } else { Some(rule) }, diagnostics: lowerer.diagnostics }
}

/// A list of conditions or actions being lowered. Most rules have a few of each: they are
/// gathered inline and copied once, at the end, into an allocation of exactly their size
/// ([`exact`]), so lowering a rule allocates only what its IR keeps.
type Scratch<T> = SmallVec<[T; 4]>;

/// The items of a scratch list in a `Vec` with no spare capacity: a network may hold a
/// hundred thousand rules.
fn exact<T, const N: usize>(list: SmallVec<[T; N]>) -> Vec<T> {
    if list.spilled() {
        let mut items = list.into_vec();
        items.shrink_to_fit();
        return items;
    }
    // Not `into_vec`, whose `collect` would reserve room for at least four.
    let mut items = Vec::with_capacity(list.len());
    items.extend(list);
    items
}

/// How a variable occurs in a rule; gathered while lowering, checked at the end.
#[derive(Debug, Default, Clone)]
struct Occurrences {
    /// Equality tests in positive conditions outside every negation.
    bound_outside: bool,
    /// The negation scopes (by id) whose positive parts equality-test the variable.
    bound_in_scopes: SmallVec<[u32; 2]>,
    /// Relational tests: the scope (0 = outside negations) and span of each.
    relations: SmallVec<[(u32, Span); 1]>,
    /// Any appearance in a negation.
    in_negation: bool,
    /// Where it appears on the right-hand side.
    rhs: SmallVec<[Span; 2]>,
    /// First place it appears, for labels.
    first: Option<Span>,
    /// Made by the lowering (for a dot path's step), so no written name refers to it.
    generated: bool,
}

struct Lowerer<'c, 'a> {
    context: &'c mut LowerContext<'a>,
    diagnostics: Vec<Diagnostic>,
    /// The rule's variables; found by name with a scan, since a rule has few of them (a
    /// hash map would cost more allocations than the scan costs comparisons).
    variables: SmallVec<[VariableInfo; 8]>,
    occurrences: SmallVec<[Occurrences; 8]>,
    /// Per letter `a` to `z`, how many variables have been generated with it.
    generated_counters: [u32; 26],
    /// The enclosing negation scopes while lowering conditions, innermost last.
    scopes: Vec<u32>,
    next_scope: u32,
    /// The scope chain of each negation scope (to tell whether a binding is visible).
    scope_parents: FxHashMap<u32, Vec<u32>>,
    /// For each variable the conditions test only inside negations and the right-hand side
    /// uses, the right-hand side's own variable of the same name ([`Lowerer::rhs_variable`]).
    rhs_twins: SmallVec<[(VarId, VarId); 1]>,
    /// For each action lowered, the span of the identifier its source action names (the
    /// call, for a function call), where E1011 points.
    action_id_spans: Vec<Span>,
}

impl<'c, 'a> Lowerer<'c, 'a> {
    fn new(context: &'c mut LowerContext<'a>) -> Self {
        Lowerer {
            context,
            diagnostics: Vec::new(),
            variables: SmallVec::new(),
            occurrences: SmallVec::new(),
            generated_counters: [0; 26],
            scopes: Vec::new(),
            next_scope: 1,
            scope_parents: FxHashMap::default(),
            rhs_twins: SmallVec::new(),
            action_id_spans: Vec::new(),
        }
    }

    fn production(&mut self, production: &ast::Production) -> Rule {
        let mut kind = RuleKind::User;
        let mut declared_support = DeclaredSupport::None;
        let mut interrupt = false;
        let mut support_span: Option<Span> = None;
        for item in &production.flags {
            match item.flag {
                Flag::OSupport | Flag::ISupport => {
                    let support = if item.flag == Flag::OSupport {
                        DeclaredSupport::OSupport
                    } else {
                        DeclaredSupport::ISupport
                    };
                    if let Some(earlier) = support_span
                        && declared_support != support
                    {
                        self.diagnostics.push(
                            Diagnostic::warning(
                                codes::CONFLICTING_SUPPORT,
                                "the rule declares both :o-support and :i-support",
                            )
                            .with_primary(item.span, "this flag wins")
                            .with_secondary(earlier, "this one is overridden"),
                        );
                    }
                    declared_support = support;
                    support_span = Some(item.span);
                }
                Flag::Chunk => kind = RuleKind::Chunk,
                Flag::Default => kind = RuleKind::Default,
                Flag::Template => kind = RuleKind::Template,
                Flag::Justification => kind = RuleKind::Justification,
                Flag::Interrupt => interrupt = true,
            }
        }

        self.check_state_test(production);
        let mut conditions = Scratch::new();
        for condition in &production.conditions {
            self.condition(condition, &mut conditions);
        }
        self.check_variable_bindings();
        self.check_connected(&conditions, production);

        let mut actions = Scratch::new();
        for action in &production.actions {
            self.action(action, &mut actions);
        }
        self.finish_variable_roles();
        self.check_rhs(&actions);

        Rule {
            name: production.name.text.clone(),
            doc: production.doc.as_ref().map(|doc| doc.text.clone()),
            kind,
            declared_support,
            interrupt,
            conditions: exact(conditions),
            actions: exact(actions),
            variables: exact(std::mem::take(&mut self.variables)),
            span: production.span,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Variables
    // -----------------------------------------------------------------------------------------

    fn variable(&mut self, variable: &ast::Variable) -> VarId {
        if let Some(var) = self.named(&variable.name) {
            return var;
        }
        let var = self.new_variable(variable.name.clone());
        self.occurrences[var.index()].first = Some(variable.span);
        var
    }

    /// A variable as the right-hand side sees it. A variable that the conditions test only
    /// inside negations has no value when the rule fires, so Soar treats it as unbound on the
    /// right: each firing makes a new identifier for it. It gets a variable of its own, with
    /// the same name (so the identifier is named after it), and a warning (W1004), once.
    fn rhs_variable(&mut self, variable: &ast::Variable) -> VarId {
        let Some(var) = self.named(&variable.name) else {
            return self.variable(variable);
        };
        let occurrences = &self.occurrences[var.index()];
        // Bound nowhere at all (only relational tests outside negations) is E1005's.
        let only_in_negations = !occurrences.bound_outside
            && (occurrences.in_negation || !occurrences.bound_in_scopes.is_empty());
        if !only_in_negations {
            return var;
        }
        if let Some(&(_, twin)) = self.rhs_twins.iter().find(|(original, _)| *original == var) {
            return twin;
        }
        let negated_at = occurrences.first;
        let twin = self.new_variable(variable.name.clone());
        // Not found by name: the conditions' variable keeps the name.
        self.occurrences[twin.index()].generated = true;
        self.rhs_twins.push((var, twin));
        let name = &variable.name;
        let mut warning = Diagnostic::warning(
            codes::RHS_VARIABLE_IN_NEGATION,
            format!(
                "<{name}> is bound only inside a negation, so on the right it is a new identifier"
            ),
        )
        .with_primary(variable.span, "a new identifier each time the rule fires");
        if let Some(negated_at) = negated_at {
            warning = warning
                .with_secondary(negated_at, format!("bound here, inside a negation: <{name}>"));
        }
        self.diagnostics.push(warning.with_help(format!(
            "a negated condition matches nothing, so its variables have no values; Soar makes \
             a new identifier for <{name}> too. A variable of its own on the right says so"
        )));
        twin
    }

    fn named(&self, name: &str) -> Option<VarId> {
        let index = self
            .variables
            .iter()
            .zip(&self.occurrences)
            .position(|(info, occurrences)| !occurrences.generated && info.name == name)?;
        Some(VarId(u32::try_from(index).expect("too many variables")))
    }

    /// The variable standing for a literal identifier: one per identifier per rule.
    fn identifier_variable(&mut self, identifier: ast::IdentifierRef) -> VarId {
        let name =
            format_compact!("{}{}*id", identifier.letter.to_ascii_lowercase(), identifier.number);
        if let Some(var) = self.named(&name) {
            return var;
        }
        self.new_variable(name)
    }

    fn new_variable(&mut self, name: CompactString) -> VarId {
        let var = VarId(u32::try_from(self.variables.len()).expect("too many variables"));
        self.variables.push(VariableInfo { name, role: VariableRole::Bound });
        self.occurrences.push(Occurrences::default());
        var
    }

    /// A variable the expansion needs (`<p*1>` for the path `^path.to`), named as Soar names
    /// them: the first letter of the attribute, a star, and a counter per letter.
    fn generated_variable(&mut self, hint: Option<&str>) -> VarId {
        let letter = hint
            .and_then(|text| text.chars().next())
            .filter(char::is_ascii_alphabetic)
            .map(|c| c.to_ascii_lowercase())
            .unwrap_or('v');
        let counter = &mut self.generated_counters[usize::from(letter as u8 - b'a')];
        *counter += 1;
        let name = format_compact!("{letter}*{counter}");
        let var = self.new_variable(name);
        self.occurrences[var.index()].generated = true;
        var
    }

    fn scope(&self) -> u32 {
        self.scopes.last().copied().unwrap_or(0)
    }

    fn note_equality(&mut self, var: VarId, span: Span) {
        let scope = self.scope();
        let occurrences = &mut self.occurrences[var.index()];
        occurrences.first.get_or_insert(span);
        if scope == 0 {
            occurrences.bound_outside = true;
        } else {
            occurrences.in_negation = true;
            if !occurrences.bound_in_scopes.contains(&scope) {
                occurrences.bound_in_scopes.push(scope);
            }
        }
    }

    fn note_relation(&mut self, var: VarId, span: Span) {
        let scope = self.scope();
        let occurrences = &mut self.occurrences[var.index()];
        occurrences.first.get_or_insert(span);
        occurrences.relations.push((scope, span));
        if scope != 0 {
            occurrences.in_negation = true;
        }
    }

    /// Whether a variable equality-tested in `binding_scope` is visible in `scope`.
    fn scope_sees(&self, scope: u32, binding_scope: u32) -> bool {
        scope == binding_scope
            || self.scope_parents.get(&scope).is_some_and(|chain| chain.contains(&binding_scope))
    }

    fn check_variable_bindings(&mut self) {
        for index in 0..self.occurrences.len() {
            let occurrences = &self.occurrences[index];
            for &(scope, span) in &occurrences.relations {
                let bound = occurrences.bound_outside
                    || occurrences.bound_in_scopes.iter().any(|&b| self.scope_sees(scope, b));
                if !bound {
                    let name = &self.variables[index].name;
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::RELATION_ON_UNBOUND_VARIABLE,
                            format!("<{name}> is tested with a relation but bound nowhere"),
                        )
                        .with_primary(span, "this test needs a value for the variable")
                        .with_help(format!(
                            "bind <{name}> in a positive condition, e.g. `^attr <{name}>`"
                        )),
                    );
                }
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Conditions
    // -----------------------------------------------------------------------------------------

    /// Some condition must test a state (or an impasse): a positive condition, outside every
    /// negation, written `(state <s> ...)`. As in Soar, it need not be the first one.
    fn check_state_test(&mut self, production: &ast::Production) {
        let Some(first) = production.conditions.first() else {
            self.diagnostics.push(
                Diagnostic::error(codes::NO_CONDITIONS, "the rule has no conditions")
                    .with_primary(production.name.span, "this rule")
                    .with_help("every rule has a condition on a state: `(state <s> ...)`"),
            );
            return;
        };
        if !production.conditions.iter().any(tests_state) {
            self.diagnostics.push(
                Diagnostic::error(codes::NO_STATE_TEST, "no condition tests a state")
                    .with_primary(first.span(), "expected `(state <s> ...)` among the conditions")
                    .with_help(
                        "begin a condition with `state`, as in `(state <s> ^attr value)`, \
                         and link the others to <s>",
                    ),
            );
        }
    }

    fn condition(&mut self, condition: &ast::Condition, into: &mut Scratch<Condition>) {
        match condition {
            ast::Condition::Positive(block) => self.block(block, into),
            ast::Condition::Negative { block, span } => {
                let scope = self.enter_scope();
                let mut inner = Scratch::new();
                self.block(block, &mut inner);
                self.leave_scope(scope);
                into.push(negation_of(inner, *span));
            }
            ast::Condition::Group { negated: false, conditions, .. } => {
                for condition in conditions {
                    self.condition(condition, into);
                }
            }
            ast::Condition::Group { negated: true, conditions, span } if conditions.is_empty() => {
                self.diagnostics.push(
                    Diagnostic::error(codes::EMPTY_NEGATION, "this conjunctive negation is empty")
                        .with_primary(*span, "`-{ }` negates nothing")
                        .with_help(
                            "put the conditions that must not match together inside the braces",
                        ),
                );
            }
            ast::Condition::Group { negated: true, conditions, span } => {
                let scope = self.enter_scope();
                let mut inner = Scratch::new();
                for condition in conditions {
                    self.condition(condition, &mut inner);
                }
                self.leave_scope(scope);
                into.push(Condition::Conjunctive { conditions: exact(inner), span: *span });
            }
        }
    }

    fn enter_scope(&mut self) -> u32 {
        let scope = self.next_scope;
        self.next_scope += 1;
        let mut chain = self.scopes.clone();
        chain.reverse();
        self.scope_parents.insert(scope, chain);
        self.scopes.push(scope);
        scope
    }

    fn leave_scope(&mut self, scope: u32) {
        let left = self.scopes.pop();
        debug_assert_eq!(left, Some(scope));
    }

    /// One parenthesised condition: its identifier test applies to every attribute test.
    fn block(&mut self, block: &ast::ConditionBlock, into: &mut Scratch<Condition>) {
        let mut id_tests = self.field_tests(&block.id);
        let id_var = match id_tests.iter().find_map(|test| match test {
            FieldTest::Variable(var) => Some(*var),
            _ => None,
        }) {
            Some(var) => var,
            None => {
                // An identifier test with no variable (a literal identifier in a
                // justification, or a bare relation): give it one so the attribute tests can
                // join on it.
                let var = self.generated_variable(None);
                self.note_equality(var, block.id.span());
                id_tests.insert(0, FieldTest::Variable(var));
                var
            }
        };
        match block.goal_kind {
            Some(GoalKind::State) => id_tests.push(FieldTest::Goal),
            Some(GoalKind::Impasse) => id_tests.push(FieldTest::Impasse),
            None => {}
        }
        if block.attributes.is_empty() {
            // `(state <s>)`: any WME of the identifier.
            let attr = self.generated_variable(Some("a"));
            let value = self.generated_variable(Some("v"));
            self.note_equality(attr, block.span);
            self.note_equality(value, block.span);
            into.push(Condition::Positive(Triple {
                id: id_tests,
                attr: SmallVec::from_elem(FieldTest::Variable(attr), 1),
                value: SmallVec::from_elem(FieldTest::Variable(value), 1),
                acceptable: false,
                span: block.span,
            }));
            return;
        }
        let mut first = true;
        for attribute in &block.attributes {
            let id = if first {
                first = false;
                std::mem::take(&mut id_tests)
            } else {
                SmallVec::from_elem(FieldTest::Variable(id_var), 1)
            };
            self.attribute(id, attribute, into);
        }
    }

    /// `^a.b.c v1 v2` (possibly negated) on the object whose identifier tests are `id`.
    fn attribute(
        &mut self,
        id: SmallVec<[FieldTest; 2]>,
        attribute: &ast::AttributeTest,
        into: &mut Scratch<Condition>,
    ) {
        let scope = if attribute.negated { Some(self.enter_scope()) } else { None };
        // A negated attribute's conditions become one negation; the others go straight in.
        let mut negated = Scratch::new();
        let expanded = if attribute.negated { &mut negated } else { &mut *into };
        let mut id = id;
        let last = attribute.path.len().saturating_sub(1);
        for (index, step) in attribute.path.iter().enumerate() {
            let attr = self.field_tests(step);
            if index < last {
                let hint = constant_text(step);
                let next = self.generated_variable(hint);
                self.note_equality(next, step.span());
                expanded.push(Condition::Positive(Triple {
                    id: std::mem::take(&mut id),
                    attr: attr.into_iter().collect(),
                    value: SmallVec::from_elem(FieldTest::Variable(next), 1),
                    acceptable: false,
                    span: attribute.span,
                }));
                id = SmallVec::from_elem(FieldTest::Variable(next), 1);
                continue;
            }
            // The last step carries the values.
            let attr: SmallVec<[FieldTest; 1]> = attr.into_iter().collect();
            let id_var = id.iter().find_map(|test| match test {
                FieldTest::Variable(var) => Some(*var),
                _ => None,
            });
            if attribute.values.is_empty() {
                let hint = constant_text(step);
                let value = self.generated_variable(hint);
                self.note_equality(value, attribute.span);
                expanded.push(Condition::Positive(Triple {
                    id: std::mem::take(&mut id),
                    attr: attr.clone(),
                    value: SmallVec::from_elem(FieldTest::Variable(value), 1),
                    acceptable: false,
                    span: attribute.span,
                }));
            }
            for (value_index, value_test) in attribute.values.iter().enumerate() {
                let triple_id = if value_index == 0 {
                    std::mem::take(&mut id)
                } else {
                    match id_var {
                        Some(var) => SmallVec::from_elem(FieldTest::Variable(var), 1),
                        None => id.clone(),
                    }
                };
                let value = match &value_test.value {
                    ast::Value::Test(test) => self.field_tests(test),
                    ast::Value::Structured { id: object_test, attributes, span } => {
                        // The object's identifier: the test the text names, `(<c1> ^to ...)`,
                        // or a fresh variable named after the attribute.
                        let mut object_tests = match object_test {
                            Some(test) => self.field_tests(test),
                            None => SmallVec::new(),
                        };
                        let object = match object_tests.iter().find_map(|test| match test {
                            FieldTest::Variable(var) => Some(*var),
                            _ => None,
                        }) {
                            Some(var) => var,
                            None => {
                                let hint = constant_text(step);
                                let var = self.generated_variable(hint);
                                self.note_equality(var, *span);
                                object_tests.insert(0, FieldTest::Variable(var));
                                var
                            }
                        };
                        // The link to the structured object comes before its own tests.
                        expanded.push(Condition::Positive(Triple {
                            id: triple_id,
                            attr: attr.clone(),
                            value: object_tests,
                            acceptable: value_test.acceptable,
                            span: value_test.span,
                        }));
                        for nested_attribute in attributes {
                            self.attribute(
                                SmallVec::from_elem(FieldTest::Variable(object), 1),
                                nested_attribute,
                                expanded,
                            );
                        }
                        continue;
                    }
                };
                expanded.push(Condition::Positive(Triple {
                    id: triple_id,
                    attr: attr.clone(),
                    value,
                    acceptable: value_test.acceptable,
                    span: value_test.span,
                }));
            }
        }
        if let Some(scope) = scope {
            self.leave_scope(scope);
            into.push(negation_of(negated, attribute.span));
        }
    }

    /// The tests of one field, flattened into a conjunction.
    fn field_tests(&mut self, test: &ast::Test) -> SmallVec<[FieldTest; 2]> {
        let mut tests = SmallVec::new();
        self.collect_tests(test, &mut tests);
        tests
    }

    fn collect_tests(&mut self, test: &ast::Test, into: &mut SmallVec<[FieldTest; 2]>) {
        match test {
            ast::Test::Variable(variable) => {
                let var = self.variable(variable);
                self.note_equality(var, variable.span);
                into.push(FieldTest::Variable(var));
            }
            ast::Test::Constant(constant) => {
                let symbol = self.constant(constant);
                into.push(FieldTest::Constant(symbol));
            }
            ast::Test::Identifier(identifier) => {
                // A literal identifier (in a justification) is tested for equality, and gets
                // a variable of its own so that the conditions mentioning it join on it and
                // are linked to the state like any other.
                if let Some(symbol) = self.identifier(*identifier) {
                    let var = self.identifier_variable(*identifier);
                    self.note_equality(var, identifier.span);
                    into.push(FieldTest::Variable(var));
                    into.push(FieldTest::Constant(symbol));
                }
            }
            ast::Test::Relation { relation, operand, span } => {
                let lti_relation = matches!(relation, Relation::SameLti | Relation::NotSameLti);
                match operand {
                    ast::Operand::Variable(variable) => {
                        let var = self.variable(variable);
                        if *relation == Relation::Equal {
                            self.note_equality(var, variable.span);
                            into.push(FieldTest::Variable(var));
                        } else {
                            self.note_relation(var, *span);
                            into.push(FieldTest::RelationToVariable(*relation, var));
                        }
                    }
                    ast::Operand::Constant(constant) if lti_relation => {
                        self.diagnostics.push(
                            Diagnostic::error(
                                codes::LTI_TEST_NEEDS_VARIABLE,
                                format!(
                                    "`{}` compares long-term identifiers and needs a variable",
                                    relation.as_str()
                                ),
                            )
                            .with_primary(constant.span, "a constant has no long-term identifier")
                            .with_help("write the test against a variable, as in `{ @ <x> <y> }`"),
                        );
                    }
                    ast::Operand::Constant(constant) => {
                        let symbol = self.constant(constant);
                        if *relation == Relation::Equal {
                            into.push(FieldTest::Constant(symbol));
                        } else {
                            into.push(FieldTest::RelationToConstant(*relation, symbol));
                        }
                    }
                    ast::Operand::Identifier(identifier) => {
                        if let Some(symbol) = self.identifier(*identifier) {
                            if *relation == Relation::Equal {
                                into.push(FieldTest::Constant(symbol));
                            } else {
                                into.push(FieldTest::RelationToConstant(*relation, symbol));
                            }
                        }
                    }
                }
            }
            ast::Test::Unary { test, .. } => into.push(match test {
                ast::UnaryTest::IsLti => FieldTest::IsLti,
                ast::UnaryTest::IsNotLti => FieldTest::IsNotLti,
            }),
            ast::Test::Disjunction { constants, .. } => {
                let symbols: Box<[Symbol]> =
                    constants.iter().map(|constant| self.constant(constant)).collect();
                into.push(FieldTest::Disjunction(symbols));
            }
            ast::Test::Conjunction { tests, .. } => {
                for test in tests {
                    self.collect_tests(test, into);
                }
            }
        }
    }

    fn constant(&mut self, constant: &ast::Constant) -> Symbol {
        match &constant.value {
            ast::ConstantValue::Symbol(text) => self.context.constants.symbol(text),
            ast::ConstantValue::Integer(value) => self.context.constants.integer(*value),
            ast::ConstantValue::Float(value) => self.context.constants.float(*value),
        }
    }

    fn identifier(&mut self, identifier: ast::IdentifierRef) -> Option<Symbol> {
        let resolved = self.context.identifiers.and_then(|resolver| resolver.resolve(identifier));
        if resolved.is_none() {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::LITERAL_IDENTIFIER,
                    format!(
                        "the identifier {}{} does not exist",
                        identifier.letter, identifier.number
                    ),
                )
                .with_primary(identifier.span, "no such identifier in working memory"),
            );
        }
        resolved
    }

    /// Every positive condition must hang from a state through identifier links.
    fn check_connected(&mut self, conditions: &[Condition], production: &ast::Production) {
        let mut linked: SmallVec<[bool; 16]> = SmallVec::from_elem(false, self.variables.len());
        // Roots: the identifier variables of goal-tested triples.
        let mut positives: SmallVec<[&Triple; 8]> = SmallVec::new();
        for condition in conditions {
            if let Condition::Positive(triple) = condition {
                positives.push(triple);
                if triple.id.iter().any(|t| matches!(t, FieldTest::Goal | FieldTest::Impasse))
                    && let Some(var) = triple.variable_in(Field::Id)
                {
                    linked[var.index()] = true;
                }
            }
        }
        if !linked.iter().any(|&l| l) {
            // Reported by the first-condition check already.
            return;
        }
        let mut changed = true;
        while changed {
            changed = false;
            for triple in &positives {
                let id_linked =
                    triple.variable_in(Field::Id).is_some_and(|var| linked[var.index()]);
                if !id_linked {
                    continue;
                }
                for field in [Field::Attr, Field::Value] {
                    for test in triple.field(field) {
                        if let FieldTest::Variable(var) = test
                            && !linked[var.index()]
                        {
                            linked[var.index()] = true;
                            changed = true;
                        }
                    }
                }
            }
        }
        let mut reported = false;
        for condition in conditions {
            self.check_condition_linked(condition, &linked, &mut reported, production);
        }
    }

    fn check_condition_linked(
        &mut self,
        condition: &Condition,
        linked: &[bool],
        reported: &mut bool,
        production: &ast::Production,
    ) {
        match condition {
            Condition::Positive(triple) | Condition::Negative(triple) => {
                let id_linked =
                    triple.variable_in(Field::Id).is_some_and(|var| linked[var.index()]);
                if !id_linked {
                    let name = triple
                        .variable_in(Field::Id)
                        .map(|var| format!("<{}>", self.variables[var.index()].name))
                        .unwrap_or_else(|| "its identifier".to_owned());
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::UNCONNECTED_CONDITION,
                            format!("this condition is not linked to a state through {name}"),
                        )
                        .with_primary(triple.span, "not reachable from the state")
                        .with_secondary(production.name.span, "in this rule")
                        .with_help(format!(
                            "link {name} to the state, e.g. `(<s> ^attr {name})` with `<s>` the state"
                        )),
                    );
                    *reported = true;
                }
            }
            Condition::Conjunctive { conditions, .. } => {
                // Inside a conjunctive negation, its own positive conditions may link further
                // identifiers.
                let mut inner: SmallVec<[bool; 16]> = SmallVec::from_slice(linked);
                let mut changed = true;
                while changed {
                    changed = false;
                    for condition in conditions {
                        if let Condition::Positive(triple) = condition {
                            let id_linked =
                                triple.variable_in(Field::Id).is_some_and(|var| inner[var.index()]);
                            if !id_linked {
                                continue;
                            }
                            for field in [Field::Attr, Field::Value] {
                                for test in triple.field(field) {
                                    if let FieldTest::Variable(var) = test
                                        && !inner[var.index()]
                                    {
                                        inner[var.index()] = true;
                                        changed = true;
                                    }
                                }
                            }
                        }
                    }
                }
                for condition in conditions {
                    self.check_condition_linked(condition, &inner, reported, production);
                }
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Actions
    // -----------------------------------------------------------------------------------------

    fn action(&mut self, action: &ast::Action, into: &mut Scratch<Action>) {
        let made_before = into.len();
        let id_span = match action {
            ast::Action::Call(call) => {
                if let Some(call) = self.call(call, false) {
                    into.push(Action::Call(call));
                }
                call.span
            }
            ast::Action::Make(make) => {
                if let Some(id) = self.action_id(&make.id) {
                    for attribute in &make.attributes {
                        self.rhs_attribute(id.clone(), &make.id, attribute, into);
                    }
                }
                make.id.span()
            }
        };
        // Every action an action of the text makes names its identifier there.
        let made = into.len() - made_before;
        self.action_id_spans.extend(std::iter::repeat_n(id_span, made));
    }

    fn action_id(&mut self, id: &ast::RhsValue) -> Option<RhsValue> {
        match id {
            ast::RhsValue::Variable(variable) => {
                let var = self.rhs_variable(variable);
                self.occurrences[var.index()].rhs.push(variable.span);
                Some(RhsValue::Variable(var))
            }
            ast::RhsValue::Identifier(identifier) => {
                self.identifier(*identifier).map(RhsValue::Constant)
            }
            other => {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::ACTION_ID_NOT_VARIABLE,
                        "an action must start with a variable naming the object it changes",
                    )
                    .with_primary(other.span(), "expected a variable such as `<s>`"),
                );
                None
            }
        }
    }

    /// One `^attr value ...` of an action on `id` (written `written_id`).
    fn rhs_attribute(
        &mut self,
        id: RhsValue,
        written_id: &ast::RhsValue,
        attribute: &ast::RhsAttribute,
        into: &mut Scratch<Action>,
    ) {
        let mut id = id;
        let last = attribute.path.len().saturating_sub(1);
        for (index, step) in attribute.path.iter().enumerate() {
            let Some(attr) = self.rhs_value(step) else { return };
            if index < last {
                // `^a.b value`: an intermediate object named after the attribute.
                let hint = match step {
                    ast::RhsValue::Constant(ast::Constant {
                        value: ast::ConstantValue::Symbol(text),
                        ..
                    }) => Some(text.as_str()),
                    _ => None,
                };
                let next = self.generated_variable(hint);
                self.occurrences[next.index()].rhs.push(step.span());
                into.push(Action::Make(MakeAction {
                    id: id.clone(),
                    attr,
                    value: RhsValue::Variable(next),
                    preference: PreferenceKind::Acceptable,
                    referent: None,
                    span: attribute.span,
                }));
                id = RhsValue::Variable(next);
                continue;
            }
            let operator_attr = self.is_operator_attr(&attr);
            for item in &attribute.values {
                let Some(value) = self.rhs_value(&item.value) else { continue };
                let made_before = into.len();
                for preference in &item.preferences {
                    let (kind, referent) = match &preference.preference {
                        ast::Preference::Acceptable => (PreferenceKind::Acceptable, None),
                        ast::Preference::Reject => (PreferenceKind::Reject, None),
                        ast::Preference::Require => (PreferenceKind::Require, None),
                        ast::Preference::Prohibit => (PreferenceKind::Prohibit, None),
                        ast::Preference::Best => (PreferenceKind::Best, None),
                        ast::Preference::Worst => (PreferenceKind::Worst, None),
                        ast::Preference::UnaryIndifferent => {
                            (PreferenceKind::UnaryIndifferent, None)
                        }
                        ast::Preference::Better(referent) => {
                            (PreferenceKind::Better, self.rhs_value(referent))
                        }
                        ast::Preference::Worse(referent) => {
                            (PreferenceKind::Worse, self.rhs_value(referent))
                        }
                        ast::Preference::BinaryIndifferent(referent) => {
                            let numeric = matches!(
                                referent,
                                ast::RhsValue::Constant(ast::Constant {
                                    value: ast::ConstantValue::Integer(_)
                                        | ast::ConstantValue::Float(_),
                                    ..
                                })
                            );
                            let kind = if numeric {
                                PreferenceKind::NumericIndifferent
                            } else {
                                PreferenceKind::BinaryIndifferent
                            };
                            (kind, self.rhs_value(referent))
                        }
                    };
                    let allowed_anywhere =
                        matches!(kind, PreferenceKind::Acceptable | PreferenceKind::Reject);
                    if !allowed_anywhere && operator_attr == Some(false) {
                        self.non_operator_preference(
                            kind,
                            preference.span,
                            written_id,
                            attribute,
                            item,
                        );
                        continue;
                    }
                    if kind.is_binary() && referent.is_none() {
                        continue;
                    }
                    into.push(Action::Make(MakeAction {
                        id: id.clone(),
                        attr: attr.clone(),
                        value: value.clone(),
                        preference: kind,
                        referent,
                        span: item.span.to(preference.span),
                    }));
                }
                // No preference, or only ones ignored on this attribute: the value is
                // acceptable, as Soar makes it.
                let ignored_all = !item.preferences.is_empty() && operator_attr == Some(false);
                if (item.preferences.is_empty() || ignored_all) && into.len() == made_before {
                    into.push(Action::Make(MakeAction {
                        id: id.clone(),
                        attr: attr.clone(),
                        value,
                        preference: PreferenceKind::Acceptable,
                        referent: None,
                        span: item.span,
                    }));
                }
            }
        }
    }

    /// A preference other than `+` and `-` on an attribute other than `^operator`. Soar
    /// refuses the rule for a binary one (E1009); a unary one it ignores with a warning, and
    /// the value keeps its acceptable preference (W1020, with Soar's words).
    fn non_operator_preference(
        &mut self,
        kind: PreferenceKind,
        span: Span,
        written_id: &ast::RhsValue,
        attribute: &ast::RhsAttribute,
        item: &ast::RhsValueItem,
    ) {
        let attr_text = attribute.path.last().map(|step| step.to_string()).unwrap_or_default();
        if kind.is_binary() {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::PREFERENCE_ON_NON_OPERATOR,
                    format!(
                        "the binary preference `{}` is only allowed on `^operator`",
                        kind.symbol()
                    ),
                )
                .with_primary(span, "not allowed on this attribute")
                .with_note("Soar refuses the rule too: `Binary preference illegal for non-operator.`")
                .with_help(
                    "only `+` (acceptable) and `-` (reject) apply to attributes other than ^operator",
                ),
            );
            return;
        }
        let id_text = written_id.to_string();
        self.diagnostics.push(
            Diagnostic::warning(
                codes::NON_OPERATOR_PREFERENCE_IGNORED,
                format!(
                    "the only allowable non-operator preference is REJECT -: `{}` on \
                     `^{attr_text}` is ignored",
                    kind.symbol()
                ),
            )
            .with_primary(span, "ignored; the value is acceptable")
            .with_note(format!(
                "Soar prints: WARNING: The only allowable non-operator preference is REJECT - . \
                 Ignoring specified preferences. id = {id_text} attr = {attr_text} value = {}",
                item.value
            ))
            .with_help(
                "only `+` (acceptable) and `-` (reject) apply to attributes other than ^operator",
            ),
        );
    }

    /// `Some(true)` for the constant `operator`, `Some(false)` for another constant, `None`
    /// when the attribute is computed or a variable.
    fn is_operator_attr(&self, attr: &RhsValue) -> Option<bool> {
        match attr {
            RhsValue::Constant(symbol) => {
                Some(self.context.constants.str_of(*symbol) == Some("operator"))
            }
            _ => None,
        }
    }

    fn rhs_value(&mut self, value: &ast::RhsValue) -> Option<RhsValue> {
        match value {
            ast::RhsValue::Variable(variable) => {
                let var = self.rhs_variable(variable);
                self.occurrences[var.index()].rhs.push(variable.span);
                Some(RhsValue::Variable(var))
            }
            ast::RhsValue::Constant(constant) => Some(RhsValue::Constant(self.constant(constant))),
            ast::RhsValue::Identifier(identifier) => {
                self.identifier(*identifier).map(RhsValue::Constant)
            }
            ast::RhsValue::Call(call) => {
                self.call(call, true).map(|call| RhsValue::Call(Box::new(call)))
            }
        }
    }

    fn call(&mut self, call: &ast::FunctionCall, as_value: bool) -> Option<FunctionCall> {
        let args: Vec<Option<RhsValue>> = call.args.iter().map(|arg| self.rhs_value(arg)).collect();
        let name = call.name.text.as_str();
        let Some(function) = self.context.functions.lookup(name) else {
            let mut diagnostic = Diagnostic::error(
                codes::UNKNOWN_FUNCTION,
                format!("no RHS function is named `{name}`"),
            )
            .with_primary(call.name.span, "unknown function");
            if let Some(close) = closest_name(name, &self.context.functions.names()) {
                diagnostic = diagnostic.with_help(format!("did you mean `{close}`?"));
            }
            self.diagnostics.push(diagnostic);
            return None;
        };
        let signature = self.context.functions.signature(function);
        if !signature.arity.accepts(args.len()) {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!(
                        "`{name}` takes {}, but {} {} given",
                        signature.arity.describe(),
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .with_primary(call.span, "in this call"),
            );
            return None;
        }
        if as_value && !signature.usage.as_value {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::FUNCTION_NOT_A_VALUE,
                    format!("`{name}` returns no value and can only be an action of its own"),
                )
                .with_primary(call.span, "used as a value here")
                .with_help(format!("write `({name} ...)` as a separate action")),
            );
            return None;
        }
        if !as_value && !signature.usage.as_action {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::FUNCTION_NOT_AN_ACTION,
                    format!("`{name}` only computes a value and cannot be an action of its own"),
                )
                .with_primary(call.span, "used as an action here")
                .with_help(format!("use `({name} ...)` as a value, e.g. inside `(write ...)`")),
            );
            return None;
        }
        let args: Option<Vec<RhsValue>> = args.into_iter().collect();
        Some(FunctionCall { function, name: name.into(), args: args?, span: call.span })
    }

    fn finish_variable_roles(&mut self) {
        for (index, occurrences) in self.occurrences.iter().enumerate() {
            let role = if occurrences.bound_outside {
                VariableRole::Bound
            } else if occurrences.in_negation
                || !occurrences.bound_in_scopes.is_empty()
                || !occurrences.relations.is_empty()
            {
                VariableRole::NegationLocal
            } else {
                VariableRole::NewIdentifier
            };
            self.variables[index].role = role;
        }
    }

    /// New identifiers must be reachable from the left-hand side through the actions, or the
    /// objects they make hang from nothing (E1011, at the action's identifier).
    fn check_rhs(&mut self, actions: &[Action]) {
        let mut reachable: SmallVec<[bool; 16]> =
            self.variables.iter().map(|info| info.role == VariableRole::Bound).collect();
        spread_reachable(actions, &mut reachable);
        for (action, &id_span) in actions.iter().zip(&self.action_id_spans) {
            if let Action::Make(make) = action
                && let RhsValue::Variable(var) = make.id
                && !reachable[var.index()]
                && self.variables[var.index()].role == VariableRole::NewIdentifier
            {
                let name = &self.variables[var.index()].name;
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::UNCONNECTED_ACTION,
                        format!("<{name}> is not bound on the left and not linked by any action"),
                    )
                    .with_primary(id_span, "this action's object hangs from nothing")
                    .with_help(format!(
                        "bind <{name}> in a condition, or link it with an action such as `(<s> ^attr <{name}>)`"
                    )),
                );
                // One report per object: what it links is reported with it.
                reachable[var.index()] = true;
                spread_reachable(actions, &mut reachable);
            }
        }
    }
}

/// Marks every variable an action on a reachable identifier links, until nothing changes.
fn spread_reachable(actions: &[Action], reachable: &mut [bool]) {
    let mut changed = true;
    while changed {
        changed = false;
        for action in actions {
            if let Action::Make(make) = action
                && rhs_reachable(&make.id, reachable)
            {
                for value in [&make.attr, &make.value].into_iter().chain(make.referent.iter()) {
                    if let RhsValue::Variable(var) = value
                        && !reachable[var.index()]
                    {
                        reachable[var.index()] = true;
                        changed = true;
                    }
                }
            }
        }
    }
}

fn rhs_reachable(value: &RhsValue, reachable: &[bool]) -> bool {
    match value {
        RhsValue::Variable(var) => reachable[var.index()],
        RhsValue::Constant(symbol) => symbol.is_identifier(),
        RhsValue::Call(_) => false,
    }
}

/// Whether a condition tests a state or an impasse outside every negation: a positive
/// block written with `state` or `impasse`, or such a block in a group `{ ... }`.
fn tests_state(condition: &ast::Condition) -> bool {
    match condition {
        ast::Condition::Positive(block) => block.goal_kind.is_some(),
        ast::Condition::Group { negated: false, conditions, .. } => {
            conditions.iter().any(tests_state)
        }
        _ => false,
    }
}

/// A negated group of expanded conditions: a negative condition when there is one positive
/// triple, a conjunctive negation otherwise.
fn negation_of(mut conditions: Scratch<Condition>, span: Span) -> Condition {
    if conditions.len() == 1
        && let Condition::Positive(_) = conditions[0]
    {
        let Some(Condition::Positive(triple)) = conditions.pop() else { unreachable!() };
        return Condition::Negative(triple);
    }
    Condition::Conjunctive { conditions: exact(conditions), span }
}

/// The text of a constant attribute test, for naming generated variables.
fn constant_text(test: &ast::Test) -> Option<&str> {
    match test {
        ast::Test::Constant(ast::Constant { value: ast::ConstantValue::Symbol(text), .. }) => {
            Some(text)
        }
        _ => None,
    }
}

/// The registered name closest to `name`, if one is close enough to be a likely typo.
fn closest_name<'n>(name: &str, names: &[&'n str]) -> Option<&'n str> {
    let mut best: Option<(usize, &str)> = None;
    for candidate in names {
        let distance = edit_distance(name, candidate);
        if distance <= 2.max(name.len() / 3) && best.is_none_or(|(d, _)| distance < d) {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, candidate)| candidate)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        previous = current;
    }
    previous[b.len()]
}

//! The older forms Soar 9.6.3 loads (conformance case 18), lowered: each rule loads, with
//! what Soar makes of it, and the errors next to each form stay errors with their codes.

use tern_compiler::ir::{
    Action, Condition, FieldTest, PreferenceKind, RhsValue, Rule, VarId, VariableRole,
};
use tern_compiler::{
    Arity, ConstantTable, FunctionSignatures, FunctionUse, LowerContext, Lowered, codes,
    lower_production,
};
use tern_grammar::Severity;
use tern_grammar::ast::Production;

fn production(text: &str) -> Production {
    let (production, diagnostics) = tern_grammar::parse_production(text);
    assert!(diagnostics.is_empty(), "{text}: {diagnostics:?}");
    production.expect("a production")
}

/// Lowers a rule's text with `write` and `crlf` known.
fn lower(text: &str) -> Lowered {
    let mut constants = ConstantTable::new();
    let mut functions = FunctionSignatures::new();
    functions.register("write", Arity::at_least(0), FunctionUse::ACTION);
    functions.register("crlf", Arity::exactly(0), FunctionUse::VALUE);
    let mut context =
        LowerContext { constants: &mut constants, functions: &functions, identifiers: None };
    lower_production(&production(text), &mut context)
}

fn codes_of(lowered: &Lowered) -> Vec<&'static str> {
    lowered.diagnostics.iter().map(|diagnostic| diagnostic.code).collect()
}

fn loaded(lowered: Lowered) -> Rule {
    let has_error = lowered.diagnostics.iter().any(|diagnostic| diagnostic.is_error());
    assert!(!has_error, "{:?}", lowered.diagnostics);
    lowered.rule.expect("the rule loads")
}

/// The preference of every make action, in order.
fn preferences(rule: &Rule) -> Vec<PreferenceKind> {
    rule.actions
        .iter()
        .filter_map(|action| match action {
            Action::Make(make) => Some(make.preference),
            Action::Call(_) => None,
        })
        .collect()
}

fn named(rule: &Rule, name: &str) -> Vec<(VarId, VariableRole)> {
    (0..rule.variables.len())
        .map(|index| VarId(u32::try_from(index).unwrap()))
        .filter(|var| rule.variable(*var).name == name)
        .map(|var| (var, rule.variable(var).role))
        .collect()
}

#[test]
fn preference_lists_with_commas_make_every_preference() {
    let rule = loaded(lower(
        "sp {propose*first-and-second (state <s> ^superstate nil -^stage) --> \
         (<s> ^operator <o1> + =, > ^operator <o2> +, =) (<o1> ^name first) (<o2> ^name second)}",
    ));
    use PreferenceKind::*;
    assert_eq!(
        preferences(&rule),
        [Acceptable, UnaryIndifferent, Best, Acceptable, UnaryIndifferent, Acceptable, Acceptable]
    );
    // `<o>, =` keeps the acceptable the comma ended.
    let rule = loaded(lower("sp {after (state <s>) --> (<s> ^operator <o>, =) (<o> ^name x)}"));
    assert_eq!(preferences(&rule), [Acceptable, UnaryIndifferent, Acceptable]);
}

#[test]
fn unary_preferences_on_other_attributes_are_ignored_with_soars_warning() {
    let lowered = lower(
        "sp {elaborate*problem-space (state <s> ^superstate nil) --> \
         (<s> ^problem-space <p> + <, ^desired <d> + <) (<p> ^name top-ps)}",
    );
    assert_eq!(
        codes_of(&lowered),
        [codes::NON_OPERATOR_PREFERENCE_IGNORED, codes::NON_OPERATOR_PREFERENCE_IGNORED]
    );
    let warning = &lowered.diagnostics[0];
    assert_eq!(warning.severity, Severity::Warning);
    assert!(warning.message.contains("the only allowable non-operator preference is REJECT -"));
    assert!(
        warning.notes[0].contains(
            "WARNING: The only allowable non-operator preference is REJECT - . Ignoring \
             specified preferences. id = <s> attr = problem-space value = <p>"
        ),
        "{:?}",
        warning.notes
    );
    assert!(lowered.diagnostics[1].notes[0].contains("attr = desired value = <d>"));
    let rule = loaded(lowered);
    // Only the acceptable preferences are made.
    assert_eq!(preferences(&rule), [PreferenceKind::Acceptable; 3]);
}

#[test]
fn an_ignored_preference_alone_leaves_the_acceptable_and_a_reject_stays_a_reject() {
    use PreferenceKind::*;
    let lowered = lower("sp {worst (state <s>) --> (<s> ^color red <)}");
    assert_eq!(codes_of(&lowered), [codes::NON_OPERATOR_PREFERENCE_IGNORED]);
    assert_eq!(preferences(&loaded(lowered)), [Acceptable]);
    // One warning for each preference ignored.
    let lowered = lower("sp {several (state <s>) --> (<s> ^color red ! ~ >)}");
    assert_eq!(codes_of(&lowered), [codes::NON_OPERATOR_PREFERENCE_IGNORED; 3]);
    assert_eq!(preferences(&loaded(lowered)), [Acceptable]);
    // A reject with an ignored preference is the reject alone, as Soar makes it.
    let lowered = lower("sp {reject (state <s> ^color red) --> (<s> ^color red - <)}");
    assert_eq!(preferences(&loaded(lowered)), [Reject]);
}

#[test]
fn a_binary_preference_on_another_attribute_is_still_an_error() {
    let lowered = lower("sp {better (state <s> ^other <x>) --> (<s> ^color red > <x>)}");
    assert_eq!(codes_of(&lowered), [codes::PREFERENCE_ON_NON_OPERATOR]);
    assert!(lowered.rule.is_none());
    assert_eq!(lowered.diagnostics[0].severity, Severity::Error);
    let lowered = lower("sp {indifferent (state <s>) --> (<s> ^color red = 0.5)}");
    assert_eq!(codes_of(&lowered), [codes::PREFERENCE_ON_NON_OPERATOR]);
    // On ^operator every preference is allowed.
    let lowered =
        lower("sp {operator (state <s> ^other <x>) --> (<s> ^operator <o> > <x>, <) (<o> ^a b)}");
    assert!(lowered.diagnostics.is_empty(), "{:?}", lowered.diagnostics);
}

#[test]
fn a_state_test_need_not_be_the_first_condition() {
    let rule = loaded(lower(
        "sp {elaborate*late-state-test (<s> ^stage one) (state <s> ^superstate nil) \
         --> (<s> ^late ok)}",
    ));
    let goal_tests: Vec<bool> = rule
        .conditions
        .iter()
        .map(|condition| match condition {
            Condition::Positive(triple) => triple.id.contains(&FieldTest::Goal),
            _ => false,
        })
        .collect();
    assert_eq!(goal_tests, [false, true]);
    // Inside a group it counts too.
    loaded(lower("sp {group (<s> ^stage one) { (state <s> ^superstate nil) } --> (<s> ^x y)}"));
}

#[test]
fn a_rule_with_no_state_test_is_still_an_error() {
    let lowered = lower("sp {no-state (<s> ^stage one) (<s> ^superstate nil) --> (<s> ^x y)}");
    assert_eq!(codes_of(&lowered), [codes::NO_STATE_TEST]);
    assert_eq!(lowered.diagnostics[0].message, "no condition tests a state");
    // A state test inside a negation does not count.
    let lowered =
        lower("sp {negated (<s> ^stage one) -(state <s> ^superstate nil) --> (<s> ^x y)}");
    assert_eq!(codes_of(&lowered), [codes::NO_STATE_TEST]);
    // A condition that does not hang from the state is still unconnected.
    let lowered =
        lower("sp {unlinked (<x> ^stage one) (state <s> ^superstate nil) --> (<s> ^x y)}");
    assert_eq!(codes_of(&lowered), [codes::UNCONNECTED_CONDITION]);
}

#[test]
fn a_variable_bound_only_in_a_negation_is_a_new_identifier_on_the_right() {
    let lowered = lower(
        "sp {apply*make (state <s> ^operator.name make) -(<s> ^thing <t>) --> \
         (<s> ^thing <t> ^made yes) (<t> ^kind new)}",
    );
    assert_eq!(codes_of(&lowered), [codes::RHS_VARIABLE_IN_NEGATION]);
    let warning = &lowered.diagnostics[0];
    assert_eq!(warning.severity, Severity::Warning);
    assert_eq!(warning.labels.len(), 2, "the use on the right and the negation's binding");
    let rule = loaded(lowered);
    // Two variables named <t>: the negation's, and the right-hand side's own.
    let ts = named(&rule, "t");
    assert_eq!(
        ts.iter().map(|(_, role)| *role).collect::<Vec<_>>(),
        [VariableRole::NegationLocal, VariableRole::NewIdentifier]
    );
    let new_identifier = ts[1].0;
    let uses: Vec<bool> = rule
        .actions
        .iter()
        .filter_map(|action| match action {
            Action::Make(make) => Some(
                [&make.id, &make.value]
                    .into_iter()
                    .any(|value| *value == RhsValue::Variable(new_identifier)),
            ),
            Action::Call(_) => None,
        })
        .collect();
    assert_eq!(uses, [true, false, true], "every action on the right uses its own <t>");
    // As a function's argument too, with one warning for the variable.
    let lowered = lower("sp {write (state <s>) -(<s> ^a <t>) --> (write <t> (crlf) <t>)}");
    assert_eq!(codes_of(&lowered), [codes::RHS_VARIABLE_IN_NEGATION]);
    loaded(lowered);
}

#[test]
fn a_new_identifier_from_a_negation_still_needs_a_link() {
    let text = "sp {orphan (state <s>) -(<s> ^thing <t>) --> (<t> ^kind new)}";
    let lowered = lower(text);
    assert_eq!(codes_of(&lowered), [codes::RHS_VARIABLE_IN_NEGATION, codes::UNCONNECTED_ACTION]);
    assert!(lowered.rule.is_none());
    // The caret is on the action's identifier, not on a value.
    let span = lowered.diagnostics[1].primary_span().expect("a primary label");
    let at = text.rfind("(<t>").unwrap() + 1;
    assert_eq!((span.start, span.end), (at, at + 3));
}

#[test]
fn an_unconnected_actions_caret_is_on_its_identifier() {
    let text = "sp {orphan (state <s> ^name count) --> (<new> ^color red ^size 3)}";
    let lowered = lower(text);
    assert_eq!(codes_of(&lowered), [codes::UNCONNECTED_ACTION]);
    let span = lowered.diagnostics[0].primary_span().expect("a primary label");
    assert_eq!(&text[span.start..span.end], "<new>");
    // An object that hangs from an unconnected one is reported with it, once.
    let text = "sp {orphans (state <s>) --> (<a> ^b.c <d>) (<d> ^e f)}";
    let lowered = lower(text);
    assert_eq!(codes_of(&lowered), [codes::UNCONNECTED_ACTION]);
    let span = lowered.diagnostics[0].primary_span().expect("a primary label");
    assert_eq!(&text[span.start..span.end], "<a>");
}

#[test]
fn a_structured_value_that_names_its_identifier_binds_it() {
    let rule = loaded(lower(
        "sp {propose*check (state <s> ^chain (<c1> ^to (<c2> ^to <c3>)) ^thing.kind new) \
         (<c3> ^name three) (<s> ^problem-space.name top-ps) --> \
         (<s> ^operator <o> +) (<o> ^name check ^first <c1> ^last <c3>)}",
    ));
    let var = |name: &str| {
        let found = named(&rule, name);
        assert_eq!(found.len(), 1, "one <{name}>");
        assert_eq!(found[0].1, VariableRole::Bound);
        found[0].0
    };
    let (s, c1, c2, c3) = (var("s"), var("c1"), var("c2"), var("c3"));
    let links: Vec<(VarId, VarId)> = rule
        .conditions
        .iter()
        .filter_map(|condition| match condition {
            Condition::Positive(triple) => Some((triple.variable_in_id()?, triple.value_var()?)),
            _ => None,
        })
        .collect();
    for link in [(s, c1), (c1, c2), (c2, c3)] {
        assert!(links.contains(&link), "{link:?} in {links:?}");
    }
}

#[test]
fn structured_values_nest_to_any_depth_and_their_objects_must_be_linked() {
    let mut value = String::from("<end>");
    for level in (0..40).rev() {
        value = format!("(<n{level}> ^next {value})");
    }
    let text = format!("sp {{deep (state <s> ^next {value}) --> (<s> ^found <end> ^first <n0>)}}");
    let rule = loaded(lower(&text));
    assert_eq!(rule.conditions.len(), 41);
    // A variable named inside a structured value is the rule's: testing it elsewhere joins.
    loaded(lower("sp {shared (state <s> ^a (<x> ^b c) ^d <x>) --> (<s> ^e <x>)}"));
    // A structured value inside a negation keeps its variables local to the negation.
    let lowered = lower("sp {negated (state <s>) -(<s> ^a (<x> ^b c)) --> (<s> ^e <x>)}");
    assert_eq!(codes_of(&lowered), [codes::RHS_VARIABLE_IN_NEGATION]);
}

/// Small helpers over the IR for the checks above.
trait TripleVars {
    fn variable_in_id(&self) -> Option<VarId>;
    fn value_var(&self) -> Option<VarId>;
}

impl TripleVars for tern_compiler::ir::Triple {
    fn variable_in_id(&self) -> Option<VarId> {
        self.variable_in(tern_compiler::ir::Field::Id)
    }

    fn value_var(&self) -> Option<VarId> {
        self.variable_in(tern_compiler::ir::Field::Value)
    }
}

//! The older forms Soar 9.6.3 loads (conformance case 18): preference lists with commas,
//! preferences on attributes other than `^operator` (left to the compiler), a state test after
//! the first condition, and structured values that name their identifier. Each form parses
//! with no diagnostic and prints back to itself; the errors next to each form stay errors, with
//! their codes.

use tern_grammar::ast::*;
use tern_grammar::{codes, parse_production, print_production};

/// Parses one production that must have no diagnostics at all.
fn clean(text: &str) -> Production {
    let (production, diagnostics) = parse_production(text);
    assert!(diagnostics.is_empty(), "{text}: {diagnostics:?}");
    production.expect("a production")
}

/// The codes of the diagnostics of one production's text.
fn codes_of(text: &str) -> Vec<&'static str> {
    parse_production(text).1.iter().map(|diagnostic| diagnostic.code).collect()
}

/// Prints a production, parses the print, and checks the tree is the same (up to spans).
fn assert_round_trip(production: &Production) {
    let printed = print_production(production);
    let reparsed = clean(&printed);
    assert_eq!(production.without_spans(), reparsed.without_spans(), "{printed}");
}

/// The preferences of each value of each attribute of the first action, as written.
fn preferences(production: &Production) -> Vec<Vec<Vec<Preference>>> {
    let Action::Make(make) = &production.actions[0] else { panic!("a make action") };
    make.attributes
        .iter()
        .map(|attribute| {
            attribute
                .values
                .iter()
                .map(|item| item.preferences.iter().map(|p| p.preference.clone()).collect())
                .collect()
        })
        .collect()
}

#[test]
fn a_preference_list_goes_on_after_a_comma() {
    let production = clean(
        "sp {lists (state <s> ^superstate nil -^stage) --> \
         (<s> ^operator <o1> + =, > ^operator <o2> +, =)}",
    );
    use Preference::*;
    assert_eq!(
        preferences(&production),
        [vec![vec![Acceptable, UnaryIndifferent, Best]], vec![vec![Acceptable, UnaryIndifferent]]]
    );
    assert_round_trip(&production);
}

#[test]
fn a_comma_after_a_value_keeps_its_acceptable_when_preferences_follow() {
    use Preference::*;
    let production = clean("sp {after-value (state <s>) --> (<s> ^operator <o>, =)}");
    assert_eq!(preferences(&production), [vec![vec![Acceptable, UnaryIndifferent]]]);
    assert_round_trip(&production);
    // `, +` is the acceptable once, not twice.
    let production = clean("sp {after-value (state <s>) --> (<s> ^operator <o>, +)}");
    assert_eq!(preferences(&production), [vec![vec![Acceptable]]]);
    // A value after the comma is the next value, with no preference of its own.
    let production = clean("sp {values (state <s>) --> (<s> ^a <x>, <y>)}");
    assert_eq!(preferences(&production), [vec![vec![], vec![]]]);
}

#[test]
fn a_sign_before_a_comma_is_still_unary_and_a_value_after_it_starts_the_next_value() {
    use Preference::*;
    let production = clean("sp {unary (state <s>) --> (<s> ^operator <o1> >, <o2> <, <o3> =)}");
    assert_eq!(preferences(&production), [vec![vec![Best], vec![Worst], vec![UnaryIndifferent]]]);
    // A binary preference may follow a comma; a value after its referent's comma is the next
    // value.
    let production = clean("sp {binary (state <s>) --> (<s> ^operator <o1> +, > <o2>, <o3>)}");
    let Action::Make(make) = &production.actions[0] else { panic!("a make action") };
    let values = &make.attributes[0].values;
    assert_eq!(values.len(), 2);
    assert_eq!(values[0].preferences.len(), 2);
    assert!(matches!(values[0].preferences[0].preference, Acceptable));
    assert!(
        matches!(&values[0].preferences[1].preference, Better(RhsValue::Variable(v)) if v.name == "o2")
    );
    assert!(values[1].preferences.is_empty());
    assert_round_trip(&production);
}

#[test]
fn preferences_on_other_attributes_parse_and_are_the_compilers_business() {
    use Preference::*;
    let production = clean(
        "sp {elaborate*problem-space (state <s> ^superstate nil) --> \
         (<s> ^problem-space <p> + <, ^desired <d> + <) (<p> ^name top-ps)}",
    );
    assert_eq!(
        preferences(&production),
        [vec![vec![Acceptable, Worst]], vec![vec![Acceptable, Worst]]]
    );
    assert_round_trip(&production);
}

#[test]
fn the_errors_beside_preference_lists_keep_their_codes() {
    // Two commas in a row: the second is out of place, and the preference after it has no
    // value before it.
    assert_eq!(
        codes_of("sp {two-commas (state <s>) --> (<s> ^operator <o> +,, =)}"),
        [codes::PREFERENCE_WITHOUT_VALUE, codes::PREFERENCE_WITHOUT_VALUE]
    );
    // A preference before any value.
    assert_eq!(
        codes_of("sp {no-value (state <s>) --> (<s> ^operator + <o>)}"),
        [codes::PREFERENCE_WITHOUT_VALUE]
    );
    // `&` is not a preference of Soar 9.6, in a list or not.
    assert_eq!(
        codes_of("sp {ampersand (state <s>) --> (<s> ^operator <o> +, &)}"),
        [codes::AMPERSAND_PREFERENCE]
    );
}

#[test]
fn a_state_test_may_come_after_the_first_condition() {
    let production = clean(
        "sp {elaborate*late-state-test (<s> ^stage one) (state <s> ^superstate nil) \
         --> (<s> ^late ok)}",
    );
    let goal_kinds: Vec<Option<GoalKind>> = production
        .conditions
        .iter()
        .map(|condition| match condition {
            Condition::Positive(block) => block.goal_kind,
            _ => None,
        })
        .collect();
    assert_eq!(goal_kinds, [None, Some(GoalKind::State)]);
    assert_round_trip(&production);
}

/// The identifier test a structured value names, and its attributes.
fn structured(value: &ValueTest) -> (Option<&Test>, &[AttributeTest]) {
    match &value.value {
        Value::Structured { id, attributes, .. } => (id.as_ref(), attributes),
        Value::Test(test) => panic!("expected a structured value, found {test}"),
    }
}

fn variable_name(test: Option<&Test>) -> Option<&str> {
    match test {
        Some(Test::Variable(variable)) => Some(&variable.name),
        _ => None,
    }
}

#[test]
fn a_structured_value_may_name_its_identifier_at_any_depth() {
    let production = clean(
        "sp {propose*check (state <s> ^chain (<c1> ^to (<c2> ^to <c3>)) ^thing.kind new) \
         (<c3> ^name three) --> (<s> ^operator <o> +) (<o> ^first <c1> ^last <c3>)}",
    );
    let Condition::Positive(block) = &production.conditions[0] else { panic!() };
    let (id, attributes) = structured(&block.attributes[0].values[0]);
    assert_eq!(variable_name(id), Some("c1"));
    let (inner_id, inner) = structured(&attributes[0].values[0]);
    assert_eq!(variable_name(inner_id), Some("c2"));
    assert!(matches!(&inner[0].values[0].value, Value::Test(Test::Variable(v)) if v.name == "c3"));
    assert_round_trip(&production);
    assert!(print_production(&production).contains("^chain (<c1> ^to (<c2> ^to <c3>))"));
}

#[test]
fn structured_values_with_and_without_identifiers_mix_and_nest_deep() {
    // Thirty levels, every other one naming its identifier.
    let mut value = String::from("<end>");
    for level in (0..30).rev() {
        value = if level % 2 == 0 {
            format!("(<n{level}> ^next {value})")
        } else {
            format!("(^next {value})")
        };
    }
    let text = format!("sp {{deep (state <s> ^next {value}) --> (<s> ^found <end>)}}");
    let production = clean(&text);
    assert_round_trip(&production);
    let (id, _) = {
        let Condition::Positive(block) = &production.conditions[0] else { panic!() };
        let (id, attributes) = structured(&block.attributes[0].values[0]);
        (variable_name(id).map(str::to_owned), attributes.len())
    };
    assert_eq!(id.as_deref(), Some("n0"));
    // An identifier test other than a variable is kept as written: a conjunction.
    let production = clean("sp {conj (state <s> ^a ({ <x> <> <s> } ^b c)) --> (<s> ^x <x>)}");
    assert_round_trip(&production);
    // `^a (<x>)` names the object and tests nothing else of it.
    let production = clean("sp {bare (state <s> ^a (<x>)) --> (<s> ^x <x>)}");
    assert_round_trip(&production);
}

#[test]
fn the_errors_beside_structured_values_keep_their_codes() {
    // `state` or `impasse` inside a structured value.
    assert_eq!(
        codes_of("sp {goal (state <s> ^a (state <x> ^b c)) --> (<s> ^x <x>)}"),
        [codes::STRUCTURED_VALUE_WITH_GOAL_TEST]
    );
    assert_eq!(
        codes_of("sp {goal (state <s> ^a (impasse ^b c)) --> (<s> ^x y)}"),
        [codes::STRUCTURED_VALUE_WITH_GOAL_TEST]
    );
    // A constant as the object's identifier test never matches.
    assert_eq!(
        codes_of("sp {constant (state <s> ^a (red ^b c)) --> (<s> ^x y)}"),
        [codes::CONSTANT_IDENTIFIER_TEST]
    );
    // Nesting past the limit is refused before the parser runs.
    let mut value = String::from("<end>");
    for level in 0..120 {
        value = format!("(<n{level}> ^next {value})");
    }
    let text = format!("sp {{too-deep (state <s> ^next {value}) --> (<s> ^found <end>)}}");
    assert!(codes_of(&text).contains(&codes::NESTING_TOO_DEEP));
}

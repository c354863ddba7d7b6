//! The decisions the grammar's actions hand over: grouping RHS values with their
//! preferences, reading flags, and the diagnostics for shapes the grammar accepts only to
//! explain why they are wrong.
//!
//! Keeping these out of `production.lalrpop` keeps the grammar small (lalrpop is slow on big
//! grammars) and keeps the decisions in plain, testable Rust.

use compact_str::CompactString;

use crate::ast::*;
use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::lexer::Token;
use crate::span::Span;

/// The lexer reports its problems as diagnostics, so the parser never sees a lexer error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoLexerError {}

/// A production body as the grammar reads it; the caller adds the span of the whole `sp`.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: Name,
    pub doc: Option<DocString>,
    pub flags: Vec<FlagItem>,
    pub conditions: Vec<Condition>,
    pub actions: Vec<Action>,
}

/// A word between the name and the first condition: the doc string or a flag.
#[derive(Debug, Clone, PartialEq)]
pub enum PreambleWord {
    Doc(DocString),
    Flag(CompactString, Span),
}

/// A value, a preference sign or a comma after `^attr` in an action.
#[derive(Debug, Clone, PartialEq)]
pub enum RhsElement {
    Value(RhsValue),
    Sign(Token, Span),
}

/// The flags Tern reads, by their source text.
const FLAGS: &[(&str, Flag)] = &[
    (":o-support", Flag::OSupport),
    (":i-support", Flag::ISupport),
    (":chunk", Flag::Chunk),
    (":default", Flag::Default),
    (":template", Flag::Template),
    (":interrupt", Flag::Interrupt),
];

pub fn body(
    diagnostics: &mut Vec<Diagnostic>,
    name: Name,
    preamble: Vec<PreambleWord>,
    conditions: Vec<Condition>,
    actions: Vec<Action>,
) -> Body {
    let mut doc: Option<DocString> = None;
    let mut flags = Vec::new();
    for (index, word) in preamble.into_iter().enumerate() {
        match word {
            PreambleWord::Doc(text) => {
                if let Some(first) = &doc {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::MISPLACED_DOC_STRING,
                            "a production has at most one documentation string",
                        )
                        .with_primary(text.span, "second documentation string")
                        .with_secondary(first.span, "the first one is here"),
                    );
                } else if index > 0 {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::MISPLACED_DOC_STRING,
                            "the documentation string must come right after the name",
                        )
                        .with_primary(text.span, "after a flag")
                        .with_help("move it before the flags"),
                    );
                    doc = Some(text);
                } else {
                    doc = Some(text);
                }
            }
            PreambleWord::Flag(text, span) => {
                if let Some((_, flag)) = FLAGS.iter().find(|(spelling, _)| *spelling == text) {
                    flags.push(FlagItem { flag: *flag, span });
                } else if text == ":explain" {
                    diagnostics.push(
                        Diagnostic::warning(codes::IGNORED_FLAG, "the flag `:explain` is ignored")
                            .with_primary(span, "accepted for Soar compatibility")
                            .with_note("Tern has no per-rule switch for explaining chunks"),
                    );
                } else {
                    let mut diagnostic = Diagnostic::error(
                        codes::UNKNOWN_FLAG,
                        format!("`{text}` is not a production flag"),
                    )
                    .with_primary(span, "unknown flag");
                    diagnostic = if text == ":justification" {
                        diagnostic.with_note(
                            "justifications are printed with `:justification` but cannot be loaded",
                        )
                    } else if text.starts_with(':') {
                        diagnostic.with_help(
                            "the flags are :o-support, :i-support, :chunk, :default, :template and :interrupt",
                        )
                    } else {
                        diagnostic.with_help(
                            "conditions start with `(`, `-` or `{`; flags start with `:`",
                        )
                    };
                    diagnostics.push(diagnostic);
                }
            }
        }
    }
    Body { name, doc, flags, conditions, actions }
}

pub fn bad_name(
    diagnostics: &mut Vec<Diagnostic>,
    text: impl Into<CompactString>,
    what: &str,
    span: Span,
) -> Name {
    let text = text.into();
    diagnostics.push(
        Diagnostic::error(codes::BAD_NAME, format!("the production name `{text}` {what}"))
            .with_primary(span, "a production name must be a symbol")
            .with_help(format!("choose another name, or write it between bars: `|{text}|`")),
    );
    Name { text, span }
}

pub fn symbol(text: &str, span: Span) -> Constant {
    Constant { value: ConstantValue::Symbol(text.into()), span }
}

/// The head of a condition block: goal kind, identifier test, and where an omitted
/// identifier test would be.
pub type BlockHead = (Option<GoalKind>, Option<Test>, usize);

pub fn condition_block(
    diagnostics: &mut Vec<Diagnostic>,
    head: BlockHead,
    attributes: Vec<AttributeTest>,
    span: Span,
) -> ConditionBlock {
    let (goal_kind, id, omitted_at) = head;
    let id = match id {
        Some(test) => {
            check_identifier_test(diagnostics, &test);
            test
        }
        // The compiler sees a fresh variable, as Soar makes one; `parser` names it once the
        // whole production is known, so that it cannot clash with the rule's own variables.
        None => Test::Variable(Variable {
            name: CompactString::default(),
            span: Span::new(omitted_at, omitted_at),
        }),
    };
    ConditionBlock { goal_kind, id, attributes, span }
}

/// A condition's identifier test, or a structured value's, may not be a constant: it would
/// never match an identifier (E0210).
fn check_identifier_test(diagnostics: &mut Vec<Diagnostic>, test: &Test) {
    if let Test::Constant(constant) = test {
        diagnostics.push(
            Diagnostic::error(
                codes::CONSTANT_IDENTIFIER_TEST,
                "a condition's identifier test cannot be a constant",
            )
            .with_primary(constant.span, "a constant never matches an identifier")
            .with_help("test a variable such as `<s>` here; a function call belongs after `-->`"),
        );
    }
}

/// A structured value, `(^b c)` or, naming the object's identifier as Soar allows,
/// `(<x> ^b c)`. Its object is linked through the attribute, so it cannot be tested as a
/// state or an impasse (E0215).
pub fn structured_value(
    diagnostics: &mut Vec<Diagnostic>,
    head: BlockHead,
    attributes: Vec<AttributeTest>,
    span: Span,
) -> Value {
    let (goal_kind, id, _) = head;
    if let Some(kind) = goal_kind {
        let word = match kind {
            GoalKind::State => "state",
            GoalKind::Impasse => "impasse",
        };
        diagnostics.push(
            Diagnostic::error(
                codes::STRUCTURED_VALUE_WITH_GOAL_TEST,
                format!("a structured value cannot test `{word}`"),
            )
            .with_primary(span, format!("Tern reads `(<id> ^attr value ...)` here, without `{word}`"))
            .with_help(format!(
                "write the value as a variable, as in `^a <x>`, and test `({word} <x> ...)` in a condition of its own"
            )),
        );
    }
    if let Some(test) = &id {
        check_identifier_test(diagnostics, test);
    }
    Value::Structured { id, attributes, span }
}

pub fn nested_conjunction(diagnostics: &mut Vec<Diagnostic>, tests: Vec<Test>, span: Span) -> Test {
    diagnostics.push(
        Diagnostic::error(codes::NESTED_CONJUNCTION, "conjunctive tests cannot be nested")
            .with_primary(span, "a `{ ... }` inside a `{ ... }`")
            .with_help("put the inner tests directly in the outer braces"),
    );
    Test::Conjunction { tests, span }
}

pub fn variable_in_disjunction(
    diagnostics: &mut Vec<Diagnostic>,
    name: CompactString,
    span: Span,
) -> Option<Constant> {
    diagnostics.push(
        Diagnostic::error(
            codes::NON_CONSTANT_IN_DISJUNCTION,
            format!("the variable `<{name}>` cannot be part of a disjunction"),
        )
        .with_primary(span, "`<< ... >>` holds only constants")
        .with_help("to test several things at once use a conjunctive test `{ ... }`"),
    );
    None
}

pub fn broken_condition(span: Span) -> Condition {
    Condition::Group { negated: false, conditions: Vec::new(), span }
}

pub fn broken_action(span: Span) -> Action {
    Action::Call(FunctionCall {
        name: Name { text: CompactString::default(), span },
        args: Vec::new(),
        span,
    })
}

/// Groups the values, preference signs and commas after `^attr` in an action into values
/// with their preferences, as Soar's parser reads them:
///
/// * `+ - ! ~` are unary preferences;
/// * `> < =` followed by a value are binary (`> <o2>`, `= 0.5`); followed by a comma,
///   another sign, or the end of the attribute they are unary (best, worst, indifferent);
/// * one comma may follow a value or a preference. A value's preferences go on after it as
///   long as signs follow (`+ =, >` is three preferences, `+, =` two); a value after it
///   starts the next value;
/// * a comma right after a value ends its implicit acceptable preference: if preferences
///   follow, the value keeps the acceptable as well (`<o>, =` is `<o> + =`), as in Soar.
pub fn rhs_attribute(
    diagnostics: &mut Vec<Diagnostic>,
    path: RhsPath,
    elements: Vec<RhsElement>,
    span: Span,
) -> RhsAttribute {
    let mut values = RhsValues::new();
    let mut elements = elements.into_iter().peekable();
    while let Some(element) = elements.next() {
        let value = match element {
            RhsElement::Value(value) => value,
            RhsElement::Sign(token, sign_span) => {
                let mut diagnostic = Diagnostic::error(
                    codes::PREFERENCE_WITHOUT_VALUE,
                    if token == Token::Comma {
                        "unexpected `,`".to_string()
                    } else {
                        format!("the preference {token} has no value before it")
                    },
                )
                .with_primary(sign_span, "expected a value here");
                if token == Token::Comma {
                    diagnostic = diagnostic.with_help("one comma may follow a value or preference");
                } else if let Some(previous) = values.last() {
                    diagnostic = diagnostic
                        .with_secondary(previous.span, "the previous value ends here")
                        .with_help(
                            "one comma may follow a value or preference; remove the extra comma, or add a value",
                        );
                } else {
                    diagnostic = diagnostic.with_help("write the value first, as in `^attr <v> +`");
                }
                diagnostics.push(diagnostic);
                continue;
            }
        };
        let mut item_span = value.span();
        let mut preferences = Vec::new();
        // A comma right after a value with no preferences separates it from the next value;
        // if preferences come after it instead, Soar has already made the value's implicit
        // acceptable preference, and reads them as more preferences of the same value.
        if let Some(RhsElement::Sign(Token::Comma, comma_span)) = elements.peek() {
            let comma_span = *comma_span;
            elements.next();
            if matches!(
                elements.peek(),
                Some(RhsElement::Sign(token, _)) if *token != Token::Comma && *token != Token::Plus
            ) {
                preferences
                    .push(PreferenceItem { preference: Preference::Acceptable, span: comma_span });
            }
        }
        while let Some(RhsElement::Sign(token, sign_span)) = elements.peek() {
            let (token, sign_span) = (token.clone(), *sign_span);
            if token == Token::Comma {
                break;
            }
            elements.next();
            let preference = match token {
                Token::Plus => Some(Preference::Acceptable),
                Token::Minus => Some(Preference::Reject),
                Token::Bang => Some(Preference::Require),
                Token::Tilde => Some(Preference::Prohibit),
                Token::Greater | Token::Less | Token::Equal => {
                    let referent = match elements.peek() {
                        Some(RhsElement::Value(_)) => match elements.next() {
                            Some(RhsElement::Value(value)) => Some(value),
                            _ => None,
                        },
                        _ => None,
                    };
                    Some(match (token, referent) {
                        (Token::Greater, None) => Preference::Best,
                        (Token::Less, None) => Preference::Worst,
                        (_, None) => Preference::UnaryIndifferent,
                        (Token::Greater, Some(value)) => Preference::Better(value),
                        (Token::Less, Some(value)) => Preference::Worse(value),
                        (_, Some(value)) => Preference::BinaryIndifferent(value),
                    })
                }
                _ => {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::AMPERSAND_PREFERENCE,
                            "`&` is not a preference in Soar 9.6",
                        )
                        .with_primary(sign_span, "parallel preferences were removed from Soar")
                        .with_help("use `=` for an indifferent preference"),
                    );
                    None
                }
            };
            if let Some(preference) = preference {
                let preference_span = match &preference {
                    Preference::Better(value)
                    | Preference::Worse(value)
                    | Preference::BinaryIndifferent(value) => sign_span.to(value.span()),
                    _ => sign_span,
                };
                item_span = item_span.to(preference_span);
                preferences.push(PreferenceItem { preference, span: preference_span });
            }
            // One comma may follow a preference; more preferences may follow the comma.
            if matches!(elements.peek(), Some(RhsElement::Sign(Token::Comma, _))) {
                elements.next();
            }
        }
        values.push(RhsValueItem { value, preferences, span: item_span });
    }
    RhsAttribute { path, values, span }
}

pub fn smem_lti(
    diagnostics: &mut Vec<Diagnostic>,
    number: i64,
    span: Span,
    number_start: usize,
) -> SmemNode {
    let adjacent = number_start == span.start + 1;
    match u64::try_from(number) {
        Ok(number) if adjacent && number > 0 => SmemNode::Lti { number, span },
        _ => {
            diagnostics.push(
                Diagnostic::error(
                    codes::SMEM_BAD_LTI,
                    "a long-term identifier is written `@` and a positive number, with no space",
                )
                .with_primary(span, "not a long-term identifier")
                .with_help("write it as in `@5`"),
            );
            SmemNode::Lti { number: number.unsigned_abs(), span }
        }
    }
}

pub fn smem_variable_attribute(
    diagnostics: &mut Vec<Diagnostic>,
    name: CompactString,
    span: Span,
) -> Constant {
    diagnostics.push(
        Diagnostic::error(
            codes::SMEM_ATTRIBUTE_NOT_CONSTANT,
            format!("the attribute `<{name}>` of an `smem --add` object is a variable"),
        )
        .with_primary(span, "attributes in semantic memory are constants")
        .with_help("write a symbol, such as `^name`"),
    );
    Constant { value: ConstantValue::Symbol(compact_str::format_compact!("<{name}>")), span }
}

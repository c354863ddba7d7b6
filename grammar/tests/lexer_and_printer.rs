//! The lexing rules the lexer's header promises, and the printer's number, symbol and
//! program-made forms.

// The library does no IO; its tests read their data from disk.
#![allow(clippy::disallowed_methods, reason = "tests read the documentation from disk")]

use smallvec::smallvec;
use tern_grammar::ast::*;
use tern_grammar::lexer::{Token, lex};
use tern_grammar::span::Span;
use tern_grammar::{format_float, format_symbol, print_production};

fn tokens(text: &str) -> Vec<Token> {
    let lexed = lex(text, 0);
    assert!(lexed.diagnostics.is_empty(), "{text:?} has diagnostics: {:?}", lexed.diagnostics);
    lexed.tokens.into_iter().map(|(_, token, _)| token).collect()
}

fn symbol(text: &str) -> Token {
    Token::Symbol(text.into())
}

#[test]
fn runs_of_constituents_are_classified_whole() {
    assert_eq!(tokens("<s>"), [Token::Variable("s".into())]);
    assert_eq!(tokens("<"), [Token::Less]);
    assert_eq!(tokens("<>"), [Token::NotEqual]);
    assert_eq!(tokens("<<"), [Token::LessLess]);
    assert_eq!(tokens("<=>"), [Token::SameType]);
    assert_eq!(tokens("-->"), [Token::Arrow]);
    assert_eq!(tokens("-1"), [Token::Integer(-1)]);
    assert_eq!(tokens("-^a"), [Token::Minus, Token::Caret, symbol("a")]);
    assert_eq!(
        tokens("-(<x>)"),
        [Token::Minus, Token::LParen, Token::Variable("x".into()), Token::RParen]
    );
    assert_eq!(tokens("a-b =b"), [symbol("a-b"), symbol("=b")]);
    // A run that starts with `<` and is neither a variable nor an operator is a symbol, with a
    // warning, as in Soar.
    let lexed = lex("<>a", 0);
    assert_eq!(lexed.tokens[0].1, symbol("<>a"));
    assert_eq!(lexed.diagnostics[0].code, "W0001");
    assert_eq!(tokens("propose*move-block"), [symbol("propose*move-block")]);
}

#[test]
fn identifier_like_tokens_are_normalised() {
    assert_eq!(
        tokens("e1 s007 X12"),
        [
            Token::Identifier("E1".into()),
            Token::Identifier("S7".into()),
            Token::Identifier("X12".into())
        ]
    );
    assert_eq!(tokens("|e1|"), [symbol("e1")]);
}

#[test]
fn floats_and_dots() {
    assert_eq!(tokens("1.5e3"), [Token::Float(1500.0)]);
    assert_eq!(tokens("-0.5"), [Token::Float(-0.5)]);
    assert_eq!(tokens("^a .5"), [Token::Caret, symbol("a"), Token::Float(0.5)]);
    assert_eq!(tokens("^a.5"), [Token::Caret, symbol("a"), Token::Dot, Token::Integer(5)]);
    assert_eq!(
        tokens("^<v>.5"),
        [Token::Caret, Token::Variable("v".into()), Token::Dot, Token::Integer(5)]
    );
    assert_eq!(tokens("5.b"), [Token::Integer(5), Token::Dot, symbol("b")]);
    assert_eq!(tokens("3.)"), [Token::Float(3.0), Token::RParen]);
    assert_eq!(tokens("1e5"), [symbol("1e5")]);
}

#[test]
fn at_forms() {
    assert_eq!(tokens("@+ @- @ !@"), [Token::UnaryAt, Token::UnaryNotAt, Token::At, Token::NotAt]);
    assert_eq!(tokens("@5"), [Token::At, Token::Integer(5)]);
    assert_eq!(tokens("@<x>"), [Token::At, Token::Variable("x".into())]);
    assert_eq!(tokens("a@b"), [symbol("a@b")]);
}

#[test]
fn strings_comments_and_white_space() {
    assert_eq!(
        tokens("|a\\|b| \"doc \\\" x\""),
        [symbol("a|b"), Token::DocString("doc \" x".into())]
    );
    assert_eq!(tokens("a # comment } here\nb;c"), [symbol("a"), symbol("b"), symbol("c")]);
    assert_eq!(tokens("a \\\n b"), [symbol("a"), symbol("b")]);
    assert_eq!(tokens("state |impasse|"), [Token::State, Token::Impasse]);
}

#[test]
fn spans_are_absolute_bytes() {
    let lexed = lex("(<s> ^é|x|)", 100);
    assert_eq!(lexed.diagnostics.len(), 1, "é is outside the rule language");
    let spans: Vec<(usize, usize)> =
        lexed.tokens.iter().map(|(start, _, end)| (*start, *end)).collect();
    assert_eq!(spans, [(100, 101), (101, 104), (105, 106), (108, 111), (111, 112)]);
}

#[test]
fn floats_print_like_soar_unless_that_loses_precision() {
    assert_eq!(format_float(3.25), "3.250000");
    assert_eq!(format_float(1500.0), "1500.000000");
    assert_eq!(format_float(-0.5), "-0.500000");
    assert_eq!(format_float(0.1234567), "0.1234567");
    assert_eq!(format_float(1e-7), "0.0000001");
    assert_eq!(format_float(1e20), "100000000000000000000.000000");
}

#[test]
fn symbols_print_bare_only_when_they_read_back() {
    for bare in ["foo", "propose*move-block", "$x%&", "a*b+c/d:e?f", "state", "*", "abc"] {
        assert_eq!(format_symbol(bare), bare);
    }
    let barred = [
        ("", "||"),
        ("two words", "|two words|"),
        ("a|b", "|a\\|b|"),
        ("back\\slash", "|back\\\\slash|"),
        ("S1", "|S1|"),
        ("42", "|42|"),
        ("-7", "|-7|"),
        ("<s>", "|<s>|"),
        ("-->", "|-->|"),
        ("-", "|-|"),
        ("@foo", "|@foo|"),
        ("a.b", "|a.b|"),
        ("line\nsp {x", "|line\n\\sp {x|"),
    ];
    for (text, printed) in barred {
        assert_eq!(format_symbol(text), printed);
    }
}

fn synthetic<T>(make: impl FnOnce(Span) -> T) -> T {
    make(Span::SYNTHETIC)
}

#[test]
fn justifications_print_identifiers_bare_and_say_they_cannot_be_loaded() {
    let s1 = IdentifierRef { letter: 'S', number: 1, span: Span::SYNTHETIC };
    let production = Production {
        name: synthetic(|span| Name { text: "justify1".into(), span }),
        doc: None,
        flags: vec![FlagItem { flag: Flag::Justification, span: Span::SYNTHETIC }],
        conditions: vec![Condition::Positive(ConditionBlock {
            goal_kind: Some(GoalKind::State),
            id: Test::Identifier(s1),
            attributes: vec![AttributeTest {
                negated: false,
                path: smallvec![Test::Constant(synthetic(|span| Constant {
                    value: ConstantValue::Symbol("superstate".into()),
                    span,
                }))],
                values: smallvec![ValueTest {
                    value: Value::Test(Test::Constant(synthetic(|span| Constant {
                        value: ConstantValue::Symbol("nil".into()),
                        span,
                    }))),
                    acceptable: false,
                    span: Span::SYNTHETIC,
                }],
                span: Span::SYNTHETIC,
            }],
            span: Span::SYNTHETIC,
        })],
        actions: vec![Action::Make(MakeAction {
            id: RhsValue::Identifier(s1),
            attributes: vec![RhsAttribute {
                path: smallvec![RhsValue::Constant(synthetic(|span| Constant {
                    value: ConstantValue::Symbol("x".into()),
                    span,
                }))],
                values: smallvec![RhsValueItem {
                    value: RhsValue::Constant(synthetic(|span| Constant {
                        value: ConstantValue::Float(0.5),
                        span,
                    })),
                    preferences: vec![],
                    span: Span::SYNTHETIC,
                }],
                span: Span::SYNTHETIC,
            }],
            span: Span::SYNTHETIC,
        })],
        span: Span::SYNTHETIC,
    };
    assert_eq!(
        print_production(&production),
        "sp {justify1\n    :justification ;# not reloadable\n    (state S1 ^superstate nil)\n    -->\n    (S1 ^x 0.500000)\n}"
    );
    // Rendering a diagnostic that points at program-made text names it instead of quoting it.
    let diagnostic = tern_grammar::Diagnostic::error("E0201", "a problem in a chunk")
        .with_primary(Span::SYNTHETIC, "here");
    let rendered = tern_grammar::render(&[diagnostic], "<chunk justify1>", "", false);
    assert!(
        rendered.contains("<chunk justify1>") && rendered.contains("in program-made text: here"),
        "{rendered}"
    );
}

#[test]
fn parse_production_takes_exactly_one_production() {
    let (production, diagnostics) =
        tern_grammar::parse_production("sp {a (state <s>) --> (<s> ^b c)}");
    assert!(diagnostics.is_empty());
    let production = production.expect("one production");
    assert_eq!(production.name.text, "a");
    assert_eq!(production.span, Span::new(0, 33), "from `sp` to the closing brace");
    let (none, diagnostics) = tern_grammar::parse_production("watch 1");
    assert!(none.is_none());
    assert_eq!(diagnostics[0].message, "expected exactly one production");
    let (body, diagnostics) =
        tern_grammar::parse_production_body("b (state <s>) --> (<s> ^c d)", 10);
    assert!(diagnostics.is_empty());
    assert_eq!(body.expect("a body").name.span, Span::new(10, 11));
}

#[test]
fn line_and_column_count_characters() {
    let source = "ab\ncé\nd";
    assert_eq!(tern_grammar::line_and_column(source, 0), (1, 1));
    assert_eq!(tern_grammar::line_and_column(source, 4), (2, 2));
    assert_eq!(tern_grammar::line_and_column(source, 6), (2, 3));
    assert_eq!(tern_grammar::line_and_column(source, 7), (3, 1));
    assert_eq!(tern_grammar::line_and_column(source, 99), (3, 2));
}

#[test]
fn every_diagnostic_code_is_documented() {
    let language = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/LANGUAGE.md"),
    )
    .expect("docs/LANGUAGE.md exists");
    for (code, _) in tern_grammar::codes::ALL {
        assert!(language.contains(&format!("| {code} |")), "{code} is not in docs/LANGUAGE.md");
    }
}

/// The `╭─[ file:line:column ]` and `├─[ ... ]` headers of a rendered report, in order.
fn snippet_headers(rendered: &str) -> Vec<&str> {
    rendered
        .lines()
        .filter_map(|line| {
            let start = line.find("─[ ")? + "─[ ".len();
            Some(&line[start..line.rfind(" ]")?])
        })
        .collect()
}

#[test]
fn each_snippet_of_a_report_is_headed_by_its_own_place() {
    let source = "first line\nsecond line\nthird line\n";
    let third = source.find("third").unwrap();
    let second = source.find("line\nthird").unwrap();
    let first = source.find("line").unwrap();
    // A primary label after the secondary ones: ariadne draws the labels on earlier lines in
    // snippets of their own, and each names its own line and column.
    let diagnostic = tern_grammar::Diagnostic::warning("W1015", "two places")
        .with_primary(Span::new(third, third + 5), "here")
        .with_secondary(Span::new(second, second + 4), "and here")
        .with_secondary(Span::new(first, first + 4), "and first here");
    let rendered = tern_grammar::render(&[diagnostic], "two.soar", source, false);
    assert_eq!(
        snippet_headers(&rendered),
        ["two.soar:3:1", "two.soar:2:8", "two.soar:1:7"],
        "{rendered}"
    );
    // Labels in line order share one snippet, headed by the primary label.
    let diagnostic = tern_grammar::Diagnostic::error("E1004", "in order")
        .with_secondary(Span::new(first, first + 4), "before")
        .with_primary(Span::new(third, third + 5), "here");
    let rendered = tern_grammar::render(&[diagnostic], "two.soar", source, false);
    assert_eq!(snippet_headers(&rendered), ["two.soar:3:1"], "{rendered}");
    // A primary label in a later snippet than a secondary one still heads the report.
    let diagnostic = tern_grammar::Diagnostic::error("E1004", "primary second")
        .with_secondary(Span::new(third, third + 5), "after")
        .with_primary(Span::new(first, first + 4), "here");
    let rendered = tern_grammar::render(&[diagnostic], "two.soar", source, false);
    assert_eq!(snippet_headers(&rendered), ["two.soar:3:1", "two.soar:1:7"], "{rendered}");
}

/// A braced word is read by runs of plain bytes: its text must still be every character
/// between the braces, with multi-byte characters, bars, escapes and nested braces intact,
/// and a production body with such characters must still parse.
#[test]
fn braced_words_keep_every_character() {
    let source = "echo {café |{ # }| \\} {nested ü} end}\nsp {rule*utf8 (state <s> ^name |naïve }{ #|) --> (<s> ^seen |ça|)}\n";
    let (file, diagnostics) = tern_grammar::parse(source);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let [Item::Command(command), Item::Production(production)] = file.items.as_slice() else {
        panic!("expected a command and a production: {:?}", file.items);
    };
    assert_eq!(command.args.len(), 1);
    assert_eq!(command.args[0].quoting, Quoting::Braces);
    assert_eq!(command.args[0].text, "café |{ # }| \\} {nested ü} end");
    assert_eq!(production.name.text.as_str(), "rule*utf8");
    let printed = print_production(production);
    assert!(printed.contains("|naïve }{ #|") && printed.contains("|ça|"), "{printed}");
}

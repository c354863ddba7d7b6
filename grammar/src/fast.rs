//! A recursive-descent reading of production bodies that are well formed, ahead of the
//! lalrpop parser.
//!
//! Almost every body a file holds has no syntax error, and the table-driven parser spends
//! most of its time moving its stack's large symbols. This reader walks the same grammar
//! (`production.lalrpop`, rule by rule, in the same order) over the lexed tokens and builds
//! the same tree through the same actions in `syntax.rs`, so the same warnings and errors of
//! meaning come out. At the first token the grammar would not accept it gives up, and the
//! body is parsed again by lalrpop, whose error recovery and messages are the only ones.
//! So this reader never reports a syntax error: it either builds exactly what lalrpop
//! builds or nothing (`grammar/tests/properties.rs` checks both readings agree).
//!
//! Spans follow lalrpop's `@L` and `@R`: a construct starts where its first token does and
//! ends where the last token it took ends. An empty symbol sits where the next token starts,
//! so an empty block head is there and an attribute test without values ends there. Recursion is bounded: the body's nesting was checked before either parser runs.

use compact_str::CompactString;

use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::lexer::Token;
use crate::span::Span;
use crate::syntax::{self, BlockHead, Body, PreambleWord, RhsElement};

type SpannedToken = (usize, Token, usize);

/// `None`: the grammar does not accept the body as it stands; lalrpop must read it.
type Read<T> = Option<T>;

/// Reads a production body from its tokens, with the diagnostics of the grammar's actions.
pub(crate) fn production_body(
    tokens: Vec<SpannedToken>,
    body_text: &str,
    base: usize,
) -> Read<(Body, Vec<Diagnostic>)> {
    let mut reader =
        Reader { tokens, at: 0, last_end: base, diagnostics: Vec::new(), body_text, base };
    let body = reader.body()?;
    Some((body, reader.diagnostics))
}

struct Reader<'a> {
    tokens: Vec<SpannedToken>,
    /// The next token's index.
    at: usize,
    /// Where the last token taken ends (lalrpop's `@R`).
    last_end: usize,
    diagnostics: Vec<Diagnostic>,
    body_text: &'a str,
    base: usize,
}

impl Reader<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at).map(|(_, token, _)| token)
    }

    fn peek_second(&self) -> Option<&Token> {
        self.tokens.get(self.at + 1).map(|(_, token, _)| token)
    }

    /// Where the next token starts (lalrpop's `@L`), or the end of the last one at the end.
    fn start(&self) -> usize {
        self.tokens.get(self.at).map_or(self.last_end, |(start, _, _)| *start)
    }

    /// Takes the next token, leaving a cheap one in its place.
    fn take(&mut self) -> Read<Token> {
        let (_, token, end) = self.tokens.get_mut(self.at)?;
        self.last_end = *end;
        self.at += 1;
        Some(std::mem::replace(token, Token::Comma))
    }

    /// Takes the next token if it is `expected`.
    fn eat(&mut self, expected: &Token) -> Read<()> {
        (self.peek()? == expected).then_some(())?;
        self.at += 1;
        self.last_end = self.tokens[self.at - 1].2;
        Some(())
    }

    fn span_from(&self, start: usize) -> Span {
        Span::new(start, self.last_end)
    }

    // -----------------------------------------------------------------------------------------
    // Productions
    // -----------------------------------------------------------------------------------------

    fn body(&mut self) -> Read<Body> {
        let name = self.name()?;
        let mut preamble = Vec::new();
        while let Some(Token::DocString(_) | Token::Symbol(_)) = self.peek() {
            let start = self.start();
            let word = match self.take()? {
                Token::DocString(text) => {
                    PreambleWord::Doc(DocString { text, span: self.span_from(start) })
                }
                Token::Symbol(text) => PreambleWord::Flag(text, self.span_from(start)),
                _ => return None,
            };
            preamble.push(word);
        }
        let conditions = self.conditions()?;
        self.eat(&Token::Arrow)?;
        let mut actions = Vec::new();
        while self.peek().is_some() {
            actions.push(self.action()?);
        }
        Some(syntax::body(&mut self.diagnostics, name, preamble, conditions, tight(actions)))
    }

    fn name(&mut self) -> Read<Name> {
        let start = self.start();
        let token = self.take()?;
        let span = self.span_from(start);
        let diagnostics = &mut self.diagnostics;
        Some(match token {
            Token::Symbol(text) => Name { text, span },
            Token::State => Name { text: "state".into(), span },
            Token::Impasse => Name { text: "impasse".into(), span },
            Token::Identifier(_) => {
                let text = self.body_text.get(span.start - self.base..span.end - self.base)?;
                syntax::bad_name(diagnostics, text.to_string(), "reads as an identifier", span)
            }
            Token::Variable(name) => {
                syntax::bad_name(diagnostics, format!("<{name}>"), "is a variable", span)
            }
            Token::Integer(value) => {
                syntax::bad_name(diagnostics, value.to_string(), "is a number", span)
            }
            Token::Float(value) => {
                syntax::bad_name(diagnostics, value.to_string(), "is a number", span)
            }
            _ => return None,
        })
    }

    // -----------------------------------------------------------------------------------------
    // Conditions
    // -----------------------------------------------------------------------------------------

    /// `Condition+`.
    fn conditions(&mut self) -> Read<Vec<Condition>> {
        let mut conditions = vec![self.condition()?];
        while let Some(Token::LParen | Token::Minus | Token::LBrace) = self.peek() {
            conditions.push(self.condition()?);
        }
        Some(tight(conditions))
    }

    fn condition(&mut self) -> Read<Condition> {
        let start = self.start();
        match self.peek()? {
            Token::LParen => Some(Condition::Positive(self.condition_block()?)),
            Token::LBrace => {
                self.eat(&Token::LBrace)?;
                let conditions = self.conditions()?;
                self.eat(&Token::RBrace)?;
                Some(Condition::Group { negated: false, conditions, span: self.span_from(start) })
            }
            Token::Minus => {
                self.eat(&Token::Minus)?;
                if self.peek()? == &Token::LBrace {
                    self.eat(&Token::LBrace)?;
                    let conditions = self.conditions()?;
                    self.eat(&Token::RBrace)?;
                    let span = self.span_from(start);
                    Some(Condition::Group { negated: true, conditions, span })
                } else {
                    let block = self.condition_block()?;
                    Some(Condition::Negative { block, span: self.span_from(start) })
                }
            }
            _ => None,
        }
    }

    fn condition_block(&mut self) -> Read<ConditionBlock> {
        let start = self.start();
        self.eat(&Token::LParen)?;
        let head = self.block_head()?;
        let attributes = self.attribute_tests()?;
        self.eat(&Token::RParen)?;
        let span = self.span_from(start);
        Some(syntax::condition_block(&mut self.diagnostics, head, attributes, span))
    }

    /// `state`/`impasse` and the identifier test, both optional.
    fn block_head(&mut self) -> Read<BlockHead> {
        let kind = match self.peek()? {
            Token::State => Some(GoalKind::State),
            Token::Impasse => Some(GoalKind::Impasse),
            _ => None,
        };
        if kind.is_some() {
            self.take()?;
        }
        if self.peek().is_some_and(|token| starts_test(token, false)) {
            let test = self.test(false)?;
            Some((kind, Some(test), 0))
        } else if kind.is_some() {
            Some((kind, None, self.last_end))
        } else {
            // An empty head is an empty symbol: lalrpop places it where the next token starts.
            Some((kind, None, self.start()))
        }
    }

    /// `AttributeTest*`.
    fn attribute_tests(&mut self) -> Read<Vec<AttributeTest>> {
        let mut attributes = Vec::new();
        while let Some(Token::Caret | Token::Minus) = self.peek() {
            let start = self.start();
            let negated = self.peek()? == &Token::Minus;
            if negated {
                self.take()?;
            }
            self.eat(&Token::Caret)?;
            let mut path = TestPath::new();
            path.push(self.test(true)?);
            while self.peek() == Some(&Token::Dot) {
                self.take()?;
                path.push(self.test(true)?);
            }
            let mut values = ValueTests::new();
            while let Some(token) = self.peek() {
                if !(starts_test(token, true) || *token == Token::LParen) {
                    break;
                }
                values.push(self.value_test()?);
            }
            // An empty list of values ends where the next token starts, as lalrpop places an
            // empty symbol.
            let end = if values.is_empty() { self.start() } else { self.last_end };
            let span = Span::new(start, end);
            attributes.push(AttributeTest { negated, path, values, span });
        }
        Some(tight(attributes))
    }

    fn value_test(&mut self) -> Read<ValueTest> {
        let start = self.start();
        let value = if self.peek()? == &Token::LParen {
            self.take()?;
            let head = self.block_head()?;
            let attributes = self.attribute_tests()?;
            self.eat(&Token::RParen)?;
            let span = self.span_from(start);
            syntax::structured_value(&mut self.diagnostics, head, attributes, span)
        } else {
            Value::Test(self.test(true)?)
        };
        let acceptable = self.peek() == Some(&Token::Plus);
        if acceptable {
            self.take()?;
        }
        Some(ValueTest { value, acceptable, span: self.span_from(start) })
    }

    // -----------------------------------------------------------------------------------------
    // Tests
    // -----------------------------------------------------------------------------------------

    /// `TestOf<C>`: `keywords` says whether `state` and `impasse` are constants here (`Test`)
    /// or not (`IdTest`).
    fn test(&mut self, keywords: bool) -> Read<Test> {
        if self.peek()? != &Token::LBrace {
            return self.simple_test(keywords);
        }
        let start = self.start();
        self.take()?;
        let tests = self.conjunction_parts()?;
        Some(Test::Conjunction { tests, span: self.span_from(start) })
    }

    /// `ConjunctionPart+ "}"`.
    fn conjunction_parts(&mut self) -> Read<Vec<Test>> {
        let mut tests = Vec::new();
        loop {
            match self.peek()? {
                Token::RBrace if !tests.is_empty() => {
                    self.take()?;
                    return Some(tight(tests));
                }
                Token::LBrace => {
                    let start = self.start();
                    self.take()?;
                    let inner = self.conjunction_parts()?;
                    let span = self.span_from(start);
                    tests.push(syntax::nested_conjunction(&mut self.diagnostics, inner, span));
                }
                _ => tests.push(self.simple_test(true)?),
            }
        }
    }

    /// `SimpleTestOf<C>`.
    fn simple_test(&mut self, keywords: bool) -> Read<Test> {
        let start = self.start();
        let token = self.peek()?;
        if let Some(relation) = relation(token) {
            self.take()?;
            let operand = match self.peek()? {
                Token::Variable(_) => Operand::Variable(self.variable()?),
                _ => Operand::Constant(self.constant(true)?),
            };
            return Some(Test::Relation { relation, operand, span: self.span_from(start) });
        }
        match token {
            Token::Variable(_) => Some(Test::Variable(self.variable()?)),
            Token::UnaryAt | Token::UnaryNotAt => {
                let test =
                    if *token == Token::UnaryAt { UnaryTest::IsLti } else { UnaryTest::IsNotLti };
                self.take()?;
                Some(Test::Unary { test, span: self.span_from(start) })
            }
            Token::LessLess => {
                self.take()?;
                let mut constants = Vec::new();
                loop {
                    match self.peek()? {
                        Token::GreaterGreater => break,
                        Token::Variable(_) => {
                            let variable = self.variable()?;
                            syntax::variable_in_disjunction(
                                &mut self.diagnostics,
                                variable.name,
                                variable.span,
                            );
                        }
                        _ => constants.push(self.constant(true)?),
                    }
                }
                self.take()?;
                Some(Test::Disjunction { constants: tight(constants), span: self.span_from(start) })
            }
            _ => Some(Test::Constant(self.constant(keywords)?)),
        }
    }

    fn variable(&mut self) -> Read<Variable> {
        let start = self.start();
        match self.take()? {
            Token::Variable(name) => Some(Variable { name, span: self.span_from(start) }),
            _ => None,
        }
    }

    /// `Constant` (with `keywords`) or `ConstantNotKeyword`.
    fn constant(&mut self, keywords: bool) -> Read<Constant> {
        let start = self.start();
        if !is_constant(self.peek()?, keywords) {
            return None;
        }
        let value = match self.take()? {
            Token::Symbol(text) | Token::Identifier(text) => ConstantValue::Symbol(text),
            Token::Integer(value) => ConstantValue::Integer(value),
            Token::Float(value) => ConstantValue::Float(value),
            Token::State => return Some(syntax::symbol("state", self.span_from(start))),
            Token::Impasse => return Some(syntax::symbol("impasse", self.span_from(start))),
            _ => return None,
        };
        Some(Constant { value, span: self.span_from(start) })
    }

    // -----------------------------------------------------------------------------------------
    // Actions
    // -----------------------------------------------------------------------------------------

    fn action(&mut self) -> Read<Action> {
        let start = self.start();
        match self.peek_second()? {
            Token::Variable(_) | Token::Identifier(_) => {
                self.eat(&Token::LParen)?;
                let id = match self.take()? {
                    Token::Variable(name) => RhsValue::Variable(Variable {
                        name,
                        span: self.span_from(self.last_start()),
                    }),
                    Token::Identifier(text) => RhsValue::Constant(Constant {
                        value: ConstantValue::Symbol(text),
                        span: self.span_from(self.last_start()),
                    }),
                    _ => return None,
                };
                let mut attributes = vec![self.rhs_attribute()?];
                while self.peek()? == &Token::Caret {
                    attributes.push(self.rhs_attribute()?);
                }
                self.eat(&Token::RParen)?;
                let span = self.span_from(start);
                Some(Action::Make(MakeAction { id, attributes: tight(attributes), span }))
            }
            _ => Some(Action::Call(self.function_call()?)),
        }
    }

    /// Where the last token taken starts.
    fn last_start(&self) -> usize {
        self.tokens[self.at - 1].0
    }

    fn function_call(&mut self) -> Read<FunctionCall> {
        let start = self.start();
        self.eat(&Token::LParen)?;
        let name_start = self.start();
        let text: CompactString = match self.take()? {
            Token::Symbol(text) => text,
            Token::State => "state".into(),
            Token::Impasse => "impasse".into(),
            Token::Plus => "+".into(),
            Token::Minus => "-".into(),
            Token::At => "@".into(),
            _ => return None,
        };
        let name = Name { text, span: self.span_from(name_start) };
        let mut args = Vec::new();
        while self.peek()? != &Token::RParen {
            args.push(self.rhs_value()?);
        }
        self.take()?;
        Some(FunctionCall { name, args: tight(args), span: self.span_from(start) })
    }

    fn rhs_value(&mut self) -> Read<RhsValue> {
        match self.peek()? {
            Token::Variable(_) => Some(RhsValue::Variable(self.variable()?)),
            Token::LParen => Some(RhsValue::Call(self.function_call()?)),
            _ => Some(RhsValue::Constant(self.constant(true)?)),
        }
    }

    fn rhs_attribute(&mut self) -> Read<RhsAttribute> {
        let start = self.start();
        self.eat(&Token::Caret)?;
        let mut path = RhsPath::new();
        path.push(self.rhs_value()?);
        while self.peek() == Some(&Token::Dot) {
            self.take()?;
            path.push(self.rhs_value()?);
        }
        let mut elements = Vec::new();
        loop {
            let token = self.peek()?;
            if is_preference_token(token) {
                let sign_start = self.start();
                let token = self.take()?;
                elements.push(RhsElement::Sign(token, self.span_from(sign_start)));
            } else if starts_rhs_value(token) {
                elements.push(RhsElement::Value(self.rhs_value()?));
            } else {
                break;
            }
        }
        if elements.is_empty() {
            return None;
        }
        let span = self.span_from(start);
        Some(syntax::rhs_attribute(&mut self.diagnostics, path, elements, span))
    }
}

/// A list the tree keeps, without the room it grew for more: the rules a session holds keep
/// their trees, and most lists have one or two entries.
fn tight<T>(mut list: Vec<T>) -> Vec<T> {
    list.shrink_to_fit();
    list
}

/// Whether `token` can start a test: `Test` with `keywords`, `IdTest` without.
fn starts_test(token: &Token, keywords: bool) -> bool {
    is_constant(token, keywords)
        || relation(token).is_some()
        || matches!(
            token,
            Token::Variable(_)
                | Token::UnaryAt
                | Token::UnaryNotAt
                | Token::LessLess
                | Token::LBrace
        )
}

/// Whether `token` is a constant: `Constant` with `keywords`, `ConstantNotKeyword` without.
fn is_constant(token: &Token, keywords: bool) -> bool {
    match token {
        Token::Symbol(_) | Token::Identifier(_) | Token::Integer(_) | Token::Float(_) => true,
        Token::State | Token::Impasse => keywords,
        _ => false,
    }
}

fn relation(token: &Token) -> Option<Relation> {
    Some(match token {
        Token::Equal => Relation::Equal,
        Token::NotEqual => Relation::NotEqual,
        Token::Less => Relation::Less,
        Token::Greater => Relation::Greater,
        Token::LessEqual => Relation::LessOrEqual,
        Token::GreaterEqual => Relation::GreaterOrEqual,
        Token::SameType => Relation::SameType,
        Token::At => Relation::SameLti,
        Token::NotAt => Relation::NotSameLti,
        _ => return None,
    })
}

fn starts_rhs_value(token: &Token) -> bool {
    is_constant(token, true) || matches!(token, Token::Variable(_) | Token::LParen)
}

/// `PreferenceToken`.
fn is_preference_token(token: &Token) -> bool {
    matches!(
        token,
        Token::Plus
            | Token::Minus
            | Token::Bang
            | Token::Tilde
            | Token::Greater
            | Token::Less
            | Token::Equal
            | Token::Ampersand
            | Token::Comma
    )
}

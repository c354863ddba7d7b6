//! The lexer of production and `smem --add` bodies: text to tokens with byte spans.
//!
//! Soar's symbols may contain `- * < > = +`, so most of Soar's operators are also prefixes of
//! symbols, and a lexer that matched operators first would cut `a-b` or `<s>` apart. Tern
//! does what Soar's own lexer does: it reads a *maximal run of constituent characters*
//! (letters, digits and `$ % & * + - / : < = > ? _ @`) and only then classifies the run as a
//! whole:
//!
//! * `<s>`, `<x_1>`: a run that starts with `<` and ends with `>` (and is not one of the
//!   operators below) is a variable.
//! * `<`, `<>`, `<<`, `<=`, `<=>`, `>`, `>=`, `>>`, `=`, `+`, `-`, `&` and `-->` are operators
//!   only when they are the *whole* run: `<>` is "not equal", but `<>a` is a symbol, and `<s`
//!   is a symbol too (reported as suspicious, since it is usually a broken variable).
//! * `-1`, `+7`: a run of an optional sign and digits is an integer. A run of an optional sign
//!   and digits that stops at `.` is extended into a float (`-0.5`, `1.5e3`, `.125` after a
//!   space) unless a constituent character follows the float, in which case the `.` is a dot
//!   path separator (`^a.5b` is not a float). Directly after a symbol or variable, a `.` is
//!   always a path separator, so `^number.1` is the path `number`, `1`.
//! * `-^` and `-(` are two tokens, because `^` and `(` are not constituents: the run is just
//!   `-`, the minus that negates what follows.
//! * `e1`, `S17`: one letter followed by digits reads as an identifier in Soar, which becomes
//!   the symbol with the letter upper-cased and the number normalised (`e01` is `E1`).
//! * `@` starts a run of its own: `@+` and `@-` (when nothing constituent follows) are the
//!   long-term-identifier unary tests, any other `@` is the one-character `@` relation and
//!   the rest of the run is read afresh (`@5` is `@` then `5`). `!@` is "not the same LTI".
//! * `|...|` is a symbol with any characters, `\` escaping the next one; `"..."` is a
//!   documentation string. `#` starts a comment to the end of the line, `;` is white space,
//!   and a backslash before a newline joins the lines, as the command layer does in Soar.
//!
//! Lexical problems (an unknown character, an unterminated string, a number out of range)
//! become [`Diagnostic`]s and never stop the lexer: the bad text is skipped or read as well as
//! it can be, so the parser still sees a sensible token stream.

use std::fmt;

use compact_str::CompactString;
use logos::Logos;

use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::span::Span;

/// A token of a production or `smem --add` body, as the parser sees it.
#[derive(Debug, Clone, PartialEq)]
pub enum Token {
    LParen,
    RParen,
    LBrace,
    RBrace,
    Caret,
    Comma,
    Dot,
    Tilde,
    Bang,
    /// `@`, the "same long-term identifier" relation (and the RHS function `@`).
    At,
    /// `!@`.
    NotAt,
    /// `@+`.
    UnaryAt,
    /// `@-`.
    UnaryNotAt,
    Equal,
    NotEqual,
    Less,
    Greater,
    LessEqual,
    GreaterEqual,
    /// `<=>`.
    SameType,
    /// `<<`.
    LessLess,
    /// `>>`.
    GreaterGreater,
    Plus,
    Minus,
    /// `-->`.
    Arrow,
    /// `&`: a preference of old Soar versions, reported as an error where it is used.
    Ampersand,
    /// `<name>`, with the name only.
    Variable(CompactString),
    Integer(i64),
    Float(f64),
    /// A symbol, bare or between bars, unescaped; never `state` or `impasse`.
    Symbol(CompactString),
    /// A bare letter-and-digits token, already normalised (`e01` is `E1`).
    Identifier(CompactString),
    /// `state`, bare or quoted.
    State,
    /// `impasse`, bare or quoted.
    Impasse,
    /// `"..."`, without the quotes, unescaped.
    DocString(String),
}

impl Token {
    /// Whether the token is a symbol or variable in Soar's sense, after which a `.` is always a
    /// path separator.
    fn is_symbol_or_variable(&self) -> bool {
        matches!(self, Token::Symbol(_) | Token::Variable(_) | Token::State | Token::Impasse)
    }
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let operator = match self {
            Token::LParen => "(",
            Token::RParen => ")",
            Token::LBrace => "{",
            Token::RBrace => "}",
            Token::Caret => "^",
            Token::Comma => ",",
            Token::Dot => ".",
            Token::Tilde => "~",
            Token::Bang => "!",
            Token::At => "@",
            Token::NotAt => "!@",
            Token::UnaryAt => "@+",
            Token::UnaryNotAt => "@-",
            Token::Equal => "=",
            Token::NotEqual => "<>",
            Token::Less => "<",
            Token::Greater => ">",
            Token::LessEqual => "<=",
            Token::GreaterEqual => ">=",
            Token::SameType => "<=>",
            Token::LessLess => "<<",
            Token::GreaterGreater => ">>",
            Token::Plus => "+",
            Token::Minus => "-",
            Token::Arrow => "-->",
            Token::Ampersand => "&",
            Token::Variable(name) => return write!(f, "variable `<{name}>`"),
            Token::Integer(value) => return write!(f, "integer `{value}`"),
            Token::Float(value) => {
                return write!(f, "float `{}`", crate::printer::format_float(*value));
            }
            Token::Symbol(text) => {
                return write!(f, "symbol `{}`", crate::printer::format_symbol(text));
            }
            Token::Identifier(text) => return write!(f, "identifier-like symbol `{text}`"),
            Token::State => "state",
            Token::Impasse => "impasse",
            Token::DocString(_) => return write!(f, "documentation string"),
        };
        write!(f, "`{operator}`")
    }
}

/// The characters that make up symbols, numbers, variables and most operators.
pub fn is_constituent(byte: u8) -> bool {
    byte.is_ascii_alphanumeric() || b"$%&*+-/:<=>?_@".contains(&byte)
}

/// What the logos-generated scanner recognises; [`lex`] turns these into [`Token`]s.
#[derive(Logos, Debug, Clone, Copy, PartialEq)]
#[logos(skip r"[ \t\n\r\x0B\x0C;]+")]
#[logos(skip(r"#[^\n]*", allow_greedy = true))]
#[logos(skip r"\\\r?\n")]
enum RawToken {
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token("^")]
    Caret,
    #[token(",")]
    Comma,
    #[token(".")]
    Dot,
    #[token("~")]
    Tilde,
    #[token("!")]
    Bang,
    #[token("!@")]
    NotAt,
    #[token("@")]
    At,
    /// A maximal run of constituent characters that does not start with `@`.
    #[regex(r"[A-Za-z0-9$%&*+\-/:<=>?_][A-Za-z0-9$%&*+\-/:<=>?_@]*")]
    Run,
    /// `|...|`: the callback finds the closing bar and says whether there was one.
    #[token("|", scan_to_closing_delimiter::<b'|'>)]
    Bars(bool),
    /// `"..."`, likewise.
    #[token("\"", scan_to_closing_delimiter::<b'"'>)]
    Quotes(bool),
}

/// Moves the lexer past a delimited string; `true` if the closing delimiter was found.
fn scan_to_closing_delimiter<const DELIMITER: u8>(lexer: &mut logos::Lexer<RawToken>) -> bool {
    let bytes = lexer.remainder().as_bytes();
    let mut index = 0;
    while index < bytes.len() {
        match bytes[index] {
            b'\\' => index += 2,
            byte if byte == DELIMITER => {
                lexer.bump(index + 1);
                return true;
            }
            _ => index += 1,
        }
    }
    lexer.bump(bytes.len());
    false
}

/// The output of [`lex`]: tokens with absolute byte spans, and the problems found.
#[derive(Debug, Clone, Default)]
pub struct Lexed {
    pub tokens: Vec<(usize, Token, usize)>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Lexes `text`, a piece of a file that starts at byte `base` of that file; spans are
/// absolute.
pub fn lex(text: &str, base: usize) -> Lexed {
    // A token takes at least two bytes of text with the space after it, so a quarter of the
    // length is room for most productions' tokens without regrowing the vector.
    let mut lexed =
        Lexed { tokens: Vec::with_capacity(text.len() / 4 + 4), diagnostics: Vec::new() };
    let mut raw = RawToken::lexer(text);
    let bytes = text.as_bytes();
    // The previous token and where it ended, for the rule on `.` after symbols.
    let mut previous: Option<(usize, bool)> = None;
    while let Some(result) = raw.next() {
        let span = raw.span();
        let token = match result {
            Ok(RawToken::LParen) => Token::LParen,
            Ok(RawToken::RParen) => Token::RParen,
            Ok(RawToken::LBrace) => Token::LBrace,
            Ok(RawToken::RBrace) => Token::RBrace,
            Ok(RawToken::Caret) => Token::Caret,
            Ok(RawToken::Comma) => Token::Comma,
            Ok(RawToken::Tilde) => Token::Tilde,
            Ok(RawToken::Bang) => Token::Bang,
            Ok(RawToken::NotAt) => Token::NotAt,
            Ok(RawToken::At) => {
                let rest = raw.remainder().as_bytes();
                let unary = match rest.first() {
                    Some(b'+') => Some(Token::UnaryAt),
                    Some(b'-') => Some(Token::UnaryNotAt),
                    _ => None,
                };
                match unary {
                    Some(token) if rest.get(1).is_none_or(|&byte| !is_constituent(byte)) => {
                        raw.bump(1);
                        token
                    }
                    _ => Token::At,
                }
            }
            Ok(RawToken::Dot) => {
                let directly_after_symbol = matches!(
                    previous,
                    Some((end, true)) if end == span.start
                );
                let digit_follows = bytes.get(span.end).is_some_and(|byte| byte.is_ascii_digit());
                match float_rest_length(&bytes[span.start..]) {
                    Some(length) if !directly_after_symbol && digit_follows => {
                        raw.bump(length - 1);
                        let float_text = &text[span.start..span.start + length];
                        number_token(
                            float_text,
                            absolute(base, span.start, raw.span().end),
                            &mut lexed,
                        )
                    }
                    _ => Token::Dot,
                }
            }
            Ok(RawToken::Run) => {
                let run = raw.slice();
                let extendable = {
                    let run_bytes = run.as_bytes();
                    (run_bytes[0].is_ascii_digit() || run_bytes[0] == b'+' || run_bytes[0] == b'-')
                        && run_bytes[1..].iter().all(u8::is_ascii_digit)
                };
                if extendable
                    && bytes.get(span.end) == Some(&b'.')
                    && let Some(length) = float_rest_length(&bytes[span.end..])
                {
                    raw.bump(length);
                    let float_text = &text[span.start..span.end + length];
                    number_token(float_text, absolute(base, span.start, raw.span().end), &mut lexed)
                } else {
                    classify_run(run, absolute(base, span.start, span.end), &mut lexed)
                }
            }
            Ok(RawToken::Bars(terminated)) => {
                let whole = raw.slice();
                let inner = if terminated { &whole[1..whole.len() - 1] } else { &whole[1..] };
                if !terminated {
                    lexed.diagnostics.push(
                        Diagnostic::error(codes::UNTERMINATED_SYMBOL, "unterminated `|` symbol")
                            .with_primary(
                                absolute(base, span.start, span.start + 1),
                                "this `|` is never closed",
                            )
                            .with_help(
                                "close the symbol with `|`; write `\\|` for a bar inside it",
                            ),
                    );
                }
                symbol_token(unescape(inner).into())
            }
            Ok(RawToken::Quotes(terminated)) => {
                let whole = raw.slice();
                let inner = if terminated { &whole[1..whole.len() - 1] } else { &whole[1..] };
                if !terminated {
                    lexed.diagnostics.push(
                        Diagnostic::error(
                            codes::UNTERMINATED_DOC_STRING,
                            "unterminated documentation string",
                        )
                        .with_primary(
                            absolute(base, span.start, span.start + 1),
                            "this `\"` is never closed",
                        )
                        .with_help("close the documentation string with `\"`"),
                    );
                }
                Token::DocString(unescape(inner))
            }
            Err(()) => {
                // Skip to the end of the character (logos may stop inside a UTF-8 sequence),
                // and take a whole run of unknown characters as one problem.
                let mut end = span.end.max(span.start + 1);
                while end < text.len() && !text.is_char_boundary(end) {
                    end += 1;
                }
                raw.bump(end - span.end);
                let character = text[span.start..end].chars().next().unwrap_or('?');
                let mut diagnostic = Diagnostic::error(
                    codes::UNEXPECTED_CHARACTER,
                    if character.is_control() {
                        format!("unexpected character `{}`", character.escape_debug())
                    } else {
                        format!("unexpected character `{character}`")
                    },
                )
                .with_primary(absolute(base, span.start, end), "not part of the rule language");
                diagnostic = match character {
                    '\\' => diagnostic
                        .with_help("a backslash escapes only inside `|...|` and `\"...\"`"),
                    '[' | ']' | '\'' | '`' => diagnostic.with_help(
                        "symbols with such characters must be written between bars, as in `|it's|`",
                    ),
                    _ if !character.is_ascii() => diagnostic.with_help(
                        "characters outside ASCII may appear only between bars, as in `|café|`",
                    ),
                    _ => diagnostic,
                };
                lexed.diagnostics.push(diagnostic);
                continue;
            }
        };
        let span = raw.span();
        previous = Some((span.end, token.is_symbol_or_variable()));
        lexed.tokens.push((base + span.start, token, base + span.end));
    }
    lexed
}

fn absolute(base: usize, start: usize, end: usize) -> Span {
    Span::new(base + start, base + end)
}

/// The length of `.digits[e[+-]digits]` at the start of `bytes` (which starts with `.`), or
/// `None` when a constituent character follows, so the text is not a float after all.
fn float_rest_length(bytes: &[u8]) -> Option<usize> {
    debug_assert_eq!(bytes.first(), Some(&b'.'));
    let mut index = 1;
    while bytes.get(index).is_some_and(u8::is_ascii_digit) {
        index += 1;
    }
    if matches!(bytes.get(index), Some(b'e' | b'E')) {
        index += 1;
        if matches!(bytes.get(index), Some(b'+' | b'-')) {
            index += 1;
        }
        while bytes.get(index).is_some_and(u8::is_ascii_digit) {
            index += 1;
        }
    }
    match bytes.get(index) {
        Some(&byte) if is_constituent(byte) => None,
        _ => Some(index),
    }
}

/// Reads a float as C's `strtod` would (a dangling exponent marker is ignored).
fn number_token(text: &str, span: Span, lexed: &mut Lexed) -> Token {
    let mantissa_end = text.find(['e', 'E']).unwrap_or(text.len());
    let mantissa = &text[..mantissa_end];
    let exponent_digits = text[mantissa_end..].trim_start_matches(['e', 'E', '+', '-']);
    if !mantissa.bytes().any(|byte| byte.is_ascii_digit()) {
        lexed.diagnostics.push(
            Diagnostic::error(codes::MALFORMED_NUMBER, format!("malformed number `{text}`"))
                .with_primary(span, "a float needs at least one digit")
                .with_note("Soar reads this as the float 0.0; Tern reports it instead"),
        );
        return Token::Float(0.0);
    }
    let readable = if exponent_digits.is_empty() { mantissa } else { text };
    // Rust's parser wants digits on one side of the point at least, which holds here, but
    // not a leading `+`.
    let readable = readable.strip_prefix('+').unwrap_or(readable);
    let value: f64 = readable.parse().unwrap_or(0.0);
    let mantissa_is_zero = mantissa.bytes().all(|byte| !(b'1'..=b'9').contains(&byte));
    if value.is_infinite() || (value == 0.0 && !mantissa_is_zero) {
        lexed.diagnostics.push(
            Diagnostic::error(
                codes::NUMBER_OUT_OF_RANGE,
                format!("float `{text}` is out of range"),
            )
            .with_primary(span, "too large or too small for a 64-bit float"),
        );
        return Token::Float(0.0);
    }
    Token::Float(value)
}

/// Classifies a whole run of constituent characters.
fn classify_run(run: &str, span: Span, lexed: &mut Lexed) -> Token {
    match run {
        "=" => return Token::Equal,
        "&" => return Token::Ampersand,
        "+" => return Token::Plus,
        "-" => return Token::Minus,
        "-->" => return Token::Arrow,
        ">" => return Token::Greater,
        ">=" => return Token::GreaterEqual,
        ">>" => return Token::GreaterGreater,
        "<" => return Token::Less,
        "<>" => return Token::NotEqual,
        "<=" => return Token::LessEqual,
        "<<" => return Token::LessLess,
        "<=>" => return Token::SameType,
        _ => {}
    }
    let bytes = run.as_bytes();
    if bytes.len() >= 3 && bytes[0] == b'<' && bytes[bytes.len() - 1] == b'>' {
        return Token::Variable(CompactString::from(&run[1..run.len() - 1]));
    }
    let digits = run.strip_prefix(['+', '-']).unwrap_or(run);
    if !digits.is_empty() && digits.bytes().all(|byte| byte.is_ascii_digit()) {
        return match run.parse::<i64>() {
            Ok(value) => Token::Integer(value),
            Err(_) => {
                lexed.diagnostics.push(
                    Diagnostic::error(
                        codes::NUMBER_OUT_OF_RANGE,
                        format!("integer `{run}` is out of range"),
                    )
                    .with_primary(span, "integers are 64-bit signed")
                    .with_help("write it as a float, or between bars to make it a symbol"),
                );
                Token::Integer(0)
            }
        };
    }
    if bytes.len() >= 2
        && bytes[0].is_ascii_alphabetic()
        && bytes[1..].iter().all(u8::is_ascii_digit)
    {
        return match run[1..].parse::<u64>() {
            // The letter in upper case and the number without leading zeros, as `{}{number}`
            // would print them, without the formatting machinery.
            Ok(_) => {
                let digits = run[1..].trim_start_matches('0');
                let mut text = CompactString::with_capacity(run.len());
                text.push(bytes[0].to_ascii_uppercase() as char);
                text.push_str(if digits.is_empty() { "0" } else { digits });
                Token::Identifier(text)
            }
            Err(_) => {
                lexed.diagnostics.push(
                    Diagnostic::error(
                        codes::NUMBER_OUT_OF_RANGE,
                        format!("the number of identifier `{run}` is out of range"),
                    )
                    .with_primary(span, "a letter and digits read as an identifier")
                    .with_help(format!("write `|{run}|` to make it a plain symbol")),
                );
                Token::Identifier(CompactString::from(run.to_ascii_uppercase()))
            }
        };
    }
    if bytes[0] == b'<' || bytes[bytes.len() - 1] == b'>' {
        lexed.diagnostics.push(
            Diagnostic::warning(codes::SUSPICIOUS_SYMBOL, format!("suspicious symbol `{run}`"))
                .with_primary(span, "read as a symbol, not as a variable or an operator")
                .with_help(
                    "a variable is written `<name>`; put spaces around operators and preferences",
                ),
        );
    }
    symbol_token(CompactString::from(run))
}

fn symbol_token(text: CompactString) -> Token {
    match text.as_str() {
        "state" => Token::State,
        "impasse" => Token::Impasse,
        _ => Token::Symbol(text),
    }
}

/// Removes the backslashes of a `|...|` or `"..."` body. A backslash before a newline, with
/// the white space that follows, becomes one space, as Soar's command layer makes it.
fn unescape(text: &str) -> String {
    if !text.contains('\\') {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(character) = chars.next() {
        if character != '\\' {
            out.push(character);
            continue;
        }
        match chars.next() {
            Some('\n') => {
                out.push(' ');
                while chars.peek().is_some_and(|next| next.is_ascii_whitespace()) {
                    chars.next();
                }
            }
            Some('\r') if chars.peek() == Some(&'\n') => {
                chars.next();
                out.push(' ');
                while chars.peek().is_some_and(|next| next.is_ascii_whitespace()) {
                    chars.next();
                }
            }
            Some(next) => out.push(next),
            None => {}
        }
    }
    out
}

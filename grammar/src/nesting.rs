//! The limit on how deep a body nests, checked on its tokens before the parser runs.
//!
//! Every construct of the rule language that contains another of its kind is written in
//! brackets: a negated conjunction `-{ ... }`, a structured value `^a (^b ...)`, a
//! conjunctive test `{ ... }`, a function call `(+ 1 (* 2 3))`. So the depth of `(` and `{`
//! in a body bounds the depth of its syntax tree, and with it the depth of every walk over
//! the tree or over what is made from it: the printer, lowering, ordering, building the
//! network, evaluating the right-hand side, and dropping the tree. Those walks recurse; the
//! limit keeps them far from the end of a thread's stack.
//!
//! The check counts brackets in one pass over the tokens, so it costs time linear in the
//! body and no recursion. A body that nests deeper is refused with one diagnostic and is not
//! parsed: deep nesting is almost always generated text or a mistake, and parsing it would
//! only bury the one problem under an error per bracket.

use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::lexer::Token;
use crate::span::Span;

/// How deep `(` and `{` may nest in a production or `smem --add` body. The rules of real
/// agents nest a few levels (the deepest of Soar's examples, six); a hundred levels keep
/// every recursive walk over a rule within a small part of a 2 MiB thread stack, even in a
/// debug build.
pub const MAX_NESTING_DEPTH: usize = 100;

/// The diagnostic for the first bracket that opens a level deeper than
/// [`MAX_NESTING_DEPTH`], or `None` when the body nests no deeper than that. A `)` or `}`
/// without an opening bracket is left to the parser to report.
pub fn check_depth(tokens: &[(usize, Token, usize)]) -> Option<Diagnostic> {
    let mut depth = 0usize;
    // The bracket that opened level 1 of the brackets still open.
    let mut outermost: Option<Span> = None;
    for (start, token, end) in tokens {
        match token {
            Token::LParen | Token::LBrace => {
                depth += 1;
                if depth == 1 {
                    outermost = Some(Span::new(*start, *end));
                }
                if depth > MAX_NESTING_DEPTH {
                    return Some(too_deep(token, Span::new(*start, *end), outermost));
                }
            }
            Token::RParen | Token::RBrace => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

fn too_deep(token: &Token, span: Span, outermost: Option<Span>) -> Diagnostic {
    let mut diagnostic = Diagnostic::error(
        codes::NESTING_TOO_DEEP,
        format!("brackets nest more than {MAX_NESTING_DEPTH} deep"),
    )
    .with_primary(span, format!("this {token} opens level {}", MAX_NESTING_DEPTH + 1));
    if let Some(outermost) = outermost {
        diagnostic = diagnostic.with_secondary(outermost, "level 1 opens here");
    }
    diagnostic
        .with_note(format!(
            "`(` and `{{` nest at most {MAX_NESTING_DEPTH} deep in a production or `smem --add` body, so that no part of Tern runs out of stack on it"
        ))
        .with_help(
            "split the nested calls, negations or structured values into several conditions or actions joined by variables",
        )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lexer::lex;

    fn depth_error(text: &str) -> Option<Diagnostic> {
        check_depth(&lex(text, 0).tokens)
    }

    #[test]
    fn the_limit_itself_is_allowed_and_one_more_level_is_not() {
        let at_limit =
            format!("{}{}", "(".repeat(MAX_NESTING_DEPTH), ")".repeat(MAX_NESTING_DEPTH));
        assert!(depth_error(&at_limit).is_none());
        let deeper = format!("x {}", "{ (".repeat(MAX_NESTING_DEPTH / 2 + 1));
        let diagnostic = depth_error(&deeper).expect("one level too many");
        assert_eq!(diagnostic.code, codes::NESTING_TOO_DEEP);
        let offset = 2 + 3 * (MAX_NESTING_DEPTH / 2);
        assert_eq!(diagnostic.primary_span(), Some(Span::new(offset, offset + 1)));
    }

    #[test]
    fn a_production_or_smem_add_body_past_the_limit_is_one_error_and_the_next_item_loads() {
        let deep = "(".repeat(10 * MAX_NESTING_DEPTH);
        for text in [
            format!(
                "sp {{deep (state <s> ^a {deep}) --> (<s> ^b c)}}\nsp {{shallow (state <s>) --> (<s> ^b c)}}\n"
            ),
            format!("smem --add {{ {deep} }}\nsp {{shallow (state <s>) --> (<s> ^b c)}}\n"),
        ] {
            let (file, diagnostics) = crate::parse(&text);
            let codes: Vec<&str> = diagnostics.iter().map(|diagnostic| diagnostic.code).collect();
            assert_eq!(codes, [codes::NESTING_TOO_DEEP], "{text}");
            assert_eq!(file.items.len(), 1, "the shallow rule still loads");
        }
    }

    #[test]
    fn closed_brackets_do_not_count_and_stray_closers_do_not_go_below_zero() {
        let side_by_side = "(a) ".repeat(10 * MAX_NESTING_DEPTH);
        assert!(depth_error(&side_by_side).is_none());
        let stray = format!("{}{}", ")".repeat(50), "(".repeat(MAX_NESTING_DEPTH));
        assert!(depth_error(&stray).is_none());
    }
}

//! Splitting a sentence into words, quotes and punctuation, with the byte span of each.
//!
//! A word is a run of letters and digits, with inner hyphens (`pick-up`). An apostrophe
//! inside a word splits off a contraction: `'s` (a possessive, or `is` after a pronoun,
//! which the parser decides), `n't` (`don't` is `do` and `n't`; `can't` and `won't` give
//! `can` and `will`), `'m` and `'re`. An apostrophe or quotation mark where a word would
//! start opens a quote, closed by the same kind of mark where a word ends; straight
//! apostrophes inside the quote that have a letter after them (`'Where's Bob?'`) do not close
//! it. Sentence punctuation (`. ? ! , ; :`) is a token of its own, and so is any other
//! character, which the parser then reports as a word it does not understand.

use serde::{Deserialize, Serialize};

/// A byte range of the sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum TokenKind {
    /// A word, lower-cased (a contraction gives the word it stands for: `n't` is `not`).
    Word(String),
    /// `'s` after a word.
    ApostropheS,
    /// Text between quotation marks, without them.
    Quote(String),
    /// A quotation mark that nothing closes.
    UnclosedQuote,
    /// `. ? ! , ; :`
    Punctuation(char),
    /// Any other character.
    Other,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Token {
    pub kind: TokenKind,
    pub span: Span,
}

impl Token {
    /// The token's word, lower case, if it is a word.
    pub fn word(&self) -> Option<&str> {
        match &self.kind {
            TokenKind::Word(word) => Some(word),
            _ => None,
        }
    }
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric()
}

fn is_apostrophe(c: char) -> bool {
    c == '\'' || c == '\u{2019}'
}

/// The mark that closes a quote opened by `open`, if `open` opens quotes.
fn closing_mark(open: char) -> Option<char> {
    match open {
        '\'' => Some('\''),
        '"' => Some('"'),
        '\u{2018}' => Some('\u{2019}'),
        '\u{201c}' => Some('\u{201d}'),
        _ => None,
    }
}

/// The tokens of `sentence`, in order.
pub(crate) fn tokenize(sentence: &str) -> Vec<Token> {
    let chars: Vec<(usize, char)> = sentence.char_indices().collect();
    let end_of = |index: usize| chars.get(index).map_or(sentence.len(), |&(offset, _)| offset);
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let (start, c) = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if is_word_char(c) {
            let mut j = i + 1;
            while j < chars.len() {
                let c = chars[j].1;
                let next_is_word = chars.get(j + 1).is_some_and(|&(_, next)| is_word_char(next));
                if is_word_char(c) || (c == '-' && next_is_word) {
                    j += 1;
                } else {
                    break;
                }
            }
            let word_end = end_of(j);
            let word = &sentence[start..word_end];
            // A contraction: an apostrophe followed by letters, right after the word.
            let apostrophe = chars.get(j).is_some_and(|&(_, c)| is_apostrophe(c))
                && chars.get(j + 1).is_some_and(|&(_, c)| c.is_alphabetic());
            if apostrophe {
                let mut k = j + 1;
                while k < chars.len() && is_word_char(chars[k].1) {
                    k += 1;
                }
                let suffix = sentence[end_of(j + 1)..end_of(k)].to_lowercase();
                if split_contraction(&mut tokens, word, start, word_end, &suffix, end_of(k)) {
                    i = k;
                    continue;
                }
            }
            tokens.push(Token {
                kind: TokenKind::Word(word.to_lowercase()),
                span: Span { start, end: word_end },
            });
            i = j;
        } else if let Some(close) = closing_mark(c) {
            // Find the closing mark: one not followed by a letter or digit.
            let closing = (i + 1..chars.len()).find(|&k| {
                chars[k].1 == close
                    && !chars.get(k + 1).is_some_and(|&(_, next)| is_word_char(next))
            });
            match closing {
                Some(k) => {
                    let text = sentence[end_of(i + 1)..chars[k].0].trim().to_owned();
                    tokens.push(Token {
                        kind: TokenKind::Quote(text),
                        span: Span { start, end: end_of(k + 1) },
                    });
                    i = k + 1;
                }
                None => {
                    tokens.push(Token {
                        kind: TokenKind::UnclosedQuote,
                        span: Span { start, end: sentence.len() },
                    });
                    i = chars.len();
                }
            }
        } else {
            let kind = if matches!(c, '.' | '?' | '!' | ',' | ';' | ':') {
                TokenKind::Punctuation(c)
            } else {
                TokenKind::Other
            };
            tokens.push(Token { kind, span: Span { start, end: end_of(i + 1) } });
            i += 1;
        }
    }
    tokens
}

/// Pushes the tokens of `word` + `'suffix` if the suffix is a contraction the parser knows,
/// and says whether it did.
fn split_contraction(
    tokens: &mut Vec<Token>,
    word: &str,
    start: usize,
    word_end: usize,
    suffix: &str,
    end: usize,
) -> bool {
    let lower = word.to_lowercase();
    let push = |tokens: &mut Vec<Token>, kind: TokenKind, start: usize, end: usize| {
        tokens.push(Token { kind, span: Span { start, end } });
    };
    match suffix {
        "s" => {
            push(tokens, TokenKind::Word(lower), start, word_end);
            push(tokens, TokenKind::ApostropheS, word_end, end);
        }
        "t" if lower.ends_with('n') && lower.len() > 1 => {
            // `don't`: the word is `do`, and `n't` is `not`.
            let stem = &lower[..lower.len() - 1];
            let stem = match stem {
                "ca" => "can",
                "wo" => "will",
                other => other,
            };
            let stem_end = word_end - 1;
            push(tokens, TokenKind::Word(stem.to_owned()), start, stem_end);
            push(tokens, TokenKind::Word("not".to_owned()), stem_end, end);
        }
        "m" => {
            push(tokens, TokenKind::Word(lower), start, word_end);
            push(tokens, TokenKind::Word("am".to_owned()), word_end, end);
        }
        "re" => {
            push(tokens, TokenKind::Word(lower), start, word_end);
            push(tokens, TokenKind::Word("are".to_owned()), word_end, end);
        }
        _ => return false,
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(sentence: &str) -> Vec<TokenKind> {
        tokenize(sentence).into_iter().map(|token| token.kind).collect()
    }

    fn word(text: &str) -> TokenKind {
        TokenKind::Word(text.to_owned())
    }

    #[test]
    fn contractions_split_off() {
        assert_eq!(kinds("I don't know"), [word("i"), word("do"), word("not"), word("know")]);
        assert_eq!(kinds("Bob's office"), [word("bob"), TokenKind::ApostropheS, word("office")]);
        assert_eq!(kinds("I can\u{2019}t"), [word("i"), word("can"), word("not")]);
    }

    #[test]
    fn quotes_keep_their_text() {
        assert_eq!(
            kinds("Ask 'Where's Bob?'."),
            [word("ask"), TokenKind::Quote("Where's Bob?".to_owned()), TokenKind::Punctuation('.')]
        );
        assert_eq!(
            kinds("Say \u{201c}hello\u{201d}"),
            [word("say"), TokenKind::Quote("hello".into())]
        );
        assert_eq!(kinds("Say 'hello"), [word("say"), TokenKind::UnclosedQuote]);
    }

    #[test]
    fn spans_are_byte_ranges_of_the_sentence() {
        let sentence = "Fétch the pick-up §";
        for token in tokenize(sentence) {
            assert!(sentence.get(token.span.start..token.span.end).is_some(), "{token:?}");
        }
        assert_eq!(kinds("pick-up"), [word("pick-up")]);
        assert_eq!(
            tokenize(sentence).last().map(|token| token.kind.clone()),
            Some(TokenKind::Other)
        );
    }
}

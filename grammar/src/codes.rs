//! The stable codes of the front end's diagnostics.
//!
//! A code names a kind of problem, so that tests, editors and the documentation can refer to
//! it while its wording improves. `E` codes are errors (the item they are in is not loaded),
//! `W` codes are warnings. docs/LANGUAGE.md explains each one; a test checks that every code
//! listed in [`ALL`] is documented there.
//!
//! Codes `E00xx` come from the command layer (words, braces, quotes), `E01xx` from the lexer,
//! `E02xx` from the production parser and `E03xx` from the `smem --add` parser.

/// A `{` that is never closed.
pub const UNCLOSED_BRACE: &str = "E0001";
/// A `"` that is never closed, outside a production body.
pub const UNTERMINATED_QUOTE: &str = "E0002";
/// A `|` in a production body that is never closed.
pub const UNTERMINATED_SYMBOL: &str = "E0003";
/// A `}` with no `{` before it.
pub const UNMATCHED_CLOSE_BRACE: &str = "E0004";
/// `sp` without a body in braces, or with extra words.
pub const MALFORMED_SP: &str = "E0005";
/// `smem --add` without a body in braces, or with extra words.
pub const MALFORMED_SMEM_ADD: &str = "E0006";
/// A backslash at the very end of the file.
pub const TRAILING_BACKSLASH: &str = "E0007";

/// A character that is not part of the rule language outside `|...|`.
pub const UNEXPECTED_CHARACTER: &str = "E0101";
/// A `"` documentation string that is never closed.
pub const UNTERMINATED_DOC_STRING: &str = "E0103";
/// An integer, float or identifier number too large (or a float too small) to be read.
pub const NUMBER_OUT_OF_RANGE: &str = "E0104";
/// A number with a sign or point but no digits, such as `-.`.
pub const MALFORMED_NUMBER: &str = "E0105";

/// A token where the grammar does not allow it.
pub const UNEXPECTED_TOKEN: &str = "E0201";
/// The conditions and the actions are not separated by `-->`.
pub const MISSING_ARROW: &str = "E0202";
/// The production body ends in the middle of a construct.
pub const UNEXPECTED_END: &str = "E0203";
/// The production body does not start with a name.
pub const MISSING_NAME: &str = "E0204";
/// The production name is a variable, a number or an identifier-like token.
pub const BAD_NAME: &str = "E0205";
/// A production with no conditions.
pub const NO_CONDITIONS: &str = "E0206";
/// A `:word` that is not a production flag.
pub const UNKNOWN_FLAG: &str = "E0207";
/// A documentation string after a flag, or a second one.
pub const MISPLACED_DOC_STRING: &str = "E0208";
/// A symbol such as `<s` or `s>` where a variable is needed.
pub const MALFORMED_VARIABLE: &str = "E0209";
/// A constant where a condition needs its identifier test.
pub const CONSTANT_IDENTIFIER_TEST: &str = "E0210";
/// An action `(<id>)` with no `^attribute value`.
pub const EMPTY_ACTION: &str = "E0211";
/// A variable or test inside `<< ... >>`.
pub const NON_CONSTANT_IN_DISJUNCTION: &str = "E0213";
/// A `{ ... }` conjunctive test inside another one.
pub const NESTED_CONJUNCTION: &str = "E0214";
/// A structured value `^a (state <x> ^b c)` that tests `state` or `impasse`.
pub const STRUCTURED_VALUE_WITH_GOAL_TEST: &str = "E0215";
/// A preference with no value before it, or a comma out of place, in an action.
pub const PREFERENCE_WITHOUT_VALUE: &str = "E0216";
/// The `&` preference, which Soar 9.6 does not have.
pub const AMPERSAND_PREFERENCE: &str = "E0217";
/// `(` and `{` nested deeper than [`crate::MAX_NESTING_DEPTH`] in a body.
pub const NESTING_TOO_DEEP: &str = "E0218";
/// An `smem --add` attribute that is not a constant.
pub const SMEM_ATTRIBUTE_NOT_CONSTANT: &str = "E0301";
/// An `smem --add` long-term identifier written badly (`@x`, `@ 5`, `@-5`).
pub const SMEM_BAD_LTI: &str = "E0302";

/// A symbol that starts with `<` or ends with `>`: usually a broken variable.
pub const SUSPICIOUS_SYMBOL: &str = "W0001";
/// A flag that Soar accepts and Tern ignores (`:explain`).
pub const IGNORED_FLAG: &str = "W0002";

/// Every code with a one-line summary, in order.
pub const ALL: &[(&str, &str)] = &[
    (UNCLOSED_BRACE, "a `{` is never closed"),
    (UNTERMINATED_QUOTE, "a `\"` word is never closed"),
    (UNTERMINATED_SYMBOL, "a `|` symbol is never closed"),
    (UNMATCHED_CLOSE_BRACE, "a `}` has no `{` before it"),
    (MALFORMED_SP, "`sp` needs exactly one body in braces"),
    (MALFORMED_SMEM_ADD, "`smem --add` needs exactly one body in braces"),
    (TRAILING_BACKSLASH, "a backslash at the end of the file"),
    (UNEXPECTED_CHARACTER, "a character outside the rule language"),
    (UNTERMINATED_DOC_STRING, "a documentation string is never closed"),
    (NUMBER_OUT_OF_RANGE, "a number too large or too small"),
    (MALFORMED_NUMBER, "a number without digits"),
    (UNEXPECTED_TOKEN, "a token the grammar does not allow there"),
    (MISSING_ARROW, "no `-->` between conditions and actions"),
    (UNEXPECTED_END, "the production ends too early"),
    (MISSING_NAME, "the production has no name"),
    (BAD_NAME, "the production name is not a symbol"),
    (NO_CONDITIONS, "the production has no conditions"),
    (UNKNOWN_FLAG, "an unknown production flag"),
    (MISPLACED_DOC_STRING, "a documentation string out of place"),
    (MALFORMED_VARIABLE, "a broken variable"),
    (CONSTANT_IDENTIFIER_TEST, "a constant as a condition's identifier"),
    (EMPTY_ACTION, "an action without attributes"),
    (NON_CONSTANT_IN_DISJUNCTION, "a non-constant inside `<< >>`"),
    (NESTED_CONJUNCTION, "a conjunctive test inside another"),
    (STRUCTURED_VALUE_WITH_GOAL_TEST, "a structured value that tests `state` or `impasse`"),
    (PREFERENCE_WITHOUT_VALUE, "a preference or comma without a value"),
    (AMPERSAND_PREFERENCE, "the `&` preference"),
    (NESTING_TOO_DEEP, "brackets nested too deep"),
    (SMEM_ATTRIBUTE_NOT_CONSTANT, "an `smem --add` attribute that is not a constant"),
    (SMEM_BAD_LTI, "a badly written long-term identifier in `smem --add`"),
    (SUSPICIOUS_SYMBOL, "a symbol that looks like a broken variable"),
    (IGNORED_FLAG, "a flag Tern accepts and ignores"),
];

//! The canonical printer: syntax tree to source text that reads back to the same tree.
//!
//! Learned chunks, `print RULE` and the round-trip tests all go through here, so the printer
//! prints every construct the tree can hold. It does not try to reproduce Soar's layout (Soar
//! rebuilds a rule from its network); it aims to be valid, stable and readable:
//!
//! * one condition or action per line, four spaces in; a condition or action longer than a
//!   line is broken before a `^` and continued under its first `^`;
//! * floats with C's `%f` (`3.250000`), as Soar prints them, unless that would lose
//!   precision, in which case the shortest text that reads back exactly;
//! * a symbol between bars (with `\|` and `\\` escapes) when it would otherwise read as
//!   something else (a variable, a number, an identifier, an operator) or holds characters
//!   outside a bare symbol; like Soar, also every short symbol that is not purely
//!   alphanumeric (`|-|`, `|a*b|`);
//! * program-made identifiers bare (`S1`), and the `:justification` flag as
//!   `:justification ;# not reloadable`, since a justification names working-memory
//!   identifiers and cannot be loaded back.

use std::fmt::{self, Write as _};

use crate::ast::*;
use crate::lexer::is_constituent;

/// Lines longer than this are broken before a `^`.
const LINE_WIDTH: usize = 96;

/// A float as Soar prints it (`%f`), or, when that loses precision, the shortest decimal
/// text that reads back to the same value.
pub fn format_float(value: f64) -> String {
    if value.is_nan() {
        return "nan".to_string();
    }
    if value.is_infinite() {
        return if value > 0.0 { "inf".to_string() } else { "-inf".to_string() };
    }
    let soar = format!("{value:.6}");
    if soar.parse::<f64>() == Ok(value) {
        return soar;
    }
    let mut exact = format!("{value}");
    if !exact.contains('.') {
        exact.push_str(".0");
    }
    exact
}

/// Whether a bare token with this text would read back as this symbol.
fn reads_as_bare_symbol(text: &str) -> bool {
    let bytes = text.as_bytes();
    if bytes.is_empty() || !bytes.iter().all(|&byte| is_constituent(byte)) || bytes[0] == b'@' {
        return false;
    }
    // Operators are read from whole runs.
    if matches!(
        text,
        "=" | "&" | "+" | "-" | "-->" | ">" | ">=" | ">>" | "<" | "<>" | "<=" | "<<" | "<=>"
    ) {
        return false;
    }
    // Variables.
    if bytes.len() >= 3 && bytes[0] == b'<' && bytes[bytes.len() - 1] == b'>' {
        return false;
    }
    // Integers (and the runs a float is extended from).
    let digits = text.strip_prefix(['+', '-']).unwrap_or(text);
    if digits.bytes().all(|byte| byte.is_ascii_digit()) {
        return false;
    }
    // Identifiers.
    if bytes.len() >= 2
        && bytes[0].is_ascii_alphabetic()
        && bytes[1..].iter().all(u8::is_ascii_digit)
    {
        return false;
    }
    // Soar bars every short symbol that is not alphanumeric; do the same, so printed rules
    // look like Soar's.
    if bytes.len() <= 3 && text != "*" && !bytes.iter().all(u8::is_ascii_alphanumeric) {
        return false;
    }
    true
}

/// A symbol as it must be written to read back as the same symbol: bare when it can be,
/// otherwise between bars.
pub fn format_symbol(text: &str) -> String {
    if reads_as_bare_symbol(text) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 2);
    out.push('|');
    let mut after_newline = false;
    for character in text.chars() {
        match character {
            '|' | '\\' => {
                out.push('\\');
                out.push(character);
            }
            // A line that starts with `sp {` would end the production body early when read
            // back (see `commands`); an escaped `s` reads as `s`.
            's' if after_newline => out.push_str("\\s"),
            _ => out.push(character),
        }
        after_newline = character == '\n' || (after_newline && matches!(character, ' ' | '\t'));
    }
    out.push('|');
    out
}

/// A documentation string with its quotes. Characters the command layer would act on inside
/// braces (`{ } | #`) are escaped along with `"` and `\`.
pub fn format_doc_string(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for character in text.chars() {
        if matches!(character, '"' | '\\' | '|' | '{' | '}' | '#') {
            out.push('\\');
        }
        out.push(character);
    }
    out.push('"');
    out
}

pub fn format_constant(constant: &Constant) -> String {
    match &constant.value {
        ConstantValue::Symbol(text) => format_symbol(text),
        ConstantValue::Integer(value) => value.to_string(),
        ConstantValue::Float(value) => format_float(*value),
    }
}

fn format_variable(variable: &Variable) -> String {
    format!("<{}>", variable.name)
}

fn format_identifier(identifier: &IdentifierRef) -> String {
    format!("{}{}", identifier.letter, identifier.number)
}

pub fn format_test(test: &Test) -> String {
    match test {
        Test::Variable(variable) => format_variable(variable),
        Test::Constant(constant) => format_constant(constant),
        Test::Identifier(identifier) => format_identifier(identifier),
        Test::Relation { relation, operand, .. } => {
            let operand = match operand {
                Operand::Variable(variable) => format_variable(variable),
                Operand::Constant(constant) => format_constant(constant),
                Operand::Identifier(identifier) => format_identifier(identifier),
            };
            format!("{} {operand}", relation.as_str())
        }
        Test::Unary { test, .. } => test.as_str().to_string(),
        Test::Disjunction { constants, .. } => {
            let mut out = String::from("<<");
            for constant in constants {
                out.push(' ');
                out.push_str(&format_constant(constant));
            }
            out.push_str(" >>");
            out
        }
        Test::Conjunction { tests, .. } => {
            let mut out = String::from("{");
            for inner in tests {
                out.push(' ');
                out.push_str(&format_test(inner));
            }
            out.push_str(" }");
            out
        }
    }
}

/// Joins the elements of a dot path. After an integer, `.` is written with a space before it
/// when the next element starts with `|`, `{` or `(`, which would otherwise extend the
/// integer into a float.
fn join_path(elements: impl Iterator<Item = (String, bool)>) -> String {
    let mut out = String::new();
    let mut previous_is_integer = false;
    for (index, (text, is_integer)) in elements.enumerate() {
        if index > 0 {
            let starts_bare = text.bytes().next().is_some_and(is_constituent);
            out.push_str(if previous_is_integer && !starts_bare { " ." } else { "." });
        }
        out.push_str(&text);
        previous_is_integer = is_integer;
    }
    out
}

fn is_integer_test(test: &Test) -> bool {
    matches!(test, Test::Constant(Constant { value: ConstantValue::Integer(_), .. }))
}

fn is_integer_rhs(value: &RhsValue) -> bool {
    matches!(value, RhsValue::Constant(Constant { value: ConstantValue::Integer(_), .. }))
}

fn format_attribute_test(attribute: &AttributeTest) -> String {
    let mut out = String::new();
    if attribute.negated {
        out.push('-');
    }
    out.push('^');
    out.push_str(&join_path(
        attribute.path.iter().map(|test| (format_test(test), is_integer_test(test))),
    ));
    for value in &attribute.values {
        out.push(' ');
        match &value.value {
            Value::Test(test) => out.push_str(&format_test(test)),
            Value::Structured { id, attributes, .. } => {
                out.push('(');
                let parts: Vec<String> = id
                    .iter()
                    .map(format_test)
                    .chain(attributes.iter().map(format_attribute_test))
                    .collect();
                out.push_str(&parts.join(" "));
                out.push(')');
            }
        }
        if value.acceptable {
            out.push_str(" +");
        }
    }
    out
}

/// Writes `head piece piece ... close` on one line, or broken before pieces and aligned
/// under the first piece when the line would be too long.
fn write_broken(out: &mut String, indent: usize, head: &str, pieces: &[String], close: &str) {
    let single_length =
        head.len() + pieces.iter().map(|piece| piece.len() + 1).sum::<usize>() + close.len();
    out.push_str(head);
    if indent + single_length <= LINE_WIDTH || pieces.len() < 2 {
        for piece in pieces {
            out.push(' ');
            out.push_str(piece);
        }
        out.push_str(close);
        return;
    }
    let continuation = indent + head.chars().count() + 1;
    let mut column = indent + head.chars().count();
    for (index, piece) in pieces.iter().enumerate() {
        if index > 0 && column + 1 + piece.len() > LINE_WIDTH {
            out.push('\n');
            out.push_str(&" ".repeat(continuation));
            column = continuation;
        } else {
            out.push(' ');
            column += 1;
        }
        out.push_str(piece);
        column += piece.chars().count();
    }
    out.push_str(close);
}

fn write_condition_block(out: &mut String, indent: usize, prefix: &str, block: &ConditionBlock) {
    let mut head = String::from(prefix);
    head.push('(');
    match block.goal_kind {
        Some(GoalKind::State) => head.push_str("state "),
        Some(GoalKind::Impasse) => head.push_str("impasse "),
        None => {}
    }
    head.push_str(&format_test(&block.id));
    let pieces: Vec<String> = block.attributes.iter().map(format_attribute_test).collect();
    write_broken(out, indent, &head, &pieces, ")");
}

/// Writes a condition starting at the current column, `indent`; continuation lines of
/// groups are indented to match.
fn write_condition(out: &mut String, indent: usize, condition: &Condition) {
    match condition {
        Condition::Positive(block) => write_condition_block(out, indent, "", block),
        Condition::Negative { block, .. } => write_condition_block(out, indent, "-", block),
        Condition::Group { negated, conditions, .. } => {
            let open = if *negated { "-{ " } else { "{ " };
            out.push_str(open);
            let inner_indent = indent + open.len();
            for (index, inner) in conditions.iter().enumerate() {
                if index > 0 {
                    out.push('\n');
                    out.push_str(&" ".repeat(inner_indent));
                }
                write_condition(out, inner_indent, inner);
            }
            out.push_str(" }");
        }
    }
}

/// Whether `text` is what the lexer makes of a letter-and-digits token: an upper-case letter
/// and a number without leading zeros.
fn is_canonical_identifier(text: &str) -> bool {
    let bytes = text.as_bytes();
    bytes.len() >= 2
        && bytes[0].is_ascii_uppercase()
        && bytes[1..].iter().all(u8::is_ascii_digit)
        && (bytes[1] != b'0' || bytes.len() == 2)
}

pub fn format_rhs_value(value: &RhsValue) -> String {
    match value {
        RhsValue::Variable(variable) => format_variable(variable),
        RhsValue::Constant(constant) => format_constant(constant),
        RhsValue::Identifier(identifier) => format_identifier(identifier),
        RhsValue::Call(call) => format_function_call(call),
    }
}

fn format_function_name(name: &Name) -> String {
    match name.text.as_str() {
        "+" | "-" | "@" => name.text.to_string(),
        text => format_symbol(text),
    }
}

pub fn format_function_call(call: &FunctionCall) -> String {
    let mut out = String::from("(");
    out.push_str(&format_function_name(&call.name));
    for argument in &call.args {
        out.push(' ');
        out.push_str(&format_rhs_value(argument));
    }
    out.push(')');
    out
}

fn format_rhs_attribute(attribute: &RhsAttribute) -> String {
    let mut out = String::from("^");
    out.push_str(&join_path(
        attribute.path.iter().map(|value| (format_rhs_value(value), is_integer_rhs(value))),
    ));
    for (index, item) in attribute.values.iter().enumerate() {
        out.push(' ');
        out.push_str(&format_rhs_value(&item.value));
        for preference in &item.preferences {
            out.push(' ');
            match &preference.preference {
                Preference::Acceptable => out.push('+'),
                Preference::Reject => out.push('-'),
                Preference::Require => out.push('!'),
                Preference::Prohibit => out.push('~'),
                Preference::Best => out.push('>'),
                Preference::Worst => out.push('<'),
                Preference::UnaryIndifferent => out.push('='),
                Preference::Better(value) => {
                    let _ = write!(out, "> {}", format_rhs_value(value));
                }
                Preference::Worse(value) => {
                    let _ = write!(out, "< {}", format_rhs_value(value));
                }
                Preference::BinaryIndifferent(value) => {
                    let _ = write!(out, "= {}", format_rhs_value(value));
                }
            }
        }
        // A unary `>`, `<` or `=` right before another value would read as binary.
        let ends_unary_binary_sign = matches!(
            item.preferences.last().map(|preference| &preference.preference),
            Some(Preference::Best | Preference::Worst | Preference::UnaryIndifferent)
        );
        if ends_unary_binary_sign && index + 1 < attribute.values.len() {
            out.push(',');
        }
    }
    out
}

fn write_action(out: &mut String, indent: usize, action: &Action) {
    match action {
        Action::Make(make) => {
            // An identifier-like symbol such as `S1` in the object position reads back as a
            // make action only when bare; between bars it would be a function name.
            let id = match &make.id {
                RhsValue::Constant(Constant { value: ConstantValue::Symbol(text), .. })
                    if is_canonical_identifier(text) =>
                {
                    text.to_string()
                }
                other => format_rhs_value(other),
            };
            let head = format!("({id}");
            let pieces: Vec<String> = make.attributes.iter().map(format_rhs_attribute).collect();
            write_broken(out, indent, &head, &pieces, ")");
        }
        Action::Call(call) => out.push_str(&format_function_call(call)),
    }
}

/// The column Soar's printer breaks a condition or action line before: a piece that would
/// reach it goes on the next line.
const SOAR_LINE_WIDTH: usize = 79;

/// Writes `head piece piece ... close` as Soar's printer lays out a condition or action:
/// broken before a piece that would reach `SOAR_LINE_WIDTH`, continuation lines indented
/// `continuation` columns.
fn write_soar_broken(
    out: &mut String,
    indent: usize,
    continuation: usize,
    head: &str,
    pieces: &[String],
    close: &str,
) {
    out.push_str(head);
    let mut column = indent + head.chars().count();
    for piece in pieces {
        let width = piece.chars().count();
        if column + 1 + width >= SOAR_LINE_WIDTH && column > continuation {
            out.push('\n');
            out.push_str(&" ".repeat(continuation));
            column = continuation;
        } else {
            out.push(' ');
            column += 1;
        }
        out.push_str(piece);
        column += width;
    }
    out.push_str(close);
}

/// A condition of a learned rule in Soar's layout, starting at column `indent`.
fn write_soar_condition(out: &mut String, indent: usize, condition: &Condition) {
    let block_head = |prefix: &str, block: &ConditionBlock| {
        let mut head = String::from(prefix);
        head.push('(');
        match block.goal_kind {
            Some(GoalKind::State) => head.push_str("state "),
            Some(GoalKind::Impasse) => head.push_str("impasse "),
            None => {}
        }
        head.push_str(&format_test(&block.id));
        head
    };
    match condition {
        Condition::Positive(block) | Condition::Negative { block, .. } => {
            let prefix = if matches!(condition, Condition::Negative { .. }) { "-" } else { "" };
            let pieces: Vec<String> = block.attributes.iter().map(format_attribute_test).collect();
            write_soar_broken(out, indent, indent + 6, &block_head(prefix, block), &pieces, ")");
        }
        Condition::Group { negated, conditions, .. } => {
            out.push_str(if *negated { "-{ " } else { "{ " });
            let inner_indent = indent + 3;
            for (index, inner) in conditions.iter().enumerate() {
                if index > 0 {
                    out.push('\n');
                    out.push_str(&" ".repeat(inner_indent));
                }
                write_soar_condition(out, inner_indent, inner);
            }
            out.push('}');
        }
    }
}

/// A learned rule (one with the `:chunk` flag) as Soar 9.6.3 prints one: conditions at four
/// columns, a conjunctive negation at three (`   -{ (<p1> ^block <b2>)`), the next lines of a
/// condition at ten and of an action at eleven, broken before the piece that would reach
/// column 79. User rules keep Tern's own layout (`print_production`).
fn print_learned_production(production: &Production) -> String {
    let mut out = String::from("sp {");
    out.push_str(&format_symbol(&production.name.text));
    out.push('\n');
    if let Some(doc) = &production.doc {
        out.push_str("    ");
        out.push_str(&format_doc_string(&doc.text));
        out.push('\n');
    }
    for flag in &production.flags {
        out.push_str("    ");
        out.push_str(flag.flag.as_str());
        out.push('\n');
    }
    for condition in &production.conditions {
        if matches!(condition, Condition::Group { .. }) {
            out.push_str("   ");
            write_soar_condition(&mut out, 3, condition);
        } else {
            out.push_str("    ");
            write_soar_condition(&mut out, 4, condition);
        }
        out.push('\n');
    }
    out.push_str("    -->\n");
    for action in &production.actions {
        out.push_str("    ");
        match action {
            Action::Make(make) => {
                let head = format!("({}", format_rhs_value(&make.id));
                let pieces: Vec<String> =
                    make.attributes.iter().map(format_rhs_attribute).collect();
                write_soar_broken(&mut out, 4, 11, &head, &pieces, ")");
            }
            Action::Call(call) => out.push_str(&format_function_call(call)),
        }
        out.push('\n');
    }
    out.push('}');
    out
}

/// A production as `sp {...}` text, without a trailing newline. A learned rule (`:chunk`) is
/// laid out as Soar prints it.
pub fn print_production(production: &Production) -> String {
    if production.flags.iter().any(|item| item.flag == Flag::Chunk) {
        return print_learned_production(production);
    }
    let mut out = String::from("sp {");
    out.push_str(&format_symbol(&production.name.text));
    out.push('\n');
    if let Some(doc) = &production.doc {
        out.push_str("    ");
        out.push_str(&format_doc_string(&doc.text));
        out.push('\n');
    }
    for flag in &production.flags {
        out.push_str("    ");
        out.push_str(flag.flag.as_str());
        if flag.flag == Flag::Justification {
            out.push_str(" ;# not reloadable");
        }
        out.push('\n');
    }
    for condition in &production.conditions {
        out.push_str("    ");
        write_condition(&mut out, 4, condition);
        out.push('\n');
    }
    out.push_str("    -->\n");
    for action in &production.actions {
        out.push_str("    ");
        write_action(&mut out, 4, action);
        out.push('\n');
    }
    out.push('}');
    out
}

/// A command word as it must be written to read back with the same text and quoting.
pub fn format_word(word: &Word) -> String {
    match word.quoting {
        Quoting::Braces => format!("{{{}}}", word.text),
        Quoting::Quotes => {
            let mut out = String::from("\"");
            escape_word_text(&mut out, &word.text, false);
            out.push('"');
            out
        }
        Quoting::Bare => {
            let mut out = String::new();
            escape_word_text(&mut out, &word.text, true);
            out
        }
    }
}

fn escape_word_text(out: &mut String, text: &str, bare: bool) {
    for (index, character) in text.chars().enumerate() {
        match character {
            '\\' => out.push_str("\\\\"),
            '"' if !bare || index == 0 => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            '\u{7}' => out.push_str("\\a"),
            '\u{8}' => out.push_str("\\b"),
            '\u{b}' => out.push_str("\\v"),
            '\u{c}' => out.push_str("\\f"),
            ' ' | ';' | '#' if bare => {
                out.push('\\');
                out.push(character);
            }
            '{' | '}' if bare && index == 0 => {
                out.push('\\');
                out.push(character);
            }
            _ => out.push(character),
        }
    }
}

pub fn print_command(command: &Command) -> String {
    let mut out = format_word(&command.name);
    for argument in &command.args {
        out.push(' ');
        out.push_str(&format_word(argument));
    }
    out
}

fn format_smem_node(node: &SmemNode) -> String {
    match node {
        SmemNode::Variable(variable) => format_variable(variable),
        SmemNode::Lti { number, .. } => format!("@{number}"),
    }
}

/// An `smem --add` command, one object per line, without a trailing newline.
pub fn print_smem_add(smem: &SmemAdd) -> String {
    let mut out = String::from("smem --add {\n");
    for object in &smem.objects {
        out.push_str("    ");
        let head = format!("({}", format_smem_node(&object.id));
        let pieces: Vec<String> = object
            .attributes
            .iter()
            .map(|attribute| {
                let mut piece = format!("^{}", format_constant(&attribute.attr));
                for value in &attribute.values {
                    piece.push(' ');
                    piece.push_str(&match value {
                        SmemValue::Constant(constant) => format_constant(constant),
                        SmemValue::Node(node) => format_smem_node(node),
                    });
                }
                piece
            })
            .collect();
        write_broken(&mut out, 4, &head, &pieces, ")");
        out.push('\n');
    }
    out.push('}');
    out
}

pub fn print_item(item: &Item) -> String {
    match item {
        Item::Production(production) => print_production(production),
        Item::SmemAdd(smem) => print_smem_add(smem),
        Item::Command(command) => print_command(command),
    }
}

/// A whole file: items in order, productions and `smem --add` blocks set off by blank
/// lines, commands one per line. Ends with a newline unless the file is empty.
pub fn print_source_file(file: &SourceFile) -> String {
    let mut out = String::new();
    let mut previous_was_command = false;
    for (index, item) in file.items.iter().enumerate() {
        let is_command = matches!(item, Item::Command(_));
        if index > 0 && !(is_command && previous_was_command) {
            out.push('\n');
        }
        out.push_str(&print_item(item));
        out.push('\n');
        previous_was_command = is_command;
    }
    out
}

macro_rules! display_with {
    ($type:ty, $function:expr) => {
        impl fmt::Display for $type {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&$function(self))
            }
        }
    };
}

display_with!(SourceFile, print_source_file);
display_with!(Item, print_item);
display_with!(Production, print_production);
display_with!(Command, print_command);
display_with!(SmemAdd, print_smem_add);
display_with!(Word, format_word);
display_with!(Test, format_test);
display_with!(Constant, format_constant);
display_with!(RhsValue, format_rhs_value);
display_with!(FunctionCall, format_function_call);
display_with!(AttributeTest, format_attribute_test);
display_with!(RhsAttribute, format_rhs_attribute);
display_with!(Condition, |condition: &Condition| {
    let mut out = String::new();
    write_condition(&mut out, 0, condition);
    out
});
display_with!(Action, |action: &Action| {
    let mut out = String::new();
    write_action(&mut out, 0, action);
    out
});

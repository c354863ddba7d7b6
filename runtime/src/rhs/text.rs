//! Output and string functions: `write`, `trace`, `log`, `crlf`, `concat`, `string`,
//! `strlen`, `trim`, `capitalize-symbol`, `make-constant-symbol` and `ifeq`.
//!
//! They all turn symbols into text the way `write` does (no bars, floats as `%f`), except
//! `string`, which keeps every digit of a float.

use tern_compiler::symbols::{Constant, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{LOG_CHANNELS, Outcome, RhsCall, RhsFunctions, format_float_round_trip};

pub(super) fn register(functions: &mut RhsFunctions) {
    functions.register_builtin("write", Arity::at_least(0), FunctionUse::ACTION, write);
    // Soar would crash on `(trace)` and `(log)`; Tern refuses them when the rule loads.
    functions.register_builtin("trace", Arity::at_least(1), FunctionUse::ACTION, trace);
    functions.register_builtin("log", Arity::at_least(1), FunctionUse::ACTION, log);
    functions.register_builtin("crlf", Arity::exactly(0), FunctionUse::VALUE, crlf);
    functions.register_builtin("concat", Arity::at_least(0), FunctionUse::EITHER, concat);
    functions.register_builtin("string", Arity::exactly(1), FunctionUse::VALUE, string);
    functions.register_builtin("strlen", Arity::exactly(1), FunctionUse::VALUE, strlen);
    functions.register_builtin("trim", Arity::exactly(1), FunctionUse::VALUE, trim);
    functions.register_builtin(
        "capitalize-symbol",
        Arity::exactly(1),
        FunctionUse::VALUE,
        capitalize_symbol,
    );
    functions.register_builtin(
        "make-constant-symbol",
        Arity::at_least(0),
        FunctionUse::VALUE,
        make_constant_symbol,
    );
    functions.register_builtin("ifeq", Arity::exactly(4), FunctionUse::VALUE, ifeq);
}

/// The plain text of every argument, concatenated.
fn joined(call: &RhsCall<'_>, args: &[Symbol]) -> String {
    let mut out = String::new();
    for &arg in args {
        call.write_text(&mut out, arg);
    }
    out
}

/// Writes the plain text of every argument, with no separators and no newline.
fn write(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    if call.effects.agent_writes {
        let text = joined(call, args);
        call.effects.output.push_str(&text);
    }
    Ok(None)
}

/// `(trace level args...)`: writes the arguments when that kernel trace setting is on.
fn trace(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    if !call.effects.agent_writes {
        return Ok(None);
    }
    let level = match call.symbols.constant(args[0]) {
        Some(&Constant::Int(level)) => usize::try_from(level).ok().filter(|&level| level <= 5),
        _ => None,
    };
    let Some(level) = level else {
        return Err(format!(
            "Error: First argument of agent's (trace) rhs-function must be an integer trace \
             level between 0 and 5.  {} is invalid.",
            call.display(args[0])
        ));
    };
    if call.effects.trace_settings[level] {
        let text = joined(call, &args[1..]);
        call.effects.output.push_str(&text);
    }
    Ok(None)
}

/// `(log channel args...)`: writes the arguments when that log channel is on.
fn log(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    if !call.effects.agent_writes {
        return Ok(None);
    }
    let channel = match call.symbols.constant(args[0]) {
        Some(&Constant::Int(channel)) => {
            usize::try_from(channel).ok().filter(|&channel| (1..=LOG_CHANNELS).contains(&channel))
        }
        _ => None,
    };
    let Some(channel) = channel else {
        return Err(format!(
            "Error: First argument of agent's (log) rhs-function must be an integer channel \
             number between 1 and {LOG_CHANNELS}.  {} is invalid.",
            call.display(args[0])
        ));
    };
    if call.effects.log_channels[channel - 1] {
        let text = joined(call, &args[1..]);
        call.effects.output.push_str(&text);
    }
    Ok(None)
}

/// A one-character string holding a newline.
fn crlf(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    Ok(Some(call.string("\n")))
}

/// The plain text of the arguments joined without separators, always a string (`(concat 4 2)`
/// is the string `42`).
fn concat(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let text = joined(call, args);
    Ok(Some(call.string(&text)))
}

/// Any symbol as a string; floats keep 17 significant digits rather than `%f`'s six decimals.
fn string(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let text = match call.symbols.constant(args[0]) {
        Some(&Constant::Float(value)) => format_float_round_trip(value),
        _ => call.text(args[0]),
    };
    Ok(Some(call.string(&text)))
}

/// The length in bytes of the argument's plain text, for any kind of symbol.
fn strlen(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let length = call.text(args[0]).len();
    Ok(Some(call.symbols.constants.transient().integer(i64::try_from(length).unwrap_or(i64::MAX))))
}

/// The string without leading and trailing spaces, tabs and newlines.
fn trim(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let Some(text) = call.symbols.str_of(args[0]) else {
        return Err(format!(
            "Error: non-symbol ({}) passed to 'trim' function.",
            call.display(args[0])
        ));
    };
    let trimmed = text.trim_matches([' ', '\t', '\n']).to_owned();
    Ok(Some(call.string(&trimmed)))
}

/// The string with its first byte upper-cased (ASCII only, as C's `toupper`).
fn capitalize_symbol(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let Some(text) = call.symbols.str_of(args[0]) else {
        return Err(format!(
            "Error: non-symbol ({}) passed to capitalize-symbol function.",
            call.display(args[0])
        ));
    };
    let mut capitalized = text.to_owned();
    if let Some(first) = capitalized.get_mut(0..1) {
        first.make_ascii_uppercase();
    }
    Ok(Some(call.string(&capitalized)))
}

/// A string that did not exist before: the prefix (`constant`, or the arguments' text) and the
/// next number of one counter shared by all prefixes. The number is always appended
/// (conformance case 11: `constant1 tag2 results3`).
fn make_constant_symbol(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let prefix = if args.is_empty() { "constant".to_owned() } else { joined(call, args) };
    loop {
        let counter = call.effects.constant_counter;
        call.effects.constant_counter = counter.wrapping_add(1);
        let name = format!("{prefix}{counter}");
        if call.symbols.constants.find_symbol(&name).is_none() {
            return Ok(Some(call.string(&name)));
        }
    }
}

/// `(ifeq a b then else)`: `then` if `a` and `b` are the same symbol (so `1` and `1.0`
/// differ), otherwise `else`.
fn ifeq(_call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    Ok(Some(if args[0] == args[1] { args[2] } else { args[3] }))
}

//! Functions that reach outside the rule: `halt`, `interrupt`, `wait`, `count`, `dc`,
//! `timestamp`, `accept` and `cmd`.
//!
//! None of them touches the world directly. Each records what it asks for in
//! [`Effects`](super::Effects), or reads through a source the embedding program put there, so
//! that tests never sleep, never read stdin and never depend on the clock.

use std::time::{SystemTime, UNIX_EPOCH};

use tern_compiler::symbols::{Constant, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions};

pub(super) fn register(functions: &mut RhsFunctions) {
    functions.register_builtin("halt", Arity::exactly(0), FunctionUse::ACTION, halt);
    functions.register_builtin("interrupt", Arity::exactly(0), FunctionUse::ACTION, interrupt);
    functions.register_builtin("wait", Arity::exactly(1), FunctionUse::ACTION, wait);
    functions.register_builtin("count", Arity::at_least(0), FunctionUse::ACTION, count);
    functions.register_builtin("dc", Arity::exactly(0), FunctionUse::VALUE, dc);
    functions.register_builtin("timestamp", Arity::exactly(0), FunctionUse::VALUE, timestamp);
    functions.register_builtin("accept", Arity::exactly(0), FunctionUse::VALUE, accept);
    functions.register_builtin("cmd", Arity::at_least(0), FunctionUse::EITHER, cmd);
}

/// Stops the agent at the end of the current phase; it cannot run again until `init`.
fn halt(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    call.effects.halt = true;
    Ok(None)
}

/// Stops the run at the end of the current phase; the agent can go on.
fn interrupt(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    call.effects.interrupt = true;
    Ok(None)
}

/// Records a wait of the given milliseconds (1 when the argument is not an integer, as in
/// Soar; nothing for a negative one) instead of sleeping.
fn wait(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let milliseconds = match call.symbols.constant(args[0]) {
        Some(&Constant::Int(value)) => u64::try_from(value).unwrap_or(0),
        _ => 1,
    };
    call.effects.wait_milliseconds = call.effects.wait_milliseconds.saturating_add(milliseconds);
    Ok(None)
}

/// Adds one to the counter named by each argument's plain text.
fn count(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    for &arg in args {
        let name = call.text(arg);
        let counter = call.effects.counters.entry(name).or_insert(0);
        *counter = counter.saturating_add(1);
    }
    Ok(None)
}

/// The number of decision phases run so far.
fn dc(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    let decisions = i64::try_from(call.decisions).unwrap_or(i64::MAX);
    Ok(Some(call.symbols.constants.transient().integer(decisions)))
}

/// The local time as a string, `YYYY-MM-DD HH:MM:SS.mmm`.
fn timestamp(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    let now = match &mut call.effects.clock {
        Some(clock) => clock(),
        None => SystemTime::now(),
    };
    let since_epoch_ms = match now.duration_since(UNIX_EPOCH) {
        Ok(after) => i64::try_from(after.as_millis()).unwrap_or(i64::MAX),
        Err(before) => -i64::try_from(before.duration().as_millis()).unwrap_or(i64::MAX),
    };
    let local_ms =
        since_epoch_ms.saturating_add(call.effects.utc_offset_seconds.saturating_mul(1000));
    let text = format_timestamp(local_ms);
    Ok(Some(call.string(&text)))
}

/// Milliseconds since 1970-01-01 00:00 as `YYYY-MM-DD HH:MM:SS.mmm`, in the proleptic
/// Gregorian calendar.
fn format_timestamp(milliseconds: i64) -> String {
    const MS_PER_DAY: i64 = 86_400_000;
    let days = milliseconds.div_euclid(MS_PER_DAY);
    let in_day = milliseconds.rem_euclid(MS_PER_DAY);
    let (year, month, day) = civil_from_days(days);
    let (hours, minutes) = (in_day / 3_600_000, in_day / 60_000 % 60);
    let (seconds, millis) = (in_day / 1000 % 60, in_day % 1000);
    format!("{year:04}-{month:02}-{day:02} {hours:02}:{minutes:02}:{seconds:02}.{millis:03}")
}

/// The calendar date of a day counted from 1970-01-01, by counting 400-year eras of 146,097
/// days from 0000-03-01, so that the leap day falls at the end of each counted year.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let shifted = days + 719_468;
    let era = shifted.div_euclid(146_097);
    let day_of_era = shifted.rem_euclid(146_097);
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    // Months are counted from March: 0 is March, 11 is February.
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_from_march + 2) / 5 + 1;
    let month = if month_from_march < 10 { month_from_march + 3 } else { month_from_march - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (year, month as u32, day as u32)
}

/// Reads lines from the input source until one holds a symbol and returns its first symbol;
/// nothing at the end of the input or when there is no input source.
fn accept(call: &mut RhsCall<'_>, _args: &[Symbol]) -> Outcome {
    loop {
        let Some(input) = &mut call.effects.accept_input else {
            return Ok(None);
        };
        let Some(line) = input() else {
            return Ok(None);
        };
        // As in Soar, a line whose first symbol is an integer too large to hold is skipped.
        if let Some(symbol) = first_token(&line).and_then(|token| intern_token(call, &token)) {
            return Ok(Some(symbol));
        }
    }
}

/// The characters Soar's text input reads as part of one symbol.
fn is_input_constituent(character: char) -> bool {
    character.is_ascii_alphanumeric() || matches!(character, '+' | '-' | '.' | '_')
}

/// The first symbol of a line of text input: a run of constituents, or a single other
/// character; `None` for a blank line.
fn first_token(line: &str) -> Option<String> {
    let rest = line.trim_start_matches(|c: char| c.is_ascii_whitespace() || c == '\x0b');
    let first = rest.chars().next()?;
    if !is_input_constituent(first) {
        return Some(first.to_string());
    }
    Some(rest.chars().take_while(|&c| is_input_constituent(c)).collect())
}

/// A token of text input as a symbol: an integer, a float, or else a string; `None` for an
/// integer out of range.
fn intern_token(call: &mut RhsCall<'_>, token: &str) -> Option<Symbol> {
    if looks_like_integer(token) {
        let value = token.parse::<i64>().ok()?;
        return Some(call.symbols.constants.transient().integer(value));
    }
    if looks_like_float(token)
        && let Ok(value) = token.parse::<f64>()
    {
        return Some(call.symbols.constants.transient().float(value));
    }
    Some(call.string(token))
}

fn without_sign(token: &str) -> &str {
    token.strip_prefix(['+', '-']).unwrap_or(token)
}

fn looks_like_integer(token: &str) -> bool {
    let digits = without_sign(token);
    !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
}

/// Digits with at most one decimal point and at least one digit, then an optional exponent.
fn looks_like_float(token: &str) -> bool {
    let body = without_sign(token);
    let (number, exponent) = match body.find(['e', 'E']) {
        Some(at) => (&body[..at], Some(&body[at + 1..])),
        None => (body, None),
    };
    let digits = number.bytes().filter(u8::is_ascii_digit).count();
    let points = number.bytes().filter(|&b| b == b'.').count();
    let number_ok = digits > 0 && points <= 1 && digits + points == number.len();
    let exponent_ok = exponent.is_none_or(looks_like_integer);
    number_ok && exponent_ok && (points == 1 || exponent.is_some())
}

/// Runs a command line made of the arguments' plain text, separated by spaces, and returns
/// its reply as a string. A command that fails is an error of the call.
fn cmd(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    if args.is_empty() {
        return Err("cmd should be followed by a command name".to_owned());
    }
    let line: Vec<String> = args.iter().map(|&arg| call.text(arg)).collect();
    let line = line.join(" ");
    let Some(hook) = &mut call.effects.command_hook else {
        return Err(format!(
            "Error: (cmd {line}) needs a command interpreter, and none is attached to this agent"
        ));
    };
    // Soar hands back a failed command's error text as the value; Tern reports it, so a
    // standalone `(cmd ...)` that fails is not silent.
    let reply = hook(&line)?;
    Ok(Some(call.string(&reply)))
}

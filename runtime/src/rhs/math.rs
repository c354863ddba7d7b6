//! Arithmetic: `+ - * / div mod`, `abs int float min max sqrt sin cos atan2`, with Soar's type
//! rules (integers stay integers until a float takes part; `/`, `sqrt`, `sin`, `cos` and
//! `atan2` always give a float; `div` and `mod` truncate toward zero, as C does) and C's lax
//! reading of numbers in strings for `int` and `float`.

use tern_compiler::symbols::{Constant, Number, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions};

pub(super) fn register(functions: &mut RhsFunctions) {
    functions.register_builtin("+", Arity::at_least(0), FunctionUse::VALUE, plus);
    functions.register_builtin("-", Arity::at_least(0), FunctionUse::VALUE, minus);
    functions.register_builtin("*", Arity::at_least(0), FunctionUse::VALUE, times);
    functions.register_builtin("/", Arity::at_least(0), FunctionUse::VALUE, divide);
    functions.register_builtin("div", Arity::exactly(2), FunctionUse::VALUE, div);
    functions.register_builtin("mod", Arity::exactly(2), FunctionUse::VALUE, modulo);
    functions.register_builtin("abs", Arity::exactly(1), FunctionUse::VALUE, abs);
    functions.register_builtin("int", Arity::exactly(1), FunctionUse::VALUE, int);
    functions.register_builtin("float", Arity::exactly(1), FunctionUse::VALUE, float);
    functions.register_builtin("min", Arity::at_least(0), FunctionUse::VALUE, min);
    functions.register_builtin("max", Arity::at_least(0), FunctionUse::VALUE, max);
    functions.register_builtin("sqrt", Arity::exactly(1), FunctionUse::VALUE, sqrt);
    functions.register_builtin("sin", Arity::exactly(1), FunctionUse::VALUE, sin);
    functions.register_builtin("cos", Arity::exactly(1), FunctionUse::VALUE, cos);
    functions.register_builtin("atan2", Arity::exactly(2), FunctionUse::VALUE, atan2);
}

/// The arguments as numbers, or the error Soar prints for the first that is not one.
/// The numbers of a call's arguments; inline, since a call has few (`(+ <v> 1)`).
fn numbers(
    call: &RhsCall<'_>,
    args: &[Symbol],
    name: &str,
) -> Result<smallvec::SmallVec<[Number; 4]>, String> {
    let mut values = smallvec::SmallVec::new();
    for &arg in args {
        match call.symbols.number(arg) {
            Some(value) => values.push(value),
            None => {
                return Err(format!(
                    "Error: non-number ({}) passed to {name} function",
                    call.display(arg)
                ));
            }
        }
    }
    Ok(values)
}

fn number(call: &mut RhsCall<'_>, number: Number) -> Outcome {
    Ok(Some(call.symbols.constants.transient().number(number)))
}

/// Folds with integer arithmetic until the first float, then with floats.
fn fold(
    values: &[Number],
    start: Number,
    int_op: fn(i64, i64) -> i64,
    float_op: fn(f64, f64) -> f64,
) -> Number {
    values.iter().fold(start, |acc, &value| match (acc, value) {
        (Number::Int(a), Number::Int(b)) => Number::Int(int_op(a, b)),
        (a, b) => Number::Float(float_op(a.as_f64(), b.as_f64())),
    })
}

fn plus(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = numbers(call, args, "+")?;
    number(call, fold(&values, Number::Int(0), i64::wrapping_add, |a, b| a + b))
}

fn times(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = numbers(call, args, "*")?;
    number(call, fold(&values, Number::Int(1), i64::wrapping_mul, |a, b| a * b))
}

fn minus(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = numbers(call, args, "-")?;
    match values.as_slice() {
        [] => Err("Error: '-' function called with no arguments".to_owned()),
        [Number::Int(value)] => number(call, Number::Int(value.wrapping_neg())),
        [Number::Float(value)] => number(call, Number::Float(-value)),
        [first, rest @ ..] => number(call, fold(rest, *first, i64::wrapping_sub, |a, b| a - b)),
    }
}

fn divide(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = numbers(call, args, "/")?;
    let zero = || "Error: attempt to divide ('/') by zero.".to_owned();
    match values.as_slice() {
        [] => Err("Error: '/' function called with no arguments".to_owned()),
        [only] => {
            let value = only.as_f64();
            if value == 0.0 {
                return Err(zero());
            }
            number(call, Number::Float(1.0 / value))
        }
        [first, rest @ ..] => {
            let mut result = first.as_f64();
            for value in rest {
                let value = value.as_f64();
                if value == 0.0 {
                    return Err(zero());
                }
                result /= value;
            }
            number(call, Number::Float(result))
        }
    }
}

fn integers(call: &RhsCall<'_>, args: &[Symbol], name: &str) -> Result<(i64, i64), String> {
    let integer = |arg: Symbol| match call.symbols.number(arg) {
        Some(Number::Int(value)) => Ok(value),
        _ => Err(format!("Error: non-integer ({}) passed to {name} function", call.display(arg))),
    };
    Ok((integer(args[0])?, integer(args[1])?))
}

fn div(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let (a, b) = integers(call, args, "div")?;
    if b == 0 {
        return Err("Error: attempt to divide ('div') by zero.".to_owned());
    }
    number(call, Number::Int(a.wrapping_div(b)))
}

fn modulo(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let (a, b) = integers(call, args, "mod")?;
    if b == 0 {
        return Err("Error: attempt to divide ('mod') by zero.".to_owned());
    }
    number(call, Number::Int(a.wrapping_rem(b)))
}

/// The one argument of `abs`, `sqrt`, `sin` or `cos` as a number.
fn numeric_argument(call: &RhsCall<'_>, arg: Symbol, name: &str) -> Result<Number, String> {
    call.symbols.number(arg).ok_or_else(|| {
        format!("Error: '{name}' function called with non-numeric argument {}", call.display(arg))
    })
}

/// The absolute value, of the argument's kind.
fn abs(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let value = match numeric_argument(call, args[0], "abs")? {
        Number::Int(value) => Number::Int(value.wrapping_abs()),
        Number::Float(value) => Number::Float(value.abs()),
    };
    number(call, value)
}

fn float_function(
    call: &mut RhsCall<'_>,
    args: &[Symbol],
    name: &str,
    f: fn(f64) -> f64,
) -> Outcome {
    let value = numeric_argument(call, args[0], name)?.as_f64();
    number(call, Number::Float(f(value)))
}

/// The square root; a negative argument gives NaN, not an error.
fn sqrt(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    float_function(call, args, "sqrt", f64::sqrt)
}

/// The sine of an angle in radians.
fn sin(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    float_function(call, args, "sin", f64::sin)
}

/// The cosine of an angle in radians.
fn cos(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    float_function(call, args, "cos", f64::cos)
}

/// `(atan2 y x)`: the angle of the point (x, y) in radians.
fn atan2(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let mut values = [0.0; 2];
    for (value, &arg) in values.iter_mut().zip(args) {
        *value = call
            .symbols
            .number(arg)
            .ok_or_else(|| format!("Error: non-number ({}) passed to atan2", call.display(arg)))?
            .as_f64();
    }
    number(call, Number::Float(values[0].atan2(values[1])))
}

/// The smallest (or largest) argument: an integer while all are integers, otherwise the
/// winner as a float. No arguments give the integer 0.
fn extreme(
    call: &mut RhsCall<'_>,
    args: &[Symbol],
    name: &str,
    wanted: std::cmp::Ordering,
) -> Outcome {
    let values = numbers(call, args, name)?;
    let Some((&first, rest)) = values.split_first() else {
        return number(call, Number::Int(0));
    };
    let mut best = first;
    for &value in rest {
        if value.compare(best) == Some(wanted) {
            best = value;
        }
    }
    let any_float = values.iter().any(|value| matches!(value, Number::Float(_)));
    let best = if any_float { Number::Float(best.as_f64()) } else { best };
    number(call, best)
}

fn min(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    extreme(call, args, "min", std::cmp::Ordering::Less)
}

fn max(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    extreme(call, args, "max", std::cmp::Ordering::Greater)
}

/// An integer: itself, a float truncated toward zero, or a string read as C's `strtol` reads
/// it (leading blanks, a sign, the digits that follow; `abc` is 0).
fn int(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let value = match call.symbols.constant(args[0]) {
        Some(&Constant::Int(value)) => value,
        Some(&Constant::Float(value)) => value.trunc() as i64,
        Some(Constant::Str(text)) => parse_integer_prefix(text).ok_or_else(|| {
            format!("Error: bad integer ({}) given to 'int' RHS function", call.display(args[0]))
        })?,
        None => {
            return Err(format!(
                "Error: identifier ({}) passed to 'int' RHS function.",
                call.display(args[0])
            ));
        }
    };
    number(call, Number::Int(value))
}

/// A float: itself, an integer converted, or a string read as C's `strtod` reads it (leading
/// blanks, a decimal number, `inf` or `nan`; `abc` is 0.0).
fn float(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let value = match call.symbols.constant(args[0]) {
        Some(&Constant::Float(value)) => value,
        Some(&Constant::Int(value)) => value as f64,
        Some(Constant::Str(text)) => parse_float_prefix(text).ok_or_else(|| {
            format!("Error: bad float ({}) given to 'float' RHS function", call.display(args[0]))
        })?,
        None => {
            return Err(format!(
                "Error: identifier ({}) passed to 'float' RHS function.",
                call.display(args[0])
            ));
        }
    };
    number(call, Number::Float(value))
}

/// C's white space, as `isspace` sees it.
fn skip_c_space(text: &str) -> &str {
    text.trim_start_matches([' ', '\t', '\n', '\x0b', '\x0c', '\r'])
}

/// The sign and the rest of the text.
fn split_sign(text: &str) -> (bool, &str) {
    match text.as_bytes().first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    }
}

/// The leading integer of `text` as `strtol(text, NULL, 10)` reads it: 0 when there is none,
/// `None` when it is out of range.
pub(super) fn parse_integer_prefix(text: &str) -> Option<i64> {
    let (negative, rest) = split_sign(skip_c_space(text));
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return Some(0);
    }
    let digits = &rest[..digits];
    let signed = if negative { format!("-{digits}") } else { digits.to_owned() };
    signed.parse::<i64>().ok()
}

/// The leading float of `text` as `strtod(text, NULL)` reads it: 0.0 when there is none,
/// `None` when it overflows or underflows. Hexadecimal floats are not read (they give 0.0).
pub(super) fn parse_float_prefix(text: &str) -> Option<f64> {
    let (negative, rest) = split_sign(skip_c_space(text));
    let sign = if negative { -1.0 } else { 1.0 };
    let lower = rest.get(..8).unwrap_or(rest).to_ascii_lowercase();
    if lower.starts_with("inf") {
        return Some(sign * f64::INFINITY);
    }
    if lower.starts_with("nan") {
        return Some(sign * f64::NAN);
    }
    let bytes = rest.as_bytes();
    let mut end = bytes.iter().take_while(|b| b.is_ascii_digit()).count();
    let mut mantissa_digits = end;
    if bytes.get(end) == Some(&b'.') {
        let fraction = bytes[end + 1..].iter().take_while(|b| b.is_ascii_digit()).count();
        mantissa_digits += fraction;
        end += 1 + fraction;
    }
    if mantissa_digits == 0 {
        return Some(0.0);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut at = end + 1;
        if matches!(bytes.get(at), Some(b'+' | b'-')) {
            at += 1;
        }
        let exponent_digits =
            bytes[at.min(bytes.len())..].iter().take_while(|b| b.is_ascii_digit()).count();
        if exponent_digits > 0 {
            end = at + exponent_digits;
        }
    }
    let number = &rest[..end];
    let value: f64 = number.parse().ok()?;
    let nonzero_digits =
        number.bytes().take_while(|&b| b != b'e' && b != b'E').any(|b| (b'1'..=b'9').contains(&b));
    let overflowed = value.is_infinite();
    let underflowed = nonzero_digits && (value == 0.0 || value.is_subnormal());
    if overflowed || underflowed {
        return None;
    }
    Some(sign * value)
}

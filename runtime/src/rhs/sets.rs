//! Functions that read working memory: `size`, `sum` and `product` over an identifier's WMEs,
//! and the set statistics `set-count`, `set-sum`, `set-multiply`, `set-min`, `set-max`,
//! `set-range`, `set-mean` and `set-stdev` over the values of a (possibly nested)
//! multi-valued attribute.
//!
//! They see what Soar keeps in slots (see [`RhsCall::slots`]): no acceptable preferences and
//! none of a state's impasse WMEs.

use tern_compiler::symbols::{Constant, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions, SlotWmes};

pub(super) fn register(functions: &mut RhsFunctions) {
    functions.register_builtin("size", Arity::exactly(1), FunctionUse::VALUE, size);
    functions.register_builtin("sum", Arity::exactly(1), FunctionUse::VALUE, sum);
    functions.register_builtin("product", Arity::exactly(1), FunctionUse::VALUE, product);
    // Soar would crash on a set function without arguments; Tern refuses it when the rule
    // loads.
    let sets: [(&str, super::Builtin); 8] = [
        ("set-count", set_count),
        ("set-sum", set_sum),
        ("set-multiply", set_multiply),
        ("set-min", set_min),
        ("set-max", set_max),
        ("set-range", set_range),
        ("set-mean", set_mean),
        ("set-stdev", set_stdev),
    ];
    for (name, function) in sets {
        functions.register_builtin(name, Arity::at_least(1), FunctionUse::VALUE, function);
    }
}

/// The values of every WME in the identifier's slots, or Soar's error for a non-identifier.
fn slot_values(call: &RhsCall<'_>, arg: Symbol, name: &str) -> Result<Vec<Symbol>, String> {
    if !arg.is_identifier() {
        return Err(format!("Error: non-symbol ({}) passed to {name} function", call.display(arg)));
    }
    let slots = call.slots(arg, SlotWmes::SlotsOnly);
    Ok(slots.into_iter().flat_map(|slot| slot.wmes).map(|wme| wme.value).collect())
}

/// The number of WMEs on the identifier, all attributes and values together.
fn size(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let count = slot_values(call, args[0], "size")?.len();
    Ok(Some(call.symbols.constants.transient().integer(i64::try_from(count).unwrap_or(i64::MAX))))
}

/// The integer values on the identifier, each cut to 32 bits, as Soar's `int` arithmetic
/// reads them. Values that are not integers are skipped (Soar reads garbage for them).
fn int32_values(call: &RhsCall<'_>, arg: Symbol, name: &str) -> Result<Vec<i32>, String> {
    let values = slot_values(call, arg, name)?;
    Ok(values
        .into_iter()
        .filter_map(|value| match call.symbols.constant(value) {
            Some(&Constant::Int(value)) => Some(value as i32),
            _ => None,
        })
        .collect())
}

/// The sum of the integer values on the identifier, in 32-bit arithmetic as in Soar.
fn sum(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let total = int32_values(call, args[0], "sum")?.into_iter().fold(0i32, i32::wrapping_add);
    Ok(Some(call.symbols.constants.transient().integer(i64::from(total))))
}

/// The product of the integer values on the identifier, in 32-bit arithmetic as in Soar.
fn product(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let total = int32_values(call, args[0], "product")?.into_iter().fold(1i32, i32::wrapping_mul);
    Ok(Some(call.symbols.constants.transient().integer(i64::from(total))))
}

/// The members of `(set-X <id> attr [attr2 [attr3]])`: the values of `<id> ^attr`, or of
/// `^attr2` on each of those, or of `^attr3` one level deeper. `Err` holds the string Soar
/// returns when the first argument is not an identifier.
fn members(call: &RhsCall<'_>, args: &[Symbol]) -> Result<Vec<Symbol>, &'static str> {
    let Some((&set, path)) = args.split_first() else {
        return Ok(Vec::new());
    };
    if !set.is_identifier() {
        return Err("|ERROR: First parameter needs to be an identifier.|");
    }
    let Some((&first, deeper)) = path.split_first() else {
        return Ok(Vec::new());
    };
    let mut level = call.values_of(set, first);
    for &attr in deeper.iter().take(2) {
        level = level.into_iter().flat_map(|value| call.values_of(value, attr)).collect();
    }
    Ok(level)
}

/// The numeric members, as floats.
fn numeric_members(call: &RhsCall<'_>, args: &[Symbol]) -> Result<Vec<f64>, &'static str> {
    let members = members(call, args)?;
    Ok(members
        .into_iter()
        .filter_map(|member| call.symbols.number(member))
        .map(|n| n.as_f64())
        .collect())
}

/// Returns Soar's error string, the string `NaN` when there are no numeric members, or the
/// float `statistic` computes from them.
fn statistic(call: &mut RhsCall<'_>, args: &[Symbol], compute: fn(&[f64]) -> f64) -> Outcome {
    let result = match numeric_members(call, args) {
        Err(error) => call.string(error),
        Ok(values) if values.is_empty() => call.string("NaN"),
        Ok(values) => call.symbols.constants.transient().float(compute(&values)),
    };
    Ok(Some(result))
}

/// The number of members, of any kind.
fn set_count(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let result = match members(call, args) {
        Err(error) => call.string(error),
        Ok(members) => call
            .symbols
            .constants
            .transient()
            .integer(i64::try_from(members.len()).unwrap_or(i64::MAX)),
    };
    Ok(Some(result))
}

fn set_sum(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, |values| values.iter().fold(0.0, |total, value| total + value))
}

fn set_multiply(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, |values| values.iter().fold(1.0, |total, value| total * value))
}

/// The smallest member, starting from the largest finite float as Soar does.
fn minimum(values: &[f64]) -> f64 {
    values.iter().fold(f64::MAX, |least, &value| if value < least { value } else { least })
}

/// The largest member, starting from the most negative finite float as Soar does.
fn maximum(values: &[f64]) -> f64 {
    values.iter().fold(-f64::MAX, |most, &value| if value > most { value } else { most })
}

fn set_min(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, minimum)
}

fn set_max(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, maximum)
}

fn set_range(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, |values| maximum(values) - minimum(values))
}

fn mean(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |total, value| total + value) / values.len() as f64
}

fn set_mean(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, mean)
}

/// The population standard deviation: the square root of the mean squared distance from
/// the mean.
fn set_stdev(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    statistic(call, args, |values| {
        let mean = mean(values);
        let squares =
            values.iter().fold(0.0, |total, value| total + (value - mean) * (value - mean));
        (squares / values.len() as f64).sqrt()
    })
}

//! The navigation and game helpers Soar inherited from TacAir-Soar, Quake-Soar and the
//! Michigan dice game: `round-off`, `round-off-heading`, `compute-heading`, `compute-range`,
//! `predict-x`, `predict-y`, `compute-closest-intercept` and `compute-dice-probability`.
//!
//! They are ported step by step, with Soar's truncations (arguments cut to integers first,
//! degrees truncated, `round-off` keeping only tenths of a float modulus) and its value of pi,
//! so that agents written for Soar compute the same numbers.

use tern_compiler::symbols::{Constant, Number, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions, SlotWmes};

/// The value of pi Soar's navigation functions use.
// The truncated value is Soar's, kept so that headings come out as Soar computes them.
#[allow(clippy::approx_constant)]
const PI: f64 = 3.141592653589;

/// The most dice `compute-dice-probability` takes; Soar has no limit, but its running time
/// grows with the square of the number of dice.
const MAX_DICE: i64 = 1000;

pub(super) fn register(functions: &mut RhsFunctions) {
    let four = Arity::exactly(4);
    functions.register_builtin("round-off", Arity::exactly(2), FunctionUse::VALUE, round_off);
    functions.register_builtin(
        "round-off-heading",
        Arity::exactly(2),
        FunctionUse::VALUE,
        round_off_heading,
    );
    functions.register_builtin("compute-heading", four, FunctionUse::VALUE, compute_heading);
    functions.register_builtin("compute-range", four, FunctionUse::VALUE, compute_range);
    functions.register_builtin("predict-x", four, FunctionUse::VALUE, predict_x);
    functions.register_builtin("predict-y", four, FunctionUse::VALUE, predict_y);
    functions.register_builtin(
        "compute-closest-intercept",
        four,
        FunctionUse::VALUE,
        compute_closest_intercept,
    );
    functions.register_builtin(
        "compute-dice-probability",
        four,
        FunctionUse::VALUE,
        compute_dice_probability,
    );
}

/// The rounded value of `(round-off n m)`, before `round-off-heading` bounds it.
enum Rounded {
    Int(i64),
    Float(f64),
}

/// Rounds `n` to the nearest multiple of `m`. With an integer `m`, `n` is truncated to an
/// integer first; with a float `m`, both are cut to tenths.
fn round_to_multiple(call: &RhsCall<'_>, args: &[Symbol], name: &str) -> Result<Rounded, String> {
    // As in Soar, a first argument that is not a number counts as 0.
    let n = call.symbols.number(args[0]).map_or(0.0, Number::as_f64);
    match call.symbols.constant(args[1]) {
        Some(&Constant::Int(0)) => Err(format!("Error: attempt to divide ('{name}') by zero.")),
        Some(&Constant::Int(m)) => {
            let n = n as i64;
            let offset = if n < 0 { n.wrapping_sub(m / 2) } else { n.wrapping_add(m / 2) };
            Ok(Rounded::Int(m.wrapping_mul(offset.wrapping_div(m))))
        }
        Some(&Constant::Float(m)) => {
            let n_tenths = (n * 10.0).trunc();
            let m_tenths = (m * 10.0).trunc();
            let half = (m_tenths / 2.0).trunc();
            let shifted = if n_tenths < 0.0 { n_tenths - half } else { n_tenths + half };
            let quotient = (shifted / m_tenths).trunc();
            Ok(Rounded::Float(m_tenths * quotient / 10.0))
        }
        _ => {
            Err(format!("Error: non-number ({}) passed to {name} function", call.display(args[1])))
        }
    }
}

/// `(round-off n m)`: n rounded to the nearest multiple of m (`(round-off 3.7 1)` is 3, since
/// n is truncated first).
fn round_off(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let value = match round_to_multiple(call, args, "round-off")? {
        Rounded::Int(value) => Number::Int(value),
        Rounded::Float(value) => Number::Float(value),
    };
    Ok(Some(call.symbols.constants.transient().number(value)))
}

/// An integer heading brought into (-180, 180].
fn bound_heading_int(heading: i64) -> i64 {
    let shifted = (i128::from(heading) + 179).rem_euclid(360) - 179;
    shifted as i64
}

/// A float heading brought into (-180, 180]; exact, like Soar's repeated adding of 360.
fn bound_heading_float(heading: f64) -> f64 {
    if !heading.is_finite() {
        return heading;
    }
    let mut bounded = heading % 360.0;
    if bounded <= -180.0 {
        bounded += 360.0;
    }
    if bounded > 180.0 {
        bounded -= 360.0;
    }
    bounded
}

/// `(round-off-heading n m)`: as `round-off`, then brought into (-180, 180].
fn round_off_heading(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let value = match round_to_multiple(call, args, "round-off-heading")? {
        Rounded::Int(value) => Number::Int(bound_heading_int(value)),
        Rounded::Float(value) => Number::Float(bound_heading_float(value)),
    };
    Ok(Some(call.symbols.constants.transient().number(value)))
}

/// The four numeric arguments, or Soar's error for the first that is not a number.
fn four_numbers(call: &RhsCall<'_>, args: &[Symbol], name: &str) -> Result<[Number; 4], String> {
    let mut values = [Number::Int(0); 4];
    for (value, &arg) in values.iter_mut().zip(args) {
        *value = call.symbols.number(arg).ok_or_else(|| {
            format!("Error: non-number ({}) passed to - {name}", call.display(arg))
        })?;
    }
    Ok(values)
}

/// A number truncated toward zero, as C's cast to `int64_t`.
fn truncated(value: Number) -> i64 {
    match value {
        Number::Int(value) => value,
        Number::Float(value) => value as i64,
    }
}

/// A direction in radians (counter-clockwise from east) as a Soar heading in radians
/// (clockwise from north, in (-pi, pi]).
fn soar_angle(radians: f64) -> f64 {
    let mut heading = radians - PI / 2.0;
    if heading < 0.0 {
        heading += PI * 2.0;
    }
    heading = PI * 2.0 - heading;
    if heading > PI {
        heading -= PI * 2.0;
    }
    heading
}

/// `(compute-heading x1 y1 x2 y2)`: the integer heading in degrees from the first point to the
/// second, 0 north and 90 east, in (-180, 180]. The coordinates are truncated first.
fn compute_heading(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let [x1, y1, x2, y2] = four_numbers(call, args, "compute-heading")?.map(truncated);
    let dx = x2 as f64 - x1 as f64;
    let dy = y2 as f64 - y1 as f64;
    let length = (dx * dx + dy * dy).sqrt();
    let (dx, dy) = if length < 0.01 { (1.0, 0.0) } else { (dx / length, dy / length) };
    let degrees = (soar_angle(dy.atan2(dx)) * 180.0 / PI) as i64;
    let mut bounded = degrees % 360;
    if bounded > 180 {
        bounded -= 360;
    }
    if bounded <= -180 {
        bounded += 360;
    }
    Ok(Some(call.symbols.constants.transient().integer(bounded)))
}

/// `(compute-range x1 y1 x2 y2)`: the distance between the points, truncated to an integer.
fn compute_range(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let [x1, y1, x2, y2] = four_numbers(call, args, "compute-range")?.map(Number::as_f64);
    let range = ((x1 - x2) * (x1 - x2) + (y1 - y2) * (y1 - y2)).sqrt();
    Ok(Some(call.symbols.constants.transient().integer(range as i64)))
}

/// The four integer arguments of `predict-x`/`predict-y`.
fn four_integers(call: &RhsCall<'_>, args: &[Symbol], name: &str) -> Result<[i64; 4], String> {
    let mut values = [0; 4];
    for (value, &arg) in values.iter_mut().zip(args) {
        *value = match call.symbols.constant(arg) {
            Some(&Constant::Int(integer)) => integer,
            _ => {
                return Err(format!(
                    "Error: non int({}) passed to {name} function.",
                    call.display(arg)
                ));
            }
        };
    }
    Ok(values)
}

/// Where a coordinate is after moving `speed * time` along `heading` (degrees, 0 north),
/// with `component` picking the sine (x) or cosine (y). The offset is rounded half away from
/// zero and cut to 32 bits, as Soar's `(int)round(...)`.
fn predict(values: [i64; 4], component: fn(f64) -> f64) -> i64 {
    let [start, heading, speed, time] = values;
    let radians = heading as f64 * PI / 180.0;
    let distance = speed.wrapping_mul(time) as f64;
    let offset = (distance * component(radians)).round() as i32;
    start.wrapping_add(i64::from(offset))
}

/// `(predict-x x heading speed time)`: the x coordinate after moving.
fn predict_x(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = four_integers(call, args, "predict-x")?;
    Ok(Some(call.symbols.constants.transient().integer(predict(values, f64::sin))))
}

/// `(predict-y y heading speed time)`: the y coordinate after moving.
fn predict_y(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let values = four_integers(call, args, "predict-y")?;
    Ok(Some(call.symbols.constants.transient().integer(predict(values, f64::cos))))
}

/// A point of `compute-closest-intercept`.
struct Point {
    x: i64,
    y: i64,
    id: String,
}

/// The compass bearing in degrees, [0, 360), from `start` to `end`.
fn bearing(start: (i64, i64), end: (i64, i64)) -> f64 {
    let dy = end.1.wrapping_sub(start.1) as f64;
    let dx = end.0.wrapping_sub(start.0) as f64;
    let degrees = 90.0 - dy.atan2(dx) * 180.0 / PI;
    if degrees < 0.0 { degrees + 360.0 } else { degrees }
}

/// The difference of two compass angles in degrees, [0, 180].
fn angle_difference(a: f64, b: f64) -> f64 {
    let difference = (a - b).abs();
    if difference > 180.0 { 360.0 - difference } else { difference }
}

/// The first value of `point ^name` as a truncated number.
fn coordinate(call: &RhsCall<'_>, point: Symbol, name: &str) -> Result<i64, String> {
    let attr = call.symbols.constants.find_symbol(name);
    let value = attr.and_then(|attr| call.values_of(point, attr).first().copied());
    let Some(value) = value else {
        return Err(format!(
            "Error: point ({}) passed to compute-closest-intercept function has no ^{name}",
            call.display(point)
        ));
    };
    call.symbols.number(value).map(truncated).ok_or_else(|| {
        format!(
            "Error: non-number ({}) passed to compute-closest-intercept function as ^{name} of {}",
            call.display(value),
            call.display(point)
        )
    })
}

/// Reads the points hanging from the identifier's first slot, each with `^x ^y ^id`.
fn points(call: &RhsCall<'_>, set: Symbol) -> Result<Vec<Point>, String> {
    let slots = call.slots(set, SlotWmes::SlotsOnly);
    let Some(slot) = slots.first() else {
        return Ok(Vec::new());
    };
    let mut points = Vec::with_capacity(slot.wmes.len());
    for wme in &slot.wmes {
        let point = wme.value;
        if !point.is_identifier() {
            return Err(format!(
                "Error: non-symbol ({}) passed to compute-closest-intercept function for a point",
                call.display(point)
            ));
        }
        let x = coordinate(call, point, "x")?;
        let y = coordinate(call, point, "y")?;
        let id = call.symbols.constants.find_symbol("id");
        let id = id.and_then(|id| call.values_of(point, id).first().copied());
        let Some(id) = id else {
            return Err(format!(
                "Error: point ({}) passed to compute-closest-intercept function has no ^id",
                call.display(point)
            ));
        };
        points.push(Point { x, y, id: call.text(id) });
    }
    Ok(points)
}

/// `(compute-closest-intercept x y heading <points>)`: the `^id` text of the point whose
/// bearing from (x, y) is closest to the heading; the first such point wins a tie, and
/// `no_valid_point` is returned when there are no points. The points are the values of the
/// identifier's first attribute, each an identifier with `^x ^y ^id`.
fn compute_closest_intercept(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let mut integers = [0i64; 3];
    for (value, &arg) in integers.iter_mut().zip(args) {
        *value = match call.symbols.constant(arg) {
            Some(&Constant::Int(integer)) => integer,
            _ => {
                return Err(format!(
                    "Error: non int ({}) passed to compute-closest-intercept function.",
                    call.display(arg)
                ));
            }
        };
    }
    let [x, y, heading] = integers;
    let set = args[3];
    if !set.is_identifier() {
        return Err(format!(
            "Error: non-symbol ({}) passed to compute-closest-intercept function for points",
            call.display(set)
        ));
    }
    let points = points(call, set)?;
    // Soar passes the heading through a C `int`.
    let heading = f64::from(heading as i32);
    let mut best: Option<(f64, &str)> = None;
    for point in &points {
        let difference = angle_difference(heading, bearing((x, y), (point.x, point.y)));
        if best.is_none_or(|(least, _)| difference < least) {
            best = Some((difference, &point.id));
        }
    }
    let id = best.map_or("no_valid_point", |(_, id)| id).to_owned();
    Ok(Some(call.string(&id)))
}

/// The comparisons `compute-dice-probability` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Predicate {
    Eq,
    Ne,
    Lt,
    Gt,
    Le,
    Ge,
}

/// Binomial coefficients `C(n, k)` for one `n`, from Pascal's triangle in wrapping 64-bit
/// arithmetic as Soar computes them.
fn pascal_row(n: i64) -> Vec<u64> {
    let n = usize::try_from(n).unwrap_or(0);
    let mut row = vec![0u64; n + 1];
    row[0] = 1;
    for i in 1..=n {
        row[i] = 1;
        for j in (1..i).rev() {
            row[j] = row[j].wrapping_add(row[j - 1]);
        }
    }
    row
}

/// The probability that exactly `count` of `dice` fair dice with `sides` sides show a given
/// face.
fn exactly(row: &[u64], dice: i64, sides: i64, count: i64) -> f64 {
    if dice < 0 || count < 0 || sides < 1 {
        return 0.0;
    }
    if dice == 0 {
        return if count == 0 { 1.0 } else { 0.0 };
    }
    if count > dice {
        return 0.0;
    }
    let sides = sides as f64;
    let p1kd = sides.powf(count as f64);
    let p2nkn = (sides - 1.0).powf((dice - count) as f64);
    let p2nkd = sides.powf((dice - count) as f64);
    let mut result = row[count as usize] as f64;
    result *= 1.0 / p1kd;
    result *= p2nkn / p2nkd;
    result
}

/// The probability that at least `count` of the dice show the face.
fn at_least(row: &[u64], dice: i64, sides: i64, count: i64) -> f64 {
    if dice < 0 || count < 0 || sides < 1 {
        return 0.0;
    }
    (count..=dice).fold(0.0, |total, k| total + exactly(row, dice, sides, k))
}

/// Probabilities this close to zero are zero.
fn zero_tolerance(value: f64) -> f64 {
    if value.abs() <= 0.00001 { 0.0 } else { value }
}

/// One integer argument of `compute-dice-probability`, truncated from a float if need be.
fn dice_number(call: &RhsCall<'_>, arg: Symbol, role: &str) -> Result<i64, String> {
    call.symbols.number(arg).map(truncated).ok_or_else(|| {
        format!(
            "Error: non-number ({}) passed as '{role}' to - compute-dice-probability",
            call.display(arg)
        )
    })
}

/// `(compute-dice-probability dice sides count predicate)`: the probability that the number
/// of `dice` fair `sides`-sided dice showing a given face compares to `count` as the predicate
/// (`eq ne lt gt le ge`) says, as a float.
fn compute_dice_probability(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let dice = dice_number(call, args[0], "dice")?;
    let sides = dice_number(call, args[1], "sides")?;
    let count = dice_number(call, args[2], "count")?;
    let Some(name) = call.symbols.str_of(args[3]) else {
        return Err(format!(
            "Error: non-string ({}) passed as 'pred' to - compute-dice-probability",
            call.display(args[3])
        ));
    };
    let predicate = match name {
        "eq" => Predicate::Eq,
        "ne" => Predicate::Ne,
        "lt" => Predicate::Lt,
        "gt" => Predicate::Gt,
        "le" => Predicate::Le,
        "ge" => Predicate::Ge,
        _ => {
            return Err(format!(
                "Error: invalid string ({}) passed as 'pred' to - compute-dice-probability",
                call.display(args[3])
            ));
        }
    };
    if dice > MAX_DICE {
        return Err(format!(
            "Error: more than {MAX_DICE} dice ({dice}) passed as 'dice' to - \
             compute-dice-probability"
        ));
    }
    let row = pascal_row(dice);
    let exact = || exactly(&row, dice, sides, count);
    let least = || at_least(&row, dice, sides, count);
    let probability = match predicate {
        Predicate::Eq if count < 0 || count > dice => 0.0,
        Predicate::Eq => zero_tolerance(exact()),
        Predicate::Ne if count < 0 || count > dice => 1.0,
        Predicate::Ne => zero_tolerance(1.0 - exact()),
        Predicate::Lt if count <= 0 => 0.0,
        Predicate::Lt if count > dice => 1.0,
        Predicate::Lt => zero_tolerance(1.0 - least()),
        Predicate::Gt if count < 0 => 1.0,
        Predicate::Gt if count >= dice => 0.0,
        Predicate::Gt => zero_tolerance(least() - exact()),
        Predicate::Le if count < 0 => 0.0,
        Predicate::Le if count >= dice => 1.0,
        Predicate::Le => zero_tolerance((1.0 - least()) + exact()),
        Predicate::Ge if count <= 0 => 1.0,
        Predicate::Ge if count > dice => 0.0,
        Predicate::Ge => zero_tolerance(least()),
    };
    Ok(Some(call.symbols.constants.transient().float(probability)))
}

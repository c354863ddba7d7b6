//! Tests of every RHS function, called through [`RhsFunctions::call`] with a real symbol table
//! and working memory, as the decision cycle calls them.

use std::time::{Duration, UNIX_EPOCH};

use tern_compiler::symbols::{Constant, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::*;

/// An argument, interned when the call is made.
#[derive(Debug, Clone, Copy)]
enum V<'a> {
    I(i64),
    F(f64),
    S(&'a str),
    Id(Symbol),
}

use V::{F, I, Id, S};

/// What a test needs to call functions: everything an agent would hand them.
struct Harness {
    functions: RhsFunctions,
    symbols: SymbolTable,
    memory: WorkingMemory,
    effects: Effects,
    decisions: u64,
}

impl Harness {
    fn new() -> Harness {
        Harness {
            functions: RhsFunctions::new(),
            symbols: SymbolTable::new(),
            memory: WorkingMemory::new(),
            effects: Effects::new(),
            decisions: 0,
        }
    }

    fn symbol(&mut self, value: V<'_>) -> Symbol {
        match value {
            I(value) => self.symbols.constants.integer(value),
            F(value) => self.symbols.constants.float(value),
            S(text) => self.symbols.constants.symbol(text),
            Id(symbol) => symbol,
        }
    }

    fn identifier(&mut self, letter: u8) -> Symbol {
        self.symbols.identifiers.make(letter, 1)
    }

    fn state(&mut self) -> Symbol {
        let state = self.identifier(b'S');
        self.symbols.identifiers.get_mut(state).unwrap().is_goal = true;
        state
    }

    fn add(&mut self, id: Symbol, attr: &str, value: V<'_>) {
        let attr = self.symbols.constants.symbol(attr);
        let value = self.symbol(value);
        self.memory.add(id, attr, value, false);
    }

    fn call_symbols(&mut self, name: &str, args: &[Symbol]) -> Outcome {
        let id = self.functions.lookup(name).unwrap_or_else(|| panic!("no function {name}"));
        let mut call = RhsCall {
            symbols: &mut self.symbols,
            memory: &self.memory,
            effects: &mut self.effects,
            decisions: self.decisions,
            level: 1,
            slot_order: None,
        };
        self.functions.call(id, &mut call, args)
    }

    fn call(&mut self, name: &str, args: &[V<'_>]) -> Outcome {
        let args: Vec<Symbol> = args.iter().map(|&arg| self.symbol(arg)).collect();
        self.call_symbols(name, &args)
    }

    /// The value of a call that must return one.
    fn value(&mut self, name: &str, args: &[V<'_>]) -> Symbol {
        match self.call(name, args) {
            Ok(Some(value)) => value,
            other => panic!("({name} {args:?}) gave {other:?}"),
        }
    }

    /// The error of a call that must fail.
    fn error(&mut self, name: &str, args: &[V<'_>]) -> String {
        match self.call(name, args) {
            Err(message) => message,
            other => panic!("({name} {args:?}) gave {other:?}, not an error"),
        }
    }

    /// The plain text of a value, as `write` prints it.
    fn text(&mut self, name: &str, args: &[V<'_>]) -> String {
        let value = self.value(name, args);
        self.plain(value)
    }

    fn plain(&mut self, symbol: Symbol) -> String {
        let call = RhsCall {
            symbols: &mut self.symbols,
            memory: &self.memory,
            effects: &mut self.effects,
            decisions: 0,
            level: 1,
            slot_order: None,
        };
        call.text(symbol)
    }

    fn display(&self, symbol: Symbol) -> String {
        self.symbols.display(symbol)
    }

    /// The kind and plain text of a value: `int 9`, `float 3.500000`, `string hello`, `id S1`.
    fn typed(&mut self, name: &str, args: &[V<'_>]) -> String {
        let value = self.value(name, args);
        let kind = match self.symbols.constant(value) {
            Some(Constant::Int(_)) => "int",
            Some(Constant::Float(_)) => "float",
            Some(Constant::Str(_)) => "string",
            None => "id",
        };
        format!("{kind} {}", self.plain(value))
    }

    /// Calls `write` and returns what it printed.
    fn written(&mut self, args: &[V<'_>]) -> String {
        assert_eq!(self.call("write", args), Ok(None));
        std::mem::take(&mut self.effects.output)
    }
}

// --- Conformance case 11: every value of its expected output. ---

#[test]
fn case_11_step_1_integer_arithmetic() {
    let mut a = Harness::new();
    assert_eq!(a.typed("+", &[I(2), I(3), I(4)]), "int 9");
    assert_eq!(a.typed("-", &[I(10), I(3), I(2)]), "int 5");
    assert_eq!(a.typed("-", &[I(5)]), "int -5");
    assert_eq!(a.typed("*", &[I(2), I(3), I(4)]), "int 24");
    let line = a.written(&[
        S("1: (+ 2 3 4)="),
        I(9),
        S(" (- 10 3 2)="),
        I(5),
        S(" (- 5)="),
        I(-5),
        S(" (* 2 3 4)="),
        I(24),
    ]);
    assert_eq!(line, "1: (+ 2 3 4)=9 (- 10 3 2)=5 (- 5)=-5 (* 2 3 4)=24");
}

#[test]
fn case_11_step_2_float_arithmetic() {
    let mut a = Harness::new();
    assert_eq!(a.typed("/", &[I(7), I(2)]), "float 3.500000");
    assert_eq!(a.typed("/", &[I(4)]), "float 0.250000");
    assert_eq!(a.typed("+", &[F(1.5), I(2)]), "float 3.500000");
    assert_eq!(a.typed("*", &[F(2.0), I(3)]), "float 6.000000");
    assert_eq!(a.typed("-", &[F(0.5), I(1)]), "float -0.500000");
}

#[test]
fn case_11_step_3_div_and_mod_truncate_toward_zero() {
    let mut a = Harness::new();
    assert_eq!(a.typed("div", &[I(17), I(5)]), "int 3");
    assert_eq!(a.typed("mod", &[I(17), I(5)]), "int 2");
    assert_eq!(a.typed("div", &[I(-17), I(5)]), "int -3");
    assert_eq!(a.typed("mod", &[I(-17), I(5)]), "int -2");
    assert_eq!(a.typed("div", &[I(17), I(-5)]), "int -3");
    assert_eq!(a.typed("mod", &[I(17), I(-5)]), "int 2");
    assert_eq!(a.typed("div", &[I(-17), I(-5)]), "int 3");
    assert_eq!(a.typed("mod", &[I(-17), I(-5)]), "int -2");
}

#[test]
fn case_11_step_4_conversions() {
    let mut a = Harness::new();
    assert_eq!(a.typed("abs", &[I(-7)]), "int 7");
    assert_eq!(a.typed("abs", &[F(-2.5)]), "float 2.500000");
    assert_eq!(a.typed("int", &[F(3.99)]), "int 3");
    assert_eq!(a.typed("int", &[F(-3.99)]), "int -3");
    assert_eq!(a.typed("int", &[S("42")]), "int 42");
    assert_eq!(a.typed("float", &[I(3)]), "float 3.000000");
    assert_eq!(a.typed("float", &[S("2.5")]), "float 2.500000");
}

#[test]
fn case_11_step_5_concat() {
    let mut a = Harness::new();
    for _ in 0..3 {
        a.identifier(b'R');
    }
    let r4 = a.identifier(b'R');
    let joined = a.value("concat", &[S("hello"), S(" "), S("world")]);
    assert_eq!(a.plain(joined), "hello world");
    assert_eq!(a.display(joined), "|hello world|");
    let numbers = a.value("concat", &[S("n"), I(42), S("-"), F(1.5)]);
    assert_eq!(a.plain(numbers), "n42-1.500000");
    assert_eq!(a.display(numbers), "|n42-1.500000|");
    let with_id = a.value("concat", &[S("id-"), Id(r4)]);
    assert_eq!(a.display(with_id), "id-R4");
    let line = a.written(&[S("5: "), Id(joined), S(", "), Id(numbers), S(", "), Id(with_id)]);
    assert_eq!(line, "5: hello world, n42-1.500000, id-R4");
}

#[test]
fn case_11_step_6_make_constant_symbol_uses_one_counter() {
    let mut a = Harness::new();
    a.symbol(S("results"));
    let g1 = a.value("make-constant-symbol", &[]);
    let g2 = a.value("make-constant-symbol", &[S("tag")]);
    let g3 = a.value("make-constant-symbol", &[S("results")]);
    let line = a.written(&[S("6: "), Id(g1), S(" "), Id(g2), S(" "), Id(g3)]);
    assert_eq!(line, "6: constant1 tag2 results3");
    assert_eq!(a.display(g1), "constant1");
    assert_eq!(a.effects.constant_counter, 4);
}

#[test]
fn case_11_step_7_nested_calls_and_write() {
    let mut a = Harness::new();
    let s1 = a.state();
    let product = a.value("*", &[I(2), I(3)]);
    let quotient = a.value("div", &[I(9), I(2)]);
    let remainder = a.value("mod", &[I(9), I(2)]);
    let absolute = a.value("abs", &[I(-4)]);
    let negated = a.value("-", &[Id(absolute)]);
    let nested = a.value("+", &[Id(product), Id(quotient), Id(remainder), Id(negated)]);
    assert_eq!(a.plain(nested), "7");
    let newline = a.value("crlf", &[]);
    let line = a.written(&[
        Id(newline),
        S("7: nested="),
        Id(nested),
        Id(newline),
        S("   a"),
        S("b"),
        I(1),
        F(2.0),
        S("c"),
        Id(newline),
        S("   state is "),
        Id(s1),
    ]);
    assert_eq!(line, "\n7: nested=7\n   ab12.000000c\n   state is S1");
}

#[test]
fn case_11_steps_8_to_10_stored_values() {
    let mut a = Harness::new();
    let series: Vec<String> = (0..3).map(|k| a.typed("+", &[I(1), I(k)])).collect();
    assert_eq!(series, ["int 1", "int 2", "int 3"]);
    let three = a.value("float", &[I(3)]);
    let line = a.written(&[S("done, 3.0 is stored as "), Id(three)]);
    assert_eq!(line, "done, 3.0 is stored as 3.000000");
    assert_eq!(a.call("halt", &[]), Ok(None));
    assert!(a.effects.halt);
}

// --- Registration. ---

#[test]
fn every_function_of_soar_is_registered_with_its_usage() {
    let functions = RhsFunctions::new();
    let usage = |name: &str| {
        let id = functions.lookup(name).unwrap_or_else(|| panic!("{name} is not registered"));
        let signature = functions.signatures().signature(id);
        (signature.usage, signature.arity)
    };
    let actions = [
        "write",
        "trace",
        "log",
        "halt",
        "wait",
        "count",
        "dont-learn",
        "force-learn",
        "link-stm-to-ltm",
        "interrupt",
    ];
    for name in actions {
        assert_eq!(usage(name).0, FunctionUse::ACTION, "{name}");
    }
    for name in ["concat", "exec", "cmd"] {
        assert_eq!(usage(name).0, FunctionUse::EITHER, "{name}");
    }
    let values = [
        "crlf",
        "dc",
        "timestamp",
        "accept",
        "@",
        "capitalize-symbol",
        "make-constant-symbol",
        "strlen",
        "trim",
        "ifeq",
        "deep-copy",
        "string",
        "+",
        "-",
        "*",
        "/",
        "div",
        "mod",
        "min",
        "max",
        "abs",
        "sqrt",
        "sin",
        "cos",
        "int",
        "float",
        "atan2",
        "size",
        "sum",
        "product",
        "set-count",
        "set-sum",
        "set-multiply",
        "set-min",
        "set-max",
        "set-range",
        "set-mean",
        "set-stdev",
        "round-off",
        "round-off-heading",
        "compute-heading",
        "compute-range",
        "predict-x",
        "predict-y",
        "compute-closest-intercept",
        "compute-dice-probability",
        "rand-int",
        "rand-float",
    ];
    for name in values {
        assert_eq!(usage(name).0, FunctionUse::VALUE, "{name}");
    }
    assert_eq!(usage("ifeq").1, Arity::exactly(4));
    assert_eq!(usage("div").1, Arity::exactly(2));
    assert_eq!(usage("+").1, Arity::at_least(0));
    assert_eq!(usage("halt").1, Arity::exactly(0));
    assert_eq!(functions.lookup("succeeded"), functions.lookup("halt"));
    assert_eq!(functions.lookup("no-such-function"), None);
}

#[test]
fn a_call_with_the_wrong_number_of_arguments_is_refused() {
    let mut a = Harness::new();
    assert_eq!(
        a.error("div", &[I(1)]),
        "Error: function div called with 1 arguments (expected 2 arguments)"
    );
    assert_eq!(
        a.error("trace", &[]),
        "Error: function trace called with 0 arguments (expected at least 1 argument)"
    );
}

// --- Output and text. ---

#[test]
fn write_prints_plain_text_and_returns_nothing() {
    let mut a = Harness::new();
    assert_eq!(
        a.written(&[S("hello world"), S("|x|"), I(-3), F(1500.0)]),
        "hello world|x|-31500.000000"
    );
    a.effects.agent_writes = false;
    assert_eq!(a.written(&[S("silent")]), "");
}

#[test]
fn floats_print_as_c_fixed_point() {
    assert_eq!(format_float_fixed(3.25), "3.250000");
    assert_eq!(format_float_fixed(0.0078125), "0.007812");
    assert_eq!(format_float_fixed(1e-7), "0.000000");
    assert_eq!(format_float_fixed(f64::NAN), "nan");
    assert_eq!(format_float_fixed(-f64::NAN), "-nan");
    assert_eq!(format_float_fixed(f64::NEG_INFINITY), "-inf");
    let mut a = Harness::new();
    assert_eq!(a.text("+", &[F(1.23456789), I(0)]), "1.234568");
}

#[test]
fn trace_writes_only_when_its_level_is_traced() {
    let mut a = Harness::new();
    assert_eq!(a.call("trace", &[I(1), S("decisions "), I(1)]), Ok(None));
    assert_eq!(std::mem::take(&mut a.effects.output), "decisions 1");
    assert_eq!(a.call("trace", &[I(2), S("phases")]), Ok(None));
    assert_eq!(a.call("trace", &[I(0), S("never")]), Ok(None));
    assert_eq!(a.effects.output, "");
    a.effects.trace_settings[2] = true;
    assert_eq!(a.call("trace", &[I(2), S("phases")]), Ok(None));
    assert_eq!(a.effects.output, "phases");
    let expected = "Error: First argument of agent's (trace) rhs-function must be an integer \
                    trace level between 0 and 5.  6 is invalid.";
    assert_eq!(a.error("trace", &[I(6), S("x")]), expected);
    let expected = "Error: First argument of agent's (trace) rhs-function must be an integer \
                    trace level between 0 and 5.  |1| is invalid.";
    assert_eq!(a.error("trace", &[S("1")]), expected);
}

#[test]
fn log_writes_only_on_enabled_channels() {
    let mut a = Harness::new();
    assert_eq!(a.call("log", &[I(3), S("off")]), Ok(None));
    assert_eq!(a.effects.output, "");
    a.effects.log_channels[2] = true;
    assert_eq!(a.call("log", &[I(3), S("on "), F(0.5)]), Ok(None));
    assert_eq!(a.effects.output, "on 0.500000");
    let expected = "Error: First argument of agent's (log) rhs-function must be an integer \
                    channel number between 1 and 100.  0 is invalid.";
    assert_eq!(a.error("log", &[I(0)]), expected);
    let expected = "Error: First argument of agent's (log) rhs-function must be an integer \
                    channel number between 1 and 100.  101 is invalid.";
    assert_eq!(a.error("log", &[I(101)]), expected);
}

#[test]
fn crlf_is_a_newline_string() {
    let mut a = Harness::new();
    assert_eq!(a.typed("crlf", &[]), "string \n");
}

#[test]
fn concat_always_makes_a_string() {
    let mut a = Harness::new();
    let value = a.value("concat", &[I(4), I(2)]);
    assert_eq!(a.display(value), "|42|");
    assert_eq!(a.typed("concat", &[]), "string ");
    assert_eq!(a.typed("concat", &[F(0.1), S("x")]), "string 0.100000x");
}

#[test]
fn string_keeps_every_digit_of_a_float() {
    let mut a = Harness::new();
    assert_eq!(a.typed("string", &[F(0.1)]), "string 0.10000000000000001");
    assert_eq!(a.typed("string", &[F(3.0)]), "string 3");
    assert_eq!(a.typed("string", &[F(1e20)]), "string 1e+20");
    assert_eq!(a.typed("string", &[F(1e-5)]), "string 1.0000000000000001e-05");
    assert_eq!(a.typed("string", &[F(1.5e-5)]), "string 1.5e-05");
    assert_eq!(a.typed("string", &[I(-12)]), "string -12");
    assert_eq!(a.typed("string", &[S("abc")]), "string abc");
    let s1 = a.state();
    assert_eq!(a.typed("string", &[Id(s1)]), "string S1");
    assert_eq!(format_float_round_trip(123.456), "123.456");
    assert_eq!(format_float_round_trip(-0.5), "-0.5");
}

#[test]
fn strlen_measures_plain_text_of_any_symbol() {
    let mut a = Harness::new();
    assert_eq!(a.typed("strlen", &[S("abc")]), "int 3");
    assert_eq!(a.typed("strlen", &[F(3.5)]), "int 8");
    assert_eq!(a.typed("strlen", &[I(-10)]), "int 3");
    let s1 = a.state();
    assert_eq!(a.typed("strlen", &[Id(s1)]), "int 2");
    assert_eq!(a.typed("strlen", &[S("")]), "int 0");
}

#[test]
fn trim_removes_spaces_tabs_and_newlines_only() {
    let mut a = Harness::new();
    assert_eq!(a.typed("trim", &[S(" \t hi there\n")]), "string hi there");
    assert_eq!(a.typed("trim", &[S("\rx\r")]), "string \rx\r");
    assert_eq!(a.typed("trim", &[S(" \n ")]), "string ");
    assert_eq!(a.error("trim", &[I(5)]), "Error: non-symbol (5) passed to 'trim' function.");
}

#[test]
fn capitalize_symbol_raises_the_first_letter() {
    let mut a = Harness::new();
    assert_eq!(a.typed("capitalize-symbol", &[S("hello world")]), "string Hello world");
    assert_eq!(a.typed("capitalize-symbol", &[S("éclair")]), "string éclair");
    assert_eq!(a.typed("capitalize-symbol", &[S("")]), "string ");
    assert_eq!(
        a.error("capitalize-symbol", &[F(1.5)]),
        "Error: non-symbol (1.500000) passed to capitalize-symbol function."
    );
}

#[test]
fn make_constant_symbol_skips_names_that_exist() {
    let mut a = Harness::new();
    a.symbol(S("constant1"));
    a.symbol(S("constant2"));
    assert_eq!(a.typed("make-constant-symbol", &[]), "string constant3");
    assert_eq!(a.typed("make-constant-symbol", &[S("a"), I(1), S("-")]), "string a1-4");
    assert_eq!(a.typed("make-constant-symbol", &[]), "string constant5");
}

#[test]
fn ifeq_compares_symbols_exactly() {
    let mut a = Harness::new();
    assert_eq!(a.typed("ifeq", &[I(1), I(1), S("yes"), S("no")]), "string yes");
    assert_eq!(a.typed("ifeq", &[I(1), F(1.0), S("yes"), S("no")]), "string no");
    let s1 = a.state();
    let other = a.identifier(b'X');
    assert_eq!(a.typed("ifeq", &[Id(s1), Id(s1), Id(s1), I(0)]), "id S1");
    assert_eq!(a.typed("ifeq", &[Id(s1), Id(other), I(0), Id(other)]), "id X1");
}

// --- Control. ---

#[test]
fn interrupt_and_halt_set_their_flags() {
    let mut a = Harness::new();
    assert_eq!(a.call("interrupt", &[]), Ok(None));
    assert!(a.effects.interrupt);
    assert!(!a.effects.halt);
}

#[test]
fn wait_records_milliseconds_without_sleeping() {
    let mut a = Harness::new();
    assert_eq!(a.call("wait", &[I(250)]), Ok(None));
    assert_eq!(a.call("wait", &[S("soon")]), Ok(None));
    assert_eq!(a.call("wait", &[F(100.0)]), Ok(None));
    assert_eq!(a.call("wait", &[I(-5)]), Ok(None));
    assert_eq!(a.effects.wait_milliseconds, 252);
}

#[test]
fn count_increments_named_counters() {
    let mut a = Harness::new();
    assert_eq!(a.call("count", &[S("hits"), I(3), S("hits")]), Ok(None));
    assert_eq!(a.call("count", &[S("hits")]), Ok(None));
    assert_eq!(a.effects.counters.get("hits"), Some(&3));
    assert_eq!(a.effects.counters.get("3"), Some(&1));
}

#[test]
fn dc_is_the_decision_count() {
    let mut a = Harness::new();
    a.decisions = 11;
    assert_eq!(a.typed("dc", &[]), "int 11");
}

#[test]
fn timestamp_formats_the_clock_in_local_time() {
    let mut a = Harness::new();
    // 2026-12-13 10:24:33.045 UTC.
    let instant = UNIX_EPOCH + Duration::from_millis(1_797_157_473_045);
    a.effects.clock = Some(Box::new(move || instant));
    assert_eq!(a.typed("timestamp", &[]), "string 2026-12-13 10:24:33.045");
    a.effects.utc_offset_seconds = -11 * 3600;
    assert_eq!(a.typed("timestamp", &[]), "string 2026-12-12 23:24:33.045");
    let leap_day = UNIX_EPOCH + Duration::from_millis(951_782_400_000);
    a.effects.clock = Some(Box::new(move || leap_day));
    a.effects.utc_offset_seconds = 0;
    assert_eq!(a.typed("timestamp", &[]), "string 2000-02-29 00:00:00.000");
    let before_epoch = UNIX_EPOCH - Duration::from_millis(1);
    a.effects.clock = Some(Box::new(move || before_epoch));
    assert_eq!(a.typed("timestamp", &[]), "string 1969-12-31 23:59:59.999");
}

#[test]
fn accept_reads_the_first_symbol_of_the_next_line() {
    let mut a = Harness::new();
    assert_eq!(a.call("accept", &[]), Ok(None));
    let mut lines = vec!["", "   \t", "  42 apples", "-2.5e1", "hello world", "(x y)", "1.2.3"]
        .into_iter()
        .map(str::to_owned);
    a.effects.accept_input = Some(Box::new(move || lines.next()));
    assert_eq!(a.typed("accept", &[]), "int 42");
    assert_eq!(a.typed("accept", &[]), "float -25.000000");
    assert_eq!(a.typed("accept", &[]), "string hello");
    assert_eq!(a.typed("accept", &[]), "string (");
    assert_eq!(a.typed("accept", &[]), "string 1.2.3");
    assert_eq!(a.call("accept", &[]), Ok(None));
}

#[test]
fn accept_skips_a_line_whose_integer_is_out_of_range() {
    let mut a = Harness::new();
    let mut lines = vec!["99999999999999999999", "7"].into_iter().map(str::to_owned);
    a.effects.accept_input = Some(Box::new(move || lines.next()));
    assert_eq!(a.typed("accept", &[]), "int 7");
}

#[test]
fn cmd_needs_a_command_interpreter() {
    let mut a = Harness::new();
    assert_eq!(
        a.error("cmd", &[S("print"), S("s1")]),
        "Error: (cmd print s1) needs a command interpreter, and none is attached to this agent"
    );
    assert_eq!(a.error("cmd", &[]), "cmd should be followed by a command name");
}

#[test]
fn cmd_runs_the_command_line_and_returns_its_reply() {
    let mut a = Harness::new();
    let lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let seen = lines.clone();
    a.effects.command_hook = Some(Box::new(move |line: &str| {
        seen.lock().expect("the list of lines is not poisoned").push(line.to_owned());
        if line.starts_with("print") { Ok("(S1 ^io I1)".to_owned()) } else { Err("no".to_owned()) }
    }));
    assert_eq!(a.typed("cmd", &[S("print"), S("--depth"), I(2), S("s1")]), "string (S1 ^io I1)");
    assert_eq!(a.error("cmd", &[S("frobnicate")]), "no", "a failing command is an error");
    assert_eq!(*lines.lock().expect("not poisoned"), ["print --depth 2 s1", "frobnicate"]);
}

#[test]
fn exec_calls_a_user_function_with_the_joined_arguments() {
    let mut a = Harness::new();
    a.functions.register_user(
        "shout",
        Arity::at_least(0),
        Box::new(|symbols: &mut SymbolTable, args: &[Symbol]| {
            let text = args.iter().map(|&arg| symbols.display(arg)).collect::<Vec<_>>().join(",");
            Ok(Some(symbols.constants.symbol(&format!("{}!", text.to_uppercase()))))
        }),
    );
    assert_eq!(a.typed("exec", &[S("shout"), S("a b"), I(1), F(0.5)]), "string |A B10.500000|!");
    assert_eq!(a.typed("shout", &[S("x"), S("y")]), "string X,Y!");
    assert_eq!(
        a.typed("exec", &[S("whisper"), S("x")]),
        "string Error: Nobody was registered to implement rhs function whisper"
    );
    assert_eq!(
        a.typed("exec", &[S("write"), S("x")]),
        "string Error: Nobody was registered to implement rhs function write"
    );
    assert_eq!(a.error("exec", &[]), "exec should be followed by a function name");
}

// --- Arithmetic. ---

#[test]
fn arithmetic_errors() {
    let mut a = Harness::new();
    assert_eq!(a.error("+", &[I(1), S("x")]), "Error: non-number (x) passed to + function");
    assert_eq!(a.error("*", &[S("2")]), "Error: non-number (|2|) passed to * function");
    assert_eq!(a.error("-", &[]), "Error: '-' function called with no arguments");
    assert_eq!(a.error("/", &[]), "Error: '/' function called with no arguments");
    assert_eq!(a.error("/", &[I(1), F(0.0)]), "Error: attempt to divide ('/') by zero.");
    assert_eq!(a.error("/", &[I(0)]), "Error: attempt to divide ('/') by zero.");
    assert_eq!(
        a.error("div", &[F(1.0), I(1)]),
        "Error: non-integer (1.000000) passed to div function"
    );
    assert_eq!(a.error("mod", &[I(1), S("a")]), "Error: non-integer (a) passed to mod function");
    assert_eq!(a.error("div", &[I(1), I(0)]), "Error: attempt to divide ('div') by zero.");
    assert_eq!(a.error("mod", &[I(1), I(0)]), "Error: attempt to divide ('mod') by zero.");
    assert_eq!(
        a.error("abs", &[S("x")]),
        "Error: 'abs' function called with non-numeric argument x"
    );
    assert_eq!(
        a.error("sqrt", &[S("x")]),
        "Error: 'sqrt' function called with non-numeric argument x"
    );
    assert_eq!(
        a.error("sin", &[S("x")]),
        "Error: 'sin' function called with non-numeric argument x"
    );
    assert_eq!(
        a.error("cos", &[S("x")]),
        "Error: 'cos' function called with non-numeric argument x"
    );
    assert_eq!(a.error("atan2", &[I(1), S("x")]), "Error: non-number (x) passed to atan2");
    assert_eq!(a.error("min", &[I(1), S("x")]), "Error: non-number (x) passed to min function");
    assert_eq!(a.error("max", &[S("y"), S("x")]), "Error: non-number (y) passed to max function");
    let s1 = a.state();
    assert_eq!(a.error("int", &[Id(s1)]), "Error: identifier (S1) passed to 'int' RHS function.");
    assert_eq!(
        a.error("float", &[Id(s1)]),
        "Error: identifier (S1) passed to 'float' RHS function."
    );
    assert_eq!(
        a.error("int", &[S("99999999999999999999")]),
        "Error: bad integer (|99999999999999999999|) given to 'int' RHS function"
    );
    assert_eq!(
        a.error("float", &[S(" 1e400")]),
        "Error: bad float (| 1e400|) given to 'float' RHS function"
    );
    assert_eq!(
        a.error("float", &[S(" 1e-400")]),
        "Error: bad float (| 1e-400|) given to 'float' RHS function"
    );
}

#[test]
fn sums_and_products_without_arguments() {
    let mut a = Harness::new();
    assert_eq!(a.typed("+", &[]), "int 0");
    assert_eq!(a.typed("*", &[]), "int 1");
    assert_eq!(a.typed("min", &[]), "int 0");
    assert_eq!(a.typed("max", &[]), "int 0");
    assert_eq!(a.typed("+", &[I(i64::MAX), I(1)]), format!("int {}", i64::MIN));
}

#[test]
fn min_and_max_give_a_float_when_a_float_takes_part() {
    let mut a = Harness::new();
    assert_eq!(a.typed("min", &[I(3), I(-2), I(7)]), "int -2");
    assert_eq!(a.typed("max", &[I(3), I(-2), I(7)]), "int 7");
    assert_eq!(a.typed("min", &[I(1), F(2.5)]), "float 1.000000");
    assert_eq!(a.typed("max", &[F(1.5), F(2.5), F(0.5)]), "float 2.500000");
    assert_eq!(a.typed("max", &[F(2.5), F(1.5)]), "float 2.500000");
    assert_eq!(a.typed("min", &[F(-0.5)]), "float -0.500000");
}

#[test]
fn square_roots_and_trigonometry_give_floats() {
    let mut a = Harness::new();
    assert_eq!(a.typed("sqrt", &[I(16)]), "float 4.000000");
    assert_eq!(a.typed("sqrt", &[F(2.0)]), "float 1.414214");
    let root = a.typed("sqrt", &[I(-1)]);
    assert!(root == "float -nan" || root == "float nan", "{root}");
    assert_eq!(a.typed("sin", &[I(0)]), "float 0.000000");
    assert_eq!(a.typed("cos", &[I(0)]), "float 1.000000");
    assert_eq!(a.typed("sin", &[F(std::f64::consts::FRAC_PI_2)]), "float 1.000000");
    assert_eq!(a.typed("atan2", &[I(1), I(1)]), "float 0.785398");
    assert_eq!(a.typed("atan2", &[F(0.0), I(-1)]), "float 3.141593");
    assert_eq!(a.typed("abs", &[I(i64::MIN)]), format!("int {}", i64::MIN));
}

#[test]
fn int_and_float_read_strings_laxly() {
    let mut a = Harness::new();
    assert_eq!(a.typed("int", &[S("abc")]), "int 0");
    assert_eq!(a.typed("int", &[S("42abc")]), "int 42");
    assert_eq!(a.typed("int", &[S(" \t7")]), "int 7");
    assert_eq!(a.typed("int", &[S("3.9")]), "int 3");
    assert_eq!(a.typed("int", &[S("-12x")]), "int -12");
    assert_eq!(a.typed("int", &[S("+5")]), "int 5");
    assert_eq!(a.typed("int", &[I(8)]), "int 8");
    assert_eq!(a.typed("int", &[F(1e300)]), format!("int {}", i64::MAX));
    assert_eq!(a.typed("float", &[S("abc")]), "float 0.000000");
    assert_eq!(a.typed("float", &[S("2.5x")]), "float 2.500000");
    assert_eq!(a.typed("float", &[S("  -.5")]), "float -0.500000");
    assert_eq!(a.typed("float", &[S("1e3")]), "float 1000.000000");
    assert_eq!(a.typed("float", &[S("1e")]), "float 1.000000");
    assert_eq!(a.typed("float", &[S("7.")]), "float 7.000000");
    assert_eq!(a.typed("float", &[S("-Infinity")]), "float -inf");
    assert_eq!(a.typed("float", &[S("nan")]), "float nan");
    assert_eq!(a.typed("float", &[S("0e5")]), "float 0.000000");
    assert_eq!(a.typed("float", &[F(0.25)]), "float 0.250000");
}

// --- Working memory: size, sum, product and the set functions. ---

/// `(S1 ^numbers N1)` with `(N1 ^value 1 ^value 2.5 ^value 4 ^value x ^label L1 ^label L2)`,
/// `(L1 ^weight 10 ^weight 20)` and `(L2 ^weight 30 ^tag a)`.
fn set_memory(a: &mut Harness) -> (Symbol, Symbol) {
    let s1 = a.state();
    let numbers = a.identifier(b'N');
    let l1 = a.identifier(b'L');
    let l2 = a.identifier(b'L');
    a.add(s1, "superstate", S("nil"));
    a.add(s1, "type", S("state"));
    a.add(s1, "numbers", Id(numbers));
    for value in [I(1), F(2.5), I(4), S("x")] {
        a.add(numbers, "value", value);
    }
    a.add(numbers, "label", Id(l1));
    a.add(numbers, "label", Id(l2));
    a.add(l1, "weight", I(10));
    a.add(l1, "weight", I(20));
    a.add(l2, "weight", I(30));
    a.add(l2, "tag", S("a"));
    (s1, numbers)
}

#[test]
fn size_counts_the_wmes_of_an_identifier() {
    let mut a = Harness::new();
    let (s1, numbers) = set_memory(&mut a);
    assert_eq!(a.typed("size", &[Id(numbers)]), "int 6");
    // A state's impasse WMEs are not in its slots.
    assert_eq!(a.typed("size", &[Id(s1)]), "int 1");
    let operator = a.symbol(S("operator"));
    let o1 = a.identifier(b'O');
    a.memory.add(s1, operator, o1, true);
    assert_eq!(a.typed("size", &[Id(s1)]), "int 1", "acceptable preferences are not counted");
    assert_eq!(a.error("size", &[I(3)]), "Error: non-symbol (3) passed to size function");
}

#[test]
fn sum_and_product_use_32_bit_integers() {
    let mut a = Harness::new();
    let (_, numbers) = set_memory(&mut a);
    assert_eq!(a.typed("sum", &[Id(numbers)]), "int 5");
    assert_eq!(a.typed("product", &[Id(numbers)]), "int 4");
    let big = a.identifier(b'B');
    a.add(big, "n", I(i64::from(i32::MAX)));
    a.add(big, "n", I(1));
    assert_eq!(a.typed("sum", &[Id(big)]), format!("int {}", i32::MIN));
    a.add(big, "n", I(1 << 32));
    assert_eq!(a.typed("product", &[Id(big)]), "int 0");
    assert_eq!(a.error("sum", &[S("a")]), "Error: non-symbol (a) passed to sum function");
    assert_eq!(a.error("product", &[S("a")]), "Error: non-symbol (a) passed to product function");
}

#[test]
fn set_functions_over_a_multi_valued_attribute() {
    let mut a = Harness::new();
    let (_, numbers) = set_memory(&mut a);
    let set = |name: &str| (name.to_owned(), [Id(numbers), S("value")]);
    let expected = [
        ("set-count", "int 4"),
        ("set-sum", "float 7.500000"),
        ("set-multiply", "float 10.000000"),
        ("set-min", "float 1.000000"),
        ("set-max", "float 4.000000"),
        ("set-range", "float 3.000000"),
        ("set-mean", "float 2.500000"),
        ("set-stdev", "float 1.224745"),
    ];
    for (name, value) in expected {
        let (name, args) = set(name);
        assert_eq!(a.typed(&name, &args), value, "{name}");
    }
}

#[test]
fn set_functions_follow_nested_attributes() {
    let mut a = Harness::new();
    let (s1, numbers) = set_memory(&mut a);
    assert_eq!(a.typed("set-count", &[Id(numbers), S("label"), S("weight")]), "int 3");
    assert_eq!(a.typed("set-sum", &[Id(numbers), S("label"), S("weight")]), "float 60.000000");
    assert_eq!(a.typed("set-mean", &[Id(numbers), S("label"), S("weight")]), "float 20.000000");
    assert_eq!(
        a.typed("set-max", &[Id(s1), S("numbers"), S("label"), S("weight")]),
        "float 30.000000"
    );
    assert_eq!(a.typed("set-count", &[Id(s1), S("numbers"), S("value"), S("deeper")]), "int 0");
}

#[test]
fn set_functions_without_numbers_or_without_an_identifier() {
    let mut a = Harness::new();
    let (_, numbers) = set_memory(&mut a);
    assert_eq!(a.typed("set-sum", &[Id(numbers), S("label")]), "string NaN");
    assert_eq!(a.typed("set-stdev", &[Id(numbers), S("missing")]), "string NaN");
    assert_eq!(a.typed("set-count", &[Id(numbers)]), "int 0");
    assert_eq!(a.typed("set-min", &[Id(numbers)]), "string NaN");
    let error = a.value("set-mean", &[I(3), S("value")]);
    assert_eq!(a.plain(error), "|ERROR: First parameter needs to be an identifier.|");
    assert_eq!(a.display(error), "|\\|ERROR: First parameter needs to be an identifier.\\||");
    assert_eq!(
        a.text("set-count", &[S("x")]),
        "|ERROR: First parameter needs to be an identifier.|"
    );
}

#[test]
fn set_min_and_max_of_negative_members() {
    let mut a = Harness::new();
    let id = a.identifier(b'X');
    a.add(id, "v", I(-3));
    a.add(id, "v", F(-0.5));
    assert_eq!(a.typed("set-max", &[Id(id), S("v")]), "float -0.500000");
    assert_eq!(a.typed("set-min", &[Id(id), S("v")]), "float -3.000000");
    assert_eq!(a.typed("set-multiply", &[Id(id), S("v")]), "float 1.500000");
}

// --- Geometry. ---

#[test]
fn round_off_rounds_to_a_multiple() {
    let mut a = Harness::new();
    assert_eq!(a.typed("round-off", &[F(3.7), I(1)]), "int 3");
    assert_eq!(a.typed("round-off", &[I(17), I(5)]), "int 15");
    assert_eq!(a.typed("round-off", &[I(18), I(5)]), "int 20");
    assert_eq!(a.typed("round-off", &[I(-18), I(5)]), "int -20");
    assert_eq!(a.typed("round-off", &[F(2.76), F(0.1)]), "float 2.700000");
    assert_eq!(a.typed("round-off", &[F(3.16), F(0.25)]), "float 3.200000");
    assert_eq!(a.typed("round-off", &[F(-3.16), F(0.25)]), "float -3.200000");
    assert_eq!(a.typed("round-off", &[S("x"), I(5)]), "int 0");
    assert_eq!(
        a.error("round-off", &[I(3), I(0)]),
        "Error: attempt to divide ('round-off') by zero."
    );
    assert_eq!(
        a.error("round-off", &[I(3), S("x")]),
        "Error: non-number (x) passed to round-off function"
    );
}

#[test]
fn round_off_heading_bounds_the_result() {
    let mut a = Harness::new();
    assert_eq!(a.typed("round-off-heading", &[I(350), I(10)]), "int -10");
    assert_eq!(a.typed("round-off-heading", &[I(-180), I(1)]), "int 180");
    assert_eq!(a.typed("round-off-heading", &[I(180), I(1)]), "int 180");
    assert_eq!(a.typed("round-off-heading", &[I(724), I(5)]), "int 5");
    assert_eq!(a.typed("round-off-heading", &[F(185.0), F(1.0)]), "float -175.000000");
    assert_eq!(a.typed("round-off-heading", &[F(-540.0), F(1.0)]), "float 180.000000");
    assert_eq!(
        a.typed("round-off-heading", &[I(i64::MAX), I(1)]),
        format!("int {}", bound_reference(i64::MAX))
    );
    assert_eq!(
        a.error("round-off-heading", &[I(3), I(0)]),
        "Error: attempt to divide ('round-off-heading') by zero."
    );
}

/// The bounding into (-180, 180] done the slow way, by whole turns.
fn bound_reference(heading: i64) -> i64 {
    let mut value = i128::from(heading) % 360;
    if value > 180 {
        value -= 360;
    }
    if value <= -180 {
        value += 360;
    }
    value as i64
}

#[test]
fn compute_heading_and_range_follow_the_manual() {
    let mut a = Harness::new();
    assert_eq!(a.typed("compute-heading", &[I(0), F(0.5), F(32.5), I(28)]), "int 48");
    assert_eq!(a.typed("compute-range", &[I(0), F(0.5), F(32.5), I(28)]), "int 42");
    assert_eq!(a.typed("compute-heading", &[I(0), I(0), I(0), I(10)]), "int 0");
    assert_eq!(a.typed("compute-heading", &[I(0), I(0), I(10), I(0)]), "int 90");
    assert_eq!(a.typed("compute-heading", &[I(0), I(0), I(-10), I(0)]), "int -90");
    // Soar's truncated pi makes due south come out one degree short.
    assert_eq!(a.typed("compute-heading", &[I(0), I(0), I(0), I(-10)]), "int -179");
    assert_eq!(a.typed("compute-heading", &[I(5), I(5), I(0), I(0)]), "int -134");
    assert_eq!(a.typed("compute-heading", &[I(1), I(1), I(1), I(1)]), "int 90");
    assert_eq!(a.typed("compute-range", &[I(0), I(0), I(3), I(4)]), "int 5");
    assert_eq!(
        a.error("compute-heading", &[I(0), I(0), S("x"), I(0)]),
        "Error: non-number (x) passed to - compute-heading"
    );
    assert_eq!(
        a.error("compute-range", &[S("y"), I(0), I(0), I(0)]),
        "Error: non-number (y) passed to - compute-range"
    );
}

#[test]
fn predict_x_and_y_move_along_a_heading() {
    let mut a = Harness::new();
    assert_eq!(a.typed("predict-x", &[I(0), I(90), I(10), I(2)]), "int 20");
    assert_eq!(a.typed("predict-y", &[I(0), I(90), I(10), I(2)]), "int 0");
    assert_eq!(a.typed("predict-y", &[I(5), I(0), I(3), I(3)]), "int 14");
    assert_eq!(a.typed("predict-x", &[I(100), I(30), I(10), I(1)]), "int 105");
    assert_eq!(a.typed("predict-x", &[I(0), I(-90), I(5), I(1)]), "int -5");
    assert_eq!(
        a.error("predict-x", &[I(0), F(90.0), I(1), I(1)]),
        "Error: non int(90.000000) passed to predict-x function."
    );
    assert_eq!(
        a.error("predict-y", &[S("a"), I(0), I(1), I(1)]),
        "Error: non int(a) passed to predict-y function."
    );
}

#[test]
fn compute_closest_intercept_picks_the_point_nearest_the_heading() {
    let mut a = Harness::new();
    let points = a.identifier(b'P');
    let east = a.identifier(b'P');
    let north = a.identifier(b'P');
    a.add(points, "point", Id(north));
    a.add(points, "point", Id(east));
    a.add(east, "x", I(10));
    a.add(east, "y", I(0));
    a.add(east, "id", S("east"));
    a.add(north, "x", F(0.9));
    a.add(north, "y", I(10));
    a.add(north, "id", I(7));
    assert_eq!(
        a.typed("compute-closest-intercept", &[I(0), I(0), I(80), Id(points)]),
        "string east"
    );
    assert_eq!(a.typed("compute-closest-intercept", &[I(0), I(0), I(-10), Id(points)]), "string 7");
    let empty = a.identifier(b'E');
    assert_eq!(
        a.typed("compute-closest-intercept", &[I(0), I(0), I(0), Id(empty)]),
        "string no_valid_point"
    );
    assert_eq!(
        a.error("compute-closest-intercept", &[I(0), F(0.0), I(0), Id(points)]),
        "Error: non int (0.000000) passed to compute-closest-intercept function."
    );
    assert_eq!(
        a.error("compute-closest-intercept", &[I(0), I(0), I(0), S("p")]),
        "Error: non-symbol (p) passed to compute-closest-intercept function for points"
    );
}

#[test]
fn compute_closest_intercept_reports_malformed_points() {
    let mut a = Harness::new();
    let points = a.identifier(b'P');
    a.add(points, "point", S("nowhere"));
    assert_eq!(
        a.error("compute-closest-intercept", &[I(0), I(0), I(0), Id(points)]),
        "Error: non-symbol (nowhere) passed to compute-closest-intercept function for a point"
    );
    let points = a.identifier(b'P');
    let point = a.identifier(b'Q');
    a.add(points, "point", Id(point));
    a.add(point, "x", I(1));
    assert_eq!(
        a.error("compute-closest-intercept", &[I(0), I(0), I(0), Id(points)]),
        "Error: point (Q1) passed to compute-closest-intercept function has no ^y"
    );
    a.add(point, "y", S("high"));
    assert_eq!(
        a.error("compute-closest-intercept", &[I(0), I(0), I(0), Id(points)]),
        "Error: non-number (high) passed to compute-closest-intercept function as ^y of Q1"
    );
}

#[test]
fn compute_dice_probability_for_two_dice() {
    let mut a = Harness::new();
    let cases = [
        ("eq", "float 0.277778"),
        ("ne", "float 0.722222"),
        ("lt", "float 0.694444"),
        ("gt", "float 0.027778"),
        ("le", "float 0.972222"),
        ("ge", "float 0.305556"),
    ];
    for (predicate, expected) in cases {
        let value = a.typed("compute-dice-probability", &[I(2), I(6), I(1), S(predicate)]);
        assert_eq!(value, expected, "{predicate}");
    }
    assert_eq!(a.typed("compute-dice-probability", &[I(2), I(6), I(3), S("eq")]), "float 0.000000");
    assert_eq!(a.typed("compute-dice-probability", &[I(2), I(6), I(3), S("lt")]), "float 1.000000");
    assert_eq!(
        a.typed("compute-dice-probability", &[F(2.9), I(6), I(0), S("ge")]),
        "float 1.000000"
    );
    assert_eq!(a.typed("compute-dice-probability", &[I(0), I(6), I(0), S("eq")]), "float 1.000000");
    assert_eq!(
        a.typed("compute-dice-probability", &[I(20), I(6), I(15), S("ge")]),
        "float 0.000000",
        "tiny probabilities are zero"
    );
}

#[test]
fn compute_dice_probability_errors() {
    let mut a = Harness::new();
    let roles = [
        (
            [S("x"), I(6), I(1), S("eq")],
            "Error: non-number (x) passed as 'dice' to - compute-dice-probability",
        ),
        (
            [I(2), S("x"), I(1), S("eq")],
            "Error: non-number (x) passed as 'sides' to - compute-dice-probability",
        ),
        (
            [I(2), I(6), S("x"), S("eq")],
            "Error: non-number (x) passed as 'count' to - compute-dice-probability",
        ),
        (
            [I(2), I(6), I(1), I(3)],
            "Error: non-string (3) passed as 'pred' to - compute-dice-probability",
        ),
        (
            [I(2), I(6), I(1), S("gte")],
            "Error: invalid string (gte) passed as 'pred' to - compute-dice-probability",
        ),
        (
            [I(5000), I(6), I(1), S("eq")],
            "Error: more than 1000 dice (5000) passed as 'dice' to - compute-dice-probability",
        ),
    ];
    for (args, expected) in roles {
        assert_eq!(a.error("compute-dice-probability", &args), expected);
    }
}

// --- Random numbers. ---

#[test]
fn rand_float_draws_the_reference_stream_for_seed_1() {
    let mut a = Harness::new();
    a.effects.random = SoarRandom::seeded(1);
    let draws: Vec<String> = (0..3).map(|_| a.typed("rand-float", &[])).collect();
    assert_eq!(draws, ["float 0.417022", "float 0.997185", "float 0.720324"]);
    a.effects.random = SoarRandom::seeded(1);
    assert_eq!(a.typed("rand-float", &[I(10)]), "float 4.170220");
    assert_eq!(a.typed("rand-float", &[F(-3.0)]), "float 0.997185");
}

#[test]
fn rand_int_draws_the_reference_stream_for_seed_1() {
    let mut a = Harness::new();
    a.effects.random = SoarRandom::seeded(1);
    let draws: Vec<String> = (0..6).map(|_| a.text("rand-int", &[I(10)])).collect();
    assert_eq!(draws, ["5", "8", "9", "5", "0", "0"]);
    a.effects.random = SoarRandom::seeded(1);
    assert_eq!(a.typed("rand-int", &[]), "int 1791095845");
    assert_eq!(a.typed("rand-int", &[I(0)]), "int 4282876139");
    a.effects.random = SoarRandom::seeded(1);
    assert_eq!(a.typed("rand-int", &[F(10.9)]), "int 5");
    assert_eq!(a.typed("rand-int", &[I(1 << 32)]), "int 0", "the bound is cut to 32 bits");
}

#[test]
fn random_functions_reject_non_numbers() {
    let mut a = Harness::new();
    assert_eq!(a.error("rand-int", &[S("x")]), "Error: non-number (x) passed to - rand-int");
    assert_eq!(a.error("rand-float", &[S("x")]), "Error: non-number (x) passed to - rand-float");
}

// --- Memories and learning. ---

#[test]
fn deep_copy_keeps_cycles_and_sharing() {
    let mut a = Harness::new();
    let t1 = a.identifier(b'T');
    let b1 = a.identifier(b'B');
    let s1 = a.state();
    a.add(s1, "tree", Id(t1));
    a.add(t1, "branch1", S("foo"));
    a.add(t1, "branch2", Id(b1));
    a.add(b1, "branch3", Id(t1));
    a.add(b1, "leaf", F(1.5));
    let copy = a.value("deep-copy", &[Id(t1)]);
    assert_eq!(a.display(copy), "D1");
    let wmes: Vec<String> = a
        .effects
        .extra_wmes
        .iter()
        .map(|&(id, attr, value)| {
            format!("({} ^{} {})", a.display(id), a.display(attr), a.display(value))
        })
        .collect();
    assert_eq!(
        wmes,
        ["(B2 ^leaf 1.500000)", "(B2 ^branch3 D1)", "(D1 ^branch2 B2)", "(D1 ^branch1 foo)"]
    );
    assert_eq!(a.symbols.identifiers.level(copy), 1);
}

#[test]
fn deep_copy_follows_identifier_attributes_and_exclusions() {
    let mut a = Harness::new();
    let root = a.identifier(b'R');
    let key = a.identifier(b'K');
    let skip = a.identifier(b'X');
    let exclusions = a.identifier(b'E');
    let value = a.symbol(S("v"));
    a.memory.add(root, key, value, false);
    a.add(key, "name", S("k"));
    a.add(root, "skip", Id(skip));
    a.add(skip, "deep", I(1));
    a.add(exclusions, "skip", S("yes"));
    let copy = a.value("deep-copy", &[Id(root), Id(exclusions)]);
    let wmes: Vec<String> = a
        .effects
        .extra_wmes
        .iter()
        .map(|&(id, attr, value)| {
            format!("({} ^{} {})", a.display(id), a.display(attr), a.display(value))
        })
        .collect();
    assert_eq!(a.display(copy), "D1");
    assert_eq!(wmes, ["(K2 ^name k)", "(D1 ^K2 v)"]);
    assert_eq!(
        a.error("deep-copy", &[Id(root), I(1)]),
        "Error: non-identifier (1) passed to deep-copy as its exclusions"
    );
}

#[test]
fn deep_copy_of_a_state_copies_io_but_not_the_impasse_structure() {
    let mut a = Harness::new();
    let s1 = a.state();
    let io = a.identifier(b'I');
    a.add(s1, "superstate", S("nil"));
    a.add(s1, "io", Id(io));
    a.add(s1, "name", S("top"));
    let copy = a.value("deep-copy", &[Id(s1)]);
    assert_eq!(a.display(copy), "D1");
    let attrs: Vec<String> =
        a.effects.extra_wmes.iter().map(|&(_, attr, _)| a.display(attr)).collect();
    assert_eq!(attrs, ["name", "io"]);
}

#[test]
fn deep_copy_of_a_constant_is_a_marker_string() {
    let mut a = Harness::new();
    assert_eq!(a.typed("deep-copy", &[I(3)]), "string *symbol not id*");
    assert!(a.effects.extra_wmes.is_empty());
}

#[test]
fn deep_copy_of_a_long_chain_does_not_recurse() {
    let mut a = Harness::new();
    let first = a.identifier(b'C');
    let mut previous = first;
    for _ in 0..50_000 {
        let next = a.identifier(b'C');
        a.add(previous, "next", Id(next));
        previous = next;
    }
    a.value("deep-copy", &[Id(first)]);
    assert_eq!(a.effects.extra_wmes.len(), 50_000);
}

#[test]
fn at_returns_the_linked_long_term_identifier() {
    let mut a = Harness::new();
    let l3 = a.identifier(b'L');
    a.symbols.identifiers.get_mut(l3).unwrap().lti = Some(9);
    assert_eq!(a.typed("@", &[Id(l3)]), "int 9");
    let plain = a.identifier(b'P');
    assert_eq!(a.error("@", &[Id(plain)]), "Error: P1 is not linked to a semantic identifier.");
    assert_eq!(a.error("@", &[S("x")]), "Error: x is not linked to a semantic identifier.");
}

#[test]
fn link_stm_to_ltm_records_the_request() {
    let mut a = Harness::new();
    let x1 = a.identifier(b'X');
    assert_eq!(a.call("link-stm-to-ltm", &[Id(x1), I(21)]), Ok(None));
    assert_eq!(a.effects.lti_links, [(x1, 21)]);
    assert_eq!(
        a.error("link-stm-to-ltm", &[S("x"), I(21)]),
        "Error: '@' rhs function cannot accept x because it is not a Soar identifier"
    );
    assert_eq!(
        a.error("link-stm-to-ltm", &[Id(x1), F(2.0)]),
        "Error: '@' rhs function cannot accept 2.000000 as an LTI ID because it is not an integer"
    );
    assert_eq!(a.effects.lti_links.len(), 1);
}

#[test]
fn dont_learn_and_force_learn_flag_states_once() {
    let mut a = Harness::new();
    let s1 = a.state();
    assert_eq!(a.call("dont-learn", &[Id(s1)]), Ok(None));
    assert_eq!(a.call("dont-learn", &[Id(s1)]), Ok(None));
    assert_eq!(a.effects.dont_learn, [s1]);
    assert_eq!(a.call("force-learn", &[Id(s1)]), Ok(None));
    assert_eq!(a.effects.force_learn, [s1]);
    assert_eq!(
        a.error("dont-learn", &[S("s1")]),
        "Error: non-identifier (|s1|) passed to dont-learn function."
    );
    assert_eq!(
        a.error("force-learn", &[I(1)]),
        "Error: non-identifier (1) passed to force-learn function."
    );
    let x1 = a.identifier(b'X');
    // As in Soar, the identifier is flagged all the same.
    assert_eq!(
        a.error("dont-learn", &[Id(x1)]),
        "Error: identifier passed to dont-learn is not a state: X1."
    );
    assert_eq!(a.effects.dont_learn, [s1, x1]);
    assert_eq!(
        a.error("force-learn", &[Id(x1)]),
        "Error: identifier passed to force-learn is not a state: X1."
    );
    assert_eq!(a.effects.force_learn, [s1, x1]);
}

#[test]
fn effects_start_as_a_new_agent_starts() {
    let effects = Effects::default();
    assert_eq!(effects.constant_counter, 1);
    assert!(effects.agent_writes);
    assert_eq!(effects.trace_settings, [false, true, false, false, false, false]);
    assert!(effects.log_channels.iter().all(|&on| !on));
    assert!(effects.accept_input.is_none() && effects.command_hook.is_none());
    let debug = format!("{effects:?}");
    assert!(debug.contains("constant_counter: 1"), "{debug}");
    assert!(debug.contains("command_hook: None"), "{debug}");
}

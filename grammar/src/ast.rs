//! The syntax tree of a rule file: productions, `smem --add` bodies and commands.
//!
//! The tree says what the source says and no more: dot paths are kept as paths, several values
//! for one attribute stay together, conjunctive tests stay conjunctions. Turning it into
//! something a matcher can run (numbered variables, expanded paths, normalised tests) is the
//! compiler's job. The one normalisation done here is lexical: an unquoted token that reads
//! like an identifier (`e1`) is the symbol `E1`, as Soar reads it, and `|a\|b|` is the symbol
//! `a|b`.
//!
//! Every node carries the byte span of its text. Program-made trees (learned chunks,
//! justifications) use [`Span::SYNTHETIC`]. Equality of trees compares spans too; use
//! [`SourceFile::without_spans`] (and the same method on the other nodes) to compare shapes, as
//! the round-trip tests do.

use compact_str::CompactString;
use serde::Serialize;
use smallvec::SmallVec;

use crate::span::Span;

/// A whole file: its items in source order.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SourceFile {
    pub items: Vec<Item>,
}

/// One top-level item of a file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Item {
    /// `sp {...}`.
    Production(Production),
    /// `smem --add {...}` (also `smem -a {...}`), with its body parsed.
    SmemAdd(SmemAdd),
    /// Any other command, kept as words for the command layer to interpret.
    Command(Command),
}

/// A production: `sp {name "doc" :flag ... conditions --> actions}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Production {
    pub name: Name,
    pub doc: Option<DocString>,
    pub flags: Vec<FlagItem>,
    pub conditions: Vec<Condition>,
    pub actions: Vec<Action>,
    /// From `sp` to the closing brace.
    pub span: Span,
}

/// A production name or an RHS function name: a symbol as Soar spells it.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct Name {
    pub text: CompactString,
    pub span: Span,
}

/// The documentation string of a production, without its quotes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct DocString {
    pub text: String,
    pub span: Span,
}

/// A production flag as written, with its span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FlagItem {
    pub flag: Flag,
    pub span: Span,
}

/// The flags a production can carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Flag {
    /// `:o-support`: every action of the rule is o-supported.
    OSupport,
    /// `:i-support`: every action of the rule is i-supported.
    ISupport,
    /// `:chunk`: a learned rule (also written by chunking).
    Chunk,
    /// `:default`: part of the default knowledge (`print --defaults`, `excise --default`).
    Default,
    /// `:template`: a reinforcement-learning template rule.
    Template,
    /// `:interrupt`: stop the run when the rule fires.
    Interrupt,
    /// `:justification`: a justification; only ever printed, never parsed.
    Justification,
}

impl Flag {
    /// The flag as written in source, with its leading colon.
    pub fn as_str(self) -> &'static str {
        match self {
            Flag::OSupport => ":o-support",
            Flag::ISupport => ":i-support",
            Flag::Chunk => ":chunk",
            Flag::Default => ":default",
            Flag::Template => ":template",
            Flag::Interrupt => ":interrupt",
            Flag::Justification => ":justification",
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Conditions
// ---------------------------------------------------------------------------------------------

/// One element of a production's left-hand side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Condition {
    /// `(<id> ^attr value ...)`, `(state <s> ...)`, `(impasse <i> ...)`.
    Positive(ConditionBlock),
    /// `-(<id> ^attr value ...)`.
    Negative { block: ConditionBlock, span: Span },
    /// `{ cond cond ... }` (grouped conditions) or, when `negated`, `-{ cond cond ... }`, a
    /// conjunctive negation.
    Group { negated: bool, conditions: Vec<Condition>, span: Span },
}

impl Condition {
    pub fn span(&self) -> Span {
        match self {
            Condition::Positive(block) => block.span,
            Condition::Negative { span, .. } | Condition::Group { span, .. } => *span,
        }
    }
}

/// The parenthesised part of a condition: an identifier test and its attribute tests.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionBlock {
    /// `state` or `impasse` before the identifier test, if written.
    pub goal_kind: Option<GoalKind>,
    /// The test on the identifier, usually a variable.
    pub id: Test,
    /// The `^attr value` parts, in source order.
    pub attributes: Vec<AttributeTest>,
    /// From `(` to `)`.
    pub span: Span,
}

/// `state` or `impasse` at the head of a condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum GoalKind {
    State,
    Impasse,
}

/// The tests of an attribute path. Most paths have one element and most attributes one value,
/// so these lists keep one element inline, in the attribute itself: a rule of two conditions
/// and one action is 6 allocations instead of 12. Every separate allocation costs its own
/// cache miss when a tree is read after it has left the cache (a file parsed whole, then
/// lowered; the trees an agent keeps for `print`).
pub type TestPath = SmallVec<[Test; 1]>;
/// The value tests after one attribute.
pub type ValueTests = SmallVec<[ValueTest; 1]>;
/// The attribute path of an action (`^a.b.c`).
pub type RhsPath = SmallVec<[RhsValue; 1]>;
/// The values (with their preferences) after one attribute of an action.
pub type RhsValues = SmallVec<[RhsValueItem; 1]>;

/// `^attr value...`, `^a.b.c value`, `-^attr value`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AttributeTest {
    /// `-^attr`: no WME with this attribute (and value, if given) may exist.
    pub negated: bool,
    /// The attribute path: one element for `^attr`, several for `^a.b.c`.
    pub path: TestPath,
    /// The value tests; empty when only the attribute is tested (`^attr`, `-^attr`).
    pub values: ValueTests,
    /// From `^` (or `-^`) to the end of the last value.
    pub span: Span,
}

/// One value test after an attribute, possibly followed by `+`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValueTest {
    pub value: Value,
    /// `^operator <o> +`: the test matches the acceptable-preference WME.
    pub acceptable: bool,
    pub span: Span,
}

/// What can stand in a value position of a condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Value {
    /// An ordinary test.
    Test(Test),
    /// A structured value `(^b c ^d <e>)` or `(<x> ^b c)`: an object linked through this
    /// attribute, tested in place. `id` is the object's identifier test when the text names
    /// one, as in `^chain (<c1> ^to <c2>)`; without one the compiler gives the object a fresh
    /// variable.
    Structured { id: Option<Test>, attributes: Vec<AttributeTest>, span: Span },
}

/// A test on one field of a WME.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Test {
    /// `<x>`: binds the variable, or tests equality with its binding.
    Variable(Variable),
    /// A constant: equality with it.
    Constant(Constant),
    /// An identifier written by the program (justifications only; source never has these).
    Identifier(IdentifierRef),
    /// `<> <x>`, `> 3`, `<=> 1.0`, `@ <x>`, ...: a relation with a variable or a constant.
    Relation { relation: Relation, operand: Operand, span: Span },
    /// `@+` (is linked to a long-term identifier) or `@-` (is not).
    Unary { test: UnaryTest, span: Span },
    /// `<< a b c >>`: equality with one of the constants.
    Disjunction { constants: Vec<Constant>, span: Span },
    /// `{ <x> > 3 <> 5 }`: every test must hold.
    Conjunction { tests: Vec<Test>, span: Span },
}

impl Test {
    pub fn span(&self) -> Span {
        match self {
            Test::Variable(v) => v.span,
            Test::Constant(c) => c.span,
            Test::Identifier(i) => i.span,
            Test::Relation { span, .. }
            | Test::Unary { span, .. }
            | Test::Disjunction { span, .. }
            | Test::Conjunction { span, .. } => *span,
        }
    }
}

/// The relations of a relational test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Relation {
    /// `=`: equal (as a bare variable or constant is).
    Equal,
    /// `<>`.
    NotEqual,
    /// `<`.
    Less,
    /// `>`.
    Greater,
    /// `<=`.
    LessOrEqual,
    /// `>=`.
    GreaterOrEqual,
    /// `<=>`: of the same type (both identifiers, both integers, ...).
    SameType,
    /// `@`: linked to the same long-term identifier.
    SameLti,
    /// `!@`: not linked to the same long-term identifier.
    NotSameLti,
}

impl Relation {
    pub fn as_str(self) -> &'static str {
        match self {
            Relation::Equal => "=",
            Relation::NotEqual => "<>",
            Relation::Less => "<",
            Relation::Greater => ">",
            Relation::LessOrEqual => "<=",
            Relation::GreaterOrEqual => ">=",
            Relation::SameType => "<=>",
            Relation::SameLti => "@",
            Relation::NotSameLti => "!@",
        }
    }
}

/// The unary tests of Soar 9.6 on long-term identifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum UnaryTest {
    /// `@+`.
    IsLti,
    /// `@-`.
    IsNotLti,
}

impl UnaryTest {
    pub fn as_str(self) -> &'static str {
        match self {
            UnaryTest::IsLti => "@+",
            UnaryTest::IsNotLti => "@-",
        }
    }
}

/// The right side of a relational test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Operand {
    Variable(Variable),
    Constant(Constant),
    Identifier(IdentifierRef),
}

/// `<name>`; `name` is kept without the angle brackets.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct Variable {
    pub name: CompactString,
    pub span: Span,
}

/// A constant with its span.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constant {
    pub value: ConstantValue,
    pub span: Span,
}

/// The three kinds of constants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum ConstantValue {
    /// A symbolic constant, already unquoted and unescaped.
    Symbol(CompactString),
    Integer(i64),
    Float(f64),
}

/// A working-memory identifier written out by the program, such as `S1` in a justification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct IdentifierRef {
    pub letter: char,
    pub number: u64,
    pub span: Span,
}

// ---------------------------------------------------------------------------------------------
// Actions
// ---------------------------------------------------------------------------------------------

/// One element of a production's right-hand side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Action {
    /// `(<id> ^attr value [prefs] ...)`: make preferences (and so WMEs).
    Make(MakeAction),
    /// A stand-alone function call: `(write ...)`, `(halt)`, `(cmd ...)`.
    Call(FunctionCall),
}

impl Action {
    pub fn span(&self) -> Span {
        match self {
            Action::Make(make) => make.span,
            Action::Call(call) => call.span,
        }
    }
}

/// `(<id> ^attr value ...)` on the right-hand side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MakeAction {
    /// The object the preferences are for: a variable in source, an identifier in
    /// justifications.
    pub id: RhsValue,
    pub attributes: Vec<RhsAttribute>,
    pub span: Span,
}

/// `^attr value [prefs], value [prefs] ...` in an action; `^a.b.c value` keeps its path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RhsAttribute {
    pub path: RhsPath,
    pub values: RhsValues,
    pub span: Span,
}

/// A value made by an action and the preferences given for it. No preference means `+`
/// (acceptable), as in Soar; `^operator <o> + =` lists two.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RhsValueItem {
    pub value: RhsValue,
    pub preferences: Vec<PreferenceItem>,
    pub span: Span,
}

/// A preference as written, with its span.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PreferenceItem {
    pub preference: Preference,
    pub span: Span,
}

/// The preferences of Soar 9.6. Binary forms carry their referent; a numeric indifferent
/// preference is a binary indifferent one whose referent is a number (`= 0.5`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Preference {
    /// `+`.
    Acceptable,
    /// `-`: reject; on a non-operator attribute this removes the WME.
    Reject,
    /// `!`.
    Require,
    /// `~`.
    Prohibit,
    /// `>` with no referent.
    Best,
    /// `<` with no referent.
    Worst,
    /// `=` with no referent.
    UnaryIndifferent,
    /// `> value`.
    Better(RhsValue),
    /// `< value`.
    Worse(RhsValue),
    /// `= value`: binary indifferent, or numeric indifferent when the value is a number.
    BinaryIndifferent(RhsValue),
}

/// A value on the right-hand side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RhsValue {
    Variable(Variable),
    Constant(Constant),
    /// An identifier written by the program (justifications only).
    Identifier(IdentifierRef),
    /// `(name arg ...)`.
    Call(FunctionCall),
}

impl RhsValue {
    pub fn span(&self) -> Span {
        match self {
            RhsValue::Variable(v) => v.span,
            RhsValue::Constant(c) => c.span,
            RhsValue::Identifier(i) => i.span,
            RhsValue::Call(call) => call.span,
        }
    }
}

/// `(name arg ...)`: an RHS function call. Which names exist is the compiler's question.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FunctionCall {
    pub name: Name,
    pub args: Vec<RhsValue>,
    pub span: Span,
}

// ---------------------------------------------------------------------------------------------
// smem --add
// ---------------------------------------------------------------------------------------------

/// `smem --add { (<id> ^attr value ...) ... }`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmemAdd {
    pub objects: Vec<SmemObject>,
    /// From `smem` to the closing brace.
    pub span: Span,
}

/// One `(<id> ^attr value ...)` of an `smem --add` body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmemObject {
    pub id: SmemNode,
    pub attributes: Vec<SmemAttribute>,
    pub span: Span,
}

/// `^attr value value ...` in an `smem --add` body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmemAttribute {
    pub attr: Constant,
    pub values: Vec<SmemValue>,
    pub span: Span,
}

/// A value in an `smem --add` body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum SmemValue {
    Constant(Constant),
    Node(SmemNode),
}

/// One `(<id> ^attr value ... -^attr ...)` of an `smem --query` cue or an `smem --remove`
/// clause: an `smem --add` object whose attributes may be negated or have no value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmemCueObject {
    pub id: SmemNode,
    pub attributes: Vec<SmemCueAttribute>,
    pub span: Span,
}

/// `^attr value ...`, `^attr` or `-^attr ...` in a cue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmemCueAttribute {
    pub negated: bool,
    pub attr: Constant,
    pub values: Vec<SmemValue>,
    pub span: Span,
}

/// An object of an `smem --add` body: a variable naming a new or shared object, or `@N`, an
/// existing long-term identifier.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum SmemNode {
    Variable(Variable),
    Lti { number: u64, span: Span },
}

// ---------------------------------------------------------------------------------------------
// Commands
// ---------------------------------------------------------------------------------------------

/// A command other than `sp` and `smem --add`: its name and words, each with its span.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Command {
    pub name: Word,
    pub args: Vec<Word>,
    /// From the name to the end of the last word.
    pub span: Span,
}

/// One word of a command.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Word {
    /// The word's text: for `{...}` and `"..."`, what is between the delimiters.
    pub text: String,
    pub quoting: Quoting,
    pub span: Span,
}

/// How a command word was delimited in the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Quoting {
    Bare,
    /// `{...}`: taken literally.
    Braces,
    /// `"..."`.
    Quotes,
}

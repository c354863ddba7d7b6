//! The rule IR: a production after checking, with variables numbered, dot paths and structured
//! values expanded, several values per attribute split into one condition each, and every test
//! on a field normalised into a conjunction of simple tests.
//!
//! Conditions stay in source order here; the order the matcher uses is chosen when the rule is
//! added to a network (see `order`), so the IR of a rule does not depend on what else is
//! loaded.

use compact_str::CompactString;
use serde::Serialize;
use smallvec::SmallVec;
use tern_grammar::Span;
use tern_grammar::ast::{Flag, Relation};

use crate::functions::FunctionId;
use crate::symbols::Symbol;

/// A variable of one rule, numbered from 0 in order of first appearance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct VarId(pub u32);

impl VarId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The three fields of a WME.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Field {
    Id = 0,
    Attr = 1,
    Value = 2,
}

impl Field {
    pub const ALL: [Field; 3] = [Field::Id, Field::Attr, Field::Value];

    pub fn name(self) -> &'static str {
        match self {
            Field::Id => "id",
            Field::Attr => "attr",
            Field::Value => "value",
        }
    }
}

/// What the rule knows about one of its variables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariableInfo {
    /// The name without angle brackets; generated variables have a `*` in their name, as
    /// Soar's do (`p*1`), so they can never clash with a variable a person wrote.
    pub name: CompactString,
    pub role: VariableRole,
}

/// Where a variable gets its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum VariableRole {
    /// Bound by a positive condition outside every negation.
    Bound,
    /// Appears only inside negated conditions; local to them.
    NegationLocal,
    /// Appears only on the right-hand side: each firing makes a new identifier for it.
    NewIdentifier,
}

/// One simple test on a field. A field's tests are a conjunction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum FieldTest {
    /// Binds the variable (at its first occurrence in match order) or tests equality with it.
    Variable(VarId),
    /// Equality with a constant (or with a literal identifier, in justifications).
    Constant(Symbol),
    /// A relation other than equality with a variable.
    RelationToVariable(Relation, VarId),
    /// A relation other than equality with a constant.
    RelationToConstant(Relation, Symbol),
    /// Equality with one of several constants.
    Disjunction(Box<[Symbol]>),
    /// `@+`: the value is an identifier linked to a long-term identifier.
    IsLti,
    /// `@-`: the value is not linked to a long-term identifier.
    IsNotLti,
    /// `state` on the identifier field: the identifier is a state.
    Goal,
    /// `impasse` on the identifier field: the identifier is an impasse.
    Impasse,
}

/// The tests on the three fields of one WME.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Triple {
    pub id: SmallVec<[FieldTest; 2]>,
    pub attr: SmallVec<[FieldTest; 1]>,
    pub value: SmallVec<[FieldTest; 2]>,
    /// The condition matches acceptable-preference WMEs (`^operator <o> +`).
    pub acceptable: bool,
    /// The source text the condition came from.
    pub span: Span,
}

impl Triple {
    pub fn field(&self, field: Field) -> &[FieldTest] {
        match field {
            Field::Id => &self.id,
            Field::Attr => &self.attr,
            Field::Value => &self.value,
        }
    }

    /// The variable bound (or tested for equality) in a field, if there is one.
    pub fn variable_in(&self, field: Field) -> Option<VarId> {
        self.field(field).iter().find_map(|test| match test {
            FieldTest::Variable(var) => Some(*var),
            _ => None,
        })
    }

    /// Every variable the triple mentions, in field order.
    pub fn variables(&self) -> impl Iterator<Item = VarId> + '_ {
        Field::ALL.into_iter().flat_map(|field| self.field(field)).filter_map(|test| match test {
            FieldTest::Variable(var) | FieldTest::RelationToVariable(_, var) => Some(*var),
            _ => None,
        })
    }

    /// Variables equality-tested (so bound, at their first occurrence) by the triple.
    pub fn equality_variables(&self) -> impl Iterator<Item = VarId> + '_ {
        Field::ALL.into_iter().flat_map(|field| self.field(field)).filter_map(|test| match test {
            FieldTest::Variable(var) => Some(*var),
            _ => None,
        })
    }
}

/// A condition of the IR.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Condition {
    Positive(Triple),
    /// No WME may match the triple.
    Negative(Triple),
    /// No combination of WMEs may match all the conditions together (`-{ ... }`).
    Conjunctive {
        conditions: Vec<Condition>,
        span: Span,
    },
}

impl Condition {
    pub fn span(&self) -> Span {
        match self {
            Condition::Positive(triple) | Condition::Negative(triple) => triple.span,
            Condition::Conjunctive { span, .. } => *span,
        }
    }

    /// Every variable mentioned by the condition, nested conditions included.
    pub fn variables(&self, into: &mut Vec<VarId>) {
        match self {
            Condition::Positive(triple) | Condition::Negative(triple) => {
                into.extend(triple.variables())
            }
            Condition::Conjunctive { conditions, .. } => {
                for condition in conditions {
                    condition.variables(into);
                }
            }
        }
    }
}

/// The preference an action makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum PreferenceKind {
    Acceptable,
    Reject,
    Require,
    Prohibit,
    Best,
    Worst,
    UnaryIndifferent,
    Better,
    Worse,
    BinaryIndifferent,
    /// `= number` on an operator: numeric indifferent.
    NumericIndifferent,
}

impl PreferenceKind {
    /// Whether the preference has a referent (`> <o2>`, `= 0.5`).
    pub fn is_binary(self) -> bool {
        matches!(
            self,
            PreferenceKind::Better
                | PreferenceKind::Worse
                | PreferenceKind::BinaryIndifferent
                | PreferenceKind::NumericIndifferent
        )
    }

    /// The symbol Soar prints for the preference.
    pub fn symbol(self) -> &'static str {
        match self {
            PreferenceKind::Acceptable => "+",
            PreferenceKind::Reject => "-",
            PreferenceKind::Require => "!",
            PreferenceKind::Prohibit => "~",
            PreferenceKind::Best | PreferenceKind::Better => ">",
            PreferenceKind::Worst | PreferenceKind::Worse => "<",
            PreferenceKind::UnaryIndifferent
            | PreferenceKind::BinaryIndifferent
            | PreferenceKind::NumericIndifferent => "=",
        }
    }
}

/// A value computed on the right-hand side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RhsValue {
    Variable(VarId),
    Constant(Symbol),
    Call(Box<FunctionCall>),
}

/// A call of a registered RHS function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FunctionCall {
    pub function: FunctionId,
    /// The name as written, for traces and errors.
    pub name: Box<str>,
    pub args: Vec<RhsValue>,
    pub span: Span,
}

/// One action of the IR: one preference, or one stand-alone function call.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Action {
    Make(MakeAction),
    Call(FunctionCall),
}

/// `(id ^attr value preference [referent])`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MakeAction {
    pub id: RhsValue,
    pub attr: RhsValue,
    pub value: RhsValue,
    pub preference: PreferenceKind,
    pub referent: Option<RhsValue>,
    pub span: Span,
}

/// What kind of production a rule is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum RuleKind {
    User,
    Default,
    Chunk,
    Justification,
    Template,
}

/// Support declared with `:o-support` / `:i-support`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum DeclaredSupport {
    None,
    OSupport,
    ISupport,
}

/// A checked production.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rule {
    pub name: CompactString,
    pub doc: Option<String>,
    pub kind: RuleKind,
    pub declared_support: DeclaredSupport,
    pub interrupt: bool,
    /// Conditions in source order, with paths and multiple values expanded.
    pub conditions: Vec<Condition>,
    pub actions: Vec<Action>,
    pub variables: Vec<VariableInfo>,
    pub span: Span,
}

impl Rule {
    pub fn variable(&self, var: VarId) -> &VariableInfo {
        &self.variables[var.index()]
    }

    /// Soar's reinforcement-learning rules: the only action is one numeric-indifferent
    /// preference for an operator.
    pub fn is_rl_rule(&self) -> bool {
        matches!(
            self.actions.as_slice(),
            [Action::Make(MakeAction { preference: PreferenceKind::NumericIndifferent, .. })]
        )
    }

    pub fn flags(&self) -> Vec<Flag> {
        let mut flags = Vec::new();
        match self.kind {
            RuleKind::Default => flags.push(Flag::Default),
            RuleKind::Chunk => flags.push(Flag::Chunk),
            RuleKind::Justification => flags.push(Flag::Justification),
            RuleKind::Template => flags.push(Flag::Template),
            RuleKind::User => {}
        }
        match self.declared_support {
            DeclaredSupport::OSupport => flags.push(Flag::OSupport),
            DeclaredSupport::ISupport => flags.push(Flag::ISupport),
            DeclaredSupport::None => {}
        }
        if self.interrupt {
            flags.push(Flag::Interrupt);
        }
        flags
    }
}

//! `without_spans()` for every syntax-tree node: the same tree with every span set to
//! [`Span::SYNTHETIC`], so that two trees can be compared by shape alone, as the round-trip
//! tests and the chunker's duplicate checks do.

use crate::ast::*;
use crate::span::Span;

/// Sets every span in a node, and in everything below it, to [`Span::SYNTHETIC`].
trait StripSpans {
    fn strip_spans(&mut self);
}

impl<T: StripSpans> StripSpans for Vec<T> {
    fn strip_spans(&mut self) {
        for node in self {
            node.strip_spans();
        }
    }
}

impl<T: StripSpans, const N: usize> StripSpans for smallvec::SmallVec<[T; N]> {
    fn strip_spans(&mut self) {
        for node in self {
            node.strip_spans();
        }
    }
}

impl<T: StripSpans> StripSpans for Option<T> {
    fn strip_spans(&mut self) {
        if let Some(node) = self {
            node.strip_spans();
        }
    }
}

impl StripSpans for Span {
    fn strip_spans(&mut self) {
        *self = Span::SYNTHETIC;
    }
}

macro_rules! strip_fields {
    ($type:ty { $($field:ident),* }) => {
        impl StripSpans for $type {
            fn strip_spans(&mut self) {
                $(self.$field.strip_spans();)*
            }
        }
    };
}

strip_fields!(SourceFile { items });
strip_fields!(Production { name, doc, flags, conditions, actions, span });
strip_fields!(Name { span });
strip_fields!(DocString { span });
strip_fields!(FlagItem { span });
strip_fields!(ConditionBlock { id, attributes, span });
strip_fields!(AttributeTest { path, values, span });
strip_fields!(ValueTest { value, span });
strip_fields!(Variable { span });
strip_fields!(Constant { span });
strip_fields!(IdentifierRef { span });
strip_fields!(MakeAction { id, attributes, span });
strip_fields!(RhsAttribute { path, values, span });
strip_fields!(RhsValueItem { value, preferences, span });
strip_fields!(PreferenceItem { preference, span });
strip_fields!(FunctionCall { name, args, span });
strip_fields!(SmemAdd { objects, span });
strip_fields!(SmemObject { id, attributes, span });
strip_fields!(SmemAttribute { attr, values, span });
strip_fields!(Command { name, args, span });
strip_fields!(Word { span });

impl StripSpans for Item {
    fn strip_spans(&mut self) {
        match self {
            Item::Production(production) => production.strip_spans(),
            Item::SmemAdd(smem) => smem.strip_spans(),
            Item::Command(command) => command.strip_spans(),
        }
    }
}

impl StripSpans for Condition {
    fn strip_spans(&mut self) {
        match self {
            Condition::Positive(block) => block.strip_spans(),
            Condition::Negative { block, span } => {
                block.strip_spans();
                span.strip_spans();
            }
            Condition::Group { conditions, span, .. } => {
                conditions.strip_spans();
                span.strip_spans();
            }
        }
    }
}

impl StripSpans for Value {
    fn strip_spans(&mut self) {
        match self {
            Value::Test(test) => test.strip_spans(),
            Value::Structured { id, attributes, span } => {
                id.strip_spans();
                attributes.strip_spans();
                span.strip_spans();
            }
        }
    }
}

impl StripSpans for Test {
    fn strip_spans(&mut self) {
        match self {
            Test::Variable(variable) => variable.strip_spans(),
            Test::Constant(constant) => constant.strip_spans(),
            Test::Identifier(identifier) => identifier.strip_spans(),
            Test::Relation { operand, span, .. } => {
                operand.strip_spans();
                span.strip_spans();
            }
            Test::Unary { span, .. } => span.strip_spans(),
            Test::Disjunction { constants, span } => {
                constants.strip_spans();
                span.strip_spans();
            }
            Test::Conjunction { tests, span } => {
                tests.strip_spans();
                span.strip_spans();
            }
        }
    }
}

impl StripSpans for Operand {
    fn strip_spans(&mut self) {
        match self {
            Operand::Variable(variable) => variable.strip_spans(),
            Operand::Constant(constant) => constant.strip_spans(),
            Operand::Identifier(identifier) => identifier.strip_spans(),
        }
    }
}

impl StripSpans for Action {
    fn strip_spans(&mut self) {
        match self {
            Action::Make(make) => make.strip_spans(),
            Action::Call(call) => call.strip_spans(),
        }
    }
}

impl StripSpans for Preference {
    fn strip_spans(&mut self) {
        match self {
            Preference::Better(value)
            | Preference::Worse(value)
            | Preference::BinaryIndifferent(value) => {
                value.strip_spans();
            }
            Preference::Acceptable
            | Preference::Reject
            | Preference::Require
            | Preference::Prohibit
            | Preference::Best
            | Preference::Worst
            | Preference::UnaryIndifferent => {}
        }
    }
}

impl StripSpans for RhsValue {
    fn strip_spans(&mut self) {
        match self {
            RhsValue::Variable(variable) => variable.strip_spans(),
            RhsValue::Constant(constant) => constant.strip_spans(),
            RhsValue::Identifier(identifier) => identifier.strip_spans(),
            RhsValue::Call(call) => call.strip_spans(),
        }
    }
}

impl StripSpans for SmemValue {
    fn strip_spans(&mut self) {
        match self {
            SmemValue::Constant(constant) => constant.strip_spans(),
            SmemValue::Node(node) => node.strip_spans(),
        }
    }
}

impl StripSpans for SmemNode {
    fn strip_spans(&mut self) {
        match self {
            SmemNode::Variable(variable) => variable.strip_spans(),
            SmemNode::Lti { span, .. } => span.strip_spans(),
        }
    }
}

macro_rules! without_spans {
    ($($type:ty),* $(,)?) => {
        $(
            impl $type {
                /// The same node with every span set to [`Span::SYNTHETIC`], for comparing
                /// shapes.
                pub fn without_spans(&self) -> $type {
                    let mut copy = self.clone();
                    copy.strip_spans();
                    copy
                }
            }
        )*
    };
}

without_spans!(
    SourceFile,
    Item,
    Production,
    Name,
    DocString,
    FlagItem,
    Condition,
    ConditionBlock,
    AttributeTest,
    ValueTest,
    Value,
    Test,
    Operand,
    Variable,
    Constant,
    IdentifierRef,
    Action,
    MakeAction,
    RhsAttribute,
    RhsValueItem,
    PreferenceItem,
    Preference,
    RhsValue,
    FunctionCall,
    SmemAdd,
    SmemObject,
    SmemAttribute,
    SmemValue,
    SmemNode,
    Command,
    Word,
);

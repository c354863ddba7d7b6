//! A frame as a tree of attributes and values: the layout a bridge gives it on the agent's
//! input link (one identifier a tree, one WME an attribute), and the text `tern language
//! parse` prints, which shows that layout.
//!
//! The attribute names are the frame's field names in kebab case, except that a list is a
//! multi-valued attribute named in the singular (`adjectives` is `^adjective`, `modifiers`
//! is `^modifier`, `new-words` is `^new-word`), as Soar rules test one value at a time. A
//! field that is empty, none or false has no attribute at all.

use crate::frame::{Clause, Frame, Message, Modifier, Reference};

/// One attribute of a tree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attribute {
    pub name: &'static str,
    pub value: Value,
}

/// The value of an attribute: a constant or another tree (an identifier, in working memory).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Value {
    Constant(String),
    Tree(Vec<Attribute>),
}

/// Adds attributes in order.
#[derive(Default)]
struct Builder(Vec<Attribute>);

impl Builder {
    fn constant(&mut self, name: &'static str, value: impl Into<String>) {
        self.0.push(Attribute { name, value: Value::Constant(value.into()) });
    }

    fn optional(&mut self, name: &'static str, value: Option<&String>) {
        if let Some(value) = value {
            self.constant(name, value.clone());
        }
    }

    fn flag(&mut self, name: &'static str, set: bool) {
        if set {
            self.constant(name, "true");
        }
    }

    fn each(&mut self, name: &'static str, values: &[String]) {
        for value in values {
            self.constant(name, value.clone());
        }
    }

    fn tree(&mut self, name: &'static str, attributes: Vec<Attribute>) {
        self.0.push(Attribute { name, value: Value::Tree(attributes) });
    }
}

impl Frame {
    /// The frame as a tree (without its text, which a bridge may add as `^text`).
    pub fn attributes(&self) -> Vec<Attribute> {
        let mut builder = Builder::default();
        builder.constant("type", self.message.kind());
        match &self.message {
            Message::Command(clause)
            | Message::Statement(clause)
            | Message::GoalStatement(clause) => clause_attributes(&mut builder, clause),
            Message::Answer(answer) => builder.tree("object", reference_tree(&answer.object)),
            Message::YesNo(yes_no) => builder.constant("answer", yes_no.answer.name()),
        }
        builder.0
    }

    /// The sentence (on one line), then its tree one attribute a line, indented by depth:
    ///
    /// ```text
    /// Turn around
    ///   ^type command
    ///   ^verb turn
    ///   ^verb-form base
    ///   ^adverb around
    /// ```
    pub fn to_text(&self) -> String {
        let mut text = self.text.split_whitespace().collect::<Vec<_>>().join(" ");
        text.push('\n');
        write_tree(&mut text, &self.attributes(), 1);
        text
    }
}

fn clause_attributes(builder: &mut Builder, clause: &Clause) {
    if let Some(subject) = &clause.subject {
        builder.tree("subject", reference_tree(subject));
    }
    builder.constant("verb", clause.verb.clone());
    builder.constant("verb-form", clause.verb_form.name());
    builder.flag("new-verb", clause.new_verb);
    builder.flag("negated", clause.negated);
    builder.optional("adverb", clause.adverb.as_ref());
    if let Some(recipient) = &clause.recipient {
        builder.tree("recipient", reference_tree(recipient));
    }
    if let Some(object) = &clause.object {
        builder.tree("object", reference_tree(object));
    }
    builder.each("adjective", &clause.adjectives);
    for modifier in &clause.modifiers {
        builder.tree("modifier", modifier_tree(modifier));
    }
    builder.optional("quote", clause.quote.as_ref());
    if let Some(until) = &clause.until {
        let mut inner = Builder::default();
        clause_attributes(&mut inner, until);
        builder.tree("until", inner.0);
    }
}

fn reference_tree(reference: &Reference) -> Vec<Attribute> {
    let mut builder = Builder::default();
    builder.constant("determiner", reference.determiner.name());
    builder.optional("pronoun", reference.pronoun.as_ref());
    builder.optional("name", reference.name.as_ref());
    builder.each("adjective", &reference.adjectives);
    builder.optional("noun", reference.noun.as_ref());
    builder.flag("plural", reference.plural);
    builder.each("new-word", &reference.new_words);
    if let Some(possessor) = &reference.possessor {
        builder.tree("possessor", reference_tree(possessor));
    }
    for modifier in &reference.modifiers {
        builder.tree("modifier", modifier_tree(modifier));
    }
    if let Some(relative) = &reference.relative {
        let mut inner = Builder::default();
        clause_attributes(&mut inner, relative);
        builder.tree("relative", inner.0);
    }
    builder.0
}

fn modifier_tree(modifier: &Modifier) -> Vec<Attribute> {
    let mut builder = Builder::default();
    builder.constant("preposition", modifier.preposition.clone());
    builder.tree("object", reference_tree(&modifier.object));
    builder.0
}

fn write_tree(text: &mut String, attributes: &[Attribute], depth: usize) {
    for attribute in attributes {
        let indent = "  ".repeat(depth);
        match &attribute.value {
            Value::Constant(value) => {
                text.push_str(&format!("{indent}^{} {}\n", attribute.name, constant(value)));
            }
            Value::Tree(children) => {
                text.push_str(&format!("{indent}^{}\n", attribute.name));
                write_tree(text, children, depth + 1);
            }
        }
    }
}

/// A constant as Soar writes it: bare when it is a plain symbol, else between bars.
fn constant(value: &str) -> String {
    let plain = value.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && value.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if plain { value.to_owned() } else { format!("|{}|", value.replace('|', "\\|")) }
}

//! The instructor's messages on the input link, as frames (`^io.input-link.interaction`).
//!
//! A sentence the instructor types (or an answer the scenario gives for the instructor) is
//! parsed by `tern-language` into a frame; the bridge puts it under the interaction link as
//! one identifier a tree, following [`tern_language::Frame::attributes`], with the message's
//! number in the dialogue (`^id`), who said it and the sentence. Every reference also gets
//! `^words`, its adjectives and noun (or its name) joined by spaces as they were written
//! (`copy room`), since working memory keeps no order among the `^adjective`s and the
//! building names its rooms that way. A message stays on the link until the robot says
//! something after it (a `say`: its answer) or until it is one of more than
//! [`MESSAGES_KEPT`] messages (replaced by newer ones). docs/ROBOT.md has the layout.
//!
//! This is translation only: what a message means, what its references refer to and what
//! the robot does about it are the standard library's rules.

use tern_compiler::symbols::Symbol;
use tern_language::{Attribute, Frame};
use tern_runtime::io::InputLink;

use crate::links::{Node, Value};

/// The instructor's messages kept on the link at most; an older one is taken off when a new
/// one comes.
pub const MESSAGES_KEPT: usize = 8;

/// A message for the link: its number in the dialogue, the sentence, and its frame (`None`
/// when it does not parse: it goes on the link as `^type not-understood`).
#[derive(Debug, Clone)]
pub struct Incoming {
    pub number: u64,
    pub text: String,
    pub frame: Option<Frame>,
}

/// What the bridge put under `^interaction`.
#[derive(Debug)]
pub struct InteractionLink {
    node: Node,
    /// Each message on the link: its number and every node of its tree, root first.
    messages: Vec<(u64, Vec<Node>)>,
}

impl InteractionLink {
    pub fn create(io: &mut InputLink<'_>) -> InteractionLink {
        InteractionLink { node: Node::new(io, b'I'), messages: Vec::new() }
    }

    pub fn id(&self) -> Symbol {
        self.node.id()
    }

    /// Puts new messages on the link and takes off those the robot answered (numbers below
    /// `answered_through`) or that more than [`MESSAGES_KEPT`] newer ones replaced.
    pub fn update(
        &mut self,
        io: &mut InputLink<'_>,
        incoming: Vec<Incoming>,
        answered_through: u64,
    ) {
        for message in incoming {
            let mut nodes = Vec::new();
            let root = match &message.frame {
                Some(frame) => write_tree(io, b'M', &frame.attributes(), &mut nodes),
                None => {
                    let mut node = Node::new(io, b'M');
                    node.set(io, "type", Some(Value::symbol("not-understood")));
                    let id = node.id();
                    nodes.push(node);
                    id
                }
            };
            let root_node = nodes.iter_mut().find(|node| node.id() == root).expect("the root");
            root_node.set(io, "id", Some(Value::Int(message.number as i64)));
            root_node.set(io, "from", Some(Value::symbol("instructor")));
            root_node.set(io, "text", Some(Value::symbol(message.text.clone())));
            // The root is the first node made.
            nodes.sort_by_key(|node| node.id() != root);
            self.messages.push((message.number, nodes));
        }
        let excess = self.messages.len().saturating_sub(MESSAGES_KEPT);
        let mut index = 0;
        self.messages.retain_mut(|(number, nodes)| {
            index += 1;
            let keep = index > excess && *number >= answered_through;
            if !keep {
                for node in nodes.iter_mut() {
                    node.clear(io);
                }
            }
            keep
        });
        let ids: Vec<Value> =
            self.messages.iter().map(|(_, nodes)| Value::Identifier(nodes[0].id())).collect();
        self.node.set_all(io, "message", &ids);
    }
}

/// Writes a tree of attributes under a new identifier named by `letter`, keeping every node
/// made in `nodes`; returns the identifier.
fn write_tree(
    io: &mut InputLink<'_>,
    letter: u8,
    attributes: &[Attribute],
    nodes: &mut Vec<Node>,
) -> Symbol {
    let mut node = Node::new(io, letter);
    // Values of one attribute are set together (the attribute may be multi-valued).
    let mut names: Vec<&'static str> = Vec::new();
    for attribute in attributes {
        if !names.contains(&attribute.name) {
            names.push(attribute.name);
        }
    }
    for name in names {
        let mut values = Vec::new();
        for attribute in attributes.iter().filter(|attribute| attribute.name == name) {
            match &attribute.value {
                tern_language::Value::Constant(text) => values.push(Value::symbol(text.clone())),
                tern_language::Value::Tree(children) => {
                    let child = write_tree(io, letter_for(name), children, nodes);
                    values.push(Value::Identifier(child));
                }
            }
        }
        node.set_all(io, name, &values);
    }
    if let Some(words) = reference_words(attributes) {
        node.set(io, "words", Some(Value::symbol(words)));
    }
    let id = node.id();
    nodes.push(node);
    id
}

/// References are named R, prepositional phrases P, clauses C.
fn letter_for(attribute: &str) -> u8 {
    match attribute {
        "modifier" => b'P',
        "until" | "relative" => b'C',
        _ => b'R',
    }
}

/// A reference's words as written: its adjectives in order and its noun, or its name; none
/// for a tree that is no reference, or a reference of a pronoun alone.
fn reference_words(attributes: &[Attribute]) -> Option<String> {
    if !attributes.iter().any(|attribute| attribute.name == "determiner") {
        return None;
    }
    let constant = |name: &'static str| {
        attributes.iter().filter(move |attribute| attribute.name == name).filter_map(|attribute| {
            match &attribute.value {
                tern_language::Value::Constant(text) => Some(text.as_str()),
                tern_language::Value::Tree(_) => None,
            }
        })
    };
    if let Some(name) = constant("name").next() {
        return Some(name.to_owned());
    }
    let noun = constant("noun").next()?;
    let mut words: Vec<&str> = constant("adjective").collect();
    words.push(noun);
    Some(words.join(" "))
}

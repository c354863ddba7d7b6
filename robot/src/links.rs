//! What the bridge keeps on the input link, so that each input phase changes only what changed.
//!
//! Soar environments that remove and re-add every percept each cycle make the agent's rules
//! retract and fire again and fill episodic memory with copies; the robot runs for hours, so
//! the bridge keeps a mirror of every WME it made. A [`Node`] is one identifier with the
//! attributes the bridge put under it: setting a field to the value it already has touches
//! nothing, and a changed value replaces exactly one WME.

use tern_compiler::symbols::Symbol;
use tern_runtime::io::{InputLink, InputValue, InputWme};

/// A value the bridge puts on the input link.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Symbol(String),
    Int(i64),
    Float(f64),
    Identifier(Symbol),
}

impl Value {
    pub fn symbol(text: impl Into<String>) -> Value {
        Value::Symbol(text.into())
    }

    /// A float rounded to `step` (metres to centimetres, degrees to tenths), so that a change
    /// smaller than a sensor's resolution does not change working memory.
    pub fn rounded(value: f64, step: f64) -> Value {
        // Dividing the rounded count by the whole number of steps per unit gives the double
        // nearest the decimal (0.3, not 0.30000000000000004), as parsing `0.3` would.
        let per_unit = (1.0 / step).round();
        let rounded = (value * per_unit).round() / per_unit;
        // -0.0 and 0.0 are one reading.
        Value::Float(if rounded == 0.0 { 0.0 } else { rounded })
    }

    fn as_input(&self) -> InputValue<'_> {
        match self {
            Value::Symbol(text) => InputValue::Symbol(text),
            Value::Int(value) => InputValue::Int(*value),
            Value::Float(value) => InputValue::Float(*value),
            Value::Identifier(id) => InputValue::Identifier(*id),
        }
    }
}

/// One WME the bridge made, with its value.
#[derive(Debug, Clone)]
struct Field {
    wme: InputWme,
    value: Value,
}

/// An identifier on the input link (or a command on the output link the bridge reports on)
/// and the WMEs the bridge put under it, by attribute.
#[derive(Debug, Clone)]
pub struct Node {
    id: Symbol,
    fields: Vec<(&'static str, Vec<Field>)>,
}

impl Node {
    /// A new identifier, named by `letter`, not yet linked to anything.
    pub fn new(io: &mut InputLink<'_>, letter: u8) -> Node {
        Node { id: io.new_identifier(letter), fields: Vec::new() }
    }

    /// An identifier that exists already (the input link itself, a command's identifier).
    pub fn existing(id: Symbol) -> Node {
        Node { id, fields: Vec::new() }
    }

    pub fn id(&self) -> Symbol {
        self.id
    }

    /// Makes `attr` single-valued with `value`, or removes it with `None`; a value equal to
    /// the one there changes nothing.
    pub fn set(&mut self, io: &mut InputLink<'_>, attr: &'static str, value: Option<Value>) {
        match value {
            Some(value) => self.set_all(io, attr, std::slice::from_ref(&value)),
            None => self.set_all(io, attr, &[]),
        }
    }

    /// Makes the values of `attr` exactly `values` (in order, duplicates kept once), removing
    /// and adding only the difference.
    pub fn set_all(&mut self, io: &mut InputLink<'_>, attr: &'static str, values: &[Value]) {
        let position = match self.fields.iter().position(|(name, _)| *name == attr) {
            Some(position) => position,
            None => {
                if values.is_empty() {
                    return;
                }
                self.fields.push((attr, Vec::new()));
                self.fields.len() - 1
            }
        };
        let fields = &mut self.fields[position].1;
        fields.retain(|field| {
            let keep = values.contains(&field.value);
            if !keep {
                io.remove(field.wme);
            }
            keep
        });
        for value in values {
            if !fields.iter().any(|field| &field.value == value) {
                let wme = io.add(self.id, attr, value.as_input());
                fields.push(Field { wme, value: value.clone() });
            }
        }
        if fields.is_empty() {
            self.fields.remove(position);
        }
    }

    /// The value of a single-valued attribute the bridge set.
    pub fn get(&self, attr: &str) -> Option<&Value> {
        self.fields
            .iter()
            .find(|(name, _)| *name == attr)
            .and_then(|(_, fields)| fields.first())
            .map(|field| &field.value)
    }

    /// Removes every WME the bridge put under this identifier.
    pub fn clear(&mut self, io: &mut InputLink<'_>) {
        for (_, fields) in self.fields.drain(..) {
            for field in fields {
                io.remove(field.wme);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Value;

    #[test]
    fn rounding_gives_the_value_a_person_would_write() {
        assert_eq!(Value::rounded(0.1 + 0.2, 0.01), Value::Float(0.3));
        assert_eq!(Value::rounded(-0.001, 0.01), Value::Float(0.0));
        assert_eq!(Value::rounded(12.345_6, 0.1), Value::Float(12.3));
        assert_eq!(Value::rounded(179.96, 0.1), Value::Float(180.0));
    }
}

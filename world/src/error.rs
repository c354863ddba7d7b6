//! The errors at the crate's boundary: problems in a map file, problems in a scenario file,
//! and requests the world cannot carry out.
//!
//! Every problem in a file names the line it is on (1-based), so `tern world check` can print
//! `FILE:LINE: message`.

use std::fmt;

use thiserror::Error;

/// One problem in a map file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MapError {
    #[error("line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error("line {line}: {message}")]
    BadValue { line: usize, message: String },
    #[error("line {line}: {what} `{id}` is already used on line {first_line}")]
    DuplicateId { line: usize, what: &'static str, id: String, first_line: usize },
    #[error("line {line}: location {id} reaches outside the floor of {width} x {depth} m")]
    OutsideFloor { line: usize, id: String, width: String, depth: String },
    #[error("line {line}: location {id} overlaps location {other} (line {other_line})")]
    Overlap { line: usize, id: String, other: String, other_line: usize },
    #[error("line {line}: door at {at} is not on a wall between two locations")]
    DoorNotOnWall { line: usize, at: String },
    #[error("line {line}: door at {at} is on the walls of three or more locations: {locations}")]
    DoorAmbiguous { line: usize, at: String, locations: String },
    #[error(
        "line {line}: door at {at} is {width} m wide but the wall between {first} and {second} is only {wall} m long there"
    )]
    DoorTooWide {
        line: usize,
        at: String,
        width: String,
        first: String,
        second: String,
        wall: String,
    },
    #[error("line {line}: door at {at} overlaps the door at {other_at} (line {other_line})")]
    DoorsOverlap { line: usize, at: String, other_at: String, other_line: usize },
    #[error("line {line}: {what} names location `{name}`, which is not in the map")]
    UnknownLocation { line: usize, what: String, name: String },
    #[error("line {line}: {what} at {at} is inside a wall (closer than {clearance} m to it)")]
    InsideWall { line: usize, what: String, at: String, clearance: String },
    #[error("line {line}: {what} at {at} is in no location")]
    OutsideLocations { line: usize, what: String, at: String },
    #[error(
        "line {line}: location {id} ({name}) cannot be reached from the robot's start in {start}"
    )]
    Unreachable { line: usize, id: String, name: String, start: String },
}

impl MapError {
    /// The line of the map file the problem is on.
    pub fn line(&self) -> usize {
        match self {
            MapError::Syntax { line, .. }
            | MapError::BadValue { line, .. }
            | MapError::DuplicateId { line, .. }
            | MapError::OutsideFloor { line, .. }
            | MapError::Overlap { line, .. }
            | MapError::DoorNotOnWall { line, .. }
            | MapError::DoorAmbiguous { line, .. }
            | MapError::DoorTooWide { line, .. }
            | MapError::DoorsOverlap { line, .. }
            | MapError::UnknownLocation { line, .. }
            | MapError::InsideWall { line, .. }
            | MapError::OutsideLocations { line, .. }
            | MapError::Unreachable { line, .. } => *line,
        }
    }

    /// The message without its `line N: ` prefix.
    pub fn message(&self) -> String {
        without_line(self.to_string())
    }
}

/// Every problem found in one map file, in line order.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct MapErrors(pub Vec<MapError>);

impl fmt::Display for MapErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_lines(f, &self.0)
    }
}

/// One problem in a scenario file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    #[error("line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error("line {line}: `{who}` is neither a person in the map nor `instructor`")]
    UnknownPerson { line: usize, who: String },
    #[error("line {line}: the {field} is empty")]
    Empty { line: usize, field: &'static str },
}

impl ScenarioError {
    /// The line of the scenario file the problem is on.
    pub fn line(&self) -> usize {
        match self {
            ScenarioError::Syntax { line, .. }
            | ScenarioError::UnknownPerson { line, .. }
            | ScenarioError::Empty { line, .. } => *line,
        }
    }

    /// The message without its `line N: ` prefix.
    pub fn message(&self) -> String {
        without_line(self.to_string())
    }
}

/// Each item on a line of its own.
fn write_lines(f: &mut fmt::Formatter<'_>, items: &[impl fmt::Display]) -> fmt::Result {
    for (index, item) in items.iter().enumerate() {
        if index > 0 {
            writeln!(f)?;
        }
        write!(f, "{item}")?;
    }
    Ok(())
}

fn without_line(text: String) -> String {
    match text.split_once(": ") {
        Some((_, message)) => message.to_string(),
        None => text,
    }
}

/// Every problem found in one scenario file, in line order.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct ScenarioErrors(pub Vec<ScenarioError>);

impl fmt::Display for ScenarioErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_lines(f, &self.0)
    }
}

/// A request the world refuses outright (as opposed to an action that runs and fails).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    #[error("probability {0} is not between 0 and 1")]
    BadProbability(f64),
    #[error("position {at} is in no location")]
    OutsideLocations { at: String },
    #[error("position {at} is inside a wall")]
    InsideWall { at: String },
    #[error("heading {0} is not a finite number")]
    BadHeading(f64),
    #[error(
        "setting `{name}` is {value}; it must be a positive number (the field of view at most a full turn)"
    )]
    BadSetting { name: &'static str, value: f64 },
}

/// Turns byte offsets into 1-based line numbers.
#[derive(Debug)]
pub(crate) struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub(crate) fn new(source: &str) -> LineIndex {
        let starts = std::iter::once(0)
            .chain(source.match_indices('\n').map(|(offset, _)| offset + 1))
            .collect();
        LineIndex { starts }
    }

    pub(crate) fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&start| start <= offset).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_lines() {
        let index = LineIndex::new("a\nbc\n\nd");
        assert_eq!(index.line(0), 1);
        assert_eq!(index.line(1), 1);
        assert_eq!(index.line(2), 2);
        assert_eq!(index.line(5), 3);
        assert_eq!(index.line(6), 4);
    }
}

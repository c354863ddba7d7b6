//! The text table of a summary: per set, the successes over seeds and the rooms searched when
//! successful, beside the paper's figure for the same set.

use std::fmt::Write;

use crate::results::Summary;

/// The table as text, one line a set, with a header and the notes on the paper's figures.
pub fn render(summary: &Summary) -> String {
    let mut text = String::new();
    let seed_word = if summary.seeds.count == 1 { "seed" } else { "seeds" };
    let ranges: Vec<String> =
        summary.seeds.ranges.iter().map(|[start, end]| format!("{start}..{end}")).collect();
    // Writing to a String cannot fail.
    let _ = writeln!(text, "{}", summary.title);
    let _ = writeln!(
        text,
        "{} requests a seed, move probability {}, {} {seed_word} ({})",
        summary.requests,
        summary.move_probability,
        summary.seeds.count,
        ranges.join(", ")
    );
    let _ = writeln!(text);
    let width = summary.sets.iter().map(|set| set.set.label().len()).max().unwrap_or(0).max(3);
    let _ = writeln!(
        text,
        "{:width$}  {:<29}  {:<21}  paper",
        "",
        format!("successes (of {})", summary.requests),
        "rooms when successful",
    );
    let _ = writeln!(
        text,
        "{:width$}  {:>5} {:>7} {:>6} {:>8}  {:>5} {:>8} {:>6}  {:>9} {:>6}",
        "set", "seeds", "mean", "sd", "min-max", "seeds", "mean", "sd", "successes", "rooms"
    );
    let mut notes = Vec::new();
    for set in &summary.sets {
        let successes = &set.successes;
        let rooms = &set.rooms_when_successful;
        let range = match (successes.min, successes.max) {
            (Some(min), Some(max)) => format!("{min:.0}-{max:.0}"),
            _ => "-".to_string(),
        };
        let (paper_successes, paper_rooms, marker) = match &set.paper {
            Some(paper) => {
                let marker = match paper.note {
                    Some(note) => {
                        notes.push(format!("{}: {note}", set.set));
                        format!(" [{}]", notes.len())
                    }
                    None => String::new(),
                };
                (
                    format!("{}/{}", paper.successes, paper.requests),
                    format!("{:.2}", paper.rooms),
                    marker,
                )
            }
            None => ("-".to_string(), "-".to_string(), String::new()),
        };
        let _ = writeln!(
            text,
            "{:width$}  {:>5} {:>7} {:>6} {:>8}  {:>5} {:>8} {:>6}  {:>9} {:>6}{marker}",
            set.set.label(),
            set.seeds,
            number(successes.mean),
            number(successes.sd),
            range,
            rooms.count,
            number(rooms.mean),
            number(rooms.sd),
            paper_successes,
            paper_rooms
        );
    }
    if !notes.is_empty() {
        let _ = writeln!(text);
        for (index, note) in notes.iter().enumerate() {
            let _ = writeln!(text, "[{}] {note}", index + 1);
        }
    }
    text
}

fn number(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |value| format!("{value:.2}"))
}

//! results.csv: one row a (seed, set, request), written and read back.
//!
//! The columns are `seed,set,request,target,success,rooms,decisions,actions,distance,time`:
//! `set` is spelt as on the command line, `success` is 0 or 1, `rooms` the rooms searched,
//! and the last four are empty when the runner does not measure them. Numbers are written in
//! Rust's shortest form that reads back to the same value, so reading a file and writing it
//! again gives the same bytes. Reading checks the header and every field, and names the file
//! and the line of the first thing wrong.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::results::Row;
use crate::run::RequestOutcome;
use crate::strategy::StrategySet;

/// The columns of results.csv, in order.
pub const COLUMNS: [&str; 10] = [
    "seed",
    "set",
    "request",
    "target",
    "success",
    "rooms",
    "decisions",
    "actions",
    "distance",
    "time",
];

/// Something in a results.csv is wrong.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{}, line {line}: {message}", file.display())]
pub struct CsvError {
    pub file: PathBuf,
    pub line: u64,
    pub message: String,
}

/// A row read back, with the line it was on.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadRow {
    pub line: u64,
    pub row: Row,
}

/// The rows as results.csv, header first, in the order given.
pub fn write(rows: &[Row]) -> String {
    let mut writer =
        csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    // Writing to memory cannot fail, and every field is valid UTF-8.
    writer.write_record(COLUMNS).expect("writing to memory");
    let optional = |value: Option<String>| value.unwrap_or_default();
    for Row { seed, set, outcome } in rows {
        writer
            .write_record([
                seed.to_string(),
                set.label(),
                outcome.request.to_string(),
                outcome.target.clone(),
                u8::from(outcome.success).to_string(),
                outcome.rooms.to_string(),
                optional(outcome.decisions.map(|value| value.to_string())),
                optional(outcome.actions.map(|value| value.to_string())),
                optional(outcome.distance.map(|value| value.to_string())),
                optional(outcome.time.map(|value| value.to_string())),
            ])
            .expect("writing to memory");
    }
    let bytes = writer.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("the fields are UTF-8")
}

/// Reads results.csv's text; `file` names it in errors.
pub fn read(text: &str, file: &Path) -> Result<Vec<ReadRow>, CsvError> {
    let error = |line: u64, message: String| CsvError { file: file.to_path_buf(), line, message };
    let mut reader =
        csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    let mut records = reader.records();
    let header = match records.next() {
        None => {
            return Err(error(
                1,
                format!("the file is empty; expected the header `{}`", COLUMNS.join(",")),
            ));
        }
        Some(Err(csv_error)) => return Err(from_csv(csv_error, file)),
        Some(Ok(header)) => header,
    };
    if header.iter().ne(COLUMNS) {
        return Err(error(
            line_of(&header),
            format!(
                "expected the header `{}`, found `{}`",
                COLUMNS.join(","),
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let mut rows = Vec::new();
    for record in records {
        let record = record.map_err(|csv_error| from_csv(csv_error, file))?;
        let line = line_of(&record);
        let row = parse_row(&record).map_err(|message| error(line, message))?;
        rows.push(ReadRow { line, row });
    }
    Ok(rows)
}

fn line_of(record: &csv::StringRecord) -> u64 {
    record.position().map_or(0, csv::Position::line)
}

fn from_csv(csv_error: csv::Error, file: &Path) -> CsvError {
    let line = csv_error.position().map_or(0, csv::Position::line);
    let message = match csv_error.kind() {
        csv::ErrorKind::Utf8 { .. } => "the line is not valid UTF-8".to_string(),
        _ => csv_error.to_string(),
    };
    CsvError { file: file.to_path_buf(), line, message }
}

fn parse_row(record: &csv::StringRecord) -> Result<Row, String> {
    if record.len() != COLUMNS.len() {
        return Err(format!("expected {} fields, found {}", COLUMNS.len(), record.len()));
    }
    let field = |index: usize| &record[index];
    let seed = match field(0).parse::<u64>() {
        Ok(seed) if seed < u64::MAX => seed,
        _ => return Err(format!("seed `{}` is not a whole number below 2^64-1", field(0))),
    };
    let set: StrategySet = field(1).parse().map_err(|error| format!("set: {error}"))?;
    let request = match field(2).parse::<u32>() {
        Ok(request) if request >= 1 => request,
        _ => return Err(format!("request `{}` is not a whole number from 1", field(2))),
    };
    let success = match field(4) {
        "0" => false,
        "1" => true,
        other => return Err(format!("success `{other}` is not 0 or 1")),
    };
    let rooms = field(5)
        .parse::<u32>()
        .map_err(|_| format!("rooms `{}` is not a whole number", field(5)))?;
    let count = |index: usize| -> Result<Option<u64>, String> {
        let text = field(index);
        if text.is_empty() {
            return Ok(None);
        }
        text.parse::<u64>()
            .map(Some)
            .map_err(|_| format!("{} `{text}` is neither empty nor a whole number", COLUMNS[index]))
    };
    let measure = |index: usize| -> Result<Option<f64>, String> {
        let text = field(index);
        if text.is_empty() {
            return Ok(None);
        }
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(Some(value)),
            _ => Err(format!("{} `{text}` is neither empty nor a finite number", COLUMNS[index])),
        }
    };
    let outcome = RequestOutcome {
        request,
        target: field(3).to_string(),
        success,
        rooms,
        decisions: count(6)?,
        actions: count(7)?,
        distance: measure(8)?,
        time: measure(9)?,
    };
    Ok(Row { seed, set, outcome })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> &'static Path {
        Path::new("runs/a/results.csv")
    }

    fn row(seed: u64, set: &str, request: u32, target: &str) -> Row {
        let mut outcome =
            RequestOutcome::new(request, target, request.is_multiple_of(2), request + 1);
        outcome.distance = Some(0.1 + 0.2);
        outcome.decisions = Some(17);
        Row { seed, set: set.parse().unwrap(), outcome }
    }

    #[test]
    fn rows_read_back_as_written() {
        let rows = vec![row(3, "S+L", 1, "red block"), row(3, "S+L", 2, "a \"quoted\", target")];
        let text = write(&rows);
        assert_eq!(
            text,
            "seed,set,request,target,success,rooms,decisions,actions,distance,time\n\
             3,S+L,1,red block,0,2,17,,0.30000000000000004,\n\
             3,S+L,2,\"a \"\"quoted\"\", target\",1,3,17,,0.30000000000000004,\n"
        );
        let read_rows = read(&text, file()).unwrap();
        assert_eq!(read_rows.iter().map(|read| read.line).collect::<Vec<_>>(), [2, 3]);
        assert_eq!(read_rows.into_iter().map(|read| read.row).collect::<Vec<_>>(), rows);
    }

    fn error_of(text: &str) -> String {
        read(text, file()).unwrap_err().to_string()
    }

    #[test]
    fn a_bad_header_is_named() {
        assert_eq!(
            error_of(""),
            "runs/a/results.csv, line 1: the file is empty; expected the header \
             `seed,set,request,target,success,rooms,decisions,actions,distance,time`"
        );
        assert_eq!(
            error_of("seed,set,request\n"),
            "runs/a/results.csv, line 1: expected the header \
             `seed,set,request,target,success,rooms,decisions,actions,distance,time`, found \
             `seed,set,request`"
        );
    }

    #[test]
    fn a_bad_row_names_its_line_and_field() {
        let header = format!("{}\n", COLUMNS.join(","));
        let good = "0,S,1,cup,1,2,,,,\n";
        let cases = [
            ("0,S,1,cup,1,2\n", "expected 10 fields, found 6"),
            ("x,S,1,cup,1,2,,,,\n", "seed `x` is not a whole number below 2^64-1"),
            (
                "18446744073709551615,S,1,cup,1,2,,,,\n",
                "seed `18446744073709551615` is not a whole number below 2^64-1",
            ),
            ("0,S+Q,1,cup,1,2,,,,\n", "set: unknown strategy family `Q` in `S+Q`"),
            ("0,S,0,cup,1,2,,,,\n", "request `0` is not a whole number from 1"),
            ("0,S,1,cup,yes,2,,,,\n", "success `yes` is not 0 or 1"),
            ("0,S,1,cup,1,-2,,,,\n", "rooms `-2` is not a whole number"),
            ("0,S,1,cup,1,2,many,,,\n", "decisions `many` is neither empty nor a whole number"),
            ("0,S,1,cup,1,2,,,NaN,\n", "distance `NaN` is neither empty nor a finite number"),
            ("0,S,1,cup,1,2,,,,inf\n", "time `inf` is neither empty nor a finite number"),
        ];
        for (bad, message) in cases {
            let error = read(&format!("{header}{good}{bad}"), file()).unwrap_err();
            assert_eq!(error.line, 3, "{bad}");
            assert!(error.message.starts_with(message), "{bad}: {}", error.message);
        }
    }
}

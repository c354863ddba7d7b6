//! The output directory: results.csv, summary.json, table.txt, figure.svg and figure.png,
//! written from `Results` and read back for a merge. This module is the crate's only file IO.

use std::fs;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::csv_file::{self, CsvError};
use crate::figure::{self, FigureError};
use crate::merge::{self, Input, MergeError, Settings};
use crate::results::Results;
use crate::table;

/// One row a (seed, set, request).
pub const RESULTS_CSV: &str = "results.csv";
/// The settings and the statistics of every set.
pub const SUMMARY_JSON: &str = "summary.json";
/// The table the command prints.
pub const TABLE_TXT: &str = "table.txt";
/// The figure, with its text.
pub const FIGURE_SVG: &str = "figure.svg";
/// The figure, with set names and numbers only.
pub const FIGURE_PNG: &str = "figure.png";

/// The contents of the output files, made in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    pub results_csv: String,
    pub summary_json: String,
    pub table: String,
    pub figure_svg: String,
    pub figure_png: Vec<u8>,
}

/// Something went wrong with an output directory.
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("cannot create the directory {}: {error}", path.display())]
    CreateDirectory { path: PathBuf, error: std::io::Error },
    #[error("cannot write {}: {error}", path.display())]
    Write { path: PathBuf, error: std::io::Error },
    #[error("cannot read {}: {error}", path.display())]
    Read { path: PathBuf, error: std::io::Error },
    #[error("{}: not the summary.json of an experiment: {message}", path.display())]
    Summary { path: PathBuf, message: String },
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Merge(#[from] MergeError),
    #[error(transparent)]
    Figure(#[from] FigureError),
}

/// Makes every output file's contents.
pub fn render(results: &Results) -> Result<Outputs, FigureError> {
    let summary = results.summary();
    let mut summary_json = serde_json::to_string_pretty(&summary).expect("a summary serialises");
    summary_json.push('\n');
    Ok(Outputs {
        results_csv: csv_file::write(&results.rows),
        summary_json,
        table: table::render(&summary),
        figure_svg: figure::svg(&results.experiment, &summary)?,
        figure_png: figure::png(&results.experiment, &summary)?,
    })
}

/// Writes every output file into `directory`, making it if need be, and returns the paths
/// written.
#[allow(clippy::disallowed_methods, reason = "this module is the crate's file IO")]
pub fn write(results: &Results, directory: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let outputs = render(results)?;
    fs::create_dir_all(directory)
        .map_err(|error| OutputError::CreateDirectory { path: directory.to_path_buf(), error })?;
    let files: [(&str, &[u8]); 5] = [
        (RESULTS_CSV, outputs.results_csv.as_bytes()),
        (SUMMARY_JSON, outputs.summary_json.as_bytes()),
        (TABLE_TXT, outputs.table.as_bytes()),
        (FIGURE_SVG, outputs.figure_svg.as_bytes()),
        (FIGURE_PNG, &outputs.figure_png),
    ];
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = directory.join(name);
        fs::write(&path, bytes)
            .map_err(|error| OutputError::Write { path: path.clone(), error })?;
        written.push(path);
    }
    Ok(written)
}

/// Reads an output directory's summary.json (for its settings) and results.csv.
#[allow(clippy::disallowed_methods, reason = "this module is the crate's file IO")]
pub fn read(directory: &Path) -> Result<Input, OutputError> {
    let summary_file = directory.join(SUMMARY_JSON);
    let text = fs::read_to_string(&summary_file)
        .map_err(|error| OutputError::Read { path: summary_file.clone(), error })?;
    let settings: Settings = serde_json::from_str(&text).map_err(|error| OutputError::Summary {
        path: summary_file.clone(),
        message: error.to_string(),
    })?;
    let results_file = directory.join(RESULTS_CSV);
    let text = fs::read_to_string(&results_file)
        .map_err(|error| OutputError::Read { path: results_file.clone(), error })?;
    let rows = csv_file::read(&text, &results_file)?;
    Ok(Input { summary_file, results_file, settings, rows })
}

/// Reads the output directories and merges their rows, as `tern experiment merge` does; the
/// caller writes the result with `write`.
pub fn read_and_merge(directories: &[PathBuf]) -> Result<Results, OutputError> {
    let inputs =
        directories.iter().map(|directory| read(directory)).collect::<Result<Vec<_>, _>>()?;
    Ok(merge::merge(inputs)?)
}

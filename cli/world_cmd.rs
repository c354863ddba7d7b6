//! `tern world ...`: the simulated building.
//!
//! `tern world show` prints the text view of a building (the default one unless `--map` names
//! a file) and, with `--out`, writes a picture of it: SVG, or PNG without text (rasterising
//! text needs fonts the project does not install). `tern world check` reads a map file, and a
//! scenario file for it if one is given, and reports every problem with its line. Both exit
//! with 0 when all is well and 1 when a file has problems or cannot be read (read as rule
//! files are, by [`tern_session::read_source`], with the same limits and the same code as
//! `tern check`); 2 when a picture or stdout cannot be written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::{Context, bail};
use tern_session::read_source;
use tern_world::{Map, Scenario, World};

use crate::{ErrorFormat, GlobalOptions};

#[derive(Debug, clap::Subcommand)]
pub enum WorldCommand {
    /// Print the text view of a building and optionally write a picture of it.
    Show(ShowArgs),
    /// Check a map file (and a scenario file for it), reporting every problem with its line.
    Check(CheckArgs),
}

#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    /// The map file to show; the default building when not given.
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// Where to write a picture: a `.svg` file, or a `.png` file (shapes only, no text).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The map file to check.
    pub file: PathBuf,
    /// A scenario file (people's answers) to check against the map.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
}

pub fn run(command: WorldCommand, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    match command {
        WorldCommand::Show(args) => show(&args, global),
        WorldCommand::Check(args) => check(&args, global),
    }
}

/// One problem in a file, as `tern world` reports it.
#[derive(Debug)]
struct Problem<'a> {
    file: &'a str,
    line: usize,
    message: String,
}

/// Writes problems to stderr: `FILE:LINE: error: message`, or one JSON object a line.
fn report(problems: &[Problem<'_>], global: GlobalOptions) {
    let colour = global.color.for_stderr();
    let (bold, red, reset) = if colour { ("\x1b[1m", "\x1b[31m", "\x1b[0m") } else { ("", "", "") };
    for problem in problems {
        match global.error_format {
            ErrorFormat::Human => eprintln!(
                "{bold}{}:{}:{reset} {red}error:{reset} {}",
                problem.file, problem.line, problem.message
            ),
            ErrorFormat::Json => {
                let object = serde_json::json!({
                    "file": problem.file,
                    "line": problem.line,
                    "severity": "error",
                    "message": problem.message,
                });
                eprintln!("{object}");
            }
        }
    }
}

/// Reads a map or scenario file as a rule file is read; `None`, with the reason reported,
/// when it cannot be.
fn read(path: &Path, global: GlobalOptions) -> Option<String> {
    match read_source(path) {
        Ok(source) => Some(source.text),
        Err(error) => {
            match global.error_format {
                ErrorFormat::Human => eprintln!("error: {error}"),
                ErrorFormat::Json => {
                    let object = serde_json::json!({
                        "file": path.display().to_string(),
                        "severity": "error",
                        "message": error.to_string(),
                    });
                    eprintln!("{object}");
                }
            }
            None
        }
    }
}

/// Reads a map file, reporting its problems; `None` when it cannot be read or has problems.
fn load_map(path: &Path, global: GlobalOptions) -> anyhow::Result<Option<Map>> {
    let Some(source) = read(path, global) else {
        return Ok(None);
    };
    let name = path.display().to_string();
    match Map::from_toml(&source) {
        Ok(map) => Ok(Some(map)),
        Err(errors) => {
            let problems: Vec<Problem<'_>> = errors
                .0
                .iter()
                .map(|error| Problem { file: &name, line: error.line(), message: error.message() })
                .collect();
            report(&problems, global);
            Ok(None)
        }
    }
}

fn show(args: &ShowArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let map = match &args.map {
        Some(path) => match load_map(path, global)? {
            Some(map) => map,
            None => return Ok(ExitCode::FAILURE),
        },
        None => Map::default_building(),
    };
    let world = World::new(Arc::new(map), 0);
    if let Some(out) = &args.out {
        let extension = out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let bytes = match extension.as_deref() {
            Some("svg") => tern_world::picture::svg(&world)?.into_bytes(),
            Some("png") => tern_world::picture::png(&world)?,
            _ => bail!("cannot tell the picture format of {}: name it .svg or .png", out.display()),
        };
        std::fs::write(out, bytes).with_context(|| format!("cannot write {}", out.display()))?;
        if global.error_format == ErrorFormat::Human {
            eprintln!("wrote {}", out.display());
        }
    }
    crate::stdout::write(&tern_world::text::render(&world))?;
    Ok(ExitCode::SUCCESS)
}

fn check(args: &CheckArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let Some(map) = load_map(&args.file, global)? else {
        return Ok(ExitCode::FAILURE);
    };
    if let Some(path) = &args.scenario {
        let Some(source) = read(path, global) else {
            return Ok(ExitCode::FAILURE);
        };
        let name = path.display().to_string();
        if let Err(errors) = Scenario::from_toml(&source, &map) {
            let problems: Vec<Problem<'_>> = errors
                .0
                .iter()
                .map(|error| Problem { file: &name, line: error.line(), message: error.message() })
                .collect();
            report(&problems, global);
            return Ok(ExitCode::FAILURE);
        }
    }
    if global.error_format == ErrorFormat::Human {
        let rooms = map.rooms().count();
        eprintln!(
            "{}: {rooms} rooms, {} hallways, {} doors, {} objects, {} people; no problems",
            args.file.display(),
            map.locations().len() - rooms,
            map.doors().len(),
            map.objects().len(),
            map.people().len(),
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ColorChoice;

    const GLOBAL: GlobalOptions =
        GlobalOptions { color: ColorChoice::Never, error_format: ErrorFormat::Human };

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
    }

    #[test]
    fn check_accepts_the_default_building_and_its_scenario() {
        let args = CheckArgs {
            file: fixture("world/maps/building.toml"),
            scenario: Some(fixture("world/scenarios/building.toml")),
        };
        assert_eq!(check(&args, GLOBAL).expect("readable files"), ExitCode::SUCCESS);
    }

    #[test]
    fn check_rejects_a_broken_map_and_a_missing_file() {
        let args = CheckArgs {
            file: fixture("world/tests/fixtures/maps/unreachable-room.toml"),
            scenario: None,
        };
        assert_eq!(check(&args, GLOBAL).expect("a readable file"), ExitCode::FAILURE);
        // A file that cannot be read is a failure, as for `tern check`, not `tern`'s own error.
        let missing = CheckArgs { file: fixture("world/maps/no-such-map.toml"), scenario: None };
        assert_eq!(check(&missing, GLOBAL).expect("reported"), ExitCode::FAILURE);
    }

    #[test]
    fn show_writes_svg_and_png_pictures_and_refuses_other_names() {
        let folder = std::env::temp_dir().join(format!("tern-world-show-{}", std::process::id()));
        std::fs::create_dir_all(&folder).expect("a temporary folder");
        for name in ["map.svg", "map.png"] {
            let out = folder.join(name);
            let args = ShowArgs { map: None, out: Some(out.clone()) };
            assert_eq!(show(&args, GLOBAL).expect("a picture"), ExitCode::SUCCESS);
            let bytes = std::fs::read(&out).expect("the picture was written");
            let start: &[u8] = if name.ends_with("svg") { b"<svg" } else { b"\x89PNG" };
            assert!(bytes.starts_with(start), "{name}");
        }
        let args = ShowArgs { map: None, out: Some(folder.join("map.gif")) };
        let error = show(&args, GLOBAL).expect_err("not a picture format");
        assert!(error.to_string().contains("name it .svg or .png"), "{error}");
        std::fs::remove_dir_all(&folder).expect("the folder is removed");
    }
}

//! `tern`: the command-line front end of the Tern toolkit.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = tern::Cli::parse();
    match tern::finish(cli) {
        Ok(finished) => {
            // The process ends here, and its memory goes back to the system with it; freeing
            // a large agent piece by piece first would only make the user wait.
            std::mem::forget(finished.session);
            finished.code
        }
        Err(error) => {
            let (code, report) = tern::stdout::exit_for(&error);
            if report {
                eprintln!("error: {error:#}");
            }
            code
        }
    }
}

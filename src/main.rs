//! `srgnav`: the command-line tool. Parses, runs one command, prints the error chain once.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("srgnav: error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

//! `apex`: minimum-lap-time optimal control from the command line.
//!
//! The `apex` binary is [`run`]; a crate that adds models builds its own
//! binary the same way, registering its models first (docs/extending.md):
//!
//! ```no_run
//! fn main() -> std::process::ExitCode {
//!     // e.g. my_models::register();
//!     apex_cli::run()
//! }
//! ```
//!
//! Exit codes: 0 success; 1 the solve or run did not converge (results are
//! reported as such); 2 bad input (file, manifest, option).

// The doc comments of the command-line arguments are clap's `--help` text,
// written for the terminal (`[m]`, `<experiment name>`), not as rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod commands;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Minimum-lap-time optimal control of a series hybrid electric race car.
#[derive(Parser, Debug)]
#[command(name = "apex", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inspect and convert track files.
    #[command(subcommand)]
    Track(commands::track::TrackCommand),
    /// Solve one minimum-lap-time problem and print the lap time.
    Solve(commands::solve::SolveArgs),
    /// Run an experiment manifest: cases, ensembles, results and plots.
    Run(commands::run::RunArgs),
}

/// The `apex` command line: parses the process's arguments against the
/// model registry as it stands (so models registered before the call are
/// accepted values) and runs the command.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Track(cmd) => commands::track::run(cmd),
        Command::Solve(args) => commands::solve::run(args),
        Command::Run(args) => commands::run::run(args),
    };
    match outcome {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}

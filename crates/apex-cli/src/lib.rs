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
    Solve(Box<commands::solve::SolveArgs>),
    /// Run an experiment manifest: cases, ensembles, results and plots.
    Run(commands::run::RunArgs),
    /// Build the summary of a run split into shards (apex run --shard I/N).
    Merge(commands::merge::MergeArgs),
    /// Write (and submit) a Slurm job array running an experiment's shards.
    Slurm(commands::slurm::SlurmArgs),
}

/// The `apex` command line: parses the process's arguments against the
/// model registry as it stands (so models registered before the call are
/// accepted values) and runs the command.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Track(cmd) => commands::track::run(cmd),
        Command::Solve(args) => commands::solve::run(*args),
        Command::Run(args) => commands::run::run(args),
        Command::Merge(args) => commands::merge::run(args),
        Command::Slurm(args) => commands::slurm::run(args),
    };
    match outcome {
        Ok(code) => code,
        Err(err) => {
            // (what a file held may be quoted: no raw control characters)
            eprintln!("error: {}", safe_text(&format!("{err:#}")));
            ExitCode::from(2)
        }
    }
}

/// `s` with control characters other than newlines and tabs escaped.
fn safe_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control() => c.escape_default().to_string(),
            c => c.to_string(),
        })
        .collect()
}

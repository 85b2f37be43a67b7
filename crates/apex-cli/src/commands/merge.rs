//! `apex merge DIR`: the summary and figures of a run split into shards.
//!
//! Every shard (`apex run MANIFEST --shard I/N --out DIR`) writes its cases
//! into DIR; merge checks that every case has a result and that all come
//! from the manifest DIR was made for, then writes `summary.json`,
//! `summary.md` and the figures, as `apex run` does at its end. With
//! `--from OTHER`, the results in OTHER (shards written to separate
//! directories) are copied into DIR first.
//!
//! Exit codes: 0 every case converged; 1 some did not; 2 bad input (not a
//! result directory, results of another manifest, cases missing). The case
//! results are never changed.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use apex_study::{assemble, persist};
use clap::Args;

/// Arguments of `apex merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The result directory the shards wrote (`apex run --shard I/N --out DIR`).
    pub dir: PathBuf,
    /// Another result directory of the same manifest whose case results
    /// are copied into DIR first (repeatable).
    #[arg(long = "from", value_name = "OTHER")]
    pub from: Vec<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `apex merge`.
pub fn run(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let absolute = |p: &PathBuf| -> anyhow::Result<PathBuf> {
        Ok(if p.is_absolute() {
            p.clone()
        } else {
            std::env::current_dir()?.join(p)
        })
    };
    let dir = absolute(&args.dir)?;
    let from: Vec<PathBuf> = args.from.iter().map(absolute).collect::<Result<_, _>>()?;
    // Check every directory before copying anything.
    let marker = persist::read_marker(&dir)?.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: not an apex result directory (no {}); give the --out of `apex run --shard`",
            dir.display(),
            persist::MARKER
        )
    })?;
    for f in &from {
        persist::check_same_manifest(&dir, f)?;
    }
    for f in &from {
        let n = persist::import(&dir, f)?;
        if !args.quiet {
            eprintln!("apex merge: {n} case results copied from {}", f.display());
        }
    }
    // The manifest's relative paths are relative to where the run started.
    let manifest = PathBuf::from(&marker.manifest);
    if manifest.is_relative() && marker.cwd.is_dir() {
        std::env::set_current_dir(&marker.cwd)
            .with_context(|| format!("entering {}", marker.cwd.display()))?;
    }
    let (study, _) = persist::load_study(&dir)?;
    let summary = assemble(&study, &dir)?;
    if !args.quiet {
        super::run::print_summary(&summary, &dir);
    }
    Ok(super::run::exit_code(&summary))
}

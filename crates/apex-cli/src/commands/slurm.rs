//! `apex slurm MANIFEST --tasks N`: an ensemble as a Slurm job array.
//!
//! Writes two sbatch scripts into `DIR/slurm/`: `array.sbatch`, a job array
//! of N tasks, task `i` running `apex run MANIFEST --out DIR --shard
//! i/N --threads $SLURM_CPUS_PER_TASK`, and `merge.sbatch`, `apex merge
//! DIR`, to run once every task succeeded. With `--submit` both are
//! submitted (the merge with `--dependency=afterok:<array job id>`) and
//! the two job ids printed.
//!
//! The result directory must be on a filesystem every node sees, and the
//! apex binary too (the scripts call it by the absolute path of the one
//! that wrote them, or `--apex PATH`). The result directory is prepared
//! here (its manifest record written), so a directory of another manifest
//! is an error before anything is submitted.
//!
//! Exit codes: 0 written (and submitted); 2 bad input (manifest, option,
//! result directory, sbatch missing or refusing).

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, bail};
use apex_study::{ApexRunner, Mode, Shard, Study, check_results_dir, persist};
use clap::Args;

use super::run::shell_word;

/// Arguments of `apex slurm`.
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// Experiment manifest (see experiments/README.md).
    pub manifest: PathBuf,
    /// Array tasks (shards), at least 1.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub tasks: u32,
    /// CPUs per task, the `--threads` of each shard.
    #[arg(long, value_name = "C", default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    pub cpus_per_task: u16,
    /// Time limit of each task (and of the merge), in a Slurm format
    /// (`HH:MM:SS`, `MM`, `D-HH:MM:SS`).
    #[arg(long, value_name = "HH:MM:SS", value_parser = parse_time)]
    pub time: Option<String>,
    /// Slurm partition.
    #[arg(long, value_name = "P", value_parser = parse_word)]
    pub partition: Option<String>,
    /// Result directory, on a filesystem every node sees [default:
    /// results/<experiment name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The apex binary the tasks run, on a filesystem every node sees
    /// [default: this one].
    #[arg(long, value_name = "PATH")]
    pub apex: Option<PathBuf>,
    /// Let the tasks keep the cases that already have a result (`apex run
    /// --resume`): to rerun a job array that was cut short.
    #[arg(long)]
    pub resume: bool,
    /// Submit both scripts with sbatch and print their job ids.
    #[arg(long)]
    pub submit: bool,
}

fn parse_time(s: &str) -> Result<String, String> {
    let ok = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_digit() || c == ':' || c == '-')
        && s.split([':', '-']).all(|p| !p.is_empty())
        && s.matches(':').count() <= 2
        && s.matches('-').count() <= 1;
    if ok {
        Ok(s.to_string())
    } else {
        Err(format!(
            "expected a Slurm time limit such as 01:30:00, 90 or 1-12:00:00, got {}",
            apex_study::persist::quote(s)
        ))
    }
}

fn parse_word(s: &str) -> Result<String, String> {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.,".contains(c))
    {
        Ok(s.to_string())
    } else {
        Err(format!(
            "expected a partition name (letters, digits, - _ . ,), got {}",
            apex_study::persist::quote(s)
        ))
    }
}

fn absolute(p: &Path) -> anyhow::Result<PathBuf> {
    Ok(if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()?.join(p)
    })
}

/// Runs `apex slurm`.
pub fn run(args: SlurmArgs) -> anyhow::Result<ExitCode> {
    let study = Study::load(&args.manifest)?;
    study.validate(&ApexRunner::new())?;
    let sbatch = if args.submit {
        Some(find_sbatch()?)
    } else {
        None
    };
    let apex = match &args.apex {
        Some(p) => absolute(p)?,
        None => std::env::current_exe().context("finding the apex binary")?,
    };
    if !apex.is_file() {
        bail!("--apex {}: no such file", apex.display());
    }
    let out = absolute(
        &args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("results").join(&study.name)),
    )?;
    check_results_dir(&out)?;
    let cwd = std::env::current_dir()?;
    // Prepares the directory (or refuses it) as shard 0 would.
    let mode = if args.resume {
        Mode::Resume
    } else {
        Mode::Fresh
    };
    let opened = persist::open(
        &study,
        &args.manifest,
        &out,
        mode,
        Some(Shard::new(0, args.tasks as usize).map_err(anyhow::Error::msg)?),
    )?;
    let total = study
        .cases
        .iter()
        .filter(|c| c.duplicate_of.is_none())
        .count();
    let slurm_dir = out.join("slurm");
    std::fs::create_dir_all(&slurm_dir)
        .with_context(|| format!("creating {}", slurm_dir.display()))?;
    drop(opened);

    let q = |p: &Path| shell_word(&p.display().to_string());
    let mut common = String::new();
    if let Some(t) = &args.time {
        common.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(p) = &args.partition {
        common.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    // sbatch reads #SBATCH lines literally: paths with spaces cannot be
    // quoted there, so the scripts change directory themselves.
    let array = format!(
        "#!/bin/bash\n\
         # apex: {name}, {total} cases in {tasks} shards (written by apex slurm)\n\
         #SBATCH --job-name=apex-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task={cpus}\n\
         {common}\
         #SBATCH --output={slurm}/shard-%a.out\n\
         set -u\n\
         cd {cwd} || exit 2\n\
         status=0\n\
         {apex} run {manifest} --out {out} --quiet{resume} \\\n    \
         --shard \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\" \\\n    \
         --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" || status=$?\n\
         # 1: every case of the shard was written, some did not converge\n\
         # (recorded; the merge reports them), so the merge still runs.\n\
         if [ \"$status\" -eq 1 ]; then exit 0; fi\n\
         exit \"$status\"\n",
        name = study.name,
        tasks = args.tasks,
        last = args.tasks - 1,
        cpus = args.cpus_per_task,
        slurm = slurm_dir.display(),
        cwd = q(&cwd),
        apex = q(&apex),
        manifest = q(&args.manifest),
        out = q(&out),
        resume = if args.resume { " --resume" } else { "" },
    );
    let merge = format!(
        "#!/bin/bash\n\
         # apex: the summary of {name} once every shard is done (written by apex slurm)\n\
         #SBATCH --job-name=apex-{name}-merge\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         {common}\
         #SBATCH --output={slurm}/merge.out\n\
         set -u\n\
         cd {cwd} || exit 2\n\
         exec {apex} merge {out}\n",
        name = study.name,
        slurm = slurm_dir.display(),
        cwd = q(&cwd),
        apex = q(&apex),
        out = q(&out),
    );
    let array_path = slurm_dir.join("array.sbatch");
    let merge_path = slurm_dir.join("merge.sbatch");
    for (path, text) in [(&array_path, &array), (&merge_path, &merge)] {
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    println!(
        "apex slurm: {total} cases in {} tasks of {} CPUs; scripts {} and {}",
        args.tasks,
        args.cpus_per_task,
        array_path.display(),
        merge_path.display()
    );
    let Some(sbatch) = sbatch else {
        println!(
            "submit with: jobid=$(sbatch --parsable {}) && sbatch --dependency=afterok:$jobid {}",
            q(&array_path),
            q(&merge_path)
        );
        return Ok(ExitCode::SUCCESS);
    };
    let array_id = submit(&sbatch, &[], &array_path)?;
    let merge_id = submit(
        &sbatch,
        &[format!("--dependency=afterok:{array_id}")],
        &merge_path,
    )?;
    println!("array job {array_id}");
    println!("merge job {merge_id}");
    Ok(ExitCode::SUCCESS)
}

/// `sbatch` on the PATH (or `$APEX_SBATCH`), or an error saying it is not
/// installed.
fn find_sbatch() -> anyhow::Result<PathBuf> {
    if let Some(p) = std::env::var_os("APEX_SBATCH") {
        return Ok(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join("sbatch"))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--submit: sbatch is not installed (not found on the PATH): run apex slurm on a \
                 Slurm login node, or without --submit and submit the scripts there"
            )
        })
}

/// Submits a script; returns its job id.
fn submit(sbatch: &Path, extra: &[String], script: &Path) -> anyhow::Result<String> {
    let out = Command::new(sbatch)
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .with_context(|| format!("running {}", sbatch.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "sbatch {} failed ({}): {}",
            script.display(),
            out.status,
            apex_study::persist::escape(String::from_utf8_lossy(&out.stderr).trim(), 400)
        );
    }
    // --parsable prints `id` or `id;cluster`.
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {}: expected a job id, got {}",
            script.display(),
            apex_study::persist::quote(stdout.trim())
        );
    }
    Ok(id)
}

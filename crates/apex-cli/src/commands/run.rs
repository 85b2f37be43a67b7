//! `apex run MANIFEST`: run an experiment (apex-study) and write its
//! results, each case as soon as it ends (`apex_study::persist`).
//!
//! `--resume` keeps the cases of an earlier, interrupted run of the same
//! manifest; `--shard I/N` runs one of N shards of the cases (`apex merge`
//! then builds the summary). SIGINT or SIGTERM stops the run: finished
//! cases are kept, running ones abandoned.
//!
//! Exit codes: 0 every case converged; 1 some case did not (all cases are
//! still recorded); 2 bad input (manifest, option, track, result
//! directory) or results that could not be written; 130 / 143 stopped by
//! SIGINT / SIGTERM.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use apex_study::{
    ApexRunner, Case, CaseOutcome, CaseRunner, FakeRunner, Mode, Progress, RunOptions, Shard,
    SinkFactory, Study, Summary, assemble, check_results_dir, persist, run_selected,
};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Arguments of `apex run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Experiment manifest (see experiments/README.md).
    pub manifest: PathBuf,
    /// Result directory [default: results/<experiment name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads for the cases [default: every core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Log every solver iteration to this rerun recording (needs apex built
    /// with the `rerun` feature).
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(long, short)]
    pub quiet: bool,
    /// Keep the cases that already have a result in the result directory
    /// (an interrupted run of the same manifest) and solve the others.
    #[arg(long)]
    pub resume: bool,
    /// Run only shard I of N (0-based, e.g. 0/4 ... 3/4): every case is in
    /// exactly one shard; `apex merge DIR` builds the summary once all
    /// shards are done.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Run the analytic stand-in of apex-study instead of the solver
    /// (development: exercises the workbench without solving).
    #[arg(long, hide = true)]
    pub fake: bool,
    /// With `--fake`: how long each case takes [ms] (tests of interrupts).
    #[arg(long, hide = true, value_name = "MS", default_value_t = 0)]
    pub fake_delay_ms: u64,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    s.parse()
}

/// Runs `apex run`.
pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let study = Study::load(&args.manifest)?;
    let (sinks, recorder) = sinks(&args)?;
    let sensitivities = study
        .sensitivities
        .then(|| study.speed_derivative_requests());
    let runner = runner(&args, sinks, sensitivities)?;
    study.validate(runner.as_ref())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&study.name));
    check_results_dir(&out)?;
    let mode = if args.resume {
        Mode::Resume
    } else {
        Mode::Fresh
    };
    let opened = persist::open(&study, &args.manifest, &out, mode, args.shard)?;
    let store = opened.store.clone();
    super::interrupt::install(store.clone(), opened.owned, resume_command(&args, &out))?;
    if !args.quiet {
        print_plan(&args, &opened, &out);
    }

    let bar = Bar::new(args.quiet);
    let options = RunOptions {
        threads: args.threads.map(usize::from),
    };
    let run = run_selected(
        &study,
        runner.as_ref(),
        &options,
        &bar,
        &opened.solve,
        store.as_ref(),
    )?;
    bar.finish();
    recorder.finish()?;
    let (_, mismatches) = store
        .finish()
        .with_context(|| format!("writing the results of {}", args.manifest.display()))?;
    for m in &mismatches {
        eprintln!("warning: {m}");
    }
    store.record_run(run.threads, run.wall_time_s, &runner.name(), args.resume)?;
    if let Some(shard) = args.shard {
        let failed = store.failed();
        if !args.quiet {
            println!(
                "shard {shard}: {} of {} cases written, {} kept ({failed} did not converge); \
                 when every shard is done: apex merge {}",
                opened.to_write,
                opened.owned,
                opened.kept,
                shell_word(&out.display().to_string())
            );
        }
        return Ok(if failed == 0 {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        });
    }
    let summary = assemble(&study, &out)
        .with_context(|| format!("writing the results of {}", args.manifest.display()))?;
    if !args.quiet {
        print_summary(&summary, &out);
    }
    Ok(exit_code(&summary))
}

/// 0 if every case converged, else 1.
pub(crate) fn exit_code(summary: &Summary) -> ExitCode {
    if summary.counts.acceptable + summary.counts.failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn print_plan(args: &RunArgs, opened: &persist::Opened, out: &std::path::Path) {
    let what = match args.shard {
        Some(s) => format!("shard {s}: {} of the cases", opened.owned),
        None => format!("{} cases", opened.owned),
    };
    let mut line = format!("apex run: {what}");
    if opened.kept > 0 {
        line.push_str(&format!(", {} kept from before", opened.kept));
    }
    line.push_str(&format!(", {} to solve", opened.to_write));
    if opened.references > 0 {
        line.push_str(&format!(
            " (and {} solved again as warm starts)",
            opened.references
        ));
    }
    line.push_str(&format!("; results: {}", out.display()));
    eprintln!("{line}");
}

/// The command that resumes this run.
fn resume_command(args: &RunArgs, out: &std::path::Path) -> String {
    let mut words = vec![
        "apex".to_string(),
        "run".to_string(),
        shell_word(&args.manifest.display().to_string()),
        "--out".to_string(),
        shell_word(&out.display().to_string()),
        "--resume".to_string(),
    ];
    if let Some(s) = args.shard {
        words.push(format!("--shard {s}"));
    }
    if let Some(t) = args.threads {
        words.push(format!("--threads {t}"));
    }
    if args.fake {
        words.push("--fake".to_string());
        if args.fake_delay_ms > 0 {
            words.push(format!("--fake-delay-ms {}", args.fake_delay_ms));
        }
    }
    words.join(" ")
}

/// `s` as one shell word (single-quoted unless it is plain).
pub(crate) fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The solving layer: apex's own ([`apex_study::ApexRunner`]), or the
/// analytic stand-in with `--fake`.
fn runner(
    args: &RunArgs,
    sinks: Option<Arc<dyn SinkFactory>>,
    sensitivities: Option<BTreeMap<String, Vec<String>>>,
) -> anyhow::Result<Box<dyn CaseRunner>> {
    if args.fake {
        let mut fake =
            FakeRunner::new().with_delay(std::time::Duration::from_millis(args.fake_delay_ms));
        if let Some(s) = sinks {
            fake = fake.with_sinks(s);
        }
        return Ok(Box::new(fake));
    }
    let mut runner = ApexRunner::new();
    if let Some(s) = sinks {
        runner = runner.with_sinks(s);
    }
    if let Some(speed) = sensitivities {
        runner = runner.with_sensitivities().with_speed_derivatives(speed);
    }
    Ok(Box::new(runner))
}

/// The rerun recording asked for with `--rerun`, if any.
#[cfg(feature = "rerun")]
fn sinks(args: &RunArgs) -> anyhow::Result<(Option<Arc<dyn SinkFactory>>, Recorder)> {
    match &args.rerun {
        None => Ok((None, Recorder(None))),
        Some(path) => {
            let rec = apex_study::rrd::RerunRecorder::create(path)?;
            Ok((Some(Arc::new(rec.clone())), Recorder(Some(rec))))
        }
    }
}

#[cfg(not(feature = "rerun"))]
fn sinks(args: &RunArgs) -> anyhow::Result<(Option<Arc<dyn SinkFactory>>, Recorder)> {
    match &args.rerun {
        None => Ok((None, Recorder)),
        Some(path) => anyhow::bail!(
            "--rerun {}: this apex was built without rerun support; rebuild with \
             `cargo build --release -p apex-cli --features rerun`",
            path.display()
        ),
    }
}

#[cfg(feature = "rerun")]
struct Recorder(Option<apex_study::rrd::RerunRecorder>);

#[cfg(feature = "rerun")]
impl Recorder {
    fn finish(&self) -> anyhow::Result<()> {
        if let Some(r) = &self.0 {
            r.finish()?;
        }
        Ok(())
    }
}

#[cfg(not(feature = "rerun"))]
struct Recorder;

#[cfg(not(feature = "rerun"))]
impl Recorder {
    fn finish(&self) -> anyhow::Result<()> {
        Ok(())
    }
}

/// A progress bar on a terminal; nothing otherwise or with `--quiet`.
struct Bar(Option<ProgressBar>);

impl Bar {
    fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Bar(None);
        }
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("[{elapsed_precise}] {bar:40} {pos}/{len} cases {msg}")
        {
            bar.set_style(style);
        }
        Bar(Some(bar))
    }

    fn finish(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

impl Progress for Bar {
    fn start(&self, total: usize) {
        if let Some(b) = &self.0 {
            b.set_length(total as u64);
        }
    }

    fn case_started(&self, case: &Case) {
        if let Some(b) = &self.0 {
            b.set_message(case.name.clone());
        }
    }

    fn case_finished(&self, case: &Case, outcome: &CaseOutcome) {
        if let Some(b) = &self.0 {
            b.inc(1);
            if !outcome.status.is_converged() {
                b.println(format!("{}: {}", case.name, outcome.status));
            }
        }
    }
}

pub(crate) fn print_summary(summary: &Summary, out: &std::path::Path) {
    let width = summary
        .cases
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    println!(
        "{:<width$}  {:<10}  {:>12}  {:>9}  {:>7}",
        "case", "status", "lap time [s]", "Δ [s]", "Δ [%]"
    );
    for c in &summary.cases {
        let fmt = |v: Option<f64>, d: usize, sign: bool| match (v, sign) {
            (Some(x), true) => format!("{x:+.d$}"),
            (Some(x), false) => format!("{x:.d$}"),
            (None, _) => "-".to_string(),
        };
        println!(
            "{:<width$}  {:<10}  {:>12}  {:>9}  {:>7}",
            c.name,
            c.status,
            fmt(c.lap_time_s, 3, false),
            fmt(c.delta_s, 3, true),
            fmt(c.delta_pct, 2, true)
        );
    }
    println!(
        "{} converged, {} acceptable, {} failed; {:.2} s on {} threads (speed-up {:.2})",
        summary.counts.converged,
        summary.counts.acceptable,
        summary.counts.failed,
        summary.wall_time_s,
        summary.threads,
        summary.speedup
    );
    println!("results: {}", out.display());
}

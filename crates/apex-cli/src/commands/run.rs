//! `apex run MANIFEST`: run an experiment (apex-study) and write its
//! results.
//!
//! Exit codes: 0 every case converged; 1 some case did not (all cases are
//! still recorded); 2 bad input (manifest, option, track) or results that
//! could not be written.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use apex_study::{
    ApexRunner, Case, CaseOutcome, CaseRunner, FakeRunner, Progress, RunOptions, SinkFactory,
    Study, Summary, check_results_dir, run_study, write_results,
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
    /// Run the analytic stand-in of apex-study instead of the solver
    /// (development: exercises the workbench without solving).
    #[arg(long, hide = true)]
    pub fake: bool,
}

/// Runs `apex run`.
pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let study = Study::load(&args.manifest)?;
    let (sinks, recorder) = sinks(&args)?;
    let runner = runner(&args, sinks)?;
    study.validate(runner.as_ref())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&study.name));
    check_results_dir(&out)?;

    let bar = Bar::new(args.quiet);
    let options = RunOptions {
        threads: args.threads.map(usize::from),
    };
    let report = run_study(&study, runner.as_ref(), &options, &bar)?;
    bar.finish();
    recorder.finish()?;
    let summary = write_results(&study, &report, &out)
        .with_context(|| format!("writing the results of {}", args.manifest.display()))?;
    if !args.quiet {
        print_summary(&summary, &out);
    }
    Ok(if report.all_converged() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The solving layer: apex's own ([`apex_study::ApexRunner`]), or the
/// analytic stand-in with `--fake`.
fn runner(
    args: &RunArgs,
    sinks: Option<Arc<dyn SinkFactory>>,
) -> anyhow::Result<Box<dyn CaseRunner>> {
    if args.fake {
        let mut fake = FakeRunner::new();
        if let Some(s) = sinks {
            fake = fake.with_sinks(s);
        }
        return Ok(Box::new(fake));
    }
    let mut runner = ApexRunner::new();
    if let Some(s) = sinks {
        runner = runner.with_sinks(s);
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

fn print_summary(summary: &Summary, out: &std::path::Path) {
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

//! Running a study: cases in parallel on a rayon pool, references first.
//!
//! Cases are run in waves: a case runs once its reference has (it is
//! warm-started from the reference's outcome), so the baseline comes first
//! and its members follow in parallel. Within a wave every case is
//! independent, and outcomes are stored by case index, so the result does
//! not depend on the thread count or the scheduling (given a deterministic
//! runner). A panic in the runner is caught and recorded as a failed case;
//! the other cases go on.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use rayon::prelude::*;

use crate::case::{Case, CaseOutcome, CaseRunner, Status};
use crate::error::StudyError;
use crate::study::Study;

/// Observer of a run (the CLI's progress bar). Called from worker threads.
pub trait Progress: Sync {
    /// The run starts with `total` cases to solve (duplicates excluded).
    fn start(&self, _total: usize) {}
    /// A case starts.
    fn case_started(&self, _case: &Case) {}
    /// A case ended.
    fn case_finished(&self, _case: &Case, _outcome: &CaseOutcome) {}
}

/// A [`Progress`] that shows nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// How to run a study.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (default: every core).
    pub threads: Option<usize>,
}

/// The outcomes of a run.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// One outcome per case of [`Study::cases`], same order.
    pub outcomes: Vec<CaseOutcome>,
    /// Whether each case got its reference's outcome as a warm start.
    pub warm_started: Vec<bool>,
    /// Wall time of all the solves \[s\].
    pub wall_time_s: f64,
    /// Worker threads used.
    pub threads: usize,
    /// The runner's description.
    pub runner: String,
}

impl RunReport {
    /// Sum of the solve times of the cases actually solved \[s\].
    pub fn case_time_sum_s(&self, study: &Study) -> f64 {
        self.outcomes
            .iter()
            .zip(&study.cases)
            .filter(|(_, c)| c.duplicate_of.is_none())
            .map(|(o, _)| o.solve_time_s)
            .sum()
    }

    /// Whether every case converged.
    pub fn all_converged(&self) -> bool {
        self.outcomes.iter().all(|o| o.status.is_converged())
    }
}

/// Runs every case of a validated study: in waves (a case after the case
/// it warm-starts from), the cases of a wave in parallel on a pool of
/// `options.threads` threads. A wave of one case runs on the calling
/// thread when that pool is as large as rayon's global one (see the note
/// in the body).
pub fn run_study(
    study: &Study,
    runner: &dyn CaseRunner,
    options: &RunOptions,
    progress: &dyn Progress,
) -> Result<RunReport, StudyError> {
    let n = study.cases.len();
    let all = vec![true; n];
    let run = run_waves(study, runner, options, progress, &all, &NoSink, true)?;
    let mut outcomes = run.outcomes;
    let mut warm_started = run.warm_started;
    // Duplicates get their original's outcome.
    for i in 0..n {
        if let Some(j) = study.cases[i].duplicate_of {
            outcomes[i] = outcomes[j].clone();
            warm_started[i] = warm_started[j];
        }
    }
    let outcomes = outcomes
        .into_iter()
        .map(|o| o.unwrap_or_else(|| CaseOutcome::failed("not run (internal error: no wave)")))
        .collect();
    Ok(RunReport {
        outcomes,
        warm_started,
        wall_time_s: run.wall_time_s,
        threads: run.threads,
        runner: runner.name(),
    })
}

/// Receives each case's outcome as soon as it is solved, on the worker
/// thread that solved it (the result files of [`crate::persist`]).
pub trait CaseSink: Sync {
    /// Case `index` of [`Study::cases`] ended with `outcome`;
    /// `warm_started` says whether it got its reference's outcome.
    fn case_done(&self, index: usize, outcome: &CaseOutcome, warm_started: bool);
}

/// A [`CaseSink`] that keeps nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoSink;

impl CaseSink for NoSink {
    fn case_done(&self, _: usize, _: &CaseOutcome, _: bool) {}
}

/// What [`run_selected`] did.
#[derive(Clone, Copy, Debug)]
pub struct SelectedRun {
    /// Cases solved.
    pub solved: usize,
    /// Wall time of the solves \[s\].
    pub wall_time_s: f64,
    /// Worker threads used.
    pub threads: usize,
}

/// Runs the cases with `solve[i]` set (never duplicates), in the same waves
/// and with the same warm starts as [`run_study`], handing every outcome to
/// `sink` as soon as it is known. Every case a selected case warm-starts
/// from must be selected too ([`with_references`]), or the case starts
/// cold. Outcomes are dropped once no later case needs them as a warm
/// start, so memory does not grow with the ensemble.
pub fn run_selected(
    study: &Study,
    runner: &dyn CaseRunner,
    options: &RunOptions,
    progress: &dyn Progress,
    solve: &[bool],
    sink: &dyn CaseSink,
) -> Result<SelectedRun, StudyError> {
    let run = run_waves(study, runner, options, progress, solve, sink, false)?;
    Ok(SelectedRun {
        solved: run.solved,
        wall_time_s: run.wall_time_s,
        threads: run.threads,
    })
}

/// `wanted` and every case the wanted cases warm-start from, directly or
/// through their references (duplicates stand for their originals).
pub fn with_references(study: &Study, wanted: &[bool]) -> Vec<bool> {
    let mut solve = vec![false; study.cases.len()];
    for (i, _) in wanted.iter().enumerate().filter(|(_, w)| **w) {
        let mut at = Some(study.cases[i].duplicate_of.unwrap_or(i));
        // A chain is never longer than the study (references point back).
        for _ in 0..=study.cases.len() {
            let Some(c) = at else { break };
            if solve[c] {
                break;
            }
            solve[c] = true;
            at = warm_source(study, c);
        }
    }
    solve
}

struct Waves {
    outcomes: Vec<Option<CaseOutcome>>,
    warm_started: Vec<bool>,
    solved: usize,
    wall_time_s: f64,
    threads: usize,
}

fn run_waves(
    study: &Study,
    runner: &dyn CaseRunner,
    options: &RunOptions,
    progress: &dyn Progress,
    solve: &[bool],
    sink: &dyn CaseSink,
    keep_all: bool,
) -> Result<Waves, StudyError> {
    let threads = options
        .threads
        .filter(|&t| t > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("apex-case-{i}"))
        .build()
        .map_err(|e| StudyError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;

    let n = study.cases.len();
    let selected = |i: usize| solve.get(i).copied().unwrap_or(false);
    let waves: Vec<Vec<usize>> = waves(study)
        .into_iter()
        .map(|w| w.into_iter().filter(|&i| selected(i)).collect::<Vec<_>>())
        .filter(|w| !w.is_empty())
        .collect();
    let to_solve: usize = waves.iter().map(Vec::len).sum();
    // How many selected cases still have to start from each case's outcome.
    let mut pending_users = vec![0usize; n];
    for i in (0..n).filter(|&i| selected(i)) {
        if let Some(r) = warm_source(study, i) {
            pending_users[r] += 1;
        }
    }
    progress.start(to_solve);

    let start = Instant::now();
    let mut outcomes: Vec<Option<CaseOutcome>> = vec![None; n];
    let mut warm_started = vec![false; n];
    // A wave of one case runs on this thread when the pool is as large as
    // rayon's global one: the solver then owns the global pool and keeps a
    // second thread polling for its parallel passes (`active_wait`), which
    // a solve started on a pool thread never does. Same iterates.
    let caller_has_pool = rayon::current_thread_index().is_none()
        && rayon::current_num_threads() == pool.current_num_threads();
    for wave in waves {
        let run = |i: usize| {
            let planned = &study.cases[i];
            let warm = warm_source(study, i)
                .and_then(|r| outcomes[r].as_ref())
                .filter(|o| !matches!(o.status, Status::Failed(_)));
            progress.case_started(&planned.case);
            let outcome = solve_case(runner, &planned.case, warm);
            sink.case_done(i, &outcome, warm.is_some());
            progress.case_finished(&planned.case, &outcome);
            (i, outcome, warm.is_some())
        };
        let done: Vec<(usize, CaseOutcome, bool)> = match wave[..] {
            [i] if caller_has_pool => vec![run(i)],
            _ => pool.install(|| wave.par_iter().map(|&i| run(i)).collect()),
        };
        for (i, outcome, warm) in done {
            outcomes[i] = Some(outcome);
            warm_started[i] = warm;
            if let Some(r) = warm_source(study, i) {
                pending_users[r] = pending_users[r].saturating_sub(1);
            }
        }
        if !keep_all {
            for (o, users) in outcomes.iter_mut().zip(&pending_users) {
                if *users == 0 {
                    *o = None;
                }
            }
        }
    }
    Ok(Waves {
        outcomes,
        warm_started,
        solved: to_solve,
        wall_time_s: start.elapsed().as_secs_f64(),
        threads,
    })
}

/// The solved case whose outcome warm-starts case `i`: its reference, or
/// the original its reference duplicates (a duplicate is never solved).
fn warm_source(study: &Study, i: usize) -> Option<usize> {
    let c = &study.cases[i];
    let r = c.reference.filter(|_| c.warm_start)?;
    Some(study.cases[r].duplicate_of.unwrap_or(r))
}

/// Groups the cases to solve by the depth of their warm-start chain.
fn waves(study: &Study) -> Vec<Vec<usize>> {
    let n = study.cases.len();
    let mut depth: Vec<Option<usize>> = vec![None; n];
    // References always point to cases that do not depend on this one
    // (earlier cases, or a member without a reference), so this terminates;
    // the bound guards against a bug turning into a hang.
    for _ in 0..=n {
        let mut changed = false;
        for i in 0..n {
            if depth[i].is_some() {
                continue;
            }
            let d = match warm_source(study, i) {
                None => Some(0),
                Some(r) => depth[r].map(|d| d + 1),
            };
            if d.is_some() {
                depth[i] = d;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let max = depth.iter().flatten().copied().max().unwrap_or(0);
    let mut waves = vec![Vec::new(); max + 1];
    for (i, d) in depth.iter().enumerate() {
        if study.cases[i].duplicate_of.is_none() {
            waves[d.unwrap_or(0)].push(i);
        }
    }
    waves.retain(|w| !w.is_empty());
    waves
}

fn solve_case(runner: &dyn CaseRunner, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
    let mut outcome = match catch_unwind(AssertUnwindSafe(|| runner.run(case, warm))) {
        Ok(o) => o,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_string());
            CaseOutcome::failed(format!("the runner panicked: {msg}"))
        }
    };
    if !outcome.status.is_converged() {
        outcome.lap_time_s = None;
    }
    outcome
}

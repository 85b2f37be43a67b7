//! The apex workbench: experiment manifests, ensembles, result files and
//! plots.
//!
//! An experiment is a TOML manifest (`experiments/*.toml`). It is loaded
//! into a [`Study`] (an ordered list of fully specified [`Case`]s), checked
//! by a [`CaseRunner`] before anything is solved, run in parallel
//! ([`run_study`]) and written, all or nothing, to a result directory
//! ([`write_results`]): `summary.json`, `summary.md`, one `trajectory.csv`
//! per case, and figures as PNG and SVG. `apex run` instead writes each
//! case as it ends ([`persist`]: interrupted runs resume, [`shard`]s of
//! one study run anywhere and [`assemble`] builds their summary).
//!
//! The workbench knows nothing of the physics: a [`CaseRunner`] turns a
//! case into a [`CaseOutcome`]. The real runner (apex-ocp + apex-nlp) plugs
//! in there; [`fake::FakeRunner`] is an analytic stand-in for tests.
//!
//! ```
//! use apex_study::{FakeRunner, NoProgress, RunOptions, Study, run_study};
//! # let dir = std::env::temp_dir().join(format!("apex-study-doc-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir).unwrap();
//! # std::fs::write(dir.join("t.csv"), "x").unwrap();
//! let manifest = r#"
//!     [experiment]
//!     name = "demo"
//!     [track]
//!     path = "t.csv"
//!     [mesh]
//!     ds_m = 10.0
//!     [model]
//!     name = "st-dq"
//!     [[case]]
//!     name = "battery-off"
//!     model.battery = "off"
//! "#;
//! let study = Study::from_toml(dir.join("demo.toml"), manifest.to_string())?;
//! let runner = FakeRunner::new();
//! study.validate(&runner)?;
//! let report = run_study(&study, &runner, &RunOptions::default(), &NoProgress)?;
//! assert!(report.all_converged());
//! let (on, off) = (report.outcomes[0].lap_time_s.unwrap(), report.outcomes[1].lap_time_s.unwrap());
//! assert!(off > on); // the battery helps
//! # Ok::<(), apex_study::StudyError>(())
//! ```
//!
//! # Manifest schema
//!
//! Every table rejects unknown fields; errors name the file, the line and
//! column, the field and what was expected. Relative paths are relative to
//! the manifest's directory.
//!
//! ```toml
//! [experiment]
//! name = "quickstart"            # required; results go to results/<name>/
//! description = "..."            # optional
//! baseline = "battery-on"        # optional name of the baseline case (default "baseline")
//!
//! [track]
//! path = "../tracks/handling.toml"   # required; the file must exist
//!
//! [mesh]
//! ds_m = 5.0                     # required, > 0 [m]
//! scheme = "hermite-simpson"     # any of apex_ocp::Scheme::NAMES (default hermite-simpson-penalised)
//!
//! [model]
//! name = "st-dq"                 # required: "pm" | "st-ce" | "st-dq"
//! battery = "on"                 # "on" | "off"; default on, off for pm (pm has no battery)
//! homotopy = ["qss", "pm", "st-dq-wide", "st-dq"]  # the default for st-dq
//!
//! [solver]                       # options of the NLP solver, checked by the runner
//! tol = 1e-8
//!
//! [car.battery]                  # overrides of the default car, by component
//! capacity_ah = 10.0
//! [car.motor]
//! type = "ConstantEfficiency"    # a new variant replaces the table: give all its fields
//! efficiency = 0.95
//!
//! [output]                       # optional result files
//! sensitivities = true           # each case's lap-time sensitivities (default false)
//!
//! [[case]]                       # explicit cases, each the top level plus overrides
//! name = "battery-off"           # required, unique; letters, digits, - _ . =
//! description = "..."
//! model.battery = "off"          # any path of track, mesh, model, solver, car
//! reference = "baseline"         # compared with / warm-started from (default baseline)
//! warm_start = true              # default true
//!
//! [[ensemble]]                   # any number; see the ensemble module for all kinds
//! kind = "grid"                  # "grid" | "monte-carlo" | "fidelity"
//! name = "currents"              # default: the kind; prefixes the member names
//! reference = "baseline"         # the case varied (baseline or a [[case]])
//! warm_start = true
//! "car.battery.max_discharge_current_a" = [50, 100, 150]
//! ```
//!
//! `[output] sensitivities = true` has the runner compute the lap-time
//! sensitivities of every converged case (baseline, explicit cases and
//! ensemble members) and the writers put `cases/<case>/sensitivities.json`
//! and `sensitivities.md` beside its trajectory.
//!
//! Parameter paths: `track.path`, `mesh.ds_m`, `mesh.scheme`,
//! `model.name`, `model.battery`, `model.homotopy`, `solver.<option>` and
//! `car.<component>.<parameter>`. The workbench checks the first six; the
//! runner checks the solver options and the car paths against the real
//! parameter struct ([`apex_lap::overrides::apply_overrides`] does that strictly).
//!
//! Each case is compared with its reference (lap time difference in s and
//! %) and warm-started from it. An ensemble's members vary its reference.
//! Cases run in waves (the baseline first, then what starts from it), in
//! parallel within a wave; outcomes do not depend on the thread count.
#![warn(missing_docs)]

pub mod case;
pub mod delta;
pub mod ensemble;
pub mod error;
pub mod execute;
pub mod fake;
mod manifest;
pub mod output;
pub use apex_lap::overrides;
pub mod persist;
pub mod plot;
mod prediction;
pub mod rng;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod runner;
pub mod shape;
pub mod shard;
pub mod sink;
mod source;
pub mod study;
pub mod summary;

pub use case::{
    Case, CaseOutcome, CaseRunner, ModelChoice, Stage, StageOutcome, Status, WarmStart,
};
pub use ensemble::EnsembleKind;
pub use error::StudyError;
pub use execute::{
    CaseSink, NoProgress, NoSink, Progress, RunOptions, RunReport, SelectedRun, run_selected,
    run_study, with_references,
};
pub use fake::{FakeFault, FakeRunner};
pub use output::{check_results_dir, write_results};
pub use persist::{Mode, Store, assemble};
pub use runner::ApexRunner;
pub use shard::Shard;
pub use sink::{IterationSink, NullSink, SinkFactory};
pub use study::{Ensemble, PlannedCase, Role, Study};
pub use summary::Summary;

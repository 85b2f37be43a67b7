//! `apex solve`: one minimum-lap-time solve, from the command line.
//!
//! The command builds a [`Case`] from its options and hands it to the same
//! runner as `apex run` ([`ApexRunner`]), so a solve here and a manifest case
//! are the same computation. Only a converged solve prints a lap time as a
//! result; anything else exits with code 1 and says why.

use anyhow::Context;
use apex_study::case::{Case, CaseOutcome, CaseRunner, ModelChoice, Stage};
use apex_study::output::write_atomic;
use apex_study::runner::ApexRunner;
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `apex solve`.
#[derive(Args, Debug)]
pub struct SolveArgs {
    /// Track file: centreline CSV, curvature profile CSV, fastest-lap XML or apex track TOML.
    #[arg(long)]
    track: PathBuf,
    /// Vehicle model, one of the model registry's (`apex solve --help` lists
    /// them with their descriptions).
    #[arg(long, default_value = "st-dq", value_parser = model_values())]
    model: String,
    /// Battery on or off (single-track models).
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    battery: OnOff,
    /// Mesh step [m].
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    ds: f64,
    /// Collocation scheme (default: apex-ocp's default scheme).
    #[arg(long, default_value = apex_ocp::Scheme::default().name(),
          value_parser = clap::builder::PossibleValuesParser::new(apex_ocp::Scheme::NAMES))]
    scheme: String,
    /// Car parameters that differ from the spec's car, as TOML (any subset of
    /// the car's tables, e.g. `[battery]\ncapacity_ah = 20.0`); a table's
    /// `type` picks a variant whose defaults fill the fields it leaves out
    /// (the tyres': `Linear`, `MagicFormula`, `LoadSensitive`, README).
    #[arg(long)]
    vehicle: Option<PathBuf>,
    /// Homotopy stages, comma separated: `qss`, model names and their
    /// `NAME-wide` and `NAME-simple-wide` stages (default: the model's own,
    /// e.g. qss,pm,st-dq-wide,st-dq, with st-dq-simple-wide before st-dq-wide
    /// for a car whose tyres continue from simpler ones).
    #[arg(long, value_delimiter = ',')]
    homotopy: Option<Vec<String>>,
    /// Solver settings as TOML (the `[solver]` table of a manifest).
    #[arg(long)]
    solver: Option<PathBuf>,
    /// Write a JSON summary of the solve to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write `trajectory.csv` into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Laps solved as one problem (a stint: the track repeated, the state
    /// of charge carried over, the car periodic over the stint).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    laps: i64,
    /// State of charge at the start, a fraction of Q_max (default: the
    /// car's battery.soc_initial).
    #[arg(long, allow_negative_numbers = true)]
    soc_start: Option<f64>,
    /// State of charge at the end: a fraction of Q_max, or `free` (inside
    /// the window; a qualifying lap). Default: back to the start.
    #[arg(long, allow_negative_numbers = true)]
    soc_end: Option<String>,
    /// Budget of engine energy per lap [MJ] (fuel energy with
    /// --engine-efficiency).
    #[arg(long, allow_negative_numbers = true)]
    engine_energy_per_lap_mj: Option<f64>,
    /// Budget of battery energy deployed per lap [MJ].
    #[arg(long, allow_negative_numbers = true)]
    deploy_per_lap_mj: Option<f64>,
    /// Engine thermal efficiency, to state engine energies and budgets as
    /// fuel energy.
    #[arg(long, allow_negative_numbers = true)]
    engine_efficiency: Option<f64>,
    /// Write the lap-time sensitivities to every numeric car parameter and
    /// the constraint prices (track width, power, current and voltage
    /// limits) to this JSON file.
    #[arg(long)]
    sensitivities: Option<PathBuf>,
    /// With --sensitivities: also the speed profile's derivative `du/dp`
    /// at every node in this car field (`chassis.mass_kg`; repeatable),
    /// for the first-order predicted profile `u + du/dp dp`.
    #[arg(long, value_name = "FIELD", requires = "sensitivities")]
    speed_derivative: Vec<String>,
}

/// The strategy of the options, each value checked with its flag's name.
fn strategy(args: &SolveArgs) -> anyhow::Result<apex_lap::Strategy> {
    let laps = u32::try_from(args.laps)
        .ok()
        .filter(|&n| n >= 1)
        .with_context(|| format!("--laps {}: a run has at least 1 lap", args.laps))?;
    let soc_end = match args.soc_end.as_deref() {
        None => apex_lap::SocEnd::Sustain,
        Some("free") => apex_lap::SocEnd::Free,
        Some(v) => apex_lap::SocEnd::Given(v.parse().map_err(|_| {
            anyhow::anyhow!("--soc-end {v}: expected a fraction of Q_max or `free`")
        })?),
    };
    let s = apex_lap::Strategy {
        laps,
        soc_start: args.soc_start,
        soc_end,
        engine_energy_per_lap_mj: args.engine_energy_per_lap_mj,
        deploy_per_lap_mj: args.deploy_per_lap_mj,
        engine_efficiency: args.engine_efficiency,
    };
    s.check("strategy").map_err(|e| {
        let flag = e.field.trim_start_matches("strategy.").replace('_', "-");
        anyhow::anyhow!("--{flag}: {}", e.message)
    })?;
    Ok(s)
}

/// The registry's models as clap's accepted values, with their descriptions.
fn model_values() -> clap::builder::PossibleValuesParser {
    let values = apex_model::registry::models().into_iter().map(|m| {
        let name: &'static str = Box::leak(m.name.into_boxed_str());
        let help: &'static str = Box::leak(m.description.into_boxed_str());
        clap::builder::PossibleValue::new(name).help(help)
    });
    clap::builder::PossibleValuesParser::new(values)
}

/// Battery switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum OnOff {
    /// Battery enabled.
    On,
    /// Battery disabled (`P_b = 0`, `Q_b` constant).
    Off,
}

fn read_table(path: &PathBuf, what: &str) -> anyhow::Result<toml::Table> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the {what} file {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("parsing the {what} file {}", path.display()))
}

fn build_case(args: &SolveArgs) -> anyhow::Result<Case> {
    let model = ModelChoice::parse(&args.model).context("--model")?;
    let homotopy = match &args.homotopy {
        None => model.default_homotopy(),
        Some(names) => names
            .iter()
            .map(|n| Stage::parse(n.trim()).context("--homotopy"))
            .collect::<anyhow::Result<_>>()?,
    };
    Ok(Case {
        name: "solve".into(),
        track: args.track.clone(),
        car: match &args.vehicle {
            Some(p) => {
                // Read as a car file first, so that an error names the file,
                // its line and the table; the table is then the overrides.
                apex_model::Car::load(p)?;
                read_table(p, "vehicle")?
            }
            None => toml::Table::new(),
        },
        battery: model.has_battery() && args.battery == OnOff::On,
        model,
        ds_m: args.ds,
        scheme: args.scheme.clone(),
        solver: match &args.solver {
            Some(p) => read_table(p, "solver settings")?,
            None => toml::Table::new(),
        },
        homotopy,
        strategy: strategy(args)?,
        warm_start_from: None,
    })
}

fn summary_json(case: &Case, o: &CaseOutcome) -> serde_json::Value {
    let mut out = json!({
        "track": case.track.display().to_string(),
        "model": case.model.name(),
        "battery": case.battery_name(),
        "scheme": case.scheme,
        "ds_m": case.ds_m,
        "status": o.status.name(),
        "reason": o.status.reason(),
        "lap_time_s": o.lap_time_s,
        "objective": o.objective,
        "iterations": o.iterations,
        "solve_time_s": o.solve_time_s,
        "n_nodes": o.n_nodes,
        "n_variables": o.n_variables,
        "n_constraints": o.n_constraints,
        "max_violation": o.max_violation,
        "stages": o.stages,
        "control_zigzag": o.zigzag.iter().map(|(k, v)| json!({"control": k, "zigzag": v})).collect::<Vec<_>>(),
    });
    if let (Some(e), Some(map)) = (&o.energy, out.as_object_mut())
        && let Ok(serde_json::Value::Object(mut fields)) = serde_json::to_value(e)
    {
        // A multiplier of an iterate that is not a solution is no price.
        if !o.status.is_converged()
            && let Some(serde_json::Value::Array(budgets)) = fields.get_mut("budgets")
        {
            for b in budgets.iter_mut().filter_map(|b| b.as_object_mut()) {
                b.insert("price_s_per_mj".into(), serde_json::Value::Null);
            }
        }
        map.extend(fields);
    }
    out
}

/// Rejects output paths that could not be written, before the solve rather
/// than after it.
fn check_outputs(args: &SolveArgs) -> anyhow::Result<()> {
    if let Some(dir) = &args.out {
        apex_study::check_results_dir(dir).with_context(|| format!("--out {}", dir.display()))?;
    }
    for (flag, file) in [
        ("--json", &args.json),
        ("--sensitivities", &args.sensitivities),
    ] {
        let Some(file) = file else { continue };
        if file.is_dir() {
            anyhow::bail!("{flag} {}: is a directory", file.display());
        }
        let parent = file.parent().filter(|p| !p.as_os_str().is_empty());
        if let Some(p) = parent.filter(|p| !p.is_dir()) {
            anyhow::bail!(
                "{flag} {}: the directory {} does not exist",
                file.display(),
                p.display()
            );
        }
    }
    Ok(())
}

/// Every `--speed-derivative` names a numeric field of the case's car.
fn check_speed_derivatives(paths: &[String], case: &apex_study::Case) -> anyhow::Result<()> {
    let car = apex_lap::car_from_overrides(&case.car)?;
    let fields = apex_lap::sensitivity::car_parameters(&car);
    for path in paths {
        if !fields.iter().any(|(p, _)| p == path) {
            anyhow::bail!(
                "--speed-derivative {path}: not a numeric field of the car (e.g. chassis.mass_kg, engine.max_power_w)"
            );
        }
    }
    Ok(())
}

/// The ten largest effects of 1 % and the limits' prices.
fn print_sensitivities(r: &apex_lap::sensitivity::SensitivityReport) {
    println!(
        "  sensitivities of {} parameters ({:.3} s): effect of +1 % on the lap time",
        r.parameters.len(),
        r.time_s
    );
    for p in r.parameters.iter().take(10) {
        println!(
            "    {:<36} {:>12} {:<6} {:+.4} s",
            p.path,
            format!("{}", p.value),
            p.unit,
            p.effect_1pct_s
        );
    }
    let limits: Vec<String> = r
        .prices
        .limits
        .iter()
        .map(|l| format!("{} {:.2e} s/{}", l.path, l.s_per_unit, l.unit))
        .collect();
    println!("  limit prices: {}", limits.join(", "));
    for d in &r.speed_derivatives {
        let largest = d
            .du_dp
            .iter()
            .zip(&d.s_m)
            .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
        if let Some((du, s)) = largest {
            println!(
                "  speed derivative in {}: largest {:+.3e} m/s per {} at s = {:.0} m",
                d.path,
                du,
                apex_lap::sensitivity::unit_of(&d.path),
                s
            );
        }
    }
}

/// Runs `apex solve`.
pub fn run(args: SolveArgs) -> anyhow::Result<ExitCode> {
    check_outputs(&args)?;
    let case = build_case(&args)?;
    let mut runner = ApexRunner::new();
    if args.sensitivities.is_some() {
        runner = runner.with_sensitivities();
    }
    runner.validate(&case).map_err(anyhow::Error::from)?;
    if !args.speed_derivative.is_empty() {
        check_speed_derivatives(&args.speed_derivative, &case)?;
        let requests = [(case.name.clone(), args.speed_derivative.clone())].into();
        runner = runner.with_speed_derivatives(requests);
    }
    let outcome = runner.run(&case, None);

    println!(
        "apex solve: {} on {} (battery {}), {} scheme, ds = {} m",
        case.model,
        case.track.display(),
        case.battery_name(),
        case.scheme,
        case.ds_m
    );
    println!(
        "  {} nodes, {} variables, {} constraints",
        outcome.n_nodes, outcome.n_variables, outcome.n_constraints
    );
    println!(
        "  {:<10} {:<18} {:>6} {:>9} {:>11} {:>13} {:>12}",
        "stage", "status", "iter", "time [s]", "model [s]", "lin. alg. [s]", "lap [s]"
    );
    let secs = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.3}"));
    for s in &outcome.stages {
        println!(
            "  {:<10} {:<18} {:>6} {:>9.3} {:>11} {:>13} {:>12}",
            s.name,
            s.status.to_string(),
            s.iterations,
            s.time_s,
            secs(s.function_time_s),
            secs(s.linear_algebra_time_s),
            secs(s.lap_time_s)
        );
    }
    if !outcome.zigzag.is_empty() {
        let z: Vec<String> = outcome
            .zigzag
            .iter()
            .map(|(k, v)| format!("{k} {v:.3}"))
            .collect();
        println!(
            "  control zig-zag (0 smooth, 1 alternating): {}",
            z.join(", ")
        );
    }
    if let Some(v) = outcome.max_violation {
        println!("  max constraint violation {v:.2e}");
    }
    if let Some(e) = &outcome.energy {
        print_energy(e, outcome.status.is_converged());
    }

    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&summary_json(&case, &outcome))?;
        write_atomic(path, text.as_bytes()).map_err(anyhow::Error::from)?;
    }
    if let (Some(path), Some(report)) = (&args.sensitivities, &outcome.sensitivities) {
        print_sensitivities(report);
        let text = serde_json::to_string_pretty(report.as_ref())?;
        write_atomic(path, text.as_bytes()).map_err(anyhow::Error::from)?;
    }
    if let (Some(dir), Some(traj)) = (&args.out, &outcome.trajectory) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut bytes = Vec::new();
        let comments = vec![
            format!(
                "apex solve: model {} battery {}",
                case.model,
                case.battery_name()
            ),
            format!("scheme {} ds_m {}", case.scheme, case.ds_m),
            format!("status {}", outcome.status),
        ];
        traj.write_csv(&mut bytes, &comments)?;
        write_atomic(&dir.join("trajectory.csv"), &bytes).map_err(anyhow::Error::from)?;
    }

    match outcome.lap_time_s {
        Some(t) if outcome.status.is_converged() => {
            println!(
                "lap time {t:.3} s (converged in {} iterations, {:.3} s)",
                outcome.iterations, outcome.solve_time_s
            );
            Ok(ExitCode::SUCCESS)
        }
        _ => {
            eprintln!(
                "no lap time: the solve did not converge ({})",
                outcome.status
            );
            Ok(ExitCode::from(1))
        }
    }
}

/// The energy lines of a solve with an engine (of its last iterate, and
/// without prices, when it did not converge).
fn print_energy(e: &apex_lap::EnergyReport, converged: bool) {
    if !converged {
        println!("  not a solution: the energies below are the last iterate's");
    }
    if e.lap_times_s.len() > 1 {
        let laps: Vec<String> = e.lap_times_s.iter().map(|t| format!("{t:.3}")).collect();
        println!("  lap times [s]: {}", laps.join(", "));
    }
    if let (Some(a), Some(b)) = (e.soc_start, e.soc_end) {
        println!("  state of charge {a:.4} -> {b:.4}");
    }
    let mj = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    println!(
        "  energy per lap [MJ]: engine {:.3}, deployed {}, recovered {}",
        e.engine_energy_mj,
        mj(e.deploy_energy_mj),
        mj(e.recovered_energy_mj)
    );
    for b in &e.budgets {
        let price = if converged {
            format!(", price {:.4} s/MJ", b.price_s_per_mj)
        } else {
            String::new()
        };
        println!(
            "  budget {}: {:.3} of {:.3} MJ{price}",
            b.name, b.use_mj, b.limit_mj
        );
    }
}

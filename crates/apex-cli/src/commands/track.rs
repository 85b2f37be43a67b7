//! `apex track info|export`: inspect a track file, or convert it into the
//! exact curvature-profile format (spec section 1, format 2).

use anyhow::bail;
use apex_track::{Track, TrackSummary};
use clap::Subcommand;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Most rows `export` writes (10 million rows are ~0.5 GB of text).
const MAX_ROWS: f64 = 1e7;

/// Track subcommands.
#[derive(Subcommand, Debug)]
pub enum TrackCommand {
    /// Print length, points, curvature and width ranges of a track file.
    Info {
        /// Track file (centreline CSV, curvature profile CSV, fastest-lap XML or apex track TOML).
        path: PathBuf,
    },
    /// Write a track as a curvature profile CSV (`s_m,kappa_radpm,w_left_m,w_right_m`).
    Export {
        /// Track file (any supported format).
        path: PathBuf,
        /// Mesh step [m]: rows at s_k = k L / N with N = round(L / ds); the
        /// nodes of a profile source are added so that the export is exact.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        ds: f64,
        /// Output file (written atomically: temporary file, then rename).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs a track subcommand. Errors are bad input (exit code 2 in `main`).
pub fn run(cmd: TrackCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        TrackCommand::Info { path } => {
            let track = apex_track::load(&path)?;
            print!("{}", info_text(&track));
            Ok(ExitCode::SUCCESS)
        }
        TrackCommand::Export { path, ds, out } => {
            if !(ds.is_finite() && ds > 0.0) {
                bail!("--ds {ds}: the mesh step must be a positive number of metres");
            }
            let track = apex_track::load(&path)?;
            if ds > track.length() / 3.0 || track.length() / ds > MAX_ROWS {
                bail!(
                    "--ds {ds}: the step must lie between {:.3e} m ({MAX_ROWS} rows) and a third of \
                     the lap length {:.3} m",
                    track.length() / MAX_ROWS,
                    track.length()
                );
            }
            let text = apex_track::write_profile(&track, ds, &path.display().to_string());
            apex_study::output::write_atomic(&out, text.as_bytes())?;
            let rows = text.lines().filter(|l| !l.starts_with('#')).count() - 1;
            eprintln!(
                "wrote {}: {rows} rows, L = {} m",
                out.display(),
                track.length()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The report of `apex track info`.
pub fn info_text(track: &Track) -> String {
    let s: TrackSummary = track.summary();
    let mut o = String::new();
    let range = |r: (f64, f64)| format!("{:.3} .. {:.3} m", r.0, r.1);
    // Writing into a String cannot fail.
    let _ = writeln!(o, "name:           {}", s.name);
    let _ = writeln!(o, "format:         {}", s.format);
    if let Some(src) = track.source() {
        let _ = writeln!(o, "source:         {src}");
    }
    let _ = writeln!(o, "length:         {:.3} m", s.length);
    let _ = writeln!(
        o,
        "points:         {} in the source, {} nodes",
        s.source_points,
        track.node_count()
    );
    let _ = writeln!(
        o,
        "curvature:      min {:.6} 1/m (s = {:.1} m), max {:.6} 1/m (s = {:.1} m)",
        s.kappa_min.0, s.kappa_min.1, s.kappa_max.0, s.kappa_max.1
    );
    let _ = writeln!(o, "min radius:     {:.2} m", s.radius_min);
    let _ = writeln!(o, "width left:     {}", range(s.w_left));
    let _ = writeln!(o, "width right:    {}", range(s.w_right));
    let _ = writeln!(o, "width total:    {}", range(s.w_total));
    let _ = writeln!(
        o,
        "inner margin:   min 1 - n kappa on the inner border = {:.3}",
        s.inner_margin_min
    );
    let _ = writeln!(o, "turning:        {}", s.turning);
    let _ = writeln!(
        o,
        "heading change: {:.9} rad ({:.4} deg)",
        s.total_heading_change,
        s.total_heading_change.to_degrees()
    );
    let _ = writeln!(o, "closure gap:    {:.3e} m", s.closure_gap);
    if let Some(sm) = track.smoothing() {
        let _ = writeln!(o, "smoothing:      {sm}");
    }
    for note in track.notes() {
        let _ = writeln!(o, "note:           {note}");
    }
    o
}

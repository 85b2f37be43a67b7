//! SIGINT and SIGTERM during `apex run`: stop cleanly.
//!
//! A thread waits for either signal. When one comes it freezes the result
//! store (a case being written is completed first, then nothing more is
//! written), says how many cases are kept and how to resume, and exits
//! with 130 (SIGINT) or 143 (SIGTERM), the shell's codes for those
//! signals. Running solves are abandoned with the process: every file in
//! the result directory was complete before its rename, so there is
//! nothing to undo.

use std::sync::Arc;

use apex_study::Store;
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Installs the handler for a run writing to `store`; `total` is the
/// study's number of cases, `resume` the command that resumes the run.
pub fn install(store: Arc<Store>, total: usize, resume: String) -> anyhow::Result<()> {
    let mut signals = Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("apex-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let kept = store.freeze();
                let (name, code) = if signal == SIGTERM {
                    ("SIGTERM", 143)
                } else {
                    ("SIGINT", 130)
                };
                eprintln!(
                    "\napex run: stopped by {name}: {} of {total} cases kept in {} ({} written by this run, \
                     the ones still running abandoned)\nresume with: {resume}",
                    kept.kept,
                    store.dir().display(),
                    kept.written,
                );
                std::process::exit(code);
            }
        })?;
    Ok(())
}

//! Where solver iterations go while a case runs.
//!
//! The solver's observer trait lives in apex-nlp; the workbench defines
//! this small sink so that it does not depend on it. A runner holds a
//! [`SinkFactory`], asks it for one [`IterationSink`] per case, and feeds it
//! from its solver observer: one call per iteration with the scalar series
//! and the current trajectory. With the `rerun` feature,
//! `apex_study::rrd::RerunRecorder` writes them to an `.rrd`
//! file.

use crate::case::Case;

/// Receives the iterations of one case's solve. Calls come from the thread
/// that runs the case.
pub trait IterationSink: Send {
    /// One solver iteration: named scalars (objective, primal and dual
    /// infeasibility, barrier parameter, step sizes ...), the car's path on
    /// the track map `[x, y]` \[m\] and the speed profile `(s \[m\], u [m/s])`.
    /// Either slice may be empty when the iterate has no meaningful path.
    fn log_iteration(
        &mut self,
        iter: u32,
        scalars: &[(&str, f64)],
        path_xy: &[[f32; 2]],
        speed: &[(f32, f32)],
    );

    /// The track's edges, once per case, before the iterations.
    fn log_track(&mut self, _left: &[[f32; 2]], _right: &[[f32; 2]]) {}

    /// A homotopy stage starts (`pm`, `st-ce` ...): iterations that follow
    /// belong to it.
    fn log_stage(&mut self, _stage: &str) {}

    /// The case ended.
    fn finish(&mut self) {}
}

/// Hands out one sink per case.
pub trait SinkFactory: Send + Sync {
    /// The sink of a case.
    fn sink(&self, case: &Case) -> Box<dyn IterationSink>;
}

/// A sink that drops everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullSink;

impl IterationSink for NullSink {
    fn log_iteration(&mut self, _: u32, _: &[(&str, f64)], _: &[[f32; 2]], _: &[(f32, f32)]) {}
}

impl SinkFactory for NullSink {
    fn sink(&self, _case: &Case) -> Box<dyn IterationSink> {
        Box::new(NullSink)
    }
}

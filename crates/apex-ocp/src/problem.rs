//! The lap-time NLP: a vehicle model collocated on a mesh.
//!
//! # Scaling
//! NLP variables are the model's states (without `t`) and controls divided by
//! their [`Variable::scale`](apex_model::Variable::scale), so they are of
//! order one. A defect row of state `i` is divided by the same scale (it then
//! measures the mismatch in units of that state's typical size), a path
//! constraint row by its [`PathConstraint::scale`](apex_model::PathConstraint::scale).
//! The objective is `J = t(L) + int l ds` in seconds, unscaled: the solver's
//! gradient-based scaling takes care of its size. With
//! [`Scheme::HermiteSimpsonPenalised`] it also holds the penalty on the
//! midpoint controls' departure from the mean of their nodes'
//! ([`LapProblem::penalty_value`]; about 0.002 s on Mugello at 5 m), which
//! [`Trajectory::objective`](crate::Trajectory::objective) leaves out.
//!
//! # Evaluation
//! Each NLP call evaluates the model at every point in parallel (rayon) into
//! per-point buffers compressed to the model's sparsity pattern, then
//! assembles the NLP values by gather tables built once at construction
//! (each value a fixed-order sum, so the result does not depend on the
//! thread count). Values at the last point are cached, so the
//! objective and the constraints at one trial point cost one model pass, and
//! the gradient and the Jacobian at an accepted point one derivative pass.
//! The point evaluations work in per-thread scratch (`with_scratch`),
//! grown on first use: after the first iterations an NLP call allocates
//! nothing.

use crate::dims::ModelDims;
use crate::error::OcpError;
use crate::mesh::Mesh;
use crate::pattern::ModelPattern;
use crate::scheme::{Block, BlockKind, Scheme, Tables};
use apex_model::{RoadPoint, VehicleModel};
use apex_nlp::{Dims, EvalError, Multipliers, Nlp};
use rayon::prelude::*;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

mod across;
mod parametric;
mod repeat;
pub use parametric::{NlpBounds, NlpData, Probe, ProbeValue};

thread_local! {
    /// This thread's scratch for point evaluations (see [`with_scratch`]).
    static SCRATCH: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` on `len` entries of this thread's scratch, grown (never
/// shrunk) as needed, so the parallel passes over the points allocate only
/// the first time a thread meets a size. The entries hold whatever the
/// last user left: `f` writes before it reads. (Not reentrant: `f` must
/// not call `with_scratch`, which would panic on the second borrow.)
fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    SCRATCH.with_borrow_mut(|buf| {
        if buf.len() < len {
            buf.resize(len, 0.0);
        }
        f(&mut buf[..len])
    })
}

/// One constraint row of the NLP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// A collocation defect: group `defect`, model state `state`.
    Defect {
        /// Defect group.
        defect: usize,
        /// Model state index.
        state: usize,
    },
    /// A path constraint `index` at evaluation point `point`.
    Path {
        /// Evaluation point.
        point: usize,
        /// Path-constraint index of the model.
        index: usize,
    },
    /// With an open end, a periodic state's value at `s = L` equals its
    /// value at `s = 0` (model state `state`).
    Periodic {
        /// Model state index.
        state: usize,
    },
}

/// Multipliers keyed by (is path row, defect group or point, name) for
/// constraints and by (block, name) for variable bounds, each with the
/// scale of its row or variable, so that a problem that scales a quantity
/// otherwise (a stint's energy counter, scaled by its budget) rescales it.
///
/// Kept as lists: every converged case keeps one for the cases that may
/// start from it, and most never do, so the lookup maps are built only
/// when another problem reads them ([`LapProblem::warm_multipliers`]).
#[derive(Clone, Debug, Default)]
pub struct NamedMultipliers {
    rows: Vec<(RowKey, Scaled<f64>)>,
    bounds: Vec<(VarKey, Scaled<(f64, f64)>)>,
}

/// A multiplier of a scaled row or variable, with that scale.
#[derive(Clone, Copy, Debug)]
struct Scaled<T> {
    value: T,
    scale: f64,
}

impl Scaled<f64> {
    /// The multiplier for the same quantity scaled by `scale` (the value
    /// itself when the scales agree).
    fn rescaled(self, scale: f64) -> f64 {
        if scale == self.scale {
            self.value
        } else {
            self.value / self.scale * scale
        }
    }
}

/// A constraint row's name: (is path row, defect group or point, name).
type RowKey = (bool, usize, &'static str);
/// A variable's name: (block, name).
type VarKey = (usize, &'static str);

/// Per-point model outputs of the last evaluation. Derivatives are kept
/// compressed to the model's [`ModelPattern`] (the dense blocks are mostly
/// structural zeros), point after point.
#[derive(Default)]
struct Cache {
    /// `x` of the value pass (`y`), empty when invalid.
    x_values: Vec<f64>,
    y: Vec<f64>,
    /// `x` of the derivative pass (`yj`, `jac`), empty when invalid.
    x_jacobian: Vec<f64>,
    yj: Vec<f64>,
    /// Per point: the Jacobian entries of `ModelPattern::jacobian`.
    jac: Vec<f64>,
    /// Per point: the Hessian entries of `ModelPattern::hessian`.
    hess: Vec<f64>,
}

/// A sum of scaled per-point derivative entries for every value of an NLP
/// derivative array, stored by value (CSR), so that the assembly is a
/// gather: each value is computed on its own, in a fixed order, whatever
/// the thread count. The terms of one value keep the order in which the
/// structure met them, so the sums are bitwise those of a scatter.
#[derive(Clone, Debug, Default)]
struct Gather {
    /// Per value: the sum of its constant terms (start of the sum).
    constant: Vec<f64>,
    /// Per value: range into `src`/`coef` (length `values + 1`).
    start: Vec<u32>,
    /// Flat index into the compressed per-point buffer.
    src: Vec<u32>,
    coef: Vec<f64>,
}

impl Gather {
    /// Builds the table from scatter terms `(value, src, coef)` in order,
    /// with `constant` terms `(value, coef)` added first.
    fn build(values: usize, constant: &[(usize, f64)], terms: &[(usize, u32, f64)]) -> Self {
        let mut c = vec![0.0; values];
        for &(i, a) in constant {
            c[i] += a;
        }
        let mut start = vec![0usize; values + 1];
        for &(i, _, _) in terms {
            start[i + 1] += 1;
        }
        for i in 0..values {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        let mut src = vec![0u32; terms.len()];
        let mut coef = vec![0.0; terms.len()];
        for &(i, e, a) in terms {
            src[next[i]] = e;
            coef[next[i]] = a;
            next[i] += 1;
        }
        let start = start
            .into_iter()
            .map(|k| u32::try_from(k).expect("gather terms fit u32 indices"))
            .collect();
        Self {
            constant: c,
            start,
            src,
            coef,
        }
    }

    /// `values[i] = constant[i] + sum coef * buffer[src]`.
    fn apply(&self, buffer: &[f64], values: &mut [f64]) {
        const CHUNK: usize = 8192;
        values
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, out)| {
                let v0 = c * CHUNK;
                let start = &self.start[v0..=v0 + out.len()];
                let constant = &self.constant[v0..v0 + out.len()];
                // Each value's terms as two slices of one length (a zip the
                // compiler turns into one counted loop).
                for ((v, &acc0), ends) in out.iter_mut().zip(constant).zip(start.windows(2)) {
                    let (t0, t1) = (ends[0] as usize, ends[1] as usize);
                    let mut acc = acc0;
                    for (&a, &j) in self.coef[t0..t1].iter().zip(&self.src[t0..t1]) {
                        acc += a * buffer[j as usize];
                    }
                    *v = acc;
                }
            });
    }
}

/// Numbers the Jacobian entries of one row at a time in the order they
/// are first met: a marker per variable, reset after each row.
struct RowNumbering {
    slot: Vec<usize>,
    touched: Vec<usize>,
    rows: Vec<usize>,
    cols: Vec<usize>,
}

impl RowNumbering {
    fn new(n: usize) -> Self {
        Self {
            slot: vec![usize::MAX; n],
            touched: Vec::new(),
            rows: Vec::new(),
            cols: Vec::new(),
        }
    }

    /// The number of entry (`r`, `c`); `r` is the current row.
    fn entry(&mut self, r: usize, c: usize) -> usize {
        if self.slot[c] == usize::MAX {
            self.slot[c] = self.rows.len();
            self.touched.push(c);
            self.rows.push(r);
            self.cols.push(c);
        }
        self.slot[c]
    }

    fn end_row(&mut self) {
        for c in self.touched.drain(..) {
            self.slot[c] = usize::MAX;
        }
    }
}

/// The number of the Hessian entry (`va`, `vb`), created if it is new.
fn entry(
    by_row: &mut [Vec<(usize, usize)>],
    rows: &mut Vec<usize>,
    cols: &mut Vec<usize>,
    va: usize,
    vb: usize,
) -> usize {
    let list = &mut by_row[va];
    match list.iter().find(|&&(c, _)| c == vb) {
        Some(&(_, idx)) => idx,
        None => {
            rows.push(va);
            cols.push(vb);
            list.push((vb, rows.len() - 1));
            rows.len() - 1
        }
    }
}

/// Position of entry `e` of point `p` in a per-point derivative buffer of
/// `nnz` entries per point.
fn src_index(p: usize, e: usize, nnz: usize) -> u32 {
    u32::try_from(p * nnz + e).expect("derivative buffer fits u32 indices")
}

/// The minimum-lap-time problem as an [`Nlp`].
pub struct LapProblem {
    model: Arc<dyn VehicleModel>,
    mesh: Mesh,
    scheme: Scheme,
    d: ModelDims,
    tables: Tables,
    gamma: Vec<f64>,
    state_scale: Vec<f64>,
    path_scale: Vec<f64>,
    var_scale: Vec<f64>,
    /// Per variable: (block, name), the identity used to map warm starts.
    var_keys: Vec<VarKey>,
    x_lower: Vec<f64>,
    x_upper: Vec<f64>,
    x0: Vec<f64>,
    warm: Option<Multipliers>,
    /// Per point and z component: range into `zmap_terms`.
    zmap_start: Vec<usize>,
    /// (variable, coefficient on the scaled variable).
    zmap_terms: Vec<(usize, f64)>,
    rows: Vec<RowKind>,
    g_lower: Vec<f64>,
    g_upper: Vec<f64>,
    defect_row0: Vec<usize>,
    path_row0: Vec<usize>,
    point_defects: Vec<Vec<(usize, f64)>>,
    pattern: ModelPattern,
    /// Dense `n_y x n_z` index of every `pattern.jacobian` entry.
    jac_dense: Vec<usize>,
    /// Dense `n_z x n_z` index of every `pattern.hessian` entry.
    hess_dense: Vec<usize>,
    jac_rows: Vec<usize>,
    jac_cols: Vec<usize>,
    jac_gather: Gather,
    grad_gather: Gather,
    hess_rows: Vec<usize>,
    hess_cols: Vec<usize>,
    hess_gather: Gather,
    /// The midpoint controls' departures ([`Scheme::HermiteSimpsonPenalised`]).
    penalty: Vec<PenaltyTerm>,
    /// Per penalty Hessian entry: (value index, coefficient of `obj_factor`).
    hess_penalty: Vec<(usize, f64)>,
    cache: Mutex<Cache>,
}

/// One control's penalised departure `d = x_m - (x_a + x_b)/2` in the
/// scaled variables `vars = [m, a, b]`: `w phi(k d)`, `k d` the departure in
/// units of the control's half range.
#[derive(Clone, Copy, Debug)]
struct PenaltyTerm {
    vars: [usize; 3],
    w: f64,
    k: f64,
}

/// The coefficients of the departure `x_m - (x_a + x_b)/2`.
const DEPARTURE: [f64; 3] = [1.0, -0.5, -0.5];

impl PenaltyTerm {
    fn departure(&self, x: &[f64]) -> f64 {
        self.vars
            .iter()
            .zip(DEPARTURE)
            .map(|(&v, a)| a * x[v])
            .sum()
    }

    /// The penalty `w (k d)^2` \[s\].
    fn value(&self, x: &[f64]) -> f64 {
        self.w * (self.k * self.departure(x)).powi(2)
    }

    /// Its derivative in `d`.
    fn slope(&self, x: &[f64]) -> f64 {
        2.0 * self.w * self.k * self.k * self.departure(x)
    }

    /// Its second derivative in `d` (a constant).
    fn curvature(&self) -> f64 {
        2.0 * self.w * self.k * self.k
    }
}

impl std::fmt::Debug for LapProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LapProblem")
            .field("model", &self.model.name())
            .field("scheme", &self.scheme)
            .field("intervals", &self.mesh.intervals())
            .field("variables", &self.tables.n_vars)
            .field("constraints", &self.rows.len())
            .finish()
    }
}

/// Fills a model point `z` at arc length `s` (used for the starting point).
pub type GuessFn<'a> = dyn Fn(f64, &RoadPoint, &mut [f64]) + Sync + 'a;

impl LapProblem {
    /// The value of constraint row `row` at `x` with point outputs `y`
    /// (the layout of the cache: `ny` outputs per point).
    fn row_value(&self, row: &RowKind, x: &[f64], y: &[f64]) -> f64 {
        let d = self.d;
        match *row {
            RowKind::Defect { defect, state } => {
                let def = &self.tables.defects[defect];
                let vi = d
                    .state_slot(state)
                    .expect("defect rows exclude the time state");
                let lin: f64 = def.states.iter().map(|&(off, c)| c * x[off + vi]).sum();
                let pts: f64 = def
                    .points
                    .iter()
                    .map(|&(p, beta)| beta * y[p * d.ny + state])
                    .sum();
                lin + pts / self.state_scale[state]
            }
            RowKind::Path { point, index } => {
                y[point * d.ny + d.nx + index] / self.path_scale[index]
            }
            RowKind::Periodic { state } => self
                .periodic_terms(state)
                .iter()
                .map(|&(v, c)| c * x[v])
                .sum(),
        }
    }

    /// Collocates `model` on `mesh` with `scheme`, starting from `guess`.
    pub fn new(
        model: Arc<dyn VehicleModel>,
        mesh: Mesh,
        scheme: Scheme,
        guess: &GuessFn<'_>,
    ) -> Result<Self, OcpError> {
        let d = ModelDims::of(model.as_ref());
        if d.time >= d.nx {
            return Err(OcpError::Model(format!(
                "model '{}' names time state {} of {}",
                model.name(),
                d.time,
                d.nx
            )));
        }
        let states = model.states();
        let controls = model.controls();
        let paths = model.path_constraints();
        let state_scale: Vec<f64> = states.iter().map(|v| v.scale).collect();
        let path_scale: Vec<f64> = paths.iter().map(|c| c.scale).collect();
        for v in states.iter().chain(controls) {
            if !(v.scale.is_finite() && v.scale > 0.0) {
                return Err(OcpError::Model(format!(
                    "variable {} has scale {}",
                    v.name, v.scale
                )));
            }
        }
        for c in paths {
            if !(c.scale.is_finite() && c.scale > 0.0) {
                return Err(OcpError::Model(format!(
                    "path constraint {} has scale {}",
                    c.name, c.scale
                )));
            }
        }
        // States that are not periodic (other than t) need an end of their own.
        let open_end = states
            .iter()
            .enumerate()
            .any(|(i, v)| i != d.time && !v.periodic);
        let terminal = model.terminal_bounds();
        if let Some(&(i, lo, hi)) = terminal
            .iter()
            .find(|&&(i, lo, hi)| i >= d.nx || i == d.time || states[i].periodic || lo > hi)
        {
            return Err(OcpError::Model(format!(
                "terminal bound [{lo}, {hi}] on state {i}: only a non-periodic state \
                 other than t can be bounded at s = L, with lower <= upper"
            )));
        }
        let tables = Tables::build(scheme, &mesh, d.nxv(), d.nu, open_end);
        let gamma = tables.point_weights();
        let n = tables.n_vars;

        // Variables: scale, bounds and the starting point, block by block.
        let mut var_scale = vec![1.0; n];
        let mut var_keys = vec![(0, ""); n];
        let mut x_lower = vec![f64::NEG_INFINITY; n];
        let mut x_upper = vec![f64::INFINITY; n];
        let mut x0 = vec![0.0; n];
        let block_s = |block: &Block| match block.kind {
            BlockKind::NodeStates | BlockKind::NodeControls => mesh.s(block.index),
            BlockKind::EndStates => mesh.length(),
            BlockKind::MidStates | BlockKind::MidControls => {
                mesh.s(block.index) + 0.5 * mesh.step(block.index)
            }
        };
        // The guess is a function of the place alone: evaluated side by side.
        let guesses: Vec<Vec<f64>> = tables
            .blocks
            .par_iter()
            .map(|block| {
                let mut z = vec![0.0; d.nz];
                guess(block_s(block), &block.road, &mut z);
                z
            })
            .collect();
        let mut lo = vec![0.0; d.nx];
        let mut hi = vec![0.0; d.nx];
        let initial = model.initial_conditions();
        let mut representative = Vec::new();
        for (b, (block, z)) in tables.blocks.iter().zip(&guesses).enumerate() {
            let s = block_s(block);
            match block.kind {
                BlockKind::NodeStates | BlockKind::MidStates | BlockKind::EndStates => {
                    for (i, v) in states.iter().enumerate() {
                        lo[i] = v.lower;
                        hi[i] = v.upper;
                    }
                    model.state_bounds_at(&block.road, &mut lo, &mut hi);
                    if block.kind == BlockKind::NodeStates && block.index == 0 {
                        for &(i, value) in &initial {
                            lo[i] = value;
                            hi[i] = value;
                        }
                    }
                    if block.kind == BlockKind::EndStates {
                        for &(i, l, h) in &terminal {
                            lo[i] = lo[i].max(l);
                            hi[i] = hi[i].min(h);
                        }
                    }
                    for vi in 0..d.nxv() {
                        let si = d.slot_state(vi);
                        let j = block.offset + vi;
                        let sc = states[si].scale;
                        var_scale[j] = sc;
                        var_keys[j] = (b, states[si].name);
                        if lo[si] > hi[si] {
                            return Err(OcpError::Infeasible(format!(
                                "bounds of {} at s = {s:.1} m are empty: [{}, {}] \
                                 (is the track narrower than the car?)",
                                states[si].name, lo[si], hi[si]
                            )));
                        }
                        x_lower[j] = lo[si] / sc;
                        x_upper[j] = hi[si] / sc;
                        x0[j] = z[si].clamp(lo[si], hi[si]) / sc;
                    }
                    if block.kind == BlockKind::NodeStates {
                        representative.push(z.to_vec());
                    }
                }
                BlockKind::NodeControls | BlockKind::MidControls => {
                    for (ui, v) in controls.iter().enumerate() {
                        let j = block.offset + ui;
                        var_scale[j] = v.scale;
                        var_keys[j] = (b, v.name);
                        x_lower[j] = v.lower / v.scale;
                        x_upper[j] = v.upper / v.scale;
                        x0[j] = z[d.nx + ui].clamp(v.lower, v.upper) / v.scale;
                    }
                }
            }
        }
        for (j, v) in x0.iter().enumerate() {
            if !v.is_finite() {
                return Err(OcpError::Model(format!(
                    "the starting point is not finite at variable {j}"
                )));
            }
        }

        // z maps: z_p[c] = sum (coef * scale) * x_scaled[var].
        let mut zmap_start = Vec::with_capacity(tables.points.len() * d.nz + 1);
        let mut zmap_terms = Vec::new();
        for p in &tables.points {
            for c in 0..d.nz {
                zmap_start.push(zmap_terms.len());
                if c < d.nx {
                    if let Some(vi) = d.state_slot(c) {
                        for &(off, coef) in &p.states {
                            zmap_terms.push((off + vi, coef * var_scale[off + vi]));
                        }
                    }
                } else {
                    for &(off, coef) in &p.controls {
                        let j = off + (c - d.nx);
                        zmap_terms.push((j, coef * var_scale[j]));
                    }
                }
            }
        }
        zmap_start.push(zmap_terms.len());

        let roads: Vec<RoadPoint> = tables.points.iter().map(|p| p.road).collect();
        let pattern = ModelPattern::discover(model.as_ref(), &roads, &representative)?;

        // Constraint rows, interval by interval.
        let mut rows = Vec::new();
        let mut g_lower = Vec::new();
        let mut g_upper = Vec::new();
        let mut defect_row0 = vec![usize::MAX; tables.defects.len()];
        let mut path_row0 = vec![usize::MAX; tables.points.len()];
        for (defects, path_points) in &tables.interval_rows {
            for &g in defects {
                defect_row0[g] = rows.len();
                for vi in 0..d.nxv() {
                    rows.push(RowKind::Defect {
                        defect: g,
                        state: d.slot_state(vi),
                    });
                    g_lower.push(0.0);
                    g_upper.push(0.0);
                }
            }
            for &p in path_points {
                path_row0[p] = rows.len();
                for (j, c) in paths.iter().enumerate() {
                    rows.push(RowKind::Path { point: p, index: j });
                    g_lower.push(c.lower / c.scale);
                    g_upper.push(c.upper / c.scale);
                }
            }
        }
        // With an open end, the periodic states' end values are node 0's.
        if tables.end_block.is_some() {
            for vi in 0..d.nxv() {
                let state = d.slot_state(vi);
                if states[state].periodic {
                    rows.push(RowKind::Periodic { state });
                    g_lower.push(0.0);
                    g_upper.push(0.0);
                }
            }
        }
        // The departure of every midpoint control, in units of the
        // control's half range (its scale where it is unbounded).
        let mut penalty = Vec::with_capacity(tables.departures.len() * d.nu);
        for dep in &tables.departures {
            for (ui, v) in controls.iter().enumerate() {
                let half_range = 0.5 * (v.upper - v.lower);
                let r = if half_range.is_finite() && half_range > 0.0 {
                    half_range
                } else {
                    v.scale
                };
                let vars = [dep.mid + ui, dep.nodes[0] + ui, dep.nodes[1] + ui];
                penalty.push(PenaltyTerm {
                    vars,
                    w: dep.weight,
                    k: var_scale[vars[0]] / r,
                });
            }
        }
        let mut point_defects = vec![Vec::new(); tables.points.len()];
        for (g, def) in tables.defects.iter().enumerate() {
            for &(p, beta) in &def.points {
                point_defects[p].push((g, beta));
            }
        }

        let mut problem = Self {
            model,
            mesh,
            scheme,
            d,
            tables,
            gamma,
            state_scale,
            path_scale,
            var_scale,
            var_keys,
            x_lower,
            x_upper,
            x0,
            warm: None,
            zmap_start,
            zmap_terms,
            rows,
            g_lower,
            g_upper,
            defect_row0,
            path_row0,
            point_defects,
            pattern,
            jac_dense: Vec::new(),
            hess_dense: Vec::new(),
            jac_rows: Vec::new(),
            jac_cols: Vec::new(),
            jac_gather: Gather::default(),
            grad_gather: Gather::default(),
            hess_rows: Vec::new(),
            hess_cols: Vec::new(),
            hess_gather: Gather::default(),
            penalty,
            hess_penalty: Vec::new(),
            cache: Mutex::new(Cache::default()),
        };
        problem.build_structure();
        Ok(problem)
    }

    /// The row `x(L) - x(0)` of a periodic state with an open end, as
    /// (variable, coefficient); both variables have the state's scale.
    fn periodic_terms(&self, state: usize) -> [(usize, f64); 2] {
        let vi = self
            .d
            .state_slot(state)
            .expect("periodicity rows exclude the time state");
        let end = self
            .tables
            .end_block
            .expect("periodicity rows need an open end");
        [(end + vi, 1.0), (self.tables.blocks[0].offset + vi, -1.0)]
    }

    fn zterms(&self, p: usize, c: usize) -> &[(usize, f64)] {
        let k = p * self.d.nz + c;
        &self.zmap_terms[self.zmap_start[k]..self.zmap_start[k + 1]]
    }

    /// Builds the NLP Jacobian and Hessian structures and their gather
    /// tables. Entries are numbered in the order they are first met (row by
    /// row for the Jacobian, point by point for the Hessian).
    fn build_structure(&mut self) {
        let d = self.d;
        self.jac_dense = self
            .pattern
            .jacobian
            .iter()
            .map(|&(r, c)| r * d.nz + c)
            .collect();
        self.hess_dense = self
            .pattern
            .hessian
            .iter()
            .map(|&(a, b)| a * d.nz + b)
            .collect();
        // Per model row: (z column, position in the compressed pattern).
        let mut jac_by_row: Vec<Vec<(usize, usize)>> = vec![Vec::new(); d.ny];
        for (e, &(r, c)) in self.pattern.jacobian.iter().enumerate() {
            jac_by_row[r].push((c, e));
        }
        // The three structures are independent: built side by side (the
        // same tables as one after the other).
        let this = &*self;
        let (jac, (grad_gather, hess)) = rayon::join(
            || this.jacobian_structure(&jac_by_row),
            || {
                rayon::join(
                    || this.gradient_gather(&jac_by_row),
                    || this.hessian_structure(),
                )
            },
        );
        (self.jac_gather, self.jac_rows, self.jac_cols) = jac;
        self.grad_gather = grad_gather;
        (
            self.hess_gather,
            self.hess_rows,
            self.hess_cols,
            self.hess_penalty,
        ) = hess;
    }

    /// Upper bound of the terms of one point component (at most two).
    fn most_terms(&self) -> usize {
        (0..self.n_points() * self.d.nz)
            .map(|k| self.zmap_start[k + 1] - self.zmap_start[k])
            .max()
            .unwrap_or(1)
    }

    /// The Jacobian's gather table, rows and columns.
    fn jacobian_structure(
        &self,
        jac_by_row: &[Vec<(usize, usize)>],
    ) -> (Gather, Vec<usize>, Vec<usize>) {
        let d = self.d;
        let n = self.tables.n_vars;
        let nnz_j = self.pattern.jacobian.len();
        // Every entry of row r is created while row r is built, so a
        // per-row marker over the variables replaces a map. Upper bounds of
        // the term counts, so that the large lists grow without
        // reallocation.
        let most_terms = self.most_terms();
        let jac_terms: usize = self
            .rows
            .iter()
            .map(|row| match *row {
                RowKind::Defect { defect, state } => {
                    self.tables.defects[defect].points.len() * jac_by_row[state].len()
                }
                RowKind::Path { index, .. } => jac_by_row[d.nx + index].len(),
                RowKind::Periodic { .. } => 0,
            })
            .sum::<usize>()
            * most_terms;
        let mut rn = RowNumbering::new(n);
        rn.rows.reserve(jac_terms);
        rn.cols.reserve(jac_terms);
        let (mut jac_linear, mut jac_point) = (Vec::new(), Vec::with_capacity(jac_terms));
        for (r, row) in self.rows.iter().enumerate() {
            match *row {
                RowKind::Defect { defect, state } => {
                    let vi = d
                        .state_slot(state)
                        .expect("defect rows exclude the time state");
                    let def = &self.tables.defects[defect];
                    for &(off, coef) in &def.states {
                        jac_linear.push((rn.entry(r, off + vi), coef));
                    }
                    for &(p, beta) in &def.points {
                        for &(zc, e) in &jac_by_row[state] {
                            for &(var, a) in self.zterms(p, zc) {
                                let idx = rn.entry(r, var);
                                jac_point.push((
                                    idx,
                                    src_index(p, e, nnz_j),
                                    beta * a / self.state_scale[state],
                                ));
                            }
                        }
                    }
                }
                RowKind::Path { point, index: j } => {
                    for &(zc, e) in &jac_by_row[d.nx + j] {
                        for &(var, a) in self.zterms(point, zc) {
                            let idx = rn.entry(r, var);
                            jac_point.push((
                                idx,
                                src_index(point, e, nnz_j),
                                a / self.path_scale[j],
                            ));
                        }
                    }
                }
                RowKind::Periodic { state } => {
                    for (var, coef) in self.periodic_terms(state) {
                        jac_linear.push((rn.entry(r, var), coef));
                    }
                }
            }
            rn.end_row();
        }
        let gather = Gather::build(rn.rows.len(), &jac_linear, &jac_point);
        let (mut rows, mut cols) = (rn.rows, rn.cols);
        rows.shrink_to_fit();
        cols.shrink_to_fit();
        (gather, rows, cols)
    }

    /// The objective gradient's gather table.
    fn gradient_gather(&self, jac_by_row: &[Vec<(usize, usize)>]) -> Gather {
        let d = self.d;
        let nnz_j = self.pattern.jacobian.len();
        let mut grad_point = Vec::new();
        for p in 0..self.n_points() {
            for row in [d.time, d.cost_row()] {
                for &(zc, e) in &jac_by_row[row] {
                    for &(var, a) in self.zterms(p, zc) {
                        grad_point.push((var, src_index(p, e, nnz_j), self.gamma[p] * a));
                    }
                }
            }
        }
        Gather::build(self.tables.n_vars, &[], &grad_point)
    }

    /// The Hessian's gather table, rows and columns: entries of the lower
    /// triangle, keyed by row, each row a short list (a few dozen columns
    /// at most); then the penalty's constant entries.
    #[allow(clippy::type_complexity)]
    fn hessian_structure(&self) -> (Gather, Vec<usize>, Vec<usize>, Vec<(usize, f64)>) {
        let n = self.tables.n_vars;
        let np = self.n_points();
        let nnz_h = self.pattern.hessian.len();
        let most_terms = self.most_terms();
        let mut by_row: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        let (mut rows, mut cols) = (Vec::new(), Vec::new());
        let hess_terms = np * nnz_h * most_terms * most_terms;
        let mut hess_point = Vec::with_capacity(hess_terms);
        // (about half the terms land in the lower triangle)
        rows.reserve(hess_terms / 2 + n);
        cols.reserve(hess_terms / 2 + n);
        for p in 0..np {
            for (e, &(ra, rb)) in self.pattern.hessian.iter().enumerate() {
                for &(va, ca) in self.zterms(p, ra) {
                    for &(vb, cb) in self.zterms(p, rb) {
                        if va >= vb {
                            let idx = entry(&mut by_row, &mut rows, &mut cols, va, vb);
                            hess_point.push((idx, src_index(p, e, nnz_h), ca * cb));
                        }
                    }
                }
            }
        }
        // The penalty's constant Hessian `w'' a a^T` of each departure
        // (`a` its coefficients), lower triangle.
        let mut hess_penalty = Vec::with_capacity(6 * self.penalty.len());
        for term in &self.penalty {
            for (&va, &a) in term.vars.iter().zip(&DEPARTURE) {
                for (&vb, &b) in term.vars.iter().zip(&DEPARTURE) {
                    if va >= vb {
                        let idx = entry(&mut by_row, &mut rows, &mut cols, va, vb);
                        hess_penalty.push((idx, term.curvature() * a * b));
                    }
                }
            }
        }
        let gather = Gather::build(rows.len(), &[], &hess_point);
        rows.shrink_to_fit();
        cols.shrink_to_fit();
        (gather, rows, cols, hess_penalty)
    }

    /// The model being collocated.
    pub fn model(&self) -> &Arc<dyn VehicleModel> {
        &self.model
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The collocation scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The constraint rows, in NLP order.
    pub fn rows(&self) -> &[RowKind] {
        &self.rows
    }

    /// Sets multipliers for a warm start (scaled NLP, as returned by the solver).
    pub fn set_warm_start(&mut self, multipliers: Option<Multipliers>) {
        self.warm = multipliers;
    }

    /// Replaces the starting point (scaled NLP variables).
    pub fn set_initial_point(&mut self, x: Vec<f64>) {
        assert_eq!(x.len(), self.x0.len(), "starting point of the wrong length");
        self.x0 = x;
    }

    /// The starting point (scaled NLP variables).
    pub fn initial_point_scaled(&self) -> &[f64] {
        &self.x0
    }

    /// Number of evaluation points.
    pub fn n_points(&self) -> usize {
        self.tables.points.len()
    }

    /// Arc length and track data of evaluation point `p`.
    pub fn point_location(&self, p: usize) -> (f64, RoadPoint) {
        let pt = &self.tables.points[p];
        (pt.s, pt.road)
    }

    /// The evaluation point that represents node `k`.
    pub fn node_point(&self, k: usize) -> usize {
        self.tables.node_point[k]
    }

    /// The evaluation point at the midpoint of interval `k`, for schemes
    /// with midpoints ([`Scheme::has_midpoints`]).
    pub fn mid_point(&self, k: usize) -> Option<usize> {
        self.tables.mid_point.get(k).copied()
    }

    /// The evaluation point at the end of the lap, `s = L`: its own with an
    /// open end (states that are not periodic), else the one that also
    /// represents node 0 (or, for controls constant per interval, the last
    /// interval's right point). Its state variables
    /// ([`LapProblem::point_variable`]) carry the bounds of
    /// [`VehicleModel::terminal_bounds`]
    /// and their multipliers.
    pub fn end_point(&self) -> usize {
        self.tables.end_point
    }

    /// Quadrature of interval `k`: (point, weight \[m\]).
    pub fn interval_quadrature(&self, k: usize) -> &[(usize, f64)] {
        &self.tables.quadrature[k]
    }

    /// Unscaled model point `z_p` from scaled NLP variables `x` (`t` = 0).
    pub fn point_z(&self, x: &[f64], p: usize, z: &mut [f64]) {
        for (c, zc) in z.iter_mut().enumerate().take(self.d.nz) {
            *zc = self.zterms(p, c).iter().map(|&(v, a)| a * x[v]).sum();
        }
    }

    /// The scaled variable that holds model component `c` of point `p`, if
    /// that component is a single variable (`None` for the midpoint controls
    /// of Hermite-Simpson with linear controls, the mean of two nodes').
    pub fn point_variable(&self, p: usize, c: usize) -> Option<usize> {
        match self.zterms(p, c) {
            [(v, _)] => Some(*v),
            _ => None,
        }
    }

    /// Scale of NLP variable `j`.
    pub fn variable_scale(&self, j: usize) -> f64 {
        self.var_scale[j]
    }

    /// The solver's multipliers keyed by what they belong to, so that a
    /// problem with another model on the same mesh and scheme can start
    /// from them ([`LapProblem::warm_multipliers`]).
    pub fn named_multipliers(&self, m: &Multipliers) -> NamedMultipliers {
        let rows = self
            .rows
            .iter()
            .zip(&m.lambda)
            .map(|(row, &value)| {
                let (key, scale) = self.row_key(row);
                (key, Scaled { value, scale })
            })
            .collect();
        let bounds = self
            .var_keys
            .iter()
            .zip(&self.var_scale)
            .zip(m.z_lower.iter().zip(&m.z_upper))
            .map(|((&key, &scale), (&zl, &zu))| {
                let value = (zl, zu);
                (key, Scaled { value, scale })
            })
            .collect();
        NamedMultipliers { rows, bounds }
    }

    /// A row's name and scale (the multiplier of a row divided by `scale`
    /// is `scale` times the unscaled one's).
    fn row_key(&self, row: &RowKind) -> (RowKey, f64) {
        let states = self.model.states();
        let paths = self.model.path_constraints();
        match *row {
            RowKind::Defect { defect, state } => {
                ((false, defect, states[state].name), self.state_scale[state])
            }
            RowKind::Path { point, index } => {
                ((true, point, paths[index].name), self.path_scale[index])
            }
            RowKind::Periodic { state } => (
                (false, usize::MAX, states[state].name),
                self.state_scale[state],
            ),
        }
    }

    /// Multipliers for this problem from the solver's multipliers `m` of
    /// `other`: [`LapProblem::warm_multipliers`] of its
    /// [`LapProblem::named_multipliers`], copied as they are when both
    /// problems have the same rows and variables under the same names
    /// (e.g. one model at two smoothing widths), which gives the same
    /// vectors without building the maps.
    pub fn multipliers_from(&self, other: &LapProblem, m: &Multipliers) -> Multipliers {
        let names = |p: &LapProblem| -> (Vec<&'static str>, Vec<&'static str>) {
            (
                p.model.states().iter().map(|v| v.name).collect(),
                p.model.path_constraints().iter().map(|c| c.name).collect(),
            )
        };
        if self.rows == other.rows && self.var_keys == other.var_keys && names(self) == names(other)
        {
            m.clone()
        } else {
            self.warm_multipliers(&other.named_multipliers(m))
        }
    }

    /// Multipliers for this problem from those of another one: entries whose
    /// row or variable exists in both are carried over, the rest start at 0.
    pub fn warm_multipliers(&self, named: &NamedMultipliers) -> Multipliers {
        let rows: HashMap<RowKey, Scaled<f64>> = named.rows.iter().copied().collect();
        let bounds: HashMap<VarKey, Scaled<(f64, f64)>> = named.bounds.iter().copied().collect();
        let lambda = self
            .rows
            .iter()
            .map(|row| {
                let (key, scale) = self.row_key(row);
                rows.get(&key).map_or(0.0, |m| m.rescaled(scale))
            })
            .collect();
        let (z_lower, z_upper) = self
            .var_keys
            .iter()
            .zip(&self.var_scale)
            .map(|(key, &scale)| {
                bounds.get(key).map_or((0.0, 0.0), |m| {
                    let (lo, up) = m.value;
                    let part = |value| {
                        Scaled {
                            value,
                            scale: m.scale,
                        }
                        .rescaled(scale)
                    };
                    (part(lo), part(up))
                })
            })
            .unzip();
        Multipliers {
            lambda,
            z_lower,
            z_upper,
        }
    }

    fn evaluate_values(&self, x: &[f64], cache: &mut Cache) -> Result<(), EvalError> {
        if cache.x_values == x {
            return Ok(());
        }
        let d = self.d;
        cache.y.resize(self.n_points() * d.ny, 0.0);
        cache.y.par_chunks_mut(d.ny).enumerate().for_each(|(p, y)| {
            with_scratch(d.nz, |z| {
                self.point_z(x, p, z);
                self.model.eval(z, &self.tables.points[p].road, y);
            })
        });
        self.check_finite(&cache.y, d.ny, "outputs")?;
        cache.x_values.clear();
        cache.x_values.extend_from_slice(x);
        Ok(())
    }

    fn evaluate_jacobian(&self, x: &[f64], cache: &mut Cache) -> Result<(), EvalError> {
        if cache.x_jacobian == x {
            return Ok(());
        }
        let d = self.d;
        let np = self.n_points();
        let nnz = self.jac_dense.len();
        cache.yj.resize(np * d.ny, 0.0);
        cache.jac.resize(np * nnz.max(1), 0.0);
        let bad = cache
            .yj
            .par_chunks_mut(d.ny)
            .zip(cache.jac.par_chunks_mut(nnz.max(1)))
            .enumerate()
            .map(|(p, (y, jac))| {
                with_scratch(d.nz + d.ny * d.nz, |buf| {
                    let (z, dense) = buf.split_at_mut(d.nz);
                    self.point_z(x, p, z);
                    self.model
                        .eval_jacobian(z, &self.tables.points[p].road, y, dense);
                    (!gather_finite(dense, &self.jac_dense, jac)).then_some(p)
                })
            })
            .flatten()
            .min();
        if let Some(p) = bad {
            return Err(self.not_finite(p, "derivatives"));
        }
        cache.x_jacobian.clear();
        cache.x_jacobian.extend_from_slice(x);
        Ok(())
    }

    fn not_finite(&self, p: usize, what: &str) -> EvalError {
        EvalError(format!(
            "model {what} not finite at s = {:.2} m",
            self.tables.points[p].s
        ))
    }

    fn check_finite(&self, values: &[f64], per_point: usize, what: &str) -> Result<(), EvalError> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(self.not_finite(i / per_point, what)),
        }
    }

    /// The penalty on the midpoint controls' departure (0 unless the
    /// scheme is [`Scheme::HermiteSimpsonPenalised`]) \[s\].
    pub fn penalty_value(&self, x: &[f64]) -> f64 {
        self.penalty.iter().map(|t| t.value(x)).sum()
    }

    fn objective_from(&self, y: &[f64]) -> f64 {
        let d = self.d;
        y.chunks(d.ny)
            .zip(&self.gamma)
            .map(|(yp, g)| g * (yp[d.time] + yp[d.cost_row()]))
            .sum()
    }
}

impl Nlp for LapProblem {
    fn dims(&self) -> Dims {
        Dims {
            n: self.tables.n_vars,
            m: self.rows.len(),
            nnz_jacobian: self.jac_rows.len(),
            nnz_hessian: self.hess_rows.len(),
        }
    }

    fn bounds(
        &self,
        x_lower: &mut [f64],
        x_upper: &mut [f64],
        g_lower: &mut [f64],
        g_upper: &mut [f64],
    ) {
        x_lower.copy_from_slice(&self.x_lower);
        x_upper.copy_from_slice(&self.x_upper);
        g_lower.copy_from_slice(&self.g_lower);
        g_upper.copy_from_slice(&self.g_upper);
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }

    fn initial_multipliers(&self) -> Option<Multipliers> {
        self.warm.clone()
    }

    fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
        rows.copy_from_slice(&self.jac_rows);
        cols.copy_from_slice(&self.jac_cols);
    }

    fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
        rows.copy_from_slice(&self.hess_rows);
        cols.copy_from_slice(&self.hess_cols);
    }

    fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
        let mut cache = self.cache.lock().expect("cache lock");
        self.evaluate_values(x, &mut cache)?;
        Ok(self.objective_from(&cache.y) + self.penalty_value(x))
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let mut cache = self.cache.lock().expect("cache lock");
        self.evaluate_jacobian(x, &mut cache)?;
        self.grad_gather.apply(&cache.jac, grad);
        for term in &self.penalty {
            let g = term.slope(x);
            for (&v, a) in term.vars.iter().zip(DEPARTURE) {
                grad[v] += a * g;
            }
        }
        Ok(())
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let mut cache = self.cache.lock().expect("cache lock");
        self.evaluate_values(x, &mut cache)?;
        let y = &cache.y;
        g.par_iter_mut()
            .zip(&self.rows)
            .for_each(|(gr, row)| *gr = self.row_value(row, x, y));
        Ok(())
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let mut cache = self.cache.lock().expect("cache lock");
        self.evaluate_jacobian(x, &mut cache)?;
        self.jac_gather.apply(&cache.jac, values);
        Ok(())
    }

    fn hessian_values(
        &self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let mut guard = self.cache.lock().expect("cache lock");
        let cache = &mut *guard;
        let d = self.d;
        let np = self.n_points();
        let nnz = self.hess_dense.len();
        cache.hess.resize(np * nnz.max(1), 0.0);
        let bad = cache
            .hess
            .par_chunks_mut(nnz.max(1))
            .enumerate()
            .map(|(p, hess)| {
                with_scratch(d.nz + d.ny + d.nz * d.nz, |buf| {
                    let (z, rest) = buf.split_at_mut(d.nz);
                    let (w, dense) = rest.split_at_mut(d.ny);
                    w.fill(0.0);
                    for &(g, beta) in &self.point_defects[p] {
                        let r0 = self.defect_row0[g];
                        for vi in 0..d.nxv() {
                            let si = d.slot_state(vi);
                            w[si] += beta * lambda[r0 + vi] / self.state_scale[si];
                        }
                    }
                    if self.tables.points[p].path {
                        let r0 = self.path_row0[p];
                        for j in 0..d.nc {
                            w[d.nx + j] = lambda[r0 + j] / self.path_scale[j];
                        }
                    }
                    w[d.time] += obj_factor * self.gamma[p];
                    w[d.cost_row()] += obj_factor * self.gamma[p];
                    self.point_z(x, p, z);
                    self.model
                        .eval_hessian(z, &self.tables.points[p].road, w, dense);
                    (!gather_finite(dense, &self.hess_dense, hess)).then_some(p)
                })
            })
            .flatten()
            .min();
        if let Some(p) = bad {
            return Err(self.not_finite(p, "second derivatives"));
        }
        self.hess_gather.apply(&cache.hess, values);
        for &(idx, coef) in &self.hess_penalty {
            values[idx] += obj_factor * coef;
        }
        Ok(())
    }
}

/// Copies the structural entries `map` of a point's dense derivative block
/// into `out`; whether the whole block is finite (a non-finite entry outside
/// the structure still signals a broken model).
fn gather_finite(dense: &[f64], map: &[usize], out: &mut [f64]) -> bool {
    for (v, &e) in out.iter_mut().zip(map) {
        *v = dense[e];
    }
    dense.iter().all(|v| v.is_finite())
}

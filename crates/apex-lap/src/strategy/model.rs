//! The strategy as a vehicle model: a decorator around any
//! [`VehicleModel`] that sets the battery's boundary conditions and adds
//! energy counters with a budget at the end of the lap.
//!
//! A counter is a state `E` \[MJ\] with `E(0) = 0`, `dE/ds = g(x_k) dt/ds`
//! (`g` a power \[MW\] of one state of the car, e.g. the engine power of
//! the generator's `P_g`) and the terminal bound `E(L) <= budget`, whose
//! multiplier is the budget's price. It enters no other output, so the
//! inner model's equations are untouched; the transcription gives it an end
//! value of its own because it is not periodic.

use std::sync::Arc;

use apex_model::{Kinematics, PathConstraint, RoadPoint, Variable, VehicleModel};

/// A power \[MW\] as a function of one state, with its first and second
/// derivatives: `[g, g', g'']`.
pub type PowerFn = Arc<dyn Fn(f64) -> [f64; 3] + Send + Sync>;

/// An energy counter with a budget at the end of the lap.
#[derive(Clone)]
pub struct Counter {
    /// State name (a `trajectory.csv` column), e.g. `"E_engine_MJ"`.
    pub name: &'static str,
    /// The inner model's state whose power is counted.
    pub state: usize,
    /// The counted power \[MW\] of that state.
    pub power: PowerFn,
    /// Budget over the whole run \[MJ\].
    pub limit_mj: f64,
}

impl std::fmt::Debug for Counter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Counter")
            .field("name", &self.name)
            .field("state", &self.state)
            .field("limit_mj", &self.limit_mj)
            .finish()
    }
}

/// What the decorator does to the battery's charge state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChargeEnds {
    /// Index of the charge state in the inner model.
    pub state: usize,
    /// Charge at `s = 0` \[C\].
    pub start_c: f64,
    /// `None`: periodic (charge-sustaining); `Some((lo, hi))`: an end of
    /// its own bounded to `[lo, hi]` \[C\] (a free end inside the window,
    /// or `lo = hi` for a given end).
    pub end_c: Option<(f64, f64)>,
}

/// A vehicle model with the strategy's battery ends and energy counters.
#[derive(Debug)]
pub struct StrategyModel {
    inner: Arc<dyn VehicleModel>,
    charge: Option<ChargeEnds>,
    counters: Vec<Counter>,
    states: Vec<Variable>,
    /// Inner states, controls, outputs.
    nx: usize,
    nu: usize,
    ny: usize,
}

impl StrategyModel {
    /// `inner` with the battery's ends `charge` (none: the inner model's)
    /// and `counters` (budgets).
    pub fn new(
        inner: Arc<dyn VehicleModel>,
        charge: Option<ChargeEnds>,
        counters: Vec<Counter>,
    ) -> Self {
        let mut states = inner.states().to_vec();
        if let Some(ChargeEnds {
            state,
            end_c: Some(_),
            ..
        }) = charge
        {
            states[state].periodic = false;
        }
        for c in &counters {
            states.push(Variable {
                name: c.name,
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                scale: c.limit_mj.max(1.0),
                periodic: false,
            });
        }
        let nx = inner.states().len();
        let nu = inner.controls().len();
        let ny = nx + inner.path_constraints().len() + 1;
        Self {
            inner,
            charge,
            counters,
            states,
            nx,
            nu,
            ny,
        }
    }

    /// The counters (budgets), in the order of their states after the
    /// inner model's.
    pub fn counters(&self) -> &[Counter] {
        &self.counters
    }

    /// Index of counter `i`'s state.
    pub fn counter_state(&self, i: usize) -> usize {
        self.nx + i
    }

    fn m(&self) -> usize {
        self.counters.len()
    }

    /// The inner model's `z` from this model's (the counters removed).
    fn inner_z(&self, z: &[f64]) -> Vec<f64> {
        let mut zi = Vec::with_capacity(self.nx + self.nu);
        zi.extend_from_slice(&z[..self.nx]);
        zi.extend_from_slice(&z[self.nx + self.m()..]);
        zi
    }

    /// This model's z column of inner column `c`.
    fn col(&self, c: usize) -> usize {
        if c < self.nx { c } else { c + self.m() }
    }

    /// This model's output row of inner row `r`.
    fn row(&self, r: usize) -> usize {
        if r < self.nx { r } else { r + self.m() }
    }

    fn nz(&self) -> usize {
        self.nx + self.m() + self.nu
    }
}

impl VehicleModel for StrategyModel {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn states(&self) -> &[Variable] {
        &self.states
    }

    fn controls(&self) -> &[Variable] {
        self.inner.controls()
    }

    fn path_constraints(&self) -> &[PathConstraint] {
        self.inner.path_constraints()
    }

    fn time_index(&self) -> usize {
        self.inner.time_index()
    }

    fn initial_conditions(&self) -> Vec<(usize, f64)> {
        let mut ic = self.inner.initial_conditions();
        if let Some(ch) = self.charge {
            ic.retain(|&(i, _)| i != ch.state);
            ic.push((ch.state, ch.start_c));
        }
        ic.extend((0..self.m()).map(|i| (self.counter_state(i), 0.0)));
        ic
    }

    fn terminal_bounds(&self) -> Vec<(usize, f64, f64)> {
        let mut tb = self.inner.terminal_bounds();
        if let Some(ChargeEnds {
            state,
            end_c: Some((lo, hi)),
            ..
        }) = self.charge
        {
            tb.push((state, lo, hi));
        }
        for (i, c) in self.counters.iter().enumerate() {
            tb.push((self.counter_state(i), f64::NEG_INFINITY, c.limit_mj));
        }
        tb
    }

    fn state_bounds_at(&self, road: &RoadPoint, lower: &mut [f64], upper: &mut [f64]) {
        self.inner
            .state_bounds_at(road, &mut lower[..self.nx], &mut upper[..self.nx]);
    }

    fn eval(&self, z: &[f64], road: &RoadPoint, y: &mut [f64]) {
        let zi = self.inner_z(z);
        let mut yi = vec![0.0; self.ny];
        self.inner.eval(&zi, road, &mut yi);
        for (r, &v) in yi.iter().enumerate() {
            y[self.row(r)] = v;
        }
        let tp = yi[self.time_index()];
        for (i, c) in self.counters.iter().enumerate() {
            y[self.nx + i] = (c.power)(z[c.state])[0] * tp;
        }
    }

    fn eval_jacobian(&self, z: &[f64], road: &RoadPoint, y: &mut [f64], jac: &mut [f64]) {
        let zi = self.inner_z(z);
        let nzi = self.nx + self.nu;
        let nz = self.nz();
        let mut yi = vec![0.0; self.ny];
        let mut ji = vec![0.0; self.ny * nzi];
        self.inner.eval_jacobian(&zi, road, &mut yi, &mut ji);
        jac.fill(0.0);
        for r in 0..self.ny {
            y[self.row(r)] = yi[r];
            for c in 0..nzi {
                jac[self.row(r) * nz + self.col(c)] = ji[r * nzi + c];
            }
        }
        let t = self.time_index();
        let tp = yi[t];
        for (i, c) in self.counters.iter().enumerate() {
            let [g, dg, _] = (c.power)(z[c.state]);
            let r = self.nx + i;
            y[r] = g * tp;
            for col in 0..nzi {
                jac[r * nz + self.col(col)] = g * ji[t * nzi + col];
            }
            jac[r * nz + c.state] += dg * tp;
        }
    }

    fn eval_hessian(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        let zi = self.inner_z(z);
        let nzi = self.nx + self.nu;
        let nz = self.nz();
        let t = self.time_index();
        let mut wi: Vec<f64> = (0..self.ny).map(|r| w[self.row(r)]).collect();
        let powers: Vec<[f64; 3]> = self
            .counters
            .iter()
            .map(|c| (c.power)(z[c.state]))
            .collect();
        // d2(g t') = g H(t') + g' (e grad t' + grad t' e) + g'' t' e e.
        for (i, p) in powers.iter().enumerate() {
            wi[t] += w[self.nx + i] * p[0];
        }
        let mut hi = vec![0.0; nzi * nzi];
        self.inner.eval_hessian(&zi, road, &wi, &mut hi);
        hess.fill(0.0);
        for a in 0..nzi {
            for b in 0..nzi {
                hess[self.col(a) * nz + self.col(b)] = hi[a * nzi + b];
            }
        }
        if w[self.nx..self.nx + self.m()].iter().any(|&wc| wc != 0.0) {
            let mut yi = vec![0.0; self.ny];
            let mut ji = vec![0.0; self.ny * nzi];
            self.inner.eval_jacobian(&zi, road, &mut yi, &mut ji);
            let tp = yi[t];
            for (i, (c, p)) in self.counters.iter().zip(&powers).enumerate() {
                let wc = w[self.nx + i];
                let k = c.state;
                for col in 0..nzi {
                    let v = wc * p[1] * ji[t * nzi + col];
                    let j = self.col(col);
                    hess[k * nz + j] += v;
                    hess[j * nz + k] += v;
                }
                hess[k * nz + k] += wc * p[2] * tp;
            }
        }
    }

    fn derived_names(&self) -> Vec<&'static str> {
        self.inner.derived_names()
    }

    fn derived(&self, z: &[f64], road: &RoadPoint, out: &mut [f64]) {
        self.inner.derived(&self.inner_z(z), road, out);
    }

    fn kinematics(&self, z: &[f64], road: &RoadPoint) -> Kinematics {
        self.inner.kinematics(&self.inner_z(z), road)
    }

    fn guess(&self, k: &Kinematics, road: &RoadPoint, z: &mut [f64]) {
        let mut zi = vec![0.0; self.nx + self.nu];
        self.inner.guess(k, road, &mut zi);
        z[..self.nx].copy_from_slice(&zi[..self.nx]);
        z[self.nx..self.nx + self.m()].fill(0.0);
        z[self.nx + self.m()..].copy_from_slice(&zi[self.nx..]);
        if let Some(ch) = self.charge {
            z[ch.state] = ch.start_c;
        }
    }
}

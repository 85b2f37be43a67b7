//! Quasi-steady-state lap of the point mass on a fixed line (the classic
//! forward/backward "apex speed" method), for the first lap time and the
//! first initial guess of the homotopy.
//!
//! On a line of curvature `kappa(s)` (e.g. the centreline, `n = 0`,
//! `alpha = 0`) the point mass of spec section 8 has `a_y = u^2 kappa` and
//! `m u du/ds = F_x - c_D u^2`, with `F_x` limited by the friction ellipse
//! (`|F_x| <= mu m g sqrt(1 - (u^2 kappa / (mu g))^2)`) and, when driving,
//! by the power (`F_x <= P_w,max / u`). In `w = u^2`:
//!
//! 1. speed limit at every node: the largest speed that can be *held* on
//!    the curve, drag included ([`PointMass::cornering_speed_limit`]), and
//!    the power-limited top speed ([`PointMass::top_speed`]);
//! 2. forward pass: full acceleration `dw/ds = 2 (F_x,max - c_D w) / m`,
//!    clipped to the limit;
//! 3. backward pass: full braking `-dw/ds = 2 (F_brake + c_D w) / m`,
//!    clipped to the forward profile;
//! 4. both passes are periodic: each starts at the node with the smallest
//!    limit and goes round again from the value it arrives with until that
//!    value settles.
//!
//! Each step is Heun's method (second order) on `w`. Times are the
//! trapezoid of `t' = 1/u`, as in the trapezoidal transcription.

use crate::error::ModelError;
use crate::point_mass::PointMass;
use crate::vehicle::Kinematics;

/// The result of [`qss_lap`], one entry per node of the uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct QssLap {
    /// Grid step `ds` \[m\].
    pub ds: f64,
    /// Curvature of the line [1/m].
    pub kappa: Vec<f64>,
    /// Speed `u` [m/s].
    pub speed: Vec<f64>,
    /// Time at the node \[s\], `t[0] = 0`.
    pub time: Vec<f64>,
    /// Longitudinal acceleration `u du/ds` [m/s^2] (central difference of
    /// `u^2`, clipped to the node's friction ellipse and power limit).
    pub ax: Vec<f64>,
    /// Lateral acceleration `u^2 kappa` [m/s^2].
    pub ay: Vec<f64>,
    /// Lap time \[s\] (the trapezoid of `1/u` over the closed lap).
    pub lap_time: f64,
}

impl QssLap {
    /// The kinematic summary per node (on the line: `n = 0`, `alpha = 0`,
    /// `v = 0`, yaw rate `u kappa`), for [`crate::VehicleModel::guess`].
    pub fn kinematics(&self) -> Vec<Kinematics> {
        (0..self.speed.len())
            .map(|i| Kinematics {
                t: self.time[i],
                u: self.speed[i],
                v: 0.0,
                yaw_rate: self.speed[i] * self.kappa[i],
                n: 0.0,
                alpha: 0.0,
                ax: self.ax[i],
                ay: self.ay[i],
            })
            .collect()
    }
}

/// Grip left for longitudinal force [N] at `w = u^2` on curvature `kappa`.
fn grip(pm: &PointMass, w: f64, kappa: f64) -> f64 {
    let g_lim = pm.friction * pm.gravity_mps2;
    let r = w * kappa / g_lim;
    pm.mass_kg * g_lim * (1.0 - r * r).max(0.0).sqrt()
}

/// `dw/ds` under full acceleration.
fn accelerate(pm: &PointMass, w: f64, kappa: f64) -> f64 {
    let w = w.max(1e-12);
    let f = grip(pm, w, kappa).min(pm.max_power_w / w.sqrt());
    2.0 * (f - pm.drag_factor_kgpm * w) / pm.mass_kg
}

/// `-dw/ds` under full braking.
fn brake(pm: &PointMass, w: f64, kappa: f64) -> f64 {
    2.0 * (grip(pm, w, kappa) + pm.drag_factor_kgpm * w) / pm.mass_kg
}

/// One periodic pass: `step(w, from, to)` advances `w` from node `from` to
/// its neighbour `to`; the result is clipped to `limit`.
fn periodic_pass(
    limit: &[f64],
    start: usize,
    forward: bool,
    step: impl Fn(f64, usize, usize) -> f64,
) -> Result<Vec<f64>, ModelError> {
    let n = limit.len();
    let next = |i: usize| {
        if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }
    };
    let mut w0 = limit[start];
    let mut w = vec![0.0; n];
    for _ in 0..100 {
        w[start] = w0;
        let mut i = start;
        for _ in 0..n - 1 {
            let j = next(i);
            w[j] = step(w[i], i, j).min(limit[j]);
            i = j;
        }
        let back = step(w[i], i, start).min(limit[start]);
        if back >= w0 * (1.0 - 1e-12) {
            return Ok(w);
        }
        w0 = back;
    }
    Err(ModelError::Qss(
        "the periodic speed profile did not settle in 100 laps".into(),
    ))
}

/// Quasi-steady-state lap of `pm` on a closed line with curvature `kappa`
/// [1/m] given at the nodes `s_i = i ds` of a uniform periodic grid (the
/// node after the last is the first), grid step `ds` \[m\].
pub fn qss_lap(pm: &PointMass, kappa: &[f64], ds: f64) -> Result<QssLap, ModelError> {
    let n = kappa.len();
    if n < 3 {
        return Err(ModelError::Qss(format!("need at least 3 nodes, got {n}")));
    }
    if !(ds.is_finite() && ds > 0.0) {
        return Err(ModelError::Qss(format!(
            "grid step ds = {ds} must be positive"
        )));
    }
    if let Some(i) = kappa.iter().position(|k| !k.is_finite()) {
        return Err(ModelError::Qss(format!(
            "curvature at node {i} is {}",
            kappa[i]
        )));
    }
    let v_top = pm.top_speed();
    let limit: Vec<f64> = kappa
        .iter()
        .map(|&k| pm.cornering_speed_limit(k).min(v_top).powi(2))
        .collect();
    let start = (0..n)
        .min_by(|&i, &j| limit[i].total_cmp(&limit[j]))
        .unwrap_or(0);

    // Heun steps in w = u^2
    let heun = |w: f64, f: &dyn Fn(f64, f64) -> f64, ki: f64, kj: f64| {
        let f0 = f(w, ki);
        let w1 = (w + ds * f0).max(0.0);
        (w + 0.5 * ds * (f0 + f(w1, kj))).max(0.0)
    };
    // forward in s: dw/ds; backward: dw/d(-s) = braking rate
    let acc = |w: f64, k: f64| accelerate(pm, w, k);
    let brk = |w: f64, k: f64| brake(pm, w, k);
    let fwd = periodic_pass(&limit, start, true, |w, i, j| {
        heun(w, &acc, kappa[i], kappa[j])
    })?;
    let w = periodic_pass(&fwd, start, false, |w, i, j| {
        heun(w, &brk, kappa[i], kappa[j])
    })?;

    let speed: Vec<f64> = w.iter().map(|w| w.sqrt()).collect();
    let mut time = vec![0.0; n];
    for i in 1..n {
        time[i] = time[i - 1] + 0.5 * ds * (1.0 / speed[i - 1] + 1.0 / speed[i]);
    }
    let lap_time = time[n - 1] + 0.5 * ds * (1.0 / speed[n - 1] + 1.0 / speed[0]);
    // a_x from the central difference of u^2, clipped to what the ellipse
    // and the power allow at the node (the difference straddles the
    // switches between braking and accelerating)
    let ax = (0..n)
        .map(|i| {
            let central = (w[(i + 1) % n] - w[(i + n - 1) % n]) / (4.0 * ds);
            let grip = grip(pm, w[i], kappa[i]);
            let drag = pm.drag_factor_kgpm * w[i];
            let drive = grip.min(pm.max_power_w / speed[i]);
            central.clamp((-grip - drag) / pm.mass_kg, (drive - drag) / pm.mass_kg)
        })
        .collect();
    let ay = (0..n).map(|i| w[i] * kappa[i]).collect();
    Ok(QssLap {
        ds,
        kappa: kappa.to_vec(),
        speed,
        time,
        ax,
        ay,
        lap_time,
    })
}

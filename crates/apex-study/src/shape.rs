//! The shape of an optimal lap, in the terms the paper uses to describe its
//! result (Lot and Evangelou, Sec. V): how the battery is used (close to
//! on/off between its current limits), where the state of charge ends, and
//! what limits the car when braking (adherence) and when accelerating
//! (power).
//!
//! Every figure is a share of lap *time* (each node weighted by the time to
//! the next node), so that slow corners and fast straights count as long as
//! the car spends in them. The thresholds are fixed, documented constants:
//! they classify the solution, they are not tuning knobs of the solve.

use apex_model::{BatteryModel, Car, GeneratorModel};
use apex_ocp::Trajectory;
use serde::{Deserialize, Serialize};

/// A current within this fraction of a limit counts as "at the limit".
pub const LIMIT_BAND: f64 = 0.05;
/// Longitudinal acceleration below which the car is braking [m/s^2].
pub const BRAKING_MPS2: f64 = -2.0;
/// Longitudinal acceleration above which the car is accelerating [m/s^2].
pub const ACCELERATING_MPS2: f64 = 0.5;
/// Adherence use (force over the friction ellipse's limit) counted as
/// saturated.
pub const ADHERENCE_SATURATED: f64 = 0.95;
/// Generator power counted as full power, as a fraction of `eta_g P_e,max`.
pub const FULL_POWER: f64 = 0.98;

/// How one lap uses the car (single-track models only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LapShape {
    /// Share of lap time with the battery at its discharge limit
    /// (`i_b >= (1 - LIMIT_BAND) i_b,dis`); `None` with the battery off.
    pub battery_discharge_limit: Option<f64>,
    /// Share of lap time at the charge limit (`i_b <= -(1 - LIMIT_BAND)
    /// i_b,chg`).
    pub battery_charge_limit: Option<f64>,
    /// Share of lap time strictly between the limits and not idle
    /// (`|i_b| > LIMIT_BAND i_b,chg`): the part that is not on/off.
    pub battery_in_between: Option<f64>,
    /// State of charge at `s = 0` [-].
    pub soc_start: f64,
    /// State of charge at the last node before `s = L` [-] (the periodic
    /// constraint closes the lap at `soc_start`).
    pub soc_end: f64,
    /// Lowest and highest state of charge over the lap [-].
    pub soc_range: (f64, f64),
    /// Share of braking time (`a_x < BRAKING_MPS2`) with an axle's
    /// adherence use at or above `ADHERENCE_SATURATED`.
    pub braking_adherence_limited: f64,
    /// Share of accelerating time (`a_x > ACCELERATING_MPS2`) with the
    /// engine at full power (`P_g >= FULL_POWER eta_g P_e,max`).
    pub accelerating_power_limited: f64,
    /// Share of accelerating time with an axle's adherence saturated
    /// (traction-limited corner exits).
    pub accelerating_adherence_limited: f64,
}

impl LapShape {
    /// The shape of `traj` for `car`; `None` if the trajectory lacks the
    /// single-track columns (point mass) or is empty.
    pub fn of(traj: &Trajectory, car: &Car, battery_on: bool) -> Option<Self> {
        let col = |name: &str| traj.column(name);
        let (t, ax, p_g, soc) = (col("t_s")?, col("ax_mps2")?, col("P_g_W")?, col("soc")?);
        let (adh_f, adh_r, i_b) = (
            col("adherence_front")?,
            col("adherence_rear")?,
            col("i_b_A")?,
        );
        let n = t.len();
        if n < 2 {
            return None;
        }
        // Time from each node to the next; the lap wraps to `t = T`.
        let dt: Vec<f64> = (0..n)
            .map(|k| {
                let next = if k + 1 < n { t[k + 1] } else { traj.lap_time };
                next - t[k]
            })
            .collect();
        let share = |set: &dyn Fn(usize) -> bool, of: &dyn Fn(usize) -> bool| {
            let (mut hit, mut all) = (0.0, 0.0);
            for k in (0..n).filter(|&k| of(k)) {
                all += dt[k];
                if set(k) {
                    hit += dt[k];
                }
            }
            if all > 0.0 { hit / all } else { 0.0 }
        };
        let lap = |_: usize| true;
        let saturated = |k: usize| adh_f[k].max(adh_r[k]) >= ADHERENCE_SATURATED;
        let braking = |k: usize| ax[k] < BRAKING_MPS2;
        let accelerating = |k: usize| ax[k] > ACCELERATING_MPS2;
        let full_power = car.generator.build().max_output_w(car.engine.max_power_w) * FULL_POWER;

        let battery = car.battery.build();
        let limits = (battery_on && battery.is_enabled()).then(|| {
            let (chg, dis) = battery.current_limits_a();
            (dis, chg)
        });
        let (dis, chg, between) = match limits {
            Some((i_dis, i_chg)) => {
                let at_dis = |k: usize| i_b[k] >= (1.0 - LIMIT_BAND) * i_dis;
                let at_chg = |k: usize| i_b[k] <= -(1.0 - LIMIT_BAND) * i_chg;
                let idle = |k: usize| i_b[k].abs() <= LIMIT_BAND * i_chg;
                (
                    Some(share(&at_dis, &lap)),
                    Some(share(&at_chg, &lap)),
                    Some(share(&|k| !(at_dis(k) || at_chg(k) || idle(k)), &lap)),
                )
            }
            None => (None, None, None),
        };
        let (lo, hi) = soc
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &q| {
                (lo.min(q), hi.max(q))
            });
        Some(Self {
            battery_discharge_limit: dis,
            battery_charge_limit: chg,
            battery_in_between: between,
            soc_start: soc[0],
            soc_end: soc[n - 1],
            soc_range: (lo, hi),
            braking_adherence_limited: share(&saturated, &braking),
            accelerating_power_limited: share(&|k| p_g[k] >= full_power, &accelerating),
            accelerating_adherence_limited: share(&saturated, &accelerating),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four nodes of 1 s each: full braking at the adherence limit while
    /// recharging at the limit, then two accelerating nodes at full power
    /// (one discharging at the limit, one between the limits).
    fn lap() -> Trajectory {
        let car = Car::default();
        let full = car.generator.build().max_output_w(car.engine.max_power_w);
        let cols: [(&str, [f64; 4]); 8] = [
            ("t_s", [0.0, 1.0, 2.0, 3.0]),
            ("ax_mps2", [-8.0, -1.0, 3.0, 2.0]),
            ("P_g_W", [0.0, 0.0, full, 0.5 * full]),
            ("soc", [0.5, 0.51, 0.5, 0.49]),
            ("adherence_front", [0.99, 0.2, 0.5, 0.97]),
            ("adherence_rear", [0.9, 0.1, 0.6, 0.3]),
            ("i_b_A", [-50.0, 0.0, 100.0, 40.0]),
            ("u_mps", [30.0; 4]),
        ];
        Trajectory {
            length: 100.0,
            lap_time: 4.0,
            objective: 4.0,
            names: cols.iter().map(|(n, _)| n.to_string()).collect(),
            columns: cols.iter().map(|(_, v)| v.to_vec()).collect(),
            controls: Vec::new(),
            control_samples: Vec::new(),
            midpoints: Vec::new(),
        }
    }

    #[test]
    fn shares_are_time_weighted_and_use_the_cars_limits() {
        let s = LapShape::of(&lap(), &Car::default(), true).expect("single track");
        assert_eq!(s.battery_discharge_limit, Some(0.25));
        assert_eq!(s.battery_charge_limit, Some(0.25));
        assert_eq!(s.battery_in_between, Some(0.25));
        assert_eq!((s.soc_start, s.soc_end), (0.5, 0.49));
        assert_eq!(s.soc_range, (0.49, 0.51));
        assert_eq!(s.braking_adherence_limited, 1.0);
        assert_eq!(s.accelerating_power_limited, 0.5);
        assert_eq!(s.accelerating_adherence_limited, 0.5);
    }

    #[test]
    fn battery_off_and_point_mass() {
        let s = LapShape::of(&lap(), &Car::default(), false).expect("single track");
        assert_eq!(s.battery_discharge_limit, None);
        let mut pm = lap();
        pm.names[6] = "F_x_N".into();
        assert!(LapShape::of(&pm, &Car::default(), true).is_none());
    }
}

//! The shipped map: apex's d-q PMS motor at its defaults, tabulated as a
//! dyno would measure it (`cargo run --release -p apex-plugin-example
//! --example generate-map` rewrites `maps/dq_default.csv`; a test checks
//! the committed file is what this writes).

use apex_model::components::DqPms;

/// The speeds of the shipped map's rows [rad/s]: 20 to 50 every 5 (where
/// the losses change fastest with speed), then every 10 to 400, then every 5
/// to 480 every 2.5 (where the voltage limit bends the envelope, down to
/// the no-load speed limit, 481.1 rad/s).
pub fn default_speeds() -> Vec<f64> {
    let mut w: Vec<f64> = (4..10).map(|k| 5.0 * f64::from(k)).collect();
    w.extend((5..40).map(|k| 10.0 * f64::from(k)));
    w.extend((160..=192).map(|k| 2.5 * f64::from(k)));
    w
}

/// The torques of the shipped map's columns [N m]: +-5, +-12.5, +-25, then
/// every 25 to +-450 (the current limit's torque).
pub fn default_torques() -> Vec<f64> {
    let mut pos = vec![5.0, 12.5];
    pos.extend((1..=18).map(|k| 25.0 * f64::from(k)));
    let mut t: Vec<f64> = pos.iter().rev().map(|v| -v).collect();
    t.extend(pos);
    t
}

/// Inverter power \[W\] at shaft torque `t_m` [N m] and speed `omega`
/// (inverting the d-q motor's `T_m = T_em - T_d`, `P_i = omega T_em + c T_em^2`).
pub fn inverter_power(m: &DqPms, omega: f64, t_m: f64) -> f64 {
    let t_em = t_m + m.dissipation_torque(omega);
    omega * t_em + m.copper_loss_constant() * t_em * t_em
}

/// The efficiency of the d-q motor at `(omega, T_m)`: `P_m / P_i` motoring,
/// `P_i / P_m` generating, with `P_m` from [`DqPms::operating_point`].
pub fn efficiency(m: &DqPms, omega: f64, t_m: f64) -> f64 {
    let p_i = inverter_power(m, omega, t_m);
    let (p_m, _) = m.operating_point(p_i, omega);
    if t_m > 0.0 { p_m / p_i } else { p_i / p_m }
}

/// The torque envelope of the d-q motor at `omega`: the shaft torques at
/// the largest and the smallest inverter power inside its current and
/// voltage limits (bisection on `P_i`).
pub fn envelope(m: &DqPms, omega: f64) -> (f64, f64) {
    let feasible = |p_i: f64| {
        let (_, dq) = m.operating_point(p_i, omega);
        dq.current_ratio.abs() <= 1.0 && dq.voltage_ratio <= 1.0
    };
    let t_peak = 1.5 * f64::from(m.pole_pairs) * m.rotor_flux_wb * m.max_current_a;
    let c = m.copper_loss_constant();
    let bound = |sign: f64| {
        // [inside, outside]: P_i = 0 is inside below the no-load speed.
        let t_out = sign * 1.05 * t_peak;
        let (mut inside, mut outside) = (0.0, omega * t_out + c * t_out * t_out);
        for _ in 0..200 {
            let mid = 0.5 * (inside + outside);
            if feasible(mid) {
                inside = mid
            } else {
                outside = mid
            }
        }
        m.operating_point(inside, omega).0 / omega
    };
    (bound(1.0), bound(-1.0))
}

/// The CSV map of `m` over `speeds` x `torques` (format: [`crate::map`]).
pub fn map_csv(m: &DqPms, speeds: &[f64], torques: &[f64]) -> String {
    let mut out = String::from(
        "# Efficiency map of apex's d-q PMS motor at its defaults (DqPms::default()),\n\
         # written by apex-plugin-example's generator (src/generate.rs). Efficiency is\n\
         # P_m / P_i motoring and P_i / P_m generating; the envelope is the torque at\n\
         # the d-q motor's current and voltage limits. Cells beyond the envelope use\n\
         # the same formulas (outside the motor's limits).\n",
    );
    out.push_str(&crate::map::HEADER.join(","));
    for t in torques {
        out.push_str(&format!(",{t}"));
    }
    out.push('\n');
    for &w in speeds {
        let (tmax, tmin) = envelope(m, w);
        out.push_str(&format!("{w},{tmax:.6},{tmin:.6}"));
        for &t in torques {
            out.push_str(&format!(",{:.8}", efficiency(m, w, t)));
        }
        out.push('\n');
    }
    out
}

/// The shipped map's text.
pub fn default_map_csv() -> String {
    map_csv(&DqPms::default(), &default_speeds(), &default_torques())
}

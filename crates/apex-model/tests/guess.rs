//! Kinematic summaries and initial guesses (homotopy warm starts).

mod common;

use apex_model::{Car, RoadPoint, VehicleModel, qss_lap};
use common::*;

fn model(name: &str) -> Box<dyn VehicleModel> {
    apex_model::registry::build(name, &Car::default()).unwrap()
}

fn index(m: &dyn VehicleModel, name: &str) -> usize {
    m.states()
        .iter()
        .chain(m.controls())
        .position(|v| v.name == name)
        .unwrap()
}

const TURN: RoadPoint = RoadPoint {
    kappa: 0.01,
    w_left: 5.0,
    w_right: 5.0,
};

/// The steady turn of `right_hand_sides.rs` (solved with
/// check_trajectory.py): u = 30 m/s, kappa = 0.01, d-q motor.
fn steady_turn(m: &dyn VehicleModel) -> Vec<f64> {
    let (nz, _) = sizes(m);
    let mut z = vec![0.0; nz];
    for (n, v) in [
        ("u_mps", 30.0),
        ("v_mps", -1.0374232475638105),
        ("omega_radps", 0.30017932090578553),
        ("delta_rad", 0.024447185412085088),
        ("P_g_W", 30116.50088447616),
        ("alpha_rad", 0.03456700055789912),
        ("Q_b_C", 18000.0),
    ] {
        if let Some(i) = m
            .states()
            .iter()
            .chain(m.controls())
            .position(|x| x.name == n)
        {
            z[i] = v;
        }
    }
    z
}

/// Largest |x'| of the chassis states at `z`.
fn chassis_residual(m: &dyn VehicleModel, z: &[f64], road: &RoadPoint) -> [f64; 5] {
    let y = eval(m, z, road);
    ["u_mps", "v_mps", "omega_radps", "n_m", "alpha_rad"].map(|n| y[index(m, n)].abs())
}

#[test]
fn guess_from_a_steady_turn_reproduces_it() {
    for name in ["st-dq-battery", "st-dq-nobattery"] {
        let m = model(name);
        let z0 = steady_turn(m.as_ref());
        let k = m.kinematics(&z0, &TURN);
        let mut z = vec![f64::NAN; z0.len()];
        m.guess(&k, &TURN, &mut z);
        for (i, v) in m.states().iter().chain(m.controls()).enumerate() {
            let err = (z[i] - z0[i]).abs() / v.scale;
            assert!(
                err < 1e-6,
                "{name}: {} = {} vs {} (scaled err {err:e})",
                v.name,
                z[i],
                z0[i]
            );
        }
        let r = chassis_residual(m.as_ref(), &z, &TURN);
        assert!(r.iter().all(|r| *r < 1e-8), "{name}: residual {r:?}");
    }
}

/// A point-mass steady turn (velocity along the line) becomes a
/// single-track steady turn: the sideslip goes into alpha.
#[test]
fn guess_from_the_point_mass() {
    let pm = model("pm");
    let (nz, _) = sizes(pm.as_ref());
    let mut z = vec![0.0; nz];
    z[index(pm.as_ref(), "u_mps")] = 30.0;
    z[index(pm.as_ref(), "a_y_mps2")] = 9.0;
    z[index(pm.as_ref(), "F_x_N")] = 0.378 * 900.0;
    let k = pm.kinematics(&z, &TURN);
    assert!((k.yaw_rate - 0.3).abs() < 1e-15 && k.v == 0.0);
    for name in ["st-dq-battery", "st-ce-nobattery"] {
        let st = model(name);
        let (nz, _) = sizes(st.as_ref());
        let mut zs = vec![0.0; nz];
        st.guess(&k, &TURN, &mut zs);
        let r = chassis_residual(st.as_ref(), &zs, &TURN);
        assert!(r.iter().all(|r| *r < 1e-8), "{name}: residual {r:?}");
        // same speed along the line, same time
        let ks = st.kinematics(&zs, &TURN);
        assert!((ks.u.hypot(ks.v) - 30.0).abs() < 1e-9);
        assert!((ks.ay - 9.0 * (ks.u / 30.0)).abs() < 1e-6, "{ks:?}");
        // bounds respected
        for (i, v) in st.states().iter().chain(st.controls()).enumerate() {
            assert!(
                zs[i] >= v.lower && zs[i] <= v.upper,
                "{name}: {} = {}",
                v.name,
                zs[i]
            );
        }
    }
}

/// Braking and accelerating summaries split the wheel power into brake and
/// generator power.
#[test]
fn guess_splits_the_wheel_power() {
    let st = model("st-dq-battery");
    let (nz, _) = sizes(st.as_ref());
    let straight = RoadPoint { kappa: 0.0, ..TURN };
    for (ax, expect_brake) in [(-8.0, true), (1.0, false)] {
        let k = apex_model::Kinematics {
            u: 40.0,
            ax,
            ..Default::default()
        };
        let mut z = vec![0.0; nz];
        st.guess(&k, &straight, &mut z);
        let (pg, ph) = (
            z[index(st.as_ref(), "P_g_W")],
            z[index(st.as_ref(), "P_h_W")],
        );
        if expect_brake {
            assert!(pg == 0.0 && ph < -3e5, "{pg} {ph}");
        } else {
            assert!(pg > 0.0 && ph == 0.0, "{pg} {ph}");
        }
        // the acceleration is reproduced
        let kk = st.kinematics(&z, &straight);
        assert!((kk.ax - ax).abs() < 1e-6, "{ax}: {}", kk.ax);
    }
    // more than the engine can give: P_g at its bound
    let k = apex_model::Kinematics {
        u: 40.0,
        ax: 6.0,
        ..Default::default()
    };
    let mut z = vec![0.0; nz];
    st.guess(&k, &straight, &mut z);
    assert_eq!(z[index(st.as_ref(), "P_g_W")], 0.96 * 125e3);
}

/// The QSS lap as a point-mass guess satisfies the ellipse and the line.
#[test]
fn qss_lap_as_a_point_mass_guess() {
    let car = Car::default();
    let pm_model = apex_model::PointMass::new(&car).unwrap();
    let r = 80.0;
    let n = 1000;
    let ds = (400.0 + 2.0 * std::f64::consts::PI * r) / n as f64;
    let kappa: Vec<f64> = (0..n)
        .map(|i| {
            let s = (i as f64 * ds) % (200.0 + std::f64::consts::PI * r);
            if s < 200.0 { 0.0 } else { 1.0 / r }
        })
        .collect();
    let lap = qss_lap(&pm_model, &kappa, ds).unwrap();
    let pm: &dyn VehicleModel = &pm_model;
    let (mut ellipse, mut power) = (0.0f64, 0.0f64);
    for (i, k) in lap.kinematics().iter().enumerate() {
        let road = RoadPoint {
            kappa: kappa[i],
            w_left: 5.0,
            w_right: 5.0,
        };
        let mut z = vec![0.0; 6];
        pm.guess(k, &road, &mut z);
        let y = eval(pm, &z, &road);
        ellipse = ellipse.max(y[4]);
        power = power.max(y[5]);
        assert!(y[2].abs() < 1e-15 && y[3].abs() < 1e-12, "node {i}");
    }
    assert!(
        ellipse <= 1.0 + 1e-12 && power <= 1.0 + 1e-12,
        "{ellipse} {power}"
    );
}

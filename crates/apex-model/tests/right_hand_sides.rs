//! Point-mass and single-track right-hand sides at states whose answer is
//! known independently: by hand, or from the independent implementation of
//! the spec in `shared/tools/check_trajectory.py` (numbers pasted below;
//! the Python shares no code with this crate).

mod common;

use apex_model::{Car, RoadPoint, VehicleModel};
use common::*;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn model(name: &str) -> Box<dyn VehicleModel> {
    apex_model::registry::build(name, &Car::default()).unwrap()
}

fn index(m: &dyn VehicleModel, name: &str) -> usize {
    m.states()
        .iter()
        .chain(m.controls())
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn point(m: &dyn VehicleModel, values: &[(&str, f64)]) -> Vec<f64> {
    let (nz, _) = sizes(m);
    let mut z = vec![0.0; nz];
    for (n, v) in values {
        z[index(m, n)] = *v;
    }
    z
}

const STRAIGHT: RoadPoint = RoadPoint {
    kappa: 0.0,
    w_left: 5.0,
    w_right: 5.0,
};

/// Point mass on a straight, u = 30 m/s, F_x = 2000 N:
/// du/ds = (F_x - c_D u^2) / (m u) = (2000 - 0.378 * 900) / (1050 * 30) = 0.0526920635,
/// t' = 1/30, ellipse (2000 / (1.05 * 1050 * 9.81))^2 = 0.0341951710,
/// power 2000 * 30 / P_w,max with P_w,max = 0.96^3 0.95 0.85 125 kW = 89303.04 W: 0.671869625.
#[test]
fn point_mass_straight() {
    let m = model("pm");
    let z = point(m.as_ref(), &[("u_mps", 30.0), ("F_x_N", 2000.0)]);
    let y = eval(m.as_ref(), &z, &STRAIGHT);
    assert!(close(y[0], 1.0 / 30.0, 1e-15));
    assert!(close(y[1], 0.05269206349206349, 1e-14));
    assert_eq!((y[2], y[3]), (0.0, 0.0));
    assert!(close(y[4], 0.03419517103423275, 1e-13));
    assert!(close(y[5], 0.6718696250429999, 1e-13));
    assert_eq!(y[6], 0.0);
}

/// Point mass off the line in a turn (check_trajectory.py): u = 25, n = 1.5,
/// alpha = 0.05, F_x = -3000 N, a_y = 8, kappa = 0.012.
#[test]
fn point_mass_turn() {
    let m = model("pm");
    let z = point(
        m.as_ref(),
        &[
            ("u_mps", 25.0),
            ("n_m", 1.5),
            ("alpha_rad", 0.05),
            ("F_x_N", -3000.0),
            ("a_y_mps2", 8.0),
        ],
    );
    let road = RoadPoint {
        kappa: 0.012,
        ..STRAIGHT
    };
    let y = eval(m.as_ref(), &z, &road);
    // t' = (1 - 1.5 * 0.012) / (25 cos 0.05)
    assert!(close(y[0], 0.039329151197884354, 1e-14));
    assert!(close(y[1], -0.12121806244205072, 1e-13));
    assert!(close(y[2], 0.04914095762477909, 1e-13));
    assert!(close(y[3], 0.000585328383322993, 1e-11));
    assert!(close(y[4], 0.6801419518708897, 1e-13));
    assert!(close(y[5], -0.8398370313037498, 1e-13));
}

/// Point mass in a steady turn on the line: a_y = u^2 kappa gives
/// alpha' = a_y t' / u - kappa = 0, and F_x = c_D u^2 gives u' = 0.
#[test]
fn point_mass_steady_turn() {
    let m = model("pm");
    let z = point(
        m.as_ref(),
        &[("u_mps", 30.0), ("F_x_N", 0.378 * 900.0), ("a_y_mps2", 9.0)],
    );
    let road = RoadPoint {
        kappa: 0.01,
        ..STRAIGHT
    };
    let y = eval(m.as_ref(), &z, &road);
    assert!(y[1].abs() < 1e-15 && y[2].abs() < 1e-15 && y[3].abs() < 1e-15);
}

/// Single track on a straight at constant generator power, battery idle:
/// u = 40 m/s, P_g = 60 kW, everything lateral zero, so v' = Omega' = 0
/// and u' = (P_w/u - c_D u^2) / (m u).
///
/// By hand (d-q motor): P_dc = 0.96 * 60 kW = 57.6 kW, P_i ~ 0.96 P_dc =
/// 55.296 kW; omega = 9 * 40 = 360 rad/s,
/// T_em = 2 P_i / (omega + sqrt(omega^2 + 4 c P_i)) = 110592 / (360 + 365.645) = 152.41 N m;
/// T_d = 0.4 + 0.36 + 0.2592 = 1.0192 N m, P_m = 360 * 151.39 = 54.50 kW;
/// P_w ~ 0.85 P_m = 46.33 kW; (46326/40 - 604.8) / (1050 * 40) = 0.013174.
/// Exact (check_trajectory.py): 0.013174141559792449; constant efficiency
/// (P_w ~ 0.96^3 0.95 0.85 * 60 kW): 0.012178618181211085.
#[test]
fn single_track_straight_constant_power() {
    for (name, expected) in [
        ("st-dq-battery", 0.013174141559792449),
        ("st-ce-battery", 0.012178618181211085),
        ("st-dq-nobattery", 0.013174141559792449),
        ("st-ce-nobattery", 0.012178618181211085),
    ] {
        let m = model(name);
        let mut values = vec![("u_mps", 40.0), ("P_g_W", 60e3)];
        if name.ends_with("-battery") {
            values.push(("Q_b_C", 18000.0));
        }
        let z = point(m.as_ref(), &values);
        let y = eval(m.as_ref(), &z, &STRAIGHT);
        let row = |n| index(m.as_ref(), n);
        assert!(close(y[row("t_s")], 0.025, 1e-15), "{name}");
        assert!(
            close(y[row("u_mps")], expected, 1e-11),
            "{name}: {}",
            y[row("u_mps")]
        );
        for n in [
            "v_mps",
            "omega_radps",
            "n_m",
            "alpha_rad",
            "P_g_W",
            "P_h_W",
            "delta_rad",
        ] {
            assert!(y[row(n)].abs() < 1e-15, "{name}: {n} = {}", y[row(n)]);
        }
        if name.ends_with("-battery") {
            // i_b = 0 at P_b = 0: no charge change, current constraint 0
            assert_eq!(y[row("Q_b_C")], 0.0);
        }
    }
}

/// Single track in a steady turn: u = 30 m/s on kappa = 0.01 (a_y = 9 m/s^2)
/// at n = 0, P_b = P_h = 0. The steady state (v, Omega, delta, P_g, alpha)
/// was solved by Newton on check_trajectory.py's equations (residual 1e-16);
/// at it this crate's dynamics must vanish too.
#[test]
fn single_track_steady_turn() {
    for (name, pg) in [
        ("st-dq-battery", 30116.50088447616),
        ("st-ce-battery", 31229.338821115736),
        ("st-dq-nobattery", 30116.50088447616),
    ] {
        let m = model(name);
        let mut values = vec![
            ("u_mps", 30.0),
            ("v_mps", -1.0374232475638105),
            ("omega_radps", 0.30017932090578553),
            ("delta_rad", 0.024447185412085088),
            ("P_g_W", pg),
            ("alpha_rad", 0.03456700055789912),
        ];
        if name.ends_with("-battery") {
            values.push(("Q_b_C", 18000.0));
        }
        let z = point(m.as_ref(), &values);
        let road = RoadPoint {
            kappa: 0.01,
            ..STRAIGHT
        };
        let y = eval(m.as_ref(), &z, &road);
        let row = |n| index(m.as_ref(), n);
        for n in ["u_mps", "v_mps", "omega_radps", "n_m", "alpha_rad"] {
            assert!(y[row(n)].abs() < 1e-12, "{name}: {n}' = {:e}", y[row(n)]);
        }
        // the lateral acceleration is Omega u and the vehicle-frame a_x = -Omega v
        let k = m.kinematics(&z, &road);
        assert!(close(k.ay, 0.30017932090578553 * 30.0, 1e-10));
        assert!(close(k.ax, 0.30017932090578553 * 1.0374232475638105, 1e-9));
    }
}

/// Path constraints and derived signals at a hand-checkable point:
/// straight, constant power, so the rear axle carries the drive force.
#[test]
fn single_track_constraints_and_derived() {
    let m = model("st-dq-battery");
    let z = point(
        m.as_ref(),
        &[
            ("Q_b_C", 18000.0),
            ("u_mps", 30.0),
            ("P_g_W", 20e3),
            ("P_b_W", 10e3),
        ],
    );
    let y = eval(m.as_ref(), &z, &STRAIGHT);
    let names = m.derived_names();
    let mut d = vec![0.0; names.len()];
    m.derived(&z, &STRAIGHT, &mut d);
    let get = |n: &str| d[names.iter().position(|x| *x == n).unwrap()];
    // battery: P_bl = flow(10 kW, 1/0.96) ~ 10.4167 kW at Q = 18000 C
    // -> i_b = 2 P_bl / (E + sqrt(E^2 - 0.8 P_bl)), E = 198.06738 V: 55.73 A
    let i_b = get("i_b_A");
    assert!((i_b - 55.7).abs() < 0.1, "{i_b}");
    let nx = m.states().len();
    assert!(close(y[nx + 2], i_b / 100.0, 1e-14));
    // Q' = -i_b t'
    assert!(close(y[index(m.as_ref(), "Q_b_C")], -i_b / 30.0, 1e-14));
    // loads: N_r = (a m g + h (S_f + S_r)) / (a + b), sum = m g
    let (nf, nr) = (get("N_f_N"), get("N_r_N"));
    assert!(close(nf + nr, 1050.0 * 9.81, 1e-14));
    let s = get("S_f_N") + get("S_r_N");
    assert!(close(s, get("P_w_W") / 30.0, 1e-14));
    assert!(close(nr, (1.15 * 1050.0 * 9.81 + 0.45 * s) / 2.15, 1e-14));
    // no lateral force: adherence_rear = |S_r| / (mu N_r)
    assert!(close(
        get("adherence_rear"),
        get("S_r_N").abs() / (1.05 * nr),
        1e-14
    ));
    // the constraint form: (S_r/(mu N_r0))^2 - (N_r/N_r0)^2
    let nr0 = 1.15 * 1050.0 * 9.81 / 2.15;
    let c_r = (get("S_r_N") / (1.05 * nr0)).powi(2) - (nr / nr0).powi(2);
    assert!(close(y[nx + 1], c_r, 1e-13));
    // motor: omega = 270 rad/s, v_q = R_s i_q + p omega lambda, |v| = hypot(v_d, v_q)
    let i_q = get("i_q_A");
    let v_q = 0.04 * i_q + 6.0 * 270.0 * 0.2;
    let v_d = -6.0 * 270.0 * 450e-6 * i_q;
    assert!(close(get("v_motor_V"), v_d.hypot(v_q), 1e-13));
    assert!(close(y[nx + 3], i_q / 250.0, 1e-13));
    assert!(close(
        y[nx + 4],
        (v_d * v_d + v_q * v_q) / (1e6 / 3.0),
        1e-13
    ));
    assert!(close(get("soc"), 0.5, 1e-15));
    assert!(close(get("P_e_W"), 20e3 / 0.96, 1e-15));
    assert!(close(get("t_prime_spm"), 1.0 / 30.0, 1e-15));
    assert!(d.iter().all(|v| v.is_finite()));
}

/// The running cost is r (omega_delta^2 + sum j^2 / 100) t' (spec [R14]).
#[test]
fn single_track_running_cost() {
    let m = model("st-ce-battery");
    let z = point(
        m.as_ref(),
        &[
            ("Q_b_C", 18000.0),
            ("u_mps", 20.0),
            ("omega_delta_radps", 0.5),
            ("j_g_mps3", 10.0),
            ("j_b_mps3", -20.0),
            ("j_h_mps3", 5.0),
        ],
    );
    let y = eval(m.as_ref(), &z, &STRAIGHT);
    // 1e-3 * (0.25 + (100 + 400 + 25) / 100) / 20 = 2.75e-4
    assert!(close(*y.last().unwrap(), 1e-3 * 5.5 / 20.0, 1e-14));
    // power states: P_g' = m u j_g t' = 1050 * 10
    assert!(close(y[index(m.as_ref(), "P_g_W")], 10500.0, 1e-14));
    assert!(close(y[index(m.as_ref(), "P_b_W")], -21000.0, 1e-14));
    assert!(close(y[index(m.as_ref(), "delta_rad")], 0.5 / 20.0, 1e-14));
}

//! The `VehicleModel` metadata the transcription relies on: names (the
//! `trajectory.csv` columns of outputs.md), bounds, periodicity, initial
//! conditions, track limits and derived signals.

mod common;

use apex_model::{Car, RoadPoint, VehicleModel};
use common::*;

fn names(v: &[apex_model::Variable]) -> Vec<&str> {
    v.iter().map(|v| v.name).collect()
}

#[test]
fn names_are_the_trajectory_columns() {
    let car = Car::default();
    let st = apex_model::registry::build("st-dq", &car).unwrap();
    assert_eq!(
        names(st.states()),
        [
            "t_s",
            "Q_b_C",
            "u_mps",
            "v_mps",
            "omega_radps",
            "n_m",
            "alpha_rad",
            "P_g_W",
            "P_b_W",
            "P_h_W",
            "delta_rad"
        ]
    );
    assert_eq!(
        names(st.controls()),
        ["omega_delta_radps", "j_g_mps3", "j_b_mps3", "j_h_mps3"]
    );
    let off = apex_model::registry::build("st-ce-nobattery", &car).unwrap();
    assert_eq!(
        names(off.states()),
        [
            "t_s",
            "u_mps",
            "v_mps",
            "omega_radps",
            "n_m",
            "alpha_rad",
            "P_g_W",
            "P_h_W",
            "delta_rad"
        ]
    );
    assert_eq!(
        names(off.controls()),
        ["omega_delta_radps", "j_g_mps3", "j_h_mps3"]
    );
    // battery off still reports the columns outputs.md requires
    let d = off.derived_names();
    for c in ["Q_b_C", "P_b_W", "j_b_mps3", "ax_mps2", "ay_mps2", "soc"] {
        assert!(d.contains(&c), "{c}");
    }
    let pm = apex_model::registry::build("pm", &car).unwrap();
    assert_eq!(names(pm.states()), ["t_s", "u_mps", "n_m", "alpha_rad"]);
    assert_eq!(names(pm.controls()), ["F_x_N", "a_y_mps2"]);
}

#[test]
fn bounds_periodicity_and_initial_conditions() {
    for (name, m) in variants() {
        let t = m.time_index();
        assert_eq!(m.states()[t].name, "t_s");
        for (i, v) in m.states().iter().enumerate() {
            assert_eq!(v.periodic, i != t, "{name}: {}", v.name);
            assert!(v.lower < v.upper && v.scale > 0.0);
        }
        assert!(m.controls().iter().all(|v| v.periodic));
        let get = |n: &str| m.states().iter().chain(m.controls()).find(|v| v.name == n);
        assert_eq!(get("u_mps").unwrap().lower, 1.0);
        if let Some(v) = get("omega_delta_radps") {
            assert_eq!((v.lower, v.upper), (-1.0, 1.0));
            for j in ["j_g_mps3", "j_b_mps3", "j_h_mps3"] {
                if let Some(v) = get(j) {
                    assert_eq!((v.lower, v.upper), (-50.0, 50.0));
                }
            }
            assert_eq!(
                (get("P_g_W").unwrap().lower, get("P_g_W").unwrap().upper),
                (0.0, 120e3)
            );
            assert_eq!(get("P_h_W").unwrap().upper, 0.0);
        }
        if let Some(q) = get("Q_b_C") {
            assert_eq!((q.lower, q.upper), (7200.0, 32400.0));
            assert_eq!(
                (get("P_b_W").unwrap().lower, get("P_b_W").unwrap().upper),
                (-35e3, 35e3)
            );
            let qi = m.states().iter().position(|v| v.name == "Q_b_C").unwrap();
            assert_eq!(m.initial_conditions(), vec![(t, 0.0), (qi, 18000.0)]);
        } else {
            assert_eq!(m.initial_conditions(), vec![(t, 0.0)]);
        }
        // track limits [R2]: -(w_right - w_car/2) <= n <= w_left - w_car/2
        let nx = m.states().len();
        let mut lo: Vec<f64> = m.states().iter().map(|v| v.lower).collect();
        let mut hi: Vec<f64> = m.states().iter().map(|v| v.upper).collect();
        let road = RoadPoint {
            kappa: 0.0,
            w_left: 6.0,
            w_right: 4.5,
        };
        m.state_bounds_at(&road, &mut lo, &mut hi);
        let n = m.states().iter().position(|v| v.name == "n_m").unwrap();
        assert_eq!((lo[n], hi[n]), (-3.6, 5.1), "{name}");
        assert_eq!(lo.len(), nx);
        // constraint bounds are ordered and finite on one side at least
        for c in m.path_constraints() {
            assert!(c.lower < c.upper && (c.lower.is_finite() || c.upper.is_finite()));
        }
    }
}

#[test]
fn tyres_with_a_peak_bound_their_slips_below_it() {
    let mf = "[tyres.front]\ntype = \"MagicFormula\"\n[tyres.rear]\ntype = \"MagicFormula\"\n";
    let build = |text: &str| {
        let car = Car::from_toml_str(text).unwrap();
        apex_model::registry::build("st-dq", &car).unwrap()
    };
    let spec = build("");
    let bounded = build(mf);
    let unbounded = build(&format!("{mf}[numerics]\nslip_limit_of_peak = inf\n"));
    // the spec's linear tyres have no peak: no rows; nor with the bound off
    assert_eq!(spec.path_constraints().len(), 5);
    assert_eq!(unbounded.path_constraints().len(), 5);
    let rows = bounded.path_constraints();
    assert_eq!(rows.len(), 7);
    assert!(rows[5].name.starts_with("front slip") && rows[6].name.starts_with("rear slip"));
    assert!(rows[5..].iter().all(|c| (c.lower, c.upper) == (-1.0, 1.0)));
    // the rows are the slips of spec section 5, over 0.95 of the peak slip
    let peak = (std::f64::consts::PI / 2.0 / 1.3).tan() / (20.0 / (1.3 * 1.05));
    let (a, b) = (1.15, 1.0);
    let mut rng = Rng::new(4);
    let col = |n: &str| {
        let all = bounded.states().iter().chain(bounded.controls());
        all.clone().position(|v| v.name == n).unwrap()
    };
    let (u, v, om, de) = (
        col("u_mps"),
        col("v_mps"),
        col("omega_radps"),
        col("delta_rad"),
    );
    let nx = bounded.states().len();
    for _ in 0..5 {
        let (z, road) = random_point(bounded.as_ref(), &mut rng);
        let mut y = vec![0.0; nx + rows.len() + 1];
        bounded.eval(&z, &road, &mut y);
        let front = z[de] - (z[v] + a * z[om]) / z[u];
        let rear = (b * z[om] - z[v]) / z[u];
        assert!((y[nx + 5] - front / (0.95 * peak)).abs() < 1e-12);
        assert!((y[nx + 6] - rear / (0.95 * peak)).abs() < 1e-12);
    }
    let e = Car::from_toml_str("[numerics]\nslip_limit_of_peak = 0.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("numerics.slip_limit_of_peak"), "{e}");
}

#[test]
fn derived_signals_are_finite() {
    let mut rng = Rng::new(9);
    for (name, m) in variants() {
        let d = m.derived_names();
        let mut out = vec![f64::NAN; d.len()];
        for _ in 0..10 {
            let (z, road) = random_point(m.as_ref(), &mut rng);
            m.derived(&z, &road, &mut out);
            assert!(out.iter().all(|v| v.is_finite()), "{name}: {d:?} {out:?}");
            let k = m.kinematics(&z, &road);
            assert!(k.ax.is_finite() && k.ay.is_finite());
        }
    }
}

#[test]
fn models_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<apex_model::SingleTrack>();
    check::<apex_model::PointMass>();
    check::<Box<dyn VehicleModel>>();
    check::<Car>();
}

//! The map motor against the d-q motor it was generated from, its exact
//! derivatives against finite differences, and the errors of bad tables.

use apex_model::components::{DqPms, MotorModel, MotorSpec};
use apex_model::hyperdual::HyperDual;
use apex_model::{Car, ModelError};
use apex_plugin_example::generate::{self, envelope};
use apex_plugin_example::{DEFAULT_MAP, EfficiencyMapSpec, MapMotor, MapTable};
use num_dual::{Dual2SVec64, Dual64};

fn motor() -> MapMotor {
    let spec = EfficiencyMapSpec::new(DEFAULT_MAP);
    MapMotor {
        map: spec.load().expect("the shipped map"),
        nominal_efficiency: 0.95,
    }
}

/// Operating points inside the d-q motor's limits and the map's speeds:
/// `(omega, P_i)`.
fn inside_points() -> Vec<(f64, f64)> {
    let dq = DqPms::default();
    let mut pts = Vec::new();
    for k in 0..=45 {
        let w = 22.5 + 10.0 * f64::from(k);
        let (tmax, tmin) = envelope(&dq, w);
        for f in [
            -0.97, -0.8, -0.55, -0.3, -0.1, -0.02, 0.02, 0.1, 0.3, 0.55, 0.8, 0.97,
        ] {
            let t = if f > 0.0 { f * tmax } else { -f * tmin };
            pts.push((w, generate::inverter_power(&dq, w, t)));
        }
    }
    pts
}

#[test]
fn the_committed_map_is_the_generators() {
    let committed = std::fs::read_to_string(DEFAULT_MAP).unwrap();
    assert_eq!(
        committed,
        generate::default_map_csv(),
        "rerun the generate-map example"
    );
}

#[test]
fn reproduces_the_dq_motor_inside_its_limits() {
    let (dq, map) = (DqPms::default(), motor());
    let (mut worst_loss, mut worst_pm) = (0.0f64, 0.0f64);
    for (w, p_i) in inside_points() {
        let exact = dq.evaluate(p_i, w, 500.0).p_m;
        let got = map.evaluate(p_i, w, 500.0).p_m;
        let loss = p_i - exact;
        worst_loss = worst_loss.max((got - exact).abs() / loss);
        worst_pm = worst_pm.max((got - exact).abs() / exact.abs().max(1e3));
    }
    eprintln!(
        "map vs d-q: worst |dP_m| / P_loss {worst_loss:.2e}, / max(|P_m|, 1 kW) {worst_pm:.2e}"
    );
    // The interpolation error: under 0.2 % of the loss, 5e-4 of the shaft power.
    assert!(
        worst_loss < 2e-3 && worst_pm < 5e-4,
        "{worst_loss} {worst_pm}"
    );
    // The envelope at the rows and between them.
    let m = map.map.clone();
    let mut worst_env = 0.0f64;
    let rows = &m.table.speeds;
    for w in rows.windows(2).map(|r| 0.5 * (r[0] + r[1])) {
        let (tmax, tmin) = envelope(&dq, w);
        worst_env = worst_env
            .max((m.max_torque(w) - tmax).abs())
            .max((m.min_torque(w) - tmin).abs());
    }
    eprintln!("envelope between the rows: worst error {worst_env:.2} N m");
    assert!(worst_env < 2.0);
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// Points on both sides of P_i = 0, inside the table and outside it (the
/// tangent continuation).
const POINTS: [(f64, f64); 6] = [
    (270.0, 50e3),
    (200.0, -40e3),
    (400.0, 1e3),
    (133.0, -2e2),
    (10.0, 3e3),
    (520.0, -20e3),
];

#[test]
fn gradients_match_finite_differences() {
    let m = motor();
    let f = |w: f64, p: f64| {
        let o = m.evaluate(p, w, 500.0);
        [o.p_m, o.limits[0], o.limits[1]]
    };
    let mut worst = 0.0f64;
    for (w, p) in POINTS {
        let ow = m.evaluate(Dual64::from(p), Dual64::from(w).derivative(), 500.0);
        let op = m.evaluate(Dual64::from(p).derivative(), Dual64::from(w), 500.0);
        let (hw, hp) = (1e-4, 1e-2);
        let adw = [ow.p_m.eps, ow.limits[0].eps, ow.limits[1].eps];
        let adp = [op.p_m.eps, op.limits[0].eps, op.limits[1].eps];
        for k in 0..3 {
            let fw = (f(w + hw, p)[k] - f(w - hw, p)[k]) / (2.0 * hw);
            let fp = (f(w, p + hp)[k] - f(w, p - hp)[k]) / (2.0 * hp);
            assert!(
                close(adw[k], fw, 1e-6),
                "d/domega {k} at {w} {p}: {} {fw}",
                adw[k]
            );
            assert!(
                close(adp[k], fp, 1e-6),
                "d/dP_i {k} at {w} {p}: {} {fp}",
                adp[k]
            );
            worst = worst.max((adw[k] - fw).abs() / (1.0 + fw.abs()));
            worst = worst.max((adp[k] - fp).abs() / (1.0 + fp.abs()));
        }
        assert_eq!(ow.p_m.re, f(w, p)[0]);
    }
    eprintln!("gradient vs central differences: worst relative error {worst:.1e}");
}

#[test]
fn hessians_match_finite_differences_of_the_gradient() {
    let m = motor();
    let grad = |w: f64, p: f64| {
        let x = [
            HyperDual::<2>::variable(p, 0),
            HyperDual::<2>::variable(w, 1),
        ];
        let o = m.evaluate(x[0], x[1], 500.0);
        [o.p_m, o.limits[0], o.limits[1]].map(|v| v.gradient())
    };
    let mut worst = 0.0f64;
    for (w, p) in POINTS {
        let x = [
            HyperDual::<2>::variable(p, 0),
            HyperDual::<2>::variable(w, 1),
        ];
        let o = m.evaluate(x[0], x[1], 500.0);
        let h = [o.p_m, o.limits[0], o.limits[1]].map(|v| v.hessian());
        let steps = [1e-2, 1e-4];
        for (j, hj) in steps.into_iter().enumerate() {
            let (up, dn) = if j == 0 {
                (grad(w, p + hj), grad(w, p - hj))
            } else {
                (grad(w + hj, p), grad(w - hj, p))
            };
            for k in 0..3 {
                for i in 0..2 {
                    let fd = (up[k][i] - dn[k][i]) / (2.0 * hj);
                    let scale = 1.0 + h[k][i][i].abs().max(fd.abs());
                    let err = (h[k][i][j] - fd).abs() / scale;
                    assert!(
                        err < 1e-5,
                        "H[{k}][{i}][{j}] at {w} {p}: {} vs {fd}",
                        h[k][i][j]
                    );
                    worst = worst.max(err);
                }
                assert_eq!(h[k][0][1], h[k][1][0]);
            }
        }
    }
    eprintln!("Hessian vs differences of the gradient: worst relative error {worst:.1e}");
}

#[test]
fn the_handle_composes_exact_second_derivatives() {
    // Through `Motor` in a non-native number type (num-dual's), the jet is composed.
    let m = motor();
    let handle = EfficiencyMapSpec::new(DEFAULT_MAP).build();
    let (w, p) = (300.0, 60e3);
    let x = Dual2SVec64::<2>::from_re(p).derivative(0);
    let y = Dual2SVec64::<2>::from_re(w).derivative(1);
    let direct = m.evaluate(x, y, 500.0).p_m;
    let via = handle.evaluate(x, y, 500.0).p_m;
    assert!((direct.re - via.re).abs() < 1e-9);
    use apex_model::ad::{dual2_gradient, dual2_hessian};
    let (dg, vg) = (dual2_gradient(&direct), dual2_gradient(&via));
    let (dh, vh) = (dual2_hessian(&direct), dual2_hessian(&via));
    for i in 0..2 {
        assert!(close(vg[i], dg[i], 1e-12), "{vg:?} {dg:?}");
        for j in 0..2 {
            assert!(close(vh[i][j], dh[i][j], 1e-10), "{vh:?} {dh:?}");
        }
    }
    assert_eq!(handle.limits().len(), 2);
}

fn parse_err(text: &str) -> String {
    MapTable::parse(text, "bad.csv").unwrap_err().to_string()
}

#[test]
fn bad_tables_name_the_file_the_line_and_the_fault() {
    let h = "speed_rad_s,max_torque_Nm,min_torque_Nm,-10,10\n";
    let cases = [
        ("", "line 1: the file has no header line"),
        ("speed,max,min,-10,10\n", "line 1: the header must be"),
        (
            "speed_rad_s,max_torque_Nm,min_torque_Nm,10,-10\n100,5,-5,0.9,0.9\n",
            "strictly increasing",
        ),
        (
            "speed_rad_s,max_torque_Nm,min_torque_Nm,-10,0,10\n",
            "zero torque",
        ),
        (
            &format!("{h}100,5,-5,0.9,0.9\n100,5,-5,0.9,0.9\n"),
            "line 3: the speeds must be strictly increasing",
        ),
        (
            &format!("{h}# a comment\n100,5,-5,0.9\n"),
            "line 3: 4 values, expected 5",
        ),
        (
            &format!("{h}100,5,-5,0.9,\n"),
            "line 2: column 5 (efficiency) is empty",
        ),
        (
            &format!("{h}100,5,-5,0.9,1.2\n200,5,-5,0.9,0.9\n"),
            "line 2: column 5 (T = 10 N m): efficiency 1.2 outside (0, 1]",
        ),
        (
            &format!("{h}100,5,-5,0.9,0\n200,5,-5,0.9,0.9\n"),
            "efficiency 0 outside (0, 1]",
        ),
        (
            &format!("{h}100,5,-5,x,0.9\n"),
            "line 2: column 4 (efficiency): `x` is not a number",
        ),
        (&format!("{h}100,5,-5,0.9,0.9\n"), "at least two speed rows"),
        (
            &format!("{h}-1,5,-5,0.9,0.9\n"),
            "line 2: the speed must be positive",
        ),
    ];
    for (text, expected) in cases {
        let e = parse_err(text);
        assert!(
            e.contains("bad.csv") && e.contains(expected),
            "{e}\n  expected: {expected}"
        );
    }
    let ok = format!("{h}100,5,-5,0.9,0.9\n200,5,-5,0.9,0.9\n");
    assert!(MapTable::parse(&ok, "ok.csv").is_ok());
}

#[test]
fn car_tables_select_the_map_and_report_bad_files() {
    let text = format!("[motor]\ntype = \"EfficiencyMap\"\nmap = \"{DEFAULT_MAP}\"\n");
    let car = Car::from_toml_str(&text).expect("a car with the map motor");
    car.validate().expect("the shipped map is valid");
    assert!((car.motor.build().nominal_efficiency() - 0.95).abs() < 1e-15);
    // A table of its own defaults (the shipped map) and a missing file.
    let car = Car::from_toml_str("[motor]\ntype = \"EfficiencyMap\"\n").unwrap();
    assert!(car.validate().is_ok());
    let e = Car::from_toml_str("[motor]\ntype = \"EfficiencyMap\"\nmap = \"no/such.csv\"\n")
        .unwrap_err();
    assert!(
        matches!(e, ModelError::Io { .. }) && e.to_string().contains("no/such.csv"),
        "{e}"
    );
    // It writes back its path and reads again.
    let again = Car::from_toml_str(&car.to_toml_string().unwrap()).unwrap();
    assert!(again.validate().is_ok());
    assert!(again.to_toml_string().unwrap().contains("EfficiencyMap"));
}

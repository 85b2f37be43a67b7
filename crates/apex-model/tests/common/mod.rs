//! Shared fixtures of the integration tests.
#![allow(dead_code)]

use apex_model::components::{BlendedTyre, LoadSensitiveTyre, MagicFormulaTyre};
use apex_model::{Car, RoadPoint, VehicleModel};

/// A small deterministic generator (xorshift64*), so tests need no `rand`.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The model names with their battery suffixes (the registry's own models).
pub const MODEL_NAMES: [&str; 7] = [
    "pm",
    "st-ce",
    "st-dq",
    "st-ce-battery",
    "st-dq-battery",
    "st-ce-nobattery",
    "st-dq-nobattery",
];

/// Every vehicle variant, by name.
pub fn variants() -> Vec<(String, Box<dyn VehicleModel>)> {
    let car = Car::default();
    let mut out: Vec<(String, Box<dyn VehicleModel>)> = MODEL_NAMES
        .iter()
        .filter(|n| **n != "st-ce" && **n != "st-dq")
        .map(|n| {
            let m = apex_model::registry::build(n, &car).unwrap();
            (n.to_string(), m)
        })
        .collect();
    // single track with Magic Formula tyres (curvature factor != 0)
    let mut mf = apex_model::registry::resolve("st-dq", &car).unwrap().1;
    let t = MagicFormulaTyre {
        curvature_factor: -0.3,
        ..Default::default()
    };
    mf.tyres.front = Box::new(t.clone());
    mf.tyres.rear = Box::new(t);
    out.push((
        "st-dq magic formula".into(),
        apex_model::registry::build("st-dq", &mf).unwrap(),
    ));
    // the Magic Formula's defaults (`E = 0`: the phase without its inner `atan`)
    let mut mf0 = mf.clone();
    mf0.tyres.front = Box::new(MagicFormulaTyre::default());
    mf0.tyres.rear = Box::new(MagicFormulaTyre::default());
    out.push((
        "st-dq magic formula, E = 0".into(),
        apex_model::registry::build("st-dq", &mf0).unwrap(),
    ));
    // load-sensitive tyres (the grip load in the friction ellipse)
    let mut ls = mf.clone();
    let t = LoadSensitiveTyre {
        curvature_factor: -0.3,
        load_sensitivity: -0.2,
        ..Default::default()
    };
    ls.tyres.front = Box::new(t.clone());
    ls.tyres.rear = Box::new(t);
    out.push((
        "st-dq load-sensitive".into(),
        apex_model::registry::build("st-dq", &ls).unwrap(),
    ));
    // a blend of a tyre with its simpler relative: a tyre apex evaluates
    // through its trait object, as another crate's
    let mut blend = ls.clone();
    blend.tyres.front = Box::new(BlendedTyre {
        simple: ls.tyres.front.continues_from().unwrap(),
        full: ls.tyres.front.clone(),
        weight: 0.4,
    });
    out.push((
        "st-dq blended tyres".into(),
        apex_model::registry::build("st-dq", &blend).unwrap(),
    ));
    // components defined outside apex-model (in this test crate), read from
    // a car TOML by their `type`
    let outside = Car::from_toml_str(
        "[inverter]\ntype = \"QuadraticLoss\"\n\n[brakes]\ntype = \"SpeedDependentSplit\"\n",
    )
    .unwrap();
    out.push((
        "st-dq outside components".into(),
        apex_model::registry::build("st-dq", &outside).unwrap(),
    ));
    out
}

/// An inverter from another crate: a constant efficiency and a loss that
/// grows with the square of the power, `P_i = eta p - c p^2`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QuadraticLossInverter {
    pub efficiency: f64,
    pub quadratic_loss_per_w: f64,
}

impl Default for QuadraticLossInverter {
    fn default() -> Self {
        Self {
            efficiency: 0.97,
            quadratic_loss_per_w: 1e-7,
        }
    }
}

impl apex_model::InverterModel for QuadraticLossInverter {
    fn output<S: apex_model::Scalar>(&self, p_dc: S, _eps: f64) -> S {
        p_dc * self.efficiency - p_dc * p_dc * self.quadratic_loss_per_w
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

#[apex_model::typetag::serde(name = "QuadraticLoss")]
impl apex_model::InverterSpec for QuadraticLossInverter {
    fn build(&self) -> apex_model::Inverter {
        apex_model::Inverter::new(self.clone())
    }
    fn validate(&self, _section: &str) -> Result<(), apex_model::ModelError> {
        Ok(())
    }
    apex_model::spec_common!(InverterSpec);
}

/// Brakes from another crate: the front share of the braking force grows
/// smoothly with speed, `r(u) = r_0 + r_1 u / (u + 30)`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpeedDependentSplit {
    pub front_share_at_rest: f64,
    pub front_share_gain: f64,
}

impl Default for SpeedDependentSplit {
    fn default() -> Self {
        Self {
            front_share_at_rest: 0.55,
            front_share_gain: 0.1,
        }
    }
}

impl apex_model::BrakesModel for SpeedDependentSplit {
    fn split<S: apex_model::Scalar>(&self, p_w: S, u: S, eps: f64) -> (S, S) {
        let share = u / (u + 30.0) * self.front_share_gain + self.front_share_at_rest;
        let front = apex_model::smooth::smin(p_w, eps) * share;
        let inv_u = u.recip();
        (front * inv_u, (p_w - front) * inv_u)
    }
}

#[apex_model::typetag::serde(name = "SpeedDependentSplit")]
impl apex_model::BrakesSpec for SpeedDependentSplit {
    fn build(&self) -> apex_model::Brakes {
        apex_model::Brakes::new(self.clone())
    }
    fn validate(&self, _section: &str) -> Result<(), apex_model::ModelError> {
        Ok(())
    }
    apex_model::spec_common!(BrakesSpec);
}

/// A random point inside the bounds, in the region where every variant's
/// equations are defined (see the ranges).
pub fn random_point(model: &dyn VehicleModel, rng: &mut Rng) -> (Vec<f64>, RoadPoint) {
    let z = model
        .states()
        .iter()
        .chain(model.controls())
        .map(|v| {
            let (lo, hi) = match v.name {
                "t_s" => (0.0, 100.0),
                "Q_b_C" => (8000.0, 31000.0),
                "u_mps" => (8.0, 50.0),
                "v_mps" => (-1.0, 1.0),
                "omega_radps" => (-0.6, 0.6),
                "n_m" => (-4.0, 4.0),
                "alpha_rad" => (-0.3, 0.3),
                "P_g_W" => (0.0, 120e3),
                "P_b_W" => (-30e3, 30e3),
                "P_h_W" => (-60e3, 0.0),
                "delta_rad" => (-0.1, 0.1),
                "omega_delta_radps" => (-1.0, 1.0),
                "j_g_mps3" | "j_b_mps3" | "j_h_mps3" => (-50.0, 50.0),
                "F_x_N" => (-10e3, 8e3),
                "a_y_mps2" => (-12.0, 12.0),
                other => panic!("no range for {other}"),
            };
            rng.range(lo, hi)
        })
        .collect();
    let road = RoadPoint {
        kappa: rng.range(-0.02, 0.02),
        w_left: 6.0,
        w_right: 5.0,
    };
    (z, road)
}

pub fn sizes(model: &dyn VehicleModel) -> (usize, usize) {
    let nz = model.states().len() + model.controls().len();
    let ny = model.states().len() + model.path_constraints().len() + 1;
    (nz, ny)
}

pub fn scales(model: &dyn VehicleModel) -> Vec<f64> {
    model
        .states()
        .iter()
        .chain(model.controls())
        .map(|v| v.scale)
        .collect()
}

pub fn eval(model: &dyn VehicleModel, z: &[f64], road: &RoadPoint) -> Vec<f64> {
    let (_, ny) = sizes(model);
    let mut y = vec![0.0; ny];
    model.eval(z, road, &mut y);
    y
}

pub fn jacobian(model: &dyn VehicleModel, z: &[f64], road: &RoadPoint) -> (Vec<f64>, Vec<f64>) {
    let (nz, ny) = sizes(model);
    let mut y = vec![0.0; ny];
    let mut j = vec![f64::NAN; ny * nz];
    model.eval_jacobian(z, road, &mut y, &mut j);
    (y, j)
}

pub fn hessian(model: &dyn VehicleModel, z: &[f64], road: &RoadPoint, w: &[f64]) -> Vec<f64> {
    let (nz, _) = sizes(model);
    let mut h = vec![f64::NAN; nz * nz];
    model.eval_hessian(z, road, w, &mut h);
    h
}

/// Central finite differences of `f` (values of length `m`) with steps
/// `h_j = step * scale_j`; column-major result as row-major `m x n`.
pub fn fd_jacobian(
    f: impl Fn(&[f64]) -> Vec<f64>,
    z: &[f64],
    scales: &[f64],
    step: f64,
) -> Vec<f64> {
    let n = z.len();
    let m = f(z).len();
    let mut jac = vec![0.0; m * n];
    for j in 0..n {
        let h = step * scales[j];
        let mut zp = z.to_vec();
        let mut zm = z.to_vec();
        zp[j] += h;
        zm[j] -= h;
        let (fp, fm) = (f(&zp), f(&zm));
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Largest error of `a` against `b` (row-major `m x n`), each entry
/// weighted by the column scale and measured against the largest scaled
/// entry of its row: a relative error per row in scaled variables.
pub fn scaled_row_error(a: &[f64], b: &[f64], n: usize, scales: &[f64]) -> (f64, usize, usize) {
    let m = a.len() / n;
    let mut worst = (0.0, 0, 0);
    for i in 0..m {
        let row_max = (0..n)
            .map(|j| (b[i * n + j] * scales[j]).abs())
            .fold(0.0, f64::max);
        for j in 0..n {
            let e = ((a[i * n + j] - b[i * n + j]) * scales[j]).abs() / row_max.max(1e-300);
            if e > worst.0 {
                worst = (e, i, j);
            }
        }
    }
    worst
}

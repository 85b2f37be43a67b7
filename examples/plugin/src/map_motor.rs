//! The efficiency-map motor: `type = "EfficiencyMap"` in a car's `[motor]`.
//!
//! ```toml
//! [motor]
//! type = "EfficiencyMap"
//! map = "examples/plugin/maps/dq_default.csv"   # relative to the current directory, or absolute
//! nominal_efficiency = 0.95                     # used by the point-mass stage only
//! ```
//!
//! Left out, `map` is the map shipped with this crate (generated from
//! apex's d-q motor at its defaults, [`crate::generate`]), by its absolute
//! path at build time.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use apex_model::components::{MAX_MOTOR_SIGNALS, Motor, MotorModel, MotorOutput, MotorSpec};
use apex_model::{ModelError, PathConstraint, Scalar};
use serde::{Deserialize, Serialize};

use crate::map::{EfficiencyMap, MapTable};

/// The map shipped with the crate, `maps/dq_default.csv`.
pub const DEFAULT_MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/dq_default.csv");

/// A motor whose losses come from an efficiency map.
///
/// `P_m = omega T_m` with `T_m` the root of `P_i = omega T_m +
/// P_loss(omega, T_m)` ([`EfficiencyMap::shaft_torque`]); its limits are the torque envelope, `(T_m - T_max(omega)) / T_peak <= 0` and
/// `(T_m - T_min(omega)) / T_peak >= 0`.
#[derive(Clone, Debug)]
pub struct MapMotor {
    /// The interpolated map.
    pub map: Arc<EfficiencyMap>,
    /// The efficiency the point-mass model assumes.
    pub nominal_efficiency: f64,
}

impl MotorModel for MapMotor {
    fn evaluate<S: Scalar>(&self, p_i: S, omega: S, _eps: f64) -> MotorOutput<S> {
        let t_m = self.map.shaft_torque(p_i, omega);
        let p_m = omega * t_m;
        let scale = 1.0 / self.map.peak_torque;
        MotorOutput {
            p_m,
            limits: [
                (t_m - self.map.max_torque(omega)) * scale,
                (t_m - self.map.min_torque(omega)) * scale,
            ],
        }
    }
    fn nominal_efficiency(&self) -> f64 {
        self.nominal_efficiency
    }
    fn limits(&self) -> Vec<PathConstraint> {
        let inf = f64::INFINITY;
        vec![
            PathConstraint {
                name: "motor torque (T_m - T_max(omega)) / T_peak",
                lower: -inf,
                upper: 0.0,
                scale: 1.0,
            },
            PathConstraint {
                name: "motor torque (T_m - T_min(omega)) / T_peak",
                lower: 0.0,
                upper: inf,
                scale: 1.0,
            },
        ]
    }
    fn signal_names(&self) -> Vec<&'static str> {
        vec!["T_m_Nm", "P_loss_W"]
    }
    fn signals(&self, p_i: f64, omega: f64, eps: f64) -> [f64; MAX_MOTOR_SIGNALS] {
        let o = self.evaluate(p_i, omega, eps);
        [o.p_m / omega, p_i - o.p_m, 0.0, 0.0]
    }
}

/// The TOML side of [`MapMotor`]: the map's path, read and checked by
/// [`validate`](MotorSpec::validate) and kept (clones share it).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EfficiencyMapSpec {
    /// The CSV table (format: [`crate::map`]), relative to the current
    /// directory or absolute.
    pub map: PathBuf,
    /// Efficiency [-] the point-mass model assumes for this motor.
    pub nominal_efficiency: f64,
    #[serde(skip)]
    loaded: Arc<OnceLock<Arc<EfficiencyMap>>>,
}

impl Default for EfficiencyMapSpec {
    fn default() -> Self {
        Self::new(DEFAULT_MAP)
    }
}

impl EfficiencyMapSpec {
    /// The description of the map at `path` (nominal efficiency 0.95).
    pub fn new(path: impl AsRef<Path>) -> Self {
        Self {
            map: path.as_ref().to_path_buf(),
            nominal_efficiency: 0.95,
            loaded: Arc::default(),
        }
    }

    /// The map, read on the first call.
    pub fn load(&self) -> Result<Arc<EfficiencyMap>, ModelError> {
        if let Some(m) = self.loaded.get() {
            return Ok(m.clone());
        }
        let table = MapTable::load(&self.map)?;
        let map = Arc::new(EfficiencyMap::new(table, self.map.clone()));
        Ok(self.loaded.get_or_init(|| map).clone())
    }
}

#[typetag::serde(name = "EfficiencyMap")]
impl MotorSpec for EfficiencyMapSpec {
    fn build(&self) -> Motor {
        // `validate` has read the map; a car built unchecked panics here
        // with the same message.
        let map = self.load().unwrap_or_else(|e| panic!("motor: {e}"));
        Motor::new(MapMotor {
            map,
            nominal_efficiency: self.nominal_efficiency,
        })
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        if !(self.nominal_efficiency > 0.0 && self.nominal_efficiency <= 1.0) {
            return Err(ModelError::invalid(
                format!("{section}.nominal_efficiency"),
                self.nominal_efficiency,
                "an efficiency must lie in (0, 1]",
            ));
        }
        self.load().map(|_| ())
    }
    apex_model::spec_common!(MotorSpec);
}

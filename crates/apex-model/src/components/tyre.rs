//! Tyres: the paper's linear tyre (lateral force `K N slip`) and a Pacejka
//! Magic Formula variant, both with the friction ellipse of spec section 5.
//!
//! TOML (`[tyres.front]`, `[tyres.rear]`): `type = "Linear"` with the
//! fields of [`LinearTyre`], or `type = "MagicFormula"` with those of
//! [`MagicFormulaTyre`].

use serde::{Deserialize, Serialize};

use crate::dual::Dual;
use crate::error::{ModelError, check};
use crate::hyperdual::HyperDual;
use crate::open::{compose, dispatch, handle, spec_trait};
use crate::scalar::Scalar;

/// The physics of a tyre, written once, generic over the scalar (implement
/// it with [`TyreSpec`] to add a tyre from another crate).
///
/// Slip is the small-angle slip angle of spec section 5 \[rad\]; loads and
/// forces in newton. The adherence limit is the friction ellipse
/// `F^2 + S^2 <= (mu N)^2`, with `mu` from [`friction_coefficient`](Self::friction_coefficient).
pub trait TyreModel {
    /// Lateral force `F` [N] at slip angle `slip` \[rad\] and vertical load `N` [N].
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S;
    /// Peak friction coefficient `mu` [-] of the friction ellipse.
    fn friction_coefficient(&self) -> f64;
    /// Non-dimensional cornering stiffness `K = dF/d(slip) / N` at zero slip [1/rad].
    fn cornering_stiffness_per_rad(&self) -> f64;
    /// The slip angle \[rad\] that produces lateral force `force` [N] at load
    /// `load` [N] (used by initial guesses only; saturates at the peak).
    fn slip_for_force(&self, force: f64, load: f64) -> f64;
}

/// The paper's tyre: `F = K N slip` (spec section 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinearTyre {
    /// Non-dimensional cornering stiffness `K` [1/rad] (spec: 20).
    pub cornering_stiffness_per_rad: f64,
    /// Friction coefficient `mu` [-] (spec: 1.05).
    pub friction_coefficient: f64,
}

impl Default for LinearTyre {
    fn default() -> Self {
        Self {
            cornering_stiffness_per_rad: 20.0,
            friction_coefficient: 1.05,
        }
    }
}

impl LinearTyre {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(
            section,
            "cornering_stiffness_per_rad",
            self.cornering_stiffness_per_rad,
        )?;
        check::positive(section, "friction_coefficient", self.friction_coefficient)
    }
}

impl TyreModel for LinearTyre {
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        slip * load * self.cornering_stiffness_per_rad
    }
    fn friction_coefficient(&self) -> f64 {
        self.friction_coefficient
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        self.cornering_stiffness_per_rad
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        force / (self.cornering_stiffness_per_rad * load)
    }
}

/// Pacejka's Magic Formula for the lateral force (Pacejka, "Tyre and
/// Vehicle Dynamics", eq. 4.6), with the peak factor `D = mu N`:
///
/// ```text
/// F = mu N sin(C atan(B a - E (B a - atan(B a))))
/// ```
///
/// so that the cornering stiffness is `K = B C mu`. A variant beyond the
/// paper: the friction ellipse uses the same `mu`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MagicFormulaTyre {
    /// Stiffness factor `B` [1/rad].
    pub stiffness_factor: f64,
    /// Shape factor `C` [-], in `(0, 2)` (about 1.3 for lateral force).
    pub shape_factor: f64,
    /// Curvature factor `E` [-], `<= 1`.
    pub curvature_factor: f64,
    /// Peak friction coefficient `mu` [-].
    pub friction_coefficient: f64,
}

impl Default for MagicFormulaTyre {
    /// Matches the spec's linear tyre at small slip: `B C mu = 20 /rad`
    /// with `C = 1.3`, `mu = 1.05`, `E = 0`.
    fn default() -> Self {
        Self {
            stiffness_factor: 20.0 / (1.3 * 1.05),
            shape_factor: 1.3,
            curvature_factor: 0.0,
            friction_coefficient: 1.05,
        }
    }
}

impl MagicFormulaTyre {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "stiffness_factor", self.stiffness_factor)?;
        if !(self.shape_factor > 0.0 && self.shape_factor < 2.0) {
            return Err(ModelError::invalid(
                format!("{section}.shape_factor"),
                self.shape_factor,
                "must lie in (0, 2)",
            ));
        }
        if !(self.curvature_factor.is_finite() && self.curvature_factor <= 1.0) {
            return Err(ModelError::invalid(
                format!("{section}.curvature_factor"),
                self.curvature_factor,
                "must be finite and at most 1",
            ));
        }
        check::positive(section, "friction_coefficient", self.friction_coefficient)
    }

    fn phase(&self, slip: f64) -> f64 {
        let bx = self.stiffness_factor * slip;
        bx - self.curvature_factor * (bx - bx.atan())
    }
}

impl TyreModel for MagicFormulaTyre {
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        let bx = slip * self.stiffness_factor;
        let phase = bx - (bx - bx.atan()) * self.curvature_factor;
        (phase.atan() * self.shape_factor).sin() * load * self.friction_coefficient
    }
    fn friction_coefficient(&self) -> f64 {
        self.friction_coefficient
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        self.stiffness_factor * self.shape_factor * self.friction_coefficient
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        // Rising branch: C atan(phase) = asin(ratio), ratio clipped below the peak.
        let ratio = (force / (self.friction_coefficient * load)).clamp(-0.999, 0.999);
        let target = (ratio.abs().asin() / self.shape_factor)
            .min(0.5 * std::f64::consts::PI - 1e-9)
            .tan();
        // phase(slip) is increasing for E <= 1: bisection on [0, hi].
        let mut hi = target / self.stiffness_factor + 1e-3;
        while self.phase(hi) < target && hi < 10.0 {
            hi *= 2.0;
        }
        let mut lo = 0.0;
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.phase(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi) * ratio.signum()
    }
}

/// [`TyreModel::lateral_force`] in one number type (object safe).
pub trait TyreAt<S> {
    /// `lateral_force(x[0], x[1])`.
    fn lateral_force_at(&self, x: [S; 2]) -> S;
}

impl<T: TyreModel, S: Scalar> TyreAt<S> for T {
    #[inline(always)]
    fn lateral_force_at(&self, x: [S; 2]) -> S {
        self.lateral_force(x[0], x[1])
    }
}

/// The object-safe side of a [`TyreModel`] (implemented for every one).
pub trait DynTyre:
    TyreAt<f64>
    + TyreAt<Dual<2>>
    + TyreAt<HyperDual<2>>
    + TyreAt<Dual<5>>
    + TyreAt<HyperDual<5>>
    + std::fmt::Debug
    + Send
    + Sync
{
    /// [`TyreModel::friction_coefficient`].
    fn friction_coefficient_dyn(&self) -> f64;
    /// [`TyreModel::cornering_stiffness_per_rad`].
    fn cornering_stiffness_per_rad_dyn(&self) -> f64;
    /// [`TyreModel::slip_for_force`].
    fn slip_for_force_dyn(&self, force: f64, load: f64) -> f64;
}

impl<T: TyreModel + std::fmt::Debug + Send + Sync> DynTyre for T {
    fn friction_coefficient_dyn(&self) -> f64 {
        TyreModel::friction_coefficient(self)
    }
    fn cornering_stiffness_per_rad_dyn(&self) -> f64 {
        TyreModel::cornering_stiffness_per_rad(self)
    }
    fn slip_for_force_dyn(&self, force: f64, load: f64) -> f64 {
        TyreModel::slip_for_force(self, force, load)
    }
}

handle! {
    /// A tyre of any crate, ready to evaluate ([`TyreSpec::build`]).
    Tyre: DynTyre, TyreModel, FastTyre [LinearTyre, MagicFormulaTyre]
}

/// `$e` with `$m` bound to apex's own variant, or `$open` for another crate's.
macro_rules! by_variant {
    ($self:ident, $m:ident => $e:expr, open => $open:expr) => {
        match &$self.fast {
            FastTyre::LinearTyre($m) => $e,
            FastTyre::MagicFormulaTyre($m) => $e,
            FastTyre::Open => $open,
        }
    };
}

impl TyreModel for Tyre {
    #[inline(always)]
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        by_variant!(self, m => m.lateral_force(slip, load), open => dispatch!(
            S,
            &*self.open,
            TyreAt::lateral_force_at,
            [slip, load],
            [],
            compose
        ))
    }
    fn friction_coefficient(&self) -> f64 {
        by_variant!(self, m => TyreModel::friction_coefficient(m), open => self.open.friction_coefficient_dyn())
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        by_variant!(self, m => TyreModel::cornering_stiffness_per_rad(m), open => self.open.cornering_stiffness_per_rad_dyn())
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        by_variant!(self, m => TyreModel::slip_for_force(m, force, load), open => self.open.slip_for_force_dyn(force, load))
    }
}

spec_trait! {
    /// Description of a tyre as read from TOML (tagged by `type`).
    TyreSpec => Tyre
}

#[typetag::serde(name = "Linear")]
impl TyreSpec for LinearTyre {
    fn build(&self) -> Tyre {
        Tyre::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        LinearTyre::validate(self, section)
    }
    crate::spec_common!(TyreSpec);
}

#[typetag::serde(name = "MagicFormula")]
impl TyreSpec for MagicFormulaTyre {
    fn build(&self) -> Tyre {
        Tyre::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        MagicFormulaTyre::validate(self, section)
    }
    crate::spec_common!(TyreSpec);
}

/// The two axles' tyres (`[tyres.front]`, `[tyres.rear]`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tyres {
    /// Front axle.
    pub front: Box<dyn TyreSpec>,
    /// Rear axle.
    pub rear: Box<dyn TyreSpec>,
}

/// Equal when both axles build the same models.
impl PartialEq for Tyres {
    fn eq(&self, other: &Self) -> bool {
        self.front.build() == other.front.build() && self.rear.build() == other.rear.build()
    }
}

impl Default for Tyres {
    /// The spec's tyres: linear, `K = 20 /rad`, `mu = 1.05` on both axles.
    fn default() -> Self {
        Self {
            front: Box::new(LinearTyre::default()),
            rear: Box::new(LinearTyre::default()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn linear_tyre() {
        let t = LinearTyre::default();
        // 20 /rad * 5000 N * 0.01 rad = 1000 N
        assert!((t.lateral_force::<f64>(0.01, 5000.0) - 1000.0).abs() < 1e-9);
        assert!((t.slip_for_force(1000.0, 5000.0) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn magic_formula_matches_linear_at_small_slip_and_saturates() {
        let t = MagicFormulaTyre::default();
        assert!((t.cornering_stiffness_per_rad() - 20.0).abs() < 1e-12);
        let (_, d) =
            num_dual::first_derivative(|a: Dual64| t.lateral_force(a, Dual64::from(1.0)), 0.0);
        assert!((d - 20.0).abs() < 1e-12);
        // peak mu N at C atan(B a) = pi/2
        let a_peak = (std::f64::consts::PI / 2.0 / 1.3).tan() / t.stiffness_factor;
        assert!((t.lateral_force::<f64>(a_peak, 4000.0) - 1.05 * 4000.0).abs() < 1e-9);
        for &f in &[-3000.0, 100.0, 2500.0] {
            let a = t.slip_for_force(f, 4000.0);
            assert!((t.lateral_force::<f64>(a, 4000.0) - f).abs() < 1e-6, "{f}");
        }
    }

    #[test]
    fn magic_formula_derivative() {
        let t = MagicFormulaTyre {
            curvature_factor: -0.5,
            ..Default::default()
        };
        for &a in &[-0.1, 0.0, 0.03, 0.2] {
            let (_, d) =
                num_dual::first_derivative(|a: Dual64| t.lateral_force(a, Dual64::from(3000.0)), a);
            let h = 1e-6;
            let fd = (t.lateral_force::<f64>(a + h, 3000.0)
                - t.lateral_force::<f64>(a - h, 3000.0))
                / (2.0 * h);
            assert!((d - fd).abs() < 1e-6 * (1.0 + d.abs()), "{d} {fd}");
        }
    }
}

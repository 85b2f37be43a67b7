//! Tyres: the paper's linear tyre (lateral force `K N slip`), a Pacejka
//! Magic Formula variant and a load-sensitive Magic Formula, all with the
//! friction ellipse of spec section 5.
//!
//! TOML (`[tyres.front]`, `[tyres.rear]`), a field left out taking its
//! variant's default:
//!
//! | `type` | fields (default) |
//! |---|---|
//! | `"Linear"` ([`LinearTyre`]) | `cornering_stiffness_per_rad` (20), `friction_coefficient` (1.05) |
//! | `"MagicFormula"` ([`MagicFormulaTyre`]) | `stiffness_factor` (20 / (1.3 x 1.05) = 14.65), `shape_factor` (1.3), `curvature_factor` (0), `friction_coefficient` (1.05) |
//! | `"LoadSensitive"` ([`LoadSensitiveTyre`]) | the Magic Formula's four, `nominal_load_n` (5000), `load_sensitivity` (-0.1) |
//! | `"Blend"` ([`BlendedTyre`]) | `simple`, `full` (tyre tables), `weight` (1) |
//!
//! A nonlinear tyre names the simpler relative it continues from
//! ([`TyreSpec::continues_from`]: the Magic Formula the linear tyre of its
//! cornering stiffness), which the homotopy solves first (apex-lap).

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
    /// Peak friction coefficient `mu` [-] of the friction ellipse (at the
    /// nominal load for a load-sensitive tyre).
    fn friction_coefficient(&self) -> f64;
    /// The load the friction ellipse's radius is `mu` times: the ellipse is
    /// `F^2 + S^2 <= (mu grip_load(N))^2`. `N` itself (the default) for a
    /// friction independent of the load; `N mu(N) / mu` for a tyre whose
    /// friction `mu(N)` falls with the load.
    fn grip_load<S: Scalar>(&self, load: S) -> S {
        load
    }
    /// Non-dimensional cornering stiffness `K = dF/d(slip) / N` at zero slip [1/rad].
    fn cornering_stiffness_per_rad(&self) -> f64;
    /// The slip angle \[rad\] that produces lateral force `force` [N] at load
    /// `load` [N] (used by initial guesses only; saturates at the peak).
    fn slip_for_force(&self, force: f64, load: f64) -> f64;
    /// The slip angle \[rad\] at which the lateral force peaks, for a tyre
    /// whose force falls beyond it (`None`, the default: the force rises
    /// with slip everywhere). The single-track model keeps `|slip|` below
    /// it: past the peak the force barely changes over tenths of a radian,
    /// a flat, nonconvex region the solver wanders in and no fast lap needs
    /// (docs/performance.md, "nonlinear tyres").
    fn peak_slip(&self) -> Option<f64> {
        None
    }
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

    /// `B a - E (B a - atan(B a))`.
    fn phase<S: Scalar>(&self, slip: S) -> S {
        let bx = slip * self.stiffness_factor;
        // `E = 0` (a common fit, and the default) needs no inner `atan`: the
        // phase is `B a` exactly.
        if self.curvature_factor == 0.0 {
            bx
        } else {
            bx - (bx - bx.atan()) * self.curvature_factor
        }
    }

    /// `F / (mu N) = sin(C atan(B a - E (B a - atan(B a))))`.
    fn shape<S: Scalar>(&self, slip: S) -> S {
        (self.phase(slip).atan() * self.shape_factor).sin()
    }

    /// The linear tyre with this one's cornering stiffness and friction:
    /// the same forces at small slip, and the problem the homotopy solves
    /// before the Magic Formula's (docs/performance.md, "nonlinear tyres").
    pub fn linear_relative(&self) -> LinearTyre {
        LinearTyre {
            cornering_stiffness_per_rad: self.cornering_stiffness_per_rad(),
            friction_coefficient: self.friction_coefficient,
        }
    }
}

impl TyreModel for MagicFormulaTyre {
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        self.shape(slip) * load * self.friction_coefficient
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
        self.slip_at_phase(target) * ratio.signum()
    }
    fn peak_slip(&self) -> Option<f64> {
        // The force peaks where C atan(phase) = pi / 2, reached only for C > 1.
        let half_pi = 0.5 * std::f64::consts::PI;
        (self.shape_factor > 1.0).then(|| self.slip_at_phase((half_pi / self.shape_factor).tan()))
    }
}

impl MagicFormulaTyre {
    /// The slip `>= 0` at which the phase `B a - E (B a - atan(B a))`
    /// reaches `target >= 0` (the phase increases with slip for `E <= 1`:
    /// bisection).
    fn slip_at_phase(&self, target: f64) -> f64 {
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
        0.5 * (lo + hi)
    }
}

/// The Magic Formula with a peak friction that falls with the load
/// (Pacejka's `p_Dy2` degression), so that load transfer costs grip:
///
/// ```text
/// mu(N) = mu (1 + p_dz (N - N_0) / N_0)
/// F = mu(N) N sin(C atan(B a - E (B a - atan(B a))))
/// ```
///
/// and the friction ellipse `F^2 + S^2 <= (mu(N) N)^2`. Moving load `d`
/// from one axle to the other at nominal loads `N_0` changes the axles'
/// summed peak force by `2 mu p_dz d^2 / N_0` (a loss for `p_dz < 0`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadSensitiveTyre {
    /// Stiffness factor `B` [1/rad].
    pub stiffness_factor: f64,
    /// Shape factor `C` [-], in `(0, 2)`.
    pub shape_factor: f64,
    /// Curvature factor `E` [-], `<= 1`.
    pub curvature_factor: f64,
    /// Peak friction coefficient `mu` [-] at the nominal load.
    pub friction_coefficient: f64,
    /// Nominal axle load `N_0` [N], where the friction is `mu`.
    pub nominal_load_n: f64,
    /// Load sensitivity `p_dz` [-] of the friction per nominal load, in
    /// `(-1, 1)`; negative: degressive, as real tyres are.
    pub load_sensitivity: f64,
}

impl Default for LoadSensitiveTyre {
    /// The default Magic Formula (`B C mu = 20 /rad`), its friction 10 %
    /// lower per nominal load of 5000 N (about the spec car's static axle
    /// loads, 4790 N front and 5511 N rear).
    fn default() -> Self {
        let mf = MagicFormulaTyre::default();
        Self {
            stiffness_factor: mf.stiffness_factor,
            shape_factor: mf.shape_factor,
            curvature_factor: mf.curvature_factor,
            friction_coefficient: mf.friction_coefficient,
            nominal_load_n: 5000.0,
            load_sensitivity: -0.1,
        }
    }
}

impl LoadSensitiveTyre {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        self.curve().validate(section)?;
        check::positive(section, "nominal_load_n", self.nominal_load_n)?;
        if !(self.load_sensitivity > -1.0 && self.load_sensitivity < 1.0) {
            return Err(ModelError::invalid(
                format!("{section}.load_sensitivity"),
                self.load_sensitivity,
                "must lie in (-1, 1)",
            ));
        }
        Ok(())
    }

    /// The Magic Formula at the nominal load's friction: the same tyre
    /// without the load sensitivity.
    pub fn curve(&self) -> MagicFormulaTyre {
        MagicFormulaTyre {
            stiffness_factor: self.stiffness_factor,
            shape_factor: self.shape_factor,
            curvature_factor: self.curvature_factor,
            friction_coefficient: self.friction_coefficient,
        }
    }
}

impl TyreModel for LoadSensitiveTyre {
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        self.curve().shape(slip) * self.grip_load(load) * self.friction_coefficient
    }
    fn friction_coefficient(&self) -> f64 {
        self.friction_coefficient
    }
    fn grip_load<S: Scalar>(&self, load: S) -> S {
        let p = self.load_sensitivity / self.nominal_load_n;
        load * ((load - self.nominal_load_n) * p + 1.0)
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        self.curve().cornering_stiffness_per_rad()
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        self.curve().slip_for_force(force, self.grip_load(load))
    }
    fn peak_slip(&self) -> Option<f64> {
        self.curve().peak_slip()
    }
}

/// A blend of two tyres, `F = (1 - w) F_simple + w F_full`, and likewise
/// their friction ellipses' radii: a continuation step from a tyre's
/// simpler relative (`w = 0`) to the tyre (`w = 1`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BlendedTyre {
    /// The tyre at `weight = 0`.
    pub simple: Box<dyn TyreSpec>,
    /// The tyre at `weight = 1`.
    pub full: Box<dyn TyreSpec>,
    /// Weight `w` of the full tyre, in `[0, 1]`.
    pub weight: f64,
}

impl Default for BlendedTyre {
    fn default() -> Self {
        Self {
            simple: Box::new(LinearTyre::default()),
            full: Box::new(MagicFormulaTyre::default()),
            weight: 1.0,
        }
    }
}

/// The evaluable [`BlendedTyre`].
#[derive(Clone, Debug, PartialEq)]
pub struct Blend {
    simple: Tyre,
    full: Tyre,
    weight: f64,
}

impl TyreModel for Blend {
    fn lateral_force<S: Scalar>(&self, slip: S, load: S) -> S {
        self.simple.lateral_force(slip, load) * (1.0 - self.weight)
            + self.full.lateral_force(slip, load) * self.weight
    }
    fn friction_coefficient(&self) -> f64 {
        (1.0 - self.weight) * self.simple.friction_coefficient()
            + self.weight * self.full.friction_coefficient()
    }
    fn grip_load<S: Scalar>(&self, load: S) -> S {
        let (mu_s, mu_f) = (
            self.simple.friction_coefficient(),
            self.full.friction_coefficient(),
        );
        (self.simple.grip_load(load) * ((1.0 - self.weight) * mu_s)
            + self.full.grip_load(load) * (self.weight * mu_f))
            / TyreModel::friction_coefficient(self)
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        (1.0 - self.weight) * self.simple.cornering_stiffness_per_rad()
            + self.weight * self.full.cornering_stiffness_per_rad()
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        // The blend's force rises with slip; bracket from the two tyres' slips.
        let (a, b) = (
            self.simple.slip_for_force(force, load),
            self.full.slip_for_force(force, load),
        );
        let (mut lo, mut hi) = (a.min(b), a.max(b));
        let f = |x: f64| self.lateral_force(x, load) - force;
        if f(lo) * f(hi) > 0.0 {
            return if self.weight < 0.5 { a } else { b };
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) < 0.0) == (f(lo) < 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
    /// The full tyre's: a blend is a step towards it, and the slips it
    /// reaches are the full tyre's.
    fn peak_slip(&self) -> Option<f64> {
        self.full.peak_slip()
    }
}

/// [`TyreModel`]'s generic methods in one number type (object safe).
pub trait TyreAt<S> {
    /// `lateral_force(x[0], x[1])`.
    fn lateral_force_at(&self, x: [S; 2]) -> S;
    /// `grip_load(x[0])`.
    fn grip_load_at(&self, x: [S; 1]) -> S;
}

impl<T: TyreModel, S: Scalar> TyreAt<S> for T {
    #[inline(always)]
    fn lateral_force_at(&self, x: [S; 2]) -> S {
        self.lateral_force(x[0], x[1])
    }
    #[inline(always)]
    fn grip_load_at(&self, x: [S; 1]) -> S {
        self.grip_load(x[0])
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
    /// [`TyreModel::peak_slip`].
    fn peak_slip_dyn(&self) -> Option<f64>;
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
    fn peak_slip_dyn(&self) -> Option<f64> {
        TyreModel::peak_slip(self)
    }
}

handle! {
    /// A tyre of any crate, ready to evaluate ([`TyreSpec::build`]).
    Tyre: DynTyre, TyreModel, FastTyre [LinearTyre, MagicFormulaTyre, LoadSensitiveTyre]
}

/// `$e` with `$m` bound to apex's own variant, or `$open` for another crate's.
macro_rules! by_variant {
    ($self:ident, $m:ident => $e:expr, open => $open:expr) => {
        match &$self.fast {
            FastTyre::LinearTyre($m) => $e,
            FastTyre::MagicFormulaTyre($m) => $e,
            FastTyre::LoadSensitiveTyre($m) => $e,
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
    #[inline(always)]
    fn grip_load<S: Scalar>(&self, load: S) -> S {
        by_variant!(self, m => m.grip_load(load), open => dispatch!(
            S,
            &*self.open,
            TyreAt::grip_load_at,
            [load],
            [],
            compose
        ))
    }
    fn cornering_stiffness_per_rad(&self) -> f64 {
        by_variant!(self, m => TyreModel::cornering_stiffness_per_rad(m), open => self.open.cornering_stiffness_per_rad_dyn())
    }
    fn slip_for_force(&self, force: f64, load: f64) -> f64 {
        by_variant!(self, m => TyreModel::slip_for_force(m, force, load), open => self.open.slip_for_force_dyn(force, load))
    }
    fn peak_slip(&self) -> Option<f64> {
        by_variant!(self, m => TyreModel::peak_slip(m), open => self.open.peak_slip_dyn())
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
    fn continues_from(&self) -> Option<Box<dyn TyreSpec>> {
        Some(Box::new(self.linear_relative()))
    }
    crate::spec_common!(TyreSpec);
}

#[typetag::serde(name = "LoadSensitive")]
impl TyreSpec for LoadSensitiveTyre {
    fn build(&self) -> Tyre {
        Tyre::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        LoadSensitiveTyre::validate(self, section)
    }
    fn continues_from(&self) -> Option<Box<dyn TyreSpec>> {
        Some(Box::new(self.curve().linear_relative()))
    }
    crate::spec_common!(TyreSpec);
}

#[typetag::serde(name = "Blend")]
impl TyreSpec for BlendedTyre {
    fn build(&self) -> Tyre {
        Tyre::new(Blend {
            simple: self.simple.build(),
            full: self.full.build(),
            weight: self.weight,
        })
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        self.simple.validate(&format!("{section}.simple"))?;
        self.full.validate(&format!("{section}.full"))?;
        check::within(section, "weight", self.weight, 0.0, 1.0)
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

    #[test]
    fn peak_slip_is_where_the_force_stops_rising() {
        let slope = |t: &MagicFormulaTyre, a: f64| {
            num_dual::first_derivative(|a: Dual64| t.lateral_force(a, Dual64::from(4000.0)), a).1
        };
        for e in [0.0, -0.5, 0.6] {
            let t = MagicFormulaTyre {
                curvature_factor: e,
                ..Default::default()
            };
            let peak = t.peak_slip().unwrap();
            assert!(slope(&t, peak).abs() < 1e-6, "{e}: {}", slope(&t, peak));
            assert!(
                slope(&t, 0.99 * peak) > 0.0 && slope(&t, 1.01 * peak) < 0.0,
                "{e}"
            );
            let top: f64 = t.lateral_force(peak, 4000.0);
            assert!((top - 1.05 * 4000.0).abs() < 1e-6, "{e}: {top}");
        }
        // E = 0: B a = tan(pi / (2 C))
        let t = MagicFormulaTyre::default();
        let closed = (std::f64::consts::PI / 2.0 / 1.3).tan() / t.stiffness_factor;
        assert!((t.peak_slip().unwrap() - closed).abs() < 1e-12);
        // C <= 1: the force rises for ever; the linear tyre likewise
        let rising = MagicFormulaTyre {
            shape_factor: 0.9,
            ..Default::default()
        };
        assert_eq!(rising.peak_slip(), None);
        assert_eq!(LinearTyre::default().peak_slip(), None);
        // the load-sensitive tyre peaks where its curve does, at any load;
        // a blend, and the handle, report the full tyre's
        let ls = LoadSensitiveTyre::default();
        assert_eq!(ls.peak_slip(), t.peak_slip());
        let blend = BlendedTyre {
            simple: Box::new(LinearTyre::default()),
            full: Box::new(ls.clone()),
            weight: 0.3,
        };
        assert_eq!(blend.build().peak_slip(), t.peak_slip());
        assert_eq!(TyreSpec::build(&t).peak_slip(), t.peak_slip());
    }

    #[test]
    fn load_sensitive_tyre_is_the_magic_formula_at_nominal_load() {
        let t = LoadSensitiveTyre::default();
        let mf = t.curve();
        let n0 = t.nominal_load_n;
        for &a in &[-0.2, 0.01, 0.1, 0.4] {
            let (ls, base) = (
                t.lateral_force::<f64>(a, n0),
                mf.lateral_force::<f64>(a, n0),
            );
            assert!((ls - base).abs() < 1e-9 * n0, "{a}: {ls} {base}");
        }
        // 10 % less friction per nominal load above it: mu(2 N_0) = 0.9 mu
        let grip: f64 = t.grip_load(2.0 * n0);
        assert!((grip - 2.0 * n0 * 0.9).abs() < 1e-9);
        // load transfer d between two axles at N_0 loses 2 mu p d^2 / N_0
        let d = 1500.0;
        let sum = t.grip_load(n0 + d) + t.grip_load(n0 - d);
        assert!((sum - (2.0 * n0 + 2.0 * t.load_sensitivity * d * d / n0)).abs() < 1e-9);
        for &(f, n) in &[(-3000.0, 4000.0), (2500.0, 7000.0), (100.0, 3000.0)] {
            let a = t.slip_for_force(f, n);
            assert!((t.lateral_force::<f64>(a, n) - f).abs() < 1e-6, "{f} {n}");
        }
        let relative = TyreSpec::continues_from(&t).unwrap().build();
        assert!((relative.cornering_stiffness_per_rad() - 20.0).abs() < 1e-12);
    }

    #[test]
    fn load_sensitive_derivatives_in_slip_and_load() {
        let t = LoadSensitiveTyre {
            curvature_factor: -0.5,
            load_sensitivity: -0.2,
            ..Default::default()
        };
        let h = 1e-6;
        for &(a, n) in &[(-0.1, 3000.0), (0.03, 5000.0), (0.2, 8000.0)] {
            let (_, da) =
                num_dual::first_derivative(|a: Dual64| t.lateral_force(a, Dual64::from(n)), a);
            let fa =
                (t.lateral_force::<f64>(a + h, n) - t.lateral_force::<f64>(a - h, n)) / (2.0 * h);
            assert!((da - fa).abs() < 1e-6 * (1.0 + da.abs()), "{da} {fa}");
            let (_, dn) =
                num_dual::first_derivative(|n: Dual64| t.lateral_force(Dual64::from(a), n), n);
            let hn = 1e-3;
            let fnd = (t.lateral_force::<f64>(a, n + hn) - t.lateral_force::<f64>(a, n - hn))
                / (2.0 * hn);
            assert!((dn - fnd).abs() < 1e-7 * (1.0 + dn.abs()), "{dn} {fnd}");
            let (_, dg) = num_dual::first_derivative(|n: Dual64| t.grip_load(n), n);
            let fg = (t.grip_load(n + hn) - t.grip_load(n - hn)) / (2.0 * hn);
            assert!((dg - fg).abs() < 1e-7, "{dg} {fg}");
        }
    }

    #[test]
    fn blend_runs_from_the_relative_to_the_tyre() {
        let mf = MagicFormulaTyre {
            curvature_factor: -0.5,
            ..Default::default()
        };
        let blend = |weight| {
            BlendedTyre {
                simple: TyreSpec::continues_from(&mf).unwrap(),
                full: Box::new(mf.clone()),
                weight,
            }
            .build()
        };
        let lin = mf.linear_relative();
        for &a in &[-0.08, 0.02, 0.3] {
            let f0 = blend(0.0).lateral_force::<f64>(a, 4000.0);
            let f1 = blend(1.0).lateral_force::<f64>(a, 4000.0);
            assert!((f0 - lin.lateral_force::<f64>(a, 4000.0)).abs() < 1e-9);
            assert!((f1 - mf.lateral_force::<f64>(a, 4000.0)).abs() < 1e-9);
            let half = blend(0.5).lateral_force::<f64>(a, 4000.0);
            assert!((half - 0.5 * (f0 + f1)).abs() < 1e-9);
        }
        let t = blend(0.3);
        assert!((t.cornering_stiffness_per_rad() - 20.0).abs() < 1e-12);
        let g: f64 = t.grip_load(4000.0);
        assert!((g - 4000.0).abs() < 1e-9);
        let a = t.slip_for_force(3000.0, 4000.0);
        assert!((t.lateral_force::<f64>(a, 4000.0) - 3000.0).abs() < 1e-6);
        assert!(TyreSpec::continues_from(&LinearTyre::default()).is_none());
    }
}

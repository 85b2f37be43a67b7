//! The vehicle-model interface the transcription is written against.
//!
//! A vehicle model is a function of one collocation point
//! `z = [x; u]` (states then controls) and the track data at that point
//! ([`RoadPoint`]). It returns the output vector
//!
//! ```text
//! y = [ dx/ds (n_x) ; path constraints c (n_c) ; running cost l (1) ]
//! ```
//!
//! where `dx/ds` is the state derivative with respect to arc length (the
//! s domain of spec section 6), `c` are the path constraints with the bounds
//! of [`PathConstraint`], and `l` is the running cost per metre of the
//! objective `J = t(L) + integral_0^L l ds` (spec section 7).
//!
//! The trait is object safe and works in `f64`: the model evaluates its own
//! exact derivatives (automatic differentiation with num-dual inside the
//! implementation), so the transcription needs no model-specific code and
//! never sees a dual number.
//!
//! # Conventions
//! - `n_z = n_x + n_u`; `y` has `n_y = n_x + n_c + 1` entries.
//! - Jacobians are dense, row-major `n_y x n_z`.
//! - Hessians are dense, row-major `n_z x n_z`, symmetric (both triangles
//!   written).
//! - A point outside the domain of the equations (e.g. a negative
//!   discriminant in the battery current) yields non-finite outputs; the
//!   caller checks and treats that as an evaluation error.

/// Track data at one point of the reference line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadPoint {
    /// Signed curvature `kappa` [1/m] of the reference line, positive for a left turn.
    pub kappa: f64,
    /// Distance from the reference line to the left border \[m\].
    pub w_left: f64,
    /// Distance from the reference line to the right border \[m\].
    pub w_right: f64,
}

/// Static description of one state or control.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name, as the column of `trajectory.csv` (e.g. `"u_mps"`).
    pub name: &'static str,
    /// Simple lower bound (may be `-inf`).
    pub lower: f64,
    /// Simple upper bound (may be `+inf`).
    pub upper: f64,
    /// Typical magnitude, used to scale the NLP to order one.
    pub scale: f64,
    /// Whether the lap's periodicity applies, `v(L) = v(0)` (for a state;
    /// the transcription gives a state that is not, other than `t`, an end
    /// value of its own; controls are always periodic).
    pub periodic: bool,
}

/// Static description of one path constraint `lower <= c(z) <= upper`.
#[derive(Clone, Debug, PartialEq)]
pub struct PathConstraint {
    /// Human-readable name (e.g. `"front adherence"`).
    pub name: &'static str,
    /// Lower bound (may be `-inf`).
    pub lower: f64,
    /// Upper bound (may be `+inf`).
    pub upper: f64,
    /// Typical magnitude of `c`, used for scaling.
    pub scale: f64,
}

/// A model-independent kinematic summary of the car at one point, used to
/// warm-start one model from the solution of another (homotopy).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Time `t` \[s\].
    pub t: f64,
    /// Longitudinal speed `u` [m/s] (point mass: speed).
    pub u: f64,
    /// Lateral speed `v` [m/s].
    pub v: f64,
    /// Yaw rate `Omega` [rad/s].
    pub yaw_rate: f64,
    /// Lateral offset `n` \[m\], positive left.
    pub n: f64,
    /// Heading relative to the track tangent `alpha` \[rad\].
    pub alpha: f64,
    /// Longitudinal acceleration (time domain) [m/s^2].
    pub ax: f64,
    /// Lateral acceleration (time domain) [m/s^2].
    pub ay: f64,
}

/// A vehicle model in the s domain (see the module documentation).
pub trait VehicleModel: Send + Sync + std::fmt::Debug {
    /// Short name, e.g. `"st-dq (battery on)"`.
    fn name(&self) -> &str;

    /// States `x`, in order.
    fn states(&self) -> &[Variable];

    /// Controls `u`, in order.
    fn controls(&self) -> &[Variable];

    /// Path constraints `c`, in order.
    fn path_constraints(&self) -> &[PathConstraint];

    /// Index of the time state `t` in `x` (the objective is `t(L)` and `t`
    /// is the one state that is not periodic).
    fn time_index(&self) -> usize;

    /// States fixed at `s = 0`, as (state index, value): `t(0) = 0` and,
    /// with a battery, `Q_b(0) = Q_0`.
    fn initial_conditions(&self) -> Vec<(usize, f64)>;

    /// Bounds on states at `s = L`, as (state index, lower, upper), beside
    /// their simple bounds. Only a state that is not periodic
    /// ([`Variable::periodic`] false, other than `t`) has an end value of
    /// its own to bound: the charge at the end of a qualifying lap, an
    /// energy counter's budget. None by default.
    fn terminal_bounds(&self) -> Vec<(usize, f64, f64)> {
        Vec::new()
    }

    /// Overwrites the simple state bounds that depend on the track at this
    /// point (the track limits on `n`). `lower`/`upper` arrive filled with
    /// [`Variable::lower`]/[`Variable::upper`].
    fn state_bounds_at(&self, road: &RoadPoint, lower: &mut [f64], upper: &mut [f64]);

    /// Outputs `y(z)` (length `n_y`).
    fn eval(&self, z: &[f64], road: &RoadPoint, y: &mut [f64]);

    /// Outputs `y(z)` and the Jacobian `dy/dz` (row-major `n_y x n_z`).
    fn eval_jacobian(&self, z: &[f64], road: &RoadPoint, y: &mut [f64], jac: &mut [f64]);

    /// Outputs `y(z)` and their derivative along the direction `dz`,
    /// `dy = (dy/dz) dz` (lengths `n_y`), what a directional term needs
    /// without the whole Jacobian. By default from
    /// [`eval_jacobian`](Self::eval_jacobian); a model written over
    /// [`crate::Scalar`] does it in one forward-mode pass in one direction.
    fn eval_directional(
        &self,
        z: &[f64],
        road: &RoadPoint,
        dz: &[f64],
        y: &mut [f64],
        dy: &mut [f64],
    ) {
        let nz = z.len();
        let mut jac = vec![0.0; y.len() * nz];
        self.eval_jacobian(z, road, y, &mut jac);
        for (d, row) in dy.iter_mut().zip(jac.chunks(nz)) {
            *d = row.iter().zip(dz).map(|(a, b)| a * b).sum();
        }
    }

    /// The Hessian of `sum_i w_i y_i(z)` (row-major `n_z x n_z`, symmetric),
    /// `w` of length `n_y`.
    fn eval_hessian(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]);

    /// Names of derived signals written to `trajectory.csv` beside the
    /// states and controls (accelerations, currents, tyre loads, ...).
    fn derived_names(&self) -> Vec<&'static str>;

    /// Values of the derived signals at `z` (length of [`derived_names`](Self::derived_names)).
    fn derived(&self, z: &[f64], road: &RoadPoint, out: &mut [f64]);

    /// The kinematic summary of `z`.
    fn kinematics(&self, z: &[f64], road: &RoadPoint) -> Kinematics;

    /// A starting point `z` for this model from a kinematic summary (states
    /// and controls not implied by it get sensible values, e.g. powers from
    /// force times speed, steering from the kinematics).
    fn guess(&self, k: &Kinematics, road: &RoadPoint, z: &mut [f64]);
}

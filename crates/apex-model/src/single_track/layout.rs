//! Where each state, control, output and constraint of the single-track
//! model sits, with the battery enabled or not.

use crate::components::MAX_MOTOR_LIMITS;

/// Indices into `z = [x; u]` (states in spec order, then controls) and
/// into `y = [dx/ds; c; l]`. The derivative of state `k` is output row `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of states.
    pub nx: usize,
    /// Number of controls.
    pub nu: usize,
    /// Number of path constraints.
    pub nc: usize,
    /// `nx + nu`.
    pub nz: usize,
    /// `nx + nc + 1`.
    pub ny: usize,
    /// Time `t`.
    pub t: usize,
    /// Battery charge `Q_b` (battery enabled).
    pub q: Option<usize>,
    /// Longitudinal speed `u`.
    pub u: usize,
    /// Lateral speed `v`.
    pub v: usize,
    /// Yaw rate `Omega`.
    pub om: usize,
    /// Lateral offset `n`.
    pub n: usize,
    /// Heading `alpha`.
    pub al: usize,
    /// Generator power `P_g`.
    pub pg: usize,
    /// Battery power `P_b` (battery enabled).
    pub pb: Option<usize>,
    /// Brake power `P_h`.
    pub ph: usize,
    /// Steering angle `delta`.
    pub de: usize,
    /// Steering rate `omega_delta`.
    pub wd: usize,
    /// Generator power rate `j_g`.
    pub jg: usize,
    /// Battery power rate `j_b` (battery enabled).
    pub jb: Option<usize>,
    /// Brake power rate `j_h`.
    pub jh: usize,
    /// Output row of the front adherence constraint.
    pub c_adh_f: usize,
    /// Output row of the rear adherence constraint.
    pub c_adh_r: usize,
    /// Output row of the battery current constraint (battery enabled).
    pub c_ib: Option<usize>,
    /// Output rows of the motor's own constraints
    /// ([`crate::MotorModel::limits`]): the first `n_motor` entries.
    pub c_motor: [usize; MAX_MOTOR_LIMITS],
    /// Number of motor constraints (the d-q motor's current and voltage: 2).
    pub n_motor: usize,
    /// Output row of the front slip limit (a tyre with a peak slip,
    /// [`crate::TyreModel::peak_slip`]).
    pub c_slip_f: Option<usize>,
    /// Output row of the rear slip limit, likewise.
    pub c_slip_r: Option<usize>,
    /// Output row of the running cost.
    pub l: usize,
}

/// The largest `n_z` of any single-track layout.
pub const MAX_NZ: usize = 15;
/// The largest `n_y` of any single-track layout.
pub const MAX_NY: usize = 19;

impl Layout {
    /// The layout for a battery on/off, a motor with `n_motor` limits (at
    /// most [`MAX_MOTOR_LIMITS`]) and slip limits on the front and rear
    /// tyres or not (`slip_limits`).
    pub fn new(battery: bool, n_motor: usize, slip_limits: [bool; 2]) -> Self {
        assert!(
            n_motor <= MAX_MOTOR_LIMITS,
            "a motor has at most {MAX_MOTOR_LIMITS} limits"
        );
        let mut i = 0;
        let mut next = || {
            i += 1;
            i - 1
        };
        let t = next();
        let q = battery.then(&mut next);
        let u = next();
        let v = next();
        let om = next();
        let n = next();
        let al = next();
        let pg = next();
        let pb = battery.then(&mut next);
        let ph = next();
        let de = next();
        let nx = de + 1;
        let wd = next();
        let jg = next();
        let jb = battery.then(&mut next);
        let jh = next();
        let nz = jh + 1;
        let mut c = nx;
        let mut next_c = || {
            c += 1;
            c - 1
        };
        let c_adh_f = next_c();
        let c_adh_r = next_c();
        let c_ib = battery.then(&mut next_c);
        let mut c_motor = [usize::MAX; MAX_MOTOR_LIMITS];
        for c in c_motor.iter_mut().take(n_motor) {
            *c = next_c();
        }
        let c_slip_f = slip_limits[0].then(&mut next_c);
        let c_slip_r = slip_limits[1].then(&mut next_c);
        let l = next_c();
        Self {
            nx,
            nu: nz - nx,
            nc: l - nx,
            nz,
            ny: l + 1,
            t,
            q,
            u,
            v,
            om,
            n,
            al,
            pg,
            pb,
            ph,
            de,
            wd,
            jg,
            jb,
            jh,
            c_adh_f,
            c_adh_r,
            c_ib,
            c_motor,
            n_motor,
            c_slip_f,
            c_slip_r,
            l,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        let full = Layout::new(true, 2, [false; 2]);
        assert_eq!(
            (full.nx, full.nu, full.nc, full.nz, full.ny),
            (11, 4, 5, 15, 17)
        );
        assert_eq!(
            (full.q, full.pb, full.de, full.jh),
            (Some(1), Some(8), 10, 14)
        );
        assert_eq!((full.c_adh_f, full.c_motor[1], full.l), (11, 15, 16));
        let off = Layout::new(false, 0, [false; 2]);
        assert_eq!((off.nx, off.nu, off.nc, off.nz, off.ny), (9, 3, 2, 12, 12));
        assert_eq!((off.u, off.ph, off.de, off.wd, off.jh), (1, 7, 8, 9, 11));
        assert!(full.nz <= MAX_NZ && full.ny <= MAX_NY);
        let slips = Layout::new(true, 2, [true; 2]);
        assert_eq!(
            (slips.c_slip_f, slips.c_slip_r, slips.l),
            (Some(16), Some(17), 18)
        );
        assert_eq!(Layout::new(false, 0, [false, true]).c_slip_r, Some(11));
        assert!(slips.ny <= MAX_NY);
    }
}

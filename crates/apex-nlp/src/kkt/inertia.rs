//! Inertia correction: the choice of `delta_w`, `delta_c` (Waechter and
//! Biegler 2006, Sec. 3.1, Algorithm IC; IPOPT's `PDPerturbationHandler`).
//!
//! Verbs follow IPOPT: [`Perturbation::first_trial`] for a new matrix,
//! [`Perturbation::for_wrong_inertia`] and [`Perturbation::for_singularity`]
//! for retries, [`Perturbation::accept`] when the factorisation is used.

/// Parameters (from the settings).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PerturbParams {
    /// `delta_w^0`.
    pub first: f64,
    /// `delta_w^min`.
    pub min: f64,
    /// `delta_w^max`.
    pub max: f64,
    /// `bar delta_c`.
    pub dc_bar: f64,
    /// `kappa_c`.
    pub dc_exp: f64,
    /// Try the unperturbed matrix every this many iterations while the
    /// last step needed `delta_w > 0` (`1`: always, Algorithm IC; `0`:
    /// only after a step whose perturbation fell).
    pub unperturbed_period: u32,
    /// After `kappa_w^- delta_w^last` fails, try `delta_w^last` before
    /// `kappa_w^+` times the failed value.
    pub retry_last: bool,
    /// `kappa_w^-`: the first perturbation tried after a perturbed step is
    /// `kappa_w^- delta_w^last`.
    pub decrease: f64,
}

/// `kappa_w^+`, `bar kappa_w^+` of Algorithm IC (`kappa_w^-` is a setting).
const KAPPA_PLUS: f64 = 8.0;
const KAPPA_PLUS_BAR: f64 = 100.0;
// IPOPT also skips the unperturbed trial once the Hessian looks
// "degenerate" for a few iterations, saving a factorisation per iteration.
// apex does not: on the lap-time problems that kept `delta_w ~ 1e-3` on in
// the end game, where the unperturbed matrix has the right inertia, and cost
// 15-20% more iterations (st-ce on Mugello: 238 iterations ending Acceptable
// instead of 201 Converged). Instead, after a perturbed step the unperturbed
// matrix is tried only every `unperturbed_period`-th iteration (the setting
// `reg_unperturbed_trial_period`; `0`: only after a step whose perturbation
// fell), and every iteration again once it passes.

/// State carried across iterations.
#[derive(Clone, Debug)]
pub(crate) struct Perturbation {
    p: PerturbParams,
    /// `delta_w^last`.
    pub dw_last: f64,
    /// The last accepted factorisation had `delta_w = 0` (or none yet).
    last_unperturbed: bool,
    /// Iterations since the unperturbed matrix was last tried.
    since_unperturbed: u32,
    /// The last accepted perturbation was below the one before it.
    fell: bool,
}

/// Next trial, or give up.
pub(crate) type Trial = Option<(f64, f64)>;

impl Perturbation {
    pub fn new(p: PerturbParams) -> Self {
        Self {
            p,
            dw_last: 0.0,
            last_unperturbed: true,
            since_unperturbed: 0,
            fell: false,
        }
    }

    /// `(delta_w, delta_c)` for the first factorisation of a new matrix:
    /// unperturbed (IC-1), or, while the previous steps needed a
    /// perturbation and the period has not elapsed, `kappa_w^- delta_w^last`
    /// (IC-4 without the unperturbed attempt before it).
    pub fn first_trial(&mut self) -> (f64, f64) {
        self.since_unperturbed += 1;
        // Period 0: probe only after a step whose perturbation fell (the
        // negative eigenvalues do not increase with `delta_w`, so after a
        // failed `kappa_w^- delta_w^last` the unperturbed matrix fails too).
        let skip = match self.p.unperturbed_period {
            0 => !self.fell,
            k => self.since_unperturbed < k,
        };
        if !self.last_unperturbed && self.dw_last > 0.0 && skip {
            return ((self.p.decrease * self.dw_last).max(self.p.min), 0.0);
        }
        self.since_unperturbed = 0;
        (0.0, 0.0)
    }

    /// Too many negative eigenvalues: increase `delta_w` (IC-3, IC-5, IC-6).
    pub fn for_wrong_inertia(&mut self, dw: f64, dc: f64) -> Trial {
        let next = if dw == 0.0 {
            if self.dw_last == 0.0 {
                self.p.first
            } else {
                (self.p.decrease * self.dw_last).max(self.p.min)
            }
        } else if self.dw_last == 0.0 {
            KAPPA_PLUS_BAR * dw
        } else if self.p.retry_last && dw < self.dw_last {
            self.dw_last
        } else {
            KAPPA_PLUS * dw
        };
        if next > self.p.max {
            None
        } else {
            Some((next, dc))
        }
    }

    /// Singular (zero pivot, or a solve that refinement cannot fix): first
    /// regularise the constraints (IC-2), then treat as wrong inertia.
    pub fn for_singularity(&mut self, dw: f64, dc: f64, mu: f64) -> Trial {
        let dc_reg = self.p.dc_bar * mu.powf(self.p.dc_exp);
        if dc < dc_reg {
            Some((dw, dc_reg))
        } else {
            self.for_wrong_inertia(dw, dc)
        }
    }

    /// The factorisation with `dw` is used for the step.
    pub fn accept(&mut self, dw: f64) {
        self.last_unperturbed = dw == 0.0;
        self.fell = dw > 0.0 && dw < self.dw_last;
        if dw > 0.0 {
            self.dw_last = dw;
        }
    }
}

#[cfg(test)]
// The values compared are set, not computed: exact equality is meant.
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    fn params() -> PerturbParams {
        PerturbParams {
            first: 1e-4,
            min: 1e-20,
            max: 1e20,
            dc_bar: 1e-8,
            dc_exp: 0.25,
            unperturbed_period: 1,
            retry_last: false,
            decrease: 1.0 / 3.0,
        }
    }

    #[test]
    fn sequence_follows_algorithm_ic() {
        let mut p = Perturbation::new(params());
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0);
        let (dw, dc) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert_eq!(dw, 1e-4);
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 1e-2).abs() < 1e-15, "first increase is x100: {dw}");
        p.accept(dw);
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0);
        let (dw, dc) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!(
            (dw - 1e-2 / 3.0).abs() < 1e-15,
            "restart from dw_last/3: {dw}"
        );
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 8e-2 / 3.0).abs() < 1e-15, "later increases x8: {dw}");
    }

    #[test]
    fn the_decrease_factor_sets_the_retry_after_a_perturbed_step() {
        let mut p = Perturbation::new(PerturbParams {
            decrease: 0.5,
            unperturbed_period: 2,
            ..params()
        });
        let (dw, dc) = p.first_trial();
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        p.accept(dw);
        // the skipped probe starts at kappa_w^- delta_w^last ...
        let (dw, _) = p.first_trial();
        assert!((dw - 0.5e-4).abs() < 1e-18, "{dw}");
        p.accept(dw);
        // ... and so does the retry after a failed probe
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0);
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 0.25e-4).abs() < 1e-18, "{dw}");
    }

    #[test]
    fn singular_first_regularises_constraints() {
        let mut p = Perturbation::new(params());
        let (dw, dc) = p.first_trial();
        let (dw2, dc2) = p.for_singularity(dw, dc, 1e-4).expect("trial");
        assert_eq!(dw2, 0.0);
        assert!((dc2 - 1e-9).abs() < 1e-20);
        let (dw3, dc3) = p.for_singularity(dw2, dc2, 1e-4).expect("trial");
        assert_eq!(dw3, 1e-4);
        assert_eq!(dc3, dc2);
    }

    #[test]
    fn gives_up_beyond_max() {
        let mut p = Perturbation::new(PerturbParams {
            max: 1.0,
            ..params()
        });
        let mut t = Some(p.first_trial());
        let mut n = 0;
        while let Some((dw, dc)) = t {
            t = p.for_wrong_inertia(dw, dc);
            n += 1;
            assert!(n < 100);
        }
    }

    #[test]
    fn every_iteration_first_tries_the_unperturbed_matrix() {
        let mut p = Perturbation::new(params());
        for _ in 0..10 {
            let (dw, dc) = p.first_trial();
            assert_eq!(dw, 0.0);
            let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
            p.accept(dw);
        }
    }

    #[test]
    fn with_a_period_the_unperturbed_trial_is_skipped_between_probes() {
        let mut p = Perturbation::new(PerturbParams {
            unperturbed_period: 3,
            ..params()
        });
        // iteration 1: unperturbed fails, 1e-4 accepted
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0);
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        p.accept(dw);
        // iterations 2 and 3 start at dw_last / 3
        let mut firsts = Vec::new();
        for _ in 0..2 {
            let (dw, _) = p.first_trial();
            firsts.push(dw);
            p.accept(dw);
        }
        assert!((firsts[0] - 1e-4 / 3.0).abs() < 1e-18, "{firsts:?}");
        assert!((firsts[1] - 1e-4 / 9.0).abs() < 1e-18, "{firsts:?}");
        // iteration 4 probes the unperturbed matrix again and accepts it
        let (dw, _) = p.first_trial();
        assert_eq!(dw, 0.0);
        p.accept(dw);
        // ... which is then tried every iteration
        for _ in 0..5 {
            let (dw, _) = p.first_trial();
            assert_eq!(dw, 0.0);
            p.accept(dw);
        }
    }

    #[test]
    fn a_failed_skip_trial_grows_as_after_a_failed_retry() {
        let mut p = Perturbation::new(PerturbParams {
            unperturbed_period: 10,
            ..params()
        });
        let (dw, dc) = p.first_trial();
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        p.accept(dw);
        let (dw, dc) = p.first_trial();
        assert!((dw - 1e-4 / 3.0).abs() < 1e-18);
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 8e-4 / 3.0).abs() < 1e-18, "{dw}");
    }

    #[test]
    fn the_retry_tries_the_last_perturbation_before_growing() {
        let mut p = Perturbation::new(PerturbParams {
            retry_last: true,
            ..params()
        });
        let (dw, dc) = p.first_trial();
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        p.accept(dw);
        // unperturbed, then dw_last / 3, then dw_last itself, then x8
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0);
        let (dw, dc) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 1e-4 / 3.0).abs() < 1e-18, "{dw}");
        let (dw, dc) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert_eq!(dw, 1e-4);
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        assert!((dw - 8e-4).abs() < 1e-18, "{dw}");
        // the first perturbation of a step, not only a retry, is bracketed
        p.accept(1e-4);
        let mut p2 = p.clone();
        p2.p.unperturbed_period = 0;
        let (dw, dc) = p2.first_trial();
        assert!((dw - 1e-4 / 3.0).abs() < 1e-18, "{dw}");
        let (dw, _) = p2.for_wrong_inertia(dw, dc).expect("trial");
        assert_eq!(dw, 1e-4);
    }

    /// With the retry and `period`, after the first matrix failed
    /// unperturbed and `delta_w^0 = 1e-4` was accepted.
    fn perturbed_once(period: u32) -> Perturbation {
        let mut p = Perturbation::new(PerturbParams {
            unperturbed_period: period,
            retry_last: true,
            ..params()
        });
        let (dw, dc) = p.first_trial();
        assert_eq!(dw, 0.0, "the first matrix is tried unperturbed");
        let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
        p.accept(dw);
        p
    }

    #[test]
    fn the_longest_period_never_probes_once_perturbed() {
        let mut p = perturbed_once(u32::MAX);
        // a falling perturbation does not bring the probe back
        for k in 1..=5 {
            let (dw, _) = p.first_trial();
            assert!((dw - 1e-4 / 3f64.powi(k)).abs() < 1e-18, "{dw}");
            p.accept(dw);
        }
    }

    #[test]
    fn period_zero_probes_only_after_the_perturbation_fell() {
        let mut p = perturbed_once(0);
        // while kappa_w^- delta_w^last fails and delta_w^last is retried,
        // the unperturbed matrix is not probed
        for _ in 0..5 {
            let (dw, dc) = p.first_trial();
            assert!((dw - 1e-4 / 3.0).abs() < 1e-18, "{dw}");
            let (dw, _) = p.for_wrong_inertia(dw, dc).expect("trial");
            assert_eq!(dw, 1e-4);
            p.accept(dw);
        }
        // once the decreased perturbation passes, the next iteration probes
        let (dw, _) = p.first_trial();
        assert!((dw - 1e-4 / 3.0).abs() < 1e-18, "{dw}");
        p.accept(dw);
        assert_eq!(p.first_trial().0, 0.0);
        p.accept(0.0);
        assert_eq!(p.first_trial().0, 0.0);
    }
}

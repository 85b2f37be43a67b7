//! The backend chosen by [`FactorMode`]: one concrete type for the KKT
//! system, so that the interior-point code does not care which solver runs.

use super::faer_ldl::FaerLdl;
use super::multifrontal::Multifrontal;
use super::ordering::OrderingKind;
use super::symbolic::Relaxation;
use super::{FactorError, FactorMode, Inertia, LdlSolver};

/// A symmetric sparse direct solver selected at run time.
// One per solve, its buffers on the heap: the size of the enum is irrelevant.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum Backend {
    /// faer's `L D L^T`.
    Faer(FaerLdl),
    /// apex's multifrontal `L D L^T`.
    Multifrontal(Multifrontal),
}

/// The symbolic analysis of the chosen backend failed.
#[derive(Clone, Debug, thiserror::Error)]
#[error("symbolic analysis ({backend}) failed: {msg}")]
pub struct BackendError {
    /// Which backend.
    pub backend: &'static str,
    /// The backend's message.
    pub msg: String,
}

impl Backend {
    /// Symbolic analysis of the symmetric matrix with entries `entries`
    /// (either triangle; duplicates share a slot) with the backend `mode`
    /// selects; returns the solver and the value slot of every entry.
    ///
    /// `threads` is passed to faer (1 = sequential, 0 = all rayon threads);
    /// the multifrontal backend factorises two independent subtrees side by
    /// side when `threads != 1` ([`Multifrontal::new_with`]). `partner`
    /// offers `2 x 2` pivot pairs to the multifrontal backend, which calls
    /// it only if it tries them ([`Multifrontal::new_paired_lazily`];
    /// empty: none); faer never calls it.
    pub fn new(
        dim: usize,
        entries: &[(usize, usize)],
        mode: FactorMode,
        threads: usize,
        partner: &mut dyn FnMut() -> Vec<usize>,
    ) -> Result<(Self, Vec<usize>), BackendError> {
        match mode {
            FactorMode::Auto | FactorMode::Multifrontal => Multifrontal::new_paired_lazily(
                dim,
                entries,
                OrderingKind::Cheapest,
                Relaxation::default(),
                threads != 1,
                partner,
            )
            .map(|(s, slot)| (Self::Multifrontal(s), slot))
            .map_err(|e| BackendError {
                backend: "multifrontal",
                msg: e.to_string(),
            }),
            FactorMode::Faer | FactorMode::Simplicial | FactorMode::Supernodal => {
                FaerLdl::new(dim, entries, mode, threads)
                    .map(|(s, slot)| (Self::Faer(s), slot))
                    .map_err(|e| BackendError {
                        backend: "faer",
                        msg: e.to_string(),
                    })
            }
        }
    }

    /// A copy with its own buffers (`None` for faer's backend, whose
    /// symbolic factorisation cannot be copied).
    pub fn try_clone(&self) -> Option<Self> {
        match self {
            Self::Faer(_) => None,
            Self::Multifrontal(s) => Some(Self::Multifrontal(s.clone())),
        }
    }

    /// A copy of the analysis with fresh buffers and no factorisation
    /// (`None` for faer's backend, as [`Backend::try_clone`]).
    pub fn try_analysis_copy(&self) -> Option<Self> {
        match self {
            Self::Faer(_) => None,
            Self::Multifrontal(s) => Some(Self::Multifrontal(s.analysis_copy())),
        }
    }

    /// Whether the factorisation uses `2 x 2` pivot pairs (only the
    /// multifrontal backend takes them).
    pub fn is_paired(&self) -> bool {
        match self {
            Self::Faer(_) => false,
            Self::Multifrontal(s) => s.is_paired(),
        }
    }

    /// Stored entries of the matrix (one triangle).
    pub fn nnz(&self) -> usize {
        match self {
            Self::Faer(s) => s.nnz(),
            Self::Multifrontal(s) => s.nnz(),
        }
    }

    /// Stored entries of the factor (a measure of fill-in).
    pub fn nnz_factor(&self) -> usize {
        match self {
            Self::Faer(s) => s.nnz_factor(),
            Self::Multifrontal(s) => s.nnz_factor(),
        }
    }

    /// Short name for logs.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Faer(_) => "faer",
            Self::Multifrontal(_) => "multifrontal",
        }
    }

    /// Factorises the current values plus `diag(shift)` (indexed like the
    /// matrix). The multifrontal backend adds the shift while it assembles
    /// its fronts and leaves the values alone
    /// ([`Multifrontal::factor_shifted`]); faer's gets `base + shift` written
    /// into the diagonal slots `diag_slot`, where `base` is the diagonal of
    /// the values as assembled.
    pub fn factor_shifted(
        &mut self,
        shift: &[f64],
        diag_slot: &[usize],
        base: &[f64],
    ) -> Result<Inertia, FactorError> {
        match self {
            Self::Multifrontal(s) => s.factor_shifted(shift),
            Self::Faer(s) => {
                let v = s.values_mut();
                for ((&slot, &b), &d) in diag_slot.iter().zip(base).zip(shift) {
                    v[slot] = b + d;
                }
                s.factor()
            }
        }
    }

    /// Whether [`Backend::factor_shifted`] reads `base` (faer's backend).
    pub fn needs_base_diagonal(&self) -> bool {
        matches!(self, Self::Faer(_))
    }
}

impl LdlSolver for Backend {
    fn dim(&self) -> usize {
        match self {
            Self::Faer(s) => s.dim(),
            Self::Multifrontal(s) => s.dim(),
        }
    }

    fn values_mut(&mut self) -> &mut [f64] {
        match self {
            Self::Faer(s) => s.values_mut(),
            Self::Multifrontal(s) => s.values_mut(),
        }
    }

    fn factor(&mut self) -> Result<Inertia, FactorError> {
        match self {
            Self::Faer(s) => s.factor(),
            Self::Multifrontal(s) => s.factor(),
        }
    }

    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        match self {
            Self::Faer(s) => s.solve_in_place(rhs),
            Self::Multifrontal(s) => s.solve_in_place(rhs),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_pick_backends() {
        let e = [(0, 0), (0, 1), (1, 1)];
        for (mode, name) in [
            (FactorMode::Auto, "multifrontal"),
            (FactorMode::Multifrontal, "multifrontal"),
            (FactorMode::Faer, "faer"),
            (FactorMode::Simplicial, "faer"),
            (FactorMode::Supernodal, "faer"),
        ] {
            let (mut b, slot) = Backend::new(2, &e, mode, 1, &mut Vec::new).expect("symbolic");
            assert_eq!(b.name(), name, "{mode:?}");
            let v = b.values_mut();
            v.fill(0.0);
            for (&k, x) in slot.iter().zip([2.0, 1.0, -3.0]) {
                v[k] += x;
            }
            let i = b.factor().expect("factor");
            assert_eq!((i.positive, i.negative, i.zero), (1, 1, 0), "{mode:?}");
            let mut x = [1.0, 0.0];
            b.solve_in_place(&mut x);
            // [2 1; 1 -3]^-1 e1 = [3, 1] / 7.
            assert!((x[0] - 3.0 / 7.0).abs() < 1e-15 && (x[1] - 1.0 / 7.0).abs() < 1e-15);
        }
    }

    #[test]
    fn serde_names() {
        #[derive(serde::Deserialize)]
        struct W {
            m: FactorMode,
        }
        let w: W = toml::from_str("m = \"multifrontal\"").expect("toml");
        assert_eq!(w.m, FactorMode::Multifrontal);
        let w: W = toml::from_str("m = \"faer\"").expect("toml");
        assert_eq!(w.m, FactorMode::Faer);
    }
}

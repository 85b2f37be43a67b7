//! The symbolic analysis of the KKT matrix kept from one solve to the next.

use std::sync::Arc;

use super::FactorSettings;
use crate::linsolve::Backend;

/// What a solve leaves for a later solve whose KKT matrix has the same
/// pattern: its symbolic analysis (ordering, assembly tree, factor
/// buffers).
///
/// The analysis depends only on the pattern of `K` (the free variables, the
/// structures of the Jacobian and the Hessian, which rows are
/// inequalities) and on the factorisation settings, so a sequence of solves
/// of one structure with different values (a continuation, the stages of
/// a homotopy on one set of variables) needs it once. On the lap-time KKT
/// matrix of Mugello (n = 60 841) it costs about as much as fifteen
/// factorisations (`apex solve --track ../shared/tracks/Mugello.kappa.csv`
/// with `print_level = 1`: the wide stage's `symbolic` 0.128 s against 33
/// factorisations in 0.274 s). A later solve reuses it only if the pattern is the same
/// entry for entry and the settings agree, and then it is the analysis the
/// solve would have computed (the same ordering and supernodes, the same
/// arithmetic, the same iterates); otherwise it analyses its own matrix and
/// replaces the kept one. Analyses whose `2 x 2` pivot pairs were chosen
/// from the starting point's Jacobian values
/// ([`crate::Settings::linsolve_pivot_pairs`]) are not kept: they depend on
/// more than the pattern.
///
/// Use with [`crate::solve_with_cache`].
///
/// A clone holds its own copy of the analysis (and of the factor's
/// buffers), for solves on other threads: e.g. the members of an ensemble,
/// which share the pattern of their reference case. (An analysis of
/// faer's backend cannot be copied: its clone is empty.)
#[derive(Debug, Default)]
pub struct AnalysisCache {
    kept: Option<Kept>,
    hits: usize,
}

/// A kept analysis and what it was computed for.
#[derive(Debug)]
pub(crate) struct Kept {
    pub key: Key,
    pub ldl: Backend,
    /// The value slot of every entry of the key (shared: read only).
    pub slot: Arc<Vec<usize>>,
}

/// A copy of a kept analysis with the pattern it was computed for
/// ([`AnalysisCache::analysis_for`]).
pub(crate) struct KeptPattern {
    pub ldl: Backend,
    pub entries: Arc<Vec<(usize, usize)>>,
    pub slot: Arc<Vec<usize>>,
}

/// What the symbolic analysis depends on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Key {
    pub dim: usize,
    /// The pattern's entries ([`super::Pattern`]; shared: read only, so
    /// that a clone or the matrix at a solution takes them without a copy).
    pub entries: Arc<Vec<(usize, usize)>>,
    pub factor: FactorSettings,
}

impl Clone for AnalysisCache {
    fn clone(&self) -> Self {
        let kept = self.kept.as_ref().and_then(|k| {
            Some(Kept {
                key: k.key.clone(),
                ldl: k.ldl.try_clone()?,
                slot: k.slot.clone(),
            })
        });
        Self { kept, hits: 0 }
    }
}

impl AnalysisCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// How many solves so far reused a kept analysis.
    pub fn hits(&self) -> usize {
        self.hits
    }

    /// Whether an analysis is kept.
    pub fn is_empty(&self) -> bool {
        self.kept.is_none()
    }

    /// The kept analysis, if it was computed for `key` (counted as a hit);
    /// a kept analysis of another key is dropped.
    pub(crate) fn take(&mut self, key: &Key) -> Option<Kept> {
        let kept = self.kept.take().filter(|k| k.key == *key)?;
        self.hits += 1;
        Some(kept)
    }

    /// A copy of the kept analysis (fresh buffers), with its pattern's
    /// entries and their value slots, if it was computed for a matrix of
    /// dimension `dim`, whatever the factorisation settings: the matrix at a
    /// solution that [`crate::KktSensitivity`] factorises once, which checks
    /// the entries against its own structure. `None` for another
    /// dimension, an empty cache, a paired analysis or faer's backend (not
    /// copyable).
    pub(crate) fn analysis_for(&self, dim: usize) -> Option<KeptPattern> {
        let kept = self.kept.as_ref()?;
        if kept.key.dim != dim || kept.ldl.is_paired() {
            return None;
        }
        Some(KeptPattern {
            ldl: kept.ldl.try_analysis_copy()?,
            entries: Arc::clone(&kept.key.entries),
            slot: Arc::clone(&kept.slot),
        })
    }

    pub(crate) fn keep(&mut self, kept: Kept) {
        self.kept = Some(kept);
    }
}

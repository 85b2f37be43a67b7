//! The faer 0.24 backend: AMD + symbolic Cholesky once, unpivoted numeric
//! `L D L^T` per iteration, inertia read from `D`.
//!
//! This is the only file of the crate that names faer types, so a faer
//! upgrade touches nothing else (style guide, faer section).
//!
//! Memory: the pattern, the factor values (`len_val`) and one [`MemBuffer`]
//! sized as `any_of(factor scratch, solve scratch)` are allocated in
//! [`FaerLdl::new`]; [`LdlSolver::factor`] and [`LdlSolver::solve_in_place`]
//! allocate nothing.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky, simplicial, supernodal,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use super::mm::{DumpRequest, write_matrix_market};
use super::{FactorError, FactorMode, Inertia, LdlSolver, csc_from_entries, upper_pattern};

/// Sparse `L D L^T` of faer with a fixed pattern, stored in the fill-reducing
/// order.
pub struct FaerLdl {
    /// Pattern of the permuted matrix, on the triangle faer's numeric
    /// factorisation reads (upper for simplicial, lower for supernodal).
    pattern: SymbolicSparseColMat<usize>,
    values: Vec<f64>,
    /// Symbolic factorisation (with the AMD ordering). Its inner
    /// simplicial/supernodal structure describes the permuted matrix, which
    /// is what is stored, so the numeric routines on that inner structure
    /// are called directly and faer never permutes the values.
    symbolic: SymbolicCholesky<usize>,
    /// `fwd[new] = old` of the AMD permutation.
    fwd: Vec<usize>,
    tmp: Vec<f64>,
    l_values: Vec<f64>,
    work: MemBuffer,
    par: Par,
    factored: bool,
    dump: DumpRequest,
}

impl std::fmt::Debug for FaerLdl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FaerLdl")
            .field("dim", &self.dim())
            .field("nnz", &self.values.len())
            .field("nnz_factor", &self.l_values.len())
            .field("supernodal", &self.is_supernodal())
            .finish()
    }
}

/// The symbolic analysis failed (faer reports an allocation/index error).
#[derive(Clone, Debug, thiserror::Error)]
#[error("symbolic factorisation failed: {0}")]
pub struct SymbolicError(pub String);

fn symbolic(
    dim: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    side: Side,
    ordering: SymmetricOrdering<'_, usize>,
    threshold: SupernodalThreshold,
) -> Result<(SymbolicSparseColMat<usize>, SymbolicCholesky<usize>), SymbolicError> {
    let pattern = SymbolicSparseColMat::new_checked(dim, dim, col_ptr, None, row_idx);
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: threshold,
        ..Default::default()
    };
    let sym = factorize_symbolic_cholesky(pattern.as_ref(), side, ordering, params)
        .map_err(|e| SymbolicError(format!("{e:?}")))?;
    Ok((pattern, sym))
}

impl FaerLdl {
    /// Symbolic analysis of the symmetric matrix whose entries are
    /// `entries` (pairs of either triangle; `(i, j)` and `(j, i)` mean the
    /// same entry), and allocation of all buffers. Returns the solver and the
    /// value slot of every entry.
    ///
    /// `threads`: 1 = sequential, 0 = all rayon threads, `k` = `k` threads.
    pub fn new(
        dim: usize,
        entries: &[(usize, usize)],
        mode: FactorMode,
        threads: usize,
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        // 1. AMD on the upper triangle of the original matrix.
        let (cp, ri) = upper_pattern(dim, || entries.iter().copied());
        let threshold = match mode {
            FactorMode::Auto | FactorMode::Faer | FactorMode::Multifrontal => {
                SupernodalThreshold::AUTO
            }
            FactorMode::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
            FactorMode::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
        };
        let (_, sym) = symbolic(dim, cp, ri, Side::Upper, SymmetricOrdering::Amd, threshold)?;
        let sym0 = &sym;
        let supernodal = matches!(sym0.raw(), SymbolicCholeskyRaw::Supernodal(_));
        let (fwd, inv): (Vec<usize>, Vec<usize>) = match sym0.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..dim).collect(), (0..dim).collect()),
        };
        // 2. The permuted pattern on the side the numeric factorisation reads.
        let side = if supernodal { Side::Lower } else { Side::Upper };
        let permuted: Vec<(usize, usize)> = entries
            .iter()
            .map(|&(r, c)| {
                let (a, b) = (inv[r], inv[c]);
                match side {
                    Side::Upper => (a.min(b), a.max(b)),
                    Side::Lower => (a.max(b), a.min(b)),
                }
            })
            .collect();
        let (cp, ri, slot) = csc_from_entries(dim, &permuted);
        let nnz = ri.len();
        let pattern = SymbolicSparseColMat::new_checked(dim, dim, cp, None, ri);
        let par = match threads {
            1 => Par::Seq,
            k => Par::rayon(k),
        };
        let symbolic = sym;
        let req = match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => StackReq::any_of(&[
                simplicial::factorize_simplicial_numeric_ldlt_scratch::<usize, f64>(dim),
                s.solve_in_place_scratch::<f64>(1),
            ]),
            SymbolicCholeskyRaw::Supernodal(s) => StackReq::any_of(&[
                supernodal::factorize_supernodal_numeric_ldlt_scratch::<usize, f64>(
                    s,
                    par,
                    Default::default(),
                ),
                s.solve_in_place_scratch::<f64>(1, par),
            ]),
        };
        let l_values = vec![0.0; symbolic.len_val()];
        Ok((
            Self {
                values: vec![0.0; nnz],
                pattern,
                symbolic,
                fwd,
                tmp: vec![0.0; dim],
                l_values,
                work: MemBuffer::new(req),
                par,
                factored: false,
                dump: DumpRequest::from_env(),
            },
            slot,
        ))
    }

    /// Whether faer chose (or was told to use) the supernodal variant.
    pub fn is_supernodal(&self) -> bool {
        matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// Number of stored entries of the matrix (one triangle).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Number of stored entries of the factor `L` (a measure of fill-in).
    pub fn nnz_factor(&self) -> usize {
        self.l_values.len()
    }

    /// Writes the current matrix in the original order (debugging aid, see
    /// [`super::mm`]); a failure is reported on stderr, never fatal.
    fn write_dump(&self, path: &std::path::Path, inertia: Option<Inertia>) {
        let p = self.pattern.as_ref();
        let fwd = &self.fwd;
        let entries = (0..p.ncols()).flat_map(move |j| {
            let range = p.col_range(j);
            p.row_idx()[range.clone()]
                .iter()
                .zip(range)
                .map(move |(&i, k)| (fwd[i], fwd[j], k))
        });
        let values = &self.values;
        let entries = entries.map(|(i, j, k)| (i, j, values[k]));
        match write_matrix_market(path, self.dim(), entries, inertia) {
            Ok(()) => eprintln!("apex-nlp: KKT matrix written to {}", path.display()),
            Err(e) => eprintln!("apex-nlp: cannot write {}: {e}", path.display()),
        }
    }

    fn inertia(&self) -> Inertia {
        let mut inertia = Inertia::default();
        let mut count = |d: f64| {
            if d > 0.0 {
                inertia.positive += 1;
            } else if d < 0.0 {
                inertia.negative += 1;
            } else {
                inertia.zero += 1;
            }
        };
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                // The first stored entry of every column of L is its diagonal,
                // which holds D in the LDL^T variant.
                let col_ptr = s.col_ptr();
                for j in 0..s.nrows() {
                    count(self.l_values[col_ptr[j]]);
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let l = supernodal::SupernodalLdltRef::new(s, &self.l_values);
                for k in 0..s.n_supernodes() {
                    let val = l.supernode(k).val();
                    for j in 0..val.ncols() {
                        count(val[(j, j)]);
                    }
                }
            }
        }
        inertia
    }
}

impl LdlSolver for FaerLdl {
    fn dim(&self) -> usize {
        self.symbolic.nrows()
    }

    fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    fn factor(&mut self) -> Result<Inertia, FactorError> {
        self.factored = false;
        let a = SparseColMatRef::new(self.pattern.as_ref(), &self.values);
        let stack = MemStack::new(&mut self.work);
        let r = match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => simplicial::factorize_simplicial_numeric_ldlt(
                &mut self.l_values,
                a,
                LdltRegularization::default(),
                s,
                stack,
            ),
            SymbolicCholeskyRaw::Supernodal(s) => supernodal::factorize_supernodal_numeric_ldlt(
                &mut self.l_values,
                a,
                LdltRegularization::default(),
                s,
                self.par,
                stack,
                Default::default(),
            ),
        };
        let r = r.map_err(|e| match e {
            faer::linalg::cholesky::ldlt::factor::LdltError::ZeroPivot { index } => {
                FactorError::ZeroPivot(index)
            }
        });
        let r = r.map(|_| self.inertia());
        self.factored = r.is_ok();
        if let Some(path) = self.dump.next(self.dim()) {
            self.write_dump(&path, r.ok());
        }
        r
    }

    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert!(
            self.factored,
            "solve_in_place called without a valid factorisation"
        );
        let n = rhs.len();
        for (t, &f) in self.tmp.iter_mut().zip(&self.fwd) {
            *t = rhs[f];
        }
        let x = MatMut::from_column_major_slice_mut(&mut self.tmp, n, 1);
        let stack = MemStack::new(&mut self.work);
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => simplicial::SimplicialLdltRef::new(
                s,
                &self.l_values,
            )
            .solve_in_place_with_conj(Conj::No, x, self.par, stack),
            SymbolicCholeskyRaw::Supernodal(s) => supernodal::SupernodalLdltRef::new(
                s,
                &self.l_values,
            )
            .solve_in_place_with_conj(Conj::No, x, self.par, stack),
        }
        for (t, &f) in self.tmp.iter().zip(&self.fwd) {
            rhs[f] = *t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense symmetric matrix -> upper entries + values.
    fn load(a: &[Vec<f64>], mode: FactorMode) -> FaerLdl {
        let n = a.len();
        let mut entries = Vec::new();
        let mut vals = Vec::new();
        for (j, _) in a.iter().enumerate() {
            for i in 0..=j {
                if a[i][j] != 0.0 || i == j {
                    entries.push((i, j));
                    vals.push(a[i][j]);
                }
            }
        }
        let (mut ldl, slot) = FaerLdl::new(n, &entries, mode, 1).expect("symbolic");
        let v = ldl.values_mut();
        v.fill(0.0);
        for (k, &s) in slot.iter().enumerate() {
            v[s] += vals[k];
        }
        ldl
    }

    fn matvec(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
        a.iter()
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect()
    }

    /// A KKT-like matrix [H J^T; J -dc I] with H of `neg_h` negative
    /// eigenvalues on a tridiagonal band; returns it densely.
    fn kkt(n: usize, m: usize, h_shift: f64, dc: f64) -> Vec<Vec<f64>> {
        let dim = n + m;
        let mut a = vec![vec![0.0; dim]; dim];
        for i in 0..n {
            a[i][i] = 2.0 + h_shift;
            if i + 1 < n {
                a[i][i + 1] = -1.0;
                a[i + 1][i] = -1.0;
            }
        }
        for r in 0..m {
            for c in [r, r + 1, (r + 3) % n] {
                a[n + r][c] += 1.0 + 0.1 * (r as f64);
                a[c][n + r] = a[n + r][c];
            }
            a[n + r][n + r] = -dc;
        }
        a
    }

    #[test]
    fn inertia_and_residual_of_quasi_definite_kkt() {
        for mode in [FactorMode::Simplicial, FactorMode::Supernodal] {
            let (n, m) = (30, 12);
            let a = kkt(n, m, 0.5, 1e-8);
            let mut ldl = load(&a, mode);
            let inertia = ldl.factor().expect("factor");
            assert_eq!(
                inertia,
                Inertia {
                    positive: n,
                    negative: m,
                    zero: 0
                },
                "{mode:?}"
            );
            let x: Vec<f64> = (0..n + m).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut b = matvec(&a, &x);
            ldl.solve_in_place(&mut b);
            let err = b
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-9, "{mode:?}: error {err}");
        }
    }

    #[test]
    fn inertia_detects_negative_curvature() {
        // H = tridiag(-1, 2 + shift, -1) has eigenvalues
        // 2 + shift - 2 cos(k pi / (n + 1)), k = 1..n. With n = 20 and
        // shift = -2.05 the first 10 are negative and the last 10 positive.
        for mode in [FactorMode::Simplicial, FactorMode::Supernodal] {
            let n = 20;
            let shift = -2.05;
            let a = kkt(n, 0, shift, 0.0);
            let mut ldl = load(&a, mode);
            let inertia = ldl.factor().expect("factor");
            assert_eq!(inertia.negative, 10, "{mode:?}");
            assert_eq!(inertia.positive, 10, "{mode:?}");
        }
    }

    #[test]
    fn known_small_inertia() {
        // [[1, 2], [2, 1]] has eigenvalues 3 and -1.
        let a = vec![vec![1.0, 2.0], vec![2.0, 1.0]];
        let mut ldl = load(&a, FactorMode::Auto);
        let inertia = ldl.factor().expect("factor");
        assert_eq!((inertia.positive, inertia.negative), (1, 1));
        // diag(1, -2, 3, -4)
        let d = [1.0, -2.0, 3.0, -4.0];
        let a: Vec<Vec<f64>> = (0..4)
            .map(|i| (0..4).map(|j| if i == j { d[i] } else { 0.0 }).collect())
            .collect();
        let mut ldl = load(&a, FactorMode::Auto);
        let inertia = ldl.factor().expect("factor");
        assert_eq!((inertia.positive, inertia.negative), (2, 2));
    }

    #[test]
    fn singular_matrix_reports_zero_pivot() {
        let a = vec![vec![1.0, 1.0], vec![1.0, 1.0]];
        let mut ldl = load(&a, FactorMode::Simplicial);
        assert!(matches!(ldl.factor(), Err(FactorError::ZeroPivot(_))));
    }

    #[test]
    fn refactor_with_new_values_reuses_symbolic() {
        let (n, m) = (15, 5);
        let a1 = kkt(n, m, 0.5, 1e-6);
        let mut ldl = load(&a1, FactorMode::Auto);
        ldl.factor().expect("factor");
        // New values, same pattern: scale everything.
        for v in ldl.values_mut() {
            *v *= 3.0;
        }
        ldl.factor().expect("refactor");
        let x: Vec<f64> = (0..n + m).map(|i| i as f64).collect();
        let a3: Vec<Vec<f64>> = a1
            .iter()
            .map(|r| r.iter().map(|v| 3.0 * v).collect())
            .collect();
        let mut b = matvec(&a3, &x);
        ldl.solve_in_place(&mut b);
        let err = b
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-8, "error {err}");
    }
}

//! Small dense kernels of the multifrontal factorisation.
//!
//! The fronts of the lap-time KKT matrices are small (tens of rows), where
//! the call overhead of a general dense library dominates. These kernels
//! have none; they are generic over `pulp`'s [`Simd`] so that one
//! run-time dispatch per factorisation ([`pulp::Arch::dispatch`], safe)
//! compiles the whole numeric phase for AVX2 + FMA when the CPU has it.
//! The register-blocked update ([`update`]) is the classic GEMM
//! micro-kernel shape (Goto and van de Geijn 2008, "Anatomy of
//! high-performance matrix multiplication", ACM TOMS 34(3)): a block of
//! `2 x lanes` rows by 4 columns kept in registers while the inner
//! dimension streams.

use pulp::Simd;
use pulp::bytemuck;

/// `a * b + c`, fused when the instruction set has FMA (where
/// `f64::mul_add` would otherwise be a slow library call).
#[inline(always)]
pub(crate) fn madd<S: Simd>(a: f64, b: f64, c: f64) -> f64 {
    if S::IS_SCALAR {
        a * b + c
    } else {
        a.mul_add(b, c)
    }
}

#[inline(always)]
fn load<S: Simd>(s: &[f64]) -> S::f64s {
    bytemuck::pod_read_unaligned(bytemuck::cast_slice(&s[..S::F64_LANES]))
}

#[inline(always)]
fn store<S: Simd>(s: &mut [f64], v: S::f64s) {
    s[..S::F64_LANES].copy_from_slice(bytemuck::cast_slice(std::slice::from_ref(&v)));
}

/// `len <= lanes` values from `s[off..]`, zero-padded.
#[inline(always)]
fn pload<S: Simd>(simd: S, s: &[f64], off: usize, len: usize) -> S::f64s {
    if len == 0 {
        simd.splat_f64s(0.0)
    } else {
        simd.partial_load_f64s(&s[off..off + len])
    }
}

#[inline(always)]
fn pstore<S: Simd>(simd: S, s: &mut [f64], off: usize, len: usize, v: S::f64s) {
    if len > 0 {
        simd.partial_store_f64s(&mut s[off..off + len], v);
    }
}

/// Operands of `u = base - a w^T`: `a(i, t) = a[t * lda + i]`, `w(j, t) =
/// w[t * ldw + j]`, `base(i, j) = src[j * ldsrc + i]` (or `u` itself when
/// `src` is `None`), `u(i, j) = u[j * ldu + i]`, `t < kk`.
pub(crate) struct Update<'a> {
    pub kk: usize,
    pub a: &'a [f64],
    pub lda: usize,
    pub w: &'a [f64],
    pub ldw: usize,
    pub src: Option<(&'a [f64], usize)>,
}

/// One block: rows `i0..i0 + rows` (`rows = 2 * lanes` when `FULL`, else
/// fewer), columns `j0..j0 + NC`.
#[inline(always)]
fn block<S: Simd, const NC: usize, const FULL: bool>(
    simd: S,
    op: &Update<'_>,
    u: &mut [f64],
    ldu: usize,
    i0: usize,
    rows: usize,
    j0: usize,
) {
    let lanes = S::F64_LANES;
    let zero = simd.splat_f64s(0.0);
    let mut acc0 = [zero; NC];
    let mut acc1 = [zero; NC];
    let (r0, r1) = if FULL {
        (lanes, lanes)
    } else {
        (rows.min(lanes), rows.saturating_sub(lanes))
    };
    for t in 0..op.kk {
        // One slice of exactly the block's rows (and columns) per `t`: one
        // bounds check each, the loads inside them need none.
        let ao = t * op.lda + i0;
        let ap = &op.a[ao..ao + rows];
        let (a0, a1) = if FULL {
            let (p0, p1) = ap.split_at(lanes);
            (load::<S>(p0), load::<S>(p1))
        } else {
            (pload(simd, ap, 0, r0), pload(simd, ap, lanes, r1))
        };
        let wo = t * op.ldw + j0;
        let wp: &[f64; NC] = op.w[wo..wo + NC].try_into().expect("NC columns");
        for c in 0..NC {
            let b = simd.splat_f64s(wp[c]);
            acc0[c] = simd.mul_add_f64s(a0, b, acc0[c]);
            acc1[c] = simd.mul_add_f64s(a1, b, acc1[c]);
        }
    }
    for c in 0..NC {
        let col = j0 + c;
        let (b0, b1) = match op.src {
            Some((src, ld)) => {
                let sp = &src[col * ld + i0..];
                if FULL {
                    (load::<S>(sp), load::<S>(&sp[lanes..]))
                } else {
                    (pload(simd, sp, 0, r0), pload(simd, sp, lanes, r1))
                }
            }
            None => {
                let sp = &u[col * ldu + i0..];
                if FULL {
                    (load::<S>(sp), load::<S>(&sp[lanes..]))
                } else {
                    (pload(simd, sp, 0, r0), pload(simd, sp, lanes, r1))
                }
            }
        };
        let v0 = simd.sub_f64s(b0, acc0[c]);
        let v1 = simd.sub_f64s(b1, acc1[c]);
        let up = &mut u[col * ldu + i0..];
        if FULL {
            store::<S>(up, v0);
            store::<S>(&mut up[lanes..], v1);
        } else {
            pstore(simd, up, 0, r0, v0);
            pstore(simd, up, lanes, r1, v1);
        }
    }
}

#[inline(always)]
fn column_block<S: Simd, const NC: usize>(
    simd: S,
    op: &Update<'_>,
    u: &mut [f64],
    ldu: usize,
    m: usize,
    i_start: usize,
    j0: usize,
) {
    let mr = 2 * S::F64_LANES;
    let mut i0 = i_start;
    while i0 + mr <= m {
        block::<S, NC, true>(simd, op, u, ldu, i0, mr, j0);
        i0 += mr;
    }
    if i0 < m {
        block::<S, NC, false>(simd, op, u, ldu, i0, m - i0, j0);
    }
}

/// `u(i, j) = base(i, j) - sum_t a(i, t) w(j, t)` for columns `j < n` and
/// rows `i` in `j..m` (`lower`) or `0..m`.
#[inline(always)]
pub(crate) fn update<S: Simd>(
    simd: S,
    op: &Update<'_>,
    m: usize,
    n: usize,
    lower: bool,
    u: &mut [f64],
    ldu: usize,
) {
    let mut j0 = 0;
    while j0 < n {
        let i_start = if lower { j0 } else { 0 };
        match n - j0 {
            1 => column_block::<S, 1>(simd, op, u, ldu, m, i_start, j0),
            2 => column_block::<S, 2>(simd, op, u, ldu, m, i_start, j0),
            3 => column_block::<S, 3>(simd, op, u, ldu, m, i_start, j0),
            _ => column_block::<S, 4>(simd, op, u, ldu, m, i_start, j0),
        }
        j0 += 4;
    }
}

/// `y -= alpha * x` elementwise (lengths: the shorter of the two).
#[inline(always)]
pub(crate) fn axpy_neg<S: Simd>(simd: S, y: &mut [f64], alpha: f64, x: &[f64]) {
    let n = x.len().min(y.len());
    let lanes = S::F64_LANES;
    let na = simd.splat_f64s(-alpha);
    // Whole vectors, then the scalar tail (exact chunks: no per-vector
    // bounds checks).
    let (y, x) = (&mut y[..n], &x[..n]);
    let mut yc = y.chunks_exact_mut(lanes);
    let mut xc = x.chunks_exact(lanes);
    for (yv, xv) in (&mut yc).zip(&mut xc) {
        let v = simd.mul_add_f64s(na, load::<S>(xv), load::<S>(yv));
        store::<S>(yv, v);
    }
    for (yi, &xi) in yc.into_remainder().iter_mut().zip(xc.remainder()) {
        *yi = madd::<S>(-alpha, xi, *yi);
    }
}

/// `sum x_i y_i` (lengths: the shorter of the two), two vector
/// accumulators, then the scalar tail.
#[inline(always)]
pub(crate) fn dot<S: Simd>(simd: S, x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    let lanes = S::F64_LANES;
    let mut a0 = simd.splat_f64s(0.0);
    let mut a1 = a0;
    let (x, y) = (&x[..n], &y[..n]);
    let mut xc = x.chunks_exact(2 * lanes);
    let mut yc = y.chunks_exact(2 * lanes);
    for (xv, yv) in (&mut xc).zip(&mut yc) {
        let (x0, x1) = xv.split_at(lanes);
        let (y0, y1) = yv.split_at(lanes);
        a0 = simd.mul_add_f64s(load::<S>(x0), load::<S>(y0), a0);
        a1 = simd.mul_add_f64s(load::<S>(x1), load::<S>(y1), a1);
    }
    let (mut xr, mut yr) = (xc.remainder(), yc.remainder());
    if xr.len() >= lanes {
        a0 = simd.mul_add_f64s(load::<S>(xr), load::<S>(yr), a0);
        (xr, yr) = (&xr[lanes..], &yr[lanes..]);
    }
    let mut s = simd.reduce_sum_f64s(simd.add_f64s(a0, a1));
    for (a, b) in xr.iter().zip(yr) {
        s = madd::<S>(*a, *b, s);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Check {
        kk: usize,
        m: usize,
        n: usize,
        lower: bool,
        in_place: bool,
    }

    impl pulp::WithSimd for Check {
        type Output = ();
        fn with_simd<S: Simd>(self, simd: S) {
            let Check {
                kk,
                m,
                n,
                lower,
                in_place,
            } = self;
            let lda = m.max(n) + 3;
            let a: Vec<f64> = (0..lda * kk).map(|i| (i as f64 * 0.7).sin()).collect();
            let w: Vec<f64> = (0..lda * kk).map(|i| (i as f64 * 0.3).cos()).collect();
            let ldu = m + 1;
            let c: Vec<f64> = (0..ldu * n).map(|i| i as f64).collect();
            let mut u = if in_place {
                c.clone()
            } else {
                vec![f64::NAN; ldu * n]
            };
            let op = Update {
                kk,
                a: &a,
                lda,
                w: &w,
                ldw: lda,
                src: if in_place { None } else { Some((&c, ldu)) },
            };
            update(simd, &op, m, n, lower, &mut u, ldu);
            for j in 0..n {
                for i in (if lower { j } else { 0 })..m {
                    let mut s = c[j * ldu + i];
                    for t in 0..kk {
                        s -= a[t * lda + i] * w[t * lda + j];
                    }
                    let got = u[j * ldu + i];
                    assert!(
                        (got - s).abs() < 1e-12,
                        "kk {kk} m {m} n {n} lower {lower} ({i}, {j}): {got} vs {s}"
                    );
                }
            }
        }
    }

    #[test]
    fn update_matches_naive() {
        for (kk, m, n) in [
            (1, 1, 1),
            (3, 5, 5),
            (4, 8, 8),
            (7, 13, 13),
            (16, 37, 37),
            (5, 20, 9),
            (2, 3, 7),
        ] {
            for lower in [false, true] {
                for in_place in [false, true] {
                    let chk = || Check {
                        kk,
                        m,
                        n,
                        lower,
                        in_place,
                    };
                    pulp::Arch::new().dispatch(chk());
                    pulp::Scalar::new().vectorize(chk());
                }
            }
        }
    }

    struct DotAxpy(usize);

    impl pulp::WithSimd for DotAxpy {
        type Output = ();
        fn with_simd<S: Simd>(self, simd: S) {
            let n = self.0;
            let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
            let y: Vec<f64> = (0..n + 2).map(|i| i as f64 * 0.5).collect();
            // sum_i i^2 / 2 = (n - 1) n (2n - 1) / 12.
            let nf = n as f64;
            let d = dot(simd, &x, &y);
            assert!(
                (d - (nf - 1.0) * nf * (2.0 * nf - 1.0) / 12.0).abs() < 1e-9,
                "n {n}: {d}"
            );
            let mut z = y.clone();
            axpy_neg(simd, &mut z, 2.0, &x);
            for i in 0..n + 2 {
                let want = if i < n {
                    -1.5 * i as f64
                } else {
                    i as f64 * 0.5
                };
                assert!((z[i] - want).abs() < 1e-12, "n {n}, i {i}: {}", z[i]);
            }
        }
    }

    #[test]
    fn dot_and_axpy() {
        for n in [0, 1, 3, 4, 5, 7, 8, 9, 11, 16, 17, 33] {
            pulp::Arch::new().dispatch(DotAxpy(n));
            pulp::Scalar::new().vectorize(DotAxpy(n));
        }
    }
}

//! Eigenvalues and selected eigenvectors of a general real matrix: balancing (Parlett–Reinsch),
//! real Schur form A = Q T Qᵀ (nalgebra `try_schur`, bounded iterations), then eigenvectors by
//! back-substitution in the quasi-triangular T (as LAPACK's `dtrevc`) and v = D Q w.
//!
//! nalgebra gives eigenvalues only for non-symmetric matrices; computing the few eigenvectors
//! we need from its Schur factors avoids a second linear-algebra stack (faer) and its build
//! time, at a cost of O(n²) per eigenvector.

pub use crate::complex::C64;
use nalgebra::{linalg::balancing::balance_parlett_reinsch, DMatrix, DVector};

/// An eigenvalue with its (optional) right eigenvector, normalized to unit 2-norm.
#[derive(Debug, Clone)]
pub struct EigenPair {
    pub value: C64,
    pub vector: Option<DVector<C64>>,
}

/// Real Schur factorization of a balanced matrix, ready to give eigenpairs.
pub struct SchurFactors {
    q: DMatrix<f64>,
    t: DMatrix<f64>,
    scale: DVector<f64>,
    /// (start row, size) of each diagonal block of T.
    blocks: Vec<(usize, usize)>,
    /// max |T_ij|, for the singularity guard of the back-substitution.
    t_norm: f64,
}

impl SchurFactors {
    /// Factorizes `a`; `None` if the QR iteration does not converge in 100·n sweeps.
    pub fn new(mut a: DMatrix<f64>) -> Option<SchurFactors> {
        let n = a.nrows();
        if a.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let scale = balance_parlett_reinsch(&mut a);
        let (q, t) = a.try_schur(f64::EPSILON, 100 * n.max(10))?.unpack();
        let mut blocks = Vec::with_capacity(n);
        let mut m = 0;
        while m < n {
            if m + 1 < n && t[(m + 1, m)] != 0.0 {
                blocks.push((m, 2));
                m += 2;
            } else {
                blocks.push((m, 1));
                m += 1;
            }
        }
        let t_norm = t.amax().max(f64::MIN_POSITIVE);
        Some(SchurFactors {
            t_norm,
            q,
            t,
            scale,
            blocks,
        })
    }

    /// All eigenvalues, in the order of T's diagonal blocks; for each block the index of the
    /// block is returned alongside so that [`SchurFactors::eigenvector`] can be called.
    pub fn eigenvalues(&self) -> Vec<(C64, usize)> {
        let mut out = Vec::with_capacity(self.t.nrows());
        for (bi, &(m, s)) in self.blocks.iter().enumerate() {
            if s == 1 {
                out.push((C64::new(self.t[(m, m)], 0.0), bi));
            } else {
                for l in block_eigenvalues(&self.t, m) {
                    out.push((l, bi));
                }
            }
        }
        out
    }

    /// Right eigenvector for eigenvalue `lambda` of block `block`, restricted to the first
    /// `rows` components (pass n for the whole vector), normalized to unit 2-norm over them.
    pub fn eigenvector(&self, lambda: C64, block: usize, rows: usize) -> DVector<C64> {
        let t = &self.t;
        let n = t.nrows();
        let (k, s) = self.blocks[block];
        let end = k + s;
        let mut w = vec![C64::new(0.0, 0.0); end];
        if s == 1 {
            w[k] = C64::new(1.0, 0.0);
        } else {
            let (a, b) = (t[(k, k)], t[(k, k + 1)]);
            let (c, d) = (t[(k + 1, k)], t[(k + 1, k + 1)]);
            if b != 0.0 {
                w[k] = C64::new(b, 0.0);
                w[k + 1] = lambda - a;
            } else {
                w[k] = lambda - d;
                w[k + 1] = C64::new(c, 0.0);
            }
        }
        let small = f64::EPSILON * self.t_norm;
        // Column-oriented back-substitution: rhs = −T[0..r, cols solved] · w, updated as each
        // block is solved (contiguous column access in the column-major T).
        let (mut rr, mut ri) = (vec![0.0; end], vec![0.0; end]);
        let data = t.as_slice();
        let subtract = |col: usize, wc: C64, upto: usize, rr: &mut [f64], ri: &mut [f64]| {
            let c = &data[col * n..col * n + upto];
            for i in 0..upto {
                rr[i] -= wc.re * c[i];
                ri[i] -= wc.im * c[i];
            }
        };
        for (col, &wc) in w.iter().enumerate().skip(k) {
            subtract(col, wc, k, &mut rr, &mut ri);
        }
        for bi in (0..block).rev() {
            let (r, sz) = self.blocks[bi];
            if sz == 1 {
                let mut den = C64::new(t[(r, r)], 0.0) - lambda;
                if den.norm() < small {
                    den = C64::new(small, 0.0);
                }
                w[r] = C64::new(rr[r], ri[r]) / den;
            } else {
                let (r0, r1) = (C64::new(rr[r], ri[r]), C64::new(rr[r + 1], ri[r + 1]));
                let a = C64::new(t[(r, r)], 0.0) - lambda;
                let b = C64::new(t[(r, r + 1)], 0.0);
                let c = C64::new(t[(r + 1, r)], 0.0);
                let d = C64::new(t[(r + 1, r + 1)], 0.0) - lambda;
                let mut det = a * d - b * c;
                if det.norm() < small * small {
                    det = C64::new(small * small, 0.0);
                }
                w[r] = (r0 * d - b * r1) / det;
                w[r + 1] = (a * r1 - c * r0) / det;
            }
            for (col, &wc) in w.iter().enumerate().skip(r).take(sz) {
                subtract(col, wc, r, &mut rr, &mut ri);
            }
            let big = w[r..r + sz].iter().fold(0.0f64, |m, x| m.max(x.norm()));
            if big > 1e100 {
                for x in w.iter_mut() {
                    *x /= big;
                }
                for x in rr.iter_mut().chain(ri.iter_mut()) {
                    *x /= big;
                }
            }
        }
        let rows = rows.min(n);
        let mut re = vec![0.0; rows];
        let mut im = vec![0.0; rows];
        for (j, wj) in w.iter().enumerate() {
            let col = &self.q.as_slice()[j * n..j * n + rows];
            for i in 0..rows {
                re[i] += wj.re * col[i];
                im[i] += wj.im * col[i];
            }
        }
        let mut v = DVector::from_fn(rows, |i, _| C64::new(re[i], im[i]) * self.scale[i]);
        let norm = v.norm();
        if norm > 0.0 {
            v /= C64::new(norm, 0.0);
        }
        v
    }
}

fn block_eigenvalues(t: &DMatrix<f64>, m: usize) -> [C64; 2] {
    let (a, b, c, d) = (t[(m, m)], t[(m, m + 1)], t[(m + 1, m)], t[(m + 1, m + 1)]);
    let half_tr = 0.5 * (a + d);
    let half_diff = 0.5 * (a - d);
    let disc = half_diff * half_diff + b * c;
    if disc < 0.0 {
        let im = (-disc).sqrt();
        [C64::new(half_tr, im), C64::new(half_tr, -im)]
    } else {
        let re = disc.sqrt();
        [C64::new(half_tr + re, 0.0), C64::new(half_tr - re, 0.0)]
    }
}

/// All eigenvalues of `a` (values only): the values-only QR iteration ([`crate::hqr`]), and
/// the full Schur form if that does not converge; `None` if neither does.
pub fn eigenvalues(a: DMatrix<f64>) -> Option<Vec<C64>> {
    crate::hqr::eigenvalues_only(a.clone()).or_else(|| {
        Some(
            SchurFactors::new(a)?
                .eigenvalues()
                .into_iter()
                .map(|(l, _)| l)
                .collect(),
        )
    })
}

/// A random non-symmetric n × n matrix (xorshift from `seed`, entries in ±0.5) whose rows and
/// columns are scaled by 10^(k − spread), k = 0..2·spread, as in the badly scaled aeroelastic
/// matrix; the spectrum is that of the unscaled matrix.
#[cfg(test)]
pub(crate) fn random_scaled_matrix(n: usize, seed: u64, spread: i32) -> DMatrix<f64> {
    let mut s = seed;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s as f64 / u64::MAX as f64) - 0.5
    };
    let mut a = DMatrix::from_fn(n, n, |_, _| rnd());
    for i in 0..n {
        let f = 10f64.powi((i as i32 % (2 * spread + 1)) - spread);
        a.row_mut(i).scale_mut(f);
        a.column_mut(i).scale_mut(1.0 / f);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Residual ‖A v − λ v‖ of every computed eigenpair of a random non-symmetric matrix.
    #[test]
    fn eigenpairs_have_small_residual() {
        let n = 40;
        let a = random_scaled_matrix(n, 7, 3);
        let f = SchurFactors::new(a.clone()).unwrap();
        let ac = a.map(|x| C64::new(x, 0.0));
        let vals = f.eigenvalues();
        assert_eq!(vals.len(), n);
        for (l, b) in vals {
            let v = f.eigenvector(l, b, n);
            let r = (&ac * &v - &v * l).norm();
            assert!(r < 1e-9 * (1.0 + l.norm()), "residual {r} for {l}");
        }
    }

    /// Eigenvalues of a damped oscillator matrix are −ζω ± iω√(1−ζ²).
    #[test]
    fn damped_oscillator() {
        let (w, z) = (3.0f64, 0.1f64);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let vals = eigenvalues(a).unwrap();
        let wd = w * (1.0 - z * z).sqrt();
        assert!(vals
            .iter()
            .any(|l| (l - C64::new(-z * w, wd)).norm() < 1e-12));
    }
}

//! Eigenvalues only of a general real matrix: balancing, Hessenberg reduction (nalgebra), then
//! the Francis double-shift QR iteration on the Hessenberg matrix without accumulating the
//! orthogonal factor (EISPACK `hqr`; Press et al., *Numerical Recipes*, §11.6), with an
//! exceptional shift every 10 iterations on one eigenvalue and at most 30·max(10, n) iterations
//! in all (LAPACK `dlahqr`'s limits: the clustered eigenvalues of identical absorbers converge
//! slowly). About half the work of the full Schur form with its factor, for the flutter-speed
//! search (MODEL.md §6), which needs only the largest real part.

use crate::complex::C64;
use nalgebra::{linalg::balancing::balance_parlett_reinsch, linalg::Hessenberg, DMatrix};

/// Iterations between exceptional shifts on one eigenvalue.
const EXCEPTIONAL_SHIFT_EVERY: usize = 10;

/// All eigenvalues of `a`, or `None` for a non-finite matrix or a QR iteration that does not
/// converge in 30·max(10, n) iterations.
pub fn eigenvalues_only(mut a: DMatrix<f64>) -> Option<Vec<C64>> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n || a.iter().any(|x| !x.is_finite()) {
        return None;
    }
    balance_parlett_reinsch(&mut a);
    let h = Hessenberg::new(a).unpack_h();
    hessenberg_eigenvalues(h)
}

/// `x` with the sign of `y` (Fortran `SIGN`).
fn sign(x: f64, y: f64) -> f64 {
    if y >= 0.0 {
        x.abs()
    } else {
        -x.abs()
    }
}

/// 1-based access `at!(hs, n; i, j)` = h[i−1, j−1] to the column-major Hessenberg matrix of
/// order n, so that the code reads line for line like the reference.
macro_rules! at {
    ($hs:ident, $n:ident; $i:expr, $j:expr) => {
        $hs[($i - 1) + ($j - 1) * $n]
    };
}

/// The eigenvalues of the upper Hessenberg matrix `h` (destroyed), deflating one or two roots
/// at a time from the bottom (index `nn`) and sweeping the active block `l..=nn` otherwise.
fn hessenberg_eigenvalues(mut h: DMatrix<f64>) -> Option<Vec<C64>> {
    let n = h.nrows();
    let hs = h.as_mut_slice();
    let mut wr = vec![0.0; n + 1];
    let mut wi = vec![0.0; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in (i.max(2) - 1)..=n {
            anorm += at!(hs, n; i, j).abs();
        }
    }
    let mut nn = n;
    // Sum of the exceptional shifts so far.
    let mut t = 0.0;
    let mut budget = 30 * n.max(10);
    while nn >= 1 {
        let mut its = 0;
        loop {
            let l = small_subdiagonal(hs, n, nn, anorm);
            let mut x = at!(hs, n; nn, nn);
            if l == nn {
                // One root found.
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
            } else {
                let mut y = at!(hs, n; nn - 1, nn - 1);
                let mut w = at!(hs, n; nn, nn - 1) * at!(hs, n; nn - 1, nn);
                if l == nn - 1 {
                    // Two roots found.
                    let (re, im) = two_roots(x, y, w, t);
                    (wr[nn - 1], wr[nn]) = (re[0], re[1]);
                    (wi[nn - 1], wi[nn]) = (im[0], im[1]);
                    nn = nn.saturating_sub(2);
                } else {
                    // No roots yet: a double-shift QR sweep on rows and columns l..nn.
                    if budget == 0 {
                        return None;
                    }
                    budget -= 1;
                    if its > 0 && its % EXCEPTIONAL_SHIFT_EVERY == 0 {
                        t += x;
                        for i in 1..=nn {
                            at!(hs, n; i, i) -= x;
                        }
                        let s = at!(hs, n; nn, nn - 1).abs() + at!(hs, n; nn - 1, nn - 2).abs();
                        x = 0.75 * s;
                        y = x;
                        w = -0.4375 * s * s;
                    }
                    its += 1;
                    let (m, pqr) = sweep_start(hs, n, l, nn, [x, y, w]);
                    for i in (m + 2)..=nn {
                        at!(hs, n; i, i - 2) = 0.0;
                        if i != m + 2 {
                            at!(hs, n; i, i - 3) = 0.0;
                        }
                    }
                    double_qr_step(hs, n, l, m, nn, pqr);
                }
            }
            if nn < 2 || l + 1 >= nn {
                break;
            }
        }
    }
    let values: Vec<C64> = (1..=n).map(|i| C64::new(wr[i], wi[i])).collect();
    values
        .iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(values)
}

/// The row l ≤ nn where the active block starts: the lowest l with a negligible subdiagonal
/// element h[l, l−1] (set to zero), or 1.
fn small_subdiagonal(hs: &mut [f64], n: usize, nn: usize, anorm: f64) -> usize {
    let mut l = nn;
    while l >= 2 {
        let mut s = at!(hs, n; l - 1, l - 1).abs() + at!(hs, n; l, l).abs();
        if s == 0.0 {
            s = anorm;
        }
        if at!(hs, n; l, l - 1).abs() + s == s {
            at!(hs, n; l, l - 1) = 0.0;
            break;
        }
        l -= 1;
    }
    l
}

/// The two eigenvalues (real parts, imaginary parts) of the trailing 2 × 2 block with
/// diagonal x (bottom), y and off-diagonal product w, shifted back by t.
fn two_roots(x: f64, y: f64, w: f64, t: f64) -> ([f64; 2], [f64; 2]) {
    let p = 0.5 * (y - x);
    let q = p * p + w;
    let mut z = q.abs().sqrt();
    let x = x + t;
    if q >= 0.0 {
        z = p + sign(z, p);
        let second = if z != 0.0 { x - w / z } else { x + z };
        ([x + z, second], [0.0, 0.0])
    } else {
        ([x + p, x + p], [-z, z])
    }
}

/// The row m ≥ l where the double-shift sweep starts (two consecutive small subdiagonal
/// elements) for the shifts given by x, y, w, and the first column (p, q, r) of the shifted
/// product there, scaled to unit 1-norm.
fn sweep_start(
    hs: &[f64],
    n: usize,
    l: usize,
    nn: usize,
    [x, y, w]: [f64; 3],
) -> (usize, [f64; 3]) {
    let mut m = nn - 2;
    loop {
        let z = at!(hs, n; m, m);
        let r = x - z;
        let s = y - z;
        let p = (r * s - w) / at!(hs, n; m + 1, m) + at!(hs, n; m, m + 1);
        let q = at!(hs, n; m + 1, m + 1) - z - r - s;
        let r = at!(hs, n; m + 2, m + 1);
        let s = p.abs() + q.abs() + r.abs();
        let (p, q, r) = (p / s, q / s, r / s);
        if m == l {
            return (m, [p, q, r]);
        }
        let u = at!(hs, n; m, m - 1).abs() * (q.abs() + r.abs());
        let v =
            p.abs() * (at!(hs, n; m - 1, m - 1).abs() + z.abs() + at!(hs, n; m + 1, m + 1).abs());
        if u + v == v {
            return (m, [p, q, r]);
        }
        m -= 1;
    }
}

/// The double QR step on rows l..nn and columns m..nn, chasing the bulge started by the
/// column (p, q, r) with one 3 × 3 (last: 2 × 2) reflector per k.
fn double_qr_step(hs: &mut [f64], n: usize, l: usize, m: usize, nn: usize, [p0, q0, r0]: [f64; 3]) {
    let (mut p, mut q, mut r) = (p0, q0, r0);
    let mut x = 0.0;
    for k in m..nn {
        if k != m {
            p = at!(hs, n; k, k - 1);
            q = at!(hs, n; k + 1, k - 1);
            r = 0.0;
            if k != nn - 1 {
                r = at!(hs, n; k + 2, k - 1);
            }
            x = p.abs() + q.abs() + r.abs();
            if x != 0.0 {
                p /= x;
                q /= x;
                r /= x;
            }
        }
        let s = sign((p * p + q * q + r * r).sqrt(), p);
        if s != 0.0 {
            if k == m {
                if l != m {
                    at!(hs, n; k, k - 1) = -at!(hs, n; k, k - 1);
                }
            } else {
                at!(hs, n; k, k - 1) = -s * x;
            }
            p += s;
            x = p / s;
            let y = q / s;
            let z = r / s;
            q /= p;
            r /= p;
            let three = k != nn - 1;
            reflect_from_left(hs, n, k, nn, three, [q, r, x, y, z]);
            let mmin = if nn < k + 3 { nn } else { k + 3 };
            reflect_from_right(hs, n, k, l..=mmin, three, [q, r, x, y, z]);
        }
    }
}

/// The double-shift reflector P = I − [x y z]ᵀ[1 q r] applied from the left to rows k, k+1
/// (and k+2 if `three`) of columns k..=nn (1-based, column-major storage of order n): the
/// first loop of the QR step of `hqr`, one contiguous column piece at a time.
fn reflect_from_left(hs: &mut [f64], n: usize, k: usize, nn: usize, three: bool, c: [f64; 5]) {
    let [q, r, x, y, z] = c;
    for j in k..=nn {
        let base = (j - 1) * n + (k - 1);
        if three {
            let v = &mut hs[base..base + 3];
            let p = v[0] + q * v[1] + r * v[2];
            v[2] -= p * z;
            v[1] -= p * y;
            v[0] -= p * x;
        } else {
            let v = &mut hs[base..base + 2];
            let p = v[0] + q * v[1];
            v[1] -= p * y;
            v[0] -= p * x;
        }
    }
}

/// The same reflector applied from the right to columns k, k+1 (and k+2 if `three`) of the
/// rows `rows` (1-based): the second loop of the QR step, down three contiguous columns.
fn reflect_from_right(
    hs: &mut [f64],
    n: usize,
    k: usize,
    rows: std::ops::RangeInclusive<usize>,
    three: bool,
    c: [f64; 5],
) {
    let [q, r, x, y, z] = c;
    let (lo, hi) = (rows.start() - 1, *rows.end());
    let width = if three { 3 } else { 2 };
    let cols = &mut hs[(k - 1) * n..(k - 1 + width) * n];
    let (c0, rest) = cols.split_at_mut(n);
    let (c1, c2) = rest.split_at_mut(n);
    let (c0, c1) = (&mut c0[lo..hi], &mut c1[lo..hi]);
    if three {
        let c2 = &mut c2[lo..hi];
        for ((a, b), c) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
            let p = x * *a + y * *b + z * *c;
            *c -= p * r;
            *b -= p * q;
            *a -= p;
        }
    } else {
        for (a, b) in c0.iter_mut().zip(c1.iter_mut()) {
            let p = x * *a + y * *b;
            *b -= p * q;
            *a -= p;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigen::{random_scaled_matrix, SchurFactors};

    /// Sorted for comparison: by real part, then imaginary part.
    fn sorted(mut v: Vec<C64>) -> Vec<C64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    /// The same spectrum as the full Schur route (nalgebra), to 1e-9 relative, on random
    /// badly scaled matrices of several sizes, every eigenvalue matched.
    #[test]
    fn matches_schur_eigenvalues() {
        for (n, seed) in [
            (1, 3),
            (2, 5),
            (3, 11),
            (7, 13),
            (40, 17),
            (92, 19),
            (120, 23),
        ] {
            let a = random_scaled_matrix(n, seed, 3);
            let fast = sorted(eigenvalues_only(a.clone()).unwrap());
            let reference = sorted(
                SchurFactors::new(a)
                    .unwrap()
                    .eigenvalues()
                    .into_iter()
                    .map(|(l, _)| l)
                    .collect(),
            );
            assert_eq!(fast.len(), n);
            let scale = reference.iter().map(|l| l.norm()).fold(1.0, f64::max);
            for (f, r) in fast.iter().zip(&reference) {
                assert!((f - r).norm() < 1e-9 * scale, "n = {n}: {f} vs {r}");
            }
        }
    }

    /// Known spectra: a diagonal matrix, a rotation block with repeated eigenvalues, and a
    /// non-finite matrix refused (the damped oscillator is `eigen`'s test, through
    /// `eigen::eigenvalues`).
    #[test]
    fn known_spectra_and_refusals() {
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, -1.0, 2.0, 0.0]));
        let v = sorted(eigenvalues_only(d).unwrap());
        let want = [-1.0, 0.0, 2.0, 3.0];
        assert!(v
            .iter()
            .zip(want)
            .all(|(l, x)| (l - C64::new(x, 0.0)).norm() < 1e-14));
        let mut r = DMatrix::zeros(4, 4);
        for b in [0, 2] {
            r[(b, b + 1)] = 1.0;
            r[(b + 1, b)] = -1.0;
        }
        let v = eigenvalues_only(r).unwrap();
        assert!(v
            .iter()
            .all(|l| (l.norm() - 1.0).abs() < 1e-12 && l.re.abs() < 1e-12));
        let mut bad = DMatrix::identity(3, 3);
        bad[(1, 2)] = f64::NAN;
        assert!(eigenvalues_only(bad).is_none());
    }
}

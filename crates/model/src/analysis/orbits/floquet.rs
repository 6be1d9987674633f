//! Floquet multipliers of a periodic orbit from its monodromy matrix M = ∂φ/∂x₀(x₀, T), and
//! the classification of their crossings of the unit circle.
//!
//! M always has the trivial multiplier 1 with eigenvector f(x₀) (a shift along the orbit). It
//! is removed by Wielandt deflation, M' = M − v uᵀ with v = f(x₀), u = v/(vᵀv): M' has the
//! spectrum of M with that 1 replaced by 0, so near a fold — where a second multiplier
//! approaches 1 — the trivial one is not confused with it. The orbit is (linearly) stable when
//! every nontrivial multiplier lies inside the unit circle.
//!
//! Crossings (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., §7.5): a real
//! multiplier through +1 is a fold of cycles (or, if the parameter does not turn back, a
//! branch point), a real one through −1 a period doubling, a complex pair e^{±iϑ} a
//! Neimark–Sacker (torus) bifurcation.

use crate::eigen::C64;
use nalgebra::DMatrix;
use serde::Serialize;

/// A multiplier counts as unstable when its modulus exceeds 1 + this margin (the multipliers
/// are accurate to ~1e-7 at the default tolerances; the margin keeps a multiplier that sits
/// on the circle from flickering).
pub const UNSTABLE_MARGIN: f64 = 1e-6;

/// Nontrivial Floquet multipliers (n − 1 of them), by decreasing modulus.
pub fn nontrivial_multipliers(
    monodromy: &DMatrix<f64>,
    flow_direction: &[f64],
) -> Result<Vec<C64>, String> {
    let n = monodromy.nrows();
    let v = nalgebra::DVector::from_column_slice(flow_direction);
    let vv = v.norm_squared();
    let deflated = if vv > 0.0 && vv.is_finite() {
        monodromy - &v * (v.transpose() / vv)
    } else {
        monodromy.clone()
    };
    let mut values = crate::eigen::eigenvalues(deflated)
        .ok_or_else(|| "the eigenvalues of the monodromy matrix did not converge".to_string())?;
    if values.len() != n
        || values
            .iter()
            .any(|l| !l.re.is_finite() || !l.im.is_finite())
    {
        return Err("the monodromy matrix has non-finite multipliers".into());
    }
    // Drop the deflated trivial multiplier (the one closest to 0).
    if let Some(k) =
        (0..values.len()).min_by(|&a, &b| values[a].norm().total_cmp(&values[b].norm()))
    {
        values.remove(k);
    }
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    Ok(values)
}

/// Number of multipliers outside the unit circle (by [`UNSTABLE_MARGIN`]).
pub fn unstable_count(multipliers: &[C64]) -> usize {
    multipliers
        .iter()
        .filter(|m| m.norm() > 1.0 + UNSTABLE_MARGIN)
        .count()
}

/// How multipliers cross the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Crossing {
    /// A real multiplier through +1.
    PlusOne,
    /// A real multiplier through −1.
    MinusOne,
    /// A complex pair through e^{±iϑ}.
    ComplexPair,
}

/// The kind of crossing of a multiplier found just outside (or just inside) the unit circle.
pub fn crossing_kind(critical: C64) -> Crossing {
    // The eigenvalue solver returns exactly real values for real multipliers (1 × 1 Schur
    // blocks); a pair with a tiny imaginary part about to split on the real axis counts as
    // real.
    if critical.im.abs() <= 1e-9 * critical.norm().max(1.0) {
        if critical.re > 0.0 {
            Crossing::PlusOne
        } else {
            Crossing::MinusOne
        }
    } else {
        Crossing::ComplexPair
    }
}

/// Among two multiplier sets on either side of a crossing, the multiplier that crossed: the
/// one on the unstable side closest to the unit circle (from outside).
pub fn critical_multiplier(before: &[C64], after: &[C64]) -> Option<C64> {
    let unstable = if unstable_count(after) > unstable_count(before) {
        after
    } else {
        before
    };
    unstable
        .iter()
        .filter(|m| m.norm() > 1.0 + UNSTABLE_MARGIN)
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A monodromy with a known spectrum {1 (trivial, eigenvector v), 0.5, −1.2, 0.9e^{±0.7i}}
    /// in a non-orthogonal basis: the deflation removes exactly the trivial 1.
    #[test]
    fn deflation_removes_the_trivial_multiplier() {
        let (c, s) = (0.9 * 0.7f64.cos(), 0.9 * 0.7f64.sin());
        let d = DMatrix::from_row_slice(
            5,
            5,
            &[
                1.0, 0.0, 0.0, 0.0, 0.0, //
                0.0, 0.5, 0.0, 0.0, 0.0, //
                0.0, 0.0, -1.2, 0.0, 0.0, //
                0.0, 0.0, 0.0, c, -s, //
                0.0, 0.0, 0.0, s, c,
            ],
        );
        let p = DMatrix::from_fn(5, 5, |i, j| {
            if i == j {
                2.0
            } else {
                0.3 * (i + 2 * j) as f64 / 5.0
            }
        });
        let m = &p * d * p.clone().try_inverse().unwrap();
        let v: Vec<f64> = p.column(0).iter().copied().collect();
        let mu = nontrivial_multipliers(&m, &v).unwrap();
        assert_eq!(mu.len(), 4);
        assert!((mu[0] - C64::new(-1.2, 0.0)).norm() < 1e-10, "{mu:?}");
        assert!((mu[1].norm() - 0.9).abs() < 1e-10 && (mu[1].arg().abs() - 0.7).abs() < 1e-10);
        assert!((mu[3] - C64::new(0.5, 0.0)).norm() < 1e-10);
        assert_eq!(unstable_count(&mu), 1);
        assert_eq!(crossing_kind(mu[0]), Crossing::MinusOne);
        assert_eq!(crossing_kind(mu[1]), Crossing::ComplexPair);
    }
}

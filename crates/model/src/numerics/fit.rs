//! Least-squares fit of a wind-tunnel coefficient table to a polynomial in α (MODEL.md §5:
//! "a table of (α, C_D, C_L, C_M) that the program fits to polynomials").

use crate::aero::Polynomial;
use nalgebra::{DMatrix, DVector};

/// A fitted polynomial and its root-mean-square residual over the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub polynomial: Polynomial,
    pub rms_residual: f64,
    pub max_residual: f64,
}

/// Fits Σ c_k α^k (k ≤ degree) to the samples (α in rad) by least squares. The Vandermonde
/// matrix is built in the scaled variable α/α_max and solved by SVD, which keeps the problem
/// well conditioned for degrees up to about 12. Needs at least degree + 1 distinct angles
/// (checked by the configuration validator).
pub fn fit_polynomial(alpha: &[f64], values: &[f64], degree: usize) -> Fit {
    let scale = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(1e-12);
    let a = DMatrix::from_fn(alpha.len(), degree + 1, |i, k| {
        (alpha[i] / scale).powi(k as i32)
    });
    let y = DVector::from_column_slice(values);
    let svd = a.clone().svd(true, true);
    let c_scaled = svd
        .solve(&y, 1e-14)
        .unwrap_or_else(|_| DVector::zeros(degree + 1));
    let coefficients: Vec<f64> = c_scaled
        .iter()
        .enumerate()
        .map(|(k, c)| c / scale.powi(k as i32))
        .collect();
    let residual = &a * &c_scaled - &y;
    let n = alpha.len().max(1) as f64;
    Fit {
        polynomial: Polynomial::new(coefficients),
        rms_residual: (residual.norm_squared() / n).sqrt(),
        max_residual: residual.amax(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table sampled from known polynomials (the Runyang C_L of MODEL.md §5) is fitted back
    /// to the same coefficients (1e-8 relative) with a residual at round-off level.
    #[test]
    fn recovers_known_coefficients() {
        let truth = [0.005, 6.097, -0.209, -64.819, -6.698, 284.183];
        let p = Polynomial::new(truth.to_vec());
        let alpha: Vec<f64> = (-20..=20).map(|d| (d as f64).to_radians()).collect();
        let values: Vec<f64> = alpha.iter().map(|&a| p.value(a)).collect();
        let fit = fit_polynomial(&alpha, &values, 5);
        for (c, t) in fit.polynomial.coefficients.iter().zip(truth) {
            assert!((c - t).abs() < 1e-8 * t.abs().max(1.0), "{c} vs {t}");
        }
        assert!(fit.rms_residual < 1e-12);
    }

    /// A lower degree than the data needs leaves a residual that the fit reports.
    #[test]
    fn reports_residual_of_underfit() {
        let alpha: Vec<f64> = (-10..=10).map(|d| d as f64 * 0.02).collect();
        let values: Vec<f64> = alpha.iter().map(|a| a * a).collect();
        let fit = fit_polynomial(&alpha, &values, 1);
        assert!(fit.rms_residual > 1e-3);
    }
}

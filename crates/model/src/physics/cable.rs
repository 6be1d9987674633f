//! Dead-load cable profile ŷ_c(x̂) (MODEL.md §2) and the quantities the Galerkin model needs
//! from it: the coefficients a_j = ∫₀¹ ŷ_c'' sin(jπx̂) dx̂ (§4) and Irvine's effective length.

use crate::config::CableProfileKind;
use crate::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// The nondimensional cable profile, upward positive, ŷ_c(0) = ŷ_c(1) = 0 (sagging below).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CableProfile {
    /// ŷ_c = (c/2) x̂(x̂ − 1) with constant curvature c = m_0 g l/H_c.
    Parabola { curvature: f64 },
    /// ŷ_c = [cosh(κ(x̂ − ½)) − cosh(κ/2)]/κ, with κ chosen for the parabola's sag c/8.
    Catenary { kappa: f64 },
}

impl CableProfile {
    /// The profile of the chosen kind for the parabola curvature `curvature` = m_0 g l/H_c.
    pub fn new(kind: CableProfileKind, curvature: f64) -> CableProfile {
        match kind {
            CableProfileKind::Parabola => CableProfile::Parabola { curvature },
            CableProfileKind::Catenary => CableProfile::Catenary {
                kappa: catenary_parameter(curvature / 8.0),
            },
        }
    }

    /// ŷ_c(x̂).
    pub fn height(&self, x: f64) -> f64 {
        match *self {
            CableProfile::Parabola { curvature } => 0.5 * curvature * x * (x - 1.0),
            CableProfile::Catenary { kappa } => {
                ((kappa * (x - 0.5)).cosh() - (0.5 * kappa).cosh()) / kappa
            }
        }
    }

    /// ŷ_c'(x̂).
    pub fn slope(&self, x: f64) -> f64 {
        match *self {
            CableProfile::Parabola { curvature } => curvature * (x - 0.5),
            CableProfile::Catenary { kappa } => (kappa * (x - 0.5)).sinh(),
        }
    }

    /// ŷ_c''(x̂).
    pub fn curvature(&self, x: f64) -> f64 {
        match *self {
            CableProfile::Parabola { curvature } => curvature,
            CableProfile::Catenary { kappa } => kappa * (kappa * (x - 0.5)).cosh(),
        }
    }

    /// Sag at mid-span divided by the span.
    pub fn sag(&self) -> f64 {
        -self.height(0.5)
    }

    /// a_j = ∫₀¹ ŷ_c'' sin(jπx̂) dx̂ for j = 1..=n (MODEL.md §4); zero for even j by symmetry.
    pub fn galerkin_coefficients(&self, n: usize) -> Vec<f64> {
        match *self {
            CableProfile::Parabola { curvature } => (1..=n)
                .map(|j| {
                    if j % 2 == 1 {
                        2.0 * curvature / (j as f64 * PI)
                    } else {
                        0.0
                    }
                })
                .collect(),
            CableProfile::Catenary { .. } => {
                let (x, w) = gauss_legendre(64.max(8 * n));
                (1..=n)
                    .map(|j| {
                        if j % 2 == 0 {
                            return 0.0;
                        }
                        x.iter()
                            .zip(&w)
                            .map(|(&x, &w)| w * self.curvature(x) * (j as f64 * PI * x).sin())
                            .sum()
                    })
                    .collect()
            }
        }
    }

    /// Irvine's effective length ratio L_e/l = ∫₀¹ (1 + ŷ_c'²)^{3/2} dx̂.
    pub fn effective_length_ratio(&self) -> f64 {
        let (x, w) = gauss_legendre(64);
        x.iter()
            .zip(&w)
            .map(|(&x, &w)| w * (1.0 + self.slope(x).powi(2)).powf(1.5))
            .sum()
    }
}

/// Solves (cosh(κ/2) − 1)/κ = sag for κ > 0 by bisection (the left side grows with κ).
fn catenary_parameter(sag: f64) -> f64 {
    let f = |k: f64| ((0.5 * k).cosh() - 1.0) / k - sag;
    let (mut lo, mut hi) = (1e-12, 1.0);
    while f(hi) < 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md §4: for the parabola a_j = 2ŷ''/(jπ) (odd j), 0 (even j); check against
    /// quadrature of the definition.
    #[test]
    fn parabola_coefficients_match_definition() {
        let p = CableProfile::new(CableProfileKind::Parabola, 0.789);
        let a = p.galerkin_coefficients(6);
        let (x, w) = gauss_legendre(80);
        for (j, aj) in a.iter().enumerate() {
            let q: f64 = x
                .iter()
                .zip(&w)
                .map(|(&x, &w)| w * 0.789 * ((j + 1) as f64 * PI * x).sin())
                .sum();
            assert!((aj - q).abs() < 1e-12);
        }
        assert!((p.sag() - 0.789 / 8.0).abs() < 1e-15);
    }

    /// The catenary has the parabola's sag, zero ends, and nearly the same a_j for a flat cable.
    #[test]
    fn catenary_same_sag() {
        let c = CableProfile::new(CableProfileKind::Catenary, 0.789);
        assert!((c.sag() - 0.789 / 8.0).abs() < 1e-12);
        assert!(c.height(0.0).abs() < 1e-14 && c.height(1.0).abs() < 1e-14);
        let p = CableProfile::new(CableProfileKind::Parabola, 0.789);
        let (ac, ap) = (c.galerkin_coefficients(3), p.galerkin_coefficients(3));
        assert!(((ac[0] - ap[0]) / ap[0]).abs() < 0.02, "{ac:?} vs {ap:?}");
        assert_eq!(ac[1], 0.0);
    }
}
